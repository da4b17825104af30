//! `nalu trace`: the path-traced ground truth of a scene (hair_trace), on every core, with a
//! progress bar: linear radiance as EXR or PFM, and optionally the hair mask and a preview PNG
//! through the engine's film curve.

use std::path::PathBuf;
use std::time::Instant;

use crate::output::OutputFile;
use anyhow::Context as _;
use hair_engine::scene::Scene;
use hair_trace::{TraceImage, TraceSettings, Tracer, Transport};
use nalu_lab::trace_scene::{srgb8_through_film, trace_inputs};
use vk_core::{Context, ContextOptions};

use crate::cli::MAX_IMAGE_SIDE;

/// `nalu trace` options.
#[derive(Debug, clap::Args)]
pub struct TraceArgs {
    /// Scene file (TOML); the project's default head when omitted.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Output: linear radiance, `.exr` or `.pfm`.
    #[arg(long, default_value = "reference.exr")]
    pub out: PathBuf,
    /// Camera paths per pixel.
    #[arg(long, default_value_t = 64, value_parser = clap::value_parser!(u32).range(1..=65_536))]
    pub spp: u32,
    /// Image width in pixels.
    #[arg(long, default_value_t = 320, value_parser = clap::value_parser!(u32).range(1..=MAX_IMAGE_SIDE))]
    pub width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 240, value_parser = clap::value_parser!(u32).range(1..=MAX_IMAGE_SIDE))]
    pub height: u32,
    /// Random seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Only the key light scattered once at the first surface (exact shadows): the engine's
    /// single-scattering term without its approximations.
    #[arg(long)]
    pub single_scattering: bool,
    /// Also write the hair mask (share of each pixel's paths that first hit a fibre) as PNG.
    #[arg(long)]
    pub mask: Option<PathBuf>,
    /// Also write the image through the engine's film curve as an sRGB PNG.
    #[arg(long)]
    pub preview: Option<PathBuf>,
}

/// Traces and writes the images.
pub fn run(args: &TraceArgs) -> anyhow::Result<()> {
    let out = OutputFile::reserve("--out", &args.out, &["exr", "pfm"])?;
    let reserve_png = |flag: &str, path: &Option<std::path::PathBuf>| {
        path.as_deref()
            .map(|p| OutputFile::reserve(flag, p, &["png"]))
            .transpose()
    };
    let mask_out = reserve_png("--mask", &args.mask)?;
    let preview_out = reserve_png("--preview", &args.preview)?;
    let scene = Scene::load_or_default(args.scene.as_deref())?;
    let ctx = Context::new(&ContextOptions::from_env()).context("creating the Vulkan context")?;
    let inputs = crate::progress::with_spinner("building the scene", || {
        trace_inputs(&ctx, &scene, args.width, args.height)
    })?;
    let settings = TraceSettings {
        samples_per_pixel: args.spp,
        transport: if args.single_scattering {
            Transport::SingleScattering
        } else {
            Transport::Full
        },
        seed: args.seed,
    };
    let image = trace(&inputs, &settings)?;
    out.write(|partial| Ok(image.write(partial)?))?;
    if let Some(mask) = mask_out {
        mask.write(|partial| Ok(image.write_hair_mask(partial)?))?;
    }
    if let Some(preview) = preview_out {
        preview.write(|partial| write_preview(&image, f64::from(scene.light.exposure), partial))?;
    }
    println!(
        "wrote {} ({}x{}, {} paths per pixel)",
        args.out.display(),
        args.width,
        args.height,
        args.spp
    );
    Ok(())
}

/// Builds the hierarchy and traces with a progress bar over rows; prints the times.
pub fn trace(
    inputs: &nalu_lab::trace_scene::TraceInputs,
    settings: &TraceSettings,
) -> anyhow::Result<TraceImage> {
    let start = Instant::now();
    let tracer = Tracer::new(&inputs.scene).context("the traced scene")?;
    let built = start.elapsed().as_secs_f64();
    let bar = crate::progress::terminal_bar(u64::from(inputs.camera.height), "tracing", "rows");
    let image = tracer
        .render(&inputs.camera, settings, &|done, _| bar.set_position(done as u64))
        .context("tracing")?;
    bar.finish_and_clear();
    let hair_pixels = image.hair_coverage.iter().filter(|&&c| c > 0.5).count();
    println!(
        "traced {} primitives ({} hairs) in {:.1} s after a {:.1} s hierarchy build on {} threads; {hair_pixels} hair pixels",
        tracer.accel().primitive_count(),
        inputs.scene.hair_count(),
        start.elapsed().as_secs_f64() - built,
        built,
        rayon::current_num_threads(),
    );
    Ok(image)
}

/// The radiance through the engine's film curve `1 - exp(-x * exposure)`, sRGB-encoded.
pub fn write_preview(image: &TraceImage, exposure: f64, path: &std::path::Path) -> anyhow::Result<()> {
    let bytes = srgb8_through_film(&image.radiance, exposure);
    image::RgbImage::from_raw(image.width, image.height, bytes)
        .context("preview size")?
        .save(path)
        .with_context(|| format!("writing {}", path.display()))
}
