//! The guide simulation (hair-sim's `SimGpu`): Verlet, constraints and collisions for one
//! frame, writing the guide positions.

use super::{FrameInputs, FramePass};
use crate::renderer::plan::{Need, Plan};
use crate::renderer::{Renderer, PASS_SIM};
use anyhow::Context as _;
use hair_sim::gpu::SimGpu;
use vk_core::graph::{access, Use};
use vk_core::vk;

/// See the module docs.
pub(super) struct Sim;

impl FramePass for Sim {
    fn name(&self) -> &'static str {
        PASS_SIM
    }

    fn need(&self, _: &Renderer, plan: &Plan) -> Need {
        plan.sim.clone()
    }

    fn uses(&self, r: &Renderer, _: &FrameInputs) -> Vec<Use> {
        // Every step reads and writes all three state buffers; the barriers between steps are
        // the pass's own.
        [r.ids.positions, r.ids.sim_scratch[0], r.ids.sim_scratch[1]]
            .map(|id| access(id, SimGpu::POSITIONS_ACCESS))
            .to_vec()
    }

    fn record(&self, r: &mut Renderer, cmd: vk::CommandBuffer, f: &FrameInputs) -> anyhow::Result<()> {
        let frame_plan = r
            .sim
            .record_frame_in_graph(cmd, f.dt_s, r.pose)
            .context("simulation")?;
        r.simulated_s = frame_plan
            .steps
            .iter()
            .filter(|s| !s.teleport)
            .map(|s| s.step_s)
            .sum();
        r.wake = None;
        r.sim_pose = r.pose;
        r.smooth_stale = true;
        Ok(())
    }
}
