//! SPEC section 4 stress tests T1..T15 on the f64 reference (T12's hour-long run is
//! `hair_sim::bench::long_run`; a 60 s version runs here).

use glam::{DQuat, DVec3};
use hair_sim::metrics::{max_second_difference, measure, rms_distance, FrameSample, WindowStats};
use hair_sim::scenes::{SceneId, SceneRunner, MOTION_START_S};
use hair_sim::{HeadPose, SimParams, Simulator64, StrandSet, SyntheticGuides, TimePolicy};

const FRAME_S: f64 = 1.0 / 60.0;

fn runner(scene: SceneId, strands: usize, params: SimParams) -> SceneRunner {
    SceneRunner::new(scene, params, &SyntheticGuides::with_strands(strands)).unwrap()
}

fn run(scene: SceneId, strands: usize, until_s: f64) -> Vec<FrameSample> {
    runner(scene, strands, SimParams::default())
        .run_until(until_s, FRAME_S)
        .unwrap()
}

fn all_finite(samples: &[FrameSample]) -> bool {
    samples.iter().all(|s| s.finite)
}

fn print_window(label: &str, w: &WindowStats) {
    println!(
        "{label}: strain max {:.4} mean {:.4} p99 {:.4}; penetration max {:.3} mm, inside {:.5}; peak speed {:.2} m/s; roots {:.2e} m ({} frames)",
        w.strain_max,
        w.strain_mean,
        w.strain_p99_max,
        w.penetration_max_m * 1e3,
        w.inside_fraction,
        w.peak_speed_mps,
        w.root_error_max_m,
        w.frames
    );
}

#[test]
fn t01_every_scene_stays_finite() {
    for scene in SceneId::ALL {
        let s = run(scene, 96, 5.0);
        let w = WindowStats::over(&s, 0.0, 5.0);
        print_window(scene.name(), &w);
        assert!(w.finite, "{} produced a non-finite state", scene.name());
    }
}

#[test]
fn t02_roots_stay_pinned() {
    for scene in [SceneId::Shake, SceneId::Nod, SceneId::Dash, SceneId::Spin] {
        let s = run(scene, 96, 4.0);
        let w = WindowStats::over(&s, 0.0, 4.0);
        println!("{}: max root error {:.3e} m", scene.name(), w.root_error_max_m);
        assert!(w.root_error_max_m <= 1e-6);
    }
}

#[test]
fn t03_rest_inextensibility() {
    let s = run(SceneId::Settle, 762, 2.0);
    let last = s.last().unwrap();
    println!(
        "B0 at 2 s: strain max {:.4} mean {:.4} (pass: max <= 0.02, mean <= 0.01; goal max 0.01)",
        last.strain_max, last.strain_mean
    );
    assert!(all_finite(&s));
    assert!(last.strain_max <= 0.02);
    assert!(last.strain_mean <= 0.01);
}

#[test]
fn t04_motion_inextensibility() {
    for scene in [SceneId::Shake, SceneId::Nod, SceneId::Wind] {
        let s = run(scene, 762, 4.5);
        let w = WindowStats::over(&s, MOTION_START_S, 4.5);
        print_window(scene.name(), &w);
        assert!(w.finite);
        assert!(w.strain_mean <= 0.015, "{} mean", scene.name());
        assert!(w.strain_p99_max <= 0.05, "{} p99", scene.name());
        assert!(w.strain_max <= 0.15, "{} max", scene.name());
    }
}

#[test]
fn t05_extreme_acceleration() {
    for scene in [SceneId::Dash, SceneId::Spin] {
        let s = run(scene, 762, MOTION_START_S + 2.0);
        let (a, b) = scene.motion_span_s();
        let during = WindowStats::over(&s, a, b + 1.0);
        let after = WindowStats::over(&s, b + 1.0, MOTION_START_S + 2.0);
        let pen_after = WindowStats::over(&s, b + 0.5, MOTION_START_S + 2.0);
        print_window(&format!("{} during (+1 s)", scene.name()), &during);
        print_window(&format!("{} from 1 s after", scene.name()), &after);
        println!(
            "{} penetration from 0.5 s after: {:.3} mm",
            scene.name(),
            pen_after.penetration_max_m * 1e3
        );
        assert!(during.finite && after.finite);
        assert!(during.strain_max <= 0.30);
        assert!(after.strain_max <= 0.10);
        assert!(during.penetration_max_m <= 0.010);
        assert!(pen_after.penetration_max_m <= 0.002);
    }
}

#[test]
fn t06_teleport() {
    let mut r = runner(SceneId::Settle, 128, SimParams::default());
    let before = r.run_until(2.0, FRAME_S).unwrap();
    let speed_before = before.last().unwrap().peak_speed_mps;
    let far = HeadPose::new(DQuat::from_rotation_y(0.5), DVec3::new(100.0, 0.0, 0.0));
    let report = r.sim.advance(FRAME_S, far).unwrap();
    let after = measure(&r.sim, 2.0 + FRAME_S);
    println!(
        "teleport 100 m: detected {}, next-frame strain max {:.4}, peak speed {:.3} m/s (before {:.3})",
        report.teleported, after.strain_max, after.peak_speed_mps, speed_before
    );
    assert!(report.teleported);
    assert!(after.finite);
    assert!(after.strain_max <= 0.02);
    assert!(after.peak_speed_mps <= 1.25 * speed_before + 0.05);
    assert!(after.root_error_max_m <= 1e-6);

    // The explicit reset API: rest shape, zero velocity, at the new pose.
    r.sim.reset(far).unwrap();
    let reset = measure(&r.sim, 0.0);
    println!(
        "reset: strain max {:.2e}, speed {:.2e}",
        reset.strain_max, reset.peak_speed_mps
    );
    assert!(reset.strain_max <= 1e-9 && reset.peak_speed_mps <= 1e-9);
}

#[test]
fn t07_frame_hitch() {
    // dt = 0 is an exact no-op.
    let mut r = runner(SceneId::Shake, 96, SimParams::default());
    r.run_until(2.5, FRAME_S).unwrap();
    let before = (r.sim.positions().to_vec(), r.sim.previous_positions().to_vec());
    r.sim
        .advance(0.0, HeadPose::new(DQuat::IDENTITY, DVec3::X))
        .unwrap();
    assert_eq!(before.0, r.sim.positions());
    assert_eq!(before.1, r.sim.previous_positions());

    for hitch in [0.25, 1.0] {
        let mut r = runner(SceneId::Shake, 96, SimParams::default());
        let mut s = r.run_until(3.0, FRAME_S).unwrap();
        s.push(r.frame(hitch).unwrap());
        let t = r.time_s;
        s.extend(r.run_until(t + 1.5, FRAME_S).unwrap());
        let w = WindowStats::over(&s, t + 0.5, t + 1.5);
        print_window(&format!("hitch {hitch} s, from 0.5 s after"), &w);
        let all = WindowStats::over(&s, 0.0, t + 1.5);
        println!(
            "hitch {hitch} s: worst strain any frame {:.4} (dt clamp {} s)",
            all.strain_max,
            SimParams::default().max_frame_dt_s
        );
        assert!(all.finite);
        assert!(w.strain_mean <= 0.015 && w.strain_p99_max <= 0.05 && w.strain_max <= 0.15);
    }
}

fn jitter_run(policy: TimePolicy, alternate: bool) -> WindowStats {
    let params = SimParams {
        time_policy: policy,
        ..SimParams::default()
    };
    let mut r = runner(SceneId::Shake, 96, params);
    let mut s = Vec::new();
    let mut k = 0;
    while r.time_s < 10.0 {
        let dt = if alternate {
            if k % 2 == 0 {
                1.0 / 30.0
            } else {
                1.0 / 144.0
            }
        } else {
            FRAME_S
        };
        k += 1;
        s.push(r.frame(dt).unwrap());
    }
    WindowStats::over(&s, MOTION_START_S, 10.0)
}

#[test]
fn t08_pacing_jitter() {
    for policy in [
        TimePolicy::FixedAccumulator,
        TimePolicy::VariableTimeCorrected,
        TimePolicy::VariableNaive,
    ] {
        let steady = jitter_run(policy, false);
        let jitter = jitter_run(policy, true);
        println!(
            "{policy:?}: strain max {:.4} vs {:.4} (x{:.3}), peak speed {:.3} vs {:.3} m/s (x{:.3})",
            jitter.strain_max,
            steady.strain_max,
            jitter.strain_max / steady.strain_max,
            jitter.peak_speed_mps,
            steady.peak_speed_mps,
            jitter.peak_speed_mps / steady.peak_speed_mps
        );
        if policy == TimePolicy::FixedAccumulator {
            assert!(jitter.finite);
            assert!(jitter.strain_max <= 1.25 * steady.strain_max);
            assert!(jitter.peak_speed_mps <= 1.25 * steady.peak_speed_mps);
        }
    }
}

fn tip_height(policy: TimePolicy, hz: f64) -> f64 {
    let params = SimParams {
        time_policy: policy,
        ..SimParams::default()
    };
    let mut r = runner(SceneId::Settle, 96, params);
    r.run_until(4.0, 1.0 / hz).unwrap();
    let vps = r.sim.strands().vertices_per_strand();
    let tips: Vec<f64> = r
        .sim
        .positions()
        .iter()
        .skip(vps - 1)
        .step_by(vps)
        .map(|p| p.y)
        .collect();
    tips.iter().sum::<f64>() / tips.len() as f64
}

#[test]
fn t09_frame_rate_invariance() {
    for policy in [TimePolicy::FixedAccumulator, TimePolicy::VariableTimeCorrected] {
        let h: Vec<f64> = [30.0, 60.0, 120.0, 240.0]
            .iter()
            .map(|&hz| tip_height(policy, hz))
            .collect();
        let max = h.iter().cloned().fold(f64::MIN, f64::max);
        let min = h.iter().cloned().fold(f64::MAX, f64::min);
        let mean = h.iter().sum::<f64>() / 4.0;
        let spread = (max - min) / mean.abs();
        println!("{policy:?}: mean tip height at 30/60/120/240 Hz {h:?} m, spread {spread:.4}");
        if policy == TimePolicy::FixedAccumulator {
            assert!(spread <= 0.10);
        }
    }
}

#[test]
fn t10_no_rest_jitter() {
    let mut r = runner(SceneId::Settle, 96, SimParams::default());
    r.run_until(10.0 - 3.0 * FRAME_S, FRAME_S).unwrap();
    let mut frames = vec![r.sim.positions().to_vec()];
    for _ in 0..3 {
        r.frame(FRAME_S).unwrap();
        frames.push(r.sim.positions().to_vec());
    }
    let d2a = max_second_difference(&frames[0], &frames[1], &frames[2]);
    let d2b = max_second_difference(&frames[1], &frames[2], &frames[3]);
    // Period 2 shows as x(t) == x(t-2) != x(t-1); compare the two-frame and one-frame moves.
    let one = rms_distance(&frames[3], &frames[2]);
    let two = rms_distance(&frames[3], &frames[1]);
    println!(
        "after 10 s: max second difference {d2a:.3e} / {d2b:.3e} m; rms one-frame move {one:.3e}, two-frame move {two:.3e} m"
    );
    assert!(d2a <= 1e-5 && d2b <= 1e-5);
    assert!(!(one > 1e-7 && two < 0.5 * one), "period-2 oscillation");
}

#[test]
fn t11_energy_never_rises() {
    // Every damping off (the velocity damping and the shape damping); the energy counts the
    // shape and bending potentials (FrameSample::shape_potential_j).
    let params = SimParams {
        damping_per_s: 0.0,
        shape_damping_per_s: 0.0,
        ..SimParams::default()
    };
    let s = runner(SceneId::Settle, 96, params)
        .run_until(5.0, FRAME_S)
        .unwrap();
    let e0 = {
        let r = runner(SceneId::Settle, 96, params);
        measure(&r.sim, 0.0).total_energy_j()
    };
    let e_end = s.last().unwrap().total_energy_j();
    let drop = (e0 - e_end).max(0.0);
    let worst = s.iter().map(|x| x.total_energy_j()).fold(f64::MIN, f64::max);
    println!(
        "damping 0: E start {e0:.4} J, end {e_end:.4} J, highest {worst:.4} J (limit {:.4})",
        e0 + 1e-3 * drop
    );
    assert!(worst <= e0 + 1e-3 * drop);
}

#[test]
fn t12_long_run_shortened() {
    let r = hair_sim::bench::long_run(SimParams::default(), 60.0, 64);
    println!(
        "60 s long run: finite {}, rms distance to the B0 pose after settling {:.3} mm, worst strain {:.4}",
        r.finite,
        r.settled_rms_m * 1e3,
        r.strain_max
    );
    assert!(r.finite);
    assert!(r.settled_rms_m <= 1e-3);
}

fn degenerate_positions() -> Vec<[f64; 3]> {
    let mut p = Vec::new();
    // Zero-length segment in the middle.
    let mut a = vec![[0.0, 0.1, 0.0]];
    for k in 1..7 {
        let y = 0.1 + 0.05 * (k.min(3) as f64) + 0.05 * ((k as f64 - 3.0).max(0.0));
        a.push(if k == 3 { a[2] } else { [0.0, y, 0.0] });
    }
    p.extend(a);
    // Antiparallel segments: the strand folds back on itself.
    for k in 0..7 {
        let d = [0.0, 1.0, 2.0, 1.0, 2.0, 1.0, 2.0][k] * 0.05;
        p.push([0.1 + d, 0.0, 0.0]);
    }
    // A vertex exactly at the head centre.
    for k in 0..7 {
        p.push(if k == 2 {
            [0.0; 3]
        } else {
            [0.0, 0.0, 0.1 - 0.05 * k as f64]
        });
    }
    // Root inside the collider.
    for k in 0..7 {
        p.push([0.0, 0.02 + 0.05 * k as f64, 0.03]);
    }
    p
}

#[test]
fn t13_degenerate_input_is_isolated() {
    let g = SyntheticGuides::with_strands(32);
    let normal = g.positions_head_m();
    let mut mixed = normal.clone();
    mixed.extend(degenerate_positions());
    let run_set = |pos: &[[f64; 3]]| {
        let set = StrandSet::from_positions(pos, 7).unwrap();
        let mut sim = Simulator64::new(set, SimParams::default(), g.colliders(), HeadPose::IDENTITY).unwrap();
        let mut t = 0.0;
        let mut finite = true;
        while t < 4.0 {
            t += FRAME_S;
            sim.advance(FRAME_S, SceneId::Shake.head_pose(t)).unwrap();
            finite &= measure(&sim, t).finite;
        }
        (sim.positions().to_vec(), finite)
    };
    let (a, fa) = run_set(&normal);
    let (b, fb) = run_set(&mixed);
    let same = a.iter().zip(&b).filter(|(x, y)| x == y).count();
    println!(
        "degenerate strands: finite {fa}/{fb}; {same}/{} normal vertices bit-identical",
        a.len()
    );
    for (i, p) in b[a.len()..].iter().enumerate() {
        println!("  degenerate vertex {i}: {p:?}");
    }
    assert!(fa && fb);
    assert_eq!(same, a.len());
}

#[test]
fn t14_determinism() {
    let go = || {
        let mut r = runner(SceneId::Wind, 96, SimParams::default());
        r.run_until(3.0, FRAME_S).unwrap();
        (r.sim.positions().to_vec(), r.sim.previous_positions().to_vec())
    };
    let a = go();
    let b = go();
    let same = a.0.iter().zip(&b.0).filter(|(x, y)| x == y).count();
    println!("determinism: {same}/{} positions bit-identical", a.0.len());
    assert_eq!(a, b);
}

#[test]
fn t15_collision_quality() {
    for scene in [SceneId::Drape, SceneId::Nod] {
        let s = run(scene, 762, 4.5);
        let w = WindowStats::over(&s, 0.5, 4.5);
        print_window(&format!("{} after 0.5 s", scene.name()), &w);
        assert!(w.inside_fraction <= 0.005);
        assert!(w.penetration_max_m <= 0.002);
    }
}
