//! Collision spheres fitted inside the head for the hair simulation.
//!
//! The mesh must be star-shaped about the origin (true of [`crate::head_model`]'s head).
//! Spheres are **inscribed**: each radius is the distance from its centre to the nearest mesh
//! point (minus [`ColliderFitParams::skin_margin_m`]), so hair resting on a sphere rests on or just
//! above the skin and never floats above a sphere poking through it. Centres are picked greedily
//! from a grid inside the head: each step takes the candidate that brings the most still-uncovered
//! vertices within `cover_tolerance_m` of the sphere union (weighting scalp-side vertices, where
//! hair lies, over the face).

pub mod ellipsoid;

pub use ellipsoid::{
    default_ellipsoid_weight, fit_collision_ellipsoids, measure_ellipsoid_fit, EllipsoidFit,
    EllipsoidFitParams,
};

use glam::Vec3;
use hair_sim::Collider;

use crate::mesh::{distance_to_mesh, positive};
use crate::point_search::{PointSearch, PointVisitor};
use crate::{GeomError, TriMesh};

/// Parameters of [`fit_collision_spheres`].
#[derive(Clone, Debug)]
pub struct ColliderFitParams {
    /// Number of spheres to place.
    pub sphere_count: usize,
    /// Spacing of the candidate-centre grid, metres.
    pub grid_step_m: f32,
    /// A vertex counts as covered when it lies at most this far outside the union, metres.
    pub cover_tolerance_m: f32,
    /// Candidates with a smaller inscribed radius are ignored, metres.
    pub min_radius_m: f32,
    /// Radius is shrunk by this much below the nearest skin point, metres.
    pub skin_margin_m: f32,
}

impl Default for ColliderFitParams {
    fn default() -> Self {
        Self {
            sphere_count: 16,
            grid_step_m: 0.008,
            cover_tolerance_m: 0.003,
            min_radius_m: 0.02,
            skin_margin_m: 0.0005,
        }
    }
}

/// How well a sphere set fits a mesh (all distances metres).
#[derive(Clone, Copy, Debug)]
pub struct ColliderFit {
    /// Largest distance by which a mesh vertex lies outside the sphere union.
    pub max_vertex_outside_m: f32,
    /// 95th percentile of that distance.
    pub p95_vertex_outside_m: f32,
    /// Mean of that distance.
    pub mean_vertex_outside_m: f32,
    /// Largest depth by which a sphere surface pokes outside the mesh.
    pub max_sphere_poke_m: f32,
}

/// Fits inscribed collision spheres to `mesh` (see the module docs). `weight_vertex` gives each
/// vertex's importance (e.g. 1 on the scalp side, 0.2 on the face).
pub fn fit_collision_spheres(
    mesh: &TriMesh,
    params: &ColliderFitParams,
    weight_vertex: impl Fn(Vec3) -> f32,
) -> Result<Vec<Collider>, GeomError> {
    mesh.validate("collider mesh")?;
    if params.sphere_count == 0 || !positive(params.grid_step_m) {
        return Err(GeomError::InvalidParams {
            what: format!(
                "collider fit: sphere_count {} and grid_step_m {} must be positive",
                params.sphere_count, params.grid_step_m
            ),
        });
    }
    let (lo, hi) = mesh.bounds().ok_or(GeomError::EmptyMesh {
        what: "collider mesh".into(),
    })?;
    let n = ((hi - lo) / params.grid_step_m).ceil().as_uvec3();
    let search = FitSearch::new(mesh);
    let mut candidates = Vec::new();
    for i in 0..=n.x {
        for j in 0..=n.y {
            for k in 0..=n.z {
                let c = lo + Vec3::new(i as f32, j as f32, k as f32) * params.grid_step_m;
                // The head is star-shaped about the origin: inside when nearer the origin than
                // the vertex whose direction is closest to this point's. The nearest vertex
                // distance upper-bounds the surface distance; the exact one is computed for the
                // chosen spheres below.
                if c.length() >= search.surface_radius_towards(c.normalize_or(Vec3::Y)) {
                    continue;
                }
                let r = search.nearest_vertex_distance_squared(c).sqrt();
                if r >= params.min_radius_m {
                    candidates.push((c, r));
                }
            }
        }
    }
    if candidates.is_empty() {
        return Err(GeomError::InvalidInput {
            what: "collider fit: no grid point inside the mesh".into(),
        });
    }
    let weights: Vec<f32> = mesh.positions.iter().map(|p| weight_vertex(*p)).collect();
    // Which vertices each candidate covers, computed once so the greedy steps are cheap.
    let cover_lists: Vec<Vec<u32>> = candidates
        .iter()
        .map(|&(c, r)| search.vertices_within(c, r + params.cover_tolerance_m))
        .collect();
    let mut covered = vec![false; mesh.positions.len()];
    let mut spheres = Vec::new();
    for _ in 0..params.sphere_count {
        let mut best: Option<(f32, usize)> = None;
        for (ci, list) in cover_lists.iter().enumerate() {
            let gain: f32 = list
                .iter()
                .filter(|&&i| !covered[i as usize])
                .map(|&i| weights[i as usize])
                .sum();
            if best.is_none_or(|(g, _)| gain > g) {
                best = Some((gain, ci));
            }
        }
        let Some((gain, ci)) = best else { break };
        if gain <= 0.0 && !spheres.is_empty() {
            break;
        }
        let (c, _) = candidates[ci];
        // Exact inscribed radius against the triangles, not just the vertices.
        let r = distance_to_mesh(mesh, c) - params.skin_margin_m;
        for &i in &cover_lists[ci] {
            covered[i as usize] = true;
        }
        spheres.push(Collider {
            centre_head_m: c.as_dvec3(),
            radius_m: r.into(),
        });
    }
    Ok(spheres)
}

/// Slack added to the position searches' pruning radius, metres: four orders of magnitude above
/// f32 rounding of head-sized coordinates (~1e-8 m), so the R*-tree never prunes a vertex the
/// brute-force loops would pick.
const SEARCH_MARGIN_M: f32 = 1e-4;

/// Slack added to the direction search's pruning radius (a chord on the unit sphere). A vertex
/// whose rounded cosine ties the best one lies within `sqrt(chord^2 + ~5e-7)` of the query
/// direction, at most 7.1e-4 beyond the best chord; 1e-2 leaves a 14x margin.
const DIRECTION_MARGIN: f32 = 1e-2;

/// The three brute-force loops of the fit over all mesh vertices (nearest vertex, vertex whose
/// direction is closest, vertices within a radius), answered through R*-trees (rstar) with exactly the
/// brute-force arithmetic and tie rules, so the fit is bit-identical to the plain loops (checked
/// by a test against them) and about 100x faster.
struct FitSearch<'a> {
    positions: &'a [Vec3],
    /// `|p|` floored at 1e-9, the direction search's denominator.
    lengths: Vec<f32>,
    by_position: PointSearch,
    /// Tree over `p / |p|`, of the vertices with `|p| >= 1e-6`.
    by_direction: PointSearch,
    direction_index: Vec<u32>,
    /// Vertices at the origin (no direction); always examined.
    at_origin: Vec<u32>,
}

impl<'a> FitSearch<'a> {
    fn new(mesh: &'a TriMesh) -> Self {
        let positions = &mesh.positions[..];
        let lengths: Vec<f32> = positions.iter().map(|p| p.length().max(1e-9)).collect();
        let (mut dirs, mut direction_index, mut at_origin) = (Vec::new(), Vec::new(), Vec::new());
        for (i, p) in positions.iter().enumerate() {
            if lengths[i] >= 1e-6 {
                dirs.push(*p / lengths[i]);
                direction_index.push(i as u32);
            } else {
                at_origin.push(i as u32);
            }
        }
        Self {
            positions,
            lengths,
            by_position: PointSearch::new(positions),
            by_direction: PointSearch::new(&dirs),
            direction_index,
            at_origin,
        }
    }

    /// `|p|` of the first vertex (lowest index) maximising `p . dir / max(|p|, 1e-9)` (unit
    /// `dir`).
    fn surface_radius_towards(&self, dir: Vec3) -> f32 {
        struct Best<'s, 'a> {
            s: &'s FitSearch<'a>,
            dir: Vec3,
            cos: f32,
            index: u32,
        }
        impl Best<'_, '_> {
            fn offer(&mut self, i: u32) {
                let cos = self.s.positions[i as usize].dot(self.dir) / self.s.lengths[i as usize];
                if cos > self.cos || (cos == self.cos && i < self.index) {
                    (self.cos, self.index) = (cos, i);
                }
            }
        }
        impl PointVisitor for Best<'_, '_> {
            fn radius(&self) -> f32 {
                // Chord between unit vectors at this cosine.
                (2.0 - 2.0 * self.cos).max(0.0).sqrt() + DIRECTION_MARGIN
            }
            fn visit(&mut self, k: u32) {
                self.offer(self.s.direction_index[k as usize]);
            }
        }
        let mut best = Best {
            s: self,
            dir,
            cos: -2.0,
            index: u32::MAX,
        };
        for &i in &self.at_origin {
            best.offer(i);
        }
        self.by_direction.search(dir, &mut best);
        self.positions[best.index as usize].length()
    }

    /// `min |p - c|^2` over the vertices.
    fn nearest_vertex_distance_squared(&self, c: Vec3) -> f32 {
        struct Nearest<'a> {
            positions: &'a [Vec3],
            c: Vec3,
            d2: f32,
        }
        impl PointVisitor for Nearest<'_> {
            fn radius(&self) -> f32 {
                self.d2.sqrt() + SEARCH_MARGIN_M
            }
            fn visit(&mut self, i: u32) {
                self.d2 = self.d2.min(self.positions[i as usize].distance_squared(self.c));
            }
        }
        let mut n = Nearest {
            positions: self.positions,
            c,
            d2: f32::INFINITY,
        };
        self.by_position.search(c, &mut n);
        n.d2
    }

    /// Indices (ascending) of the vertices with `|p - c|^2 <= radius^2`.
    fn vertices_within(&self, c: Vec3, radius: f32) -> Vec<u32> {
        struct Within<'a> {
            positions: &'a [Vec3],
            c: Vec3,
            reach2: f32,
            radius: f32,
            found: Vec<u32>,
        }
        impl PointVisitor for Within<'_> {
            fn radius(&self) -> f32 {
                self.radius
            }
            fn visit(&mut self, i: u32) {
                if self.positions[i as usize].distance_squared(self.c) <= self.reach2 {
                    self.found.push(i);
                }
            }
        }
        let mut w = Within {
            positions: self.positions,
            c,
            reach2: radius.powi(2),
            radius: radius + SEARCH_MARGIN_M,
            found: Vec::new(),
        };
        self.by_position.search(c, &mut w);
        w.found.sort_unstable();
        w.found
    }
}

/// Measures how well `spheres` fit `mesh` over the vertices selected by `select` (all distances
/// independent of the fit: vertex-to-union distances and exact sphere-to-surface distances).
pub fn measure_fit(mesh: &TriMesh, spheres: &[Collider], select: impl Fn(Vec3) -> bool) -> ColliderFit {
    let mut outside: Vec<f32> = mesh
        .positions
        .iter()
        .filter(|p| select(**p))
        .map(|p| {
            spheres
                .iter()
                .map(|s| p.distance(s.centre_head_m.as_vec3()) - s.radius_m as f32)
                .fold(f32::INFINITY, f32::min)
                .max(0.0)
        })
        .collect();
    outside.sort_by(f32::total_cmp);
    let n = outside.len().max(1);
    let max_sphere_poke_m = spheres
        .iter()
        .map(|s| (s.radius_m as f32 - distance_to_mesh(mesh, s.centre_head_m.as_vec3())).max(0.0))
        .fold(0.0, f32::max);
    ColliderFit {
        max_vertex_outside_m: outside.last().copied().unwrap_or(0.0),
        p95_vertex_outside_m: outside.get((n * 95 / 100).min(n - 1)).copied().unwrap_or(0.0),
        mean_vertex_outside_m: outside.iter().sum::<f32>() / n as f32,
        max_sphere_poke_m,
    }
}

/// The default vertex weighting: scalp side (back, top, above the face) 1, face and neck front 0.2.
pub fn default_collider_weight(p: Vec3) -> f32 {
    if p.z > 0.04 && p.y < 0.06 {
        0.2
    } else {
        1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::head_model::{generate_head, is_scalp_point};

    #[test]
    fn spheres_fit_the_generated_head() {
        // A coarser head keeps the test quick; the fit procedure is resolution independent.
        let head = generate_head(40, 64).unwrap();
        let params = ColliderFitParams {
            grid_step_m: 0.01,
            ..Default::default()
        };
        let spheres = fit_collision_spheres(&head, &params, default_collider_weight).unwrap();
        for s in &spheres {
            println!(
                "sphere centre {:?} radius {:.1} mm",
                s.centre_head_m,
                s.radius_m * 1e3
            );
        }
        let all = measure_fit(&head, &spheres, |_| true);
        // The scalp plus a 2 cm band around it: where guides lie.
        let scalp = measure_fit(&head, &spheres, |p| is_scalp_point(p + Vec3::new(0.0, 0.02, 0.0)));
        for (name, f) in [("all vertices", all), ("scalp region", scalp)] {
            println!(
                "{name}: vertices outside union max {:.2} mm, p95 {:.2} mm, mean {:.2} mm; \
                 sphere poke-out max {:.3} mm",
                f.max_vertex_outside_m * 1e3,
                f.p95_vertex_outside_m * 1e3,
                f.mean_vertex_outside_m * 1e3,
                f.max_sphere_poke_m * 1e3
            );
        }
        assert_eq!(spheres.len(), params.sphere_count);
        // Inscribed by construction; checked against the exact surface distance.
        assert!(all.max_sphere_poke_m <= 1e-5);
        // Loose bounds: inscribed spheres cannot follow the narrow, tall cranium closely (the
        // crown's curvature radius is a^2/b = 54 mm against a 75 mm half-width). These catch a
        // broken fit (spheres outside the head, or all in one place), not a tight one.
        assert!(
            scalp.p95_vertex_outside_m < 0.013,
            "scalp p95 {}",
            scalp.p95_vertex_outside_m
        );
        assert!(
            scalp.max_vertex_outside_m < 0.025,
            "scalp max {}",
            scalp.max_vertex_outside_m
        );
        assert!(spheres.iter().all(|s| s.centre_head_m.length() < 0.25));
    }

    #[test]
    fn fit_searches_equal_the_brute_force_loops_bit_for_bit() {
        let head = generate_head(40, 64).unwrap();
        let search = FitSearch::new(&head);
        let (lo, hi) = head.bounds().unwrap();
        let mut checked = 0;
        for i in 0..=12 {
            for j in 0..=16 {
                for k in 0..=12 {
                    let c = lo + (hi - lo) * Vec3::new(i as f32 / 12.0, j as f32 / 16.0, k as f32 / 12.0);
                    let dir = c.normalize_or(Vec3::Y);
                    // The plain loops of the original fit.
                    let (mut r2, mut best_cos, mut surface_r) = (f32::INFINITY, -2.0f32, 0.0f32);
                    for p in &head.positions {
                        r2 = r2.min(p.distance_squared(c));
                        let len = p.length();
                        let cos = p.dot(dir) / len.max(1e-9);
                        if cos > best_cos {
                            (best_cos, surface_r) = (cos, len);
                        }
                    }
                    let reach = (r2.sqrt() + 0.003).powi(2);
                    let within: Vec<u32> = (0..head.positions.len() as u32)
                        .filter(|&v| head.positions[v as usize].distance_squared(c) <= reach)
                        .collect();
                    assert_eq!(
                        search.surface_radius_towards(dir).to_bits(),
                        surface_r.to_bits(),
                        "{c}"
                    );
                    assert_eq!(
                        search.nearest_vertex_distance_squared(c).to_bits(),
                        r2.to_bits(),
                        "{c}"
                    );
                    assert_eq!(search.vertices_within(c, r2.sqrt() + 0.003), within, "{c}");
                    checked += 1;
                }
            }
        }
        println!("{checked} query points: R*-tree answers identical to the brute-force loops");
    }

    #[test]
    fn zero_spheres_is_error() {
        let head = generate_head(8, 8).unwrap();
        let p = ColliderFitParams {
            sphere_count: 0,
            ..Default::default()
        };
        assert!(fit_collision_spheres(&head, &p, |_| 1.0).is_err());
    }
}
