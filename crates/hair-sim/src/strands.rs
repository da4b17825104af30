//! Guide rest data: N strands x V vertices, guide-major, in head space.

use glam::DVec3;

use crate::SimError;

/// Segments shorter than this (m) have no usable direction; the solver falls back to the strand's
/// rest direction for them.
pub const DEGENERATE_LENGTH_M: f64 = 1e-9;

/// The rest shape of a guide set, in head space. Vertex `v` of strand `s` is at index
/// `s * vertices_per_strand + v`; vertex 0 is the root, pinned to the head, and any other vertex
/// of inverse mass 0 ([`StrandSet::with_inverse_masses`], e.g. a TressFX file's pins) is pinned
/// too: carried by the head at its rest position.
#[derive(Debug, Clone, PartialEq)]
pub struct StrandSet {
    strand_count: usize,
    vertices_per_strand: usize,
    rest_positions_head_m: Vec<DVec3>,
    rest_lengths_m: Vec<f64>,
    root_directions_head: Vec<DVec3>,
    /// Per vertex: 0 pinned, else the weight in the Gauss-Seidel / XPBD constraints.
    inverse_masses: Vec<f64>,
}

impl StrandSet {
    /// Builds the rest data from a flat guide-major position array in head space (metres).
    /// Rest lengths are the input segment lengths (zero-length segments are accepted).
    pub fn from_positions(
        positions_head_m: &[[f64; 3]],
        vertices_per_strand: usize,
    ) -> Result<Self, SimError> {
        if vertices_per_strand < 2 {
            return Err(SimError::TooFewVertices(vertices_per_strand));
        }
        if positions_head_m.is_empty() {
            return Err(SimError::NoStrands);
        }
        let whole = positions_head_m.len() / vertices_per_strand;
        if whole * vertices_per_strand != positions_head_m.len() {
            return Err(SimError::RaggedStrands {
                positions: positions_head_m.len(),
                vertices_per_strand,
            });
        }
        let strand_count = positions_head_m.len() / vertices_per_strand;
        let mut rest = Vec::with_capacity(positions_head_m.len());
        for (i, p) in positions_head_m.iter().enumerate() {
            let v = DVec3::from_array(*p);
            if !v.is_finite() {
                return Err(SimError::NonFinitePosition {
                    strand: i / vertices_per_strand,
                    vertex: i % vertices_per_strand,
                    value: *p,
                });
            }
            rest.push(v);
        }
        let mut rest_lengths_m = vec![0.0; rest.len()];
        let mut root_directions_head = Vec::with_capacity(strand_count);
        for s in 0..strand_count {
            let base = s * vertices_per_strand;
            for v in 1..vertices_per_strand {
                rest_lengths_m[base + v] = (rest[base + v] - rest[base + v - 1]).length();
            }
            root_directions_head.push(first_direction(
                &rest[base..base + vertices_per_strand],
                rest[base],
            ));
        }
        let inverse_masses = (0..rest.len())
            .map(|i| if i % vertices_per_strand == 0 { 0.0 } else { 1.0 })
            .collect();
        Ok(Self {
            strand_count,
            vertices_per_strand,
            rest_positions_head_m: rest,
            rest_lengths_m,
            root_directions_head,
            inverse_masses,
        })
    }

    /// The same set with per-vertex inverse masses (guide-major, one per vertex): 0 pins a
    /// vertex to the head, a positive value is its weight in the Gauss-Seidel and XPBD
    /// constraints (follow-the-leader moves every free vertex alike). Roots stay pinned
    /// whatever their entry says. Finite values >= 0 only.
    pub fn with_inverse_masses(mut self, inverse_masses: &[f64]) -> Result<Self, SimError> {
        if inverse_masses.len() != self.vertex_count() {
            return Err(SimError::BadInverseMass {
                what: format!(
                    "{} values for {} vertices",
                    inverse_masses.len(),
                    self.vertex_count()
                ),
            });
        }
        if let Some(i) = inverse_masses.iter().position(|w| !(w.is_finite() && *w >= 0.0)) {
            return Err(SimError::BadInverseMass {
                what: format!(
                    "strand {} vertex {} has {} (need a finite value >= 0)",
                    i / self.vertices_per_strand,
                    i % self.vertices_per_strand,
                    inverse_masses[i]
                ),
            });
        }
        let n = self.vertices_per_strand;
        self.inverse_masses = inverse_masses
            .iter()
            .enumerate()
            .map(|(i, &w)| if i % n == 0 { 0.0 } else { w })
            .collect();
        Ok(self)
    }

    /// Same as [`StrandSet::from_positions`] for single-precision input.
    pub fn from_positions_f32(
        positions_head_m: &[[f32; 3]],
        vertices_per_strand: usize,
    ) -> Result<Self, SimError> {
        let p: Vec<[f64; 3]> = positions_head_m
            .iter()
            .map(|v| [f64::from(v[0]), f64::from(v[1]), f64::from(v[2])])
            .collect();
        Self::from_positions(&p, vertices_per_strand)
    }

    /// Number of strands N.
    pub fn strand_count(&self) -> usize {
        self.strand_count
    }

    /// Vertices per strand V (root included).
    pub fn vertices_per_strand(&self) -> usize {
        self.vertices_per_strand
    }

    /// N * V.
    pub fn vertex_count(&self) -> usize {
        self.rest_positions_head_m.len()
    }

    /// Rest positions in head space, guide-major, metres.
    pub fn rest_positions_head_m(&self) -> &[DVec3] {
        &self.rest_positions_head_m
    }

    /// Rest length of the segment ending at each vertex, metres (0 for roots).
    pub fn rest_lengths_m(&self) -> &[f64] {
        &self.rest_lengths_m
    }

    /// Unit rest direction of each strand's first non-degenerate segment in head space (the
    /// fallback direction for degenerate segments and contacts).
    pub fn root_directions_head(&self) -> &[DVec3] {
        &self.root_directions_head
    }

    /// Inverse mass of vertex `vertex` (guide-major index): 0 for a pinned one (every root),
    /// 1 (unit mass) elsewhere unless set by [`Self::with_inverse_masses`].
    pub fn inverse_mass(&self, vertex: usize) -> f64 {
        self.inverse_masses[vertex]
    }

    /// Whether vertex `vertex` (guide-major index) is pinned to the head.
    pub fn is_pinned(&self, vertex: usize) -> bool {
        self.inverse_masses[vertex] == 0.0
    }
}

/// First usable segment direction of a strand; a strand with no usable segment points away from
/// the head-space origin, or +Y when its root sits at the origin.
fn first_direction(strand: &[DVec3], root: DVec3) -> DVec3 {
    for w in strand.windows(2) {
        let d = w[1] - w[0];
        let len = d.length();
        if len > DEGENERATE_LENGTH_M {
            return d / len;
        }
    }
    let len = root.length();
    if len > DEGENERATE_LENGTH_M {
        root / len
    } else {
        DVec3::Y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rest_lengths_and_directions_by_hand() {
        let p = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [3.0, 4.0, 0.0]];
        let s = StrandSet::from_positions(&p, 3).unwrap();
        assert_eq!(s.rest_lengths_m(), &[0.0, 0.0, 5.0]);
        // The first segment has zero length, so the direction comes from the second: (0.6, 0.8, 0).
        let d = s.root_directions_head()[0];
        assert!((d - DVec3::new(0.6, 0.8, 0.0)).length() < 1e-15);
    }

    #[test]
    fn inverse_masses_pin_vertices_but_never_free_a_root() {
        let p = [[0.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, -2.0, 0.0]];
        let s = StrandSet::from_positions(&p, 3).unwrap();
        assert_eq!(
            (0..3).map(|i| s.inverse_mass(i)).collect::<Vec<_>>(),
            [0.0, 1.0, 1.0]
        );
        let s = s.with_inverse_masses(&[1.0, 0.0, 0.5]).unwrap();
        assert_eq!(
            (0..3).map(|i| s.inverse_mass(i)).collect::<Vec<_>>(),
            [0.0, 0.0, 0.5]
        );
        assert!(s.is_pinned(0) && s.is_pinned(1) && !s.is_pinned(2));
        let e = s.clone().with_inverse_masses(&[0.0, 1.0]).unwrap_err();
        assert!(e.to_string().contains("2 values for 3 vertices"), "{e}");
        let e = s.with_inverse_masses(&[0.0, -1.0, 1.0]).unwrap_err();
        assert!(e.to_string().contains("strand 0 vertex 1 has -1"), "{e}");
    }

    #[test]
    fn bad_shapes_are_errors() {
        let p = [[0.0; 3]; 5];
        assert!(matches!(
            StrandSet::from_positions(&p, 2),
            Err(SimError::RaggedStrands {
                positions: 5,
                vertices_per_strand: 2
            })
        ));
        assert!(matches!(
            StrandSet::from_positions(&p, 1),
            Err(SimError::TooFewVertices(1))
        ));
        let q = [[0.0, f64::NAN, 0.0], [0.0; 3]];
        assert!(matches!(
            StrandSet::from_positions(&q, 2),
            Err(SimError::NonFinitePosition {
                strand: 0,
                vertex: 0,
                ..
            })
        ));
    }
}
