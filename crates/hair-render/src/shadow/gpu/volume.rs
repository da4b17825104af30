//! The density volume's build ([`crate::shadow::OsmMethod::Volume`]): the render-hair segments
//! splatted by compute into the maps' fixed-point voxels (`shaders/render/osm_volume_splat.comp`),
//! then summed front to back into the cumulative layers the look-up samples
//! (`osm_volume_prefix.comp`). CPU model: [`crate::shadow::volume_cpu`]. The head still goes
//! into the occluder map by rasterisation ([`super::OsmBuildPass::record`] draws only that when
//! the maps hold a volume).

use std::sync::Arc;

use bytemuck::{Pod, Zeroable};
use vk_core::access::AccessType;
use vk_core::graph::{access, overwrite, Use};
use vk_core::pipeline::{BindingDesc, Bound, ComputePipeline, DescriptorKind};
use vk_core::{group_count, vk, Context};

use super::maps::OpacityMaps;
use super::HairDraw;
use crate::shadow::volume_cpu::{MAX_SPLAT_STEPS, VOLUME_UNITS_PER_M};
use crate::shadow::ShadowError;

/// Workgroup size of the splat (segments per group).
pub const SPLAT_GROUP_SIZE: u32 = 64;

/// Workgroup side of the sum (texels per group side).
pub const SUM_GROUP_SIDE: u32 = 8;

/// Bindings of `osm_volume_splat.comp`: 0 the uniform block `osm`, 1 the render vertices, 2 the
/// line-list indices, 3 the voxel units.
pub const VOLUME_SPLAT_BINDINGS: [BindingDesc; 4] = [
    BindingDesc {
        binding: 0,
        kind: DescriptorKind::UniformBuffer,
        name: "osm",
    },
    BindingDesc {
        binding: 1,
        kind: DescriptorKind::StorageBuffer,
        name: "vertices",
    },
    BindingDesc {
        binding: 2,
        kind: DescriptorKind::StorageBuffer,
        name: "indices",
    },
    BindingDesc {
        binding: 3,
        kind: DescriptorKind::StorageBuffer,
        name: "volume",
    },
];

/// Bindings of `osm_volume_prefix.comp`: 0 the uniform block `osm`, 1 the voxel units, 2 the
/// cumulative layers (storage image).
pub const VOLUME_PREFIX_BINDINGS: [BindingDesc; 3] = [
    BindingDesc {
        binding: 0,
        kind: DescriptorKind::UniformBuffer,
        name: "osm",
    },
    BindingDesc {
        binding: 1,
        kind: DescriptorKind::StorageBuffer,
        name: "volume",
    },
    BindingDesc {
        binding: 2,
        kind: DescriptorKind::StorageImage,
        name: "volume_layers",
    },
];

/// Push constants of the splat, `VolumeSplatPush` (4 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct VolumeSplatPush {
    /// Segments (line-list index pairs) to splat.
    pub segment_count: u32,
}

/// The two compute pipelines of the volume's build.
pub struct VolumeBuildPass {
    splat: ComputePipeline,
    sum: ComputePipeline,
}

impl VolumeBuildPass {
    /// How the splat reads the render vertices and the line indices.
    pub const HAIR_ACCESS: AccessType = AccessType::ComputeShaderReadOther;

    /// Builds both pipelines with the CPU model's constants.
    pub fn new(ctx: &Arc<Context>) -> Result<Self, ShadowError> {
        let units = VOLUME_UNITS_PER_M.to_bits();
        let splat = ComputePipeline::new(
            ctx,
            "opacity volume: splat",
            crate::shaders::OSM_VOLUME_SPLAT_COMP,
            &VOLUME_SPLAT_BINDINGS,
            std::mem::size_of::<VolumeSplatPush>() as u32,
            &[(0, units), (1, MAX_SPLAT_STEPS)],
        )?;
        let sum = ComputePipeline::new(
            ctx,
            "opacity volume: sum",
            crate::shaders::OSM_VOLUME_PREFIX_COMP,
            &VOLUME_PREFIX_BINDINGS,
            0,
            &[(0, units)],
        )?;
        Ok(Self { splat, sum })
    }

    /// What the splat does to the maps, for a frame graph (the caller adds the hair's vertex and
    /// index buffers as [`Self::HAIR_ACCESS`]): the voxel units added to.
    pub fn splat_uses(maps: &OpacityMaps) -> Vec<Use> {
        vec![access(maps.volume_units(), AccessType::ComputeShaderWrite)]
    }

    /// What the sum does, for a frame graph: the voxel units read and cleared, the layers
    /// overwritten. Later readers sample the layers (`*ShaderReadSampledImage`).
    pub fn sum_uses(maps: &OpacityMaps) -> Vec<Use> {
        vec![
            access(maps.volume_units(), AccessType::ComputeShaderWrite),
            overwrite(maps.volume_image(), AccessType::ComputeShaderWrite),
        ]
    }

    /// Records the splat of `hair`'s segments (its index buffer read as storage: 2 indices per
    /// segment). The block must ask for a volume ([`OpacityMaps::is_volume`]).
    pub fn record_splat(&self, cmd: vk::CommandBuffer, maps: &OpacityMaps, hair: &HairDraw) {
        let segments = hair.index_count / 2;
        let resources = [
            Bound::Buffer(maps.uniform_buffer()),
            Bound::Buffer(hair.vertex_buffer),
            Bound::Buffer(hair.index_buffer),
            Bound::Buffer(maps.volume_units().raw()),
        ];
        let push = VolumeSplatPush {
            segment_count: segments,
        };
        self.splat.dispatch_linear(
            cmd,
            &resources,
            bytemuck::bytes_of(&push),
            group_count(segments, SPLAT_GROUP_SIZE),
        );
    }

    /// Records the sum into the layers (in [`AccessType::ComputeShaderWrite`], GENERAL).
    pub fn record_sum(&self, cmd: vk::CommandBuffer, maps: &OpacityMaps) {
        let resources = [
            Bound::Buffer(maps.uniform_buffer()),
            Bound::Buffer(maps.volume_units().raw()),
            Bound::StorageImage(maps.volume_image().view()),
        ];
        let groups = group_count(maps.map_size(), SUM_GROUP_SIDE);
        self.sum.dispatch(cmd, &resources, &[], [groups, groups, 1]);
    }
}
