//! The main pass (hair-render): the head, then the hair blended over it, into the colour and
//! depth targets (the renderer's own, or the caller's).

use super::{FrameInputs, FramePass};
use crate::renderer::plan::{Need, Plan};
use crate::renderer::{Renderer, BACKGROUND, PASS_MAIN};
use anyhow::Context as _;
use hair_render::hair_pass::{HairDraw, HairPass};
use hair_render::head_pass::{HeadDraw, HeadPass};
use vk_core::graph::{access, overwrite, Use};
use vk_core::vk;

/// See the module docs.
pub(super) struct Main;

impl FramePass for Main {
    fn name(&self) -> &'static str {
        PASS_MAIN
    }

    fn need(&self, _: &Renderer, plan: &Plan) -> Need {
        plan.main.clone()
    }

    fn uses(&self, r: &Renderer, f: &FrameInputs) -> Vec<Use> {
        let (color, depth) = match f.targets {
            Some(_) => (r.ids.caller_color, r.ids.caller_depth),
            None => (r.ids.color, r.ids.depth),
        };
        let sampled = HairPass::SAMPLED_ACCESS;
        let mut uses = vec![
            overwrite(color, HairPass::COLOR_ACCESS),
            overwrite(depth, HairPass::DEPTH_ACCESS),
            access(r.ids.vertices, HairPass::VERTICES_ACCESS),
            access(r.ids.head_vertices, HeadPass::VERTICES_ACCESS),
        ];
        uses.extend(r.ids.luts.iter().map(|id| access(*id, sampled)));
        uses.extend(
            r.ids
                .osm
                .iter()
                .zip(&r.osm.build_targets())
                .filter(|(_, t)| t.sampled)
                .map(|(id, _)| access(*id, sampled)),
        );
        uses
    }

    fn record(&self, r: &mut Renderer, cmd: vk::CommandBuffer, f: &FrameInputs) -> anyhow::Result<()> {
        let (color_view, depth_view) = match f.targets {
            Some(t) => (t.color_view, t.depth_view),
            None => (r.color.view(), r.depth.view()),
        };
        let variant = f.plan.variant;
        let head = HeadDraw {
            frame_ubo: r.frame_ubo.raw(),
            osm: &r.osm,
            vertex_buffer: r.head_vertices.raw(),
            index_buffer: r.head_indices.raw(),
            index_count: r.head_index_count,
        };
        let hair = HairDraw {
            frame_ubo: r.frame_ubo.raw(),
            marschner_ubo: r.marschner_ubo.raw(),
            luts: &r.luts,
            osm: &r.osm,
            vertex_buffer: r.geom.vertices().raw(),
            index_buffer: r.hair_indices.raw(),
            index_count: r.hair_index_count,
        };
        let ctx = &r.ctx;
        let (head_pass, hair_pass) = (&mut r.head_pass, &mut r.hair_pass);
        begin_main(ctx, cmd, color_view, depth_view, r.width, r.height);
        let drawn = (|| {
            ctx.cmd_begin_label(cmd, "head");
            head_pass.record(cmd, variant.shadows, &head)?;
            ctx.cmd_end_label(cmd);
            ctx.cmd_begin_label(cmd, "hair");
            hair_pass.record(cmd, variant, &hair)?;
            ctx.cmd_end_label(cmd);
            Ok::<_, vk_core::VkError>(())
        })();
        // SAFETY: pairs with cmd_begin_rendering in begin_main.
        unsafe { ctx.device().cmd_end_rendering(cmd) };
        drawn.context("main pass")
    }
}

/// Begins the main pass's rendering scope: colour cleared to [`BACKGROUND`], depth to 1, the
/// whole `width` x `height` viewport and scissor.
fn begin_main(
    ctx: &vk_core::Context,
    cmd: vk::CommandBuffer,
    color_view: vk::ImageView,
    depth_view: vk::ImageView,
    width: u32,
    height: u32,
) {
    let colour = [vk_core::rendering::cleared_colour(color_view, BACKGROUND)];
    let depth = vk_core::rendering::cleared_depth(depth_view);
    let extent = vk::Extent2D { width, height };
    // SAFETY: cmd is recording outside a scope; the graph transitioned colour and depth to
    // their attachment layouts.
    unsafe { vk_core::rendering::cmd_begin_full(ctx, cmd, extent, &colour, Some(&depth)) };
}
