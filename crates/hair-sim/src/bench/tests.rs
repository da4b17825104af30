//! Tests of `bench`.

use super::*;

fn row(ms: f64, max: f64, mean: f64) -> SweepRow {
    SweepRow {
        scene: SceneId::Shake,
        solver: crate::SolverKind::GaussSeidel,
        iterations: 1,
        substeps: 1,
        head_motion_transfer: 0.0,
        cpu_ms_per_frame: ms,
        strain_max: max,
        strain_mean: mean,
        strain_p99: 0.0,
        penetration_max_m: 0.0,
        inside_fraction: 0.0,
        motion_rms_m: f64::NAN,
        motion_max_m: f64::NAN,
        pareto: false,
    }
}

#[test]
fn default_sweep_has_88_configurations() {
    // 2 scenes x (Gauss-Seidel and XPBD: 4 substeps x 5 iteration counts + DFTL: 4 substeps).
    let c = configurations(&SweepConfig::default());
    assert_eq!(c.len(), 2 * (2 * 4 * 5 + 4));
    assert!(c
        .iter()
        .filter(|(_, p)| p.solver == crate::SolverKind::FollowTheLeader)
        .all(|(_, p)| p.iterations == 1));
}

#[test]
fn trajectory_error_by_hand() {
    let a: Trajectory = vec![vec![DVec3::ZERO, DVec3::X], vec![DVec3::Y, DVec3::Z]];
    let b: Trajectory = vec![
        vec![DVec3::new(0.0, 0.0, 2.0), DVec3::X],
        vec![DVec3::Y, DVec3::Z],
    ];
    // One of four distances is 2: RMS sqrt(4 / 4) = 1, max 2.
    assert_eq!(trajectory_error(&a, &b), (1.0, 2.0));
    assert!(trajectory_error(&Vec::new(), &Vec::new()).0.is_nan());
}

#[test]
fn pareto_marks_by_hand() {
    let mut rows = vec![
        row(1.0, 0.10, 0.01), // fast: front
        row(2.0, 0.05, 0.01), // better max: front
        row(2.0, 0.06, 0.02), // dominated by the second
        row(3.0, 0.05, 0.01), // dominated by the second (slower, same strain)
    ];
    mark_pareto(&mut rows);
    let marks: Vec<bool> = rows.iter().map(|r| r.pareto).collect();
    assert_eq!(marks, vec![true, true, false, false]);
}
