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
