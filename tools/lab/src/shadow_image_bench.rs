//! `nalu bench shadows`, the picture: the key light's frame (single scattering, no ambient, no
//! multiple scattering) under each shadow structure against the tracer's single-scattering mode,
//! whose shadows are exact (rays toward the light through the fibres as cylinders). What is left
//! between the two besides the shadow is the same for every structure (the tables against the
//! exact function, the coverage of thin strands), so the structures compare by their rows.
//!
//! Measured over the reference's hair pixels in radiance, as [`crate::light_bench`] does: the
//! per-pixel relative luminance error, the relative luminance error of [`SHADOW_BLOCK_PX`]-square
//! blocks (the shading without the strand-level aliasing both images have), the luminance ratio
//! and FLIP through the film curve.

use std::sync::Arc;

use hair_trace::Transport;
use vk_core::Context;

use crate::light_bench::{frame_radiance, hair_mask, measure_blocks, trace_scene_twice, LightRow};
use crate::trace_scene::srgb8_through_film;
use hair_engine::scene::{MotionPreset, Scene};

/// Side of the pixel blocks of the block error.
pub const SHADOW_BLOCK_PX: u32 = 8;

/// What [`shadow_image_bench`] measured for one scene.
#[derive(Debug, Clone)]
pub struct ShadowImageScene {
    /// One row per variant, the reference's own noise (a second seed) first.
    pub rows: Vec<LightRow>,
    /// Hair pixels compared.
    pub hair_pixels: usize,
    /// Panels, RGB8 sRGB `width` x `height` each: the traced reference, then each variant's
    /// frame, then each variant's FLIP heat-map.
    pub panels: Vec<Vec<u8>>,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
}

/// The key light alone: no ambient, no multiple scattering, no dual scattering, the head still.
pub fn key_light_only(scene: &Scene) -> Scene {
    let mut s = scene.clone();
    s.motion.preset = MotionPreset::None;
    s.material.multiple_scattering = 0.0;
    s.material.dual_scattering = false;
    s.light.ambient = [0.0; 3];
    s
}

/// Traces `base`'s single scattering (settled hair, exact shadows) and measures each variant's
/// key-light frame against it. The variants must differ from `base` only in their shadows (the
/// trace is of `base`). `progress(rows, rows)` per traced row.
pub fn shadow_image_bench(
    ctx: &Arc<Context>,
    name: &str,
    base: &Scene,
    variants: &[(String, Scene)],
    (width, height): (u32, u32),
    samples_per_pixel: u32,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> anyhow::Result<ShadowImageScene> {
    let scene = key_light_only(base);
    let exposure = f64::from(scene.light.exposure);
    let (reference, second, _) = trace_scene_twice(
        ctx,
        name,
        &scene,
        (width, height),
        samples_per_pixel,
        Transport::SingleScattering,
        progress,
    )?;
    let (noise, _) = measure_blocks(
        name,
        "traced single, 2nd seed".into(),
        &reference,
        &second.radiance,
        exposure,
        0.0,
        SHADOW_BLOCK_PX,
    )?;
    let mut rows = vec![noise];
    let mut frames = Vec::new();
    let mut heatmaps = Vec::new();
    for (label, variant) in variants {
        let (radiance, srgb, ms) = frame_radiance(ctx, &key_light_only(variant), width, height)?;
        let (row, seen) = measure_blocks(
            name,
            label.clone(),
            &reference,
            &radiance,
            exposure,
            ms,
            SHADOW_BLOCK_PX,
        )?;
        rows.push(row);
        frames.push(srgb);
        heatmaps.push(seen.heatmap_rgb8);
    }
    let mut panels = vec![srgb8_through_film(&reference.radiance, exposure)];
    panels.extend(frames);
    panels.extend(heatmaps);
    Ok(ShadowImageScene {
        rows,
        hair_pixels: hair_mask(&reference).iter().filter(|&&h| h).count(),
        panels,
        width,
        height,
    })
}
