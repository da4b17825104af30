//! Measurements for `nalu bench` that run the whole frame (compiled with the `bench` feature;
//! the binary presents them): what the frame's skipping saves, case by case.
//! - **dynamic**: the head shakes (motion preset `shake`), so every pass that follows the hair
//!   runs every frame;
//! - **settled**: the head is still and the hair has come to rest, so only what the scene
//!   needs runs: nothing, the image is last frame's;
//! - **orbit**: the hair at rest while the camera turns 0.5 degrees a frame: the main pass
//!   redraws (and interpolation writes hairs that come into view);
//! - **forced**: the same settled scene with every pass forced (`Renderer::set_force_all`), the
//!   cost the skipping avoids.

mod main_pass;
mod shadow_cost;
mod strand_aa;

pub use main_pass::{main_pass_bench, MainPassBench, MainPathRow, MAIN_PATH_PASSES};
pub use shadow_cost::{shadow_frame_costs, ShadowCostRow};
pub use strand_aa::{strand_aa_bench, StrandAaBench, StrandAaRow, SLOW_ORBIT_DEG_PER_FRAME};

use std::time::Instant;

use anyhow::Context as _;

use crate::renderer::{all_passes, Renderer, PASS_HOST_READ};
use crate::scene::{MotionPreset, Scene};
use vk_core::profiler::median;

/// The bar on settled / dynamic frame time.
pub const SETTLED_BAR: f64 = 0.25;

/// Frames the still scene may take, after [`SETTLE_AFTER_SHAKE_S`] of simulation, to come to
/// rest.
pub const MAX_FRAMES_TO_REST: usize = 120;

/// Camera turn per frame in the orbit case, degrees.
const ORBIT_DEG_PER_FRAME: f32 = 0.5;

/// Simulated (not rendered) seconds between stopping the head and looking for rest.
pub const SETTLE_AFTER_SHAKE_S: f64 = 10.0;

/// Per-pass medians of one way of running the frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameCase {
    /// `dynamic`, `settled`, `orbit` or `forced`.
    pub name: &'static str,
    /// Median GPU ms per pass, in [`all_passes`] order without the untimed host-read pass.
    pub pass_ms: Vec<f64>,
    /// How many of the measured frames ran each pass.
    pub pass_ran: Vec<usize>,
    /// Median over frames of the sum of the passes' GPU ms.
    pub gpu_ms: f64,
    /// Median wall-clock ms of `Renderer::frame` (CPU work, submission and wait).
    pub wall_ms: f64,
    /// Median wall-clock ms per pass with every pass in its own submission behind a fence
    /// (`Renderer::frame_isolated`, over [`ISOLATED_FRAMES`] more frames of the case), in
    /// `pass_ms` order (0 where skipped): the per-pass cost to trust where timestamps misplace
    /// work (lavapipe).
    pub isolated_ms: Vec<f64>,
    /// Median over the isolated frames of the sum of their passes' wall-clock ms.
    pub isolated_sum_ms: f64,
}

/// Frames each case also runs pass by pass ([`FrameCase::isolated_ms`]).
pub const ISOLATED_FRAMES: usize = 3;

/// The timed passes (every pass but the empty host-read barrier pass).
pub fn timed_passes() -> Vec<&'static str> {
    all_passes()
        .into_iter()
        .filter(|&p| p != PASS_HOST_READ)
        .collect()
}

/// Runs `frames` frames of `r` and takes the medians.
fn measure(name: &'static str, r: &mut Renderer, frames: usize, dt_s: f64) -> anyhow::Result<FrameCase> {
    measure_with(name, r, frames, dt_s, |_| Ok(()))
}

/// [`measure`] with `before` applied ahead of every frame (untimed).
fn measure_with(
    name: &'static str,
    r: &mut Renderer,
    frames: usize,
    dt_s: f64,
    mut before: impl FnMut(&mut Renderer) -> anyhow::Result<()>,
) -> anyhow::Result<FrameCase> {
    let passes = timed_passes();
    let mut per_pass: Vec<Vec<f64>> = vec![Vec::new(); passes.len()];
    let mut ran = vec![0; passes.len()];
    let mut gpu = Vec::new();
    let mut wall = Vec::new();
    for _ in 0..frames {
        before(r)?;
        let start = Instant::now();
        let timings = r.frame(dt_s)?;
        wall.push(start.elapsed().as_secs_f64() * 1e3);
        let mut total = 0.0;
        for (k, p) in passes.iter().enumerate() {
            // fold from +0.0: an empty f64 sum is -0.0.
            let ms = timings
                .iter()
                .filter(|t| t.name == *p)
                .fold(0.0, |acc, t| acc + t.ms);
            if timings.iter().any(|t| t.name == *p) {
                ran[k] += 1;
            }
            per_pass[k].push(ms);
            total += ms;
        }
        gpu.push(total);
    }
    let mut isolated: Vec<Vec<f64>> = vec![Vec::new(); passes.len()];
    let mut sums = Vec::new();
    for _ in 0..ISOLATED_FRAMES {
        before(r)?;
        let run = r.frame_isolated(dt_s)?;
        for (k, p) in passes.iter().enumerate() {
            let ms = run
                .iter()
                .filter(|t| t.name == *p)
                .fold(0.0, |acc, t| acc + t.wall_ms);
            isolated[k].push(ms);
        }
        // A fold from +0: `Sum` for f64 starts at -0 and prints "-0.000" for an empty run.
        sums.push(run.iter().fold(0.0, |acc, t| acc + t.wall_ms));
    }
    Ok(FrameCase {
        name,
        pass_ms: per_pass.iter().map(|v| median(v).unwrap_or(0.0)).collect(),
        pass_ran: ran,
        gpu_ms: median(&gpu).unwrap_or(0.0),
        wall_ms: median(&wall).unwrap_or(0.0),
        isolated_ms: isolated.iter().map(|v| median(v).unwrap_or(0.0)).collect(),
        isolated_sum_ms: median(&sums).unwrap_or(0.0),
    })
}

/// The three cases and how the scene came to rest.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameBench {
    /// What was measured (`default scene`, ...).
    pub label: String,
    /// Dynamic, settled, orbit, forced.
    pub cases: [FrameCase; 4],
    /// Rendered frames from the settled state to a frame that runs no pass (None:
    /// the simulation never slept within [`MAX_FRAMES_TO_REST`] frames; "settled" then means a
    /// still head with the hair still moving).
    pub frames_to_rest: Option<usize>,
    /// The last measured guide speed, m/s.
    pub last_speed_mps: Option<f64>,
    /// Render hairs culled in the settled frame.
    pub culled_hairs: usize,
    /// Render hairs.
    pub hairs: usize,
}

/// The three cases for `scene` at `width` x `height` over `frames` frames each, on one
/// renderer: the head shakes (dynamic), then the motion preset is switched off with
/// [`Renderer::apply_scene`], the hair simulated for [`SETTLE_AFTER_SHAKE_S`] and left to come
/// to rest (settled), then every pass is forced (forced).
pub fn frame_cases(
    ctx: &std::sync::Arc<vk_core::Context>,
    label: &str,
    scene: &Scene,
    width: u32,
    height: u32,
    frames: usize,
) -> anyhow::Result<FrameBench> {
    let dt = scene.motion.dt_s;
    let mut shake = scene.clone();
    shake.motion.preset = MotionPreset::Shake;
    let mut r = Renderer::new(ctx, shake, width, height).context("frame bench scene")?;
    r.settle(scene.sim.settle_s)?;
    // Warm-up: pipelines compiled, the head already moving.
    for _ in 0..3 {
        r.frame(dt)?;
    }
    let dynamic = measure("dynamic", &mut r, frames, dt)?;

    // The head stops where it is; the hair swings out and comes to rest.
    let mut still = r.scene.clone();
    still.motion.preset = MotionPreset::None;
    r.apply_scene(still)?;
    r.settle(SETTLE_AFTER_SHAKE_S)?;
    let mut frames_to_rest = None;
    for n in 1..=MAX_FRAMES_TO_REST {
        r.frame(dt)?;
        if r.hair_motion().at_rest && r.graph().ran().is_empty() {
            frames_to_rest = Some(n);
            break;
        }
    }
    let last_speed_mps = r.hair_motion().max_speed_mps;
    let settled = measure("settled", &mut r, frames, dt)?;
    let culled_hairs = r.culled_hairs();
    let orbit = measure_with("orbit", &mut r, frames, dt, |r| {
        let mut s = r.scene.clone();
        s.camera.yaw_deg += ORBIT_DEG_PER_FRAME;
        Ok(r.apply_scene(s)?)
    })?;
    r.set_force_all(true);
    r.frame(dt)?;
    let forced = measure("forced", &mut r, frames, dt)?;
    Ok(FrameBench {
        label: label.into(),
        cases: [dynamic, settled, orbit, forced],
        frames_to_rest,
        last_speed_mps,
        culled_hairs,
        hairs: r.geometry().layout.hairs.len(),
    })
}

/// Below this a pass's GPU time is at the timer's noise floor on a software device.
const NOISE_FLOOR_MS: f64 = 0.5;

/// `nalu bench scale`: why a measurement of `name` can grow faster than the hair count, from what its work depends
/// on: the simulation and the tessellation work on the guides (fixed at the default 762 x 7),
/// interpolation writes a fixed 30 vertices per hair, and the maps and the main pass draw
/// a fixed number of line segments per hair.
pub fn super_linear_reason(name: &str, largest_ms: f64) -> String {
    let per_guide =
        name.contains(crate::renderer::PASS_SIM) || name.contains(crate::renderer::PASS_TESSELLATE);
    if largest_ms < NOISE_FLOOR_MS {
        format!(
            "not a real trend: every timing is under {NOISE_FLOOR_MS} ms (largest {largest_ms:.3} ms), the \
             timer's noise floor here"
        )
    } else if per_guide {
        format!(
            "not a real trend: its work is fixed by the 762 guides and does not change with the hair \
             count, so the slope is timing noise (largest {largest_ms:.3} ms)"
        )
    } else {
        format!(
            "not explained by the work, which is a fixed amount per hair: look for a device limit \
             at the largest sizes (largest {largest_ms:.3} ms)"
        )
    }
}

/// One size of the scale sweep: render vertices, per-pass median ms (in the order asked for),
/// frame total and the device bytes the renderer allocated.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameRow {
    /// Render hairs.
    pub hairs: usize,
    /// Render vertices.
    pub vertices: usize,
    /// Median GPU ms of each pass asked for (`None`: it never ran).
    pub pass_ms: Vec<Option<f64>>,
    /// Median GPU ms of the whole frame.
    pub total_ms: f64,
    /// Device memory the renderer allocated, bytes.
    pub device_bytes: u64,
}

/// Whole-frame timings of `scene` at `size` (settling skipped, every pass forced, one
/// warm-up frame, then `frames` timed ones), for the passes named in `passes`.
pub fn forced_frame_timings(
    ctx: &std::sync::Arc<vk_core::Context>,
    mut scene: Scene,
    size: (u32, u32),
    frames: usize,
    passes: &[&str],
) -> anyhow::Result<FrameRow> {
    let allocated = || ctx.allocator().generate_report().total_allocated_bytes;
    scene.sim.settle_s = 0.0;
    let hairs = scene.groom.hair_count;
    let before = allocated();
    let mut r = Renderer::new(ctx, scene, size.0, size.1)?;
    let device_bytes = allocated().saturating_sub(before);
    r.set_force_all(true);
    let dt = 1.0 / 60.0;
    r.frame(dt)?;
    let mut samples: Vec<Vec<f64>> = vec![Vec::new(); passes.len()];
    let mut totals = Vec::new();
    for _ in 0..frames {
        let timings = r.frame(dt)?;
        totals.push(timings.iter().map(|t| t.ms).sum());
        for t in &timings {
            if let Some(k) = passes.iter().position(|p| *p == t.name) {
                samples[k].push(t.ms);
            }
        }
    }
    let points = r.geometry().points_per_hair();
    Ok(FrameRow {
        hairs,
        vertices: hairs * points,
        pass_ms: samples.iter().map(|v| median(v)).collect(),
        total_ms: median(&totals).unwrap_or(0.0),
        device_bytes,
    })
}

/// The main pass's GPU time (median and least over `frames` timed frames, ms) with the hair
/// shaded from the tables and analytically, on the default scene at `size` with every pass
/// forced, after one warm-up frame each. NaN where the pass was never timed.
pub fn main_pass_ms_by_shading(
    ctx: &std::sync::Arc<vk_core::Context>,
    size: (u32, u32),
    frames: usize,
) -> anyhow::Result<Vec<(crate::scene::Shading, f64, f64)>> {
    let mut out = Vec::new();
    for &shading in crate::scene::Shading::ALL {
        let mut scene = Scene::default();
        scene.material.shading = shading;
        // The groom as built: no settling, the timing does not depend on the pose.
        scene.sim.enabled = false;
        let mut r = Renderer::new(ctx, scene, size.0, size.1)?;
        r.set_force_all(true);
        r.frame(0.0)?;
        let mut ms = Vec::with_capacity(frames);
        for _ in 0..frames {
            let t = r.frame(0.0)?;
            ms.extend(
                t.iter()
                    .filter(|p| p.name == crate::renderer::PASS_MAIN)
                    .map(|p| p.ms),
            );
        }
        let min = ms.iter().copied().reduce(f64::min).unwrap_or(f64::NAN);
        out.push((shading, median(&ms).unwrap_or(f64::NAN), min));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn super_linear_reasons_follow_what_the_work_depends_on() {
        assert!(super_linear_reason("frame: tessellate", 0.1).contains("noise floor"));
        assert!(super_linear_reason("frame: sim", 3.0).contains("fixed by the 762 guides"));
        assert!(super_linear_reason("frame: main", 40.0).contains("device limit"));
    }
}
