//! A synthetic guide set for tests and benchmarks: straight guides growing from a skull cap on a
//! sphere head, independent of any asset or other crate.

use glam::DVec3;

use crate::{Collider, StrandSet};

/// Shape of the synthetic guide set. Head space is Y up, face towards +Z.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SyntheticGuides {
    /// Number of strands.
    pub strand_count: usize,
    /// Vertices per strand, root included.
    pub vertices_per_strand: usize,
    /// Head sphere radius, m (roots lie on it).
    pub head_radius_m: f64,
    /// Rest length of every segment, m.
    pub segment_length_m: f64,
    /// Largest polar angle of a root from the crown (+Y), rad: pi/2 is the upper hemisphere.
    pub cap_angle_rad: f64,
    /// Backward lean of the growth direction (added -Z before normalising); combs the hair back so
    /// that strands near the crown do not start balanced upright.
    pub comb_back: f64,
}

impl Default for SyntheticGuides {
    /// The Nalu-sized cap: 762 guides x 7 vertices, 0.05 m segments, 0.1 m head, upper hemisphere.
    fn default() -> Self {
        Self {
            strand_count: 762,
            vertices_per_strand: 7,
            head_radius_m: 0.1,
            segment_length_m: 0.05,
            cap_angle_rad: std::f64::consts::FRAC_PI_2,
            comb_back: 0.3,
        }
    }
}

impl SyntheticGuides {
    /// Same cap with another strand count.
    pub fn with_strands(strand_count: usize) -> Self {
        Self {
            strand_count,
            ..Self::default()
        }
    }

    /// Flat guide-major rest positions in head space, metres. Roots are spread evenly over the cap
    /// with a Fibonacci spiral (equal-area rings, golden-angle azimuths).
    pub fn positions_head_m(&self) -> Vec<[f64; 3]> {
        let golden = std::f64::consts::PI * (3.0 - 5.0_f64.sqrt());
        let n = self.strand_count.max(1) as f64;
        let cos_max = self.cap_angle_rad.cos();
        let mut out = Vec::with_capacity(self.strand_count * self.vertices_per_strand);
        for i in 0..self.strand_count {
            let cos_t = 1.0 - (1.0 - cos_max) * (i as f64 + 0.5) / n;
            let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
            let phi = golden * i as f64;
            let normal = DVec3::new(sin_t * phi.cos(), cos_t, sin_t * phi.sin());
            let mut dir = (normal + DVec3::new(0.0, 0.0, -self.comb_back)).normalize();
            // Keep the first segment clearly outside the head whatever the comb does.
            if dir.dot(normal) < 0.5 {
                dir = (dir + normal).normalize();
            }
            let root = normal * self.head_radius_m;
            for v in 0..self.vertices_per_strand {
                let p = root + dir * (self.segment_length_m * v as f64);
                out.push(p.to_array());
            }
        }
        out
    }

    /// The rest data for the simulator.
    pub fn strand_set(&self) -> StrandSet {
        StrandSet::from_positions(&self.positions_head_m(), self.vertices_per_strand)
            .expect("synthetic guides are finite with >= 2 vertices per strand")
    }

    /// Colliders matching the head: the skull sphere and a neck sphere below it.
    pub fn colliders(&self) -> Vec<Collider> {
        vec![
            Collider {
                centre_head_m: DVec3::ZERO,
                radius_m: self.head_radius_m,
            },
            Collider {
                centre_head_m: DVec3::new(0.0, -1.3 * self.head_radius_m, -0.1 * self.head_radius_m),
                radius_m: 0.55 * self.head_radius_m,
            },
        ]
    }

    /// [`Self::colliders`] and `bumps` more small spheres (radius 15 mm) centred on the head
    /// sphere over the cap (a golden spiral, like the roots): a bumpy scalp for measuring how
    /// collision cost grows with the collider count.
    pub fn colliders_with_bumps(&self, bumps: usize) -> Vec<Collider> {
        let golden = std::f64::consts::PI * (3.0 - 5.0_f64.sqrt());
        let cos_max = self.cap_angle_rad.cos();
        let mut c = self.colliders();
        for k in 0..bumps {
            let cos_t = 1.0 - (1.0 - cos_max) * (k as f64 + 0.5) / bumps as f64;
            let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
            let phi = golden * k as f64 + 1.0;
            c.push(Collider {
                centre_head_m: DVec3::new(sin_t * phi.cos(), cos_t, sin_t * phi.sin()) * self.head_radius_m,
                radius_m: 0.015,
            });
        }
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_cap_has_nalu_counts_and_lengths() {
        let g = SyntheticGuides::default();
        let s = g.strand_set();
        assert_eq!(s.strand_count(), 762);
        assert_eq!(s.vertex_count(), 5334);
        let mut worst = 0.0_f64;
        for (i, l) in s.rest_lengths_m().iter().enumerate() {
            let expect = if i % 7 == 0 { 0.0 } else { 0.05 };
            worst = worst.max((l - expect).abs());
        }
        println!("worst rest-length deviation from 0.05 m: {worst:e}");
        assert!(worst < 1e-12);
        // Roots on the 0.1 m sphere, upper hemisphere; every other vertex outside the head.
        for (i, p) in s.rest_positions_head_m().iter().enumerate() {
            if i % 7 == 0 {
                assert!((p.length() - 0.1).abs() < 1e-12);
                assert!(p.y >= -1e-12);
            } else {
                assert!(p.length() > 0.12, "vertex {i} at radius {}", p.length());
            }
        }
    }
}
