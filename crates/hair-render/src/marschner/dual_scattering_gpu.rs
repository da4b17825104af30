//! The GPU build of the dual-scattering table: `shaders/render/dual_scattering_halves.comp`
//! integrates the azimuthal halves of every θ_D the table meets, then
//! `shaders/render/dual_scattering_table.comp` integrates them over θ_o per texel and writes the
//! nine rows into [`MarschnerLuts`]' table image, in f32 from the material's
//! [`MarschnerGpuParams`]. The f64 reference is
//! [`DualScatteringTable::build`](super::dual_scattering::DualScatteringTable::build) (same
//! quadrature, same sample grid); a device test holds the two together.
//!
//! The table depends only on the material, so the frame records the build when the material
//! changes (with the Marschner lookup tables) and never otherwise.

use std::sync::Arc;

use vk_core::access::AccessType;
use vk_core::graph::{access, PassScope};
use vk_core::pipeline::{BindingDesc, Bound, ComputePipeline, DescriptorKind};
use vk_core::{vk, Buffer, Context, MemoryLocation};

use super::dual_scattering::{DUAL_HALVES_SAMPLES, DUAL_TABLE_SIZE};
use super::gpu::MarschnerGpuParams;
use super::gpu_pass::{MarschnerGpuError, MarschnerLuts};

/// vec4 per θ_D sample of the halves buffer: forward R, TT, TRT, backward R, TT, TRT.
pub const HALVES_PER_SAMPLE: usize = 6;

/// Descriptor bindings of `dual_scattering_halves.comp`.
pub const DUAL_HALVES_BINDINGS: [BindingDesc; 1] = [BindingDesc {
    binding: 0,
    kind: DescriptorKind::StorageBuffer,
    name: "halves",
}];

/// Descriptor bindings of `dual_scattering_table.comp`.
pub const DUAL_TABLE_BUILD_BINDINGS: [BindingDesc; 2] = [
    BindingDesc {
        binding: 0,
        kind: DescriptorKind::StorageBuffer,
        name: "halves",
    },
    BindingDesc {
        binding: 1,
        kind: DescriptorKind::StorageImage,
        name: "table",
    },
];

/// The two pipelines of the build and the halves between them (scratch, 18 KiB).
pub struct DualScatteringBuild {
    halves_pipeline: ComputePipeline,
    table_pipeline: ComputePipeline,
    halves: Buffer,
}

impl DualScatteringBuild {
    /// How [`Self::record`] writes the table image (every texel rewritten; GENERAL layout).
    pub const TABLE_ACCESS: AccessType = AccessType::ComputeShaderWrite;

    /// Builds the pipelines and the halves buffer.
    pub fn new(ctx: &Arc<Context>) -> Result<Self, MarschnerGpuError> {
        let push = std::mem::size_of::<MarschnerGpuParams>() as u32;
        Ok(Self {
            halves_pipeline: ComputePipeline::new(
                ctx,
                "dual scattering halves",
                crate::shaders::DUAL_SCATTERING_HALVES_COMP,
                &DUAL_HALVES_BINDINGS,
                push,
                &[],
            )?,
            table_pipeline: ComputePipeline::new(
                ctx,
                "dual scattering table",
                crate::shaders::DUAL_SCATTERING_TABLE_COMP,
                &DUAL_TABLE_BUILD_BINDINGS,
                push,
                &[],
            )?,
            halves: Buffer::new(
                ctx,
                "dual scattering halves",
                (DUAL_HALVES_SAMPLES * HALVES_PER_SAMPLE * 16) as u64,
                vk::BufferUsageFlags::STORAGE_BUFFER,
                MemoryLocation::GpuOnly,
            )?,
        })
    }

    /// Records the build of `luts`' dual-scattering table from `params` into `pass`: both
    /// dispatches, each after the pass's [`PassScope::sync`] of the halves buffer (which only
    /// this build touches) in the access it needs, so the graph orders the write after the
    /// previous build's read and the read after this write. The table must be in
    /// [`Self::TABLE_ACCESS`] when it runs (the pass declares it); the caller orders later reads
    /// after it. Marks the table built for `material`.
    pub fn record(
        &self,
        pass: &mut PassScope<'_>,
        luts: &mut MarschnerLuts,
        params: &MarschnerGpuParams,
        material: &super::params::MarschnerParams,
    ) {
        let halves = self.halves.raw();
        let push = bytemuck::bytes_of(params);
        let cmd = pass.cmd();
        pass.sync(&[access(&self.halves, AccessType::ComputeShaderWrite)]);
        self.halves_pipeline.dispatch(
            cmd,
            &[Bound::Buffer(halves)],
            push,
            [DUAL_HALVES_SAMPLES as u32, 1, 1],
        );
        pass.sync(&[access(&self.halves, AccessType::ComputeShaderReadOther)]);
        self.table_pipeline.dispatch(
            cmd,
            &[Bound::Buffer(halves), luts.dual_storage_bound()],
            push,
            [DUAL_TABLE_SIZE as u32, 1, 1],
        );
        luts.mark_dual_built(material);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use vk_core::reflect::{check_bindings, check_struct};

    #[test]
    fn bindings_and_push_blocks_match_the_shaders() {
        check_bindings(crate::shaders::DUAL_SCATTERING_HALVES_COMP, &DUAL_HALVES_BINDINGS).unwrap();
        check_bindings(
            crate::shaders::DUAL_SCATTERING_TABLE_COMP,
            &DUAL_TABLE_BUILD_BINDINGS,
        )
        .unwrap();
        let size = std::mem::size_of::<MarschnerGpuParams>();
        for (spirv, block) in [
            (crate::shaders::DUAL_SCATTERING_HALVES_COMP, "DualHalvesPush"),
            (crate::shaders::DUAL_SCATTERING_TABLE_COMP, "DualTablePush"),
        ] {
            check_struct(spirv, block, &[("params", 0)], size).unwrap();
        }
    }
}
