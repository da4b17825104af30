//! The main pass (hair-render): the head, then the hair blended over it, into the colour and
//! depth targets (the renderer's own, or the caller's).

use super::{FrameInputs, FramePass};
use crate::renderer::plan::{Need, Plan};
use crate::renderer::DrawPath;
use crate::renderer::{Renderer, BACKGROUND, PASS_MAIN};
use crate::scene::Shading;
use anyhow::Context as _;
use hair_render::frame_uniforms::FrameUniforms;
use hair_render::hair_pass::{lobe_mask, HairDraw, HairPass, HairVariant, ShadingMode, ALL_LOBES};
use hair_render::head_pass::{HeadDraw, HeadPass};
use hair_render::marschner::gpu::MarschnerGpuParams;
use hair_render::resolve::{HairListDraw, HairListPass};
use hair_render::shadow::uniforms::OsmUniforms;
use vk_core::graph::{access, overwrite, Use};
use vk_core::vk;

/// See the module docs.
pub(super) struct Main;

/// Everything the main pass reads that can change between frames: the image is redrawn only
/// when this differs from the last drawn frame's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(in crate::renderer) struct MainInputs {
    frame: FrameUniforms,
    material: MarschnerGpuParams,
    osm_lookup: OsmUniforms,
    variant: HairVariant,
    /// `render.path` and `render.resolve_k`.
    path: DrawPath,
    resolve_k: u32,
    /// Bumped by every interpolation, table build and opacity-map build.
    vertex_generation: u64,
    lut_generation: u64,
    osm_generation: u64,
}

/// The hair shader variant the scene asks for.
pub(super) fn hair_variant(r: &Renderer) -> HairVariant {
    let m = &r.scene.material;
    HairVariant {
        shadows: r.scene.shadows.enabled,
        shading: match m.shading {
            Shading::Lut => ShadingMode::Lut,
            Shading::Analytic => ShadingMode::Analytic,
        },
        lut_variant: r.luts.variant(),
        lobes: if r.mask_lobes {
            lobe_mask(m.strength)
        } else {
            ALL_LOBES
        },
        dual: m.dual_scattering,
    }
}

/// Whether the main pass redraws this frame and what it would draw from, without changing
/// anything (the resolve path's passes, planned before it, follow the same decision): only when
/// one of its inputs differs from the drawn image's.
pub(super) fn decide(r: &Renderer, plan: &Plan) -> (Need, MainInputs) {
    let inputs = MainInputs {
        frame: plan.inputs.frame,
        material: plan.inputs.material,
        osm_lookup: r.osm_lookup,
        variant: hair_variant(r),
        path: r.render_path(),
        resolve_k: r.scene.render.resolve_k,
        vertex_generation: r.vertex_generation,
        lut_generation: r.lut_generation,
        osm_generation: r.osm_generation,
    };
    let need = Need::forced_or(r.force_all, || {
        if r.into_caller_targets {
            Need::Run("drawing into the caller's targets (not known to hold the last image)".into())
        } else {
            match &r.main_drawn {
                None => Need::Run("first frame".into()),
                Some(drawn) if *drawn == inputs => {
                    Need::Skip("image unchanged: its inputs are those of the last drawn frame".into())
                }
                Some(drawn) => Need::Run(changes(drawn, &inputs)),
            }
        }
    });
    (need, inputs)
}

/// Why the main pass redraws: the inputs that differ from the drawn image's.
fn changes(drawn: &MainInputs, now: &MainInputs) -> String {
    let mut why = Vec::new();
    if drawn.frame != now.frame {
        why.push("camera, light or exposure changed");
    }
    if drawn.material != now.material {
        why.push("material changed");
    }
    if drawn.osm_lookup != now.osm_lookup {
        why.push("shadow look-up changed");
    }
    if drawn.variant != now.variant {
        why.push("shader variant changed");
    }
    if (drawn.path, drawn.resolve_k) != (now.path, now.resolve_k) {
        why.push("render path changed");
    }
    if drawn.vertex_generation != now.vertex_generation {
        why.push("hair vertices rewritten");
    }
    if drawn.lut_generation != now.lut_generation {
        why.push("tables rebuilt");
    }
    if drawn.osm_generation != now.osm_generation {
        why.push("opacity maps rebuilt");
    }
    why.join(", ")
}

impl FramePass for Main {
    fn name(&self) -> &'static str {
        PASS_MAIN
    }

    fn plan(&self, r: &mut Renderer, plan: &Plan) -> anyhow::Result<Need> {
        let (need, inputs) = decide(r, plan);
        r.hair_variant = inputs.variant;
        if need.runs() {
            // The renderer's own target holds what it drew; after drawing elsewhere it holds
            // an older image, so the next own frame redraws.
            r.main_drawn = (!r.into_caller_targets).then_some(inputs);
        }
        Ok(need)
    }

    fn uses(&self, r: &Renderer, f: &FrameInputs) -> Vec<Use> {
        let (color, depth) = f.target_ids(r);
        let sampled = HairPass::SAMPLED_ACCESS;
        let mut uses = vec![
            overwrite(color, HairPass::COLOR_ACCESS),
            overwrite(depth, HairPass::DEPTH_ACCESS),
            access(r.ids.vertices, HairPass::VERTICES_ACCESS),
            access(r.ids.head_vertices, HeadPass::VERTICES_ACCESS),
        ];
        match r.render_path() {
            DrawPath::Forward => {}
            DrawPath::Resolve => {
                uses.push(access(r.resolve.ids.shaded, HairListPass::VERTICES_ACCESS));
                let build = hair_render::fragment_list::FragmentLists::BUILD_ACCESS;
                uses.extend(r.resolve.ids.lists.iter().map(|id| access(*id, build)));
            }
            DrawPath::VertexUnsorted => {
                uses.push(access(r.resolve.ids.shaded, HairListPass::VERTICES_ACCESS))
            }
            // The head only: the k-buffer passes draw the hair over its stored depth.
            DrawPath::KBuffer => {}
        }
        uses.extend(super::shading_reads(r, sampled, HairPass::DUAL_TABLE_ACCESS));
        uses
    }

    fn record(&self, r: &mut Renderer, cmd: vk::CommandBuffer, f: &FrameInputs) -> anyhow::Result<()> {
        let (color_view, depth_view) = f.target_views(r);
        let variant = r.hair_variant;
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
        let list = HairListDraw {
            frame_ubo: r.frame_ubo.raw(),
            vertices: r.geom.vertices().raw(),
            shaded: r.resolve.shaded.raw(),
            index_buffer: r.hair_indices.raw(),
            index_count: r.hair_index_count,
            _resources: std::marker::PhantomData,
        };
        let path = r.render_path();
        let lists = r.resolve.lists.as_ref();
        if path == DrawPath::Resolve && lists.is_none() {
            anyhow::bail!("fragment lists not allocated");
        }
        let list_pass = &r.resolve.list_pass;
        let ctx = &r.ctx;
        let (head_pass, hair_pass) = (&mut r.head_pass, &mut r.hair_pass);
        let keep_depth = path == DrawPath::KBuffer;
        begin_main(ctx, cmd, color_view, depth_view, r.width, r.height, keep_depth);
        let drawn = (|| {
            ctx.cmd_begin_label(cmd, "head");
            head_pass.record(cmd, variant.shadows, &head)?;
            ctx.cmd_end_label(cmd);
            ctx.cmd_begin_label(cmd, "hair");
            match path {
                DrawPath::Forward => hair_pass.record(cmd, variant, &hair)?,
                DrawPath::Resolve => list_pass.record(cmd, &list, lists.expect("checked above")),
                DrawPath::VertexUnsorted => list_pass.record_unsorted(cmd, &list),
                DrawPath::KBuffer => {}
            }
            ctx.cmd_end_label(cmd);
            Ok::<_, vk_core::VkError>(())
        })();
        // SAFETY: pairs with cmd_begin_rendering in begin_main.
        unsafe { ctx.device().cmd_end_rendering(cmd) };
        drawn.context("main pass")
    }
}

/// Begins the main pass's rendering scope: colour cleared to [`BACKGROUND`], depth to 1 (and
/// stored when `keep_depth`, for a later pass to test against), the whole `width` x `height`
/// viewport and scissor.
fn begin_main(
    ctx: &vk_core::Context,
    cmd: vk::CommandBuffer,
    color_view: vk::ImageView,
    depth_view: vk::ImageView,
    width: u32,
    height: u32,
    keep_depth: bool,
) {
    let colour = [vk_core::rendering::cleared_colour(color_view, BACKGROUND)];
    let depth = if keep_depth {
        vk_core::rendering::cleared_depth_stored(depth_view)
    } else {
        vk_core::rendering::cleared_depth(depth_view)
    };
    let extent = vk::Extent2D { width, height };
    // SAFETY: cmd is recording outside a scope; the graph transitioned colour and depth to
    // their attachment layouts.
    unsafe { vk_core::rendering::cmd_begin_full(ctx, cmd, extent, &colour, Some(&depth)) };
}
