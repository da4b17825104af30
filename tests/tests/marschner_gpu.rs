//! The Marschner tables on a real Vulkan device (lavapipe in CI) with validation and
//! synchronization validation on: the GPU build against the f64 CPU build, GPU sampling
//! against the CPU sampler model, the SPEC section 2 metric of both, and the f32 GLSL
//! `marschner_analytic()` against the f64 reference.

use std::sync::Arc;

use hair_render::marschner::bench::gpu_lut_build_bench;
use hair_render::marschner::gpu::MarschnerGpuParams;
use hair_render::marschner::gpu_pass::{MarschnerGpuError, MarschnerLutPass, MarschnerLuts};
use hair_render::marschner::lut::{
    build_tables, eval_lut, m_axis_theta, m_coords, n_axis_angles, n_axis_d, n_coord_u, texel_centre,
    LutVariant, MarschnerTables,
};
use hair_render::marschner::metric::{
    lut_accuracy_bench, spec_metric_params, MetricConfig, ViewReference, SPEC_IDEAL_SINE_LAYOUT,
};
use hair_render::marschner::params::MarschnerParams;
use hair_render::marschner::probe::{MarschnerAnalyticProbe, MarschnerLutProbe};
use hair_render::marschner::reference::{
    azimuthal_lobes, longitudinal_lobes, scattering, scattering_from_dots, COS_THETA_D_MIN,
};
use hair_render::marschner::sampler::{sample_linear_clamp, TextureView};
use nalu_tests::gpu;
use vk_core::access::AccessType;
use vk_core::graph::FrameGraph;
use vk_core::Context;

const VARIANTS: [LutVariant; 2] = [LutVariant::Sine, LutVariant::Angle];

/// Builds tables on the GPU for `params` in one submission (first build) and reads them back;
/// with the graph that knows them.
fn gpu_tables_with_graph(
    ctx: &Arc<Context>,
    pass: &MarschnerLutPass,
    params: &MarschnerParams,
    m_size: u32,
    n_size: u32,
    variant: LutVariant,
) -> (MarschnerLuts, MarschnerTables, FrameGraph) {
    let mut luts = MarschnerLuts::new(ctx, m_size, n_size, variant).unwrap();
    let mut graph = FrameGraph::new();
    let mut built = false;
    ctx.submit_and_wait(|cmd| {
        built = pass
            .record_in_graph_if_changed(ctx, cmd, &mut graph, &mut luts, params)
            .unwrap();
        Ok(())
    })
    .unwrap();
    assert!(built, "the first call must build");
    let tables = luts.download().unwrap();
    (luts, tables, graph)
}

/// [`gpu_tables_with_graph`] without the graph.
fn gpu_tables(
    ctx: &Arc<Context>,
    pass: &MarschnerLutPass,
    params: &MarschnerParams,
    m_size: u32,
    n_size: u32,
    variant: LutVariant,
) -> (MarschnerLuts, MarschnerTables) {
    let (luts, tables, _) = gpu_tables_with_graph(ctx, pass, params, m_size, n_size, variant);
    (luts, tables)
}

/// Deterministic uniform numbers in [0, 1) (splitmix64).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f32 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 40) as f32 / (1u64 << 24) as f32
    }
    fn signed(&mut self) -> f32 {
        2.0 * self.next() - 1.0
    }
}

/// Probe points: random ones plus the edges and corners of every axis (clamp-to-edge).
fn probe_points(count: usize, seed: u64) -> Vec<[f32; 3]> {
    let mut rng = Rng(seed);
    let mut points: Vec<[f32; 3]> = (0..count)
        .map(|_| [rng.signed(), rng.signed(), rng.signed()])
        .collect();
    for a in [-1.0, -0.999, 0.0, 0.5, 0.999, 1.0] {
        for b in [-1.0, -0.3, 0.0, 1.0] {
            for c in [-1.0, -0.5, 0.0, 0.7, 1.0] {
                points.push([a, b, c]);
            }
        }
    }
    points
}

/// Angle error the GPU's f32 evaluation may carry: lavapipe's two-argument atan (through which
/// marschner_math.glsl computes every asin/acos) is off by up to 3.4e-6 rad over [-1, 1]; one
/// f32 ulp of π/2 is 1.2e-7. 1e-5 rad leaves a 3x margin.
const ANGLE_ERROR_RAD: f64 = 1e-5;

/// f64 M texel (as build_m_table stores it) at longitudinal angles θ_i, θ_r.
fn m_texel(params: &MarschnerParams, variant: LutVariant, ti: f64, tr: f64) -> [f64; 4] {
    let (th, td) = (0.5 * (ti + tr), 0.5 * (tr - ti));
    let inv_cos2 = 1.0 / td.cos().max(COS_THETA_D_MIN).powi(2);
    let m = longitudinal_lobes(params, th);
    [
        m[0] * inv_cos2,
        m[1] * inv_cos2,
        m[2] * inv_cos2,
        n_axis_d(variant, td),
    ]
}

/// f64 N0 and N1 texels (as build_n_tables stores them) at θ_D, φ.
fn n_texels(params: &MarschnerParams, td: f64, phi: f64) -> [[f64; 4]; 2] {
    let a = azimuthal_lobes(params, td, phi);
    [
        [a.tt[0], a.tt[1], a.tt[2], a.r],
        [a.trt[0], a.trt[1], a.trt[2], 0.0],
    ]
}

/// Largest change of `f` per channel when both angles move by ±ANGLE_ERROR_RAD: how much an
/// f32 evaluation with that input error may differ from the exact value, whatever the local
/// conditioning (steep Gaussian flanks, the Fresnel kink past θ_D = 57.2°, the TRT caustic).
fn angle_envelope(f: impl Fn(f64, f64) -> [f64; 4], a: f64, b: f64) -> [f64; 4] {
    let centre = f(a, b);
    let mut env = [0.0f64; 4];
    for (da, db) in [
        (-1.0, -1.0),
        (-1.0, 1.0),
        (1.0, -1.0),
        (1.0, 1.0),
        (0.0, 1.0),
        (1.0, 0.0),
    ] {
        let v = f(a + da * ANGLE_ERROR_RAD, b + db * ANGLE_ERROR_RAD);
        for c in 0..4 {
            env[c] = env[c].max((v[c] - centre[c]).abs());
        }
    }
    env
}

#[test]
fn gpu_tables_equal_the_f64_cpu_build_at_texel_centres() {
    // The GPU evaluates marschner.glsl in f32 at the same texel centres the CPU evaluates the
    // f64 reference at (build_tables). Non-square sizes (M 32, N 36) check that one dispatch
    // covers both tables (36 is not a multiple of the 8 × 8 group).
    //
    // Tolerance per texel and channel: twice the f64 model's change under an input angle error
    // of ANGLE_ERROR_RAD (angle_envelope), plus 1e-4 relative for f32 arithmetic along the ~100
    // operations of an evaluation (a few hundred f32 roundings of 6e-8, some amplified by
    // exp's argument), plus 1e-6 of the channel's peak (Gaussian tails below f32's normal
    // range flush to zero).
    let gpu = gpu();
    let pass = MarschnerLutPass::new(&gpu).unwrap();
    let params = MarschnerParams::default();
    let (m_size, n_size) = (32usize, 36usize);
    for variant in VARIANTS {
        let (_luts, got) = gpu_tables(&gpu, &pass, &params, m_size as u32, n_size as u32, variant);
        let want = build_tables(&params, m_size, n_size, variant).unwrap();
        assert_eq!(
            (got.m.len(), got.n0.len(), got.n1.len()),
            (32 * 32, 36 * 36, 36 * 36)
        );
        // Per texel: the envelope of every table.
        let mut env_m = Vec::with_capacity(m_size * m_size);
        for y in 0..m_size {
            for x in 0..m_size {
                let ti = m_axis_theta(variant, texel_centre(x, m_size));
                let tr = m_axis_theta(variant, texel_centre(y, m_size));
                env_m.push(angle_envelope(|a, b| m_texel(&params, variant, a, b), ti, tr));
            }
        }
        let (mut env_n0, mut env_n1) = (Vec::new(), Vec::new());
        for y in 0..n_size {
            for x in 0..n_size {
                let (phi, td) = n_axis_angles(variant, texel_centre(x, n_size), texel_centre(y, n_size));
                env_n0.push(angle_envelope(|a, b| n_texels(&params, a, b)[0], td, phi));
                env_n1.push(angle_envelope(|a, b| n_texels(&params, a, b)[1], td, phi));
            }
        }
        let tables = [
            ("M", &got.m, &want.m, &env_m, m_size),
            ("N0", &got.n0, &want.n0, &env_n0, n_size),
            ("N1", &got.n1, &want.n1, &env_n1, n_size),
        ];
        for (name, g, w, env, n) in tables {
            for c in 0..4 {
                let peak = w.iter().map(|t| t[c].abs()).fold(0.0f32, f32::max) as f64;
                let (mut max_abs, mut max_rel, mut worst) = (0.0f64, 0.0f64, (0.0f64, 0usize));
                for (k, (a, b)) in g.iter().zip(w.iter()).enumerate() {
                    let (a, b) = (a[c] as f64, b[c] as f64);
                    assert!(a.is_finite(), "{variant:?} {name}[{c}] texel {k} is not finite");
                    let err = (a - b).abs();
                    max_abs = max_abs.max(err);
                    // Relative error only where the value is not negligible against the
                    // channel's peak (tails of the Gaussians reach f32 denormals).
                    if b.abs() > 1e-4 * peak {
                        max_rel = max_rel.max(err / b.abs());
                    }
                    let tol = 2.0 * env[k][c] + 1e-4 * b.abs() + 1e-6 * peak;
                    if err > worst.0 * tol {
                        worst = (err / tol.max(f64::MIN_POSITIVE), k);
                    }
                }
                println!(
                    "{variant:?} {name}[{c}] ({n}²): peak {peak:.3e}, max abs {max_abs:.2e}, max rel {max_rel:.2e} (values > 1e-4 peak), worst error / tolerance {:.3} at texel ({}, {})",
                    worst.0,
                    worst.1 % n,
                    worst.1 / n
                );
                assert!(
                    worst.0 <= 1.0,
                    "{variant:?} {name}[{c}] exceeds the f32 tolerance"
                );
            }
        }
    }
}

#[test]
fn rebuild_only_when_parameters_change() {
    let gpu = gpu();
    let pass = MarschnerLutPass::new(&gpu).unwrap();
    let params = MarschnerParams::default();
    let (mut luts, first, mut graph) = gpu_tables_with_graph(&gpu, &pass, &params, 16, 16, LutVariant::Sine);
    assert!(!luts.needs_rebuild(&params));
    assert_eq!(luts.current_access(), AccessType::FragmentShaderReadSampledImage);

    // Unchanged parameters: nothing is recorded.
    let mut doubled = params;
    doubled.strength.r = 2.0;
    let mut recorded = Vec::new();
    gpu.submit_and_wait(|cmd| {
        recorded.push(
            pass.record_in_graph_if_changed(&gpu, cmd, &mut graph, &mut luts, &params)
                .unwrap(),
        );
        // A changed strength rebuilds, from the sampled state (a WAR barrier under sync
        // validation).
        recorded.push(
            pass.record_in_graph_if_changed(&gpu, cmd, &mut graph, &mut luts, &doubled)
                .unwrap(),
        );
        Ok(())
    })
    .unwrap();
    assert_eq!(recorded, [false, true]);
    assert!(!luts.needs_rebuild(&doubled) && luts.needs_rebuild(&params));
    // s_R only scales the M table's R channel: M.r doubles, every other texel is unchanged.
    let second = luts.download().unwrap();
    let mut worst = 0.0f32;
    for (a, b) in first.m.iter().zip(&second.m) {
        worst = worst.max((b[0] - 2.0 * a[0]).abs() / a[0].abs().max(1e-30));
        assert_eq!(a[1..], b[1..]);
    }
    println!("rebuild with s_R = 2: worst relative deviation of M.r from 2x: {worst:.2e}");
    assert!(worst < 1e-6);
    assert_eq!(first.n0, second.n0);
    assert_eq!(first.n1, second.n1);

    // Invalid parameters are an error and leave the tables as built.
    let mut bad = doubled;
    bad.eta = f64::NAN;
    let mut result = None;
    gpu.submit_and_wait(|cmd| {
        result = Some(pass.record_in_graph_if_changed(&gpu, cmd, &mut graph, &mut luts, &bad));
        // A parameter block for other sizes is refused instead of writing out of bounds.
        let wrong = doubled.to_gpu(32, 16, LutVariant::Sine).unwrap();
        let mismatch = pass.record_in_graph(&gpu, cmd, &mut graph, &luts, &wrong);
        assert!(
            matches!(mismatch, Err(MarschnerGpuError::Mismatch { .. })),
            "{mismatch:?}"
        );
        Ok(())
    })
    .unwrap();
    assert!(
        matches!(result, Some(Err(MarschnerGpuError::Lut(_)))),
        "{result:?}"
    );
    assert_eq!(luts.built_params(), Some(&doubled));
}

/// eval_lut with every texture coordinate moved by `shift[k]` texels (M u, M v, N u, N v).
fn eval_lut_shifted(t: &MarschnerTables, p: [f32; 3], shift: [f32; 4]) -> [f32; 3] {
    let (mu, mv) = m_coords(t.variant, p[0], p[1]);
    let (nm, nn) = (t.m_size as f32, t.n_size as f32);
    fn view(texels: &[[f32; 4]], n: usize) -> TextureView<'_> {
        TextureView {
            texels,
            width: n,
            height: n,
        }
    }
    let m = sample_linear_clamp(view(&t.m, t.m_size), mu + shift[0] / nm, mv + shift[1] / nm);
    let nu = n_coord_u(t.variant, p[2]) + shift[2] / nn;
    let nv = m[3] + shift[3] / nn;
    let n0 = sample_linear_clamp(view(&t.n0, t.n_size), nu, nv);
    let n1 = sample_linear_clamp(view(&t.n1, t.n_size), nu, nv);
    [0, 1, 2].map(|c| m[0] * n0[3] + m[1] * n0[c] + m[2] * n1[c])
}

/// Vulkan guarantees at least 4 sub-texel bits (subTexelPrecisionBits): a filter weight may
/// be off by up to 1/16 texel. Returns the largest change of the CPU model when every
/// coordinate moves by ±1/16 texel (the 16 sign combinations).
fn subtexel_envelope(t: &MarschnerTables, p: [f32; 3]) -> f32 {
    const Q: f32 = 1.0 / 16.0;
    let exact = eval_lut(t, p[0], p[1], p[2]);
    let mut env = 0.0f32;
    for k in 0..16 {
        let shift = [0, 1, 2, 3].map(|b| if k & (1 << b) == 0 { -Q } else { Q });
        let s = eval_lut_shifted(t, p, shift);
        for c in 0..3 {
            env = env.max((s[c] - exact[c]).abs());
        }
    }
    env
}

#[test]
fn gpu_sampling_matches_the_cpu_sampler_model() {
    // The probe samples the GPU-built tables through real sampler2Ds with
    // marschner_lut_sample.glsl; the CPU evaluates the same (downloaded) tables with eval_lut,
    // so only the sampling path differs. Tolerance per point: twice the CPU model's change
    // under a 1/16-texel move of every coordinate (the coarsest filter-weight precision Vulkan
    // allows), plus 1e-5 relative and 1e-6 of the largest S for f32 arithmetic. A half-texel
    // offset moves the coordinates 8x further than the envelope; the test checks that such a
    // bug would fail.
    let gpu = gpu();
    let pass = MarschnerLutPass::new(&gpu).unwrap();
    let probe = MarschnerLutProbe::new(&gpu).unwrap();
    let params = MarschnerParams::default();
    let points = probe_points(3000, 7);
    for variant in VARIANTS {
        let (luts, tables) = gpu_tables(&gpu, &pass, &params, 32, 32, variant);
        let sampled = probe.sample(&gpu, &luts, &points).unwrap();
        assert_eq!(sampled.len(), points.len());
        let cpu: Vec<[f32; 3]> = points
            .iter()
            .map(|p| eval_lut(&tables, p[0], p[1], p[2]))
            .collect();
        let peak = cpu.iter().flatten().fold(0.0f32, |a, &b| a.max(b.abs()));
        let (mut max_abs, mut max_rel, mut worst_ratio) = (0.0f32, 0.0f32, 0.0f32);
        let mut half_texel_failures = 0;
        for ((p, g), c) in points.iter().zip(&sampled).zip(&cpu) {
            let env = subtexel_envelope(&tables, *p);
            let half = eval_lut_shifted(&tables, *p, [0.5, 0.0, 0.0, 0.0]);
            for ch in 0..3 {
                let err = (g[ch] - c[ch]).abs();
                let tol = 2.0 * env + 1e-5 * c[ch].abs() + 1e-6 * peak;
                max_abs = max_abs.max(err);
                if c[ch].abs() > 1e-3 * peak {
                    max_rel = max_rel.max(err / c[ch].abs());
                }
                worst_ratio = worst_ratio.max(err / tol);
                if (half[ch] - c[ch]).abs() > tol {
                    half_texel_failures += 1;
                }
            }
        }
        println!(
            "{variant:?} n=32, {} points: GPU sampling vs CPU model: max abs {max_abs:.3e} (peak S {peak:.3e}), max rel {max_rel:.3e} (S > 1e-3 peak), worst error / tolerance {worst_ratio:.4}; a half-texel M offset would fail at {half_texel_failures} channel values",
            points.len()
        );
        assert!(
            worst_ratio <= 1.0,
            "{variant:?}: GPU sampling differs from the CPU sampler model"
        );
        assert!(
            half_texel_failures > points.len() / 10,
            "the tolerance must be able to see a half-texel offset"
        );
    }
}

#[test]
fn spec_metric_of_gpu_tables_and_gpu_sampling_within_1_2x_of_ideal() {
    // SPEC section 2: the engine's GPU LUT must be within 1.2x of the ideal bilinear LUT at the
    // same size. Ideal: CPU-built f64 tables read by the exact CPU sampler. Engine: (a) the
    // GPU-built tables read back and read by the CPU sampler, (b) the GPU-built tables sampled
    // by the GPU (probe shader). Coarse grid (120 × 180), four views; one reference per view.
    let gpu = gpu();
    let pass = MarschnerLutPass::new(&gpu).unwrap();
    let probe = MarschnerLutProbe::new(&gpu).unwrap();
    let params = spec_metric_params();
    let views_deg = [0.0f64, 30.0, 60.0, 80.0];
    let config = MetricConfig {
        n_theta_i: 120,
        n_phi: 180,
        views_theta_r_rad: views_deg.iter().map(|d| d.to_radians()).collect(),
    };
    let references: Vec<ViewReference> = config
        .views_theta_r_rad
        .iter()
        .map(|&t| ViewReference::new(&params, t, &config))
        .collect();
    let mut points = Vec::new();
    for r in &references {
        points.extend(r.points());
    }
    for variant in VARIANTS {
        for n in [32u32, 64] {
            let ideal_tables = build_tables(&params, n as usize, n as usize, variant).unwrap();
            let (luts, gpu_built) = gpu_tables(&gpu, &pass, &params, n, n, variant);
            let sampled = probe.sample(&gpu, &luts, &points).unwrap();
            let (mut ideal, mut built, mut gpu_sampled) = (Vec::new(), Vec::new(), Vec::new());
            let mut offset = 0;
            for r in &references {
                ideal.push(r.error_of_tables(&ideal_tables));
                built.push(r.error_of_tables(&gpu_built));
                gpu_sampled.push(r.error_of_values(&sampled[offset..offset + r.len()]).unwrap());
                offset += r.len();
            }
            let mean = |v: &[f64]| 100.0 * v.iter().sum::<f64>() / v.len() as f64;
            let worst = |v: &[f64]| 100.0 * v.iter().fold(0.0f64, |a, &b| a.max(b));
            let spec = SPEC_IDEAL_SINE_LAYOUT
                .iter()
                .find(|s| s.0 == n as usize)
                .map(|s| format!(" (SPEC ideal, sine, fine grid: {} % / {} %)", s.1, s.2))
                .filter(|_| variant == LutVariant::Sine)
                .unwrap_or_default();
            println!(
                "{variant:?} n={n}: mean / worst view: ideal {:.3} % / {:.3} %, GPU-built {:.3} % / {:.3} %, GPU-sampled {:.3} % / {:.3} %{spec}",
                mean(&ideal),
                worst(&ideal),
                mean(&built),
                worst(&built),
                mean(&gpu_sampled),
                worst(&gpu_sampled)
            );
            for (k, d) in views_deg.iter().enumerate() {
                println!(
                    "    θ_r={d:2}°: ideal {:.3} %, GPU-built {:.3} %, GPU-sampled {:.3} %",
                    100.0 * ideal[k],
                    100.0 * built[k],
                    100.0 * gpu_sampled[k]
                );
            }
            for engine in [&built, &gpu_sampled] {
                assert!(
                    mean(engine) <= 1.2 * mean(&ideal),
                    "{variant:?} n={n}: mean over 1.2x ideal"
                );
                assert!(
                    worst(engine) <= 1.2 * worst(&ideal),
                    "{variant:?} n={n}: worst view over 1.2x ideal"
                );
            }
        }
    }
}

#[test]
fn analytic_glsl_matches_the_f64_reference() {
    // marschner_analytic() in f32 against scattering_from_dots in f64 at the same (f32) inputs.
    // Tolerance per point and channel, as for the tables: twice the f64 model's change when
    // θ_i, θ_r and φ move by ±ANGLE_ERROR_RAD (the model is ill-conditioned at the Fresnel kink,
    // the caustic and where 1/cos²θ_D blows up at grazing θ_D), plus 1e-4 relative for f32
    // arithmetic and 1e-6 of the 99th percentile of S.
    let gpu = gpu();
    let probe = MarschnerAnalyticProbe::new(&gpu).unwrap();
    let params = MarschnerParams::default();
    let gpu_params: MarschnerGpuParams = params.to_gpu(2, 2, LutVariant::Sine).unwrap();
    let points = probe_points(6000, 11);
    let got = probe.evaluate(&gpu, &gpu_params, &points).unwrap();
    assert_eq!(got.len(), points.len());
    let angles: Vec<[f64; 3]> = points
        .iter()
        .map(|p| [(p[0] as f64).asin(), (p[1] as f64).asin(), (p[2] as f64).acos()])
        .collect();
    let want: Vec<[f64; 3]> = points
        .iter()
        .map(|p| scattering_from_dots(&params, p[0] as f64, p[1] as f64, p[2] as f64))
        .collect();
    let mut sorted: Vec<f64> = want.iter().flatten().copied().collect();
    sorted.sort_by(f64::total_cmp);
    let q99 = sorted[(sorted.len() - 1) * 99 / 100];
    let (mut rel, mut max_abs, mut worst) = (Vec::new(), 0.0f64, (0.0f64, [0.0f32; 3]));
    for ((p, g), (w, a)) in points.iter().zip(&got).zip(want.iter().zip(&angles)) {
        let mut env = [0.0f64; 3];
        for k in 0..14 {
            // The 8 corners of the ±δ cube, then the 6 axis moves.
            let d: [f64; 3] = if k < 8 {
                [0, 1, 2].map(|b| if k & (1 << b) == 0 { -1.0 } else { 1.0 })
            } else {
                let mut d = [0.0; 3];
                d[(k - 8) / 2] = if k % 2 == 0 { -1.0 } else { 1.0 };
                d
            };
            let s = scattering(
                &params,
                a[0] + d[0] * ANGLE_ERROR_RAD,
                a[1] + d[1] * ANGLE_ERROR_RAD,
                a[2] + d[2] * ANGLE_ERROR_RAD,
            );
            for c in 0..3 {
                env[c] = env[c].max((s[c] - w[c]).abs());
            }
        }
        for c in 0..3 {
            assert!(g[c].is_finite(), "non-finite GLSL S at {p:?}");
            let err = (g[c] as f64 - w[c]).abs();
            max_abs = max_abs.max(err);
            if w[c].abs() > 1e-3 * q99 {
                rel.push(err / w[c].abs());
            }
            let ratio = err / (2.0 * env[c] + 1e-4 * w[c].abs() + 1e-6 * q99);
            if ratio > worst.0 {
                worst = (ratio, *p);
            }
        }
    }
    rel.sort_by(f64::total_cmp);
    let pct = |q: f64| rel[((rel.len() - 1) as f64 * q) as usize];
    println!(
        "analytic f32 GLSL vs f64: {} points, {} channel values above 1e-3 of S's 99th percentile ({q99:.3e}): relative error median {:.2e}, p99 {:.2e}, max {:.2e}; max abs {max_abs:.3e}; worst error / tolerance {:.3} at {:?}",
        points.len(),
        rel.len(),
        pct(0.5),
        pct(0.99),
        pct(1.0),
        worst.0,
        worst.1
    );
    assert!(rel.len() > points.len(), "most values are not near zero");
    assert!(
        worst.0 <= 1.0,
        "marschner_analytic exceeds the f32 tolerance at {:?}",
        worst.1
    );
}

#[test]
fn build_bench_times_and_scores_the_gpu_tables() {
    // The benchmark on small sizes and a small grid: one timed row per (variant, size) in order,
    // and each row's metric within SPEC's 1.2x of the CPU ideal computed independently by
    // lut_accuracy_bench on the same grid.
    let gpu = gpu();
    let config = MetricConfig {
        n_theta_i: 40,
        n_phi: 60,
        views_theta_r_rad: vec![0.2, 0.9],
    };
    let rows = gpu_lut_build_bench(&gpu, &[16, 32], &config).unwrap();
    let ideal = lut_accuracy_bench(&[16, 32], &config).unwrap();
    assert_eq!(rows.len(), 4);
    for (r, i) in rows.iter().zip(&ideal) {
        println!(
            "{:?} n={}: GPU build {:.3} ms, mean {:.3} % worst {:.3} % (CPU ideal {:.3} % / {:.3} %)",
            r.variant, r.size, r.gpu_ms, r.mean_percent, r.worst_percent, i.mean_percent, i.worst_percent
        );
        assert_eq!((r.variant, r.size as usize), (i.variant, i.size));
        assert!(r.gpu_ms > 0.0 && r.gpu_ms.is_finite(), "a build takes GPU time");
        assert!(r.mean_percent <= 1.2 * i.mean_percent && r.worst_percent <= 1.2 * i.worst_percent);
    }
}

/// The extreme parameter sets of the robustness sweep (each at the edge validation allows):
/// index of refraction close to 1 and at its maximum, no and very high absorption, the
/// narrowest lobes, a lobe switched off, the widest lobes.
fn extreme_params() -> Vec<(&'static str, MarschnerParams)> {
    let d = MarschnerParams::default();
    let deg = std::f64::consts::PI / 180.0;
    let narrow = hair_render::marschner::params::PerLobe {
        r: 0.5 * deg,
        tt: 0.5 * deg,
        trt: 0.5 * deg,
    };
    let wide = hair_render::marschner::params::PerLobe {
        r: 45.0 * deg,
        tt: 45.0 * deg,
        trt: 45.0 * deg,
    };
    vec![
        ("eta 1.01", MarschnerParams { eta: 1.01, ..d }),
        ("eta 3", MarschnerParams { eta: 3.0, ..d }),
        (
            "no absorption",
            MarschnerParams {
                sigma_a_per_radius: [0.0; 3],
                ..d
            },
        ),
        (
            "absorption 100",
            MarschnerParams {
                sigma_a_per_radius: [100.0; 3],
                ..d
            },
        ),
        (
            "lobes 0.5 deg",
            MarschnerParams {
                beta_rad: narrow,
                ..d
            },
        ),
        ("lobes 45 deg", MarschnerParams { beta_rad: wide, ..d }),
        (
            "R off",
            MarschnerParams {
                strength: hair_render::marschner::params::PerLobe { r: 0.0, ..d.strength },
                ..d
            },
        ),
    ]
}

/// The hard inputs of the sweep as (sin θ_i, sin θ_r, cos φ): grazing θ_D (cos θ_D -> 0, the
/// light and the eye at opposite poles), φ = 0 and π exactly, the tangent along the light
/// (sin θ_i = ±1) or the eye (sin θ_r = ±1), and normal incidence.
fn hard_inputs() -> Vec<[f32; 3]> {
    let mut v = Vec::new();
    for &si in &[-1.0f32, -0.9999, -0.5, 0.0, 0.5, 0.9999, 1.0] {
        for &sr in &[-1.0f32, -0.9999, 0.0, 0.9999, 1.0] {
            for &cp in &[-1.0f32, -0.9999, 0.0, 0.9999, 1.0] {
                v.push([si, sr, cp]);
            }
        }
    }
    v
}

#[test]
fn robustness_sweep_has_no_nan_or_inf_in_tables_or_shading() {
    // f64 reference, CPU tables, GPU tables and the analytic GLSL, for every extreme parameter
    // set at every hard input: all finite and non-negative. A zero-width lobe is refused by
    // validation with the parameter's name (a Gaussian of width 0 has no finite value).
    let gpu = gpu();
    let pass = MarschnerLutPass::new(&gpu).unwrap();
    let probe = MarschnerAnalyticProbe::new(&gpu).unwrap();
    let inputs = hard_inputs();
    for (name, params) in extreme_params() {
        params.validate().unwrap_or_else(|e| panic!("{name}: {e}"));
        let mut largest = 0.0f64;
        for p in &inputs {
            let s = scattering_from_dots(&params, p[0] as f64, p[1] as f64, p[2] as f64);
            for c in s {
                assert!(c.is_finite() && c >= 0.0, "{name}: reference S {s:?} at {p:?}");
                largest = largest.max(c);
            }
        }
        for variant in VARIANTS {
            let cpu = build_tables(&params, 16, 16, variant).unwrap();
            let (_luts, got) = gpu_tables(&gpu, &pass, &params, 16, 16, variant);
            for (label, t) in [("CPU", &cpu), ("GPU", &got)] {
                for texel in t.m.iter().chain(&t.n0).chain(&t.n1) {
                    assert!(
                        texel.iter().all(|v| v.is_finite()),
                        "{name} {variant:?}: {label} table texel {texel:?}"
                    );
                }
            }
            for p in &inputs {
                let s = eval_lut(&got, p[0], p[1], p[2]);
                assert!(
                    s.iter().all(|v| v.is_finite()),
                    "{name} {variant:?}: LUT S {s:?} at {p:?}"
                );
            }
        }
        let gpu_params = params.to_gpu(2, 2, LutVariant::Sine).unwrap();
        let analytic = probe.evaluate(&gpu, &gpu_params, &inputs).unwrap();
        for (s, p) in analytic.iter().zip(&inputs) {
            assert!(
                s.iter().all(|v| v.is_finite()),
                "{name}: analytic GLSL S {s:?} at {p:?}"
            );
        }
        println!(
            "{name}: {} hard inputs finite everywhere; largest reference S {largest:.3e}",
            inputs.len()
        );
    }
    let d = MarschnerParams::default();
    let zero_width = MarschnerParams {
        beta_rad: hair_render::marschner::params::PerLobe { r: 0.0, ..d.beta_rad },
        ..d
    };
    let err = zero_width.validate().unwrap_err().to_string();
    println!("zero-width R lobe: {err}");
    assert!(err.contains("beta_rad.r"), "{err}");
}
