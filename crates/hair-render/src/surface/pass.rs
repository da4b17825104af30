//! The surface pass: one draw per surface into the main pass's colour and depth, each with its
//! textures, under its model's pipeline.

use std::collections::HashMap;
use std::sync::Arc;

use vk_core::access::AccessType;
use vk_core::pipeline::{BindingDesc, Blend, Bound, DescriptorKind, GraphicsPipeline, GraphicsPipelineDesc};
use vk_core::{vk, Context};

use super::{SurfaceModel, SurfaceVertex};
use crate::hair_pass::{FRAME_BINDING, OSM_BINDING_BASE};
use crate::shadow::OsmLookupKind;

/// Bindings of surface.vert + surface.frag, declared once: the frame block, the colour map,
/// the specular mask, the skin table, the surface shadow map, then the opacity maps from
/// [`OSM_BINDING_BASE`].
pub fn surface_bindings() -> Vec<BindingDesc> {
    let sampled = |binding, name| BindingDesc {
        binding,
        kind: DescriptorKind::CombinedImageSampler,
        name,
    };
    let mut b = vec![
        FRAME_BINDING,
        sampled(1, "surface_colour"),
        sampled(2, "surface_specular"),
        sampled(3, "skin_lut"),
        sampled(4, "surface_shadow_map"),
    ];
    b.extend(crate::shadow::gpu::lookup_bindings(OSM_BINDING_BASE));
    b
}

/// Push constants of surface.frag (`SurfacePush`, 96 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct SurfacePush {
    /// RGB: multiplies the colour map (linear); w: multiplies the specular mask.
    pub tint_specular: [f32; 4],
    /// The surface shadow map's world to light clip
    /// ([`super::shadow_map::SurfaceShadowFrame::world_to_clip`]).
    pub shadow_world_to_clip: [[f32; 4]; 4],
    /// x: the map's side (texels); y: depth bias (0..1 of the map's depth); z: how far the
    /// look-up point moves along the normal (m).
    pub shadow_params: [f32; 4],
}

impl SurfacePush {
    /// The push of a surface of `tint` and `specular_strength` shadowed through `frame`: a depth
    /// bias and normal offset of two texels.
    pub fn new(
        tint: [f32; 3],
        specular_strength: f32,
        frame: &super::shadow_map::SurfaceShadowFrame,
    ) -> Self {
        let side = super::shadow_map::SURFACE_SHADOW_MAP_SIDE as f32;
        let texel_m = 2.0 * frame.radius_m / side;
        Self {
            tint_specular: [tint[0], tint[1], tint[2], specular_strength],
            shadow_world_to_clip: frame.world_to_clip.to_cols_array_2d(),
            shadow_params: [side, 2.0 * texel_m / (2.0 * frame.radius_m), 2.0 * texel_m, 0.0],
        }
    }
}

/// What one surface draw binds.
pub struct SurfaceDraw<'a> {
    /// Frame uniforms (UBO).
    pub frame_ubo: vk::Buffer,
    /// The opacity maps, in SHADER_READ_ONLY_OPTIMAL.
    pub osm: &'a crate::shadow::gpu::OpacityMaps,
    /// [`SurfaceVertex`] buffer (every surface's vertices).
    pub vertex_buffer: vk::Buffer,
    /// u32 triangle indices (every surface's, into the one vertex buffer).
    pub index_buffer: vk::Buffer,
    /// This surface's first index and index count.
    pub indices: (u32, u32),
    /// Its model.
    pub model: SurfaceModel,
    /// Colour map, specular mask, skin table and surface shadow map views, with the sampler
    /// each is read through.
    pub textures: [(vk::ImageView, vk::Sampler); 4],
    /// Its tint and specular strength.
    pub push: SurfacePush,
}

/// The surface pass (one pipeline per shadow setting, look-up kind and model).
pub struct SurfacePass {
    ctx: Arc<Context>,
    color_format: vk::Format,
    depth_format: vk::Format,
    pipelines: HashMap<(bool, OsmLookupKind, SurfaceModel), GraphicsPipeline>,
}

impl SurfacePass {
    /// How [`Self::record`] reads the vertices.
    pub const VERTICES_ACCESS: AccessType = AccessType::VertexBuffer;
    /// How it reads the textures.
    pub const TEXTURE_ACCESS: AccessType = AccessType::FragmentShaderReadSampledImage;
    /// How its vertex stage reads the opacity maps (besides the fragment stage's reads).
    pub const VERTEX_SAMPLED_ACCESS: AccessType = AccessType::VertexShaderReadSampledImage;

    /// A pass drawing into `color_format` with depth test and write on `depth_format`.
    pub fn new(ctx: &Arc<Context>, color_format: vk::Format, depth_format: vk::Format) -> Self {
        Self {
            ctx: Arc::clone(ctx),
            color_format,
            depth_format,
            pipelines: HashMap::new(),
        }
    }

    fn pipeline(&mut self, key: (bool, OsmLookupKind, SurfaceModel)) -> vk_core::Result<&GraphicsPipeline> {
        if !self.pipelines.contains_key(&key) {
            let vb = [vk::VertexInputBindingDescription {
                binding: 0,
                stride: std::mem::size_of::<SurfaceVertex>() as u32,
                input_rate: vk::VertexInputRate::VERTEX,
            }];
            let attribute = |location, format, offset: usize| vk::VertexInputAttributeDescription {
                location,
                binding: 0,
                format,
                offset: offset as u32,
            };
            let va = [
                attribute(
                    0,
                    vk::Format::R32G32B32_SFLOAT,
                    std::mem::offset_of!(SurfaceVertex, position),
                ),
                attribute(
                    1,
                    vk::Format::R32G32B32_SFLOAT,
                    std::mem::offset_of!(SurfaceVertex, normal),
                ),
                attribute(
                    2,
                    vk::Format::R32G32_SFLOAT,
                    std::mem::offset_of!(SurfaceVertex, uv),
                ),
                attribute(
                    3,
                    vk::Format::R32_SFLOAT,
                    std::mem::offset_of!(SurfaceVertex, curvature_per_m),
                ),
            ];
            let bindings = surface_bindings();
            let (shadows, lookup, model) = key;
            let p = GraphicsPipeline::new(
                &self.ctx,
                &GraphicsPipelineDesc {
                    name: "surface",
                    vertex: crate::shaders::SURFACE_VERT,
                    fragment: crate::shaders::SURFACE_FRAG,
                    bindings: &bindings,
                    push_size: std::mem::size_of::<SurfacePush>() as u32,
                    vertex_bindings: &vb,
                    vertex_attributes: &va,
                    topology: vk::PrimitiveTopology::TRIANGLE_LIST,
                    primitive_restart: false,
                    color: &[(self.color_format, Blend::Opaque)],
                    depth_format: Some(self.depth_format),
                    depth_test: true,
                    depth_write: true,
                    // Open meshes show their inside (surface.frag flips the normal there).
                    cull: vk::CullModeFlags::NONE,
                    spec: &[
                        (0, u32::from(shadows)),
                        (1, model.spec_value()),
                        lookup.spec_constant(),
                    ],
                },
            )?;
            self.pipelines.insert(key, p);
        }
        Ok(&self.pipelines[&key])
    }

    /// Records one surface's draw inside an active dynamic-rendering scope. Reads the vertex and
    /// index buffers, the frame UBO, its textures and the opacity maps; writes colour and depth.
    pub fn record(
        &mut self,
        cmd: vk::CommandBuffer,
        shadows: bool,
        draw: &SurfaceDraw<'_>,
    ) -> vk_core::Result<()> {
        let key = (
            shadows,
            crate::hair_pass::lookup_kind_for(shadows, draw.osm),
            draw.model,
        );
        let ctx = Arc::clone(&self.ctx);
        let pipeline = self.pipeline(key)?;
        let mut resources = vec![Bound::Buffer(draw.frame_ubo)];
        resources.extend(
            draw.textures
                .iter()
                .map(|&(view, sampler)| Bound::Sampled(view, sampler)),
        );
        resources.extend(draw.osm.lookup_bound());
        pipeline.bind(cmd, &resources, bytemuck::bytes_of(&draw.push));
        let (first, count) = draw.indices;
        // SAFETY: inside dynamic rendering with the pipeline bound; buffers are live and the
        // index range lies in the index buffer (the caller's layout).
        unsafe {
            let d = ctx.device();
            d.cmd_bind_vertex_buffers(cmd, 0, &[draw.vertex_buffer], &[0]);
            d.cmd_bind_index_buffer(cmd, draw.index_buffer, 0, vk::IndexType::UINT32);
            d.cmd_draw_indexed(cmd, count, 1, first, 0, 0);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn surface_bindings_and_push_match_the_shaders() {
        let all = surface_bindings();
        // The vertex stage reads the frame block and the opacity maps (the hair's occlusion of
        // the environment, per vertex), not the surface's textures.
        let mut vertex = vec![all[0]];
        vertex.extend(crate::shadow::gpu::lookup_bindings(OSM_BINDING_BASE));
        vk_core::reflect::check_bindings(crate::shaders::SURFACE_VERT, &vertex).unwrap();
        vk_core::reflect::check_bindings(crate::shaders::SURFACE_FRAG, &all).unwrap();
        vk_core::reflect::check_struct(
            crate::shaders::SURFACE_FRAG,
            "SurfacePush",
            &[
                ("tint_specular", std::mem::offset_of!(SurfacePush, tint_specular)),
                (
                    "shadow_world_to_clip",
                    std::mem::offset_of!(SurfacePush, shadow_world_to_clip),
                ),
                ("shadow_params", std::mem::offset_of!(SurfacePush, shadow_params)),
            ],
            std::mem::size_of::<SurfacePush>(),
        )
        .unwrap();
        assert_eq!(std::mem::size_of::<SurfaceVertex>(), 36);
    }
}
