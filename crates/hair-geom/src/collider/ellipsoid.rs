//! Collision ellipsoids fitted to the head's skin for the hair simulation.
//!
//! Inscribed spheres ([`super::fit_collision_spheres`]) cannot follow the cranium: on the default
//! head they sit up to 19 mm below the skin, so hair rests above a sphere and sinks into the
//! skin. Here each collider is an ellipsoid (centre, rotation, three radii) and the set is
//! *fitted* to the mesh rather than inscribed in it: starting from a sphere set (each sphere an
//! ellipsoid with equal radii), Levenberg-Marquardt minimises the weighted squared signed
//! distance of the mesh vertices to the union of the ellipsoids. A vertex outside the union (the
//! collider lies below the skin there, so hair would sink into the skin) costs
//! [`EllipsoidFitParams::below_skin_weight`] times more than one inside it (hair would float),
//! because the simulation's collision margin hides a collider slightly above the skin but not
//! one below it.
//!
//! Distances in the fit are the first-order estimate `(g - 1) / |grad g|` of
//! `g(p) = |S^-1 R^T (p - c)|` (exact for spheres, second-order accurate near the surface), the
//! same estimate the simulation's contact uses; the union's distance is the minimum over the
//! ellipsoids, so each vertex depends on one ellipsoid only, the Gauss-Newton matrix is
//! block-diagonal and every iteration solves one 9x9 system per ellipsoid. [`measure_ellipsoid_fit`]
//! reports the fit with exact point-to-ellipsoid distances (independent of the estimate).

use glam::{DQuat, DVec3, Vec3};
use hair_sim::{union_signed_distance_m, Collider, EllipsoidCollider};

use crate::{GeomError, TriMesh};

/// Parameters of [`fit_collision_ellipsoids`].
#[derive(Clone, Debug, PartialEq)]
pub struct EllipsoidFitParams {
    /// Levenberg-Marquardt iterations (accepted or rejected steps).
    pub iterations: usize,
    /// Weight of a vertex outside the union (collider below the skin) relative to one inside.
    pub below_skin_weight: f64,
    /// Radii are kept at least this large, metres.
    pub min_radius_m: f64,
    /// Ellipsoids nearest to no weighted vertex after the fit are dropped.
    pub drop_unused: bool,
}

impl Default for EllipsoidFitParams {
    fn default() -> Self {
        Self {
            iterations: 60,
            below_skin_weight: 4.0,
            min_radius_m: 0.01,
            drop_unused: true,
        }
    }
}

/// Signed vertex-to-collider distances of a fit over a vertex selection, metres. Positive: the
/// vertex lies outside the collider union (the collider is below the skin there).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EllipsoidFit {
    /// Vertices measured.
    pub vertices: usize,
    /// Largest positive distance (collider below the skin), 0 if none.
    pub max_below_skin_m: f64,
    /// Largest negative distance as a positive number (collider above the skin), 0 if none.
    pub max_above_skin_m: f64,
    /// 95th percentile of |distance|.
    pub p95_abs_m: f64,
    /// Mean |distance|.
    pub mean_abs_m: f64,
    /// Mean signed distance.
    pub mean_signed_m: f64,
}

/// The fit's working form: the ellipsoid with its rotation normalised.
fn working(e: EllipsoidCollider) -> EllipsoidCollider {
    EllipsoidCollider {
        rotation_head: e.rotation_head.normalize(),
        ..e
    }
}

/// The shape moved by a parameter step `[centre (m), log radii, rotation vector (rad)]`.
fn stepped(e: &EllipsoidCollider, step: &[f64; 9]) -> EllipsoidCollider {
    let dc = DVec3::new(step[0], step[1], step[2]);
    let dr = DVec3::new(step[3], step[4], step[5]);
    let w = DVec3::new(step[6], step[7], step[8]);
    EllipsoidCollider {
        centre_head_m: e.centre_head_m + dc,
        radii_m: e.radii_m * DVec3::new(dr.x.exp(), dr.y.exp(), dr.z.exp()),
        rotation_head: (e.rotation_head * DQuat::from_scaled_axis(w)).normalize(),
    }
}

/// The fitted ellipsoid at f32 precision (what the GPU simulation stores; the optimiser's
/// tolerance, 10 um, is far coarser), so the CPU and GPU simulations start from equal colliders.
fn at_f32_precision(e: &EllipsoidCollider) -> EllipsoidCollider {
    EllipsoidCollider {
        centre_head_m: e.centre_head_m.as_vec3().as_dvec3(),
        rotation_head: e.rotation_head.normalize().as_quat().as_dquat(),
        radii_m: e.radii_m.as_vec3().as_dvec3(),
    }
}

/// Distance of `p` to the union of `shapes` (first-order) and the index of the nearest shape.
fn union_distance(shapes: &[EllipsoidCollider], p: DVec3) -> (f64, usize) {
    shapes
        .iter()
        .enumerate()
        .map(|(k, s)| (s.first_order_distance_m(p), k))
        .fold((f64::INFINITY, 0), |a, b| if b.0 < a.0 { b } else { a })
}

/// Solves the symmetric positive definite 9x9 system `a x = b` by Cholesky; `None` if it is not
/// positive definite.
fn solve9(a: &[[f64; 9]; 9], b: &[f64; 9]) -> Option<[f64; 9]> {
    let mut l = [[0.0f64; 9]; 9];
    for i in 0..9 {
        for j in 0..=i {
            let s = a[i][j] - l[i][..j].iter().zip(&l[j][..j]).map(|(x, y)| x * y).sum::<f64>();
            if i == j {
                if s <= 0.0 {
                    return None;
                }
                l[i][i] = s.sqrt();
            } else {
                l[i][j] = s / l[j][j];
            }
        }
    }
    let mut y = [0.0f64; 9];
    for i in 0..9 {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i][k] * y[k];
        }
        y[i] = s / l[i][i];
    }
    let mut x = [0.0f64; 9];
    for i in (0..9).rev() {
        let mut s = y[i];
        for k in i + 1..9 {
            s -= l[k][i] * x[k];
        }
        x[i] = s / l[i][i];
    }
    Some(x)
}

/// Weighted cost of a shape set: sum over vertices of `w a d^2` (`a` the below-skin weight for
/// `d > 0`).
fn cost(shapes: &[EllipsoidCollider], points: &[(DVec3, f64)], below_skin_weight: f64) -> f64 {
    points
        .iter()
        .map(|&(p, w)| {
            let (d, _) = union_distance(shapes, p);
            let a = if d > 0.0 { below_skin_weight } else { 1.0 };
            w * a * d * d
        })
        .sum()
}

/// Fits ellipsoids to `mesh` starting from `initial` spheres (see the module docs).
/// `weight_vertex` gives each vertex's importance (0 leaves it out).
pub fn fit_collision_ellipsoids(
    mesh: &TriMesh,
    initial: &[Collider],
    params: &EllipsoidFitParams,
    weight_vertex: impl Fn(Vec3) -> f32,
) -> Result<Vec<EllipsoidCollider>, GeomError> {
    mesh.validate("collider mesh")?;
    if initial.is_empty() {
        return Err(GeomError::InvalidParams {
            what: "ellipsoid fit: no initial spheres".into(),
        });
    }
    if !(params.below_skin_weight > 0.0 && params.min_radius_m > 0.0) {
        return Err(GeomError::InvalidParams {
            what: format!(
                "ellipsoid fit: below_skin_weight {} and min_radius_m {} must be > 0",
                params.below_skin_weight, params.min_radius_m
            ),
        });
    }
    if let Some(s) = initial
        .iter()
        .find(|s| !(s.centre_head_m.is_finite() && s.radius_m.is_finite() && s.radius_m > 0.0))
    {
        return Err(GeomError::InvalidInput {
            what: format!("ellipsoid fit: bad initial sphere {s:?}"),
        });
    }
    let points: Vec<(DVec3, f64)> = mesh
        .positions
        .iter()
        .map(|p| (p.as_dvec3(), f64::from(weight_vertex(*p))))
        .filter(|&(_, w)| w > 0.0)
        .collect();
    let mut shapes: Vec<EllipsoidCollider> = initial
        .iter()
        .map(|s| working(EllipsoidCollider::from(*s)))
        .collect();
    let a_below = params.below_skin_weight;
    let mut current = cost(&shapes, &points, a_below);
    let mut lambda = 1e-3;
    // Finite-difference steps: 10 um, 1e-4 relative radius, 1e-4 rad.
    const STEPS: [f64; 9] = [1e-5, 1e-5, 1e-5, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4];
    for _ in 0..params.iterations {
        let mut jtj = vec![[[0.0f64; 9]; 9]; shapes.len()];
        let mut jtr = vec![[0.0f64; 9]; shapes.len()];
        for &(p, w) in &points {
            let (d, k) = union_distance(&shapes, p);
            let wa = w * if d > 0.0 { a_below } else { 1.0 };
            let mut grad = [0.0f64; 9];
            for (j, g) in grad.iter_mut().enumerate() {
                let mut step = [0.0f64; 9];
                step[j] = STEPS[j];
                let plus = stepped(&shapes[k], &step).first_order_distance_m(p);
                step[j] = -STEPS[j];
                let minus = stepped(&shapes[k], &step).first_order_distance_m(p);
                *g = (plus - minus) / (2.0 * STEPS[j]);
            }
            for i in 0..9 {
                jtr[k][i] += wa * grad[i] * d;
                for j in 0..9 {
                    jtj[k][i][j] += wa * grad[i] * grad[j];
                }
            }
        }
        let mut improved = false;
        for _ in 0..8 {
            let trial: Vec<EllipsoidCollider> = shapes
                .iter()
                .enumerate()
                .map(|(k, s)| {
                    let mut a = jtj[k];
                    let mut b = [0.0f64; 9];
                    for i in 0..9 {
                        // Marquardt scaling plus a tiny floor keeps unused shapes' systems
                        // solvable (they get a zero step).
                        a[i][i] += lambda * jtj[k][i][i] + 1e-12;
                        b[i] = -jtr[k][i];
                    }
                    let step = solve9(&a, &b).unwrap_or([0.0; 9]);
                    let mut t = stepped(s, &step);
                    t.radii_m = t.radii_m.max(DVec3::splat(params.min_radius_m));
                    t
                })
                .collect();
            let c = cost(&trial, &points, a_below);
            if c < current {
                shapes = trial;
                current = c;
                lambda = (lambda / 3.0).max(1e-9);
                improved = true;
                break;
            }
            lambda *= 4.0;
        }
        if !improved {
            break;
        }
    }
    if params.drop_unused {
        let mut used = vec![false; shapes.len()];
        for &(p, _) in &points {
            used[union_distance(&shapes, p).1] = true;
        }
        let kept: Vec<EllipsoidCollider> = shapes
            .iter()
            .zip(&used)
            .filter(|(_, u)| **u)
            .map(|(s, _)| *s)
            .collect();
        shapes = kept;
    }
    Ok(shapes.iter().map(at_f32_precision).collect())
}

/// The default vertex weighting of the ellipsoid fit: [`super::default_collider_weight`]
/// (scalp side 1, face front 0.2), except 0 on the neck's flat cut (within 5 mm of
/// [`crate::head_model::NECK_BOTTOM_Y_M`]): the cut is not skin (the body continues there), so the
/// neck ellipsoid may run through it and follow the neck's side down to its rim.
pub fn default_ellipsoid_weight(p: Vec3) -> f32 {
    if f64::from(p.y) < crate::head_model::NECK_BOTTOM_Y_M + 0.005 {
        0.0
    } else {
        super::default_collider_weight(p)
    }
}

/// Measures how closely `ellipsoids` follow `mesh` over the vertices selected by `select`, with
/// exact distances (see [`EllipsoidFit`]).
pub fn measure_ellipsoid_fit(
    mesh: &TriMesh,
    ellipsoids: &[EllipsoidCollider],
    select: impl Fn(Vec3) -> bool,
) -> EllipsoidFit {
    let d: Vec<f64> = mesh
        .positions
        .iter()
        .filter(|p| select(**p))
        .map(|p| union_signed_distance_m(ellipsoids, p.as_dvec3()))
        .collect();
    let n = d.len().max(1);
    let mut abs: Vec<f64> = d.iter().map(|x| x.abs()).collect();
    abs.sort_by(f64::total_cmp);
    EllipsoidFit {
        vertices: d.len(),
        max_below_skin_m: d.iter().copied().fold(0.0, f64::max),
        max_above_skin_m: d.iter().map(|x| -x).fold(0.0, f64::max),
        p95_abs_m: abs.get((n * 95 / 100).min(n - 1)).copied().unwrap_or(0.0),
        mean_abs_m: abs.iter().sum::<f64>() / n as f64,
        mean_signed_m: d.iter().sum::<f64>() / n as f64,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collider::{fit_collision_spheres, ColliderFitParams};
    use crate::head_model::is_scalp_point;

    /// A latitude/longitude mesh of the ellipsoid `e` (normals from the triangles).
    fn ellipsoid_mesh(e: &EllipsoidCollider, bands: usize, cols: usize) -> TriMesh {
        let mut positions = Vec::new();
        for i in 0..=bands {
            let th = std::f32::consts::PI * i as f32 / bands as f32;
            for j in 0..cols {
                let ph = std::f32::consts::TAU * j as f32 / cols as f32;
                let unit = Vec3::new(th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin());
                let p = e.centre_head_m + e.rotation_head * (unit.as_dvec3() * e.radii_m);
                positions.push(p.as_vec3());
            }
        }
        let mut indices = Vec::new();
        for i in 0..bands {
            for j in 0..cols {
                let a = (i * cols + j) as u32;
                let b = (i * cols + (j + 1) % cols) as u32;
                let (c, d) = (a + cols as u32, b + cols as u32);
                indices.extend([a, b, d, a, d, c]);
            }
        }
        let normals = TriMesh::compute_vertex_normals(&positions, &indices);
        TriMesh {
            positions,
            normals,
            indices,
        }
    }

    #[test]
    fn recovers_a_known_ellipsoid_from_a_sphere() {
        // A mesh that *is* an ellipsoid: one sphere inside it must grow into it.
        let truth = EllipsoidCollider {
            centre_head_m: DVec3::new(0.01, 0.02, -0.005),
            rotation_head: DQuat::from_rotation_x(0.3) * DQuat::from_rotation_y(0.5),
            radii_m: DVec3::new(0.07, 0.1, 0.09),
        };
        let mesh = ellipsoid_mesh(&truth, 48, 64);
        let start = Collider {
            centre_head_m: DVec3::ZERO,
            radius_m: 0.05,
        };
        let fit = fit_collision_ellipsoids(&mesh, &[start], &EllipsoidFitParams::default(), |_| 1.0).unwrap();
        assert_eq!(fit.len(), 1);
        let f = measure_ellipsoid_fit(&mesh, &fit, |_| true);
        let mut radii = fit[0].radii_m.to_array();
        radii.sort_by(f64::total_cmp);
        println!(
            "fitted centre {:?} radii {:?} (truth {:?}, {:?}); vertex distances max {:.3} / {:.3} mm below / above, mean {:.4} mm",
            fit[0].centre_head_m,
            radii,
            truth.centre_head_m,
            truth.radii_m,
            f.max_below_skin_m * 1e3,
            f.max_above_skin_m * 1e3,
            f.mean_abs_m * 1e3
        );
        // The vertices lie on the true ellipsoid; the fit is exact up to the optimiser's
        // tolerance (10 um).
        assert!(fit[0].centre_head_m.distance(truth.centre_head_m) < 1e-5);
        for (r, t) in radii.iter().zip([0.07, 0.09, 0.1]) {
            assert!((r - t).abs() < 1e-5, "radius {r} vs {t}");
        }
        assert!(f.max_below_skin_m.max(f.max_above_skin_m) < 1e-5);
    }

    #[test]
    fn exact_distance_matches_dense_sampling() {
        let e = EllipsoidCollider {
            centre_head_m: DVec3::new(0.0, 0.01, 0.0),
            rotation_head: DQuat::from_rotation_z(0.4),
            radii_m: DVec3::new(0.06, 0.1, 0.08),
        };
        let mesh = ellipsoid_mesh(&e, 400, 800);
        let mut worst = 0.0f64;
        for p in [
            Vec3::new(0.1, 0.1, 0.0),
            Vec3::new(0.0, 0.0, 0.03),
            Vec3::new(-0.05, -0.12, 0.07),
        ] {
            let exact = e.signed_distance_m(p.as_dvec3());
            let sampled = mesh
                .positions
                .iter()
                .map(|q| f64::from(q.distance(p)))
                .fold(f64::INFINITY, f64::min);
            println!("point {p}: exact {exact:.6e} m, nearest sample {sampled:.6e} m");
            worst = worst.max((exact.abs() - sampled).abs());
            // The first-order estimate agrees in sign.
            assert_eq!(e.first_order_distance_m(p.as_dvec3()) < 0.0, exact < 0.0);
        }
        // Samples 0.8 mm apart at most: the nearest is within (0.4 mm)^2 / (2 x 30 mm) = 2.7 um
        // of the true distance for points 30 mm or more from the surface, plus f32 rounding.
        assert!(worst < 5e-6, "worst {worst}");
    }

    #[test]
    fn ellipsoids_fit_the_head_skin_within_millimetres() {
        // The committed head (assets/head.obj), as the app fits it: the default 16 inscribed
        // spheres grown into ellipsoids.
        let head = crate::load_obj(&crate::scene::default_assets_dir().join("head.obj")).unwrap();
        let spheres = fit_collision_spheres(
            &head,
            &ColliderFitParams::default(),
            super::super::default_collider_weight,
        )
        .unwrap();
        let t = std::time::Instant::now();
        let fit = fit_collision_ellipsoids(
            &head,
            &spheres,
            &EllipsoidFitParams::default(),
            default_ellipsoid_weight,
        )
        .unwrap();
        println!(
            "{} ellipsoids fitted in {:.2} s",
            fit.len(),
            t.elapsed().as_secs_f64()
        );
        let as_ellipsoids: Vec<EllipsoidCollider> =
            spheres.iter().map(|s| EllipsoidCollider::from(*s)).collect();
        // The scalp plus a 2 cm band below it (where hair lies), and every vertex the fit weighs
        // fully (all but the face front and the neck's cut).
        let scalp = |p: Vec3| is_scalp_point(p + Vec3::new(0.0, 0.02, 0.0));
        let hair_side = |p: Vec3| default_ellipsoid_weight(p) == 1.0;
        for (name, set) in [("inscribed spheres", &as_ellipsoids), ("ellipsoids", &fit)] {
            for (region, f) in [
                ("scalp + 2 cm", measure_ellipsoid_fit(&head, set, scalp)),
                ("hair side", measure_ellipsoid_fit(&head, set, hair_side)),
            ] {
                println!(
                    "{name}, {region} ({} vertices): skin above the colliders by up to {:.2} mm, below by up \
                     to {:.2} mm; |distance| p95 {:.2} mm, mean {:.2} mm",
                    f.vertices,
                    f.max_below_skin_m * 1e3,
                    f.max_above_skin_m * 1e3,
                    f.p95_abs_m * 1e3,
                    f.mean_abs_m * 1e3
                );
            }
        }
        let s = measure_ellipsoid_fit(&head, &fit, scalp);
        let h = measure_ellipsoid_fit(&head, &fit, hair_side);
        // Within a few millimetres over the scalp (the spheres: 14 mm), and 5 mm wherever hair
        // can touch.
        assert!(s.max_below_skin_m < 0.002 && s.max_above_skin_m < 0.004 && s.p95_abs_m < 0.001);
        assert!(h.max_below_skin_m < 0.005 && h.p95_abs_m < 0.0025);
        assert!(fit.len() <= spheres.len());
    }

    #[test]
    fn bad_input_is_an_error() {
        let mesh = ellipsoid_mesh(&EllipsoidCollider::sphere(DVec3::ZERO, 0.1), 8, 8);
        let p = EllipsoidFitParams::default();
        assert!(fit_collision_ellipsoids(&mesh, &[], &p, |_| 1.0).is_err());
        let nan = Collider {
            centre_head_m: DVec3::NAN,
            radius_m: 0.1,
        };
        assert!(fit_collision_ellipsoids(&mesh, &[nan], &p, |_| 1.0).is_err());
        let bad = EllipsoidFitParams {
            below_skin_weight: 0.0,
            ..p
        };
        let ok = Collider {
            centre_head_m: DVec3::ZERO,
            radius_m: 0.05,
        };
        assert!(fit_collision_ellipsoids(&mesh, &[ok], &bad, |_| 1.0).is_err());
    }
}
