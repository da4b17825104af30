//! A compute probe of the look-up: `osm_transmittance()` of `osm_lookup.glsl` (what the hair and
//! head fragment shaders call) at a list of world points, for tests and benchmarks. Shader:
//! `shaders/render/osm_probe.comp`.

use std::sync::Arc;

use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use vk_core::access::{cmd_buffer_barrier, AccessType};
use vk_core::pipeline::{BindingDesc, Bound, ComputePipeline, DescriptorKind};
use vk_core::{group_count, vk, Buffer, Context, MemoryLocation};

use super::maps::OpacityMaps;
use super::{lookup_bindings, LOOKUP_BINDING_COUNT};
use crate::shadow::{OsmLookupKind, ShadowError};

/// Workgroup size of `osm_probe.comp`.
pub const PROBE_GROUP_SIZE: u32 = 64;

/// `OSM_BINDING_BASE` of `osm_probe.comp`: the look-up sits after the probe's two buffers, so
/// the probe also checks that a non-zero base works.
const PROBE_LOOKUP_BASE: u32 = 2;

const LOOKUP: [BindingDesc; LOOKUP_BINDING_COUNT] = lookup_bindings(PROBE_LOOKUP_BASE);

/// Bindings of `osm_probe.comp`: 0 `probe_points` (vec4 per point, xyz metres), 1
/// `probe_results` (one float tau per point), 2..=8 the look-up ([`lookup_bindings`]`(2)`).
pub const PROBE_BINDINGS: [BindingDesc; 2 + LOOKUP_BINDING_COUNT] = [
    BindingDesc {
        binding: 0,
        kind: DescriptorKind::StorageBuffer,
        name: "probe_points",
    },
    BindingDesc {
        binding: 1,
        kind: DescriptorKind::StorageBuffer,
        name: "probe_results",
    },
    LOOKUP[0],
    LOOKUP[1],
    LOOKUP[2],
    LOOKUP[3],
    LOOKUP[4],
    LOOKUP[5],
    LOOKUP[6],
];

/// Push constants of `osm_probe.comp` (`OsmProbePush`, 4 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct OsmProbePush {
    /// Number of points (the dispatch rounds up; the shader bounds-checks).
    pub point_count: u32,
}

/// The probe pipeline.
pub struct OsmProbe {
    /// One per [`OsmLookupKind`], in [`OsmLookupKind::spec_value`] order.
    pipelines: [ComputePipeline; 5],
}

impl OsmProbe {
    /// Builds the pipelines, one per look-up kind.
    pub fn new(ctx: &Arc<Context>) -> Result<Self, ShadowError> {
        let make = |kind: OsmLookupKind| {
            ComputePipeline::new(
                ctx,
                "opacity map probe",
                crate::shaders::OSM_PROBE_COMP,
                &PROBE_BINDINGS,
                std::mem::size_of::<OsmProbePush>() as u32,
                &[kind.spec_constant()],
            )
        };
        Ok(Self {
            pipelines: [
                make(OsmLookupKind::Seed)?,
                make(OsmLookupKind::Layered)?,
                make(OsmLookupKind::Deep)?,
                make(OsmLookupKind::Volume)?,
                make(OsmLookupKind::DeepVolume)?,
            ],
        })
    }

    /// Records the dispatch: `points` (vec4 per point) read as a storage buffer, `results`
    /// (f32 per point) written; the maps must be in `ComputeShaderReadSampledImage`.
    pub fn record(
        &self,
        cmd: vk::CommandBuffer,
        maps: &OpacityMaps,
        points: vk::Buffer,
        results: vk::Buffer,
        count: u32,
    ) {
        let mut resources = vec![Bound::Buffer(points), Bound::Buffer(results)];
        resources.extend(maps.lookup_bound());
        let push = OsmProbePush { point_count: count };
        self.pipelines[maps.lookup_kind().spec_value() as usize].dispatch(
            cmd,
            &resources,
            bytemuck::bytes_of(&push),
            [group_count(count, PROBE_GROUP_SIZE), 1, 1],
        );
    }

    /// Transmittance at each of `points` from `maps`, which a finished submission left in
    /// `ComputeShaderReadSampledImage` (build with that `next`). Uploads, dispatches, waits and
    /// reads back; an empty list gives an empty result without touching the GPU.
    pub fn run(
        &self,
        ctx: &Arc<Context>,
        maps: &OpacityMaps,
        points: &[Vec3],
    ) -> Result<Vec<f32>, ShadowError> {
        if points.is_empty() {
            return Ok(Vec::new());
        }
        let packed: Vec<[f32; 4]> = points.iter().map(|p| p.extend(1.0).to_array()).collect();
        let input = Buffer::from_slice(ctx, "probe points", vk::BufferUsageFlags::STORAGE_BUFFER, &packed)?;
        let output = Buffer::new(
            ctx,
            "probe results",
            4 * points.len() as u64,
            vk::BufferUsageFlags::STORAGE_BUFFER | vk::BufferUsageFlags::TRANSFER_SRC,
            MemoryLocation::GpuOnly,
        )?;
        ctx.submit_and_wait(|cmd| {
            self.record(cmd, maps, input.raw(), output.raw(), points.len() as u32);
            cmd_buffer_barrier(
                ctx,
                cmd,
                output.raw(),
                &[AccessType::ComputeShaderWrite],
                &[AccessType::TransferRead],
            );
            Ok(())
        })?;
        Ok(output.download::<f32>()?)
    }
}
