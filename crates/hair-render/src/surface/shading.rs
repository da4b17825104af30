//! The f64 mirror of `shaders/render/surface_shading.glsl`: the character's surfaces, with
//! Penner's exact pre-integral where the shader reads the table (so the probe test measures
//! the table's error too).

use glam::DVec3;

use super::skin_lut::pre_integrated;
use super::SurfaceModel;

/// Skin's F0 (n = 1.4).
pub const SKIN_F0: f64 = 0.028;
/// Roughness of the skin's first specular lobe (alpha = roughness^2).
pub const SKIN_ROUGHNESS_0: f64 = 0.34;
/// Roughness of the second, wider lobe.
pub const SKIN_ROUGHNESS_1: f64 = 0.59;
/// Weight of the second lobe.
pub const SKIN_LOBE_1_WEIGHT: f64 = 0.15;
/// The cornea's F0 (n = 1.376).
pub const CORNEA_F0: f64 = 0.025;
/// The cornea's roughness.
pub const CORNEA_ROUGHNESS: f64 = 0.12;

/// What a surface point is shaded from (`SurfaceInputs` in the shader).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceInputs {
    /// Unit normal.
    pub n: DVec3,
    /// Unit vector toward the light.
    pub l: DVec3,
    /// Unit vector toward the eye.
    pub v: DVec3,
    /// Diffuse colour, linear RGB.
    pub albedo: [f64; 3],
    /// The specular mask times the surface's strength.
    pub specular: f64,
    /// Curvature 1/r (1/m).
    pub curvature_per_m: f64,
    /// The shadow toward the light (hair and head), 0..1.
    pub light_transmittance: f64,
    /// The share of the environment the hair lets through, 0..1.
    pub environment_visibility: f64,
}

/// Schlick's Fresnel.
pub fn schlick(f0: f64, cos_theta: f64) -> f64 {
    let m = 1.0 - cos_theta.clamp(0.0, 1.0);
    f0 + (1.0 - f0) * m.powi(5)
}

/// GGX specular BRDF times `N . L` (alpha = roughness^2, height-correlated Smith).
pub fn ggx_cos(n: DVec3, l: DVec3, v: DVec3, roughness: f64, f0: f64) -> f64 {
    let (ndl, ndv) = (n.dot(l), n.dot(v));
    if ndl <= 0.0 || ndv <= 0.0 {
        return 0.0;
    }
    let h = (l + v).normalize();
    let ndh = n.dot(h).max(0.0);
    let a2 = roughness.powi(4);
    let d = ndh * ndh * (a2 - 1.0) + 1.0;
    let distribution = a2 / (std::f64::consts::PI * d * d);
    let gv = ndl * (ndv * ndv * (1.0 - a2) + a2).sqrt();
    let gl = ndv * (ndl * ndl * (1.0 - a2) + a2).sqrt();
    distribution * (0.5 / (gv + gl).max(1e-300)) * schlick(f0, v.dot(h)) * ndl
}

/// Outgoing radiance of `model` at `s` under the key light's `irradiance` and the uniform
/// environment's `environment` radiance (RGB).
pub fn radiance(
    model: SurfaceModel,
    s: &SurfaceInputs,
    irradiance: [f64; 3],
    environment: [f64; 3],
) -> [f64; 3] {
    let ndl = s.n.dot(s.l);
    let (diffuse, specular, reflection) = match model {
        SurfaceModel::Skin => (
            pre_integrated(ndl, s.curvature_per_m),
            s.specular
                * ((1.0 - SKIN_LOBE_1_WEIGHT) * ggx_cos(s.n, s.l, s.v, SKIN_ROUGHNESS_0, SKIN_F0)
                    + SKIN_LOBE_1_WEIGHT * ggx_cos(s.n, s.l, s.v, SKIN_ROUGHNESS_1, SKIN_F0)),
            s.specular * schlick(SKIN_F0, s.n.dot(s.v)),
        ),
        SurfaceModel::Eye => (
            [ndl.max(0.0); 3],
            s.specular * ggx_cos(s.n, s.l, s.v, CORNEA_ROUGHNESS, CORNEA_F0),
            s.specular * schlick(CORNEA_F0, s.n.dot(s.v)),
        ),
        SurfaceModel::Lambert => ([ndl.max(0.0); 3], 0.0, 0.0),
    };
    std::array::from_fn(|c| {
        let lit = irradiance[c] * s.light_transmittance;
        let ambient = environment[c] * s.environment_visibility;
        s.albedo[c] / std::f64::consts::PI * diffuse[c] * lit
            + specular * lit
            + s.albedo[c] * ambient
            + reflection * ambient
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ggx_lobes_are_normalised() {
        // Directional albedo of the specular term without Fresnel (f0 = 1) is at most 1 and
        // close to it for a smooth lobe at normal view.
        let n = DVec3::Z;
        let v = DVec3::Z;
        for (roughness, low) in [(0.12, 0.97), (0.34, 0.9), (0.59, 0.75)] {
            // Viewed along the normal the lobe is symmetric about it: a 1D integral over theta.
            let steps = 200_000;
            let mut albedo = 0.0;
            for i in 0..steps {
                let theta = 0.5 * std::f64::consts::PI * (i as f64 + 0.5) / steps as f64;
                let l = DVec3::new(theta.sin(), 0.0, theta.cos());
                let d_omega =
                    std::f64::consts::TAU * theta.sin() * (0.5 * std::f64::consts::PI / steps as f64);
                albedo += ggx_cos(n, l, v, roughness, 1.0) * d_omega;
            }
            assert!(
                albedo <= 1.001 && albedo > low,
                "roughness {roughness}: albedo {albedo}"
            );
        }
    }

    #[test]
    fn lambert_is_the_path_tracers_skin() {
        let s = SurfaceInputs {
            n: DVec3::Z,
            l: DVec3::new(0.6, 0.0, 0.8),
            v: DVec3::Z,
            albedo: [0.5, 0.4, 0.3],
            specular: 1.0,
            curvature_per_m: 100.0,
            light_transmittance: 0.5,
            environment_visibility: 0.25,
        };
        let out = radiance(SurfaceModel::Lambert, &s, [2.0; 3], [0.4; 3]);
        for (got, a) in out.iter().zip(s.albedo) {
            let want = a / std::f64::consts::PI * 0.8 * 2.0 * 0.5 + a * 0.4 * 0.25;
            assert!((got - want).abs() < 1e-12);
        }
    }
}
