//! Compiles `shaders/geom` to SPIR-V (see the shader-build crate).

fn main() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shaders");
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
