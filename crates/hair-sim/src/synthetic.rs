//! A synthetic guide set for tests and benchmarks: straight guides growing from a skull cap on a
//! sphere head, independent of any asset or other crate.

use glam::DVec3;

use crate::{Collider, StrandSet};

/// The rest shape of every synthetic strand.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum SyntheticStyle {
    /// Straight strands over the cap, combed back (the default).
    #[default]
    Straight,
    /// A mohawk: straight strands standing on the scalp's normal in a band 3 cm wide from the
    /// forehead over the crown to the back of the head (short and upright: what bending has to
    /// hold against gravity).
    Mohawk,
    /// Helical curls about each strand's growth direction, the chords kept at
    /// `segment_length_m`.
    Curly {
        /// Curl radius, m.
        radius_m: f64,
        /// Rise of the helix per turn along the growth direction, m.
        pitch_m: f64,
    },
}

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
    /// The strands' rest shape.
    pub style: SyntheticStyle,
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
            style: SyntheticStyle::Straight,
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

    /// A mohawk of `strand_count` strands of 8 vertices, 1 cm apart (7 cm standing), on the
    /// default head.
    pub fn mohawk(strand_count: usize) -> Self {
        Self {
            strand_count,
            vertices_per_strand: 8,
            segment_length_m: 0.01,
            comb_back: 0.0,
            style: SyntheticStyle::Mohawk,
            ..Self::default()
        }
    }

    /// Curly hair: `strand_count` strands of 25 vertices, 1 cm apart, in curls of 1 cm radius
    /// rising 3 cm per turn about the scalp's normal, over the default cap.
    pub fn curly(strand_count: usize) -> Self {
        Self {
            strand_count,
            vertices_per_strand: 25,
            segment_length_m: 0.01,
            // Along the normal, so the curl's sideways swing stays off the scalp.
            comb_back: 0.0,
            style: SyntheticStyle::Curly {
                radius_m: 0.01,
                pitch_m: 0.03,
            },
            ..Self::default()
        }
    }

    /// Flat guide-major rest positions in head space, metres. Roots are spread evenly over the cap
    /// with a Fibonacci spiral (equal-area rings, golden-angle azimuths); a mohawk's spread
    /// evenly over its band.
    pub fn positions_head_m(&self) -> Vec<[f64; 3]> {
        if self.style == SyntheticStyle::Mohawk {
            return self.mohawk_positions();
        }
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
            match self.style {
                SyntheticStyle::Curly { radius_m, pitch_m } => {
                    self.push_helix(&mut out, root, dir, radius_m, pitch_m)
                }
                _ => {
                    for v in 0..self.vertices_per_strand {
                        let p = root + dir * (self.segment_length_m * v as f64);
                        out.push(p.to_array());
                    }
                }
            }
        }
        out
    }

    /// Roots in a band 3 cm wide (five rows across) along the head's midline from 70 degrees
    /// in front of the crown to 70 degrees behind it, each strand along its root's normal.
    fn mohawk_positions(&self) -> Vec<[f64; 3]> {
        const ROWS: usize = 5;
        const HALF_WIDTH_M: f64 = 0.015;
        let span = 70f64.to_radians();
        let n = self.strand_count.max(1);
        let per_row = n.div_ceil(ROWS);
        let mut out = Vec::with_capacity(n * self.vertices_per_strand);
        for i in 0..n {
            let (row, k) = (i % ROWS, i / ROWS);
            let t = if per_row > 1 {
                k as f64 / (per_row - 1) as f64
            } else {
                0.5
            };
            let polar = -span + 2.0 * span * t;
            let x = HALF_WIDTH_M * (2.0 * row as f64 / (ROWS - 1) as f64 - 1.0);
            let yz = (self.head_radius_m * self.head_radius_m - x * x).sqrt();
            let root = DVec3::new(x, yz * polar.cos(), yz * polar.sin());
            let dir = root.normalize();
            for v in 0..self.vertices_per_strand {
                out.push((root + dir * (self.segment_length_m * v as f64)).to_array());
            }
        }
        out
    }

    /// One helix about `dir` from `root`, its vertices `segment_length_m` apart along the curve
    /// (so the chords are equal too).
    fn push_helix(&self, out: &mut Vec<[f64; 3]>, root: DVec3, dir: DVec3, radius_m: f64, pitch_m: f64) {
        let side = dir.any_orthonormal_vector();
        let other = dir.cross(side);
        let rise = pitch_m / std::f64::consts::TAU;
        // Arc length per radian of the helix.
        let arc_per_rad = (radius_m * radius_m + rise * rise).sqrt();
        for v in 0..self.vertices_per_strand {
            let angle = self.segment_length_m * v as f64 / arc_per_rad;
            let p = root
                + dir * (rise * angle)
                + side * (radius_m * (angle.cos() - 1.0))
                + other * (radius_m * angle.sin());
            out.push(p.to_array());
        }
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
