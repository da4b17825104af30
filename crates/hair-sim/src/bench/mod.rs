//! Benchmarks (pub fns returning rows; `nalu bench sim` calls them). [`sweep`] runs the f64
//! reference; [`gpu_sweep`] adds the GPU's time per frame for the same configurations.
//!
//! Error of a configuration: its strain (how far it is from inextensible) and its *motion
//! error*, the RMS distance of every vertex, every frame of the motion, from a converged run of
//! the same scene ([`converged_params`]: Gauss-Seidel, [`CONVERGED_ITERATIONS`] iterations at
//! [`CONVERGED_SUBSTEPS`] substeps). Strain alone cannot rank follow-the-leader, which is
//! inextensible by construction at any step; the motion error shows what its substeps buy.

pub mod pick;
pub mod style;

use std::sync::Arc;

use glam::DVec3;
use vk_core::profiler::GpuProfiler;
use vk_core::Context;

use crate::gpu::xyz_m;
use crate::metrics::{rms_distance, WindowStats};
use crate::scenes::{SceneId, SceneRunner};
use crate::{SimError, SimGpu, SimParams, SyntheticGuides};

/// Result of [`long_run`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LongRunReport {
    /// Whether every frame was finite.
    pub finite: bool,
    /// RMS distance between the final state and a plain B0 settle of the same length of rest, m.
    pub settled_rms_m: f64,
    /// Worst strain over the whole run.
    pub strain_max: f64,
}

/// T12: `duration_s` at 60 Hz of cycling head motion (shake, nod, dash out and back, spin,
/// 6 s each, easing back to rest over each slot's last second; whole slots only), then at least
/// 10 s with the head still;
/// compares with 10 s of B0 settle (same `params`).
pub fn long_run(params: SimParams, duration_s: f64, strands: usize) -> LongRunReport {
    let guides = SyntheticGuides::with_strands(strands);
    let dt = 1.0 / 60.0;
    let mut reference = SceneRunner::new(SceneId::Settle, params, &guides).expect("valid");
    reference.run_until(10.0, dt).expect("valid");

    let cycle = [SceneId::Shake, SceneId::Nod, SceneId::Dash, SceneId::Spin];
    let mut r = SceneRunner::new(SceneId::Settle, params, &guides).expect("valid");
    let mut t = 0.0;
    let mut w = WindowStats {
        finite: true,
        ..Default::default()
    };
    let mut frame = 0u64;
    // Whole 6 s slots only, so the motion ends with the head eased back to rest: cut mid-slot
    // (mid-dash, the head a metre out) the last frame jumped it home and read 77 % strain.
    let motion_s = ((duration_s - 10.0).max(0.0) / 6.0).floor() * 6.0;
    while t < duration_s - 1e-9 {
        frame += 1;
        t = frame as f64 * dt;
        let pose = if t < motion_s {
            let k = (t / 6.0).floor();
            let scene = cycle[(k as usize) % cycle.len()];
            // Each 6 s slot replays its scene from 1.5 s before its motion starts.
            let local = t - k * 6.0 + crate::scenes::MOTION_START_S - 1.5;
            let mut p = scene.head_pose(local);
            if scene == SceneId::Dash && local > crate::scenes::MOTION_START_S + 2.0 {
                // Dash back to the start so the head ends where it began.
                p = SceneId::Dash.head_pose(crate::scenes::MOTION_START_S + 4.1 - local + 2.0);
            }
            // The head eases back to rest over each slot's last second, so the next scene
            // starts from where it is: without this the head jumped up to 34 degrees in one
            // frame between slots, a whip no scene asks for (max strain 77 % over the hour).
            let into_slot = t - k * 6.0;
            if into_slot > 5.0 {
                let x = (into_slot - 5.0).min(1.0);
                let w = x * x * (3.0 - 2.0 * x);
                p = crate::HeadPose::interpolate(&p, &crate::HeadPose::IDENTITY, w);
            }
            p
        } else {
            crate::HeadPose::IDENTITY
        };
        r.sim.advance(dt, pose).expect("valid pose");
        let s = crate::metrics::measure(&r.sim, t);
        w.finite &= s.finite;
        w.strain_max = w.strain_max.max(s.strain_max);
    }
    LongRunReport {
        finite: w.finite,
        settled_rms_m: rms_distance(r.sim.positions(), reference.sim.positions()),
        strain_max: w.strain_max,
    }
}

/// One configuration of the solver sweep on one scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepRow {
    /// Scene.
    pub scene: SceneId,
    /// Solver.
    pub solver: crate::SolverKind,
    /// Constraint sweeps per internal step.
    pub iterations: u32,
    /// Internal steps per 1/60 s.
    pub substeps: u32,
    /// Head-motion transfer fraction.
    pub head_motion_transfer: f64,
    /// CPU time of the f64 reference per 1/60 s frame, ms (wall clock, single thread).
    pub cpu_ms_per_frame: f64,
    /// Largest strain from the motion start to the end of the run.
    pub strain_max: f64,
    /// Mean strain over the same window.
    pub strain_mean: f64,
    /// Largest per-frame 99th percentile strain.
    pub strain_p99: f64,
    /// Largest penetration, m.
    pub penetration_max_m: f64,
    /// Fraction of vertex-frames inside a collider.
    pub inside_fraction: f64,
    /// RMS over the motion's frames and every vertex of the distance from the converged run, m
    /// (NaN when measured without one).
    pub motion_rms_m: f64,
    /// Largest such distance, m (NaN without a converged run).
    pub motion_max_m: f64,
    /// Not dominated by another row of the same scene in (CPU time, max strain, mean strain,
    /// motion error).
    pub pareto: bool,
}

/// Every vertex's position at every frame from the motion start on.
pub type Trajectory = Vec<Vec<DVec3>>;

/// Constraint iterations of the converged run.
pub const CONVERGED_ITERATIONS: u32 = 32;
/// Substeps of the converged run (h = 1/480 s).
pub const CONVERGED_SUBSTEPS: u32 = 8;

/// The converged run's parameters: `base` with Gauss-Seidel at [`CONVERGED_ITERATIONS`] x
/// [`CONVERGED_SUBSTEPS`]: twice the sweep's finest step and iterations, where the sweep's
/// motion errors have stopped falling with iterations (they fall with the step).
pub fn converged_params(base: &SimParams) -> SimParams {
    SimParams {
        solver: crate::SolverKind::GaussSeidel,
        iterations: CONVERGED_ITERATIONS,
        substeps: CONVERGED_SUBSTEPS,
        ..*base
    }
}

/// The motion of `scene` under `params` on the synthetic cap of `strands` strands.
pub fn trajectory(scene: SceneId, params: SimParams, strands: usize, motion_s: f64) -> Trajectory {
    measure_config_cpu(scene, params, strands, motion_s, None).2
}

/// RMS and largest distance between two trajectories of the same shape, m.
pub fn trajectory_error(a: &Trajectory, b: &Trajectory) -> (f64, f64) {
    let (mut sum, mut n, mut max) = (0.0, 0usize, 0.0f64);
    for (fa, fb) in a.iter().zip(b) {
        for (p, q) in fa.iter().zip(fb) {
            let d2 = (*p - *q).length_squared();
            sum += d2;
            n += 1;
            max = max.max(d2);
        }
    }
    if n == 0 {
        (f64::NAN, f64::NAN)
    } else {
        ((sum / n as f64).sqrt(), max.sqrt())
    }
}

/// What [`sweep`] runs.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepConfig {
    /// Scenes (the SPEC asks for shake and dash).
    pub scenes: Vec<SceneId>,
    /// Solvers (DFTL runs once per substep count: it ignores iterations).
    pub solvers: Vec<crate::SolverKind>,
    /// Iteration counts.
    pub iterations: Vec<u32>,
    /// Substep counts.
    pub substeps: Vec<u32>,
    /// Strands in the synthetic cap.
    pub strands: usize,
    /// Seconds simulated after the motion starts.
    pub motion_s: f64,
    /// Parameters the sweep starts from.
    pub base: SimParams,
}

impl Default for SweepConfig {
    fn default() -> Self {
        Self {
            scenes: vec![SceneId::Shake, SceneId::Dash],
            solvers: crate::SolverKind::ALL.to_vec(),
            iterations: vec![1, 2, 4, 8, 16],
            substeps: vec![1, 2, 3, 4],
            strands: 762,
            motion_s: 1.5,
            base: SimParams::default(),
        }
    }
}

/// Runs one scene with `params` and returns its row (pareto unset; no motion error).
pub fn measure_config(scene: SceneId, params: SimParams, strands: usize, motion_s: f64) -> SweepRow {
    measure_config_cpu(scene, params, strands, motion_s, None).0
}

/// [`measure_config`] with the motion error against `converged` (a [`trajectory`] of the same
/// scene, strands and duration).
pub fn measure_config_against(
    scene: SceneId,
    params: SimParams,
    strands: usize,
    motion_s: f64,
    converged: &Trajectory,
) -> SweepRow {
    measure_config_cpu(scene, params, strands, motion_s, Some(converged)).0
}

/// [`measure_config`], also returning the runner in its final state and the trajectory.
fn measure_config_cpu(
    scene: SceneId,
    params: SimParams,
    strands: usize,
    motion_s: f64,
    converged: Option<&Trajectory>,
) -> (SweepRow, SceneRunner, Trajectory) {
    let guides = SyntheticGuides::with_strands(strands);
    let mut r = SceneRunner::new(scene, params, &guides).expect("sweep parameters are valid");
    let until = crate::scenes::MOTION_START_S + motion_s;
    let mut samples = Vec::new();
    let mut motion = Trajectory::new();
    let mut elapsed = std::time::Duration::ZERO;
    while r.time_s < until - 1e-9 {
        let start = std::time::Instant::now();
        samples.push(r.frame(1.0 / 60.0).expect("valid"));
        elapsed += start.elapsed();
        if r.time_s >= crate::scenes::MOTION_START_S - 1e-9 {
            motion.push(r.sim.positions().to_vec());
        }
    }
    let ms = elapsed.as_secs_f64() * 1e3 / samples.len().max(1) as f64;
    let w = WindowStats::over(&samples, crate::scenes::MOTION_START_S, until);
    let (motion_rms_m, motion_max_m) = match converged {
        Some(c) => trajectory_error(&motion, c),
        None => (f64::NAN, f64::NAN),
    };
    let row = SweepRow {
        scene,
        solver: params.solver,
        iterations: params.iterations,
        substeps: params.substeps,
        head_motion_transfer: params.head_motion_transfer,
        cpu_ms_per_frame: ms,
        strain_max: w.strain_max,
        strain_mean: w.strain_mean,
        strain_p99: w.strain_p99_max,
        penetration_max_m: w.penetration_max_m,
        inside_fraction: w.inside_fraction,
        motion_rms_m,
        motion_max_m,
        pareto: false,
    };
    (row, r, motion)
}

/// The (scene, parameters) pairs a sweep runs, in row order: scenes x solvers x substeps x
/// iterations (DFTL once per substep count: it ignores iterations).
pub fn configurations(config: &SweepConfig) -> Vec<(SceneId, SimParams)> {
    let mut out = Vec::new();
    for &scene in &config.scenes {
        for &solver in &config.solvers {
            for &substeps in &config.substeps {
                let iters: &[u32] = if solver == crate::SolverKind::FollowTheLeader {
                    &[1]
                } else {
                    &config.iterations
                };
                for &iterations in iters {
                    let params = SimParams {
                        solver,
                        iterations,
                        substeps,
                        ..config.base
                    };
                    out.push((scene, params));
                }
            }
        }
    }
    out
}

/// The converged trajectory of every scene of `config`.
pub fn converged_runs(config: &SweepConfig) -> Vec<(SceneId, Trajectory)> {
    config
        .scenes
        .iter()
        .map(|&s| {
            let params = converged_params(&config.base);
            (s, trajectory(s, params, config.strands, config.motion_s))
        })
        .collect()
}

/// The converged trajectory of `scene` among `runs` ([`converged_runs`]).
///
/// # Panics
/// If `runs` has no trajectory for `scene`.
pub fn converged_of(runs: &[(SceneId, Trajectory)], scene: SceneId) -> &Trajectory {
    &runs
        .iter()
        .find(|(s, _)| *s == scene)
        .expect("a converged run per scene")
        .1
}

/// The solver x iterations x substeps x scene sweep, with motion errors and Pareto marks.
pub fn sweep(config: &SweepConfig) -> Vec<SweepRow> {
    let runs = converged_runs(config);
    let mut rows: Vec<SweepRow> = configurations(config)
        .into_iter()
        .map(|(scene, params)| {
            let c = converged_of(&runs, scene);
            measure_config_against(scene, params, config.strands, config.motion_s, c)
        })
        .collect();
    mark_pareto(&mut rows);
    rows
}

/// One configuration measured on the f64 reference and timed on the GPU.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GpuSweepRow {
    /// The reference's row: strain, penetration and CPU time (its `pareto` is over CPU time).
    pub cpu: SweepRow,
    /// Mean GPU time of the `"sim"` profiler scope per 1/60 s frame, ms.
    pub gpu_ms_per_frame: f64,
    /// Median over frames of the same, ms (robust to a busy host on software renderers, where
    /// the GPU timeline runs on CPU threads).
    pub gpu_ms_median: f64,
    /// Slowest frame's GPU time, ms.
    pub gpu_ms_max: f64,
    /// RMS distance between the GPU's and the reference's final positions, m (a sanity check
    /// that the timed GPU run did the same work).
    pub gpu_cpu_rms_m: f64,
    /// Not dominated, within its scene, in (GPU time, max strain, mean strain).
    pub pareto_gpu: bool,
}

/// Runs one scene on the reference ([`measure_config`]) and on the GPU from the same initial
/// state, the GPU one submission per frame with a `"sim"` [`GpuProfiler`] scope around
/// [`crate::gpu::SoloSim`].
pub fn measure_config_gpu(
    ctx: &Arc<Context>,
    scene: SceneId,
    params: SimParams,
    strands: usize,
    motion_s: f64,
    converged: Option<&Trajectory>,
) -> Result<GpuSweepRow, SimError> {
    let (cpu, reference, _) = measure_config_cpu(scene, params, strands, motion_s, converged);
    let guides = SyntheticGuides::with_strands(strands);
    let mut r = SceneRunner::new(scene, params, &guides)?;
    let mut gpu = SimGpu::new(
        ctx,
        r.sim.strands(),
        r.sim.params(),
        r.sim.colliders(),
        scene.head_pose(0.0),
    )?;
    gpu.set_state(r.sim.positions(), r.sim.previous_positions())?;
    let mut profiler = GpuProfiler::new(ctx, 1, 1)?;
    let until = crate::scenes::MOTION_START_S + motion_s;
    let dt = 1.0 / 60.0;
    let mut frame_ms = Vec::new();
    let mut solo = crate::gpu::SoloSim::default();
    // Same time sequence as SceneRunner::run_until.
    while r.time_s < until - 1e-9 {
        r.time_s += dt;
        let pose = scene.head_pose(r.time_s);
        let mut recorded = Ok(());
        ctx.submit_and_wait(|cmd| {
            profiler.begin_frame(cmd, 0);
            recorded = profiler.scope(cmd, "sim", || {
                solo.record(ctx, cmd, &mut gpu, dt, pose).map(|_| ())
            });
            Ok(())
        })?;
        recorded?;
        let ms: f64 = profiler
            .resolve(0)?
            .iter()
            .filter(|t| t.name == "sim")
            .map(|t| t.ms)
            .sum();
        frame_ms.push(ms);
    }
    let final_gpu = xyz_m(&gpu.download_positions()?);
    let mean = frame_ms.iter().sum::<f64>() / frame_ms.len().max(1) as f64;
    let max = frame_ms.iter().cloned().fold(0.0, f64::max);
    let median = vk_core::profiler::median(&frame_ms).unwrap_or(0.0);
    Ok(GpuSweepRow {
        cpu,
        gpu_ms_per_frame: mean,
        gpu_ms_median: median,
        gpu_ms_max: max,
        gpu_cpu_rms_m: rms_distance(&final_gpu, reference.sim.positions()),
        pareto_gpu: false,
    })
}

/// Where [`gpu_sweep`] is: about to measure configuration `index` of `count`.
#[derive(Debug, Clone, Copy)]
pub enum SweepProgress<'a> {
    /// The converged runs the motion error is measured against are being made.
    Converging,
    /// Configuration `index` (0-based) of `count`: `scene` with `params`.
    Measuring {
        /// 0-based index of the configuration.
        index: usize,
        /// Configurations in the sweep.
        count: usize,
        /// Its scene.
        scene: SceneId,
        /// Its parameters.
        params: &'a SimParams,
    },
}

/// [`sweep`] with GPU timing: every configuration of `config` on the reference and on the GPU,
/// with Pareto marks over CPU time (`cpu.pareto`) and over GPU time (`pareto_gpu`). `progress`
/// hears each step before it starts (a long sweep shows where it is).
pub fn gpu_sweep(
    ctx: &Arc<Context>,
    config: &SweepConfig,
    mut progress: impl FnMut(SweepProgress<'_>),
) -> Result<Vec<GpuSweepRow>, SimError> {
    progress(SweepProgress::Converging);
    let runs = converged_runs(config);
    let configs = configurations(config);
    let count = configs.len();
    let mut rows = configs
        .into_iter()
        .enumerate()
        .map(|(index, (scene, params))| {
            progress(SweepProgress::Measuring {
                index,
                count,
                scene,
                params: &params,
            });
            let c = converged_of(&runs, scene);
            measure_config_gpu(ctx, scene, params, config.strands, config.motion_s, Some(c))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut cpu: Vec<SweepRow> = rows.iter().map(|r| r.cpu).collect();
    mark_pareto(&mut cpu);
    // The same dominance test with the GPU time in the time slot.
    let mut by_gpu: Vec<SweepRow> = rows
        .iter()
        .map(|r| SweepRow {
            cpu_ms_per_frame: r.gpu_ms_per_frame,
            ..r.cpu
        })
        .collect();
    mark_pareto(&mut by_gpu);
    for ((row, c), g) in rows.iter_mut().zip(cpu).zip(by_gpu) {
        row.cpu.pareto = c.pareto;
        row.pareto_gpu = g.pareto;
    }
    Ok(rows)
}

/// Marks rows not dominated, within their scene, in (CPU time, max strain, mean strain, motion
/// RMS error): a row is dominated when another is no worse in all four and better in one. A row
/// without a motion error (NaN) counts it as 0.
pub fn mark_pareto(rows: &mut [SweepRow]) {
    let key = |r: &SweepRow| {
        let motion = if r.motion_rms_m.is_nan() {
            0.0
        } else {
            r.motion_rms_m
        };
        [r.cpu_ms_per_frame, r.strain_max, r.strain_mean, motion]
    };
    let scenes = pick::distinct(rows.iter().map(|r| r.scene));
    for scene in scenes {
        let members: Vec<usize> = (0..rows.len()).filter(|&i| rows[i].scene == scene).collect();
        let keys: Vec<[f64; 4]> = members.iter().map(|&i| key(&rows[i])).collect();
        for (&i, on_front) in members.iter().zip(vk_core::profiler::pareto_front(&keys)) {
            rows[i].pareto = on_front;
        }
    }
}

/// Dash strain against head-motion transfer (0 = no mitigation), default solver.
pub fn transfer_sweep(strands: usize, fractions: &[f64]) -> Vec<SweepRow> {
    fractions
        .iter()
        .map(|&s| {
            let params = SimParams {
                head_motion_transfer: s,
                ..SimParams::default()
            };
            measure_config(SceneId::Dash, params, strands, 1.5)
        })
        .collect()
}

#[cfg(test)]
mod tests;

/// Frames [`collision_cost`] runs before timing (the hair falls onto the bumps).
pub const COLLISION_COST_WARMUP_FRAMES: usize = 10;

/// One size of the collision-cost sweep ([`collision_cost`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CollisionCostRow {
    /// Strands of the synthetic cap (7 vertices each).
    pub strands: usize,
    /// Colliders: the cap's two spheres and its bumps.
    pub colliders: usize,
    /// Whether the broadphase grid was used (else every collider is tested).
    pub broadphase: bool,
    /// Median wall-clock ms of one 1/60 s frame (4 internal steps), submitted and waited for
    /// (lavapipe's compute timestamps are unreliable, so the wall clock is the measure).
    pub wall_ms: f64,
    /// Colliders the grid lists per cell, on average (what a vertex inside it tests).
    pub listed_per_cell: f64,
}

impl CollisionCostRow {
    /// Wall ns per simulated vertex and frame.
    pub fn ns_per_vertex(&self) -> f64 {
        self.wall_ms * 1e6 / (self.strands * SyntheticGuides::default().vertices_per_strand) as f64
    }
}

/// The synthetic cap with `strands` strands (no shape force) draped on its scalp with `bumps` extra spheres
/// ([`SyntheticGuides::colliders_with_bumps`]), nodding: `frames` frames timed after
/// [`COLLISION_COST_WARMUP_FRAMES`], with or without the broadphase.
pub fn collision_cost(
    ctx: &Arc<Context>,
    strands: usize,
    bumps: usize,
    broadphase: bool,
    frames: usize,
) -> Result<CollisionCostRow, SimError> {
    let cap = SyntheticGuides::with_strands(strands);
    let run = timed_cap_run(ctx, &cap, bumps, broadphase, crate::SimLayout::PerStrand, frames)?;
    Ok(CollisionCostRow {
        strands,
        colliders: run.colliders,
        broadphase,
        wall_ms: run.wall_ms,
        listed_per_cell: run.listed_per_cell,
    })
}

/// One run of the layout sweep ([`layout_cost`]).
#[derive(Debug, Clone, PartialEq)]
pub struct LayoutCostRow {
    /// Strands of the synthetic cap.
    pub strands: usize,
    /// Vertices per strand.
    pub vertices_per_strand: usize,
    /// How the step's invocations map onto the strands.
    pub layout: crate::SimLayout,
    /// Median wall-clock ms of one 1/60 s frame, submitted and waited for.
    pub wall_ms: f64,
    /// Largest distance of any vertex from the per-strand layout's after the run, m (0: the
    /// same result).
    pub max_diff_from_per_strand_m: f64,
}

impl LayoutCostRow {
    /// Wall ns per simulated vertex and frame.
    pub fn ns_per_vertex(&self) -> f64 {
        self.wall_ms * 1e6 / (self.strands * self.vertices_per_strand) as f64
    }
}

/// The synthetic cap of `strands` x `vertices` (1 cm segments) on its 16 colliders, nodding,
/// in each layout: `frames` frames timed after the warm-up; the vertex-lane run's final state
/// against the per-strand run's.
pub fn layout_cost(
    ctx: &Arc<Context>,
    strands: usize,
    vertices: usize,
    frames: usize,
) -> Result<Vec<LayoutCostRow>, SimError> {
    let cap = SyntheticGuides {
        vertices_per_strand: vertices,
        segment_length_m: 0.01,
        ..SyntheticGuides::with_strands(strands)
    };
    let mut rows = Vec::new();
    let mut baseline: Option<Vec<[f32; 4]>> = None;
    for layout in [crate::SimLayout::PerStrand, crate::SimLayout::VertexLanes] {
        let run = timed_cap_run(ctx, &cap, 14, true, layout, frames)?;
        let diff = baseline.as_ref().map_or(0.0, |b| {
            b.iter()
                .zip(&run.positions)
                .map(|(a, c)| (0..3).map(|k| f64::from(a[k] - c[k]).powi(2)).sum::<f64>().sqrt())
                .fold(0.0, f64::max)
        });
        if baseline.is_none() {
            baseline = Some(run.positions.clone());
        }
        rows.push(LayoutCostRow {
            strands,
            vertices_per_strand: vertices,
            layout,
            wall_ms: run.wall_ms,
            max_diff_from_per_strand_m: diff,
        });
    }
    Ok(rows)
}

/// What [`timed_cap_run`] measured.
struct CapRun {
    colliders: usize,
    wall_ms: f64,
    listed_per_cell: f64,
    positions: Vec<[f32; 4]>,
}

/// `cap` (no shape force) draped on its scalp with `bumps` extra spheres, nodding, in `layout`:
/// `frames` frames timed after [`COLLISION_COST_WARMUP_FRAMES`].
fn timed_cap_run(
    ctx: &Arc<Context>,
    cap: &SyntheticGuides,
    bumps: usize,
    broadphase: bool,
    layout: crate::SimLayout,
    frames: usize,
) -> Result<CapRun, SimError> {
    let colliders: Vec<crate::EllipsoidCollider> = cap
        .colliders_with_bumps(bumps)
        .into_iter()
        .map(Into::into)
        .collect();
    // No shape force: the hair falls onto the bumps and rests there, in contact.
    let params = SimParams {
        shape_stiffness_root_per_s2: 0.0,
        shape_stiffness_tip_per_s2: 0.0,
        ..SimParams::default()
    };
    let scene = SceneId::Nod;
    let mut sim = SimGpu::new(ctx, &cap.strand_set(), &params, &colliders, scene.head_pose(0.0))?;
    sim.set_broadphase(broadphase);
    sim.set_layout(layout)?;
    let frame_s = 1.0 / 60.0;
    let mut wall = Vec::with_capacity(frames);
    let mut solo = crate::gpu::SoloSim::default();
    for f in 0..COLLISION_COST_WARMUP_FRAMES + frames {
        let pose = scene.head_pose(f as f64 * frame_s);
        let t = std::time::Instant::now();
        let mut out = Ok(());
        ctx.submit_and_wait(|cmd| {
            out = solo.record(ctx, cmd, &mut sim, frame_s, pose).map(|_| ());
            Ok(())
        })?;
        out?;
        if f >= COLLISION_COST_WARMUP_FRAMES {
            wall.push(t.elapsed().as_secs_f64() * 1e3);
        }
    }
    Ok(CapRun {
        colliders: colliders.len(),
        wall_ms: vk_core::profiler::median(&wall).unwrap_or(f64::NAN),
        listed_per_cell: sim.broadphase_listed_per_cell(),
        positions: sim.download_positions()?,
    })
}
