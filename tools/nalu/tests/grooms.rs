//! Real grooms through the `nalu` binary with validation on: Sintel's bust and TressFX guides
//! rendered (ignored, with the reason shown by the runner, without the shared data), and `nalu export`
//! files that load back bit-exactly and hold the render hairs the f64 chain predicts.

use std::path::{Path, PathBuf};
use std::process::Command;

use glam::Vec3;
use hair_geom::formats::cem_hair::CemHair;
use hair_geom::formats::tfx::TfxGroom;

fn temp_dir() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("nalu-grooms-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn nalu(args: &[&str], paths: &[&Path]) -> String {
    let mut c = Command::new(env!("CARGO_BIN_EXE_nalu"));
    c.env("NALU_VALIDATION", "1").args(args);
    for p in paths {
        c.arg(p);
    }
    let out = c.output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    // The binary exits non-zero (3) on any validation message, printed or not.
    assert!(out.status.success(), "nalu {args:?} failed:\n{stderr}");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn repo_file(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(rel)
}

/// Renders the Sintel scene at 160 x 120 with `absorption` and returns the image.
fn render_sintel(dir: &Path, name: &str, absorption: &str) -> image::RgbaImage {
    let base = std::fs::read_to_string(repo_file("assets/scenes/sintel.toml")).unwrap();
    // The shipped scene's relative asset paths, made absolute for a copy in the temp folder.
    let shipped_dir = repo_file("assets/scenes");
    let text = base
        .replace(
            "\"../../../shared/",
            &format!("\"{}/../../../shared/", shipped_dir.display()),
        )
        .replace("absorption = [0.5, 1.1, 1.9]", absorption)
        // A tenth of a second of settling instead of the scene's second: lavapipe runs the
        // simulation's 228 strands on a handful of lanes.
        + "\n[sim]\nsettle_s = 0.1\n";
    assert!(
        text.contains(absorption),
        "the shipped scene's absorption line changed"
    );
    let scene = dir.join(format!("{name}.toml"));
    std::fs::write(&scene, text).unwrap();
    let out = dir.join(format!("{name}.png"));
    println!(
        "{}",
        nalu(
            &["render", "--width", "160", "--height", "120", "--scene"],
            &[&scene, Path::new("--out"), &out],
        )
    );
    image::open(&out).unwrap().to_rgba8()
}

#[test]
#[cfg_attr(
    not(nalu_shared_sintel),
    ignore = "needs ../shared/data/sintel beside the repository"
)]
fn sintel_scene_shows_her_hair_on_her_bust() {
    assert!(
        hair_geom::groom_scene::shared_sintel_dir().is_some(),
        "the build saw ../shared/data/sintel but it is not readable now"
    );
    let dir = temp_dir();
    // The hair's colour comes only from its absorption: pixels that change colour between a red
    // and a blue absorption are hair; the rest of the foreground is the bust.
    let red = render_sintel(&dir, "sintel-red", "absorption = [0.3, 1.2, 2.4]");
    let blue = render_sintel(&dir, "sintel-blue", "absorption = [2.4, 1.2, 0.3]");
    let bg = *red.get_pixel(0, 0);
    let mut hair = Vec::new();
    let mut bust = Vec::new();
    for (x, y, a) in red.enumerate_pixels() {
        let b = blue.get_pixel(x, y);
        let warm = |p: &image::Rgba<u8>| p[0] as i32 - p[2] as i32;
        if warm(a) - warm(b) > 12 {
            hair.push((x, y));
        } else if a.0.iter().zip(bg.0.iter()).any(|(p, q)| p.abs_diff(*q) > 6) {
            bust.push((x, y));
        }
    }
    let centroid = |v: &[(u32, u32)]| {
        let n = v.len().max(1) as f32;
        (
            v.iter().map(|p| p.0 as f32).sum::<f32>() / n,
            v.iter().map(|p| p.1 as f32).sum::<f32>() / n,
        )
    };
    let (hc, bc) = (centroid(&hair), centroid(&bust));
    let bust_top = bust.iter().map(|p| p.1).min().unwrap_or(0);
    let bust_x = (
        bust.iter().map(|p| p.0).min().unwrap_or(0),
        bust.iter().map(|p| p.0).max().unwrap_or(0),
    );
    println!(
        "{} hair px (centroid {:.0}, {:.0}), {} bust px (centroid {:.0}, {:.0}, top row {bust_top}, x {}..{})",
        hair.len(),
        hc.0,
        hc.1,
        bust.len(),
        bc.0,
        bc.1,
        bust_x.0,
        bust_x.1
    );
    assert!(hair.len() > 600, "hair covers a good part of the head");
    assert!(bust.len() > 1500, "the bust is in view");
    // On her head: above the bust's centre, within its width, and not floating above it.
    assert!(hc.1 < bc.1, "hair above the middle of the bust");
    assert!(hc.0 > bust_x.0 as f32 && hc.0 < bust_x.1 as f32);
    let hair_top = hair.iter().map(|p| p.1).min().unwrap_or(0);
    assert!(
        hair_top + 6 >= bust_top.saturating_sub(6),
        "hair starts at the top of the head"
    );
}

/// The nalu scene defaults as hair-geom parameters (guide_count 762, hair_count 4095, length
/// 0.35 m, seed 1: tools/nalu/src/scene.rs).
fn default_scene_params() -> hair_geom::scene::SceneParams {
    let mut p = hair_geom::scene::SceneParams::default();
    p.groom.guide_count = 762;
    p.groom.length_m = 0.35;
    p.groom.seed = 1;
    p.layout.hair_count = 4095;
    p
}

#[test]
fn exported_render_hairs_round_trip_and_match_the_f64_chain() {
    let dir = temp_dir();
    let scene = dir.join("static.toml");
    std::fs::write(&scene, "[sim]\nenabled = false\n").unwrap();
    let out = dir.join("render.hair");
    let text = nalu(
        &["export", "--format", "hair", "--scene"],
        &[&scene, Path::new("--out"), &out],
    );
    println!("{text}");
    let bytes = std::fs::read(&out).unwrap();
    let h = CemHair::load(&out).unwrap();
    assert_eq!(h.to_bytes().unwrap(), bytes, "write(read(file)) is the file");
    assert_eq!(
        (h.strand_count, h.uniform_vertices_per_strand()),
        (4095, Some(30))
    );
    assert!(h.segments.is_none());
    // The exported points are the GPU render hairs: compare with the f64 chain on the same
    // scene (built here, independently of the binary).
    let mut geom = hair_geom::scene::default_scene_geometry(
        &hair_geom::scene::default_assets_dir(),
        &default_scene_params(),
    )
    .unwrap();
    // As the engine builds the generated groom: its rest shape kept off the drawn shoulders.
    hair_geom::head_parts::keep_guides_off_shoulders(&mut geom.guides, &geom.colliders);
    let smooth =
        hair_geom::tessellate::tessellate_ref(&hair_geom::tessellate::guides_f64(&geom.guides), 7, 5)
            .unwrap();
    let reference = hair_geom::interpolate::interpolate_ref(&smooth, 762, 30, &geom.layout).unwrap();
    let worst = h
        .points
        .iter()
        .zip(&reference)
        .map(|(p, r)| p.as_dvec3().distance(r.position))
        .fold(0.0, f64::max);
    println!(
        "exported vs f64 chain: max {worst:.2e} m over {} points",
        h.points.len()
    );
    assert_eq!(h.points.len(), reference.len());
    assert!(worst < 5e-6);
}

#[test]
fn exported_guides_load_back_in_both_formats() {
    let dir = temp_dir();
    let hair = dir.join("guides.hair");
    let tfx = dir.join("guides.tfx");
    // The default scene settles for 1 s first: roots stay pinned.
    nalu(&["export", "--guides", "--out"], &[&hair]);
    nalu(&["export", "--guides", "--format", "tfx", "--out"], &[&tfx]);
    let h = CemHair::load(&hair).unwrap();
    assert_eq!(h.to_bytes().unwrap(), std::fs::read(&hair).unwrap());
    let t = TfxGroom::load(&tfx).unwrap();
    assert_eq!(t.to_bytes(), std::fs::read(&tfx).unwrap());
    assert_eq!((t.strand_count(), t.vertices_per_strand), (762, 7));
    assert_eq!(h.uniform_vertices_per_strand(), Some(7));
    let geom = hair_geom::scene::default_scene_geometry(
        &hair_geom::scene::default_assets_dir(),
        &default_scene_params(),
    )
    .unwrap();
    let mut worst_root = 0.0f32;
    let mut moved = 0.0f32;
    for g in 0..762 {
        worst_root = worst_root.max(h.points[g * 7].distance(geom.guides.root(g)));
        moved = moved.max(h.points[g * 7 + 6].distance(geom.guides.guide(g)[6]));
        assert_eq!(t.positions[g * 7], h.points[g * 7]);
    }
    println!(
        "settled guides: roots off rest by {worst_root:.2e} m, tips moved up to {:.1} mm",
        moved * 1e3
    );
    assert!(worst_root < 1e-6);
    let all_finite = h.points.iter().all(|p: &Vec3| p.is_finite());
    assert!(all_finite);
}

#[test]
fn bench_scale_quick_reports_slopes() {
    let dir = temp_dir().join("bench-scale");
    let text = nalu(&["bench", "scale", "--quick", "--quiet", "--out"], &[&dir]);
    println!("{text}");
    for want in [
        "geometry stage alone",
        "whole frames",
        "log-log slope",
        "bytes per render vertex",
    ] {
        assert!(text.contains(want), "missing {want:?}");
    }
    // Three sizes (1k, 2k, 4k hairs) in the CSV of the frame table.
    let csv = std::fs::read_to_string(dir.join("scale_frames.csv")).unwrap();
    assert_eq!(csv.lines().count(), 4, "{csv}");
}

/// A TressFX groom (the project's guides) that pins vertex 1 of every strand and carries strand
/// UVs, on the project's head: `nalu export --guides --format tfx` after the scene's settling
/// writes the same pins and UVs back, and the pinned vertices where the file put them.
#[test]
fn exported_tfx_guides_keep_the_files_pins_and_uvs() {
    let dir = temp_dir();
    let own = hair_geom::scene::default_scene_geometry(
        &hair_geom::scene::default_assets_dir(),
        &default_scene_params(),
    )
    .unwrap();
    let mut groom = TfxGroom::from_guides(&own.guides);
    let n = groom.vertices_per_strand;
    for (i, w) in groom.inverse_mass.iter_mut().enumerate() {
        *w = if i % n <= 1 { 0.0 } else { 1.0 };
    }
    let uvs: Vec<glam::Vec2> = (0..groom.strand_count())
        .map(|s| glam::Vec2::new(s as f32 / 1000.0, 1.0 - s as f32 / 2000.0))
        .collect();
    groom.strand_uv = Some(uvs.clone());
    let input = dir.join("pinned.tfx");
    groom.write(&input).unwrap();
    let scene = dir.join("pinned.toml");
    std::fs::write(
        &scene,
        format!(
            "[head]\nobj = {:?}\n\n[groom]\nsource = \"tfx\"\ntfx = {:?}\n\n[sim]\nsettle_s = 0.25\n",
            repo_file("assets/head.obj"),
            input
        ),
    )
    .unwrap();
    let out = dir.join("pinned_export.tfx");
    nalu(
        &["export", "--guides", "--format", "tfx", "--scene"],
        &[&scene, Path::new("--out"), &out],
    );
    let back = TfxGroom::load(&out).unwrap();
    assert_eq!(back.inverse_mass, groom.inverse_mass);
    assert_eq!(back.strand_uv.as_deref(), Some(uvs.as_slice()));
    let (mut pinned, mut free) = (0.0f32, 0.0f32);
    for s in 0..groom.strand_count() {
        pinned = pinned.max(back.positions[s * n + 1].distance(groom.positions[s * n + 1]));
        free = free.max(back.positions[s * n + n - 1].distance(groom.positions[s * n + n - 1]));
    }
    println!("after settling: pinned vertex 1 moved {pinned:e} m, tips up to {free:e} m");
    assert!(pinned <= 1e-6 && free > 1e-4, "{pinned} {free}");
}

/// A `strands` x 16 .hair groom on the project's head: the f64 chain's render hairs of the
/// generated groom at that hair count, every second sample kept (and the tip), so its roots
/// lie on the scalp as the loader requires.
fn write_dense_groom(path: &Path, strands: usize) {
    let mut params = default_scene_params();
    params.layout.hair_count = strands;
    let geom =
        hair_geom::scene::default_scene_geometry(&hair_geom::scene::default_assets_dir(), &params).unwrap();
    let smooth =
        hair_geom::tessellate::tessellate_ref(&hair_geom::tessellate::guides_f64(&geom.guides), 7, 5)
            .unwrap();
    let hairs = hair_geom::interpolate::interpolate_ref(&smooth, 762, 30, &geom.layout).unwrap();
    let keep: Vec<usize> = (0..30).step_by(2).chain([29]).collect();
    let points: Vec<Vec3> = hairs
        .chunks_exact(30)
        .flat_map(|h| keep.iter().map(|&i| h[i].position.as_vec3()))
        .collect();
    CemHair::from_uniform_strands(points, 16, 6e-4, Vec3::splat(0.5), "nalu-rs test: dense groom")
        .unwrap()
        .write(path)
        .unwrap();
}

#[test]
fn a_200000_strand_hair_file_loads_and_renders() {
    // Issue 32: this groom stopped at "6000000 smooth samples need 93750 workgroups (at most
    // 65535)", an internal limit with no key to change. Its 200,000 strands are all guides;
    // the automatic tessellation rate fits its smooth guides in the device's buffer range.
    let dir = temp_dir();
    let groom = dir.join("dense-200k.hair");
    write_dense_groom(&groom, 200_000);
    let scene = dir.join("dense-200k.toml");
    std::fs::write(
        &scene,
        format!(
            "[groom]\nsource = \"hair\"\nhair = \"{}\"\n[head]\nobj = \"{}\"\n[sim]\nenabled = false\n",
            groom.display(),
            repo_file("assets/head.obj").display()
        ),
    )
    .unwrap();
    let out = dir.join("dense-200k.png");
    let started = std::time::Instant::now();
    println!(
        "{}",
        nalu(
            &["render", "--width", "160", "--height", "120", "--scene"],
            &[&scene, Path::new("--out"), &out],
        )
    );
    println!(
        "200,000 x 16 groom rendered in {:.1} s",
        started.elapsed().as_secs_f64()
    );
    let img = image::open(&out).unwrap().to_rgba8();
    let background = *img.get_pixel(0, 0);
    let drawn = img.pixels().filter(|&&p| p != background).count();
    assert!(
        drawn > 160 * 120 / 20,
        "only {drawn} pixels differ from the background"
    );
}
