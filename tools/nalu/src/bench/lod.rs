//! `nalu bench lod`: the strand level of detail with the groom at 100, 50, 25 and 10 % of the
//! screen height, on the default scene (the tuning set), Sintel and a 100,000-hair groom (held
//! out), on and off, with the head shaking at 1280x720 (`--quick`: 640x360, 100 and 10 %, no
//! 100k groom): frame wall time, the isolated cost of each pass, and the picture against full
//! detail (`nalu_lab::lod_bench`, which says what is measured); then the popping check, a slow
//! dolly's frame-to-frame change with the level of detail against full detail's own; then both
//! against the path tracer's ground truth at 50 and 25 % (640x360, 32 paths a pixel;
//! `--quick`: 320x180, 50 %, 8 paths).

use std::path::Path;

use hair_engine::scene::Scene;
use nalu_lab::lod_bench::{dolly_bench, lod_bench, lod_truth_bench, LodRow, DOLLY_STEP, LOD_BLOCK_PX};

use super::output::{Cell, SweepReport, Table};
use super::BenchEnv;

/// The scenes, the tuning one first; those whose data is missing left out with the reason.
fn scenes(quick: bool, notes: &mut Vec<String>) -> anyhow::Result<Vec<(&'static str, Scene)>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes");
    let mut out = vec![("default (tuning)", Scene::default())];
    if hair_geom::groom_scene::shared_sintel_dir().is_some() {
        out.push(("sintel", Scene::load(&dir.join("sintel.toml"))?));
    } else {
        notes.push("sintel left out: the shared Sintel data is not on this machine".into());
    }
    if !quick {
        let mut dense = Scene::default();
        dense.groom.hair_count = 100_000;
        out.push(("100k hairs", dense));
    }
    Ok(out)
}

/// The passes whose isolated cost is at least a tenth of the isolated frame's, as `name ms`
/// pairs.
fn main_passes(row: &LodRow) -> String {
    let total = row.isolated_sum_ms;
    let parts: Vec<String> = row
        .isolated_ms
        .iter()
        .filter(|p| p.1 >= 0.1 * total)
        .map(|p| format!("{} {:.0}", p.0, p.1))
        .collect();
    parts.join(", ")
}

/// Runs the sweep.
pub fn run(env: &BenchEnv) -> anyhow::Result<SweepReport> {
    let (size, sizes, frames): ((u32, u32), &[u32], usize) = if env.quick {
        ((640, 360), &[100, 10], 2)
    } else {
        ((1280, 720), &[100, 50, 25, 10], 3)
    };
    let mut notes = vec![format!("device: {}", env.ctx.info().name)];
    let scenes = scenes(env.quick, &mut notes)?;
    let mut table = Table::new(
        format!(
            "Strand level of detail at {}x{}, head shaking: cost and the picture against full detail",
            size.0, size.1
        ),
        "lod",
        &[
            ("scene", "scene"),
            ("groom height (% of screen)", "height_pct"),
            ("LOD", "lod"),
            ("hairs drawn", "drawn"),
            ("of", "hairs"),
            ("points per hair", "points"),
            ("frame wall ms (median)", "wall_ms"),
            ("x full detail", "wall_ratio"),
            ("x full detail at 100 %", "wall_ratio_full_size"),
            ("isolated ms (passes over 10 %)", "isolated"),
            ("isolated sum / frame wall", "isolated_over_wall"),
            ("FLIP vs full detail", "flip"),
            (
                &format!("{LOD_BLOCK_PX}x{LOD_BLOCK_PX} block error vs full detail"),
                "block_rel",
            ),
        ],
    );
    let bar = env.bar((scenes.len() * sizes.len() * 2) as u64, "lod");
    for (name, scene) in &scenes {
        let rows = lod_bench(&env.ctx, name, scene, size, sizes, frames, &mut || bar.inc(1))?;
        let full_size = rows
            .iter()
            .find(|r| !r.lod && r.height_pct == sizes[0])
            .map(|r| r.wall_ms);
        for row in &rows {
            let full = rows
                .iter()
                .find(|r| !r.lod && r.height_pct == row.height_pct)
                .map_or(f64::NAN, |r| r.wall_ms);
            table.push(vec![
                Cell::text(row.scene.clone()),
                Cell::count(row.height_pct as usize),
                Cell::text(if row.lod { "on" } else { "off" }),
                Cell::count(row.drawn as usize),
                Cell::count(row.hairs as usize),
                Cell::count(row.points as usize),
                Cell::Fixed(row.wall_ms, 1),
                Cell::Fixed(row.wall_ms / full, 3),
                Cell::opt(full_size.map(|f| row.wall_ms / f), 3),
                Cell::text(main_passes(row)),
                Cell::Fixed(row.isolated_sum_ms / row.wall_ms, 3),
                Cell::Fixed(row.flip, 4),
                Cell::Fixed(row.block_rel, 4),
            ]);
        }
    }
    bar.finish_and_clear();
    let mut dolly = Table::new(
        format!(
            "Slow dolly ({} % closer a frame, hair at rest): mean frame-to-frame luminance change",
            DOLLY_STEP * 100.0
        ),
        "lod_dolly",
        &[
            ("scene", "scene"),
            ("from (% of screen)", "height_pct"),
            ("full detail", "full_change"),
            ("LOD", "lod_change"),
            ("LOD / full", "ratio"),
            ("hairs drawn first / last", "drawn"),
        ],
    );
    // From where the strand level of detail moves (the kept share follows the coverage between
    // the shading's minimum and the target: a head 12 to 35 % of the screen high at 720 rows).
    let (pct, steps) = if env.quick { (15, 4) } else { (15, 12) };
    for (name, scene) in scenes.iter().take(2) {
        let d = dolly_bench(&env.ctx, scene, size, pct, steps)?;
        dolly.push(vec![
            Cell::text(*name),
            Cell::count(pct as usize),
            Cell::Fixed(d.full_change, 5),
            Cell::Fixed(d.lod_change, 5),
            Cell::Fixed(d.lod_change / d.full_change, 3),
            Cell::text(format!("{} / {}", d.drawn.0, d.drawn.1)),
        ]);
    }
    let (truth_size, truth_sizes, spp): ((u32, u32), &[u32], u32) = if env.quick {
        ((320, 180), &[50], 8)
    } else {
        // Not 10 %: at a size the tracer can afford, a groom 36 px across has hardly an 8x8
        // block more than half hair.
        ((640, 360), &[50, 25], 32)
    };
    let mut truth = Table::new(
        format!(
            "Against the path tracer ({}x{}, {spp} paths a pixel, hair still): {LOD_BLOCK_PX}x{LOD_BLOCK_PX} block error and FLIP over the reference's hair pixels",
            truth_size.0, truth_size.1
        ),
        "lod_truth",
        &[
            ("scene", "scene"),
            ("groom height (% of screen)", "height_pct"),
            ("trace noise: block", "noise_block"),
            ("full detail: block", "full_block"),
            ("LOD: block", "lod_block"),
            ("trace noise: FLIP", "noise_flip"),
            ("full detail: FLIP", "full_flip"),
            ("LOD: FLIP", "lod_flip"),
            ("LOD / full luminance ratio", "ratio"),
        ],
    );
    for (name, scene) in scenes.iter().take(2) {
        // Two traces of every size, a step per traced row.
        let bar = env.bar(u64::from(truth_size.1) * 2 * truth_sizes.len() as u64, name);
        let rows = lod_truth_bench(&env.ctx, name, scene, truth_size, truth_sizes, spp, &|_, _| {
            bar.inc(1)
        })?;
        bar.finish_and_clear();
        for row in rows {
            truth.push(vec![
                Cell::text(*name),
                Cell::count(row.height_pct as usize),
                Cell::Fixed(row.noise.block_rel_mean, 4),
                Cell::Fixed(row.full.block_rel_mean, 4),
                Cell::Fixed(row.lod.block_rel_mean, 4),
                Cell::Fixed(row.noise.flip_mean, 4),
                Cell::Fixed(row.full.flip_mean, 4),
                Cell::Fixed(row.lod.flip_mean, 4),
                Cell::Fixed(row.lod.luminance_ratio / row.full.luminance_ratio, 4),
            ]);
        }
    }
    notes.push(
        "isolated ms: after each timed frame one more with each pass in its own submission behind a fence \
         (lavapipe's timestamps misplace compute work), medians; the frame wall time is what the ratios use"
            .into(),
    );
    Ok(SweepReport {
        name: "lod".into(),
        tables: vec![table, dolly, truth],
        plots: Vec::new(),
        notes,
    })
}
