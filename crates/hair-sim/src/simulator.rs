//! The f64 CPU reference simulator: owns the strand state and runs frame plans through the kernel.

use glam::DVec3;

use crate::kernel::{step_strand, StrandState, WorldCollider};
use crate::{EllipsoidCollider, FrameClock, FramePlan, HeadPose, SimError, SimParams, StrandSet};

/// Checks that a replacement state has one finite position and previous position per vertex.
pub(crate) fn check_state(
    strands: &StrandSet,
    positions: &[DVec3],
    previous: &[DVec3],
) -> Result<(), SimError> {
    let n = strands.vertex_count();
    let vps = strands.vertices_per_strand();
    for which in [positions, previous] {
        if which.len() != n {
            return Err(SimError::RaggedStrands {
                positions: which.len(),
                vertices_per_strand: vps,
            });
        }
        if let Some(i) = which.iter().position(|p| !p.is_finite()) {
            return Err(SimError::NonFinitePosition {
                strand: i / vps,
                vertex: i % vps,
                value: which[i].to_array(),
            });
        }
    }
    Ok(())
}

/// What one call to [`Simulator64::advance`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameReport {
    /// Internal steps run (a teleport counts as one).
    pub steps: usize,
    /// Frame time dropped by the dt clamp, s.
    pub dropped_s: f64,
    /// Whether the head jump was treated as a teleport.
    pub teleported: bool,
}

/// The float64 reference of the GPU algorithm.
#[derive(Debug, Clone)]
pub struct Simulator64 {
    strands: StrandSet,
    params: SimParams,
    colliders: Vec<EllipsoidCollider>,
    clock: FrameClock,
    positions: Vec<DVec3>,
    previous: Vec<DVec3>,
    lambda: Vec<f64>,
}

impl Simulator64 {
    /// A simulator with the strands at rest, carried by the head at `pose`, with zero velocity.
    /// `colliders` are spheres ([`crate::Collider`]) or [`EllipsoidCollider`]s, in head space.
    pub fn new<C: Into<EllipsoidCollider>>(
        strands: StrandSet,
        params: SimParams,
        colliders: impl IntoIterator<Item = C>,
        pose: HeadPose,
    ) -> Result<Self, SimError> {
        params.validate()?;
        let colliders: Vec<EllipsoidCollider> = colliders.into_iter().map(Into::into).collect();
        EllipsoidCollider::validate_all(&colliders)?;
        let pose = pose.validated()?;
        let n = strands.vertex_count();
        let mut sim = Self {
            clock: FrameClock::new(pose, &params),
            strands,
            params,
            colliders,
            positions: vec![DVec3::ZERO; n],
            previous: vec![DVec3::ZERO; n],
            lambda: vec![0.0; n],
        };
        sim.reset(pose)?;
        Ok(sim)
    }

    /// Explicit reset: every strand back to its rest shape carried by the head at `pose`, zero
    /// velocity, no time pending.
    pub fn reset(&mut self, pose: HeadPose) -> Result<(), SimError> {
        let pose = pose.validated()?;
        for (i, r) in self.strands.rest_positions_head_m().iter().enumerate() {
            self.positions[i] = pose.transform_point(*r);
            self.previous[i] = self.positions[i];
        }
        self.clock.reset_pose(pose);
        Ok(())
    }

    /// Replaces the state (positions and previous positions, world space, metres), e.g. to start a
    /// scene from a non-rest shape. Roots are re-pinned on the next step.
    pub fn set_state(&mut self, positions: &[DVec3], previous: &[DVec3]) -> Result<(), SimError> {
        check_state(&self.strands, positions, previous)?;
        self.positions.copy_from_slice(positions);
        self.previous.copy_from_slice(previous);
        Ok(())
    }

    /// Advances by one frame of `dt_s` seconds that ends with the head at `pose`.
    /// See [`FrameClock::plan_frame`] for the time policy.
    pub fn advance(&mut self, dt_s: f64, pose: HeadPose) -> Result<FrameReport, SimError> {
        let pose = pose.validated()?;
        let plan = self.clock.plan_frame(dt_s, pose, &self.params);
        self.run_plan(&plan);
        Ok(FrameReport {
            steps: plan.steps.len(),
            dropped_s: plan.dropped_s,
            teleported: plan.teleported,
        })
    }

    /// Runs the steps of a plan made by this simulator's clock.
    fn run_plan(&mut self, plan: &FramePlan) {
        let vps = self.strands.vertices_per_strand();
        // One strand's DFTL scratch, reused by every strand and step.
        let mut ftl_correction = vec![DVec3::ZERO; vps];
        for step in &plan.steps {
            let colliders: Vec<WorldCollider> = self
                .colliders
                .iter()
                .map(|c| WorldCollider::place(c, &step.head_end))
                .collect();
            let chunks = self
                .positions
                .chunks_mut(vps)
                .zip(self.previous.chunks_mut(vps))
                .zip(self.lambda.chunks_mut(vps));
            for (s, ((positions, previous), lambda)) in chunks.enumerate() {
                step_strand(
                    s,
                    &self.strands,
                    &self.params,
                    step,
                    &colliders,
                    StrandState {
                        positions,
                        previous,
                        lambda,
                        ftl_correction: &mut ftl_correction,
                    },
                );
            }
        }
    }

    /// Current positions, world space, m, guide-major.
    pub fn positions(&self) -> &[DVec3] {
        &self.positions
    }

    /// Positions one internal step earlier, m.
    pub fn previous_positions(&self) -> &[DVec3] {
        &self.previous
    }

    /// Rest data.
    pub fn strands(&self) -> &StrandSet {
        &self.strands
    }

    /// Parameters.
    pub fn params(&self) -> &SimParams {
        &self.params
    }

    /// Colliders in head space.
    pub fn colliders(&self) -> &[EllipsoidCollider] {
        &self.colliders
    }

    /// The frame clock (simulated time, head pose at simulated time).
    pub fn clock(&self) -> &FrameClock {
        &self.clock
    }

    /// Vertex velocities estimated from the last step, m/s.
    pub fn velocities_mps(&self) -> Vec<DVec3> {
        let inv_h = 1.0 / self.clock.last_step_s();
        self.positions
            .iter()
            .zip(&self.previous)
            .map(|(x, p)| (*x - *p) * inv_h)
            .collect()
    }
}
