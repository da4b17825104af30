//! Tests of the kernel's bending term: the frame transport, the closed-form sag per model, style
//! keeping on a still head and stability under a shake at every substep count.

use super::*;
use crate::{BendModel, BendParams, FrameClock, HeadPose, BEND_DAMPING_RATIO, BEND_TRESSFX_REFERENCE_STEP_S};

#[test]
fn rotation_arc_carries_a_onto_b_and_stays_a_rotation() {
    let dirs = [
        DVec3::X,
        -DVec3::X,
        DVec3::Y,
        DVec3::new(0.3, -0.8, 0.5).normalize(),
        DVec3::new(-0.3, 0.8, -0.5).normalize(),
        DVec3::new(1.0, 1e-9, 0.0).normalize(),
    ];
    let mut worst = 0.0_f64;
    for &a in &dirs {
        for &b in &dirs {
            if (a.dot(b) + 1.0).abs() < 1e-6 && a != -b {
                // Within 1e-6 of opposite the arc is the half turn about a perpendicular axis:
                // R a = -a, at most sqrt(2e-6) from b.
                assert!((rotation_arc(a, b) * a - b).length() < 2e-3);
                continue;
            }
            let r = rotation_arc(a, b);
            let ortho = (r.transpose() * r - DMat3::IDENTITY).abs().to_cols_array();
            let err = (r * a - b)
                .length()
                .max(ortho.iter().cloned().fold(0.0, f64::max))
                .max((r.determinant() - 1.0).abs());
            worst = worst.max(err);
        }
    }
    println!("rotation_arc: worst of |R a - b|, |R^T R - I|, |det R - 1|: {worst:.2e}");
    assert!(worst < 1e-12);
    // Minimal: the axis is perpendicular to both, so a vector along a x b stays put.
    let (a, b) = (DVec3::X, DVec3::Y);
    assert!((rotation_arc(a, b) * DVec3::Z - DVec3::Z).length() < 1e-15);
}

/// A horizontal cantilever: the root and vertex 1 held, vertex 2 free `l` beyond, with only
/// the bending term (no global shape force) and damping. Returns the settled sag angle below
/// the rest pose.
fn cantilever_sag_rad(model: BendModel, k: f64, l: f64, substeps: u32) -> f64 {
    let params = SimParams {
        substeps,
        damping_per_s: 8.0,
        shape_stiffness_root_per_s2: 0.0,
        shape_stiffness_tip_per_s2: 0.0,
        bend: BendParams {
            model,
            stiffness_root_per_s2: k,
            stiffness_tip_per_s2: k,
            damping_ratio: BEND_DAMPING_RATIO,
        },
        ..SimParams::default()
    };
    let rest = StrandSet::from_positions(&[[0.0; 3], [l, 0.0, 0.0], [2.0 * l, 0.0, 0.0]], 3)
        .unwrap()
        .with_inverse_masses(&[0.0, 0.0, 1.0])
        .unwrap();
    let mut clock = FrameClock::new(HeadPose::IDENTITY, &params);
    let start = [DVec3::ZERO, DVec3::X * l, DVec3::X * (2.0 * l)];
    let (mut pos, mut prev, mut lambda) = (start, start, [0.0; 3]);
    for _ in 0..600 {
        for step in clock.plan_frame(1.0 / 60.0, HeadPose::IDENTITY, &params).steps {
            step_strand(
                0,
                &rest,
                &params,
                &step,
                &[],
                StrandState {
                    positions: &mut pos,
                    previous: &mut prev,
                    lambda: &mut lambda,
                    ftl_correction: &mut [DVec3::ZERO; 3],
                },
            );
        }
    }
    let d = pos[2] - pos[1];
    (-d.y).atan2(d.x)
}

#[test]
fn xpbd_bending_sags_by_the_closed_form_at_any_step_and_tressfx_does_not() {
    // With its parent held, the free vertex's target is its rest offset from the parent: the
    // XPBD step with compliance 1 / k is then the implicit spring of stiffness k, so the
    // cantilever hangs at atan(g / (k l)) below the rest pose whatever the step, like the
    // global term (closed form above). TressFX's fixed blend is that spring at the reference
    // step h0 only: at step h it acts as k h0^2 / h^2, a sag of atan(g h^2 / (k h0^2 l)).
    let (l, k, g): (f64, f64, f64) = (0.02, 4000.0, 9.81);
    for substeps in [1, 4, 16] {
        let h = 1.0 / 60.0 / f64::from(substeps);
        let xpbd = cantilever_sag_rad(BendModel::Xpbd, k, l, substeps);
        let expect = (g / (k * l)).atan();
        let tressfx = cantilever_sag_rad(BendModel::TressFx, k, l, substeps);
        let h0 = BEND_TRESSFX_REFERENCE_STEP_S;
        let expect_tressfx = (g * h * h / (k * h0 * h0 * l)).atan();
        println!(
            "{substeps} substeps: xpbd sag {xpbd:.9} rad (closed form {expect:.9}), tressfx \
             {tressfx:.9} rad (its closed form {expect_tressfx:.9})"
        );
        assert!((xpbd - expect).abs() < 1e-6);
        assert!((tressfx - expect_tressfx).abs() < 1e-6);
    }
    // Off: the free vertex hangs straight down.
    let off = cantilever_sag_rad(BendModel::Off, k, l, 4);
    println!("bending off: sag {off:.6} rad");
    assert!((off - std::f64::consts::FRAC_PI_2).abs() < 1e-3);
}

/// The mean turning angle between consecutive segments of each strand (rad) and the strands'
/// mean height of tip over root (m).
fn turning_and_tip_height(pos: &[DVec3], vcount: usize) -> (f64, f64) {
    let (mut turn, mut joints, mut height) = (0.0, 0usize, 0.0);
    let strands = pos.len() / vcount;
    for s in 0..strands {
        let p = &pos[s * vcount..(s + 1) * vcount];
        for j in 1..vcount - 1 {
            let (a, b) = ((p[j] - p[j - 1]).normalize(), (p[j + 1] - p[j]).normalize());
            turn += a.dot(b).clamp(-1.0, 1.0).acos();
            joints += 1;
        }
        height += p[vcount - 1].y - p[0].y;
    }
    (turn / joints as f64, height / strands as f64)
}

#[test]
fn xpbd_bending_keeps_curls_and_a_mohawk_on_a_still_head() {
    // Curls (1 cm radius, 3 cm pitch) and a 7 cm mohawk settle 2 s on the sphere head under
    // gravity with the default global shape force. Bending off, both droop: the curls hang
    // down from the scalp (their turning angle stays within a few % of rest: the global force
    // keeps them curled but not up) and the mohawk's spikes arch over; with XPBD bending the
    // curls keep their rest turning angle within 15 % and both at least 80 % of their rest tip
    // height, at 2 and at 8 substeps (measured: 98-99 % at both).
    use crate::{Simulator64, SyntheticGuides};
    let bend = BendParams {
        model: BendModel::Xpbd,
        stiffness_root_per_s2: 1.0e6,
        stiffness_tip_per_s2: 1.0e5,
        damping_ratio: BEND_DAMPING_RATIO,
    };
    for (name, guides) in [
        ("curls", SyntheticGuides::curly(12)),
        ("mohawk", SyntheticGuides::mohawk(20)),
    ] {
        let vcount = guides.vertices_per_strand;
        let rest: Vec<DVec3> = guides
            .positions_head_m()
            .iter()
            .map(|p| DVec3::from_array(*p))
            .collect();
        let (rest_turn, rest_height) = turning_and_tip_height(&rest, vcount);
        for (bend, substeps) in [(BendParams::OFF, 4), (bend, 2), (bend, 8)] {
            let params = SimParams {
                substeps,
                bend,
                ..SimParams::default()
            };
            let mut sim = Simulator64::new(
                guides.strand_set(),
                params,
                guides.colliders(),
                HeadPose::IDENTITY,
            )
            .unwrap();
            for _ in 0..120 {
                sim.advance(1.0 / 60.0, HeadPose::IDENTITY).unwrap();
            }
            let (turn, height) = turning_and_tip_height(sim.positions(), vcount);
            println!(
                "{name}, bending {} at {substeps} substeps: turning angle {:.4} rad of rest \
                 {rest_turn:.4} ({:.1} %), tip height {:.4} m of rest {rest_height:.4} ({:.1} %)",
                bend.model.name(),
                turn,
                100.0 * turn / rest_turn,
                height,
                100.0 * height / rest_height
            );
            // The mohawk is straight at rest: only its height is a measure of its style.
            let curl_kept = rest_turn < 0.1 || (turn / rest_turn - 1.0).abs() <= 0.15;
            let kept = curl_kept && height >= 0.8 * rest_height;
            assert_eq!(
                kept,
                bend.is_active(),
                "{name} with bending {}",
                bend.model.name()
            );
        }
    }
}

/// Curls settled 2 s on the still head, then shaken 2 s (B2) at `substeps`, with XPBD bending of
/// damping ratio `zeta`: the largest vertex speed and the lowest mean tip height of the shake.
fn shaken_curls(substeps: u32, zeta: f64) -> (f64, f64) {
    use crate::scenes::{SceneId, MOTION_START_S};
    use crate::{Simulator64, SyntheticGuides};
    let g = SyntheticGuides::curly(24);
    let vcount = g.vertices_per_strand;
    let params = SimParams {
        substeps,
        bend: BendParams {
            model: BendModel::Xpbd,
            stiffness_root_per_s2: 1e6,
            stiffness_tip_per_s2: 1e5,
            damping_ratio: zeta,
        },
        ..SimParams::default()
    };
    let still = SceneId::Shake.head_pose(0.0);
    let mut sim = Simulator64::new(g.strand_set(), params, g.colliders(), still).unwrap();
    for _ in 0..120 {
        sim.advance(1.0 / 60.0, still).unwrap();
    }
    let (mut vmax, mut lowest) = (0.0f64, f64::INFINITY);
    for f in 1..=120 {
        let pose = SceneId::Shake.head_pose(MOTION_START_S + f as f64 / 60.0);
        sim.advance(1.0 / 60.0, pose).unwrap();
        let inv = pose.inverse();
        let head: Vec<DVec3> = sim.positions().iter().map(|p| inv.transform_point(*p)).collect();
        lowest = lowest.min(turning_and_tip_height(&head, vcount).1);
        vmax = sim
            .velocities_mps()
            .iter()
            .map(|v| v.length())
            .fold(vmax, f64::max);
    }
    (vmax, lowest)
}

#[test]
fn damped_bending_is_stable_at_every_substep_count() {
    // Undamped, the joints' springs drive one another down the strand and the shake resonates
    // in the curls once the implicit step's own damping fades (more substeps); critically
    // damped joints keep the curls at the head's own speed (about 0.6 m/s at the tips' radius)
    // and their height at 2, 4, 8 and 16 substeps.
    let (undamped_v, _) = shaken_curls(16, 0.0);
    println!("undamped, 16 substeps: peak speed {undamped_v:.2} m/s");
    assert!(undamped_v > 3.0, "the check must be able to fail");
    let rest_height = {
        let g = crate::SyntheticGuides::curly(24);
        let rest: Vec<DVec3> = g
            .positions_head_m()
            .iter()
            .map(|p| DVec3::from_array(*p))
            .collect();
        turning_and_tip_height(&rest, g.vertices_per_strand).1
    };
    for substeps in [2, 4, 8, 16] {
        let (v, lowest) = shaken_curls(substeps, BEND_DAMPING_RATIO);
        println!(
            "zeta {BEND_DAMPING_RATIO}, {substeps} substeps: peak speed {v:.3} m/s, lowest mean tip \
             height {:.1} % of rest",
            100.0 * lowest / rest_height
        );
        assert!(v < 1.0, "{substeps} substeps: {v} m/s");
        assert!(
            lowest > 0.9 * rest_height,
            "{substeps} substeps: tip height {lowest} m"
        );
    }
}
