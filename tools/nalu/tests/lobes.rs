//! `nalu lobes` end to end: the PNG and CSVs it writes, the peaks it prints against the shifts
//! the scene declares, and its errors. CPU only (no Vulkan device is created).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The sampling step `nalu lobes --help` documents (0.25°): a sampled peak lies within it.
const STEP_DEG: f64 = 0.25;

fn nalu() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_nalu"));
    c.env("NALU_VALIDATION", "1");
    c
}

/// A fresh folder per test, so parallel tests do not share files.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("nalu-lobes-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn lobes(args: &[&str], out: &Path) -> Output {
    nalu()
        .arg("lobes")
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

/// The θ_H of a printed `"<lobe> peaks at theta_h = X deg ..."` line.
fn printed_peak(stdout: &str, lobe: &str) -> f64 {
    let prefix = format!("{lobe} peaks at theta_h = ");
    let line = stdout
        .lines()
        .find_map(|l| l.strip_prefix(prefix.as_str()))
        .unwrap_or_else(|| panic!("no `{prefix}` line in {stdout}"));
    line.split_whitespace().next().unwrap().parse().unwrap()
}

/// `shift_r_deg` of the project's default scene file, read independently of the binary.
fn default_shift_r_deg() -> f64 {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/scenes/default.toml");
    let text = std::fs::read_to_string(path).unwrap();
    let scene: toml::Value = toml::from_str(&text).unwrap();
    scene["material"]["shift_r_deg"].as_float().unwrap()
}

/// Checks the M peaks against the paper's shift relations α_TT = −α_R/2, α_TRT = −3α_R/2.
fn assert_shifts(stdout: &str, alpha_r_deg: f64) {
    for (lobe, expect) in [
        ("M_R", alpha_r_deg),
        ("M_TT", -alpha_r_deg / 2.0),
        ("M_TRT", -1.5 * alpha_r_deg),
    ] {
        let got = printed_peak(stdout, lobe);
        println!(
            "{lobe} peak {got} deg, shift {expect} deg, off by {:.3} deg",
            got - expect
        );
        assert!((got - expect).abs() <= STEP_DEG, "{lobe}: {got} vs {expect}");
    }
}

#[test]
fn writes_a_plot_and_csvs_and_prints_the_shifted_peaks() {
    let dir = temp_dir("default");
    let png = dir.join("lobes.png");
    let out = lobes(&[], &png);
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));

    // The PNG: four panels stacked; each must carry drawing (axes, text, curves), not only white.
    let img = image::open(&png).unwrap().to_rgb8();
    let (w, h) = img.dimensions();
    assert!(w > 0 && h % 4 == 0 && h >= w, "{w}x{h}");
    for k in 0..4 {
        let dark = (k * h / 4..(k + 1) * h / 4)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .filter(|&(x, y)| img.get_pixel(x, y).0.iter().all(|&c| c < 128))
            .count();
        println!("panel {k}: {dark} dark pixels");
        assert!(dark > 1000, "panel {k} looks blank");
    }

    for (suffix, first_column) in [("_m", "theta_h_deg"), ("_n", "phi_deg"), ("_s", "phi_deg")] {
        let path = dir.join(format!("lobes{suffix}.csv"));
        assert!(
            stdout.contains(&path.display().to_string()),
            "{path:?} not printed"
        );
        let text = std::fs::read_to_string(&path).unwrap();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        assert_eq!(header[0], first_column, "{path:?}");
        assert!(header.len() >= 4);
        let mut rows = 0;
        for line in lines {
            let fields: Vec<&str> = line.split(',').collect();
            assert_eq!(fields.len(), header.len(), "{path:?}: {line}");
            for f in fields {
                let v: f64 = f.parse().unwrap_or_else(|_| panic!("{path:?}: `{f}` in {line}"));
                assert!(v.is_finite(), "{path:?}: {line}");
            }
            rows += 1;
        }
        println!("{path:?}: {} columns, {rows} rows", header.len());
        // −90..90° at 0.25° is 721 samples; fewer means the curves are not the documented ones.
        assert!(rows >= 721, "{path:?}: {rows} rows");
    }
    assert!(stdout.contains(&png.display().to_string()));

    assert_shifts(&stdout, default_shift_r_deg());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn scene_material_moves_the_peaks() {
    let dir = temp_dir("scene");
    let scene = dir.join("shifted.toml");
    std::fs::write(&scene, "[material]\nshift_r_deg = -4.0\nwidth_r_deg = 5.0\n").unwrap();
    let out = lobes(
        &["--scene", scene.to_str().unwrap(), "--theta-i-deg", "-20"],
        &dir.join("l.png"),
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_shifts(&stdout, -4.0);
    assert!(dir.join("l_s.csv").exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_output_and_bad_material_are_clear_errors() {
    let dir = temp_dir("errors");
    let missing = dir.join("no-such-folder").join("lobes.png");
    let out = lobes(&[], &missing);
    let err = String::from_utf8_lossy(&out.stderr);
    println!("{err}");
    assert!(!out.status.success());
    assert!(
        err.contains(&missing.display().to_string()) && !err.contains("panicked"),
        "{err}"
    );

    // A NaN and an out-of-range shift are both stopped by the scene check, in the file's own key
    // and unit (not MarschnerParams' internal `alpha_rad.r`: issue 18), and nothing is written.
    for (name, material, words) in [
        ("nan", "shift_r_deg = nan", ["material.shift_r_deg", "finite"]),
        (
            "range",
            "shift_r_deg = 40.0",
            ["material.shift_r_deg", "-20..=20 deg"],
        ),
    ] {
        let scene = dir.join(format!("{name}.toml"));
        std::fs::write(&scene, format!("[material]\n{material}\n")).unwrap();
        let png = dir.join(format!("{name}.png"));
        let out = lobes(&["--scene", scene.to_str().unwrap()], &png);
        let err = String::from_utf8_lossy(&out.stderr);
        println!("{err}");
        assert!(!out.status.success());
        assert!(words.iter().all(|w| err.contains(w)), "{err}");
        assert!(!png.exists(), "nothing is written for a bad material");
    }
    std::fs::remove_dir_all(&dir).ok();
}
