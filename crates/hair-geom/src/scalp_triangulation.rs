//! Triangulation of the guide roots over the scalp, and the assignment of render hairs to its
//! triangles.
//!
//! Roots are projected azimuthally (equidistant) about an axis through the head centre that points
//! up and back, then Delaunay-triangulated (delaunator). Triangles are dropped when any 3D edge is
//! longer than `max_edge_factor` x the median edge (the convex hull's bridges across the open
//! border), when they are slivers (min angle below `min_angle_rad`), or when their guides grow in
//! directions more than `max_spread_rad` apart (across the parting: interpolating there would
//! make hair stand up between the two sides).
//!
//! Render hairs go to triangles in proportion to 3D root-triangle area by the largest-remainder
//! rule (each triangle gets floor or ceil of its exact share); within a triangle the barycentric
//! weights are uniform (the square-root method), and each hair gets a uniform random tip offset in
//! a disc of radius `offset_radius_m` across the strand. The hairs are then put in
//! level-of-detail order ([`crate::lod_order::lod_order`]), so the first K of them, what a frame
//! draws when its strands are thinner than a pixel, cover the scalp as all of them do.

use glam::{Vec2, Vec3};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

use crate::mesh::positive_f64;
use crate::{GeomError, GuideHairs};

/// Parameters of [`triangulate_roots`].
#[derive(Clone, Debug, PartialEq)]
pub struct TriangulationParams {
    /// Projection centre (head frame, metres).
    pub centre: Vec3,
    /// Projection axis (unit): roots in this direction map to the 2D origin.
    pub axis: Vec3,
    /// Drop triangles with an edge longer than this many median edges.
    pub max_edge_factor: f32,
    /// Drop triangles whose smallest angle is below this, radians.
    pub min_angle_rad: f32,
    /// Drop triangles whose guides' root-to-tip directions differ by more than this, radians.
    pub max_spread_rad: f32,
}

impl Default for TriangulationParams {
    fn default() -> Self {
        Self {
            centre: Vec3::ZERO,
            axis: Vec3::new(0.0, 1.0, -0.45).normalize(),
            max_edge_factor: 2.5,
            min_angle_rad: 12f32.to_radians(),
            max_spread_rad: 100f32.to_radians(),
        }
    }
}

/// Triangles over the guide roots; each entry holds three guide indices, CCW seen from outside.
#[derive(Clone, Debug, PartialEq)]
pub struct ScalpTriangulation {
    /// Guide-index triples.
    pub triangles: Vec<[u32; 3]>,
}

fn root_dir(g: &GuideHairs, i: usize) -> Vec3 {
    let v = g.guide(i);
    (v[v.len() - 1] - v[0]).normalize_or(g.root_normals[i])
}

fn min_angle(a: Vec3, b: Vec3, c: Vec3) -> f32 {
    let ang = |p: Vec3, q: Vec3, r: Vec3| (q - p).angle_between(r - p);
    ang(a, b, c).min(ang(b, c, a)).min(ang(c, a, b))
}

/// Triangulates the guide roots (see the module docs).
pub fn triangulate_roots(
    g: &GuideHairs,
    params: &TriangulationParams,
) -> Result<ScalpTriangulation, GeomError> {
    if g.guide_count() < 3 {
        return Err(GeomError::InvalidInput {
            what: format!("triangulate: {} guides, need 3", g.guide_count()),
        });
    }
    let axis = params.axis.normalize_or(Vec3::Y);
    let e1 = axis.any_orthonormal_vector();
    let e2 = axis.cross(e1);
    let pts: Vec<delaunator::Point> = (0..g.guide_count())
        .map(|i| {
            let d = (g.root(i) - params.centre).normalize_or(axis);
            let theta = f64::from(d.dot(axis).clamp(-1.0, 1.0).acos());
            let phi = f64::from(d.dot(e2)).atan2(f64::from(d.dot(e1)));
            delaunator::Point {
                x: theta * phi.cos(),
                y: theta * phi.sin(),
            }
        })
        .collect();
    let del = delaunator::triangulate(&pts);
    let mut tris: Vec<[u32; 3]> = del
        .triangles
        .chunks_exact(3)
        .map(|t| [t[0] as u32, t[1] as u32, t[2] as u32])
        .collect();
    let mut edges: Vec<f32> = tris
        .iter()
        .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
        .map(|(a, b)| g.root(a as usize).distance(g.root(b as usize)))
        .collect();
    edges.sort_by(f32::total_cmp);
    let median = edges.get(edges.len() / 2).copied().unwrap_or(0.0);
    let cos_spread = params.max_spread_rad.cos();
    tris.retain(|t| {
        let [a, b, c] = t.map(|i| g.root(i as usize));
        let longest = a.distance(b).max(b.distance(c)).max(c.distance(a));
        let dirs = t.map(|i| root_dir(g, i as usize));
        longest <= params.max_edge_factor * median
            && min_angle(a, b, c) >= params.min_angle_rad
            && dirs[0].dot(dirs[1]) >= cos_spread
            && dirs[1].dot(dirs[2]) >= cos_spread
            && dirs[2].dot(dirs[0]) >= cos_spread
    });
    // Orient CCW seen from outside (along the mean root normal).
    for t in &mut tris {
        let [a, b, c] = t.map(|i| g.root(i as usize));
        let n: Vec3 = t.iter().map(|&i| g.root_normals[i as usize]).sum();
        if (b - a).cross(c - a).dot(n) < 0.0 {
            t.swap(1, 2);
        }
    }
    if tris.is_empty() {
        return Err(GeomError::InvalidInput {
            what: "triangulate: every triangle was dropped".into(),
        });
    }
    Ok(ScalpTriangulation { triangles: tris })
}

/// One render hair: which root triangle, its guides, weights and tip offset.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderHair {
    /// Index into [`ScalpTriangulation::triangles`].
    pub triangle: u32,
    /// The triangle's three guide indices.
    pub guides: [u32; 3],
    /// Barycentric weights (>= 0, sum 1).
    pub weights: [f32; 3],
    /// Offset across the strand at the tip, metres, in the (e1, e2) frame of
    /// [`crate::interpolate`]; scaled by s along the hair.
    pub offset_tip_m: Vec2,
}

/// All render hairs, in level-of-detail order ([`crate::lod_order::lod_order`]): every prefix
/// spreads over the root triangles in proportion to their areas.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderHairLayout {
    /// The hairs.
    pub hairs: Vec<RenderHair>,
}

/// Parameters of [`layout_render_hairs`].
#[derive(Clone, Debug, PartialEq)]
pub struct LayoutParams {
    /// Number of render hairs (the seed: 4,095).
    pub hair_count: usize,
    /// Radius of the disc of tip offsets, metres.
    pub offset_radius_m: f32,
    /// RNG seed.
    pub seed: u64,
}

impl Default for LayoutParams {
    fn default() -> Self {
        Self {
            hair_count: 4095,
            offset_radius_m: 0.006,
            seed: 0x6861_6972,
        }
    }
}

/// Area of a root triangle, m^2.
pub fn root_triangle_area(g: &GuideHairs, t: [u32; 3]) -> f64 {
    let [a, b, c] = t.map(|i| g.root(i as usize).as_dvec3());
    0.5 * (b - a).cross(c - a).length()
}

/// Assigns `params.hair_count` render hairs to the triangles (see the module docs).
pub fn layout_render_hairs(
    g: &GuideHairs,
    tri: &ScalpTriangulation,
    params: &LayoutParams,
) -> Result<RenderHairLayout, GeomError> {
    if tri
        .triangles
        .iter()
        .flatten()
        .any(|&i| i as usize >= g.guide_count())
    {
        return Err(GeomError::InvalidInput {
            what: "layout: triangle refers to a missing guide".into(),
        });
    }
    let areas: Vec<f64> = tri.triangles.iter().map(|&t| root_triangle_area(g, t)).collect();
    let total: f64 = areas.iter().sum();
    if !positive_f64(total) || params.offset_radius_m.is_nan() || params.offset_radius_m < 0.0 {
        return Err(GeomError::InvalidInput {
            what: format!(
                "layout: total root area {total}, offset radius {}",
                params.offset_radius_m
            ),
        });
    }
    let n = params.hair_count;
    let exact: Vec<f64> = areas.iter().map(|a| a / total * n as f64).collect();
    let mut counts: Vec<usize> = exact.iter().map(|e| e.floor() as usize).collect();
    let mut order: Vec<usize> = (0..exact.len()).collect();
    // Largest fractional part first; ties by index (stable sort) for determinism.
    order.sort_by(|&a, &b| (exact[b] - exact[b].floor()).total_cmp(&(exact[a] - exact[a].floor())));
    let missing = n - counts.iter().sum::<usize>();
    for &t in order.iter().take(missing) {
        counts[t] += 1;
    }
    let mut rng = Pcg64::seed_from_u64(params.seed);
    let mut hairs = Vec::with_capacity(n);
    for (t, &c) in counts.iter().enumerate() {
        for _ in 0..c {
            let (r1, r2) = (rng.gen::<f32>().sqrt(), rng.gen::<f32>());
            let w1 = r1 * (1.0 - r2);
            let w2 = r1 * r2;
            let weights = [(1.0 - w1 - w2).max(0.0), w1, w2];
            let (rr, ang) = (
                rng.gen::<f32>().sqrt() * params.offset_radius_m,
                rng.gen::<f32>() * std::f32::consts::TAU,
            );
            hairs.push(RenderHair {
                triangle: t as u32,
                guides: tri.triangles[t],
                weights,
                offset_tip_m: Vec2::new(rr * ang.cos(), rr * ang.sin()),
            });
        }
    }
    // Level-of-detail order: a frame that draws the first K hairs draws them all over the scalp.
    let hairs = crate::lod_order::lod_order(hairs, &counts, params.seed);
    Ok(RenderHairLayout { hairs })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::guides::{grow_guides, GroomParams};
    use crate::head_model::{generate_head, scalp_from_head};

    fn guides() -> GuideHairs {
        let scalp = scalp_from_head(&generate_head(48, 72).unwrap());
        grow_guides(&scalp, &GroomParams::default()).unwrap()
    }

    #[test]
    fn triangulation_and_layout_cover_the_scalp() {
        let g = guides();
        let tri = triangulate_roots(&g, &TriangulationParams::default()).unwrap();
        let used: std::collections::HashSet<u32> = tri.triangles.iter().flatten().copied().collect();
        let area: f64 = tri.triangles.iter().map(|&t| root_triangle_area(&g, t)).sum();
        println!(
            "{} root triangles over {} of {} guides, area {:.4} m^2",
            tri.triangles.len(),
            used.len(),
            g.guide_count(),
            area
        );
        // Planar-graph bound: a triangulation of n points has at most 2n - 5 triangles.
        assert!(tri.triangles.len() <= 2 * g.guide_count() - 5);
        assert!(tri.triangles.len() > g.guide_count());
        assert!(used.len() as f64 > 0.95 * g.guide_count() as f64);
        for t in &tri.triangles {
            let [a, b, c] = t.map(|i| g.root(i as usize));
            let n: Vec3 = t.iter().map(|&i| g.root_normals[i as usize]).sum();
            assert!((b - a).cross(c - a).dot(n) > 0.0, "not CCW from outside");
        }

        let p = LayoutParams::default();
        let lay = layout_render_hairs(&g, &tri, &p).unwrap();
        assert_eq!(lay.hairs.len(), 4095);
        let mut counts = vec![0usize; tri.triangles.len()];
        let mut worst_sum = 0.0f32;
        for h in &lay.hairs {
            assert!((h.triangle as usize) < tri.triangles.len());
            assert_eq!(h.guides, tri.triangles[h.triangle as usize]);
            assert!(h.weights.iter().all(|&w| w >= 0.0));
            worst_sum = worst_sum.max((h.weights.iter().sum::<f32>() - 1.0).abs());
            assert!(h.offset_tip_m.length() <= p.offset_radius_m * (1.0 + 1e-6));
            counts[h.triangle as usize] += 1;
        }
        // Proportionality: each triangle's count within 1 of its exact area share.
        let worst_dev = tri
            .triangles
            .iter()
            .zip(&counts)
            .map(|(&t, &c)| (c as f64 - root_triangle_area(&g, t) / area * 4095.0).abs())
            .fold(0.0, f64::max);
        let per = 4095.0 / tri.triangles.len() as f64;
        println!("hairs per triangle {per:.2} (max {}), max |count - share| {worst_dev:.3}, max |sum w - 1| {worst_sum:.1e}", counts.iter().max().unwrap());
        assert!(worst_dev < 1.0);
        assert!(worst_sum < 1e-6);
        // Uniform weights: the mean barycentric weight is 1/3 per corner.
        for k in 0..3 {
            let m = lay.hairs.iter().map(|h| h.weights[k]).sum::<f32>() / 4095.0;
            println!("mean weight {k}: {m:.4}");
            // 4095 samples of a Beta(1,2)-like weight (sd 0.236): 5 sigma is 0.018.
            assert!((m - 1.0 / 3.0).abs() < 0.02);
        }
        assert_eq!(lay, layout_render_hairs(&g, &tri, &p).unwrap());
        // Level-of-detail order: the first tenth holds a tenth of every triangle's hairs (within
        // 1.5), so it covers the scalp by area too.
        let mut first = vec![0usize; tri.triangles.len()];
        for h in &lay.hairs[..410] {
            first[h.triangle as usize] += 1;
        }
        let f = 410.0 / 4095.0;
        let worst = first
            .iter()
            .zip(&counts)
            .map(|(&a, &c)| (a as f64 - f * c as f64).abs())
            .fold(0.0, f64::max);
        let area_first: f64 = first
            .iter()
            .zip(&tri.triangles)
            .map(|(&a, &t)| a as f64 * root_triangle_area(&g, t))
            .sum::<f64>()
            / area;
        println!(
            "first 410 hairs: worst |count - share| {worst:.3}; area-weighted mean count {area_first:.4}"
        );
        assert!(worst <= 1.5);
    }

    #[test]
    fn parting_triangles_are_dropped() {
        let g = guides();
        let tri = triangulate_roots(&g, &TriangulationParams::default()).unwrap();
        let limit = TriangulationParams::default().max_spread_rad.cos();
        for t in &tri.triangles {
            let d = t.map(|i| root_dir(&g, i as usize));
            assert!(d[0].dot(d[1]) >= limit && d[1].dot(d[2]) >= limit);
        }
    }
}
