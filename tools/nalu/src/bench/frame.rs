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

use super::output::{Cell, SweepReport, Table};
use super::BenchEnv;
use hair_engine::bench::{
    frame_cases, timed_passes, FrameBench, FrameCase, MAX_FRAMES_TO_REST, SETTLED_BAR, SETTLE_AFTER_SHAKE_S,
};
use hair_engine::renderer::PASS_MAIN;
use hair_engine::scene::Scene;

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
            ("dynamic isolated ms", "dynamic_isolated_ms"),
            ("forced isolated ms", "forced_isolated_ms"),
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
            Cell::Fixed(dynamic.isolated_ms[k], 3),
            Cell::Fixed(forced.isolated_ms[k], 3),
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
            Cell::Missing,
            Cell::Missing,
        ]);
    }
    table.push(vec![
        Cell::text("isolated sum (wall)"),
        Cell::Fixed(dynamic.isolated_sum_ms, 3),
        Cell::Fixed(settled.isolated_sum_ms, 3),
        Cell::Fixed(orbit.isolated_sum_ms, 3),
        Cell::Fixed(forced.isolated_sum_ms, 3),
        Cell::Missing,
        Cell::Missing,
        Cell::opt(ratio(settled.isolated_sum_ms, dynamic.isolated_sum_ms), 3),
        Cell::opt(ratio(orbit.isolated_sum_ms, dynamic.isolated_sum_ms), 3),
        Cell::opt(ratio(forced.isolated_sum_ms, dynamic.isolated_sum_ms), 3),
        Cell::Missing,
        Cell::Missing,
    ]);
    let gpu_ratio = settled.gpu_ms / dynamic.gpu_ms.max(1e-9);
    let main_k = timed_passes().iter().position(|&p| p == PASS_MAIN).unwrap_or(0);
    let main_share = dynamic.pass_ms[main_k] / dynamic.gpu_ms.max(1e-9);
    let verdict = if gpu_ratio <= SETTLED_BAR {
        format!("meets the bar (<= {SETTLED_BAR})")
    } else {
        format!("misses the bar (<= {SETTLED_BAR})")
    };
    let check = |c: &FrameCase| c.isolated_sum_ms / c.wall_ms.max(1e-9);
    let isolated_note = format!(
        "{}: per-pass costs to trust: each pass of {} more frames per case in its own submission \
         (`nalu profile --isolate`); the isolated sum over the frame's wall time: dynamic {:.2}, \
         forced {:.2} (within 10 % is the check; an isolated pass pays its own submission and wait)",
        bench.label,
        hair_engine::bench::ISOLATED_FRAMES,
        check(dynamic),
        check(forced)
    );
    let mut notes = vec![
        isolated_note,
        format!(
            "{}: settled / dynamic GPU frame time {gpu_ratio:.3}, {verdict}; wall clock {:.3} (an \
         empty submission and its wait). With the hair at rest and the camera orbiting, only \
         the main pass (and interpolation of hairs coming into view) runs: orbit / dynamic \
         {:.3} GPU, the main pass being {:.0} % of the dynamic frame",
            bench.label,
            settled.wall_ms / dynamic.wall_ms.max(1e-9),
            orbit.gpu_ms / dynamic.gpu_ms.max(1e-9),
            100.0 * main_share
        ),
    ];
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
