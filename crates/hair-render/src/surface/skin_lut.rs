//! Pre-integrated skin scattering (Penner and Borshukov, "Pre-Integrated Skin Shading", GPU Pro
//! 2, 2011): light arriving at angle theta on a ring of radius r, diffused through skin's
//! profile R, leaves as `D(theta, 1/r) = int cos+(theta + x) R(2 r sin(x / 2)) dx / int
//! R(2 r sin(x / 2)) dx`. Skin's R is d'Eon and Luebke's sum of six Gaussians (GPU Gems 3,
//! chapter 14). [`pre_integrated`] is the f64 reference; [`SkinLut`] tabulates it over
//! `N . L` and curvature for `shaders/render/surface_shading.glsl`.

use std::sync::{Arc, OnceLock};

use rayon::prelude::*;
use vk_core::access::AccessType;
use vk_core::{vk, Context, Image};

/// d'Eon and Luebke's fit of skin's diffusion profile: (variance in mm^2, weight per RGB
/// channel). Each channel's weights sum to 1.
pub const SKIN_PROFILE: [(f64, [f64; 3]); 6] = [
    (0.0064, [0.233, 0.455, 0.649]),
    (0.0484, [0.100, 0.336, 0.344]),
    (0.187, [0.118, 0.198, 0.0]),
    (0.567, [0.113, 0.007, 0.007]),
    (1.99, [0.358, 0.004, 0.0]),
    (7.41, [0.078, 0.0, 0.0]),
];

/// Curvature (1/m) of the table's last row: a 4 mm radius, the tightest skin curve the table
/// resolves (the nose's wings, the lids); sharper curves read that row.
pub const SKIN_LUT_MAX_CURVATURE_PER_M: f64 = 250.0;
/// Columns of the table, over `N . L` from -1 to 1 (texel centres at the ends).
pub const SKIN_LUT_NDL_TEXELS: u32 = 64;
/// Rows of the table, over curvature from 0 to [`SKIN_LUT_MAX_CURVATURE_PER_M`].
pub const SKIN_LUT_CURVATURE_TEXELS: u32 = 32;

/// The radial diffusion profile at distance `r_mm` (1/mm^2 per channel).
pub fn profile(r_mm: f64) -> [f64; 3] {
    let mut out = [0.0; 3];
    for (v, w) in SKIN_PROFILE {
        let g = (-r_mm * r_mm / (2.0 * v)).exp() / (2.0 * std::f64::consts::PI * v);
        for c in 0..3 {
            out[c] += w[c] * g;
        }
    }
    out
}

/// Arc length either side of the lit point the integral covers (mm): the widest Gaussian's
/// standard deviation is 2.7 mm, so 30 mm leaves under 1e-26 of it out.
const REACH_MM: f64 = 30.0;
/// Integration steps over the ring's reach (midpoint rule; the narrowest Gaussian's 0.08 mm
/// gets four or more steps at every radius).
const STEPS: usize = 3000;

/// Penner's `D(theta, 1/r)` for `cos theta = ndl` on skin of curvature `curvature_per_m`
/// (1/r, 1/m), RGB: the diffuse factor that replaces `max(N . L, 0)`. 0 curvature gives
/// `max(ndl, 0)` exactly.
pub fn pre_integrated(ndl: f64, curvature_per_m: f64) -> [f64; 3] {
    let ndl = ndl.clamp(-1.0, 1.0);
    if curvature_per_m <= 0.0 {
        return [ndl.max(0.0); 3];
    }
    let theta = ndl.acos();
    let r_mm = 1000.0 / curvature_per_m;
    let half = (REACH_MM / r_mm).min(std::f64::consts::PI);
    let dx = 2.0 * half / STEPS as f64;
    let (mut num, mut den) = ([0.0; 3], [0.0; 3]);
    for k in 0..STEPS {
        let x = -half + (k as f64 + 0.5) * dx;
        let p = profile(2.0 * r_mm * (0.5 * x).sin().abs());
        let light = (theta + x).cos().max(0.0);
        for c in 0..3 {
            num[c] += light * p[c];
            den[c] += p[c];
        }
    }
    std::array::from_fn(|c| num[c] / den[c])
}

/// `N . L` of column `i` (texel centres at -1 and 1).
pub fn lut_ndl(i: u32) -> f64 {
    -1.0 + 2.0 * f64::from(i) / f64::from(SKIN_LUT_NDL_TEXELS - 1)
}

/// Curvature (1/m) of row `j`.
pub fn lut_curvature_per_m(j: u32) -> f64 {
    SKIN_LUT_MAX_CURVATURE_PER_M * f64::from(j) / f64::from(SKIN_LUT_CURVATURE_TEXELS - 1)
}

/// The table, RGBA32F row-major (row = curvature, column = `N . L`), alpha 1: computed once
/// per process (about 0.3 s on two cores).
pub fn lut_texels() -> &'static [[f32; 4]] {
    static TABLE: OnceLock<Vec<[f32; 4]>> = OnceLock::new();
    TABLE.get_or_init(|| {
        (0..SKIN_LUT_CURVATURE_TEXELS * SKIN_LUT_NDL_TEXELS)
            .into_par_iter()
            .map(|t| {
                let (i, j) = (t % SKIN_LUT_NDL_TEXELS, t / SKIN_LUT_NDL_TEXELS);
                let d = pre_integrated(lut_ndl(i), lut_curvature_per_m(j));
                [d[0] as f32, d[1] as f32, d[2] as f32, 1.0]
            })
            .collect()
    })
}

/// The table on the device (RGBA32F, bilinear through `vk_core::pipeline::Sampler::linear_clamp`).
pub struct SkinLut {
    image: Image,
}

impl SkinLut {
    /// How the surface pass reads it.
    pub const ACCESS: AccessType = AccessType::FragmentShaderReadSampledImage;

    /// Uploads [`lut_texels`].
    pub fn new(ctx: &Arc<Context>) -> vk_core::Result<Self> {
        let mut image = Image::new_2d(
            ctx,
            "skin pre-integration table",
            vk::Format::R32G32B32A32_SFLOAT,
            SKIN_LUT_NDL_TEXELS,
            SKIN_LUT_CURVATURE_TEXELS,
            1,
            vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST,
        )?;
        image.upload_all_layers(
            bytemuck::cast_slice(lut_texels()),
            16,
            AccessType::Nothing,
            Self::ACCESS,
        )?;
        image.set_initial_access(Self::ACCESS);
        Ok(Self { image })
    }

    /// The sampled view.
    pub fn view(&self) -> vk::ImageView {
        self.image.view()
    }

    /// The image (for the frame graph's uses).
    pub fn image(&self) -> &Image {
        &self.image
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_profile_integrates_to_one_per_channel() {
        // int_0^inf R(r) 2 pi r dr = sum of the weights = 1.
        let dr = 0.001;
        let mut total = [0.0; 3];
        for k in 0..40_000 {
            let r = (k as f64 + 0.5) * dr;
            let p = profile(r);
            for c in 0..3 {
                total[c] += p[c] * 2.0 * std::f64::consts::PI * r * dr;
            }
        }
        for t in total {
            assert!((t - 1.0).abs() < 2e-3, "{total:?}");
        }
    }

    #[test]
    fn scattering_moves_light_past_the_terminator_and_keeps_it() {
        // Flat skin: plain Lambert.
        assert_eq!(pre_integrated(0.5, 0.0), [0.5; 3]);
        for curvature in [20.0, 100.0, 250.0] {
            // Light conservation: int_{-pi}^{pi} D(theta) d theta = int cos+ = 2.
            let n = 720;
            let mut flux = [0.0; 3];
            for k in 0..n {
                let theta = std::f64::consts::PI * (k as f64 + 0.5) / n as f64;
                let d = pre_integrated(theta.cos(), curvature);
                for c in 0..3 {
                    flux[c] += 2.0 * d[c] * std::f64::consts::PI / n as f64;
                }
            }
            for f in flux {
                assert!((f - 2.0).abs() < 5e-3, "curvature {curvature}: {flux:?}");
            }
            // Red travels farthest in skin: past the terminator red > green > blue > 0.
            let d = pre_integrated(-0.05, curvature);
            assert!(d[0] > d[1] && d[1] > d[2] && d[2] >= 0.0, "{d:?}");
            // Facing the light, scattering takes some of it away.
            let lit = pre_integrated(1.0, curvature);
            assert!(lit.iter().all(|&c| c < 1.0 && c > 0.8), "{lit:?}");
        }
        // More curvature, more wrap.
        assert!(pre_integrated(-0.1, 250.0)[0] > pre_integrated(-0.1, 50.0)[0]);
    }
}
