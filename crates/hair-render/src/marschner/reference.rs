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
mod tests;
