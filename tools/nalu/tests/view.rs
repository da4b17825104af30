//! `nalu view` end to end: a real window under X (the DISPLAY tools/test.sh exports, or an Xvfb
//! this test starts itself), a swapchain, three presented frames with validation and
//! synchronization validation on, and the screenshot of the last presented frame checked for
//! hair: a region of blonde pixels distinct from the background, with shading that varies.
//! The scene makes the hair strongly blonde (absorption low in red, high in blue) so its hue
//! is told apart from the skin's, and skips settling to keep the test quick.

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

/// A display for the test: the inherited one, or an Xvfb we own (killed on drop).
struct Display {
    name: String,
    server: Option<Child>,
}

impl Drop for Display {
    fn drop(&mut self) {
        if let Some(mut child) = self.server.take() {
            // SIGTERM, not Child::kill's SIGKILL: Xvfb then removes its lock file and socket.
            let terminated = Command::new("kill")
                .arg(child.id().to_string())
                .status()
                .is_ok_and(|s| s.success());
            if !terminated {
                let _ = child.kill();
            }
            let _ = child.wait();
        }
    }
}

fn display() -> Display {
    if let Some(name) = std::env::var("DISPLAY").ok().filter(|d| !d.is_empty()) {
        return Display { name, server: None };
    }
    // No display: start one rather than skip, so CI always exercises the window path.
    // `-displayfd 1` lets Xvfb pick a free display number and print it when it is ready.
    let mut child = Command::new("Xvfb")
        .args([
            "-displayfd",
            "1",
            "-screen",
            "0",
            "1024x768x24",
            "-nolisten",
            "tcp",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap_or_else(|e| panic!("DISPLAY is unset and Xvfb cannot start ({e}); run tools/setup.sh"));
    let stdout = child.stdout.take().expect("piped stdout");
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let mut line = String::new();
        let _ = std::io::BufRead::read_line(&mut std::io::BufReader::new(stdout), &mut line);
        let _ = tx.send(line);
    });
    // Owned before the wait, so a panic below still terminates the server.
    let mut display = Display {
        name: String::new(),
        server: Some(child),
    };
    let line = rx
        .recv_timeout(Duration::from_secs(30))
        .expect("Xvfb did not report a display in 30 s");
    let n: u32 = line
        .trim()
        .parse()
        .unwrap_or_else(|_| panic!("Xvfb printed {line:?} instead of a display number"));
    println!("started Xvfb on :{n}");
    display.name = format!(":{n}");
    display
}

/// Hue (deg), saturation and value of an sRGB pixel.
fn hsv(p: [u8; 3]) -> (f32, f32, f32) {
    let [r, g, b] = p.map(|c| c as f32 / 255.0);
    let max = r.max(g).max(b);
    let min = r.min(g).min(b);
    let d = max - min;
    let h = if d == 0.0 {
        0.0
    } else if max == r {
        60.0 * ((g - b) / d).rem_euclid(6.0)
    } else if max == g {
        60.0 * ((b - r) / d + 2.0)
    } else {
        60.0 * ((r - g) / d + 4.0)
    };
    let s = if max == 0.0 { 0.0 } else { d / max };
    (h, s, max)
}

fn luma(p: [u8; 3]) -> f32 {
    0.2126 * p[0] as f32 + 0.7152 * p[1] as f32 + 0.0722 * p[2] as f32
}

/// The most frequent colour (the background fills most of the frame around the head).
fn background(img: &image::RgbaImage) -> [u8; 3] {
    let mut counts = std::collections::HashMap::new();
    for p in img.pixels() {
        *counts.entry([p[0], p[1], p[2]]).or_insert(0u32) += 1;
    }
    counts
        .into_iter()
        .max_by_key(|&(_, n)| n)
        .map(|(c, _)| c)
        .unwrap()
}

const BLONDE_SCENE: &str = "[material]\nabsorption = [0.02, 0.2, 0.9]\n[sim]\nsettle_s = 0.0\n";

fn run_view(path: &Path, scene: &Path) -> (std::process::Output, String, String) {
    run_view_with(path, scene, &["--width", "320", "--height", "240"])
}

/// `nalu view` for 3 frames with `size_args`, writing the last one to `path`.
fn run_view_with(path: &Path, scene: &Path, size_args: &[&str]) -> (std::process::Output, String, String) {
    let display = display();
    let out = Command::new(env!("CARGO_BIN_EXE_nalu"))
        .args(["view", "--exit-after", "3"])
        .args(size_args)
        .arg("--screenshot")
        .arg(path)
        .arg("--scene")
        .arg(scene)
        .env("NALU_VALIDATION", "1")
        .env("DISPLAY", &display.name)
        .output()
        .expect("running nalu view");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    println!("--- stdout\n{stdout}--- stderr\n{stderr}---");
    (out, stdout, stderr)
}

#[test]
fn view_presents_frames_and_the_screenshot_shows_hair() {
    let dir = std::env::temp_dir();
    let path = dir.join(format!("nalu-view-test-{}.png", std::process::id()));
    let scene = dir.join(format!("nalu-view-test-{}.toml", std::process::id()));
    std::fs::write(&scene, BLONDE_SCENE).unwrap();
    let (out, stdout, stderr) = run_view(&path, &scene);
    std::fs::remove_file(&scene).ok();
    assert!(out.status.success(), "nalu view failed: {}", out.status);
    assert!(
        stdout.contains("validation messages: 0"),
        "validation must be on and clean"
    );
    for needle in ["validation:", "VUID-", "SYNC-HAZARD", "panicked"] {
        assert!(
            !stdout.contains(needle) && !stderr.contains(needle),
            "output mentions {needle}"
        );
    }
    assert!(stdout.contains("presented 3 frames"), "{stdout}");

    let img = image::open(&path).expect("screenshot PNG").to_rgba8();
    std::fs::remove_file(&path).ok();
    assert_eq!(img.dimensions(), (320, 240));
    let bg = background(&img);
    let mut hair_luma = Vec::new();
    for p in img.pixels() {
        let c = [p[0], p[1], p[2]];
        let dist: i32 = (0..3).map(|i| (c[i] as i32 - bg[i] as i32).abs()).sum();
        let (h, s, v) = hsv(c);
        // Blonde: yellow-orange hue and saturated (the skin is redder, hue about 20 deg, and
        // paler, saturation below 0.25), not dark, well away from the background.
        if dist > 60 && (28.0..=62.0).contains(&h) && s > 0.25 && v > 0.2 {
            hair_luma.push(luma(c));
        }
    }
    hair_luma.sort_by(f32::total_cmp);
    let n = hair_luma.len();
    println!("background {bg:?}, blonde pixels {n} of {}", 320 * 240);
    assert!(n >= 500, "only {n} blonde pixels");
    let p10 = hair_luma[n / 10];
    let p90 = hair_luma[n * 9 / 10];
    println!(
        "blonde luminance p10 {p10:.1}, p90 {p90:.1}, spread {:.1}",
        p90 - p10
    );
    assert!(p90 - p10 > 15.0, "flat shading: p10 {p10}, p90 {p90}");
    // The egui panels are in the screenshot: their dark neutral greys (20 and 41 of 255 in egui's
    // dark theme), far darker than the background and unlike skin or hair.
    let panel = img
        .pixels()
        .filter(|p| {
            let (r, g, b) = (p[0] as i32, p[1] as i32, p[2] as i32);
            (15..=45).contains(&r) && (r - g).abs() <= 3 && (r - b).abs() <= 3
        })
        .count();
    println!("panel-grey pixels {panel} of {}", 320 * 240);
    assert!(
        panel >= 320 * 240 / 20,
        "no egui panel in the screenshot ({panel} px)"
    );
}

/// Width of the docked panel under Xvfb (scale factor 1), the viewer's `PANEL_WIDTH_PT`.
const PANEL_PX: u32 = 300;

#[test]
fn the_viewer_opens_at_1280x720_with_the_whole_head_beside_the_docked_panel() {
    let dir = std::env::temp_dir();
    let path = dir.join(format!("nalu-view-layout-{}.png", std::process::id()));
    let scene = dir.join(format!("nalu-view-layout-{}.toml", std::process::id()));
    std::fs::write(&scene, BLONDE_SCENE).unwrap();
    let (out, stdout, _) = run_view_with(&path, &scene, &[]);
    std::fs::remove_file(&scene).ok();
    assert!(out.status.success(), "nalu view failed: {}", out.status);
    assert!(stdout.contains("validation messages: 0"), "{stdout}");
    let img = image::open(&path).expect("screenshot PNG").to_rgba8();
    std::fs::remove_file(&path).ok();
    assert_eq!(img.dimensions(), (1280, 720), "the default window");
    let (w, h) = img.dimensions();
    // The panel: egui's dark neutral greys fill most of the columns left of the view.
    let grey = |p: &image::Rgba<u8>| {
        let (r, g, b) = (p[0] as i32, p[1] as i32, p[2] as i32);
        (15..=45).contains(&r) && (r - g).abs() <= 3 && (r - b).abs() <= 3
    };
    let panel: usize = (0..h)
        .flat_map(|y| (0..PANEL_PX).map(move |x| (x, y)))
        .filter(|&(x, y)| grey(img.get_pixel(x, y)))
        .count();
    let panel_share = panel as f64 / (PANEL_PX * h) as f64;
    println!("panel-grey share of the panel's columns: {panel_share:.2}");
    assert!(
        panel_share > 0.5,
        "no docked panel on the left ({panel_share:.2})"
    );
    // The view: right of the panel, the head and hair lie whole inside it, off its edges.
    let view_bg = {
        let mut counts = std::collections::HashMap::new();
        for y in 0..h {
            for x in PANEL_PX..w {
                let p = img.get_pixel(x, y);
                *counts.entry([p[0], p[1], p[2]]).or_insert(0u32) += 1;
            }
        }
        counts
            .into_iter()
            .max_by_key(|&(_, n)| n)
            .map(|(c, _)| c)
            .unwrap()
    };
    let (mut x0, mut y0, mut x1, mut y1) = (w, h, 0, 0);
    for y in 0..h {
        for x in PANEL_PX..w {
            let p = img.get_pixel(x, y);
            let dist: i32 = (0..3).map(|i| (p[i] as i32 - view_bg[i] as i32).abs()).sum();
            if dist > 40 {
                (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
            }
        }
    }
    println!("head and hair in x {x0}..={x1}, y {y0}..={y1} of the view x {PANEL_PX}..{w}");
    assert!(x1 > x0 + 100 && y1 > y0 + 100, "no head in the view");
    assert!(
        x0 > PANEL_PX + 2 && x1 < w - 3 && y0 > 2 && y1 < h - 3,
        "the head or hair is cut by the view's edge"
    );
}
