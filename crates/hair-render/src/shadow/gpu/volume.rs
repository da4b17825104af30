//! The density volume's build ([`crate::shadow::OsmMethod::Volume`]): the render-hair segments
//! splatted by compute into the maps' fixed-point voxels (`shaders/render/osm_volume_splat.comp`),
//! summed front to back in place into the cumulative layers (`osm_volume_prefix.comp`), copied
//! into the image the look-up samples, and the voxels filled with zeros for the next build. CPU model: [`crate::shadow::volume_cpu`]. The head still goes
//! into the occluder map by rasterisation ([`super::OsmBuildPass::record`] draws only that when
//! the maps hold a volume).

use std::sync::Arc;

use bytemuck::{Pod, Zeroable};
use vk_core::access::AccessType;
use vk_core::graph::{access, overwrite, PassScope, Use};
use vk_core::pipeline::{BindingDesc, Bound, ComputePipeline, DescriptorKind};
use vk_core::{group_count, vk, Buffer, Context, Image};

use super::maps::OpacityMaps;
use super::HairDraw;
use crate::shadow::volume_cpu::{MAX_SPLAT_STEPS, VOLUME_UNITS_PER_M};
use crate::shadow::ShadowError;

/// Workgroup size of the splat (segments per group).
pub const SPLAT_GROUP_SIZE: u32 = 64;

/// Workgroup side of the sum (texels per group side).
pub const SUM_GROUP_SIDE: u32 = 8;

/// Bindings of `osm_volume_splat.comp`: 0 the uniform block `osm`, 1 the render vertices, 2 the
/// line-list indices, 3 the voxel units, 4 a deep volume's first depths.
pub const VOLUME_SPLAT_BINDINGS: [BindingDesc; 5] = [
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
    BindingDesc {
        binding: 4,
        kind: DescriptorKind::StorageBuffer,
        name: "first",
    },
];

/// `SPLAT_MODE` of `osm_volume_splat.comp` (specialization constant 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SplatMode {
    /// Uniform slabs.
    Uniform = 0,
    /// Deep slabs behind each texel's first hair depth.
    Deep = 1,
    /// The first hair depth per texel (atomicMin).
    FirstDepth = 2,
}

/// The fill value of the first depths: +inf's bits (no hair).
const FIRST_DEPTH_CLEAR: u32 = 0x7f80_0000;

/// Bindings of `osm_volume_prefix.comp`: 0 the uniform block `osm`, 1 the voxel units (summed
/// in place).
pub const VOLUME_PREFIX_BINDINGS: [BindingDesc; 2] = [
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
];

/// Push constants of the splat, `VolumeSplatPush` (4 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct VolumeSplatPush {
    /// Segments (line-list index pairs) to splat.
    pub segment_count: u32,
}

/// The compute pipelines of the volume's build.
pub struct VolumeBuildPass {
    /// One per [`SplatMode`], in its order.
    splat: [ComputePipeline; 3],
    sum: ComputePipeline,
}

impl VolumeBuildPass {
    /// How the splat reads the render vertices and the line indices.
    pub const HAIR_ACCESS: AccessType = AccessType::ComputeShaderReadOther;

    /// Builds both pipelines with the CPU model's constants.
    pub fn new(ctx: &Arc<Context>) -> Result<Self, ShadowError> {
        let units = VOLUME_UNITS_PER_M.to_bits();
        let splat = |mode: SplatMode, name: &str| {
            ComputePipeline::new(
                ctx,
                name,
                crate::shaders::OSM_VOLUME_SPLAT_COMP,
                &VOLUME_SPLAT_BINDINGS,
                std::mem::size_of::<VolumeSplatPush>() as u32,
                &[(0, units), (1, MAX_SPLAT_STEPS), (2, mode as u32)],
            )
        };
        let splat = [
            splat(SplatMode::Uniform, "opacity volume: splat")?,
            splat(SplatMode::Deep, "opacity volume: deep splat")?,
            splat(SplatMode::FirstDepth, "opacity volume: first depth")?,
        ];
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

    /// What the build's first step does to the maps, for a frame graph (the caller adds the
    /// hair's vertex and index buffers as [`Self::HAIR_ACCESS`]): the voxel units added to, or
    /// for a deep volume the first depths filled.
    pub fn splat_uses(maps: &OpacityMaps) -> Vec<Use> {
        if maps.is_deep_volume() {
            vec![access(maps.volume_first(), AccessType::TransferWrite)]
        } else {
            vec![access(maps.volume_units(), AccessType::ComputeShaderWrite)]
        }
    }

    /// What the sum does, for a frame graph: the voxels summed in place.
    pub fn sum_uses(maps: &OpacityMaps) -> Vec<Use> {
        vec![access(maps.volume_units(), AccessType::ComputeShaderWrite)]
    }

    /// What the copy into the sampled layers does: the voxels read, the layers overwritten.
    /// Later readers sample the layers (`*ShaderReadSampledImage`).
    pub fn copy_uses(maps: &OpacityMaps) -> Vec<Use> {
        vec![
            access(maps.volume_units(), AccessType::TransferRead),
            overwrite(maps.volume_image(), AccessType::TransferWrite),
        ]
    }

    /// What the fill does: the voxels zeroed for the next splat.
    pub fn clear_uses(maps: &OpacityMaps) -> Vec<Use> {
        vec![access(maps.volume_units(), AccessType::TransferWrite)]
    }

    /// The whole build in one frame-graph pass that declared [`Self::splat_uses`] (and the
    /// hair's buffers): splat, sum, copy, fill, with the barriers between them derived by
    /// `scope` from each step's uses.
    pub fn record_all(&self, scope: &mut PassScope<'_>, maps: &OpacityMaps, hair: &HairDraw) {
        let deep = maps.is_deep_volume();
        if deep {
            // The first depths: filled with +inf, then the walk's atomicMin; the splat reads them.
            // The pass declared the buffer TransferWrite.
            fill_buffer(scope.ctx(), scope.cmd(), maps.volume_first(), FIRST_DEPTH_CLEAR);
            scope.sync(&[access(maps.volume_first(), AccessType::ComputeShaderWrite)]);
            self.dispatch_walk(scope.cmd(), maps, hair, SplatMode::FirstDepth);
            scope.sync(&[
                access(maps.volume_first(), AccessType::ComputeShaderReadOther),
                access(maps.volume_units(), AccessType::ComputeShaderWrite),
            ]);
        }
        self.record_splat(scope.cmd(), maps, hair);
        scope.sync(&Self::sum_uses(maps));
        self.record_sum(scope.cmd(), maps);
        let mut copies = Self::copy_uses(maps);
        if deep {
            copies.push(access(maps.volume_first(), AccessType::TransferRead));
            copies.push(overwrite(maps.first_depth_image(), AccessType::TransferWrite));
        }
        scope.sync(&copies);
        self.record_copy(scope.ctx(), scope.cmd(), maps);
        if deep {
            Self::record_first_copy(scope.ctx(), scope.cmd(), maps);
        }
        scope.sync(&Self::clear_uses(maps));
        Self::record_clear(scope.ctx(), scope.cmd(), maps);
    }

    /// Records the splat of `hair`'s segments (its index buffer read as storage: 2 indices per
    /// segment). The block must ask for a volume ([`OpacityMaps::is_volume`]); a deep one reads
    /// the first depths [`Self::record_all`] found before.
    pub fn record_splat(&self, cmd: vk::CommandBuffer, maps: &OpacityMaps, hair: &HairDraw) {
        let mode = if maps.is_deep_volume() {
            SplatMode::Deep
        } else {
            SplatMode::Uniform
        };
        self.dispatch_walk(cmd, maps, hair, mode);
    }

    fn dispatch_walk(&self, cmd: vk::CommandBuffer, maps: &OpacityMaps, hair: &HairDraw, mode: SplatMode) {
        let segments = hair.index_count / 2;
        let resources = [
            Bound::Buffer(maps.uniform_buffer()),
            Bound::Buffer(hair.vertex_buffer),
            Bound::Buffer(hair.index_buffer),
            Bound::Buffer(maps.volume_units().raw()),
            Bound::Buffer(maps.volume_first().raw()),
        ];
        let push = VolumeSplatPush {
            segment_count: segments,
        };
        self.splat[mode as usize].dispatch_linear(
            cmd,
            &resources,
            bytemuck::bytes_of(&push),
            group_count(segments, SPLAT_GROUP_SIZE),
        );
    }

    /// Records the copy of a deep volume's first depths into the maps' first-depth image (in
    /// [`AccessType::TransferWrite`]), where the look-up reads them.
    pub fn record_first_copy(ctx: &Context, cmd: vk::CommandBuffer, maps: &OpacityMaps) {
        copy_into_layers(
            ctx,
            cmd,
            maps.volume_first(),
            maps.first_depth_image(),
            maps.map_size(),
            1,
        );
    }

    /// Records the in-place sum of the voxels.
    pub fn record_sum(&self, cmd: vk::CommandBuffer, maps: &OpacityMaps) {
        let resources = [
            Bound::Buffer(maps.uniform_buffer()),
            Bound::Buffer(maps.volume_units().raw()),
        ];
        let groups = group_count(maps.map_size(), SUM_GROUP_SIDE);
        self.sum.dispatch(cmd, &resources, &[], [groups, groups, 1]);
    }

    /// Records the copy of the summed voxels (the first `slice_count` slabs of the written
    /// block) into the layers, which must be in [`AccessType::TransferWrite`].
    pub fn record_copy(&self, ctx: &Context, cmd: vk::CommandBuffer, maps: &OpacityMaps) {
        let slabs = maps
            .uniforms()
            .map_or(1, |u| u.slice_count)
            .min(maps.volume_image().layers());
        copy_into_layers(
            ctx,
            cmd,
            maps.volume_units(),
            maps.volume_image(),
            maps.map_size(),
            slabs,
        );
    }

    /// Records the fill of the voxels with zeros (they must be in [`AccessType::TransferWrite`]).
    pub fn record_clear(ctx: &Context, cmd: vk::CommandBuffer, maps: &OpacityMaps) {
        fill_buffer(ctx, cmd, maps.volume_units(), 0);
    }
}

/// Copies `layers` tightly packed R x R layers of 4-byte texels from `buffer` into the first
/// `layers` layers of `image` (in TRANSFER_DST_OPTIMAL: the caller's barrier).
fn copy_into_layers(
    ctx: &Context,
    cmd: vk::CommandBuffer,
    buffer: &Buffer,
    image: &Image,
    r: u32,
    layers: u32,
) {
    let region = vk::BufferImageCopy::default()
        .image_subresource(
            vk::ImageSubresourceLayers::default()
                .aspect_mask(vk::ImageAspectFlags::COLOR)
                .mip_level(0)
                .base_array_layer(0)
                .layer_count(layers),
        )
        .image_extent(vk::Extent3D {
            width: r,
            height: r,
            depth: 1,
        });
    // SAFETY: the callers' buffers hold at least R * R * layers texels, slab-major and tightly
    // packed (row length and image height 0), their images at least `layers` layers of R x R,
    // in TRANSFER_DST_OPTIMAL after their barriers.
    unsafe {
        ctx.device().cmd_copy_buffer_to_image(
            cmd,
            buffer.raw(),
            image.raw(),
            vk::ImageLayout::TRANSFER_DST_OPTIMAL,
            &[region],
        )
    };
}

/// Fills the whole of `buffer` (created with TRANSFER_DST) with the 32-bit `value`; the caller
/// has ordered earlier accesses before it (a barrier to [`AccessType::TransferWrite`]).
pub(super) fn fill_buffer(ctx: &Context, cmd: vk::CommandBuffer, buffer: &Buffer, value: u32) {
    // SAFETY: `cmd` is recording outside a render pass; the buffer is live and TRANSFER_DST
    // (every buffer of the volume is), its earlier accesses ordered by the caller.
    unsafe {
        ctx.device()
            .cmd_fill_buffer(cmd, buffer.raw(), 0, vk::WHOLE_SIZE, value)
    };
}
