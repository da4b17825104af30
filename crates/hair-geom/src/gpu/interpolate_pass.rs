//! The interpolation pass: `shaders/geom/interpolate.comp`, the f32 mirror of
//! [`crate::interpolate::interpolate_ref`].

use std::sync::Arc;

use vk_core::access::AccessType;
use vk_core::pipeline::{BindingDesc, Bound, ComputePipeline, DescriptorKind};
use vk_core::{vk, Context};

use crate::gpu::GeomBuffers;
use crate::gpu_layout::InterpolatePush;
use crate::GeomError;

/// Bindings of `interpolate.comp` (set 0), declared once.
pub const INTERPOLATE_BINDINGS: &[BindingDesc] = &[
    BindingDesc {
        binding: 0,
        kind: DescriptorKind::StorageBuffer,
        name: "smooth_guides",
    },
    BindingDesc {
        binding: 1,
        kind: DescriptorKind::StorageBuffer,
        name: "hair_params",
    },
    BindingDesc {
        binding: 2,
        kind: DescriptorKind::StorageBuffer,
        name: "render_vertices",
    },
    BindingDesc {
        binding: 3,
        kind: DescriptorKind::StorageBuffer,
        name: "sample_map",
    },
];

/// The per-hair visibility flags of the culled variant (`INTERPOLATE_CULLED_COMP`,
/// `HAIR_VISIBILITY`), after [`INTERPOLATE_BINDINGS`].
pub const INTERPOLATE_VISIBILITY_BINDING: BindingDesc = BindingDesc {
    binding: 4,
    kind: DescriptorKind::StorageBuffer,
    name: "hair_visibility",
};

/// Smooth guides -> render-hair vertices (one invocation per render hair, root to tip).
pub struct InterpolatePass {
    pipeline: ComputePipeline,
}

impl InterpolatePass {
    /// How [`Self::record`] accesses [`GeomBuffers::smooth`].
    pub const SMOOTH_ACCESS: AccessType = AccessType::ComputeShaderReadOther;
    /// How [`Self::record`] accesses [`GeomBuffers::hair_params`].
    pub const HAIR_PARAMS_ACCESS: AccessType = AccessType::ComputeShaderReadOther;
    /// How [`Self::record`] accesses [`GeomBuffers::vertices`].
    pub const VERTICES_ACCESS: AccessType = AccessType::ComputeShaderWrite;
    /// How [`Self::record`] accesses [`GeomBuffers::sample_map`].
    pub const SAMPLE_MAP_ACCESS: AccessType = AccessType::ComputeShaderReadOther;

    /// What [`Self::record`] (or the culled variant over the same buffers) does to `bufs`, for
    /// a frame graph.
    pub fn uses(bufs: &GeomBuffers) -> Vec<vk_core::graph::Use> {
        use vk_core::graph::{access, overwrite};
        vec![
            access(bufs.smooth(), Self::SMOOTH_ACCESS),
            access(bufs.hair_params(), Self::HAIR_PARAMS_ACCESS),
            overwrite(bufs.vertices(), Self::VERTICES_ACCESS),
            access(bufs.sample_map(), Self::SAMPLE_MAP_ACCESS),
        ]
    }

    /// Builds the compute pipeline.
    pub fn new(ctx: &Arc<Context>) -> Result<Self, GeomError> {
        Ok(Self {
            pipeline: ComputePipeline::new(
                ctx,
                "interpolate",
                crate::shaders::INTERPOLATE_COMP,
                INTERPOLATE_BINDINGS,
                std::mem::size_of::<InterpolatePush>() as u32,
                &[],
            )?,
        })
    }

    /// Records the interpolation of all of `bufs`' render hairs: binds and dispatches only; the
    /// caller places the barriers (after the tessellation: `smooth` ComputeShaderWrite ->
    /// ComputeShaderReadOther).
    ///
    /// Reads [`GeomBuffers::smooth`] and [`GeomBuffers::hair_params`] as
    /// [`AccessType::ComputeShaderReadOther`]; writes every element of [`GeomBuffers::vertices`]
    /// as [`AccessType::ComputeShaderWrite`] (the hair pass then reads it as
    /// [`AccessType::VertexBuffer`]), [`GeomBuffers::kept_points`] per hair at the samples of
    /// [`GeomBuffers::sample_map`] (read as [`AccessType::ComputeShaderReadOther`]).
    pub fn record(&self, cmd: vk::CommandBuffer, bufs: &GeomBuffers) {
        self.record_raw(
            cmd,
            [
                bufs.smooth().raw(),
                bufs.hair_params().raw(),
                bufs.vertices().raw(),
                bufs.sample_map().raw(),
            ],
            &bufs.interpolate_push(),
        );
    }

    /// [`Self::record`] on caller-owned buffers `[smooth, hair_params, vertices, sample_map]`
    /// sized for `push` (`smooth`: `guide_count * points_per_hair` samples, `hair_params`:
    /// `hair_count` entries whose guide indices are below `guide_count`, `vertices`:
    /// `hair_count * kept_points`, `sample_map`: `kept_points` sample indices). Dispatches
    /// `ceil(hair_count / 64)` groups, one invocation per hair (rounded up with
    /// [`vk_core::group_count`]); vertices of hairs past the count are not touched. Same
    /// accesses as [`Self::record`].
    pub fn record_raw(&self, cmd: vk::CommandBuffer, buffers: [vk::Buffer; 4], push: &InterpolatePush) {
        self.pipeline.dispatch_linear(
            cmd,
            &buffers.map(Bound::Buffer),
            bytemuck::bytes_of(push),
            push.group_count(),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gpu_layout::{HairInterpParams, RenderVertex, SmoothVertex};
    use std::mem::{offset_of, size_of};
    use vk_core::reflect::{check_bindings, check_struct};

    const SPIRV: &[u32] = crate::shaders::INTERPOLATE_COMP;

    #[test]
    fn bindings_match_the_shader() {
        check_bindings(SPIRV, INTERPOLATE_BINDINGS).unwrap();
        // The check can fail: swapped bindings are reported.
        let mut swapped = INTERPOLATE_BINDINGS.to_vec();
        (swapped[0].binding, swapped[1].binding) = (1, 0);
        assert!(check_bindings(SPIRV, &swapped).is_err());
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
            "HairInterpParams",
            &[
                ("guides", offset_of!(HairInterpParams, guides)),
                ("weights", offset_of!(HairInterpParams, weights)),
                ("offset", offset_of!(HairInterpParams, offset)),
            ],
            size_of::<HairInterpParams>(),
        )
        .unwrap();
        check_struct(
            SPIRV,
            "RenderVertex",
            &[
                ("position", offset_of!(RenderVertex, position)),
                ("s", offset_of!(RenderVertex, s)),
                ("tangent", offset_of!(RenderVertex, tangent)),
                ("hair_id", offset_of!(RenderVertex, hair_id)),
            ],
            size_of::<RenderVertex>(),
        )
        .unwrap();
        check_struct(
            SPIRV,
            "InterpolatePush",
            &[
                ("hair_count", offset_of!(InterpolatePush, hair_count)),
                ("guide_count", offset_of!(InterpolatePush, guide_count)),
                ("points_per_hair", offset_of!(InterpolatePush, points_per_hair)),
                ("kept_points", offset_of!(InterpolatePush, kept_points)),
            ],
            size_of::<InterpolatePush>(),
        )
        .unwrap();
    }
}
