//! The tessellation pass: `shaders/geom/tessellate.comp`, the f32 mirror of
//! [`crate::tessellate::tessellate_ref`].

use std::sync::Arc;

use vk_core::access::AccessType;
use vk_core::pipeline::{BindingDesc, Bound, ComputePipeline, DescriptorKind};
use vk_core::{vk, Context};

use crate::gpu::GeomBuffers;
use crate::gpu_layout::TessellatePush;
use crate::GeomError;

/// Bindings of `tessellate.comp` (set 0), declared once.
pub const TESSELLATE_BINDINGS: &[BindingDesc] = &[
    BindingDesc {
        binding: 0,
        kind: DescriptorKind::StorageBuffer,
        name: "guide_positions",
    },
    BindingDesc {
        binding: 1,
        kind: DescriptorKind::StorageBuffer,
        name: "smooth_guides",
    },
];

/// Guide positions -> smooth guides (one invocation per output sample).
pub struct TessellatePass {
    pipeline: ComputePipeline,
}

impl TessellatePass {
    /// How [`Self::record`] accesses the guide positions.
    pub const GUIDE_POSITIONS_ACCESS: AccessType = AccessType::ComputeShaderReadOther;
    /// How [`Self::record`] accesses [`GeomBuffers::smooth`].
    pub const SMOOTH_ACCESS: AccessType = AccessType::ComputeShaderWrite;

    /// What [`Self::record`] does to `guide_positions` and `bufs`, for a frame graph.
    pub fn uses(guide_positions: &vk_core::Buffer, bufs: &GeomBuffers) -> Vec<vk_core::graph::Use> {
        use vk_core::graph::{access, overwrite};
        vec![
            access(guide_positions, Self::GUIDE_POSITIONS_ACCESS),
            overwrite(bufs.smooth(), Self::SMOOTH_ACCESS),
        ]
    }

    /// Builds the compute pipeline.
    pub fn new(ctx: &Arc<Context>) -> Result<Self, GeomError> {
        Ok(Self {
            pipeline: ComputePipeline::new(
                ctx,
                "tessellate",
                crate::shaders::TESSELLATE_COMP,
                TESSELLATE_BINDINGS,
                std::mem::size_of::<TessellatePush>() as u32,
                &[],
            )?,
        })
    }

    /// Records the tessellation of all of `bufs`' guides: binds and dispatches only; the caller
    /// places the barriers.
    ///
    /// Reads `guide_positions` (`vec4` per guide vertex, guide-major, at least
    /// `guide_count * vertices_per_guide` of them: the simulation's position buffer has exactly
    /// this layout) as [`AccessType::ComputeShaderReadOther`]; writes every element of
    /// [`GeomBuffers::smooth`] as [`AccessType::ComputeShaderWrite`].
    pub fn record(&self, cmd: vk::CommandBuffer, guide_positions: vk::Buffer, bufs: &GeomBuffers) {
        self.record_raw(
            cmd,
            guide_positions,
            bufs.smooth().raw(),
            &bufs.counts().tessellate_push(),
        );
    }

    /// [`Self::record`] on caller-owned buffers: `smooth` must hold
    /// `push.guide_count * push.points_per_hair` [`crate::gpu_layout::SmoothVertex`]es and
    /// `guide_positions` `push.guide_count * push.vertices_per_guide` `vec4`s. Dispatches
    /// `ceil(guide_count * points_per_hair / 64)` groups (rounded up with
    /// [`vk_core::group_count`]); samples past the count are not touched. Same accesses as
    /// [`Self::record`].
    pub fn record_raw(
        &self,
        cmd: vk::CommandBuffer,
        guide_positions: vk::Buffer,
        smooth: vk::Buffer,
        push: &TessellatePush,
    ) {
        self.pipeline.dispatch_linear(
            cmd,
            &[Bound::Buffer(guide_positions), Bound::Buffer(smooth)],
            bytemuck::bytes_of(push),
            push.group_count(),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gpu_layout::SmoothVertex;
    use std::mem::{offset_of, size_of};
    use vk_core::reflect::{check_bindings, check_struct};

    const SPIRV: &[u32] = crate::shaders::TESSELLATE_COMP;

    #[test]
    fn bindings_match_the_shader() {
        check_bindings(SPIRV, TESSELLATE_BINDINGS).unwrap();
        // The check can fail: a wrong name is reported.
        let wrong = [
            TESSELLATE_BINDINGS[0],
            BindingDesc {
                name: "smooth",
                ..TESSELLATE_BINDINGS[1]
            },
        ];
        assert!(check_bindings(SPIRV, &wrong).is_err());
    }

    #[test]
    fn structs_match_the_shader() {
        check_struct(
            SPIRV,
            "SmoothVertex",
            &[
                ("position_u", offset_of!(SmoothVertex, position_u)),
                ("tangent", offset_of!(SmoothVertex, tangent)),
            ],
            size_of::<SmoothVertex>(),
        )
        .unwrap();
        check_struct(
            SPIRV,
            "TessellatePush",
            &[
                ("guide_count", offset_of!(TessellatePush, guide_count)),
                (
                    "vertices_per_guide",
                    offset_of!(TessellatePush, vertices_per_guide),
                ),
                (
                    "points_per_segment",
                    offset_of!(TessellatePush, points_per_segment),
                ),
                ("points_per_hair", offset_of!(TessellatePush, points_per_hair)),
            ],
            size_of::<TessellatePush>(),
        )
        .unwrap();
    }
}
