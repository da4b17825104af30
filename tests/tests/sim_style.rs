//! Styled grooms keep their style on the GPU (`hair_sim::bench::style::style_keeping`, the
//! table of `nalu bench sim`), with validation on: a synthetic mohawk and synthetic curls
//! settled 2 s on the still head and shaken 2 s, with the XPBD bending term against none.

use hair_sim::bench::style::style_keeping;
use hair_sim::{BendModel, BendParams, EllipsoidCollider, SimParams, SyntheticGuides};
use nalu_tests::gpu;

const BEND: BendParams = BendParams {
    model: BendModel::Xpbd,
    stiffness_root_per_s2: 1.0e6,
    stiffness_tip_per_s2: 1.0e5,
    damping_ratio: hair_sim::BEND_DAMPING_RATIO,
};

fn run(guides: &SyntheticGuides, bend: BendParams) -> hair_sim::bench::style::StyleRow {
    let colliders: Vec<EllipsoidCollider> = guides.colliders().into_iter().map(Into::into).collect();
    let params = SimParams {
        bend,
        ..SimParams::default()
    };
    style_keeping(&gpu(), &guides.strand_set(), &colliders, params, 2.0, 2.0).unwrap()
}

#[test]
fn a_mohawk_keeps_its_height_and_curls_their_curvature_through_a_shake() {
    let mohawk = SyntheticGuides::mohawk(60);
    let curls = SyntheticGuides::curly(32);
    for (label, guides) in [("mohawk", &mohawk), ("curls", &curls)] {
        let off = run(guides, BendParams::OFF);
        let on = run(guides, BEND);
        println!(
            "{label}: bending off: settled tip height {:.3} of rest, shake min {:.3}, turning \
             {:.3}; xpbd 1e6/1e5: settled {:.3}, shake min {:.3}, turning {:.3}, max strain {:.4} %",
            off.settled_height_ratio(),
            off.shake_height_ratio(),
            off.settled_turning_ratio,
            on.settled_height_ratio(),
            on.shake_height_ratio(),
            on.settled_turning_ratio,
            100.0 * on.strain_max
        );
        // Without bending the style is lost (the check can fail).
        assert!(off.settled_height_ratio() < 0.8, "{label}: off kept its height");
        assert!(on.settled_height_ratio() >= 0.8, "{label}: settled");
        assert!(on.shake_height_ratio() >= 0.8, "{label}: shake");
        assert!(on.strain_max < 0.01, "{label}: strain {}", on.strain_max);
        if label == "curls" {
            assert!((on.settled_turning_ratio - 1.0).abs() <= 0.15, "curvature");
        }
    }
}
