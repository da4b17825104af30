//! The hair's occlusion of the environment on the character's surfaces, the f64 mirror of
//! `shaders/render/surface_occlusion.glsl`: five directions of the cosine-weighted hemisphere,
//! each walked through the hair density the shadow structure holds (the change of its opacity
//! along the light ray), averaged as transmittances.

use glam::DVec3;

/// Half the span over which the density is read along the light ray (m).
pub const DENSITY_HALF_STEP_M: f64 = 0.004;
/// Where along each direction the walk reads the density (m), and the length each sample stands
/// for: 6 cm in all, the depth a groom hangs over the skin, in two samples (four cost the
/// surfaces 60 ms a frame on lavapipe at 640x480).
pub const WALK: [(f64, f64); 2] = [(0.012, 0.024), (0.042, 0.036)];
/// Sine and cosine of the four tilted directions' angle from the normal (55 degrees: with the
/// normal, an equal-weight quadrature of the cosine-weighted hemisphere).
pub const TILT: (f64, f64) = (0.819, 0.574);

/// The hair's transmittance of a uniform environment at `p` (unit normal `n`), `opacity(q)`
/// being the hair's opacity (m) between the light and `q` (`osm_hair_opacity`), `kappa_per_m`
/// its extinction and `toward_light` the unit light direction.
pub fn hair_visibility(
    opacity: impl Fn(DVec3) -> f64,
    kappa_per_m: f64,
    p: DVec3,
    n: DVec3,
    toward_light: DVec3,
) -> f64 {
    let density = |q: DVec3| {
        let deeper = opacity(q - toward_light * DENSITY_HALF_STEP_M);
        let nearer = opacity(q + toward_light * DENSITY_HALF_STEP_M);
        kappa_per_m * (deeper - nearer).max(0.0) / (2.0 * DENSITY_HALF_STEP_M)
    };
    let t = if n.y.abs() < 0.9 {
        n.cross(DVec3::Y)
    } else {
        n.cross(DVec3::X)
    }
    .normalize();
    let b = n.cross(t);
    let (s, c) = TILT;
    let dirs = [n, n * c + t * s, n * c - t * s, n * c + b * s, n * c - b * s];
    dirs.iter()
        .map(|&d| {
            let depth: f64 = WALK.iter().map(|&(at, len)| density(p + d * at) * len).sum();
            (-depth).exp()
        })
        .sum::<f64>()
        / dirs.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_uniform_slab_above_is_seen_through_its_optical_depth() {
        // Hair of optical depth 1 per cm filling y in [0.01, 0.03] m, the light straight above:
        // the opacity from the light is the slab's chord above q.
        let kappa = 1500.0;
        let per_m = 100.0 / kappa;
        let opacity = |q: DVec3| per_m * (0.03 - q.y.clamp(0.01, 0.03));
        // No hair: everything visible.
        assert_eq!(
            hair_visibility(|_| 0.0, kappa, DVec3::ZERO, DVec3::Y, DVec3::Y),
            1.0
        );
        // Looking up through it: along the normal the sample at 1.2 cm (2.4 cm long) lies in
        // the slab, so exp(-100 * 0.024) for that direction.
        let v = hair_visibility(opacity, kappa, DVec3::ZERO, DVec3::Y, DVec3::Y);
        assert!(v < 0.1, "{v}");
        // Facing away from it: the walk never enters the slab.
        let v = hair_visibility(opacity, kappa, DVec3::ZERO, -DVec3::Y, DVec3::Y);
        assert!((v - 1.0).abs() < 1e-12, "{v}");
    }
}
