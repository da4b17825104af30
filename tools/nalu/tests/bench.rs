//! `nalu bench` end to end on lavapipe with validation on: quick shading and geometry sweeps write
//! CSV tables of finite numbers and PNG plots that decode; a bad output folder is a clear error.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

fn nalu() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_nalu"));
    c.env("NALU_VALIDATION", "1");
    c
}

/// A fresh folder under the system temp dir for one test.
fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("nalu-bench-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Splits one CSV line into fields (RFC 4180 quoting; the bench never writes line breaks in a
/// field).
fn csv_fields(line: &str) -> Vec<String> {
    let mut fields = Vec::new();
    let mut field = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => fields.push(std::mem::take(&mut field)),
            _ => field.push(c),
        }
    }
    fields.push(field);
    fields
}

/// A CSV file as column name -> values, after checking its shape: a header, at least one row,
/// every row as wide as the header, and every field that reads as a number finite.
fn read_csv(path: &Path) -> (Vec<String>, Vec<HashMap<String, String>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header = csv_fields(
        lines
            .next()
            .unwrap_or_else(|| panic!("{}: empty", path.display())),
    );
    assert!(
        header.iter().all(|h| !h.is_empty() && h.parse::<f64>().is_err()),
        "{header:?}"
    );
    let mut rows = Vec::new();
    for (i, line) in lines.enumerate() {
        let fields = csv_fields(line);
        assert_eq!(fields.len(), header.len(), "{} row {i}: {line}", path.display());
        for (h, f) in header.iter().zip(&fields) {
            if let Ok(v) = f.parse::<f64>() {
                assert!(v.is_finite(), "{} row {i} column {h}: {f}", path.display());
            }
        }
        rows.push(header.iter().cloned().zip(fields).collect::<HashMap<_, _>>());
    }
    assert!(!rows.is_empty(), "{}: no rows", path.display());
    println!(
        "{}: {} columns, {} rows",
        path.display(),
        header.len(),
        rows.len()
    );
    (header, rows)
}

/// The value of `column` in `row` as a finite number.
fn num(row: &HashMap<String, String>, column: &str) -> f64 {
    let s = row
        .get(column)
        .unwrap_or_else(|| panic!("no column {column} in {row:?}"));
    let v: f64 = s
        .parse()
        .unwrap_or_else(|_| panic!("column {column}: {s:?} is not a number"));
    assert!(v.is_finite(), "column {column}: {v}");
    v
}

/// Decodes a PNG and checks it is a 1000 x 700 plot with something drawn on it.
fn check_png(path: &Path) {
    let img = image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8();
    let dark = img.pixels().filter(|p| p.0.iter().all(|&c| c < 100)).count();
    println!("{}: {:?}, {dark} dark pixels", path.display(), img.dimensions());
    assert_eq!(img.dimensions(), (1000, 700));
    assert!(dark > 1000, "{}: almost blank", path.display());
}

fn run_bench(kind: &str, out: &Path) -> String {
    let start = std::time::Instant::now();
    let o = nalu()
        .args(["bench", kind, "--quick", "--out"])
        .arg(out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    println!("{stdout}");
    println!(
        "nalu bench {kind} --quick: {:.1} s",
        start.elapsed().as_secs_f64()
    );
    assert!(
        o.status.success(),
        "nalu bench {kind} failed:\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(stdout.contains(&format!("## {kind}")), "{stdout}");
    assert!(out.join(format!("{kind}.md")).is_file());
    stdout
}

#[test]
fn bench_shading_quick_writes_tables_and_plots() {
    let out = out_dir("shading");
    let stdout = run_bench("shading", &out);
    assert!(stdout.contains("| variant | n | GPU build ms |"), "{stdout}");
    let (header, rows) = read_csv(&out.join("shading.csv"));
    assert!(header.contains(&"spec_mean_percent".to_string()));
    // Quick sizes 32 and 64 in both indexing variants.
    assert_eq!(rows.len(), 4);
    for r in &rows {
        for c in [
            "gpu_build_ms",
            "gpu_mean_percent",
            "gpu_worst_percent",
            "ideal_mean_percent_gpu_metric",
            "ideal_mean_percent",
            "ideal_worst_percent",
        ] {
            assert!(num(r, c) > 0.0, "{c} in {r:?}");
        }
        // SPEC section 2's bar: the GPU tables within 1.2x of the ideal ones at the same size.
        assert!(num(r, "gpu_over_ideal") <= 1.2, "{r:?}");
        assert!(num(r, "gpu_worst_percent") >= num(r, "gpu_mean_percent"), "{r:?}");
    }
    // Error falls with table size (SPEC's ideal table: 13.9 % at 32, 4.4 % at 64).
    for v in ["sine", "angle"] {
        let mean = |n: f64| {
            let r = rows
                .iter()
                .find(|r| r["variant"] == v && num(r, "size") == n)
                .unwrap_or_else(|| panic!("no {v} {n} row"));
            num(r, "gpu_mean_percent")
        };
        println!(
            "{v}: mean error {:.3} % at 32, {:.3} % at 64",
            mean(32.0),
            mean(64.0)
        );
        assert!(mean(64.0) < mean(32.0));
    }
    // The sine rows carry SPEC's printed prototype figures, and our ideal tables land near them
    // (0.92-1.06x at every size when last measured; the prototype's setup differs, SPEC 2).
    for r in rows.iter().filter(|r| r["variant"] == "sine") {
        let ratio = num(r, "ideal_mean_percent") / num(r, "spec_mean_percent");
        assert!(
            (0.8..=1.25).contains(&ratio),
            "ideal / SPEC mean {ratio:.3} in {r:?}"
        );
        #[cfg(nalu_shared_spec)]
        {
            let n = num(r, "size");
            let printed = spec_printed_mean_percent(n as u32);
            assert_eq!(
                num(r, "spec_mean_percent"),
                printed,
                "size {n}: SPEC.md prints {printed} %"
            );
        }
    }
    for png in ["shading_time_vs_error.png", "shading_error_vs_size.png"] {
        check_png(&out.join(png));
    }
    std::fs::remove_dir_all(&out).ok();
}

/// The mean of SPEC.md's LUT accuracy table (`| 32 | 13.9 % | 61 % |`) for table size `n`,
/// read from ../shared/SPEC.md: the bench's copy is checked against the document, not itself.
#[cfg(nalu_shared_spec)]
fn spec_printed_mean_percent(n: u32) -> f64 {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/SPEC.md");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let prefix = format!("| {n} | ");
    let line = text
        .lines()
        .find(|l| l.starts_with(&prefix) && l.contains('%'))
        .unwrap_or_else(|| panic!("SPEC.md has no LUT row for size {n}"));
    line[prefix.len()..]
        .split('%')
        .next()
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or_else(|| panic!("SPEC.md row {line:?}"))
}

#[test]
fn bench_geom_quick_writes_tables_and_plots() {
    let out = out_dir("geom");
    run_bench("geom", &out);
    let (_, timings) = read_csv(&out.join("geom_timings.csv"));
    // gpu_geometry_timings' 6 rows and bench_default_geometry's 3.
    assert_eq!(timings.len(), 9);
    assert!(timings.iter().all(|r| num(r, "ms") > 0.0), "{timings:?}");
    let (_, accuracy) = read_csv(&out.join("geom_accuracy.csv"));
    let a = &accuracy[0];
    // The seed's counts: 4,095 hairs x 30 points, every vertex finite.
    assert_eq!(num(a, "vertices"), 122_850.0);
    assert_eq!(num(a, "finite"), 122_850.0);
    // f32 against f64 on the same inputs: within the geometry tests' 4e-6 m, and not exact.
    let dp = num(a, "max_position_error_m");
    println!("GPU vs f64: max |dp| {dp:.2e} m");
    assert!(dp > 0.0 && dp <= 4e-6, "{dp}");
    check_png(&out.join("geom_timings.png"));
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn unwritable_output_folder_is_a_clear_error() {
    // A folder below a regular file cannot be created, even as root.
    let file = std::env::temp_dir().join(format!("nalu-bench-test-{}-file", std::process::id()));
    std::fs::write(&file, b"not a folder").unwrap();
    let o = nalu()
        .args(["bench", "shading", "--quick", "--out"])
        .arg(file.join("sub"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    println!("{err}");
    assert!(!o.status.success());
    assert!(
        err.contains("output folder") && err.contains("sub") && !err.contains("panicked"),
        "{err}"
    );
    std::fs::remove_file(&file).ok();
}

#[test]
fn missing_device_is_a_clear_error() {
    let out = out_dir("nodevice");
    let o = nalu()
        .args(["bench", "geom", "--quick", "--out"])
        .arg(&out)
        .env("NALU_DEVICE", "nonexistent")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    println!("{err}");
    assert!(!o.status.success());
    assert!(
        err.contains("Vulkan context") && err.contains("nonexistent") && !err.contains("panicked"),
        "{err}"
    );
    std::fs::remove_dir_all(&out).ok();
}
