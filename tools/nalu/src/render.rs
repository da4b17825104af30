//! `nalu render`: headless, deterministic frames to PNG.

use crate::cli::RenderArgs;
use anyhow::Context as _;
use hair_engine::renderer::Renderer;
use hair_engine::scene::Scene;
use vk_core::{Context, ContextOptions};

/// Renders and writes the PNG.
pub fn run(args: &RenderArgs) -> anyhow::Result<()> {
    // Sizes and frame counts are range-checked by clap (cli.rs), before this runs.
    let out = crate::output::OutputFile::reserve("--out", &args.out, &["png"])?;
    let mut scene = Scene::load_or_default(args.scene.as_deref())?;
    if let Some(preset) = &args.motion {
        scene.motion.preset = preset
            .parse()
            .map_err(|e: String| anyhow::anyhow!("--motion: {e}"))?;
        scene.validate().context("--motion")?;
    }
    let ctx = Context::new(&ContextOptions::from_env()).context("creating the Vulkan context")?;
    let pixels = if args.triangle {
        vk_core::demo::render_triangle(&ctx, args.width, args.height)
            .context("rendering the test triangle")?
    } else {
        let dt = scene.motion.dt_s;
        let settle = scene.sim.settle_s;
        let mut renderer = crate::progress::with_spinner("building the scene", || {
            Renderer::new(&ctx, scene, args.width, args.height)
        })?;
        for view in &args.debug_views {
            renderer.set_debug_view(view, true)?;
        }
        if renderer.scene().sim.enabled {
            crate::progress::settle_with_bar(&mut renderer, settle)?;
        }
        let mut timings = Vec::new();
        let bar = crate::progress::terminal_bar(u64::from(args.frames), "frames", "frames");
        for _ in 0..args.frames {
            timings = renderer.frame(dt)?;
            bar.inc(1);
        }
        bar.finish_and_clear();
        print_timings(&timings);
        renderer.read_pixels()?
    };
    let image =
        image::RgbaImage::from_raw(args.width, args.height, pixels).context("readback has the wrong size")?;
    let written = out.path().to_path_buf();
    out.write(|partial| Ok(image.save_with_format(partial, image::ImageFormat::Png)?))?;
    println!(
        "wrote {} ({}x{}) on {}",
        written.display(),
        args.width,
        args.height,
        ctx.info().name
    );
    Ok(())
}

/// Prints one line per pass and the total.
pub fn print_timings(timings: &[vk_core::profiler::PassTiming]) {
    let mut total = 0.0;
    for t in timings {
        println!("  {:<16} {:>9.3} ms", t.name, t.ms);
        total += t.ms;
    }
    println!("  {:<16} {:>9.3} ms", "total", total);
}
