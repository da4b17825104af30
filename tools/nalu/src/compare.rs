//! `nalu compare`: a test image against a reference through [`hair_engine::image_compare`]
//! (the metric's one home), over a mask's pixels (the hair) or every pixel.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context as _};
use hair_engine::image_compare::{compare, LinearImage};
use hair_render::fragment_list::linear;

/// `nalu compare` options.
#[derive(Debug, clap::Args)]
pub struct CompareArgs {
    /// The reference image (.png: 8-bit sRGB; .exr: linear RGB).
    pub reference: PathBuf,
    /// The image measured against it (same size and kinds as the reference).
    pub test: PathBuf,
    /// Compare only where this image (same size) is not black, e.g. a hair mask; every pixel
    /// when omitted.
    #[arg(long)]
    pub mask: Option<PathBuf>,
    /// Write the FLIP error map here as a magma heat-map PNG.
    #[arg(long)]
    pub heatmap: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Reads `path` as linear RGB (PNG decoded from sRGB, EXR as stored).
fn load_linear(path: &Path) -> anyhow::Result<LinearImage> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let img = image::open(path).with_context(|| format!("reading image {}", path.display()))?;
    let (width, height) = (img.width(), img.height());
    let pixels = match ext.as_deref() {
        Some("png") => img
            .into_rgb8()
            .pixels()
            .map(|p| p.0.map(|v| linear(v) as f32))
            .collect(),
        Some("exr") => img.into_rgb32f().pixels().map(|p| p.0).collect(),
        _ => bail!("{}: not a .png or .exr image", path.display()),
    };
    Ok(LinearImage {
        width,
        height,
        pixels,
    })
}

/// Runs the comparison and prints it.
pub fn run(args: &CompareArgs) -> anyhow::Result<()> {
    let heatmap_out = args
        .heatmap
        .as_deref()
        .map(|h| crate::output::OutputFile::reserve("--heatmap", h, &["png"]))
        .transpose()?;
    let reference = load_linear(&args.reference)?;
    let test = load_linear(&args.test)?;
    let mask = match &args.mask {
        None => None,
        Some(m) => {
            let img = image::open(m).with_context(|| format!("reading mask {}", m.display()))?;
            Some(
                img.into_rgb8()
                    .pixels()
                    .map(|p| p.0.iter().any(|&v| v > 0))
                    .collect::<Vec<bool>>(),
            )
        }
    };
    let c = compare(&reference, &test, mask.as_deref()).with_context(|| {
        format!(
            "comparing {} with the reference {}",
            args.test.display(),
            args.reference.display()
        )
    })?;
    if let Some(out) = heatmap_out {
        let map = image::RgbImage::from_raw(reference.width, reference.height, c.heatmap_rgb8.clone())
            .context("the heat-map has the images' size")?;
        out.write(|partial| Ok(map.save_with_format(partial, image::ImageFormat::Png)?))?;
    }
    if args.json {
        let v = serde_json::json!({
            "pixels": c.pixels,
            "luminance_rel_mean": c.luminance_rel_mean,
            "luminance_rel_p99": c.luminance_rel_p99,
            "rgb_linear_mean": c.rgb_linear_mean,
            "rgb_srgb_levels_mean": c.rgb_srgb_levels_mean,
            "flip_mean": c.flip_mean,
        });
        println!("{v}");
    } else {
        println!("| measure ({} pixels) | value |", c.pixels);
        println!("|---|---|");
        println!("| relative luminance error, mean | {:.4} |", c.luminance_rel_mean);
        println!("| relative luminance error, p99 | {:.4} |", c.luminance_rel_p99);
        println!("| RGB error, linear, mean | {:.5} |", c.rgb_linear_mean);
        println!("| RGB error, sRGB levels, mean | {:.3} |", c.rgb_srgb_levels_mean);
        println!("| FLIP, mean | {:.4} |", c.flip_mean);
    }
    Ok(())
}
