//! The character's surfaces: the meshes the main pass draws rigidly with the head (the bust or
//! the project's own head, the eyeballs, the lids), each with texture coordinates, a per-vertex
//! curvature for the pre-integrated skin's look-up, and the shading model it takes.
//!
//! The head mesh of [`crate::scene::SceneGeometry::head`] stays what the hair collides with
//! and grows from; surfaces are what is seen.

use std::path::Path;

use glam::{Vec2, Vec3};

use crate::groom_transform::GroomTransform;
use crate::{GeomError, TriMesh};

/// Which shading model a surface takes (`hair_render::surface`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SurfaceKind {
    /// Skin: pre-integrated subsurface scattering and a two-lobe specular.
    Skin,
    /// An eyeball: its texture lit diffusely under a wet, sharp corneal highlight.
    Eye,
}

/// One surface mesh in the head frame (metres).
#[derive(Debug, Clone, PartialEq)]
pub struct SurfaceMesh {
    /// What it is, for messages and labels (a file name, or `"eyes"`).
    pub name: String,
    /// Its shading model.
    pub kind: SurfaceKind,
    /// Positions, normals and triangles.
    pub mesh: TriMesh,
    /// One texture coordinate per vertex (OBJ convention: v up, so image rows run top-down from
    /// v = 1); empty when the mesh has none (its textures are then not sampled).
    pub uvs: Vec<Vec2>,
    /// Per vertex, the surface's curvature `1 / r` (1/m) from [`vertex_curvature_per_m`].
    pub curvature_per_m: Vec<f32>,
}

impl SurfaceMesh {
    /// A surface of `mesh` with `uvs` (one per vertex, or none), its curvature computed; the
    /// error names `name`.
    pub fn new(name: &str, kind: SurfaceKind, mesh: TriMesh, uvs: Vec<Vec2>) -> Result<Self, GeomError> {
        mesh.validate(name)?;
        if !uvs.is_empty() && uvs.len() != mesh.positions.len() {
            return Err(GeomError::InvalidInput {
                what: format!(
                    "{name}: {} texture coordinates for {} vertices",
                    uvs.len(),
                    mesh.positions.len()
                ),
            });
        }
        if let Some((i, uv)) = uvs.iter().enumerate().find(|(_, uv)| !uv.is_finite()) {
            return Err(GeomError::InvalidInput {
                what: format!("{name}: texture coordinate {i} is {uv}"),
            });
        }
        let curvature_per_m = vertex_curvature_per_m(&mesh);
        Ok(Self {
            name: name.to_string(),
            kind,
            mesh,
            uvs,
            curvature_per_m,
        })
    }

    /// The OBJ at `path` (with its `vt` coordinates where every vertex has one) as a surface of
    /// `kind`, through `transform` into the head frame.
    pub fn load_obj(path: &Path, kind: SurfaceKind, transform: &GroomTransform) -> Result<Self, GeomError> {
        let (mesh, uvs) = crate::groom_transform::load_obj_transformed_with_uvs(path, transform)?;
        Self::new(&path.display().to_string(), kind, mesh, uvs)
    }

    /// Whether the surface has texture coordinates.
    pub fn has_uvs(&self) -> bool {
        !self.uvs.is_empty()
    }
}

/// Per vertex, the magnitude of the surface's curvature `1 / r` (1/m): the mean over the
/// vertex's edges of `|n_a - n_b| / |p_a - p_b|`, the change of the normal per length along
/// the edge (what Penner's pre-integrated skin reads from screen-space derivatives, here once at
/// load so it does not flicker with the pixels). A sphere of radius r gives about 1/r; a flat
/// region 0. Vertices on no edge of positive length get 0.
pub fn vertex_curvature_per_m(mesh: &TriMesh) -> Vec<f32> {
    let n = mesh.positions.len();
    let mut sum = vec![0.0f64; n];
    let mut count = vec![0u32; n];
    for tri in mesh.indices.chunks_exact(3) {
        for k in 0..3 {
            let (a, b) = (tri[k] as usize, tri[(k + 1) % 3] as usize);
            let length = f64::from(mesh.positions[a].distance(mesh.positions[b]));
            if length <= 0.0 {
                continue;
            }
            let turn = f64::from(mesh.normals[a].distance(mesh.normals[b]));
            for v in [a, b] {
                sum[v] += turn / length;
                count[v] += 1;
            }
        }
    }
    sum.iter()
        .zip(&count)
        .map(|(&s, &c)| if c > 0 { (s / f64::from(c)) as f32 } else { 0.0 })
        .collect()
}

/// A UV sphere of `radius_m` about `centre` with its pole along unit `axis` (the pupil of an
/// eyeball), `rings` x `segments` quads; v runs from 0 at the back pole to 1 at the front, u
/// around the axis. Wound outward.
pub fn uv_sphere(
    name: &str,
    kind: SurfaceKind,
    centre: Vec3,
    radius_m: f32,
    axis: Vec3,
    (rings, segments): (usize, usize),
) -> Result<SurfaceMesh, GeomError> {
    if rings < 2
        || segments < 3
        || radius_m.is_nan()
        || radius_m <= 0.0
        || !axis.is_finite()
        || axis.length() < 1e-6
    {
        return Err(GeomError::InvalidParams {
            what: format!("{name}: sphere of {rings} x {segments}, radius {radius_m} m, axis {axis}"),
        });
    }
    let w = axis.normalize();
    let (u_dir, v_dir) = w.any_orthonormal_pair();
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut uvs = Vec::new();
    for i in 0..=rings {
        // From the back pole (-axis) to the front pole (+axis).
        let polar = std::f32::consts::PI * (1.0 - i as f32 / rings as f32);
        for j in 0..=segments {
            let azimuth = std::f32::consts::TAU * j as f32 / segments as f32;
            let d = w * polar.cos() + (u_dir * azimuth.cos() + v_dir * azimuth.sin()) * polar.sin();
            positions.push(centre + d * radius_m);
            normals.push(d);
            uvs.push(Vec2::new(j as f32 / segments as f32, i as f32 / rings as f32));
        }
    }
    let row = segments as u32 + 1;
    let mut indices = Vec::new();
    for i in 0..rings as u32 {
        for j in 0..segments as u32 {
            let (a, b) = (i * row + j, i * row + j + 1);
            let (c, d) = (a + row, b + row);
            indices.extend([a, b, d, a, d, c]);
        }
    }
    let mut mesh = TriMesh {
        positions,
        normals,
        indices,
    };
    // Orient outward whatever handedness the frame (u, v, w) has.
    if mesh.signed_volume() < 0.0 {
        for t in mesh.indices.chunks_exact_mut(3) {
            t.swap(1, 2);
        }
    }
    SurfaceMesh::new(name, kind, mesh, uvs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_spheres_curvature_is_one_over_its_radius() {
        for r in [0.012f32, 0.08] {
            let s = uv_sphere("s", SurfaceKind::Eye, Vec3::ZERO, r, Vec3::Z, (48, 96)).unwrap();
            let interior: Vec<f32> = s.curvature_per_m[(96 + 1) * 4..(96 + 1) * 44].to_vec();
            let mean = interior.iter().sum::<f32>() / interior.len() as f32;
            assert!(
                (mean * r - 1.0).abs() < 0.03,
                "r {r}: mean curvature x r = {}",
                mean * r
            );
            assert!(s.mesh.signed_volume() > 0.0);
            let exact = 4.0 / 3.0 * std::f64::consts::PI * f64::from(r).powi(3);
            assert!((s.mesh.signed_volume() / exact - 1.0).abs() < 0.01);
        }
    }

    #[test]
    fn a_flat_grid_has_no_curvature() {
        let mesh = TriMesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(1.0, 1.0, 0.0)],
            normals: vec![Vec3::Z; 4],
            indices: vec![0, 1, 3, 0, 3, 2],
        };
        assert!(vertex_curvature_per_m(&mesh).iter().all(|&c| c == 0.0));
    }

    #[test]
    fn bad_texture_coordinates_are_refused_by_name() {
        let s = uv_sphere("eye", SurfaceKind::Eye, Vec3::ZERO, 0.01, Vec3::Z, (4, 6)).unwrap();
        let e = SurfaceMesh::new("eye.obj", SurfaceKind::Eye, s.mesh.clone(), vec![Vec2::ZERO; 3])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("eye.obj") && e.contains("3 texture coordinates"),
            "{e}"
        );
        let mut uvs = s.uvs.clone();
        uvs[2] = Vec2::new(f32::NAN, 0.0);
        let e = SurfaceMesh::new("eye.obj", SurfaceKind::Eye, s.mesh, uvs)
            .unwrap_err()
            .to_string();
        assert!(e.contains("texture coordinate 2"), "{e}");
    }
}
