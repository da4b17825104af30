//! Timings of the geometry stage for `nalu bench geom`: GPU timestamps of the two passes and the
//! f64 CPU references on the same groom.

use std::sync::Arc;
use std::time::Instant;

use vk_core::profiler::GpuProfiler;
use vk_core::Context;

use crate::gpu::{
    guide_position_buffer, record_geometry_in_graph, GeomBuffers, GeomPasses, INTERPOLATE_SCOPE,
    TESSELLATE_SCOPE,
};
use crate::interpolate::interpolate_ref;
use crate::scene::SceneGeometry;
use crate::tessellate::{guides_f64, tessellate_ref};
use crate::GeomError;

/// Mean and minimum of `samples` (milliseconds); `(0, 0)` when empty.
fn mean_min(samples: &[f64]) -> (f64, f64) {
    if samples.is_empty() {
        return (0.0, 0.0);
    }
    let mean = samples.iter().sum::<f64>() / samples.len() as f64;
    (mean, samples.iter().copied().fold(f64::INFINITY, f64::min))
}

/// Runs the GPU geometry stage on `scene`'s rest-pose guides `iterations` times (after one
/// untimed warm-up), one submission each, and returns rows `(name, milliseconds)`: mean and
/// minimum GPU time of the [`TESSELLATE_SCOPE`] and [`INTERPOLATE_SCOPE`] profiler scopes, then
/// the mean CPU wall time of [`tessellate_ref`] and [`interpolate_ref`] (f64) on the same groom.
pub fn gpu_geometry_timings(
    ctx: &Arc<Context>,
    scene: &SceneGeometry,
    iterations: usize,
) -> Result<Vec<(String, f64)>, GeomError> {
    if iterations == 0 {
        return Err(GeomError::InvalidParams {
            what: "gpu_geometry_timings: iterations must be at least 1".into(),
        });
    }
    let passes = GeomPasses::new(ctx)?;
    let bufs = GeomBuffers::for_scene(ctx, scene)?;
    let guides = guide_position_buffer(ctx, &scene.guides)?;
    let mut profiler = GpuProfiler::new(ctx, 1, 4)?;
    let mut graph = vk_core::graph::FrameGraph::new();
    let (mut tess, mut interp) = (Vec::new(), Vec::new());
    for i in 0..=iterations {
        ctx.submit_and_wait(|cmd| {
            profiler.begin_frame(cmd, 0);
            record_geometry_in_graph(ctx, cmd, &mut graph, &passes, &guides, &bufs, Some(&mut profiler));
            Ok(())
        })?;
        if i == 0 {
            continue;
        }
        for t in profiler.resolve(0)? {
            match t.name.as_str() {
                TESSELLATE_SCOPE => tess.push(t.ms),
                INTERPOLATE_SCOPE => interp.push(t.ms),
                _ => {}
            }
        }
    }
    let c = *bufs.counts();
    let guides64 = guides_f64(&scene.guides);
    let (n, pps, pph) = (
        scene.guides.vertices_per_guide,
        scene.params.points_per_segment,
        c.points_per_hair as usize,
    );
    let (mut tess_cpu, mut interp_cpu) = (Vec::new(), Vec::new());
    for _ in 0..iterations {
        let t0 = Instant::now();
        let smooth = tessellate_ref(&guides64, n, pps)?;
        let t1 = Instant::now();
        interpolate_ref(&smooth, scene.guides.guide_count(), pph, &scene.layout)?;
        let t2 = Instant::now();
        tess_cpu.push((t1 - t0).as_secs_f64() * 1e3);
        interp_cpu.push((t2 - t1).as_secs_f64() * 1e3);
    }
    let (s, v) = (c.smooth_count(), c.vertex_count());
    let ((tm, tmin), (im, imin)) = (mean_min(&tess), mean_min(&interp));
    Ok(vec![
        (format!("{TESSELLATE_SCOPE} gpu mean ({s} samples)"), tm),
        (format!("{TESSELLATE_SCOPE} gpu min ({s} samples)"), tmin),
        (format!("{INTERPOLATE_SCOPE} gpu mean ({v} vertices)"), im),
        (format!("{INTERPOLATE_SCOPE} gpu min ({v} vertices)"), imin),
        (
            format!("tessellate_ref cpu f64 mean ({s} samples)"),
            mean_min(&tess_cpu).0,
        ),
        (
            format!("interpolate_ref cpu f64 mean ({v} vertices)"),
            mean_min(&interp_cpu).0,
        ),
    ])
}

#[cfg(test)]
mod tests {
    use super::mean_min;

    #[test]
    fn mean_and_min() {
        assert_eq!(mean_min(&[3.0, 1.0, 2.0]), (2.0, 1.0));
        assert_eq!(mean_min(&[]), (0.0, 0.0));
    }
}
