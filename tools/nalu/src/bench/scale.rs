//! `nalu bench scale`: cost against render-hair count. A synthetic dense groom, the default
//! guides with 1k to 128k render hairs (doubling; further while the device's buffer limits allow,
//! on the full sweep), timed two ways:
//! - the geometry stage alone ([`hair_geom::scale_bench::geometry_scale_row`]: tessellation and
//!   interpolation, medians over several submissions);
//! - whole frames through the [`hair_engine::Renderer`] with every pass forced on (no culling, no skipping),
//!   640 x 480, median per pass over the timed frames: sim, tessellate, interpolate, opacity
//!   maps (the head's occluder), the opacity volume (the hair's shadow), main.
//!
//! Memory: device bytes allocated by each renderer (the allocator's report before and after
//! building it) and the linear fit of those bytes against render vertices: its slope is the
//! marginal device memory per render vertex, to compare with the per-vertex buffers (32-byte
//! vertex, 2 x 4-byte line indices per segment, hair parameters and visibility per hair).
//! Loading: synthetic `.tfx` grooms of 1k strands up (x 32 points, grown on the project's
//! scalp, generated into a temporary folder) loaded on the project's head
//! ([`hair_geom::scale_bench::groom_load_row`]: parse, checks, collider fit, root
//! triangulation, layout), with the log-log slope of load time against strand count.
//!
//! Each pass's cost gets a log-log slope against the hair count (over all sizes and over the
//! sizes from 16k up, where fixed costs no longer dominate): about 0 means independent of the
//! count, 1 linear, above [`WORSE_THAN_LINEAR`] worse than linear.

use anyhow::Context as _;
use hair_geom::scale_bench::{
    geometry_scale_row, groom_load_row, hair_counts, linear_fit, log_log_slope, slope_verdict as verdict,
    WORSE_THAN_LINEAR,
};
use hair_geom::scene::{default_assets_dir, default_scene_geometry, SceneParams};

use super::output::{Cell, Plot, Scale, ScatterPlot, Series, SeriesStyle, SweepReport, Table};
use super::BenchEnv;
use hair_engine::bench::{forced_frame_timings, super_linear_reason, FrameRow};
use hair_engine::renderer::{
    PASS_INTERPOLATE, PASS_MAIN, PASS_OSM, PASS_OSM_VOLUME, PASS_SIM, PASS_TESSELLATE,
};
use hair_engine::scene::Scene;

/// Largest hair count of the quick and the full sweep (the full one goes on doubling past
/// 128k until a size does not fit the device).
const MAX_HAIRS: (usize, usize) = (4096, 131_072);
/// The full sweep's attempts past 128k.
const BEYOND: [usize; 3] = [262_144, 524_288, 1_048_576];
/// Timed frames (after one warm-up) and geometry-only submissions, quick and full.
const FRAMES: (usize, usize) = (1, 3);
const GEOM_ITERATIONS: (usize, usize) = (2, 10);
/// Image size of the frame timings.
const SIZE: (u32, u32) = (640, 480);
/// Strand counts of the groom-load sweep (x [`LOAD_POINTS`] points), quick and full.
const LOAD_STRANDS: (&[usize], &[usize]) = (&[500, 1_000], &[1_000, 4_000, 16_000, 64_000, 100_000]);
/// Points per strand of the groom-load sweep.
const LOAD_POINTS: usize = 32;
/// Passes whose cost is fitted.
const PASSES: [&str; 6] = [
    PASS_SIM,
    PASS_TESSELLATE,
    PASS_INTERPOLATE,
    PASS_OSM,
    PASS_OSM_VOLUME,
    PASS_MAIN,
];

fn frame_row(env: &BenchEnv, hairs: usize, frames: usize) -> anyhow::Result<FrameRow> {
    let mut scene = Scene::default();
    scene.groom.hair_count = hairs;
    frame_row_of(env, scene, frames)
}

/// Whole-frame timings of `scene` (settling skipped, every pass forced) at [`SIZE`].
fn frame_row_of(env: &BenchEnv, scene: Scene, frames: usize) -> anyhow::Result<FrameRow> {
    forced_frame_timings(&env.ctx, scene, SIZE, frames, &PASSES)
}

/// Runs the sweep.
pub fn run(env: &BenchEnv) -> anyhow::Result<SweepReport> {
    let (max, frames, geom_iterations) = if env.quick {
        (MAX_HAIRS.0, FRAMES.0, GEOM_ITERATIONS.0)
    } else {
        (MAX_HAIRS.1, FRAMES.1, GEOM_ITERATIONS.1)
    };
    let mut counts = hair_counts(max);
    if !env.quick {
        counts.extend(BEYOND);
    }
    let base = default_scene_geometry(&default_assets_dir(), &SceneParams::default())
        .context("building the default groom")?;
    let pb = env.bar(2 * counts.len() as u64, "scale");
    let mut notes = Vec::new();
    let (mut geom_rows, mut frame_rows) = (Vec::new(), Vec::new());
    // The geometry stage alone for every size first, then whole frames: sizes past the device's
    // limits (maxStorageBufferRange, dispatch size) end each sweep.
    for &n in &counts {
        pb.set_message(format!("geometry, {n} hairs"));
        match geometry_scale_row(&env.ctx, &base, n, geom_iterations) {
            Ok(g) => geom_rows.push(g),
            Err(e) if n > max => {
                notes.push(format!("geometry stage: {n} hairs do not fit this device: {e:#}"));
                break;
            }
            Err(e) => return Err(anyhow::Error::new(e).context(format!("{n} hairs"))),
        }
        pb.inc(1);
    }
    // Sintel (shared data), geometry alone: before any draw too.
    let sintel_path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes/sintel.toml");
    let mut sintel_rows: Vec<(String, f64)> = Vec::new();
    let sintel_scene = if hair_geom::groom_scene::shared_sintel_dir().is_some() {
        let scene = Scene::load(&sintel_path)?;
        let t = std::time::Instant::now();
        let geometry = scene.build_geometry()?;
        sintel_rows.push((
            format!(
                "scene build: load OBJ + .tfx, colliders ({}), triangulation, {} hairs (CPU ms)",
                geometry.colliders.len(),
                geometry.layout.hairs.len()
            ),
            t.elapsed().as_secs_f64() * 1e3,
        ));
        sintel_rows.extend(hair_geom::bench::gpu_geometry_timings(
            &env.ctx,
            &geometry,
            geom_iterations,
        )?);
        Some(scene)
    } else {
        notes.push(
            "Sintel skipped: the shared data (../shared/data/sintel beside the repository) is not there"
                .into(),
        );
        None
    };
    for &n in counts.iter().take(geom_rows.len()) {
        pb.set_message(format!("frames, {n} hairs"));
        match frame_row(env, n, frames) {
            Ok(f) => frame_rows.push(f),
            Err(e) if n > max => {
                notes.push(format!("whole frames: {n} hairs do not fit this device: {e:#}"));
                break;
            }
            Err(e) => return Err(e.context(format!("{n} hairs"))),
        }
        pb.inc(1);
    }
    if let Some(scene) = sintel_scene {
        let f = frame_row_of(env, scene, frames)?;
        for (p, ms) in PASSES.iter().zip(&f.pass_ms) {
            if let Some(ms) = ms {
                sintel_rows.push((format!("frame: {p} (GPU ms)"), *ms));
            }
        }
        sintel_rows.push(("frame: total (GPU ms)".into(), f.total_ms));
        sintel_rows.push(("device MB".into(), f.device_bytes as f64 / 1e6));
    }
    pb.set_message("groom loads");
    let load_dir = std::env::temp_dir().join(format!("nalu-bench-load-{}", std::process::id()));
    std::fs::create_dir_all(&load_dir).with_context(|| format!("creating {}", load_dir.display()))?;
    let mut load_rows = Vec::new();
    for &n in if env.quick { LOAD_STRANDS.0 } else { LOAD_STRANDS.1 } {
        pb.set_message(format!("groom load, {n} strands"));
        load_rows
            .push(groom_load_row(n, LOAD_POINTS, &load_dir).with_context(|| format!("{n}-strand groom"))?);
    }
    std::fs::remove_dir_all(&load_dir).ok();
    pb.finish_and_clear();
    let mut load = Table::new(
        format!("groom load on the project's head: synthetic .tfx, strands x {LOAD_POINTS} points (CPU, one thread)"),
        "scale_load",
        &[
            ("strands", "strands"),
            ("load s", "load_s"),
            ("us / strand", "us_per_strand"),
            ("colliders", "colliders"),
            ("render hairs", "render_hairs"),
        ],
    );
    for l in &load_rows {
        load.push(vec![
            Cell::count(l.strands),
            Cell::Fixed(l.load_s, 3),
            Cell::Fixed(l.load_s * 1e6 / l.strands as f64, 1),
            Cell::count(l.colliders),
            Cell::count(l.render_hairs),
        ]);
    }
    let mut sintel = Table::new(
        "Sintel: 228 x 32 TressFX guides on her bust (assets/scenes/sintel.toml)",
        "scale_sintel",
        &[("measurement", "measurement"), ("value", "value")],
    );
    for (name, v) in &sintel_rows {
        sintel.push(vec![Cell::text(name.clone()), Cell::Fixed(*v, 3)]);
    }

    let mut geom = Table::new(
        format!("geometry stage alone (GPU, median of {geom_iterations} runs)"),
        "scale_geometry",
        &[
            ("hairs", "hairs"),
            ("render vertices", "vertices"),
            ("tessellate ms", "tessellate_ms"),
            ("interpolate ms", "interpolate_ms"),
            ("submission wall ms", "wall_ms"),
            ("interpolate ns / vertex", "interpolate_ns_per_vertex"),
            ("buffer bytes / vertex", "stage_bytes_per_vertex"),
        ],
    );
    for g in &geom_rows {
        geom.push(vec![
            Cell::count(g.hairs),
            Cell::count(g.vertices),
            Cell::Fixed(g.tessellate_ms, 3),
            Cell::Fixed(g.interpolate_ms, 3),
            Cell::Fixed(g.wall_ms, 3),
            Cell::Fixed(g.interpolate_ms * 1e6 / g.vertices as f64, 2),
            Cell::Fixed(g.bytes_per_vertex, 2),
        ]);
    }
    let mut columns: Vec<(String, String)> = vec![
        ("hairs".into(), "hairs".into()),
        ("render vertices".into(), "vertices".into()),
    ];
    for p in PASSES {
        columns.push((format!("{p} ms"), format!("{}_ms", p.replace(' ', "_"))));
    }
    columns.push(("frame ms".into(), "frame_ms".into()));
    columns.push(("device MB".into(), "device_mb".into()));
    let column_refs: Vec<(&str, &str)> = columns.iter().map(|(a, b)| (a.as_str(), b.as_str())).collect();
    let mut frame = Table::new(
        format!(
            "whole frames, every pass forced ({}x{}, median of {frames} frames)",
            SIZE.0, SIZE.1
        ),
        "scale_frames",
        &column_refs,
    );
    for f in &frame_rows {
        let mut row = vec![Cell::count(f.hairs), Cell::count(f.vertices)];
        row.extend(f.pass_ms.iter().map(|v| Cell::opt(*v, 3)));
        row.push(Cell::Fixed(f.total_ms, 3));
        row.push(Cell::Fixed(f.device_bytes as f64 / 1e6, 2));
        frame.push(row);
    }

    let mut slopes = Table::new(
        "log-log slope of cost against render hairs",
        "scale_slopes",
        &[
            ("measurement", "measurement"),
            ("slope (all sizes)", "slope_all"),
            ("slope (>= 16k hairs)", "slope_16k"),
            ("growth", "growth"),
        ],
    );
    let mut series = Vec::new();
    let mut fit = |name: String, points: Vec<(f64, f64)>, series: &mut Vec<Series>| {
        let all = log_log_slope(&points);
        let big: Vec<(f64, f64)> = points.iter().copied().filter(|p| p.0 >= 16_384.0).collect();
        let top = log_log_slope(&big);
        slopes.push(vec![
            Cell::text(name.clone()),
            Cell::opt(all, 3),
            Cell::opt(top, 3),
            Cell::text(verdict(top.or(all))),
        ]);
        if top.or(all).is_some_and(|s| s > WORSE_THAN_LINEAR) {
            let largest_ms = points.iter().map(|p| p.1).fold(0.0, f64::max);
            notes.push(format!(
                "{name} grows worse than linearly (slope {:.2}): {}",
                top.or(all).unwrap_or(0.0),
                super_linear_reason(&name, largest_ms)
            ));
        }
        series.push(Series::new(name, points, SeriesStyle::Line));
    };
    fit(
        "groom load (against strands)".into(),
        load_rows
            .iter()
            .map(|l| (l.strands as f64, l.load_s * 1e3))
            .collect(),
        &mut series,
    );
    fit(
        "geometry only: tessellate".into(),
        geom_rows
            .iter()
            .map(|g| (g.hairs as f64, g.tessellate_ms))
            .collect(),
        &mut series,
    );
    fit(
        "geometry only: interpolate".into(),
        geom_rows
            .iter()
            .map(|g| (g.hairs as f64, g.interpolate_ms))
            .collect(),
        &mut series,
    );
    fit(
        "geometry only: submission wall time".into(),
        geom_rows.iter().map(|g| (g.hairs as f64, g.wall_ms)).collect(),
        &mut series,
    );
    for (k, p) in PASSES.iter().enumerate() {
        let pts: Vec<(f64, f64)> = frame_rows
            .iter()
            .filter_map(|f| f.pass_ms[k].map(|ms| (f.hairs as f64, ms)))
            .collect();
        fit(format!("frame: {p}"), pts, &mut series);
    }
    fit(
        "frame: total".into(),
        frame_rows.iter().map(|f| (f.hairs as f64, f.total_ms)).collect(),
        &mut series,
    );
    let memory: Vec<(f64, f64)> = frame_rows
        .iter()
        .map(|f| (f.vertices as f64, f.device_bytes as f64))
        .collect();
    if let Some((per_vertex, fixed)) = linear_fit(&memory) {
        notes.push(format!(
            "device memory: {per_vertex:.1} bytes per render vertex (fit over the renderer's allocations; \
             {:.1} MB fixed)",
            fixed / 1e6
        ));
    }
    if env.ctx.info().name.contains("llvmpipe") {
        notes.push(
            "lavapipe: once a frame has drawn, the timestamps around compute dispatches read ~0 (a \
             shaken `nalu render --frames 3` shows interpolate 5.7 ms on its first frame, 0.005 ms \
             on its third), so the whole-frame tessellate and interpolate columns are not measured \
             here; the geometry table runs before any draw and also gives the host's wall time"
                .into(),
        );
    }
    if let Some(g) = geom_rows.first() {
        notes.push(format!(
            "geometry buffers alone: {:.2} bytes per render vertex (32 B vertex + the hair's 48 B \
             parameters over its vertices); the renderer adds the line indices (8 B per segment)",
            g.bytes_per_vertex
        ));
    }
    let plot = Plot::Scatter(ScatterPlot {
        title: "GPU ms against render hairs".into(),
        file_stem: "scale".into(),
        x_label: "render hairs (log)".into(),
        y_label: "ms (log)".into(),
        x_scale: Scale::Log,
        y_scale: Scale::Log,
        series,
        join_front: false,
    });
    Ok(SweepReport {
        name: "scale".into(),
        tables: vec![geom, frame, slopes, load, sintel],
        plots: vec![plot],
        notes,
    })
}
