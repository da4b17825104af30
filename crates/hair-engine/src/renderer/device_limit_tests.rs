//! Every render path and K the scene check accepts, drawn on a real device (lavapipe in CI)
//! under validation at 1280x720 and at the largest 16:9 size the check allows (issue 32: the
//! resolve path bound a 236 MB fragment pool through a 128 MiB range at 1280x720 with every
//! other key at its default). What the check refuses, the renderer refuses too, naming the key.

use super::*;
use crate::scene::{DeviceLimits, GroomCounts, RasterKey, RenderPath};
use hair_render::kbuffer::MAX_K;
use hair_render::resolve::MAX_RESOLVE_K;

const DT: f64 = 1.0 / 60.0;

/// A still scene with small maps (the frame's cost on lavapipe is the main pass here).
fn base_scene() -> Scene {
    let mut s = Scene::default();
    s.sim.enabled = false;
    s.shadows.map_size = 128;
    s
}

/// Every (path, raster) the scene accepts, with the largest K each takes.
fn paths() -> Vec<(RenderPath, RasterKey, u32)> {
    let mut v = Vec::new();
    for &path in RenderPath::ALL {
        for &raster in RasterKey::ALL {
            let kbuffer = matches!(path, RenderPath::KBuffer | RenderPath::Auto);
            if raster != RasterKey::Hardware && !kbuffer {
                continue;
            }
            let k_max = if kbuffer { MAX_K } else { MAX_RESOLVE_K };
            v.push((path, raster, k_max));
        }
    }
    v
}

fn with(path: RenderPath, raster: RasterKey, k: u32, fpp: u32) -> Scene {
    let mut s = base_scene();
    s.render.path = path;
    s.render.raster = raster;
    s.render.resolve_k = k;
    s.render.fragments_per_pixel = fpp;
    s
}

fn lit(pixels: &[u8]) -> usize {
    pixels
        .chunks_exact(4)
        .filter(|p| p[0].max(p[1]).max(p[2]) > 60)
        .count()
}

#[test]
fn every_accepted_path_and_k_renders_at_1280x720_and_refusals_name_the_key() {
    let ctx = nalu_tests::gpu();
    {
        let limits = DeviceLimits::of(ctx.info());
        let size = (1280, 720);
        let mut r = Renderer::new(&ctx, base_scene(), size.0, size.1).unwrap();
        let (mut drawn, mut refused) = (0, 0);
        for (path, raster, k_max) in paths() {
            // The resolve path's pool: the default 16 per pixel, and the most that fits.
            let fits = (limits.max_storage_buffer_range / (1280 * 720 * 16)) as u32;
            let pools: &[u32] = if path == RenderPath::Resolve {
                &[16, fits]
            } else {
                &[16]
            };
            for &fpp in pools {
                // K sorts fragments on the resolve and k-buffer paths only.
                let ks: Vec<u32> = if matches!(path, RenderPath::Forward | RenderPath::VertexUnsorted) {
                    vec![1, k_max]
                } else {
                    (1..=k_max).collect()
                };
                for k in ks {
                    let scene = with(path, raster, k, fpp);
                    scene.validate().unwrap();
                    match scene.check_device_limits(size, None, &limits) {
                        Ok(()) => {
                            r.apply_scene(scene).unwrap();
                            r.frame(DT).unwrap();
                            let n = lit(&r.read_pixels().unwrap());
                            assert!(n > 1000, "{path} {raster} K={k} fpp={fpp}: {n} lit pixels");
                            drawn += 1;
                        }
                        Err(e) => {
                            let e = format!("{e:#}");
                            assert!(
                                e.contains("render.") && e.contains("or less"),
                                "{path} {raster} K={k} fpp={fpp}: {e}"
                            );
                            // The renderer refuses it the same way and keeps its state.
                            let e2 = format!("{:#}", r.apply_scene(scene).unwrap_err());
                            assert!(e2.contains(&e), "{e2}");
                            refused += 1;
                        }
                    }
                }
            }
        }
        println!(
            "1280x720 on {}: {drawn} configurations drawn, {refused} refused",
            limits.name
        );
        assert!(drawn > 60, "{drawn}");
        // The default pool at 1280x720 is over lavapipe's 128 MiB (the case).
        if limits.max_storage_buffer_range < 1280 * 720 * 16 * 16 {
            assert!(refused >= MAX_RESOLVE_K as usize, "{refused}");
        }
    }
    drop(ctx);
}

/// The largest 16:9 size (height multiple of 9) the check accepts for `scene` and its groom.
fn largest_accepted(scene: &Scene, groom: &GroomCounts, limits: &DeviceLimits) -> (u32, u32) {
    let accepted = |h: u32| {
        scene
            .check_device_limits((h * 16 / 9, h), Some(groom), limits)
            .is_ok()
    };
    let (mut lo, mut hi) = (9, limits.max_image_dimension_2d / 16 * 9);
    assert!(accepted(lo), "{:?}", scene.render);
    if accepted(hi) {
        return (hi * 16 / 9, hi);
    }
    while hi - lo > 9 {
        let mid = (lo + hi) / 2 / 9 * 9;
        if accepted(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (lo * 16 / 9, lo)
}

#[test]
fn every_path_renders_at_the_largest_size_the_check_accepts() {
    let ctx = nalu_tests::gpu();
    {
        let limits = DeviceLimits::of(ctx.info());
        let groom = GroomCounts::of(&base_scene().build_geometry().unwrap());
        for (path, raster, _) in paths() {
            if path == RenderPath::Auto && raster != RasterKey::Hardware {
                continue; // "auto" draws forward at this size whatever the raster says
            }
            // Each path at its default K; the resolve path at one fragment per pixel, where
            // its pool allows the largest view.
            let fpp = if path == RenderPath::Resolve { 1 } else { 16 };
            let scene = with(path, raster, 4, fpp);
            let (w, h) = largest_accepted(&scene, &groom, &limits);
            let started = std::time::Instant::now();
            let mut r = Renderer::new(&ctx, scene.clone(), w, h).unwrap();
            r.frame(DT).unwrap();
            println!(
                "{path} {raster}: largest {w}x{h} ({} path), one frame in {:.1} s",
                r.render_path(),
                started.elapsed().as_secs_f64()
            );
            // One step past it is refused before any GPU resource, naming what to change.
            let past = scene.check_device_limits((w + 16, h + 9), Some(&groom), &limits);
            if h < limits.max_image_dimension_2d / 16 * 9 {
                let e = format!("{:#}", past.unwrap_err());
                assert!(e.contains("or less") || e.contains("at most"), "{path}: {e}");
            }
        }
    }
    drop(ctx);
}
