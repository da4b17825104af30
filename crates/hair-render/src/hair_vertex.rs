//! The render-hair vertex, the one home of its layout in hair-render: the struct the GPU groom
//! uploads, and the vertex input of both draws that read it (the hair pass and the
//! opacity-map build), derived from the struct's own offsets. hair-geom's `RenderVertex` writes
//! the same 32 bytes (hair-render does not depend on hair-geom):
//! `tests/tests/shadow_gpu.rs::render_vertex_layout_is_the_build_input` checks they agree.

use bytemuck::{Pod, Zeroable};
use std::mem::{offset_of, size_of};
use vk_core::vk;

/// One render-hair vertex, laid out as hair_geom's `RenderVertex` (32 bytes, std430): position
/// at 0, `s` at 12, unit tangent at 16, `hair_id` at 28.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct HairVertex {
    /// Position, metres.
    pub position: [f32; 3],
    /// 0 at the root, 1 at the tip.
    pub s: f32,
    /// Unit tangent (zero for a degenerate hair).
    pub tangent: [f32; 3],
    /// Hair index.
    pub hair_id: u32,
}

/// Stride of the hair vertex buffer, bytes.
pub const HAIR_VERTEX_STRIDE: u32 = size_of::<HairVertex>() as u32;

/// The vertex input of a hair draw reading `fields` of [`HairVertex`] (binding 0, per vertex):
/// `(location, format, byte offset)` each.
pub fn hair_vertex_input<const N: usize>(
    fields: [(u32, vk::Format, usize); N],
) -> (
    [vk::VertexInputBindingDescription; 1],
    [vk::VertexInputAttributeDescription; N],
) {
    (
        [vk::VertexInputBindingDescription {
            binding: 0,
            stride: HAIR_VERTEX_STRIDE,
            input_rate: vk::VertexInputRate::VERTEX,
        }],
        fields.map(|(location, format, offset)| vk::VertexInputAttributeDescription {
            location,
            binding: 0,
            format,
            offset: offset as u32,
        }),
    )
}

/// [`HairVertex::position`] as vertex attribute `location`.
pub const fn position_at(location: u32) -> (u32, vk::Format, usize) {
    (
        location,
        vk::Format::R32G32B32_SFLOAT,
        offset_of!(HairVertex, position),
    )
}

/// [`HairVertex::s`] as vertex attribute `location`.
pub const fn s_at(location: u32) -> (u32, vk::Format, usize) {
    (location, vk::Format::R32_SFLOAT, offset_of!(HairVertex, s))
}

/// [`HairVertex::tangent`] as vertex attribute `location`.
pub const fn tangent_at(location: u32) -> (u32, vk::Format, usize) {
    (
        location,
        vk::Format::R32G32B32_SFLOAT,
        offset_of!(HairVertex, tangent),
    )
}

/// [`HairVertex::hair_id`] as vertex attribute `location`.
pub const fn hair_id_at(location: u32) -> (u32, vk::Format, usize) {
    (location, vk::Format::R32_UINT, offset_of!(HairVertex, hair_id))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_layout_is_hair_geoms_32_bytes() {
        assert_eq!(HAIR_VERTEX_STRIDE, 32);
        assert_eq!(
            [position_at(0).2, s_at(0).2, tangent_at(0).2, hair_id_at(0).2],
            [0, 12, 16, 28]
        );
    }

    #[test]
    fn the_compute_passes_read_this_layout() {
        // Both take `RenderVertex` from shaders/common/render_vertex.glsl.
        for (name, spirv) in [
            ("hair_shade.comp", crate::shaders::HAIR_SHADE_COMP),
            ("hair_raster.comp", crate::shaders::HAIR_RASTER_COMP),
            ("osm_volume_splat.comp", crate::shaders::OSM_VOLUME_SPLAT_COMP),
        ] {
            vk_core::reflect::check_struct(
                spirv,
                "RenderVertex",
                &[
                    ("position", offset_of!(HairVertex, position)),
                    ("s", offset_of!(HairVertex, s)),
                    ("tangent", offset_of!(HairVertex, tangent)),
                    ("hair_id", offset_of!(HairVertex, hair_id)),
                ],
                size_of::<HairVertex>(),
            )
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        }
    }
}
