//! Where the frame and the path tracer shade the skin alike: the frame with every surface
//! Lambert (`head.shading = "lambert"`) and no environment, against the tracer's single
//! scattering of the key light (Lambert with the same colour maps, exact shadows), over the
//! pixels whose every path first hits skin, in [`SKIN_BLOCK_PX`]-square blocks of such pixels.
//! What is left between them: the opacity maps' hair shadow against the exact one, the occluder
//! map's head shadow, the mip-filtered maps against the finest level, and 8-bit output.

use std::sync::Arc;

use anyhow::Context as _;
use hair_trace::{TraceImage, Transport};
use vk_core::Context;

use crate::image_compare::{compare, LinearImage};
use crate::light_bench::{frame_radiance, trace_scene_twice};
use hair_engine::scene::{MotionPreset, Scene, SurfaceShadingKey};

/// Side of the blocks (pixels).
pub const SKIN_BLOCK_PX: u32 = 8;

/// What [`skin_agreement`] measured.
#[derive(Debug, Clone, PartialEq)]
pub struct SkinAgreement {
    /// Pixels every path of which first hit skin.
    pub skin_pixels: usize,
    /// Blocks made only of such pixels.
    pub blocks: usize,
    /// Mean relative luminance error of those blocks, the frame against the reference.
    pub block_rel_mean: f64,
    /// The same for the reference's second seed: its own noise.
    pub noise_block_rel_mean: f64,
    /// Sum of the frame's luminance over skin pixels over the reference's.
    pub luminance_ratio: f64,
}

/// Means of [`SKIN_BLOCK_PX`]-square blocks whose pixels are all skin, and the count.
fn skin_blocks(radiance: &[[f32; 3]], skin: &[bool], w: u32, h: u32) -> Vec<[f32; 3]> {
    let b = SKIN_BLOCK_PX;
    let mut out = Vec::new();
    for by in 0..h / b {
        for bx in 0..w / b {
            let pixels: Vec<usize> = (by * b..(by + 1) * b)
                .flat_map(|y| (bx * b..(bx + 1) * b).map(move |x| (y * w + x) as usize))
                .collect();
            if pixels.iter().all(|&i| skin[i]) {
                let mut sum = [0.0f32; 3];
                for &i in &pixels {
                    for c in 0..3 {
                        sum[c] += radiance[i][c];
                    }
                }
                out.push(sum.map(|s| s / pixels.len() as f32));
            }
        }
    }
    out
}

/// Block error of `test` against `reference` over the skin blocks.
fn block_error(
    reference: &[[f32; 3]],
    test: &[[f32; 3]],
    skin: &[bool],
    w: u32,
    h: u32,
) -> anyhow::Result<(usize, f64)> {
    let (rb, tb) = (skin_blocks(reference, skin, w, h), skin_blocks(test, skin, w, h));
    anyhow::ensure!(
        !rb.is_empty(),
        "no {SKIN_BLOCK_PX} x {SKIN_BLOCK_PX} block of skin pixels in view"
    );
    let n = rb.len() as u32;
    let image = |pixels| LinearImage {
        width: n,
        height: 1,
        pixels,
    };
    let c = compare(&image(rb), &image(tb), None).context("skin blocks")?;
    Ok((n as usize, c.luminance_rel_mean))
}

/// `scene` as the skin check draws it: every surface Lambert, no environment, the head still.
pub fn lambert_key_light_scene(scene: &Scene) -> Scene {
    let mut s = scene.clone();
    s.head.shading = SurfaceShadingKey::Lambert;
    s.light.ambient = [0.0; 3];
    s.motion.preset = MotionPreset::None;
    s
}

/// Measures the frame's Lambert skin against the tracer's at `width` x `height`, `spp` paths a
/// pixel; with `picture`, writes the reference, the frame (both through the film) and the skin
/// blocks' signed error (red: the frame brighter, green: darker, full at 50 %) side by side
/// there as PNG.
pub fn skin_agreement(
    ctx: &Arc<Context>,
    name: &str,
    scene: &Scene,
    (width, height): (u32, u32),
    spp: u32,
    picture: Option<&std::path::Path>,
) -> anyhow::Result<SkinAgreement> {
    let scene = lambert_key_light_scene(scene);
    let (frame, _, _) = frame_radiance(ctx, &scene, width, height)?;
    let (reference, second, _) = trace_scene_twice(
        ctx,
        name,
        &scene,
        (width, height),
        spp,
        Transport::SingleScattering,
        &|_, _| {},
    )?;
    let skin = skin_mask(&reference);
    if let Some(path) = picture {
        let exposure = f64::from(scene.light.exposure);
        let mut both = Vec::new();
        for y in 0..height as usize {
            for img in [&reference.radiance, &frame] {
                let row = &img[y * width as usize..(y + 1) * width as usize];
                both.extend(crate::trace_scene::srgb8_through_film(row, exposure));
            }
        }
        let b = SKIN_BLOCK_PX;
        let mut errs = vec![0u8; (width * height * 3) as usize];
        for by in 0..height / b {
            for bx in 0..width / b {
                let px: Vec<usize> = (by * b..(by + 1) * b)
                    .flat_map(|y| (bx * b..(bx + 1) * b).map(move |x| (y * width + x) as usize))
                    .collect();
                if !px.iter().all(|&i| skin[i]) {
                    continue;
                }
                let y = |img: &[[f32; 3]]| {
                    px.iter()
                        .map(|&i| crate::image_compare::luminance(img[i]))
                        .sum::<f64>()
                };
                let (yr, yf) = (y(&reference.radiance), y(&frame));
                let e = ((yf - yr) / yr.max(1e-6)).clamp(-0.5, 0.5);
                let (r, g) = if e > 0.0 {
                    ((e * 510.0) as u8, 0)
                } else {
                    (0, (-e * 510.0) as u8)
                };
                for &i in &px {
                    errs[i * 3] = r;
                    errs[i * 3 + 1] = g;
                    errs[i * 3 + 2] = 40;
                }
            }
        }
        let mut all = Vec::new();
        for y in 0..height as usize {
            let w3 = 3 * width as usize;
            all.extend_from_slice(&both[y * 2 * w3..(y + 1) * 2 * w3]);
            all.extend_from_slice(&errs[y * w3..(y + 1) * w3]);
        }
        let both = all;
        image::RgbImage::from_raw(3 * width, height, both)
            .expect("size")
            .save(path)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    let (blocks, block_rel_mean) = block_error(&reference.radiance, &frame, &skin, width, height)?;
    let (_, noise_block_rel_mean) = block_error(&reference.radiance, &second.radiance, &skin, width, height)?;
    let y = |pixels: &[[f32; 3]]| -> f64 {
        pixels
            .iter()
            .zip(&skin)
            .filter(|(_, &s)| s)
            .map(|(p, _)| crate::image_compare::luminance(*p))
            .sum()
    };
    Ok(SkinAgreement {
        skin_pixels: skin.iter().filter(|&&s| s).count(),
        blocks,
        block_rel_mean,
        noise_block_rel_mean,
        luminance_ratio: y(&frame) / y(&reference.radiance).max(1e-12),
    })
}

/// Pixels every path of which first hit skin.
pub fn skin_mask(reference: &TraceImage) -> Vec<bool> {
    reference.skin_coverage.iter().map(|&c| c >= 1.0).collect()
}
