//! The frame's passes, one file each, behind one interface ([`FramePass`]): a pass decides
//! whether it runs this frame, declares what it reads and writes, and records itself. The frame
//! ([`FRAME`]) is the list of them in order; the frame graph derives every barrier between them
//! from the declared accesses and wraps each in a label and a timestamp scope.
//!
//! Adding a pass: a file here implementing [`FramePass`] and one line in [`FRAME`]. Its decision
//! may read those of the passes before it ([`Plan::runs`]).

mod guide_bounds;
mod interpolate;
pub(super) mod kbuffer;
mod luts;
pub(super) mod main_pass;
pub(super) mod opacity_maps;
pub(super) mod resolve;
mod sim;
mod tessellate;

use super::plan::{Need, Plan};

use super::{FrameTargets, Renderer};
use vk_core::access::AccessType;
use vk_core::graph::{access, ResourceId, Use};
use vk_core::vk;

/// What every pass of one frame sees besides the renderer.
pub(super) struct FrameInputs<'a> {
    /// Seconds since the last frame.
    pub dt_s: f64,
    /// The caller's targets ([`Renderer::record_frame`]), or `None` for the renderer's own.
    pub targets: Option<&'a FrameTargets>,
}

impl FrameInputs<'_> {
    /// The graph's colour and depth targets of this frame: the caller's, or the renderer's own.
    pub fn target_ids(&self, r: &Renderer) -> (ResourceId, ResourceId) {
        match self.targets {
            Some(_) => (r.ids.caller_color, r.ids.caller_depth),
            None => (r.ids.color, r.ids.depth),
        }
    }

    /// The views of [`Self::target_ids`].
    pub fn target_views(&self, r: &Renderer) -> (vk::ImageView, vk::ImageView) {
        match self.targets {
            Some(t) => (t.color_view, t.depth_view),
            None => (r.color.view(), r.depth.view()),
        }
    }
}

/// What the hair shading reads: the lookup tables and the opacity maps it samples (as
/// `sampled`; the deep maps' first-depth target too, bound whether or not the planes are deep)
/// and the dual-scattering table (as `table`).
fn shading_reads(r: &Renderer, sampled: AccessType, table: AccessType) -> impl Iterator<Item = Use> + '_ {
    let maps = r
        .ids
        .osm
        .iter()
        .zip(r.osm.build_targets())
        .filter(|(_, t)| t.sampled);
    let first = r
        .ids
        .osm_first
        .iter()
        .zip(r.osm.first_depth_targets())
        .filter(|(_, t)| t.sampled);
    r.ids
        .luts
        .iter()
        .map(move |id| access(*id, sampled))
        .chain(maps.map(move |(id, _)| access(*id, sampled)))
        .chain(first.map(move |(id, _)| access(*id, sampled)))
        .chain(std::iter::once(access(r.ids.dual_table, table)))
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
        width: r.width,
        height: r.height,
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

    /// Records it into `cmd` (the graph has placed the barriers its uses need) and updates the
    /// renderer's state that follows from it having run.
    fn record(&self, r: &mut Renderer, cmd: vk::CommandBuffer, f: &FrameInputs) -> anyhow::Result<()>;
}

/// The frame, in order ([`super::all_passes`] names them).
pub(super) const FRAME: [&dyn FramePass; 15] = [
    &sim::Sim,
    &tessellate::Tessellate,
    &interpolate::Interpolate,
    &guide_bounds::GuideBounds,
    &guide_bounds::HostReadBounds,
    &luts::Luts,
    &opacity_maps::FirstDepth,
    &opacity_maps::Build,
    &resolve::ShadeVertices,
    &resolve::ClearLists,
    &kbuffer::ClearKBuffer,
    &main_pass::Main,
    &resolve::Resolve,
    &kbuffer::BuildKBuffer,
    &kbuffer::ResolveKBuffer,
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_frame_lists_every_pass_once_in_order() {
        use crate::renderer::*;
        let names: Vec<&str> = FRAME.iter().map(|p| p.name()).collect();
        let expect = [
            PASS_SIM,
            PASS_TESSELLATE,
            PASS_INTERPOLATE,
            PASS_GUIDE_BOUNDS,
            PASS_HOST_READ,
            PASS_LUTS,
            PASS_OSM_FIRST_DEPTH,
            PASS_OSM,
            PASS_SHADE,
            PASS_LIST_CLEAR,
            PASS_KBUFFER_CLEAR,
            PASS_MAIN,
            PASS_RESOLVE,
            PASS_KBUFFER,
            PASS_KBUFFER_RESOLVE,
        ];
        assert_eq!(names, expect);
    }
}
