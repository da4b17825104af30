//! Guide tessellation: each n-vertex guide becomes n - 1 cubic Bezier segments with Catmull-Rom
//! tangents, sampled uniformly in the global curve parameter (f64 reference; mirrored in f32 by
//! `shaders/geom/tessellate.comp`).
//!
//! Segment `i` joins `p_i` and `p_{i+1}` with control points `b0 = p_i`, `b1 = p_i + m_i / 3`,
//! `b2 = p_{i+1} - m_{i+1} / 3`, `b3 = p_{i+1}`; tangents `m_i = (p_{i+1} - p_{i-1}) / 2`, one-sided
//! at the ends (`m_0 = p_1 - p_0`, `m_{n-1} = p_{n-1} - p_{n-2}`). The curve interpolates every guide
//! vertex with a continuous tangent. A hair has `P = (n - 1) * points_per_segment` samples at
//! `u_j = (n - 1) j / (P - 1)`, so sample 0 is the root and sample P - 1 the tip; segment
//! `i = min(floor(u), n - 2)`, local `t = u - i`.

use glam::DVec3;

use crate::{GeomError, GuideHairs};

/// One tessellated guide sample (f64 reference).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmoothVertex64 {
    /// Position, metres.
    pub position: DVec3,
    /// Global curve parameter u in [0, n - 1].
    pub u: f64,
    /// Unit tangent (direction of d position / du; see [`eval_guide_curve`] for the fallbacks).
    pub tangent: DVec3,
}

/// Squared derivative length (m^2) below which the tangent falls back (shared with the shader).
pub const TANGENT_EPS_M2: f64 = 1e-12;

fn tangent_at(p: &[DVec3], i: usize) -> DVec3 {
    let n = p.len();
    if i == 0 {
        p[1] - p[0]
    } else if i == n - 1 {
        p[n - 1] - p[n - 2]
    } else {
        (p[i + 1] - p[i - 1]) * 0.5
    }
}

/// Bezier control points of segment `i` of guide `p`.
pub fn segment_controls(p: &[DVec3], i: usize) -> [DVec3; 4] {
    let (m0, m1) = (tangent_at(p, i), tangent_at(p, i + 1));
    [p[i], p[i] + m0 / 3.0, p[i + 1] - m1 / 3.0, p[i + 1]]
}

/// Position, derivative d/du and unit tangent of guide `p` (at least 2 vertices) at global
/// parameter `u` (clamped to [0, n - 1]). Tangent fallbacks for a vanishing derivative: the
/// segment chord `b3 - b0`, then -Y (a collapsed guide hangs down).
pub fn eval_guide_curve(p: &[DVec3], u: f64) -> (DVec3, DVec3, DVec3) {
    let segs = p.len() - 1;
    let u = u.clamp(0.0, segs as f64);
    let i = (u.floor() as usize).min(segs - 1);
    let t = u - i as f64;
    let [b0, b1, b2, b3] = segment_controls(p, i);
    let s = 1.0 - t;
    let pos = b0 * (s * s * s) + b1 * (3.0 * s * s * t) + b2 * (3.0 * s * t * t) + b3 * (t * t * t);
    let deriv = ((b1 - b0) * (s * s) + (b2 - b1) * (2.0 * s * t) + (b3 - b2) * (t * t)) * 3.0;
    let chord = b3 - b0;
    let tangent = if deriv.length_squared() > TANGENT_EPS_M2 {
        deriv.normalize()
    } else if chord.length_squared() > TANGENT_EPS_M2 {
        chord.normalize()
    } else {
        DVec3::NEG_Y
    };
    (pos, deriv, tangent)
}

/// Guide positions widened to f64, guide-major.
pub fn guides_f64(g: &GuideHairs) -> Vec<DVec3> {
    g.positions.iter().map(|p| p.as_dvec3()).collect()
}

/// Tessellates all guides (`positions` guide-major, `vertices_per_guide` each) into
/// `(n - 1) * points_per_segment` samples per guide, guide-major.
pub fn tessellate_ref(
    positions: &[DVec3],
    vertices_per_guide: usize,
    points_per_segment: usize,
) -> Result<Vec<SmoothVertex64>, GeomError> {
    let n = vertices_per_guide;
    if n < 2 || points_per_segment < 1 || !positions.len().is_multiple_of(n) {
        return Err(GeomError::InvalidInput {
            what: format!(
                "tessellate: {} positions, {n} vertices per guide, {points_per_segment} points per \
                 segment (need n >= 2, points >= 1, positions a multiple of n)",
                positions.len()
            ),
        });
    }
    let pts = (n - 1) * points_per_segment;
    let mut out = Vec::with_capacity(positions.len() / n * pts);
    for guide in positions.chunks_exact(n) {
        for j in 0..pts {
            let u = if pts > 1 {
                ((n - 1) * j) as f64 / (pts - 1) as f64
            } else {
                0.0
            };
            let (position, _, tangent) = eval_guide_curve(guide, u);
            out.push(SmoothVertex64 { position, u, tangent });
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parabola() -> Vec<DVec3> {
        (0..7)
            .map(|k| DVec3::new(k as f64, (k * k) as f64, 0.0))
            .collect()
    }

    #[test]
    fn passes_through_every_guide_vertex() {
        let p: Vec<DVec3> = (0..7)
            .map(|k| DVec3::new((k as f64 * 0.7).sin(), -0.05 * k as f64, (k as f64).cos() * 0.02))
            .collect();
        let mut worst = 0.0f64;
        for (k, pk) in p.iter().enumerate() {
            worst = worst.max(eval_guide_curve(&p, k as f64).0.distance(*pk));
        }
        // And the grid's end samples are the root and tip.
        let s = tessellate_ref(&p, 7, 5).unwrap();
        println!("max |curve(k) - p_k| = {worst:.2e}; {} samples", s.len());
        assert!(worst < 1e-12);
        assert_eq!(s.len(), 30);
        assert!(s[0].position.distance(p[0]) < 1e-12 && s[29].position.distance(p[6]) < 1e-12);
        assert_eq!((s[0].u, s[29].u), (0.0, 6.0));
    }

    #[test]
    fn tangent_continuous_at_joints() {
        let p: Vec<DVec3> = (0..7)
            .map(|k| DVec3::new(k as f64, ((k * 7) % 5) as f64, (k % 2) as f64))
            .collect();
        let mut worst = 0.0f64;
        for i in 1..6 {
            // Closed form: both one-sided derivatives equal m_i = (p_{i+1} - p_{i-1}) / 2.
            let m = (p[i + 1] - p[i - 1]) / 2.0;
            let left = {
                let [_, _, b2, b3] = segment_controls(&p, i - 1);
                (b3 - b2) * 3.0
            };
            let (_, right, _) = eval_guide_curve(&p, i as f64);
            worst = worst.max(left.distance(m)).max(right.distance(m));
        }
        println!("max joint derivative mismatch {worst:.2e}");
        assert!(worst < 1e-12);
    }

    #[test]
    fn straight_guide_gives_straight_curve() {
        let dir = DVec3::new(1.0, -2.0, 0.5).normalize();
        // Even spacing: on the line, tangent exactly along it.
        let p: Vec<DVec3> = (0..7).map(|k| dir * (0.05 * k as f64)).collect();
        let s = tessellate_ref(&p, 7, 5).unwrap();
        let off = s
            .iter()
            .map(|v| (v.position - dir * v.position.dot(dir)).length())
            .fold(0.0, f64::max);
        let tan = s.iter().map(|v| v.tangent.distance(dir)).fold(0.0, f64::max);
        println!("straight, even: max off-line {off:.2e}, max tangent error {tan:.2e}");
        assert!(off < 1e-12 && tan < 1e-12);
        // Uneven spacing stays on the line, but uniform Catmull-Rom may overshoot and double
        // back (0.30 -> 0.32 here), so the tangent is only parallel to the line.
        let p: Vec<DVec3> = [0.0, 0.1, 0.15, 0.3, 0.32, 0.5, 0.6]
            .iter()
            .map(|&s| dir * s)
            .collect();
        let s = tessellate_ref(&p, 7, 5).unwrap();
        let off = s
            .iter()
            .map(|v| (v.position - dir * v.position.dot(dir)).length())
            .fold(0.0, f64::max);
        let par = s
            .iter()
            .map(|v| 1.0 - v.tangent.dot(dir).abs())
            .fold(0.0, f64::max);
        println!("straight, uneven: max off-line {off:.2e}, max 1 - |T.dir| {par:.2e}");
        assert!(off < 1e-12 && par < 1e-12);
    }

    #[test]
    fn hand_computed_parabola() {
        let p = parabola();
        // Segment 1 by hand: m1 = (1, 2), m2 = (1, 4); b = (1,1), (4/3, 5/3), (5/3, 8/3), (2, 4);
        // at t = 1/2: (b0 + 3 b1 + 3 b2 + b3) / 8 = (1.5, 2.25).
        let (q, _, _) = eval_guide_curve(&p, 1.5);
        assert!(q.distance(DVec3::new(1.5, 2.25, 0.0)) < 1e-12, "{q}");
        // Interior segments reproduce x = u, y = u^2 exactly (Hermite is exact for quadratics
        // when the tangents are the exact derivatives, as central differences are here).
        let mut worst = 0.0f64;
        for j in 0..=100 {
            let u = 1.0 + 4.0 * j as f64 / 100.0;
            let (q, d, _) = eval_guide_curve(&p, u);
            worst = worst
                .max(q.distance(DVec3::new(u, u * u, 0.0)))
                .max(d.distance(DVec3::new(1.0, 2.0 * u, 0.0)));
        }
        println!("parabola interior max error {worst:.2e}");
        assert!(worst < 1e-12);
    }

    #[test]
    fn degenerate_guide_has_finite_unit_tangents() {
        let p = vec![DVec3::ONE; 7];
        let s = tessellate_ref(&p, 7, 5).unwrap();
        assert!(s
            .iter()
            .all(|v| v.tangent == DVec3::NEG_Y && v.position.distance(DVec3::ONE) < 1e-12));
        // A zero-length first segment falls back to a finite unit tangent too.
        let mut p: Vec<DVec3> = (0..7).map(|k| DVec3::new(0.0, -(k as f64), 0.0)).collect();
        p[1] = p[0];
        let s = tessellate_ref(&p, 7, 5).unwrap();
        assert!(s.iter().all(|v| (v.tangent.length() - 1.0).abs() < 1e-12));
        assert!(tessellate_ref(&p, 6, 5).is_err());
    }
}
