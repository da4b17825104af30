//! Settling the hair before the first frame: for the scene's `sim.settle_s`, or until rest.

use super::*;
use crate::error::{Classify as _, EngineResult};

impl Renderer {
    /// Simulates `seconds` with the head still, in 0.1 s frames, without rendering.
    pub fn settle(&mut self, seconds: f64) -> EngineResult<()> {
        self.settle_with_progress(seconds, |_| {})
    }

    /// [`Self::settle`], telling `progress` the seconds simulated after every step (the scene
    /// allows up to a minute of settling: a tool shows how far it is).
    pub fn settle_with_progress(&mut self, seconds: f64, mut progress: impl FnMut(f64)) -> EngineResult<()> {
        (|| -> anyhow::Result<()> {
            let (mut simulated, mut left) = (0.0, seconds);
            while left > 1e-9 {
                let dt = left.min(SETTLE_STEP_S);
                left -= dt;
                self.settle_step(dt)?;
                simulated += dt;
                progress(simulated);
            }
            self.finish_settle()
        })()
        .classified()
    }

    /// Goes on settling (head still, no rendering, [`SETTLE_STEP_S`] steps) until the hair is at
    /// rest by the renderer's own test (max vertex speed below [`REST_SPEED_MPS`] for
    /// [`REST_FRAMES`] steps in a row) or `max_s` has been simulated. `progress` hears the
    /// seconds simulated so far and the last step's max speed. The frames after it then find
    /// the hair at rest within [`REST_FRAMES`] frames and skip the simulation.
    pub fn settle_until_rest(
        &mut self,
        max_s: f64,
        mut progress: impl FnMut(f64, f64),
    ) -> EngineResult<SettleOutcome> {
        (|| -> anyhow::Result<SettleOutcome> {
            let mut before: Vec<[f32; 4]> = self
                .sim
                .gpu
                .download_positions()
                .context("reading guide positions")?;
            let (mut simulated_s, mut quiet) = (0.0, 0);
            let mut max_speed_mps = f64::INFINITY;
            while simulated_s < max_s - 1e-9 && quiet < REST_FRAMES {
                let dt = (max_s - simulated_s).min(SETTLE_STEP_S);
                self.settle_step(dt)?;
                simulated_s += dt;
                let now: Vec<[f32; 4]> = self
                    .sim
                    .gpu
                    .download_positions()
                    .context("reading guide positions")?;
                max_speed_mps = rest::frame_motion(&before, &now, dt).max_speed_mps;
                quiet = if max_speed_mps < REST_SPEED_MPS {
                    quiet + 1
                } else {
                    0
                };
                progress(simulated_s, max_speed_mps);
                before = now;
            }
            self.finish_settle()?;
            Ok(SettleOutcome {
                simulated_s,
                max_speed_mps,
                at_rest: quiet >= REST_FRAMES,
            })
        })()
        .classified()
    }

    /// One settle step of `dt` seconds with the head still: the simulation pass alone,
    /// recorded through the frame graph (which orders it after every earlier access, and knows
    /// the state buffers' accesses for the next frame).
    fn settle_step(&mut self, dt: f64) -> anyhow::Result<()> {
        let pose = self.frame.head_pose;
        let uses = self.sim.gpu.state_uses();
        let (sim, graph) = (&mut self.sim.gpu, &mut self.graph);
        let ctx = Arc::clone(&self.ctx);
        let mut result = Ok(());
        ctx.submit_and_wait(|cmd| {
            graph.begin_frame();
            graph.pass(&ctx, cmd, None, "settle", &uses, |pass| {
                result = sim.record(pass, dt, pose).map(|_| ());
            });
            Ok(())
        })?;
        result.context("settling the hair")
    }

    /// After settling: the frame state follows the settled guides.
    fn finish_settle(&mut self) -> anyhow::Result<()> {
        self.sim.sim_pose = self.frame.head_pose;
        let positions: Vec<[f32; 4]> = self
            .sim
            .gpu
            .download_positions()
            .context("reading guide positions")?;
        self.shadows.sphere = BoundingSphere::from_points(&points_of(&positions), SPHERE_PAD_M);
        self.sim.rest.restart(positions);
        self.geom.smooth_stale = true;
        Ok(())
    }
}
