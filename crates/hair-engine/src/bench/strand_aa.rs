//! `nalu bench main`'s strand anti-aliasing table: a still groom under a slow camera orbit
//! (0.25 deg of yaw per frame), each path's image against a supersampled reference of the same
//! frame (`ss` x `ss` samples per pixel of opaque ribbons of the strands' true width, the
//! nearest in front per sample: `Renderer::supersampled_reference`), and the shimmer: the mean
//! frame-to-frame change over hair pixels, beside the reference's own (the change the orbit
//! really makes).

use crate::renderer::Renderer;
use crate::scene::{MotionPreset, RasterKey, RenderPath, Scene};
use anyhow::Context as _;
use hair_render::fragment_list::srgb8_error;

/// Yaw per frame of the orbit, degrees.
pub const SLOW_ORBIT_DEG_PER_FRAME: f32 = 0.25;

/// One path of [`strand_aa_bench`].
#[derive(Debug, Clone, PartialEq)]
pub struct StrandAaRow {
    /// `forward`, `kbuffer K=4`, `kbuffer-compute-aa K=4` or `kbuffer-compute K=4`.
    pub path: String,
    /// Median GPU ms over the frames of the main-path passes (`MAIN_PATH_PASSES`): the cost.
    pub main_ms: f64,
    /// Mean and 99th percentile over hair pixels (those the reference or the image covers) of
    /// the largest channel difference from the reference, 8-bit sRGB levels, over all frames.
    pub error_mean: f64,
    /// See `error_mean`.
    pub error_p99: f64,
    /// Mean over frame pairs of the mean largest channel change between consecutive frames over
    /// their hair pixels, levels.
    pub shimmer: f64,
}

/// What [`strand_aa_bench`] measured.
#[derive(Debug, Clone, PartialEq)]
pub struct StrandAaBench {
    /// One row per path.
    pub rows: Vec<StrandAaRow>,
    /// The reference's own frame-to-frame change (levels), the same measure as
    /// [`StrandAaRow::shimmer`].
    pub reference_shimmer: f64,
    /// Samples per pixel of the reference.
    pub samples_per_pixel: u32,
    /// Hair pixels of the reference's last frame.
    pub hair_pixels: usize,
}

fn change(a: &[[f64; 3]], b: &[[f64; 3]], hair: &[bool]) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for ((p, q), &h) in a.iter().zip(b).zip(hair) {
        if h {
            sum += (0..3).map(|c| (p[c] - q[c]).abs()).fold(0.0, f64::max);
            n += 1;
        }
    }
    sum / n.max(1) as f64
}

fn levels(image: &[u8]) -> Vec<[f64; 3]> {
    image
        .chunks_exact(4)
        .map(|p| [0, 1, 2].map(|c| f64::from(p[c])))
        .collect()
}

/// Measures the forward path and the k-buffer (K = 4: hardware lines, the compute rasterizer
/// sharing fragments between pixels, the compute rasterizer) on `scene` held still, over
/// `frames` frames of a 0.25 deg/frame orbit at `width` x `height`, against a reference with
/// `ss` x `ss` samples per pixel.
pub fn strand_aa_bench(
    ctx: &std::sync::Arc<vk_core::Context>,
    scene: &Scene,
    width: u32,
    height: u32,
    frames: usize,
    ss: u32,
) -> anyhow::Result<StrandAaBench> {
    let mut base = scene.clone();
    base.motion.preset = MotionPreset::None;
    let path = |p: RenderPath, raster: RasterKey| {
        let mut s = base.clone();
        s.render.path = p;
        s.render.raster = raster;
        s.render.resolve_k = 4;
        s
    };
    let start = |s: Scene| -> anyhow::Result<Renderer> {
        let settle = s.sim.settle_s;
        let mut r = Renderer::new(ctx, s, width, height).context("renderer for the strand AA bench")?;
        r.settle(settle)?;
        Ok(r)
    };
    let orbit = |r: &mut Renderer, i: usize| -> anyhow::Result<()> {
        let mut s = r.scene.clone();
        s.camera.yaw_deg = base.camera.yaw_deg + SLOW_ORBIT_DEG_PER_FRAME * i as f32;
        Ok(r.apply_scene(s)?)
    };
    let names = [
        "forward",
        "kbuffer K=4",
        "kbuffer-compute-aa K=4",
        "kbuffer-compute K=4",
    ];
    let mut renderers = [
        start(path(RenderPath::Forward, RasterKey::Hardware))?,
        start(path(RenderPath::KBuffer, RasterKey::Hardware))?,
        start(path(RenderPath::KBuffer, RasterKey::ComputeAa))?,
        start(path(RenderPath::KBuffer, RasterKey::Compute))?,
    ];
    let (mut refs, mut masks) = (Vec::new(), Vec::new());
    let mut images: Vec<Vec<Vec<[f64; 3]>>> = vec![Vec::new(); names.len()];
    let mut main_ms: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    for i in 0..frames {
        // The reference from the compute rasterizer's renderer: the frame without the hair's
        // resolve (what lies under it) and its inputs, then the same frame whole.
        let r = renderers.last_mut().expect("four renderers");
        orbit(r, i)?;
        r.set_skip_resolve(true);
        r.frame(0.0)?;
        let under = r.read_pixels()?;
        let reference = r.supersampled_reference(ss, &under)?;
        r.set_skip_resolve(false);
        r.set_force_all(true);
        let whole = r.frame(0.0)?;
        r.set_force_all(false);
        main_ms[names.len() - 1].push(super::main_pass::main_path_ms(&whole));
        for (k, r) in renderers.iter_mut().enumerate() {
            if k + 1 < names.len() {
                orbit(r, i)?;
                let t = r.frame(0.0)?;
                main_ms[k].push(super::main_pass::main_path_ms(&t));
            }
            images[k].push(levels(&r.read_pixels()?));
        }
        // Hair pixels: the reference's, and wherever a path drew over what lies under it.
        let mut mask = reference.hair.clone();
        for image in &images {
            let last = image.last().expect("pushed above");
            for (m, (p, u)) in mask.iter_mut().zip(last.iter().zip(under.chunks_exact(4))) {
                *m |= (0..3).any(|c| p[c] != f64::from(u[c]));
            }
        }
        refs.push(reference.image);
        masks.push(mask);
    }
    let pair_mask = |i: usize| -> Vec<bool> {
        masks[i]
            .iter()
            .zip(&masks[i - 1])
            .map(|(a, b)| *a || *b)
            .collect()
    };
    let shimmer_of = |seq: &[Vec<[f64; 3]>]| -> f64 {
        let n = seq.len().saturating_sub(1).max(1);
        (1..seq.len())
            .map(|i| change(&seq[i], &seq[i - 1], &pair_mask(i)))
            .sum::<f64>()
            / n as f64
    };
    let rows = names
        .iter()
        .zip(&images)
        .zip(&main_ms)
        .map(|((name, seq), ms)| {
            let mut errors: Vec<(f64, f64)> = Vec::new();
            for (i, image) in seq.iter().enumerate() {
                let bytes: Vec<u8> = image
                    .iter()
                    .flat_map(|p| [p[0] as u8, p[1] as u8, p[2] as u8, 255])
                    .collect();
                errors.push(srgb8_error(&bytes, &refs[i], &masks[i]));
            }
            let n = errors.len().max(1) as f64;
            StrandAaRow {
                path: name.to_string(),
                main_ms: vk_core::profiler::median(ms).unwrap_or(f64::NAN),
                error_mean: errors.iter().map(|e| e.0).sum::<f64>() / n,
                error_p99: errors.iter().map(|e| e.1).sum::<f64>() / n,
                shimmer: shimmer_of(seq),
            }
        })
        .collect();
    Ok(StrandAaBench {
        rows,
        reference_shimmer: shimmer_of(&refs),
        samples_per_pixel: ss * ss,
        hair_pixels: masks.last().map_or(0, |m| m.iter().filter(|&&h| h).count()),
    })
}
