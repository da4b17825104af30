//! The guide simulation (hair-sim's `SimGpu`): Verlet, constraints and collisions for one
//! frame, writing the guide positions.

use super::{FrameInputs, FramePass};
use crate::renderer::params::wind_blows;
use crate::renderer::params::{sim_colliders, sim_params_of};
use crate::renderer::plan::{Need, Plan};
use crate::renderer::rest::RestDetector;
use crate::renderer::{Renderer, PASS_SIM, REST_FRAMES, REST_SPEED_MPS};
use crate::scene::Scene;
use anyhow::Context as _;
use hair_geom::scene::SceneGeometry;
use hair_sim::gpu::SimGpu;
use hair_sim::HeadPose;
use std::sync::Arc;
use vk_core::graph::{PassScope, Use};
use vk_core::{vk, Buffer, Context, MemoryLocation};

/// The simulation's state: the GPU solver and its graph resources, the guides' read-back, the
/// rest test and what the last simulated frame did.
pub(in crate::renderer) struct SimState {
    /// The solver (its state buffers hold the guides).
    pub(in crate::renderer) gpu: SimGpu,
    /// The guide positions copied to host memory by the guide-bounds pass.
    pub(in crate::renderer) bounds_readback: Buffer,
    pub(in crate::renderer) rest: RestDetector,
    /// Why the simulation must run next frame although the hair may be at rest.
    pub(in crate::renderer) wake: Option<String>,
    /// `sim.enabled` as last applied (switching it on wakes the simulation).
    pub(in crate::renderer) was_enabled: bool,
    /// Seconds simulated by the last frame that ran the simulation.
    pub(in crate::renderer) simulated_s: f64,
    /// The head pose last handed to the simulation (its clock keeps a renormalised copy, so
    /// comparing with that would see motion in a held pose).
    pub(in crate::renderer) sim_pose: HeadPose,
}

impl SimState {
    /// The solver for `geometry`'s guides with `scene`'s settings, at the identity head pose.
    pub(in crate::renderer) fn new(
        ctx: &Arc<Context>,
        scene: &Scene,
        geometry: &SceneGeometry,
    ) -> anyhow::Result<Self> {
        // Head space == world at the identity pose.
        let strands = geometry.sim_strands().context("guide hairs for the simulation")?;
        let colliders = sim_colliders(scene, geometry)?;
        let params = sim_params_of(scene);
        let gpu =
            SimGpu::new(ctx, &strands, &params, &colliders, HeadPose::IDENTITY).context("simulation")?;
        let bounds_readback = Buffer::new(
            ctx,
            "guide bounds readback",
            gpu.positions_buffer().size(),
            vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuToCpu,
        )?;
        let mut rest = RestDetector::default();
        rest.restart(gpu.download_positions().context("reading guide positions")?);
        Ok(Self {
            gpu,
            bounds_readback,
            rest,
            wake: None,
            was_enabled: scene.sim.enabled,
            simulated_s: 0.0,
            sim_pose: HeadPose::IDENTITY,
        })
    }
}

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
        } else if r.frame.debug.force_all {
            (Need::Run("forced".into()), false)
        } else if let Some(why) = r.sim.wake.clone() {
            (Need::Run(why), true)
        } else if r.frame.head_pose != r.sim.sim_pose {
            (Need::Run("head moved".into()), true)
        } else if wind_blows(r.sim.gpu.params()) {
            (Need::Run("wind".into()), true)
        } else if !r.sim.rest.at_rest() {
            let why = match r.sim.rest.last() {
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
                r.sim.rest.last().map_or(0.0, |m| m.max_speed_mps)
            );
            (Need::Skip(why), false)
        };
        if wakes {
            r.sim.rest.wake();
        }
        Ok(need)
    }

    fn uses(&self, r: &Renderer, _: &FrameInputs) -> Vec<Use> {
        // Every step reads and writes all three state buffers; the barriers between steps are
        // the pass's own.
        r.sim.gpu.state_uses()
    }

    fn record(&self, r: &mut Renderer, scope: &mut PassScope<'_>, f: &FrameInputs) -> anyhow::Result<()> {
        let frame_plan = r
            .sim
            .gpu
            .record(scope, f.dt_s, r.frame.head_pose)
            .context("simulation")?;
        r.sim.simulated_s = frame_plan
            .steps
            .iter()
            .filter(|s| !s.teleport)
            .map(|s| s.step_s)
            .sum();
        r.sim.wake = None;
        r.sim.sim_pose = r.frame.head_pose;
        r.geom.smooth_stale = true;
        Ok(())
    }
}
