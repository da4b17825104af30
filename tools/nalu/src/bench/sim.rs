//! `nalu bench sim`: the solver sweep of [`hair_sim::bench`] (solvers x iterations x substeps on
//! shake and dash, 762-strand synthetic cap): GPU ms per 1/60 s frame against max / mean strain
//! and penetration, with the Pareto front, and which configuration the front picks against the
//! current default. `--long` adds T12 ([`long_run`]: one hour simulated).

use std::time::Instant;

use anyhow::Context as _;
use hair_sim::bench::{
    configurations, gpu_sweep, long_run, GpuSweepRow, SweepConfig, SweepProgress, SweepRow,
    CONVERGED_ITERATIONS, CONVERGED_SUBSTEPS,
};
use hair_sim::scenes::SceneId;
use hair_sim::{SimParams, SolverKind};

use super::output::{significant, Cell, Plot, Scale, ScatterPlot, Series, SeriesStyle, SweepReport, Table};
use super::BenchEnv;
use hair_sim::bench::pick::{config_key, distinct, front_pick, meets_spec, MOTION_TOLERANCE};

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

fn key_name(k: (SolverKind, u32, u32)) -> String {
    if k.0 == SolverKind::FollowTheLeader {
        format!("{} x{} substeps", k.0.name(), k.2)
    } else {
        format!("{} {} it x{} substeps", k.0.name(), k.1, k.2)
    }
}

/// [`hair_sim::bench::gpu_sweep`] with a progress bar ticked per configuration.
fn run_sweep(env: &BenchEnv, config: &SweepConfig) -> anyhow::Result<Vec<GpuSweepRow>> {
    let pb = env.bar(configurations(config).len() as u64, "sim");
    let rows = gpu_sweep(&env.ctx, config, |step| match step {
        SweepProgress::Converging => {
            pb.set_message("converged runs (Gauss-Seidel 32 x 8) for the motion error")
        }
        SweepProgress::Measuring {
            index, scene, params, ..
        } => {
            pb.set_position(index as u64);
            pb.set_message(format!(
                "{} {}",
                scene_name(scene),
                key_name((params.solver, params.iterations, params.substeps))
            ));
        }
    })
    .context("the GPU solver sweep")?;
    pb.finish_and_clear();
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
    tables.push(collision_table(env, &mut notes)?);
    tables.push(layout_table(env, &mut notes)?);
    tables.push(super::sim_style::style_table(env, &mut notes)?);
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

/// Collision cost against collider count and strand count, with the broadphase and without it
/// (every collider tested per vertex): the synthetic cap nodding on a scalp of bumps.
fn collision_table(env: &BenchEnv, notes: &mut Vec<String>) -> anyhow::Result<Table> {
    use hair_sim::bench::collision_cost;
    let (strands, frames): (&[usize], usize) = if env.quick {
        (&[1_000], 3)
    } else {
        (&[1_000, 10_000, 100_000], 3)
    };
    // 2 cap spheres + bumps: 16, 32 and 64 colliders.
    let bumps = [14usize, 30, 62];
    let pb = env.bar((strands.len() * bumps.len() * 2) as u64, "collide");
    let mut t = Table::new(
        format!("collision cost: synthetic cap x 7 vertices nodding on a bumpy scalp, median wall ms of {frames} frames"),
        "sim_collision_cost",
        &[
            ("strands", "strands"),
            ("colliders", "colliders"),
            ("listed per cell", "listed_per_cell"),
            ("all colliders ms", "all_ms"),
            ("broadphase ms", "grid_ms"),
            ("all ns / vertex", "all_ns_per_vertex"),
            ("broadphase ns / vertex", "grid_ns_per_vertex"),
        ],
    );
    for &n in strands {
        let mut per_vertex = Vec::new();
        // The all-colliders baseline grows with colliders x strands: at 100k strands it is about
        // 14 minutes here, so the largest size times the broadphase alone.
        let baseline = n < 100_000;
        for &b in &bumps {
            pb.set_message(format!("{n} strands, {} colliders", b + 2));
            let all = if baseline {
                Some(collision_cost(&env.ctx, n, b, false, frames).context("collision cost, all colliders")?)
            } else {
                None
            };
            pb.inc(1);
            let grid = collision_cost(&env.ctx, n, b, true, frames).context("collision cost, broadphase")?;
            pb.inc(1);
            let all_ns = all.as_ref().map(|a| a.ns_per_vertex());
            per_vertex.push((grid.colliders, all_ns, grid.ns_per_vertex()));
            let or_missing = |v: Option<f64>, decimals| v.map_or(Cell::Missing, |v| Cell::Fixed(v, decimals));
            t.push(vec![
                Cell::count(n),
                Cell::count(grid.colliders),
                Cell::Fixed(grid.listed_per_cell, 1),
                or_missing(all.as_ref().map(|a| a.wall_ms), 2),
                Cell::Fixed(grid.wall_ms, 2),
                or_missing(all_ns, 1),
                Cell::Fixed(grid.ns_per_vertex(), 1),
            ]);
        }
        if let (Some(lo), Some(hi)) = (per_vertex.first(), per_vertex.last()) {
            let all = match (hi.1, lo.1) {
                (Some(h), Some(l)) => format!("{:.2}x testing all", h / l),
                _ => "testing all not timed at this size".to_string(),
            };
            notes.push(format!(
                "{n} strands: per-vertex cost at {} colliders / at {}: {:.2}x with the broadphase, {all}",
                hi.0,
                lo.0,
                hi.2 / lo.2,
            ));
        }
    }
    pb.finish_and_clear();
    Ok(t)
}

/// The step's two layouts (one invocation per strand; several per strand sharing its vertices)
/// against strand count and vertices per strand, with the difference of their results.
fn layout_table(env: &BenchEnv, notes: &mut Vec<String>) -> anyhow::Result<Table> {
    use hair_sim::bench::layout_cost;
    let (sizes, frames): (&[(usize, usize)], usize) = if env.quick {
        (&[(1_000, 7), (250, 32)], 3)
    } else {
        (
            &[(1_000, 7), (10_000, 7), (1_000, 32), (10_000, 32), (1_000, 100)],
            5,
        )
    };
    let pb = env.bar(sizes.len() as u64, "layout");
    let mut t = Table::new(
        format!("sim layout: synthetic cap nodding on 16 colliders, median wall ms of {frames} frames"),
        "sim_layout",
        &[
            ("strands", "strands"),
            ("vertices", "vertices_per_strand"),
            ("layout", "layout"),
            ("wall ms", "wall_ms"),
            ("ns / vertex", "ns_per_vertex"),
            ("max diff from per strand m", "max_diff_m"),
        ],
    );
    for &(n, v) in sizes {
        pb.set_message(format!("{n} x {v}"));
        let rows = layout_cost(&env.ctx, n, v, frames).context("sim layout cost")?;
        for r in &rows {
            t.push(vec![
                Cell::count(n),
                Cell::count(v),
                Cell::text(match r.layout {
                    hair_sim::SimLayout::PerStrand => "per strand",
                    hair_sim::SimLayout::VertexLanes => "vertex lanes",
                }),
                Cell::Fixed(r.wall_ms, 2),
                Cell::Fixed(r.ns_per_vertex(), 1),
                Cell::Sci(r.max_diff_from_per_strand_m, 1),
            ]);
        }
        if let [a, b] = rows.as_slice() {
            notes.push(format!(
                "{n} x {v}: vertex lanes / per strand wall time {:.2}x, results {}",
                b.wall_ms / a.wall_ms,
                if b.max_diff_from_per_strand_m == 0.0 {
                    "bit-identical".to_string()
                } else {
                    format!("{:.1e} m apart", b.max_diff_from_per_strand_m)
                }
            ));
        }
        pb.inc(1);
    }
    pb.finish_and_clear();
    Ok(t)
}
