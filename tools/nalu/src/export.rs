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

use anyhow::{bail, Context as _};
use glam::Vec3;
use hair_geom::formats::cem_hair::CemHair;
use hair_geom::formats::tfx::{TfxGroom, TFX_MAX_VERTICES_PER_STRAND};
use hair_geom::GuideHairs;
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

/// Runs the export.
pub fn run(args: &ExportArgs) -> anyhow::Result<()> {
    let ext = match args.format {
        ExportFormat::Hair => "hair",
        ExportFormat::Tfx => "tfx",
    };
    let out = crate::output::OutputFile::reserve("--out", &args.out, &[ext])?;
    let scene = Scene::load_or_default(args.scene.as_deref())?;
    let geometry = crate::progress::with_spinner("building the scene", || scene.build_geometry())?;
    let ctx = Context::new(&ContextOptions::from_env()).context("creating the Vulkan context")?;
    let guides = nalu_lab::settled_hair::settled_guides(&ctx, &scene, &geometry)?;
    let (what, (points, per_strand)) = if args.guides {
        let n = guides.vertices_per_guide;
        ("guides", (guides.positions.clone(), n))
    } else {
        (
            "render hairs",
            nalu_lab::settled_hair::render_hair_points(&ctx, &geometry, &guides)?,
        )
    };
    let strands = points.len() / per_strand.max(1);
    match args.format {
        ExportFormat::Hair => {
            let colour = hair_engine::renderer::hair_ambient_colour(&scene.material.absorption);
            let info = format!("nalu-rs export: {what}, metres, Y up");
            let file = CemHair::from_uniform_strands(
                points,
                per_strand,
                scene.material.strand_width_m,
                colour,
                &info,
            )?;
            out.write(|partial| Ok(file.write(partial)?))?;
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
            let mut tfx = TfxGroom::from_guides(&as_guides);
            if args.guides {
                // The guides keep the groom's pins (a TressFX file's inverse masses) and UVs.
                tfx.inverse_mass = geometry.guide_inverse_masses.clone();
                tfx.strand_uv = geometry.guide_strand_uvs.clone();
            }
            out.write(|partial| Ok(tfx.write(partial)?))?;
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
