//! Shared by `sim_head.rs` and `sim_gpu.rs`: the project's own head (assets/head.obj) with its
//! default groom and the collision ellipsoids fitted to it, as the simulation sees them, and an
//! exact signed distance to the head mesh for measuring penetration.

#![allow(dead_code)]

use std::sync::OnceLock;

use glam::Vec3;
use hair_geom::collider::{default_ellipsoid_weight, fit_collision_ellipsoids, EllipsoidFitParams};
use hair_geom::mesh::closest_point_on_triangle;
use hair_geom::scene::{default_assets_dir, default_scene_geometry, SceneGeometry, SceneParams};
use hair_geom::TriMesh;
use hair_sim::{EllipsoidCollider, StrandSet};

/// The default scene's head, guides and fitted colliders.
pub struct Head {
    /// Head and scalp meshes, guides.
    pub geometry: SceneGeometry,
    /// The ellipsoids fitted to the head mesh, the simulation's colliders.
    pub colliders: Vec<EllipsoidCollider>,
    /// The guides as simulation rest data.
    pub strands: StrandSet,
    /// Signed distance to the head mesh.
    pub sdf: MeshSdf,
}

/// Built once per test binary (the fit takes a few seconds in a debug build).
pub fn head() -> &'static Head {
    static HEAD: OnceLock<Head> = OnceLock::new();
    HEAD.get_or_init(|| {
        let geometry = default_scene_geometry(&default_assets_dir(), &SceneParams::default()).unwrap();
        let colliders = fit_collision_ellipsoids(
            &geometry.head,
            &geometry.colliders,
            &EllipsoidFitParams::default(),
            default_ellipsoid_weight,
        )
        .unwrap();
        let positions: Vec<[f32; 3]> = geometry.guides.positions.iter().map(|p| p.to_array()).collect();
        let strands = StrandSet::from_positions_f32(&positions, geometry.guides.vertices_per_guide).unwrap();
        let sdf = MeshSdf::new(&geometry.head, 0.006);
        Head {
            colliders,
            geometry,
            strands,
            sdf,
        }
    })
}

/// Signed distance to a closed mesh (negative inside), exact within `reach_m` of the surface.
///
/// A uniform grid of `reach_m` cells lists, per cell, every triangle whose bounding box grown by
/// `reach_m` meets the cell, so a point's list holds every triangle within `reach_m` of it: the
/// nearest of those is the brute-force nearest whenever that is within reach. The sign is that
/// of `(p - c) . n` with `c` the closest point and `n` the vertex normals interpolated there.
/// Cells with an empty list lie farther than `reach_m` from the surface, wholly inside or outside:
/// a flood fill from the grid's boundary through empty cells marks the outside ones (two
/// face-adjacent empty cells cannot have the surface between them). Points farther than
/// `reach_m` get `+-reach_m` (a bound, not the distance).
pub struct MeshSdf {
    mesh: TriMesh,
    lo: Vec3,
    reach_m: f32,
    dims: [usize; 3],
    cells: Vec<Vec<u32>>,
    outside: Vec<bool>,
}

impl MeshSdf {
    /// Builds the grid over `mesh` (padded by two cells).
    pub fn new(mesh: &TriMesh, reach_m: f32) -> Self {
        let (lo, hi) = mesh.bounds().unwrap();
        let lo = lo - Vec3::splat(2.0 * reach_m);
        let hi = hi + Vec3::splat(2.0 * reach_m);
        let n = ((hi - lo) / reach_m).ceil();
        let dims = [n.x as usize, n.y as usize, n.z as usize];
        let mut cells = vec![Vec::new(); dims[0] * dims[1] * dims[2]];
        let cell_of = |p: Vec3| {
            let c = ((p - lo) / reach_m).floor();
            [
                (c.x.max(0.0) as usize).min(dims[0] - 1),
                (c.y.max(0.0) as usize).min(dims[1] - 1),
                (c.z.max(0.0) as usize).min(dims[2] - 1),
            ]
        };
        for t in 0..mesh.triangle_count() {
            let [a, b, c] = mesh.triangle(t);
            let a0 = cell_of(a.min(b).min(c) - Vec3::splat(reach_m));
            let a1 = cell_of(a.max(b).max(c) + Vec3::splat(reach_m));
            for i in a0[0]..=a1[0] {
                for j in a0[1]..=a1[1] {
                    for k in a0[2]..=a1[2] {
                        cells[(i * dims[1] + j) * dims[2] + k].push(t as u32);
                    }
                }
            }
        }
        let mut outside = vec![false; cells.len()];
        let mut stack = vec![0usize];
        outside[0] = true;
        assert!(cells[0].is_empty());
        while let Some(id) = stack.pop() {
            let (i, j, k) = (id / (dims[1] * dims[2]), (id / dims[2]) % dims[1], id % dims[2]);
            let mut visit = |i: usize, j: usize, k: usize| {
                let n = (i * dims[1] + j) * dims[2] + k;
                if !outside[n] && cells[n].is_empty() {
                    outside[n] = true;
                    stack.push(n);
                }
            };
            if i > 0 {
                visit(i - 1, j, k);
            }
            if i + 1 < dims[0] {
                visit(i + 1, j, k);
            }
            if j > 0 {
                visit(i, j - 1, k);
            }
            if j + 1 < dims[1] {
                visit(i, j + 1, k);
            }
            if k > 0 {
                visit(i, j, k - 1);
            }
            if k + 1 < dims[2] {
                visit(i, j, k + 1);
            }
        }
        Self {
            mesh: mesh.clone(),
            lo,
            reach_m,
            dims,
            cells,
            outside,
        }
    }

    /// Signed distance of `p` (head frame, m): exact within `reach_m`, else `+-reach_m`.
    pub fn signed_distance_m(&self, p: Vec3) -> f32 {
        let c = ((p - self.lo) / self.reach_m).floor();
        if c.min_element() < 0.0
            || c.x as usize >= self.dims[0]
            || c.y as usize >= self.dims[1]
            || c.z as usize >= self.dims[2]
        {
            return self.reach_m;
        }
        let id = (c.x as usize * self.dims[1] + c.y as usize) * self.dims[2] + c.z as usize;
        let list = &self.cells[id];
        if list.is_empty() {
            return if self.outside[id] {
                self.reach_m
            } else {
                -self.reach_m
            };
        }
        let mut best = (f32::INFINITY, 0usize, Vec3::ZERO);
        for &t in list {
            let [a, b, c] = self.mesh.triangle(t as usize);
            let q = closest_point_on_triangle(p, a, b, c);
            let d = q.distance(p);
            if d < best.0 {
                best = (d, t as usize, q);
            }
        }
        let (d, t, q) = best;
        let idx = &self.mesh.indices[3 * t..3 * t + 3];
        let [a, b, c] = self.mesh.triangle(t);
        // Barycentric weights of q for the normal interpolation.
        let area = (b - a).cross(c - a);
        let w = |x: Vec3, y: Vec3| (y - x).cross(q - x).dot(area) / area.length_squared().max(1e-30);
        let (wa, wb, wc) = (w(b, c), w(c, a), w(a, b));
        let n = self.mesh.normals[idx[0] as usize] * wa
            + self.mesh.normals[idx[1] as usize] * wb
            + self.mesh.normals[idx[2] as usize] * wc;
        let n = if n.length_squared() > 1e-12 { n } else { area };
        let d = d.min(self.reach_m);
        if (p - q).dot(n) < 0.0 {
            -d
        } else {
            d
        }
    }
}

/// Whether `p` (head frame) lies in front of the face: ahead of the cheeks (z > 0.03 m), within
/// the face's width (|x| < 0.055 m), from the chin (y -0.11 m) up to the top of the brow ridge
/// (y 0.045 m; the hairline at the temples is at 0.058 m). The default head's face; see
/// hair-geom's head_model.
pub fn in_front_of_face(p: Vec3) -> bool {
    p.z > 0.03 && p.x.abs() < 0.055 && (-0.11..0.045).contains(&p.y)
}
