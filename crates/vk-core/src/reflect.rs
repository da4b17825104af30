//! SPIR-V reflection (spirq) so that binding numbers and struct layouts written in Rust and in
//! GLSL are checked against each other by tests instead of trusted.

use crate::error::{Result, VkError};
use crate::pipeline::{BindingDesc, DescriptorKind};
use spirq::ty::Type;
use spirq::var::Variable;

/// A descriptor found in SPIR-V.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReflectedBinding {
    /// Descriptor set.
    pub set: u32,
    /// Binding number.
    pub binding: u32,
    /// Variable (instance) name.
    pub name: String,
    /// Kind, when it is one the engine uses.
    pub kind: Option<DescriptorKind>,
}

/// A struct member found in SPIR-V.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReflectedMember {
    /// Member name.
    pub name: String,
    /// Byte offset.
    pub offset: usize,
}

fn reflect(spirv: &[u32]) -> Result<Vec<spirq::entry_point::EntryPoint>> {
    spirq::ReflectConfig::new()
        .spv(spirv)
        .ref_all_rscs(true)
        .combine_img_samplers(true)
        .reflect()
        .map_err(|e| VkError::Reflect(e.to_string()))
}

fn kind_of(desc_ty: &spirq::ty::DescriptorType) -> Option<DescriptorKind> {
    let text = format!("{desc_ty:?}");
    let head = text.split(['(', ' ', '{']).next().unwrap_or("");
    match head {
        "StorageBuffer" => Some(DescriptorKind::StorageBuffer),
        "UniformBuffer" => Some(DescriptorKind::UniformBuffer),
        "StorageImage" => Some(DescriptorKind::StorageImage),
        "CombinedImageSampler" => Some(DescriptorKind::CombinedImageSampler),
        _ => None,
    }
}

/// Every descriptor binding of every entry point in `spirv`.
pub fn descriptor_bindings(spirv: &[u32]) -> Result<Vec<ReflectedBinding>> {
    let mut out = Vec::new();
    for ep in reflect(spirv)? {
        for var in ep.vars {
            if let Variable::Descriptor {
                name,
                desc_bind,
                desc_ty,
                ..
            } = var
            {
                let b = ReflectedBinding {
                    set: desc_bind.set(),
                    binding: desc_bind.bind(),
                    name: name.unwrap_or_default(),
                    kind: kind_of(&desc_ty),
                };
                if !out.contains(&b) {
                    out.push(b);
                }
            }
        }
    }
    out.sort_by_key(|b| (b.set, b.binding));
    Ok(out)
}

/// Checks that the shader's descriptors are exactly `declared` (set 0, same numbers, kinds and
/// names). Returns a readable list of differences on mismatch.
pub fn check_bindings(spirv: &[u32], declared: &[BindingDesc]) -> std::result::Result<(), String> {
    let found = descriptor_bindings(spirv).map_err(|e| e.to_string())?;
    let mut problems = Vec::new();
    for d in declared {
        match found.iter().find(|f| f.set == 0 && f.binding == d.binding) {
            None => {
                // A binding the shader does not use is allowed only if its name is absent too.
                if found.iter().any(|f| f.name == d.name) {
                    problems.push(format!(
                        "{} is declared at binding {} but the shader has it elsewhere",
                        d.name, d.binding
                    ));
                }
            }
            Some(f) => {
                if f.name != d.name {
                    problems.push(format!(
                        "binding {}: Rust says {}, GLSL says {}",
                        d.binding, d.name, f.name
                    ));
                }
                if f.kind != Some(d.kind) {
                    problems.push(format!(
                        "binding {} ({}): Rust says {:?}, GLSL says {:?}",
                        d.binding, d.name, d.kind, f.kind
                    ));
                }
            }
        }
    }
    for f in &found {
        if !declared.iter().any(|d| f.set == 0 && d.binding == f.binding) {
            problems.push(format!(
                "GLSL uses set {} binding {} ({}) that Rust does not declare",
                f.set, f.binding, f.name
            ));
        }
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(problems.join("\n"))
    }
}

fn find_struct<'a>(ty: &'a Type, name: &str) -> Option<&'a spirq::ty::StructType> {
    match ty {
        Type::Struct(s) => {
            if s.name.as_deref() == Some(name) {
                return Some(s);
            }
            s.members.iter().find_map(|m| find_struct(&m.ty, name))
        }
        Type::Array(a) => find_struct(&a.element_ty, name),
        _ => None,
    }
}

fn array_stride_of(ty: &Type, name: &str) -> Option<usize> {
    match ty {
        Type::Struct(s) => s.members.iter().find_map(|m| array_stride_of(&m.ty, name)),
        Type::Array(a) => {
            if matches!(&*a.element_ty, Type::Struct(s) if s.name.as_deref() == Some(name)) {
                a.stride
            } else {
                array_stride_of(&a.element_ty, name)
            }
        }
        _ => None,
    }
}

/// Members (name, offset) of the struct type called `struct_name` used by any descriptor or
/// push-constant block in `spirv`, and its array stride when it is an array element.
pub fn struct_layout(spirv: &[u32], struct_name: &str) -> Result<(Vec<ReflectedMember>, Option<usize>)> {
    for ep in reflect(spirv)? {
        for var in &ep.vars {
            let ty = match var {
                Variable::Descriptor { ty, .. } | Variable::PushConstant { ty, .. } => ty,
                _ => continue,
            };
            if let Some(s) = find_struct(ty, struct_name) {
                let members = s
                    .members
                    .iter()
                    .map(|m| ReflectedMember {
                        name: m.name.clone().unwrap_or_default(),
                        offset: m.offset.unwrap_or(usize::MAX),
                    })
                    .collect();
                return Ok((members, array_stride_of(ty, struct_name)));
            }
        }
    }
    Err(VkError::Reflect(format!(
        "struct {struct_name} is not used by any block in the shader"
    )))
}

/// Checks a Rust `#[repr(C)]` struct against the GLSL struct of the same layout: every expected
/// `(member, offset)` must match, and when the struct is an array element its stride must equal
/// `rust_size`. Use with `std::mem::offset_of!` so the Rust side is never written by hand.
pub fn check_struct(
    spirv: &[u32],
    struct_name: &str,
    expected: &[(&str, usize)],
    rust_size: usize,
) -> std::result::Result<(), String> {
    let (members, stride) = struct_layout(spirv, struct_name).map_err(|e| e.to_string())?;
    let mut problems = Vec::new();
    for (name, offset) in expected {
        match members.iter().find(|m| m.name == *name) {
            None => problems.push(format!("{struct_name}.{name} missing in GLSL")),
            Some(m) if m.offset != *offset => problems.push(format!(
                "{struct_name}.{name}: Rust offset {offset}, GLSL offset {}",
                m.offset
            )),
            _ => {}
        }
    }
    for m in &members {
        if !expected.iter().any(|(n, _)| *n == m.name) {
            problems.push(format!(
                "{struct_name}.{} exists in GLSL but is not checked against Rust",
                m.name
            ));
        }
    }
    if let Some(stride) = stride {
        if stride != rust_size {
            problems.push(format!(
                "{struct_name}: Rust size {rust_size}, GLSL array stride {stride}"
            ));
        }
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(problems.join("\n"))
    }
}
