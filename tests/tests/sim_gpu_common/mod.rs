//! Shared by `sim_gpu.rs` and `sim_gpu_stress.rs`: one GPU frame through a graph of its own,
//! the reference/GPU pairs and their comparison, and the small measures the checks use.

#![allow(dead_code)]

use glam::DVec3;
use hair_sim::gpu::{xyz_m, SoloSim};
use hair_sim::metrics::{max_distance, measure, rms_distance, WindowStats};
use hair_sim::scenes::{SceneId, SceneRunner, MOTION_START_S};
use hair_sim::{union_signed_distance_m, FramePlan, HeadPose, SimGpu, SimParams, SyntheticGuides};
use nalu_tests::gpu;
use std::sync::Arc;
use vk_core::Context;

pub const FRAME_S: f64 = 1.0 / 60.0;

/// Records one frame through a graph of its own and waits for it.
pub fn gpu_frame(ctx: &Context, sim: &mut SimGpu, dt_s: f64, pose: HeadPose) -> FramePlan {
    let mut plan = None;
    let mut solo = SoloSim::default();
    ctx.submit_and_wait(|cmd| {
        plan = Some(solo.record(ctx, cmd, sim, dt_s, pose));
        Ok(())
    })
    .unwrap();
    plan.unwrap().unwrap()
}

/// A reference scene runner and a GPU simulation continuing from its exact state, both at scene
/// time `start_s` (every scene holds its t = 0 pose until MOTION_START_S, so a later start only
/// skips still frames).
pub fn pair(
    ctx: &Arc<Context>,
    scene: SceneId,
    strands: usize,
    params: SimParams,
    start_s: f64,
) -> (SceneRunner, SimGpu) {
    assert!(start_s <= MOTION_START_S);
    let mut r = SceneRunner::new(scene, params, &SyntheticGuides::with_strands(strands)).unwrap();
    r.time_s = start_s;
    let g = SimGpu::from_reference(ctx, &r.sim).unwrap();
    (r, g)
}

/// The comparisons settle the hair this long on the reference before the head moves, then hand
/// the exact state (and clock) to the GPU: a start from the straight rest shape is an inverted
/// pendulum for the crown strands, where f32 noise alone decides which way they fall.
pub const SETTLE_S: f64 = 1.0;

/// One frame of f32 arithmetic from an identical state moves a vertex this far from the f64
/// result at most, except at a contact flip: positions are within 1.5 m of the origin, where an
/// f32 ulp is 1.2e-7..2.4e-7 m, and a frame is 4 steps of Verlet, a 6-segment constraint chain
/// and 2 x 2 sphere tests, a few ulps each (measured: 1.5e-7..1e-6 m). 10 um is 40-80 ulps.
pub const LOCAL_VERTEX_TOLERANCE_M: f64 = 1e-5;
/// Vertices (of all) allowed past [`LOCAL_VERTEX_TOLERANCE_M`] in one frame: a vertex within
/// rounding of a contact sphere is pushed in one run and not in the other, which keeps or removes
/// its approach velocity (measured: at most 1 vertex of 5,334 in a frame, by up to 78 um). A
/// mismatch between the GLSL and the Rust kernel moves every vertex in the affected regime.
pub const LOCAL_OUTLIER_FRACTION: f64 = 1e-3;
/// No vertex, flip or not, may leave one frame more than this apart (a flip changes the position
/// by at most the approach speed times one step: 1 m/s x 1/240 s = 4 mm).
pub const LOCAL_MAX_M: f64 = 5e-3;

/// Over 60 frames of smooth motion (shake, nod, wind) the local errors add up without being
/// amplified: 60 frames x 1 um bounds the drift by 60 um (measured 6-17 um max, 0.4-3 um RMS).
pub const SMOOTH_MAX_M: f64 = 1e-4;
pub const SMOOTH_RMS_M: f64 = 1e-5;
/// On the head, contact flips add up to a few tens of micrometres per flip (measured local max
/// 36 um): 60 frames stay within half a millimetre.
pub const HEAD_MAX_M: f64 = 5e-4;

/// After the dash (1 m in 0.1 s, 577 m/s^2) the hair whips around the head and contact flips
/// amplify the first micrometres into millimetres on a few strands: the f64 reference itself,
/// with its state merely rounded to f32 once per frame, drifts from the unrounded run by ~1 mm
/// (printed as the sensitivity baseline). Bounds: RMS within 2 mm (measured 0.9 mm), no vertex
/// further than two segments (100 mm; measured 62 mm), and the physical quality the SPEC tests
/// (max and mean strain, penetration) within 20 % or 1 mm of the reference's.
pub const CHAOTIC_RMS_M: f64 = 2e-3;
pub const CHAOTIC_MAX_M: f64 = 0.1;

/// What a GPU-vs-reference run measured, m.
#[derive(Debug, Default)]
pub struct Comparison {
    /// Largest GPU-CPU distance over all frames and vertices.
    pub max_m: f64,
    /// RMS GPU-CPU distance, worst frame.
    pub rms_max_m: f64,
    /// Largest one-frame difference from an identical start state.
    pub local_max_m: f64,
    /// Largest one-frame RMS difference from an identical start state.
    pub local_rms_max_m: f64,
    /// Most vertices past LOCAL_VERTEX_TOLERANCE_M after one frame.
    pub local_outliers: usize,
    /// Fewest free vertices in contact (within 0.1 mm of a collider's margin surface or inside
    /// it) in a frame of the reference.
    pub contact_min: usize,
    /// The f64 reference with its state rounded to f32 every frame vs the unrounded reference.
    pub rounded_max_m: f64,
    pub rounded_rms_max_m: f64,
    /// Largest vertex motion of the reference from the first frame (the hair did move).
    pub motion_m: f64,
    /// Strain max / mean and penetration over the run, reference and GPU.
    pub cpu_stats: WindowStats,
    pub gpu_stats: WindowStats,
    pub vertices: usize,
}

pub fn round_f32(v: &[DVec3]) -> Vec<DVec3> {
    v.iter()
        .map(|p| DVec3::new(p.x as f32 as f64, p.y as f32 as f64, p.z as f32 as f64))
        .collect()
}

/// [`compare_runner`] on the synthetic cap.
pub fn compare(scene: SceneId, strands: usize, params: SimParams, frames: usize) -> Comparison {
    let r = SceneRunner::new(scene, params, &SyntheticGuides::with_strands(strands)).unwrap();
    compare_runner(r, "synthetic cap", frames)
}

/// Settles the runner's scene on the reference for [`SETTLE_S`], hands the state to the GPU,
/// then runs `frames` frames on both. Each frame a shadow reference also starts from the GPU's
/// state, so the one-frame (local) difference is measured apart from the accumulated one.
pub fn compare_runner(mut r: SceneRunner, label: &str, frames: usize) -> Comparison {
    let gpu = gpu();
    let scene = r.scene;
    let params = *r.sim.params();
    let strands = r.sim.strands().strand_count();
    r.time_s = MOTION_START_S - SETTLE_S;
    r.run_until(MOTION_START_S, FRAME_S).unwrap();
    let mut g = SimGpu::from_reference(&gpu, &r.sim).unwrap();
    let mut shadow = r.sim.clone();
    let mut rounded = r.sim.clone();
    let start = r.sim.positions().to_vec();
    let mut c = Comparison {
        vertices: start.len(),
        contact_min: usize::MAX,
        ..Comparison::default()
    };
    let (mut cpu_samples, mut gpu_samples) = (Vec::new(), Vec::new());
    for _ in 0..frames {
        r.time_s += FRAME_S;
        let pose = scene.head_pose(r.time_s);
        let report = r.sim.advance(FRAME_S, pose).unwrap();
        rounded.advance(FRAME_S, pose).unwrap();
        let (a, b) = (
            round_f32(rounded.positions()),
            round_f32(rounded.previous_positions()),
        );
        rounded.set_state(&a, &b).unwrap();
        shadow
            .set_state(
                &xyz_m(&g.download_positions().unwrap()),
                &xyz_m(&g.download_previous_positions().unwrap()),
            )
            .unwrap();
        assert_eq!(shadow.clock(), g.clock(), "the GPU's clock left the reference's");
        shadow.advance(FRAME_S, pose).unwrap();
        let plan = gpu_frame(&gpu, &mut g, FRAME_S, pose);
        assert_eq!(
            plan.steps.len(),
            report.steps,
            "CPU and GPU planned different steps"
        );

        let p = xyz_m(&g.download_positions().unwrap());
        assert!(p.iter().all(|v| v.is_finite()), "non-finite GPU state");
        let local: Vec<f64> = p
            .iter()
            .zip(shadow.positions())
            .map(|(a, b)| (*a - *b).length())
            .collect();
        c.local_max_m = c.local_max_m.max(local.iter().cloned().fold(0.0, f64::max));
        c.local_rms_max_m = c.local_rms_max_m.max(rms_distance(&p, shadow.positions()));
        c.local_outliers = c
            .local_outliers
            .max(local.iter().filter(|d| **d > LOCAL_VERTEX_TOLERANCE_M).count());
        c.max_m = c.max_m.max(max_distance(&p, r.sim.positions()));
        c.rms_max_m = c.rms_max_m.max(rms_distance(&p, r.sim.positions()));
        c.rounded_max_m = c
            .rounded_max_m
            .max(max_distance(rounded.positions(), r.sim.positions()));
        c.rounded_rms_max_m = c
            .rounded_rms_max_m
            .max(rms_distance(rounded.positions(), r.sim.positions()));
        c.motion_m = c.motion_m.max(max_distance(r.sim.positions(), &start));
        let to_head = r.sim.clock().pose().inverse();
        let contact_band = params.collision_margin_m + 1e-4;
        let vps = r.sim.strands().vertices_per_strand();
        let contacts = r
            .sim
            .positions()
            .iter()
            .enumerate()
            .filter(|(i, p)| {
                let q = to_head.transform_point(**p);
                // Only colliders within reach (largest radius plus the band) are measured exactly.
                let near: Vec<_> = r
                    .sim
                    .colliders()
                    .iter()
                    .filter(|c| (q - c.centre_head_m).length() < c.radii_m.max_element() + contact_band)
                    .copied()
                    .collect();
                i % vps != 0 && union_signed_distance_m(&near, q) < contact_band
            })
            .count();
        c.contact_min = c.contact_min.min(contacts);
        cpu_samples.push(measure(&r.sim, r.time_s));
        // The shadow now holds the GPU's state (and the same clock) for measuring it.
        shadow
            .set_state(&p, &xyz_m(&g.download_previous_positions().unwrap()))
            .unwrap();
        gpu_samples.push(measure(&shadow, r.time_s));
    }
    c.cpu_stats = WindowStats::over(&cpu_samples, 0.0, f64::INFINITY);
    c.gpu_stats = WindowStats::over(&gpu_samples, 0.0, f64::INFINITY);
    println!(
        "{} {label}, {} strands, {} colliders, {} x{} iter x {} substeps, {frames} frames after {SETTLE_S} s settle:\n  \
         GPU-CPU max {:.4} mm, RMS {:.5} mm (worst frame); one frame from the same state: max {:.2e} m, RMS {:.2e} m, \
         at most {} of {} vertices past {:.0e} m ({} or more vertices in contact every frame)\n  \
         f32-rounded reference vs reference: max {:.4} mm, RMS {:.5} mm; largest vertex motion {:.0} mm\n  \
         strain max {:.4} / {:.4}, mean {:.5} / {:.5}, penetration {:.3} / {:.3} mm (CPU / GPU)",
        scene.name(),
        strands,
        r.sim.colliders().len(),
        params.solver.name(),
        params.iterations,
        params.substeps,
        c.max_m * 1e3,
        c.rms_max_m * 1e3,
        c.local_max_m,
        c.local_rms_max_m,
        c.local_outliers,
        c.vertices,
        LOCAL_VERTEX_TOLERANCE_M,
        c.contact_min,
        c.rounded_max_m * 1e3,
        c.rounded_rms_max_m * 1e3,
        c.motion_m * 1e3,
        c.cpu_stats.strain_max,
        c.gpu_stats.strain_max,
        c.cpu_stats.strain_mean,
        c.gpu_stats.strain_mean,
        c.cpu_stats.penetration_max_m * 1e3,
        c.gpu_stats.penetration_max_m * 1e3,
    );
    c
}

pub fn assert_local(c: &Comparison) {
    assert!(c.motion_m > 0.05, "the scene barely moved the hair");
    assert!(
        c.local_outliers as f64 <= LOCAL_OUTLIER_FRACTION * c.vertices as f64,
        "{} vertices past {LOCAL_VERTEX_TOLERANCE_M} m after one frame",
        c.local_outliers
    );
    assert!(c.local_max_m <= LOCAL_MAX_M, "one-frame max {} m", c.local_max_m);
}

pub fn assert_smooth(c: &Comparison) {
    assert_local(c);
    assert!(c.max_m <= SMOOTH_MAX_M, "max {} m", c.max_m);
    assert!(c.rms_max_m <= SMOOTH_RMS_M, "rms {} m", c.rms_max_m);
}

pub fn within(gpu: f64, cpu: f64, relative: f64, absolute: f64) -> bool {
    (gpu - cpu).abs() <= relative * cpu.abs() + absolute
}

pub fn peak_speed_mps(sim: &SimGpu) -> f64 {
    let p = xyz_m(&sim.download_positions().unwrap());
    let q = xyz_m(&sim.download_previous_positions().unwrap());
    let inv_h = 1.0 / sim.clock().last_step_s();
    p.iter()
        .zip(&q)
        .map(|(x, y)| (*x - *y).length() * inv_h)
        .fold(0.0, f64::max)
}

/// Every strand of the synthetic cap with its first two vertices pinned (as TressFX files pin
/// them).
pub fn pinned_cap(strands: usize) -> (hair_sim::StrandSet, SyntheticGuides) {
    let guides = SyntheticGuides::with_strands(strands);
    let set = guides.strand_set();
    let vps = set.vertices_per_strand();
    let masses: Vec<f64> = (0..set.vertex_count())
        .map(|i| if i % vps <= 1 { 0.0 } else { 1.0 })
        .collect();
    (set.with_inverse_masses(&masses).unwrap(), guides)
}
