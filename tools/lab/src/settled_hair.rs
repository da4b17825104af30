//! What `nalu export` writes, read from the GPU: the guides after settling and the render
//! hairs the renderer draws (every hair, no culling), in metres in the head frame.

use std::sync::Arc;

use anyhow::{bail, Context as _};
use glam::Vec3;
use hair_geom::gpu::{guide_position_buffer, run_geometry, GeomBuffers, GeomPasses};
use hair_geom::gpu_layout::RenderVertex;
use hair_geom::scene::SceneGeometry;
use hair_geom::GuideHairs;
use hair_sim::gpu::SimGpu;
use hair_sim::HeadPose;
use vk_core::Context;

use hair_engine::renderer::SETTLE_STEP_S;
use hair_engine::scene::Scene;

/// The guides after `sim.settle_s` of simulation with the head still (the rest pose when the
/// simulation is off or the settle time is 0).
pub fn settled_guides(
    ctx: &Arc<Context>,
    scene: &Scene,
    geometry: &SceneGeometry,
) -> anyhow::Result<GuideHairs> {
    let rest = &geometry.guides;
    if !scene.sim.enabled || scene.sim.settle_s <= 0.0 {
        return Ok(rest.clone());
    }
    let strands = geometry.sim_strands().context("guide hairs for the simulation")?;
    // The renderer's parameters and colliders, so the exported guides are the ones it draws.
    let colliders = hair_engine::renderer::sim_colliders(scene, geometry)?;
    let params = hair_engine::renderer::sim_params_of(scene);
    let mut sim =
        SimGpu::new(ctx, &strands, &params, &colliders, HeadPose::IDENTITY).context("simulation")?;
    let mut left = scene.sim.settle_s;
    let mut solo = hair_sim::gpu::SoloSim::default();
    while left > 1e-9 {
        let dt = left.min(SETTLE_STEP_S);
        left -= dt;
        let mut result = Ok(());
        ctx.submit_and_wait(|cmd| {
            result = solo
                .record(ctx, cmd, &mut sim, dt, HeadPose::IDENTITY)
                .map(|_| ());
            Ok(())
        })?;
        result.context("settling the hair")?;
    }
    let settled = sim.download_positions().context("reading the guide positions")?;
    Ok(GuideHairs {
        positions: settled.iter().map(|p| Vec3::new(p[0], p[1], p[2])).collect(),
        ..rest.clone()
    })
}

/// Render-hair vertices interpolated on the GPU from `guides`, hair-major, and the count per
/// hair.
pub fn render_hair_points(
    ctx: &Arc<Context>,
    geometry: &SceneGeometry,
    guides: &GuideHairs,
) -> anyhow::Result<(Vec<Vec3>, usize)> {
    let passes = GeomPasses::new(ctx).context("geometry passes")?;
    let bufs = GeomBuffers::new(ctx, guides, &geometry.layout, geometry.params.points_per_segment)
        .context("geometry buffers")?;
    let positions = guide_position_buffer(ctx, guides)?;
    run_geometry(ctx, &passes, &positions, &bufs).context("interpolating the render hairs")?;
    let vertices: Vec<RenderVertex> = bufs.vertices().download()?;
    let points: Vec<Vec3> = vertices.iter().map(|v| Vec3::from_array(v.position)).collect();
    if let Some(i) = points.iter().position(|p| !p.is_finite()) {
        bail!(
            "render vertex {i} read back from the GPU is not finite: {}",
            points[i]
        );
    }
    Ok((points, bufs.counts().points_per_hair as usize))
}
