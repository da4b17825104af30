//! Ray queries against the scene: one bounding-volume hierarchy (the `bvh` crate, f64) over
//! every fibre cylinder and skin triangle, closest hit and any hit.
//!
//! A fibre segment is the flat-capped cylinder of the fibre radius around two consecutive hair
//! points (the same solid `hair_render::shadow::reference` integrates through). A ray that
//! leaves a fibre after scattering must not hit it again (Marschner's far-field model treats the
//! fibre as a curve): the caller names the segments to skip, the fibre's own and its neighbours,
//! which overlap at the joints. A ray that starts inside any fibre leaves it unblocked: render
//! hairs are wisps 0.6 mm wide and neighbours overlap; blocking such rays at once makes paths
//! bounce between two overlapping fibres many times, an estimator whose white furnace crept up
//! from 0.977 to 0.988 between 24 and 400 samples (heavy-tailed), where passing out of them
//! gives 1.00.

use bvh::aabb::{Aabb, Bounded};
use bvh::bounding_hierarchy::{BHShape, BoundingHierarchy};
use bvh::bvh::Bvh;
use bvh::ray::Ray;
use glam::DVec3;
use hair_render::shadow::reference::chord_interval;
use nalgebra::{Point3, Vector3};

use crate::TraceScene;

/// Hits closer than this (metres) are the surface the ray starts on.
pub const SELF_HIT_EPS_M: f64 = 1e-9;

/// What a ray hit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Surface {
    /// Segment `segment` (from point `segment` to `segment + 1`) of hair `hair`.
    Fibre {
        /// Hair index.
        hair: u32,
        /// Segment index within the hair.
        segment: u32,
        /// Unit tangent (root to tip).
        tangent: DVec3,
    },
    /// A skin triangle.
    Skin {
        /// Unit geometric normal (either side).
        normal: DVec3,
        /// Which triangle.
        triangle: u32,
        /// Barycentric coordinates of the hit (weights of corners 1 and 2).
        bary: glam::DVec2,
    },
}

/// A ray's closest hit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Ray parameter, metres.
    pub t: f64,
    /// Hit point, metres.
    pub point: DVec3,
    /// What was hit.
    pub surface: Surface,
}

/// Fibre segments a ray must not hit: segments `first..=last` of hair `hair` (the fibre a
/// path leaves, or the segments a sample point lies on).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SkipSegments {
    /// Hair index.
    pub hair: u32,
    /// First skipped segment.
    pub first: u32,
    /// Last skipped segment (inclusive).
    pub last: u32,
}

impl SkipSegments {
    /// The segments around `segment` of `hair`: itself and its two neighbours.
    pub fn around(hair: u32, segment: u32) -> Self {
        Self {
            hair,
            first: segment.saturating_sub(1),
            last: segment + 1,
        }
    }

    /// The (one or two) segments that touch point `point` of `hair`.
    pub fn touching_point(hair: u32, point: u32) -> Self {
        Self {
            hair,
            first: point.saturating_sub(1),
            last: point,
        }
    }

    fn skips(&self, hair: u32, segment: u32) -> bool {
        hair == self.hair && (self.first..=self.last).contains(&segment)
    }
}

#[derive(Debug, Clone, Copy)]
enum PrimKind {
    Fibre { hair: u32, segment: u32 },
    Skin { triangle: u32 },
}

#[derive(Debug, Clone)]
struct Prim {
    bounds: Aabb<f64, 3>,
    kind: PrimKind,
    node: usize,
}

impl Bounded<f64, 3> for Prim {
    fn aabb(&self) -> Aabb<f64, 3> {
        self.bounds
    }
}

impl BHShape<f64, 3> for Prim {
    fn set_bh_node_index(&mut self, index: usize) {
        self.node = index;
    }

    fn bh_node_index(&self) -> usize {
        self.node
    }
}

fn point3(p: DVec3) -> Point3<f64> {
    Point3::new(p.x, p.y, p.z)
}

/// The `bvh` crate's ray for `origin + t dir`.
fn bvh_ray(origin: DVec3, dir: DVec3) -> Ray<f64, 3> {
    Ray::new(point3(origin), Vector3::new(dir.x, dir.y, dir.z))
}

/// The scene's primitives and their hierarchy.
pub struct SceneAccel {
    prims: Vec<Prim>,
    bvh: Bvh<f64, 3>,
    points: Vec<DVec3>,
    points_per_hair: usize,
    radius_m: f64,
    triangles: Vec<[DVec3; 3]>,
}

impl SceneAccel {
    /// Builds the hierarchy (on every core) for a validated scene.
    pub fn new(scene: &TraceScene) -> Self {
        let n = scene.points_per_hair;
        let r = scene.fibre_radius_m;
        let mut prims = Vec::new();
        for hair in 0..scene.hair_count() {
            for segment in 0..n - 1 {
                let a = scene.hair_points[hair * n + segment];
                let b = scene.hair_points[hair * n + segment + 1];
                let pad = DVec3::splat(r * 1.0001 + 1e-12);
                prims.push(Prim {
                    bounds: Aabb::with_bounds(point3(a.min(b) - pad), point3(a.max(b) + pad)),
                    kind: PrimKind::Fibre {
                        hair: hair as u32,
                        segment: segment as u32,
                    },
                    node: 0,
                });
            }
        }
        for (i, t) in scene.skin_triangles.iter().enumerate() {
            let pad = DVec3::splat(1e-9);
            let lo = t[0].min(t[1]).min(t[2]) - pad;
            let hi = t[0].max(t[1]).max(t[2]) + pad;
            prims.push(Prim {
                bounds: Aabb::with_bounds(point3(lo), point3(hi)),
                kind: PrimKind::Skin { triangle: i as u32 },
                node: 0,
            });
        }
        let bvh = Bvh::build_par(&mut prims);
        Self {
            prims,
            bvh,
            points: scene.hair_points.clone(),
            points_per_hair: n,
            radius_m: r,
            triangles: scene.skin_triangles.clone(),
        }
    }

    /// Number of primitives (fibre segments and triangles).
    pub fn primitive_count(&self) -> usize {
        self.prims.len()
    }

    fn segment_points(&self, hair: u32, segment: u32) -> (DVec3, DVec3) {
        let i = hair as usize * self.points_per_hair + segment as usize;
        (self.points[i], self.points[i + 1])
    }

    /// Ray parameter of `prim`'s hit, if any in (SELF_HIT_EPS_M, t_max].
    fn intersect(
        &self,
        prim: &Prim,
        origin: DVec3,
        dir: DVec3,
        t_max: f64,
        skip: Option<SkipSegments>,
    ) -> Option<f64> {
        match prim.kind {
            PrimKind::Fibre { hair, segment } => {
                if skip.is_some_and(|s| s.skips(hair, segment)) {
                    return None;
                }
                let (a, b) = self.segment_points(hair, segment);
                let (t_in, _) = chord_interval(origin, dir, t_max, a, b, self.radius_m)?;
                // A ray that starts inside a fibre passes out of it (see the module docs).
                (t_in > SELF_HIT_EPS_M).then_some(t_in)
            }
            PrimKind::Skin { triangle } => {
                let (t, _) = triangle_hit(origin, dir, &self.triangles[triangle as usize])?;
                (t > SELF_HIT_EPS_M && t <= t_max).then_some(t)
            }
        }
    }

    fn surface(&self, prim: &Prim, origin: DVec3, dir: DVec3) -> Surface {
        match prim.kind {
            PrimKind::Fibre { hair, segment } => {
                let (a, b) = self.segment_points(hair, segment);
                Surface::Fibre {
                    hair,
                    segment,
                    tangent: (b - a).normalize_or(DVec3::Y),
                }
            }
            PrimKind::Skin { triangle } => {
                let tri = &self.triangles[triangle as usize];
                let [a, b, c] = *tri;
                let bary = triangle_hit(origin, dir, tri).map_or(glam::DVec2::ZERO, |(_, uv)| uv);
                Surface::Skin {
                    normal: (b - a).cross(c - a).normalize_or(DVec3::Y),
                    triangle,
                    bary,
                }
            }
        }
    }

    /// The closest hit of the ray `origin + t dir` (`dir` unit), `t > 0`.
    pub fn closest_hit(&self, origin: DVec3, dir: DVec3, skip: Option<SkipSegments>) -> Option<Hit> {
        let ray = bvh_ray(origin, dir);
        // The iterator yields primitives in increasing order of where the ray enters their
        // boxes, so once a box starts beyond the best hit nothing later can be closer.
        let candidates = self.bvh.nearest_traverse_iterator(&ray, &self.prims);
        self.nearest(origin, dir, skip, candidates, |prim, t_max| {
            ray.intersection_slice_for_aabb(&prim.bounds)
                .is_some_and(|(enter, _)| enter > t_max)
        })
    }

    /// The nearest hit among `candidates`, stopping at the first for which `beyond(prim, best
    /// t)` holds.
    fn nearest<'a>(
        &'a self,
        origin: DVec3,
        dir: DVec3,
        skip: Option<SkipSegments>,
        candidates: impl Iterator<Item = &'a Prim>,
        beyond: impl Fn(&Prim, f64) -> bool,
    ) -> Option<Hit> {
        let mut best: Option<(f64, &Prim)> = None;
        for prim in candidates {
            let t_max = best.map_or(f64::INFINITY, |(t, _)| t);
            if beyond(prim, t_max) {
                break;
            }
            if let Some(t) = self.intersect(prim, origin, dir, t_max, skip) {
                if t < t_max {
                    best = Some((t, prim));
                }
            }
        }
        best.map(|(t, prim)| Hit {
            t,
            point: origin + dir * t,
            surface: self.surface(prim, origin, dir),
        })
    }

    /// Whether anything blocks the ray `origin + t dir`, `0 < t <= t_max`.
    pub fn occluded(&self, origin: DVec3, dir: DVec3, t_max: f64, skip: Option<SkipSegments>) -> bool {
        let ray = bvh_ray(origin, dir);
        self.bvh
            .traverse_iterator(&ray, &self.prims)
            .any(|prim| self.intersect(prim, origin, dir, t_max, skip).is_some())
    }

    /// [`Self::closest_hit`] by testing every primitive: the check of the hierarchy.
    pub fn closest_hit_brute_force(
        &self,
        origin: DVec3,
        dir: DVec3,
        skip: Option<SkipSegments>,
    ) -> Option<Hit> {
        self.nearest(origin, dir, skip, self.prims.iter(), |_, _| false)
    }
}

/// Two-sided Möller-Trumbore: the ray parameter where `origin + t dir` crosses the triangle,
/// and the crossing's barycentric coordinates (weights of corners 1 and 2).
fn triangle_hit(origin: DVec3, dir: DVec3, tri: &[DVec3; 3]) -> Option<(f64, glam::DVec2)> {
    let e1 = tri[1] - tri[0];
    let e2 = tri[2] - tri[0];
    let p = dir.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-300 {
        return None;
    }
    let inv = 1.0 / det;
    let s = origin - tri[0];
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = dir.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    Some((e2.dot(q) * inv, glam::DVec2::new(u, v)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::TraceScene;
    use hair_render::marschner::params::MarschnerParams;
    use rand::{Rng, SeedableRng};

    fn cloud(seed: u64) -> TraceScene {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
        let mut points = Vec::new();
        for _ in 0..300 {
            let mut p = DVec3::new(
                rng.gen_range(-0.05..0.05),
                rng.gen_range(-0.05..0.05),
                rng.gen_range(-0.05..0.05),
            );
            for _ in 0..8 {
                points.push(p);
                p += DVec3::new(
                    rng.gen_range(-1.0..1.0),
                    rng.gen_range(-1.0..1.0),
                    rng.gen_range(-1.0..1.0),
                ) * 0.006;
            }
        }
        TraceScene {
            hair_points: points,
            points_per_hair: 8,
            fibre_radius_m: 5e-4,
            material: MarschnerParams::default(),
            skin_triangles: vec![
                [
                    DVec3::new(-0.1, -0.06, -0.1),
                    DVec3::new(0.1, -0.06, -0.1),
                    DVec3::new(0.0, -0.06, 0.1),
                ],
                [
                    DVec3::new(-0.1, 0.07, -0.1),
                    DVec3::new(0.0, 0.07, 0.1),
                    DVec3::new(0.1, 0.07, -0.1),
                ],
            ],
            skin_albedo: [0.5; 3],
            skin_shading: Default::default(),
            light: None,
            environment: [1.0; 3],
            background: [0.0; 3],
        }
    }

    #[test]
    fn hierarchy_answers_as_the_loop_over_every_primitive() {
        let scene = cloud(7);
        let accel = SceneAccel::new(&scene);
        let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
        let (mut hits, mut fibre_hits) = (0, 0);
        for i in 0..3000 {
            let origin = DVec3::new(
                rng.gen_range(-0.08..0.08),
                rng.gen_range(-0.08..0.08),
                rng.gen_range(-0.08..0.08),
            );
            let dir = DVec3::new(
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
            )
            .normalize();
            let skip = (i % 3 == 0).then_some(SkipSegments::around((i % 300) as u32, 3));
            let fast = accel.closest_hit(origin, dir, skip);
            let slow = accel.closest_hit_brute_force(origin, dir, skip);
            assert_eq!(fast, slow, "ray {i}: {origin} {dir}");
            let blocked = accel.occluded(origin, dir, f64::INFINITY, skip);
            assert_eq!(
                blocked,
                slow.is_some(),
                "ray {i}: any-hit disagrees with closest hit"
            );
            if let Some(h) = slow {
                hits += 1;
                fibre_hits += matches!(h.surface, Surface::Fibre { .. }) as usize;
                assert!(
                    !accel.occluded(origin, dir, h.t * (1.0 - 1e-9), skip),
                    "ray {i}: blocked before its closest hit"
                );
            }
        }
        println!("{hits} of 3000 rays hit, {fibre_hits} on fibres");
        assert!(
            fibre_hits > 300 && hits - fibre_hits > 300,
            "the test rays must hit both kinds"
        );
    }

    #[test]
    fn a_ray_leaving_a_fibre_does_not_hit_it_again() {
        let scene = cloud(9);
        let accel = SceneAccel::new(&scene);
        let (a, b) = (scene.hair_points[16], scene.hair_points[17]);
        let axis = (b - a).normalize();
        let side = axis.any_orthonormal_vector();
        let on_surface = (a + b) * 0.5 + side * scene.fibre_radius_m;
        // Into the fibre (through it, as TT leaves), skipping its segments: it leaves cleanly.
        let hit = accel.closest_hit(on_surface, -side, Some(SkipSegments::around(2, 0)));
        assert!(hit.is_none_or(|h| h.t > 1e-6), "{hit:?}");
        // From inside the fibre, without the skip list, the ray leaves it too.
        let inside = (a + b) * 0.5 + side * 0.5 * scene.fibre_radius_m;
        let hit = accel.closest_hit(inside, side, None);
        assert!(hit.is_none_or(|h| h.t > 1e-6), "{hit:?}");
    }
}
