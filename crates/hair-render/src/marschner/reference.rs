//! f64 reference of the Marschner et al. 2003 fibre scattering function
//!
//! S(θ_i, θ_r, φ) = Σ_p M_p(θ_H) N_p(θ_D, φ) / cos²θ_D, p ∈ {R, TT, TRT},
//!
//! with θ_i, θ_r the longitudinal angles of light and eye (sin θ = dot(T, dir), T the fibre
//! tangent), φ = φ_r − φ_i their relative azimuth around the fibre (φ = 0: eye on the light's side,
//! backscatter; φ = π: forward scattering), θ_H = (θ_i + θ_r)/2 and θ_D = (θ_r − θ_i)/2.
//!
//! SPEC section 2 asks for five choices on which implementations disagree. They are pinned here,
//! each with a test in this file:
//!
//! 1. **Absorption path** ([`internal_transmittance`]): the geometric chord. A ray refracted to
//!    azimuthal angle γ_t crosses a unit-radius circle along 2 cos γ_t, lengthened by 1/cos θ_t in
//!    3D, so one pass transmits exp(−2 σ_a cos γ_t / cos θ_t). The printed 2(1 + cos 2γ_t) =
//!    4 cos² γ_t is not a path length (it is twice the chord at h = 0 and has the wrong shape).
//! 2. **TRT caustic** ([`trt_caustic`]): the caustic sits at the exact extremum of
//!    φ_TRT(h) = 4 asin(h/η') − 2 asin h (h_c = √((4 − η'²)/3)), not at the cubic approximation's.
//!    The glint weight is t = 1 for η' < 2 and t = 1 − smoothstep(2, 2 + Δη', η') above, which is
//!    continuous at η' = 2 (the printed smoothstep jumps from 1 to 0 there).
//! 3. **Bravais angle** ([`bravais_indices`]): η'(θ_D), η''(θ_D), and the refracted longitudinal
//!    angle θ_t for the absorption likewise from θ_D. Everything azimuthal then depends on cos θ_D
//!    and |φ| only, so S(θ_i, θ_r, φ) = S(θ_r, θ_i, φ) (reciprocity) and N fits a table indexed by
//!    (cos φ, cos θ_D).
//! 4. **Longitudinal Gaussian at θ_H** ([`longitudinal_m`]): M_p = g(β_p; θ_H − α_p) as printed,
//!    so a shift α moves the highlight cone θ_r ≈ −θ_i + 2α by 2α (the scale tilt α rotates the
//!    mirror direction by 2α) and the lobe's width in θ_r is 2β.
//! 5. **Energy normalisation** ([`ENERGY_SCALE`]): as printed S reflects about twice the light a
//!    lossless fibre receives, because g is normalised in θ_H while the sphere integral runs over
//!    θ_i = 2θ_H − θ_r. We multiply M by 1/2 (the Jacobian dθ_H/dθ_i), which makes M a unit-area
//!    density over θ_i. Declared white furnace, ∫ S cos θ_i dω_i with σ_a = 0: the lossless
//!    three-lobe albedo mean_h(1 − F² + F³) for narrow unshifted lobes at normal incidence
//!    (without caustic treatment), and half SPEC's printed figures for the shifted defaults
//!    (0.90..1.10 for θ_r in 0..60°, 0.6..0.8 at 85°; measured 0.93, 0.99, 1.05, 0.70). With
//!    α_R < 0 the furnace is not symmetric in θ_r (0.86 at −30°, 0.66 at −60°, 1.15 at −85°):
//!    the shifted cones meet the 1/cos²θ_D factor away from θ_i = −θ_r.
//!
//! Azimuthal roots: exact. R has the closed form h = −sin(φ/2); TT (monotone in h) and TRT (three
//! monotone pieces split at ±h_c when η' < 2) are solved by safeguarded Newton iteration inside a
//! bracket, to 1e-13 in h. The parallel Bravais index η'' drops below 1 for |θ_D| > 57.2° at
//! η = 1.55; there the parallel Fresnel term totally reflects for sin γ_i > η'' (a kink in R),
//! handled explicitly without NaN.

use std::f64::consts::PI;

use super::params::MarschnerParams;

/// Factor applied to every longitudinal term M_p: 1/2, making M a unit-area density over θ_i
/// (pinned choice 5; see the module docs).
pub const ENERGY_SCALE: f64 = 0.5;

/// Smallest cos θ_D the model evaluates at (θ_D within 0.06° of ±90°, reached only when light and
/// eye both graze the fibre from opposite ends); keeps η' and 1/cos²θ_D finite.
pub const COS_THETA_D_MIN: f64 = 1e-3;

/// Normalised Gaussian g(w; x) = exp(−x²/2w²) / (w √(2π)).
pub fn gaussian(width: f64, x: f64) -> f64 {
    (-(x * x) / (2.0 * width * width)).exp() / (width * (2.0 * PI).sqrt())
}

/// Longitudinal term of one lobe, as stored: `ENERGY_SCALE · g(β; θ_H − α)` (choice 4: the
/// Gaussian is evaluated at θ_H).
pub fn longitudinal_m(alpha_rad: f64, beta_rad: f64, theta_h_rad: f64) -> f64 {
    ENERGY_SCALE * gaussian(beta_rad, theta_h_rad - alpha_rad)
}

/// Strength-weighted longitudinal terms `[s_R M_R, s_TT M_TT, s_TRT M_TRT]` at θ_H.
pub fn longitudinal_lobes(params: &MarschnerParams, theta_h_rad: f64) -> [f64; 3] {
    let a = params.alpha_rad.to_array();
    let b = params.beta_rad.to_array();
    let s = params.strength.to_array();
    [0, 1, 2].map(|p| s[p] * longitudinal_m(a[p], b[p], theta_h_rad))
}

/// Bravais' virtual indices `(η', η'')` for the azimuthal (perpendicular) and parallel
/// polarisations at longitudinal angle θ (choice 3: we pass θ_D):
/// η' = √(η² − sin²θ)/cos θ, η'' = η² cos θ/√(η² − sin²θ). cos θ is clamped to
/// [`COS_THETA_D_MIN`].
pub fn bravais_indices(eta: f64, theta_rad: f64) -> (f64, f64) {
    let sin = theta_rad.sin();
    let cos = theta_rad.cos().abs().max(COS_THETA_D_MIN);
    let root = (eta * eta - sin * sin).max(0.0).sqrt();
    (root / cos, eta * eta * cos / root)
}

/// Fresnel reflectances `(R_s, R_p)` of a dielectric interface with relative index `n` (may be
/// below 1) at incidence angle γ; total internal reflection gives 1.
pub fn fresnel_sp(n: f64, gamma_rad: f64) -> (f64, f64) {
    let cos_i = gamma_rad.cos().abs();
    let sin_i = gamma_rad.sin();
    let sin_t2 = sin_i * sin_i / (n * n);
    if sin_t2 >= 1.0 {
        return (1.0, 1.0);
    }
    let cos_t = (1.0 - sin_t2).sqrt();
    let rs = (cos_i - n * cos_t) / (cos_i + n * cos_t);
    let rp = (n * cos_i - cos_t) / (n * cos_i + cos_t);
    (rs * rs, rp * rp)
}

/// Unpolarised Fresnel reflectance of the fibre in Bravais' 2D picture: perpendicular
/// polarisation with η', parallel with η'', averaged. Pass `(1/η', 1/η'')` and γ_t for the
/// internal reflection.
pub fn fresnel_mix(eta_perp: f64, eta_par: f64, gamma_rad: f64) -> f64 {
    let (rs, _) = fresnel_sp(eta_perp, gamma_rad);
    let (_, rp) = fresnel_sp(eta_par, gamma_rad);
    0.5 * (rs + rp)
}

/// Transmittance of one internal pass (choice 1, the geometric chord): `exp(−2 σ_a cos γ_t /
/// cos θ_t)` with σ_a per unit radius and θ_t the refracted longitudinal angle.
pub fn internal_transmittance(sigma_a_per_radius: f64, gamma_t_rad: f64, cos_theta_t: f64) -> f64 {
    (-2.0 * sigma_a_per_radius * gamma_t_rad.cos() / cos_theta_t).exp()
}

/// Exit azimuth of path p relative to pπ: ψ_p(h) = 2p asin(h/η') − 2 asin h (odd in h).
pub fn exit_azimuth(p: u32, eta_perp: f64, h: f64) -> f64 {
    2.0 * f64::from(p) * (h / eta_perp).asin() - 2.0 * h.asin()
}

/// dψ_p/dh.
fn exit_azimuth_dh(p: u32, eta_perp: f64, h: f64) -> f64 {
    2.0 * f64::from(p) / (eta_perp * eta_perp - h * h).sqrt() - 2.0 / (1.0 - h * h).max(0.0).sqrt()
}

/// d²ψ_p/dh².
fn exit_azimuth_dh2(p: u32, eta_perp: f64, h: f64) -> f64 {
    2.0 * f64::from(p) * h / (eta_perp * eta_perp - h * h).powf(1.5)
        - 2.0 * h / (1.0 - h * h).max(1e-300).powf(1.5)
}

/// Wraps an angle into [−π, π).
pub fn wrap_angle(x: f64) -> f64 {
    (x + PI).rem_euclid(2.0 * PI) - PI
}

/// Solves ψ_p(h) = target on [lo, hi] where ψ_p is monotone; `None` if target is outside the
/// interval's image. Safeguarded Newton: a Newton step that leaves the bracket is replaced by
/// bisection.
fn solve_monotone(p: u32, eta_perp: f64, target: f64, lo: f64, hi: f64) -> Option<f64> {
    let f = |h: f64| exit_azimuth(p, eta_perp, h) - target;
    let (mut a, mut b) = (lo, hi);
    let (fa, fb) = (f(a), f(b));
    if fa == 0.0 {
        return Some(a);
    }
    if fb == 0.0 {
        return Some(b);
    }
    if (fa > 0.0) == (fb > 0.0) {
        return None;
    }
    let increasing = fb > 0.0;
    let mut h = 0.5 * (a + b);
    for _ in 0..100 {
        let fh = f(h);
        if fh == 0.0 {
            return Some(h);
        }
        if (fh > 0.0) == increasing {
            b = h;
        } else {
            a = h;
        }
        let d = exit_azimuth_dh(p, eta_perp, h);
        let newton = h - fh / d;
        let next = if newton.is_finite() && newton > a && newton < b {
            newton
        } else {
            0.5 * (a + b)
        };
        if (next - h).abs() < 1e-13 || b - a < 1e-13 {
            return Some(next);
        }
        h = next;
    }
    Some(h)
}

/// Where and how strongly the TRT glint is placed (choice 2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrtCaustic {
    /// Offset h_c of the caustic ray (0 once η' ≥ 2).
    pub h_c: f64,
    /// Azimuth φ_c of the caustic, radians (glints at ±φ_c; 0 once η' ≥ 2).
    pub phi_c_rad: f64,
    /// Offset range Δh the glint integrates over.
    pub delta_h: f64,
    /// Glint weight t ∈ [0, 1]: 1 while the caustic exists, fading as 1 − smoothstep(2, 2 + Δη', η').
    pub t: f64,
}

/// Hermite smoothstep, 0 below `e0`, 1 above `e1`.
pub fn smoothstep(e0: f64, e1: f64, x: f64) -> f64 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// TRT caustic at azimuthal index η' (choice 2: exact location, continuous fade).
pub fn trt_caustic(params: &MarschnerParams, eta_perp: f64) -> TrtCaustic {
    let c = &params.caustic;
    if eta_perp < 2.0 {
        let h_c = ((4.0 - eta_perp * eta_perp) / 3.0).sqrt();
        let curvature = exit_azimuth_dh2(2, eta_perp, h_c).abs();
        let glint_dh = 2.0 * (2.0 * c.glint_width_rad / curvature).sqrt();
        TrtCaustic {
            h_c,
            phi_c_rad: exit_azimuth(2, eta_perp, h_c),
            delta_h: if glint_dh.is_finite() {
                c.max_delta_h.min(glint_dh)
            } else {
                c.max_delta_h
            },
            t: 1.0,
        }
    } else {
        TrtCaustic {
            h_c: 0.0,
            phi_c_rad: 0.0,
            delta_h: c.max_delta_h,
            t: 1.0 - smoothstep(2.0, 2.0 + c.fade_eta, eta_perp),
        }
    }
}

/// Azimuthal terms at one (θ_D, φ): N_R is achromatic, N_TT and N_TRT are RGB.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AzimuthalLobes {
    /// N_R.
    pub r: f64,
    /// N_TT per RGB channel.
    pub tt: [f64; 3],
    /// N_TRT per RGB channel, caustic treatment included.
    pub trt: [f64; 3],
}

/// Everything about a given θ_D that does not depend on φ.
struct FibreSlice {
    eta_perp: f64,
    eta_par: f64,
    /// σ_a / cos θ_t per channel.
    sigma_path: [f64; 3],
}

impl FibreSlice {
    fn new(params: &MarschnerParams, theta_d_rad: f64) -> Self {
        let (eta_perp, eta_par) = bravais_indices(params.eta, theta_d_rad);
        let sin_d = theta_d_rad.sin();
        let cos_theta_t = (1.0 - sin_d * sin_d / (params.eta * params.eta)).sqrt();
        Self {
            eta_perp,
            eta_par,
            sigma_path: params.sigma_a_per_radius.map(|s| s / cos_theta_t),
        }
    }

    /// Attenuation A(p, h) per channel for p ≥ 1.
    fn attenuation(&self, p: u32, h: f64) -> [f64; 3] {
        let gamma_i = h.asin();
        let gamma_t = (h / self.eta_perp).asin();
        let f_ext = fresnel_mix(self.eta_perp, self.eta_par, gamma_i);
        let f_int = fresnel_mix(1.0 / self.eta_perp, 1.0 / self.eta_par, gamma_t);
        let surface = (1.0 - f_ext) * (1.0 - f_ext) * f_int.powi(p as i32 - 1);
        self.sigma_path
            .map(|s| surface * internal_transmittance(s, gamma_t, 1.0).powi(p as i32))
    }

    /// Σ over roots of A(p, h)/|2 dψ/dh|, for the roots in `roots`.
    fn root_sum(&self, p: u32, roots: &[f64]) -> [f64; 3] {
        let mut sum = [0.0; 3];
        for &h in roots {
            let d = exit_azimuth_dh(p, self.eta_perp, h).abs();
            if d.is_nan() || d <= 0.0 || d.is_infinite() {
                continue;
            }
            let a = self.attenuation(p, h);
            for c in 0..3 {
                sum[c] += a[c] / (2.0 * d);
            }
        }
        sum
    }
}

/// Attenuation `A(p, h)` per RGB channel of lobe `p` (0 R, 1 TT, 2 TRT) at offset `h` in
/// [−1, 1] and longitudinal angle θ_D (Bravais indices and the absorption path from θ_D), and
/// the exit azimuth `φ_p(h) = ψ_p(h) + pπ`, wrapped into [−π, π). Since `N_p = Σ_roots A /
/// |2 dφ/dh|`, the integral of `N_p` over a set of azimuths is half the integral of `A` over
/// the offsets that exit into it (the caustic treatment of TRT aside).
pub fn lobe_attenuation_at(params: &MarschnerParams, theta_d_rad: f64, p: u32, h: f64) -> ([f64; 3], f64) {
    let slice = FibreSlice::new(params, theta_d_rad);
    let phi = wrap_angle(exit_azimuth(p, slice.eta_perp, h) + f64::from(p) * PI);
    if p == 0 {
        let r = fresnel_mix(slice.eta_perp, slice.eta_par, h.asin());
        ([r; 3], phi)
    } else {
        (slice.attenuation(p, h), phi)
    }
}

/// Azimuthal terms N_p(θ_D, φ), exact roots (see the module docs).
pub fn azimuthal_lobes(params: &MarschnerParams, theta_d_rad: f64, phi_rad: f64) -> AzimuthalLobes {
    let slice = FibreSlice::new(params, theta_d_rad);
    let phi = wrap_angle(phi_rad);

    // R: h = −sin(φ/2), |2 dψ/dh|⁻¹ = cos(φ/2)/4.
    let gamma_r = -phi / 2.0;
    let r = fresnel_mix(slice.eta_perp, slice.eta_par, gamma_r) * (phi / 2.0).cos() / 4.0;

    // TT: ψ_1 is monotone decreasing on [−1, 1].
    let tt_target = wrap_angle(phi - PI);
    let tt_roots: Vec<f64> = solve_monotone(1, slice.eta_perp, tt_target, -1.0, 1.0)
        .into_iter()
        .collect();
    let tt = slice.root_sum(1, &tt_roots);

    // TRT: up to three roots, pieces split at ±h_c while a caustic exists.
    let trt_target = wrap_angle(phi - 2.0 * PI);
    let caustic = trt_caustic(params, slice.eta_perp);
    let mut trt_roots = Vec::with_capacity(3);
    if slice.eta_perp < 2.0 {
        let hc = caustic.h_c;
        for (lo, hi) in [(-1.0, -hc), (-hc, hc), (hc, 1.0)] {
            trt_roots.extend(solve_monotone(2, slice.eta_perp, trt_target, lo, hi));
        }
    } else {
        trt_roots.extend(solve_monotone(2, slice.eta_perp, trt_target, -1.0, 1.0));
    }
    let mut trt = slice.root_sum(2, &trt_roots);

    // Caustic: damp the singular root sum around ±φ_c and add the glint.
    let w = params.caustic.glint_width_rad;
    let g0 = gaussian(w, 0.0);
    let g_minus = gaussian(w, wrap_angle(phi - caustic.phi_c_rad));
    let g_plus = gaussian(w, wrap_angle(phi + caustic.phi_c_rad));
    let damp = (1.0 - caustic.t * g_minus / g0) * (1.0 - caustic.t * g_plus / g0);
    let glint_a = slice.attenuation(2, caustic.h_c);
    let glint = caustic.t * params.caustic.glint_scale * caustic.delta_h * (g_minus + g_plus);
    for c in 0..3 {
        trt[c] = trt[c] * damp + glint * glint_a[c];
    }
    AzimuthalLobes { r, tt, trt }
}

/// Combines strength-weighted M terms with N terms and the 1/cos²θ_D factor.
pub fn combine(m: [f64; 3], n: &AzimuthalLobes, cos_theta_d: f64) -> [f64; 3] {
    let inv_cos2 = 1.0 / cos_theta_d.abs().max(COS_THETA_D_MIN).powi(2);
    [0, 1, 2].map(|c| (m[0] * n.r + m[1] * n.tt[c] + m[2] * n.trt[c]) * inv_cos2)
}

/// The fibre scattering function S(θ_i, θ_r, φ), RGB, angles in radians (θ in [−π/2, π/2]).
pub fn scattering(params: &MarschnerParams, theta_i_rad: f64, theta_r_rad: f64, phi_rad: f64) -> [f64; 3] {
    let theta_h = 0.5 * (theta_i_rad + theta_r_rad);
    let theta_d = 0.5 * (theta_r_rad - theta_i_rad);
    let m = longitudinal_lobes(params, theta_h);
    let n = azimuthal_lobes(params, theta_d, phi_rad);
    combine(m, &n, theta_d.cos())
}

/// S from the quantities a shader has: sin θ_i = dot(T, L), sin θ_r = dot(T, E) and cos φ (of the
/// projections of L and E onto the normal plane). Inputs are clamped to [−1, 1].
pub fn scattering_from_dots(params: &MarschnerParams, sin_ti: f64, sin_tr: f64, cos_phi: f64) -> [f64; 3] {
    let ti = sin_ti.clamp(-1.0, 1.0).asin();
    let tr = sin_tr.clamp(-1.0, 1.0).asin();
    scattering(params, ti, tr, cos_phi.clamp(-1.0, 1.0).acos())
}

/// Directional albedo ∫ S cos θ_i dω_i = ∫∫ S cos²θ_i dθ_i dφ of the fibre seen from θ_r, RGB,
/// by the midpoint rule on `n_theta` x `n_phi` cells (φ over [0, π], doubled: S depends on |φ|).
/// With σ_a = 0 this is the white furnace of pinned choice 5.
pub fn directional_albedo(
    params: &MarschnerParams,
    theta_r_rad: f64,
    n_theta: usize,
    n_phi: usize,
) -> [f64; 3] {
    let dt = PI / n_theta as f64;
    let dp = PI / n_phi as f64;
    let mut sum = [0.0; 3];
    for i in 0..n_theta {
        let ti = -PI / 2.0 + (i as f64 + 0.5) * dt;
        let w = ti.cos().powi(2) * dt * dp * 2.0;
        for j in 0..n_phi {
            let phi = (j as f64 + 0.5) * dp;
            let s = scattering(params, ti, theta_r_rad, phi);
            for c in 0..3 {
                sum[c] += s[c] * w;
            }
        }
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::marschner::params::PerLobe;
    use std::f64::consts::FRAC_PI_2;

    const DEG: f64 = PI / 180.0;

    fn lossless(mut p: MarschnerParams) -> MarschnerParams {
        p.sigma_a_per_radius = [0.0; 3];
        p
    }

    fn white_furnace(p: &MarschnerParams, theta_r: f64, n_theta: usize, n_phi: usize) -> f64 {
        directional_albedo(p, theta_r, n_theta, n_phi)[1]
    }

    /// Fresnel of a plain dielectric, written out independently of the code under test.
    fn plain_fresnel(eta: f64, gamma: f64) -> f64 {
        let (si, ci) = gamma.sin_cos();
        let st = si / eta;
        let ct = (1.0 - st * st).sqrt();
        let rs = ((ci - eta * ct) / (ci + eta * ct)).powi(2);
        let rp = ((eta * ci - ct) / (eta * ci + ct)).powi(2);
        0.5 * (rs + rp)
    }

    #[test]
    fn choice1_absorption_uses_the_geometric_chord() {
        let p = MarschnerParams {
            sigma_a_per_radius: [0.3; 3],
            ..MarschnerParams::default()
        };
        let clear = lossless(p);
        // TT root with offset h at θ_D: φ = π + ψ_1(h), computed here by hand.
        for (theta_d, h) in [(0.0, 0.0), (0.0, 0.6), (30.0 * DEG, 0.4)] {
            let (sd, cd) = f64::sin_cos(theta_d);
            let eta_p = (1.55f64.powi(2) - sd * sd).sqrt() / cd;
            let gamma_t = (h / eta_p).asin();
            let phi = PI + 2.0 * gamma_t - 2.0 * f64::asin(h);
            let cos_theta_t = (1.0 - sd * sd / 1.55f64.powi(2)).sqrt();
            let ratio = azimuthal_lobes(&p, theta_d, phi).tt[0] / azimuthal_lobes(&clear, theta_d, phi).tt[0];
            let chord = (-2.0 * 0.3 * gamma_t.cos() / cos_theta_t).exp();
            let printed = (-2.0 * 0.3 * (1.0 + (2.0 * gamma_t).cos()) / cos_theta_t).exp();
            println!("TT transmittance at θ_D={:.0}°, h={h}: {ratio:.6} (chord {chord:.6}, printed form {printed:.6})", theta_d / DEG);
            assert!((ratio - chord).abs() < 1e-9, "{ratio} vs chord {chord}");
            assert!((ratio - printed).abs() > 1e-3);
        }
    }

    #[test]
    fn choice2_trt_caustic_exact_location_and_continuous_fade() {
        let p = MarschnerParams::default();
        // At θ_D = 0, η' = η = 1.55: h_c and φ_c by hand.
        let eta: f64 = 1.55;
        let h_c = ((4.0 - eta * eta) / 3.0).sqrt();
        let phi_c = 4.0 * (h_c / eta).asin() - 2.0 * h_c.asin();
        let c = trt_caustic(&p, eta);
        println!(
            "TRT caustic at η'=1.55: h_c={:.6} φ_c={:.4}° (hand: {h_c:.6}, {:.4}°)",
            c.h_c,
            c.phi_c_rad / DEG,
            phi_c / DEG
        );
        assert!((c.h_c - h_c).abs() < 1e-12 && (c.phi_c_rad - phi_c).abs() < 1e-12);
        assert_eq!(c.t, 1.0);

        // With a dominant glint, N_TRT peaks at φ_c.
        let mut strong = lossless(p);
        strong.caustic.glint_scale = 50.0;
        strong.caustic.glint_width_rad = 2.0 * DEG;
        let mut best = (0.0, 0.0);
        for k in 0..4000 {
            let phi = k as f64 * 0.5 * PI / 4000.0;
            let v = azimuthal_lobes(&strong, 0.0, phi).trt[0];
            if v > best.1 {
                best = (phi, v);
            }
        }
        println!("glint peak at {:.3}°, φ_c {:.3}°", best.0 / DEG, phi_c / DEG);
        assert!((best.0 - phi_c).abs() < 0.1 * DEG);

        // η' = 2 at sin²θ_D = (4 − η²)/3. N_TRT must be continuous across it (the printed
        // smoothstep would switch the glint off abruptly).
        let theta_2 = ((4.0 - eta * eta) / 3.0).sqrt().asin();
        for phi in [0.0, 0.05, 0.2] {
            let below = azimuthal_lobes(&p, theta_2 - 1e-7, phi).trt[0];
            let above = azimuthal_lobes(&p, theta_2 + 1e-7, phi).trt[0];
            println!("N_TRT across η'=2 at φ={phi}: {below:.6} | {above:.6}");
            assert!(
                (below - above).abs() < 1e-3 * below.abs().max(1e-3),
                "{below} vs {above}"
            );
        }
        // Fade direction: t falls from 1 at η' = 2 to 0 at 2 + Δη'.
        assert_eq!(trt_caustic(&p, 2.0).t, 1.0);
        assert!((trt_caustic(&p, 2.0 + p.caustic.fade_eta / 2.0).t - 0.5).abs() < 1e-12);
        assert_eq!(trt_caustic(&p, 2.0 + p.caustic.fade_eta).t, 0.0);
        // Beyond the fade, k_G has no effect.
        let theta_far = 60.0 * DEG; // η' ≈ 2.9
        let mut no_glint = p;
        no_glint.caustic.glint_scale = 0.0;
        let a = azimuthal_lobes(&p, theta_far, 0.1).trt;
        let b = azimuthal_lobes(&no_glint, theta_far, 0.1).trt;
        assert_eq!(a, b);
    }

    #[test]
    fn choice3_bravais_from_theta_d_gives_reciprocity() {
        let p = MarschnerParams::default();
        // N_R at φ = 0 is F(η'(θ_D), η''(θ_D), 0)/4 with η', η'' by hand from θ_D.
        let (ti, tr) = (-10.0 * DEG, 50.0 * DEG);
        let td: f64 = 0.5 * (tr - ti);
        let (s, c) = td.sin_cos();
        let root = (1.55f64.powi(2) - s * s).sqrt();
        let (ep, epp) = (root / c, 1.55f64.powi(2) * c / root);
        let expect = 0.5 * (((1.0 - ep) / (1.0 + ep)).powi(2) + ((epp - 1.0) / (epp + 1.0)).powi(2)) / 4.0;
        let got = azimuthal_lobes(&p, td, 0.0).r;
        assert!((got - expect).abs() < 1e-14, "{got} vs {expect}");

        let mut worst: f64 = 0.0;
        for k in 0..200 {
            let x = k as f64;
            let ti = ((x * 0.731).sin()) * 1.5;
            let tr = ((x * 1.379 + 0.4).sin()) * 1.5;
            let phi = (x * 2.113).rem_euclid(2.0 * PI) - PI;
            let a = scattering(&p, ti, tr, phi);
            let b = scattering(&p, tr, ti, phi);
            let c = scattering(&p, tr, ti, -phi);
            for ch in 0..3 {
                let scale = a[ch].abs().max(1e-12);
                worst = worst
                    .max((a[ch] - b[ch]).abs() / scale)
                    .max((a[ch] - c[ch]).abs() / scale);
            }
        }
        println!("reciprocity: worst relative asymmetry {worst:e}");
        assert!(worst < 1e-9);
    }

    /// θ_r of the maximum of S for fixed θ_i and φ, by a fine scan plus parabolic refinement.
    fn peak_theta_r(p: &MarschnerParams, ti: f64, phi: f64) -> f64 {
        let n = 1800;
        let f = |k: usize| {
            let tr = -FRAC_PI_2 + PI * k as f64 / n as f64;
            (tr, scattering(p, ti, tr, phi)[0])
        };
        let (mut kbest, mut vbest) = (1, f64::MIN);
        for k in 1..n {
            let v = f(k).1;
            if v > vbest {
                kbest = k;
                vbest = v;
            }
        }
        let (t0, y0) = f(kbest - 1);
        let (t1, y1) = f(kbest);
        let (_, y2) = f(kbest + 1);
        let h = t1 - t0;
        t1 + 0.5 * h * (y0 - y2) / (y0 - 2.0 * y1 + y2)
    }

    #[test]
    fn choice4_shift_moves_the_peak_by_twice_alpha() {
        let only = |which: usize, alpha: f64| {
            let mut p = MarschnerParams::from_r_lobe(-5.0 * DEG, 5.0 * DEG, [0.2; 3]);
            let mut s = [0.0; 3];
            s[which] = 1.0;
            p.strength = PerLobe {
                r: s[0],
                tt: s[1],
                trt: s[2],
            };
            match which {
                0 => p.alpha_rad.r = alpha,
                1 => p.alpha_rad.tt = alpha,
                _ => p.alpha_rad.trt = alpha,
            }
            p
        };
        let ti = 20.0 * DEG;
        for (which, phi, name) in [(0, 0.0, "R"), (1, PI, "TT")] {
            let a = peak_theta_r(&only(which, -2.0 * DEG), ti, phi);
            let b = peak_theta_r(&only(which, -7.0 * DEG), ti, phi);
            println!(
                "{name}: peak θ_r {:.3}° -> {:.3}° (moved {:.3}°, expect -10°)",
                a / DEG,
                b / DEG,
                (b - a) / DEG
            );
            assert!(((b - a) - (-10.0 * DEG)).abs() < 0.3 * DEG);
        }
        // The stored M term itself peaks exactly at θ_H = α.
        assert!(longitudinal_m(0.1, 0.05, 0.1) > longitudinal_m(0.1, 0.05, 0.1001));
        assert!(longitudinal_m(0.1, 0.05, 0.1) > longitudinal_m(0.1, 0.05, 0.0999));
    }

    #[test]
    fn choice5_white_furnace_matches_declared_normalisation() {
        // Exact check: narrow lobes, no shift, η = 2.5 so η' > 2 + Δη' (no caustic treatment, which
        // is not energy-preserving by design). Then ∫ N dφ = mean_h Σ_p A(p, h) = mean_h(1 − F² + F³).
        let mut p = lossless(MarschnerParams::from_r_lobe(0.0, 1.0 * DEG, [0.0; 3]));
        p.alpha_rad = PerLobe {
            r: 0.0,
            tt: 0.0,
            trt: 0.0,
        };
        p.beta_rad = PerLobe {
            r: 1.0 * DEG,
            tt: 1.0 * DEG,
            trt: 1.0 * DEG,
        };
        p.eta = 2.5;
        let n = 20000;
        let albedo: f64 = (0..n)
            .map(|k| {
                let h: f64 = -1.0 + 2.0 * (k as f64 + 0.5) / n as f64;
                let f = plain_fresnel(2.5, h.asin());
                1.0 - f * f + f * f * f
            })
            .sum::<f64>()
            / n as f64;
        let furnace = white_furnace(&p, 0.0, 720, 720);
        println!("white furnace, narrow lobes, η=2.5, θ_r=0: {furnace:.5} (declared mean_h(1-F²+F³) = {albedo:.5})");
        assert!((furnace - albedo).abs() < 0.01 * albedo);

        // Default blonde parameters made lossless: half the SPEC's printed 1.88..2.19 (θ_r 0..60°)
        // and 1.4 (85°), with a margin for the caustic treatment, which neither conserves nor is
        // specified identically everywhere.
        let p = lossless(MarschnerParams::default());
        for (deg, lo, hi) in [
            (0.0, 0.90, 1.10),
            (30.0, 0.90, 1.10),
            (60.0, 0.90, 1.10),
            (85.0, 0.6, 0.8),
        ] {
            let f = white_furnace(&p, deg * DEG, 360, 720);
            println!("white furnace, default lossless, θ_r={deg}°: {f:.4} (declared {lo}..{hi})");
            assert!(f > lo && f < hi, "{f}");
        }
    }

    #[test]
    fn r_kink_beyond_57_degrees_is_finite() {
        // η'' = 1 at sin²θ = η²/(η² + 1).
        let eta: f64 = 1.55;
        let kink = (eta * eta / (eta * eta + 1.0)).sqrt().asin();
        println!("parallel Bravais index reaches 1 at θ_D = {:.2}°", kink / DEG);
        assert!((kink / DEG - 57.2).abs() < 0.05);
        let (_, below) = bravais_indices(eta, kink - 1e-6);
        let (_, above) = bravais_indices(eta, kink + 1e-6);
        assert!(below > 1.0 && above < 1.0);
        // Past the kink the parallel term totally reflects for sin γ > η''.
        let (_, rp) = fresnel_sp(0.8, 60.0 * DEG);
        assert_eq!(rp, 1.0);

        let p = MarschnerParams::default();
        for i in 0..=400 {
            let td = (50.0 + 40.0 * i as f64 / 400.0) * DEG;
            for j in 0..=90 {
                let phi = PI * j as f64 / 90.0;
                let n = azimuthal_lobes(&p, td, phi);
                let all = [n.r, n.tt[0], n.tt[1], n.tt[2], n.trt[0], n.trt[1], n.trt[2]];
                assert!(
                    all.iter().all(|v| v.is_finite() && *v >= 0.0),
                    "θ_D={td} φ={phi}: {all:?}"
                );
            }
        }
        // And the full S, including the grazing corners.
        for (ti, tr) in [(-FRAC_PI_2, FRAC_PI_2), (FRAC_PI_2, FRAC_PI_2), (-1.2, 1.5)] {
            let s = scattering(&p, ti, tr, 0.3);
            assert!(s.iter().all(|v| v.is_finite() && *v >= 0.0), "{s:?}");
        }
    }

    #[test]
    fn n_r_closed_form_at_normal_incidence() {
        // θ_D = 0, φ = 0: h = 0, F = ((η−1)/(η+1))², N_R = F/4.
        let p = MarschnerParams::default();
        let f0 = ((1.55f64 - 1.0) / 2.55).powi(2);
        let got = azimuthal_lobes(&p, 0.0, 0.0).r;
        assert!((got - f0 / 4.0).abs() < 1e-15);
        // TT at φ = π is the h = 0 ray: (1−F0)² e^{−2σ}/|2 ψ'(0)|, ψ'(0) = 2/η − 2.
        let tt = azimuthal_lobes(&p, 0.0, PI).tt;
        for (got, sigma) in tt.iter().zip(p.sigma_a_per_radius) {
            let expect = (1.0 - f0).powi(2) * (-2.0 * sigma).exp() / (4.0 * (1.0 - 1.0 / 1.55));
            assert!((got - expect).abs() < 1e-12, "{got} vs {expect}");
        }
    }

    #[test]
    fn defaults_show_three_highlights() {
        let p = MarschnerParams::default();
        let ti = 0.0;
        // R (φ = 0): white, peak near θ_r = 2α_R.
        let r_peak = peak_theta_r(
            &{
                let mut q = p;
                q.strength.tt = 0.0;
                q.strength.trt = 0.0;
                q
            },
            ti,
            0.0,
        );
        let trt_peak = peak_theta_r(
            &{
                let mut q = p;
                q.strength.tt = 0.0;
                q.strength.r = 0.0;
                q
            },
            ti,
            0.0,
        );
        println!("R peak {:.2}°, TRT peak {:.2}°", r_peak / DEG, trt_peak / DEG);
        assert!(r_peak < -10.0 * DEG && trt_peak > 15.0 * DEG);
        let r = scattering(&p, ti, r_peak, 0.0);
        let trt = scattering(&p, ti, trt_peak, 0.0);
        let tt = scattering(&p, ti, 0.0, PI);
        println!("S at R peak {r:?}, TRT peak {trt:?}, back-lit TT {tt:?}");
        assert!(trt[0] > 1.5 * trt[2], "TRT is coloured");
        assert!(tt[0] > r[0], "back-lit TT is strong");
        assert!(tt[0] > 1.2 * tt[2], "TT is coloured");
    }
}
