//! The resolve path of the main pass, which shades once per render vertex and sorts per pixel:
//! 1. [`HairShadePass`] (`hair_shade.comp`): `hair_shading.glsl`, the forward pass's own
//!    shading function, once per render vertex into a colour buffer;
//! 2. [`HairListPass`] (`hair_list.vert|frag`): the hair lines with those colours interpolated,
//!    every fragment in front of the head appended to its pixel's list
//!    ([`crate::fragment_list`]), nothing shaded, nothing blended;
//! 3. [`HairResolvePass`] (`fullscreen.vert`, `hair_resolve.frag`): per pixel the K nearest
//!    fragments composited exactly in depth order, the rest approximated order-independently,
//!    blended over the head.
//!
//! [`HairListPass::record_unsorted`] draws the same colours blended in draw order instead (what
//! the forward pass does), to measure what the sorting changes. CPU references: the f64
//! Marschner chain of the shading (`tests/tests/draws_gpu.rs` for the shading function), and
//! [`crate::fragment_list::CpuFragmentLists`] for the resolve.

use crate::fragment_list::{fragment_list_bindings, FragmentLists};
use crate::hair_pass::{hair_bindings, lookup_kind_for, shading_spec, HairVariant, FRAME_BINDING};
use crate::hair_vertex::{hair_vertex_input, position_at, HAIR_VERTEX_STRIDE};
use crate::push_constants::{push_size, HairListPush, HairResolvePush, HairShadePush};
use crate::shadow::OsmLookupKind;
use std::collections::HashMap;
use std::sync::Arc;
use vk_core::access::AccessType;
use vk_core::pipeline::{
    BindingDesc, Blend, Bound, ComputePipeline, DescriptorKind, GraphicsPipeline, GraphicsPipelineDesc,
};
use vk_core::{vk, Context};

/// Bytes of one shaded vertex (`vec4`: premultiplied colour through the film curve, coverage).
pub const SHADED_VERTEX_BYTES: u64 = 16;
/// Most fragments the resolve keeps sorted (its `K`; the insertion unrolls K steps).
pub const MAX_RESOLVE_K: u32 = 32;
/// Vertex attribute location of the shaded colour in hair_list.vert.
const SHADED_LOCATION: u32 = 4;

/// Bindings of hair_shade.comp: the shading's, then the render vertices (5) and the shaded
/// colours (6).
pub fn hair_shade_bindings() -> Vec<BindingDesc> {
    let mut b = hair_bindings();
    b.push(BindingDesc {
        binding: 5,
        kind: DescriptorKind::StorageBuffer,
        name: "render_vertices",
    });
    b.push(BindingDesc {
        binding: 6,
        kind: DescriptorKind::StorageBuffer,
        name: "shaded_vertices",
    });
    b
}

/// What one vertex-shading dispatch binds.
pub struct HairShadeDispatch<'a> {
    /// Frame uniforms (UBO).
    pub frame_ubo: vk::Buffer,
    /// MarschnerGpuParams (UBO).
    pub marschner_ubo: vk::Buffer,
    /// The lookup tables.
    pub luts: &'a crate::marschner::gpu_pass::MarschnerLuts,
    /// The opacity maps.
    pub osm: &'a crate::shadow::gpu::OpacityMaps,
    /// Render vertices ([`crate::hair_vertex::HairVertex`]).
    pub vertices: vk::Buffer,
    /// Output: [`SHADED_VERTEX_BYTES`] per vertex.
    pub shaded: vk::Buffer,
    /// Vertices to shade.
    pub vertex_count: u32,
}

/// Pass 1: the shading once per render vertex (one pipeline per variant, made on first use).
pub struct HairShadePass {
    ctx: Arc<Context>,
    pipelines: HashMap<(HairVariant, OsmLookupKind), ComputePipeline>,
}

impl HairShadePass {
    /// How it reads the render vertices.
    pub const VERTICES_ACCESS: AccessType = AccessType::ComputeShaderReadOther;
    /// How it writes the shaded colours.
    pub const SHADED_ACCESS: AccessType = AccessType::ComputeShaderWrite;
    /// How it reads the tables and the opacity maps.
    pub const SAMPLED_ACCESS: AccessType = AccessType::ComputeShaderReadSampledImage;
    /// How it reads the dual-scattering table.
    pub const DUAL_TABLE_ACCESS: AccessType = AccessType::ComputeShaderReadSampledImage;

    /// The pass (pipelines are built on first use).
    pub fn new(ctx: &Arc<Context>) -> Self {
        Self {
            ctx: Arc::clone(ctx),
            pipelines: HashMap::new(),
        }
    }

    /// Records the dispatch (64 vertices per group); the caller's graph orders its accesses.
    pub fn record(
        &mut self,
        cmd: vk::CommandBuffer,
        variant: HairVariant,
        d: &HairShadeDispatch<'_>,
    ) -> vk_core::Result<()> {
        if d.vertex_count == 0 {
            return Ok(());
        }
        let key = (variant, lookup_kind_for(variant.shadows, d.osm));
        if !self.pipelines.contains_key(&key) {
            let spec = shading_spec(variant, key.1);
            let p = ComputePipeline::new(
                &self.ctx,
                "hair shade",
                crate::shaders::HAIR_SHADE_COMP,
                &hair_shade_bindings(),
                push_size::<HairShadePush>(),
                &spec,
            )?;
            self.pipelines.insert(key, p);
        }
        let mut resources = vec![Bound::Buffer(d.frame_ubo), Bound::Buffer(d.marschner_ubo)];
        resources.extend(d.luts.shading_bound());
        // hair_bindings order: 0, 1, 2-4 tables, 7 the dual table, then the look-up at 8..14; 5
        // and 6 last.
        resources.extend(d.osm.lookup_bound());
        resources.push(Bound::Buffer(d.vertices));
        resources.push(Bound::Buffer(d.shaded));
        let groups = vk_core::group_count(d.vertex_count, 64);
        let push = HairShadePush {
            vertex_count: d.vertex_count,
        };
        self.pipelines[&key].dispatch_linear(cmd, &resources, bytemuck::bytes_of(&push), groups);
        Ok(())
    }
}

/// The vertex inputs of `hair_list.vert` (the list build, the unsorted blend and the k-buffer
/// build): positions from the render vertices at binding 0, the shaded colour at binding 1.
pub fn shaded_line_inputs() -> (
    [vk::VertexInputBindingDescription; 2],
    [vk::VertexInputAttributeDescription; 2],
) {
    let per_vertex = |binding, stride| vk::VertexInputBindingDescription {
        binding,
        stride,
        input_rate: vk::VertexInputRate::VERTEX,
    };
    let (_, [pos]) = hair_vertex_input([position_at(0)]);
    let colour = vk::VertexInputAttributeDescription {
        location: SHADED_LOCATION,
        binding: 1,
        format: vk::Format::R32G32B32A32_SFLOAT,
        offset: 0,
    };
    (
        [
            per_vertex(0, HAIR_VERTEX_STRIDE),
            per_vertex(1, SHADED_VERTEX_BYTES as u32),
        ],
        [pos, colour],
    )
}

/// Bindings of the list build (hair_list.vert + hair_list.frag): the frame block and the lists.
pub fn hair_list_bindings() -> Vec<BindingDesc> {
    let mut b = vec![FRAME_BINDING];
    b.extend(fragment_list_bindings());
    b
}

/// What one list-build draw binds.
pub struct HairListDraw<'a> {
    /// Frame uniforms (UBO).
    pub frame_ubo: vk::Buffer,
    /// Render vertices (positions at binding 0).
    pub vertices: vk::Buffer,
    /// Shaded colours (binding 1).
    pub shaded: vk::Buffer,
    /// u32 line indices.
    pub index_buffer: vk::Buffer,
    /// Number of indices.
    pub index_count: u32,
    /// Ties the handles to the resources' lifetime.
    pub _resources: std::marker::PhantomData<&'a ()>,
}

/// Pass 2: the fragment-list build, and the unsorted blend of the same colours.
pub struct HairListPass {
    list: GraphicsPipeline,
    unsorted: GraphicsPipeline,
    ctx: Arc<Context>,
}

impl HairListPass {
    /// How it reads the render vertices and the shaded colours.
    pub const VERTICES_ACCESS: AccessType = AccessType::VertexBuffer;
    /// How it uses the colour attachment (not written by the list build; blended by the
    /// unsorted draw).
    pub const COLOR_ACCESS: AccessType = AccessType::ColorAttachmentReadWrite;
    /// How it uses the depth attachment (tested against the head's depth).
    pub const DEPTH_ACCESS: AccessType = AccessType::DepthAttachmentWrite;

    /// Both pipelines for `color_format` and `depth_format` targets.
    pub fn new(
        ctx: &Arc<Context>,
        color_format: vk::Format,
        depth_format: vk::Format,
    ) -> vk_core::Result<Self> {
        let (vb, va) = shaded_line_inputs();
        let make = |name: &str, fragment: &[u32], bindings: &[BindingDesc], push: u32, blend: Blend| {
            GraphicsPipeline::new(
                ctx,
                &GraphicsPipelineDesc {
                    name,
                    vertex: crate::shaders::HAIR_LIST_VERT,
                    fragment,
                    bindings,
                    push_size: push,
                    vertex_bindings: &vb,
                    vertex_attributes: &va,
                    topology: vk::PrimitiveTopology::LINE_LIST,
                    primitive_restart: false,
                    color: &[(color_format, blend)],
                    depth_format: Some(depth_format),
                    depth_test: true,
                    depth_write: false,
                    cull: vk::CullModeFlags::NONE,
                    spec: &[],
                },
            )
        };
        Ok(Self {
            list: make(
                "hair list",
                crate::shaders::HAIR_LIST_FRAG,
                &hair_list_bindings(),
                push_size::<HairListPush>(),
                Blend::NoWrite,
            )?,
            unsorted: make(
                "hair unsorted",
                crate::shaders::HAIR_VERTEX_COLOUR_FRAG,
                &[FRAME_BINDING],
                0,
                Blend::PremultipliedOver,
            )?,
            ctx: Arc::clone(ctx),
        })
    }

    fn draw_lines(&self, cmd: vk::CommandBuffer, d: &HairListDraw<'_>) {
        // SAFETY: inside dynamic rendering with a pipeline of this pass bound; buffers are live.
        unsafe {
            let dev = self.ctx.device();
            dev.cmd_set_line_width(cmd, 1.0);
            dev.cmd_bind_vertex_buffers(cmd, 0, &[d.vertices, d.shaded], &[0, 0]);
            dev.cmd_bind_index_buffer(cmd, d.index_buffer, 0, vk::IndexType::UINT32);
            dev.cmd_draw_indexed(cmd, d.index_count, 1, 0, 0, 0);
        }
    }

    /// Records the list build into `lists` (cleared before, [`FragmentLists::record_clear`])
    /// inside an active rendering scope (after the head's draw). The lists are used as
    /// [`FragmentLists::BUILD_ACCESS`].
    pub fn record(&self, cmd: vk::CommandBuffer, d: &HairListDraw<'_>, lists: &FragmentLists) {
        if d.index_count == 0 {
            return;
        }
        let mut resources = vec![Bound::Buffer(d.frame_ubo)];
        resources.extend(lists.bound());
        let push = HairListPush {
            capacity: lists.capacity(),
        };
        self.list.bind(cmd, &resources, bytemuck::bytes_of(&push));
        self.draw_lines(cmd, d);
    }

    /// Records the same colours blended unsorted ("over" in draw order) inside an active
    /// rendering scope; the lists are not touched.
    pub fn record_unsorted(&self, cmd: vk::CommandBuffer, d: &HairListDraw<'_>) {
        if d.index_count == 0 {
            return;
        }
        self.unsorted.bind(cmd, &[Bound::Buffer(d.frame_ubo)], &[]);
        self.draw_lines(cmd, d);
    }
}

/// A screen pass (`vertex` + `fragment`: `fullscreen.vert`'s one triangle, or
/// `kbuffer_rect.vert`'s rectangle, with `push_size` bytes of push constants and specialization
/// constant 0 = `k`) blended premultiplied "over" a `color_format` target: the resolves of the
/// list and k-buffer paths.
#[allow(clippy::too_many_arguments)]
pub(crate) fn screen_over_pipeline(
    ctx: &Arc<Context>,
    name: &str,
    vertex: &[u32],
    fragment: &[u32],
    push_size: u32,
    bindings: &[BindingDesc],
    color_format: vk::Format,
    k: u32,
) -> vk_core::Result<GraphicsPipeline> {
    GraphicsPipeline::new(
        ctx,
        &GraphicsPipelineDesc {
            name,
            vertex,
            fragment,
            bindings,
            push_size,
            vertex_bindings: &[],
            vertex_attributes: &[],
            topology: vk::PrimitiveTopology::TRIANGLE_LIST,
            primitive_restart: false,
            color: &[(color_format, Blend::PremultipliedOver)],
            depth_format: None,
            depth_test: false,
            depth_write: false,
            cull: vk::CullModeFlags::NONE,
            spec: &[(0, k)],
        },
    )
}

/// Pass 3: the per-pixel resolve (one pipeline per K, made on first use).
pub struct HairResolvePass {
    ctx: Arc<Context>,
    color_format: vk::Format,
    pipelines: HashMap<u32, GraphicsPipeline>,
}

impl HairResolvePass {
    /// How it uses the colour attachment (blended over what is there).
    pub const COLOR_ACCESS: AccessType = AccessType::ColorAttachmentReadWrite;

    /// A resolve into `color_format` targets.
    pub fn new(ctx: &Arc<Context>, color_format: vk::Format) -> Self {
        Self {
            ctx: Arc::clone(ctx),
            color_format,
            pipelines: HashMap::new(),
        }
    }

    /// Records the full-screen resolve with `k` fragments kept sorted (1..=[`MAX_RESOLVE_K`])
    /// inside an active rendering scope over the colour target (loaded, not cleared; no depth).
    /// The lists are read as [`FragmentLists::RESOLVE_ACCESS`].
    pub fn record(&mut self, cmd: vk::CommandBuffer, k: u32, lists: &FragmentLists) -> vk_core::Result<()> {
        let k = k.clamp(1, MAX_RESOLVE_K);
        if !self.pipelines.contains_key(&k) {
            let p = screen_over_pipeline(
                &self.ctx,
                "hair resolve",
                crate::shaders::FULLSCREEN_VERT,
                crate::shaders::HAIR_RESOLVE_FRAG,
                push_size::<HairResolvePush>(),
                &fragment_list_bindings(),
                self.color_format,
                k,
            )?;
            self.pipelines.insert(k, p);
        }
        let push = HairResolvePush {
            capacity: lists.capacity(),
        };
        self.pipelines[&k].bind(cmd, &lists.bound(), bytemuck::bytes_of(&push));
        // SAFETY: inside dynamic rendering with the pipeline bound; no vertex buffers needed.
        unsafe { self.ctx.device().cmd_draw(cmd, 3, 1, 0, 0) };
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fragment_list::FragmentNode;
    use std::mem::{offset_of, size_of};
    use vk_core::reflect::{check_bindings, check_struct};

    #[test]
    fn bindings_and_the_node_layout_match_the_shaders() {
        check_bindings(crate::shaders::HAIR_SHADE_COMP, &hair_shade_bindings()).unwrap();
        check_bindings(crate::shaders::HAIR_LIST_FRAG, &fragment_list_bindings()).unwrap();
        check_bindings(crate::shaders::HAIR_LIST_VERT, &[FRAME_BINDING]).unwrap();
        check_bindings(crate::shaders::HAIR_RESOLVE_FRAG, &fragment_list_bindings()).unwrap();
        check_struct(
            crate::shaders::HAIR_RESOLVE_FRAG,
            "FragmentNode",
            &[
                ("colour", offset_of!(FragmentNode, colour)),
                ("depth", offset_of!(FragmentNode, depth)),
                ("next", offset_of!(FragmentNode, next)),
            ],
            size_of::<FragmentNode>(),
        )
        .unwrap();
    }
}
