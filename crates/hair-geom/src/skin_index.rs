//! Nearest-skin queries on a mesh through an R*-tree of its triangles (the `rstar` crate): the
//! loaded-head collider fit asks for the skin point nearest to every root and to every guide
//! vertex near the skin, which a loop over all triangles makes quadratic in groom x head size
//! (minutes for a production groom on a production bust). Each query here is a best-first walk
//! of the tree, pruned by the triangles' boxes, so building is O(T log T) and a query O(log T)
//! for skin-near points.
//!
//! The answer is the brute-force loop's ([`crate::mesh::distance_to_mesh`], the reference the
//! tests hold it to): the same f32 closest-point arithmetic per triangle, and among triangles at
//! the same distance the lowest index, as a loop keeping the first minimum would pick.

use glam::Vec3;
use rstar::{PointDistance, RTree, RTreeObject, AABB};

use crate::mesh::{closest_point_on_triangle, TriMesh};

/// One triangle in the tree: its index in the mesh and its corners.
#[derive(Clone, Copy, Debug)]
struct IndexedTriangle {
    index: u32,
    corners: [Vec3; 3],
}

impl RTreeObject for IndexedTriangle {
    type Envelope = AABB<[f32; 3]>;

    fn envelope(&self) -> Self::Envelope {
        let [a, b, c] = self.corners;
        AABB::from_corners(a.min(b).min(c).to_array(), a.max(b).max(c).to_array())
    }
}

impl PointDistance for IndexedTriangle {
    fn distance_2(&self, point: &[f32; 3]) -> f32 {
        let p = Vec3::from_array(*point);
        let [a, b, c] = self.corners;
        closest_point_on_triangle(p, a, b, c).distance_squared(p)
    }
}

/// The skin point nearest to a query ([`SkinIndex::closest`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkinPoint {
    /// The point on the surface (m).
    pub point: Vec3,
    /// Its distance from the query (m).
    pub distance_m: f32,
    /// The triangle it lies on (index into the mesh's triangles).
    pub triangle: usize,
}

/// An R*-tree over a mesh's triangles (those with finite corners).
pub struct SkinIndex {
    tree: RTree<IndexedTriangle>,
    /// Every triangle's corners by mesh index (a tie picks by index).
    corners: Vec<[Vec3; 3]>,
}

impl SkinIndex {
    /// Indexes every triangle of `mesh` with finite corners (a validated mesh has only those).
    pub fn new(mesh: &TriMesh) -> Self {
        let corners: Vec<[Vec3; 3]> = (0..mesh.triangle_count()).map(|t| mesh.triangle(t)).collect();
        let triangles = corners
            .iter()
            .enumerate()
            .filter(|(_, c)| c.iter().all(|v| v.is_finite()))
            .map(|(t, c)| IndexedTriangle {
                index: t as u32,
                corners: *c,
            })
            .collect();
        Self {
            tree: RTree::bulk_load(triangles),
            corners,
        }
    }

    /// Triangles indexed.
    pub fn len(&self) -> usize {
        self.tree.size()
    }

    /// Whether no triangle was indexed.
    pub fn is_empty(&self) -> bool {
        self.tree.size() == 0
    }

    /// The surface point nearest to `p` (the lowest triangle index among equally near ones), or
    /// `None` for an empty index or a non-finite `p`.
    pub fn closest(&self, p: Vec3) -> Option<SkinPoint> {
        if !p.is_finite() {
            return None;
        }
        let mut nearest = self.tree.nearest_neighbor_iter_with_distance_2(&p.to_array());
        let (first, d2) = nearest.next()?;
        let index = nearest
            .take_while(|&(_, d)| d == d2)
            .map(|(t, _)| t.index)
            .fold(first.index, u32::min);
        let [a, b, c] = self.corners[index as usize];
        let point = closest_point_on_triangle(p, a, b, c);
        Some(SkinPoint {
            point,
            distance_m: point.distance(p),
            triangle: index as usize,
        })
    }

    /// Distance (m) from `p` to the surface: [`crate::mesh::distance_to_mesh`]'s answer
    /// (infinite for an empty index).
    pub fn distance_m(&self, p: Vec3) -> f32 {
        self.closest(p).map_or(f32::INFINITY, |s| s.distance_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::head_model::generate_head;
    use crate::mesh::distance_to_mesh;

    fn brute_force(mesh: &TriMesh, p: Vec3) -> (f32, usize) {
        let mut best = (f32::INFINITY, 0);
        for t in 0..mesh.triangle_count() {
            let [a, b, c] = mesh.triangle(t);
            let d = closest_point_on_triangle(p, a, b, c).distance_squared(p);
            if d < best.0 {
                best = (d, t);
            }
        }
        best
    }

    #[test]
    fn answers_as_the_loop_over_every_triangle() {
        let head = generate_head(24, 48).unwrap();
        let index = SkinIndex::new(&head);
        assert_eq!(index.len(), head.triangle_count());
        // Points inside, on and outside the head, near and far (a fixed lattice, no RNG).
        let (mut checked, mut exact) = (0, 0);
        for i in -6..=6 {
            for j in -6..=6 {
                for k in -3..=3 {
                    let p = Vec3::new(i as f32 * 0.031, j as f32 * 0.027, k as f32 * 0.06);
                    let got = index.closest(p).unwrap();
                    let (d2, t) = brute_force(&head, p);
                    let d = d2.sqrt();
                    // The same arithmetic per triangle: never nearer than the loop's minimum,
                    // and that minimum (with the loop's triangle) but for the tree pruning a
                    // triangle whose box and rounded distance disagree in the last bits.
                    assert!(
                        got.distance_m >= d && got.distance_m <= d + 1e-6,
                        "{p}: {got:?} vs {d}"
                    );
                    if got.distance_m == d {
                        assert_eq!(got.triangle, t, "{p}");
                    }
                    assert!((got.distance_m - distance_to_mesh(&head, p)).abs() <= 1e-6, "{p}");
                    exact += usize::from(got.distance_m == d);
                    checked += 1;
                }
            }
        }
        assert_eq!(checked, 13 * 13 * 7);
        assert!(exact * 100 >= checked * 99, "{exact} of {checked} bit-exact");
    }

    #[test]
    fn ties_go_to_the_lowest_triangle_and_nothing_is_found_in_an_empty_mesh() {
        // Two triangles sharing the edge x = 0..1 on y = 0: a point above the edge's middle is
        // equally near both.
        let mesh = TriMesh {
            positions: vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(1.0, 0.0, 0.0),
                Vec3::new(0.5, 0.0, 1.0),
                Vec3::new(0.5, 0.0, -1.0),
            ],
            normals: vec![Vec3::Y; 4],
            indices: vec![0, 1, 2, 1, 0, 3],
        };
        let index = SkinIndex::new(&mesh);
        let s = index.closest(Vec3::new(0.5, 2.0, 0.0)).unwrap();
        assert_eq!(s.triangle, 0);
        assert_eq!(s.distance_m, 2.0);
        assert!(index.closest(Vec3::NAN).is_none());
        let empty = SkinIndex::new(&TriMesh {
            positions: vec![],
            normals: vec![],
            indices: vec![],
        });
        assert!(empty.is_empty() && empty.closest(Vec3::ZERO).is_none());
        assert_eq!(empty.distance_m(Vec3::ZERO), f32::INFINITY);
    }
}
