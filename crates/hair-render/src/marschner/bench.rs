//! Benchmarks of the GPU table build for `nalu bench shading` (the CPU-only accuracy sweep is
//! [`lut_accuracy_bench`](super::metric::lut_accuracy_bench)).

use std::sync::Arc;

use vk_core::profiler::GpuProfiler;
use vk_core::Context;

use super::gpu_pass::{MarschnerGpuError, MarschnerLutPass, MarschnerLuts};
use super::lut::LutVariant;
use super::metric::{lut_accuracy_many, spec_metric_params, MetricConfig};

/// Profiler scope name of one table build.
pub const LUT_BUILD_SCOPE: &str = "marschner luts";

/// Table sizes the build benchmark times (SPEC section 2's table).
pub const LUT_BUILD_BENCH_SIZES: [u32; 5] = [32, 64, 128, 256, 512];

/// Builds timed per size; the row reports the fastest (the first also pays for cold caches).
pub const BUILD_REPEATS: u32 = 3;

/// One row of [`gpu_lut_build_bench`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GpuLutBuildRow {
    /// Indexing variant.
    pub variant: LutVariant,
    /// Table size n (M, N0 and N1 all n × n).
    pub size: u32,
    /// GPU time of the fastest of [`BUILD_REPEATS`] builds (barriers and dispatch), ms.
    pub gpu_ms: f64,
    /// SPEC section 2 metric of the GPU-built tables, mean over views, percent.
    pub mean_percent: f64,
    /// Worst view, percent.
    pub worst_percent: f64,
    /// θ_r of the worst view, degrees.
    pub worst_theta_r_deg: f64,
}

/// For each variant (sine first) and size: builds [`spec_metric_params`]'s tables on the GPU
/// [`BUILD_REPEATS`] times in one submission, each build in a [`GpuProfiler`] scope named
/// [`LUT_BUILD_SCOPE`], reads them back and scores them with the SPEC metric on `config`
/// (through the CPU model of the linear sampler; the GPU-sampling path is checked against that
/// model by the tests). The reference is evaluated once per view for all sizes of a variant.
pub fn gpu_lut_build_bench(
    ctx: &Arc<Context>,
    sizes: &[u32],
    config: &MetricConfig,
) -> Result<Vec<GpuLutBuildRow>, MarschnerGpuError> {
    let params = spec_metric_params();
    let pass = MarschnerLutPass::new(ctx)?;
    let mut profiler = GpuProfiler::new(ctx, 1, BUILD_REPEATS)?;
    let mut rows = Vec::new();
    for variant in [LutVariant::Sine, LutVariant::Angle] {
        let mut tables = Vec::with_capacity(sizes.len());
        let mut times = Vec::with_capacity(sizes.len());
        for &n in sizes {
            let mut luts = MarschnerLuts::new(ctx, n, n, variant)?;
            let gpu = params.to_gpu(n, n, variant)?;
            let mut recorded: Result<(), MarschnerGpuError> = Ok(());
            let mut graph = vk_core::graph::FrameGraph::new();
            ctx.submit_and_wait(|cmd| {
                profiler.begin_frame(cmd, 0);
                for k in 0..BUILD_REPEATS {
                    recorded = profiler.scope(cmd, LUT_BUILD_SCOPE, || {
                        pass.record_in_graph(ctx, cmd, &mut graph, &luts, &gpu)
                    });
                    if recorded.is_err() {
                        break;
                    }
                    if k == 0 {
                        luts.mark_built(&params);
                    }
                }
                Ok(())
            })?;
            recorded?;
            let ms = profiler
                .resolve(0)?
                .iter()
                .filter(|t| t.name == LUT_BUILD_SCOPE)
                .map(|t| t.ms)
                .fold(f64::INFINITY, f64::min);
            times.push(ms);
            tables.push(luts.download()?);
        }
        for ((accuracy, &size), gpu_ms) in lut_accuracy_many(&params, &tables, config)
            .into_iter()
            .zip(sizes)
            .zip(times)
        {
            rows.push(GpuLutBuildRow {
                variant,
                size,
                gpu_ms,
                mean_percent: 100.0 * accuracy.mean,
                worst_percent: 100.0 * accuracy.worst,
                worst_theta_r_deg: accuracy.worst_theta_r_rad.to_degrees(),
            });
        }
    }
    Ok(rows)
}
