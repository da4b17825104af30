//! The GPU hair simulation (`hair_sim::SimGpu`, `shaders/sim/step.comp`) against the f64 CPU
//! reference (`hair_sim::Simulator64`) and the SPEC section 4 checks that run on the GPU, with
//! validation and synchronization validation on. The synthetic cap collides with two spheres;
//! the project's own head (its default groom and the ellipsoids fitted to its mesh) exercises
//! the ellipsoid contact and the shape forces on a real rest pose.

mod sim_gpu_common;
mod sim_head_common;

use glam::DVec3;
use hair_sim::gpu::xyz_m;
use hair_sim::metrics::max_distance;
use hair_sim::scenes::{SceneId, SceneRunner};
use hair_sim::{BendModel, HeadPose, SimParams, SolverKind, SyntheticGuides};
use nalu_tests::gpu;
use sim_gpu_common::*;

#[test]
fn gpu_matches_reference_shake() {
    assert_smooth(&compare(SceneId::Shake, 762, SimParams::default(), 60));
}

#[test]
fn gpu_matches_reference_dash() {
    let c = compare(SceneId::Dash, 762, SimParams::default(), 60);
    assert_local(&c);
    assert!(c.rms_max_m <= CHAOTIC_RMS_M, "rms {} m", c.rms_max_m);
    assert!(c.max_m <= CHAOTIC_MAX_M, "max {} m", c.max_m);
    let (a, b) = (&c.cpu_stats, &c.gpu_stats);
    assert!(within(b.strain_max, a.strain_max, 0.2, 0.0), "strain max");
    assert!(within(b.strain_mean, a.strain_mean, 0.2, 0.0), "strain mean");
    assert!(
        within(b.penetration_max_m, a.penetration_max_m, 0.2, 1e-3),
        "penetration"
    );
}

#[test]
fn gpu_matches_reference_nod_and_wind() {
    // Wind: the gust hash must agree bit for bit, the rest to f32 rounding.
    for scene in [SceneId::Nod, SceneId::Wind] {
        assert_smooth(&compare(scene, 256, SimParams::default(), 60));
    }
}

#[test]
fn gpu_matches_reference_gauss_seidel_and_xpbd() {
    for solver in [SolverKind::GaussSeidel, SolverKind::Xpbd] {
        let params = SimParams {
            solver,
            iterations: 4,
            ..SimParams::default()
        };
        assert_smooth(&compare(SceneId::Shake, 256, params, 60));
    }
}

/// The stiffness the style checks use (a 7 cm mohawk keeps 99 % of its tip height).
const BEND: hair_sim::BendParams = hair_sim::BendParams {
    model: BendModel::Xpbd,
    stiffness_root_per_s2: 1.0e6,
    stiffness_tip_per_s2: 1.0e5,
    damping_ratio: hair_sim::BEND_DAMPING_RATIO,
};

#[test]
fn gpu_matches_reference_with_bending() {
    // Both bending models on straight, curly and mohawk grooms under the shake: the frame
    // transport (rotation_arc), the per-model pulls and the sweep must agree to rounding.
    for (label, guides) in [
        ("cap", SyntheticGuides::with_strands(256)),
        ("curls", SyntheticGuides::curly(64)),
        ("mohawk", SyntheticGuides::mohawk(100)),
    ] {
        for model in [BendModel::Xpbd, BendModel::TressFx] {
            let params = SimParams {
                bend: hair_sim::BendParams { model, ..BEND },
                ..SimParams::default()
            };
            let r = SceneRunner::new(SceneId::Shake, params, &guides).unwrap();
            let c = compare_runner(r, &format!("{label}, bending {}", model.name()), 60);
            if c.rounded_max_m <= SMOOTH_MAX_M {
                assert_smooth(&c);
            } else {
                // The reference itself is chaotic here (TressFX's shared pulls on curls under
                // the shake: rounding its state to f32 once a frame drifts it ~20 mm in 60
                // frames), so only the one-frame agreement tests the kernel, and the GPU may
                // drift no further than the rounded reference does.
                assert_local(&c);
                assert!(
                    c.rms_max_m <= 2.0 * c.rounded_rms_max_m + SMOOTH_RMS_M,
                    "{label}, {}: rms {} m, rounded reference {} m",
                    model.name(),
                    c.rms_max_m,
                    c.rounded_rms_max_m
                );
            }
        }
    }
}

#[test]
fn gpu_matches_reference_on_the_head_with_ellipsoids() {
    // The default groom lying on the head with its 16 fitted ellipsoids and the shape forces:
    // the ellipsoid contact, shape and bending terms must agree with the reference to rounding.
    let h = sim_head_common::head();
    let r = SceneRunner::with_strands(
        SceneId::Nod,
        SimParams::default(),
        h.strands.clone(),
        h.colliders.clone(),
    )
    .unwrap();
    assert!(r.sim.colliders().iter().any(|c| !c.is_sphere()));
    let c = compare_runner(r, "own head", 60);
    // Much of this hair rests on the head, so many vertices sit within f32 rounding of a margin
    // surface and flip in or out of contact between the runs (each flip moves its vertex by at
    // most its approach speed times a step: LOCAL_MAX_M). A mismatch in the ellipsoid contact
    // would move the whole contact population instead: at most 5 % of it may leave the local
    // tolerance in a frame.
    assert!(c.motion_m > 0.05, "the scene barely moved the hair");
    assert!(
        c.contact_min >= 100,
        "too few contacts to test the ellipsoids: {}",
        c.contact_min
    );
    assert!(
        c.local_outliers as f64 <= 0.05 * c.contact_min as f64,
        "{} vertices past {LOCAL_VERTEX_TOLERANCE_M} m after one frame ({} in contact)",
        c.local_outliers,
        c.contact_min
    );
    assert!(c.local_max_m <= LOCAL_MAX_M, "one-frame max {} m", c.local_max_m);
    // The flips do not grow: the accumulated RMS stays within the smooth scenes' bound, and no
    // vertex drifts further than HEAD_MAX_M (60 frames; measured 0.09 mm).
    assert!(c.rms_max_m <= SMOOTH_RMS_M, "rms {} m", c.rms_max_m);
    assert!(c.max_m <= HEAD_MAX_M, "max {} m", c.max_m);
}

#[test]
fn all_762_strands_are_simulated() {
    let gpu = gpu();
    let (mut r, mut g) = pair(&gpu, SceneId::Settle, 762, SimParams::default(), 0.0);
    // 762 = 11 * 64 + 58: rounding down would leave the last 58 strands at rest.
    println!("762 strands -> {} workgroups of 64", g.group_count());
    assert_eq!(g.group_count(), 12);
    let rest = r.sim.positions().to_vec();
    for _ in 0..20 {
        r.frame(FRAME_S).unwrap();
        gpu_frame(&gpu, &mut g, FRAME_S, HeadPose::IDENTITY);
    }
    let p = xyz_m(&g.download_positions().unwrap());
    let vps = 7;
    let moved = |s: usize, state: &[DVec3]| (state[s * vps + vps - 1] - rest[s * vps + vps - 1]).length();
    let least_gpu = (0..762).map(|s| moved(s, &p)).fold(f64::MAX, f64::min);
    let last = 761 * vps..762 * vps;
    let last_diff = max_distance(&p[last.clone()], &r.sim.positions()[last]);
    println!(
        "after 20 frames: least tip motion on the GPU {:.1} mm; last strand tip moved {:.1} mm (CPU {:.1} mm), GPU-CPU max on it {:.2e} m",
        least_gpu * 1e3,
        moved(761, &p) * 1e3,
        moved(761, r.sim.positions()) * 1e3,
        last_diff
    );
    // Hanging strands fall by centimetres in 1/3 s; every one of them must have moved.
    assert!(least_gpu > 0.01);
    assert!(last_diff <= SMOOTH_MAX_M);
}
