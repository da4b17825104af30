//! The head pass: the head mesh, diffuse + specular skin, with the hair's shadow from the
//! opacity maps. Shaders: `shaders/render/head.vert`, `head.frag`.

use crate::hair_pass::{FRAME_BINDING, OSM_BINDING_BASE};
use crate::shadow::OsmLookupKind;
use std::collections::HashMap;
use std::sync::Arc;
use vk_core::access::AccessType;
use vk_core::pipeline::{BindingDesc, Blend, Bound, GraphicsPipeline, GraphicsPipelineDesc};
use vk_core::{vk, Context};

/// Interleaved head vertex: position then normal (head space, m).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct HeadVertex {
    /// Position (m, head space).
    pub position: [f32; 3],
    /// Unit normal (head space).
    pub normal: [f32; 3],
}

/// Bindings of head.vert + head.frag, declared once.
pub fn head_bindings() -> Vec<BindingDesc> {
    let mut b = vec![FRAME_BINDING];
    b.extend(crate::shadow::gpu::lookup_bindings(OSM_BINDING_BASE));
    b
}

/// What one head draw binds.
pub struct HeadDraw<'a> {
    /// Frame uniforms (UBO).
    pub frame_ubo: vk::Buffer,
    /// The opacity maps, in SHADER_READ_ONLY_OPTIMAL.
    pub osm: &'a crate::shadow::gpu::OpacityMaps,
    /// [`HeadVertex`] buffer.
    pub vertex_buffer: vk::Buffer,
    /// u32 triangle indices.
    pub index_buffer: vk::Buffer,
    /// Number of indices.
    pub index_count: u32,
}

/// The head pass (one pipeline per shadow setting).
pub struct HeadPass {
    ctx: Arc<Context>,
    color_format: vk::Format,
    depth_format: vk::Format,
    pipelines: HashMap<(bool, OsmLookupKind), GraphicsPipeline>,
}

impl HeadPass {
    /// How [`Self::record`] reads the head vertices.
    pub const VERTICES_ACCESS: AccessType = AccessType::VertexBuffer;

    /// A pass drawing into `color_format` with depth test and write on `depth_format`.
    pub fn new(ctx: &Arc<Context>, color_format: vk::Format, depth_format: vk::Format) -> Self {
        Self {
            ctx: Arc::clone(ctx),
            color_format,
            depth_format,
            pipelines: HashMap::new(),
        }
    }

    /// Records the draw inside an active dynamic-rendering scope. Reads the vertex/index
    /// buffers, the frame UBO and the opacity maps; writes colour and depth.
    pub fn record(
        &mut self,
        cmd: vk::CommandBuffer,
        shadows: bool,
        draw: &HeadDraw<'_>,
    ) -> vk_core::Result<()> {
        let key = (shadows, crate::hair_pass::lookup_kind_for(shadows, draw.osm));
        if !self.pipelines.contains_key(&key) {
            let vb = [vk::VertexInputBindingDescription {
                binding: 0,
                stride: std::mem::size_of::<HeadVertex>() as u32,
                input_rate: vk::VertexInputRate::VERTEX,
            }];
            let va = [
                vk::VertexInputAttributeDescription {
                    location: 0,
                    binding: 0,
                    format: vk::Format::R32G32B32_SFLOAT,
                    offset: std::mem::offset_of!(HeadVertex, position) as u32,
                },
                vk::VertexInputAttributeDescription {
                    location: 1,
                    binding: 0,
                    format: vk::Format::R32G32B32_SFLOAT,
                    offset: std::mem::offset_of!(HeadVertex, normal) as u32,
                },
            ];
            let bindings = head_bindings();
            let p = GraphicsPipeline::new(
                &self.ctx,
                &GraphicsPipelineDesc {
                    name: "head",
                    vertex: crate::shaders::HEAD_VERT,
                    fragment: crate::shaders::HEAD_FRAG,
                    bindings: &bindings,
                    push_size: 0,
                    vertex_bindings: &vb,
                    vertex_attributes: &va,
                    topology: vk::PrimitiveTopology::TRIANGLE_LIST,
                    primitive_restart: false,
                    color: &[(self.color_format, Blend::Opaque)],
                    depth_format: Some(self.depth_format),
                    depth_test: true,
                    depth_write: true,
                    cull: vk::CullModeFlags::BACK,
                    spec: &[(0, u32::from(shadows)), key.1.spec_constant()],
                },
            )?;
            self.pipelines.insert(key, p);
        }
        let mut resources = vec![Bound::Buffer(draw.frame_ubo)];
        resources.extend(draw.osm.lookup_bound());
        self.pipelines[&key].bind(cmd, &resources, &[]);
        // SAFETY: inside dynamic rendering with the pipeline bound; buffers are live.
        unsafe {
            let d = self.ctx.device();
            d.cmd_bind_vertex_buffers(cmd, 0, &[draw.vertex_buffer], &[0]);
            d.cmd_bind_index_buffer(cmd, draw.index_buffer, 0, vk::IndexType::UINT32);
            d.cmd_draw_indexed(cmd, draw.index_count, 1, 0, 0, 0);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn head_bindings_match_the_shaders() {
        let all = head_bindings();
        vk_core::reflect::check_bindings(crate::shaders::HEAD_VERT, &all[..1]).unwrap();
        vk_core::reflect::check_bindings(crate::shaders::HEAD_FRAG, &all).unwrap();
    }
}
