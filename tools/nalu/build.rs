//! The shared-data cfgs of `shader_build::shared_data` (the Sintel render test needs the data,
//! the bench test SPEC.md).

fn main() {
    let manifest_dir = std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR");
    shader_build::shared_data::emit_shared_data_cfgs(std::path::Path::new(&manifest_dir));
}
