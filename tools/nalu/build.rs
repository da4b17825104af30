//! Sets `cfg(nalu_shared_sintel)` when the shared Sintel data sits beside the repository
//! (`../shared/data/sintel`) and `cfg(nalu_shared_spec)` when `../shared/SPEC.md` does, so the tests that need it are `#[ignore]`d with the reason (which
//! the test runner shows) without it, and run, failing if it cannot be read, with it.

fn main() {
    let manifest_dir = std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR");
    let sintel = std::path::Path::new(&manifest_dir).join("../../../shared/data/sintel");
    println!("cargo::rustc-check-cfg=cfg(nalu_shared_sintel)");
    println!("cargo::rerun-if-changed={}", sintel.display());
    println!("cargo::rerun-if-changed=build.rs");
    if sintel.join("sintel.obj").is_file() && sintel.join("sintel_hair.tfx").is_file() {
        println!("cargo::rustc-cfg=nalu_shared_sintel");
    }
    // SPEC.md, whose printed figures the bench test checks the bench's copies against.
    let spec = std::path::Path::new(&manifest_dir).join("../../../shared/SPEC.md");
    println!("cargo::rustc-check-cfg=cfg(nalu_shared_spec)");
    println!("cargo::rerun-if-changed={}", spec.display());
    if spec.is_file() {
        println!("cargo::rustc-cfg=nalu_shared_spec");
    }
}
