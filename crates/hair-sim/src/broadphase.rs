//! The collision broadphase: a uniform grid over head space listing, per cell, the colliders
//! whose bounding sphere comes within the contact reach of the cell. A vertex looks up its cell
//! (in head space, where the colliders ride) and tests only that list, so the cost per vertex
//! follows the colliders near it, not the collider count (Sintel's 64 spheres, most of them
//! small contact spheres under the roots, are mostly far from any given vertex).
//!
//! The pruning is exact: every collider that `step.comp`'s quick reject would let through for a
//! point (centre within bounding radius + reach) is in that point's cell, with
//! [`GRID_PAD_M`] to spare for the f32 head-space transform; the colliders of a cell keep their
//! order, so the smooth union sums the same terms in the same order as the loop over all. The f64
//! reference (`kernel.rs`) loops over every collider; the GPU-vs-reference tests hold the two
//! together, and this module's test holds the lists to a brute-force search.

use glam::DVec3;

use crate::EllipsoidCollider;

/// Cells along the grid's longest side.
pub const GRID_CELLS_LONGEST: u32 = 48;
/// Slack added to every collider's reach when binning it (m): far above the f32 rounding of
/// head-sized coordinates (~1e-7 m), so a point's cell never lacks a collider it reaches.
pub const GRID_PAD_M: f64 = 1e-4;

/// The grid (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct ColliderGrid {
    lo_m: DVec3,
    cell_m: f64,
    dims: [u32; 3],
    /// Per cell (x fastest), its range in `indices`: start, count.
    cells: Vec<[u32; 2]>,
    indices: Vec<u32>,
}

impl ColliderGrid {
    /// Bins `colliders` (head space) for points within `reach_m` of their bounding spheres.
    pub fn new(colliders: &[EllipsoidCollider], reach_m: f64) -> Self {
        let spheres: Vec<(DVec3, f64)> = colliders
            .iter()
            .map(|c| (c.centre_head_m, c.radii_m.max_element() + reach_m + GRID_PAD_M))
            .collect();
        if spheres.is_empty() {
            return Self {
                lo_m: DVec3::ZERO,
                cell_m: 1.0,
                dims: [0; 3],
                cells: Vec::new(),
                indices: Vec::new(),
            };
        }
        let lo = spheres
            .iter()
            .map(|(c, r)| *c - DVec3::splat(*r))
            .fold(DVec3::INFINITY, DVec3::min);
        let hi = spheres
            .iter()
            .map(|(c, r)| *c + DVec3::splat(*r))
            .fold(DVec3::NEG_INFINITY, DVec3::max);
        let extent = hi - lo;
        let cell_m = (extent.max_element() / f64::from(GRID_CELLS_LONGEST)).max(1e-6);
        let dims = extent
            .to_array()
            .map(|e| ((e / cell_m).ceil() as u32).clamp(1, GRID_CELLS_LONGEST));
        let mut cells = Vec::with_capacity((dims[0] * dims[1] * dims[2]) as usize);
        let mut indices = Vec::new();
        for z in 0..dims[2] {
            for y in 0..dims[1] {
                for x in 0..dims[0] {
                    let box_lo = lo + DVec3::new(f64::from(x), f64::from(y), f64::from(z)) * cell_m;
                    let box_hi = box_lo + DVec3::splat(cell_m);
                    let start = indices.len() as u32;
                    for (k, (c, r)) in spheres.iter().enumerate() {
                        // Sphere-box overlap: the box point nearest the centre is within r.
                        if c.clamp(box_lo, box_hi).distance_squared(*c) <= r * r {
                            indices.push(k as u32);
                        }
                    }
                    cells.push([start, indices.len() as u32 - start]);
                }
            }
        }
        Self {
            lo_m: lo,
            cell_m,
            dims,
            cells,
            indices,
        }
    }

    /// The colliders (indices, increasing) a point at `x_head` (head space, m) may reach; none
    /// outside the grid.
    pub fn candidates(&self, x_head: DVec3) -> &[u32] {
        let f = (x_head - self.lo_m) / self.cell_m;
        let d = self.dims.map(f64::from);
        if !(f.x >= 0.0 && f.y >= 0.0 && f.z >= 0.0 && f.x < d[0] && f.y < d[1] && f.z < d[2]) {
            return &[];
        }
        let [x, y, z] = [f.x as u32, f.y as u32, f.z as u32];
        let [start, count] = self.cells[((z * self.dims[1] + y) * self.dims[0] + x) as usize];
        &self.indices[start as usize..(start + count) as usize]
    }

    /// Mean colliders listed per cell (what a vertex inside the grid tests at most, on average).
    pub fn mean_per_cell(&self) -> f64 {
        self.indices.len() as f64 / self.cells.len().max(1) as f64
    }

    /// The grid as `step.comp`'s binding 8 reads it (`ColliderGrid`): `vec4 lo_cell` (xyz
    /// lower corner, m; w cell size, m), `uvec4 dims` (xyz cells; w 0), then `uint data[]`:
    /// per cell its start and count (start counts from `data[0]`), then the indices.
    pub fn gpu_words(&self) -> Vec<u32> {
        let cell_words = 2 * self.cells.len() as u32;
        let mut w = vec![
            (self.lo_m.x as f32).to_bits(),
            (self.lo_m.y as f32).to_bits(),
            (self.lo_m.z as f32).to_bits(),
            (self.cell_m as f32).to_bits(),
            self.dims[0],
            self.dims[1],
            self.dims[2],
            0,
        ];
        for [start, count] in &self.cells {
            w.extend([start + cell_words, *count]);
        }
        w.extend(&self.indices);
        if w.len() == 8 {
            // No cells: one spare word keeps the descriptor range non-empty.
            w.push(0);
        }
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DQuat;

    fn colliders() -> Vec<EllipsoidCollider> {
        // A head-like crowd: a big skull sphere, an ellipsoid, and a ring of small spheres.
        let mut c = vec![
            EllipsoidCollider::sphere(DVec3::ZERO, 0.09),
            EllipsoidCollider {
                centre_head_m: DVec3::new(0.0, -0.1, 0.02),
                rotation_head: DQuat::from_rotation_z(0.3),
                radii_m: DVec3::new(0.05, 0.08, 0.04),
            },
        ];
        for k in 0..48 {
            let a = k as f64 * 0.13;
            c.push(EllipsoidCollider::sphere(
                DVec3::new(0.085 * a.cos(), 0.03 + 0.01 * (k % 5) as f64, 0.085 * a.sin()),
                0.01 + 0.001 * (k % 7) as f64,
            ));
        }
        c
    }

    #[test]
    fn a_points_cell_lists_every_collider_it_reaches_in_order() {
        let c = colliders();
        let reach = 0.024;
        let grid = ColliderGrid::new(&c, reach);
        let mut tested = 0;
        let mut listed = 0;
        for i in -20..=20 {
            for j in -20..=20 {
                for k in -8..=8 {
                    let p = DVec3::new(i as f64 * 0.0071, j as f64 * 0.0093, k as f64 * 0.017);
                    let near: Vec<u32> = c
                        .iter()
                        .enumerate()
                        .filter(|(_, c)| {
                            let r = c.radii_m.max_element() + reach;
                            p.distance_squared(c.centre_head_m) < r * r
                        })
                        .map(|(k, _)| k as u32)
                        .collect();
                    let got = grid.candidates(p);
                    assert!(got.windows(2).all(|w| w[0] < w[1]), "{p}: {got:?}");
                    assert!(
                        near.iter().all(|k| got.contains(k)),
                        "{p}: {near:?} not in {got:?}"
                    );
                    tested += 1;
                    listed += got.len();
                }
            }
        }
        // The point of it: a cell lists a small part of the 50 colliders.
        let mean = listed as f64 / tested as f64;
        println!(
            "{tested} points, {mean:.1} colliders listed per point of {}, {:.1} per cell",
            c.len(),
            grid.mean_per_cell()
        );
        assert!(mean < 0.3 * c.len() as f64, "{mean}");
        assert!(grid.candidates(DVec3::splat(10.0)).is_empty());
        assert!(ColliderGrid::new(&[], reach).candidates(DVec3::ZERO).is_empty());
    }

    #[test]
    fn the_gpu_words_hold_the_header_the_ranges_and_the_indices() {
        let c = colliders();
        let grid = ColliderGrid::new(&c, 0.024);
        let w = grid.gpu_words();
        let cells = (w[4] * w[5] * w[6]) as usize;
        assert_eq!(cells, grid.cells.len());
        assert_eq!(f32::from_bits(w[3]), grid.cell_m as f32);
        // The first cell's range points past the ranges into the indices.
        let data = &w[8..];
        for (cell, [start, count]) in grid.cells.iter().enumerate() {
            let (s, n) = (data[2 * cell] as usize, data[2 * cell + 1] as usize);
            assert_eq!(n, *count as usize);
            assert_eq!(
                &data[s..s + n],
                &grid.indices[*start as usize..(*start + *count) as usize]
            );
        }
        assert_eq!(ColliderGrid::new(&[], 0.01).gpu_words().len(), 9);
    }
}
