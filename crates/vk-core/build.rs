//! Compiles `shaders/core` (the foundation's own test and demo shaders) to SPIR-V.

fn main() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shaders");
    shader_build::compile_shaders(&root, &["core"], &[]);
}
