//! Measurements of a simulator state: strain, penetration, speed, energy, root pinning, finiteness.

use glam::DVec3;

use crate::kernel::shape_stiffness_per_s2;
use crate::{penetration_depth_m, Simulator64, StrandSet};

/// Segments with a rest length below this (m) are left out of strain statistics (their strain is
/// undefined).
pub const MIN_MEASURED_REST_M: f64 = 1e-9;

/// One frame's measurements.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FrameSample {
    /// Scene time at the end of the frame, s.
    pub time_s: f64,
    /// Largest strain |len / rest - 1| over all segments.
    pub strain_max: f64,
    /// Mean strain over all segments.
    pub strain_mean: f64,
    /// 99th percentile strain this frame.
    pub strain_p99: f64,
    /// Deepest free vertex inside any collider (exact distance, margin not counted), m; 0 when
    /// none is inside.
    pub penetration_max_m: f64,
    /// Free vertices inside some collider.
    pub inside_vertices: usize,
    /// Free (non-root) vertices.
    pub free_vertices: usize,
    /// Fastest free vertex, m/s (from the last internal step).
    pub peak_speed_mps: f64,
    /// Kinetic energy of the free vertices (unit masses), J.
    pub kinetic_j: f64,
    /// Gravitational potential energy of the free vertices relative to the world origin, J.
    pub potential_j: f64,
    /// Potential energy of the global shape force, `sum k_i |x_i - target_i|^2 / 2`, J.
    pub shape_potential_j: f64,
    /// Largest distance of a root from its head-transformed rest root, m.
    pub root_error_max_m: f64,
    /// Whether every position and previous position is finite.
    pub finite: bool,
}

impl FrameSample {
    /// Kinetic plus gravitational plus shape potential energy, J.
    pub fn total_energy_j(&self) -> f64 {
        self.kinetic_j + self.potential_j + self.shape_potential_j
    }
}

/// Strain of every measured segment, in vertex order.
pub fn strains(sim: &Simulator64) -> Vec<f64> {
    segment_strains(sim.strands(), sim.positions())
}

/// Strain of every measured segment of a state `pos` (world m, guide-major) of `s`, in vertex
/// order (for states that do not live in a [`Simulator64`], e.g. read back from the GPU).
pub fn segment_strains(s: &StrandSet, pos: &[DVec3]) -> Vec<f64> {
    let vps = s.vertices_per_strand();
    let rest = s.rest_lengths_m();
    let mut out = Vec::with_capacity(s.vertex_count());
    for i in 0..pos.len() {
        if i % vps == 0 || rest[i] < MIN_MEASURED_REST_M {
            continue;
        }
        out.push(((pos[i] - pos[i - 1]).length() / rest[i] - 1.0).abs());
    }
    out
}

/// Measures the current state; `time_s` is stored as given.
pub fn measure(sim: &Simulator64, time_s: f64) -> FrameSample {
    let s = sim.strands();
    let vps = s.vertices_per_strand();
    let pos = sim.positions();
    let prev = sim.previous_positions();
    let mut strain = strains(sim);
    let (strain_max, strain_mean, strain_p99) = if strain.is_empty() {
        (0.0, 0.0, 0.0)
    } else {
        let max = strain.iter().cloned().fold(0.0, f64::max);
        let mean = strain.iter().sum::<f64>() / strain.len() as f64;
        strain.sort_by(f64::total_cmp);
        let k = ((strain.len() as f64) * 0.99).ceil() as usize;
        (max, mean, strain[k.clamp(1, strain.len()) - 1])
    };
    let pose = sim.clock().pose();
    let world_to_head = pose.inverse();
    let colliders = sim.colliders();
    let params = sim.params();
    let g = sim.params().gravity_mps2;
    let inv_h = 1.0 / sim.clock().last_step_s();
    let mut sample = FrameSample {
        time_s,
        strain_max,
        strain_mean,
        strain_p99,
        finite: true,
        ..FrameSample::default()
    };
    for i in 0..pos.len() {
        if !pos[i].is_finite() || !prev[i].is_finite() {
            sample.finite = false;
        }
        if i % vps == 0 {
            let target = pose.transform_point(s.rest_positions_head_m()[i]);
            sample.root_error_max_m = sample.root_error_max_m.max((pos[i] - target).length());
            continue;
        }
        sample.free_vertices += 1;
        let v = (pos[i] - prev[i]) * inv_h;
        sample.peak_speed_mps = sample.peak_speed_mps.max(v.length());
        sample.kinetic_j += 0.5 * v.length_squared();
        sample.potential_j -= g.dot(pos[i]);
        let k = shape_stiffness_per_s2(params, i % vps, vps);
        if k > 0.0 {
            let target = pose.transform_point(s.rest_positions_head_m()[i]);
            sample.shape_potential_j += 0.5 * k * (pos[i] - target).length_squared();
        }
        let depth = penetration_depth_m(colliders, world_to_head.transform_point(pos[i]));
        if depth > 0.0 {
            sample.inside_vertices += 1;
            sample.penetration_max_m = sample.penetration_max_m.max(depth);
        }
    }
    if !sample.root_error_max_m.is_finite() {
        sample.finite = false;
    }
    sample
}

/// Largest |a - 2b + c| over all vertices of three consecutive frames, m.
pub fn max_second_difference(a: &[DVec3], b: &[DVec3], c: &[DVec3]) -> f64 {
    a.iter()
        .zip(b)
        .zip(c)
        .map(|((a, b), c)| (*a - *b * 2.0 + *c).length())
        .fold(0.0, f64::max)
}

/// Root-mean-square distance between two states, m.
pub fn rms_distance(a: &[DVec3], b: &[DVec3]) -> f64 {
    if a.is_empty() {
        return 0.0;
    }
    let sum: f64 = a.iter().zip(b).map(|(a, b)| (*a - *b).length_squared()).sum();
    (sum / a.len() as f64).sqrt()
}

/// Largest distance between corresponding points of two states, m.
pub fn max_distance(a: &[DVec3], b: &[DVec3]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0, f64::max)
}

/// Statistics over a window of frames.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WindowStats {
    /// Frames in the window.
    pub frames: usize,
    /// Largest per-frame maximum strain.
    pub strain_max: f64,
    /// Mean of the per-frame mean strains.
    pub strain_mean: f64,
    /// Largest per-frame 99th percentile strain.
    pub strain_p99_max: f64,
    /// Largest penetration, m.
    pub penetration_max_m: f64,
    /// Fraction of free vertex-frames inside a collider.
    pub inside_fraction: f64,
    /// Peak vertex speed, m/s.
    pub peak_speed_mps: f64,
    /// Largest root error, m.
    pub root_error_max_m: f64,
    /// Whether every frame was finite.
    pub finite: bool,
}

impl WindowStats {
    /// Statistics of the samples with `from_s <= time_s <= to_s`.
    pub fn over(samples: &[FrameSample], from_s: f64, to_s: f64) -> Self {
        let mut w = WindowStats {
            finite: true,
            ..Default::default()
        };
        let mut inside = 0usize;
        let mut free = 0usize;
        for s in samples
            .iter()
            .filter(|s| s.time_s >= from_s - 1e-9 && s.time_s <= to_s + 1e-9)
        {
            w.frames += 1;
            w.strain_max = w.strain_max.max(s.strain_max);
            w.strain_mean += s.strain_mean;
            w.strain_p99_max = w.strain_p99_max.max(s.strain_p99);
            w.penetration_max_m = w.penetration_max_m.max(s.penetration_max_m);
            w.peak_speed_mps = w.peak_speed_mps.max(s.peak_speed_mps);
            w.root_error_max_m = w.root_error_max_m.max(s.root_error_max_m);
            w.finite &= s.finite;
            inside += s.inside_vertices;
            free += s.free_vertices;
        }
        if w.frames > 0 {
            w.strain_mean /= w.frames as f64;
        }
        if free > 0 {
            w.inside_fraction = inside as f64 / free as f64;
        }
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn second_difference_and_rms_by_hand() {
        let a = [DVec3::new(0.0, 0.0, 0.0)];
        let b = [DVec3::new(1.0, 0.0, 0.0)];
        let c = [DVec3::new(3.0, 0.0, 0.0)];
        // 0 - 2 + 3 = 1
        assert!((max_second_difference(&a, &b, &c) - 1.0).abs() < 1e-15);
        assert!((rms_distance(&a, &c) - 3.0).abs() < 1e-15);
        let two = [DVec3::ZERO, DVec3::new(0.0, 4.0, 3.0)];
        assert!((max_distance(&two, &[DVec3::ZERO; 2]) - 5.0).abs() < 1e-15);
    }
}
