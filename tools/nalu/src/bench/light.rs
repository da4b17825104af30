//! `nalu bench light`: the frame's light transport against the path-traced ground truth
//! (`nalu_lab::light_bench::light_bench`, which says what is measured) for the default, backlit,
//! dark and sintel scenes at 320x240 (`--quick`: 160x120, fewer paths), with each variant's
//! frame cost and a side-by-side PNG per scene: reference | single scattering | stand-in | dual
//! scattering | FLIP heat-map of the scene's own frame.

use std::path::Path;

use anyhow::Context as _;
use hair_engine::scene::Scene;
use nalu_lab::light_bench::{light_bench, BLOCK_PX};

use super::output::{Cell, SweepReport, Table};
use super::BenchEnv;

/// The scenes, those whose data is missing left out with the reason.
fn scenes(notes: &mut Vec<String>) -> anyhow::Result<Vec<(&'static str, Scene)>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes");
    let mut out = vec![("default", Scene::default())];
    for name in ["backlit", "dark"] {
        out.push((name, Scene::load(&dir.join(format!("{name}.toml")))?));
    }
    if hair_geom::groom_scene::shared_sintel_dir().is_some() {
        out.push(("sintel", Scene::load(&dir.join("sintel.toml"))?));
    } else {
        notes.push("sintel left out: the shared Sintel data is not on this machine".into());
    }
    Ok(out)
}

/// Runs the sweep; writes `light_<scene>.png` into `out`.
pub fn run(env: &BenchEnv, out: &Path) -> anyhow::Result<SweepReport> {
    let ((w, h), spp) = if env.quick {
        ((160, 120), 16)
    } else {
        ((320, 240), 256)
    };
    let mut notes = vec![format!("device: {}", env.ctx.info().name)];
    let scenes = scenes(&mut notes)?;
    let columns = [
        ("scene", "scene"),
        ("image", "variant"),
        ("lum. error mean", "luminance_rel_mean"),
        ("p99", "luminance_rel_p99"),
        ("block error mean", "block_rel_mean"),
        ("lum. ratio", "luminance_ratio"),
        ("FLIP mean", "flip_mean"),
        ("frame GPU ms (ref.: trace ms)", "frame_ms"),
    ];
    let mut table = Table::new(
        format!(
            "Light transport against the path-traced reference, {w}x{h}, {spp} paths per pixel, hair pixels"
        ),
        format!("light_{w}x{h}"),
        &columns,
    );
    for (name, scene) in &scenes {
        let bar = env.bar(u64::from(h) * 3, name);
        let r = light_bench(&env.ctx, name, scene, w, h, spp, &|_, _| bar.inc(1))?;
        bar.finish_and_clear();
        for row in &r.rows {
            table.push(vec![
                Cell::text(&row.scene),
                Cell::text(&row.variant),
                Cell::Fixed(row.luminance_rel_mean, 3),
                Cell::Fixed(row.luminance_rel_p99, 2),
                Cell::Fixed(row.block_rel_mean, 3),
                Cell::Fixed(row.luminance_ratio, 3),
                Cell::Fixed(row.flip_mean, 3),
                Cell::Fixed(row.frame_ms, 1),
            ]);
        }
        notes.push(format!(
            "{name}: {} hair pixels; reference traced in {:.1} s",
            r.hair_pixels, r.trace_s
        ));
        let mut side = image::RgbImage::new(r.width * r.panels.len() as u32, r.height);
        for (k, panel) in r.panels.iter().enumerate() {
            let img = image::RgbImage::from_raw(r.width, r.height, panel.clone()).context("panel size")?;
            image::imageops::replace(&mut side, &img, i64::from(r.width) * k as i64, 0);
        }
        let path = out.join(format!("light_{name}.png"));
        crate::output::write_atomically(&path, |partial| Ok(side.save(partial)?))?;
    }
    notes.push(format!(
        "errors are relative luminance |Y - Y_ref| / Y_ref in radiance (the frame's output through the inverse of its \
         film curve), per pixel and over {BLOCK_PX}x{BLOCK_PX} blocks; lum. ratio = sum Y / sum Y_ref (below 1: too \
         dark); FLIP on both through the film; the 2nd-seed row is the reference's own noise"
    ));
    notes.push(
        "pictures light_<scene>.png: reference | single scattering | stand-in | dual scattering | FLIP heat-map of \
         the scene's own frame"
            .into(),
    );
    Ok(SweepReport {
        name: "light".into(),
        tables: vec![table],
        plots: Vec::new(),
        notes,
    })
}
