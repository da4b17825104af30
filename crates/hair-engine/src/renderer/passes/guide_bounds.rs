//! The guide positions copied to host memory (an 85 KB copy) for the next frame's bounds,
//! culling and rest test, and the empty pass that makes the copy visible to the host.

use super::{FrameInputs, FramePass};
use crate::renderer::plan::{Need, Plan};
use crate::renderer::{Renderer, PASS_GUIDE_BOUNDS, PASS_HOST_READ, PASS_SIM};
use vk_core::access::AccessType;
use vk_core::graph::{access, overwrite, PassScope, Use};
use vk_core::vk;

/// The copy.
pub(super) struct GuideBounds;

impl FramePass for GuideBounds {
    fn name(&self) -> &'static str {
        PASS_GUIDE_BOUNDS
    }

    fn plan(&self, r: &mut Renderer, plan: &Plan) -> anyhow::Result<Need> {
        Ok(Need::forced_or(r.frame.debug.force_all, || {
            if plan.runs(PASS_SIM) {
                Need::Run("guides simulated this frame".into())
            } else {
                Need::Skip("guides unchanged".into())
            }
        }))
    }

    fn uses(&self, r: &Renderer, _: &FrameInputs) -> Vec<Use> {
        vec![
            access(r.sim.gpu.positions_buffer(), AccessType::TransferRead),
            overwrite(&r.sim.bounds_readback, AccessType::TransferWrite),
        ]
    }

    fn record(&self, r: &mut Renderer, scope: &mut PassScope<'_>, _: &FrameInputs) -> anyhow::Result<()> {
        let cmd = scope.cmd();
        let (src, dst, bytes) = (
            scope.buffer(r.sim.gpu.positions_buffer()),
            scope.buffer(&r.sim.bounds_readback),
            r.sim.bounds_readback.size(),
        );
        // SAFETY: both buffers are live and `bytes` long; cmd is recording.
        unsafe {
            r.ctx
                .device()
                .cmd_copy_buffer(cmd, src, dst, &[vk::BufferCopy::default().size(bytes)])
        };
        Ok(())
    }
}

/// The host read of the copy: no commands, only the barrier the graph derives.
pub(super) struct HostReadBounds;

impl FramePass for HostReadBounds {
    fn name(&self) -> &'static str {
        PASS_HOST_READ
    }

    fn timed(&self) -> bool {
        false
    }

    fn plan(&self, _: &mut Renderer, plan: &Plan) -> anyhow::Result<Need> {
        Ok(if plan.runs(PASS_GUIDE_BOUNDS) {
            Need::Run("the guide bounds were copied".into())
        } else {
            Need::Skip("no guide bounds copied".into())
        })
    }

    fn uses(&self, r: &Renderer, _: &FrameInputs) -> Vec<Use> {
        vec![access(&r.sim.bounds_readback, AccessType::HostRead)]
    }

    fn record(&self, _: &mut Renderer, _: &mut PassScope<'_>, _: &FrameInputs) -> anyhow::Result<()> {
        Ok(())
    }
}
