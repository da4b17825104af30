//! Rigid head transform and the sphere collider (the simple form of [`crate::EllipsoidCollider`]).

use glam::{DAffine3, DQuat, DVec3};

use crate::SimError;

/// World-from-head rigid transform: `world = rotation * head + translation_m`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadPose {
    /// Unit rotation quaternion (head space to world).
    pub rotation: DQuat,
    /// Position of the head-space origin in world space, metres.
    pub translation_m: DVec3,
}

impl Default for HeadPose {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl HeadPose {
    /// The head at the world origin, unrotated.
    pub const IDENTITY: HeadPose = HeadPose {
        rotation: DQuat::IDENTITY,
        translation_m: DVec3::ZERO,
    };

    /// A pose from a rotation (renormalised) and a translation in metres.
    pub fn new(rotation: DQuat, translation_m: DVec3) -> Self {
        Self {
            rotation,
            translation_m,
        }
    }

    /// Checks that the pose is finite with a non-degenerate rotation, and returns it with the
    /// rotation renormalised (so later maths may assume a unit quaternion).
    pub fn validated(self) -> Result<Self, SimError> {
        let len = self.rotation.length();
        if !self.rotation.is_finite() || !self.translation_m.is_finite() || len < 1e-9 {
            return Err(SimError::BadPose {
                rotation: self.rotation.to_array(),
                translation_m: self.translation_m.to_array(),
            });
        }
        Ok(Self {
            rotation: self.rotation / len,
            translation_m: self.translation_m,
        })
    }

    /// Head-space point to world space.
    pub fn transform_point(&self, head_point_m: DVec3) -> DVec3 {
        self.rotation * head_point_m + self.translation_m
    }

    /// Head-space direction to world space.
    pub fn transform_vector(&self, head_vector: DVec3) -> DVec3 {
        self.rotation * head_vector
    }

    /// The inverse transform (world to head).
    pub fn inverse(&self) -> HeadPose {
        let inv = self.rotation.conjugate();
        HeadPose {
            rotation: inv,
            translation_m: -(inv * self.translation_m),
        }
    }

    /// `self * other`: apply `other` first, then `self`.
    pub fn compose(&self, other: &HeadPose) -> HeadPose {
        HeadPose {
            rotation: (self.rotation * other.rotation).normalize(),
            translation_m: self.rotation * other.translation_m + self.translation_m,
        }
    }

    /// Pose a fraction `t` of the way from `a` to `b`: shortest-arc slerp of the rotation about the
    /// head origin, linear translation. `t = 0` gives `a` and `t = 1` gives `b` exactly.
    pub fn interpolate(a: &HeadPose, b: &HeadPose, t: f64) -> HeadPose {
        if t <= 0.0 {
            return *a;
        }
        if t >= 1.0 {
            return *b;
        }
        HeadPose {
            rotation: a.rotation.slerp(b.rotation, t).normalize(),
            translation_m: a.translation_m.lerp(b.translation_m, t),
        }
    }

    /// Rotation angle (radians, in [0, pi]) of `b * a^-1`, the rotation that takes `a` to `b`.
    pub fn angle_between_rad(a: &HeadPose, b: &HeadPose) -> f64 {
        let d = (b.rotation * a.rotation.conjugate()).normalize();
        2.0 * d.w.abs().min(1.0).acos()
    }

    /// The same transform as an affine matrix (for composing several rigid motions).
    pub fn to_affine(&self) -> DAffine3 {
        DAffine3::from_rotation_translation(self.rotation, self.translation_m)
    }
}

/// A sphere in head space, moving rigidly with the head: the simple form of
/// [`crate::EllipsoidCollider`] (every API that takes colliders accepts either).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Collider {
    /// Centre in head space, metres.
    pub centre_head_m: DVec3,
    /// Radius in metres (the contact surface is pushed out by `SimParams::collision_margin_m`).
    pub radius_m: f64,
}

impl Collider {
    /// Rejects non-finite centres and non-positive or non-finite radii.
    pub fn validate_all(colliders: &[Collider]) -> Result<(), SimError> {
        for (index, c) in colliders.iter().enumerate() {
            if !c.centre_head_m.is_finite() || !c.radius_m.is_finite() || c.radius_m <= 0.0 {
                return Err(SimError::BadCollider {
                    index,
                    centre_m: c.centre_head_m.to_array(),
                    radius_m: c.radius_m,
                    radii_m: [c.radius_m; 3],
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_and_compose_round_trip() {
        let p = HeadPose::new(
            DQuat::from_rotation_y(0.7) * DQuat::from_rotation_x(-0.3),
            DVec3::new(1.0, -2.0, 0.5),
        );
        let q = p.compose(&p.inverse());
        let x = DVec3::new(0.3, 0.1, -0.2);
        let err = (q.transform_point(x) - x).length();
        println!("compose(inverse) round-trip error {err:e} m");
        assert!(err < 1e-12);
    }

    #[test]
    fn interpolate_halfway_is_half_angle_and_half_translation() {
        let a = HeadPose::IDENTITY;
        let b = HeadPose::new(DQuat::from_rotation_y(1.0), DVec3::new(2.0, 0.0, 0.0));
        let m = HeadPose::interpolate(&a, &b, 0.5);
        let angle = HeadPose::angle_between_rad(&a, &m);
        println!("half-way angle {angle} rad (expected 0.5)");
        assert!((angle - 0.5).abs() < 1e-12);
        assert!((m.translation_m - DVec3::new(1.0, 0.0, 0.0)).length() < 1e-12);
    }

    #[test]
    fn bad_pose_and_collider_are_rejected() {
        let p = HeadPose::new(DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0), DVec3::ZERO);
        assert!(p.validated().is_err());
        let c = Collider {
            centre_head_m: DVec3::ZERO,
            radius_m: -1.0,
        };
        assert!(Collider::validate_all(&[c]).is_err());
    }
}
