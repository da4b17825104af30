//! Collision spheres fitted inside the head for the hair simulation.
//!
//! The mesh must be star-shaped about the origin (true of [`crate::head_model`]'s head).
//! Spheres are **inscribed**: each radius is the distance from its centre to the nearest mesh
//! point (minus [`ColliderFitParams::skin_margin_m`]), so hair resting on a sphere rests on or just
//! above the skin and never floats above a sphere poking through it. Centres are picked greedily
//! from a grid inside the head: each step takes the candidate that brings the most still-uncovered
//! vertices within `cover_tolerance_m` of the sphere union (weighting scalp-side vertices, where
//! hair lies, over the face).

use glam::Vec3;

use crate::mesh::{distance_to_mesh, positive};
use crate::{GeomError, TriMesh};

/// One collision sphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CollisionSphere {
    /// Centre in the head frame, metres.
    pub centre: Vec3,
    /// Radius, metres.
    pub radius_m: f32,
}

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
) -> Result<Vec<CollisionSphere>, GeomError> {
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
    let mut candidates = Vec::new();
    for i in 0..=n.x {
        for j in 0..=n.y {
            for k in 0..=n.z {
                let c = lo + Vec3::new(i as f32, j as f32, k as f32) * params.grid_step_m;
                // The head is star-shaped about the origin: inside when nearer the origin than
                // the vertex whose direction is closest to this point's. The nearest vertex
                // distance upper-bounds the surface distance; the exact one is computed for the
                // chosen spheres below.
                let (mut r2, mut best_cos, mut surface_r) = (f32::INFINITY, -2.0f32, 0.0f32);
                let dir = c.normalize_or(Vec3::Y);
                for p in &mesh.positions {
                    r2 = r2.min(p.distance_squared(c));
                    let len = p.length();
                    let cos = p.dot(dir) / len.max(1e-9);
                    if cos > best_cos {
                        (best_cos, surface_r) = (cos, len);
                    }
                }
                if c.length() >= surface_r {
                    continue;
                }
                let r = r2.sqrt();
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
        .map(|&(c, r)| {
            let reach = (r + params.cover_tolerance_m).powi(2);
            (0..mesh.positions.len() as u32)
                .filter(|&i| mesh.positions[i as usize].distance_squared(c) <= reach)
                .collect()
        })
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
        spheres.push(CollisionSphere {
            centre: c,
            radius_m: r,
        });
    }
    Ok(spheres)
}

/// Measures how well `spheres` fit `mesh` over the vertices selected by `select` (all distances
/// independent of the fit: vertex-to-union distances and exact sphere-to-surface distances).
pub fn measure_fit(
    mesh: &TriMesh,
    spheres: &[CollisionSphere],
    select: impl Fn(Vec3) -> bool,
) -> ColliderFit {
    let mut outside: Vec<f32> = mesh
        .positions
        .iter()
        .filter(|p| select(**p))
        .map(|p| {
            spheres
                .iter()
                .map(|s| p.distance(s.centre) - s.radius_m)
                .fold(f32::INFINITY, f32::min)
                .max(0.0)
        })
        .collect();
    outside.sort_by(f32::total_cmp);
    let n = outside.len().max(1);
    let max_sphere_poke_m = spheres
        .iter()
        .map(|s| (s.radius_m - distance_to_mesh(mesh, s.centre)).max(0.0))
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
            println!("sphere centre {:?} radius {:.1} mm", s.centre, s.radius_m * 1e3);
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
        assert!(spheres.iter().all(|s| s.centre.length() < 0.25));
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
