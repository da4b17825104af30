//! `nalu bench shading`: the Marschner tables' size and indexing against SPEC section 2's LUT
//! accuracy metric. CPU-built ideal tables ([`lut_accuracy_bench`], the SPEC's own measurement)
//! next to SPEC's figures, and GPU-built tables ([`gpu_lut_build_bench`]) with their build time
//! and the ratio to the ideal at the same size and metric resolution (SPEC's bar: <= 1.2).
//! Then the cost: the main pass's GPU time in table mode and in analytic mode on the default
//! scene at the same resolution ([`shading_mode_times`]).

use anyhow::Context as _;
use hair_render::marschner::bench::{gpu_lut_build_bench, GpuLutBuildRow, LUT_BUILD_BENCH_SIZES};
use hair_render::marschner::lut::LutVariant;
use hair_render::marschner::metric::{
    lut_accuracy_bench, LutAccuracyRow, MetricConfig, LUT_BENCH_SIZES, SPEC_IDEAL_SINE_LAYOUT,
};

use super::output::{Cell, Plot, Scale, ScatterPlot, Series, SeriesStyle, SweepReport, Table};
use super::BenchEnv;
use vk_core::profiler::pareto_front;

/// Table sizes of a quick sweep.
const QUICK_SIZES: [u32; 2] = [32, 64];

/// SPEC's bar: the GPU tables' mean error within this factor of the ideal tables' at the same size.
pub const SPEC_GPU_RATIO_BAR: f64 = 1.2;

fn variant_name(v: LutVariant) -> &'static str {
    match v {
        LutVariant::Sine => "sine",
        LutVariant::Angle => "angle",
    }
}

fn metric_name(c: &MetricConfig) -> String {
    format!("{}x{}, {} views", c.n_theta_i, c.n_phi, c.views_theta_r_rad.len())
}

fn find(rows: &[LutAccuracyRow], variant: LutVariant, size: u32) -> Option<&LutAccuracyRow> {
    rows.iter()
        .find(|r| r.variant == variant && r.size == size as usize)
}

/// Runs the sweep.
pub fn run(env: &BenchEnv) -> anyhow::Result<SweepReport> {
    let sizes: Vec<u32> = if env.quick {
        QUICK_SIZES.to_vec()
    } else {
        LUT_BUILD_BENCH_SIZES.to_vec()
    };
    let cpu_sizes: Vec<usize> = if env.quick {
        sizes.iter().map(|&n| n as usize).collect()
    } else {
        LUT_BENCH_SIZES.to_vec()
    };
    // The SPEC table's resolution (minutes in release) for the full sweep; the GPU rows use the
    // coarse metric, so the ideal tables are scored on it too for the ratio.
    let spec_metric = if env.quick {
        MetricConfig::coarse()
    } else {
        MetricConfig::fine()
    };
    let gpu_metric = MetricConfig::coarse();
    let steps = if env.quick { 2 } else { 3 };
    let pb = env.bar(steps, "shading");
    pb.set_message(format!("GPU table builds, metric {}", metric_name(&gpu_metric)));
    let gpu: Vec<GpuLutBuildRow> =
        gpu_lut_build_bench(&env.ctx, &sizes, &gpu_metric).context("GPU LUT build benchmark")?;
    pb.inc(1);
    pb.set_message(format!("ideal tables, metric {}", metric_name(&gpu_metric)));
    let ideal_same = lut_accuracy_bench(&cpu_sizes, &gpu_metric).context("LUT accuracy benchmark")?;
    pb.inc(1);
    let ideal_spec = if env.quick {
        ideal_same.clone()
    } else {
        pb.set_message(format!(
            "ideal tables, SPEC metric {} (minutes)",
            metric_name(&spec_metric)
        ));
        let rows = lut_accuracy_bench(&cpu_sizes, &spec_metric).context("LUT accuracy benchmark")?;
        pb.inc(1);
        rows
    };
    pb.finish_and_clear();

    let spec_of = |v: LutVariant, n: usize| {
        (v == LutVariant::Sine)
            .then(|| SPEC_IDEAL_SINE_LAYOUT.iter().find(|s| s.0 == n))
            .flatten()
    };
    let mut table = Table::new(
        format!(
            "Marschner LUTs: GPU build and accuracy (GPU and same-metric ideal: {}; SPEC metric: {})",
            metric_name(&gpu_metric),
            metric_name(&spec_metric)
        ),
        "shading",
        &[
            ("variant", "variant"),
            ("n", "size"),
            ("GPU build ms", "gpu_build_ms"),
            ("GPU mean %", "gpu_mean_percent"),
            ("GPU worst %", "gpu_worst_percent"),
            ("ideal mean % (same metric)", "ideal_mean_percent_gpu_metric"),
            ("GPU / ideal", "gpu_over_ideal"),
            ("ideal mean % (SPEC metric)", "ideal_mean_percent"),
            ("ideal worst % (SPEC metric)", "ideal_worst_percent"),
            ("worst θ_r °", "ideal_worst_theta_r_deg"),
            ("ideal plain θ_r mean %", "ideal_mean_per_angle_percent"),
            ("SPEC ideal mean %", "spec_mean_percent"),
            ("SPEC ideal worst %", "spec_worst_percent"),
            ("ideal / SPEC mean", "ideal_over_spec_mean"),
            ("ideal / SPEC worst", "ideal_over_spec_worst"),
        ],
    );
    let mut worst_ratio: f64 = 0.0;
    for g in &gpu {
        let same = find(&ideal_same, g.variant, g.size);
        let spec = find(&ideal_spec, g.variant, g.size);
        let ratio = same.map(|s| g.mean_percent / s.mean_percent);
        worst_ratio = worst_ratio.max(ratio.unwrap_or(0.0));
        let figures = spec_of(g.variant, g.size as usize);
        table.push(vec![
            Cell::text(variant_name(g.variant)),
            Cell::Int(i64::from(g.size)),
            Cell::Fixed(g.gpu_ms, 3),
            Cell::Fixed(g.mean_percent, 3),
            Cell::Fixed(g.worst_percent, 2),
            Cell::opt(same.map(|s| s.mean_percent), 3),
            Cell::opt(ratio, 3),
            Cell::opt(spec.map(|s| s.mean_percent), 3),
            Cell::opt(spec.map(|s| s.worst_percent), 2),
            Cell::opt(spec.map(|s| s.worst_theta_r_deg), 0),
            Cell::opt(spec.map(|s| s.mean_per_angle_percent), 3),
            Cell::opt(figures.map(|s| s.1), 2),
            Cell::opt(figures.map(|s| s.2), 2),
            Cell::opt(spec.zip(figures).map(|(s, f)| s.mean_percent / f.1), 2),
            Cell::opt(spec.zip(figures).map(|(s, f)| s.worst_percent / f.2), 2),
        ]);
    }

    // Time against error: both variants on one front (the choice is which table to build).
    let points: Vec<(f64, f64)> = gpu.iter().map(|g| (g.gpu_ms, g.mean_percent)).collect();
    let front = pareto_front(&points.iter().map(|p| [p.0, p.1]).collect::<Vec<_>>());
    let series_of = |v: LutVariant| {
        let (pts, fr): (Vec<_>, Vec<_>) = gpu
            .iter()
            .zip(&points)
            .zip(&front)
            .filter(|((g, _), _)| g.variant == v)
            .map(|((_, &p), &f)| (p, f))
            .unzip();
        Series::new(format!("{} layout", variant_name(v)), pts, SeriesStyle::Line).with_front(fr)
    };
    let time_plot = Plot::Scatter(ScatterPlot {
        title: "Marschner LUTs: GPU build time vs mean error (each point a size)".into(),
        file_stem: "shading_time_vs_error".into(),
        x_label: "GPU build ms (fastest of 3)".into(),
        y_label: format!("mean error % ({})", metric_name(&gpu_metric)),
        x_scale: Scale::Log,
        y_scale: Scale::Log,
        series: vec![series_of(LutVariant::Sine), series_of(LutVariant::Angle)],
        join_front: true,
    });
    let size_series = |v: LutVariant, worst: bool| {
        let pts = ideal_spec
            .iter()
            .filter(|r| r.variant == v)
            .map(|r| {
                let e = if worst { r.worst_percent } else { r.mean_percent };
                (r.size as f64, e)
            })
            .collect();
        let what = if worst { "worst view" } else { "mean" };
        Series::new(
            format!("ideal {} {what}", variant_name(v)),
            pts,
            SeriesStyle::Line,
        )
    };
    let spec_series = |worst: bool| {
        let pts = SPEC_IDEAL_SINE_LAYOUT
            .iter()
            .map(|s| (s.0 as f64, if worst { s.2 } else { s.1 }))
            .collect();
        let what = if worst { "worst view" } else { "mean" };
        Series::new(format!("SPEC ideal sine {what}"), pts, SeriesStyle::Reference)
    };
    let size_plot = Plot::Scatter(ScatterPlot {
        title: format!("ideal LUT error vs size ({})", metric_name(&spec_metric)),
        file_stem: "shading_error_vs_size".into(),
        x_label: "table size n (n x n)".into(),
        y_label: "error %".into(),
        x_scale: Scale::Log,
        y_scale: Scale::Log,
        series: vec![
            size_series(LutVariant::Sine, false),
            size_series(LutVariant::Sine, true),
            size_series(LutVariant::Angle, false),
            size_series(LutVariant::Angle, true),
            spec_series(false),
            spec_series(true),
        ],
        join_front: false,
    });
    let front_names: Vec<String> = gpu
        .iter()
        .zip(&front)
        .filter(|(_, &f)| f)
        .map(|(g, _)| format!("{} {}", variant_name(g.variant), g.size))
        .collect();
    let mut notes = vec![
        format!("Pareto front (GPU build ms, mean %): {}", front_names.join(", ")),
        format!(
            "worst GPU / ideal mean-error ratio: {worst_ratio:.3} (SPEC bar <= {SPEC_GPU_RATIO_BAR}): {}",
            if worst_ratio <= SPEC_GPU_RATIO_BAR {
                "within"
            } else {
                "OUTSIDE"
            }
        ),
    ];
    notes.push(
        "mean = over view directions (each θ_r view weighted by cos θ_r, the share of directions \
         it stands for); the plain θ_r mean over-counts grazing views and is shown for comparison"
            .into(),
    );
    if env.quick {
        notes.push(
            "quick sweep: the SPEC-metric columns use the coarse metric, so they are not comparable \
             with SPEC's figures"
                .into(),
        );
    }
    let pb = env.spinner("shading", "main pass: table vs analytic shading");
    let modes = shading_mode_times(env).context("timing table vs analytic shading")?;
    pb.finish_and_clear();
    let (w, h, frames) = mode_bench_size(env.quick);
    let mut mode_table = Table::new(
        format!(
            "main pass GPU time by shading mode (default scene, {w}x{h}, every pass forced, median of {frames} frames)"
        ),
        "shading_modes",
        &[
            ("mode", "mode"),
            ("main ms (median)", "main_ms"),
            ("main ms (min)", "main_ms_min"),
            ("/ table", "over_table"),
        ],
    );
    let table_ms = modes.first().map_or(f64::NAN, |m| m.1);
    for (mode, median, min) in &modes {
        mode_table.push(vec![
            Cell::text(*mode),
            Cell::Fixed(*median, 3),
            Cell::Fixed(*min, 3),
            Cell::Fixed(median / table_ms, 3),
        ]);
    }
    notes.push(
        "shading modes: the main pass draws the head and the hair; only the hair's fragment shader \
         differs (two table fetches per lobe pair vs the full model per fragment)"
            .into(),
    );
    Ok(SweepReport {
        name: "shading".into(),
        tables: vec![table, mode_table],
        plots: vec![time_plot, size_plot],
        notes,
    })
}

/// Image size and timed frames of the shading-mode timing, quick and full.
fn mode_bench_size(quick: bool) -> (u32, u32, usize) {
    if quick {
        (160, 120, 3)
    } else {
        (640, 480, 10)
    }
}

/// [`hair_engine::bench::main_pass_ms_by_shading`] at the bench's size.
pub fn shading_mode_times(env: &BenchEnv) -> anyhow::Result<Vec<(&'static str, f64, f64)>> {
    let (w, h, frames) = mode_bench_size(env.quick);
    Ok(
        hair_engine::bench::main_pass_ms_by_shading(&env.ctx, (w, h), frames)?
            .into_iter()
            .map(|(s, median, min)| (s.name(), median, min))
            .collect(),
    )
}
