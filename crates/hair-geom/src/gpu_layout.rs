//! `#[repr(C)]` structs shared with `shaders/geom/*.comp` (std430) and builders of the GPU input
//! arrays. Every struct here is declared identically in `shaders/geom/geom_types.glsl`.
//!
//! Bindings (descriptor set 0; declared once in Rust as
//! [`crate::gpu::TESSELLATE_BINDINGS`] and [`crate::gpu::INTERPOLATE_BINDINGS`], checked against
//! the SPIR-V by reflection tests):
//! - `tessellate.comp`: binding 0 `GuidePositions { vec4 data[]; } guide_positions` (readonly,
//!   guide-major, xyz metres, w ignored), binding 1 `SmoothGuides { SmoothVertex data[]; }
//!   smooth_guides` (writeonly, guide-major, [`TessellatePush::points_per_hair`] per guide). Push
//!   constants [`TessellatePush`]. One invocation per output sample, `local_size_x = 64`;
//!   dispatch `ceil(guide_count * points_per_hair / 64)` groups.
//! - `interpolate.comp`: binding 0 `SmoothGuides { SmoothVertex data[]; } smooth_guides`
//!   (readonly, as written above), binding 1 `HairParams { HairInterpParams data[]; }
//!   hair_params` (readonly), binding 2 `RenderVertices { RenderVertex data[]; }
//!   render_vertices` (writeonly, hair-major). Push constants [`InterpolatePush`]. One
//!   invocation per render hair (it carries the across-strand frame from root to tip),
//!   `local_size_x = 64`; dispatch `ceil(hair_count / 64)` groups.

use bytemuck::{Pod, Zeroable};

use crate::interpolate::RenderVertex64;
use crate::tessellate::SmoothVertex64;
use crate::{GuideHairs, RenderHairLayout};

/// Workgroup size (x) of both geometry compute shaders.
pub const GEOM_WORKGROUP_SIZE: u32 = 64;

/// A tessellated guide sample, std430, 32 bytes: `vec4 position_u` (xyz metres, w = global curve
/// parameter u) at 0, `vec4 tangent` (xyz unit tangent, w = 0) at 16.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct SmoothVertex {
    /// Position xyz (metres) and u.
    pub position_u: [f32; 4],
    /// Unit tangent xyz and 0.
    pub tangent: [f32; 4],
}

/// A render-hair vertex, std430, 32 bytes: `vec3 position` (metres) at 0, `float s` (0 root .. 1
/// tip) at 12, `vec3 tangent` (unit) at 16, `uint hair_id` at 28.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct RenderVertex {
    /// Position, metres.
    pub position: [f32; 3],
    /// Parameter along the hair, 0 at the root, 1 at the tip.
    pub s: f32,
    /// Unit tangent.
    pub tangent: [f32; 3],
    /// Render hair index.
    pub hair_id: u32,
}

/// Per-render-hair interpolation inputs, std430, 48 bytes: `uvec4 guides` (xyz guide indices, w 0)
/// at 0, `vec4 weights` (xyz barycentric weights, w 0) at 16, `vec4 offset` (xy tip offset in
/// metres along the (e1, e2) frame of [`crate::interpolate`], zw 0) at 32.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct HairInterpParams {
    /// Guide indices (3 used).
    pub guides: [u32; 4],
    /// Barycentric weights (3 used).
    pub weights: [f32; 4],
    /// Tip offset across the strand, metres (2 used).
    pub offset: [f32; 4],
}

/// Push constants of `tessellate.comp`, 16 bytes: `uint guide_count` at 0,
/// `uint vertices_per_guide` at 4, `uint points_per_segment` at 8, `uint points_per_hair` at 12
/// (must equal `(vertices_per_guide - 1) * points_per_segment`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct TessellatePush {
    /// Number of guides.
    pub guide_count: u32,
    /// Vertices per guide (>= 2).
    pub vertices_per_guide: u32,
    /// Samples per Bezier segment (>= 1).
    pub points_per_segment: u32,
    /// Samples per guide.
    pub points_per_hair: u32,
}

/// Push constants of `interpolate.comp`, 16 bytes: `uint hair_count` at 0, `uint guide_count` at
/// 4, `uint points_per_hair` at 8 (>= 2), `uint kept_points` at 12.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct InterpolatePush {
    /// Number of render hairs.
    pub hair_count: u32,
    /// Number of guides (bounds the guide indices).
    pub guide_count: u32,
    /// Samples per smooth guide.
    pub points_per_hair: u32,
    /// Vertices per render hair, `2..=points_per_hair`: the curve level of detail's samples,
    /// the first `kept_points` entries of the sample map (`points_per_hair` with the identity
    /// map keeps every sample).
    pub kept_points: u32,
}

impl TessellatePush {
    /// Push constants for `guides` tessellated at `points_per_segment`.
    pub fn new(guides: &GuideHairs, points_per_segment: u32) -> Self {
        let n = guides.vertices_per_guide as u32;
        Self {
            guide_count: guides.guide_count() as u32,
            vertices_per_guide: n,
            points_per_segment,
            points_per_hair: n.saturating_sub(1) * points_per_segment,
        }
    }

    /// Workgroups to dispatch (rounded up).
    pub fn group_count(&self) -> u32 {
        vk_core::group_count(
            self.guide_count.saturating_mul(self.points_per_hair),
            GEOM_WORKGROUP_SIZE,
        )
    }
}

impl InterpolatePush {
    /// Workgroups to dispatch (rounded up): one invocation per render hair.
    pub fn group_count(&self) -> u32 {
        vk_core::group_count(self.hair_count, GEOM_WORKGROUP_SIZE)
    }
}

/// Guide vertices as `vec4` (xyz metres, w = 0 at roots and 1 elsewhere, TressFX-style inverse
/// mass; the geometry shaders ignore w), guide-major.
pub fn guide_positions_vec4(guides: &GuideHairs) -> Vec<[f32; 4]> {
    let n = guides.vertices_per_guide;
    guides
        .positions
        .iter()
        .enumerate()
        .map(|(i, p)| [p.x, p.y, p.z, if i % n == 0 { 0.0 } else { 1.0 }])
        .collect()
}

/// Per-hair interpolation parameters in layout order.
pub fn hair_interp_params(layout: &RenderHairLayout) -> Vec<HairInterpParams> {
    layout
        .hairs
        .iter()
        .map(|h| HairInterpParams {
            guides: [h.guides[0], h.guides[1], h.guides[2], 0],
            weights: [h.weights[0], h.weights[1], h.weights[2], 0.0],
            offset: [h.offset_tip_m.x, h.offset_tip_m.y, 0.0, 0.0],
        })
        .collect()
}

impl From<&SmoothVertex64> for SmoothVertex {
    fn from(v: &SmoothVertex64) -> Self {
        let (p, t) = (v.position.as_vec3(), v.tangent.as_vec3());
        Self {
            position_u: [p.x, p.y, p.z, v.u as f32],
            tangent: [t.x, t.y, t.z, 0.0],
        }
    }
}

impl From<&RenderVertex64> for RenderVertex {
    fn from(v: &RenderVertex64) -> Self {
        Self {
            position: v.position.as_vec3().to_array(),
            s: v.s as f32,
            tangent: v.tangent.as_vec3().to_array(),
            hair_id: v.hair_id,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::{offset_of, size_of};

    #[test]
    fn std430_sizes_and_offsets() {
        assert_eq!(size_of::<SmoothVertex>(), 32);
        assert_eq!(
            (
                offset_of!(SmoothVertex, position_u),
                offset_of!(SmoothVertex, tangent)
            ),
            (0, 16)
        );
        assert_eq!(size_of::<RenderVertex>(), 32);
        assert_eq!(
            [
                offset_of!(RenderVertex, position),
                offset_of!(RenderVertex, s),
                offset_of!(RenderVertex, tangent),
                offset_of!(RenderVertex, hair_id)
            ],
            [0, 12, 16, 28]
        );
        assert_eq!(size_of::<HairInterpParams>(), 48);
        assert_eq!(
            [
                offset_of!(HairInterpParams, guides),
                offset_of!(HairInterpParams, weights),
                offset_of!(HairInterpParams, offset)
            ],
            [0, 16, 32]
        );
        assert_eq!(size_of::<TessellatePush>(), 16);
        assert_eq!(offset_of!(TessellatePush, points_per_hair), 12);
        assert_eq!(size_of::<InterpolatePush>(), 16);
        assert_eq!(offset_of!(InterpolatePush, points_per_hair), 8);
    }

    #[test]
    fn dispatch_rounds_up() {
        // 762 guides x 30 = 22,860 samples: 357.19 groups -> 358.
        let p = TessellatePush {
            guide_count: 762,
            vertices_per_guide: 7,
            points_per_segment: 5,
            points_per_hair: 30,
        };
        assert_eq!(p.group_count(), 358);
        // 4,095 hairs (one invocation each): 63.98 -> 64.
        let q = InterpolatePush {
            hair_count: 4095,
            guide_count: 762,
            points_per_hair: 30,
            kept_points: 30,
        };
        assert_eq!(q.group_count(), 64);
    }

    #[test]
    fn guide_vec4_marks_roots() {
        let g = GuideHairs {
            vertices_per_guide: 2,
            positions: vec![glam::Vec3::ONE, glam::Vec3::X, glam::Vec3::Y, glam::Vec3::Z],
            root_normals: vec![glam::Vec3::Y; 2],
        };
        assert_eq!(
            guide_positions_vec4(&g),
            vec![
                [1.0, 1.0, 1.0, 0.0],
                [1.0, 0.0, 0.0, 1.0],
                [0.0, 1.0, 0.0, 0.0],
                [0.0, 0.0, 1.0, 1.0]
            ]
        );
        assert_eq!(TessellatePush::new(&g, 5).points_per_hair, 5);
    }
}
