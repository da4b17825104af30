//! Tweakable parameters of the Marschner et al. 2003 hair model (the seed's "make most aspects
//! tweakable": highlight separation, strength, width, albedo, extinction, index of refraction).

use thiserror::Error;

/// Degrees to radians, for readable defaults.
const DEG: f64 = std::f64::consts::PI / 180.0;

/// Per-lobe values for the three Marschner lobes R (reflection), TT (transmission-transmission)
/// and TRT (transmission-reflection-transmission).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerLobe {
    /// Primary reflection R.
    pub r: f64,
    /// Forward transmission TT.
    pub tt: f64,
    /// Secondary reflection TRT.
    pub trt: f64,
}

impl PerLobe {
    /// The three values as `[R, TT, TRT]`.
    pub fn to_array(self) -> [f64; 3] {
        [self.r, self.tt, self.trt]
    }
}

/// Parameters of the TRT caustic ("glint") replacement of Marschner et al. 2003, section 4.4.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CausticParams {
    /// Azimuthal width w_c of the glint Gaussians and of the damping around the caustic, radians
    /// (paper: 10..25 deg).
    pub glint_width_rad: f64,
    /// Fade width Δη' (dimensionless, paper: 0.2..0.4): the glint fades out as the azimuthal Bravais
    /// index η' rises from 2 (where the caustic merges at φ = 0) to 2 + Δη'.
    pub fade_eta: f64,
    /// Glint strength k_G (dimensionless, paper: 0.5..5).
    pub glint_scale: f64,
    /// Upper bound Δh_M of the offset range h the glint integrates over (paper: 0.5).
    pub max_delta_h: f64,
}

/// All parameters of the Marschner model, in the units stated per field.
///
/// [`Default`] gives blonde hair whose three highlights are visible: a white R highlight shifted
/// towards the root, a golden TRT highlight shifted towards the tip, and a strong TT lobe when
/// back-lit. The longitudinal shifts and widths of TT and TRT follow the paper's relations to R.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MarschnerParams {
    /// Index of refraction η of the fibre (dimensionless, human hair: 1.55).
    pub eta: f64,
    /// Absorption coefficient σ_a per unit fibre radius, RGB (so a chord of length 2 radii through
    /// the centre transmits `exp(-2 σ_a)`).
    pub sigma_a_per_radius: [f64; 3],
    /// Longitudinal shift α_p of each lobe's Gaussian in θ_H, radians (the cuticle scale tilt).
    pub alpha_rad: PerLobe,
    /// Longitudinal width β_p (standard deviation in θ_H) of each lobe, radians.
    pub beta_rad: PerLobe,
    /// Linear strength of each lobe (dimensionless, 1 = physical).
    pub strength: PerLobe,
    /// TRT caustic (glint) parameters.
    pub caustic: CausticParams,
}

/// What is wrong with a [`MarschnerParams`] value.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MarschnerParamError {
    /// A parameter is NaN or infinite.
    #[error("Marschner parameter `{name}` is not finite ({value})")]
    NotFinite {
        /// Field path of the parameter, e.g. `beta_rad.tt`.
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A parameter lies outside the range the model supports.
    #[error("Marschner parameter `{name}` = {value} is outside [{min}, {max}]")]
    OutOfRange {
        /// Field path of the parameter.
        name: &'static str,
        /// The offending value.
        value: f64,
        /// Smallest accepted value.
        min: f64,
        /// Largest accepted value.
        max: f64,
    },
}

impl Default for MarschnerParams {
    fn default() -> Self {
        Self::from_r_lobe(-7.5 * DEG, 7.5 * DEG, BLONDE_SIGMA_A_PER_RADIUS)
    }
}

/// Blonde absorption per unit radius: one pass through the fibre centre transmits about
/// (0.79, 0.64, 0.45), so TT is warm and bright and TRT (two passes) golden.
pub const BLONDE_SIGMA_A_PER_RADIUS: [f64; 3] = [0.12, 0.22, 0.40];

impl MarschnerParams {
    /// Parameters with R lobe shift `alpha_r_rad` and width `beta_r_rad`, the other lobes set by
    /// the paper's relations α_TT = -α_R/2, α_TRT = -3α_R/2, β_TT = β_R/2, β_TRT = 2β_R, η = 1.55,
    /// unit strengths and the paper's mid-range caustic values (w_c = 15 deg, Δη' = 0.3,
    /// k_G = 0.5, Δh_M = 0.5).
    pub fn from_r_lobe(alpha_r_rad: f64, beta_r_rad: f64, sigma_a_per_radius: [f64; 3]) -> Self {
        Self {
            eta: 1.55,
            sigma_a_per_radius,
            alpha_rad: PerLobe {
                r: alpha_r_rad,
                tt: -alpha_r_rad / 2.0,
                trt: -1.5 * alpha_r_rad,
            },
            beta_rad: PerLobe {
                r: beta_r_rad,
                tt: beta_r_rad / 2.0,
                trt: 2.0 * beta_r_rad,
            },
            strength: PerLobe {
                r: 1.0,
                tt: 1.0,
                trt: 1.0,
            },
            caustic: CausticParams {
                glint_width_rad: 15.0 * DEG,
                fade_eta: 0.3,
                glint_scale: 0.5,
                max_delta_h: 0.5,
            },
        }
    }

    /// Absorption per unit radius that makes one pass through the fibre centre (a chord of 2
    /// radii, normal incidence) transmit `colour` (linear RGB, each in (0, 1]; values are clamped
    /// to [1e-4, 1] so a black or out-of-range colour gives a finite, strong absorption).
    pub fn sigma_a_from_colour(colour: [f64; 3]) -> [f64; 3] {
        colour.map(|c| {
            let c = if c.is_finite() { c.clamp(1e-4, 1.0) } else { 1e-4 };
            -c.ln() / 2.0
        })
    }

    /// Checks every parameter; the error names the first one that is not finite or out of range.
    pub fn validate(&self) -> Result<(), MarschnerParamError> {
        let deg = DEG;
        let checks: [(&'static str, f64, f64, f64); 17] = [
            ("eta", self.eta, 1.01, 3.0),
            ("sigma_a_per_radius[0]", self.sigma_a_per_radius[0], 0.0, 100.0),
            ("sigma_a_per_radius[1]", self.sigma_a_per_radius[1], 0.0, 100.0),
            ("sigma_a_per_radius[2]", self.sigma_a_per_radius[2], 0.0, 100.0),
            ("alpha_rad.r", self.alpha_rad.r, -30.0 * deg, 30.0 * deg),
            ("alpha_rad.tt", self.alpha_rad.tt, -30.0 * deg, 30.0 * deg),
            ("alpha_rad.trt", self.alpha_rad.trt, -30.0 * deg, 30.0 * deg),
            ("beta_rad.r", self.beta_rad.r, 0.5 * deg, 45.0 * deg),
            ("beta_rad.tt", self.beta_rad.tt, 0.5 * deg, 45.0 * deg),
            ("beta_rad.trt", self.beta_rad.trt, 0.5 * deg, 45.0 * deg),
            ("strength.r", self.strength.r, 0.0, 100.0),
            ("strength.tt", self.strength.tt, 0.0, 100.0),
            ("strength.trt", self.strength.trt, 0.0, 100.0),
            (
                "caustic.glint_width_rad",
                self.caustic.glint_width_rad,
                0.5 * deg,
                60.0 * deg,
            ),
            ("caustic.fade_eta", self.caustic.fade_eta, 0.01, 2.0),
            ("caustic.glint_scale", self.caustic.glint_scale, 0.0, 100.0),
            ("caustic.max_delta_h", self.caustic.max_delta_h, 0.0, 1.0),
        ];
        for &(name, value, min, max) in checks.iter() {
            if !value.is_finite() {
                return Err(MarschnerParamError::NotFinite { name, value });
            }
            if value < min || value > max {
                return Err(MarschnerParamError::OutOfRange {
                    name,
                    value,
                    min,
                    max,
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_follow_the_paper_relations_and_validate() {
        let p = MarschnerParams::default();
        p.validate().unwrap();
        assert_eq!(p.eta, 1.55);
        assert!(p.alpha_rad.r <= -5.0 * DEG && p.alpha_rad.r >= -10.0 * DEG);
        assert!(p.beta_rad.r >= 5.0 * DEG && p.beta_rad.r <= 10.0 * DEG);
        assert!((p.alpha_rad.tt + p.alpha_rad.r / 2.0).abs() < 1e-15);
        assert!((p.alpha_rad.trt + 1.5 * p.alpha_rad.r).abs() < 1e-15);
        assert!((p.beta_rad.tt - p.beta_rad.r / 2.0).abs() < 1e-15);
        assert!((p.beta_rad.trt - 2.0 * p.beta_rad.r).abs() < 1e-15);
        // Blonde: red absorbed least, blue most, so TT and TRT come out warm.
        let s = p.sigma_a_per_radius;
        assert!(s[0] < s[1] && s[1] < s[2]);
    }

    #[test]
    fn nan_and_out_of_range_name_the_parameter() {
        let mut p = MarschnerParams::default();
        p.beta_rad.tt = f64::NAN;
        match p.validate() {
            Err(MarschnerParamError::NotFinite { name, .. }) => assert_eq!(name, "beta_rad.tt"),
            other => panic!("expected NotFinite, got {other:?}"),
        }
        let p = MarschnerParams {
            eta: 0.9,
            ..MarschnerParams::default()
        };
        let err = p.validate().unwrap_err();
        assert!(err.to_string().contains("`eta`"), "{err}");
        let mut p = MarschnerParams::default();
        p.sigma_a_per_radius[2] = -0.1;
        match p.validate() {
            Err(MarschnerParamError::OutOfRange { name, .. }) => {
                assert_eq!(name, "sigma_a_per_radius[2]")
            }
            other => panic!("expected OutOfRange, got {other:?}"),
        }
        let mut p = MarschnerParams::default();
        p.caustic.fade_eta = f64::INFINITY;
        assert!(matches!(
            p.validate(),
            Err(MarschnerParamError::NotFinite {
                name: "caustic.fade_eta",
                ..
            })
        ));
    }

    #[test]
    fn colour_helper_inverts_one_centre_pass() {
        let colour = [0.8, 0.5, 0.25];
        let s = MarschnerParams::sigma_a_from_colour(colour);
        for (c, s) in colour.iter().zip(s) {
            // exp(-2 sigma) is the transmittance of a 2-radius chord.
            assert!(((-2.0 * s).exp() - c).abs() < 1e-12);
        }
        let black = MarschnerParams::sigma_a_from_colour([0.0, f64::NAN, 2.0]);
        assert!(black.iter().all(|v| v.is_finite() && *v >= 0.0));
        assert_eq!(black[2], 0.0);
    }
}
