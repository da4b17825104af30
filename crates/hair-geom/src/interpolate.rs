//! Render-hair interpolation after tessellation (the seed's order): each render hair blends three
//! smooth guides with barycentric weights and adds a small offset across the strand (f64
//! reference; mirrored in f32 by `shaders/geom/interpolate.comp`).
//!
//! For hair `h` with guides `(g0, g1, g2)`, weights `w` and tip offset `o` (metres), sample `j` of
//! `P`: `s = j / (P - 1)`; `X_k = smooth[g_k][j]`; position `sum w_k X_k.position`; tangent
//! `T = normalize(sum w_k X_k.tangent)` (fallback: `X_0.tangent`); the across-strand frame
//! `e1 = normalize(a - (a . T) T)` with `a = X_1.position - X_0.position` (fallback
//! `a = X_2.position - X_0.position`, then [`orthonormal_to`]), `e2 = T x e1`; final position
//! `+ s (o.x e1 + o.y e2)`. The frame is built from the guides themselves, so it moves with them
//! when the simulation moves the head.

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

/// A unit vector perpendicular to unit `t` (Duff et al. 2017 branchless basis; shared with the
/// shader so the fallback is identical).
pub fn orthonormal_to(t: DVec3) -> DVec3 {
    let sign = if t.z >= 0.0 { 1.0 } else { -1.0 };
    let a = -1.0 / (sign + t.z);
    let b = t.x * t.y * a;
    DVec3::new(1.0 + sign * t.x * t.x * a, sign * b, -sign * t.x)
}

/// Interpolates one render vertex from three smooth guide samples.
pub fn interpolate_vertex(
    x: [&SmoothVertex64; 3],
    w: [f64; 3],
    offset_tip_m: DVec2,
    s: f64,
    hair_id: u32,
) -> RenderVertex64 {
    let position = x[0].position * w[0] + x[1].position * w[1] + x[2].position * w[2];
    let tsum = x[0].tangent * w[0] + x[1].tangent * w[1] + x[2].tangent * w[2];
    let tangent = if tsum.length_squared() > FRAME_EPS_M2 {
        tsum.normalize()
    } else {
        x[0].tangent
    };
    let perp = |a: DVec3| a - tangent * a.dot(tangent);
    let e1a = perp(x[1].position - x[0].position);
    let e1b = perp(x[2].position - x[0].position);
    let e1 = if e1a.length_squared() > FRAME_EPS_M2 {
        e1a.normalize()
    } else if e1b.length_squared() > FRAME_EPS_M2 {
        e1b.normalize()
    } else {
        orthonormal_to(tangent)
    };
    let e2 = tangent.cross(e1);
    RenderVertex64 {
        position: position + (e1 * offset_tip_m.x + e2 * offset_tip_m.y) * s,
        s,
        tangent,
        hair_id,
    }
}

/// Interpolates all render hairs: `smooth` holds `guide_count * points_per_hair` samples,
/// guide-major. Output is hair-major, `points_per_hair` per hair.
pub fn interpolate_ref(
    smooth: &[SmoothVertex64],
    guide_count: usize,
    points_per_hair: usize,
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
    let mut out = Vec::with_capacity(layout.hairs.len() * points_per_hair);
    for (h, hair) in layout.hairs.iter().enumerate() {
        if let Some(&g) = hair.guides.iter().find(|&&g| g as usize >= guide_count) {
            return Err(GeomError::InvalidInput {
                what: format!("hair {h}: guide index {g} >= guide count {guide_count}"),
            });
        }
        let w = hair.weights.map(f64::from);
        let o = hair.offset_tip_m.as_dvec2();
        for j in 0..points_per_hair {
            let x = hair.guides.map(|g| &smooth[g as usize * points_per_hair + j]);
            let s = j as f64 / (points_per_hair - 1) as f64;
            out.push(interpolate_vertex(x, w, o, s, h as u32));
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
        let v = interpolate_vertex([&x[0], &x[1], &x[2]], w, DVec2::ZERO, 0.5, 7);
        // Hand value: 0.25 X + 0.25 Z.
        assert!(v.position.distance(DVec3::new(0.25, 0.0, 0.25)) < 1e-15);
        assert_eq!((v.tangent, v.hair_id), (t, 7));
        // e1 = X (guide 1 - guide 0), e2 = T x e1 = -Y x X = +Z; offset (0.02, 0.01) at s = 0.5.
        let v = interpolate_vertex(
            [&x[0], &x[1], &x[2]],
            [1.0, 0.0, 0.0],
            DVec2::new(0.02, 0.01),
            0.5,
            0,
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
        let v = interpolate_vertex([&x, &x, &x], [0.2, 0.3, 0.5], DVec2::new(0.01, 0.0), 1.0, 0);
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
}
