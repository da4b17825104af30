//! Collision spheres for a loaded head (an artist's bust, not the project's star-shaped head).
//!
//! Two stages, both with spheres inscribed in the mesh (each radius is the distance from its
//! centre to the nearest skin point minus the skin margin, so no sphere pokes through the skin):
//! 1. the greedy cover of [`fit_collision_spheres`] on the part of the head within
//!    [`COLLIDER_CROP_RADII`] root-sphere radii of the root sphere's centre (a bust's shoulders
//!    are not star-shaped about the head centre, which that fit needs), in a frame centred there;
//! 2. contact spheres: a few big inscribed spheres leave the scalp of a real head (flatter on
//!    top, bumpy at the back) up to 13 mm above their union (Sintel: median 3.9 mm, p90 9.3 mm
//!    at the roots), and hair resting on the union would sink that far into the skin and vanish.
//!    So while the skin point closest to a root, or to a rest-pose guide vertex within
//!    [`HAIR_CONTACT_M`] of the skin, lies more than [`ROOT_GAP_TOL_M`] outside the union, the
//!    worst one gets a sphere of about [`ROOT_SPHERE_RADIUS_M`] under it (smaller where the skin
//!    is concave): centre on the inward skin normal there, radius inscribed; at most
//!    [`MAX_ROOT_SPHERES`]. Skin no sphere can reach (a thin feature such as an ear) is left.

use glam::Vec3;
use rayon::prelude::*;

use crate::collider::{default_collider_weight, fit_collision_spheres, ColliderFitParams};
use crate::root_triangulation::fit_root_sphere;
use crate::skin_index::SkinIndex;
use crate::{GeomError, GuideHairs, TriMesh};
use hair_sim::Collider;

/// The cover fit sees the head within this many root-sphere radii of its centre.
pub const COLLIDER_CROP_RADII: f32 = 2.0;
/// Roots may lie this far outside the sphere union (m): above the simulation's 2 mm collision
/// margin, so hair resting on the union stays within a millimetre of the skin.
pub const ROOT_GAP_TOL_M: f32 = 0.003;
/// Target radius of a root sphere (m): small enough to fit under a scalp curved like a head
/// (radius ~9 cm), big enough that the union between roots 2 cm apart stays within ~2 mm of it.
pub const ROOT_SPHERE_RADIUS_M: f32 = 0.02;
/// Root spheres smaller than this (m) are not added (thin features).
pub const MIN_ROOT_SPHERE_RADIUS_M: f32 = 0.004;
/// Guide vertices closer than this to the skin at rest (m) rest on it: the union must reach the
/// skin under them too.
pub const HAIR_CONTACT_M: f32 = 0.015;
/// Most contact spheres added: the simulation tests every vertex against every sphere, so the
/// count is a cost. Sintel, skin gap under the rest-pose hair lying within 15 mm of it (median /
/// p90 / p99): 4.0 / 12.6 / 20.0 mm with the 16 cover spheres alone; 2.4 / 5.4 / 7.7 mm with 48
/// more (this cap); 1.6 / 3.2 / 6.3 mm with 147 more (no cap).
pub const MAX_ROOT_SPHERES: usize = 48;

/// How far `p` lies outside the union of `spheres` (negative inside), m.
pub fn union_gap_m(spheres: &[Collider], p: Vec3) -> f32 {
    spheres
        .iter()
        .map(|s| p.distance(s.centre_head_m.as_vec3()) - s.radius_m as f32)
        .fold(f32::INFINITY, f32::min)
}

/// The closest skin point to `p` (through `index`, built on `mesh`) and the mesh's
/// (vertex-normal) outward direction there; `None` where nothing is indexed.
fn closest_skin(mesh: &TriMesh, index: &SkinIndex, p: Vec3) -> Option<(Vec3, Vec3)> {
    let s = index.closest(p)?;
    let t = s.triangle;
    let [a, b, c] = mesh.triangle(t);
    let idx = &mesh.indices[3 * t..3 * t + 3];
    let n: Vec3 = idx.iter().map(|&i| mesh.normals[i as usize]).sum();
    let face = (b - a).cross(c - a);
    Some((s.point, n.try_normalize().unwrap_or(face.normalize_or(Vec3::Y))))
}

/// Collision spheres for `head` under `guides`' roots (see the module docs).
pub fn fit_loaded_head_colliders(
    head: &TriMesh,
    guides: &GuideHairs,
    params: &ColliderFitParams,
) -> Result<Vec<Collider>, GeomError> {
    fit_with_contact_cap(head, guides, params, MAX_ROOT_SPHERES)
}

fn fit_with_contact_cap(
    head: &TriMesh,
    guides: &GuideHairs,
    params: &ColliderFitParams,
    max_contact_spheres: usize,
) -> Result<Vec<Collider>, GeomError> {
    let roots: Vec<Vec3> = (0..guides.guide_count()).map(|g| guides.root(g)).collect();
    let sphere = fit_root_sphere(&roots, Vec3::NEG_Y).ok_or_else(|| GeomError::InvalidInput {
        what: "colliders: no root sphere".into(),
    })?;
    let reach = COLLIDER_CROP_RADII * sphere.radius;
    let near: Vec<usize> = (0..head.triangle_count())
        .filter(|&t| {
            head.triangle(t)
                .iter()
                .all(|p| p.distance(sphere.centre) <= reach)
        })
        .collect();
    let mut local = head.submesh(near);
    if local.indices.is_empty() {
        return Err(GeomError::EmptyMesh {
            what: format!("head near the hair roots (within {reach} m of {})", sphere.centre),
        });
    }
    for p in &mut local.positions {
        *p -= sphere.centre;
    }
    let mut spheres: Vec<Collider> = fit_collision_spheres(&local, params, default_collider_weight)?
        .into_iter()
        .map(|s| Collider {
            centre_head_m: (s.centre_head_m.as_vec3() + sphere.centre).as_dvec3(),
            ..s
        })
        .collect();
    for p in &mut local.positions {
        *p += sphere.centre;
    }
    let index = SkinIndex::new(&local);
    // Where hair meets the skin at rest: under every root, and under every other guide vertex
    // (every second one: neighbours are millimetres apart) lying within HAIR_CONTACT_M of it.
    let n = guides.vertices_per_guide;
    // On every core (a production groom asks ~1.6M of these); `collect` keeps the order.
    let skin: Vec<(Vec3, Vec3)> = guides
        .positions
        .par_iter()
        .enumerate()
        .filter(|(i, _)| i % n == 0 || (i % n) % 2 == 1)
        .filter_map(|(i, p)| {
            let (q, normal) = closest_skin(&local, &index, *p)?;
            (i % n == 0 || q.distance(*p) < HAIR_CONTACT_M).then(|| {
                // Mis-wound normals must not put a sphere outside the head.
                let outward = if normal.dot(q - sphere.centre) < 0.0 {
                    -normal
                } else {
                    normal
                };
                (q, outward)
            })
        })
        .collect();
    let mut gaps: Vec<f32> = skin.par_iter().map(|(q, _)| union_gap_m(&spheres, *q)).collect();
    let mut given_up = vec![false; skin.len()];
    // Every pass adds a sphere or gives a target up, so this ends.
    let mut added = 0;
    while added < max_contact_spheres {
        let worst = (0..skin.len())
            .filter(|&i| !given_up[i] && gaps[i] > ROOT_GAP_TOL_M)
            .max_by(|&a, &b| gaps[a].total_cmp(&gaps[b]));
        let Some(i) = worst else { break };
        let (q, outward) = skin[i];
        // The full-size sphere first; smaller ones where the skin curves too tightly for it
        // (concave places: behind the ears, the nape): the first that reaches the skin, else the
        // one that comes closest.
        let mut best: Option<(f32, Collider)> = None;
        for depth in [
            ROOT_SPHERE_RADIUS_M,
            0.5 * ROOT_SPHERE_RADIUS_M,
            0.25 * ROOT_SPHERE_RADIUS_M,
        ] {
            let centre = q - outward * depth;
            let radius_m = index.distance_m(centre) - params.skin_margin_m;
            let s = Collider {
                centre_head_m: centre.as_dvec3(),
                radius_m: radius_m.into(),
            };
            let gap = union_gap_m(&[s], q);
            if radius_m >= MIN_ROOT_SPHERE_RADIUS_M && best.is_none_or(|(g, _)| gap < g) {
                best = Some((gap, s));
            }
            if best.is_some_and(|(g, _)| g <= ROOT_GAP_TOL_M) {
                break;
            }
        }
        let Some((_, candidate)) = best.filter(|(g, _)| *g < gaps[i]) else {
            given_up[i] = true;
            continue;
        };
        spheres.push(candidate);
        added += 1;
        gaps.par_iter_mut()
            .zip(&skin)
            .for_each(|(g, (q, _))| *g = g.min(union_gap_m(&[candidate], *q)));
    }
    Ok(spheres)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collider::measure_fit;
    use crate::guides::grow_guides;
    use crate::head_model::{generate_head, scalp_from_head};
    use crate::mesh::closest_point_on_triangle;
    use crate::GroomParams;

    #[test]
    fn roots_rest_on_the_union_and_no_sphere_pokes_out() {
        // The project's head moved off the origin (the cover fit must not rely on it there), with
        // guides grown on its scalp.
        let shift = Vec3::new(0.3, 1.2, -0.4);
        let mut head = generate_head(32, 48).unwrap();
        let guides = grow_guides(
            &scalp_from_head(&head),
            &GroomParams {
                guide_count: 200,
                ..Default::default()
            },
        )
        .unwrap();
        for p in &mut head.positions {
            *p += shift;
        }
        let moved = GuideHairs {
            positions: guides.positions.iter().map(|p| *p + shift).collect(),
            ..guides
        };
        let params = ColliderFitParams::default();
        let spheres = fit_with_contact_cap(&head, &moved, &params, usize::MAX).unwrap();
        let capped = fit_loaded_head_colliders(&head, &moved, &params).unwrap();
        assert!(capped.len() <= params.sphere_count + MAX_ROOT_SPHERES);
        // The union reaches the skin under every root (closest skin point, brute force).
        let gaps_of = |spheres: &[Collider]| -> Vec<f32> {
            (0..200)
                .map(|g| {
                    let p = moved.root(g);
                    let q = (0..head.triangle_count())
                        .map(|t| {
                            let [a, b, c] = head.triangle(t);
                            closest_point_on_triangle(p, a, b, c)
                        })
                        .min_by(|a, b| a.distance(p).total_cmp(&b.distance(p)))
                        .unwrap();
                    union_gap_m(spheres, q)
                })
                .collect()
        };
        let worst_of = |g: Vec<f32>| g.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        let worst = worst_of(gaps_of(&spheres));
        let cover_only = worst_of(gaps_of(&spheres[..params.sphere_count]));
        let worst_capped = worst_of(gaps_of(&capped));
        println!(
            "worst skin gap under the roots: {:.2} mm with the cover alone, {:.2} mm with {} contact \
             spheres (capped), {:.2} mm uncapped",
            cover_only * 1e3,
            worst_capped * 1e3,
            capped.len() - params.sphere_count,
            worst * 1e3
        );
        assert!(worst_capped < cover_only);
        let fit = measure_fit(&head, &spheres, |_| true);
        println!(
            "{} spheres ({} cover + root); worst root gap {:.2} mm; max poke {:.3} mm",
            spheres.len(),
            params.sphere_count,
            worst * 1e3,
            fit.max_sphere_poke_m * 1e3
        );
        assert!(worst <= ROOT_GAP_TOL_M + 1e-6);
        // Inscribed: a sphere reaches at most the skin minus the margin (f32 slack).
        assert!(fit.max_sphere_poke_m < 1e-5);
    }
}
