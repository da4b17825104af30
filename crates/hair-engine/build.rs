//! Sets `cfg(nalu_shared_sintel)` when the shared Sintel data sits beside the repository
//! (`../shared/data/sintel`), so the scene test that needs it is `#[ignore]`d with the reason
//! (which the test runner shows) without it.

fn main() {
    let manifest_dir = std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR");
    let sintel = std::path::Path::new(&manifest_dir).join("../../../shared/data/sintel");
    println!("cargo::rustc-check-cfg=cfg(nalu_shared_sintel)");
    println!("cargo::rerun-if-changed={}", sintel.display());
    println!("cargo::rerun-if-changed=build.rs");
    if sintel.join("sintel.obj").is_file() && sintel.join("sintel_hair.tfx").is_file() {
        println!("cargo::rustc-cfg=nalu_shared_sintel");
    }
}
