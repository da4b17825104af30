//! The guide simulation (hair-sim's `SimGpu`): Verlet, constraints and collisions for one
//! frame, writing the guide positions.

use super::{FrameInputs, FramePass};
use crate::renderer::params::wind_blows;
use crate::renderer::plan::{Need, Plan};
use crate::renderer::{Renderer, PASS_SIM, REST_FRAMES, REST_SPEED_MPS};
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

    fn plan(&self, r: &mut Renderer, _: &Plan) -> anyhow::Result<Need> {
        // `wakes`: something other than the hair's own motion moves it, so the rest count
        // starts over.
        let (need, wakes) = if !r.scene.sim.enabled {
            (Need::Skip("simulation switched off".into()), false)
        } else if r.force_all {
            (Need::Run("forced".into()), false)
        } else if let Some(why) = r.wake.clone() {
            (Need::Run(why), true)
        } else if r.pose != r.sim_pose {
            (Need::Run("head moved".into()), true)
        } else if wind_blows(r.sim.params()) {
            (Need::Run("wind".into()), true)
        } else if !r.rest.at_rest() {
            let why = match r.rest.last() {
                Some(m) => format!(
                    "hair moving (max speed {:.2e} m/s; rest: below {REST_SPEED_MPS:.0e} m/s for {REST_FRAMES} frames)",
                    m.max_speed_mps
                ),
                None => "hair released (rest not measured yet)".into(),
            };
            (Need::Run(why), false)
        } else {
            let why = format!(
                "hair at rest (max speed {:.2e} m/s < {REST_SPEED_MPS:.0e} m/s for {REST_FRAMES} frames)",
                r.rest.last().map_or(0.0, |m| m.max_speed_mps)
            );
            (Need::Skip(why), false)
        };
        if wakes {
            r.rest.wake();
        }
        Ok(need)
    }

    fn uses(&self, r: &Renderer, _: &FrameInputs) -> Vec<Use> {
        // Every step reads and writes all three state buffers; the barriers between steps are
        // the pass's own.
        [r.ids.positions, r.ids.sim_scratch[0], r.ids.sim_scratch[1]]
            .map(|id| access(id, SimGpu::POSITIONS_ACCESS))
            .to_vec()
    }

    fn record(&self, r: &mut Renderer, cmd: vk::CommandBuffer, f: &FrameInputs) -> anyhow::Result<()> {
        let frame_plan = r.sim.record(cmd, f.dt_s, r.pose).context("simulation")?;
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
