//! GPU opacity-map benchmark for `nalu bench shadows`: build time and transmittance error of the
//! GPU maps (uniform planes as the seed, and deep opacity maps, at every slice count) against the
//! exact reference, next to the CPU model of the uniform maps (with the device's line rule).

use std::sync::Arc;

use glam::Vec3;
use vk_core::access::AccessType;
use vk_core::profiler::GpuProfiler;
use vk_core::Context;

use super::groom::GpuGroom;
use super::{OpacityMaps, OsmBuildPass, OsmProbe};
use crate::shadow::bench::{OsmErrorScene, BENCH_Z_BIAS_M, DEEP_SPAN01};
use crate::shadow::osm_cpu::Lookup;
use crate::shadow::{error_stats, ErrorStats, Light, LineRule, OsmMethod, OsmUniforms, ShadowError};
use vk_core::profiler::median;

/// Profiler scope (and debug label) of a timed build.
pub const BUILD_SCOPE: &str = "opacity maps";

/// Slice counts built on the GPU (one build layer per 16).
pub const GPU_BENCH_SLICES: [usize; 5] = [4, 8, 16, 32, 64];

/// Slice counts of the CPU-model rows.
pub const CPU_BENCH_SLICES: [usize; 5] = [4, 8, 16, 32, 64];

/// Map sizes of the benchmark, texels per side.
pub const BENCH_MAP_SIZES: [usize; 4] = [256, 512, 1024, 2048];

/// Timed builds per configuration (after one untimed warm-up); the row reports the median.
pub const TIMED_BUILDS: usize = 3;

/// One measured configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GpuOsmRow {
    /// `gpu` (maps built and looked up on the device) or `cpu` (the CPU model, same line rule).
    pub source: &'static str,
    /// `osm` (uniform planes, the seed) or `deep` (deep opacity maps, [`DEEP_SPAN01`] unless
    /// configured otherwise).
    pub method: &'static str,
    /// Deep planes' span behind the first hair, `depth01` units; 0 for uniform planes.
    pub deep_span01: f32,
    /// Slicing planes.
    pub slices: usize,
    /// Map side, texels.
    pub map_size: usize,
    /// z-bias, metres.
    pub z_bias_m: f32,
    /// Median GPU time of the build (deep: the first-depth pre-pass too; clears, hair, occluder,
    /// barriers), milliseconds; `None` for CPU rows.
    pub build_ms: Option<f64>,
    /// How the lines were rasterised.
    pub line_rule: LineRule,
    /// Error of tau at the groom's vertices against the exact reference.
    pub stats: ErrorStats,
}

/// Options of [`bench_gpu_osm_scene`].
#[derive(Debug, Clone, PartialEq)]
pub struct GpuBenchConfig {
    /// Slice counts built on the GPU (each 1..=64).
    pub gpu_slices: Vec<usize>,
    /// Plane placements built on the GPU at every slice count.
    pub methods: Vec<OsmMethod>,
    /// Slice counts of the CPU-model rows.
    pub cpu_slices: Vec<usize>,
    /// Map sizes.
    pub map_sizes: Vec<usize>,
    /// z-biases, metres.
    pub z_biases_m: Vec<f32>,
}

impl Default for GpuBenchConfig {
    fn default() -> Self {
        Self {
            gpu_slices: GPU_BENCH_SLICES.to_vec(),
            methods: vec![OsmMethod::Uniform, OsmMethod::Deep { span01: DEEP_SPAN01 }],
            cpu_slices: CPU_BENCH_SLICES.to_vec(),
            map_sizes: BENCH_MAP_SIZES.to_vec(),
            z_biases_m: vec![0.0, BENCH_Z_BIAS_M],
        }
    }
}

/// The benchmark `nalu bench shadows` runs: the CPU bench's scene (400 draped strands x 32
/// vertices, directional light from above-front), GPU rows for 4..64 slices with uniform and deep
/// planes and CPU-model rows (uniform) for 4..64 slices, at map sizes 256..2048 and z-bias 0 and
/// [`BENCH_Z_BIAS_M`].
pub fn bench_gpu_osm(ctx: &Arc<Context>) -> Result<Vec<GpuOsmRow>, ShadowError> {
    let scene = OsmErrorScene::draped(
        400,
        32,
        Light::Directional {
            toward_light: Vec3::new(0.3, 1.0, 0.5),
        },
    )?;
    bench_gpu_osm_scene(ctx, &scene, &GpuBenchConfig::default())
}

/// GPU and CPU-model rows for `scene` (no occluder: hair-on-hair error).
pub fn bench_gpu_osm_scene(
    ctx: &Arc<Context>,
    scene: &OsmErrorScene,
    config: &GpuBenchConfig,
) -> Result<Vec<GpuOsmRow>, ShadowError> {
    let strands = scene.strands();
    let reference = scene.reference_tau();
    let groom = GpuGroom::upload(ctx, &strands)?;
    let build = OsmBuildPass::new(ctx)?;
    let probe = OsmProbe::new(ctx)?;
    let mut profiler = GpuProfiler::new(ctx, 1, 4)?;
    let mut rows = Vec::new();
    let capacity = config.gpu_slices.iter().copied().max().unwrap_or(16);
    let runs: Vec<(usize, OsmMethod)> = config
        .gpu_slices
        .iter()
        .flat_map(|&n| config.methods.iter().map(move |&m| (n, m)))
        .collect();
    for &map_size in &config.map_sizes {
        let mut maps = OpacityMaps::with_slice_capacity(ctx, map_size, capacity)?;
        let rule = maps.line_rule();
        // Knows the maps' accesses from one build to the next.
        let mut graph = vk_core::graph::FrameGraph::new();
        for &(slices, method) in &runs {
            let mut timings = Vec::with_capacity(TIMED_BUILDS);
            for (i, &bias) in config.z_biases_m.iter().enumerate() {
                let params = scene
                    .params_with(slices, map_size, bias, method)?
                    .with_line_rule(rule);
                maps.write_uniforms(&OsmUniforms::from_params(&params)?)?;
                let builds = if i == 0 { 1 + TIMED_BUILDS } else { 1 };
                for b in 0..builds {
                    ctx.submit_and_wait(|cmd| {
                        profiler.begin_frame(cmd, 0);
                        profiler.scope(cmd, BUILD_SCOPE, || {
                            graph.begin_frame();
                            build.record_in_graph(
                                ctx,
                                cmd,
                                &mut graph,
                                &maps,
                                &groom.draw(),
                                None,
                                AccessType::ComputeShaderReadSampledImage,
                            )
                        });
                        Ok(())
                    })?;
                    if i == 0 && b > 0 {
                        let ms = profiler
                            .resolve(0)?
                            .into_iter()
                            .find(|t| t.name == BUILD_SCOPE)
                            .map(|t| t.ms);
                        timings.extend(ms);
                    }
                }
                let tau: Vec<f64> = probe
                    .run(ctx, &maps, &scene.groom.positions)?
                    .into_iter()
                    .map(f64::from)
                    .collect();
                rows.push(GpuOsmRow {
                    source: "gpu",
                    method: method_name(method),
                    deep_span01: match method {
                        OsmMethod::Uniform | OsmMethod::Volume => 0.0,
                        OsmMethod::Deep { span01 } | OsmMethod::DeepVolume { span01 } => span01,
                    },
                    slices,
                    map_size,
                    z_bias_m: bias,
                    build_ms: median(&timings),
                    line_rule: rule,
                    stats: error_stats(&reference, &tau)?,
                });
            }
        }
        drop(maps);
        rows.extend(cpu_rows(scene, &reference, rule, map_size, config)?);
    }
    Ok(rows)
}

/// CPU-model rows at one map size (one rasterisation serves every slice count and bias).
fn cpu_rows(
    scene: &OsmErrorScene,
    reference: &[f64],
    rule: LineRule,
    map_size: usize,
    config: &GpuBenchConfig,
) -> Result<Vec<GpuOsmRow>, ShadowError> {
    let Some(&first) = config.cpu_slices.first() else {
        return Ok(Vec::new());
    };
    let maps = scene.rasterize(&scene.params(first, map_size, 0.0)?.with_line_rule(rule))?;
    let mut rows = Vec::new();
    for &slices in &config.cpu_slices {
        for &bias in &config.z_biases_m {
            let params = scene.params(slices, map_size, bias)?.with_line_rule(rule);
            let tau = scene.map_tau(&maps, None, &params, Lookup::Interpolated);
            rows.push(GpuOsmRow {
                source: "cpu",
                method: "osm",
                deep_span01: 0.0,
                slices,
                map_size,
                z_bias_m: bias,
                build_ms: None,
                line_rule: rule,
                stats: error_stats(reference, &tau)?,
            });
        }
    }
    Ok(rows)
}

/// The row name of a plane placement: `osm` or `deep`.
pub fn method_name(method: OsmMethod) -> &'static str {
    match method {
        OsmMethod::Uniform => "osm",
        OsmMethod::Deep { .. } => "deep",
        OsmMethod::Volume => "volume",
        OsmMethod::DeepVolume { .. } => "deep volume",
    }
}

/// Formats rows as a Markdown table.
pub fn format_gpu_rows(rows: &[GpuOsmRow]) -> String {
    let mut out = String::from(
        "| source | planes | deep span | slices | map | z-bias m | lines | build ms | RMS | bias | worst 1 % (mean) | p99 | max |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let ms = r
            .build_ms
            .map_or_else(|| "-".to_string(), |ms| format!("{ms:.3}"));
        out.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {:?} | {} | {:.4} | {:+.4} | {:.4} | {:.4} | {:.4} |\n",
            r.source,
            r.method,
            r.deep_span01,
            r.slices,
            r.map_size,
            r.z_bias_m,
            r.line_rule,
            ms,
            r.stats.rms,
            r.stats.bias,
            r.stats.worst_1pct_mean_abs,
            r.stats.p99_abs,
            r.stats.max_abs
        ));
    }
    out
}
