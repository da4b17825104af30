//! Build-time GLSL -> SPIR-V compilation for the nalu-rs crates, and the other build-script
//! helper they share ([`shared_data::emit_shared_data_cfgs`]).
//!
//! Each crate's `build.rs` calls [`compile_shaders`] for its folder under `shaders/`; every file
//! there (`.comp`, `.vert`, `.frag`) becomes one SPIR-V blob, plus any [`Variant`]s compiled with
//! extra `#define`s. The result is a generated Rust module of `pub static NAME: &[u32]`
//! constants that the crate pulls in with
//! `include!(concat!(env!("OUT_DIR"), "/shaders.rs"))`. Compile errors abort the build with
//! glslang's `file:line: message` text, so a broken shader names its file and line.

pub mod shared_data;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A shader compiled a second time under another name with extra preprocessor defines.
#[derive(Debug, Clone)]
pub struct Variant {
    /// Path of the source file relative to the shader root, e.g. `render/hair.frag`.
    pub source: &'static str,
    /// Name of the generated constant, e.g. `HAIR_FRAG_ANALYTIC`.
    pub name: &'static str,
    /// `(macro, value)` pairs passed to glslang as `-D`.
    pub defines: &'static [(&'static str, &'static str)],
}

/// One compiled shader.
#[derive(Debug, Clone)]
pub struct CompiledShader {
    /// Constant name (upper-case file name with `.` and `-` replaced by `_`, or the variant name).
    pub name: String,
    /// SPIR-V words.
    pub words: Vec<u32>,
}

/// Maps a file name to the generated constant name: `osm_build.frag` -> `OSM_BUILD_FRAG`.
pub fn constant_name(file_name: &str) -> String {
    file_name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_uppercase()
            } else {
                '_'
            }
        })
        .collect()
}

fn shader_kind(path: &Path) -> Option<shaderc::ShaderKind> {
    match path.extension()?.to_str()? {
        "comp" => Some(shaderc::ShaderKind::Compute),
        "vert" => Some(shaderc::ShaderKind::Vertex),
        "frag" => Some(shaderc::ShaderKind::Fragment),
        _ => None,
    }
}

/// Compiles one GLSL source string. `file_name` is used in error messages and to resolve
/// relative `#include`s; `shader_root` is the fallback include directory.
pub fn compile_source(
    source: &str,
    file_name: &Path,
    kind: shaderc::ShaderKind,
    shader_root: &Path,
    defines: &[(&str, &str)],
) -> Result<Vec<u32>, String> {
    let compiler = shaderc::Compiler::new().map_err(|e| format!("shaderc init failed: {e}"))?;
    let mut options = shaderc::CompileOptions::new().map_err(|e| format!("shaderc options failed: {e}"))?;
    options.set_target_env(shaderc::TargetEnv::Vulkan, shaderc::EnvVersion::Vulkan1_3 as u32);
    options.set_target_spirv(shaderc::SpirvVersion::V1_5);
    options.set_source_language(shaderc::SourceLanguage::GLSL);
    options.set_generate_debug_info();
    options.set_warnings_as_errors();
    for (name, value) in defines {
        options.add_macro_definition(name, Some(value));
    }
    let root = shader_root.to_path_buf();
    options.set_include_callback(move |requested, _kind, requester, _depth| {
        let requester_dir = Path::new(requester)
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default();
        let candidates = [requester_dir.join(requested), root.join(requested)];
        for candidate in candidates {
            if let Ok(content) = std::fs::read_to_string(&candidate) {
                return Ok(shaderc::ResolvedInclude {
                    resolved_name: candidate.display().to_string(),
                    content,
                });
            }
        }
        Err(format!(
            "#include \"{requested}\" not found (looked beside {requester} and in {})",
            root.display()
        ))
    });
    let artifact = compiler
        .compile_into_spirv(
            source,
            kind,
            &file_name.display().to_string(),
            "main",
            Some(&options),
        )
        .map_err(|e| e.to_string())?;
    Ok(artifact.as_binary().to_vec())
}

/// Compiles every shader in `shader_root/<subdir>` (non-recursive) plus `variants`, writes
/// `$OUT_DIR/shaders.rs`, and prints the `rerun-if-changed` lines. Call from `build.rs`.
///
/// # Panics
/// Panics (failing the build, which is what a build script should do) with every compile
/// error, each naming its file and line.
pub fn compile_shaders(shader_root: &Path, subdirs: &[&str], variants: &[Variant]) {
    let out_dir = PathBuf::from(std::env::var("OUT_DIR").expect("OUT_DIR is set by cargo"));
    match compile_to_module(shader_root, subdirs, variants) {
        Ok((module, inputs)) => {
            for input in inputs {
                println!("cargo:rerun-if-changed={}", input.display());
            }
            // The shared includes (`#include "common/..."`); cargo scans a folder's files.
            println!("cargo:rerun-if-changed={}", shader_root.join("common").display());
            std::fs::write(out_dir.join("shaders.rs"), module).expect("write shaders.rs");
        }
        Err(errors) => panic!("shader compilation failed:\n{errors}"),
    }
}

/// One compile: source path, constant name, defines.
type Job<'a> = (PathBuf, String, Vec<(&'a str, &'a str)>);

/// The testable core of [`compile_shaders`]: returns the generated module text and the files
/// it depends on, or all compile errors joined.
pub fn compile_to_module(
    shader_root: &Path,
    subdirs: &[&str],
    variants: &[Variant],
) -> Result<(String, Vec<PathBuf>), String> {
    let mut inputs = vec![shader_root.join("common")];
    let mut compiled = Vec::new();
    let mut errors = String::new();
    let mut files = Vec::new();
    for sub in subdirs {
        let dir = shader_root.join(sub);
        inputs.push(dir.clone());
        let entries = std::fs::read_dir(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        for entry in entries {
            let path = entry.map_err(|e| e.to_string())?.path();
            inputs.push(path.clone());
            if shader_kind(&path).is_some() {
                files.push(path);
            }
        }
    }
    files.sort();
    let mut jobs: Vec<Job<'_>> = files
        .into_iter()
        .map(|p| {
            let name = constant_name(&p.file_name().unwrap_or_default().to_string_lossy());
            (p, name, Vec::new())
        })
        .collect();
    for v in variants {
        jobs.push((shader_root.join(v.source), v.name.to_string(), v.defines.to_vec()));
    }
    for (path, name, defines) in jobs {
        let kind = shader_kind(&path).ok_or_else(|| format!("{}: unknown shader stage", path.display()))?;
        let source = match std::fs::read_to_string(&path) {
            Ok(s) => s,
            Err(e) => {
                let _ = writeln!(errors, "{}: {e}", path.display());
                continue;
            }
        };
        match compile_source(&source, &path, kind, shader_root, &defines) {
            Ok(words) => compiled.push(CompiledShader { name, words }),
            Err(e) => {
                let _ = writeln!(errors, "{e}");
            }
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    let mut module = String::from("// Generated by shader-build from shaders/. Do not edit.\n");
    for shader in &compiled {
        let _ = writeln!(module, "/// SPIR-V of `{}`.", shader.name);
        let _ = write!(module, "pub static {}: &[u32] = &[", shader.name);
        for (i, w) in shader.words.iter().enumerate() {
            if i % 8 == 0 {
                module.push('\n');
            }
            let _ = write!(module, "0x{w:08x},");
        }
        module.push_str("\n];\n");
    }
    Ok((module, inputs))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_names_are_upper_snake() {
        assert_eq!(constant_name("osm_build.frag"), "OSM_BUILD_FRAG");
        assert_eq!(constant_name("a-b.comp"), "A_B_COMP");
    }

    #[test]
    fn compile_error_names_file_and_line() {
        let src = "#version 450\nlayout(local_size_x = 1) in;\nvoid main() {\n  undefined_thing = 1;\n}\n";
        let err = compile_source(
            src,
            Path::new("broken/example.comp"),
            shaderc::ShaderKind::Compute,
            Path::new("."),
            &[],
        )
        .unwrap_err();
        println!("compile error text: {err}");
        assert!(
            err.contains("broken/example.comp:4"),
            "error must name file:line, got: {err}"
        );
    }

    #[test]
    fn defines_select_variants_and_includes_resolve() {
        let dir = std::env::temp_dir().join(format!("shader-build-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("inc.glsl"), "const uint FROM_INCLUDE = 7u;\n").unwrap();
        let src = "#version 450\n#extension GL_GOOGLE_include_directive : require\n#include \"inc.glsl\"\nlayout(local_size_x = 1) in;\nlayout(std430, binding = 0) buffer B { uint v[]; };\nvoid main() {\n#ifdef VARIANT_A\n  v[0] = FROM_INCLUDE;\n#else\n  v[0] = 1u;\n#endif\n}\n";
        let path = dir.join("x.comp");
        let a = compile_source(
            src,
            &path,
            shaderc::ShaderKind::Compute,
            &dir,
            &[("VARIANT_A", "1")],
        )
        .unwrap();
        let b = compile_source(src, &path, shaderc::ShaderKind::Compute, &dir, &[]).unwrap();
        assert_eq!(a[0], 0x0723_0203, "SPIR-V magic");
        assert_ne!(a, b, "a define must change the compiled code");
        let missing = compile_source(
            "#version 450\n#extension GL_GOOGLE_include_directive : require\n#include \"nope.glsl\"\nvoid main(){}\n",
            &path,
            shaderc::ShaderKind::Compute,
            &dir,
            &[],
        )
        .unwrap_err();
        assert!(missing.contains("nope.glsl"), "{missing}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
