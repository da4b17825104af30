//! Whole frames through `nalu render` on lavapipe with validation: the default head shows hair,
//! table shading matches the analytic model in image space, and the opacity maps darken the
//! hair underneath and shadow the skin.

use std::path::PathBuf;
use std::process::Command;

fn render(name: &str, scene: &str) -> image::RgbaImage {
    let dir = std::env::temp_dir().join(format!("nalu-render-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene_path = dir.join(format!("{name}.toml"));
    std::fs::write(&scene_path, scene).unwrap();
    let out: PathBuf = dir.join(format!("{name}.png"));
    let result = Command::new(env!("CARGO_BIN_EXE_nalu"))
        .env("NALU_VALIDATION", "1")
        .args(["render", "--width", "200", "--height", "150", "--scene"])
        .arg(&scene_path)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&result.stderr);
    // The binary exits non-zero (3) on any validation message, printed or not.
    assert!(result.status.success(), "nalu render failed:\n{stderr}");
    image::open(&out).unwrap().to_rgba8()
}

fn luminance(p: &image::Rgba<u8>) -> f32 {
    0.2126 * p[0] as f32 + 0.7152 * p[1] as f32 + 0.0722 * p[2] as f32
}

/// Pixels that differ from the background clear colour.
fn foreground(img: &image::RgbaImage) -> Vec<(u32, u32)> {
    let bg = *img.get_pixel(0, 0);
    img.enumerate_pixels()
        .filter(|(_, _, p)| p.0.iter().zip(bg.0.iter()).any(|(a, b)| a.abs_diff(*b) > 6))
        .map(|(x, y, _)| (x, y))
        .collect()
}

#[test]
fn default_scene_shows_shaded_hair() {
    let img = render("default", "");
    let fg = foreground(&img);
    // Hair is warm (blonde): red above blue, not grey skin-on-grey background.
    let warm: Vec<_> = fg
        .iter()
        .map(|&(x, y)| img.get_pixel(x, y))
        .filter(|p| p[0] as i32 - p[2] as i32 > 12)
        .collect();
    let lum: Vec<f32> = warm.iter().map(|p| luminance(p)).collect();
    let mean = lum.iter().sum::<f32>() / lum.len().max(1) as f32;
    let spread = (lum.iter().map(|l| (l - mean).powi(2)).sum::<f32>() / lum.len().max(1) as f32).sqrt();
    println!(
        "foreground {} px, warm {} px, luminance mean {mean:.1} sd {spread:.1}",
        fg.len(),
        warm.len()
    );
    assert!(
        fg.len() > 3000,
        "the head and hair cover a good part of the frame"
    );
    assert!(warm.len() > 1000, "hair-coloured pixels where the hair is");
    assert!(spread > 10.0, "shading varies over the hair");
}

/// Light one lobe adds to the default scene: per pixel, the RGB difference between a render with
/// only `strength` on and one with every lobe off (multiple scattering and ambient off in both,
/// so the difference is the single-scattering lobe alone). Returns the summed added RGB over the
/// pixels it brightens by more than 8/255 in luminance, and their count.
fn lobe_light(strength: &str) -> ([f64; 3], usize) {
    let scene = |s: &str| {
        format!("[light]\nambient = [0.0, 0.0, 0.0]\n[material]\nmultiple_scattering = 0.0\nstrength = {s}\n")
    };
    let off = render("lobes-off", &scene("[0.0, 0.0, 0.0]"));
    let on = render(
        &format!("lobe-{}", strength.replace([' ', ',', '.', '[', ']'], "")),
        &scene(strength),
    );
    let (mut sum, mut count) = ([0.0f64; 3], 0usize);
    for (a, b) in on.pixels().zip(off.pixels()) {
        let added = [0, 1, 2].map(|c| a[c] as f64 - b[c] as f64);
        if luminance(a) - luminance(b) > 8.0 {
            for c in 0..3 {
                sum[c] += added[c];
            }
            count += 1;
        }
    }
    (sum, count)
}

#[test]
fn primary_highlight_is_white_and_secondary_is_coloured() {
    // The seed's look: R (surface reflection, Fresnel only) adds white light, TRT (two passes
    // through the absorbing fibre) adds the hair's colour.
    let (r, r_px) = lobe_light("[1.0, 0.0, 0.0]");
    let (trt, trt_px) = lobe_light("[0.0, 0.0, 1.0]");
    let chroma = |s: [f64; 3]| (s[0] - s[2]) / s[1].max(1e-9);
    println!(
        "R highlight: {r_px} px, added RGB {:?}, (r - b) / g = {:.3}; TRT: {trt_px} px, added RGB {:?}, (r - b) / g = {:.3}",
        r.map(|v| (v / r_px.max(1) as f64).round()),
        chroma(r),
        trt.map(|v| (v / trt_px.max(1) as f64).round()),
        chroma(trt)
    );
    assert!(r_px > 100 && trt_px > 100, "both highlights are visible");
    assert!(chroma(r).abs() < 0.08, "the R highlight is white");
    assert!(chroma(trt) > 0.3, "the TRT highlight has the hair's warm colour");
    assert!(
        trt[0] > trt[1] && trt[1] > trt[2],
        "TRT is blonde: red > green > blue"
    );
}

#[test]
fn table_shading_matches_analytic_shading_in_image_space() {
    let lut = render("lut", "[material]\nshading = \"lut\"\nlut_size = 128\n");
    let analytic = render("analytic", "[material]\nshading = \"analytic\"\n");
    let mut diffs: Vec<u8> = lut
        .pixels()
        .zip(analytic.pixels())
        .flat_map(|(a, b)| (0..3).map(move |c| a[c].abs_diff(b[c])))
        .collect();
    diffs.sort_unstable();
    let mean = diffs.iter().map(|&d| d as f64).sum::<f64>() / diffs.len() as f64;
    let p99 = diffs[diffs.len() * 99 / 100];
    let max = *diffs.last().unwrap();
    println!("LUT 128 vs analytic: mean {mean:.3}/255, p99 {p99}/255, max {max}/255");
    // Tables of 128^2 are within ~3 % (SPEC 2) of the model; most pixels are head/background.
    assert!(mean < 1.5, "mean abs difference {mean}");
    assert!(p99 <= 24, "p99 difference {p99}");
}

/// Renders the pinned view with and without shadows (`shadows` adds keys to `[shadows]`) and
/// checks that the maps darken a good part of the frame, the lower half more than the top.
fn check_shadowing(label: &str, shadows: &str) {
    // A three-quarter front view of the head, pinned so the check does not move with the default
    // camera: the crown faces the light, the hair below it and the face are under the hair (the
    // shoulders, lit and in no hair's shadow, kept out of the frame).
    let camera = "[camera]\nyaw_deg = 32.0\ntarget_m = [0.0, 0.02, 0.0]\ndistance_m = 0.62\n";
    let lit = render(
        &format!("shadowed-{label}"),
        &format!("{camera}[shadows]\n{shadows}"),
    );
    let unlit = render(
        &format!("unshadowed-{label}"),
        &format!("{camera}[shadows]\n{shadows}enabled = false\n"),
    );
    let fg = foreground(&unlit);
    let (h, mut darker, mut top, mut bottom) = (lit.height(), 0usize, (0.0f64, 0usize), (0.0f64, 0usize));
    for &(x, y) in &fg {
        let ratio = (luminance(lit.get_pixel(x, y)) + 1.0) / (luminance(unlit.get_pixel(x, y)) + 1.0);
        if ratio < 0.97 {
            darker += 1;
        }
        let bucket = if y < h / 2 { &mut top } else { &mut bottom };
        bucket.0 += ratio as f64;
        bucket.1 += 1;
    }
    let top_ratio = top.0 / top.1.max(1) as f64;
    let bottom_ratio = bottom.0 / bottom.1.max(1) as f64;
    println!(
        "{label}: {} of {} foreground px darker with shadows; lit/unlit luminance: top half {top_ratio:.3}, bottom half {bottom_ratio:.3}",
        darker,
        fg.len()
    );
    assert!(
        darker * 5 > fg.len(),
        "{label}: shadows must darken a good part of the head and hair"
    );
    assert!(
        bottom_ratio < top_ratio,
        "{label}: hair underneath (lower in the frame) is darker than on top"
    );
    assert!(top_ratio > 0.7, "{label}: the lit top stays bright");
}

#[test]
fn opacity_maps_darken_the_hair_underneath_and_shadow_the_skin() {
    check_shadowing("seed 16 slices", "");
}

#[test]
fn deep_and_64_slice_maps_darken_the_hair_underneath_too() {
    check_shadowing("deep 16 slices", "method = \"deep\"\n");
    check_shadowing("uniform 64 slices", "slices = 64\n");
}
