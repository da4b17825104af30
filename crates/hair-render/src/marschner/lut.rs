//! The seed's factorisation of S into two 2D tables, built on the CPU from the f64 reference and
//! read back exactly as the fragment shader will (bilinear, clamp-to-edge, texel centres at
//! (i + 0.5)/n).
//!
//! Layout (all textures RGBA32F, row-major, texel (x, y) at `y * n + x`, x along u):
//!
//! * **M** (n_m × n_m), u and v the two longitudinal coordinates of light and eye:
//!   `M = (s_R M_R / cos²θ_D, s_TT M_TT / cos²θ_D, s_TRT M_TRT / cos²θ_D, d)`.
//!   The strengths s_p, [`ENERGY_SCALE`] and 1/cos²θ_D live here: M is the only table that knows
//!   θ_i and θ_r separately, so θ_D there is exact at every texel, and all per-lobe scalars end up
//!   in one place. `d` is the N table's v coordinate: cos θ_D ([`LutVariant::Sine`]) or
//!   |θ_D|/(π/2) ([`LutVariant::Angle`]).
//! * **N0** (n_n × n_n) = `(N_TT.r, N_TT.g, N_TT.b, N_R)` and **N1** = `(N_TRT.r, N_TRT.g,
//!   N_TRT.b, 0)`, u the azimuth coordinate and v = d. Two plain 2D RGBA textures keep both
//!   absorbing lobes in full colour, put the achromatic N_R in TT's spare channel, bind as plain
//!   `sampler2D`s and are written by one compute pass; an array texture would need the same two
//!   layers and a different sampler type for no gain.
//!
//! Coordinates per variant:
//!
//! | variant | M u | M v | N u | N v (= M.a) |
//! |---|---|---|---|---|
//! | Sine (Nalu) | (sin θ_i + 1)/2 | (sin θ_r + 1)/2 | (cos φ + 1)/2 | cos θ_D |
//! | Angle | θ_i/π + 1/2 | θ_r/π + 1/2 | φ/π | \|θ_D\|/(π/2) |
//!
//! The fragment shader then computes
//! `S = M.r · N0.a + M.g · N0.rgb + M.b · N1.rgb` ([`eval_lut`]).

use std::f64::consts::{FRAC_PI_2, PI};

use thiserror::Error;

use super::params::{MarschnerParamError, MarschnerParams};
use super::reference::{azimuthal_lobes, longitudinal_lobes, COS_THETA_D_MIN};
use super::sampler::{sample_linear_clamp, TextureView};

#[allow(unused_imports)] // For the intra-doc link above.
use super::reference::ENERGY_SCALE;

/// Row-major RGBA f32 texels of one table.
pub type Texels = Vec<[f32; 4]>;

/// How the tables are indexed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LutVariant {
    /// The seed (Nalu) layout: sines of θ_i, θ_r; cos φ and cos θ_D.
    Sine,
    /// Indexed by angle: θ_i, θ_r in [−π/2, π/2], φ in [0, π] and |θ_D| in [0, π/2]. Costs two
    /// `asin` and one `acos` per fragment; much more accurate near grazing angles and φ = 0, π.
    Angle,
}

impl LutVariant {
    /// The value the shader's GPU parameters use for this variant (0 = Sine, 1 = Angle).
    pub fn gpu_code(self) -> u32 {
        match self {
            LutVariant::Sine => 0,
            LutVariant::Angle => 1,
        }
    }
}

/// Why a table could not be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LutError {
    /// A parameter is invalid.
    #[error("invalid Marschner parameters: {0}")]
    Params(#[from] MarschnerParamError),
    /// A table size is outside 2..=4096.
    #[error("{table} table size {size} is outside 2..=4096")]
    BadSize {
        /// Which table ("M" or "N").
        table: &'static str,
        /// The requested size.
        size: usize,
    },
}

/// Built M, N0 and N1 tables with their sizes and variant.
#[derive(Debug, Clone, PartialEq)]
pub struct MarschnerTables {
    /// Indexing variant.
    pub variant: LutVariant,
    /// M is `m_size × m_size`.
    pub m_size: usize,
    /// N0 and N1 are `n_size × n_size`.
    pub n_size: usize,
    /// M texels (see the module docs).
    pub m: Vec<[f32; 4]>,
    /// N0 texels = (N_TT.rgb, N_R).
    pub n0: Vec<[f32; 4]>,
    /// N1 texels = (N_TRT.rgb, 0).
    pub n1: Vec<[f32; 4]>,
}

fn check_size(table: &'static str, size: usize) -> Result<(), LutError> {
    if (2..=4096).contains(&size) {
        Ok(())
    } else {
        Err(LutError::BadSize { table, size })
    }
}

/// Texel centre coordinate of index i in an n-texel axis: (i + 0.5)/n.
pub fn texel_centre(i: usize, n: usize) -> f64 {
    (i as f64 + 0.5) / n as f64
}

/// Longitudinal angle θ at M-table coordinate `t` ∈ [0, 1].
pub fn m_axis_theta(variant: LutVariant, t: f64) -> f64 {
    match variant {
        LutVariant::Sine => (2.0 * t - 1.0).clamp(-1.0, 1.0).asin(),
        LutVariant::Angle => (t - 0.5) * PI,
    }
}

/// The N-table v coordinate `d` for a given θ_D (what M stores in its alpha channel).
pub fn n_axis_d(variant: LutVariant, theta_d_rad: f64) -> f64 {
    match variant {
        LutVariant::Sine => theta_d_rad.cos(),
        LutVariant::Angle => theta_d_rad.abs() / FRAC_PI_2,
    }
}

/// Azimuth φ ∈ [0, π] and θ_D ≥ 0 at N-table coordinates (u, v) ∈ [0, 1]².
pub fn n_axis_angles(variant: LutVariant, u: f64, v: f64) -> (f64, f64) {
    match variant {
        LutVariant::Sine => ((2.0 * u - 1.0).clamp(-1.0, 1.0).acos(), v.clamp(0.0, 1.0).acos()),
        LutVariant::Angle => (u * PI, v * FRAC_PI_2),
    }
}

/// Builds the M table (`n × n`, see the module docs) at texel centres.
pub fn build_m_table(
    params: &MarschnerParams,
    n: usize,
    variant: LutVariant,
) -> Result<Vec<[f32; 4]>, LutError> {
    params.validate()?;
    check_size("M", n)?;
    let mut out = Vec::with_capacity(n * n);
    for y in 0..n {
        let theta_r = m_axis_theta(variant, texel_centre(y, n));
        for x in 0..n {
            let theta_i = m_axis_theta(variant, texel_centre(x, n));
            let theta_h = 0.5 * (theta_i + theta_r);
            let theta_d = 0.5 * (theta_r - theta_i);
            let inv_cos2 = 1.0 / theta_d.cos().max(COS_THETA_D_MIN).powi(2);
            let m = longitudinal_lobes(params, theta_h);
            out.push([
                (m[0] * inv_cos2) as f32,
                (m[1] * inv_cos2) as f32,
                (m[2] * inv_cos2) as f32,
                n_axis_d(variant, theta_d) as f32,
            ]);
        }
    }
    Ok(out)
}

/// Builds the N0 = (N_TT.rgb, N_R) and N1 = (N_TRT.rgb, 0) tables (`n × n`) at texel centres.
pub fn build_n_tables(
    params: &MarschnerParams,
    n: usize,
    variant: LutVariant,
) -> Result<(Texels, Texels), LutError> {
    params.validate()?;
    check_size("N", n)?;
    let mut n0 = Vec::with_capacity(n * n);
    let mut n1 = Vec::with_capacity(n * n);
    for y in 0..n {
        for x in 0..n {
            let (phi, theta_d) = n_axis_angles(variant, texel_centre(x, n), texel_centre(y, n));
            let lobes = azimuthal_lobes(params, theta_d, phi);
            n0.push([
                lobes.tt[0] as f32,
                lobes.tt[1] as f32,
                lobes.tt[2] as f32,
                lobes.r as f32,
            ]);
            n1.push([lobes.trt[0] as f32, lobes.trt[1] as f32, lobes.trt[2] as f32, 0.0]);
        }
    }
    Ok((n0, n1))
}

/// Builds all three tables.
pub fn build_tables(
    params: &MarschnerParams,
    m_size: usize,
    n_size: usize,
    variant: LutVariant,
) -> Result<MarschnerTables, LutError> {
    let m = build_m_table(params, m_size, variant)?;
    let (n0, n1) = build_n_tables(params, n_size, variant)?;
    Ok(MarschnerTables {
        variant,
        m_size,
        n_size,
        m,
        n0,
        n1,
    })
}

/// M-table coordinates (u, v) for sin θ_i = dot(T, L) and sin θ_r = dot(T, E).
pub fn m_coords(variant: LutVariant, sin_ti: f32, sin_tr: f32) -> (f32, f32) {
    let (si, sr) = (sin_ti.clamp(-1.0, 1.0), sin_tr.clamp(-1.0, 1.0));
    match variant {
        LutVariant::Sine => (si * 0.5 + 0.5, sr * 0.5 + 0.5),
        LutVariant::Angle => {
            let inv_pi = std::f32::consts::FRAC_1_PI;
            (si.asin() * inv_pi + 0.5, sr.asin() * inv_pi + 0.5)
        }
    }
}

/// N-table u coordinate for cos φ.
pub fn n_coord_u(variant: LutVariant, cos_phi: f32) -> f32 {
    let c = cos_phi.clamp(-1.0, 1.0);
    match variant {
        LutVariant::Sine => c * 0.5 + 0.5,
        LutVariant::Angle => c.acos() * std::f32::consts::FRAC_1_PI,
    }
}

/// What the fragment shader does: S (RGB) from sin θ_i = dot(T, L), sin θ_r = dot(T, E) and cos φ,
/// in f32 through the bilinear clamp-to-edge sampler.
pub fn eval_lut(tables: &MarschnerTables, sin_ti: f32, sin_tr: f32, cos_phi: f32) -> [f32; 3] {
    let (mu, mv) = m_coords(tables.variant, sin_ti, sin_tr);
    let m = sample_linear_clamp(
        TextureView {
            texels: &tables.m,
            width: tables.m_size,
            height: tables.m_size,
        },
        mu,
        mv,
    );
    let nu = n_coord_u(tables.variant, cos_phi);
    let n = tables.n_size;
    let n0 = sample_linear_clamp(
        TextureView {
            texels: &tables.n0,
            width: n,
            height: n,
        },
        nu,
        m[3],
    );
    let n1 = sample_linear_clamp(
        TextureView {
            texels: &tables.n1,
            width: n,
            height: n,
        },
        nu,
        m[3],
    );
    [0, 1, 2].map(|c| m[0] * n0[3] + m[1] * n0[c] + m[2] * n1[c])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::marschner::reference::scattering;

    const DEG: f64 = PI / 180.0;

    #[test]
    fn tables_reproduce_the_reference_at_texel_centres() {
        // Each texel holds the reference factors at its own centre, up to f32 rounding: M times
        // cos²θ_D is the strength-weighted M, N0/N1 are the azimuthal lobes.
        let p = MarschnerParams::default();
        for variant in [LutVariant::Sine, LutVariant::Angle] {
            let t = build_tables(&p, 16, 16, variant).unwrap();
            for (x, y) in [(3, 9), (0, 15), (7, 7), (12, 2)] {
                let ti = m_axis_theta(variant, texel_centre(x, 16));
                let tr = m_axis_theta(variant, texel_centre(y, 16));
                let m = t.m[y * 16 + x];
                let mref = longitudinal_lobes(&p, 0.5 * (ti + tr));
                let c2 = (0.5 * (tr - ti)).cos().powi(2);
                for l in 0..3 {
                    assert!(((m[l] as f64) * c2 - mref[l]).abs() <= 1e-6 * mref[l].abs() + 1e-30);
                }
            }
            for (x, y) in [(0, 0), (5, 11), (15, 15), (15, 3)] {
                let (phi, td) = n_axis_angles(variant, texel_centre(x, 16), texel_centre(y, 16));
                let a = azimuthal_lobes(&p, td, phi);
                let (n0, n1) = (t.n0[y * 16 + x], t.n1[y * 16 + x]);
                assert!((n0[3] as f64 - a.r).abs() <= 1e-6 * a.r);
                for c in 0..3 {
                    assert!((n0[c] as f64 - a.tt[c]).abs() <= 1e-6 * a.tt[c] + 1e-30);
                    assert!((n1[c] as f64 - a.trt[c]).abs() <= 1e-6 * a.trt[c] + 1e-30);
                }
            }
        }
    }

    #[test]
    fn texel_centre_convention_and_axes() {
        assert_eq!(texel_centre(0, 4), 0.125);
        assert_eq!(texel_centre(3, 4), 0.875);
        // Sine axis: centre 0 of 4 is sin θ = −0.75.
        assert!((m_axis_theta(LutVariant::Sine, 0.125).sin() + 0.75).abs() < 1e-15);
        // Angle axis: u = 0 is −90°, u = 1 is +90°.
        assert!((m_axis_theta(LutVariant::Angle, 0.0) + FRAC_PI_2).abs() < 1e-15);
        // N axes: Sine (0.5, 1) is φ = 90°, θ_D = 0; Angle (1, 1) is φ = 180°, θ_D = 90°.
        let (phi, td) = n_axis_angles(LutVariant::Sine, 0.5, 1.0);
        assert!((phi - 90.0 * DEG).abs() < 1e-12 && td.abs() < 1e-12);
        let (phi, td) = n_axis_angles(LutVariant::Angle, 1.0, 1.0);
        assert!((phi - PI).abs() < 1e-12 && (td - FRAC_PI_2).abs() < 1e-12);
        // The f32 coordinate functions agree with the f64 axis maps.
        let (u, v) = m_coords(LutVariant::Angle, 0.5f32, -1.0);
        assert!((u - (30.0f32 / 180.0 + 0.5)).abs() < 1e-6 && v.abs() < 1e-6);
        assert!((n_coord_u(LutVariant::Sine, -1.0)).abs() < 1e-7);
    }

    #[test]
    fn lut_converges_to_the_reference_with_size() {
        let p = MarschnerParams::default();
        let probes = [
            (10.0, -25.0, 20.0),
            (-30.0, 40.0, 170.0),
            (5.0, 5.0, 5.0),
            (45.0, 20.0, 90.0),
        ];
        for variant in [LutVariant::Sine, LutVariant::Angle] {
            let mut prev = f64::MAX;
            for n in [32, 128, 512] {
                let t = build_tables(&p, n, n, variant).unwrap();
                let mut err = 0.0;
                let mut total = 0.0;
                for (ti, tr, phi) in probes {
                    let (ti, tr, phi) = (ti * DEG, tr * DEG, phi * DEG);
                    let s = scattering(&p, ti, tr, phi);
                    let l = eval_lut(&t, ti.sin() as f32, tr.sin() as f32, phi.cos() as f32);
                    for c in 0..3 {
                        err += (l[c] as f64 - s[c]).abs();
                        total += s[c];
                    }
                }
                let rel = err / total;
                println!("{variant:?} n={n}: relative L1 at 4 probes {:.4} %", 100.0 * rel);
                assert!(rel < prev);
                prev = rel;
            }
            assert!(prev < 0.02);
        }
    }

    #[test]
    fn bad_sizes_and_params_are_errors() {
        let p = MarschnerParams::default();
        assert!(matches!(
            build_m_table(&p, 1, LutVariant::Sine),
            Err(LutError::BadSize { table: "M", size: 1 })
        ));
        assert!(matches!(
            build_n_tables(&p, 0, LutVariant::Angle),
            Err(LutError::BadSize { table: "N", .. })
        ));
        let mut bad = p;
        bad.eta = f64::NAN;
        let err = build_tables(&bad, 8, 8, LutVariant::Sine).unwrap_err();
        assert!(err.to_string().contains("eta"), "{err}");
    }
}
