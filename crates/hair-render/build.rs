//! Compiles `shaders/render` to SPIR-V (see the shader-build crate).

fn main() {
    // Read at run time, not baked in with env!: a build script binary reused from another
    // checkout (a shared target directory) would otherwise compile that checkout's shaders.
    let manifest_dir = std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR");
    let root = std::path::Path::new(&manifest_dir).join("../../shaders");
    let variants = [shader_build::Variant {
        source: "render/hair_kbuffer_resolve.frag",
        name: "HAIR_KBUFFER_RESOLVE_FRAG_BUFFER_TAIL",
        defines: &[("KB_TAIL_IN_RECORD", "1")],
    }];
    shader_build::compile_shaders(&root, &["render"], &variants);
}
