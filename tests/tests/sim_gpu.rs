//! The GPU hair simulation (`hair_sim::SimGpu`, `shaders/sim/step.comp`) against the f64 CPU
//! reference (`hair_sim::Simulator64`) and the SPEC section 4 checks that run on the GPU, with
//! validation and synchronization validation on. The synthetic cap collides with two spheres;
//! the project's own head (its default groom and the ellipsoids fitted to its mesh) exercises
//! the ellipsoid contact and the shape forces on a real rest pose.

mod sim_head_common;

use glam::{DQuat, DVec3};
use hair_sim::gpu::{xyz_m, SoloSim};
use hair_sim::metrics::{max_distance, measure, rms_distance, segment_strains, WindowStats};
use hair_sim::scenes::{SceneId, SceneRunner, MOTION_START_S};
use hair_sim::{
    union_signed_distance_m, FramePlan, HeadPose, SimGpu, SimParams, SolverKind, SyntheticGuides,
};
use nalu_tests::gpu;
use std::sync::Arc;
use vk_core::Context;

const FRAME_S: f64 = 1.0 / 60.0;

/// Records one frame through a graph of its own and waits for it.
fn gpu_frame(ctx: &Context, sim: &mut SimGpu, dt_s: f64, pose: HeadPose) -> FramePlan {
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
fn pair(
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
const SETTLE_S: f64 = 1.0;

/// One frame of f32 arithmetic from an identical state moves a vertex this far from the f64
/// result at most, except at a contact flip: positions are within 1.5 m of the origin, where an
/// f32 ulp is 1.2e-7..2.4e-7 m, and a frame is 4 steps of Verlet, a 6-segment constraint chain
/// and 2 x 2 sphere tests, a few ulps each (measured: 1.5e-7..1e-6 m). 10 um is 40-80 ulps.
const LOCAL_VERTEX_TOLERANCE_M: f64 = 1e-5;
/// Vertices (of all) allowed past [`LOCAL_VERTEX_TOLERANCE_M`] in one frame: a vertex within
/// rounding of a contact sphere is pushed in one run and not in the other, which keeps or removes
/// its approach velocity (measured: at most 1 vertex of 5,334 in a frame, by up to 78 um). A
/// mismatch between the GLSL and the Rust kernel moves every vertex in the affected regime.
const LOCAL_OUTLIER_FRACTION: f64 = 1e-3;
/// No vertex, flip or not, may leave one frame more than this apart (a flip changes the position
/// by at most the approach speed times one step: 1 m/s x 1/240 s = 4 mm).
const LOCAL_MAX_M: f64 = 5e-3;

/// Over 60 frames of smooth motion (shake, nod, wind) the local errors add up without being
/// amplified: 60 frames x 1 um bounds the drift by 60 um (measured 6-17 um max, 0.4-3 um RMS).
const SMOOTH_MAX_M: f64 = 1e-4;
const SMOOTH_RMS_M: f64 = 1e-5;
/// On the head, contact flips add up to a few tens of micrometres per flip (measured local max
/// 36 um): 60 frames stay within half a millimetre.
const HEAD_MAX_M: f64 = 5e-4;

/// After the dash (1 m in 0.1 s, 577 m/s^2) the hair whips around the head and contact flips
/// amplify the first micrometres into millimetres on a few strands: the f64 reference itself,
/// with its state merely rounded to f32 once per frame, drifts from the unrounded run by ~1 mm
/// (printed as the sensitivity baseline). Bounds: RMS within 2 mm (measured 0.9 mm), no vertex
/// further than two segments (100 mm; measured 62 mm), and the physical quality the SPEC tests
/// (max and mean strain, penetration) within 20 % or 1 mm of the reference's.
const CHAOTIC_RMS_M: f64 = 2e-3;
const CHAOTIC_MAX_M: f64 = 0.1;

/// What a GPU-vs-reference run measured, m.
#[derive(Debug, Default)]
struct Comparison {
    /// Largest GPU-CPU distance over all frames and vertices.
    max_m: f64,
    /// RMS GPU-CPU distance, worst frame.
    rms_max_m: f64,
    /// Largest one-frame difference from an identical start state.
    local_max_m: f64,
    /// Largest one-frame RMS difference from an identical start state.
    local_rms_max_m: f64,
    /// Most vertices past LOCAL_VERTEX_TOLERANCE_M after one frame.
    local_outliers: usize,
    /// Fewest free vertices in contact (within 0.1 mm of a collider's margin surface or inside
    /// it) in a frame of the reference.
    contact_min: usize,
    /// The f64 reference with its state rounded to f32 every frame vs the unrounded reference.
    rounded_max_m: f64,
    rounded_rms_max_m: f64,
    /// Largest vertex motion of the reference from the first frame (the hair did move).
    motion_m: f64,
    /// Strain max / mean and penetration over the run, reference and GPU.
    cpu_stats: WindowStats,
    gpu_stats: WindowStats,
    vertices: usize,
}

fn round_f32(v: &[DVec3]) -> Vec<DVec3> {
    v.iter()
        .map(|p| DVec3::new(p.x as f32 as f64, p.y as f32 as f64, p.z as f32 as f64))
        .collect()
}

/// [`compare_runner`] on the synthetic cap.
fn compare(scene: SceneId, strands: usize, params: SimParams, frames: usize) -> Comparison {
    let r = SceneRunner::new(scene, params, &SyntheticGuides::with_strands(strands)).unwrap();
    compare_runner(r, "synthetic cap", frames)
}

/// Settles the runner's scene on the reference for [`SETTLE_S`], hands the state to the GPU,
/// then runs `frames` frames on both. Each frame a shadow reference also starts from the GPU's
/// state, so the one-frame (local) difference is measured apart from the accumulated one.
fn compare_runner(mut r: SceneRunner, label: &str, frames: usize) -> Comparison {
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

fn assert_local(c: &Comparison) {
    assert!(c.motion_m > 0.05, "the scene barely moved the hair");
    assert!(
        c.local_outliers as f64 <= LOCAL_OUTLIER_FRACTION * c.vertices as f64,
        "{} vertices past {LOCAL_VERTEX_TOLERANCE_M} m after one frame",
        c.local_outliers
    );
    assert!(c.local_max_m <= LOCAL_MAX_M, "one-frame max {} m", c.local_max_m);
}

fn assert_smooth(c: &Comparison) {
    assert_local(c);
    assert!(c.max_m <= SMOOTH_MAX_M, "max {} m", c.max_m);
    assert!(c.rms_max_m <= SMOOTH_RMS_M, "rms {} m", c.rms_max_m);
}

fn within(gpu: f64, cpu: f64, relative: f64, absolute: f64) -> bool {
    (gpu - cpu).abs() <= relative * cpu.abs() + absolute
}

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

#[test]
fn t01_t02_finite_and_roots_pinned_on_gpu() {
    let gpu = gpu();
    let scene = SceneId::Shake;
    let (mut r, mut g) = pair(&gpu, scene, 96, SimParams::default(), MOTION_START_S - 0.1);
    let rest = g.strands().rest_positions_head_m().to_vec();
    let vps = g.strands().vertices_per_strand();
    let mut worst_root = 0.0_f64;
    let mut finite = true;
    for _ in 0..60 {
        r.time_s += FRAME_S;
        let pose = scene.head_pose(r.time_s);
        gpu_frame(&gpu, &mut g, FRAME_S, pose);
        let p = g.download_positions().unwrap();
        let q = g.download_previous_positions().unwrap();
        finite &= p.iter().chain(&q).all(|v| v.iter().all(|c| c.is_finite()));
        let p = xyz_m(&p);
        for s in 0..g.strands().strand_count() {
            let target = pose.transform_point(rest[s * vps]);
            worst_root = worst_root.max((p[s * vps] - target).length());
        }
    }
    println!("GPU B2 shake 60 frames: finite {finite}, max root error {worst_root:.3e} m (limit 1e-6)");
    assert!(finite);
    assert!(worst_root <= 1e-6);
}

#[test]
fn t14_gpu_runs_are_bit_identical() {
    let gpu = gpu();
    let run = || {
        let (mut r, mut g) = pair(&gpu, SceneId::Wind, 96, SimParams::default(), 0.0);
        for _ in 0..60 {
            r.time_s += FRAME_S;
            gpu_frame(&gpu, &mut g, FRAME_S, SceneId::Wind.head_pose(r.time_s));
        }
        (
            g.download_positions().unwrap(),
            g.download_previous_positions().unwrap(),
        )
    };
    let a = run();
    let b = run();
    let bits = |v: &[[f32; 4]]| v.iter().flatten().map(|x| x.to_bits()).collect::<Vec<u32>>();
    let same = bits(&a.0)
        .iter()
        .zip(bits(&b.0))
        .filter(|(x, y)| **x == *y)
        .count();
    println!(
        "GPU determinism: {same}/{} position words bit-identical",
        a.0.len() * 4
    );
    assert_eq!(bits(&a.0), bits(&b.0));
    assert_eq!(bits(&a.1), bits(&b.1));
}

fn peak_speed_mps(sim: &SimGpu) -> f64 {
    let p = xyz_m(&sim.download_positions().unwrap());
    let q = xyz_m(&sim.download_previous_positions().unwrap());
    let inv_h = 1.0 / sim.clock().last_step_s();
    p.iter()
        .zip(&q)
        .map(|(x, y)| (*x - *y).length() * inv_h)
        .fold(0.0, f64::max)
}

#[test]
fn t06_teleport_on_gpu() {
    let gpu = gpu();
    let (_, mut g) = pair(&gpu, SceneId::Settle, 128, SimParams::default(), 0.0);
    for _ in 0..30 {
        gpu_frame(&gpu, &mut g, FRAME_S, HeadPose::IDENTITY);
    }
    let speed_before = peak_speed_mps(&g);
    let far = HeadPose::new(DQuat::from_rotation_y(0.5), DVec3::new(100.0, 0.0, 0.0));
    let plan = gpu_frame(&gpu, &mut g, FRAME_S, far);
    let p = xyz_m(&g.download_positions().unwrap());
    let strain_max = segment_strains(g.strands(), &p).into_iter().fold(0.0, f64::max);
    let speed_after = peak_speed_mps(&g);
    let vps = g.strands().vertices_per_strand();
    let root_error = (0..g.strands().strand_count())
        .map(|s| (p[s * vps] - far.transform_point(g.strands().rest_positions_head_m()[s * vps])).length())
        .fold(0.0, f64::max);
    // At 100 m an f32 is good to half an ulp, 3.8e-6 m per axis; the root is one rounded matrix
    // product away from the rounded translation, so allow a few ulps.
    let root_limit = 4.0 * f64::from(f32::EPSILON) * 100.0;
    println!(
        "GPU teleport 100 m: detected {}, {} steps, next-frame strain max {:.5}, peak speed {:.3} m/s (before {:.3}), root error {:.2e} m (f32 limit {:.2e})",
        plan.teleported,
        plan.steps.len(),
        strain_max,
        speed_after,
        speed_before,
        root_error,
        root_limit
    );
    assert!(plan.teleported);
    assert!(p.iter().all(|v| v.is_finite()));
    assert!(strain_max <= 0.02);
    assert!(speed_after <= 1.25 * speed_before + 0.05);
    assert!(root_error <= root_limit);

    // The explicit reset: the rest shape at the pose (each coordinate the f32 rounding of the f64
    // transform) with zero velocity.
    g.reset(far).unwrap();
    let p = g.download_positions().unwrap();
    let q = g.download_previous_positions().unwrap();
    let mut worst = 0.0_f64;
    for (i, r) in g.strands().rest_positions_head_m().iter().enumerate() {
        let w = far.transform_point(*r);
        let expect = [w.x as f32, w.y as f32, w.z as f32];
        worst = worst.max((0..3).map(|k| (p[i][k] - expect[k]).abs()).fold(0.0, f32::max) as f64);
        assert_eq!(p[i][..3], q[i][..3], "reset leaves a velocity at vertex {i}");
    }
    println!("GPU reset at 100 m: largest coordinate difference from the rounded rest {worst:e} m");
    assert_eq!(worst, 0.0);
}

#[test]
fn zero_dt_records_nothing_and_keeps_state() {
    let gpu = gpu();
    let (_, mut g) = pair(&gpu, SceneId::Settle, 64, SimParams::default(), 0.0);
    gpu_frame(&gpu, &mut g, FRAME_S, HeadPose::IDENTITY);
    let before = g.download_positions().unwrap();
    let plan = gpu_frame(&gpu, &mut g, 0.0, HeadPose::new(DQuat::IDENTITY, DVec3::X));
    let after = g.download_positions().unwrap();
    println!("dt = 0: {} steps planned", plan.steps.len());
    assert!(plan.steps.is_empty());
    assert_eq!(before, after);
}

#[test]
fn two_frames_in_one_command_buffer_match_two_submissions() {
    // The step-buffer ring holds two frames: both recorded before either runs must each read
    // their own steps, and the leading barrier orders the second frame after the first.
    let gpu = gpu();
    // The dash moves the head 35 mm and then 180 mm more in these two frames: distinct steps.
    let scene = SceneId::Dash;
    let start = MOTION_START_S;
    let poses = [
        scene.head_pose(start + FRAME_S),
        scene.head_pose(start + 2.0 * FRAME_S),
    ];
    let (_, mut a) = pair(&gpu, scene, 64, SimParams::default(), start);
    for pose in poses {
        gpu_frame(&gpu, &mut a, FRAME_S, pose);
    }
    let (_, mut b) = pair(&gpu, scene, 64, SimParams::default(), start);
    let mut solo = SoloSim::default();
    gpu.submit_and_wait(|cmd| {
        for pose in poses {
            solo.record(&gpu, cmd, &mut b, FRAME_S, pose).unwrap();
        }
        Ok(())
    })
    .unwrap();
    let (pa, pb) = (a.download_positions().unwrap(), b.download_positions().unwrap());
    let differing = pa.iter().zip(&pb).filter(|(x, y)| x != y).count();
    println!(
        "two frames in one submission vs two submissions: {differing}/{} vertices differ",
        pa.len()
    );
    assert_eq!(pa, pb);
}

/// Every strand of the synthetic cap with its first two vertices pinned (as TressFX files pin
/// them).
fn pinned_cap(strands: usize) -> (hair_sim::StrandSet, SyntheticGuides) {
    let guides = SyntheticGuides::with_strands(strands);
    let set = guides.strand_set();
    let vps = set.vertices_per_strand();
    let masses: Vec<f64> = (0..set.vertex_count())
        .map(|i| if i % vps <= 1 { 0.0 } else { 1.0 })
        .collect();
    (set.with_inverse_masses(&masses).unwrap(), guides)
}

#[test]
fn pinned_vertices_follow_the_reference_on_gpu() {
    for solver in [SolverKind::FollowTheLeader, SolverKind::GaussSeidel] {
        let (strands, guides) = pinned_cap(256);
        let params = SimParams {
            solver,
            iterations: 4,
            ..SimParams::default()
        };
        let r = SceneRunner::with_strands(SceneId::Shake, params, strands, guides.colliders()).unwrap();
        assert_smooth(&compare_runner(r, "pinned cap", 60));
    }
}

/// A TressFX groom whose files pin vertex 1 of every strand (written here from the project's
/// groom, loaded back on the project's head): under gravity those vertices stay at their rest
/// positions while the free ones fall.
#[test]
fn a_tfx_files_vertex_1_pins_hold_under_gravity() {
    use hair_geom::formats::tfx::TfxGroom;
    use hair_geom::groom_scene::{build_scene_geometry, GroomSource, GuideSource};
    use hair_geom::scene::{default_assets_dir, default_scene_geometry, SceneParams};
    let assets = default_assets_dir();
    let own = default_scene_geometry(&assets, &SceneParams::default()).unwrap();
    let mut tfx = TfxGroom::from_guides(&own.guides);
    let n = tfx.vertices_per_strand;
    for (i, w) in tfx.inverse_mass.iter_mut().enumerate() {
        *w = if i % n <= 1 { 0.0 } else { 1.0 };
    }
    let path = std::env::temp_dir().join(format!("nalu-pins-{}.tfx", std::process::id()));
    tfx.write(&path).unwrap();
    let source = GroomSource {
        guides: GuideSource::Tfx(path.clone()),
        head_obj: Some(assets.join("head.obj")),
        ..Default::default()
    };
    let geometry = build_scene_geometry(&source, &SceneParams::default()).unwrap();
    std::fs::remove_file(&path).ok();
    let strands = geometry.sim_strands().unwrap();
    assert!(
        (0..strands.strand_count()).all(|s| strands.is_pinned(s * n + 1) && !strands.is_pinned(s * n + 2))
    );

    let ctx = gpu();
    let mut sim = SimGpu::new(
        &ctx,
        &strands,
        &SimParams::default(),
        &geometry.colliders,
        HeadPose::IDENTITY,
    )
    .unwrap();
    for _ in 0..30 {
        gpu_frame(&ctx, &mut sim, FRAME_S, HeadPose::IDENTITY);
    }
    let pos = xyz_m(&sim.download_positions().unwrap());
    let rest = strands.rest_positions_head_m();
    let (mut pinned_max, mut free_max) = (0.0f64, 0.0f64);
    for s in 0..strands.strand_count() {
        pinned_max = pinned_max.max(pos[s * n + 1].distance(rest[s * n + 1]));
        free_max = free_max.max(pos[s * n + n - 1].distance(rest[s * n + n - 1]));
    }
    println!(
        "after 0.5 s of gravity: pinned vertex 1 moved at most {pinned_max:e} m, the tips {free_max:e} m"
    );
    // Pinned: exactly the rest position (f32 rounding of the identity pose); the tips fall.
    assert!(pinned_max <= 1e-6, "{pinned_max}");
    assert!(free_max >= 1e-3, "{free_max}");
}

/// The broadphase only prunes: on the own head (16 ellipsoids) and on the synthetic cap with 62
/// bumps on its scalp (64 spheres), nodding for 40 frames with and without it, the GPU states are bit-identical.
#[test]
fn the_collider_broadphase_changes_nothing() {
    let ctx = gpu();
    let h = sim_head_common::head();
    let run = |strands: &hair_sim::StrandSet, colliders: &[hair_sim::EllipsoidCollider], broadphase: bool| {
        // No shape force: the hair falls onto the colliders and rests there.
        let params = SimParams {
            shape_stiffness_root_per_s2: 0.0,
            shape_stiffness_tip_per_s2: 0.0,
            ..SimParams::default()
        };
        let mut sim = SimGpu::new(&ctx, strands, &params, colliders, HeadPose::IDENTITY).unwrap();
        sim.set_broadphase(broadphase);
        let mut contacts = 0;
        for f in 0..40 {
            let pose = SceneId::Nod.head_pose(f as f64 * FRAME_S);
            gpu_frame(&ctx, &mut sim, FRAME_S, pose);
            if f == 39 {
                let pos = xyz_m(&sim.download_positions().unwrap());
                let n = strands.vertices_per_strand();
                contacts = pos
                    .iter()
                    .enumerate()
                    .filter(|(i, p)| {
                        i % n != 0
                            && union_signed_distance_m(colliders, pose.inverse().transform_point(**p)) < 0.006
                    })
                    .count();
            }
        }
        (sim.download_positions().unwrap(), contacts)
    };
    // The cap's two spheres and 62 bumps on its scalp.
    let cap = SyntheticGuides::with_strands(256);
    let crowd: Vec<hair_sim::EllipsoidCollider> =
        cap.colliders_with_bumps(62).into_iter().map(Into::into).collect();
    for (label, strands, colliders) in [
        ("own head", &h.strands, h.colliders.clone()),
        ("cap with 64 spheres", &cap.strand_set(), crowd),
    ] {
        let (with, contacts) = run(strands, &colliders, true);
        let (without, _) = run(strands, &colliders, false);
        println!(
            "{label}: {} colliders, {contacts} non-root vertices within 6 mm of them at the end",
            colliders.len()
        );
        assert!(contacts > 20, "{label}: the test needs contacts ({contacts})");
        assert!(with == without, "{label}: the broadphase changed the result");
    }
}

/// The vertex-lane layout (several invocations per strand) does on every vertex what the
/// per-strand layout does: on the own head nodding for 30 frames, with every third strand's
/// vertex 1 pinned, for each solver, and on 32-vertex strands of the cap (two strands a
/// workgroup), the two layouts' states agree to f32 rounding.
#[test]
fn the_vertex_lane_layout_matches_the_per_strand_layout() {
    use hair_sim::SimLayout;
    let ctx = gpu();
    let h = sim_head_common::head();
    let n = h.strands.vertices_per_strand();
    let masses: Vec<f64> = (0..h.strands.vertex_count())
        .map(|i| {
            if i % n == 1 && (i / n).is_multiple_of(3) {
                0.0
            } else {
                1.0
            }
        })
        .collect();
    let pinned = h.strands.clone().with_inverse_masses(&masses).unwrap();
    let cap = SyntheticGuides {
        vertices_per_strand: 32,
        segment_length_m: 0.01,
        ..SyntheticGuides::with_strands(100)
    };
    let cap_colliders: Vec<hair_sim::EllipsoidCollider> =
        cap.colliders().into_iter().map(Into::into).collect();
    let run = |strands: &hair_sim::StrandSet,
               colliders: &[hair_sim::EllipsoidCollider],
               solver: SolverKind,
               layout: SimLayout| {
        let params = SimParams {
            solver,
            ..SimParams::default()
        };
        let mut sim = SimGpu::new(&ctx, strands, &params, colliders, HeadPose::IDENTITY).unwrap();
        sim.set_layout(layout).unwrap();
        for f in 0..30 {
            gpu_frame(
                &ctx,
                &mut sim,
                FRAME_S,
                SceneId::Nod.head_pose(f as f64 * FRAME_S),
            );
        }
        (xyz_m(&sim.download_positions().unwrap()), sim.group_count())
    };
    let cases = [
        (
            "own head, pins, FTL",
            &pinned,
            &h.colliders,
            SolverKind::FollowTheLeader,
        ),
        (
            "own head, pins, Gauss-Seidel",
            &pinned,
            &h.colliders,
            SolverKind::GaussSeidel,
        ),
        ("own head, pins, XPBD", &pinned, &h.colliders, SolverKind::Xpbd),
        (
            "cap x 32 vertices, FTL",
            &cap.strand_set(),
            &cap_colliders,
            SolverKind::FollowTheLeader,
        ),
    ];
    for (label, strands, colliders, solver) in cases {
        let (per_strand, g1) = run(strands, colliders, solver, SimLayout::PerStrand);
        let (lanes, g2) = run(strands, colliders, solver, SimLayout::VertexLanes);
        let moved = per_strand
            .iter()
            .zip(strands.rest_positions_head_m())
            .map(|(p, r)| p.distance(*r))
            .fold(0.0f64, f64::max);
        let worst = per_strand
            .iter()
            .zip(&lanes)
            .map(|(a, b)| a.distance(*b))
            .fold(0.0f64, f64::max);
        let same = per_strand.iter().zip(&lanes).filter(|(a, b)| a == b).count();
        println!(
            "{label}: {g1} vs {g2} workgroups; {same}/{} vertices bit-identical, worst {worst:.2e} m (hair moved up to {moved:.3} m)",
            per_strand.len()
        );
        assert!(moved > 1e-3, "{label}: the hair must move");
        assert!(worst <= 1e-6, "{label}: layouts differ by {worst} m");
    }
}
