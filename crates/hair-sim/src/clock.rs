//! Time policy: turns (frame dt, head pose at frame end) into a list of internal steps, each with
//! the head pose at its start and end and the Verlet coefficients. Shared by the CPU reference and
//! the GPU path, so both step identically.

use glam::DAffine3;

use crate::wind::GustPhase;
use crate::{HeadPose, SimParams, TimePolicy};

/// Everything one internal step needs besides the constant parameters. Converted to the GPU's
/// [`crate::SimStepUniforms`] by [`crate::SimStepUniforms::from_step`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepCoefficients {
    /// Head pose at the start of the step.
    pub head_start: HeadPose,
    /// Head pose at the end of the step (roots are pinned to it).
    pub head_end: HeadPose,
    /// World-space rigid motion applied to free vertices and their previous positions before the
    /// Verlet update: `interpolate(start, end, head_motion_transfer) * start^-1`, or, on a teleport,
    /// the whole jump `end * start^-1` applied to every vertex.
    pub transfer: DAffine3,
    /// Maps a collider surface point at the step end back to where it was at the step start, in
    /// the frame the previous positions live in after `transfer`: `transfer * start * end^-1`.
    pub collider_prev_from_end: DAffine3,
    /// This step's length h, s.
    pub step_s: f64,
    /// 1 / previous step length, 1/s (turns x - x_prev into a velocity).
    pub inv_prev_step_per_s: f64,
    /// Multiplies x - x_prev in the Verlet update: damping exp(-d h), times h / h_prev when
    /// time-corrected.
    pub velocity_scale: f64,
    /// Multiplies acceleration in the Verlet update, s^2: h (h + h_prev) / 2 (h^2 at constant h).
    pub accel_scale_s2: f64,
    /// Multiplies the velocity relative to the head-carried rest pose: exp(-shape_damping h)
    /// (1 on a teleport step).
    pub shape_velocity_scale: f64,
    /// `exp(-contact_damping h)`: the share of a contact's tangential displacement relative to
    /// the surface that survives the step (viscous contact friction).
    pub contact_tangent_scale: f64,
    /// h_prev / h: rescales a displacement over this step to the previous step's length.
    pub prev_over_this_step: f64,
    /// XPBD compliance divided by h^2.
    pub xpbd_alpha_tilde: f64,
    /// Largest displacement per step the velocity clamp allows, m.
    pub max_step_displacement_m: f64,
    /// Gust noise phase at the step end.
    pub gust: GustPhase,
    /// Simulated time at the step end, s.
    pub time_end_s: f64,
    /// A teleport step: only `transfer` is applied (to every vertex) and the roots re-pinned.
    pub teleport: bool,
}

/// The steps one frame runs.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FramePlan {
    /// Internal steps in order (a teleport step, when present, comes first).
    pub steps: Vec<StepCoefficients>,
    /// Frame time dropped by the dt clamp, s.
    pub dropped_s: f64,
    /// Whether a teleport was detected this frame.
    pub teleported: bool,
}

/// Simulated time bookkeeping across frames.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameClock {
    accumulator_s: f64,
    pose_at_sim_time: HeadPose,
    prev_step_s: f64,
    steps_done: u64,
    variable_time_s: f64,
}

impl FrameClock {
    /// A clock at time 0 with the head at `pose`.
    pub fn new(pose: HeadPose, params: &SimParams) -> Self {
        Self {
            accumulator_s: 0.0,
            pose_at_sim_time: pose,
            prev_step_s: params.internal_step_s(),
            steps_done: 0,
            variable_time_s: 0.0,
        }
    }

    /// Head pose at the current simulated time.
    pub fn pose(&self) -> HeadPose {
        self.pose_at_sim_time
    }

    /// Simulated time, s.
    pub fn time_s(&self) -> f64 {
        match self.variable_time_s {
            t if t > 0.0 => t,
            _ => self.steps_done as f64 * self.prev_step_s,
        }
    }

    /// Internal steps run so far.
    pub fn steps_done(&self) -> u64 {
        self.steps_done
    }

    /// Length of the most recent internal step, s.
    pub fn last_step_s(&self) -> f64 {
        self.prev_step_s
    }

    /// Restarts the head at `pose` with no time pending (used by an explicit reset).
    pub fn reset_pose(&mut self, pose: HeadPose) {
        self.pose_at_sim_time = pose;
        self.accumulator_s = 0.0;
    }

    /// Plans one frame of `dt_s` seconds ending with the head at `pose`.
    ///
    /// `dt_s <= 0` or NaN is an exact no-op (the pose is ignored). At most `max_frame_dt_s` is
    /// simulated; the rest is dropped (and reported). A head jump beyond the teleport thresholds
    /// first moves the whole state rigidly, then the frame runs with the head at rest.
    pub fn plan_frame(&mut self, dt_s: f64, pose: HeadPose, params: &SimParams) -> FramePlan {
        let mut plan = FramePlan::default();
        if !dt_s.is_finite() || dt_s <= 0.0 {
            return plan;
        }
        let dt = dt_s.min(params.max_frame_dt_s);
        plan.dropped_s = dt_s - dt;

        let from = self.pose_at_sim_time;
        let jump_m = (pose.translation_m - from.translation_m).length();
        let jump_rad = HeadPose::angle_between_rad(&from, &pose);
        if jump_m > params.teleport_distance_m || jump_rad > params.teleport_angle_rad {
            let motion = pose.to_affine() * from.to_affine().inverse();
            plan.steps.push(StepCoefficients {
                head_start: from,
                head_end: pose,
                transfer: motion,
                collider_prev_from_end: DAffine3::IDENTITY,
                step_s: self.prev_step_s,
                inv_prev_step_per_s: 1.0 / self.prev_step_s,
                velocity_scale: 1.0,
                accel_scale_s2: 0.0,
                shape_velocity_scale: 1.0,
                contact_tangent_scale: 1.0,
                prev_over_this_step: 1.0,
                xpbd_alpha_tilde: 0.0,
                max_step_displacement_m: 0.0,
                gust: GustPhase::at(self.time_s(), params.wind.gust_frequency_hz),
                time_end_s: self.time_s(),
                teleport: true,
            });
            plan.teleported = true;
            self.pose_at_sim_time = pose;
        }

        match params.time_policy {
            TimePolicy::FixedAccumulator => self.plan_fixed(dt, pose, params, &mut plan),
            TimePolicy::VariableTimeCorrected | TimePolicy::VariableNaive => {
                self.plan_variable(dt, pose, params, &mut plan)
            }
        }
        plan
    }

    fn plan_fixed(&mut self, dt: f64, pose: HeadPose, params: &SimParams, plan: &mut FramePlan) {
        let h = params.internal_step_s();
        let span = self.accumulator_s + dt;
        // The epsilon keeps 1/30 s from becoming 7.9999 steps of 1/240 s.
        let wanted = (span / h + 1e-7).floor().max(0.0) as u64;
        let cap = u64::from(params.max_steps_per_frame());
        let start_pose = self.pose_at_sim_time;
        let (n, capped) = if wanted > cap {
            (cap, true)
        } else {
            (wanted, false)
        };
        let mut prev_end = start_pose;
        for j in 1..=n {
            // Capped frames spread the head's whole motion over the steps that do run, so the
            // head path stays continuous; otherwise each step ends at its true time in the span.
            let fraction = if capped {
                j as f64 / n as f64
            } else {
                (j as f64 * h / span).min(1.0)
            };
            let end = HeadPose::interpolate(&start_pose, &pose, fraction);
            let step = self.make_step(prev_end, end, h, h, params);
            plan.steps.push(step);
            prev_end = end;
        }
        if capped {
            plan.dropped_s += (span - n as f64 * h).max(0.0);
            self.accumulator_s = 0.0;
        } else {
            self.accumulator_s = (span - n as f64 * h).max(0.0);
        }
        self.pose_at_sim_time = prev_end;
    }

    fn plan_variable(&mut self, dt: f64, pose: HeadPose, params: &SimParams, plan: &mut FramePlan) {
        let n = params.substeps.max(1);
        let h = dt / f64::from(n);
        let start_pose = self.pose_at_sim_time;
        let mut prev_end = start_pose;
        for j in 1..=n {
            let end = if j == n {
                pose
            } else {
                HeadPose::interpolate(&start_pose, &pose, f64::from(j) / f64::from(n))
            };
            let h_prev = self.prev_step_s;
            let step = self.make_step(prev_end, end, h, h_prev, params);
            plan.steps.push(step);
            prev_end = end;
        }
        self.pose_at_sim_time = pose;
    }

    fn make_step(
        &mut self,
        start: HeadPose,
        end: HeadPose,
        h: f64,
        h_prev: f64,
        params: &SimParams,
    ) -> StepCoefficients {
        let damping = (-params.damping_per_s * h).exp();
        let (velocity_scale, accel_scale_s2) = match params.time_policy {
            TimePolicy::FixedAccumulator | TimePolicy::VariableNaive => (damping, h * h),
            TimePolicy::VariableTimeCorrected => (damping * h / h_prev, h * (h + h_prev) * 0.5),
        };
        let start_a = start.to_affine();
        let end_a = end.to_affine();
        let partial = HeadPose::interpolate(&start, &end, params.head_motion_transfer).to_affine();
        let transfer = partial * start_a.inverse();
        let collider_prev_from_end = transfer * start_a * end_a.inverse();
        self.steps_done += 1;
        self.prev_step_s = h;
        let time_end_s = match params.time_policy {
            TimePolicy::FixedAccumulator => self.steps_done as f64 * h,
            _ => {
                self.variable_time_s += h;
                self.variable_time_s
            }
        };
        StepCoefficients {
            head_start: start,
            head_end: end,
            transfer,
            collider_prev_from_end,
            step_s: h,
            inv_prev_step_per_s: 1.0 / h_prev,
            velocity_scale,
            accel_scale_s2,
            shape_velocity_scale: (-params.shape_damping_per_s * h).exp(),
            contact_tangent_scale: (-params.contact_damping_per_s * h).exp(),
            prev_over_this_step: h_prev / h,
            xpbd_alpha_tilde: params.compliance_m_per_n / (h * h),
            max_step_displacement_m: params.max_speed_mps * h,
            gust: GustPhase::at(time_end_s, params.wind.gust_frequency_hz),
            time_end_s,
            teleport: false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{DQuat, DVec3};

    #[test]
    fn zero_and_nan_dt_plan_nothing() {
        let p = SimParams::default();
        let mut c = FrameClock::new(HeadPose::IDENTITY, &p);
        let before = c.clone();
        let moved = HeadPose::new(DQuat::IDENTITY, DVec3::X);
        assert!(c.plan_frame(0.0, moved, &p).steps.is_empty());
        assert!(c.plan_frame(f64::NAN, moved, &p).steps.is_empty());
        assert!(c.plan_frame(-1.0, moved, &p).steps.is_empty());
        assert_eq!(c, before);
    }

    #[test]
    fn fixed_policy_counts_steps_and_clamps() {
        let p = SimParams::default(); // 1/240 s internal step, 0.1 s clamp
        let mut c = FrameClock::new(HeadPose::IDENTITY, &p);
        let mut total = 0;
        for _ in 0..30 {
            total += c.plan_frame(1.0 / 30.0, HeadPose::IDENTITY, &p).steps.len();
        }
        println!("30 frames of 1/30 s -> {total} steps (expected 240)");
        assert_eq!(total, 240);
        let plan = c.plan_frame(1.0, HeadPose::IDENTITY, &p);
        println!(
            "1 s hitch -> {} steps, {} s dropped",
            plan.steps.len(),
            plan.dropped_s
        );
        assert_eq!(plan.steps.len(), 24);
        assert!((plan.dropped_s - 0.9).abs() < 1e-9);
    }

    #[test]
    fn head_path_is_continuous_across_frames() {
        let p = SimParams::default();
        let mut c = FrameClock::new(HeadPose::IDENTITY, &p);
        let mut last_end = HeadPose::IDENTITY;
        for f in 1..=20 {
            let t = f as f64 / 144.0;
            let pose = HeadPose::new(DQuat::from_rotation_y(t), DVec3::new(t, 0.0, 0.0));
            for s in c.plan_frame(1.0 / 144.0, pose, &p).steps {
                assert_eq!(s.head_start, last_end);
                last_end = s.head_end;
            }
        }
    }

    #[test]
    fn teleport_is_detected_and_moves_everything() {
        let p = SimParams::default();
        let mut c = FrameClock::new(HeadPose::IDENTITY, &p);
        let far = HeadPose::new(DQuat::IDENTITY, DVec3::new(100.0, 0.0, 0.0));
        let plan = c.plan_frame(1.0 / 60.0, far, &p);
        assert!(plan.teleported && plan.steps[0].teleport);
        let moved = plan.steps[0].transfer.transform_point3(DVec3::new(0.0, 1.0, 0.0));
        assert!((moved - DVec3::new(100.0, 1.0, 0.0)).length() < 1e-12);
        // The remaining steps of the frame see a still head.
        for s in &plan.steps[1..] {
            assert_eq!(s.head_start, far);
            assert_eq!(s.head_end, far);
        }
    }
}
