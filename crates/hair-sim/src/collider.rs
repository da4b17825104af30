//! Ellipsoid colliders riding with the head, and the contact distance the kernel uses.
//!
//! An ellipsoid is a centre, a rotation and three radii in head space. For a point `x` let
//! `u = S^-1 R^T (x - c)` (its coordinates in the ellipsoid's unit-sphere frame) and `g = |u|`;
//! the surface is `g = 1`. The kernel's contact distance is the first-order estimate
//! `(g - 1) / |grad g|` (exact for a sphere, where it is `|x - c| - r`, and second-order accurate
//! near any ellipsoid's surface); its contact normal is `grad g / |grad g|`. Both need only the
//! three *scaled axes* `w_k = R e_k / r_k` (so that `u_k = w_k . (x - c)` and
//! `grad g = sum_k u_k w_k / g`), which is what the GPU stores ([`crate::GpuCollider`]).
//! [`EllipsoidCollider::signed_distance_m`] is the exact distance, for measuring.

use glam::{DMat3, DQuat, DVec3};

use crate::{Collider, SimError};

/// An ellipsoid in head space, moving rigidly with the head.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EllipsoidCollider {
    /// Centre in head space, m.
    pub centre_head_m: DVec3,
    /// Rotation from the ellipsoid's own frame (its radii along X, Y, Z) to head space.
    pub rotation_head: DQuat,
    /// Semi-axis lengths along the ellipsoid's own X, Y and Z, m (the contact surface is pushed
    /// out by `SimParams::collision_margin_m`).
    pub radii_m: DVec3,
}

impl From<Collider> for EllipsoidCollider {
    fn from(c: Collider) -> Self {
        Self::sphere(c.centre_head_m, c.radius_m)
    }
}

impl EllipsoidCollider {
    /// A sphere of radius `radius_m` around `centre_head_m`.
    pub fn sphere(centre_head_m: DVec3, radius_m: f64) -> Self {
        Self {
            centre_head_m,
            rotation_head: DQuat::IDENTITY,
            radii_m: DVec3::splat(radius_m),
        }
    }

    /// Rejects non-finite centres or rotations, zero-length rotations and non-positive or
    /// non-finite radii.
    pub fn validate_all(colliders: &[EllipsoidCollider]) -> Result<(), SimError> {
        for (index, c) in colliders.iter().enumerate() {
            let ok = c.centre_head_m.is_finite()
                && c.rotation_head.is_finite()
                && c.rotation_head.length() > 1e-9
                && c.radii_m.is_finite()
                && c.radii_m.min_element() > 0.0;
            if !ok {
                return Err(SimError::BadCollider {
                    index,
                    centre_m: c.centre_head_m.to_array(),
                    radius_m: c.radii_m.min_element(),
                    radii_m: c.radii_m.to_array(),
                });
            }
        }
        Ok(())
    }

    /// The three scaled axes `w_k = R e_k / r_k` in head space (see the module docs); the rotation
    /// is renormalised first.
    pub fn scaled_axes_head(&self) -> [DVec3; 3] {
        let r = DMat3::from_quat(self.rotation_head.normalize());
        [
            r.x_axis / self.radii_m.x,
            r.y_axis / self.radii_m.y,
            r.z_axis / self.radii_m.z,
        ]
    }

    /// Whether all three radii are equal (a sphere, whose exact distance is closed-form).
    pub fn is_sphere(&self) -> bool {
        self.radii_m.x == self.radii_m.y && self.radii_m.y == self.radii_m.z
    }

    /// The first-order distance estimate `(g - 1) / |grad g|` (m, negative inside; see the module
    /// docs) of a head-space point: the kernel's contact distance, in the form the collider fit
    /// of hair-geom minimises. `rotation_head` is taken as given (unit). At the centre it is
    /// minus the smallest radius.
    pub fn first_order_distance_m(&self, point_head_m: DVec3) -> f64 {
        let u = (self.rotation_head.conjugate() * (point_head_m - self.centre_head_m)) / self.radii_m;
        let g = u.length();
        let grad = (u / self.radii_m).length();
        if g < 1e-12 || grad < 1e-300 {
            return -self.radii_m.min_element();
        }
        (g - 1.0) * g / grad
    }

    /// Exact signed distance (m) from a head-space point to the surface, negative inside.
    ///
    /// The closest surface point is `r^2 y / (t + r^2)` per axis (`y` the point in the ellipsoid
    /// frame) for the largest root `t > -r_min^2` of `F(t) = sum (r y / (t + r^2))^2 - 1`, which
    /// decreases there; found by bisection to f64 precision (about 10 geometric halvings of the
    /// bracket's logarithm from 1e-300, then about 60 arithmetic ones).
    pub fn signed_distance_m(&self, point_head_m: DVec3) -> f64 {
        let r = self.radii_m;
        if self.is_sphere() {
            return (point_head_m - self.centre_head_m).length() - r.x;
        }
        let mut y = self.rotation_head.normalize().conjugate() * (point_head_m - self.centre_head_m);
        let scale = r.max_element();
        // A zero coordinate makes F bounded at -r_k^2 (the closest point may then lie on a
        // ridge); a tiny offset recovers that point as the limit.
        for k in 0..3 {
            if y[k].abs() < 1e-9 * scale {
                y[k] = 1e-9 * scale;
            }
        }
        let inside = (y / r).length() < 1.0;
        // In terms of s = t + r_min^2 > 0, so that a root close to -r_min^2 keeps its relative
        // precision: geometric bisection while the bracket spans orders of magnitude.
        let rmin2 = r.min_element().powi(2);
        let offset = r * r - DVec3::splat(rmin2);
        let f = |s: f64| ((r * y) / (DVec3::splat(s) + offset)).length_squared() - 1.0;
        let (mut lo, mut hi) = (1e-300, scale * y.length() + rmin2);
        for _ in 0..2000 {
            let mid = if hi > 4.0 * lo {
                (lo * hi).sqrt()
            } else {
                0.5 * (lo + hi)
            };
            if mid <= lo || mid >= hi {
                break;
            }
            if f(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let sroot = 0.5 * (lo + hi);
        let d = ((r * r * y) / (DVec3::splat(sroot) + offset) - y).length();
        if inside {
            -d
        } else {
            d
        }
    }
}

/// Depth (m) of a head-space point inside the union of `colliders`: the largest exact depth
/// over the colliders that contain it, 0 when none does (the exact distance is only computed for
/// those, so this is cheap for points outside).
pub fn penetration_depth_m(colliders: &[EllipsoidCollider], point_head_m: DVec3) -> f64 {
    colliders
        .iter()
        .filter(|c| {
            let y = c.rotation_head.normalize().conjugate() * (point_head_m - c.centre_head_m);
            (y / c.radii_m).length_squared() < 1.0
        })
        .map(|c| -c.signed_distance_m(point_head_m))
        .fold(0.0, f64::max)
}

/// Exact signed distance (m) from a head-space point to the union of `colliders` (+infinity for
/// none).
pub fn union_signed_distance_m(colliders: &[EllipsoidCollider], point_head_m: DVec3) -> f64 {
    colliders
        .iter()
        .map(|c| c.signed_distance_m(point_head_m))
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ellipsoid() -> EllipsoidCollider {
        EllipsoidCollider {
            centre_head_m: DVec3::new(0.01, 0.02, -0.03),
            rotation_head: DQuat::from_rotation_x(0.4) * DQuat::from_rotation_y(-0.3),
            radii_m: DVec3::new(0.07, 0.1, 0.09),
        }
    }

    #[test]
    fn exact_distance_on_the_axes_by_hand() {
        let e = ellipsoid();
        let r = DMat3::from_quat(e.rotation_head);
        // Along a principal axis the closest point is the axis end: distance = |offset| - radius.
        for (axis, radius) in [(r.x_axis, 0.07), (r.y_axis, 0.1), (r.z_axis, 0.09)] {
            for offset in [0.02, -0.005] {
                let p = e.centre_head_m + axis * (radius + offset);
                let d = e.signed_distance_m(p);
                println!("axis radius {radius}: offset {offset} -> distance {d:e}");
                assert!((d - offset).abs() < 1e-12);
            }
        }
        // The centre is inside by the smallest radius.
        println!(
            "centre: {:e} m (expected -0.07)",
            e.signed_distance_m(e.centre_head_m)
        );
        assert!((e.signed_distance_m(e.centre_head_m) + 0.07).abs() < 1e-9);
    }

    #[test]
    fn exact_distance_is_attained_and_orthogonal() {
        // Off-axis points: the distance equals that to the sampled surface's nearest point.
        let e = ellipsoid();
        let r = DMat3::from_quat(e.rotation_head);
        let mut worst = 0.0f64;
        for p in [
            DVec3::new(0.1, 0.1, 0.05),
            DVec3::new(-0.02, 0.05, 0.04),
            DVec3::new(0.0, -0.2, 0.1),
        ] {
            let d = e.signed_distance_m(p);
            let mut best = f64::INFINITY;
            let n = 800;
            for i in 0..=n {
                let th = std::f64::consts::PI * i as f64 / n as f64;
                for j in 0..2 * n {
                    let ph = std::f64::consts::PI * j as f64 / n as f64;
                    let s = DVec3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()) * e.radii_m;
                    best = best.min((e.centre_head_m + r * s - p).length());
                }
            }
            println!("point {p}: exact {d:.6e}, sampled |d| {best:.6e}");
            worst = worst.max((d.abs() - best).abs());
        }
        // The sample grid's spacing is at most pi / 800 x 0.1 m = 0.4 mm, so at 11 mm or more
        // its nearest sample is at most (0.2 mm)^2 / (2 x 11 mm) = 1.8 um beyond the true one.
        assert!(worst < 2e-6, "worst {worst}");
    }

    #[test]
    fn sphere_from_collider_and_validation() {
        let c = Collider {
            centre_head_m: DVec3::new(0.0, 1.0, 0.0),
            radius_m: 0.5,
        };
        let e = EllipsoidCollider::from(c);
        assert!(e.is_sphere());
        assert!((e.signed_distance_m(DVec3::new(0.0, 2.0, 0.0)) - 0.5).abs() < 1e-15);
        let w = e.scaled_axes_head();
        assert!((w[1] - DVec3::new(0.0, 2.0, 0.0)).length() < 1e-15);
        EllipsoidCollider::validate_all(&[e, ellipsoid()]).unwrap();
        let bad = EllipsoidCollider {
            radii_m: DVec3::new(0.1, 0.0, 0.1),
            ..ellipsoid()
        };
        assert!(EllipsoidCollider::validate_all(&[e, bad]).is_err());
    }
}
