//! Opacity shadow maps on a real device (lavapipe in CI), validation and synchronization
//! validation on: the GPU build against the CPU model's slices, the GPU look-up against the CPU
//! model's transmittance (and both against the exact reference), and the degenerate cases.

use std::mem::{offset_of, size_of};

use glam::{Mat4, Vec3};
use hair_render::shadow::bench::{OsmErrorScene, BENCH_Z_BIAS_M, DEEP_SPAN01};
use hair_render::shadow::gpu::{
    bench_gpu_osm_scene, format_gpu_rows, GpuBenchConfig, GpuGroom, HairVertex, OccluderDraw, OpacityMaps,
    OsmBuildPass, OsmProbe,
};
use hair_render::shadow::osm_cpu::{transmittance, Lookup, OccluderMap, OpacityFragments};
use hair_render::shadow::{
    error_stats, gpu_layers, BoundingSphere, Light, OsmMethod, OsmParams, OsmSettings, OsmUniforms, Strands,
};
use nalu_tests::gpu;
use vk_core::access::AccessType;
use vk_core::graph::FrameGraph;
use vk_core::{vk, Buffer, Context};

/// Read access the tests leave the maps in: the probe samples them from a compute shader.
const PROBED: AccessType = AccessType::ComputeShaderReadSampledImage;

fn from_above_front() -> Light {
    Light::Directional {
        toward_light: Vec3::new(0.3, 1.0, 0.5),
    }
}

/// Writes `params` and records one build of `groom` (plus an optional occluder) in its own
/// submission through `graph` (one per `maps`: it knows their accesses between builds),
/// leaving the maps in [`PROBED`].
fn build(
    ctx: &std::sync::Arc<Context>,
    maps: &mut OpacityMaps,
    params: &OsmParams,
    groom: &GpuGroom,
    occluder: Option<&OccluderDraw>,
    graph: &mut FrameGraph,
) {
    let pass = OsmBuildPass::new(ctx).unwrap();
    maps.write_uniforms(&OsmUniforms::from_params(params).unwrap())
        .unwrap();
    ctx.submit_and_wait(|cmd| {
        graph.begin_frame();
        pass.record_in_graph(ctx, cmd, graph, maps, &groom.draw(), occluder, PROBED);
        Ok(())
    })
    .unwrap();
}

/// Per-slice comparison of the GPU targets with the CPU model's dense targets. Returns the worst
/// relative mass difference and the worst fraction of texels that differ.
fn compare_slices(
    label: &str,
    gpu: &[Vec<[f32; 4]>; 4],
    cpu: &[Vec<[f32; 4]>; 4],
    slices: usize,
) -> (f64, f64) {
    let mut worst_mass = 0.0_f64;
    let mut worst_fraction = 0.0_f64;
    for k in 0..slices {
        let (t, c) = (k / 4, k % 4);
        let g: Vec<f64> = gpu[t].iter().map(|v| f64::from(v[c])).collect();
        let m: Vec<f64> = cpu[t].iter().map(|v| f64::from(v[c])).collect();
        let (gm, cm) = (g.iter().sum::<f64>(), m.iter().sum::<f64>());
        let peak = m.iter().copied().fold(0.0, f64::max);
        let max_abs = g.iter().zip(&m).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        // A texel "differs" when it is off by more than f32 accumulation noise.
        let differ = g
            .iter()
            .zip(&m)
            .filter(|(a, b)| (*a - *b).abs() > 1e-4 * peak.max(1e-30))
            .count();
        let covered = m.iter().filter(|v| **v > 0.0).count().max(1);
        let rel_mass = if cm > 0.0 { (gm - cm).abs() / cm } else { gm.abs() };
        let fraction = differ as f64 / covered as f64;
        println!(
            "{label} slice {k:>2}: mass gpu {gm:.5e} cpu {cm:.5e} (rel diff {rel_mass:.2e}), max abs texel diff {max_abs:.3e} (peak {peak:.3e}), {differ} of {covered} covered texels differ"
        );
        worst_mass = worst_mass.max(rel_mass);
        worst_fraction = worst_fraction.max(fraction);
    }
    (worst_mass, worst_fraction)
}

fn slices_against_cpu_model(label: &str, scene: &OsmErrorScene, map_size: usize) -> (f64, f64) {
    let gpu = gpu();
    let mut maps = OpacityMaps::new(&gpu, map_size).unwrap();
    let params = scene
        .params(16, map_size, 0.0)
        .unwrap()
        .with_line_rule(maps.line_rule());
    let groom = GpuGroom::upload(&gpu, &scene.strands()).unwrap();
    build(&gpu, &mut maps, &params, &groom, None, &mut FrameGraph::new());
    let gpu_targets = maps.download_slices(PROBED).unwrap();
    let cpu = scene.rasterize(&params).unwrap();
    let cpu_targets = cpu.dense_layer_targets(&params, 0);
    println!(
        "{label}: {} strands, map {map_size}, line rule {:?}, CPU model {} fragments",
        scene.groom.positions.len() / scene.groom.vertices_per_hair,
        maps.line_rule(),
        cpu.fragment_count()
    );
    compare_slices(label, &gpu_targets, &cpu_targets, 16)
}

/// Tolerances of the build against the CPU model (the model follows the device's line rule):
/// total opacity per slice within 0.5 %, and at most 3 % of the covered texels off by more than
/// 1e-4 of the slice's peak (the device snaps vertices to 1/256 pixel and breaks edge ties by
/// its own rule, which moves a fragment to the neighbouring texel now and then).
const MASS_TOLERANCE: f64 = 5e-3;
const TEXEL_FRACTION_TOLERANCE: f64 = 0.03;

#[test]
fn gpu_slices_match_the_cpu_model() {
    let scene = OsmErrorScene::draped(150, 16, from_above_front()).unwrap();
    let (mass, fraction) = slices_against_cpu_model("directional", &scene, 128);
    println!(
        "directional: worst slice mass diff {mass:.2e}, worst fraction of differing texels {fraction:.4}"
    );
    assert!(mass < MASS_TOLERANCE, "{mass}");
    assert!(fraction < TEXEL_FRACTION_TOLERANCE, "{fraction}");
}

#[test]
fn gpu_slices_match_the_cpu_model_for_a_point_light() {
    let light = Light::Point {
        position: Vec3::new(0.25, 0.45, 0.3),
    };
    let scene = OsmErrorScene::draped(150, 16, light).unwrap();
    let (mass, fraction) = slices_against_cpu_model("point light", &scene, 128);
    println!(
        "point light: worst slice mass diff {mass:.2e}, worst fraction of differing texels {fraction:.4}"
    );
    assert!(mass < MASS_TOLERANCE, "{mass}");
    assert!(fraction < TEXEL_FRACTION_TOLERANCE, "{fraction}");
}

#[test]
fn gpu_maps_hold_the_groom_mass() {
    // Independent of the CPU model: under an orthographic light the last plane holds every
    // fragment, so its sum times the texel area is the chord-area pi r^2 L of the groom, less
    // what segments within ~7 degrees of the light axis lose to the slope floor.
    let gpu = gpu();
    let scene = OsmErrorScene::draped(150, 16, from_above_front()).unwrap();
    let mut maps = OpacityMaps::new(&gpu, 256).unwrap();
    let params = scene.params(16, 256, 0.0).unwrap();
    let groom = GpuGroom::upload(&gpu, &scene.strands()).unwrap();
    build(&gpu, &mut maps, &params, &groom, None, &mut FrameGraph::new());
    let targets = maps.download_slices(PROBED).unwrap();
    let deposited: f64 = targets[3].iter().map(|v| f64::from(v[3])).sum::<f64>()
        * f64::from(params.texel_m_at_zero_depth).powi(2);
    let strands = scene.strands();
    let length: f64 = (0..strands.segment_count())
        .map(|s| {
            let (a, b) = strands.segment_vertices(s);
            f64::from(strands.positions()[a].distance(strands.positions()[b]))
        })
        .sum();
    let expected = std::f64::consts::PI * f64::from(strands.radius_m()).powi(2) * length;
    let ratio = deposited / expected;
    println!(
        "groom mass in the last slice / pi r^2 L = {ratio:.4} ({:?} lines)",
        maps.line_rule()
    );
    assert!((0.95..1.02).contains(&ratio), "{ratio}");
}

#[test]
fn render_vertex_layout_is_the_build_input() {
    use hair_geom::gpu_layout::RenderVertex as R;
    assert_eq!(size_of::<R>(), size_of::<HairVertex>());
    assert_eq!(offset_of!(R, position), offset_of!(HairVertex, position));
    assert_eq!(offset_of!(R, s), offset_of!(HairVertex, s));
    assert_eq!(offset_of!(R, tangent), offset_of!(HairVertex, tangent));
    assert_eq!(offset_of!(R, hair_id), offset_of!(HairVertex, hair_id));
}

#[test]
fn gpu_lookup_matches_the_cpu_model() {
    let gpu = gpu();
    let scene = OsmErrorScene::draped(150, 16, from_above_front()).unwrap();
    let map_size = 128;
    let mut maps = OpacityMaps::new(&gpu, map_size).unwrap();
    let groom = GpuGroom::upload(&gpu, &scene.strands()).unwrap();
    let probe = OsmProbe::new(&gpu).unwrap();
    let reference = scene.reference_tau();
    let mut graph = FrameGraph::new();
    for bias in [0.0, BENCH_Z_BIAS_M] {
        let params = scene
            .params(16, map_size, bias)
            .unwrap()
            .with_line_rule(maps.line_rule());
        build(&gpu, &mut maps, &params, &groom, None, &mut graph);
        let tau_gpu: Vec<f64> = probe
            .run(&gpu, &maps, &scene.groom.positions)
            .unwrap()
            .into_iter()
            .map(f64::from)
            .collect();
        let cpu = scene.rasterize(&params).unwrap();
        let tau_cpu = scene.map_tau(&cpu, None, &params, Lookup::Interpolated);
        let diff = error_stats(&tau_cpu, &tau_gpu).unwrap();
        let gpu_err = error_stats(&reference, &tau_gpu).unwrap();
        let cpu_err = error_stats(&reference, &tau_cpu).unwrap();
        let off = tau_gpu
            .iter()
            .zip(&tau_cpu)
            .filter(|(a, b)| (*a - *b).abs() > 0.01)
            .count();
        println!(
            "z-bias {bias} m, {} vertices, kappa {:.1}/m: GPU - CPU model tau: max {:.2e}, p99 {:.2e}, RMS {:.2e}, mean {:+.2e}; {off} vertices off by > 0.01",
            tau_gpu.len(),
            scene.kappa_per_m,
            diff.max_abs,
            diff.p99_abs,
            diff.rms,
            diff.bias
        );
        println!(
            "  vs exact reference: GPU RMS {:.4} bias {:+.4} worst 1 % {:.4}; CPU model RMS {:.4} bias {:+.4} worst 1 % {:.4}",
            gpu_err.rms,
            gpu_err.bias,
            gpu_err.worst_1pct_mean_abs,
            cpu_err.rms,
            cpu_err.bias,
            cpu_err.worst_1pct_mean_abs
        );
        // Tolerance: a fragment the device puts in the neighbouring texel (see MASS_TOLERANCE)
        // carries ~2.5e-4 m of opacity, 0.4 of optical depth at this kappa, so the few vertices
        // that look it up move by up to ~0.25 in tau; the 99th percentile stays at a few
        // hundredths, and the error against the reference is the CPU model's within 2 %.
        assert!(diff.max_abs < 0.3, "{diff:?}");
        assert!(diff.p99_abs < 0.06, "{diff:?}");
        assert!(diff.rms < 0.02, "{diff:?}");
        assert!(
            (gpu_err.rms - cpu_err.rms).abs() < 0.02 * cpu_err.rms,
            "{gpu_err:?} {cpu_err:?}"
        );
        assert!(
            (gpu_err.bias - cpu_err.bias).abs() < 0.005,
            "{gpu_err:?} {cpu_err:?}"
        );
    }
}

/// Beyond the seed's one pass: `slices` planes over several build layers, uniform or deep, on
/// the GPU against the CPU model: the first-depth map (deep), every layer's slices, and the
/// look-up through the probe. Asserts the same tolerances as the seed's 16-slice tests.
fn layered_maps_match_the_cpu_model(label: &str, light: Light, slices: usize, method: OsmMethod) {
    let gpu = gpu();
    let map_size = 128;
    let scene = OsmErrorScene::draped(150, 16, light).unwrap();
    let mut maps = OpacityMaps::with_slice_capacity(&gpu, map_size, slices).unwrap();
    let params = scene
        .params_with(slices, map_size, BENCH_Z_BIAS_M, method)
        .unwrap()
        .with_line_rule(maps.line_rule());
    let groom = GpuGroom::upload(&gpu, &scene.strands()).unwrap();
    build(&gpu, &mut maps, &params, &groom, None, &mut FrameGraph::new());
    let cpu = scene.rasterize(&params).unwrap();
    assert_eq!(maps.layers_in_use() as usize, gpu_layers(slices));

    if matches!(method, OsmMethod::Deep { .. }) {
        let g = maps.download_first_depth(PROBED).unwrap();
        let c = cpu.dense_first_depth();
        let covered = c.iter().filter(|z| z.is_finite()).count();
        let differ = g
            .iter()
            .zip(&c)
            .filter(|(a, b)| a.is_finite() != b.is_finite() || (a.is_finite() && (**a - **b).abs() > 1e-5))
            .count();
        println!("{label}: first depth: {differ} of {covered} covered texels differ from the CPU model");
        assert!(covered > 1000, "{covered}");
        assert!(
            (differ as f64) < TEXEL_FRACTION_TOLERANCE * covered as f64,
            "{differ}"
        );
    }
    for layer in 0..gpu_layers(slices) {
        let g = maps.download_layer(layer as u32, PROBED).unwrap();
        let c = cpu.dense_layer_targets(&params, layer);
        let in_layer = (slices - 16 * layer).min(16);
        let (mass, fraction) = compare_slices(&format!("{label} layer {layer}"), &g, &c, in_layer);
        println!(
            "{label} layer {layer}: worst slice mass diff {mass:.2e}, worst differing texels {fraction:.4}"
        );
        assert!(mass < MASS_TOLERANCE, "{mass}");
        assert!(fraction < TEXEL_FRACTION_TOLERANCE, "{fraction}");
    }

    let probe = OsmProbe::new(&gpu).unwrap();
    let tau_gpu: Vec<f64> = probe
        .run(&gpu, &maps, &scene.groom.positions)
        .unwrap()
        .into_iter()
        .map(f64::from)
        .collect();
    let tau_cpu = scene.map_tau(&cpu, None, &params, Lookup::mirroring(&params));
    let diff = error_stats(&tau_cpu, &tau_gpu).unwrap();
    let reference = scene.reference_tau();
    let (gpu_err, cpu_err) = (
        error_stats(&reference, &tau_gpu).unwrap(),
        error_stats(&reference, &tau_cpu).unwrap(),
    );
    println!(
        "{label}: GPU - CPU model tau: max {:.2e}, p99 {:.2e}, RMS {:.2e}; vs reference: GPU RMS {:.4} bias {:+.4}, CPU model RMS {:.4} bias {:+.4}",
        diff.max_abs, diff.p99_abs, diff.rms, gpu_err.rms, gpu_err.bias, cpu_err.rms, cpu_err.bias
    );
    // One fragment in the neighbouring texel (see gpu_lookup_matches_the_cpu_model) is ~0.4 of
    // optical depth, so a vertex looking it up moves by at most 1 - exp(-0.4) = 0.33 in tau;
    // finer planes resolve it more often, so the worst vertex reaches that bound, not 0.3.
    assert!(diff.max_abs < 0.35, "{diff:?}");
    assert!(diff.p99_abs < 0.06, "{diff:?}");
    assert!(diff.rms < 0.02, "{diff:?}");
    assert!(
        (gpu_err.rms - cpu_err.rms).abs() < 0.02 * cpu_err.rms,
        "{gpu_err:?} {cpu_err:?}"
    );
}

#[test]
fn gpu_32_and_64_slices_match_the_cpu_model() {
    layered_maps_match_the_cpu_model("uniform 32", from_above_front(), 32, OsmMethod::Uniform);
    layered_maps_match_the_cpu_model("uniform 64", from_above_front(), 64, OsmMethod::Uniform);
}

#[test]
fn gpu_deep_opacity_maps_match_the_cpu_model() {
    let deep = OsmMethod::Deep { span01: DEEP_SPAN01 };
    layered_maps_match_the_cpu_model("deep 16", from_above_front(), 16, deep);
    let point = Light::Point {
        position: Vec3::new(0.25, 0.45, 0.3),
    };
    layered_maps_match_the_cpu_model("deep 32, point light", point, 32, deep);
}

#[test]
fn kappa_zero_gives_full_transmittance_exactly() {
    // The seed's 16 uniform planes, and 32 deep planes (two layers, the per-tap look-up).
    let gpu = gpu();
    let scene = OsmErrorScene::draped(60, 12, from_above_front()).unwrap();
    let groom = GpuGroom::upload(&gpu, &scene.strands()).unwrap();
    let deep = OsmMethod::Deep { span01: DEEP_SPAN01 };
    for (slices, method) in [(16, OsmMethod::Uniform), (32, deep)] {
        let mut maps = OpacityMaps::with_slice_capacity(&gpu, 64, slices).unwrap();
        let params = OsmParams {
            kappa_per_m: 0.0,
            ..scene.params_with(slices, 64, 0.0, method).unwrap()
        };
        build(&gpu, &mut maps, &params, &groom, None, &mut FrameGraph::new());
        let mass: f32 = maps
            .download_layer(gpu_layers(slices) as u32 - 1, PROBED)
            .unwrap()[3]
            .iter()
            .map(|v| v[3])
            .sum();
        assert!(mass > 0.0, "the maps hold the groom");
        let tau = OsmProbe::new(&gpu)
            .unwrap()
            .run(&gpu, &maps, &scene.groom.positions)
            .unwrap();
        let not_one = tau.iter().filter(|t| **t != 1.0).count();
        println!(
            "kappa 0, {slices} {method:?} planes: {not_one} of {} vertices with tau != 1",
            tau.len()
        );
        assert_eq!(not_one, 0);
    }
}

#[test]
fn empty_groom_clears_the_maps_and_shadows_nothing() {
    let gpu = gpu();
    let strands = Strands::new(&[], 16, 4e-4).unwrap();
    let groom = GpuGroom::upload(&gpu, &strands).unwrap();
    assert_eq!(groom.draw().index_count, 0);
    let deep = OsmMethod::Deep { span01: DEEP_SPAN01 };
    for method in [OsmMethod::Uniform, deep] {
        let mut maps = OpacityMaps::new(&gpu, 32).unwrap();
        let params = OsmParams::new(
            &from_above_front(),
            &BoundingSphere::of_strands(&strands),
            &OsmSettings {
                slices: 16,
                map_size: 32,
                kappa_per_m: 1000.0,
                z_bias_m: 0.0,
                z_bias_planes: 0.0,
                strand_radius_m: 4e-4,
                method,
            },
        )
        .unwrap();
        // Twice: the second build discards the first one's (sampled) contents.
        let mut graph = FrameGraph::new();
        build(&gpu, &mut maps, &params, &groom, None, &mut graph);
        build(&gpu, &mut maps, &params, &groom, None, &mut graph);
        let targets = maps.download_slices(PROBED).unwrap();
        assert!(targets.iter().flatten().all(|v| *v == [0.0; 4]));
        assert!(maps
            .download_occluder(PROBED)
            .unwrap()
            .iter()
            .all(|d| *d == f32::INFINITY));
        if method != OsmMethod::Uniform {
            // No hair: the first-depth map keeps its clear value everywhere.
            assert!(maps
                .download_first_depth(PROBED)
                .unwrap()
                .iter()
                .all(|d| *d == f32::INFINITY));
        }
        let points = [Vec3::ZERO, Vec3::new(5e-4, -5e-4, 0.0), Vec3::new(1.0, 2.0, 3.0)];
        let tau = OsmProbe::new(&gpu).unwrap().run(&gpu, &maps, &points).unwrap();
        println!("empty groom, {method:?} planes: tau {tau:?}");
        assert_eq!(tau, vec![1.0; 3]);
    }
}

#[test]
fn single_hair_matches_the_cpu_model() {
    // A degenerate bounding sphere (one strand), with the seed's planes and with deep ones.
    let gpu = gpu();
    let hair: Vec<Vec3> = (0..16)
        .map(|i| {
            let s = i as f32 / 15.0;
            Vec3::new(0.1 * s, 0.02 * (6.0 * s).sin(), -0.05 * s)
        })
        .collect();
    let strands = Strands::new(&hair, 16, 4e-4).unwrap();
    let groom = GpuGroom::upload(&gpu, &strands).unwrap();
    let deep = OsmMethod::Deep { span01: DEEP_SPAN01 };
    for method in [OsmMethod::Uniform, deep] {
        let mut maps = OpacityMaps::new(&gpu, 64).unwrap();
        let params = OsmParams::new(
            &from_above_front(),
            &BoundingSphere::of_strands(&strands),
            &OsmSettings {
                slices: 8,
                map_size: 64,
                kappa_per_m: 500.0,
                z_bias_m: 0.0,
                z_bias_planes: 0.0,
                strand_radius_m: 4e-4,
                method,
            },
        )
        .unwrap()
        .with_line_rule(maps.line_rule());
        build(&gpu, &mut maps, &params, &groom, None, &mut FrameGraph::new());
        let gpu_targets = maps.download_slices(PROBED).unwrap();
        let cpu = OpacityFragments::rasterize(&strands, &strands.polyline_tangents(), &params).unwrap();
        let (mass, _) = compare_slices(
            &format!("single hair, {method:?}"),
            &gpu_targets,
            &cpu.dense_layer_targets(&params, 0),
            8,
        );
        let tau = OsmProbe::new(&gpu).unwrap().run(&gpu, &maps, &hair).unwrap();
        let tau_cpu: Vec<f32> = hair
            .iter()
            .map(|&p| transmittance(&cpu, None, &params, p, Lookup::mirroring(&params)))
            .collect();
        let max_diff = tau
            .iter()
            .zip(&tau_cpu)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f32::max);
        println!(
            "single hair, {method:?}: slice mass diff {mass:.2e}, tau GPU {tau:?}\n  max |GPU - CPU model| {max_diff:.2e}"
        );
        assert!(tau.iter().all(|t| t.is_finite() && (0.0..=1.0).contains(t)));
        assert!(mass < MASS_TOLERANCE, "{mass}");
        assert!(max_diff < 0.05, "{max_diff}");
    }
}

/// A sphere as the occluder draw reads surfaces: `SurfaceVertex`es (the position first, 36 bytes).
fn uv_sphere(radius: f32, rings: u32, segments: u32) -> (Vec<hair_render::surface::SurfaceVertex>, Vec<u32>) {
    let mut vertices = Vec::new();
    for i in 0..=rings {
        let theta = std::f32::consts::PI * i as f32 / rings as f32;
        for j in 0..=segments {
            let phi = std::f32::consts::TAU * j as f32 / segments as f32;
            let n = Vec3::new(theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin());
            let p = n * radius;
            vertices.push(hair_render::surface::SurfaceVertex {
                position: p.to_array(),
                normal: n.to_array(),
                uv: [0.0; 2],
                curvature_per_m: 1.0 / radius,
            });
        }
    }
    let mut indices = Vec::new();
    let row = segments + 1;
    for i in 0..rings {
        for j in 0..segments {
            let (a, b) = (i * row + j, (i + 1) * row + j);
            indices.extend([a, b, a + 1, a + 1, b, b + 1]);
        }
    }
    (vertices, indices)
}

#[test]
fn occluder_pass_matches_the_cpu_model_and_blocks_the_light() {
    let gpu = gpu();
    let scene = OsmErrorScene::draped(40, 8, from_above_front()).unwrap();
    let head = BoundingSphere {
        center: Vec3::new(0.0, 0.01, 0.0),
        radius_m: 0.1,
    };
    let map_size = 96;
    let mut maps = OpacityMaps::new(&gpu, map_size).unwrap();
    let params = scene
        .params(16, map_size, 0.0)
        .unwrap()
        .with_line_rule(maps.line_rule());
    let groom = GpuGroom::upload(&gpu, &scene.strands()).unwrap();
    // 96 x 192 quads: the chord error of the polygonal sphere is r (1 - cos(pi / 192)) = 13 um.
    let (vertices, indices) = uv_sphere(head.radius_m, 96, 192);
    let usage = vk::BufferUsageFlags::VERTEX_BUFFER;
    let vb = Buffer::from_slice(&gpu, "sphere vertices", usage, &vertices).unwrap();
    let ib = Buffer::from_slice(
        &gpu,
        "sphere indices",
        vk::BufferUsageFlags::INDEX_BUFFER,
        &indices,
    )
    .unwrap();
    let occluder = OccluderDraw {
        vertex_buffer: vb.raw(),
        index_buffer: ib.raw(),
        index_count: indices.len() as u32,
        model_to_world: Mat4::from_translation(head.center),
    };
    build(
        &gpu,
        &mut maps,
        &params,
        &groom,
        Some(&occluder),
        &mut FrameGraph::new(),
    );
    let gpu_depth = maps.download_occluder(PROBED).unwrap();
    let cpu = OccluderMap::from_sphere(&head, &params);
    let r = map_size as i64;
    let (mut both, mut only_one, mut max_diff) = (0, 0, 0.0_f32);
    for j in 0..r {
        for i in 0..r {
            let g = gpu_depth[(j * r + i) as usize];
            // The CPU map's depth at a texel: the smallest depth it occludes.
            let c_hit = cpu.occludes(i, j, 10.0);
            match (g.is_finite(), c_hit) {
                (true, true) => {
                    both += 1;
                    let mut lo = -1.0_f32;
                    let mut hi = 10.0_f32;
                    for _ in 0..40 {
                        let mid = 0.5 * (lo + hi);
                        if cpu.occludes(i, j, mid) {
                            hi = mid;
                        } else {
                            lo = mid;
                        }
                    }
                    max_diff = max_diff.max((g - hi).abs());
                }
                (false, false) => {}
                _ => only_one += 1,
            }
        }
    }
    println!("occluder: {both} texels covered by both, {only_one} by one (silhouette), max depth01 diff {max_diff:.2e}");
    // The silhouette circle is ~2 pi 0.1 m / (0.24 m / 96) = 250 texels long.
    assert!(both > 1000 && only_one < 120, "{both} {only_one}");
    assert!(max_diff < 2e-3, "{max_diff}");
    // Straight behind the head along the light: black; in front of the groom: lit.
    let toward = Vec3::new(0.3, 1.0, 0.5).normalize();
    let points = [head.center - toward * 0.11, head.center + toward * 0.3];
    let tau = OsmProbe::new(&gpu).unwrap().run(&gpu, &maps, &points).unwrap();
    println!(
        "occluder: tau behind the head {}, in front of the groom {}",
        tau[0], tau[1]
    );
    assert_eq!(tau, vec![0.0, 1.0]);
}

#[test]
fn bench_rows_are_complete() {
    let gpu = gpu();
    let scene = OsmErrorScene::draped(40, 8, from_above_front()).unwrap();
    let config = GpuBenchConfig {
        gpu_slices: vec![4, 32],
        methods: vec![OsmMethod::Uniform, OsmMethod::Deep { span01: DEEP_SPAN01 }],
        cpu_slices: vec![32],
        map_sizes: vec![64],
        z_biases_m: vec![0.0, BENCH_Z_BIAS_M],
    };
    let rows = bench_gpu_osm_scene(&gpu, &scene, &config).unwrap();
    print!("{}", format_gpu_rows(&rows));
    // 2 slice counts x 2 placements x 2 biases on the GPU; 1 x 2 CPU-model rows.
    assert_eq!(rows.iter().filter(|r| r.source == "gpu").count(), 8);
    assert_eq!(
        rows.iter()
            .filter(|r| r.source == "gpu" && r.method == "deep")
            .count(),
        4
    );
    assert_eq!(rows.iter().filter(|r| r.source == "cpu").count(), 2);
    assert!(rows
        .iter()
        .filter(|r| r.source == "gpu")
        .all(|r| r.build_ms.is_some_and(|ms| ms > 0.0)));
    assert!(rows
        .iter()
        .all(|r| r.stats.count == scene.groom.positions.len() && r.stats.rms.is_finite()));
}
