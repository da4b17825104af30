//! The `nalu` binary end to end, on lavapipe in CI, with validation on.

use std::process::Command;

fn nalu() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_nalu"));
    c.env("NALU_VALIDATION", "1");
    c
}

#[test]
fn info_names_the_device() {
    let out = nalu().arg("info").output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    println!("{text}");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(
        text.contains("device:") && text.contains("api version:") && text.contains(" 1.3."),
        "{text}"
    );
    assert!(text.contains("colour attachments"), "{text}");
}

#[test]
fn render_writes_a_png() {
    let path = std::env::temp_dir().join(format!("nalu-cli-test-{}.png", std::process::id()));
    let out = nalu()
        .args(["render", "--width", "64", "--height", "48", "--out"])
        .arg(&path)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let img = image::open(&path).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (64, 48));
    std::fs::remove_file(&path).ok();
}

#[test]
fn bad_device_is_a_clear_error_not_a_panic() {
    let out = nalu()
        .arg("info")
        .env("NALU_DEVICE", "nonexistent")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(err.contains("nonexistent") && !err.contains("panicked"), "{err}");
}

/// `nalu compare` on two PNGs made here: identical images have no error, a known brightening
/// has its own, the heat-map is written at the images' size, and a missing file or a size
/// mismatch is a clear error.
#[test]
fn compare_measures_two_pngs() {
    let dir = std::env::temp_dir().join(format!("nalu-compare-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let grad = image::RgbImage::from_fn(64, 32, |x, y| image::Rgb([(x * 3) as u8, (y * 6) as u8, 90]));
    let bright = image::RgbImage::from_fn(64, 32, |x, y| {
        let p = grad.get_pixel(x, y).0;
        image::Rgb(p.map(|v| v.saturating_add(20)))
    });
    let (a, b, small, heat) = (
        dir.join("a.png"),
        dir.join("b.png"),
        dir.join("small.png"),
        dir.join("heat.png"),
    );
    grad.save(&a).unwrap();
    bright.save(&b).unwrap();
    image::RgbImage::new(8, 8).save(&small).unwrap();
    let run = |args: &[&std::path::Path]| nalu().arg("compare").args(args).output().unwrap();
    let same = run(&[&a, &a, std::path::Path::new("--json")]);
    assert!(same.status.success());
    let v: serde_json::Value = serde_json::from_slice(&same.stdout).unwrap();
    assert_eq!(v["pixels"], 2048);
    assert_eq!(v["flip_mean"], 0.0);
    assert_eq!(v["rgb_srgb_levels_mean"], 0.0);
    let diff = run(&[
        &a,
        &b,
        std::path::Path::new("--json"),
        std::path::Path::new("--heatmap"),
        &heat,
    ]);
    assert!(diff.status.success(), "{}", String::from_utf8_lossy(&diff.stderr));
    let v: serde_json::Value = serde_json::from_slice(&diff.stdout).unwrap();
    // +20 levels on every channel that does not saturate (none does here).
    assert!(
        (v["rgb_srgb_levels_mean"].as_f64().unwrap() - 20.0).abs() < 1e-6,
        "{v}"
    );
    assert!(v["flip_mean"].as_f64().unwrap() > 0.0);
    assert_eq!(image::open(&heat).unwrap().width(), 64);
    let missing = run(&[&a, &dir.join("nope.png")]);
    let err = String::from_utf8_lossy(&missing.stderr);
    assert!(!missing.status.success() && err.contains("nope.png"), "{err}");
    let mismatch = run(&[&a, &small]);
    let err = String::from_utf8_lossy(&mismatch.stderr);
    assert!(
        !mismatch.status.success() && err.contains("differ in size"),
        "{err}"
    );
}

/// Peak resident memory of a finished `nalu` run (VmHWM, read until it exits), and its time.
fn peak_rss_bytes(mut child: std::process::Child) -> (u64, std::time::Duration, bool) {
    let started = std::time::Instant::now();
    let status = format!("/proc/{}/status", child.id());
    let mut peak = 0;
    loop {
        if let Ok(text) = std::fs::read_to_string(&status) {
            if let Some(kb) = text
                .lines()
                .find_map(|l| l.strip_prefix("VmHWM:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
            {
                peak = peak.max(kb * 1024);
            }
        }
        if let Some(s) = child.try_wait().unwrap() {
            return (peak, started.elapsed(), s.success());
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
}

/// Issue 32: `nalu compare` on two 8192^2 images held 7.8 GB (every pixel converted to linear
/// floats, the selection, the errors and FLIP's whole-image buffers). It keeps PNGs as their
/// levels and runs FLIP in tiles now: memory in a few image-sized buffers.
#[test]
fn compare_memory_is_a_few_images_not_dozens() {
    let dir = std::env::temp_dir().join(format!("nalu-compare-mem-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let side = 3000u32;
    let a = image::RgbImage::from_fn(side, side, |x, y| {
        image::Rgb([(x / 12) as u8, (y / 12) as u8, 90])
    });
    let b = image::RgbImage::from_fn(side, side, |x, y| {
        image::Rgb([
            (x / 12) as u8,
            ((y / 12) as u8).saturating_add(((x + y) % 7) as u8),
            90,
        ])
    });
    let (pa, pb, heat) = (dir.join("a.png"), dir.join("b.png"), dir.join("heat.png"));
    a.save(&pa).unwrap();
    b.save(&pb).unwrap();
    let tiny = dir.join("tiny.png");
    image::RgbImage::new(8, 8).save(&tiny).unwrap();
    let spawn = |x: &std::path::Path, y: &std::path::Path| {
        nalu()
            .arg("compare")
            .args([x, y])
            .arg("--heatmap")
            .arg(&heat)
            .stdout(std::process::Stdio::null())
            .spawn()
            .unwrap()
    };
    let (baseline, _, ok) = peak_rss_bytes(spawn(&tiny, &tiny));
    assert!(ok);
    let (peak, took, ok) = peak_rss_bytes(spawn(&pa, &pb));
    assert!(ok);
    let image_bytes = u64::from(side * side) * 3;
    let used = peak.saturating_sub(baseline);
    println!(
        "compare {side}x{side}: peak {:.0} MB over a {:.0} MB baseline = {:.1} RGB8 images, {:.1} s",
        peak as f64 / 1e6,
        baseline as f64 / 1e6,
        used as f64 / image_bytes as f64,
        took.as_secs_f64()
    );
    assert_eq!(image::open(&heat).unwrap().width(), side);
    // Inputs (2), the heat-map (1), the errors kept for the percentile (f64: 2.7) and FLIP's
    // tiles on two cores (a constant, about 100 MB): at most 8 images' worth beside the tiles.
    assert!(
        used <= 8 * image_bytes + 160_000_000,
        "{used} bytes: {:.1} images",
        used as f64 / image_bytes as f64
    );
    std::fs::remove_dir_all(&dir).ok();
}
