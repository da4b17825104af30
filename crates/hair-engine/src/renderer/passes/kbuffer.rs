//! The k-buffer path's own passes (hair-render's `kbuffer`): the slots' clear before the main
//! pass (which then draws only the head, keeping its depth), the build of the K nearest and the
//! tail over that depth (drawn as lines, or stepped by the compute rasterizer for
//! `render.raster = "compute"`), and the resolve over the colour target. The shading once per
//! render vertex is the resolve path's pass. All three follow the main pass's decision.

use super::{FrameInputs, FramePass};
use crate::renderer::plan::{Need, Plan};
use crate::renderer::{Renderer, PASS_KBUFFER, PASS_KBUFFER_CLEAR, PASS_KBUFFER_RESOLVE, PASS_MAIN};
use crate::scene::RasterKey;
use anyhow::Context as _;
use hair_render::kbuffer::{HairKBufferPass, KBuffer, KBufferResolvePass, KRaster};
use hair_render::kbuffer_raster::{HairRasterDispatch, HairRasterPass};
use hair_render::resolve::{HairListDraw, HairListPass};
use std::sync::Arc;
use vk_core::access::AccessType;
use vk_core::graph::{access, overwrite, PassScope, Use};
use vk_core::{vk, Context};

/// The k-buffer path's pipelines and storage (allocated on first use, and again when the
/// target size or K changes).
pub(in crate::renderer) struct KBufferState {
    build_pass: HairKBufferPass,
    raster_pass: HairRasterPass,
    resolve_pass: KBufferResolvePass,
    pub(in crate::renderer) kbuffer: Option<KBuffer>,
}

/// The k-buffer's rasterizer for the scene's `render.raster`.
fn raster_of(r: &Renderer) -> KRaster {
    match r.raster() {
        RasterKey::Hardware => KRaster::Hardware,
        RasterKey::Compute | RasterKey::ComputeAa => KRaster::Compute,
    }
}

impl KBufferState {
    /// The pipelines (made on first use) for `color_format` and `depth_format` targets.
    pub(in crate::renderer) fn new(
        ctx: &Arc<Context>,
        color_format: vk::Format,
        depth_format: vk::Format,
    ) -> anyhow::Result<Self> {
        Ok(Self {
            build_pass: HairKBufferPass::new(ctx, depth_format),
            raster_pass: HairRasterPass::new(ctx).context("hair raster pass")?,
            resolve_pass: KBufferResolvePass::new(ctx, color_format),
            kbuffer: None,
        })
    }

    /// The storage for `width` x `height` with `k` slots for `raster`, allocated when missing
    /// or of another shape (the graph tracks the new one from its first use).
    fn ensure(
        &mut self,
        ctx: &Arc<Context>,
        width: u32,
        height: u32,
        k: u32,
        raster: KRaster,
    ) -> anyhow::Result<()> {
        let fits = |kb: &KBuffer| kb.shape() == (width, height, k) && kb.raster() == raster;
        if self.kbuffer.as_ref().is_some_and(fits) {
            return Ok(());
        }
        // The old storage (if any) may still be read by a frame in flight: the caller finished it.
        let kb = KBuffer::new(ctx, width, height, k, raster).context("k-buffer")?;
        self.kbuffer = Some(kb);
        Ok(())
    }

    fn get(&self) -> anyhow::Result<&KBuffer> {
        self.kbuffer.as_ref().context("k-buffer not allocated")
    }

    /// The slots and the tail target, once allocated.
    fn storage(&self) -> Option<(&vk_core::Buffer, &vk_core::Image)> {
        self.kbuffer.as_ref().map(|kb| kb.resources())
    }
}

/// Pass 1 (before the main pass): every slot emptied.
pub(super) struct ClearKBuffer;

impl FramePass for ClearKBuffer {
    fn name(&self) -> &'static str {
        PASS_KBUFFER_CLEAR
    }

    fn plan(&self, _: &mut Renderer, _: &Plan) -> anyhow::Result<Need> {
        Ok(Need::Follows(PASS_MAIN))
    }

    fn prepare(&self, r: &mut Renderer) -> anyhow::Result<()> {
        let (w, h, k) = (r.targets.width, r.targets.height, r.scene.render.resolve_k);
        let ctx = Arc::clone(&r.ctx);
        let raster = raster_of(r);
        r.main.kbuffer.ensure(&ctx, w, h, k, raster)
    }

    fn uses(&self, r: &Renderer, _: &FrameInputs) -> Vec<Use> {
        let slots = r.main.kbuffer.storage().map(|(slots, _)| slots);
        slots
            .map(|s| overwrite(s, KBuffer::CLEAR_ACCESS))
            .into_iter()
            .collect()
    }

    fn record(&self, r: &mut Renderer, scope: &mut PassScope<'_>, _: &FrameInputs) -> anyhow::Result<()> {
        let cmd = scope.cmd();
        r.main.kbuffer.get()?.record_clear(&r.ctx, cmd);
        Ok(())
    }
}

/// Pass 2 (after the main pass drew the head): the K nearest and the tail.
pub(super) struct BuildKBuffer;

impl FramePass for BuildKBuffer {
    fn name(&self) -> &'static str {
        PASS_KBUFFER
    }

    fn plan(&self, r: &mut Renderer, plan: &Plan) -> anyhow::Result<Need> {
        Ok(if plan.runs(PASS_MAIN) {
            Need::Run(format!(
                "the main pass drew the head (K = {})",
                r.scene.render.resolve_k
            ))
        } else {
            Need::Skip("the main pass keeps its image".into())
        })
    }

    fn uses(&self, r: &Renderer, f: &FrameInputs) -> Vec<Use> {
        let (_, depth) = f.target_ids(r);
        // Allocated by the clear's prepare (record refuses to run without it).
        let Some((slots, sum)) = r.main.kbuffer.storage() else {
            return Vec::new();
        };
        if raster_of(r) == KRaster::Compute {
            let read = HairRasterPass::VERTICES_ACCESS;
            return vec![
                access(depth, HairRasterPass::DEPTH_ACCESS),
                access(r.geom.buffers.vertices(), read),
                access(&r.main.resolve.shaded, read),
                access(r.geom.indices(), read),
                access(&r.main.frame_ubo, AccessType::ComputeShaderReadUniformBuffer),
                access(slots, HairRasterPass::KBUFFER_ACCESS),
            ];
        }
        let mut uses = vec![
            access(depth, HairKBufferPass::DEPTH_ACCESS),
            access(r.geom.buffers.vertices(), HairKBufferPass::VERTICES_ACCESS),
            access(&r.main.resolve.shaded, HairListPass::VERTICES_ACCESS),
            access(r.geom.indices(), AccessType::IndexBuffer),
            access(slots, KBuffer::BUILD_ACCESS),
            overwrite(sum, KBuffer::TAIL_BUILD_ACCESS),
        ];
        uses.extend(super::draw_uniforms(&r.main.frame_ubo));
        uses
    }

    fn record(&self, r: &mut Renderer, scope: &mut PassScope<'_>, f: &FrameInputs) -> anyhow::Result<()> {
        let cmd = scope.cmd();
        let (_, depth_view) = f.target_views(r);
        let kb = r
            .main
            .kbuffer
            .kbuffer
            .as_ref()
            .context("k-buffer not allocated")?;
        if kb.raster() == KRaster::Compute {
            let dispatch = HairRasterDispatch {
                frame_ubo: scope.buffer(&r.main.frame_ubo),
                vertices: scope.buffer(r.geom.buffers.vertices()),
                shaded: scope.buffer(&r.main.resolve.shaded),
                index_buffer: scope.buffer(r.geom.indices()),
                index_count: r.geom.drawn_index_count(),
                head_depth: depth_view,
                split: r.raster() == RasterKey::ComputeAa,
            };
            return r
                .main
                .kbuffer
                .raster_pass
                .record(cmd, &dispatch, kb)
                .context("hair raster");
        }
        let (_, sum) = kb.resources();
        let colour = [vk_core::rendering::cleared_colour(sum.view(), [0.0; 4])];
        let depth = vk_core::rendering::loaded_depth(depth_view);
        let extent = vk::Extent2D {
            width: r.targets.width,
            height: r.targets.height,
        };
        let draw = HairListDraw {
            frame_ubo: scope.buffer(&r.main.frame_ubo),
            vertices: scope.buffer(r.geom.buffers.vertices()),
            shaded: scope.buffer(&r.main.resolve.shaded),
            index_buffer: scope.buffer(r.geom.indices()),
            index_count: r.geom.drawn_index_count(),
            _resources: std::marker::PhantomData,
        };
        // SAFETY: cmd is recording outside a scope; the graph put the tail target in its
        // attachment layout and the depth in its (read) attachment layout.
        unsafe { vk_core::rendering::cmd_begin_full(&r.ctx, cmd, extent, &colour, Some(&depth)) };
        let recorded = r
            .main
            .kbuffer
            .build_pass
            .record(cmd, &draw, kb)
            .context("k-buffer build");
        // SAFETY: pairs with cmd_begin_full above.
        unsafe { r.ctx.device().cmd_end_rendering(cmd) };
        recorded
    }
}

/// Pass 3: each pixel's K nearest and tail composited over the head.
pub(super) struct ResolveKBuffer;

impl FramePass for ResolveKBuffer {
    fn name(&self) -> &'static str {
        PASS_KBUFFER_RESOLVE
    }

    fn plan(&self, r: &mut Renderer, plan: &Plan) -> anyhow::Result<Need> {
        Ok(if r.main.skip_resolve {
            Need::Skip("left out for a reference of what lies under the hair".into())
        } else if plan.runs(PASS_KBUFFER) {
            Need::Run("the k-buffer was built".into())
        } else {
            Need::Skip("the main pass keeps its image".into())
        })
    }

    fn uses(&self, r: &Renderer, f: &FrameInputs) -> Vec<Use> {
        let Some((slots, sum)) = r.main.kbuffer.storage() else {
            return Vec::new();
        };
        let mut uses = vec![
            access(f.target_ids(r).0, KBufferResolvePass::COLOR_ACCESS),
            access(slots, KBuffer::RESOLVE_ACCESS),
        ];
        match raster_of(r) {
            KRaster::Hardware => uses.push(access(sum, KBuffer::TAIL_RESOLVE_ACCESS)),
            KRaster::Compute => uses.push(access(slots, KBuffer::RECT_ACCESS)),
        }
        uses
    }

    fn record(&self, r: &mut Renderer, scope: &mut PassScope<'_>, f: &FrameInputs) -> anyhow::Result<()> {
        let cmd = scope.cmd();
        super::record_over_colour(r, cmd, f, |r, cmd| {
            let state = &mut r.main.kbuffer;
            let kb = state.kbuffer.as_ref().context("k-buffer not allocated")?;
            state.resolve_pass.record(cmd, kb).context("k-buffer resolve")
        })
    }
}
