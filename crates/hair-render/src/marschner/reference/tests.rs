//! Tests of `reference`.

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
        println!(
            "TT transmittance at θ_D={:.0}°, h={h}: {ratio:.6} (chord {chord:.6}, printed form {printed:.6})",
            theta_d / DEG
        );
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
    println!(
        "white furnace, narrow lobes, η=2.5, θ_r=0: {furnace:.5} (declared mean_h(1-F²+F³) = {albedo:.5})"
    );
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
