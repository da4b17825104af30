//! The resolve path's own passes (hair-render's `resolve`): the shading once per render vertex,
//! the fragment lists' clear, and after the main pass (which builds the lists, or blends the
//! same colours unsorted for `render.path = "vertex-unsorted"`) the per-pixel resolve. All
//! three follow the main pass's decision: they run when it redraws on a path that needs them.

use super::main_pass;
use super::{FrameInputs, FramePass};
use crate::renderer::plan::{Need, Plan};
use crate::renderer::{Renderer, PASS_LIST_CLEAR, PASS_MAIN, PASS_RESOLVE, PASS_SHADE};
use anyhow::Context as _;
use hair_render::fragment_list::FragmentLists;
use hair_render::resolve::{
    HairListPass, HairResolvePass, HairShadeDispatch, HairShadePass, SHADED_VERTEX_BYTES,
};
use std::sync::Arc;
use vk_core::access::AccessType;
use vk_core::graph::{access, overwrite, FrameGraph, ResourceId, Use};
use vk_core::{vk, Buffer, Context, MemoryLocation};

/// The resolve path's pipelines and buffers. The fragment pool is allocated on first use
/// (it is the one large buffer: 16 bytes x `render.fragments_per_pixel` per pixel).
pub(in crate::renderer) struct ResolveState {
    shade_pass: HairShadePass,
    pub(in crate::renderer) list_pass: HairListPass,
    resolve_pass: HairResolvePass,
    /// One premultiplied colour per render vertex.
    pub(in crate::renderer) shaded: Buffer,
    pub(in crate::renderer) lists: Option<FragmentLists>,
    pub(in crate::renderer) ids: ResolveIds,
}

/// The graph's names for the resolve path's resources.
pub(in crate::renderer) struct ResolveIds {
    pub(in crate::renderer) shaded: ResourceId,
    /// The lists' counter, pool and heads image (null handles until allocated).
    pub(in crate::renderer) lists: [ResourceId; 3],
}

impl ResolveState {
    /// Pipelines and the shaded-colour buffer for `vertex_count` render vertices.
    pub(in crate::renderer) fn new(
        ctx: &Arc<Context>,
        graph: &mut FrameGraph,
        vertex_count: u64,
        color_format: vk::Format,
        depth_format: vk::Format,
    ) -> anyhow::Result<Self> {
        let shaded = Buffer::new(
            ctx,
            "shaded render vertices",
            vertex_count.max(1) * SHADED_VERTEX_BYTES,
            vk::BufferUsageFlags::STORAGE_BUFFER
                | vk::BufferUsageFlags::VERTEX_BUFFER
                | vk::BufferUsageFlags::TRANSFER_SRC,
            MemoryLocation::GpuOnly,
        )?;
        let colour_range = vk::ImageSubresourceRange::default()
            .aspect_mask(vk::ImageAspectFlags::COLOR)
            .level_count(1)
            .layer_count(1);
        let ids = ResolveIds {
            shaded: graph.buffer("shaded render vertices", shaded.raw(), AccessType::Nothing),
            lists: [
                graph.buffer("fragment count", vk::Buffer::null(), AccessType::Nothing),
                graph.buffer("fragment nodes", vk::Buffer::null(), AccessType::Nothing),
                graph.image(
                    "fragment heads",
                    vk::Image::null(),
                    colour_range,
                    AccessType::Nothing,
                ),
            ],
        };
        Ok(Self {
            shade_pass: HairShadePass::new(ctx),
            list_pass: HairListPass::new(ctx, color_format, depth_format)
                .context("fragment-list pipelines")?,
            resolve_pass: HairResolvePass::new(ctx, color_format),
            shaded,
            lists: None,
            ids,
        })
    }

    /// The lists for a `width` x `height` target with `fragments_per_pixel` of room, allocated
    /// (and bound in the graph) when missing or of another size.
    fn ensure_lists(
        &mut self,
        ctx: &Arc<Context>,
        graph: &mut FrameGraph,
        width: u32,
        height: u32,
        fragments_per_pixel: u32,
    ) -> anyhow::Result<()> {
        let capacity = u64::from(width) * u64::from(height) * u64::from(fragments_per_pixel);
        let fits = self
            .lists
            .as_ref()
            .is_some_and(|l| l.size() == (width, height) && u64::from(l.capacity()) == capacity);
        if fits {
            return Ok(());
        }
        // The old pool (if any) may still be read by a frame in flight: the caller finished it.
        let lists = FragmentLists::new(ctx, width, height, fragments_per_pixel).context("fragment lists")?;
        let (count, nodes, heads) = lists.resources();
        graph.rebind_buffer(self.ids.lists[0], count.raw(), AccessType::Nothing);
        graph.rebind_buffer(self.ids.lists[1], nodes.raw(), AccessType::Nothing);
        graph.rebind_image(
            self.ids.lists[2],
            heads.raw(),
            heads.full_range(),
            AccessType::Nothing,
        );
        self.lists = Some(lists);
        Ok(())
    }
}

/// Pass 1: the shading once per render vertex.
pub(super) struct ShadeVertices;

impl FramePass for ShadeVertices {
    fn name(&self) -> &'static str {
        PASS_SHADE
    }

    fn plan(&self, _: &mut Renderer, _: &Plan) -> anyhow::Result<Need> {
        Ok(Need::Follows(PASS_MAIN))
    }

    fn uses(&self, r: &Renderer, _: &FrameInputs) -> Vec<Use> {
        let mut uses = vec![
            access(r.geom.ids.vertices, HairShadePass::VERTICES_ACCESS),
            overwrite(r.main.resolve.ids.shaded, HairShadePass::SHADED_ACCESS),
        ];
        uses.extend(super::shading_reads(
            r,
            HairShadePass::SAMPLED_ACCESS,
            HairShadePass::DUAL_TABLE_ACCESS,
        ));
        uses
    }

    fn record(&self, r: &mut Renderer, cmd: vk::CommandBuffer, _: &FrameInputs) -> anyhow::Result<()> {
        let dispatch = HairShadeDispatch {
            frame_ubo: r.main.frame_ubo.raw(),
            marschner_ubo: r.tables.ubo.raw(),
            luts: &r.tables.luts,
            osm: &r.shadows.maps,
            vertices: r.geom.buffers.vertices().raw(),
            shaded: r.main.resolve.shaded.raw(),
            vertex_count: r.geom.buffers.counts().vertex_count(),
        };
        let variant = main_pass::hair_variant(r);
        r.main
            .resolve
            .shade_pass
            .record(cmd, variant, &dispatch)
            .context("vertex shading")
    }
}

/// Pass 2: the lists emptied before the main pass appends to them.
pub(super) struct ClearLists;

impl FramePass for ClearLists {
    fn name(&self) -> &'static str {
        PASS_LIST_CLEAR
    }

    fn plan(&self, _: &mut Renderer, _: &Plan) -> anyhow::Result<Need> {
        Ok(Need::Follows(PASS_MAIN))
    }

    fn prepare(&self, r: &mut Renderer) -> anyhow::Result<()> {
        let (w, h, fpp) = (
            r.targets.width,
            r.targets.height,
            r.scene.render.fragments_per_pixel,
        );
        let ctx = Arc::clone(&r.ctx);
        r.main.resolve.ensure_lists(&ctx, &mut r.graph, w, h, fpp)
    }

    fn uses(&self, r: &Renderer, _: &FrameInputs) -> Vec<Use> {
        r.main
            .resolve
            .ids
            .lists
            .iter()
            .map(|id| overwrite(*id, FragmentLists::CLEAR_ACCESS))
            .collect()
    }

    fn record(&self, r: &mut Renderer, cmd: vk::CommandBuffer, _: &FrameInputs) -> anyhow::Result<()> {
        let lists = r
            .main
            .resolve
            .lists
            .as_ref()
            .context("fragment lists not allocated")?;
        lists.record_clear(&r.ctx, cmd);
        Ok(())
    }
}

/// Pass 3 (after the main pass): each pixel's list composited over the head.
pub(super) struct Resolve;

impl FramePass for Resolve {
    fn name(&self) -> &'static str {
        PASS_RESOLVE
    }

    fn plan(&self, r: &mut Renderer, plan: &Plan) -> anyhow::Result<Need> {
        Ok(if r.main.skip_resolve {
            Need::Skip("left out for a reference of what lies under the hair".into())
        } else if plan.runs(PASS_MAIN) {
            Need::Run(format!(
                "the main pass built the lists (K = {})",
                r.scene.render.resolve_k
            ))
        } else {
            Need::Skip("the main pass keeps its image".into())
        })
    }

    fn uses(&self, r: &Renderer, f: &FrameInputs) -> Vec<Use> {
        let mut uses = vec![access(f.target_ids(r).0, HairResolvePass::COLOR_ACCESS)];
        uses.extend(
            r.main
                .resolve
                .ids
                .lists
                .iter()
                .map(|id| access(*id, FragmentLists::RESOLVE_ACCESS)),
        );
        uses
    }

    fn record(&self, r: &mut Renderer, cmd: vk::CommandBuffer, f: &FrameInputs) -> anyhow::Result<()> {
        super::record_over_colour(r, cmd, f, |r, cmd| {
            let k = r.scene.render.resolve_k;
            let state = &mut r.main.resolve;
            let lists = state.lists.as_ref().context("fragment lists not allocated")?;
            state.resolve_pass.record(cmd, k, lists).context("resolve")
        })
    }
}
