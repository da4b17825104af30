//! The frame's passes, one file each, behind one interface ([`FramePass`]): a pass decides
//! whether it runs this frame, declares what it reads and writes, and records itself. The frame
//! ([`frame`] of the render path) is the list of them in order; the frame graph derives every barrier between them
//! from the declared accesses and wraps each in a label and a timestamp scope.
//!
//! Each render path's frame is one list ([`frame`]). Adding a pass: a file here implementing
//! [`FramePass`] and one line in the frames it belongs to. Its decision may read those of the
//! passes before it ([`Plan::runs`]), or follow a later one's ([`Need::Follows`]).

mod guide_bounds;
pub(super) mod interpolate;
pub(super) mod kbuffer;
pub(super) mod luts;
pub(super) mod main_pass;
pub(super) mod opacity_maps;
pub(super) mod resolve;
mod shadow_view;
pub(super) mod sim;
mod surface_shadow;
mod tessellate;

use super::plan::{Need, Plan};

use super::{DrawPath, FrameTargets, Renderer};
use vk_core::access::AccessType;
use vk_core::graph::{access, PassScope, Target, Use};
use vk_core::vk;

/// What every pass of one frame sees besides the renderer.
pub(super) struct FrameInputs<'a> {
    /// Seconds since the last frame.
    pub dt_s: f64,
    /// The caller's targets ([`Renderer::record_frame`]), or `None` for the renderer's own.
    pub targets: Option<&'a FrameTargets>,
}

impl FrameInputs<'_> {
    /// This frame's colour and depth targets as the graph knows them: the caller's (registered
    /// afresh each frame), or the renderer's own.
    pub fn target_ids(&self, r: &Renderer) -> (Target, Target) {
        match (self.targets, r.targets.caller()) {
            (Some(_), Some([colour, depth])) => (colour.into(), depth.into()),
            _ => ((&r.targets.color).into(), (&r.targets.depth).into()),
        }
    }

    /// The views of [`Self::target_ids`].
    pub fn target_views(&self, r: &Renderer) -> (vk::ImageView, vk::ImageView) {
        match self.targets {
            Some(t) => (t.color_view, t.depth_view),
            None => (r.targets.color.view(), r.targets.depth.view()),
        }
    }
}

/// A uniform block that a draw's vertex and fragment shaders read (written by the host
/// before the submission).
fn draw_uniforms(block: &vk_core::Buffer) -> [Use; 2] {
    [
        access(block, AccessType::VertexShaderReadUniformBuffer),
        access(block, AccessType::FragmentShaderReadUniformBuffer),
    ]
}

/// What the hair shading reads: the lookup tables and the opacity maps it samples (as
/// `sampled`; the deep maps' first-depth target and the volume's layers too, bound whether or
/// not the planes are deep or a volume)
/// and the dual-scattering table (as `table`).
fn shading_reads(r: &Renderer, sampled: AccessType, table: AccessType) -> Vec<Use> {
    r.tables
        .luts
        .images()
        .into_iter()
        .chain(r.shadows.maps.sampled_images())
        .map(|image| access(image, sampled))
        .chain(std::iter::once(access(r.tables.luts.dual_image(), table)))
        .collect()
}

/// Records `draw` in a rendering scope over this frame's colour target, loaded, without depth:
/// the resolves' full-screen composite "over" what the main pass drew.
fn record_over_colour(
    r: &mut Renderer,
    cmd: vk::CommandBuffer,
    f: &FrameInputs,
    draw: impl FnOnce(&mut Renderer, vk::CommandBuffer) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let colour = [vk_core::rendering::loaded_colour(f.target_views(r).0)];
    let extent = vk::Extent2D {
        width: r.targets.width,
        height: r.targets.height,
    };
    // SAFETY: cmd is recording outside a scope; the graph put the colour target in its
    // attachment layout.
    unsafe { vk_core::rendering::cmd_begin_full(&r.ctx, cmd, extent, &colour, None) };
    let recorded = draw(r, cmd);
    // SAFETY: pairs with cmd_begin_full above.
    unsafe { r.ctx.device().cmd_end_rendering(cmd) };
    recorded
}

/// One pass of the frame.
pub(super) trait FramePass: Sync {
    /// Its name: the graph entry, the debug label and the timestamp scope.
    fn name(&self) -> &'static str;

    /// Whether it is a debug view: off unless switched on by its name
    /// ([`Renderer::set_debug_view`]), and then drawn over the finished frame.
    fn debug_view(&self) -> bool {
        false
    }

    /// Whether the GPU profiler times it (every pass with GPU work).
    fn timed(&self) -> bool {
        true
    }

    /// Whether it runs this frame, and why: decided on the CPU before anything is recorded, from
    /// the renderer's state, the frame's inputs ([`Plan::inputs`]) and the decisions of the
    /// passes before it. It may update the state it owns (e.g. write a uniform block the GPU
    /// reads when it runs).
    fn plan(&self, r: &mut Renderer, plan: &Plan) -> anyhow::Result<Need>;

    /// What it reads and writes, with the accesses its own crate exports.
    fn uses(&self, r: &Renderer, f: &FrameInputs) -> Vec<Use>;

    /// Records it into `pass` (the graph has placed the barriers its uses need; a pass of
    /// several steps orders them through [`PassScope::sync`]) and updates the renderer's state
    /// that follows from it having run.
    fn record(&self, r: &mut Renderer, pass: &mut PassScope<'_>, f: &FrameInputs) -> anyhow::Result<()>;

    /// Once the whole frame is planned and before anything is recorded, for a pass that runs:
    /// allocates what its uses name (transient storage of the render size, say).
    fn prepare(&self, _r: &mut Renderer) -> anyhow::Result<()> {
        Ok(())
    }
}

/// The passes every path runs before it draws, in order: the guides simulated, tessellated
/// and interpolated into render hairs, their bounds read back, the material's tables, the
/// opacity maps, the character's shadow map.
macro_rules! frame_with {
    ($($draw:expr),+ $(,)?) => {
        &[
            &sim::Sim,
            &tessellate::Tessellate,
            &interpolate::Interpolate,
            &guide_bounds::GuideBounds,
            &guide_bounds::HostReadBounds,
            &luts::Luts,
            &opacity_maps::FirstDepth,
            &opacity_maps::Build,
            &opacity_maps::Volume,
            &surface_shadow::SurfaceShadow,
            $($draw),+,
            // The debug views, over the finished frame.
            &shadow_view::ShadowView,
        ]
    };
}

/// `render.path = "forward"`: the head, then the hair shaded per pixel and blended in draw order.
const FORWARD: &[&dyn FramePass] = frame_with![&main_pass::Main(DrawPath::Forward)];
/// `render.path = "resolve"`: the hair shaded per vertex, every fragment into per-pixel lists,
/// the K nearest sorted.
const RESOLVE: &[&dyn FramePass] = frame_with![
    &resolve::ShadeVertices,
    &resolve::ClearLists,
    &main_pass::Main(DrawPath::Resolve),
    &resolve::Resolve,
];
/// `render.path = "vertex-unsorted"`: the per-vertex colours blended unsorted (the baseline).
const VERTEX_UNSORTED: &[&dyn FramePass] = frame_with![
    &resolve::ShadeVertices,
    &main_pass::Main(DrawPath::VertexUnsorted),
];
/// `render.path = "kbuffer"` (and "auto" where the device holds it): the head, then the hair's K
/// nearest and tail over its depth, composited.
const KBUFFER: &[&dyn FramePass] = frame_with![
    &resolve::ShadeVertices,
    &kbuffer::ClearKBuffer,
    &main_pass::Main(DrawPath::KBuffer),
    &kbuffer::BuildKBuffer,
    &kbuffer::ResolveKBuffer,
];

/// The frame of `path`, in order: what plan, record, the tests and `nalu profile
/// --print-graph` all read. A pass is in a path's frame or not; none tests the path.
pub(super) fn frame(path: DrawPath) -> &'static [&'static dyn FramePass] {
    match path {
        DrawPath::Forward => FORWARD,
        DrawPath::Resolve => RESOLVE,
        DrawPath::VertexUnsorted => VERTEX_UNSORTED,
        DrawPath::KBuffer => KBUFFER,
    }
}

/// Every path.
pub(super) const PATHS: [DrawPath; 4] = [
    DrawPath::Forward,
    DrawPath::Resolve,
    DrawPath::VertexUnsorted,
    DrawPath::KBuffer,
];

/// The debug views of any path ([`FramePass::debug_view`]), by name.
pub(super) fn debug_views() -> Vec<&'static str> {
    let mut views: Vec<&'static str> = Vec::new();
    for pass in PATHS.iter().flat_map(|&p| frame(p)) {
        if pass.debug_view() && !views.contains(&pass.name()) {
            views.push(pass.name());
        }
    }
    views
}

/// The names of every pass of any path, each once, in an order that keeps every path's: a
/// pass missing so far goes in before the next pass of its path already listed (last if none).
pub(super) fn union_of_frames() -> Vec<&'static str> {
    let mut all: Vec<&'static str> = Vec::new();
    for path in PATHS {
        let names: Vec<&'static str> = frame(path).iter().map(|p| p.name()).collect();
        for (k, name) in names.iter().enumerate() {
            if all.contains(name) {
                continue;
            }
            let next = names[k + 1..]
                .iter()
                .find_map(|n| all.iter().position(|a| a == n));
            all.insert(next.unwrap_or(all.len()), name);
        }
    }
    all
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_path_keeps_its_order_in_the_union_and_shares_the_upstream() {
        use crate::renderer::*;
        let union = union_of_frames();
        let mut unique = union.clone();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), union.len(), "a pass twice in {union:?}");
        let upstream = [
            PASS_SIM,
            PASS_TESSELLATE,
            PASS_INTERPOLATE,
            PASS_GUIDE_BOUNDS,
            PASS_HOST_READ,
            PASS_LUTS,
            PASS_OSM_FIRST_DEPTH,
            PASS_OSM,
        ];
        for path in PATHS {
            let passes: Vec<&str> = frame(path).iter().map(|p| p.name()).collect();
            assert_eq!(passes[..upstream.len()], upstream, "{path}");
            assert_eq!(passes.iter().filter(|&&p| p == PASS_MAIN).count(), 1, "{path}");
            let in_union: Vec<&str> = union.iter().copied().filter(|p| passes.contains(p)).collect();
            assert_eq!(in_union, passes, "{path}: the union keeps its order");
            // The debug views come last, over the finished frame.
            let first_view = passes.iter().position(|p| debug_views().contains(p));
            if let Some(k) = first_view {
                assert!(passes[k..].iter().all(|p| debug_views().contains(p)), "{path}");
            }
        }
    }
}
