//! `nalu bench shadows`, the candidates' table: every shadow structure the engine builds (the
//! seed's 16 uniform slices, 64 slices, deep opacity maps, the density volume at several slab
//! counts and map sizes) on grooms it was tuned on and grooms it was not, at the scenes' real
//! extinction (opaque fibres of the default 0.6 mm width: 2122 /m), against the exact per-vertex
//! transmittance (`hair_render::shadow::candidates`, which says what is measured), with the
//! whole-frame cost of each in the engine (Sintel at 1280x720 with the head shaking).

use anyhow::Context as _;
use glam::Vec3;
use hair_engine::scene::{PlaneMethod, Scene};
use hair_render::shadow::candidates::{
    tuned_biases, Candidate, CandidateRow, ShadowCase, BANDING_BAR, SEED_PLANES,
};
use hair_render::shadow::light_space::BoundingSphere;
use hair_render::shadow::test_groom::{draped_sphere_groom, uneven_draped_groom, TestGroom};
use hair_render::shadow::{opaque_fibre_kappa_per_m, Light, OsmMethod};

use super::output::{Cell, Table};
use super::BenchEnv;

/// Look-up biases tried per candidate, in plane spacings (the tuning set picks one).
const BIASES: [f32; 5] = [0.25, 0.375, 0.5, 0.75, 1.0];

/// The candidates, the seed first: the rasterised planes (16 and 64 uniform, deep 16), the
/// density volume and the deep density volume.
fn candidates(quick: bool) -> Vec<Candidate> {
    let planes = |label, planes, map_size, method| Candidate {
        label,
        planes,
        map_size,
        method,
    };
    let mut out = vec![
        planes("seed osm", SEED_PLANES, 512, OsmMethod::Uniform),
        planes("osm", 64, 512, OsmMethod::Uniform),
        planes("deep 0.5", SEED_PLANES, 512, OsmMethod::Deep { span01: 0.5 }),
    ];
    let volumes: &[(usize, usize)] = if quick {
        &[(64, 256)]
    } else {
        &[(32, 256), (64, 256), (128, 256), (32, 512), (64, 512), (128, 512)]
    };
    out.extend(
        volumes
            .iter()
            .map(|&(n, r)| planes("volume", n, r, OsmMethod::Volume)),
    );
    let deep: &[(usize, usize)] = if quick {
        &[(64, 256)]
    } else {
        &[(32, 256), (64, 256)]
    };
    out.extend(
        deep.iter()
            .map(|&(n, r)| planes("deep volume 0.5", n, r, OsmMethod::DeepVolume { span01: 0.5 })),
    );
    out
}

/// A scene's render hairs (rest pose, the f64 chain) as a test groom, its light and extinction.
pub(super) fn scene_groom(scene: &Scene) -> anyhow::Result<(TestGroom, Light, f32)> {
    let geometry = scene.build_geometry().context("building the scene's geometry")?;
    let hairs = geometry.render_hairs_ref()?;
    let groom = TestGroom {
        positions: hairs.iter().map(|v| v.position.as_vec3()).collect(),
        vertices_per_hair: geometry.points_per_hair(),
        radius_m: scene.material.strand_width_m * 0.5,
        head: BoundingSphere {
            center: Vec3::ZERO,
            radius_m: 0.08,
        },
    };
    let light = Light::Directional {
        toward_light: Vec3::from_array(scene.light.toward),
    };
    Ok((groom, light, scene.shadows.kappa_per_m))
}

/// Synthetic grooms get the default strand width and its opaque-fibre extinction.
fn synthetic(mut groom: TestGroom) -> (TestGroom, Light, f32) {
    let width = Scene::default().material.strand_width_m;
    groom.radius_m = width * 0.5;
    let light = Light::Directional {
        toward_light: Vec3::new(0.3, 1.0, 0.5),
    };
    (groom, light, opaque_fibre_kappa_per_m(width))
}

/// The cases: tuning (the default groom, a 3,000-strand draped groom), held out (Sintel, a
/// 20,000-strand and a 100,000-strand uneven groom).
fn cases(env: &BenchEnv, notes: &mut Vec<String>) -> anyhow::Result<Vec<ShadowCase>> {
    let samples = if env.quick { 4_000 } else { 40_000 };
    let mut out = Vec::new();
    let default = scene_groom(&Scene::default())?;
    let mut push = |name: &str, tuning: bool, (groom, light, kappa): (TestGroom, Light, f32)| {
        let pb = env.spinner("shadows", &format!("candidates: exact reference of {name}"));
        let case = ShadowCase::new(name, tuning, groom, light, kappa, samples);
        pb.finish_and_clear();
        case.map(|c| out.push(c))
    };
    push("default", true, default)?;
    let (draped, dense, uneven) = if env.quick {
        (400, 2_000, 4_000)
    } else {
        (3_000, 20_000, 100_000)
    };
    push(
        &format!("draped {draped}"),
        true,
        synthetic(draped_sphere_groom(draped, 32, 0x5eed)),
    )?;
    if hair_geom::groom_scene::shared_sintel_dir().is_some() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes");
        let sintel = Scene::load(&dir.join("sintel.toml"))?;
        push("sintel", false, scene_groom(&sintel)?)?;
    } else {
        notes.push("sintel left out of the candidates: the shared Sintel data is not on this machine".into());
    }
    push(
        &format!("draped {dense}"),
        false,
        synthetic(draped_sphere_groom(dense, 32, 11)),
    )?;
    push(
        &format!("uneven {uneven}"),
        false,
        synthetic(uneven_draped_groom(uneven, 32, 13)),
    )?;
    Ok(out)
}

fn candidate_name(c: &Candidate) -> String {
    format!("{} {} x {}²", c.label, c.planes, c.map_size)
}

/// The candidates' table (every case at each candidate's tuned bias) and the notes: which bias
/// each took, and which candidates pass the banding bar on every held-out case.
pub fn candidate_tables(env: &BenchEnv) -> anyhow::Result<(Vec<Table>, Vec<String>)> {
    let mut notes = Vec::new();
    let cases = cases(env, &mut notes)?;
    let list = candidates(env.quick);
    let bar = env.bar((cases.len() * list.len()) as u64, "shadows");
    let mut rows: Vec<CandidateRow> = Vec::new();
    for case in &cases {
        for c in &list {
            bar.set_message(format!("{} on {}", candidate_name(c), case.name));
            rows.extend(case.evaluate(c, &BIASES)?);
            bar.inc(1);
        }
    }
    bar.finish_and_clear();
    let tuned = tuned_biases(&rows);
    let columns = [
        ("case", "case"),
        ("set", "set"),
        ("candidate", "candidate"),
        ("planes", "planes"),
        ("map", "map_size"),
        ("z-bias planes", "z_bias_planes"),
        ("mean |err|", "mean_abs"),
        ("RMS", "rms"),
        ("bias", "bias"),
        ("p99", "p99_abs"),
        ("banding @1/16", "banding_seed"),
        ("banding @own", "banding_own"),
        ("band noise", "banding_noise"),
    ];
    let mut table = Table::new(
        format!(
            "shadow candidates against the exact per-vertex transmittance at the scenes' extinction, each at the \
             z-bias the tuning cases chose; banding = amplitude of the error's plane-periodic part (bar {BANDING_BAR}; band noise = what a band-free structure scores)"
        ),
        "shadows_candidates",
        &columns,
    );
    for case in &cases {
        for &(c, bias) in &tuned {
            let Some(r) = rows
                .iter()
                .find(|r| r.case == case.name && r.candidate == c && r.z_bias_planes == bias)
            else {
                continue;
            };
            table.push(vec![
                Cell::text(&r.case),
                Cell::text(if r.tuning { "tuning" } else { "held out" }),
                Cell::text(c.label),
                Cell::count(c.planes),
                Cell::count(c.map_size),
                Cell::Fixed(f64::from(bias), 3),
                Cell::Fixed(r.mean_abs, 4),
                Cell::Fixed(r.stats.rms, 4),
                Cell::Fixed(r.stats.bias, 4),
                Cell::Fixed(r.stats.p99_abs, 3),
                Cell::Fixed(r.banding_seed, 4),
                Cell::Fixed(r.banding_own, 4),
                Cell::Fixed(r.banding_noise, 4),
            ]);
        }
    }
    notes.push(format!(
        "candidates' cases: {}; samples per case: {}",
        cases
            .iter()
            .map(|c| format!(
                "{} ({}, kappa {:.0} /m)",
                c.name,
                if c.tuning { "tuning" } else { "held out" },
                c.kappa_per_m
            ))
            .collect::<Vec<_>>()
            .join(", "),
        cases
            .iter()
            .map(|c| c.sample_count().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    ));
    // Held-out summary: mean |err| relative to the seed's on the same case, worst banding.
    let seed = list[0];
    let held: Vec<&ShadowCase> = cases.iter().filter(|c| !c.tuning).collect();
    for &(c, bias) in &tuned {
        let mut ratios = Vec::new();
        let mut worst_band: f64 = 0.0;
        for case in &held {
            let pick = |cand: Candidate| {
                let b = tuned.iter().find(|t| t.0 == cand).map_or(0.0, |t| t.1);
                rows.iter()
                    .find(|r| r.case == case.name && r.candidate == cand && r.z_bias_planes == b)
            };
            if let (Some(mine), Some(base)) = (pick(c), pick(seed)) {
                ratios.push(mine.mean_abs / base.mean_abs.max(1e-12));
                worst_band = worst_band.max(mine.banding_seed.max(mine.banding_own));
            }
        }
        notes.push(format!(
            "{} (z-bias {bias} planes): held-out mean |err| / the seed's = {}; worst banding {worst_band:.4} ({})",
            candidate_name(&c),
            ratios.iter().map(|r| format!("{r:.2}")).collect::<Vec<_>>().join(", "),
            if worst_band <= BANDING_BAR { "passes" } else { "fails" }
        ));
    }
    let cost = cost_table(env, &tuned, &mut notes)?;
    let image = image_table(env, &tuned, &mut notes)?;
    Ok((vec![table, cost, image], notes))
}

/// The row name of a scene's own shadow settings.
fn default_label(scene: &Scene) -> String {
    let s = &scene.shadows;
    format!(
        "scene's own: {} {} x {}², z-bias {}",
        s.method,
        s.slices,
        s.map_size,
        s.z_bias_planes()
    )
}

/// The candidates whose key-light frames are pictured and measured against the tracer (the
/// rasterised ones at their single configuration, the volumes at the cheapest two and the
/// finest map).
fn pictured(c: &Candidate) -> bool {
    !c.method.is_volume() || matches!((c.planes, c.map_size), (32, 256) | (64, 256) | (64, 512))
}

/// The scenes of the picture table: the default and Sintel (as their files are), and the default
/// head grown twice and five times as dense as Sintel's 8,192 hairs (20,000 and 40,000 render
/// hairs, which the candidates were not tuned on).
fn image_scenes(env: &BenchEnv, notes: &mut Vec<String>) -> anyhow::Result<Vec<(String, Scene)>> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes");
    let mut out = vec![("default".to_string(), Scene::default())];
    if hair_geom::groom_scene::shared_sintel_dir().is_some() {
        out.push(("sintel".into(), Scene::load(&dir.join("sintel.toml"))?));
    } else {
        notes.push("sintel left out of the pictures: the shared Sintel data is not on this machine".into());
    }
    let dense: &[usize] = if env.quick { &[12_000] } else { &[20_000, 40_000] };
    for &n in dense {
        let mut s = Scene::default();
        s.groom.hair_count = n;
        out.push((format!("default x {n} hairs"), s));
    }
    Ok(out)
}

/// Each pictured candidate's key-light frame against the tracer's exact single scattering, per
/// scene; writes `shadows_<scene>.png` (top: the reference and each frame; bottom: each frame's
/// FLIP heat-map) into the bench folder.
fn image_table(env: &BenchEnv, tuned: &[(Candidate, f32)], notes: &mut Vec<String>) -> anyhow::Result<Table> {
    use nalu_lab::shadow_image_bench::{shadow_image_bench, SHADOW_BLOCK_PX};
    let ((w, h), spp) = if env.quick {
        ((160, 120), 8)
    } else {
        ((320, 240), 64)
    };
    let columns = [
        ("scene", "scene"),
        ("variant", "variant"),
        ("8x8 block error", "block_rel_mean"),
        ("x seed's", "block_vs_seed"),
        ("lum. error mean", "luminance_rel_mean"),
        ("lum. ratio", "luminance_ratio"),
        ("FLIP mean", "flip_mean"),
    ];
    let mut table = Table::new(
        format!(
            "the key light's frame (single scattering, no ambient) under each candidate against the tracer's exact single scattering, {w}x{h}, {spp} paths per pixel, hair pixels, {SHADOW_BLOCK_PX}x{SHADOW_BLOCK_PX} blocks"
        ),
        "shadows_key_light",
        &columns,
    );
    for (name, base) in image_scenes(env, notes)? {
        let mut variants: Vec<(String, Scene)> = tuned
            .iter()
            .filter(|(c, _)| pictured(c))
            .map(|(c, bias)| {
                let mut s = base.clone();
                apply(&mut s, c, *bias);
                (candidate_name(c), s)
            })
            .collect();
        // The scene as it is: the engine's default shadows (or the scene file's).
        variants.push((default_label(&base), base.clone()));
        let bar = env.bar(u64::from(h) * 2, "shadows");
        bar.set_message(format!(
            "key light on {name}: tracing, then {} frames",
            variants.len()
        ));
        let r = shadow_image_bench(&env.ctx, &name, &base, &variants, (w, h), spp, &|_, _| bar.inc(1))?;
        bar.finish_and_clear();
        // Row 1 is the seed's (row 0 the reference's own noise).
        let seed_block = r.rows.get(1).map_or(1.0, |s| s.block_rel_mean);
        for row in &r.rows {
            table.push(vec![
                Cell::text(&name),
                Cell::text(&row.variant),
                Cell::Fixed(row.block_rel_mean, 3),
                Cell::Fixed(row.block_rel_mean / seed_block.max(1e-12), 2),
                Cell::Fixed(row.luminance_rel_mean, 3),
                Cell::Fixed(row.luminance_ratio, 3),
                Cell::Fixed(row.flip_mean, 3),
            ]);
        }
        notes.push(format!("key light on {name}: {} hair pixels", r.hair_pixels));
        let columns = 1 + variants.len() as u32;
        let mut sheet = image::RgbImage::new(r.width * columns, r.height * 2);
        for (k, panel) in r.panels.iter().enumerate() {
            let img = image::RgbImage::from_raw(r.width, r.height, panel.clone()).context("panel size")?;
            // Panel 0 the reference, 1..=n the frames, then the n heat-maps under the frames.
            let (col, row) = if k <= variants.len() {
                (k, 0)
            } else {
                (k - variants.len(), 1)
            };
            image::imageops::replace(
                &mut sheet,
                &img,
                i64::from(r.width) * col as i64,
                i64::from(r.height) * row,
            );
        }
        let stem: String = name
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
            .collect();
        let path = env.out.join(format!("shadows_{stem}.png"));
        crate::output::write_atomically(&path, |partial| Ok(sheet.save(partial)?))?;
    }
    notes.push(format!(
        "pictures shadows_<scene>.png: top the traced reference then {}; bottom each frame's FLIP heat-map",
        tuned
            .iter()
            .filter(|(c, _)| pictured(c))
            .map(|(c, _)| candidate_name(c))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    Ok(table)
}

/// Each candidate's whole-frame cost on Sintel (the default scene without the shared data) with
/// the head shaking, 1280x720 (`--quick`: 320x240), against the same frame with shadows off.
fn cost_table(env: &BenchEnv, tuned: &[(Candidate, f32)], notes: &mut Vec<String>) -> anyhow::Result<Table> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes");
    let (name, base) = if hair_geom::groom_scene::shared_sintel_dir().is_some() {
        ("sintel", Scene::load(&dir.join("sintel.toml"))?)
    } else {
        ("default", Scene::default())
    };
    let ((w, h), rounds) = if env.quick {
        ((320, 240), 2)
    } else {
        ((1280, 720), 6)
    };
    let mut off = base.clone();
    off.shadows.enabled = false;
    let mut variants = vec![
        ("shadows off".to_string(), off),
        (default_label(&base), base.clone()),
    ];
    for (c, bias) in tuned {
        let mut s = base.clone();
        apply(&mut s, c, *bias);
        variants.push((candidate_name(c), s));
    }
    let bar = env.bar(rounds as u64, "shadows");
    bar.set_message(format!("frame cost of each candidate, {name} shaking, {w}x{h}"));
    let rows = hair_engine::bench::shadow_frame_costs(&env.ctx, &variants, w, h, rounds, || bar.inc(1))?;
    bar.finish_and_clear();
    let columns = [
        ("variant", "variant"),
        ("frame wall ms", "wall_ms"),
        ("x shadows off", "ratio"),
        ("shadow ms (difference)", "shadow_ms"),
        ("GPU ms (timestamps)", "gpu_ms"),
    ];
    let mut table = Table::new(
        format!(
            "whole-frame cost of each shadow candidate: {name}, head shaking, {w}x{h}, median of {} frames each, variants interleaved",
            rounds * 2
        ),
        "shadows_frame_cost",
        &columns,
    );
    let base_ms = rows.first().map_or(0.0, |r| r.wall_ms);
    for r in &rows {
        table.push(vec![
            Cell::text(&r.label),
            Cell::Fixed(r.wall_ms, 1),
            Cell::Fixed(r.wall_ms / base_ms.max(1e-9), 2),
            Cell::Fixed(r.wall_ms - base_ms, 1),
            Cell::Fixed(r.gpu_ms, 1),
        ]);
    }
    notes.push(format!(
        "frame cost: wall-clock ms of Renderer::frame on {}; the seed's row is today's default",
        env.ctx.info().name
    ));
    Ok(table)
}

/// The scene keys that select `c` (for the frame-cost rows).
pub fn apply(scene: &mut Scene, c: &Candidate, z_bias_planes: f32) {
    let s = &mut scene.shadows;
    s.slices = c.planes as u32;
    s.map_size = c.map_size as u32;
    s.z_bias_planes_set = Some(z_bias_planes);
    (s.method, s.deep_span) = match c.method {
        OsmMethod::Uniform => (PlaneMethod::Uniform, s.deep_span),
        OsmMethod::Deep { span01 } => (PlaneMethod::Deep, span01),
        OsmMethod::Volume => (PlaneMethod::Volume, s.deep_span),
        OsmMethod::DeepVolume { span01 } => (PlaneMethod::DeepVolume, span01),
    };
}
