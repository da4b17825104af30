//! The GPU simulation: owns the state and rest buffers of `shaders/sim/step.comp` and its pipeline,
//! and records one frame's internal steps. The steps come from the same [`FrameClock`] as the f64
//! reference ([`crate::Simulator64`]), so for equal inputs both run identical step sequences and
//! differ only by f32 rounding.
//!
//! Buffers (see [`crate::layout`] for the element layouts), all named `hair-sim ...`:
//! positions and previous positions (vec4 per vertex, guide-major, world space m), rest lengths,
//! root rest data, rest positions (the shape targets), colliders, the Gauss-Seidel/XPBD multiplier scratch, and a ring of
//! [`STEP_BUFFER_SLOTS`] host-visible step buffers of [`SimGpu::step_capacity`] `SimStep`s each.

use std::sync::Arc;

use bytemuck::Zeroable;
use glam::DVec3;
use vk_core::access::AccessType;
use vk_core::graph::{access as graph_access, FrameGraph, PassScope, Use};
use vk_core::pipeline::{Bound, ComputePipeline};
use vk_core::{vk, Buffer, Context, MemoryLocation};

use crate::broadphase::ColliderGrid;
use crate::simulator::check_state;
use crate::{
    gpu_colliders, EllipsoidCollider, FrameClock, FramePlan, GpuCollider, HeadPose, SimError, SimLayout,
    SimParams, SimPush, SimStepUniforms, Simulator64, StrandSet, FLAG_ALL_COLLIDERS, SIM_BINDINGS,
};

/// Step buffers in the ring. [`SimGpu::record`] writes slot `n % STEP_BUFFER_SLOTS` for its
/// n-th non-empty frame from the host while recording, so the GPU must have finished the frame
/// recorded `STEP_BUFFER_SLOTS` non-empty frames earlier (two frames in flight at most; at most
/// two frames recorded into one command buffer).
pub const STEP_BUFFER_SLOTS: usize = 2;

/// The state buffers every dispatch reads and writes ([`SimGpu::state_buffers`]).
pub const STATE_BUFFERS: usize = 3;

/// The GPU hair simulation of one guide set.
pub struct SimGpu {
    ctx: Arc<Context>,
    strands: StrandSet,
    params: SimParams,
    colliders: Vec<EllipsoidCollider>,
    clock: FrameClock,
    pipeline: ComputePipeline,
    positions: Buffer,
    prev_positions: Buffer,
    rest_lengths: Buffer,
    roots: Buffer,
    rest_positions: Buffer,
    collider_buffer: Buffer,
    grid_buffer: Buffer,
    /// [`ColliderGrid::mean_per_cell`] of the grid in `grid_buffer`.
    grid_listed_per_cell: f64,
    /// Whether the contacts test only the vertex's broadphase cell (else every collider).
    broadphase: bool,
    /// How the pipeline's invocations map onto the strands.
    layout: SimLayout,
    xpbd_lambda: Buffer,
    steps: Vec<Buffer>,
    next_slot: usize,
    step_capacity: usize,
    strand_count: u32,
    vertices_per_strand: u32,
}

/// `step.comp` specialised for `layout` and strands of `vertices_per_strand`.
fn step_pipeline(
    ctx: &Arc<Context>,
    layout: SimLayout,
    vertices_per_strand: u32,
) -> Result<ComputePipeline, SimError> {
    Ok(ComputePipeline::new(
        ctx,
        "hair-sim step",
        crate::shaders::STEP_COMP,
        SIM_BINDINGS,
        std::mem::size_of::<SimPush>() as u32,
        &layout.spec_constants(vertices_per_strand),
    )?)
}

fn to_u32(what: &'static str, count: usize) -> Result<u32, SimError> {
    u32::try_from(count).map_err(|_| SimError::TooLarge { what, count })
}

impl SimGpu {
    /// How a frame ([`Self::record`]) uses the guide positions (read and written by
    /// every step), for a frame graph's declaration.
    pub const POSITIONS_ACCESS: AccessType = AccessType::ComputeShaderWrite;

    /// Most internal steps one frame can plan with `params`: the fixed policy's cap (or the
    /// variable policies' substeps), plus one teleport step.
    pub fn step_capacity(params: &SimParams) -> usize {
        params.max_steps_per_frame().max(params.substeps.max(1)) as usize + 1
    }

    /// Uploads the rest data and the rest shape carried by the head at `pose` (zero velocity),
    /// and builds the pipeline. Validates like [`crate::Simulator64::new`]; `colliders` are
    /// spheres ([`crate::Collider`]) or [`EllipsoidCollider`]s in head space. Submits and waits.
    pub fn new<C: Into<EllipsoidCollider> + Copy>(
        ctx: &Arc<Context>,
        strands: &StrandSet,
        params: &SimParams,
        colliders: &[C],
        pose: HeadPose,
    ) -> Result<Self, SimError> {
        params.validate()?;
        let colliders: Vec<EllipsoidCollider> = colliders.iter().map(|c| (*c).into()).collect();
        EllipsoidCollider::validate_all(&colliders)?;
        let pose = pose.validated()?;
        let strand_count = to_u32("strand_count", strands.strand_count())?;
        let vertices_per_strand = to_u32("vertices_per_strand", strands.vertices_per_strand())?;
        let vec4_bytes = strands.vertex_count() as u64 * 16;
        if vec4_bytes > u64::from(ctx.info().max_storage_buffer_range) {
            return Err(SimError::TooLarge {
                what: "vertex_count (positions exceed maxStorageBufferRange)",
                count: strands.vertex_count(),
            });
        }
        to_u32("collider_count", colliders.len())?;

        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        let rest = strands.rest_state_world_m(&pose);
        let (pos, prev) = strands.gpu_state(&rest, &rest);
        // from_slice adds TRANSFER_SRC | TRANSFER_DST: positions are read back by tests and
        // rewritten by resets.
        let positions = Buffer::from_slice(ctx, "hair-sim positions", storage, &pos)?;
        let prev_positions = Buffer::from_slice(ctx, "hair-sim prev positions", storage, &prev)?;
        let rest_lengths =
            Buffer::from_slice(ctx, "hair-sim rest lengths", storage, &strands.gpu_rest_lengths())?;
        let roots = Buffer::from_slice(ctx, "hair-sim root rest", storage, &strands.gpu_root_rest())?;
        let rest_positions = Buffer::from_slice(
            ctx,
            "hair-sim rest positions",
            storage,
            &strands.gpu_rest_positions(),
        )?;
        let mut packed = gpu_colliders(&colliders);
        if packed.is_empty() {
            // A zero-sized descriptor range is invalid; collider_count 0 keeps this unread.
            packed.push(GpuCollider::zeroed());
        }
        let collider_buffer = Buffer::from_slice(ctx, "hair-sim colliders", storage, &packed)?;
        let grid = ColliderGrid::new(&colliders, crate::kernel::contact_reach_m(params));
        let grid_buffer = Buffer::from_slice(ctx, "hair-sim collider grid", storage, &grid.gpu_words())?;
        let grid_listed_per_cell = grid.mean_per_cell();
        let xpbd_lambda = Buffer::new(
            ctx,
            "hair-sim lambda scratch",
            strands.vertex_count() as u64 * 4,
            storage,
            MemoryLocation::GpuOnly,
        )?;
        let step_capacity = Self::step_capacity(params);
        let steps = (0..STEP_BUFFER_SLOTS)
            .map(|k| {
                Buffer::new(
                    ctx,
                    &format!("hair-sim steps {k}"),
                    (step_capacity * std::mem::size_of::<SimStepUniforms>()) as u64,
                    storage,
                    MemoryLocation::CpuToGpu,
                )
            })
            .collect::<vk_core::Result<Vec<_>>>()?;
        let pipeline = step_pipeline(ctx, SimLayout::default(), vertices_per_strand)?;
        Ok(Self {
            ctx: Arc::clone(ctx),
            strands: strands.clone(),
            params: *params,
            colliders,
            clock: FrameClock::new(pose, params),
            pipeline,
            positions,
            prev_positions,
            rest_lengths,
            roots,
            rest_positions,
            collider_buffer,
            grid_buffer,
            grid_listed_per_cell,
            broadphase: true,
            layout: SimLayout::default(),
            xpbd_lambda,
            steps,
            next_slot: 0,
            step_capacity,
            strand_count,
            vertices_per_strand,
        })
    }

    /// A GPU simulation continuing exactly where `reference` stands: same rest data, parameters,
    /// colliders, state (rounded to f32) and frame clock, so both plan identical steps from here.
    /// Lets a test (or a loader that pre-settles hair on the CPU) start the GPU from any state.
    pub fn from_reference(ctx: &Arc<Context>, reference: &Simulator64) -> Result<Self, SimError> {
        let mut gpu = Self::new(
            ctx,
            reference.strands(),
            reference.params(),
            reference.colliders(),
            reference.clock().pose(),
        )?;
        gpu.set_state(reference.positions(), reference.previous_positions())?;
        gpu.clock = reference.clock().clone();
        Ok(gpu)
    }

    /// Explicit reset (e.g. after a teleport the caller knows of): every strand back to its rest
    /// shape carried by the head at `pose`, zero velocity, no time pending, as
    /// [`crate::Simulator64::reset`]. Not recorded: uploads through its own submission and waits,
    /// ending with a barrier to every later access; call it between frames, not between a
    /// `record` and the submission of that command buffer.
    pub fn reset(&mut self, pose: HeadPose) -> Result<(), SimError> {
        let pose = pose.validated()?;
        let rest = self.strands.rest_state_world_m(&pose);
        self.upload_state(&rest, &rest)?;
        self.clock.reset_pose(pose);
        Ok(())
    }

    /// Replaces the state (world space, m), as [`crate::Simulator64::set_state`]; the clock is
    /// untouched. Submits and waits like [`SimGpu::reset`].
    pub fn set_state(&mut self, positions: &[DVec3], previous: &[DVec3]) -> Result<(), SimError> {
        check_state(&self.strands, positions, previous)?;
        self.upload_state(positions, previous)
    }

    fn upload_state(&mut self, positions: &[DVec3], previous: &[DVec3]) -> Result<(), SimError> {
        let (pos, prev) = self.strands.gpu_state(positions, previous);
        self.positions.upload(bytemuck::cast_slice(&pos))?;
        self.prev_positions.upload(bytemuck::cast_slice(&prev))?;
        Ok(())
    }

    /// Plans one frame of `dt_s` seconds ending with the head at `pose` (the reference's time
    /// policy, [`FrameClock::plan_frame`]), writes every step's [`SimStepUniforms`] into the next
    /// step-buffer slot from the host, and records one dispatch of
    /// `vk_core::group_count(strand_count, 64)` groups per step. Returns the plan (empty, with
    /// nothing recorded, for `dt_s <= 0` or NaN).
    ///
    /// Accesses, in order:
    /// - before the first dispatch: nothing; the frame graph orders the three state buffers
    ///   ([`Self::state_buffers`]) before the pass, each in [`Self::POSITIONS_ACCESS`] (a
    ///   caller without a frame records through [`SoloSim`]);
    /// - every dispatch: positions, previous positions, lambda scratch `ComputeShaderWrite`
    ///   (read-modify-write); rest lengths, roots, colliders, the step slot, rest positions
    ///   `ComputeShaderReadOther`;
    /// - between consecutive dispatches: the three state buffers again in
    ///   [`Self::POSITIONS_ACCESS`], through the pass's [`PassScope::sync`] (the graph derives the
    ///   write -> write barrier);
    /// - nothing after the last dispatch: positions' last access is `ComputeShaderWrite`, and a
    ///   reader (tessellation: `ComputeShaderReadOther`) places its barrier from it.
    ///
    /// The read-only buffers were uploaded before `new` returned; the step slot is written by the
    /// host before submission (see [`STEP_BUFFER_SLOTS`] for the frames-in-flight contract).
    pub fn record(
        &mut self,
        pass: &mut PassScope<'_>,
        dt_s: f64,
        pose: HeadPose,
    ) -> Result<FramePlan, SimError> {
        self.record_steps(pass, dt_s, pose)
    }

    /// What every step does to the state buffers, for a frame graph.
    pub fn state_uses(&self) -> Vec<Use> {
        self.state_buffers()
            .map(|b| graph_access(b, Self::POSITIONS_ACCESS))
            .to_vec()
    }

    /// The buffers every step reads and writes: positions, previous positions and the XPBD
    /// lambda scratch (a frame graph declares all three, see [`Self::record`]).
    pub fn state_buffers(&self) -> [&Buffer; STATE_BUFFERS] {
        [&self.positions, &self.prev_positions, &self.xpbd_lambda]
    }

    fn record_steps(
        &mut self,
        pass: &mut PassScope<'_>,
        dt_s: f64,
        pose: HeadPose,
    ) -> Result<FramePlan, SimError> {
        let pose = pose.validated()?;
        // The clock advances only once the frame is recorded, so a failed call changes nothing.
        let mut clock = self.clock.clone();
        let plan = clock.plan_frame(dt_s, pose, &self.params);
        if plan.steps.is_empty() {
            return Ok(plan);
        }
        if plan.steps.len() > self.step_capacity {
            return Err(SimError::StepCapacity {
                steps: plan.steps.len(),
                capacity: self.step_capacity,
            });
        }
        let collider_count = self.colliders.len() as u32;
        let data: Vec<SimStepUniforms> = plan
            .steps
            .iter()
            .map(|s| {
                let mut u = SimStepUniforms::from_step(
                    &self.params,
                    s,
                    self.strand_count,
                    self.vertices_per_strand,
                    collider_count,
                );
                if !self.broadphase {
                    u.flags |= FLAG_ALL_COLLIDERS;
                }
                u
            })
            .collect();
        let slot = self.next_slot;
        self.next_slot = (slot + 1) % STEP_BUFFER_SLOTS;
        self.steps[slot].write_pod(&data)?;

        let resources = [
            Bound::Buffer(self.positions.raw()),
            Bound::Buffer(self.prev_positions.raw()),
            Bound::Buffer(self.rest_lengths.raw()),
            Bound::Buffer(self.roots.raw()),
            Bound::Buffer(self.collider_buffer.raw()),
            Bound::Buffer(self.xpbd_lambda.raw()),
            Bound::Buffer(self.steps[slot].raw()),
            Bound::Buffer(self.rest_positions.raw()),
            Bound::Buffer(self.grid_buffer.raw()),
        ];
        let groups = self.group_count();
        let cmd = pass.cmd();
        let state = self.state_uses();
        self.ctx.cmd_begin_label(cmd, "hair-sim frame");
        for k in 0..plan.steps.len() {
            if k > 0 {
                pass.sync(&state);
            }
            let push = SimPush { step_index: k as u32 };
            self.pipeline
                .dispatch_linear(cmd, &resources, bytemuck::bytes_of(&push), groups);
        }
        self.ctx.cmd_end_label(cmd);
        self.clock = clock;
        Ok(plan)
    }

    /// Whether contacts test only each vertex's broadphase cell (`true`, the default) or every
    /// collider (the baseline it is timed against; the same result).
    pub fn set_broadphase(&mut self, enabled: bool) {
        self.broadphase = enabled;
    }

    /// Colliders the broadphase grid lists per cell, on average (what a vertex inside it tests).
    pub fn broadphase_listed_per_cell(&self) -> f64 {
        self.grid_listed_per_cell
    }

    /// Maps the step's invocations onto the strands by `layout` (rebuilding the pipeline if it
    /// changes; the state is kept).
    pub fn set_layout(&mut self, layout: SimLayout) -> Result<(), SimError> {
        if layout == SimLayout::VertexLanes
            && self.vertices_per_strand > crate::layout::MAX_LANE_LAYOUT_VERTICES
        {
            return Err(SimError::TooLarge {
                what: "vertices per strand for the vertex-lane layout",
                count: self.vertices_per_strand as usize,
            });
        }
        if layout != self.layout {
            self.pipeline = step_pipeline(&self.ctx, layout, self.vertices_per_strand)?;
            self.layout = layout;
        }
        Ok(())
    }

    /// The layout the step runs in.
    pub fn layout(&self) -> SimLayout {
        self.layout
    }

    /// Workgroups per dispatch: strand count over the strands a group of 64 holds, rounded up.
    pub fn group_count(&self) -> u32 {
        self.layout
            .group_count(self.strand_count, self.vertices_per_strand)
    }

    /// Positions, vec4 per vertex (xyz world m, w inverse mass), guide-major; usage STORAGE |
    /// TRANSFER_SRC | TRANSFER_DST. The geometry stage reads it directly; after
    /// [`SimGpu::record`] its last access is `ComputeShaderWrite`.
    pub fn positions_buffer(&self) -> &Buffer {
        &self.positions
    }

    /// Previous positions, vec4 per vertex (xyz world m, w 0), same access pattern as positions.
    pub fn previous_positions_buffer(&self) -> &Buffer {
        &self.prev_positions
    }

    /// Reads the positions back (submits and waits; orders after every earlier access).
    pub fn download_positions(&self) -> Result<Vec<[f32; 4]>, SimError> {
        Ok(self.positions.download()?)
    }

    /// Reads the previous positions back (submits and waits).
    pub fn download_previous_positions(&self) -> Result<Vec<[f32; 4]>, SimError> {
        Ok(self.prev_positions.download()?)
    }

    /// The frame clock (simulated time, head pose at simulated time).
    pub fn clock(&self) -> &FrameClock {
        &self.clock
    }

    /// Rest data.
    pub fn strands(&self) -> &StrandSet {
        &self.strands
    }

    /// Parameters.
    pub fn params(&self) -> &SimParams {
        &self.params
    }

    /// Colliders in head space.
    pub fn colliders(&self) -> &[EllipsoidCollider] {
        &self.colliders
    }
}

/// The xyz of downloaded vec4s as f64 (exact: every f32 is an f64).
pub fn xyz_m(data: &[[f32; 4]]) -> Vec<DVec3> {
    data.iter()
        .map(|p| DVec3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2])))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::TimePolicy;
    use glam::DQuat;

    #[test]
    fn step_capacity_covers_the_worst_frame() {
        let p = SimParams::default();
        // 0.1 s dt clamp / (1/240 s) = 24 steps, plus a teleport step.
        println!("default step capacity {}", SimGpu::step_capacity(&p));
        assert_eq!(SimGpu::step_capacity(&p), 25);
        // The worst frame: a teleport and a 1 s hitch.
        let mut clock = FrameClock::new(HeadPose::IDENTITY, &p);
        let far = HeadPose::new(DQuat::IDENTITY, glam::DVec3::new(100.0, 0.0, 0.0));
        let plan = clock.plan_frame(1.0, far, &p);
        assert!(plan.teleported);
        assert_eq!(plan.steps.len(), 25);
        // Variable policies run `substeps` steps per frame whatever the dt clamp.
        let v = SimParams {
            time_policy: TimePolicy::VariableTimeCorrected,
            substeps: 64,
            max_frame_dt_s: 0.001,
            ..p
        };
        let mut clock = FrameClock::new(HeadPose::IDENTITY, &v);
        let plan = clock.plan_frame(1.0, far, &v);
        println!(
            "variable, 64 substeps: {} steps planned, capacity {}",
            plan.steps.len(),
            SimGpu::step_capacity(&v)
        );
        assert_eq!(plan.steps.len(), 65);
        assert!(plan.steps.len() <= SimGpu::step_capacity(&v));
    }
}

/// Frames of a solver recorded through a frame graph of their own, for a caller that runs the
/// simulation without a renderer's frame (tests, benchmarks, export): the graph derives the
/// barrier before each frame from the state buffers' last accesses, as a renderer's does.
///
/// A new one has seen no state buffer yet: its first frame waits for whatever their creation or
/// upload left (a buffer's initial access is `General`).
#[derive(Default)]
pub struct SoloSim {
    graph: FrameGraph,
}

impl SoloSim {
    /// Records one frame of `sim` ([`SimGpu::record`]) into `cmd` as a pass of this graph,
    /// labelled "sim".
    pub fn record(
        &mut self,
        ctx: &Context,
        cmd: vk::CommandBuffer,
        sim: &mut SimGpu,
        dt_s: f64,
        pose: HeadPose,
    ) -> Result<FramePlan, SimError> {
        let uses = sim.state_uses();
        let mut plan = None;
        self.graph.pass(ctx, cmd, None, "sim", &uses, |pass| {
            plan = Some(sim.record(pass, dt_s, pose));
        });
        plan.expect("the graph records the pass")
    }
}
