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
use vk_core::graph::{access, overwrite, PassScope, Target, Use};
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
}

impl ResolveState {
    /// Pipelines and the shaded-colour buffer for `vertex_count` render vertices.
    pub(in crate::renderer) fn new(
        ctx: &Arc<Context>,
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
        Ok(Self {
            shade_pass: HairShadePass::new(ctx),
            list_pass: HairListPass::new(ctx, color_format, depth_format)
                .context("fragment-list pipelines")?,
            resolve_pass: HairResolvePass::new(ctx, color_format),
            shaded,
            lists: None,
        })
    }

    /// The lists' counter, pool and heads image as `access` (overwritten when `clear`);
    /// nothing before they are allocated.
    pub(in crate::renderer) fn list_uses(&self, access: AccessType, clear: bool) -> Vec<Use> {
        let Some(lists) = &self.lists else {
            return Vec::new();
        };
        let (count, nodes, heads) = lists.resources();
        let targets: [Target; 3] = [count.into(), nodes.into(), heads.into()];
        let declare = if clear { overwrite } else { vk_core::graph::access };
        targets.into_iter().map(|t| declare(t, access)).collect()
    }

    /// The lists for a `width` x `height` target with `fragments_per_pixel` of room, allocated
    /// when missing or of another size (the graph tracks the new ones from their first use).
    fn ensure_lists(
        &mut self,
        ctx: &Arc<Context>,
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
            access(r.geom.buffers.vertices(), HairShadePass::VERTICES_ACCESS),
            overwrite(&r.main.resolve.shaded, HairShadePass::SHADED_ACCESS),
            access(&r.main.frame_ubo, AccessType::ComputeShaderReadUniformBuffer),
            access(&r.tables.ubo, AccessType::ComputeShaderReadUniformBuffer),
        ];
        uses.extend(super::shading_reads(
            r,
            HairShadePass::SAMPLED_ACCESS,
            HairShadePass::DUAL_TABLE_ACCESS,
        ));
        uses
    }

    fn record(&self, r: &mut Renderer, scope: &mut PassScope<'_>, _: &FrameInputs) -> anyhow::Result<()> {
        let cmd = scope.cmd();
        let dispatch = HairShadeDispatch {
            frame_ubo: scope.buffer(&r.main.frame_ubo),
            marschner_ubo: scope.buffer(&r.tables.ubo),
            luts: &r.tables.luts,
            osm: &r.shadows.maps,
            vertices: scope.buffer(r.geom.buffers.vertices()),
            shaded: scope.buffer(&r.main.resolve.shaded),
            vertex_count: r.geom.drawn_vertex_count(),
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
        r.main.resolve.ensure_lists(&ctx, w, h, fpp)
    }

    fn uses(&self, r: &Renderer, _: &FrameInputs) -> Vec<Use> {
        r.main.resolve.list_uses(FragmentLists::CLEAR_ACCESS, true)
    }

    fn record(&self, r: &mut Renderer, scope: &mut PassScope<'_>, _: &FrameInputs) -> anyhow::Result<()> {
        let cmd = scope.cmd();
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
        uses.extend(r.main.resolve.list_uses(FragmentLists::RESOLVE_ACCESS, false));
        uses
    }

    fn record(&self, r: &mut Renderer, scope: &mut PassScope<'_>, f: &FrameInputs) -> anyhow::Result<()> {
        let cmd = scope.cmd();
        super::record_over_colour(r, cmd, f, |r, cmd| {
            let k = r.scene.render.resolve_k;
            let state = &mut r.main.resolve;
            let lists = state.lists.as_ref().context("fragment lists not allocated")?;
            state.resolve_pass.record(cmd, k, lists).context("resolve")
        })
    }
}
