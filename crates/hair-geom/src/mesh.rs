//! Indexed triangle meshes shared by the head, the scalp and the colliders.

use glam::Vec3;

use crate::GeomError;

/// An indexed triangle mesh with one normal per vertex.
///
/// Triangles are `indices[3 t..3 t + 3]`, wound counter-clockwise seen from outside (right-hand rule
/// gives the outward normal). Positions are in metres in the head frame (see [`crate::head_model`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriMesh {
    /// Vertex positions, metres.
    pub positions: Vec<Vec3>,
    /// Unit vertex normals, one per position.
    pub normals: Vec<Vec3>,
    /// Triangle vertex indices, three per triangle.
    pub indices: Vec<u32>,
}

impl TriMesh {
    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// The three corner positions of triangle `t`.
    pub fn triangle(&self, t: usize) -> [Vec3; 3] {
        let i = &self.indices[3 * t..3 * t + 3];
        [
            self.positions[i[0] as usize],
            self.positions[i[1] as usize],
            self.positions[i[2] as usize],
        ]
    }

    /// Area of triangle `t`, m^2.
    pub fn triangle_area(&self, t: usize) -> f32 {
        let [a, b, c] = self.triangle(t);
        0.5 * (b - a).cross(c - a).length()
    }

    /// Total surface area, m^2.
    pub fn area(&self) -> f32 {
        (0..self.triangle_count()).map(|t| self.triangle_area(t)).sum()
    }

    /// Axis-aligned bounds `(min, max)` of the positions; `None` for an empty mesh.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let first = *self.positions.first()?;
        Some(
            self.positions
                .iter()
                .fold((first, first), |(lo, hi), p| (lo.min(*p), hi.max(*p))),
        )
    }

    /// Signed enclosed volume (m^3) by the divergence theorem; positive for a closed mesh wound
    /// outward.
    pub fn signed_volume(&self) -> f64 {
        (0..self.triangle_count())
            .map(|t| {
                let [a, b, c] = self.triangle(t);
                f64::from(a.dot(b.cross(c))) / 6.0
            })
            .sum()
    }

    /// Checks lengths and index ranges; returns the mesh's name in the error.
    pub fn validate(&self, name: &str) -> Result<(), GeomError> {
        if self.normals.len() != self.positions.len() {
            return Err(GeomError::InvalidInput {
                what: format!(
                    "{name}: {} normals for {} positions",
                    self.normals.len(),
                    self.positions.len()
                ),
            });
        }
        if !self.indices.len().is_multiple_of(3) {
            return Err(GeomError::InvalidInput {
                what: format!(
                    "{name}: index count {} is not a multiple of 3",
                    self.indices.len()
                ),
            });
        }
        if self.indices.is_empty() {
            return Err(GeomError::EmptyMesh {
                what: name.to_string(),
            });
        }
        let n = self.positions.len();
        if let Some(bad) = self.indices.iter().find(|&&i| i as usize >= n) {
            return Err(GeomError::InvalidInput {
                what: format!("{name}: index {bad} out of range for {n} vertices"),
            });
        }
        Ok(())
    }

    /// Area-weighted vertex normals from the triangles' winding (outward for CCW meshes).
    /// Vertices touched by no triangle get +Y so that the result never holds NaN.
    pub fn compute_vertex_normals(positions: &[Vec3], indices: &[u32]) -> Vec<Vec3> {
        let mut acc = vec![glam::DVec3::ZERO; positions.len()];
        for tri in indices.chunks_exact(3) {
            let [a, b, c] = [0, 1, 2].map(|k| positions[tri[k] as usize].as_dvec3());
            let n = (b - a).cross(c - a);
            for &i in tri {
                acc[i as usize] += n;
            }
        }
        acc.iter()
            .map(|n| {
                if n.length_squared() > 0.0 {
                    n.normalize().as_vec3()
                } else {
                    Vec3::Y
                }
            })
            .collect()
    }

    /// The sub-mesh made of the given triangles, with vertices re-indexed in first-use order.
    pub fn submesh(&self, triangles: impl IntoIterator<Item = usize>) -> TriMesh {
        let mut remap = vec![u32::MAX; self.positions.len()];
        let mut out = TriMesh::default();
        for t in triangles {
            for &i in &self.indices[3 * t..3 * t + 3] {
                let slot = &mut remap[i as usize];
                if *slot == u32::MAX {
                    *slot = out.positions.len() as u32;
                    out.positions.push(self.positions[i as usize]);
                    out.normals.push(self.normals[i as usize]);
                }
                out.indices.push(*slot);
            }
        }
        out
    }
}

/// True for a finite or infinite value strictly above zero (false for NaN).
pub fn positive(x: f32) -> bool {
    x > 0.0
}

/// f64 version of [`positive`].
pub fn positive_f64(x: f64) -> bool {
    x > 0.0
}

/// Closest point to `p` on triangle `(a, b, c)` (Ericson, Real-Time Collision Detection, 5.1.5).
pub fn closest_point_on_triangle(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Vec3 {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let d3 = ab.dot(bp);
    let d4 = ac.dot(bp);
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let d5 = ab.dot(cp);
    let d6 = ac.dot(cp);
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

/// Distance (m) from `p` to the nearest point of the mesh surface (brute force over triangles).
pub fn distance_to_mesh(mesh: &TriMesh, p: Vec3) -> f32 {
    (0..mesh.triangle_count())
        .map(|t| {
            let [a, b, c] = mesh.triangle(t);
            closest_point_on_triangle(p, a, b, c).distance(p)
        })
        .fold(f32::INFINITY, f32::min)
}

/// Parameter `t` of the farthest intersection of the ray `origin + t dir` (t > 0) with the mesh, or
/// `None` when the ray misses. For a mesh star-shaped about `origin` this is the surface radius.
pub fn ray_far_hit(mesh: &TriMesh, origin: Vec3, dir: Vec3) -> Option<f32> {
    let mut best: Option<f32> = None;
    for t in 0..mesh.triangle_count() {
        let [a, b, c] = mesh.triangle(t);
        // Moller-Trumbore, two-sided.
        let e1 = b - a;
        let e2 = c - a;
        let h = dir.cross(e2);
        let det = e1.dot(h);
        if det.abs() < 1e-12 {
            continue;
        }
        let inv = 1.0 / det;
        let s = origin - a;
        let u = s.dot(h) * inv;
        if !(0.0..=1.0).contains(&u) {
            continue;
        }
        let q = s.cross(e1);
        let v = dir.dot(q) * inv;
        if v < 0.0 || u + v > 1.0 {
            continue;
        }
        let hit = e2.dot(q) * inv;
        if hit > 0.0 && best.is_none_or(|b| hit > b) {
            best = Some(hit);
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_tetra() -> TriMesh {
        let positions = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z];
        // Outward CCW: the face opposite each vertex.
        let indices = vec![0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3];
        let normals = TriMesh::compute_vertex_normals(&positions, &indices);
        TriMesh {
            positions,
            normals,
            indices,
        }
    }

    #[test]
    fn tetra_volume_and_area_match_closed_form() {
        let m = unit_tetra();
        let vol = m.signed_volume();
        // Closed form: 1/6 for the unit corner tetrahedron; area 3 * 1/2 + sqrt(3)/2.
        let area = f64::from(m.area());
        let want_area = 1.5 + 3f64.sqrt() / 2.0;
        println!("tetra volume {vol:.9} (1/6), area {area:.7} ({want_area:.7})");
        assert!((vol - 1.0 / 6.0).abs() < 1e-7);
        assert!((area - want_area).abs() < 1e-6);
        m.validate("tetra").unwrap();
    }

    #[test]
    fn closest_point_regions() {
        let (a, b, c) = (Vec3::ZERO, Vec3::X, Vec3::Y);
        // Interior projection, vertex region, edge region.
        assert!(closest_point_on_triangle(Vec3::new(0.2, 0.2, 1.0), a, b, c)
            .abs_diff_eq(Vec3::new(0.2, 0.2, 0.0), 1e-6));
        assert!(closest_point_on_triangle(Vec3::new(-1.0, -1.0, 0.0), a, b, c).abs_diff_eq(a, 1e-6));
        assert!(closest_point_on_triangle(Vec3::new(1.0, 1.0, 0.0), a, b, c)
            .abs_diff_eq(Vec3::new(0.5, 0.5, 0.0), 1e-6));
    }

    #[test]
    fn ray_hits_far_face() {
        let m = unit_tetra();
        let o = Vec3::splat(0.1);
        // The slanted face x + y + z = 1 along (1,1,1)/sqrt3 is at distance (1 - 0.3)/sqrt3.
        let t = ray_far_hit(&m, o, Vec3::ONE.normalize()).unwrap();
        println!("ray hit t = {t}");
        assert!((t - 0.7 / 3f32.sqrt()).abs() < 1e-6);
    }

    #[test]
    fn submesh_reindexes() {
        let m = unit_tetra();
        let s = m.submesh([3]);
        assert_eq!(s.positions, vec![Vec3::X, Vec3::Y, Vec3::Z]);
        assert_eq!(s.indices, vec![0, 1, 2]);
    }

    #[test]
    fn validate_rejects_bad_index() {
        let mut m = unit_tetra();
        m.indices[5] = 9;
        let e = m.validate("tetra").unwrap_err().to_string();
        assert!(e.contains("tetra") && e.contains('9'), "{e}");
    }
}
