//! GPU-side parameter block shared by `shaders/render/marschner.glsl`,
//! `marschner_lut.comp` and `marschner_lut_sample.glsl`.

use bytemuck::{Pod, Zeroable};

use super::lut::{LutError, LutVariant};
use super::params::MarschnerParams;
use super::reference::ENERGY_SCALE;

/// `MarschnerGpuParams` in GLSL; every member is a 16-byte vector, so the std140 and std430 layouts
/// are identical (96 bytes, no padding). Used as the push-constant block of `marschner_lut.comp`
/// and passed by value to `marschner_analytic()`.
///
/// ```glsl
/// struct MarschnerGpuParams {
///     vec4  sigma_a_eta; // offset  0: xyz = σ_a per unit radius (RGB), w = η
///     vec4  alpha;       // offset 16: α_R, α_TT, α_TRT (rad), w unused
///     vec4  beta;        // offset 32: β_R, β_TT, β_TRT (rad), w unused
///     vec4  strength;    // offset 48: s_R, s_TT, s_TRT, w = ENERGY_SCALE (0.5)
///     vec4  caustic;     // offset 64: w_c (rad), Δη', k_G, Δh_M
///     uvec4 lut;         // offset 80: M size, N size, variant (0 sine, 1 angle), unused
/// };
/// ```
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct MarschnerGpuParams {
    /// xyz = σ_a per unit radius (RGB), w = η.
    pub sigma_a_eta: [f32; 4],
    /// α_R, α_TT, α_TRT in radians, w = 0.
    pub alpha: [f32; 4],
    /// β_R, β_TT, β_TRT in radians, w = 0.
    pub beta: [f32; 4],
    /// s_R, s_TT, s_TRT, w = [`ENERGY_SCALE`].
    pub strength: [f32; 4],
    /// Glint width w_c (rad), fade Δη', glint scale k_G, Δh_M.
    pub caustic: [f32; 4],
    /// M table size, N table size, [`LutVariant::gpu_code`], 0.
    pub lut: [u32; 4],
}

impl MarschnerParams {
    /// Converts validated parameters, plus the table sizes and variant the compute shader should
    /// write, to the GPU block.
    pub fn to_gpu(
        &self,
        m_size: u32,
        n_size: u32,
        variant: LutVariant,
    ) -> Result<MarschnerGpuParams, LutError> {
        self.validate()?;
        for (table, size) in [("M", m_size), ("N", n_size)] {
            if !(2..=4096).contains(&size) {
                return Err(LutError::BadSize {
                    table,
                    size: size as usize,
                });
            }
        }
        let lobe = |v: [f64; 3], w: f64| [v[0] as f32, v[1] as f32, v[2] as f32, w as f32];
        let c = &self.caustic;
        Ok(MarschnerGpuParams {
            sigma_a_eta: lobe(self.sigma_a_per_radius, self.eta),
            alpha: lobe(self.alpha_rad.to_array(), 0.0),
            beta: lobe(self.beta_rad.to_array(), 0.0),
            strength: lobe(self.strength.to_array(), ENERGY_SCALE),
            caustic: [
                c.glint_width_rad as f32,
                c.fade_eta as f32,
                c.glint_scale as f32,
                c.max_delta_h as f32,
            ],
            lut: [m_size, n_size, variant.gpu_code(), 0],
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::{offset_of, size_of};

    #[test]
    fn layout_matches_the_glsl_block() {
        assert_eq!(size_of::<MarschnerGpuParams>(), 96);
        assert_eq!(offset_of!(MarschnerGpuParams, sigma_a_eta), 0);
        assert_eq!(offset_of!(MarschnerGpuParams, alpha), 16);
        assert_eq!(offset_of!(MarschnerGpuParams, beta), 32);
        assert_eq!(offset_of!(MarschnerGpuParams, strength), 48);
        assert_eq!(offset_of!(MarschnerGpuParams, caustic), 64);
        assert_eq!(offset_of!(MarschnerGpuParams, lut), 80);
        // Fits the 128-byte push-constant minimum of Vulkan.
        const { assert!(size_of::<MarschnerGpuParams>() <= 128) };
    }

    #[test]
    fn conversion_places_each_parameter() {
        let p = MarschnerParams::default();
        let g = p.to_gpu(64, 128, LutVariant::Angle).unwrap();
        assert_eq!(g.sigma_a_eta, [0.12, 0.22, 0.40, 1.55]);
        assert_eq!(g.alpha[0], p.alpha_rad.r as f32);
        assert_eq!(g.beta[2], p.beta_rad.trt as f32);
        assert_eq!(g.strength[3], 0.5);
        assert_eq!(g.caustic[1], 0.3);
        assert_eq!(g.lut, [64, 128, 1, 0]);
        assert!(matches!(
            p.to_gpu(1, 64, LutVariant::Sine),
            Err(LutError::BadSize { table: "M", .. })
        ));
        let mut bad = p;
        bad.strength.tt = -1.0;
        assert!(bad.to_gpu(64, 64, LutVariant::Sine).is_err());
    }
}
