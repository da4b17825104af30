//! `nalu export`: a scene's render hairs or guides as a Cem Yuksel `.hair` (or TressFX `.tfx`)
//! file, in metres in the head frame.
//!
//! The guides are the simulated ones after `sim.settle_s` seconds at rest (the rest pose with
//! the simulation off). The render hairs are interpolated from those guides on the GPU
//! (tessellation and interpolation, every hair, no culling) and read back: the vertices the
//! renderer draws. A `.hair` file gets no segments array (every strand has the same count), the
//! strand width as its default thickness and the hair's ambient colour (one pass through the
//! fibre, `exp(-2 sigma_a)`) as its default colour.

use std::path::PathBuf;
use std::sync::Arc;

use anyhow::{bail, Context as _};
use glam::Vec3;
use hair_geom::formats::cem_hair::CemHair;
use hair_geom::formats::tfx::{TfxGroom, TFX_MAX_VERTICES_PER_STRAND};
use hair_geom::gpu::{guide_position_buffer, run_geometry, GeomBuffers, GeomPasses};
use hair_geom::gpu_layout::RenderVertex;
use hair_geom::scene::SceneGeometry;
use hair_geom::GuideHairs;
use hair_sim::gpu::SimGpu;
use hair_sim::{HeadPose, StrandSet};
use vk_core::{Context, ContextOptions};

use hair_engine::scene::Scene;

/// File format of `nalu export`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ExportFormat {
    /// Cem Yuksel's `.hair`.
    Hair,
    /// AMD TressFX 4 `.tfx` (at most 64 vertices per strand).
    Tfx,
}

/// `nalu export` options.
#[derive(Debug, clap::Args)]
pub struct ExportArgs {
    /// File format.
    #[arg(long, value_enum, default_value_t = ExportFormat::Hair)]
    pub format: ExportFormat,
    /// Output file.
    #[arg(long)]
    pub out: PathBuf,
    /// Export the (settled) guides instead of the render hairs.
    #[arg(long)]
    pub guides: bool,
    /// Scene file (TOML); the project's default scene when omitted.
    #[arg(long)]
    pub scene: Option<PathBuf>,
}

/// The guides after `sim.settle_s` of simulation with the head still (the rest pose when the
/// simulation is off or the settle time is 0).
fn settled_guides(ctx: &Arc<Context>, scene: &Scene, geometry: &SceneGeometry) -> anyhow::Result<GuideHairs> {
    let rest = &geometry.guides;
    if !scene.sim.enabled || scene.sim.settle_s <= 0.0 {
        return Ok(rest.clone());
    }
    let positions: Vec<[f32; 3]> = rest.positions.iter().map(|p| p.to_array()).collect();
    let strands = StrandSet::from_positions_f32(&positions, rest.vertices_per_guide)
        .context("guide hairs for the simulation")?;
    // The renderer's parameters and colliders, so the exported guides are the ones it draws.
    let colliders = hair_engine::renderer::sim_colliders(scene, geometry)?;
    let params = hair_engine::renderer::sim_params_of(scene);
    let mut sim =
        SimGpu::new(ctx, &strands, &params, &colliders, HeadPose::IDENTITY).context("simulation")?;
    let mut left = scene.sim.settle_s;
    while left > 1e-9 {
        let dt = left.min(0.1);
        left -= dt;
        let mut result = Ok(());
        ctx.submit_and_wait(|cmd| {
            result = sim.record_frame(cmd, dt, HeadPose::IDENTITY).map(|_| ());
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
fn render_hair_points(
    ctx: &Arc<Context>,
    geometry: &SceneGeometry,
    guides: &GuideHairs,
) -> anyhow::Result<(Vec<Vec3>, usize)> {
    let passes = GeomPasses::new(ctx).context("geometry passes")?;
    let bufs = GeomBuffers::new(ctx, guides, &geometry.layout, geometry.params.points_per_segment)
        .context("geometry buffers")?;
    let positions = guide_position_buffer(ctx, guides)?;
    run_geometry(ctx, &passes, positions.raw(), &bufs).context("interpolating the render hairs")?;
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

/// Runs the export.
pub fn run(args: &ExportArgs) -> anyhow::Result<()> {
    let ext = match args.format {
        ExportFormat::Hair => "hair",
        ExportFormat::Tfx => "tfx",
    };
    crate::output::check_output_file("--out", &args.out, &[ext])?;
    let scene = match &args.scene {
        Some(path) => Scene::load(path)?,
        None => Scene::default(),
    };
    let geometry = scene.build_geometry()?;
    let ctx = Context::new(&ContextOptions::from_env()).context("creating the Vulkan context")?;
    let guides = settled_guides(&ctx, &scene, &geometry)?;
    let (what, (points, per_strand)) = if args.guides {
        let n = guides.vertices_per_guide;
        ("guides", (guides.positions.clone(), n))
    } else {
        ("render hairs", render_hair_points(&ctx, &geometry, &guides)?)
    };
    let strands = points.len() / per_strand.max(1);
    match args.format {
        ExportFormat::Hair => {
            let a = scene.material.absorption;
            let colour = Vec3::new(
                (-2.0 * a[0]).exp() as f32,
                (-2.0 * a[1]).exp() as f32,
                (-2.0 * a[2]).exp() as f32,
            );
            let info = format!("nalu-rs export: {what}, metres, Y up");
            CemHair::from_uniform_strands(points, per_strand, scene.material.strand_width_m, colour, &info)?
                .write(&args.out)?;
        }
        ExportFormat::Tfx => {
            if per_strand > TFX_MAX_VERTICES_PER_STRAND as usize {
                bail!(
                    "{per_strand} vertices per strand: TressFX holds at most {TFX_MAX_VERTICES_PER_STRAND} \
                     (export --guides, or use --format hair)"
                );
            }
            let as_guides = GuideHairs {
                vertices_per_guide: per_strand,
                root_normals: vec![Vec3::Y; strands],
                positions: points,
            };
            TfxGroom::from_guides(&as_guides).write(&args.out)?;
        }
    }
    println!(
        "wrote {}: {strands} {what} x {per_strand} points ({:?}) on {}",
        args.out.display(),
        args.format,
        ctx.info().name
    );
    Ok(())
}
