//! Dual scattering (Zinke, Yuksel, Weber and Klein 2008): multiple scattering in hair as a
//! global forward-scattering term (light that crosses the `n` strands between a point and the
//! light, attenuated and spread) and a local back-scattering term (light that bounces back from
//! the strands around the point), from per-material tables of the fibre model.
//!
//! This module is the f64 reference: [`DualScatteringTable::build`] integrates the pinned
//! Marschner function ([`super::reference`]) and [`shade`] evaluates the model; the GPU reads the
//! same table ([`DualScatteringTable::gpu_texels`]) in `shaders/render/dual_scattering.glsl`.
//!
//! Per longitudinal angle θ of the light (θ_i; the strands in front are taken to lie like the
//! shaded one, the paper's assumption), per lobe p and RGB channel:
//! - forward / backward attenuation `a_f^p`, `a_b^p`: the share of light arriving from θ that
//!   the fibre scatters into the forward half (|φ| > π/2) / the backward half (|φ| < π/2),
//!   `∫∫ S_p cos²θ_o dθ_o dφ` over that half (pinned normalisation: lossless, all lobes sum to
//!   the directional albedo of choice 5). `a_f = Σ_p a_f^p`, `a_b = Σ_p a_b^p`.
//! - mean shifts and variances of the forward and backward lobes, weighted by each lobe's
//!   share: `α_f = Σ a_f^p α_p / a_f`, `β_f² = Σ a_f^p β_p² / a_f` (θ_H units), likewise `b`.
//! - the back-scattering of the neighbourhood (the paper's eqs. 11-17, one and three backward
//!   events): `A_b = a_b a_f²/(1 − a_f²) + a_b³ a_f²/(1 − a_f²)³`, its mean shift `Δ_b` and its
//!   variance `σ_b²`.
//!
//! Per θ_D: `N^G_p`, the mean of `N_p` over the forward half circle (the azimuthal scattering of
//! light that arrives spread over forward directions).
//!
//! Shading at a point with `n` strands toward the light and direct transmittance `τ`:
//! `σ_f² = (1 − τ) n β_f²`, `T_f = τ + (1 − τ) d_f a_f^n`,
//! `F = τ (S + d_b f_back(0)) + (T_f − τ) d_f (Σ_p M^G_p N^G_p / cos²θ_D + π d_b f_back(σ_f²))`
//! with `M^G_p = ENERGY_SCALE g(θ_H − α_p; √(β_p² + σ_f²))` and `f_back(σ²) = A_b ENERGY_SCALE
//! g(θ_H − Δ_b; √(σ_b² + σ²)) / (π cos²θ_D)`, normalised (as M is, pinned choice 5) so that it
//! returns exactly `A_b` of the light into the backward half; the paper's leading 2 belongs to
//! the printed normalisation that reflects twice the light. `d_f = d_b = 0.7` are the paper's
//! density factors.

use std::f64::consts::PI;

use rayon::prelude::*;

use super::params::MarschnerParams;
use super::reference::{
    azimuthal_lobes, gaussian, lobe_attenuation_at, longitudinal_m, COS_THETA_D_MIN, ENERGY_SCALE,
};

/// Texels per row of the table (θ over [−π/2, π/2], texel centres).
pub const DUAL_TABLE_SIZE: usize = 64;

/// Rows of the table, in [`DualScatteringTable::gpu_texels`] order.
pub const DUAL_TABLE_ROWS: usize = 9;

/// θ_D samples whose azimuthal halves the table needs: the `2 n − 1` values `k π / (2 n)`, k in
/// `−(n−1)..=n−1`, that `θ_D = (θ_o − θ_i) / 2` takes between texel centres and θ_o cells (both
/// on the same `n`-cell grid), then the `n` texel angles for N^G.
pub const DUAL_HALVES_SAMPLES: usize = 3 * DUAL_TABLE_SIZE - 1;

/// θ_D of halves sample `s` (see [`DUAL_HALVES_SAMPLES`]).
pub fn halves_sample_theta_d(s: usize) -> f64 {
    let offsets = 2 * DUAL_TABLE_SIZE - 1;
    if s < offsets {
        (s as f64 - (DUAL_TABLE_SIZE - 1) as f64) * PI / (2 * DUAL_TABLE_SIZE) as f64
    } else {
        texel_angle(s - offsets)
    }
}

/// Forward-scattering density factor `d_f` (Zinke et al.: 0.7 matches their references).
pub const DENSITY_FORWARD: f64 = 0.7;
/// Backward-scattering density factor `d_b`.
pub const DENSITY_BACKWARD: f64 = 0.7;

/// Quadrature cells over θ_o (the texel grid, so that θ_D falls on [`DUAL_HALVES_SAMPLES`]),
/// over the offset h (TT) and over |φ| (R, TRT).
const QUAD_THETA: usize = DUAL_TABLE_SIZE;
const QUAD_H: usize = 256;
const QUAD_PHI: usize = 128;

/// `(forward, backward)`: `∫ N_p dφ` over |φ| > π/2 and over |φ| < π/2, per lobe and channel,
/// at θ_D.
///
/// TT is integrated over the offset h (`∫ N_p dφ = ½ ∫ A_p dh` over the offsets exiting into
/// the azimuths, [`lobe_attenuation_at`]): at grazing θ_D the Bravais index η' grows without
/// bound and N_TT narrows to a spike no φ grid resolves (a midpoint rule over φ gave a_f = 0.68
/// at θ = −88.6 degrees in f64 and 0.12 to 0.19 in f32 depending on the summation order), while
/// A(h) stays smooth. R and TRT are integrated over φ, so that TRT keeps the caustic treatment
/// the shading uses (it changes TRT's energy by up to a fifth at steep angles).
fn azimuthal_halves(params: &MarschnerParams, theta_d: f64) -> ([[f64; 3]; 3], [[f64; 3]; 3]) {
    let (mut fwd, mut back) = ([[0.0; 3]; 3], [[0.0; 3]; 3]);
    let dh = 2.0 / QUAD_H as f64;
    for j in 0..QUAD_H {
        let h = -1.0 + (j as f64 + 0.5) * dh;
        let (a, phi) = lobe_attenuation_at(params, theta_d, 1, h);
        let half = if phi.abs() > 0.5 * PI {
            &mut fwd[1]
        } else {
            &mut back[1]
        };
        for c in 0..3 {
            half[c] += 0.5 * a[c] * dh;
        }
    }
    // φ over [0, π], doubled for −φ (N depends on |φ|).
    let dp = PI / QUAD_PHI as f64;
    for j in 0..QUAD_PHI {
        let phi = (j as f64 + 0.5) * dp;
        let n = azimuthal_lobes(params, theta_d, phi);
        let half = if phi > 0.5 * PI { &mut fwd } else { &mut back };
        let [r, _, trt] = half;
        for (r, (trt, n_trt)) in r.iter_mut().zip(trt.iter_mut().zip(n.trt)) {
            *r += 2.0 * n.r * dp;
            *trt += 2.0 * n_trt * dp;
        }
    }
    (fwd, back)
}

/// Forward and backward halves of every lobe, `(forward, backward)`, as [`azimuthal_halves`].
type Halves = ([[f64; 3]; 3], [[f64; 3]; 3]);

/// Forward and backward attenuation per lobe at θ: `([a_f^p], [a_b^p])`, `∫ cos²θ_o s_p M_p(θ_H)
/// / cos²θ_D ∫ N_p dφ dθ_o` over each half.
pub fn lobe_attenuations(params: &MarschnerParams, theta: f64) -> Halves {
    lobe_attenuations_with(params, theta, |theta_d, _| azimuthal_halves(params, theta_d))
}

/// [`lobe_attenuations`] with the halves of θ_o cell `i` at θ_D from `halves(θ_D, i)`.
fn lobe_attenuations_with(
    params: &MarschnerParams,
    theta: f64,
    halves: impl Fn(f64, usize) -> Halves,
) -> Halves {
    let dt = PI / QUAD_THETA as f64;
    let a = params.alpha_rad.to_array();
    let b = params.beta_rad.to_array();
    let s = params.strength.to_array();
    let (mut fwd, mut back) = ([[0.0; 3]; 3], [[0.0; 3]; 3]);
    for i in 0..QUAD_THETA {
        let theta_o = -PI / 2.0 + (i as f64 + 0.5) * dt;
        let theta_h = 0.5 * (theta + theta_o);
        let theta_d = 0.5 * (theta_o - theta);
        let inv_cos2 = 1.0 / theta_d.cos().abs().max(COS_THETA_D_MIN).powi(2);
        let w = theta_o.cos().powi(2) * dt * inv_cos2;
        let (nf, nb) = halves(theta_d, i);
        for p in 0..3 {
            let m = s[p] * longitudinal_m(a[p], b[p], theta_h) * w;
            for c in 0..3 {
                fwd[p][c] += m * nf[p][c];
                back[p][c] += m * nb[p][c];
            }
        }
    }
    (fwd, back)
}

/// The per-material tables.
#[derive(Debug, Clone, PartialEq)]
pub struct DualScatteringTable {
    /// `a_f(θ)` RGB per texel.
    pub a_f: Vec<[f64; 3]>,
    /// `a_b(θ)`.
    pub a_b: Vec<[f64; 3]>,
    /// `A_b(θ)`.
    pub big_a_b: Vec<[f64; 3]>,
    /// `Δ_b(θ)`, radians.
    pub delta_b: Vec<[f64; 3]>,
    /// `σ_b²(θ)`, radians².
    pub sigma_b2: Vec<[f64; 3]>,
    /// `β_f²(θ)`, radians².
    pub beta_f2: Vec<[f64; 3]>,
    /// `N^G_p(θ_D)` for R, TT, TRT.
    pub n_g: [Vec<[f64; 3]>; 3],
}

/// θ at the centre of texel `i` of a row.
pub fn texel_angle(i: usize) -> f64 {
    -PI / 2.0 + (i as f64 + 0.5) * PI / DUAL_TABLE_SIZE as f64
}

/// One texel of every row: the six θ_i rows, then N^G for R, TT, TRT.
type TexelRows = ([[f64; 3]; 6], [[f64; 3]; 3]);

/// Texel `i` of every row, from the halves of every [`DUAL_HALVES_SAMPLES`] sample.
fn texel(params: &MarschnerParams, i: usize, halves: &[Halves]) -> TexelRows {
    let alpha = params.alpha_rad.to_array();
    let beta = params.beta_rad.to_array();
    let theta = texel_angle(i);
    // θ_o cell a meets θ_D = (a − i) π / 2n: sample a − i + n − 1.
    let (fwd, back) = lobe_attenuations_with(params, theta, |_, a| halves[a + DUAL_TABLE_SIZE - 1 - i]);
    let mut row = [[0.0; 3]; 6];
    for c in 0..3 {
        let af: f64 = (0..3).map(|p| fwd[p][c]).sum();
        let ab: f64 = (0..3).map(|p| back[p][c]).sum();
        let mean = |acc: &[[f64; 3]; 3], total: f64, v: &[f64; 3]| {
            (0..3).map(|p| acc[p][c] * v[p]).sum::<f64>() / total.max(1e-300)
        };
        let alpha_f = mean(&fwd, af, &alpha);
        let alpha_b = mean(&back, ab, &alpha);
        let beta_f2 = mean(&fwd, af, &beta.map(|b| b * b));
        let beta_b2 = mean(&back, ab, &beta.map(|b| b * b));
        let (bf, bb) = (beta_f2.sqrt(), beta_b2.sqrt());
        // Keep 1 - a_f² away from 0 (a lossless forward-only fibre would bounce forever).
        let af = af.min(0.999);
        let af2 = af * af;
        let one = 1.0 - af2;
        let big_a = ab * af2 / one + ab.powi(3) * af2 / one.powi(3);
        let delta = alpha_b * (1.0 - 2.0 * ab * ab / (one * one))
            + alpha_f * (2.0 * one * one + 4.0 * af2 * ab * ab) / one.powi(3);
        let sigma = (1.0 + DENSITY_BACKWARD * af2)
            * (ab * (2.0 * beta_f2 + beta_b2).sqrt() + ab.powi(3) * (2.0 * beta_f2 + 3.0 * beta_b2).sqrt())
            / (ab + ab.powi(3) * (2.0 * bf + 3.0 * bb)).max(1e-300);
        row[0][c] = af;
        row[1][c] = ab;
        row[2][c] = big_a;
        row[3][c] = delta;
        row[4][c] = sigma * sigma;
        row[5][c] = beta_f2;
    }
    // N^G at θ_D: the mean of N_p over the forward half circle (both signs of φ, π wide).
    let (nf, _) = halves[2 * DUAL_TABLE_SIZE - 1 + i];
    (row, nf.map(|lobe| lobe.map(|v| v / PI)))
}

impl DualScatteringTable {
    /// Integrates the tables for `params`.
    pub fn build(params: &MarschnerParams) -> Self {
        let n = DUAL_TABLE_SIZE;
        let mut t = Self {
            a_f: Vec::with_capacity(n),
            a_b: Vec::with_capacity(n),
            big_a_b: Vec::with_capacity(n),
            delta_b: Vec::with_capacity(n),
            sigma_b2: Vec::with_capacity(n),
            beta_f2: Vec::with_capacity(n),
            n_g: [
                Vec::with_capacity(n),
                Vec::with_capacity(n),
                Vec::with_capacity(n),
            ],
        };
        // Each θ_D once, on every core (the same numbers in any order); then the texels.
        let halves: Vec<Halves> = (0..DUAL_HALVES_SAMPLES)
            .into_par_iter()
            .map(|s| azimuthal_halves(params, halves_sample_theta_d(s)))
            .collect();
        let texels: Vec<TexelRows> = (0..n).map(|i| texel(params, i, &halves)).collect();
        for (row, ng) in texels {
            t.a_f.push(row[0]);
            t.a_b.push(row[1]);
            t.big_a_b.push(row[2]);
            t.delta_b.push(row[3]);
            t.sigma_b2.push(row[4]);
            t.beta_f2.push(row[5]);
            for (column, value) in t.n_g.iter_mut().zip(ng) {
                column.push(value);
            }
        }
        t
    }

    /// The table as the GPU reads it: [`DUAL_TABLE_ROWS`] rows of [`DUAL_TABLE_SIZE`] vec4 (rgb,
    /// w 0): a_f, a_b, A_b, Δ_b, σ_b², β_f² over θ_i, then N^G_R, N^G_TT, N^G_TRT over θ_D.
    pub fn gpu_texels(&self) -> Vec<[f32; 4]> {
        self.rows()
            .iter()
            .flat_map(|row| row.iter().map(|v| [v[0] as f32, v[1] as f32, v[2] as f32, 0.0]))
            .collect()
    }

    /// The rows in [`Self::gpu_texels`] order.
    fn rows(&self) -> [&Vec<[f64; 3]>; DUAL_TABLE_ROWS] {
        [
            &self.a_f,
            &self.a_b,
            &self.big_a_b,
            &self.delta_b,
            &self.sigma_b2,
            &self.beta_f2,
            &self.n_g[0],
            &self.n_g[1],
            &self.n_g[2],
        ]
    }

    /// Row `row` of [`Self::gpu_texels`] at angle `theta` (linear between texel centres,
    /// clamped at the ends), as the shader samples it.
    pub fn sample(&self, row: usize, theta: f64) -> [f64; 3] {
        let r = self.rows()[row];
        let n = DUAL_TABLE_SIZE;
        let x = ((theta + PI / 2.0) / PI * n as f64 - 0.5).clamp(0.0, (n - 1) as f64);
        let i = (x.floor() as usize).min(n - 2);
        let f = x - i as f64;
        [0, 1, 2].map(|c| r[i][c] * (1.0 - f) + r[i + 1][c] * f)
    }
}

/// Where a point is and what reaches it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DualInputs {
    /// Longitudinal angle of the light, radians.
    pub theta_i: f64,
    /// Longitudinal angle of the eye, radians.
    pub theta_r: f64,
    /// Single scattering S at the point (RGB), the frame's Marschner term.
    pub single: [f64; 3],
    /// Direct transmittance toward the light (the opacity maps' τ).
    pub tau: f64,
    /// Strands between the point and the light.
    pub strands_in_front: f64,
}

/// The dual-scattering function F (RGB, same units as S: radiance = F cos θ_i E).
pub fn shade(params: &MarschnerParams, table: &DualScatteringTable, x: &DualInputs) -> [f64; 3] {
    let theta_h = 0.5 * (x.theta_i + x.theta_r);
    let theta_d = 0.5 * (x.theta_r - x.theta_i);
    let inv_cos2 = 1.0 / theta_d.cos().abs().max(COS_THETA_D_MIN).powi(2);
    let tau = x.tau.clamp(0.0, 1.0);
    let n = x.strands_in_front.max(0.0);
    let a_f = table.sample(0, x.theta_i);
    let big_a = table.sample(2, x.theta_i);
    let delta = table.sample(3, x.theta_i);
    let sigma_b2 = table.sample(4, x.theta_i);
    let beta_f2 = table.sample(5, x.theta_i);
    let ng = [6, 7, 8].map(|row| table.sample(row, theta_d));
    let alpha = params.alpha_rad.to_array();
    let beta = params.beta_rad.to_array();
    let strength = params.strength.to_array();
    [0, 1, 2].map(|c| {
        let sigma_f2 = (1.0 - tau) * n * beta_f2[c];
        let t_f = tau + (1.0 - tau) * DENSITY_FORWARD * a_f[c].powf(n);
        let back = |s2: f64| {
            big_a[c] * ENERGY_SCALE * gaussian((sigma_b2[c] + s2).sqrt(), theta_h - delta[c]) * inv_cos2 / PI
        };
        let global: f64 = (0..3)
            .map(|p| {
                let m = ENERGY_SCALE * gaussian((beta[p] * beta[p] + sigma_f2).sqrt(), theta_h - alpha[p]);
                strength[p] * m * ng[p][c]
            })
            .sum::<f64>()
            * inv_cos2;
        tau * (x.single[c] + DENSITY_BACKWARD * back(0.0))
            + (t_f - tau) * DENSITY_FORWARD * (global + PI * DENSITY_BACKWARD * back(sigma_f2))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::marschner::reference::directional_albedo;

    #[test]
    fn forward_and_backward_halves_add_up_to_the_albedo() {
        // Per lobe, against the directional albedo of that lobe alone by a finer grid: TT
        // (integrated over h here, over φ there) and R, TRT (both over φ) within 0.3 %.
        let params = MarschnerParams::default();
        for theta_deg in [-60.0_f64, -10.0, 0.0, 35.0, 70.0] {
            let theta = theta_deg.to_radians();
            let (f, b) = lobe_attenuations(&params, theta);
            for (p, tolerance) in [(0, 0.003), (1, 0.003), (2, 0.003)] {
                let mut one = params;
                let s = params.strength.to_array();
                one.strength.r = if p == 0 { s[0] } else { 0.0 };
                one.strength.tt = if p == 1 { s[1] } else { 0.0 };
                one.strength.trt = if p == 2 { s[2] } else { 0.0 };
                let albedo = directional_albedo(&one, theta, 240, 480);
                for c in 0..3 {
                    let sum = f[p][c] + b[p][c];
                    println!(
                        "θ {theta_deg}° lobe {p} channel {c}: halves {sum:.5}, albedo {:.5}",
                        albedo[c]
                    );
                    assert!(
                        (sum - albedo[c]).abs() < tolerance * albedo[c],
                        "θ {theta_deg} lobe {p}: {sum} vs {}",
                        albedo[c]
                    );
                }
            }
            // TT scatters forward: the halves must tell it apart. (R does not favour the back
            // half: Fresnel grows toward the grazing offsets that reflect forward.)
            assert!(
                f[1][0] > 5.0 * b[1][0],
                "θ {theta_deg}: TT forward {} back {}",
                f[1][0],
                b[1][0]
            );
        }
    }

    #[test]
    fn the_sample_grid_gives_the_direct_integrals() {
        // The build integrates each θ_D once on DUAL_HALVES_SAMPLES; integrating at the θ_D
        // of every cell directly gives the same rows (rounding of θ_D apart).
        let params = MarschnerParams::default();
        let t = DualScatteringTable::build(&params);
        for i in [0, 17, DUAL_TABLE_SIZE / 2, DUAL_TABLE_SIZE - 1] {
            let (f, b) = lobe_attenuations(&params, texel_angle(i));
            for c in 0..3 {
                let af: f64 = (0..3).map(|p| f[p][c]).sum();
                let ab: f64 = (0..3).map(|p| b[p][c]).sum();
                assert!(
                    (af.min(0.999) - t.a_f[i][c]).abs() <= 1e-12 * af,
                    "texel {i}: {af} vs {}",
                    t.a_f[i][c]
                );
                assert!(
                    (ab - t.a_b[i][c]).abs() <= 1e-12 * ab,
                    "texel {i}: {ab} vs {}",
                    t.a_b[i][c]
                );
            }
        }
    }

    #[test]
    fn table_by_hand_at_one_angle() {
        let params = MarschnerParams::default();
        let t = DualScatteringTable::build(&params);
        let i = DUAL_TABLE_SIZE / 2;
        for c in 0..3 {
            let (af, ab) = (t.a_f[i][c], t.a_b[i][c]);
            let expect = ab * af * af / (1.0 - af * af) + ab.powi(3) * af * af / (1.0 - af * af).powi(3);
            assert!((t.big_a_b[i][c] - expect).abs() < 1e-12);
            assert!(
                af > 0.0 && af < 1.0 && ab > 0.0 && ab < af,
                "channel {c}: a_f {af} a_b {ab}"
            );
        }
        // Blonde absorbs blue most: red passes forward best.
        assert!(t.a_f[i][0] > t.a_f[i][1] && t.a_f[i][1] > t.a_f[i][2]);
        // Sampling at a texel centre returns the texel.
        assert_eq!(t.sample(0, texel_angle(i)), t.a_f[i]);
    }

    #[test]
    fn shading_limits() {
        let params = MarschnerParams::default();
        let t = DualScatteringTable::build(&params);
        let s = [0.3, 0.2, 0.1];
        let at = |tau: f64, n: f64| {
            shade(
                &params,
                &t,
                &DualInputs {
                    theta_i: 0.2,
                    theta_r: -0.1,
                    single: s,
                    tau,
                    strands_in_front: n,
                },
            )
        };
        // Fully lit: single scattering plus the local back-scattering only.
        let lit = at(1.0, 0.0);
        for c in 0..3 {
            assert!(lit[c] > s[c] && lit[c] < s[c] + 0.5, "{lit:?}");
        }
        // Deep inside: no direct term, and less light the more strands lie in front.
        let (a, b) = (at(0.0, 2.0), at(0.0, 20.0));
        for c in 0..3 {
            assert!(a[c] > b[c] && b[c] >= 0.0, "{a:?} {b:?}");
        }
    }
}
