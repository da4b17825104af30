//! The character's surfaces in the main pass: the bust or the project's head, the eyeballs,
//! the lids. A surface is drawn with its colour map and specular mask ([`texture`]) under one
//! of three models ([`SurfaceModel`]): skin (Penner's pre-integrated scattering, [`skin_lut`],
//! and two specular lobes), the eye (a wet cornea over the eyeball's colour) and Lambert (the
//! path tracer's skin, for checking the two renderers against each other). The hair's shadow
//! comes from the opacity maps and its occlusion of the environment from the same structure.
//!
//! Shaders: `shaders/render/surface.vert`, `surface.frag`, `surface_shading.glsl` (mirrored in
//! f64 by [`shading`], held to it by [`probe`]).

pub mod occlusion;
pub mod pass;
#[cfg(any(test, feature = "bench"))]
pub mod probe;
pub mod shading;
pub mod shadow_map;
pub mod skin_lut;
pub mod texture;

pub use pass::{surface_bindings, SurfaceDraw, SurfacePass, SurfacePush};

/// A surface's shading model (`SURFACE_MODEL`, specialization constant 1 of `surface.frag`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SurfaceModel {
    /// `albedo / pi * max(N . L, 0)` and the environment: what the path tracer's skin does.
    Lambert,
    /// Pre-integrated skin scattering and a two-lobe specular.
    Skin,
    /// An eyeball under a wet cornea.
    Eye,
}

impl SurfaceModel {
    /// The shader's value (`SURFACE_LAMBERT`, `SURFACE_SKIN`, `SURFACE_EYE`).
    pub fn spec_value(self) -> u32 {
        match self {
            Self::Lambert => 0,
            Self::Skin => 1,
            Self::Eye => 2,
        }
    }
}

/// One vertex of a surface (head space): 36 bytes, the layout `surface.vert` reads.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct SurfaceVertex {
    /// Position (m, head space).
    pub position: [f32; 3],
    /// Unit normal (head space).
    pub normal: [f32; 3],
    /// Texture coordinate with image rows top-down (an OBJ's `(u, 1 - v)`).
    pub uv: [f32; 2],
    /// Curvature 1/r (1/m), the skin table's second axis.
    pub curvature_per_m: f32,
}
