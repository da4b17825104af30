//! `nalu compare`: a test image against a reference through [`nalu_lab::image_compare`]
//! (the metric's one home), over a mask's pixels (the hair) or every pixel.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context as _};
use nalu_lab::image_compare::{compare_with, LinearImage, PixelSource, Srgb8Image};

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

/// An input as stored: a PNG's 8-bit sRGB levels (3 bytes a pixel), an EXR's linear floats.
enum Loaded {
    Png(Box<Srgb8Image>),
    Exr(LinearImage),
}

impl Loaded {
    fn source(&self) -> &dyn PixelSource {
        match self {
            Self::Png(i) => i.as_ref(),
            Self::Exr(i) => i,
        }
    }
}

/// Reads `path` as the metric reads it: PNG as its sRGB levels, EXR as linear RGB; the decoded
/// image is converted in place of a copy where the format allows.
fn load(path: &Path) -> anyhow::Result<Loaded> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if !matches!(ext.as_deref(), Some("png" | "exr")) {
        bail!("{}: not a .png or .exr image", path.display());
    }
    let img = image::open(path).with_context(|| format!("reading image {}", path.display()))?;
    let (width, height) = (img.width(), img.height());
    Ok(match ext.as_deref() {
        Some("png") => Loaded::Png(Box::new(
            Srgb8Image::new(width, height, img.into_rgb8().into_raw()).context("decoded image size")?,
        )),
        _ => {
            let rgb = img.into_rgb32f().into_raw();
            let pixels = rgb.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
            Loaded::Exr(LinearImage {
                width,
                height,
                pixels,
            })
        }
    })
}

/// Runs the comparison and prints it.
pub fn run(args: &CompareArgs) -> anyhow::Result<()> {
    let heatmap_out = args
        .heatmap
        .as_deref()
        .map(|h| crate::output::OutputFile::reserve("--heatmap", h, &["png"]))
        .transpose()?;
    let reference = load(&args.reference)?;
    let test = load(&args.test)?;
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
    let c = compare_with(
        reference.source(),
        test.source(),
        mask.as_deref(),
        heatmap_out.is_some(),
    )
    .with_context(|| {
        format!(
            "comparing {} with the reference {}",
            args.test.display(),
            args.reference.display()
        )
    })?;
    if let Some(out) = heatmap_out {
        let (w, h) = reference.source().size();
        let map =
            image::RgbImage::from_raw(w, h, c.heatmap_rgb8).context("the heat-map has the images' size")?;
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
