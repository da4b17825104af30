//! The GPU side of the geometry stage: [`TessellatePass`] (guide positions -> smooth guides) and
//! [`InterpolatePass`] (smooth guides -> render vertices) over one groom's [`GeomBuffers`].
//!
//! The passes' `record` functions only bind and dispatch; whoever schedules them (the frame
//! graph) places the barriers, using the access types documented on each `record` and given as
//! the passes' `*_ACCESS` constants. [`record_geometry_with_barriers`] records both with every barrier, for
//! tests and simple callers; [`run_geometry`] also submits and waits.

mod buffers;
mod interpolate_pass;
mod tessellate_pass;

use std::sync::Arc;

use vk_core::access::{buffer_barrier, cmd_barriers, AccessType};
use vk_core::profiler::GpuProfiler;
use vk_core::{vk, Context};

pub use buffers::{guide_position_buffer, GeomBuffers, GeomCounts};
pub use interpolate_pass::{InterpolatePass, INTERPOLATE_BINDINGS};
pub use tessellate_pass::{TessellatePass, TESSELLATE_BINDINGS};

use crate::GeomError;

/// Profiler scope name of the tessellation pass in [`record_geometry_with_barriers`].
pub const TESSELLATE_SCOPE: &str = "tessellate";
/// Profiler scope name of the interpolation pass in [`record_geometry_with_barriers`].
pub const INTERPOLATE_SCOPE: &str = "interpolate";

/// Both geometry pipelines.
pub struct GeomPasses {
    /// Guide tessellation.
    pub tessellate: TessellatePass,
    /// Render-hair interpolation.
    pub interpolate: InterpolatePass,
}

impl GeomPasses {
    /// Builds both pipelines.
    pub fn new(ctx: &Arc<Context>) -> Result<Self, GeomError> {
        Ok(Self {
            tessellate: TessellatePass::new(ctx)?,
            interpolate: InterpolatePass::new(ctx)?,
        })
    }
}

fn barriers(ctx: &Context, cmd: vk::CommandBuffer, list: &[(vk::Buffer, AccessType, AccessType)]) {
    let b: Vec<_> = list
        .iter()
        .filter_map(|&(buf, prev, next)| buffer_barrier(buf, &[prev], &[next]))
        .collect();
    cmd_barriers(ctx, cmd, &b, &[]);
}

/// Records tessellation then interpolation with all barriers:
/// - before: every buffer touched from [`AccessType::General`] (any earlier access on the queue:
///   a simulation step, an upload, the previous frame's draw) to its pass's access;
/// - between: `smooth` ComputeShaderWrite -> ComputeShaderReadOther;
/// - after: every buffer touched back to [`AccessType::General`], so any later command (a draw
///   as vertex buffer, a readback, the next simulation step) is ordered after these passes.
///
/// With a profiler (its frame already begun), the passes are timed in scopes named
/// [`TESSELLATE_SCOPE`] and [`INTERPOLATE_SCOPE`].
pub fn record_geometry_with_barriers(
    ctx: &Context,
    cmd: vk::CommandBuffer,
    passes: &GeomPasses,
    guide_positions: vk::Buffer,
    bufs: &GeomBuffers,
    mut profiler: Option<&mut GpuProfiler>,
) {
    use AccessType::{ComputeShaderReadOther as Read, ComputeShaderWrite as Write, General};
    let (smooth, params, verts) = (
        bufs.smooth().raw(),
        bufs.hair_params().raw(),
        bufs.vertices().raw(),
    );
    barriers(
        ctx,
        cmd,
        &[
            (guide_positions, General, TessellatePass::GUIDE_POSITIONS_ACCESS),
            (smooth, General, TessellatePass::SMOOTH_ACCESS),
            (params, General, InterpolatePass::HAIR_PARAMS_ACCESS),
            (verts, General, InterpolatePass::VERTICES_ACCESS),
        ],
    );
    let tessellate = || passes.tessellate.record(cmd, guide_positions, bufs);
    match profiler.as_deref_mut() {
        Some(p) => p.scope(cmd, TESSELLATE_SCOPE, tessellate),
        None => tessellate(),
    }
    barriers(
        ctx,
        cmd,
        &[(
            smooth,
            TessellatePass::SMOOTH_ACCESS,
            InterpolatePass::SMOOTH_ACCESS,
        )],
    );
    let interpolate = || passes.interpolate.record(cmd, bufs);
    match profiler {
        Some(p) => p.scope(cmd, INTERPOLATE_SCOPE, interpolate),
        None => interpolate(),
    }
    barriers(
        ctx,
        cmd,
        &[
            (guide_positions, Read, General),
            (smooth, Read, General),
            (params, Read, General),
            (verts, Write, General),
        ],
    );
}

/// [`record_geometry_with_barriers`] in a one-shot submission; returns when the GPU has finished.
pub fn run_geometry(
    ctx: &Context,
    passes: &GeomPasses,
    guide_positions: vk::Buffer,
    bufs: &GeomBuffers,
) -> Result<(), GeomError> {
    ctx.submit_and_wait(|cmd| {
        record_geometry_with_barriers(ctx, cmd, passes, guide_positions, bufs, None);
        Ok(())
    })?;
    Ok(())
}
