//! Prints the timings of [`hair_geom::scene::bench_default_geometry`] and, when a Vulkan device
//! is available, of [`hair_geom::bench::gpu_geometry_timings`] on the default scene.

use hair_geom::scene::{default_assets_dir, default_scene_geometry, SceneParams};

fn main() -> Result<(), hair_geom::GeomError> {
    for (name, ms) in hair_geom::scene::bench_default_geometry()? {
        println!("{name}: {ms:.2} ms");
    }
    let ctx = match vk_core::Context::new(&vk_core::ContextOptions::from_env()) {
        Ok(ctx) => ctx,
        Err(e) => {
            println!("no GPU timings: {e}");
            return Ok(());
        }
    };
    println!("device: {}", ctx.info().name);
    let scene = default_scene_geometry(&default_assets_dir(), &SceneParams::default())?;
    for (name, ms) in hair_geom::bench::gpu_geometry_timings(&ctx, &scene, 20)? {
        println!("{name}: {ms:.3} ms");
    }
    Ok(())
}
