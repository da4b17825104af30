//! Tessellation (hair-geom): each guide into cubic Bezier segments, sampled into the smooth
//! guides.

use super::{FrameInputs, FramePass};
use crate::renderer::plan::{Need, Plan};
use crate::renderer::{Renderer, PASS_TESSELLATE};
use hair_geom::gpu::TessellatePass;
use vk_core::graph::{access, overwrite, Use};
use vk_core::vk;

/// See the module docs.
pub(super) struct Tessellate;

impl FramePass for Tessellate {
    fn name(&self) -> &'static str {
        PASS_TESSELLATE
    }

    fn need(&self, _: &Renderer, plan: &Plan) -> Need {
        plan.tessellate.clone()
    }

    fn uses(&self, r: &Renderer, _: &FrameInputs) -> Vec<Use> {
        vec![
            access(r.ids.positions, TessellatePass::GUIDE_POSITIONS_ACCESS),
            overwrite(r.ids.smooth, TessellatePass::SMOOTH_ACCESS),
        ]
    }

    fn record(&self, r: &mut Renderer, cmd: vk::CommandBuffer, _: &FrameInputs) -> anyhow::Result<()> {
        let positions = r.sim.positions_buffer().raw();
        r.geom_passes.tessellate.record(cmd, positions, &r.geom);
        r.smooth_stale = false;
        Ok(())
    }
}
