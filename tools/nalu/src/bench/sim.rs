//! `nalu bench sim`: the solver sweep of [`hair_sim::bench`] (solvers x iterations x substeps on
//! shake and dash, 762-strand synthetic cap): GPU ms per 1/60 s frame against max / mean strain
//! and penetration, with the Pareto front, and which configuration the front picks against the
//! current default. `--long` adds T12 ([`long_run`]: one hour simulated).

use std::time::Instant;

use anyhow::Context as _;
use hair_sim::bench::{
    configurations, converged_of, converged_runs, long_run, mark_pareto, measure_config_gpu, GpuSweepRow,
    SweepConfig, SweepRow, CONVERGED_ITERATIONS, CONVERGED_SUBSTEPS,
};
use hair_sim::scenes::SceneId;
use hair_sim::{SimParams, SolverKind};

use super::output::{significant, Cell, Plot, Scale, ScatterPlot, Series, SeriesStyle, SweepReport, Table};
use super::BenchEnv;

/// SPEC T4 (shake): mean, p99 and max strain bars.
const T4_STRAIN: (f64, f64, f64) = (0.015, 0.05, 0.15);
/// SPEC T5 (dash): max strain and penetration during the motion.
const T5_DURING: (f64, f64) = (0.30, 0.010);
/// SPEC T12: settled RMS distance to the B0 pose after the long run, metres.
const T12_SETTLED_RMS_M: f64 = 1e-3;

/// The sweep: the library's default (the SPEC's 1..16 iterations x 1..4 substeps x every solver
/// on shake and dash), or a small one.
pub fn sweep_config(quick: bool) -> SweepConfig {
    if quick {
        SweepConfig {
            iterations: vec![1, 4],
            substeps: vec![1, 2],
            strands: 100,
            motion_s: 0.5,
            ..SweepConfig::default()
        }
    } else {
        SweepConfig::default()
    }
}

fn scene_name(s: SceneId) -> String {
    format!("{s:?}").to_lowercase()
}

/// Solver, iterations (1 for DFTL, which ignores them) and substeps: a configuration across scenes.
fn config_key(r: &SweepRow) -> (SolverKind, u32, u32) {
    let it = if r.solver == SolverKind::FollowTheLeader {
        1
    } else {
        r.iterations
    };
    (r.solver, it, r.substeps)
}

fn key_name(k: (SolverKind, u32, u32)) -> String {
    if k.0 == SolverKind::FollowTheLeader {
        format!("{} x{} substeps", k.0.name(), k.2)
    } else {
        format!("{} {} it x{} substeps", k.0.name(), k.1, k.2)
    }
}

/// The distinct items in first-seen order.
fn distinct<T: PartialEq>(items: impl Iterator<Item = T>) -> Vec<T> {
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
fn front_pick(rows: &[GpuSweepRow]) -> Option<((SolverKind, u32, u32), f64, &'static str)> {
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

/// Runs every configuration with a progress bar and marks the fronts the way
/// [`hair_sim::bench::gpu_sweep`] does (its loop, unrolled here so each configuration ticks the
/// bar): over CPU time into `cpu.pareto`, over GPU time into `pareto_gpu`.
fn run_sweep(env: &BenchEnv, config: &SweepConfig) -> anyhow::Result<Vec<GpuSweepRow>> {
    let configs = configurations(config);
    let pb = env.bar(configs.len() as u64, "sim");
    pb.set_message("converged runs (Gauss-Seidel 32 x 8) for the motion error");
    let converged = converged_runs(config);
    let mut rows = Vec::with_capacity(configs.len());
    for (scene, params) in configs {
        pb.set_message(format!(
            "{} {}",
            scene_name(scene),
            key_name((params.solver, params.iterations, params.substeps))
        ));
        let c = converged_of(&converged, scene);
        let row = measure_config_gpu(&env.ctx, scene, params, config.strands, config.motion_s, Some(c))
            .with_context(|| format!("{scene:?} {params:?}"))?;
        rows.push(row);
        pb.inc(1);
    }
    pb.finish_and_clear();
    let mut cpu: Vec<SweepRow> = rows.iter().map(|r| r.cpu).collect();
    mark_pareto(&mut cpu);
    let mut by_gpu: Vec<SweepRow> = rows
        .iter()
        .map(|r| SweepRow {
            cpu_ms_per_frame: r.gpu_ms_per_frame,
            ..r.cpu
        })
        .collect();
    mark_pareto(&mut by_gpu);
    for ((row, c), g) in rows.iter_mut().zip(cpu).zip(by_gpu) {
        row.cpu.pareto = c.pareto;
        row.pareto_gpu = g.pareto;
    }
    Ok(rows)
}

fn scene_table(scene: SceneId, rows: &[&GpuSweepRow], config: &SweepConfig) -> Table {
    let mut t = Table::new(
        format!(
            "sim {}: {} strands, {} s of motion (DFTL ignores iterations)",
            scene_name(scene),
            config.strands,
            config.motion_s
        ),
        format!("sim_{}", scene_name(scene)),
        &[
            ("solver", "solver"),
            ("iterations", "iterations"),
            ("substeps", "substeps"),
            ("GPU ms/frame", "gpu_ms_mean"),
            ("GPU median ms", "gpu_ms_median"),
            ("GPU max ms", "gpu_ms_max"),
            ("CPU f64 ms/frame", "cpu_ms"),
            ("max strain %", "strain_max_percent"),
            ("mean strain %", "strain_mean_percent"),
            ("p99 strain %", "strain_p99_percent"),
            ("max penetration mm", "penetration_max_mm"),
            ("inside %", "inside_percent"),
            ("motion RMS mm", "motion_rms_mm"),
            ("motion max mm", "motion_max_mm"),
            ("GPU-f64 RMS m", "gpu_cpu_rms_m"),
            ("SPEC bar", "meets_spec"),
            ("front (GPU)", "pareto_gpu"),
            ("front (CPU)", "pareto_cpu"),
        ],
    );
    for r in rows {
        let c = &r.cpu;
        t.push(vec![
            Cell::text(c.solver.name()),
            Cell::Int(i64::from(c.iterations)),
            Cell::Int(i64::from(c.substeps)),
            Cell::Fixed(r.gpu_ms_per_frame, 3),
            Cell::Fixed(r.gpu_ms_median, 3),
            Cell::Fixed(r.gpu_ms_max, 3),
            Cell::Fixed(c.cpu_ms_per_frame, 3),
            Cell::Sig(100.0 * c.strain_max, 3),
            Cell::Sig(100.0 * c.strain_mean, 3),
            Cell::Sig(100.0 * c.strain_p99, 3),
            Cell::Sig(1e3 * c.penetration_max_m, 3),
            Cell::Sig(100.0 * c.inside_fraction, 3),
            Cell::Sig(1e3 * c.motion_rms_m, 3),
            Cell::Sig(1e3 * c.motion_max_m, 3),
            Cell::Sci(r.gpu_cpu_rms_m, 1),
            Cell::Flag(meets_spec(c)),
            Cell::Flag(r.pareto_gpu),
            Cell::Flag(c.pareto),
        ]);
    }
    t
}

/// Three plots per scene: GPU ms against max strain, mean strain and penetration, one series
/// per solver; front points ringed (the front is over time, max and mean strain together, so
/// it is not joined in any one of these planes).
fn scene_plots(scene: SceneId, rows: &[&GpuSweepRow]) -> Vec<Plot> {
    type Metric = (&'static str, &'static str, Scale, fn(&SweepRow) -> f64);
    let metrics: [Metric; 3] = [
        ("max_strain", "max strain %", Scale::Log, |r| 100.0 * r.strain_max),
        ("mean_strain", "mean strain %", Scale::Log, |r| {
            100.0 * r.strain_mean
        }),
        ("penetration", "max penetration mm", Scale::Linear, |r| {
            1e3 * r.penetration_max_m
        }),
    ];
    metrics
        .iter()
        .map(|&(stem, label, scale, f)| {
            let series = SolverKind::ALL
                .iter()
                .map(|&s| {
                    let of: Vec<&&GpuSweepRow> = rows.iter().filter(|r| r.cpu.solver == s).collect();
                    Series::new(
                        s.name(),
                        of.iter().map(|r| (r.gpu_ms_per_frame, f(&r.cpu))).collect(),
                        SeriesStyle::Points,
                    )
                    .with_front(of.iter().map(|r| r.pareto_gpu).collect())
                })
                .collect();
            Plot::Scatter(ScatterPlot {
                title: format!("sim {}: GPU time vs {label}", scene_name(scene)),
                file_stem: format!("sim_{}_{stem}", scene_name(scene)),
                x_label: "GPU ms per 1/60 s frame".into(),
                y_label: label.into(),
                x_scale: Scale::Log,
                y_scale: scale,
                series,
                join_front: false,
            })
        })
        .collect()
}

/// T12 with a spinner: `duration_s` simulated with the default parameters.
fn long_table(env: &BenchEnv) -> Table {
    let duration_s = if env.quick { 60.0 } else { 3600.0 };
    let strands = 762;
    let pb = env.spinner(
        "sim",
        &format!("T12 long run: {duration_s} s simulated at 60 Hz, {strands} strands (f64 CPU)"),
    );
    let start = Instant::now();
    let report = long_run(SimParams::default(), duration_s, strands);
    let wall_s = start.elapsed().as_secs_f64();
    pb.finish_and_clear();
    let mut t = Table::new(
        "T12 long run (default parameters, f64 reference)",
        "sim_long_run",
        &[
            ("simulated s", "simulated_s"),
            ("strands", "strands"),
            ("wall s", "wall_s"),
            ("finite", "finite"),
            ("settled RMS mm", "settled_rms_mm"),
            ("T12 bar (<= 1 mm)", "meets_t12"),
            ("max strain %", "strain_max_percent"),
        ],
    );
    t.push(vec![
        Cell::Fixed(duration_s, 0),
        Cell::count(strands),
        Cell::Fixed(wall_s, 1),
        Cell::Flag(report.finite),
        Cell::Sig(1e3 * report.settled_rms_m, 3),
        Cell::Flag(report.finite && report.settled_rms_m <= T12_SETTLED_RMS_M),
        Cell::Sig(100.0 * report.strain_max, 3),
    ]);
    t
}

/// Runs the sweep.
pub fn run(env: &BenchEnv) -> anyhow::Result<SweepReport> {
    let config = sweep_config(env.quick);
    let rows = run_sweep(env, &config)?;
    let scenes = distinct(rows.iter().map(|r| r.cpu.scene));
    let mut tables = Vec::new();
    let mut plots = Vec::new();
    for &scene in &scenes {
        let of: Vec<&GpuSweepRow> = rows.iter().filter(|r| r.cpu.scene == scene).collect();
        tables.push(scene_table(scene, &of, &config));
        plots.extend(scene_plots(scene, &of));
    }
    let d = SimParams::default();
    let default_key = (
        d.solver,
        if d.solver == SolverKind::FollowTheLeader {
            1
        } else {
            d.iterations
        },
        d.substeps,
    );
    let default_rows: Vec<&GpuSweepRow> = rows
        .iter()
        .filter(|r| config_key(&r.cpu) == default_key)
        .collect();
    let mut notes = Vec::new();
    match front_pick(&rows) {
        Some((k, ms, rule)) => notes.push(format!(
            "the front picks {} ({rule}; {ms:.3} GPU ms summed over {} scenes){}",
            key_name(k),
            scenes.len(),
            if k == default_key {
                ": the current default"
            } else {
                ""
            }
        )),
        None => notes.push("no configuration meets the SPEC bars in every scene".into()),
    }
    if default_rows.is_empty() {
        notes.push(format!(
            "the default ({}) is not in this sweep",
            key_name(default_key)
        ));
    } else {
        let where_: Vec<String> = default_rows
            .iter()
            .map(|r| {
                format!(
                    "{}: {:.3} ms, max strain {} %, {}, {}",
                    scene_name(r.cpu.scene),
                    r.gpu_ms_per_frame,
                    significant(100.0 * r.cpu.strain_max, 3),
                    if r.pareto_gpu {
                        "on the GPU front"
                    } else {
                        "off the GPU front"
                    },
                    if meets_spec(&r.cpu) {
                        "meets the SPEC bar"
                    } else {
                        "misses the SPEC bar"
                    }
                )
            })
            .collect();
        notes.push(format!(
            "current default {}: {}",
            key_name(default_key),
            where_.join("; ")
        ));
    }
    notes.push(
        "SPEC bars: shake T4 (mean <= 1.5 %, p99 <= 5 %, max <= 15 %), dash T5 during the motion \
         (max <= 30 %, penetration <= 10 mm); GPU times from this device (on lavapipe they are CPU \
         times of the shader)"
            .into(),
    );
    notes.push(format!(
        "motion RMS / max: every vertex, every frame of the motion, against a converged run (Gauss-Seidel \
         {CONVERGED_ITERATIONS} iterations x {CONVERGED_SUBSTEPS} substeps); fronts over (GPU or CPU ms, \
         max strain, mean strain, motion RMS); the pick also needs a motion RMS within {MOTION_TOLERANCE}x \
         of the sweep's least, per scene"
    ));
    if env.long {
        tables.push(long_table(env));
    }
    Ok(SweepReport {
        name: "sim".into(),
        tables,
        plots,
        notes,
    })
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
