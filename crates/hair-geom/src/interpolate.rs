//! Render-hair interpolation after tessellation (the seed's order): each render hair blends three
//! smooth guides with barycentric weights and adds a small offset across the strand (f64
//! reference; mirrored in f32 by `shaders/geom/interpolate.comp`).
//!
//! For hair `h` with guides `(g0, g1, g2)`, weights `w` and tip offset `o` (metres), sample `j` of
//! `P`: `s = j / (P - 1)`; `X_k = smooth[g_k][j]`; position `sum w_k X_k.position`; tangent
//! `T = normalize(sum w_k X_k.tangent)` (fallback: `X_0.tangent`); final position
//! `+ s (o.x e1 + o.y e2)` with `e2 = T x e1`.
//!
//! The across-strand direction `e1` is set at the root and carried along the hair by projection
//! transport (a discrete rotation-minimising frame): at `j = 0`,
//! `e1 = normalize(a - (a . T) T)` with `a = X_1.position - X_0.position` (the root triangle's
//! edge; fallback `a = X_2.position - X_0.position`, then [`orthonormal_to`]); at `j > 0`,
//! `e1 = normalize(e1_prev - (e1_prev . T) T)` (fallback [`orthonormal_to`] when `T` turned onto
//! `e1_prev`, a 90-degree turn between two samples). So the offset turns only as fast as the
//! tangent does, and moves with the guides when the simulation moves them. (Building `e1` from
//! `X_1 - X_0` at every sample instead, as an earlier version did, swings it by up to 176 degrees
//! between consecutive samples in 9 % of the default groom's hairs, wherever the guide-to-guide
//! vector turns parallel to the hair: a visible kink of up to twice the offset.)

use glam::{DVec2, DVec3};

use crate::tessellate::SmoothVertex64;
use crate::{GeomError, RenderHairLayout};

/// One render-hair vertex (f64 reference of [`crate::gpu_layout::RenderVertex`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderVertex64 {
    /// Position, metres.
    pub position: DVec3,
    /// Parameter along the hair: 0 at the root, 1 at the tip.
    pub s: f64,
    /// Unit tangent.
    pub tangent: DVec3,
    /// Index of the render hair.
    pub hair_id: u32,
}

/// Squared length (m^2) below which a frame vector falls back (shared with the shader).
pub const FRAME_EPS_M2: f64 = 1e-12;

/// Squared sine of the angle between the transported `e1` and the new tangent below which the
/// transport falls back to [`orthonormal_to`] (shared with the shader).
pub const TRANSPORT_EPS: f64 = 1e-12;

/// A unit vector perpendicular to unit `t` (Duff et al. 2017 branchless basis; shared with the
/// shader so the fallback is identical).
pub fn orthonormal_to(t: DVec3) -> DVec3 {
    let sign = if t.z >= 0.0 { 1.0 } else { -1.0 };
    let a = -1.0 / (sign + t.z);
    let b = t.x * t.y * a;
    DVec3::new(1.0 + sign * t.x * t.x * a, sign * b, -sign * t.x)
}

/// Interpolates one render vertex from three smooth guide samples. `e1_prev` is the previous
/// vertex's across-strand direction (`None` at the root); returns the vertex and its `e1`.
pub fn interpolate_vertex(
    x: [&SmoothVertex64; 3],
    w: [f64; 3],
    offset_tip_m: DVec2,
    s: f64,
    hair_id: u32,
    e1_prev: Option<DVec3>,
) -> (RenderVertex64, DVec3) {
    let position = x[0].position * w[0] + x[1].position * w[1] + x[2].position * w[2];
    let tsum = x[0].tangent * w[0] + x[1].tangent * w[1] + x[2].tangent * w[2];
    let tangent = if tsum.length_squared() > FRAME_EPS_M2 {
        tsum.normalize()
    } else {
        x[0].tangent
    };
    let perp = |a: DVec3| a - tangent * a.dot(tangent);
    let e1 = match e1_prev {
        Some(prev) => {
            let q = perp(prev);
            if q.length_squared() > TRANSPORT_EPS {
                q.normalize()
            } else {
                orthonormal_to(tangent)
            }
        }
        None => {
            let e1a = perp(x[1].position - x[0].position);
            let e1b = perp(x[2].position - x[0].position);
            if e1a.length_squared() > FRAME_EPS_M2 {
                e1a.normalize()
            } else if e1b.length_squared() > FRAME_EPS_M2 {
                e1b.normalize()
            } else {
                orthonormal_to(tangent)
            }
        }
    };
    let e2 = tangent.cross(e1);
    let v = RenderVertex64 {
        position: position + (e1 * offset_tip_m.x + e2 * offset_tip_m.y) * s,
        s,
        tangent,
        hair_id,
    };
    (v, e1)
}

/// Interpolates all render hairs: `smooth` holds `guide_count * points_per_hair` samples,
/// guide-major. Output is hair-major, `points_per_hair` per hair.
pub fn interpolate_ref(
    smooth: &[SmoothVertex64],
    guide_count: usize,
    points_per_hair: usize,
    layout: &RenderHairLayout,
) -> Result<Vec<RenderVertex64>, GeomError> {
    let every: Vec<u32> = (0..points_per_hair as u32).collect();
    interpolate_ref_sampled(smooth, guide_count, points_per_hair, &every, layout)
}

/// [`interpolate_ref`] at a curve level of detail: each hair's vertices at the smooth samples
/// `kept` (increasing, clamped below `points_per_hair`; [`crate::curve_lod`]), each exactly the
/// full-detail vertex (the across-strand frame is carried through every sample).
pub fn interpolate_ref_sampled(
    smooth: &[SmoothVertex64],
    guide_count: usize,
    points_per_hair: usize,
    kept: &[u32],
    layout: &RenderHairLayout,
) -> Result<Vec<RenderVertex64>, GeomError> {
    if points_per_hair < 2 || smooth.len() != guide_count * points_per_hair {
        return Err(GeomError::InvalidInput {
            what: format!(
                "interpolate: {} smooth samples for {guide_count} guides x {points_per_hair} points",
                smooth.len()
            ),
        });
    }
    if kept.len() < 2 {
        return Err(GeomError::InvalidInput {
            what: format!("interpolate: {} kept samples (at least 2)", kept.len()),
        });
    }
    let mut out = Vec::with_capacity(layout.hairs.len() * kept.len());
    for (h, hair) in layout.hairs.iter().enumerate() {
        if let Some(&g) = hair.guides.iter().find(|&&g| g as usize >= guide_count) {
            return Err(GeomError::InvalidInput {
                what: format!("hair {h}: guide index {g} >= guide count {guide_count}"),
            });
        }
        let w = hair.weights.map(f64::from);
        let o = hair.offset_tip_m.as_dvec2();
        let mut e1 = None;
        let mut next = kept
            .iter()
            .map(|&j| (j as usize).min(points_per_hair - 1))
            .peekable();
        for j in 0..points_per_hair {
            let x = hair.guides.map(|g| &smooth[g as usize * points_per_hair + j]);
            let s = j as f64 / (points_per_hair - 1) as f64;
            let (v, e) = interpolate_vertex(x, w, o, s, h as u32, e1);
            e1 = Some(e);
            if next.next_if(|&k| k <= j).is_some() {
                out.push(v);
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scalp_triangulation::RenderHair;

    fn sv(p: DVec3, t: DVec3) -> SmoothVertex64 {
        SmoothVertex64 {
            position: p,
            u: 0.0,
            tangent: t,
        }
    }

    #[test]
    fn weights_blend_positions_and_offset_is_perpendicular() {
        let t = DVec3::NEG_Y;
        let x = [sv(DVec3::ZERO, t), sv(DVec3::X, t), sv(DVec3::Z, t)];
        let w = [0.5, 0.25, 0.25];
        let (v, _) = interpolate_vertex([&x[0], &x[1], &x[2]], w, DVec2::ZERO, 0.5, 7, None);
        // Hand value: 0.25 X + 0.25 Z.
        assert!(v.position.distance(DVec3::new(0.25, 0.0, 0.25)) < 1e-15);
        assert_eq!((v.tangent, v.hair_id), (t, 7));
        // e1 = X (guide 1 - guide 0), e2 = T x e1 = -Y x X = +Z; offset (0.02, 0.01) at s = 0.5.
        let (v, _) = interpolate_vertex(
            [&x[0], &x[1], &x[2]],
            [1.0, 0.0, 0.0],
            DVec2::new(0.02, 0.01),
            0.5,
            0,
            None,
        );
        assert!(
            v.position.distance(DVec3::new(0.01, 0.0, 0.005)) < 1e-15,
            "{}",
            v.position
        );
    }

    #[test]
    fn coincident_guides_do_not_nan() {
        let t = DVec3::new(0.0, 0.0, -1.0);
        let x = sv(DVec3::ONE, t);
        let (v, _) = interpolate_vertex([&x, &x, &x], [0.2, 0.3, 0.5], DVec2::new(0.01, 0.0), 1.0, 0, None);
        assert!(v.position.is_finite() && v.tangent.is_finite());
        // The fallback frame is perpendicular to T and the offset has its full 1 cm length.
        let d = v.position - DVec3::ONE;
        println!("fallback offset {d}");
        assert!(d.dot(t).abs() < 1e-15 && (d.length() - 0.01).abs() < 1e-15);
        for t in [DVec3::X, DVec3::NEG_Z, DVec3::new(0.3, -0.4, 0.5).normalize()] {
            let e = orthonormal_to(t);
            assert!(e.dot(t).abs() < 1e-15 && (e.length() - 1.0).abs() < 1e-15);
        }
    }

    #[test]
    fn interpolate_ref_layout_and_errors() {
        // Two straight vertical guides of 3 samples.
        let mk = |x: f64| (0..3).map(move |j| sv(DVec3::new(x, -(j as f64), 0.0), DVec3::NEG_Y));
        let smooth: Vec<_> = mk(0.0).chain(mk(1.0)).collect();
        let layout = RenderHairLayout {
            hairs: vec![RenderHair {
                triangle: 0,
                guides: [0, 1, 1],
                weights: [0.5, 0.5, 0.0],
                offset_tip_m: glam::Vec2::ZERO,
            }],
        };
        let v = interpolate_ref(&smooth, 2, 3, &layout).unwrap();
        assert_eq!(v.len(), 3);
        assert_eq!(v.iter().map(|x| x.s).collect::<Vec<_>>(), vec![0.0, 0.5, 1.0]);
        assert!(v[2].position.distance(DVec3::new(0.5, -2.0, 0.0)) < 1e-15);
        let bad = RenderHairLayout {
            hairs: vec![RenderHair {
                guides: [0, 1, 5],
                ..layout.hairs[0]
            }],
        };
        assert!(interpolate_ref(&smooth, 2, 3, &bad).is_err());
        assert!(interpolate_ref(&smooth, 3, 3, &layout).is_err());
    }

    #[test]
    fn transported_frame_stays_normal_to_a_planar_hair() {
        // A planar hair (z = 0) bending from -Y through +X to -X: p(th) = R (1 - cos th, -sin th, 0)
        // for th in [0, 0.85 pi]. Guide 1 is guide 0 moved by +X, so at the root (T = -Y) e1 = +X
        // and e2 = T x e1 = +Z. A rotation-minimising frame keeps the plane's normal fixed, so
        // e2 = +Z at every sample and the offset (0, o_y) displaces the hair by s o_y Z. (Taking
        // e1 from X_1 - X_0 at every sample would flip e2 to -Z once T passes +X.)
        let r = 0.1;
        let arc: Vec<DVec3> = (0..7)
            .map(|k| {
                let th = 0.85 * std::f64::consts::PI * k as f64 / 6.0;
                DVec3::new(r * (1.0 - th.cos()), -r * th.sin(), 0.0)
            })
            .collect();
        let shifted = |d: DVec3| arc.iter().map(|p| *p + d).collect::<Vec<_>>();
        let guides: Vec<DVec3> = [arc.clone(), shifted(DVec3::X * 0.01), shifted(DVec3::Z * 0.01)].concat();
        let smooth = crate::tessellate::tessellate_ref(&guides, 7, 5).unwrap();
        let layout = RenderHairLayout {
            hairs: vec![RenderHair {
                triangle: 0,
                guides: [0, 1, 2],
                weights: [1.0, 0.0, 0.0],
                offset_tip_m: glam::Vec2::new(0.0, 1.0 / 256.0), // exact in f32
            }],
        };
        let v = interpolate_ref(&smooth, 3, 30, &layout).unwrap();
        let worst = v
            .iter()
            .zip(&smooth[..30])
            .map(|(v, x)| (v.position - x.position).distance(DVec3::Z * v.s / 256.0))
            .fold(0.0, f64::max);
        let turned = v.iter().map(|v| v.tangent.x).fold(f64::MIN, f64::max);
        println!("planar arc: max |offset - s o_y Z| {worst:.2e} m; tangent reaches x = {turned:.3}");
        assert!(
            turned > 0.999,
            "the hair must turn through +X for the case to mean anything"
        );
        assert!(worst < 1e-15);
    }
}
