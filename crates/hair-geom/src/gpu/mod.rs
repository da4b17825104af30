//! The GPU side of the geometry stage: [`TessellatePass`] (guide positions -> smooth guides) and
//! [`InterpolatePass`] (smooth guides -> render vertices) over one groom's [`GeomBuffers`].
//!
//! The passes' `record` functions only bind and dispatch; whoever schedules them (the frame
//! graph) places the barriers, using the access types documented on each `record` and given as
//! the passes' `*_ACCESS` constants and `uses` lists. [`record_geometry_in_graph`] records both
//! through a caller's graph, for tests and simple callers; [`run_geometry`] also submits and waits.

mod buffers;
mod interpolate_pass;
mod tessellate_pass;

use std::sync::Arc;

use vk_core::graph::FrameGraph;
use vk_core::profiler::GpuProfiler;
use vk_core::{vk, Buffer, Context};

pub use buffers::{guide_position_buffer, GeomBuffers, GeomCounts};
pub use interpolate_pass::{InterpolatePass, INTERPOLATE_BINDINGS, INTERPOLATE_VISIBILITY_BINDING};
pub use tessellate_pass::{TessellatePass, TESSELLATE_BINDINGS};

use crate::GeomError;

/// Profiler scope (and graph pass) name of the tessellation pass.
pub const TESSELLATE_SCOPE: &str = "tessellate";
/// Profiler scope (and graph pass) name of the interpolation pass.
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

/// Records tessellation then interpolation as two passes of `graph` (named
/// [`TESSELLATE_SCOPE`] and [`INTERPOLATE_SCOPE`], timed in scopes of those names with a
/// profiler whose frame has begun), for a caller without a renderer's frame (tests, the
/// benchmarks, export): the graph orders the first after whatever it knows of the buffers (a
/// buffer it has not seen waits for every earlier command) and the second after the first;
/// later commands in the same command buffer declare their uses through the same graph.
pub fn record_geometry_in_graph(
    ctx: &Context,
    cmd: vk::CommandBuffer,
    graph: &mut FrameGraph,
    passes: &GeomPasses,
    guide_positions: &Buffer,
    bufs: &GeomBuffers,
    mut profiler: Option<&mut GpuProfiler>,
) {
    let uses = TessellatePass::uses(guide_positions, bufs);
    graph.pass(
        ctx,
        cmd,
        profiler.as_deref_mut(),
        TESSELLATE_SCOPE,
        &uses,
        |pass| passes.tessellate.record(pass.cmd(), guide_positions.raw(), bufs),
    );
    let uses = InterpolatePass::uses(bufs);
    graph.pass(ctx, cmd, profiler, INTERPOLATE_SCOPE, &uses, |pass| {
        passes.interpolate.record(pass.cmd(), bufs)
    });
}

/// [`record_geometry_in_graph`] in a one-shot submission, through a graph of its own; returns
/// when the GPU has finished.
pub fn run_geometry(
    ctx: &Context,
    passes: &GeomPasses,
    guide_positions: &Buffer,
    bufs: &GeomBuffers,
) -> Result<(), GeomError> {
    let mut graph = FrameGraph::new();
    ctx.submit_and_wait(|cmd| {
        record_geometry_in_graph(ctx, cmd, &mut graph, passes, guide_positions, bufs, None);
        Ok(())
    })?;
    Ok(())
}
