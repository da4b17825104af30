//! `nalu bench light`: the real-time frame's light transport against the path-traced ground
//! truth (`hair_trace`, through [`crate::trace_scene`]) of the same scene, per lighting
//! variant of the frame: single scattering only (`material.multiple_scattering = 0`), the
//! stand-in (the diffuse lobe through sqrt(tau), at the scene's strength or 0.3) and dual
//! scattering (`material.dual_scattering`).
//!
//! Measured over hair pixels (the reference's paths first hit a fibre in more than half of the
//! pixel), in radiance (the frame's 8-bit sRGB output decoded and passed back through the
//! inverse of its film curve; the reference is mean radiance):
//! - per-pixel relative luminance error, mean and 99th percentile (`image_compare`);
//! - the same over 4 x 4 pixel blocks (mean radiance of the block), which measures the shading
//!   without the strand-level aliasing both images have;
//! - the luminance ratio `sum Y_frame / sum Y_reference`: too dark below 1;
//! - FLIP on both through the film curve (what a person sees).
//!
//! The reference's own noise is measured the same way: a second trace with another seed
//! against the first. And whether the two renderers see the same scene: the frame's single
//! scattering of the key light alone (ambient off) against the tracer's single-scattering mode
//! (what is left there is the opacity maps against exact shadows, the tables against the
//! exact function, and the coverage of thin strands).

use std::sync::Arc;
use std::time::Instant;

use anyhow::Context as _;
use hair_render::fragment_list::linear;
use hair_trace::{TraceCamera, TraceImage, TraceSettings, Tracer, Transport};
use vk_core::Context;

use crate::image_compare::{compare, ImageComparison, LinearImage};
use crate::trace_scene::{film, radiance_of_display, srgb8_through_film, trace_inputs};
use hair_engine::renderer::Renderer;
use hair_engine::scene::{MotionPreset, Scene};

/// Side of the pixel blocks of the block error.
pub const BLOCK_PX: u32 = 4;

/// Stand-in strength used when a scene has it off.
pub const STAND_IN_STRENGTH: f32 = 0.3;

/// One image measured against the reference.
#[derive(Debug, Clone, PartialEq)]
pub struct LightRow {
    /// Scene name.
    pub scene: String,
    /// `single scattering`, `stand-in 0.30`, `dual scattering`, or `reference, 2nd seed` (the
    /// noise floor).
    pub variant: String,
    /// Per-pixel relative luminance error over hair pixels (radiance), mean.
    pub luminance_rel_mean: f64,
    /// Its 99th percentile.
    pub luminance_rel_p99: f64,
    /// Relative luminance error of [`BLOCK_PX`]-square blocks, mean over hair blocks.
    pub block_rel_mean: f64,
    /// Sum of the image's luminance over hair pixels / the reference's.
    pub luminance_ratio: f64,
    /// Mean FLIP over hair pixels, both through the film curve.
    pub flip_mean: f64,
    /// GPU ms of the frame (all passes), or the trace's wall seconds x 1000 for the reference.
    pub frame_ms: f64,
}

/// What [`light_bench`] measured for one scene, and the images for its side-by-side picture.
#[derive(Debug, Clone)]
pub struct LightScene {
    /// Scene name.
    pub name: String,
    /// One row per variant, the noise floor first.
    pub rows: Vec<LightRow>,
    /// Hair pixels compared.
    pub hair_pixels: usize,
    /// Trace wall time, seconds.
    pub trace_s: f64,
    /// Panels for the picture, RGB8 sRGB each `width` x `height`: reference (film), single
    /// scattering, stand-in, dual scattering, FLIP heat-map of the scene's own frame.
    pub panels: Vec<Vec<u8>>,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
}

fn display_of(radiance: &[[f32; 3]], exposure: f64) -> Vec<[f32; 3]> {
    radiance
        .iter()
        .map(|c| c.map(|v| film(f64::from(v), exposure) as f32))
        .collect()
}

/// The hair pixels: those where more than half of the reference's paths first hit a fibre.
pub(crate) fn hair_mask(reference: &TraceImage) -> Vec<bool> {
    reference.hair_coverage.iter().map(|&c| c > 0.5).collect()
}

fn blocks(
    radiance: &[[f32; 3]],
    cover: &[f32],
    w: u32,
    h: u32,
    block_px: u32,
) -> (Vec<[f32; 3]>, Vec<bool>, u32, u32) {
    let (bw, bh) = (w / block_px, h / block_px);
    let mut out = vec![[0.0f32; 3]; (bw * bh) as usize];
    let mut mask = vec![false; (bw * bh) as usize];
    for by in 0..bh {
        for bx in 0..bw {
            let (mut sum, mut c) = ([0.0f32; 3], 0.0f32);
            for y in by * block_px..(by + 1) * block_px {
                for x in bx * block_px..(bx + 1) * block_px {
                    let i = (y * w + x) as usize;
                    for k in 0..3 {
                        sum[k] += radiance[i][k];
                    }
                    c += cover[i];
                }
            }
            let n = (block_px * block_px) as f32;
            out[(by * bw + bx) as usize] = sum.map(|s| s / n);
            mask[(by * bw + bx) as usize] = c / n > 0.5;
        }
    }
    (out, mask, bw, bh)
}

fn luminance_sum(pixels: &[[f32; 3]], mask: &[bool]) -> f64 {
    pixels
        .iter()
        .zip(mask)
        .filter(|(_, &m)| m)
        .map(|(p, _)| crate::image_compare::luminance(*p))
        .sum()
}

/// Measures `test` (radiance) against the reference, blocks of [`BLOCK_PX`].
fn measure(
    scene: &str,
    variant: String,
    reference: &TraceImage,
    test: &[[f32; 3]],
    exposure: f64,
    frame_ms: f64,
) -> anyhow::Result<(LightRow, ImageComparison)> {
    measure_blocks(scene, variant, reference, test, exposure, frame_ms, BLOCK_PX)
}

/// [`measure`] with the block error over `block_px`-square blocks.
pub(crate) fn measure_blocks(
    scene: &str,
    variant: String,
    reference: &TraceImage,
    test: &[[f32; 3]],
    exposure: f64,
    frame_ms: f64,
    block_px: u32,
) -> anyhow::Result<(LightRow, ImageComparison)> {
    let (w, h) = (reference.width, reference.height);
    let mask = hair_mask(reference);
    let lin = |pixels: Vec<[f32; 3]>| LinearImage {
        width: w,
        height: h,
        pixels,
    };
    let per_pixel = compare(&lin(reference.radiance.clone()), &lin(test.to_vec()), Some(&mask))
        .context("per-pixel comparison")?;
    let seen = compare(
        &lin(display_of(&reference.radiance, exposure)),
        &lin(display_of(test, exposure)),
        Some(&mask),
    )
    .context("comparison through the film")?;
    let (rb, bmask, bw, bh) = blocks(&reference.radiance, &reference.hair_coverage, w, h, block_px);
    let (tb, _, _, _) = blocks(test, &reference.hair_coverage, w, h, block_px);
    let block = compare(
        &LinearImage {
            width: bw,
            height: bh,
            pixels: rb,
        },
        &LinearImage {
            width: bw,
            height: bh,
            pixels: tb,
        },
        Some(&bmask),
    )
    .context("block comparison")?;
    let ratio = luminance_sum(test, &mask) / luminance_sum(&reference.radiance, &mask).max(1e-12);
    Ok((
        LightRow {
            scene: scene.to_string(),
            variant,
            luminance_rel_mean: per_pixel.luminance_rel_mean,
            luminance_rel_p99: per_pixel.luminance_rel_p99,
            block_rel_mean: block.luminance_rel_mean,
            luminance_ratio: ratio,
            flip_mean: seen.flip_mean,
            frame_ms,
        },
        seen,
    ))
}

/// The frame of `scene` at `width` x `height` after settling, as radiance, and its GPU ms.
pub(crate) fn frame_radiance(
    ctx: &Arc<Context>,
    scene: &Scene,
    width: u32,
    height: u32,
) -> anyhow::Result<(Vec<[f32; 3]>, Vec<u8>, f64)> {
    let exposure = f64::from(scene.light.exposure);
    let mut renderer = Renderer::new(ctx, scene.clone(), width, height)?;
    if renderer.scene().sim.enabled {
        renderer.settle(renderer.scene().sim.settle_s)?;
    }
    // dt = 0: the hair stays where settling left it, which is what the reference traces.
    let timings = renderer.frame(0.0)?;
    let ms = timings.iter().map(|t| t.ms).sum();
    let rgba = renderer.read_pixels()?;
    let radiance = rgba
        .chunks_exact(4)
        .map(|p| [0, 1, 2].map(|c| radiance_of_display(linear(p[c]), exposure) as f32))
        .collect();
    let srgb = rgba.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
    Ok((radiance, srgb, ms))
}

/// The reference (seed 1, with its wall seconds) and a second trace of it (seed 2) whose
/// difference from it is the reference's own noise.
pub(crate) fn trace_twice(
    tracer: &Tracer<'_>,
    camera: &TraceCamera,
    settings: &dyn Fn(u64) -> TraceSettings,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> anyhow::Result<(TraceImage, TraceImage, f64)> {
    let start = Instant::now();
    let reference = tracer.render(camera, &settings(1), progress)?;
    let trace_s = start.elapsed().as_secs_f64();
    let second = tracer.render(camera, &settings(2), progress)?;
    Ok((reference, second, trace_s))
}

/// Builds the tracer's copy of `scene` (`name` in the error) at `width` x `height` and traces it
/// twice with `transport` ([`trace_twice`]): the reference, its second seed and the first
/// trace's wall seconds.
pub(crate) fn trace_scene_twice(
    ctx: &Arc<Context>,
    name: &str,
    scene: &Scene,
    (width, height): (u32, u32),
    samples_per_pixel: u32,
    transport: Transport,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> anyhow::Result<(TraceImage, TraceImage, f64)> {
    let inputs =
        trace_inputs(ctx, scene, width, height).with_context(|| format!("scene {name} for the tracer"))?;
    let tracer = Tracer::new(&inputs.scene).context("the traced scene")?;
    let settings = |seed| TraceSettings {
        samples_per_pixel,
        transport,
        seed,
    };
    trace_twice(&tracer, &inputs.camera, &settings, progress)
}

/// Traces `scene` and measures the frame's variants against it; `progress(rows, rows)` per
/// traced row.
pub fn light_bench(
    ctx: &Arc<Context>,
    name: &str,
    scene: &Scene,
    width: u32,
    height: u32,
    samples_per_pixel: u32,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> anyhow::Result<LightScene> {
    let mut scene = scene.clone();
    scene.motion.preset = MotionPreset::None;
    let exposure = f64::from(scene.light.exposure);
    let inputs =
        trace_inputs(ctx, &scene, width, height).with_context(|| format!("scene {name} for the tracer"))?;
    let tracer = Tracer::new(&inputs.scene).context("the traced scene")?;
    let settings = |seed| TraceSettings {
        samples_per_pixel,
        transport: Transport::Full,
        seed,
    };
    let (reference, second, trace_s) = trace_twice(&tracer, &inputs.camera, &settings, progress)?;
    let mut rows = Vec::new();
    let (noise, _) = measure(
        name,
        "reference, 2nd seed".into(),
        &reference,
        &second.radiance,
        exposure,
        trace_s * 1e3,
    )?;
    rows.push(noise);
    // The two renderers agree on the scene? Single scattering of the key light alone on both
    // sides (the frame without its ambient term; the trace with exact opaque-fibre shadows).
    let traced_single = tracer.render(
        &inputs.camera,
        &TraceSettings {
            transport: Transport::SingleScattering,
            ..settings(3)
        },
        progress,
    )?;
    let key_only = crate::shadow_image_bench::key_light_only(&scene);
    let (radiance, _, ms) = frame_radiance(ctx, &key_only, width, height)?;
    let (check, _) = measure(
        name,
        "single, key light only, vs traced single".into(),
        &traced_single,
        &radiance,
        exposure,
        ms,
    )?;
    rows.push(check);

    let mut single = scene.clone();
    single.material.multiple_scattering = 0.0;
    single.material.dual_scattering = false;
    let mut stand_in = scene.clone();
    stand_in.material.dual_scattering = false;
    if stand_in.material.multiple_scattering <= 0.0 {
        stand_in.material.multiple_scattering = STAND_IN_STRENGTH;
    }
    let mut dual = scene.clone();
    dual.material.dual_scattering = true;
    let reference_panel = srgb8_through_film(&reference.radiance, exposure);
    let mut images = Vec::new();
    for (variant, s) in [
        ("single scattering".to_string(), &single),
        (
            format!("stand-in {:.2}", stand_in.material.multiple_scattering),
            &stand_in,
        ),
        ("dual scattering".to_string(), &dual),
    ] {
        let (radiance, srgb, ms) = frame_radiance(ctx, s, width, height)?;
        let (row, seen) = measure(name, variant, &reference, &radiance, exposure, ms)?;
        rows.push(row);
        images.push((srgb, seen.heatmap_rgb8));
    }
    // Reference | single scattering | stand-in | dual scattering | heat-map of the scene's own
    // look (dual, stand-in or single, as its file says).
    let own = if scene.material.dual_scattering {
        2
    } else {
        usize::from(scene.material.multiple_scattering > 0.0)
    };
    let heatmap = images[own].1.clone();
    let mut panels = vec![reference_panel];
    panels.extend(images.into_iter().map(|(srgb, _)| srgb));
    panels.push(heatmap);
    Ok(LightScene {
        name: name.to_string(),
        rows,
        hair_pixels: hair_mask(&reference).iter().filter(|&&h| h).count(),
        trace_s,
        panels,
        width,
        height,
    })
}
