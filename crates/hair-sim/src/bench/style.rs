//! Style keeping: how well a groom holds its rest shape under gravity and through a shake, per
//! bending model and stiffness ([`style_keeping`]; `nalu bench sim` tabulates it).

use std::sync::Arc;

use glam::DVec3;
use vk_core::Context;

use crate::gpu::xyz_m;
use crate::metrics::segment_strains;
use crate::scenes::{SceneId, MOTION_START_S};
use crate::{EllipsoidCollider, HeadPose, SimError, SimGpu, SimParams, StrandSet};

/// One groom under one set of parameters: settled on the still head, then shaken.
#[derive(Debug, Clone, PartialEq)]
pub struct StyleRow {
    /// Mean height of tip over root along the head's up axis at rest, m.
    pub rest_tip_height_m: f64,
    /// The same after the settle, m.
    pub settled_tip_height_m: f64,
    /// The lowest mean tip height of any frame of the shake, m.
    pub shake_min_tip_height_m: f64,
    /// Mean angle between each segment and its rest direction, in head space, after the settle
    /// (rad).
    pub settled_angle_dev_rad: f64,
    /// The largest mean angle deviation of any frame of the shake (rad).
    pub shake_max_angle_dev_rad: f64,
    /// Mean turning angle between consecutive segments after the settle over the same at rest
    /// (1: the curls keep their curvature; NaN for straight grooms).
    pub settled_turning_ratio: f64,
    /// Largest segment strain over the shake.
    pub strain_max: f64,
    /// Mean over strands of the tip's largest distance from its settled place in head space
    /// during the shake, m: how far the hair swings.
    pub tip_travel_m: f64,
    /// Median wall-clock ms of one 1/60 s frame of the shake (submitted and waited for).
    pub wall_ms: f64,
}

impl StyleRow {
    /// Settled tip height over rest tip height.
    pub fn settled_height_ratio(&self) -> f64 {
        self.settled_tip_height_m / self.rest_tip_height_m
    }

    /// The shake's lowest tip height over rest tip height.
    pub fn shake_height_ratio(&self) -> f64 {
        self.shake_min_tip_height_m / self.rest_tip_height_m
    }
}

/// A groom whose mean rest turning angle is below this (rad, about 3 degrees) is straight.
pub const STRAIGHT_TURNING_RAD: f64 = 0.05;

/// Head-space positions of `world` under `pose`.
fn to_head(pose: &HeadPose, world: &[DVec3]) -> Vec<DVec3> {
    let inv = pose.inverse();
    world.iter().map(|p| inv.transform_point(*p)).collect()
}

/// Mean tip-over-root height along head +Y, m.
fn mean_tip_height_m(head: &[DVec3], vcount: usize) -> f64 {
    let n = head.len() / vcount;
    (0..n)
        .map(|s| head[s * vcount + vcount - 1].y - head[s * vcount].y)
        .sum::<f64>()
        / n as f64
}

/// Mean angle between each segment and its rest direction (rad).
fn mean_angle_dev_rad(head: &[DVec3], rest: &[DVec3], vcount: usize) -> f64 {
    let (mut sum, mut count) = (0.0, 0usize);
    for i in 0..head.len() {
        if i % vcount == 0 {
            continue;
        }
        let (a, b) = (head[i] - head[i - 1], rest[i] - rest[i - 1]);
        if a.length() > 1e-9 && b.length() > 1e-9 {
            sum += a.normalize().dot(b.normalize()).clamp(-1.0, 1.0).acos();
            count += 1;
        }
    }
    sum / count.max(1) as f64
}

/// Mean turning angle between consecutive segments (rad).
fn mean_turning_rad(p: &[DVec3], vcount: usize) -> f64 {
    let (mut sum, mut count) = (0.0, 0usize);
    for s in 0..p.len() / vcount {
        let q = &p[s * vcount..(s + 1) * vcount];
        for j in 1..vcount - 1 {
            let (a, b) = (q[j] - q[j - 1], q[j + 1] - q[j]);
            if a.length() > 1e-9 && b.length() > 1e-9 {
                sum += a.normalize().dot(b.normalize()).clamp(-1.0, 1.0).acos();
                count += 1;
            }
        }
    }
    sum / count.max(1) as f64
}

/// Runs `strands` on the GPU: `settle_s` on the still head (B2's pose before its motion), then
/// `shake_s` of B2's shake, measuring every shake frame.
pub fn style_keeping(
    ctx: &Arc<Context>,
    strands: &StrandSet,
    colliders: &[EllipsoidCollider],
    params: SimParams,
    settle_s: f64,
    shake_s: f64,
) -> Result<StyleRow, SimError> {
    const FRAME_S: f64 = 1.0 / 60.0;
    let scene = SceneId::Shake;
    let vcount = strands.vertices_per_strand();
    let rest = strands.rest_positions_head_m();
    let mut sim = SimGpu::new(ctx, strands, &params, colliders, scene.head_pose(0.0))?;
    let mut solo = crate::gpu::SoloSim::default();
    let mut frame = |sim: &mut SimGpu, pose: HeadPose| -> Result<f64, SimError> {
        let t = std::time::Instant::now();
        let mut out = Ok(());
        ctx.submit_and_wait(|cmd| {
            out = solo.record(ctx, cmd, sim, FRAME_S, pose).map(|_| ());
            Ok(())
        })?;
        out?;
        Ok(t.elapsed().as_secs_f64() * 1e3)
    };
    let settle_frames = (settle_s / FRAME_S).round() as usize;
    let still = scene.head_pose(0.0);
    for _ in 0..settle_frames {
        frame(&mut sim, still)?;
    }
    let settled = to_head(&still, &xyz_m(&sim.download_positions()?));
    let mut row = StyleRow {
        rest_tip_height_m: mean_tip_height_m(rest, vcount),
        settled_tip_height_m: mean_tip_height_m(&settled, vcount),
        shake_min_tip_height_m: f64::INFINITY,
        settled_angle_dev_rad: mean_angle_dev_rad(&settled, rest, vcount),
        shake_max_angle_dev_rad: 0.0,
        settled_turning_ratio: {
            // A straight groom has no curvature to keep.
            let rest_turn = mean_turning_rad(rest, vcount);
            if rest_turn > STRAIGHT_TURNING_RAD {
                mean_turning_rad(&settled, vcount) / rest_turn
            } else {
                f64::NAN
            }
        },
        strain_max: 0.0,
        tip_travel_m: 0.0,
        wall_ms: f64::NAN,
    };
    let strand_count = strands.strand_count();
    let mut travel = vec![0.0f64; strand_count];
    let mut wall = Vec::new();
    let shake_frames = (shake_s / FRAME_S).round() as usize;
    for f in 1..=shake_frames {
        let pose = scene.head_pose(MOTION_START_S + f as f64 * FRAME_S);
        wall.push(frame(&mut sim, pose)?);
        let world = xyz_m(&sim.download_positions()?);
        let head = to_head(&pose, &world);
        row.shake_min_tip_height_m = row.shake_min_tip_height_m.min(mean_tip_height_m(&head, vcount));
        row.shake_max_angle_dev_rad = row
            .shake_max_angle_dev_rad
            .max(mean_angle_dev_rad(&head, rest, vcount));
        row.strain_max = segment_strains(strands, &world)
            .into_iter()
            .fold(row.strain_max, f64::max);
        for (s, t) in travel.iter_mut().enumerate() {
            let tip = s * vcount + vcount - 1;
            *t = t.max(head[tip].distance(settled[tip]));
        }
    }
    row.tip_travel_m = travel.iter().sum::<f64>() / strand_count.max(1) as f64;
    row.wall_ms = vk_core::profiler::median(&wall).unwrap_or(f64::NAN);
    Ok(row)
}
