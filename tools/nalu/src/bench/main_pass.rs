//! `nalu bench main`: the main pass's paths side by side (`hair_engine::bench::main_pass_bench`,
//! which says what is measured): forward, vertex-shaded unsorted, the resolve and the k-buffer
//! at each K, at
//! 640x480 and 1280x720 (`--quick`: 320x240), on the default scene and, where the data is, Sintel.

use super::output::{Cell, SweepReport, Table};
use super::BenchEnv;
use hair_engine::bench::{main_pass_bench, MAIN_PATH_PASSES};
use hair_engine::scene::Scene;

/// The columns after the per-pass ones.
const COLUMNS: [(&str, &str); 6] = [
    ("main-path ms", "main_ms"),
    ("/ forward", "main_over_forward"),
    ("frame GPU ms", "frame_ms"),
    ("frame wall ms", "wall_ms"),
    ("error mean /255", "error_mean"),
    ("error p99 /255", "error_p99"),
];

/// Runs the sweep.
pub fn run(env: &BenchEnv) -> anyhow::Result<SweepReport> {
    let (sizes, frames, ks): (&[(u32, u32)], usize, &[u32]) = if env.quick {
        (&[(320, 240)], 3, &[4, 8])
    } else {
        (&[(640, 480), (1280, 720)], 6, &[1, 2, 4, 8, 16])
    };
    let mut scenes = vec![("default", Scene::default())];
    if hair_geom::groom_scene::shared_sintel_dir().is_some() {
        let sintel = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes/sintel.toml");
        scenes.push(("sintel", Scene::load(&sintel)?));
    }
    let mut columns = vec![("path", "path")];
    columns.extend(MAIN_PATH_PASSES.iter().map(|p| (*p, *p)));
    columns.extend(COLUMNS);
    let (mut tables, mut notes) = (Vec::new(), vec![format!("device: {}", env.ctx.info().name)]);
    let bar = env.bar((scenes.len() * sizes.len()) as u64, "main");
    for (name, scene) in &scenes {
        for &(w, h) in sizes {
            let b = main_pass_bench(&env.ctx, scene, w, h, frames, ks)?;
            bar.inc(1);
            let title =
                format!("Main pass by path, {name} scene shaking, {w}x{h}, median of {frames} frames");
            let mut t = Table::new(title, format!("main_{name}_{w}x{h}"), &columns);
            let forward = b.rows.first().map_or(f64::NAN, |r| r.main_ms);
            for r in &b.rows {
                let mut row = vec![Cell::text(&r.path)];
                row.extend(r.pass_ms.iter().map(|&ms| Cell::Fixed(ms, 2)));
                let values = [
                    r.main_ms,
                    r.main_ms / forward,
                    r.frame_ms,
                    r.wall_ms,
                    r.error_mean,
                    r.error_p99,
                ];
                row.extend(
                    values
                        .iter()
                        .zip([2, 3, 2, 2, 3, 2])
                        .map(|(&v, d)| Cell::Fixed(v, d)),
                );
                t.push(row);
            }
            tables.push(t);
            for (path, mean, p99) in &b.compute_vs_lines {
                notes.push(format!(
                    "{name} {w}x{h}: {path} against the hardware lines' exact sort (another rasterization rule, \
                     not a sorting error): mean {mean:.3}, p99 {p99:.2} levels"
                ));
            }
            notes.push(format!(
                "{name} {w}x{h}: {} hair pixels, {} fragments in the reference frame ({:.1} per hair pixel), {} dropped",
                b.hair_pixels,
                b.fragments,
                b.fragments as f64 / b.hair_pixels.max(1) as f64,
                b.dropped
            ));
        }
    }
    bar.finish_and_clear();
    notes.push(
        "error: largest channel difference from every fragment sorted exactly (f64, over the head and \
         background as drawn), 8-bit sRGB levels over hair pixels; forward's includes its per-pixel shading; \
         the kbuffer-compute rows against their own fragments sorted exactly (the rasterizer's CPU model)"
            .into(),
    );
    Ok(SweepReport {
        name: "main".into(),
        tables,
        plots: Vec::new(),
        notes,
    })
}
