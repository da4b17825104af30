//! A static k-d tree over 3D points for searches that must give exactly the brute-force answer.
//!
//! The tree only prunes: a [`KdVisitor`] sees every point whose leaf box lies within its current
//! search radius of the query, and computes its own (order-independent) reduction with the same
//! arithmetic as a brute-force loop would. Callers pad the radius by a margin far above f32
//! rounding, so the points the brute force would pick are never pruned and the result is
//! bit-identical to the brute force.

use glam::Vec3;

/// Points per leaf.
const LEAF_SIZE: usize = 12;

/// What a search does with the points it is shown.
pub(crate) trait KdVisitor {
    /// The current search radius (metres or whatever unit the points use): leaves whose box is
    /// farther from the query are skipped. May shrink as points are visited.
    fn radius(&self) -> f32;
    /// Called for every point of every leaf not skipped (point index into the build slice).
    fn visit(&mut self, index: u32);
}

#[derive(Clone, Copy, Debug)]
struct Node {
    lo: Vec3,
    hi: Vec3,
    /// Leaf: `[start, end)` into `order`; inner: children `start` and `end`.
    start: u32,
    end: u32,
    leaf: bool,
}

/// The tree; holds only indices and boxes (the caller keeps the points).
pub(crate) struct KdTree {
    nodes: Vec<Node>,
    order: Vec<u32>,
}

fn bounds(points: &[Vec3], idx: &[u32]) -> (Vec3, Vec3) {
    idx.iter()
        .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), &i| {
            (lo.min(points[i as usize]), hi.max(points[i as usize]))
        })
}

impl KdTree {
    /// Builds the tree over `points` (indices `0..points.len()`).
    pub(crate) fn new(points: &[Vec3]) -> Self {
        let mut tree = Self {
            nodes: Vec::new(),
            order: (0..points.len() as u32).collect(),
        };
        if !points.is_empty() {
            tree.build(points, 0, points.len());
        }
        tree
    }

    fn build(&mut self, points: &[Vec3], start: usize, end: usize) -> u32 {
        let (lo, hi) = bounds(points, &self.order[start..end]);
        let id = self.nodes.len() as u32;
        self.nodes.push(Node {
            lo,
            hi,
            start: start as u32,
            end: end as u32,
            leaf: true,
        });
        if end - start > LEAF_SIZE {
            let ext = hi - lo;
            let axis = if ext.x >= ext.y && ext.x >= ext.z {
                0
            } else if ext.y >= ext.z {
                1
            } else {
                2
            };
            let mid = (start + end) / 2;
            self.order[start..end].select_nth_unstable_by(mid - start, |&a, &b| {
                points[a as usize][axis].total_cmp(&points[b as usize][axis])
            });
            let left = self.build(points, start, mid);
            let right = self.build(points, mid, end);
            let node = &mut self.nodes[id as usize];
            (node.start, node.end, node.leaf) = (left, right, false);
        }
        id
    }

    /// Shows `visitor` every point in a leaf whose box lies within `visitor.radius()` of `query`,
    /// nearer subtrees first (so shrinking radii prune early).
    pub(crate) fn search(&self, query: Vec3, visitor: &mut impl KdVisitor) {
        if self.nodes.is_empty() {
            return;
        }
        let box_distance = |n: &Node| (n.lo - query).max(query - n.hi).max(Vec3::ZERO).length();
        let mut stack = vec![0u32];
        while let Some(id) = stack.pop() {
            let node = &self.nodes[id as usize];
            if box_distance(node) > visitor.radius() {
                continue;
            }
            if node.leaf {
                for &i in &self.order[node.start as usize..node.end as usize] {
                    visitor.visit(i);
                }
            } else {
                let (a, b) = (node.start, node.end);
                let (da, db) = (
                    box_distance(&self.nodes[a as usize]),
                    box_distance(&self.nodes[b as usize]),
                );
                // Push the farther child first so the nearer one is searched first.
                if da <= db {
                    stack.extend([b, a]);
                } else {
                    stack.extend([a, b]);
                }
            }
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

    impl KdVisitor for Within {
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

    impl KdVisitor for Nearest<'_> {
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
        let tree = KdTree::new(&points);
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
        KdTree::new(&[]).search(Vec3::ZERO, &mut n);
        assert_eq!(n.best, f32::INFINITY);
        let pts = [Vec3::X, Vec3::Y];
        let mut n = Nearest {
            query: Vec3::new(0.9, 0.0, 0.0),
            best: f32::INFINITY,
            points: &pts,
            visited: 0,
        };
        KdTree::new(&pts).search(Vec3::new(0.9, 0.0, 0.0), &mut n);
        assert!((n.best - 0.1).abs() < 1e-6);
    }
}
