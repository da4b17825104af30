//! `nalu bench frame`: what the frame's skipping saves. Four frames of the default scene, per
//! pass (GPU timestamps, median over the measured frames; a skipped pass counts 0 ms):
//! - **dynamic**: the head shakes (motion preset `shake`), so every pass that follows the hair
//!   runs every frame;
//! - **settled**: the head is still and the hair has come to rest, so only what the scene
//!   needs runs: nothing, the image is last frame's;
//! - **orbit**: the hair at rest while the camera turns 0.5 degrees a frame: the main pass
//!   redraws (and interpolation writes hairs that come into view);
//! - **forced**: the same settled scene with every pass forced (`Renderer::set_force_all`), the
//!   cost the skipping avoids.
//!
//! The bar: a settled frame costs at most a quarter of a dynamic one.

use std::time::Instant;

use anyhow::Context as _;

use super::output::{Cell, SweepReport, Table};
use super::BenchEnv;
use hair_engine::renderer::{Renderer, ALL_PASSES, PASS_HOST_READ, PASS_MAIN};
use hair_engine::scene::Scene;

/// The bar on settled / dynamic frame time.
pub const SETTLED_BAR: f64 = 0.25;

/// Frames the still scene may take, after [`SETTLE_AFTER_SHAKE_S`] of simulation, to come to
/// rest.
const MAX_FRAMES_TO_REST: usize = 120;

/// Camera turn per frame in the orbit case, degrees.
const ORBIT_DEG_PER_FRAME: f32 = 0.5;

/// Simulated (not rendered) seconds between stopping the head and looking for rest.
const SETTLE_AFTER_SHAKE_S: f64 = 10.0;

/// Per-pass medians of one way of running the frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameCase {
    /// `dynamic`, `settled`, `orbit` or `forced`.
    pub name: &'static str,
    /// Median GPU ms per pass, in [`ALL_PASSES`] order without the untimed host-read pass.
    pub pass_ms: Vec<f64>,
    /// How many of the measured frames ran each pass.
    pub pass_ran: Vec<usize>,
    /// Median over frames of the sum of the passes' GPU ms.
    pub gpu_ms: f64,
    /// Median wall-clock ms of `Renderer::frame` (CPU work, submission and wait).
    pub wall_ms: f64,
}

/// The timed passes (every pass but the empty host-read barrier pass).
pub fn timed_passes() -> Vec<&'static str> {
    ALL_PASSES
        .iter()
        .copied()
        .filter(|&p| p != PASS_HOST_READ)
        .collect()
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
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
    Ok(FrameCase {
        name,
        pass_ms: per_pass.into_iter().map(median).collect(),
        pass_ran: ran,
        gpu_ms: median(gpu),
        wall_ms: median(wall),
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
    shake.motion.preset = hair_engine::scene::MotionPreset::Shake;
    let mut r = Renderer::new(ctx, shake, width, height).context("frame bench scene")?;
    r.settle(scene.sim.settle_s)?;
    // Warm-up: pipelines compiled, the head already moving.
    for _ in 0..3 {
        r.frame(dt)?;
    }
    let dynamic = measure("dynamic", &mut r, frames, dt)?;

    // The head stops where it is; the hair swings out and comes to rest.
    let mut still = r.scene.clone();
    still.motion.preset = hair_engine::scene::MotionPreset::None;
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
        r.apply_scene(s)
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

/// The table and notes of one [`FrameBench`].
fn report(bench: &FrameBench, width: u32, height: u32, frames: usize, stem: &str) -> (Table, Vec<String>) {
    let [dynamic, settled, orbit, forced] = &bench.cases;
    let ratio = |a: f64, b: f64| if b > 0.0 { Some(a / b) } else { None };
    let mut table = Table::new(
        format!(
            "Frame cost by pass, {}, {width}x{height}, median of {frames} frames (GPU ms; skipped = 0)",
            bench.label
        ),
        stem,
        &[
            ("pass", "pass"),
            ("dynamic ms", "dynamic_ms"),
            ("settled ms", "settled_ms"),
            ("orbit ms", "orbit_ms"),
            ("forced ms", "forced_ms"),
            ("settled ran", "settled_ran_frames"),
            ("orbit ran", "orbit_ran_frames"),
            ("settled / dynamic", "settled_over_dynamic"),
            ("orbit / dynamic", "orbit_over_dynamic"),
            ("forced / dynamic", "forced_over_dynamic"),
        ],
    );
    for (k, p) in timed_passes().iter().enumerate() {
        table.push(vec![
            Cell::text(*p),
            Cell::Fixed(dynamic.pass_ms[k], 3),
            Cell::Fixed(settled.pass_ms[k], 3),
            Cell::Fixed(orbit.pass_ms[k], 3),
            Cell::Fixed(forced.pass_ms[k], 3),
            Cell::text(format!("{}/{frames}", settled.pass_ran[k])),
            Cell::text(format!("{}/{frames}", orbit.pass_ran[k])),
            Cell::opt(ratio(settled.pass_ms[k], dynamic.pass_ms[k]), 3),
            Cell::opt(ratio(orbit.pass_ms[k], dynamic.pass_ms[k]), 3),
            Cell::opt(ratio(forced.pass_ms[k], dynamic.pass_ms[k]), 3),
        ]);
    }
    type Pick = fn(&FrameCase) -> f64;
    let totals: [(&str, Pick); 2] = [
        ("frame total (GPU)", |c| c.gpu_ms),
        ("frame wall clock", |c| c.wall_ms),
    ];
    for (label, pick) in totals {
        table.push(vec![
            Cell::text(label),
            Cell::Fixed(pick(dynamic), 3),
            Cell::Fixed(pick(settled), 3),
            Cell::Fixed(pick(orbit), 3),
            Cell::Fixed(pick(forced), 3),
            Cell::Missing,
            Cell::Missing,
            Cell::opt(ratio(pick(settled), pick(dynamic)), 3),
            Cell::opt(ratio(pick(orbit), pick(dynamic)), 3),
            Cell::opt(ratio(pick(forced), pick(dynamic)), 3),
        ]);
    }
    let gpu_ratio = settled.gpu_ms / dynamic.gpu_ms.max(1e-9);
    let main_k = timed_passes().iter().position(|&p| p == PASS_MAIN).unwrap_or(0);
    let main_share = dynamic.pass_ms[main_k] / dynamic.gpu_ms.max(1e-9);
    let verdict = if gpu_ratio <= SETTLED_BAR {
        format!("meets the bar (<= {SETTLED_BAR})")
    } else {
        format!("misses the bar (<= {SETTLED_BAR})")
    };
    let mut notes = vec![format!(
        "{}: settled / dynamic GPU frame time {gpu_ratio:.3}, {verdict}; wall clock {:.3} (an \
         empty submission and its wait). With the hair at rest and the camera orbiting, only \
         the main pass (and interpolation of hairs coming into view) runs: orbit / dynamic \
         {:.3} GPU, the main pass being {:.0} % of the dynamic frame",
        bench.label,
        settled.wall_ms / dynamic.wall_ms.max(1e-9),
        orbit.gpu_ms / dynamic.gpu_ms.max(1e-9),
        100.0 * main_share
    )];
    notes.push(match bench.frames_to_rest {
        Some(n) => format!(
            "{}: at rest {n} frames after {SETTLE_AFTER_SHAKE_S} s of settling (last speed {:.2e} m/s; \
             rest: below {:.0e} m/s for {} frames); {} of {} render hairs culled",
            bench.label,
            bench.last_speed_mps.unwrap_or(f64::NAN),
            hair_engine::renderer::REST_SPEED_MPS,
            hair_engine::renderer::REST_FRAMES,
            bench.culled_hairs,
            bench.hairs
        ),
        None => format!(
            "{}: the hair never came to rest ({MAX_FRAMES_TO_REST} frames after {SETTLE_AFTER_SHAKE_S} s \
             of settling it still moved at {:.2e} m/s, rest needs < {:.0e} m/s): the simulation stays \
             awake, so \"settled\" is a still head with moving hair",
            bench.label,
            bench.last_speed_mps.unwrap_or(f64::NAN),
            hair_engine::renderer::REST_SPEED_MPS
        ),
    });
    (table, notes)
}

/// Runs the benchmark: the default scene and, if its hair does not come to rest, the same
/// scene without gravity (whose hair rests in its combed shape), so the skipping is measured
/// either way.
pub fn run(env: &BenchEnv) -> anyhow::Result<SweepReport> {
    let (width, height, frames) = if env.quick { (160, 120, 5) } else { (640, 480, 30) };
    let spinner = env.spinner("frame", "dynamic, settled and forced frames");
    let base = Scene::default();
    let mut benches = vec![frame_cases(
        &env.ctx,
        "default scene",
        &base,
        width,
        height,
        frames,
    )?];
    if benches[0].frames_to_rest.is_none() {
        let mut resting = base.clone();
        resting.sim.gravity_mps2 = [0.0; 3];
        benches.push(frame_cases(
            &env.ctx,
            "no gravity",
            &resting,
            width,
            height,
            frames,
        )?);
    }
    spinner.finish_and_clear();
    let mut tables = Vec::new();
    let mut notes = vec![format!("device: {}", env.ctx.info().name)];
    for (k, b) in benches.iter().enumerate() {
        let stem = if k == 0 {
            "frame_passes"
        } else {
            "frame_passes_no_gravity"
        };
        let (t, n) = report(b, width, height, frames, stem);
        tables.push(t);
        notes.extend(n);
    }
    notes.push(
        "settled: sim sleeps (hair at rest), tessellation, interpolation and the read-back follow \
         the guides, the tables the material, the opacity maps hair, light and head pose, the main \
         pass its inputs (camera, light, material, hair, maps); forced: every pass, no culling"
            .into(),
    );
    Ok(SweepReport {
        name: "frame".into(),
        tables,
        plots: Vec::new(),
        notes,
    })
}
