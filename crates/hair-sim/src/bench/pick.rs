//! Which solver configuration a GPU sweep ([`super::gpu_sweep`]) picks: the SPEC bars each
//! scene must meet, the motion error it may have against the converged run, and the fastest
//! configuration that passes, preferring those on every scene's Pareto front.

use super::{GpuSweepRow, SweepRow};
use crate::scenes::SceneId;
use crate::SolverKind;

/// SPEC T4 (shake): mean, p99 and max strain bars.
pub const T4_STRAIN: (f64, f64, f64) = (0.015, 0.05, 0.15);
/// SPEC T5 (dash): max strain and penetration during the motion.
pub const T5_DURING: (f64, f64) = (0.30, 0.010);

/// Solver, iterations (1 for DFTL, which ignores them) and substeps: a configuration across scenes.
pub fn config_key(r: &SweepRow) -> (SolverKind, u32, u32) {
    let it = if r.solver == SolverKind::FollowTheLeader {
        1
    } else {
        r.iterations
    };
    (r.solver, it, r.substeps)
}

/// The distinct items in first-seen order.
pub fn distinct<T: PartialEq>(items: impl Iterator<Item = T>) -> Vec<T> {
    let mut out = Vec::new();
    for x in items {
        if !out.contains(&x) {
            out.push(x);
        }
    }
    out
}

/// Whether a row meets the SPEC bar of its scene (T4 for shake, T5's "during" for dash).
pub fn meets_spec(r: &SweepRow) -> bool {
    match r.scene {
        SceneId::Shake => {
            r.strain_mean <= T4_STRAIN.0 && r.strain_p99 <= T4_STRAIN.1 && r.strain_max <= T4_STRAIN.2
        }
        SceneId::Dash => r.strain_max <= T5_DURING.0 && r.penetration_max_m <= T5_DURING.1,
        _ => true,
    }
}

/// How much motion error (against the converged run) the pick accepts: at most this times the
/// least motion error of the sweep, scene by scene.
pub const MOTION_TOLERANCE: f64 = 2.0;

/// The configuration the GPU front picks: among configurations meeting every scene's SPEC bar
/// and, in every scene, within [`MOTION_TOLERANCE`] of the sweep's least motion error, the one
/// with the least summed GPU ms per frame over the scenes, preferring those on the GPU front of
/// every scene, then of some scene. Returns the key, its summed ms and the rule used.
pub fn front_pick(rows: &[GpuSweepRow]) -> Option<((SolverKind, u32, u32), f64, &'static str)> {
    let keys = distinct(rows.iter().map(|r| config_key(&r.cpu)));
    let scenes = distinct(rows.iter().map(|r| r.cpu.scene));
    let per_key = |k| rows.iter().filter(move |r| config_key(&r.cpu) == k);
    let best_motion = |scene: SceneId| {
        rows.iter()
            .filter(|r| r.cpu.scene == scene && r.cpu.motion_rms_m.is_finite())
            .map(|r| r.cpu.motion_rms_m)
            .fold(f64::INFINITY, f64::min)
    };
    // A row without a motion error (NaN) is not held to the tolerance.
    let accurate = |r: &GpuSweepRow| {
        !r.cpu.motion_rms_m.is_finite() || r.cpu.motion_rms_m <= MOTION_TOLERANCE * best_motion(r.cpu.scene)
    };
    let candidates: Vec<_> = keys
        .iter()
        .copied()
        .filter(|&k| {
            per_key(k).count() == scenes.len() && per_key(k).all(|r| meets_spec(&r.cpu) && accurate(r))
        })
        .map(|k| {
            let ms: f64 = per_key(k).map(|r| r.gpu_ms_per_frame).sum();
            let all_front = per_key(k).all(|r| r.pareto_gpu);
            let any_front = per_key(k).any(|r| r.pareto_gpu);
            (k, ms, all_front, any_front)
        })
        .collect();
    let fastest = |f: &dyn Fn(&(_, f64, bool, bool)) -> bool| {
        candidates
            .iter()
            .filter(|c| f(c))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|c| (c.0, c.1))
    };
    fastest(&|c| c.2)
        .map(|(k, ms)| (k, ms, "on the front of every scene"))
        .or_else(|| fastest(&|c| c.3).map(|(k, ms)| (k, ms, "on the front of some scene")))
        .or_else(|| fastest(&|_| true).map(|(k, ms)| (k, ms, "on no front; fastest meeting the bars")))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(scene: SceneId, max: f64, mean: f64, p99: f64, pen_m: f64) -> SweepRow {
        SweepRow {
            scene,
            solver: SolverKind::GaussSeidel,
            iterations: 1,
            substeps: 1,
            head_motion_transfer: 0.0,
            cpu_ms_per_frame: 1.0,
            strain_max: max,
            strain_mean: mean,
            strain_p99: p99,
            penetration_max_m: pen_m,
            inside_fraction: 0.0,
            motion_rms_m: 0.0,
            motion_max_m: 0.0,
            pareto: false,
        }
    }

    #[test]
    fn spec_bars_by_hand() {
        assert!(meets_spec(&row(SceneId::Shake, 0.15, 0.015, 0.05, 1.0)));
        assert!(!meets_spec(&row(SceneId::Shake, 0.16, 0.01, 0.01, 0.0)));
        assert!(!meets_spec(&row(SceneId::Shake, 0.1, 0.016, 0.01, 0.0)));
        assert!(meets_spec(&row(SceneId::Dash, 0.3, 0.2, 0.3, 0.01)));
        assert!(!meets_spec(&row(SceneId::Dash, 0.31, 0.0, 0.0, 0.0)));
        assert!(!meets_spec(&row(SceneId::Dash, 0.1, 0.0, 0.0, 0.011)));
    }

    #[test]
    fn the_pick_prefers_a_config_on_every_front() {
        let g = |scene, it, ms, front, max| GpuSweepRow {
            cpu: SweepRow {
                iterations: it,
                ..row(scene, max, 0.001, 0.001, 0.0)
            },
            gpu_ms_per_frame: ms,
            gpu_ms_median: ms,
            gpu_ms_max: ms,
            gpu_cpu_rms_m: 0.0,
            pareto_gpu: front,
        };
        let rows = [
            // 1 iteration: fastest, on the shake front only.
            g(SceneId::Shake, 1, 1.0, true, 0.1),
            g(SceneId::Dash, 1, 1.0, false, 0.2),
            // 2 iterations: on both fronts.
            g(SceneId::Shake, 2, 2.0, true, 0.05),
            g(SceneId::Dash, 2, 2.0, true, 0.1),
            // 4 iterations: on both fronts but the dash misses T5.
            g(SceneId::Shake, 4, 0.5, true, 0.01),
            g(SceneId::Dash, 4, 0.5, true, 0.5),
        ];
        let (k, ms, _) = front_pick(&rows).unwrap();
        assert_eq!((k.1, ms), (2, 4.0));
    }

    #[test]
    fn the_pick_skips_configs_far_from_the_converged_motion() {
        let g = |scene, it, ms, motion_mm: f64| GpuSweepRow {
            cpu: SweepRow {
                iterations: it,
                motion_rms_m: motion_mm * 1e-3,
                ..row(scene, 0.01, 0.001, 0.001, 0.0)
            },
            gpu_ms_per_frame: ms,
            gpu_ms_median: ms,
            gpu_ms_max: ms,
            gpu_cpu_rms_m: 0.0,
            pareto_gpu: true,
        };
        let rows = [
            // Fastest, but 5 mm from the converged motion where the best is 1 mm.
            g(SceneId::Shake, 1, 1.0, 5.0),
            g(SceneId::Dash, 1, 1.0, 10.0),
            // Within 2x in both scenes.
            g(SceneId::Shake, 2, 3.0, 1.9),
            g(SceneId::Dash, 2, 3.0, 10.0),
            // The most accurate, and slowest.
            g(SceneId::Shake, 4, 9.0, 1.0),
            g(SceneId::Dash, 4, 9.0, 9.0),
        ];
        let (k, ms, _) = front_pick(&rows).unwrap();
        assert_eq!((k.1, ms), (2, 6.0));
    }
}
