//! Searches over a static set of 3D points that must give exactly the brute-force answer,
//! through an R*-tree (the `rstar` crate).
//!
//! The tree only prunes: a [`PointVisitor`] is shown every point within its current search
//! radius of the query (nearest first, so a shrinking radius prunes early), and computes its own
//! order-independent reduction with the same arithmetic as a brute-force loop would. The tree
//! measures distances in its own f32 arithmetic, so it shows points out to a relative
//! [`DISTANCE_SLACK`] past the radius; callers pad their radius by a margin far above f32
//! rounding too, so the points a brute force would pick are never pruned and the result is
//! bit-identical to the brute force.

use glam::Vec3;
use rstar::primitives::GeomWithData;
use rstar::RTree;

/// Relative slack on the visitor's radius for the tree's own rounding of distances (f32 sums
/// of three squares round to a few units of 6e-8).
const DISTANCE_SLACK: f32 = 1e-5;

/// What a search does with the points it is shown.
pub(crate) trait PointVisitor {
    /// The current search radius (metres or whatever unit the points use): points farther from
    /// the query are not shown. May shrink as points are visited.
    fn radius(&self) -> f32;
    /// Called for every point within the radius (point index into the build slice).
    fn visit(&mut self, index: u32);
}

/// The tree over the points' positions, each with its index (the caller keeps the points).
pub(crate) struct PointSearch {
    tree: RTree<GeomWithData<[f32; 3], u32>>,
}

impl PointSearch {
    /// Builds the tree over `points` (indices `0..points.len()`; coordinates finite).
    pub(crate) fn new(points: &[Vec3]) -> Self {
        let items = points
            .iter()
            .enumerate()
            .map(|(i, p)| GeomWithData::new(p.to_array(), i as u32))
            .collect();
        Self {
            tree: RTree::bulk_load(items),
        }
    }

    /// Shows `visitor` every point within `visitor.radius()` of `query` (and possibly a few
    /// just past it), nearest first.
    pub(crate) fn search(&self, query: Vec3, visitor: &mut impl PointVisitor) {
        for (point, d2) in self.tree.nearest_neighbor_iter_with_distance_2(&query.to_array()) {
            let reach = visitor.radius() * (1.0 + DISTANCE_SLACK);
            if d2.sqrt() > reach {
                break;
            }
            visitor.visit(point.data);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    struct Within {
        query: Vec3,
        radius: f32,
        found: Vec<u32>,
        points: Vec<Vec3>,
    }

    impl PointVisitor for Within {
        fn radius(&self) -> f32 {
            self.radius
        }
        fn visit(&mut self, i: u32) {
            if self.points[i as usize].distance(self.query) <= self.radius {
                self.found.push(i);
            }
        }
    }

    struct Nearest<'a> {
        query: Vec3,
        best: f32,
        points: &'a [Vec3],
        visited: usize,
    }

    impl PointVisitor for Nearest<'_> {
        fn radius(&self) -> f32 {
            self.best
        }
        fn visit(&mut self, i: u32) {
            self.visited += 1;
            self.best = self.best.min(self.points[i as usize].distance(self.query));
        }
    }

    #[test]
    fn searches_match_brute_force() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        let mut v = || Vec3::new(rng.gen(), rng.gen(), rng.gen());
        let points: Vec<Vec3> = (0..2000).map(|_| v()).collect();
        let queries: Vec<Vec3> = (0..200).map(|_| v() * 1.4 - 0.2).collect();
        let tree = PointSearch::new(&points);
        let mut visited = 0;
        for q in queries {
            let mut w = Within {
                query: q,
                radius: 0.15,
                found: Vec::new(),
                points: points.clone(),
            };
            tree.search(q, &mut w);
            w.found.sort_unstable();
            let brute: Vec<u32> = (0..points.len() as u32)
                .filter(|&i| points[i as usize].distance(q) <= 0.15)
                .collect();
            assert_eq!(w.found, brute);
            let mut n = Nearest {
                query: q,
                best: f32::INFINITY,
                points: &points,
                visited: 0,
            };
            tree.search(q, &mut n);
            let brute = points.iter().map(|p| p.distance(q)).fold(f32::INFINITY, f32::min);
            assert_eq!(n.best, brute);
            visited += n.visited;
        }
        println!(
            "nearest: {:.1} points visited per query of 2000",
            visited as f64 / 200.0
        );
        assert!(visited < 200 * 200, "the tree must prune");
    }

    #[test]
    fn empty_and_tiny_sets() {
        let mut n = Nearest {
            query: Vec3::ZERO,
            best: f32::INFINITY,
            points: &[],
            visited: 0,
        };
        PointSearch::new(&[]).search(Vec3::ZERO, &mut n);
        assert_eq!(n.best, f32::INFINITY);
        let pts = [Vec3::X, Vec3::Y];
        let mut n = Nearest {
            query: Vec3::new(0.9, 0.0, 0.0),
            best: f32::INFINITY,
            points: &pts,
            visited: 0,
        };
        PointSearch::new(&pts).search(Vec3::new(0.9, 0.0, 0.0), &mut n);
        assert!((n.best - 0.1).abs() < 1e-6);
    }
}
