//! Scenes B0..B6 of SPEC section 4 as head-motion scripts, and a runner that drives a
//! [`Simulator64`] through one and records [`FrameSample`]s.

use glam::{DQuat, DVec3};

use crate::metrics::{measure, FrameSample};
use crate::{
    EllipsoidCollider, HeadPose, SimError, SimParams, Simulator64, StrandSet, SyntheticGuides, WindParams,
};

/// Every scene holds the head still until this time so the hair settles first, s.
pub const MOTION_START_S: f64 = 2.0;

/// The benchmark scenes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SceneId {
    /// B0: still head, hair released from its rest shape.
    Settle,
    /// B1: still head, hair released standing up (leaning outwards) so it falls onto the head.
    Drape,
    /// B2: head shakes "no": yaw 0.6 rad amplitude at 1.5 Hz from `MOTION_START_S`.
    Shake,
    /// B3: head nods: pitch 0.4 rad amplitude at 1.2 Hz about a neck pivot 0.12 m below the centre.
    Nod,
    /// B4: dash: 1 m along +X in 0.1 s (quintic smootherstep: peak 18.75 m/s, 577 m/s^2).
    Dash,
    /// B5: spin: one full turn about +Y in 0.5 s (smootherstep: peak 23.6 rad/s).
    Spin,
    /// B6: still head in a 4 m/s wind along +X with 2 m/s gusts at 2 Hz, drag 3 /s.
    Wind,
}

/// Starting shape of the hair.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InitialShape {
    /// The rest shape.
    Rest,
    /// Straight up from each root, leaning 0.3 outwards, same segment lengths.
    StandingUp,
}

fn smootherstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * x * (x * (x * 6.0 - 15.0) + 10.0)
}

impl SceneId {
    /// All scenes in order B0..B6.
    pub const ALL: [SceneId; 7] = [
        SceneId::Settle,
        SceneId::Drape,
        SceneId::Shake,
        SceneId::Nod,
        SceneId::Dash,
        SceneId::Spin,
        SceneId::Wind,
    ];

    /// "B0".."B6" plus a word.
    pub fn name(self) -> &'static str {
        match self {
            SceneId::Settle => "B0-settle",
            SceneId::Drape => "B1-drape",
            SceneId::Shake => "B2-shake",
            SceneId::Nod => "B3-nod",
            SceneId::Dash => "B4-dash",
            SceneId::Spin => "B5-spin",
            SceneId::Wind => "B6-wind",
        }
    }

    /// Head pose at scene time `t_s`.
    pub fn head_pose(self, t_s: f64) -> HeadPose {
        let m = t_s - MOTION_START_S;
        let ramp = smootherstep(m / 0.3);
        match self {
            SceneId::Settle | SceneId::Drape | SceneId::Wind => HeadPose::IDENTITY,
            SceneId::Shake => {
                let yaw = if m > 0.0 {
                    0.6 * ramp * (std::f64::consts::TAU * 1.5 * m).sin()
                } else {
                    0.0
                };
                HeadPose::new(DQuat::from_rotation_y(yaw), DVec3::ZERO)
            }
            SceneId::Nod => {
                let pitch = if m > 0.0 {
                    0.4 * ramp * (std::f64::consts::TAU * 1.2 * m).sin()
                } else {
                    0.0
                };
                let pivot = DVec3::new(0.0, -0.12, 0.0);
                let r = DQuat::from_rotation_x(pitch);
                HeadPose::new(r, pivot - r * pivot)
            }
            SceneId::Dash => HeadPose::new(DQuat::IDENTITY, DVec3::new(smootherstep(m / 0.1), 0.0, 0.0)),
            SceneId::Spin => HeadPose::new(
                DQuat::from_rotation_y(std::f64::consts::TAU * smootherstep(m / 0.5)),
                DVec3::ZERO,
            ),
        }
    }

    /// The scene's wind (calm except B6).
    pub fn wind(self) -> WindParams {
        match self {
            SceneId::Wind => WindParams {
                velocity_mps: DVec3::new(4.0, 0.0, 0.0),
                turbulence_mps: 2.0,
                gust_frequency_hz: 2.0,
                drag_per_s: 3.0,
            },
            _ => WindParams::CALM,
        }
    }

    /// Starting shape.
    pub fn initial_shape(self) -> InitialShape {
        match self {
            SceneId::Drape => InitialShape::StandingUp,
            _ => InitialShape::Rest,
        }
    }

    /// Time span of the head's fast motion ("during"), s. Empty for still scenes.
    pub fn motion_span_s(self) -> (f64, f64) {
        match self {
            SceneId::Dash => (MOTION_START_S, MOTION_START_S + 0.1),
            SceneId::Spin => (MOTION_START_S, MOTION_START_S + 0.5),
            SceneId::Shake | SceneId::Nod | SceneId::Wind => (MOTION_START_S, f64::INFINITY),
            SceneId::Settle | SceneId::Drape => (0.0, 0.0),
        }
    }
}

/// Drives a simulator through a scene frame by frame.
#[derive(Debug, Clone)]
pub struct SceneRunner {
    /// The simulator (public so tests can inspect and poke it).
    pub sim: Simulator64,
    /// The scene being played.
    pub scene: SceneId,
    /// Scene time, s.
    pub time_s: f64,
}

impl SceneRunner {
    /// A runner for `scene` on the synthetic cap `guides`, with the scene's wind replacing
    /// `params.wind`.
    pub fn new(scene: SceneId, params: SimParams, guides: &SyntheticGuides) -> Result<Self, SimError> {
        Self::with_strands(scene, params, guides.strand_set(), guides.colliders())
    }

    /// A runner for `scene` on any guide set and colliders (head space), e.g. the project's own
    /// head; the scene's wind replaces `params.wind`. For B1 every root's outward direction is
    /// taken from the head-space origin, which must lie inside the head.
    pub fn with_strands<C: Into<EllipsoidCollider>>(
        scene: SceneId,
        mut params: SimParams,
        strands: StrandSet,
        colliders: impl IntoIterator<Item = C>,
    ) -> Result<Self, SimError> {
        params.wind = scene.wind();
        let mut sim = Simulator64::new(strands, params, colliders, scene.head_pose(0.0))?;
        if scene.initial_shape() == InitialShape::StandingUp {
            let strands = sim.strands().clone();
            let vps = strands.vertices_per_strand();
            let pose = scene.head_pose(0.0);
            let mut pos = sim.positions().to_vec();
            for s in 0..strands.strand_count() {
                let root = strands.rest_positions_head_m()[s * vps];
                let outward = root.normalize_or_zero();
                let dir = (DVec3::Y + outward * 0.3).normalize();
                let mut p = root;
                for v in 1..vps {
                    p += dir * strands.rest_lengths_m()[s * vps + v];
                    pos[s * vps + v] = pose.transform_point(p);
                }
            }
            sim.set_state(&pos, &pos)?;
        }
        Ok(Self {
            sim,
            scene,
            time_s: 0.0,
        })
    }

    /// Advances one frame of `dt_s` (scene time moves by `dt_s` even where the simulator clamps)
    /// and measures the result.
    pub fn frame(&mut self, dt_s: f64) -> Result<FrameSample, SimError> {
        if dt_s > 0.0 && dt_s.is_finite() {
            self.time_s += dt_s;
        }
        self.sim.advance(dt_s, self.scene.head_pose(self.time_s))?;
        Ok(measure(&self.sim, self.time_s))
    }

    /// Runs at a constant frame rate until scene time `until_s`, returning every frame's sample.
    pub fn run_until(&mut self, until_s: f64, dt_s: f64) -> Result<Vec<FrameSample>, SimError> {
        let mut out = Vec::new();
        while self.time_s < until_s - 1e-9 {
            out.push(self.frame(dt_s)?);
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dash_moves_one_metre_in_a_tenth_of_a_second() {
        let a = SceneId::Dash.head_pose(MOTION_START_S);
        let b = SceneId::Dash.head_pose(MOTION_START_S + 0.1);
        let d = (b.translation_m - a.translation_m).length();
        println!("dash distance {d} m");
        assert!((d - 1.0).abs() < 1e-12);
        // Smootherstep peak speed is 15/8 of the mean: 18.75 m/s.
        let e = 1e-6;
        let mid = MOTION_START_S + 0.05;
        let v = (SceneId::Dash.head_pose(mid + e).translation_m
            - SceneId::Dash.head_pose(mid - e).translation_m)
            .length()
            / (2.0 * e);
        println!("dash peak speed {v} m/s (expected 18.75)");
        assert!((v - 18.75).abs() < 1e-3);
    }

    #[test]
    fn nod_keeps_the_neck_pivot_fixed() {
        let pivot = DVec3::new(0.0, -0.12, 0.0);
        let p = SceneId::Nod.head_pose(MOTION_START_S + 0.7);
        assert!((p.transform_point(pivot) - pivot).length() < 1e-12);
        assert!(HeadPose::angle_between_rad(&HeadPose::IDENTITY, &p) > 0.1);
    }

    #[test]
    fn spin_ends_where_it_started() {
        let p = SceneId::Spin.head_pose(MOTION_START_S + 0.5);
        let x = DVec3::new(0.1, 0.0, 0.0);
        assert!((p.transform_point(x) - x).length() < 1e-12);
    }
}
