//! Bringing assets made in other units and frames into the head frame (metres, +Y up, face
//! toward +Z): `p' = scale * R(R_up(p)) + offset_m`, where `R` turns by `rotation_deg` about the
//! head frame's X, then Y, then Z axis (`R = Rz Ry Rx`).
//!
//! `R_up` is the identity for Y-up assets and, for Z-up assets (Blender's and 3ds Max's
//! convention, front toward -Y), the rotation by -90 degrees about X, `(x, y, z) -> (x, z, -y)`:
//! it takes +Z to +Y and -Y (the front) to +Z, and being a rotation it keeps the winding and the
//! handedness. The same transform must be applied to a head and to its groom (they share the
//! asset's frame) unless the scene gives the groom a transform of its own (a groom made
//! for another pose of the same head, or placed on a head it was not made on).

use std::path::Path;
use std::str::FromStr;

use glam::{Quat, Vec3};

use crate::formats::{read_file_limited, MAX_GROOM_FILE_BYTES};
use crate::{GeomError, TriMesh};

/// Which axis of an asset points up.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum UpAxis {
    /// +Y up (OBJ's usual convention, TressFX exports).
    #[default]
    Y,
    /// +Z up (Blender's and 3ds Max's native frames).
    Z,
}

impl FromStr for UpAxis {
    type Err = GeomError;

    /// `"y"` / `"+y"` or `"z"` / `"+z"`, any case.
    fn from_str(s: &str) -> Result<Self, GeomError> {
        match s.trim().trim_start_matches('+').to_ascii_lowercase().as_str() {
            "y" => Ok(Self::Y),
            "z" => Ok(Self::Z),
            _ => Err(GeomError::InvalidParams {
                what: format!("up axis {s:?}: must be \"y\" or \"z\""),
            }),
        }
    }
}

/// Asset units and frame -> head frame (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GroomTransform {
    /// Metres per asset unit (> 0).
    pub scale: f32,
    /// The asset's up axis.
    pub up: UpAxis,
    /// Turns about the head frame's X, then Y, then Z axis after the up-axis change, degrees.
    pub rotation_deg: Vec3,
    /// Added after scaling and rotation, metres.
    pub offset_m: Vec3,
}

impl Default for GroomTransform {
    fn default() -> Self {
        Self {
            scale: 1.0,
            up: UpAxis::Y,
            rotation_deg: Vec3::ZERO,
            offset_m: Vec3::ZERO,
        }
    }
}

impl GroomTransform {
    /// Checks that the scale is finite and positive and the offset finite.
    pub fn validate(&self) -> Result<(), GeomError> {
        if !(self.scale.is_finite()
            && self.scale > 0.0
            && self.offset_m.is_finite()
            && self.rotation_deg.is_finite())
        {
            return Err(GeomError::InvalidParams {
                what: format!(
                    "groom transform: scale {} must be finite and > 0, offset {} and rotation {} deg finite",
                    self.scale, self.offset_m, self.rotation_deg
                ),
            });
        }
        Ok(())
    }

    /// `R`, the turn by `rotation_deg` (X, then Y, then Z).
    pub fn rotation(&self) -> Quat {
        let r = self.rotation_deg * (std::f32::consts::PI / 180.0);
        Quat::from_rotation_z(r.z) * Quat::from_rotation_y(r.y) * Quat::from_rotation_x(r.x)
    }

    fn up_axis(&self, d: Vec3) -> Vec3 {
        match self.up {
            UpAxis::Y => d,
            UpAxis::Z => Vec3::new(d.x, d.z, -d.y),
        }
    }

    /// `R(R_up(d))`: a direction or normal in the head frame (scaling does not turn directions).
    pub fn direction(&self, d: Vec3) -> Vec3 {
        self.rotation() * self.up_axis(d)
    }

    /// A point in the head frame.
    pub fn point(&self, p: Vec3) -> Vec3 {
        self.point_turned(self.rotation(), p)
    }

    /// [`Self::point`] with `R` computed once by the caller.
    fn point_turned(&self, r: Quat, p: Vec3) -> Vec3 {
        r * self.up_axis(p) * self.scale + self.offset_m
    }

    /// Transforms points in place; errors when a result is not finite (an overflowing scale),
    /// naming `what`.
    pub fn apply_points(&self, points: &mut [Vec3], what: &str) -> Result<(), GeomError> {
        self.validate()?;
        let r = self.rotation();
        for (i, p) in points.iter_mut().enumerate() {
            let q = self.point_turned(r, *p);
            if !q.is_finite() {
                return Err(GeomError::InvalidInput {
                    what: format!("{what}: point {i} {p} x scale {} is not finite", self.scale),
                });
            }
            *p = q;
        }
        Ok(())
    }

    /// Transforms a mesh's positions and normals in place.
    pub fn apply_mesh(&self, mesh: &mut TriMesh, what: &str) -> Result<(), GeomError> {
        self.apply_points(&mut mesh.positions, what)?;
        let r = self.rotation();
        for n in &mut mesh.normals {
            *n = r * self.up_axis(*n);
        }
        Ok(())
    }
}

/// A head mesh, then `transform`: a TressFX `.tfxmesh`
/// ([`crate::formats::tfxmesh::load_tfxmesh`]) by its extension, otherwise an OBJ
/// ([`load_obj_transformed`]).
pub fn load_head_mesh_transformed(path: &Path, transform: &GroomTransform) -> Result<TriMesh, GeomError> {
    let is_tfxmesh = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("tfxmesh"));
    if !is_tfxmesh {
        return load_obj_transformed(path, transform);
    }
    let mut mesh = crate::formats::tfxmesh::load_tfxmesh(path)?;
    transform.apply_mesh(&mut mesh, &path.display().to_string())?;
    Ok(mesh)
}

/// [`load_obj`](crate::load_obj) of a regular file of at most [`MAX_GROOM_FILE_BYTES`], then `transform`.
pub fn load_obj_transformed(path: &Path, transform: &GroomTransform) -> Result<TriMesh, GeomError> {
    load_obj_transformed_with_uvs(path, transform).map(|(mesh, _)| mesh)
}

/// [`load_obj_transformed`] with the texture coordinates ([`crate::obj::load_obj_with_uvs`]).
pub fn load_obj_transformed_with_uvs(
    path: &Path,
    transform: &GroomTransform,
) -> Result<(TriMesh, Vec<glam::Vec2>), GeomError> {
    // Size and kind first: load_obj reads the whole text, which must be bounded.
    let meta = std::fs::metadata(path).map_err(|source| GeomError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    if !meta.is_file() || meta.len() > MAX_GROOM_FILE_BYTES {
        // Reuse the limited reader for its error message.
        read_file_limited(path, MAX_GROOM_FILE_BYTES)?;
    }
    let (mut mesh, uvs) = crate::obj::load_obj_with_uvs(path)?;
    transform.apply_mesh(&mut mesh, &path.display().to_string())?;
    Ok((mesh, uvs))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn z_up_maps_up_to_y_and_front_to_z() {
        let t = GroomTransform {
            scale: 0.01,
            up: UpAxis::Z,
            offset_m: Vec3::new(0.0, -0.3, 0.0),
            ..Default::default()
        };
        assert_eq!(t.direction(Vec3::Z), Vec3::Y);
        assert_eq!(t.direction(Vec3::NEG_Y), Vec3::Z);
        // A rotation: keeps cross products (winding).
        let (a, b) = (Vec3::new(1.0, 2.0, 3.0), Vec3::new(-2.0, 0.5, 1.0));
        assert!(t
            .direction(a)
            .cross(t.direction(b))
            .abs_diff_eq(t.direction(a.cross(b)), 1e-6));
        // 30 units up in Z: 0.3 m up, minus the offset.
        assert!(t.point(Vec3::new(0.0, 0.0, 30.0)).abs_diff_eq(Vec3::ZERO, 1e-7));
        assert_eq!("+Z".parse::<UpAxis>().unwrap(), UpAxis::Z);
        assert!("x".parse::<UpAxis>().is_err());
    }

    #[test]
    fn rotation_turns_about_x_then_y_then_z_after_the_up_axis() {
        let t = GroomTransform {
            rotation_deg: Vec3::new(90.0, 0.0, 90.0),
            scale: 2.0,
            offset_m: Vec3::new(0.0, 0.0, 1.0),
            ..Default::default()
        };
        // +Y turns to +Z about X, then stays +Z about Z; the point scales and shifts.
        assert!(t.direction(Vec3::Y).abs_diff_eq(Vec3::Z, 1e-6));
        // +X stays about X, then turns to +Y about Z.
        assert!(t.direction(Vec3::X).abs_diff_eq(Vec3::Y, 1e-6));
        assert!(t.point(Vec3::X).abs_diff_eq(Vec3::new(0.0, 2.0, 1.0), 1e-6));
        // A Z-up asset: the up change comes first, then the turn.
        let z = GroomTransform {
            up: UpAxis::Z,
            rotation_deg: Vec3::new(0.0, 90.0, 0.0),
            ..Default::default()
        };
        // Front (-Y) -> +Z by the up change, then +Z -> +X about Y.
        assert!(z.direction(Vec3::NEG_Y).abs_diff_eq(Vec3::X, 1e-6));
        let mut pts = [Vec3::ONE];
        let nan = GroomTransform {
            rotation_deg: Vec3::new(f32::NAN, 0.0, 0.0),
            ..Default::default()
        };
        assert!(nan.apply_points(&mut pts, "turned").is_err());
    }

    #[test]
    fn bad_scales_and_overflow_are_errors() {
        for scale in [0.0, -1.0, f32::NAN, f32::INFINITY] {
            let t = GroomTransform {
                scale,
                ..Default::default()
            };
            assert!(t.apply_points(&mut [Vec3::ONE], "pts").is_err());
        }
        let t = GroomTransform {
            scale: 1e30,
            ..Default::default()
        };
        let e = t.apply_points(&mut [Vec3::splat(1e20)], "big").unwrap_err();
        println!("{e}");
        assert!(e.to_string().contains("big: point 0"));
    }
}
