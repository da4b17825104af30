//! The build pass: the groom's lines into the 4 slice targets (additive, one rendering scope per
//! array layer of 16 planes), the opaque occluder (the head) into the occluder map (nearest
//! depth); for deep opacity maps first a pre-pass of the same lines into the first-depth map.
//! Shaders: `shaders/render/osm_build.vert`, `osm_build.frag`, `osm_occluder.vert`,
//! `osm_occluder.frag`, `osm_first_depth.frag` (the pre-pass, after `osm_build.vert`); CPU model:
//! [`crate::shadow::osm_cpu::OpacityFragments::rasterize`] and
//! [`crate::shadow::osm_cpu::OccluderMap`].

use std::sync::Arc;

use bytemuck::{Pod, Zeroable};
use glam::Mat4;
use vk_core::access::AccessType;
use vk_core::graph::{access, overwrite, FrameGraph, Use};
use vk_core::pipeline::{BindingDesc, Blend, Bound, DescriptorKind, GraphicsPipeline, GraphicsPipelineDesc};
use vk_core::rendering::{cleared_colour, cleared_depth};
use vk_core::{vk, Context};

use super::maps::{
    OpacityMaps, FIRST_DEPTH_FORMAT, OCCLUDER_CLEAR, OCCLUDER_DEPTH_FORMAT, OCCLUDER_FORMAT, SLICE_FORMAT,
    SLICE_TARGETS,
};
use super::volume::VolumeBuildPass;
use crate::shadow::{OsmUniforms, ShadowError};

/// The one binding of the occluder and first-depth passes: set 0, binding 0, the uniform block
/// `OsmBlock { OsmUniforms u; } osm` (the maps' uniform buffer).
pub const OSM_UNIFORM_BINDINGS: &[BindingDesc] = &[BindingDesc {
    binding: 0,
    kind: DescriptorKind::UniformBuffer,
    name: "osm",
}];

/// The bindings of the slice build (`osm_build.vert/.frag`): binding 0 the uniform block `osm`,
/// binding 1 the first-depth map `osm_first_depth` (read by deep planes).
pub const OSM_BUILD_BINDINGS: &[BindingDesc] = &[
    BindingDesc {
        binding: 0,
        kind: DescriptorKind::UniformBuffer,
        name: "osm",
    },
    BindingDesc {
        binding: 1,
        kind: DescriptorKind::CombinedImageSampler,
        name: "osm_first_depth",
    },
];

/// Push constants of the slice build, `OsmBuildPush` in `osm_build.frag` (64 bytes): the 16
/// planes of the layer a scope renders ([`OsmUniforms::build_layer_planes01`]), so the fragment
/// stage computes none of them.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct OsmBuildPush {
    /// Plane `depth01` of target `t` channel `c` in `[t][c]`; behind the texel's first hair depth
    /// for deep planes.
    pub planes01: [[f32; 4]; 4],
}

pub use crate::hair_vertex::HAIR_VERTEX_STRIDE;

/// Stride of the occluder vertex buffer, bytes: the surface pass's
/// [`SurfaceVertex`](crate::surface::SurfaceVertex) (position vec3 at 0); only the position is
/// read.
pub const OCCLUDER_VERTEX_STRIDE: u32 = std::mem::size_of::<crate::surface::SurfaceVertex>() as u32;

/// Vertex input of `osm_build.vert`: binding 0, stride [`HAIR_VERTEX_STRIDE`]; location 0 the
/// position (R32G32B32_SFLOAT at 0), location 1 the unit tangent (R32G32B32_SFLOAT at 16).
pub fn hair_vertex_input() -> (
    [vk::VertexInputBindingDescription; 1],
    [vk::VertexInputAttributeDescription; 2],
) {
    use crate::hair_vertex::{position_at, tangent_at};
    crate::hair_vertex::hair_vertex_input([position_at(0), tangent_at(1)])
}

/// Vertex input of `osm_occluder.vert`: binding 0, stride [`OCCLUDER_VERTEX_STRIDE`]; location 0
/// the model-space position (R32G32B32_SFLOAT at 0).
pub fn occluder_vertex_input() -> (
    [vk::VertexInputBindingDescription; 1],
    [vk::VertexInputAttributeDescription; 1],
) {
    (
        [vk::VertexInputBindingDescription {
            binding: 0,
            stride: OCCLUDER_VERTEX_STRIDE,
            input_rate: vk::VertexInputRate::VERTEX,
        }],
        [vk::VertexInputAttributeDescription {
            location: 0,
            binding: 0,
            format: vk::Format::R32G32B32_SFLOAT,
            offset: 0,
        }],
    )
}

/// Push constants of the occluder pass, `OccluderPush` in `osm_occluder.vert` (64 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct OccluderPush {
    /// Model to world, column-major (`mat4 model_to_world` at offset 0).
    pub model_to_world: [[f32; 4]; 4],
}

/// The groom as the build draws it.
#[derive(Debug, Clone, Copy)]
pub struct HairDraw {
    /// Render-hair vertices, stride [`HAIR_VERTEX_STRIDE`] (see [`hair_vertex_input`]), read as
    /// `AccessType::VertexBuffer`: the caller orders earlier writes before it.
    pub vertex_buffer: vk::Buffer,
    /// u32 line-list indices ([`crate::shadow::line_list_indices`]), `AccessType::IndexBuffer`.
    pub index_buffer: vk::Buffer,
    /// Number of indices (2 per segment); 0 draws nothing (the maps are still cleared).
    pub index_count: u32,
}

/// The opaque occluder (the head) as the build draws it: a triangle list.
#[derive(Debug, Clone, Copy)]
pub struct OccluderDraw {
    /// Vertices with the model-space position at offset 0, stride [`OCCLUDER_VERTEX_STRIDE`].
    pub vertex_buffer: vk::Buffer,
    /// u32 triangle-list indices.
    pub index_buffer: vk::Buffer,
    /// Number of indices; 0 draws nothing.
    pub index_count: u32,
    /// Model to world.
    pub model_to_world: Mat4,
}

/// The pipelines of the build.
pub struct OsmBuildPass {
    /// The slice build for uniform planes ([0]) and deep planes ([1]): osm_build.frag's
    /// `DEEP_PLANES` constant, so no branch hangs on the uniform block (lavapipe recompiles and
    /// leaks such shaders at every bind, issue 18).
    hair: [GraphicsPipeline; 2],
    occluder: GraphicsPipeline,
    first_depth: GraphicsPipeline,
    /// The density volume's compute build.
    volume: VolumeBuildPass,
}

impl OsmBuildPass {
    /// How the build reads the hair's render vertices and the head's vertices.
    pub const VERTICES_ACCESS: AccessType = AccessType::VertexBuffer;
    /// How it reads the hair's line indices.
    pub const INDICES_ACCESS: AccessType = AccessType::IndexBuffer;
    /// How the slice build reads the first-depth map.
    pub const FIRST_DEPTH_READ_ACCESS: AccessType = AccessType::FragmentShaderReadSampledImage;

    /// Builds the hair-lines pipeline (4 [`SLICE_FORMAT`] targets, additive) and the occluder
    /// pipeline ([`OCCLUDER_FORMAT`] target written opaquely under a LESS_OR_EQUAL depth test).
    pub fn new(ctx: &Arc<Context>) -> Result<Self, ShadowError> {
        let (hair_bindings, hair_attributes) = hair_vertex_input();
        let hair_pipeline = |deep: bool| {
            GraphicsPipeline::new(
                ctx,
                &GraphicsPipelineDesc {
                    name: "opacity maps: hair",
                    vertex: crate::shaders::OSM_BUILD_VERT,
                    fragment: crate::shaders::OSM_BUILD_FRAG,
                    bindings: OSM_BUILD_BINDINGS,
                    push_size: std::mem::size_of::<OsmBuildPush>() as u32,
                    vertex_bindings: &hair_bindings,
                    vertex_attributes: &hair_attributes,
                    topology: vk::PrimitiveTopology::LINE_LIST,
                    primitive_restart: false,
                    color: &[(SLICE_FORMAT, Blend::Additive); SLICE_TARGETS],
                    depth_format: None,
                    depth_test: false,
                    depth_write: false,
                    cull: vk::CullModeFlags::NONE,
                    spec: &[(0, u32::from(deep))],
                },
            )
        };
        let hair = [hair_pipeline(false)?, hair_pipeline(true)?];
        let (occ_bindings, occ_attributes) = occluder_vertex_input();
        let occluder = GraphicsPipeline::new(
            ctx,
            &GraphicsPipelineDesc {
                name: "opacity maps: occluder",
                vertex: crate::shaders::OSM_OCCLUDER_VERT,
                fragment: crate::shaders::OSM_OCCLUDER_FRAG,
                bindings: OSM_UNIFORM_BINDINGS,
                push_size: std::mem::size_of::<OccluderPush>() as u32,
                vertex_bindings: &occ_bindings,
                vertex_attributes: &occ_attributes,
                topology: vk::PrimitiveTopology::TRIANGLE_LIST,
                primitive_restart: false,
                color: &[(OCCLUDER_FORMAT, Blend::Opaque)],
                depth_format: Some(OCCLUDER_DEPTH_FORMAT),
                depth_test: true,
                depth_write: true,
                cull: vk::CullModeFlags::NONE,
                spec: &[],
            },
        )?;
        // The same lines as the slice build, keeping the nearest depth01 per texel exactly as
        // the occluder pass does for the head.
        let first_depth = GraphicsPipeline::new(
            ctx,
            &GraphicsPipelineDesc {
                name: "opacity maps: first depth",
                vertex: crate::shaders::OSM_BUILD_VERT,
                fragment: crate::shaders::OSM_FIRST_DEPTH_FRAG,
                bindings: OSM_UNIFORM_BINDINGS,
                push_size: 0,
                vertex_bindings: &hair_bindings,
                vertex_attributes: &hair_attributes,
                topology: vk::PrimitiveTopology::LINE_LIST,
                primitive_restart: false,
                color: &[(FIRST_DEPTH_FORMAT, Blend::Opaque)],
                depth_format: Some(OCCLUDER_DEPTH_FORMAT),
                depth_test: true,
                depth_write: true,
                cull: vk::CullModeFlags::NONE,
                spec: &[],
            },
        )?;
        Ok(Self {
            hair,
            occluder,
            first_depth,
            volume: VolumeBuildPass::new(ctx)?,
        })
    }

    /// What the deep maps' first-depth pre-pass ([`Self::record_first_depth`]) does to the
    /// maps, for a frame graph: both first-depth targets overwritten.
    pub fn first_depth_uses(maps: &OpacityMaps) -> Vec<Use> {
        maps.first_depth_targets()
            .iter()
            .map(|t| overwrite(t.image, t.access))
            .collect()
    }

    /// What the build ([`Self::record`]) does to the maps, for a frame graph: the first-depth map
    /// read (statically, whatever the planes), every build target cleared and redrawn; for a
    /// density volume only the occluder's targets (the volume's passes are
    /// [`VolumeBuildPass::splat_uses`] and [`VolumeBuildPass::sum_uses`]).
    pub fn build_uses(maps: &OpacityMaps) -> Vec<Use> {
        let first = access(maps.first_depth_image(), Self::FIRST_DEPTH_READ_ACCESS);
        let targets = maps.build_targets();
        let skip = if maps.is_volume() { SLICE_TARGETS } else { 0 };
        std::iter::once(first)
            .chain(targets.iter().skip(skip).map(|t| overwrite(t.image, t.access)))
            .collect()
    }

    /// The density volume's compute build.
    pub fn volume(&self) -> &VolumeBuildPass {
        &self.volume
    }

    /// The build as a renderer's frame records it, for a caller without one (tests, probes, the
    /// benchmark), through `graph` (the caller keeps it across builds: it knows the maps' last
    /// accesses): for deep planes ([`OpacityMaps::is_deep`]) the first-depth pre-pass, then the
    /// build, then an empty pass that leaves the maps readable as `then`
    /// (`FragmentShaderReadSampledImage` for the hair and head passes,
    /// `ComputeShaderReadSampledImage` for [`super::OsmProbe`]). The uniform block must have
    /// been written ([`OpacityMaps::write_uniforms`]) before the submission; the hair and
    /// occluder buffers uploaded before it. Record outside a rendering scope.
    #[allow(clippy::too_many_arguments)]
    pub fn record_in_graph(
        &self,
        ctx: &Context,
        cmd: vk::CommandBuffer,
        graph: &mut FrameGraph,
        maps: &OpacityMaps,
        hair: &HairDraw,
        occluder: Option<&OccluderDraw>,
        then: AccessType,
    ) {
        if maps.is_deep() {
            let uses = Self::first_depth_uses(maps);
            graph.pass(ctx, cmd, None, "opacity first depth", &uses, |pass| {
                self.record_first_depth(ctx, pass.cmd(), maps, hair)
            });
        }
        let uses = Self::build_uses(maps);
        graph.pass(ctx, cmd, None, "opacity maps", &uses, |pass| {
            self.record(ctx, pass.cmd(), maps, hair, occluder)
        });
        if maps.is_volume() {
            // The caller ordered the hair buffers' writes before this build.
            let uses = VolumeBuildPass::splat_uses(maps);
            graph.pass(ctx, cmd, None, "opacity volume", &uses, |pass| {
                self.volume.record_all(pass, maps, hair);
            });
        }
        let readers: Vec<Use> = maps
            .sampled_images()
            .into_iter()
            .map(|image| access(image, then))
            .collect();
        graph.pass(ctx, cmd, None, "opacity maps: readers", &readers, |_| {});
    }

    /// The deep maps' first-depth pre-pass alone: the hair lines into the first-depth map
    /// (cleared to +inf) under a depth test that keeps the nearest fragment. For a frame graph:
    /// [`OpacityMaps::first_depth_targets`] must be in their listed accesses; the build
    /// ([`Self::record`]) then reads the map as `FragmentShaderReadSampledImage`.
    pub fn record_first_depth(
        &self,
        ctx: &Context,
        cmd: vk::CommandBuffer,
        maps: &OpacityMaps,
        hair: &HairDraw,
    ) {
        let (area, viewport) = map_area(maps);
        let device = ctx.device();
        ctx.cmd_begin_label(cmd, "opacity maps: first depth");
        let colour = [cleared_colour(
            maps.first_depth_image().view(),
            [f32::INFINITY, 0.0, 0.0, 0.0],
        )];
        let depth = cleared_depth(maps.first_depth_depth_image().view());
        let rendering = vk::RenderingInfo::default()
            .render_area(area)
            .layer_count(1)
            .color_attachments(&colour)
            .depth_attachment(&depth);
        begin_map_scope(ctx, cmd, &rendering, area, viewport);
        if hair.index_count > 0 {
            self.first_depth
                .bind(cmd, &[Bound::Buffer(maps.uniform_buffer())], &[]);
            draw_lines(ctx, cmd, hair);
        }
        // SAFETY: closes the scope begun above.
        unsafe { device.cmd_end_rendering(cmd) };
        ctx.cmd_end_label(cmd);
    }

    /// The build's rendering scopes alone (clears and draws: one per build layer in use, then the
    /// occluder; see [`Self::record_in_graph`]), for a frame graph that derives the barriers: the slice
    /// targets must be in [`AccessType::ColorAttachmentReadWrite`], the occluder in
    /// [`AccessType::ColorAttachmentWrite`], its depth buffer in
    /// [`AccessType::DepthAttachmentWrite`] and the first-depth map in
    /// `FragmentShaderReadSampledImage` when it runs; the caller orders later reads after it.
    pub fn record(
        &self,
        ctx: &Context,
        cmd: vk::CommandBuffer,
        maps: &OpacityMaps,
        hair: &HairDraw,
        occluder: Option<&OccluderDraw>,
    ) {
        let occ = maps.occluder_image();
        let depth = maps.occluder_depth_image();
        let (area, viewport) = map_area(maps);
        let device = ctx.device();
        let uniforms = [Bound::Buffer(maps.uniform_buffer())];
        let build_bound = [
            Bound::Buffer(maps.uniform_buffer()),
            Bound::Sampled(maps.first_depth_image().view(), maps.sampler()),
        ];

        // Written before the submission (see `record`); an unwritten block marks every plane
        // unused.
        let block = maps.uniforms().copied().unwrap_or_else(OsmUniforms::zeroed);
        ctx.cmd_begin_label(cmd, "opacity maps: hair");
        // A density volume is splatted by compute instead (VolumeBuildPass).
        let layers = if maps.is_volume() { 0 } else { maps.layers_in_use() };
        for layer in 0..layers {
            // A missing layer view (past the allocated layers) is refused by write_uniforms, so
            // the null fallback is never recorded.
            let slice_attachments: Vec<_> = maps
                .slice_images()
                .iter()
                .map(|image| {
                    cleared_colour(image.layer_view(layer).unwrap_or(vk::ImageView::null()), [0.0; 4])
                })
                .collect();
            let rendering = vk::RenderingInfo::default()
                .render_area(area)
                .layer_count(1)
                .color_attachments(&slice_attachments);
            begin_map_scope(ctx, cmd, &rendering, area, viewport);
            if hair.index_count > 0 {
                let push = OsmBuildPush {
                    planes01: block.build_layer_planes01(layer),
                };
                self.hair[usize::from(maps.is_deep())].bind(cmd, &build_bound, bytemuck::bytes_of(&push));
                draw_lines(ctx, cmd, hair);
            }
            // SAFETY: closes the scope begun above.
            unsafe { device.cmd_end_rendering(cmd) };
        }
        ctx.cmd_end_label(cmd);

        ctx.cmd_begin_label(cmd, "opacity maps: occluder");
        let occ_attachment = [cleared_colour(occ.view(), [OCCLUDER_CLEAR, 0.0, 0.0, 0.0])];
        let depth_attachment = cleared_depth(depth.view());
        let rendering = vk::RenderingInfo::default()
            .render_area(area)
            .layer_count(1)
            .color_attachments(&occ_attachment)
            .depth_attachment(&depth_attachment);
        begin_map_scope(ctx, cmd, &rendering, area, viewport);
        if let Some(o) = occluder.filter(|o| o.index_count > 0) {
            let push = OccluderPush {
                model_to_world: o.model_to_world.to_cols_array_2d(),
            };
            self.occluder.bind(cmd, &uniforms, bytemuck::bytes_of(&push));
            // SAFETY: inside the rendering scope with the pipeline bound; the caller's buffers
            // are live and hold index_count u32 indices into the vertex buffer.
            unsafe {
                device.cmd_bind_vertex_buffers(cmd, 0, &[o.vertex_buffer], &[0]);
                device.cmd_bind_index_buffer(cmd, o.index_buffer, 0, vk::IndexType::UINT32);
                device.cmd_draw_indexed(cmd, o.index_count, 1, 0, 0, 0);
            }
        }
        // SAFETY: closes the scope begun above.
        unsafe { device.cmd_end_rendering(cmd) };
        ctx.cmd_end_label(cmd);
    }
}

/// Render area and viewport of the maps (R x R, depth 0..1).
fn map_area(maps: &OpacityMaps) -> (vk::Rect2D, vk::Viewport) {
    let r = maps.map_size();
    (
        vk::Rect2D {
            offset: vk::Offset2D::default(),
            extent: vk::Extent2D { width: r, height: r },
        },
        vk::Viewport {
            x: 0.0,
            y: 0.0,
            width: r as f32,
            height: r as f32,
            min_depth: 0.0,
            max_depth: 1.0,
        },
    )
}

/// Begins a rendering scope over the maps with the viewport and scissor set.
fn begin_map_scope(
    ctx: &Context,
    cmd: vk::CommandBuffer,
    rendering: &vk::RenderingInfo<'_>,
    area: vk::Rect2D,
    viewport: vk::Viewport,
) {
    let device = ctx.device();
    // SAFETY: the callers record outside a rendering scope, with the attachments in the layouts
    // `rendering` names (their barriers, or the frame graph's).
    unsafe {
        device.cmd_begin_rendering(cmd, rendering);
        device.cmd_set_viewport(cmd, 0, &[viewport]);
        device.cmd_set_scissor(cmd, 0, &[area]);
    }
}

/// Draws the groom's lines with the bound pipeline.
fn draw_lines(ctx: &Context, cmd: vk::CommandBuffer, hair: &HairDraw) {
    let device = ctx.device();
    // SAFETY: inside a rendering scope with a line-list pipeline bound; the caller's buffers are
    // live and hold index_count u32 indices into the vertex buffer.
    unsafe {
        device.cmd_set_line_width(cmd, 1.0);
        device.cmd_bind_vertex_buffers(cmd, 0, &[hair.vertex_buffer], &[0]);
        device.cmd_bind_index_buffer(cmd, hair.index_buffer, 0, vk::IndexType::UINT32);
        device.cmd_draw_indexed(cmd, hair.index_count, 1, 0, 0, 0);
    }
}
