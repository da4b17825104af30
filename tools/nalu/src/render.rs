//! `nalu render`: one headless frame to PNG.

use crate::cli::RenderArgs;
use anyhow::{bail, Context as _};
use vk_core::{Context, ContextOptions};

/// Renders and writes the PNG.
pub fn run(args: &RenderArgs) -> anyhow::Result<()> {
    if args.width == 0 || args.height == 0 || args.width > 16384 || args.height > 16384 {
        bail!(
            "--width/--height must be within 1..=16384 (got {}x{})",
            args.width,
            args.height
        );
    }
    let ctx = Context::new(&ContextOptions::from_env()).context("creating the Vulkan context")?;
    let pixels =
        vk_core::demo::render_triangle(&ctx, args.width, args.height).context("rendering the frame")?;
    let image =
        image::RgbaImage::from_raw(args.width, args.height, pixels).context("readback has the wrong size")?;
    image
        .save(&args.out)
        .with_context(|| format!("writing {}", args.out.display()))?;
    println!(
        "wrote {} ({}x{}) on {}",
        args.out.display(),
        args.width,
        args.height,
        ctx.info().name
    );
    Ok(())
}
