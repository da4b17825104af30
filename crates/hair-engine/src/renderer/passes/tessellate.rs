//! Tessellation (hair-geom): each guide into cubic Bezier segments, sampled into the smooth
//! guides.

use super::{FrameInputs, FramePass};
use crate::renderer::plan::{Need, Plan};
use crate::renderer::{Renderer, PASS_SIM, PASS_TESSELLATE};
use hair_geom::gpu::TessellatePass;
use vk_core::graph::{PassScope, Use};

/// See the module docs.
pub(super) struct Tessellate;

impl FramePass for Tessellate {
    fn name(&self) -> &'static str {
        PASS_TESSELLATE
    }

    fn plan(&self, r: &mut Renderer, plan: &Plan) -> anyhow::Result<Need> {
        // It follows the guides.
        Ok(Need::forced_or(r.frame.debug.force_all, || {
            if plan.runs(PASS_SIM) {
                Need::Run("guides simulated this frame".into())
            } else if r.geom.smooth_stale {
                Need::Run("guides changed since the last tessellation".into())
            } else {
                Need::Skip("guides unchanged".into())
            }
        }))
    }

    fn uses(&self, r: &Renderer, _: &FrameInputs) -> Vec<Use> {
        TessellatePass::uses(r.sim.gpu.positions_buffer(), &r.geom.buffers)
    }

    fn record(&self, r: &mut Renderer, scope: &mut PassScope<'_>, _: &FrameInputs) -> anyhow::Result<()> {
        let cmd = scope.cmd();
        let positions = scope.buffer(r.sim.gpu.positions_buffer());
        r.geom.passes.tessellate.record(cmd, positions, &r.geom.buffers);
        r.geom.smooth_stale = false;
        Ok(())
    }
}
