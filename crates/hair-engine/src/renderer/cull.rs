//! View-frustum culling of render hairs before interpolation, on the CPU: bounds per scalp
//! (root) triangle from its three guides' current positions (a chain of spheres, one per guide
//! segment), tested against the camera frustum; a render hair is kept when any sphere of its
//! triangle is. Kept hairs are interpolated,
//! culled ones collapsed once (zero-length lines) and then left alone until they come back, so
//! the interpolation dispatch does work only for what can be seen (see
//! `shaders/geom/interpolate.comp`, `HAIR_VISIBILITY`).
//!
//! Why a sphere holds a whole hair: a render hair's sample is `sum w_k X_k + s (offset.x e1 +
//! offset.y e2)` with barycentric `w_k >= 0` summing to 1, so it lies within `|offset|` of the
//! convex hull of the three smooth guides' samples; each smooth guide is a chain of cubic
//! Beziers whose control points lie within a third of the longer adjacent guide segment of a
//! guide vertex (Catmull-Rom tangents `m_i = (p_{i+1} - p_{i-1}) / 2`, `b1 = p_i + m_i / 3`),
//! and a Bezier lies in its control points' hull. So the sphere around the three guides'
//! vertices `k` and `k + 1`, padded by a third of their longest segment plus the largest tip
//! offset, holds every vertex made from segment `k`. A line joins two vertices, so it lies
//! outside any plane both of its vertices lie outside: a hair is culled only when one frustum
//! plane has all of its triangle's spheres outside it.
//!
//! Shadows: a culled hair must not shadow anything in view. A hair at `p` darkens points
//! `p - t * toward_light` (t >= 0, up to the opacity maps' depth), so with shadows on a sphere
//! is kept when the capsule it sweeps away from the light meets the frustum.

use glam::{Mat4, Vec3, Vec4};
use hair_geom::scalp_triangulation::RenderHair;
use hair_render::shadow::light_space::BoundingSphere;

/// Extra padding of every triangle sphere, m: covers the rasterised line's half width at the
/// screen edge together with [`Frustum::pixel_pad_m`] and f32 rounding of the positions.
pub const CULL_PAD_M: f32 = 0.002;

/// Per-hair instruction to `interpolate.comp` with `HAIR_VISIBILITY` (`HAIR_INTERPOLATE`).
pub const HAIR_INTERPOLATE: u32 = 0;
/// Write the collapsed (zero-length, invisible) hair (`HAIR_COLLAPSE`).
pub const HAIR_COLLAPSE: u32 = 1;
/// Leave the hair's vertices as they are (`HAIR_KEEP`).
pub const HAIR_KEEP: u32 = 2;

/// What a render hair's vertices in the vertex buffer hold now.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HairWritten {
    /// Nothing valid: never written, or interpolated from guides that have moved since.
    Stale,
    /// Interpolated from the current smooth guides.
    Current,
    /// Collapsed (zero vertices); does not depend on the guides.
    Collapsed,
}

/// The six planes of a Vulkan clip volume (`-w <= x, y <= w`, `0 <= z <= w`) in world space,
/// each `(n, d)` with unit `n` pointing inside: a point `p` is inside a plane when
/// `n . p + d >= 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frustum {
    planes: [Vec4; 6],
    eye_m: Vec3,
    pixel_m_per_m: f32,
}

impl Frustum {
    /// The frustum of `view_proj` (world to Vulkan clip) seen from `eye_m`; a pixel at distance
    /// `d` from the eye is `pixel_m_per_m * d` metres wide.
    pub fn new(view_proj: Mat4, eye_m: Vec3, pixel_m_per_m: f32) -> Self {
        let r = |i: usize| view_proj.row(i);
        let raw = [
            r(3) + r(0),
            r(3) - r(0),
            r(3) + r(1),
            r(3) - r(1),
            r(2),
            r(3) - r(2),
        ];
        let planes = raw.map(|p| {
            let len = p.truncate().length();
            if len > 0.0 {
                p / len
            } else {
                p
            }
        });
        Self {
            planes,
            eye_m,
            pixel_m_per_m,
        }
    }

    /// Two pixels at the far side of `sphere`, m: a hair line is rasterised up to about 0.7
    /// pixel beyond its centre line, so a sphere that far outside the frustum can still light
    /// a pixel at the edge.
    pub fn pixel_pad_m(&self, sphere: &BoundingSphere) -> f32 {
        2.0 * self.pixel_m_per_m * ((sphere.center - self.eye_m).length() + sphere.radius_m)
    }

    /// Whether one plane has every capsule (each sphere swept by `sweep_m`) wholly outside it.
    /// One plane for all: then every point of every sphere, and every line between two such
    /// points, is outside that plane, so a hair held by the spheres cannot be seen even where
    /// its lines run from one sphere to the next.
    pub fn all_outside_one_plane(&self, spheres: &[BoundingSphere], sweep_m: Vec3) -> bool {
        self.planes.iter().any(|p| {
            let n = p.truncate();
            spheres.iter().all(|s| {
                let r = s.radius_m + self.pixel_pad_m(s);
                let da = n.dot(s.center) + p.w;
                let db = da + n.dot(sweep_m);
                da.max(db) < -r
            })
        })
    }
}

/// The bounds of every root triangle named by `hairs` (indexed by triangle; `None` for
/// triangles no hair uses, or whose guides are not finite): one sphere per guide segment `k`,
/// around vertices `k` and `k + 1` of the triangle's three guides (`positions`: vec4 per guide
/// vertex, guide-major, `vertices_per_guide` per guide), padded by a third of the longest
/// segment of the three guides (the Bezier's control points), the largest tip offset of the
/// triangle's hairs, [`CULL_PAD_M`] and `motion_pad_m` (how far the guides may move before the
/// frame's vertices are made). A chain of spheres along the hair is much tighter than one
/// sphere around a 35 cm bundle; the lines that run from one sphere into the next are covered
/// by culling only when one frustum plane has every sphere outside it
/// ([`Frustum::all_outside_one_plane`]).
pub fn triangle_bounds(
    positions: &[[f32; 4]],
    vertices_per_guide: usize,
    hairs: &[RenderHair],
    motion_pad_m: f32,
) -> Vec<Option<Vec<BoundingSphere>>> {
    let triangles = hairs.iter().map(|h| h.triangle as usize + 1).max().unwrap_or(0);
    let mut offset = vec![0.0f32; triangles];
    let mut guides: Vec<Option<[u32; 3]>> = vec![None; triangles];
    for h in hairs {
        let t = h.triangle as usize;
        offset[t] = offset[t].max(h.offset_tip_m.length());
        guides[t] = Some(h.guides);
    }
    let n = vertices_per_guide.max(1);
    let vertex = |g: u32, k: usize| -> Option<Vec3> {
        let p = positions.get((g as usize).checked_mul(n)?.checked_add(k)?)?;
        Some(Vec3::new(p[0], p[1], p[2])).filter(|v| v.is_finite())
    };
    guides
        .iter()
        .zip(&offset)
        .map(|(g, &off)| {
            let g = (*g)?;
            let mut longest = 0.0f32;
            for &guide in &g {
                for k in 0..n.saturating_sub(1) {
                    longest = longest.max(vertex(guide, k)?.distance(vertex(guide, k + 1)?));
                }
            }
            let pad = longest / 3.0 + off + CULL_PAD_M + motion_pad_m;
            let mut spheres = Vec::with_capacity(n.saturating_sub(1).max(1));
            for k in 0..n.saturating_sub(1).max(1) {
                let ends = [k, (k + 1).min(n - 1)];
                let mut points = Vec::with_capacity(6);
                for &guide in &g {
                    for &e in &ends {
                        points.push(vertex(guide, e)?);
                    }
                }
                let (lo, hi) = points.iter().fold(
                    (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
                    |(lo, hi), &p| (lo.min(p), hi.max(p)),
                );
                let centre = 0.5 * (lo + hi);
                let radius = points.iter().map(|p| p.distance(centre)).fold(0.0f32, f32::max);
                spheres.push(BoundingSphere {
                    center: centre,
                    radius_m: radius + pad,
                });
            }
            Some(spheres)
        })
        .collect()
}

/// Which hairs can be seen: a hair is visible unless one plane of `frustum` has every sphere
/// of its triangle, swept by `sweep_m` (away from the light, or zero without shadows), outside
/// it. A hair whose triangle has no bounds (non-finite guides) is kept.
pub fn visible_hairs(
    hairs: &[RenderHair],
    bounds: &[Option<Vec<BoundingSphere>>],
    frustum: &Frustum,
    sweep_m: Vec3,
) -> Vec<bool> {
    let outside: Vec<bool> = bounds
        .iter()
        .map(|b| {
            b.as_ref()
                .is_some_and(|spheres| frustum.all_outside_one_plane(spheres, sweep_m))
        })
        .collect();
    hairs
        .iter()
        .map(|h| !outside.get(h.triangle as usize).copied().unwrap_or(false))
        .collect()
}

/// The interpolation flags for this frame and the new state of every hair's vertices.
/// `guides_moved`: the smooth guides are rewritten before the interpolation (so no hair is
/// [`HairWritten::Current`] any more). `visible` covers the hairs the level of detail draws
/// (the first of `written`); those after it are not dispatched and only go stale. Visible hairs
/// that are not current are interpolated, hidden hairs that are not collapsed are collapsed,
/// the rest are kept. Returns how many hairs the dispatch does work for (0: the interpolation
/// can be skipped).
pub fn interpolation_flags(
    visible: &[bool],
    written: &mut [HairWritten],
    guides_moved: bool,
    flags: &mut Vec<u32>,
) -> usize {
    flags.clear();
    let (drawn, left_out) = written.split_at_mut(visible.len().min(written.len()));
    if guides_moved {
        for w in left_out.iter_mut().filter(|w| **w == HairWritten::Current) {
            *w = HairWritten::Stale;
        }
    }
    let mut work = 0;
    for (w, &vis) in drawn.iter_mut().zip(visible) {
        if guides_moved && *w == HairWritten::Current {
            *w = HairWritten::Stale;
        }
        let flag = match (vis, *w) {
            (true, HairWritten::Current) | (false, HairWritten::Collapsed) => HAIR_KEEP,
            (true, _) => {
                *w = HairWritten::Current;
                HAIR_INTERPOLATE
            }
            (false, _) => {
                *w = HairWritten::Collapsed;
                HAIR_COLLAPSE
            }
        };
        if flag != HAIR_KEEP {
            work += 1;
        }
        flags.push(flag);
    }
    work
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec2;
    use hair_render::camera::Camera;

    /// One sphere swept by `sweep` is outside a frustum plane.
    fn outside(f: &Frustum, s: &BoundingSphere, sweep: Vec3) -> bool {
        f.all_outside_one_plane(std::slice::from_ref(s), sweep)
    }

    fn camera() -> (Camera, Frustum) {
        // Looking from +Z at the origin, 30 degrees vertical field of view, square image.
        let cam = Camera::orbit(Vec3::ZERO, 1.0, 0.0, 0.0);
        let f = Frustum::new(cam.view_proj(1.0), cam.eye_m, 0.0);
        (cam, f)
    }

    #[test]
    fn spheres_in_front_are_kept_behind_and_beside_are_culled() {
        let (_, f) = camera();
        let s = |x: f32, y: f32, z: f32, r: f32| BoundingSphere {
            center: Vec3::new(x, y, z),
            radius_m: r,
        };
        assert!(!outside(&f, &s(0.0, 0.0, 0.0, 0.01), Vec3::ZERO));
        // Behind the eye (eye at z = 1 looking toward -z).
        assert!(outside(&f, &s(0.0, 0.0, 1.5, 0.1), Vec3::ZERO));
        // The half-width of the view at distance 1 is tan(15 deg) = 0.268 m: a 5 cm sphere
        // 0.40 m to the side is out, one at 0.30 m still touches the edge.
        assert!(outside(&f, &s(0.40, 0.0, 0.0, 0.05), Vec3::ZERO));
        assert!(!outside(&f, &s(0.30, 0.0, 0.0, 0.05), Vec3::ZERO));
        assert!(outside(&f, &s(0.0, -0.40, 0.0, 0.05), Vec3::ZERO));
        // Beyond the far plane (10 m).
        assert!(outside(&f, &s(0.0, 0.0, -12.0, 0.1), Vec3::ZERO));
    }

    #[test]
    fn a_sphere_that_shadows_the_view_is_kept() {
        let (_, f) = camera();
        let beside = BoundingSphere {
            center: Vec3::new(0.45, 0.0, 0.0),
            radius_m: 0.05,
        };
        assert!(outside(&f, &beside, Vec3::ZERO));
        // Light from +x: the hair's shadow falls toward -x, across the view.
        assert!(!outside(&f, &beside, Vec3::new(-0.5, 0.0, 0.0)));
        // Light from -x: the shadow falls away from the view.
        assert!(outside(&f, &beside, Vec3::new(0.5, 0.0, 0.0)));
    }

    #[test]
    fn pixel_pad_grows_with_distance() {
        let cam = Camera::orbit(Vec3::ZERO, 1.0, 0.0, 0.0);
        let f = Frustum::new(cam.view_proj(1.0), cam.eye_m, 0.01);
        let s = BoundingSphere {
            center: Vec3::ZERO,
            radius_m: 0.1,
        };
        // Two pixels of 1 cm per metre at 1.1 m.
        assert!((f.pixel_pad_m(&s) - 0.022).abs() < 1e-6);
        // 0.268 + 0.05 + 0.022 = 0.34 m: a sphere at 0.33 m is kept with the pad only.
        let edge = BoundingSphere {
            center: Vec3::new(0.33, 0.0, 0.0),
            radius_m: 0.05,
        };
        assert!(!outside(&f, &edge, Vec3::ZERO));
        assert!(outside(&camera().1, &edge, Vec3::ZERO));
    }

    fn hair(triangle: u32, guides: [u32; 3], offset: f32) -> RenderHair {
        RenderHair {
            triangle,
            guides,
            weights: [0.2, 0.3, 0.5],
            offset_tip_m: Vec2::new(offset, 0.0),
        }
    }

    #[test]
    fn triangle_bounds_hold_the_guides_with_the_documented_pads() {
        // Guide 0 along +y from the origin (3 vertices, 0.1 m segments), guides 1 and 2 along +y
        // from x = 0.2 and z = 0.2; 5 points per segment.
        let mut pos = Vec::new();
        for base in [Vec3::ZERO, Vec3::new(0.2, 0.0, 0.0), Vec3::new(0.0, 0.0, 0.2)] {
            for k in 0..3 {
                let p = base + Vec3::Y * (0.1 * k as f32);
                pos.push([p.x, p.y, p.z, 1.0]);
            }
        }
        let hairs = [hair(1, [0, 1, 2], 0.004), hair(1, [0, 1, 2], 0.006)];
        let b = triangle_bounds(&pos, 3, &hairs, 0.01);
        assert_eq!(b.len(), 2);
        assert!(b[0].is_none(), "triangle 0 has no hairs");
        let spheres = b[1].as_ref().unwrap();
        assert_eq!(spheres.len(), 2, "one sphere per guide segment");
        // Segment 0: box [0, 0.2] x [0, 0.1] x [0, 0.2], centre (0.1, 0.05, 0.1), farthest
        // vertex at a corner: sqrt(0.01 + 0.0025 + 0.01) = 0.15. Pad: 0.1 / 3, offset 0.006,
        // CULL_PAD_M, motion 0.01. Segment 1: the same shifted by 0.1 in y.
        let pad = 0.1 / 3.0 + 0.006 + CULL_PAD_M + 0.01;
        for (k, s) in spheres.iter().enumerate() {
            let centre = Vec3::new(0.1, 0.05 + 0.1 * k as f32, 0.1);
            assert!((s.center - centre).length() < 1e-6, "{k}: {s:?}");
            assert!((s.radius_m - (0.15 + pad)).abs() < 1e-6, "{k}: {s:?}");
        }
        // Every interpolated point of the hairs (barycentric blend + offset) is inside a sphere.
        for w in [[1.0f32, 0.0, 0.0], [0.2, 0.3, 0.5], [0.0, 0.5, 0.5]] {
            for j in 0..=10 {
                let y = 0.02 * j as f32;
                let p = Vec3::new(0.2 * w[1], y, 0.2 * w[2]) + Vec3::new(0.006, 0.0, 0.0);
                assert!(spheres.iter().any(|s| s.center.distance(p) <= s.radius_m), "{p}");
            }
        }
        // A non-finite vertex gives no bounds, and such a triangle's hairs are kept even where
        // the others would be culled (here: all of it is behind the camera).
        let behind: Vec<[f32; 4]> = pos.iter().map(|p| [p[0], p[1], p[2] + 5.0, 1.0]).collect();
        let (_, f) = camera();
        let b = triangle_bounds(&behind, 3, &hairs, 0.0);
        assert_eq!(visible_hairs(&hairs, &b, &f, Vec3::ZERO), vec![false, false]);
        let mut bad = behind.clone();
        bad[4][0] = f32::NAN;
        let b = triangle_bounds(&bad, 3, &hairs, 0.0);
        assert!(b[1].is_none());
        assert_eq!(visible_hairs(&hairs, &b, &f, Vec3::ZERO), vec![true, true]);
    }

    #[test]
    fn a_hair_is_kept_when_any_of_its_spheres_is_in_view() {
        let (_, f) = camera();
        let hairs = [hair(0, [0, 1, 2], 0.0)];
        let far = BoundingSphere {
            center: Vec3::new(0.0, 0.0, 3.0),
            radius_m: 0.01,
        };
        let near = BoundingSphere {
            center: Vec3::ZERO,
            radius_m: 0.01,
        };
        let b = vec![Some(vec![far, far])];
        assert_eq!(visible_hairs(&hairs, &b, &f, Vec3::ZERO), vec![false]);
        let b = vec![Some(vec![far, near])];
        assert_eq!(visible_hairs(&hairs, &b, &f, Vec3::ZERO), vec![true]);
        // One sphere left of the view, one right of it (each outside, but not the same plane):
        // a line between them crosses the view, so the hair is kept.
        let left = BoundingSphere {
            center: Vec3::new(-0.5, 0.0, 0.0),
            radius_m: 0.01,
        };
        let right = BoundingSphere {
            center: Vec3::new(0.5, 0.0, 0.0),
            radius_m: 0.01,
        };
        assert!(outside(&f, &left, Vec3::ZERO) && outside(&f, &right, Vec3::ZERO));
        let b = vec![Some(vec![left, right])];
        assert_eq!(visible_hairs(&hairs, &b, &f, Vec3::ZERO), vec![true]);
        let b = vec![Some(vec![left, left])];
        assert_eq!(visible_hairs(&hairs, &b, &f, Vec3::ZERO), vec![false]);
    }

    #[test]
    fn flags_interpolate_once_collapse_once_and_keep_otherwise() {
        use HairWritten::*;
        let mut w = vec![Stale; 3];
        let mut flags = Vec::new();
        // First frame: visible hairs interpolated, the hidden one collapsed.
        let n = interpolation_flags(&[true, true, false], &mut w, true, &mut flags);
        assert_eq!(
            (n, flags.clone()),
            (3, vec![HAIR_INTERPOLATE, HAIR_INTERPOLATE, HAIR_COLLAPSE])
        );
        assert_eq!(w, vec![Current, Current, Collapsed]);
        // Nothing moved: no work.
        let n = interpolation_flags(&[true, true, false], &mut w, false, &mut flags);
        assert_eq!((n, flags.clone()), (0, vec![HAIR_KEEP; 3]));
        // Guides moved: visible hairs again, the collapsed one stays collapsed.
        let n = interpolation_flags(&[true, true, false], &mut w, true, &mut flags);
        assert_eq!(
            (n, flags.clone()),
            (2, vec![HAIR_INTERPOLATE, HAIR_INTERPOLATE, HAIR_KEEP])
        );
        // Camera turned: hair 0 leaves the view, hair 2 enters it; guides still.
        let n = interpolation_flags(&[false, true, true], &mut w, false, &mut flags);
        assert_eq!(
            (n, flags.clone()),
            (2, vec![HAIR_COLLAPSE, HAIR_KEEP, HAIR_INTERPOLATE])
        );
        assert_eq!(w, vec![Collapsed, Current, Current]);
        // The level of detail draws hair 0 alone: hair 2 is not dispatched and, once the
        // guides move, stale; hair 1 too. Drawn again later, both are interpolated afresh.
        let n = interpolation_flags(&[true], &mut w, true, &mut flags);
        assert_eq!((n, flags.clone()), (1, vec![HAIR_INTERPOLATE]));
        assert_eq!(w, vec![Current, Stale, Stale]);
        let n = interpolation_flags(&[true, true, true], &mut w, false, &mut flags);
        assert_eq!(
            (n, flags.clone()),
            (2, vec![HAIR_KEEP, HAIR_INTERPOLATE, HAIR_INTERPOLATE])
        );
    }
}
