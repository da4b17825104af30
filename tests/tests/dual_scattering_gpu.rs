//! Dual scattering on the GPU against its f64 model: the GLSL evaluation of the model from
//! the table, and the table's own GPU build, under validation.

use hair_render::marschner::gpu_pass::MarschnerLuts;
use hair_render::marschner::lut::LutVariant;
use hair_render::marschner::params::MarschnerParams;
use nalu_tests::gpu;
use vk_core::access::AccessType;
use vk_core::graph::FrameGraph;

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
}

/// The frame's dual-scattering function (dual_scattering.glsl, f32, on the table the renderer
/// writes) against the f64 model (`dual_scattering::shade` on the f64 table) at random points:
/// angles within 85 degrees, any transmittance, 0 to 30 strands in front.
#[test]
fn dual_scattering_glsl_matches_the_f64_model() {
    use hair_render::marschner::dual_scattering::{shade, DualInputs, DualScatteringTable};
    use hair_render::marschner::probe::DualScatteringProbe;
    let gpu = gpu();
    let probe = DualScatteringProbe::new(&gpu).unwrap();
    let params =
        MarschnerParams::from_r_lobe(-7.5_f64.to_radians(), 7.5_f64.to_radians(), [0.15, 0.30, 0.60]);
    let mut luts = MarschnerLuts::new(&gpu, 16, 16, LutVariant::Sine).unwrap();
    assert!(luts.update_dual_table(&params, AccessType::Nothing).unwrap());
    assert!(
        !luts
            .update_dual_table(&params, MarschnerLuts::DUAL_HOST_WRITTEN_ACCESS)
            .unwrap(),
        "unchanged parameters must not rewrite the table"
    );
    let table = DualScatteringTable::build(&params);
    let mut rng = Rng(17);
    let lim = 85_f64.to_radians();
    let points: Vec<DualInputs> = (0..512)
        .map(|k| DualInputs {
            theta_i: (2.0 * f64::from(rng.next()) - 1.0) * lim,
            theta_r: (2.0 * f64::from(rng.next()) - 1.0) * lim,
            single: [0.5, 0.3, 0.1].map(|s| s * f64::from(rng.next())),
            // A quarter of the points fully lit, the rest anywhere.
            tau: if k % 4 == 0 { 1.0 } else { f64::from(rng.next()) },
            strands_in_front: 30.0 * f64::from(rng.next()),
        })
        .collect();
    let gpu_params = params.to_gpu(16, 16, LutVariant::Sine).unwrap();
    let got = probe.evaluate(&gpu, &gpu_params, &luts, &points).unwrap();
    let mut worst = 0.0_f64;
    for (k, (g, x)) in got.iter().zip(&points).enumerate() {
        let e = shade(&params, &table, x);
        for c in 0..3 {
            let err = (f64::from(g[c]) - e[c]).abs() / (e[c].abs() + 1e-3);
            worst = worst.max(err);
            assert!(
                err < 2e-3,
                "point {k} channel {c}: GLSL {} vs f64 {} ({x:?})",
                g[c],
                e[c]
            );
        }
    }
    println!("dual scattering GLSL vs f64 at 512 points: worst relative difference {worst:.2e}");
}

/// The dual-scattering table built on the GPU (dual_scattering_halves.comp and
/// dual_scattering_table.comp, f32) against the f64 table, row by row, for the default
/// material after another one was built in the same submission (the halves' and the table's
/// barriers under synchronization validation; the second build must replace the first).
#[test]
fn dual_scattering_table_gpu_build_matches_the_f64_table() {
    use hair_render::marschner::dual_scattering::{DualScatteringTable, DUAL_TABLE_ROWS, DUAL_TABLE_SIZE};
    use hair_render::marschner::dual_scattering_gpu::DualScatteringBuild;
    let gpu = gpu();
    let build = DualScatteringBuild::new(&gpu).unwrap();
    let mut luts = MarschnerLuts::new(&gpu, 16, 16, LutVariant::Sine).unwrap();
    let first = MarschnerParams::from_r_lobe(-5.0_f64.to_radians(), 10.0_f64.to_radians(), [0.4, 0.8, 1.6]);
    let params = MarschnerParams::default();
    assert!(luts.dual_needs_build(&params));
    let to_gpu = |p: &MarschnerParams| p.to_gpu(16, 16, LutVariant::Sine).unwrap();
    // Two builds in one submission, each a pass of one graph (which orders the second's table
    // and halves writes after the first's).
    let mut graph = FrameGraph::new();
    let start = std::time::Instant::now();
    gpu.submit_and_wait(|cmd| {
        for p in [&first, &params] {
            let uses = [vk_core::graph::overwrite(
                luts.dual_image(),
                DualScatteringBuild::TABLE_ACCESS,
            )];
            graph.pass(&gpu, cmd, None, "dual scattering", &uses, |pass| {
                build.record(pass, &mut luts, &to_gpu(p), p)
            });
        }
        Ok(())
    })
    .unwrap();
    let gpu_s = start.elapsed().as_secs_f64();
    assert!(!luts.dual_needs_build(&params) && luts.dual_needs_build(&first));
    let got = luts.download_dual(AccessType::ComputeShaderWrite).unwrap();
    let start = std::time::Instant::now();
    let expect = DualScatteringTable::build(&params).gpu_texels();
    let cpu_s = start.elapsed().as_secs_f64();
    println!("two GPU builds {gpu_s:.3} s wall; one f64 CPU build {cpu_s:.3} s wall");
    assert_eq!(got.len(), DUAL_TABLE_ROWS * DUAL_TABLE_SIZE);
    let names = [
        "a_f", "a_b", "A_b", "delta_b", "sigma_b2", "beta_f2", "N^G_R", "N^G_TT", "N^G_TRT",
    ];
    for (row, name) in names.iter().enumerate() {
        let texels = row * DUAL_TABLE_SIZE..(row + 1) * DUAL_TABLE_SIZE;
        // Relative to the texel, floored at a thousandth of the row's largest magnitude (Δ_b
        // crosses zero).
        let scale = expect[texels.clone()]
            .iter()
            .flat_map(|t| t[..3].iter())
            .fold(0.0f32, |m, v| m.max(v.abs()));
        let mut worst = (0.0f32, 0);
        for i in texels {
            for c in 0..3 {
                let err = (got[i][c] - expect[i][c]).abs() / (expect[i][c].abs() + 1e-3 * scale);
                if err > worst.0 {
                    worst = (err, i % DUAL_TABLE_SIZE);
                }
                assert!(
                    err.is_finite(),
                    "{name} texel {i}: GPU {} vs f64 {}",
                    got[i][c],
                    expect[i][c]
                );
            }
        }
        println!(
            "{name}: worst relative difference {:.2e} at texel {}",
            worst.0, worst.1
        );
        assert!(
            worst.0 < 2e-4,
            "{name}: GPU vs f64 {:.3e} at texel {}",
            worst.0,
            worst.1
        );
    }
}
