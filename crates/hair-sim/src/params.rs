//! Simulation parameters, with units, defaults and validation.

use glam::DVec3;

use crate::SimError;

/// Which distance-constraint solver runs after the Verlet prediction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u32)]
pub enum SolverKind {
    /// Plain position-based Gauss-Seidel, root to tip, full stiffness, `iterations` sweeps.
    GaussSeidel = 0,
    /// XPBD (Macklin et al. 2016) with compliance `SimParams::compliance_m_per_n`; Lagrange
    /// multipliers are reset at the start of every internal step.
    Xpbd = 1,
    /// Dynamic follow-the-leader (Mueller et al. 2012): one root-to-tip pass that places each vertex
    /// at rest length from its leader, with velocity correction `ftl_velocity_correction`.
    FollowTheLeader = 2,
}

impl SolverKind {
    /// All solvers, for sweeps.
    pub const ALL: [SolverKind; 3] = [
        SolverKind::GaussSeidel,
        SolverKind::Xpbd,
        SolverKind::FollowTheLeader,
    ];

    /// Short name for tables.
    pub fn name(self) -> &'static str {
        match self {
            SolverKind::GaussSeidel => "gauss-seidel",
            SolverKind::Xpbd => "xpbd",
            SolverKind::FollowTheLeader => "dftl",
        }
    }
}

/// Which local bending term keeps each strand's rest shape relative to its own neighbourhood
/// (see [`crate::kernel`], "Bending"). Both hold the rest-frame relative vectors of TressFX's
/// local shape constraints: the rest offset from each vertex to the next, carried by a frame
/// parallel-transported from the head along the current strand; they differ in how strongly a
/// step pulls toward it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[repr(u32)]
pub enum BendModel {
    /// No local term: only the global shape force holds the style (the seed's design).
    #[default]
    Off = 0,
    /// XPBD (Macklin et al. 2016) on the rest-frame vector constraint, compliance `1 / k` per
    /// unit mass, the parent held as follow-the-leader holds it: the pull per step follows from
    /// the stiffness and the step, so the shape held does not depend on the substep count, and
    /// one root-to-tip sweep solves the chain.
    Xpbd = 1,
    /// TressFX 3/4's local shape constraint: a fixed blend per step toward the rest-frame
    /// target, here `k h0^2 / (1 + k h0^2)` at the reference step
    /// [`BEND_TRESSFX_REFERENCE_STEP_S`] whatever the actual step, as TressFX's blend is a per-
    /// iteration constant (stiffer per second with more substeps), shared between the two
    /// vertices of a segment by inverse mass as TressFX shares it.
    TressFx = 2,
}

/// The step at which [`BendModel::TressFx`]'s fixed blend is derived from the stiffness, s (the
/// default internal step, 1/60 s over 4 substeps).
pub const BEND_TRESSFX_REFERENCE_STEP_S: f64 = 1.0 / 240.0;

impl BendModel {
    /// Every model, for sweeps.
    pub const ALL: [BendModel; 3] = [BendModel::Off, BendModel::Xpbd, BendModel::TressFx];

    /// Short name for tables and scene files.
    pub fn name(self) -> &'static str {
        match self {
            BendModel::Off => "off",
            BendModel::Xpbd => "xpbd",
            BendModel::TressFx => "tressfx",
        }
    }

    /// The squared step (s^2) from which a step's blend is derived for an internal step of
    /// `step_s` (0 when off).
    pub fn blend_step_s2(self, step_s: f64) -> f64 {
        match self {
            BendModel::Off => 0.0,
            BendModel::Xpbd => step_s * step_s,
            BendModel::TressFx => BEND_TRESSFX_REFERENCE_STEP_S * BEND_TRESSFX_REFERENCE_STEP_S,
        }
    }
}

/// The bending joints' damping ratio the engine suggests with [`BendModel::Xpbd`] (critical):
/// the scene default for `sim.bend_damping_ratio`.
pub const BEND_DAMPING_RATIO: f64 = 1.0;

/// The local bending term: its model and its stiffness per unit mass, linear from root to tip
/// like the global shape stiffness.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BendParams {
    /// Which term (off by default).
    pub model: BendModel,
    /// Stiffness per unit mass at the root end, 1/s^2: a lone vertex whose parent is held sags
    /// `g / k` from its rest offset.
    pub stiffness_root_per_s2: f64,
    /// Stiffness per unit mass at the tip, 1/s^2.
    pub stiffness_tip_per_s2: f64,
    /// Damping ratio of each joint's spring ([`BendModel::Xpbd`] only): a dashpot
    /// `c = 2 zeta sqrt(k)` on the child's velocity relative to its parent's, integrated
    /// implicitly with the spring. Without it a stiff chain is a cascade of lightly damped
    /// oscillators of about the same frequency, each driving the next (the pull has no
    /// reaction on the parent), and the shake resonates down a curl: 24-vertex curls reached
    /// 9 m/s at 8 substeps and 17 m/s at 16 with zeta = 0 (at 4 substeps the implicit step's own
    /// damping, about k h / 2, hid it).
    pub damping_ratio: f64,
}

impl BendParams {
    /// No bending term.
    pub const OFF: BendParams = BendParams {
        model: BendModel::Off,
        stiffness_root_per_s2: 0.0,
        stiffness_tip_per_s2: 0.0,
        damping_ratio: 0.0,
    };

    /// Whether the term runs at all.
    pub fn is_active(&self) -> bool {
        self.model != BendModel::Off && (self.stiffness_root_per_s2 > 0.0 || self.stiffness_tip_per_s2 > 0.0)
    }
}

/// How frame time becomes internal steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TimePolicy {
    /// Fixed internal step `fixed_step_s / substeps` fed from an accumulator; the head pose is
    /// interpolated to every internal step's start and end. Frame-rate independent (the default).
    FixedAccumulator,
    /// `substeps` equal steps per frame of `dt / substeps`, with time-corrected Verlet
    /// (velocity scaled by `h / h_prev`, acceleration by `h (h + h_prev) / 2`).
    VariableTimeCorrected,
    /// `substeps` steps of `dt / substeps` with plain Verlet (the peer bug: implied velocity jumps
    /// when `dt` changes). Kept only so benchmarks can show why it is not used.
    VariableNaive,
}

/// Wind: a mean air velocity plus deterministic per-strand gusts, acting through linear drag.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindParams {
    /// Mean air velocity in world space, m/s.
    pub velocity_mps: DVec3,
    /// Gust amplitude per axis, m/s (value noise in [-1, 1] from an integer hash).
    pub turbulence_mps: f64,
    /// Gust key rate, Hz: the noise takes a new random value this often, smoothly interpolated.
    pub gust_frequency_hz: f64,
    /// Linear drag rate, 1/s: acceleration = drag * (air velocity - vertex velocity). Zero turns
    /// wind (and air drag) off.
    pub drag_per_s: f64,
}

impl WindParams {
    /// No wind and no air drag.
    pub const CALM: WindParams = WindParams {
        velocity_mps: DVec3::ZERO,
        turbulence_mps: 0.0,
        gust_frequency_hz: 2.0,
        drag_per_s: 0.0,
    };
}

/// All tunables of the dynamics stage. Lengths in metres, times in seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimParams {
    /// Gravity in world space, m/s^2.
    pub gravity_mps2: DVec3,
    /// Velocity damping rate, 1/s: each internal step of length h scales velocity by exp(-damping h),
    /// so the decay per second does not depend on the step size.
    pub damping_per_s: f64,
    /// Wind and air drag.
    pub wind: WindParams,
    /// Constraint solver.
    pub solver: SolverKind,
    /// Constraint sweeps per internal step (Gauss-Seidel, XPBD; DFTL always does one pass).
    pub iterations: u32,
    /// Internal steps per `fixed_step_s` (fixed policy) or per frame (variable policies).
    pub substeps: u32,
    /// Base step, s. The internal step is `fixed_step_s / substeps` under the fixed policy.
    pub fixed_step_s: f64,
    /// At most this much simulated time per frame, s; the rest of a longer frame is dropped.
    pub max_frame_dt_s: f64,
    /// Coulomb-like friction coefficient on the tangential displacement of a contact (0 = none).
    pub friction: f64,
    /// Viscous contact friction rate, 1/s: while a vertex touches a collider, its tangential
    /// displacement relative to the surface is scaled by `exp(-contact_damping h)` per step
    /// (on top of `friction`). It has no static part, so the settled drape does not depend on
    /// its history, yet it stops the slow sliding of vertices resting on the head: without it
    /// the default groom never came to rest (T10 on the head). 0 turns it off.
    pub contact_damping_per_s: f64,
    /// Contact shell, m: the colliders are joined by a smooth union of this blend radius (it
    /// fills the creases between ellipsoids by at most `shell ln 2`), and the viscous contact
    /// friction fades from full at the margin to none this far beyond it. It keeps each step a
    /// continuous function of the state, so resting hair settles instead of chattering between
    /// two ellipsoids or in and out of contact. 0 gives the hard union and a hard friction edge.
    pub contact_shell_m: f64,
    /// Hair is kept this far outside every collider sphere, m.
    pub collision_margin_m: f64,
    /// XPBD compliance (inverse stiffness) per unit mass, m/N; 0 is rigid.
    pub compliance_m_per_n: f64,
    /// DFTL velocity correction factor in [0, 1] (Mueller et al. s_damping).
    pub ftl_velocity_correction: f64,
    /// Fraction in [0, 1] of the head's rigid motion over each step applied to the free vertices
    /// (positions and previous positions alike, so it adds no velocity): the hair feels only
    /// `1 - head_motion_transfer` of the head's inertial forces.
    pub head_motion_transfer: f64,
    /// Global shape stiffness per unit mass at the root end, 1/s^2: each free vertex is pulled
    /// toward its head-carried rest position with acceleration `k (rest - x)`, `k` running
    /// linearly from this value (at the root) to [`SimParams::shape_stiffness_tip_per_s2`] (at
    /// the tip). A force (integrated implicitly), not a per-step blend, so its effect does not
    /// depend on the step (see [`crate::kernel`]). 0 at both ends turns it off.
    pub shape_stiffness_root_per_s2: f64,
    /// Global shape stiffness per unit mass at the tip, 1/s^2.
    pub shape_stiffness_tip_per_s2: f64,
    /// Shape damping rate, 1/s: each internal step scales every free vertex's velocity
    /// *relative to its head-carried rest position* by exp(-shape_damping h) (step-size
    /// independent like `damping_per_s`, but it damps swinging about the style, not motion with
    /// the head). 0 turns it off.
    pub shape_damping_per_s: f64,
    /// The local bending term that keeps the rest shape strand by strand (curls, spikes); off
    /// by default.
    pub bend: BendParams,
    /// Vertex speeds above this are clamped (linearly: the velocity is scaled to this length), m/s.
    pub max_speed_mps: f64,
    /// A head translation larger than this between two frames is a teleport, m.
    pub teleport_distance_m: f64,
    /// A head rotation larger than this between two frames is a teleport, rad.
    pub teleport_angle_rad: f64,
    /// How frame time becomes internal steps.
    pub time_policy: TimePolicy,
}

impl Default for SimParams {
    /// Defaults picked from the `bench::sweep` Pareto front (762 x 7 cap, 60 Hz frames): DFTL with
    /// 4 internal steps per 1/60 s (h = 1/240 s) was on the front for both shake (max strain 0.30 %)
    /// and dash (16.8 %) at 2.1 ms per frame on the f64 CPU reference, faster and less stretchy
    /// than Gauss-Seidel 2 x 4 (1.07 % / 19.0 %, 2.8-3.2 ms). Damping 2 /s settles B0 to a second
    /// difference of 2e-8 m by 10 s; Coulomb friction is off by default because any static
    /// friction leaves the drape history-dependent (T12 measured 20 mm RMS at friction 0.3).
    ///
    /// Shape: global shape stiffness 1500 /s^2 at the root falling to 40 /s^2 at the tip (a lone
    /// vertex sags g / k = 6.5..250 mm; the chain and the head carry most of it: the default
    /// groom's front hair slides 12 mm back along the skull as it settles, 35 mm at 400 /s^2,
    /// which bares the scalp behind the hairline) and shape damping 3 /s: the face stays clear
    /// and the tips still swing under B2 and B4 (tests/tests/sim_head.rs).
    /// Contacts: viscous contact friction 20 /s across a 2 mm shell with the colliders' smooth
    /// union: the default groom on the project's head comes to rest (T10 on the head: second
    /// difference 1.5e-9 m after 10 s, no vertex above 1e-4 m/s; with hard sequential contacts
    /// and no contact friction it was 2.4e-4 m with 494 vertices still moving).
    /// Head-motion transfer 0.75 (was 0.8) lets the hair feel a quarter of
    /// the head's inertia, enough for a visible swing under B2 while B4's worst strain stays at
    /// 0.24 (T5: <= 0.30; at 0.5..0.7 it reached 0.30..0.48). Collision margin 4 mm (was 2):
    /// it stands for the hair's own thickness on the skull and keeps the rendered strands off
    /// the skin (a guide's 58 mm chords dip up to 4.7 mm below the skull's ~90 mm curvature).
    fn default() -> Self {
        Self {
            gravity_mps2: DVec3::new(0.0, -9.81, 0.0),
            damping_per_s: 2.0,
            wind: WindParams::CALM,
            solver: SolverKind::FollowTheLeader,
            iterations: 2,
            substeps: 4,
            fixed_step_s: 1.0 / 60.0,
            max_frame_dt_s: 0.1,
            friction: 0.0,
            contact_damping_per_s: 20.0,
            contact_shell_m: 0.002,
            collision_margin_m: 0.004,
            compliance_m_per_n: 1e-6,
            ftl_velocity_correction: 0.9,
            head_motion_transfer: 0.75,
            shape_stiffness_root_per_s2: 1500.0,
            shape_stiffness_tip_per_s2: 40.0,
            shape_damping_per_s: 3.0,
            bend: BendParams::OFF,
            max_speed_mps: 30.0,
            teleport_distance_m: 2.0,
            teleport_angle_rad: std::f64::consts::FRAC_PI_2,
            time_policy: TimePolicy::FixedAccumulator,
        }
    }
}

impl SimParams {
    /// Internal step length under the fixed policy, s.
    pub fn internal_step_s(&self) -> f64 {
        self.fixed_step_s / f64::from(self.substeps.max(1))
    }

    /// Most internal steps one frame can run under the fixed policy (the dt clamp divided by the
    /// internal step, rounded up).
    pub fn max_steps_per_frame(&self) -> u32 {
        let n = (self.max_frame_dt_s / self.internal_step_s() - 1e-9).ceil();
        (n.max(1.0)) as u32
    }

    /// Checks every field against its documented range.
    pub fn validate(&self) -> Result<(), SimError> {
        fn bad(name: &'static str, value: f64, reason: &'static str) -> Result<(), SimError> {
            Err(SimError::BadParameter { name, value, reason })
        }
        if !self.gravity_mps2.is_finite() {
            return bad("gravity_mps2", f64::NAN, "must be finite");
        }
        if !self.wind.velocity_mps.is_finite() {
            return bad("wind.velocity_mps", f64::NAN, "must be finite");
        }
        let non_negative = [
            ("damping_per_s", self.damping_per_s),
            ("wind.turbulence_mps", self.wind.turbulence_mps),
            ("wind.gust_frequency_hz", self.wind.gust_frequency_hz),
            ("wind.drag_per_s", self.wind.drag_per_s),
            ("friction", self.friction),
            ("contact_damping_per_s", self.contact_damping_per_s),
            ("contact_shell_m", self.contact_shell_m),
            ("collision_margin_m", self.collision_margin_m),
            ("compliance_m_per_n", self.compliance_m_per_n),
            ("shape_stiffness_root_per_s2", self.shape_stiffness_root_per_s2),
            ("shape_stiffness_tip_per_s2", self.shape_stiffness_tip_per_s2),
            ("shape_damping_per_s", self.shape_damping_per_s),
            ("bend.stiffness_root_per_s2", self.bend.stiffness_root_per_s2),
            ("bend.stiffness_tip_per_s2", self.bend.stiffness_tip_per_s2),
            ("bend.damping_ratio", self.bend.damping_ratio),
        ];
        for (name, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return bad(name, v, "must be finite and >= 0");
            }
        }
        let positive = [
            ("fixed_step_s", self.fixed_step_s),
            ("max_frame_dt_s", self.max_frame_dt_s),
            ("max_speed_mps", self.max_speed_mps),
            ("teleport_distance_m", self.teleport_distance_m),
            ("teleport_angle_rad", self.teleport_angle_rad),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return bad(name, v, "must be finite and > 0");
            }
        }
        let unit = [
            ("ftl_velocity_correction", self.ftl_velocity_correction),
            ("head_motion_transfer", self.head_motion_transfer),
        ];
        for (name, v) in unit {
            if !(0.0..=1.0).contains(&v) {
                return bad(name, v, "must lie in [0, 1]");
            }
        }
        if self.iterations == 0 || self.iterations > 256 {
            return bad("iterations", f64::from(self.iterations), "must lie in 1..=256");
        }
        if self.substeps == 0 || self.substeps > 64 {
            return bad("substeps", f64::from(self.substeps), "must lie in 1..=64");
        }
        // The drag term is integrated explicitly; beyond 1/h it overshoots and oscillates.
        if self.wind.drag_per_s * self.internal_step_s() >= 1.0 {
            return bad(
                "wind.drag_per_s",
                self.wind.drag_per_s,
                "must be < 1 / internal step",
            );
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate_and_clamp_steps() {
        let p = SimParams::default();
        p.validate().unwrap();
        // 0.1 s of frame at 1/240 s internal steps is 24 steps.
        println!("max steps per frame {}", p.max_steps_per_frame());
        assert_eq!(p.max_steps_per_frame(), 24);
    }

    #[test]
    fn out_of_range_fields_are_rejected() {
        let mut p = SimParams {
            iterations: 0,
            ..SimParams::default()
        };
        assert!(p.validate().is_err());
        p.iterations = 1;
        p.head_motion_transfer = 1.5;
        assert!(p.validate().is_err());
        p.head_motion_transfer = 0.5;
        p.fixed_step_s = f64::NAN;
        assert!(p.validate().is_err());
    }
}
