//! Guide ("control") hairs grown from the scalp.
//!
//! Roots: blue-noise points on the scalp with exactly the requested count, by weighted sample
//! elimination (Yuksel 2015) from `candidate_factor x count` area-uniform candidates.
//!
//! Shape: a combing walk that lays the hair along the skull. Every segment heads for the comb
//! direction (a parting on top, hair combed to either side and back; the sideways part fades out
//! toward the back of the head so the hair there falls straight, without a split) in the tangent
//! plane of the scalp under its start point, blended toward straight down by
//! `droop * s^bend_exponent` (`s` from 0 after the root to 1 at the tip). While that direction
//! presses into the scalp (it does wherever the scalp faces up: the top, the sides and the back
//! above the occiput), the segment's end is laid onto the scalp at `scalp_clearance_m` (the
//! first vertex at `root_lift_m`), so the hair follows the skull's curvature instead of leaving
//! along its tangent; where it points away (below the skull's widest line) the hair falls freely,
//! kept at least the clearance above the scalp. Forehead hair thus goes to the side and back over
//! the temple, behind the face. Heights are signed distances to the tangent plane of the nearest
//! scalp vertex, where the point lies over the scalp; `collider_clearance_m` keeps every vertex
//! outside the optional collision spheres as well; segment lengths are exact.

use glam::Vec3;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

use crate::mesh::{positive, positive_f64};
use crate::point_search::{PointSearch, PointVisitor};
use crate::{GeomError, TriMesh};
use hair_sim::Collider;

/// Parameters of [`grow_guides`].
#[derive(Clone, Debug, PartialEq)]
pub struct GroomParams {
    /// Number of guides (the seed: 762).
    pub guide_count: usize,
    /// Vertices per guide, root included (the seed: 7; at least 2).
    pub vertices_per_guide: usize,
    /// Mean guide length, metres (shoulder length by default).
    pub length_m: f32,
    /// Relative length jitter: each length is `length_m * (1 + length_jitter * u)`, u in [-1, 1].
    pub length_jitter: f32,
    /// RNG seed of root sampling and length jitter.
    pub seed: u64,
    /// Blend of the tip segment's direction from the comb direction (0) to straight down (1).
    pub droop: f32,
    /// Exponent of the droop profile `droop * s^bend_exponent` along the hair (> 0; larger keeps
    /// the hair on the comb direction longer before it falls).
    pub bend_exponent: f32,
    /// Height of the first vertex after the root above the scalp, metres (root lift: volume).
    pub root_lift_m: f32,
    /// Clearance kept above the scalp by non-root vertices, metres.
    pub scalp_clearance_m: f32,
    /// X of the parting line on top of the head, metres (0 = centre parting).
    pub parting_x_m: f32,
    /// How strongly hair is combed back (-Z) relative to sideways away from the parting.
    pub comb_back: f32,
    /// Root candidates per final root for sample elimination (>= 2; Yuksel uses 5).
    pub candidate_factor: usize,
    /// Clearance kept above collision spheres by non-root vertices, metres.
    pub collider_clearance_m: f32,
}

impl Default for GroomParams {
    fn default() -> Self {
        Self {
            guide_count: 762,
            vertices_per_guide: 7,
            length_m: 0.35,
            length_jitter: 0.12,
            seed: 0x6e61_6c75,
            droop: 0.85,
            bend_exponent: 1.5,
            root_lift_m: 0.012,
            scalp_clearance_m: 0.007,
            parting_x_m: 0.015,
            comb_back: 1.2,
            candidate_factor: 6,
            collider_clearance_m: 0.004,
        }
    }
}

/// Guide hairs, guide-major: vertex `v` of guide `g` is `positions[g * vertices_per_guide + v]`.
#[derive(Clone, Debug, PartialEq)]
pub struct GuideHairs {
    /// Vertices per guide, root included.
    pub vertices_per_guide: usize,
    /// Vertex positions, metres, head frame.
    pub positions: Vec<Vec3>,
    /// Unit scalp normal at each root.
    pub root_normals: Vec<Vec3>,
}

impl GuideHairs {
    /// Number of guides.
    pub fn guide_count(&self) -> usize {
        self.root_normals.len()
    }

    /// The vertices of guide `g`.
    pub fn guide(&self, g: usize) -> &[Vec3] {
        &self.positions[g * self.vertices_per_guide..(g + 1) * self.vertices_per_guide]
    }

    /// Root position of guide `g`.
    pub fn root(&self, g: usize) -> Vec3 {
        self.positions[g * self.vertices_per_guide]
    }
}

/// A point on the scalp with its interpolated unit normal.
#[derive(Clone, Copy, Debug)]
struct SurfacePoint {
    position: Vec3,
    normal: Vec3,
}

fn sample_candidates(scalp: &TriMesh, count: usize, rng: &mut Pcg64) -> Vec<SurfacePoint> {
    let mut cdf = Vec::with_capacity(scalp.triangle_count());
    let mut total = 0.0f64;
    for t in 0..scalp.triangle_count() {
        total += f64::from(scalp.triangle_area(t));
        cdf.push(total);
    }
    (0..count)
        .map(|_| {
            let x = rng.gen::<f64>() * total;
            let t = cdf.partition_point(|&c| c < x).min(cdf.len() - 1);
            let (r1, r2) = (rng.gen::<f32>().sqrt(), rng.gen::<f32>());
            let w = [1.0 - r1, r1 * (1.0 - r2), r1 * r2];
            let idx = &scalp.indices[3 * t..3 * t + 3];
            let mut p = Vec3::ZERO;
            let mut n = Vec3::ZERO;
            for k in 0..3 {
                p += scalp.positions[idx[k] as usize] * w[k];
                n += scalp.normals[idx[k] as usize] * w[k];
            }
            let face = scalp.triangle(t);
            let face_n = (face[1] - face[0]).cross(face[2] - face[0]);
            SurfacePoint {
                position: p,
                normal: n.try_normalize().unwrap_or(face_n.normalize_or(Vec3::Y)),
            }
        })
        .collect()
}

/// Weighted sample elimination (Yuksel 2015, 2D weights, alpha = 8) of `pts` down to `keep`.
fn eliminate(pts: &[SurfacePoint], keep: usize, area_m2: f64) -> Vec<SurfacePoint> {
    use std::collections::{BinaryHeap, HashMap};
    let n = pts.len();
    // Maximum Poisson radius of `keep` points on the area (hexagonal packing), 2D formula.
    let r_max = (area_m2 / (2.0 * 3f64.sqrt() * keep as f64)).sqrt() as f32;
    let reach = 2.0 * r_max;
    let cell = |p: Vec3| (p / reach).floor().as_ivec3();
    let mut grid: HashMap<glam::IVec3, Vec<u32>> = HashMap::new();
    for (i, p) in pts.iter().enumerate() {
        grid.entry(cell(p.position)).or_default().push(i as u32);
    }
    let neighbours = |i: usize| -> Vec<(u32, f32)> {
        let c = cell(pts[i].position);
        let mut out = Vec::new();
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(list) = grid.get(&(c + glam::IVec3::new(dx, dy, dz))) {
                        for &j in list {
                            let d = pts[i].position.distance(pts[j as usize].position);
                            if j as usize != i && d < reach {
                                out.push((j, (1.0 - d / reach).powi(8)));
                            }
                        }
                    }
                }
            }
        }
        out
    };
    let nbrs: Vec<Vec<(u32, f32)>> = (0..n).map(neighbours).collect();
    let mut weight: Vec<f32> = nbrs.iter().map(|l| l.iter().map(|x| x.1).sum()).collect();
    let mut alive = vec![true; n];
    // Max-heap on (weight bits, index): positive f32 bits order like the floats; ties go to the
    // larger index, deterministically. Stale entries are skipped lazily.
    let mut heap: BinaryHeap<(u32, u32)> = (0..n).map(|i| (weight[i].to_bits(), i as u32)).collect();
    let mut remaining = n;
    while remaining > keep {
        let Some((w, i)) = heap.pop() else { break };
        let i = i as usize;
        if !alive[i] || w != weight[i].to_bits() {
            continue;
        }
        alive[i] = false;
        remaining -= 1;
        for &(j, wj) in &nbrs[i] {
            let j = j as usize;
            if alive[j] {
                weight[j] = (weight[j] - wj).max(0.0);
                heap.push((weight[j].to_bits(), j as u32));
            }
        }
    }
    pts.iter()
        .zip(&alive)
        .filter(|(_, a)| **a)
        .map(|(p, _)| *p)
        .collect()
}

/// Combing direction of a hair rooted at `root`, in the tangent plane of `normal`: away from the
/// parting and back. The sideways part is full in front of the ears (root z > 0.02 m) and fades
/// to none at the back of the head (z < -0.06 m), so the back falls without a parting; where the
/// scalp faces backward the flow turns downward (`-2 min(n.z, 0)` of extra -Y), so hair combed
/// back over the crown goes down the back of the head rather than up its tangent plane.
pub fn comb_direction(root: Vec3, normal: Vec3, params: &GroomParams) -> Vec3 {
    let side = if root.x >= params.parting_x_m { 1.0 } else { -1.0 };
    let fade = ((root.z + 0.06) / 0.08).clamp(0.0, 1.0);
    let down = 0.5 + 2.0 * (-normal.z).max(0.0);
    let c = Vec3::new(0.6 * side * fade, -down, -params.comb_back);
    let t = c - normal * c.dot(normal);
    t.try_normalize()
        .unwrap_or_else(|| normal.any_orthonormal_vector())
}

/// The scalp's vertices and normals with a R*-tree, for the clearance test.
struct ScalpSurface<'a> {
    scalp: &'a TriMesh,
    tree: PointSearch,
    /// Largest distance from a point's foot on the nearest vertex's tangent plane to that vertex
    /// for the plane to stand for the scalp there (about two vertex spacings), metres.
    reach_m: f32,
}

impl<'a> ScalpSurface<'a> {
    fn new(scalp: &'a TriMesh) -> Self {
        // Mean edge length of the scalp triangles.
        let edges: f32 = (0..scalp.triangle_count())
            .map(|t| {
                let [a, b, c] = scalp.triangle(t);
                a.distance(b) + b.distance(c) + c.distance(a)
            })
            .sum();
        let mean_edge = edges / (3 * scalp.triangle_count().max(1)) as f32;
        Self {
            scalp,
            tree: PointSearch::new(&scalp.positions),
            reach_m: 2.0 * mean_edge,
        }
    }

    /// Signed height of `q` above the nearest scalp vertex's tangent plane and that vertex's
    /// normal, or `None` where `q` does not lie over the scalp (its foot on the plane is farther
    /// than `reach_m` from the vertex: beyond the hairline).
    fn height(&self, q: Vec3) -> Option<(f32, Vec3)> {
        struct Nearest<'a> {
            positions: &'a [Vec3],
            q: Vec3,
            d2: f32,
            index: u32,
        }
        impl PointVisitor for Nearest<'_> {
            fn radius(&self) -> f32 {
                self.d2.sqrt()
            }
            fn visit(&mut self, i: u32) {
                let d2 = self.positions[i as usize].distance_squared(self.q);
                if d2 < self.d2 {
                    (self.d2, self.index) = (d2, i);
                }
            }
        }
        let mut n = Nearest {
            positions: &self.scalp.positions,
            q,
            d2: f32::INFINITY,
            index: u32::MAX,
        };
        self.tree.search(q, &mut n);
        if n.index == u32::MAX {
            return None;
        }
        let v = self.scalp.positions[n.index as usize];
        let normal = self.scalp.normals[n.index as usize];
        let h = (q - v).dot(normal);
        let foot = q - normal * h;
        (foot.distance(v) <= self.reach_m).then_some((h, normal))
    }
}

/// Direction of a segment: the comb direction of a hair rooted at `root` in the tangent plane of
/// `normal` (the scalp's normal under the segment's start, or the last one seen beyond the
/// hairline), blended toward straight down by `w`.
fn walk_direction(root: Vec3, normal: Vec3, params: &GroomParams, w: f32) -> Vec3 {
    // The side of the parting is the root's, so a hair never turns back across it.
    let comb = comb_direction(root, normal, params);
    comb.lerp(-Vec3::Y, w.clamp(0.0, 1.0)).normalize_or(comb)
}

/// Where the end `q` of a segment of length `seg_len` from `p` goes: laid onto the scalp at
/// height `lay_m` when `pressing` (see the module docs), else kept at least `scalp_clearance_m`
/// above it (where it lies over the scalp); in both cases at least `collider_clearance_m` outside
/// every sphere. The segment turns about `p`; its length is kept.
#[allow(clippy::too_many_arguments)]
fn place_end(
    p: Vec3,
    mut q: Vec3,
    seg_len: f32,
    surface: &ScalpSurface<'_>,
    colliders: &[Collider],
    params: &GroomParams,
    pressing: bool,
    lay_m: f32,
    fallback: Vec3,
) -> Vec3 {
    for _ in 0..32 {
        let mut push = Vec3::ZERO;
        if let Some((h, n)) = surface.height(q) {
            let want = if pressing {
                lay_m
            } else {
                h.max(params.scalp_clearance_m)
            };
            if (h - want).abs() > 1e-5 {
                push = n * (want - h);
            }
        }
        if push == Vec3::ZERO {
            let reaches = |s: &&Collider| {
                let r = s.radius_m as f32 + params.collider_clearance_m;
                q.distance_squared(s.centre_head_m.as_vec3()) < r * r
            };
            if let Some(s) = colliders.iter().find(reaches) {
                let (centre, radius_m) = (s.centre_head_m.as_vec3(), s.radius_m as f32);
                let out = (q - centre).normalize_or(fallback);
                // Aim a little beyond the clearance so the turn about p converges.
                push = centre + out * (radius_m + params.collider_clearance_m + 1e-4) - q;
            }
        }
        if push == Vec3::ZERO {
            break;
        }
        q = p + (q + push - p).normalize_or(fallback) * seg_len;
    }
    q
}

/// Grows guides on `scalp` without collision (see [`grow_guides_with_colliders`]).
pub fn grow_guides(scalp: &TriMesh, params: &GroomParams) -> Result<GuideHairs, GeomError> {
    grow_guides_with_colliders(scalp, params, &[])
}

/// Grows `params.guide_count` guides on `scalp`; non-root vertices are kept at least
/// `collider_clearance_m` outside `colliders`, segment lengths preserved.
pub fn grow_guides_with_colliders(
    scalp: &TriMesh,
    params: &GroomParams,
    colliders: &[Collider],
) -> Result<GuideHairs, GeomError> {
    scalp.validate("scalp")?;
    let bad = |what: String| Err(GeomError::InvalidParams { what });
    if params.guide_count == 0 {
        return bad("guide_count must be > 0".into());
    }
    if params.vertices_per_guide < 2 {
        return bad(format!("vertices_per_guide {} < 2", params.vertices_per_guide));
    }
    if !positive(params.length_m) || !(0.0..1.0).contains(&params.length_jitter) {
        return bad(format!(
            "length_m {} must be > 0 and length_jitter {} in [0, 1)",
            params.length_m, params.length_jitter
        ));
    }
    if params.candidate_factor < 2 || !positive(params.bend_exponent) {
        return bad(format!(
            "candidate_factor {} must be >= 2 and bend_exponent {} > 0",
            params.candidate_factor, params.bend_exponent
        ));
    }
    let area = f64::from(scalp.area());
    if !positive_f64(area) {
        return Err(GeomError::EmptyMesh {
            what: "scalp (zero area)".into(),
        });
    }
    let mut rng = Pcg64::seed_from_u64(params.seed);
    let candidates = sample_candidates(scalp, params.guide_count * params.candidate_factor, &mut rng);
    let roots = eliminate(&candidates, params.guide_count, area);
    if roots.len() != params.guide_count {
        return Err(GeomError::InvalidInput {
            what: format!("sampled {} roots, wanted {}", roots.len(), params.guide_count),
        });
    }
    let segs = params.vertices_per_guide - 1;
    let surface = ScalpSurface::new(scalp);
    let mut positions = Vec::with_capacity(params.guide_count * params.vertices_per_guide);
    let mut root_normals = Vec::with_capacity(params.guide_count);
    for root in &roots {
        let len = params.length_m * (1.0 + params.length_jitter * rng.gen_range(-1.0f32..=1.0));
        let seg_len = len / segs as f32;
        let mut p = root.position;
        positions.push(p);
        // The surface normal the walk follows: the scalp's where the point lies over it, else
        // the last one seen (beyond the hairline the hair no longer follows a surface).
        let mut normal = root.normal;
        for k in 0..segs {
            if let Some((_, n)) = surface.height(p) {
                normal = n;
            }
            let s = k as f32 / (segs - 1).max(1) as f32;
            let d = walk_direction(
                root.position,
                normal,
                params,
                params.droop * s.powf(params.bend_exponent),
            );
            let pressing = d.dot(normal) <= 0.0;
            let lay = if k == 0 {
                params.root_lift_m.max(params.scalp_clearance_m)
            } else {
                params.scalp_clearance_m
            };
            let q = place_end(
                p,
                p + d * seg_len,
                seg_len,
                &surface,
                colliders,
                params,
                pressing,
                lay,
                root.normal,
            );
            positions.push(q);
            p = q;
        }
        root_normals.push(root.normal);
    }
    Ok(GuideHairs {
        vertices_per_guide: params.vertices_per_guide,
        positions,
        root_normals,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::head_model::{generate_head, scalp_from_head};
    use crate::mesh::distance_to_mesh;

    fn scalp() -> TriMesh {
        scalp_from_head(&generate_head(48, 72).unwrap())
    }

    fn nearest_neighbour_distances(g: &GuideHairs) -> Vec<f32> {
        (0..g.guide_count())
            .map(|i| {
                (0..g.guide_count())
                    .filter(|&j| j != i)
                    .map(|j| g.root(i).distance(g.root(j)))
                    .fold(f32::INFINITY, f32::min)
            })
            .collect()
    }

    #[test]
    fn exact_count_blue_noise_roots_on_scalp() {
        let s = scalp();
        let p = GroomParams::default();
        let g = grow_guides(&s, &p).unwrap();
        assert_eq!(g.guide_count(), 762);
        assert_eq!(g.positions.len(), 762 * 7);
        let nn = nearest_neighbour_distances(&g);
        let min = nn.iter().copied().fold(f32::INFINITY, f32::min);
        let mean = nn.iter().sum::<f32>() / nn.len() as f32;
        // Hexagonal packing spacing of 762 points on the scalp area: the blue-noise ideal.
        let hex = (2.0 * s.area() / (3f32.sqrt() * 762.0)).sqrt();
        println!(
            "root NN spacing: min {:.2} mm, mean {:.2} mm, hex ideal {:.2} mm (min/hex {:.2}, mean/hex {:.2})",
            min * 1e3,
            mean * 1e3,
            hex * 1e3,
            min / hex,
            mean / hex
        );
        // Uniform random points would give min/hex near 0.05 and mean/hex near 0.5.
        assert!(min / hex > 0.45, "min spacing {min}");
        assert!(mean / hex > 0.75, "mean spacing {mean}");
        let worst = (0..g.guide_count())
            .map(|i| distance_to_mesh(&s, g.root(i)))
            .fold(0.0, f32::max);
        println!("max root distance to scalp: {:.2e} m", worst);
        assert!(worst < 1e-5);
    }

    /// Height of `q` above the scalp: exact distance to the mesh, negative when `q` lies on the
    /// inner side of the nearest triangle (independent of the growth's nearest-vertex planes).
    fn scalp_height(s: &TriMesh, q: Vec3) -> f32 {
        let mut best = (f32::INFINITY, 1.0f32);
        for t in 0..s.triangle_count() {
            let [a, b, c] = s.triangle(t);
            let cp = crate::mesh::closest_point_on_triangle(q, a, b, c);
            let d = cp.distance(q);
            if d < best.0 {
                let n = (b - a).cross(c - a);
                best = (d, if (q - cp).dot(n) < 0.0 { -1.0 } else { 1.0 });
            }
        }
        best.0 * best.1
    }

    #[test]
    fn guides_lie_along_the_skull_and_fall_clear_of_the_face() {
        let s = scalp();
        let p = GroomParams {
            guide_count: 200,
            ..Default::default()
        };
        let g = grow_guides(&s, &p).unwrap();
        let (mut lowest, mut heights2, mut below_root) = (f32::INFINITY, Vec::new(), 0);
        let mut in_face = 0;
        for i in 0..g.guide_count() {
            let v = g.guide(i);
            // Lengths are exact: every segment is length / 6.
            let seg: Vec<f32> = v.windows(2).map(|w| w[0].distance(w[1])).collect();
            let total: f32 = seg.iter().sum();
            assert!(
                seg.iter().all(|l| (l - total / 6.0).abs() < 1e-5),
                "guide {i}: {seg:?}"
            );
            assert!((total - 0.35).abs() <= 0.35 * 0.12 + 1e-4, "length {total}");
            for q in &v[1..] {
                lowest = lowest.min(scalp_height(&s, *q));
                // The face: ahead of the cheeks, within its width, from the chin to the top of
                // the brow ridge (y 0.045 m; the temples' hairline is at 0.058 m).
                if q.z > 0.03 && q.x.abs() < 0.055 && (-0.11..0.045).contains(&q.y) {
                    in_face += 1;
                }
            }
            heights2.push(scalp_height(&s, v[2]));
            if v[6].y < v[0].y {
                below_root += 1;
            }
        }
        heights2.sort_by(f32::total_cmp);
        let median2 = heights2[heights2.len() / 2];
        println!(
            "lowest non-root vertex {:.2} mm above the scalp (clearance {:.1} mm); vertex 2: median \
             {:.1} mm, 90th percentile {:.1} mm above it; {below_root}/{} tips below their root; \
             {in_face} vertices in front of the face",
            lowest * 1e3,
            p.scalp_clearance_m * 1e3,
            median2 * 1e3,
            heights2[heights2.len() * 9 / 10] * 1e3,
            g.guide_count()
        );
        // Outside the skin everywhere (nearest-vertex planes approximate the mesh to ~0.1 mm).
        assert!(lowest > p.scalp_clearance_m - 1e-3);
        // Lying along the skull: the second vertex, two segments (117 mm of hair) from the
        // root, stays within a couple of centimetres of the scalp (a guide leaving along the
        // normal would put it ~117 mm out; along the root's tangent plane, ~40 mm).
        assert!(median2 < 0.012, "median height {median2}");
        // Falling down, and never over the face.
        assert!(below_root as f64 >= 0.95 * g.guide_count() as f64);
        assert_eq!(in_face, 0);
    }

    #[test]
    fn forehead_hair_goes_back() {
        let s = scalp();
        let g = grow_guides(&s, &GroomParams::default()).unwrap();
        // Roots along the front hairline (within 1.5 cm of the frontmost root).
        let front = (0..g.guide_count())
            .map(|i| g.root(i).z)
            .fold(f32::NEG_INFINITY, f32::max);
        let fringe: Vec<usize> = (0..g.guide_count())
            .filter(|&i| g.root(i).z > front - 0.015)
            .collect();
        let worst_tip_z = fringe
            .iter()
            .map(|&i| g.guide(i)[6].z)
            .fold(f32::NEG_INFINITY, f32::max);
        let mean_tip_z = fringe.iter().map(|&i| g.guide(i)[6].z).sum::<f32>() / fringe.len() as f32;
        println!(
            "{} fringe guides (root z > {:.3} m): tips at z mean {:.3} m, most forward {:.3} m",
            fringe.len(),
            front - 0.015,
            mean_tip_z,
            worst_tip_z
        );
        assert!(fringe.len() >= 5);
        // Every fringe tip ends behind the ear line (the ears sit at z = -0.01 m).
        assert!(worst_tip_z < 0.0, "a fringe tip at z {worst_tip_z}");
    }

    #[test]
    fn colliders_keep_vertices_outside() {
        let s = scalp();
        let p = GroomParams {
            guide_count: 100,
            ..Default::default()
        };
        let free = grow_guides(&s, &p).unwrap();
        // A sphere around the free-hanging vertex 4 of the guide whose vertex 4 is farthest from
        // every root: that guide certainly enters it, and no root lies inside it.
        let far = |g: usize| {
            (0..free.guide_count())
                .map(|j| free.guide(g)[4].distance(free.root(j)))
                .fold(f32::INFINITY, f32::min)
        };
        let pick = (0..free.guide_count())
            .max_by(|&a, &b| far(a).total_cmp(&far(b)))
            .unwrap();
        let (centre, radius_m) = (
            free.guide(pick)[4],
            0.03f32.min(far(pick) - p.collider_clearance_m - 0.005),
        );
        let sphere = Collider {
            centre_head_m: centre.as_dvec3(),
            radius_m: radius_m.into(),
        };
        println!(
            "sphere of radius {:.1} mm around guide {pick}'s vertex 4",
            radius_m * 1e3
        );
        assert!(radius_m > 0.01);
        let g = grow_guides_with_colliders(&s, &p, &[sphere]).unwrap();
        let mut worst = f32::INFINITY;
        for i in 0..g.guide_count() {
            assert!(centre.distance(g.root(i)) > radius_m + p.collider_clearance_m);
            for q in &g.guide(i)[1..] {
                worst = worst.min(q.distance(centre) - radius_m);
            }
            // Segment lengths are those of the free guide.
            for (w, f) in g.guide(i).windows(2).zip(free.guide(i).windows(2)) {
                assert!((w[0].distance(w[1]) - f[0].distance(f[1])).abs() < 1e-5);
            }
        }
        println!(
            "min clearance above the sphere: {:.2} mm (wanted {:.1})",
            worst * 1e3,
            p.collider_clearance_m * 1e3
        );
        assert!(worst > p.collider_clearance_m - 1e-4);
        assert_ne!(g.guide(pick), free.guide(pick));
    }

    #[test]
    fn deterministic_and_seed_dependent() {
        let s = scalp();
        let p = GroomParams {
            guide_count: 150,
            ..Default::default()
        };
        let a = grow_guides(&s, &p).unwrap();
        let b = grow_guides(&s, &p).unwrap();
        assert_eq!(a, b);
        let c = grow_guides(&s, &GroomParams { seed: 1, ..p }).unwrap();
        assert_ne!(a.positions, c.positions);
    }

    #[test]
    fn bad_params_are_errors() {
        let s = scalp();
        for p in [
            GroomParams {
                guide_count: 0,
                ..Default::default()
            },
            GroomParams {
                vertices_per_guide: 1,
                ..Default::default()
            },
            GroomParams {
                length_m: -1.0,
                ..Default::default()
            },
            GroomParams {
                length_jitter: f32::NAN,
                ..Default::default()
            },
        ] {
            assert!(grow_guides(&s, &p).is_err());
        }
    }
}
