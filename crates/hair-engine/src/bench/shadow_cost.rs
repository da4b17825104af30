//! What each shadow structure costs the whole frame: the same scene with the head shaking,
//! rendered with each variant's shadow settings (and with shadows off), wall-clock ms per
//! `Renderer::frame` (CPU work, submission and wait), the variants' frames interleaved round by
//! round so that a machine's drift falls on all of them alike. lavapipe's timestamps misplace
//! compute work, so the frame's wall time, not a pass's GPU time, is what a variant is charged.

use std::time::Instant;

use anyhow::Context as _;

use crate::renderer::Renderer;
use crate::scene::{MotionPreset, Scene};
use vk_core::profiler::median;

/// One variant's frame cost.
#[derive(Debug, Clone, PartialEq)]
pub struct ShadowCostRow {
    /// The variant's name.
    pub label: String,
    /// Median wall-clock ms of a frame.
    pub wall_ms: f64,
    /// Median over frames of the sum of the passes' GPU ms.
    pub gpu_ms: f64,
}

/// Frames of each variant per round.
const FRAMES_PER_ROUND: usize = 2;

/// Renders `variants` (name, scene) with the head shaking at `width` x `height` for `rounds`
/// rounds of a couple of frames each, after settling each for its `sim.settle_s` and three
/// warm-up frames.
pub fn shadow_frame_costs(
    ctx: &std::sync::Arc<vk_core::Context>,
    variants: &[(String, Scene)],
    width: u32,
    height: u32,
    rounds: usize,
    mut progress: impl FnMut(),
) -> anyhow::Result<Vec<ShadowCostRow>> {
    let mut renderers = Vec::with_capacity(variants.len());
    for (label, scene) in variants {
        let mut shake = scene.clone();
        shake.motion.preset = MotionPreset::Shake;
        let mut r = Renderer::new(ctx, shake, width, height).with_context(|| format!("variant {label}"))?;
        r.settle(scene.sim.settle_s)?;
        for _ in 0..3 {
            r.frame(scene.motion.dt_s)?;
        }
        renderers.push(r);
    }
    let mut wall: Vec<Vec<f64>> = vec![Vec::new(); variants.len()];
    let mut gpu: Vec<Vec<f64>> = vec![Vec::new(); variants.len()];
    for _ in 0..rounds {
        for (k, r) in renderers.iter_mut().enumerate() {
            let dt = variants[k].1.motion.dt_s;
            for _ in 0..FRAMES_PER_ROUND {
                let start = Instant::now();
                let timings = r.frame(dt)?;
                wall[k].push(start.elapsed().as_secs_f64() * 1e3);
                gpu[k].push(timings.iter().fold(0.0, |acc, t| acc + t.ms));
            }
        }
        progress();
    }
    Ok(variants
        .iter()
        .enumerate()
        .map(|(k, (label, _))| ShadowCostRow {
            label: label.clone(),
            wall_ms: median(&wall[k]).unwrap_or(0.0),
            gpu_ms: median(&gpu[k]).unwrap_or(0.0),
        })
        .collect())
}
