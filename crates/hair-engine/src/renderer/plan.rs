//! Planning a frame on the CPU: which passes run and why, before anything is recorded.
//!
//! Each pass decides for itself ([`super::passes::FramePass::plan`], in its own file), in frame
//! order, from the renderer's state, this frame's host-side inputs ([`PlanInputs`]) and the
//! decisions of the passes before it ([`Plan::runs`]). The plan is only those decisions: a pass
//! keeps what else it worked out while deciding (visibility flags, uniform blocks, its shader
//! variant) in the renderer's state it owns.

use super::passes::{frame, FrameInputs};
use super::*;
use vk_core::access::is_write;
use vk_core::graph::{Target, TargetKey};

/// Whether a pass runs this frame, and why.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Need {
    Run(String),
    Skip(String),
    /// As the named pass later in the frame decides (a pass that only feeds it, planned
    /// before it): resolved to `Run` or `Skip` once the whole frame is planned.
    Follows(&'static str),
}

impl Need {
    pub(super) fn runs(&self) -> bool {
        matches!(self, Need::Run(_))
    }

    /// `Run(why)` unless `force` (the reference path of [`Renderer::set_force_all`]), which runs
    /// every pass.
    pub(super) fn forced_or(force: bool, decide: impl FnOnce() -> Need) -> Need {
        if force {
            Need::Run("forced".into())
        } else {
            decide()
        }
    }
}

/// The host-side inputs of a frame every pass plans from.
pub(super) struct PlanInputs {
    pub(super) camera: Camera,
    /// Unit vector toward the light, world space.
    pub(super) toward_light: Vec3,
    /// The frame's uniform block as written.
    pub(super) frame: FrameUniforms,
    /// The material block as written.
    pub(super) material: MarschnerGpuParams,
}

/// This frame's decisions, in frame order (made on the CPU before recording).
pub(super) struct Plan {
    pub(super) inputs: PlanInputs,
    /// Seconds since the last frame, and the caller's targets (`None`: the renderer's own): what
    /// the passes declare their uses with ([`Self::frame_inputs`]).
    dt_s: f64,
    targets: Option<FrameTargets>,
    /// What the passes planned to run so far write, one entry per written use.
    writes: Vec<TargetKey>,
    /// The render path's frame ([`frame`]), which `decisions` follows.
    passes: &'static [&'static dyn super::passes::FramePass],
    decisions: Vec<(&'static str, Need)>,
}

impl Plan {
    /// The decision of `pass`, once it has been planned (`None` for a pass later in the frame or
    /// not in it).
    pub(super) fn need(&self, pass: &str) -> Option<&Need> {
        self.decisions
            .iter()
            .find(|(name, _)| *name == pass)
            .map(|(_, need)| need)
    }

    /// What the passes declare their uses with this frame.
    pub(super) fn frame_inputs(&self) -> FrameInputs<'_> {
        FrameInputs {
            dt_s: self.dt_s,
            targets: self.targets.as_ref(),
        }
    }

    /// The version `target` will have when the pass being planned runs: the graph's count of
    /// the passes that wrote it ([`vk_core::graph::FrameGraph::version`]) plus the passes
    /// planned to run before it this frame that write it.
    pub(super) fn version_at(&self, r: &Renderer, target: impl Into<Target>) -> u64 {
        let target = target.into();
        let key = target.key();
        r.graph.version(target) + self.writes.iter().filter(|k| **k == key).count() as u64
    }

    /// The render path's passes in frame order, each with this frame's decision.
    pub(super) fn passes(&self) -> impl Iterator<Item = (&'static dyn super::passes::FramePass, &Need)> {
        self.passes
            .iter()
            .copied()
            .zip(self.decisions.iter().map(|(_, need)| need))
    }

    /// Whether `pass` runs this frame (false for a pass not planned yet).
    pub(super) fn runs(&self, pass: &str) -> bool {
        self.need(pass).is_some_and(Need::runs)
    }
}

impl Renderer {
    /// Plans every pass of the render path's [`frame`] in order, resolves the passes that
    /// follow a later one's decision, and prepares those that run.
    pub(super) fn plan(
        &mut self,
        inputs: PlanInputs,
        dt_s: f64,
        targets: Option<FrameTargets>,
    ) -> anyhow::Result<Plan> {
        let passes = frame(self.render_path());
        let mut plan = Plan {
            inputs,
            dt_s,
            targets,
            writes: Vec::new(),
            passes,
            decisions: Vec::with_capacity(passes.len()),
        };
        for pass in passes {
            let need = pass.plan(self, &plan)?;
            if need.runs() {
                let uses = pass.uses(self, &plan.frame_inputs());
                let written = uses.iter().filter(|u| is_write(u.access));
                plan.writes.extend(written.map(|u| u.target.key()));
            }
            plan.decisions.push((pass.name(), need));
        }
        for k in 0..plan.decisions.len() {
            if let Need::Follows(leader) = plan.decisions[k].1 {
                let resolved = match plan.need(leader) {
                    Some(Need::Run(_)) => Need::Run(format!("the {leader} pass runs")),
                    Some(Need::Skip(_)) => Need::Skip(format!("the {leader} pass is skipped")),
                    _ => anyhow::bail!(
                        "pass {} follows {leader}, which is not planned after it",
                        plan.decisions[k].0
                    ),
                };
                plan.decisions[k].1 = resolved;
            }
        }
        for pass in passes {
            if plan.runs(pass.name()) {
                pass.prepare(self)?;
            }
        }
        Ok(plan)
    }
}
