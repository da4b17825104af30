//! The main pass (hair-render): the head, then the hair blended over it, into the colour and
//! depth targets (the renderer's own, or the caller's).

use super::{FrameInputs, FramePass};
use crate::renderer::plan::{Need, Plan};
use crate::renderer::DrawPath;
use crate::renderer::{Renderer, BACKGROUND, PASS_MAIN};
use crate::renderer::{COLOR_FORMAT, DEPTH_FORMAT};
use crate::scene::Shading;
use anyhow::Context as _;
use hair_render::frame_uniforms::FrameUniforms;
use hair_render::hair_pass::{lobe_mask, HairDraw, HairPass, HairVariant, ShadingMode, ALL_LOBES};
use hair_render::marschner::gpu::MarschnerGpuParams;
use hair_render::resolve::{HairListDraw, HairListPass};
use hair_render::shadow::uniforms::OsmUniforms;
use hair_render::surface::{SurfaceDraw, SurfacePass};
use std::sync::Arc;
use vk_core::access::{is_write, AccessType};
use vk_core::graph::{access, overwrite, PassScope, Target, TargetKey, Use};
use vk_core::{vk, Buffer, Context, MemoryLocation};

/// The main pass's state: its pipelines, the character, the frame's uniform block, each render
/// path's own state, and what the image in the colour target was drawn from.
pub(in crate::renderer) struct MainState {
    pub(in crate::renderer) hair_pass: HairPass,
    pub(in crate::renderer) surface_pass: SurfacePass,
    /// The surfaces under the hair (the opacity maps' occluder draw reads them too).
    pub(in crate::renderer) character: crate::renderer::character::Character,
    /// The frame's uniform block (camera, light; written every frame).
    pub(in crate::renderer) frame_ubo: Buffer,
    /// The resolve path's pipelines and buffers (the vertex shading, which the k-buffer shares).
    pub(in crate::renderer) resolve: super::resolve::ResolveState,
    /// The k-buffer path's pipelines and storage.
    pub(in crate::renderer) kbuffer: super::kbuffer::KBufferState,
    /// This frame's hair shader variant (planned by the main pass).
    pub(in crate::renderer) variant: HairVariant,
    /// What this frame draws from, as planned.
    pub(in crate::renderer) planned: Option<MainInputs>,
    /// What the image in the colour target was drawn from, and the versions of what it read
    /// (None: not drawn yet).
    pub(in crate::renderer) drawn: Option<(MainInputs, ReadVersions)>,
    /// Leave zero-strength lobes out of the hair shader (false: always the full shader, to
    /// check the masked variants against it).
    pub(in crate::renderer) mask_lobes: bool,
    /// Leave the resolve out (the benchmark's reference reads the target under the hair).
    #[cfg_attr(not(any(test, feature = "bench")), allow(dead_code))]
    pub(in crate::renderer) skip_resolve: bool,
}

impl MainState {
    /// The pipelines, the character's `surfaces` and each path's state for `vertex_count`
    /// render vertices.
    pub(in crate::renderer) fn new(
        ctx: &Arc<Context>,
        scene: &crate::scene::Scene,
        surfaces: &[crate::scene::SurfaceSpec],
        vertex_count: u64,
    ) -> anyhow::Result<Self> {
        let character =
            crate::renderer::character::Character::new(ctx, surfaces).context("the character's surfaces")?;
        let frame_ubo = Buffer::new(
            ctx,
            "frame uniforms",
            std::mem::size_of::<FrameUniforms>() as u64,
            vk::BufferUsageFlags::UNIFORM_BUFFER,
            MemoryLocation::CpuToGpu,
        )?;
        let resolve = super::resolve::ResolveState::new(ctx, vertex_count, COLOR_FORMAT, DEPTH_FORMAT)?;
        let kbuffer = super::kbuffer::KBufferState::new(ctx, COLOR_FORMAT, DEPTH_FORMAT)?;
        // Replaced by the main pass's plan every frame.
        let variant = HairVariant {
            shadows: scene.shadows.enabled,
            shading: ShadingMode::Lut,
            lut_variant: crate::renderer::params::lut_variant_of(&scene.material),
            lobes: ALL_LOBES,
            dual: false,
        };
        Ok(Self {
            hair_pass: HairPass::new(ctx, COLOR_FORMAT, DEPTH_FORMAT),
            surface_pass: SurfacePass::new(ctx, COLOR_FORMAT, DEPTH_FORMAT),
            character,
            frame_ubo,
            resolve,
            kbuffer,
            variant,
            planned: None,
            drawn: None,
            mask_lobes: true,
            skip_resolve: false,
        })
    }
}

/// See the module docs: the main pass of one render path's frame.
pub(super) struct Main(pub(super) DrawPath);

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
}

/// What the main pass reads, each with its version (how many passes had written it, the
/// frame graph's count): an upstream pass that rewrites one (the vertices, the tables, the
/// maps) changes it.
pub(in crate::renderer) type ReadVersions = Vec<(TargetKey, String, u64)>;

/// The hair shader variant the scene asks for.
pub(super) fn hair_variant(r: &Renderer) -> HairVariant {
    let m = &r.scene.material;
    HairVariant {
        shadows: r.scene.shadows.enabled,
        shading: match m.shading {
            Shading::Lut => ShadingMode::Lut,
            Shading::Analytic => ShadingMode::Analytic,
        },
        lut_variant: r.tables.luts.variant(),
        lobes: if r.main.mask_lobes {
            lobe_mask(m.strength)
        } else {
            ALL_LOBES
        },
        dual: m.dual_scattering,
    }
}

/// Whether the main pass redraws this frame on `main`'s path and what it would draw from: only
/// when one of its inputs differs from the drawn image's, or a pass before it rewrote what it
/// reads.
fn decide(r: &Renderer, plan: &Plan, main: &Main) -> (Need, MainInputs) {
    let inputs = MainInputs {
        frame: plan.inputs.frame,
        material: plan.inputs.material,
        osm_lookup: r.shadows.lookup,
        variant: hair_variant(r),
        path: main.0,
        resolve_k: r.scene.render.resolve_k,
    };
    let versions: ReadVersions = main
        .reads(r, &plan.frame_inputs())
        .into_iter()
        .map(|t| {
            let name = t.name().unwrap_or("a resource").to_string();
            (t.key(), name, plan.version_at(r, t))
        })
        .collect();
    let need = Need::forced_or(r.frame.debug.force_all, || {
        if r.frame.into_caller_targets {
            Need::Run("drawing into the caller's targets (not known to hold the last image)".into())
        } else {
            match &r.main.drawn {
                None => Need::Run("first frame".into()),
                Some((drawn, seen)) if *drawn == inputs && *seen == versions => {
                    Need::Skip("image unchanged: its inputs are those of the last drawn frame".into())
                }
                Some((drawn, seen)) => Need::Run(changes(drawn, seen, &inputs, &versions)),
            }
        }
    });
    (need, inputs)
}

/// Why the main pass redraws: the inputs that differ from the drawn image's, and what was
/// rewritten since.
fn changes(drawn: &MainInputs, seen: &ReadVersions, now: &MainInputs, versions: &ReadVersions) -> String {
    let mut why: Vec<String> = Vec::new();
    let mut note = |changed: bool, what: &str| {
        if changed {
            why.push(what.into());
        }
    };
    note(drawn.frame != now.frame, "camera, light or exposure changed");
    note(drawn.material != now.material, "material changed");
    note(drawn.osm_lookup != now.osm_lookup, "shadow look-up changed");
    note(drawn.variant != now.variant, "shader variant changed");
    note(
        (drawn.path, drawn.resolve_k) != (now.path, now.resolve_k),
        "render path changed",
    );
    for (key, name, version) in versions {
        let before = seen.iter().find(|(k, _, _)| k == key).map(|(_, _, v)| *v);
        if before != Some(*version) {
            why.push(format!("{name} rewritten"));
        }
    }
    why.join(", ")
}

impl Main {
    /// What it reads (its uses that do not write), by target.
    fn reads(&self, r: &Renderer, f: &FrameInputs) -> Vec<Target> {
        self.uses(r, f)
            .into_iter()
            .filter(|u| !is_write(u.access))
            .map(|u| u.target)
            .collect()
    }
}

impl FramePass for Main {
    fn name(&self) -> &'static str {
        PASS_MAIN
    }

    fn plan(&self, r: &mut Renderer, plan: &Plan) -> anyhow::Result<Need> {
        let (need, inputs) = decide(r, plan, self);
        r.main.variant = inputs.variant;
        r.main.planned = need.runs().then_some(inputs);
        Ok(need)
    }

    fn uses(&self, r: &Renderer, f: &FrameInputs) -> Vec<Use> {
        let (color, depth) = f.target_ids(r);
        let sampled = HairPass::SAMPLED_ACCESS;
        let mut uses = vec![
            overwrite(color, HairPass::COLOR_ACCESS),
            overwrite(depth, HairPass::DEPTH_ACCESS),
            access(r.geom.buffers.vertices(), HairPass::VERTICES_ACCESS),
        ];
        uses.extend(r.main.character.uses());
        // The surfaces' vertex stage walks the opacity maps too (the hair's occlusion of the
        // environment, per vertex).
        uses.extend(
            r.shadows
                .maps
                .sampled_images()
                .into_iter()
                .map(|image| access(image, SurfacePass::VERTEX_SAMPLED_ACCESS)),
        );
        uses.extend(super::draw_uniforms(&r.main.frame_ubo));
        if self.0 != DrawPath::KBuffer {
            uses.push(access(r.geom.indices(), AccessType::IndexBuffer));
        }
        match self.0 {
            DrawPath::Forward => uses.extend(super::draw_uniforms(&r.tables.ubo)),
            DrawPath::Resolve => {
                uses.push(access(&r.main.resolve.shaded, HairListPass::VERTICES_ACCESS));
                let build = hair_render::fragment_list::FragmentLists::BUILD_ACCESS;
                uses.extend(r.main.resolve.list_uses(build, false));
            }
            DrawPath::VertexUnsorted => {
                uses.push(access(&r.main.resolve.shaded, HairListPass::VERTICES_ACCESS))
            }
            // The head only: the k-buffer passes draw the hair over its stored depth.
            DrawPath::KBuffer => {}
        }
        uses.extend(super::shading_reads(r, sampled, HairPass::DUAL_TABLE_ACCESS));
        uses
    }

    fn record(&self, r: &mut Renderer, scope: &mut PassScope<'_>, f: &FrameInputs) -> anyhow::Result<()> {
        let cmd = scope.cmd();
        let (color_view, depth_view) = f.target_views(r);
        let variant = r.main.variant;
        let path = self.0;
        let character = &r.main.character;
        let surfaces: Vec<(&str, SurfaceDraw<'_>)> = character
            .draws
            .iter()
            .map(|d| {
                let draw = SurfaceDraw {
                    frame_ubo: scope.buffer(&r.main.frame_ubo),
                    osm: &r.shadows.maps,
                    vertex_buffer: scope.buffer(&character.vertices),
                    index_buffer: scope.buffer(&character.indices),
                    indices: d.indices,
                    model: d.model,
                    textures: character.bound_textures(scope, d),
                    push: d.push(&character.shadow_frame),
                };
                (d.name.as_str(), draw)
            })
            .collect();
        // Each path binds only what it declared.
        let hair = (path == DrawPath::Forward).then(|| HairDraw {
            frame_ubo: scope.buffer(&r.main.frame_ubo),
            marschner_ubo: scope.buffer(&r.tables.ubo),
            luts: &r.tables.luts,
            osm: &r.shadows.maps,
            vertex_buffer: scope.buffer(r.geom.buffers.vertices()),
            index_buffer: scope.buffer(r.geom.indices()),
            index_count: r.geom.drawn_index_count(),
        });
        let list = matches!(path, DrawPath::Resolve | DrawPath::VertexUnsorted).then(|| HairListDraw {
            frame_ubo: scope.buffer(&r.main.frame_ubo),
            vertices: scope.buffer(r.geom.buffers.vertices()),
            shaded: scope.buffer(&r.main.resolve.shaded),
            index_buffer: scope.buffer(r.geom.indices()),
            index_count: r.geom.drawn_index_count(),
            _resources: std::marker::PhantomData,
        });
        let lists = r.main.resolve.lists.as_ref();
        if path == DrawPath::Resolve && lists.is_none() {
            anyhow::bail!("fragment lists not allocated");
        }
        let list_pass = &r.main.resolve.list_pass;
        let ctx = &r.ctx;
        let (surface_pass, hair_pass) = (&mut r.main.surface_pass, &mut r.main.hair_pass);
        let keep_depth = path == DrawPath::KBuffer;
        begin_main(
            ctx,
            cmd,
            color_view,
            depth_view,
            r.targets.width,
            r.targets.height,
            keep_depth,
        );
        let drawn = (|| {
            for (name, draw) in &surfaces {
                ctx.cmd_begin_label(cmd, name);
                surface_pass.record(cmd, variant.shadows, draw)?;
                ctx.cmd_end_label(cmd);
            }
            ctx.cmd_begin_label(cmd, "hair");
            match (path, &hair, &list) {
                (DrawPath::Forward, Some(hair), _) => hair_pass.record(cmd, variant, hair)?,
                (DrawPath::Resolve, _, Some(list)) => {
                    list_pass.record(cmd, list, lists.expect("checked above"))
                }
                (DrawPath::VertexUnsorted, _, Some(list)) => list_pass.record_unsorted(cmd, list),
                _ => {}
            }
            ctx.cmd_end_label(cmd);
            Ok::<_, vk_core::VkError>(())
        })();
        // SAFETY: pairs with cmd_begin_rendering in begin_main.
        unsafe { ctx.device().cmd_end_rendering(cmd) };
        drawn.context("main pass")?;
        // The renderer's own target holds what it drew, from what it read as of now; after
        // drawing elsewhere it holds an older image, so the next own frame redraws.
        let versions: ReadVersions = self
            .reads(r, f)
            .into_iter()
            .map(|t| {
                let name = t.name().unwrap_or("a resource").to_string();
                (t.key(), name, scope.version(t))
            })
            .collect();
        let planned = r.main.planned.take();
        r.main.drawn = planned
            .filter(|_| !r.frame.into_caller_targets)
            .map(|inputs| (inputs, versions));
        Ok(())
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
