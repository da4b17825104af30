//! The density-volume shadows (`OsmMethod::Volume`) on a real device (lavapipe in CI),
//! validation and synchronization validation on: the compute splat and sum against the CPU
//! model's layers, the look-up against the CPU model's transmittance, both against the exact
//! reference, and two builds in a row (the sum clears the voxels the next splat adds to).

use glam::Vec3;
use hair_render::shadow::bench::OsmErrorScene;
use hair_render::shadow::gpu::{GpuGroom, OpacityMaps, OsmBuildPass, OsmProbe};
use hair_render::shadow::volume_cpu::VOLUME_UNITS_PER_M;
use hair_render::shadow::{error_stats, DensityVolume, Light, OsmMethod, OsmUniforms};
use nalu_tests::gpu;
use vk_core::access::AccessType;
use vk_core::graph::FrameGraph;

const PROBED: AccessType = AccessType::ComputeShaderReadSampledImage;

#[test]
fn gpu_volume_matches_the_cpu_model_build_after_build() {
    volume_matches_the_cpu_model(OsmMethod::Volume);
}

/// The deep volume: the first depths found by the walk's atomicMin (copied into the maps'
/// first-depth map) are the CPU model's, and the slabs behind them too.
#[test]
fn gpu_deep_volume_matches_the_cpu_model_build_after_build() {
    volume_matches_the_cpu_model(OsmMethod::DeepVolume { span01: 0.5 });
}

fn volume_matches_the_cpu_model(method: OsmMethod) {
    let gpu = gpu();
    let scene = OsmErrorScene::draped(
        150,
        16,
        Light::Directional {
            toward_light: Vec3::new(0.3, 1.0, 0.5),
        },
    )
    .unwrap();
    let (map_size, slabs) = (96, 48);
    let mut maps = OpacityMaps::with_volume_capacity(&gpu, map_size, slabs).unwrap();
    let groom = GpuGroom::upload(&gpu, &scene.strands()).unwrap();
    let pass = OsmBuildPass::new(&gpu).unwrap();
    let probe = OsmProbe::new(&gpu).unwrap();
    let reference = scene.reference_tau();
    let params = scene.params_biased(slabs, map_size, 0.0, 0.5, method).unwrap();
    let cpu = DensityVolume::build(&scene.strands(), &params).unwrap();
    let tau_cpu: Vec<f64> = scene.volume_tau(&params).unwrap();
    let mut graph = FrameGraph::new();
    // Twice: the second build must see the voxels the first one's sum cleared.
    for build in 0..2 {
        maps.write_uniforms(&OsmUniforms::from_params(&params).unwrap())
            .unwrap();
        assert!(maps.is_volume());
        assert_eq!(maps.is_deep_volume(), method != OsmMethod::Volume);
        gpu.submit_and_wait(|cmd| {
            graph.begin_frame();
            pass.record_in_graph(&gpu, cmd, &mut graph, &maps, &groom.draw(), None, PROBED);
            Ok(())
        })
        .unwrap();
        let layers = maps.download_volume(slabs as u32, PROBED).unwrap();
        assert_eq!(layers.len(), cpu.layers().len());
        if let Some(first) = cpu.first_depths() {
            // The same texels hold hair (a piece landing on a texel edge could fall either side
            // by a rounding: at most a thousandth of them), at depths equal up to f32 rounding
            // of the light transform (the device may fuse its multiply-adds).
            let gpu_first = maps.download_first_depth(PROBED).unwrap();
            let one_side = gpu_first
                .iter()
                .zip(first)
                .filter(|(g, c)| g.is_finite() != c.is_finite())
                .count();
            let worst = gpu_first
                .iter()
                .zip(first)
                .filter(|(g, c)| g.is_finite() && c.is_finite())
                .map(|(g, c)| (g - c).abs())
                .fold(0.0_f32, f32::max);
            let hair = first.iter().filter(|c| c.is_finite()).count();
            println!("first depths: {hair} texels with hair, {one_side} with hair on one side only, worst |gpu - cpu| {worst:.2e}");
            assert!(hair > 500, "{hair}");
            assert!(one_side * 1000 <= first.len(), "{one_side}");
            assert!(worst < 1e-5, "first depth off by {worst}");
        }
        // The integer sums are exact; what differs is a deposit whose f32 mass (the device's
        // division and length) rounds to the unit beside the CPU's, so a texel's layers agree to
        // a unit per differing deposit: 64 units (6.4e-8 m, an optical depth of 5e-5 here) is
        // far above that noise and far below one strand's deposit (~1e-4 m).
        let peak = cpu.layers().iter().copied().fold(0.0_f32, f32::max);
        let worst = layers
            .iter()
            .zip(cpu.layers())
            .map(|(g, c)| (g - c).abs())
            .fold(0.0_f32, f32::max);
        let total_gpu: f64 = layers.iter().map(|&v| f64::from(v)).sum();
        let total_cpu: f64 = cpu.layers().iter().map(|&v| f64::from(v)).sum();
        println!(
            "build {build}: layer peak {peak:.4e} m, worst |gpu - cpu| {worst:.3e} m, summed layers gpu {total_gpu:.6e} cpu {total_cpu:.6e}"
        );
        assert!(peak > 1e-4, "the groom deposited nothing: {peak}");
        assert!(worst <= 64.0 / VOLUME_UNITS_PER_M, "{worst} against peak {peak}");
        assert!(
            (total_gpu - total_cpu).abs() <= 1e-5 * total_cpu,
            "{total_gpu} {total_cpu}"
        );

        let tau_gpu: Vec<f64> = probe
            .run(&gpu, &maps, &scene.groom.positions)
            .unwrap()
            .into_iter()
            .map(f64::from)
            .collect();
        let diff = error_stats(&tau_cpu, &tau_gpu).unwrap();
        let gpu_err = error_stats(&reference, &tau_gpu).unwrap();
        let cpu_err = error_stats(&reference, &tau_cpu).unwrap();
        println!(
            "  GPU - CPU model tau: max {:.2e} RMS {:.2e}; vs exact: GPU RMS {:.4} p99 {:.4}, CPU RMS {:.4} p99 {:.4}",
            diff.max_abs, diff.rms, gpu_err.rms, gpu_err.p99_abs, cpu_err.rms, cpu_err.p99_abs
        );
        // The device's bilinear filter weighs with a few bits of fraction (8 on lavapipe and
        // NVIDIA): at this groom's kappa a weight off by 1/256 moves tau by < 0.01.
        assert!(diff.max_abs < 0.02, "{diff:?}");
        assert!(diff.rms < 0.003, "{diff:?}");
        assert!(
            (gpu_err.rms - cpu_err.rms).abs() < 0.01 * cpu_err.rms,
            "{gpu_err:?} {cpu_err:?}"
        );
    }
}
