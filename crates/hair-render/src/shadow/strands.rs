//! The render-hair input of the shadowing stage: polylines with a common strand radius.

use glam::Vec3;

use super::ShadowError;

/// Render hairs as the shadowing stage sees them: `positions` holds `hair_count` polylines of
/// `vertices_per_hair` vertices each, hair after hair; a segment joins consecutive vertices of one
/// hair. Positions are world space, metres. Every strand is a cylinder of `radius_m`.
#[derive(Debug, Clone, Copy)]
pub struct Strands<'a> {
    positions: &'a [Vec3],
    vertices_per_hair: usize,
    radius_m: f32,
}

impl<'a> Strands<'a> {
    /// Validates and wraps a position buffer. An empty buffer is a valid, empty groom.
    pub fn new(positions: &'a [Vec3], vertices_per_hair: usize, radius_m: f32) -> Result<Self, ShadowError> {
        if vertices_per_hair < 2 {
            return Err(ShadowError::TooFewVerticesPerHair { vertices_per_hair });
        }
        if !positions.len().is_multiple_of(vertices_per_hair) {
            return Err(ShadowError::RaggedHairs {
                vertex_count: positions.len(),
                vertices_per_hair,
            });
        }
        if !(radius_m.is_finite() && radius_m > 0.0) {
            return Err(ShadowError::BadStrandRadius { radius_m });
        }
        if let Some(index) = positions.iter().position(|p| !p.is_finite()) {
            return Err(ShadowError::NonFinitePosition {
                index,
                value: positions[index].to_array(),
            });
        }
        Ok(Self {
            positions,
            vertices_per_hair,
            radius_m,
        })
    }

    /// All vertex positions, metres.
    pub fn positions(&self) -> &'a [Vec3] {
        self.positions
    }

    /// Vertices in each hair (>= 2).
    pub fn vertices_per_hair(&self) -> usize {
        self.vertices_per_hair
    }

    /// Strand radius, metres.
    pub fn radius_m(&self) -> f32 {
        self.radius_m
    }

    /// Number of hairs.
    pub fn hair_count(&self) -> usize {
        self.positions.len() / self.vertices_per_hair
    }

    /// Number of segments (vertices_per_hair - 1 per hair).
    pub fn segment_count(&self) -> usize {
        self.hair_count() * (self.vertices_per_hair - 1)
    }

    /// Vertex indices `(a, b)` of segment `segment` (counted hair after hair).
    pub fn segment_vertices(&self, segment: usize) -> (usize, usize) {
        let per_hair = self.vertices_per_hair - 1;
        let a = (segment / per_hair) * self.vertices_per_hair + segment % per_hair;
        (a, a + 1)
    }

    /// Whether vertex `vertex` is an end of segment `segment`: the segments a sample point
    /// belongs to, which the reference leaves out (a strand does not shadow itself at its own point).
    pub fn vertex_touches_segment(&self, vertex: usize, segment: usize) -> bool {
        let (a, b) = self.segment_vertices(segment);
        vertex == a || vertex == b
    }

    /// Unit tangents per vertex as the render-hair vertex buffer is expected to carry them:
    /// central differences inside a hair, one-sided at its ends; zero where the hair is degenerate.
    pub fn polyline_tangents(&self) -> Vec<Vec3> {
        let n = self.vertices_per_hair;
        let mut tangents = Vec::with_capacity(self.positions.len());
        for hair in self.positions.chunks_exact(n) {
            for i in 0..n {
                let lo = hair[i.saturating_sub(1)];
                let hi = hair[(i + 1).min(n - 1)];
                tangents.push((hi - lo).normalize_or_zero());
            }
        }
        tangents
    }
}

/// Index buffer for drawing render hairs as an indexed line list (`VK_PRIMITIVE_TOPOLOGY_LINE_LIST`,
/// `VK_INDEX_TYPE_UINT32`): two indices per segment, no primitive restart, one draw for the groom.
pub fn line_list_indices(hair_count: u32, vertices_per_hair: u32) -> Vec<u32> {
    let segments_per_hair = vertices_per_hair.saturating_sub(1);
    let mut indices = Vec::with_capacity((hair_count * segments_per_hair * 2) as usize);
    for hair in 0..hair_count {
        let first = hair * vertices_per_hair;
        for i in 0..segments_per_hair {
            indices.push(first + i);
            indices.push(first + i + 1);
        }
    }
    indices
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_bad_input_without_panicking() {
        let p = [Vec3::ZERO, Vec3::X, Vec3::Y];
        assert!(matches!(
            Strands::new(&p, 2, 1e-4),
            Err(ShadowError::RaggedHairs { .. })
        ));
        assert!(matches!(
            Strands::new(&p, 1, 1e-4),
            Err(ShadowError::TooFewVerticesPerHair { .. })
        ));
        assert!(matches!(
            Strands::new(&p, 3, 0.0),
            Err(ShadowError::BadStrandRadius { .. })
        ));
        let bad = [Vec3::ZERO, Vec3::new(f32::NAN, 0.0, 0.0)];
        assert!(matches!(
            Strands::new(&bad, 2, 1e-4),
            Err(ShadowError::NonFinitePosition { index: 1, .. })
        ));
        let empty = Strands::new(&[], 8, 1e-4).unwrap();
        assert_eq!(empty.segment_count(), 0);
    }

    #[test]
    fn segments_and_indices_follow_hairs() {
        let p = vec![Vec3::ZERO; 8];
        let s = Strands::new(&p, 4, 1e-4).unwrap();
        assert_eq!(s.segment_count(), 6);
        // Segment 3 is the first of hair 1: vertices 4 and 5.
        assert_eq!(s.segment_vertices(3), (4, 5));
        assert!(s.vertex_touches_segment(5, 3) && s.vertex_touches_segment(5, 4));
        assert!(!s.vertex_touches_segment(3, 3));
        assert_eq!(line_list_indices(2, 4), vec![0, 1, 1, 2, 2, 3, 4, 5, 5, 6, 6, 7]);
    }
}
