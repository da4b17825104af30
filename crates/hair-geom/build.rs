//! Compiles `shaders/geom` to SPIR-V (see the shader-build crate), and sets
//! `cfg(nalu_shared_sintel)` when the shared Sintel data sits beside the repository, so the
//! tests that need it are `#[ignore]`d with the reason (shown by the test runner) without it.

fn main() {
    // Read at run time, not baked in with env!: a build script binary reused from another
    // checkout (a shared target directory) would otherwise compile that checkout's shaders.
    let manifest_dir = std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR");
    shader_build::shared_data::emit_shared_data_cfgs(std::path::Path::new(&manifest_dir));
    let root = std::path::Path::new(&manifest_dir).join("../../shaders");
    shader_build::compile_shaders(
        &root,
        &["geom"],
        &[shader_build::Variant {
            source: "geom/interpolate.comp",
            name: "INTERPOLATE_CULLED_COMP",
            defines: &[("HAIR_VISIBILITY", "1")],
        }],
    );
}
