//! `nalu bench lod`: the strand level of detail (`hair_render::strand_lod`) with the groom at
//! several sizes on screen, on and off, with the head shaking: whole-frame wall time, each
//! pass's isolated cost, the hairs drawn, and the picture with it against the picture without
//! (the same frame of the same simulation: the level of detail changes nothing upstream of
//! interpolation), as FLIP and as the relative luminance error of [`LOD_BLOCK_PX`]-square
//! blocks. Then a slow dolly with the hair at rest: the frame-to-frame change with the level of
//! detail against the full-detail frames' own (the popping check).
//!
//! The pixels compared are those the full-detail frame does not leave at the background colour
//! (hair and skin: the skin under the hair takes the hair's shadow), blocks with any of them.
//!
//! Against the ground truth ([`lod_truth_bench`]): the settled groom at each size traced
//! (`hair_trace`, every light path), and the frame with and without the level of detail measured
//! against it over the reference's hair pixels as `nalu bench light` does, beside the trace's own
//! noise (a second seed).

use std::sync::Arc;
use std::time::Instant;

use anyhow::Context as _;
use glam::Vec3;
use hair_engine::renderer::Renderer;
use hair_engine::scene::{MotionPreset, Scene};
use hair_render::shadow::light_space::BoundingSphere;
use vk_core::Context;

use crate::image_compare::{compare_with, luminance, LinearImage, Srgb8Image};
use crate::light_bench::{frame_radiance, measure_blocks, trace_scene_twice, LightRow};
use hair_trace::Transport;

/// Side of the pixel blocks of the block error.
pub const LOD_BLOCK_PX: u32 = 8;

/// Distance steps of the dolly, each this share of the distance (slow: a few pixels of growth a
/// frame).
pub const DOLLY_STEP: f32 = 0.01;

/// One scene at one size, the level of detail on or off.
#[derive(Debug, Clone)]
pub struct LodRow {
    /// Scene name.
    pub scene: String,
    /// The groom's bounding sphere's diameter over the screen height, percent.
    pub height_pct: u32,
    /// Level of detail on.
    pub lod: bool,
    /// Render hairs drawn, of `hairs`.
    pub drawn: u32,
    /// Render hairs of the groom.
    pub hairs: u32,
    /// Vertices per drawn hair (the curve level of detail).
    pub points: u32,
    /// Median whole-frame wall time, ms.
    pub wall_ms: f64,
    /// Each pass's isolated wall time (its own submission behind a fence), median ms, in frame
    /// order.
    pub isolated_ms: Vec<(String, f64)>,
    /// The median over the isolated frames of their passes' sum, ms.
    pub isolated_sum_ms: f64,
    /// FLIP against the full-detail frame (0 for the full-detail row).
    pub flip: f64,
    /// Mean relative luminance error of the blocks against the full-detail frame.
    pub block_rel: f64,
}

/// The dolly: mean frame-to-frame luminance change, on and off.
#[derive(Debug, Clone, Copy)]
pub struct DollyRow {
    /// Mean |L(k+1) - L(k)| over the compared pixels, full detail.
    pub full_change: f64,
    /// The same with the level of detail.
    pub lod_change: f64,
    /// Hairs drawn at the first and the last step.
    pub drawn: (u32, u32),
}

/// The median of `v` (the upper one of an even count; 0 for none).
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(0.0)
}

/// The groom's rest bounding sphere as the renderer starts from (its guides).
fn groom_sphere(r: &Renderer) -> BoundingSphere {
    guides_sphere(&r.geometry().guides)
}

/// The bounding sphere of `guides`.
fn guides_sphere(guides: &hair_geom::GuideHairs) -> BoundingSphere {
    let points: Vec<Vec3> = guides.positions.to_vec();
    BoundingSphere::from_points(&points, 0.0)
}

/// `scene` looking at the groom's sphere centre from where the sphere spans `pct` percent of
/// the screen height.
fn at_size(scene: &Scene, sphere: &BoundingSphere, pct: u32) -> Scene {
    let mut s = scene.clone();
    let half = (s.camera.fov_y_deg.to_radians() * 0.5).tan() * pct as f32 / 100.0;
    s.camera.distance_m = sphere.radius_m / half.atan().sin();
    s.camera.target_m = sphere.center.to_array();
    s
}

/// The frame (sRGB and linear RGB) and the mask of pixels off the background (the colour of
/// the top-left pixel, above the groom at every size the bench uses).
fn read_frame(r: &mut Renderer) -> anyhow::Result<(Srgb8Image, LinearImage, Vec<bool>)> {
    let (w, h) = r.size();
    let rgba = r.read_pixels()?;
    let rgb: Vec<u8> = rgba.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
    let bg = [rgb[0], rgb[1], rgb[2]];
    let mask = rgb.chunks_exact(3).map(|p| p != bg).collect();
    let linear = LinearImage {
        width: w,
        height: h,
        pixels: rgb
            .chunks_exact(3)
            .map(|p| std::array::from_fn(|c| hair_render::fragment_list::linear(p[c]) as f32))
            .collect(),
    };
    let image = Srgb8Image::new(w, h, rgb).context("the frame's pixels")?;
    Ok((image, linear, mask))
}

/// Mean linear RGB of `block`-square blocks, and which blocks hold a masked pixel.
fn blocks(image: &LinearImage, mask: &[bool], block: u32) -> (LinearImage, Vec<bool>) {
    let (bw, bh) = (image.width / block, image.height / block);
    let mut pixels = Vec::with_capacity((bw * bh) as usize);
    let mut held = Vec::with_capacity((bw * bh) as usize);
    for by in 0..bh {
        for bx in 0..bw {
            let mut sum = [0.0f32; 3];
            let mut any = false;
            for y in by * block..(by + 1) * block {
                for x in bx * block..(bx + 1) * block {
                    let k = (y * image.width + x) as usize;
                    any |= mask[k];
                    for (s, v) in sum.iter_mut().zip(image.pixels[k]) {
                        *s += v;
                    }
                }
            }
            pixels.push(sum.map(|s| s / (block * block) as f32));
            held.push(any);
        }
    }
    (
        LinearImage {
            width: bw,
            height: bh,
            pixels,
        },
        held,
    )
}

/// Runs `scene` at each of `sizes_pct` with the head shaking at `width` x `height`, the level
/// of detail off and on (`frames` timed frames each after settling and two warm-up frames).
/// `progress()` after each variant.
pub fn lod_bench(
    ctx: &Arc<Context>,
    name: &str,
    scene: &Scene,
    (width, height): (u32, u32),
    sizes_pct: &[u32],
    frames: usize,
    progress: &mut dyn FnMut(),
) -> anyhow::Result<Vec<LodRow>> {
    let mut rows = Vec::new();
    for &pct in sizes_pct {
        let mut reference: Option<(Srgb8Image, LinearImage, Vec<bool>)> = None;
        for lod in [false, true] {
            let mut s = scene.clone();
            s.motion.preset = MotionPreset::Shake;
            s.render.lod = lod;
            let mut r =
                Renderer::new(ctx, s.clone(), width, height).with_context(|| format!("scene {name}"))?;
            let s = at_size(&s, &groom_sphere(&r), pct);
            r.apply_scene(s.clone())?;
            r.settle(s.sim.settle_s)?;
            let dt = s.motion.dt_s;
            for _ in 0..2 {
                r.frame(dt)?;
            }
            // Each timed frame followed by one with every pass isolated (as `nalu profile
            // --isolate`); both variants run the same sequence, so their pictures are of the
            // same simulation step.
            let mut wall = Vec::with_capacity(frames);
            let mut sums = Vec::with_capacity(frames);
            let mut per_pass: Vec<(String, Vec<f64>)> = Vec::new();
            for _ in 0..frames {
                let start = Instant::now();
                r.frame(dt)?;
                wall.push(start.elapsed().as_secs_f64() * 1e3);
                let passes = r.frame_isolated(dt)?;
                sums.push(passes.iter().map(|p| p.wall_ms).sum::<f64>());
                for p in passes {
                    match per_pass.iter_mut().find(|(n, _)| *n == p.name) {
                        Some((_, v)) => v.push(p.wall_ms),
                        None => per_pass.push((p.name, vec![p.wall_ms])),
                    }
                }
            }
            let frame = read_frame(&mut r)?;
            let isolated = per_pass.into_iter().map(|(n, v)| (n, median(v))).collect();
            let lod_now = r.strand_lod();
            let (flip, block_rel) = match &reference {
                None => (0.0, 0.0),
                Some((full, full_linear, mask)) => {
                    let flip = compare_with(full, &frame.0, Some(mask), false)?.flip_mean;
                    let (fb, held) = blocks(full_linear, mask, LOD_BLOCK_PX);
                    let (tb, _) = blocks(&frame.1, mask, LOD_BLOCK_PX);
                    let block = compare_with(&fb, &tb, Some(&held), false)?.luminance_rel_mean;
                    (flip, block)
                }
            };
            if reference.is_none() {
                reference = Some(frame);
            }
            rows.push(LodRow {
                scene: name.to_string(),
                height_pct: pct,
                lod,
                drawn: lod_now.drawn,
                hairs: lod_now.hair_count,
                points: r.curve_points(),
                wall_ms: median(wall),
                isolated_ms: isolated,
                isolated_sum_ms: median(sums),
                flip,
                block_rel,
            });
            progress();
        }
    }
    Ok(rows)
}

/// A slow dolly toward `scene`'s groom, still and settled, from `pct` percent of the screen
/// height, `steps` frames of [`DOLLY_STEP`] each, the level of detail off and on.
pub fn dolly_bench(
    ctx: &Arc<Context>,
    scene: &Scene,
    (width, height): (u32, u32),
    pct: u32,
    steps: usize,
) -> anyhow::Result<DollyRow> {
    let mut change = [0.0f64; 2];
    let mut drawn = (0, 0);
    for (k, lod) in [false, true].into_iter().enumerate() {
        let mut s = scene.clone();
        s.motion.preset = MotionPreset::None;
        s.render.lod = lod;
        let mut r = Renderer::new(ctx, s.clone(), width, height)?;
        let mut s = at_size(&s, &groom_sphere(&r), pct);
        r.apply_scene(s.clone())?;
        r.settle(s.sim.settle_s)?;
        let mut last: Option<(LinearImage, Vec<bool>)> = None;
        let (mut sum, mut count) = (0.0f64, 0usize);
        for step in 0..=steps {
            r.frame(s.motion.dt_s)?;
            if lod && step == 0 {
                drawn.0 = r.strand_lod().drawn;
            }
            drawn.1 = r.strand_lod().drawn;
            let (_, image, mask) = read_frame(&mut r)?;
            if let Some((prev, prev_mask)) = &last {
                for ((a, b), (&m0, &m1)) in image
                    .pixels
                    .iter()
                    .zip(&prev.pixels)
                    .zip(mask.iter().zip(prev_mask))
                {
                    if m0 || m1 {
                        sum += (luminance(*a) - luminance(*b)).abs();
                        count += 1;
                    }
                }
            }
            last = Some((image, mask));
            s.camera.distance_m *= 1.0 - DOLLY_STEP;
            r.apply_scene(s.clone())?;
        }
        change[k] = sum / count.max(1) as f64;
    }
    Ok(DollyRow {
        full_change: change[0],
        lod_change: change[1],
        drawn,
    })
}

/// One size of [`lod_truth_bench`]: the trace's own noise and the frame without and with the
/// level of detail, each against the traced reference.
#[derive(Debug, Clone)]
pub struct LodTruthRow {
    /// The groom's bounding sphere's diameter over the screen height, percent.
    pub height_pct: u32,
    /// The reference's second seed against the first.
    pub noise: LightRow,
    /// Full detail against the reference.
    pub full: LightRow,
    /// The level of detail against the reference.
    pub lod: LightRow,
}

/// Traces `scene` settled and still at each of `sizes_pct` (`samples_per_pixel`, all light
/// paths) and measures its frame with and without the level of detail against it, blocks of
/// [`LOD_BLOCK_PX`]. `progress(rows, rows)` per traced row.
pub fn lod_truth_bench(
    ctx: &Arc<Context>,
    name: &str,
    scene: &Scene,
    (width, height): (u32, u32),
    sizes_pct: &[u32],
    samples_per_pixel: u32,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> anyhow::Result<Vec<LodTruthRow>> {
    let mut still = scene.clone();
    still.motion.preset = MotionPreset::None;
    let sphere = guides_sphere(&still.build_geometry()?.guides);
    let exposure = f64::from(still.light.exposure);
    let mut rows = Vec::new();
    for &pct in sizes_pct {
        let at = at_size(&still, &sphere, pct);
        let (reference, second, _) = trace_scene_twice(
            ctx,
            name,
            &at,
            (width, height),
            samples_per_pixel,
            Transport::Full,
            progress,
        )?;
        let measure = |variant: &str, test: &[[f32; 3]]| {
            measure_blocks(
                name,
                variant.into(),
                &reference,
                test,
                exposure,
                0.0,
                LOD_BLOCK_PX,
            )
            .map(|m| m.0)
        };
        let noise = measure("trace, 2nd seed", &second.radiance)?;
        let mut frames = Vec::with_capacity(2);
        for lod in [false, true] {
            let mut s = at.clone();
            s.render.lod = lod;
            frames.push(frame_radiance(ctx, &s, width, height)?.0);
        }
        rows.push(LodTruthRow {
            height_pct: pct,
            noise,
            full: measure("full detail", &frames[0])?,
            lod: measure("level of detail", &frames[1])?,
        });
    }
    Ok(rows)
}
