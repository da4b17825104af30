//! The hair pass: render hairs drawn as an indexed line list, shaded with Marschner through
//! the lookup tables (or analytically), shadowed by the opacity maps, blended by coverage.
//! Shaders: `shaders/render/hair.vert`, `hair.frag`. CPU reference of the shading:
//! [`crate::marschner::lut::eval_lut`] / [`crate::marschner::reference`] and
//! [`crate::shadow`]'s CPU model.

use crate::marschner::LutVariant;
use crate::shadow::OsmLookupKind;
use std::collections::HashMap;
use std::sync::Arc;
use vk_core::access::AccessType;
use vk_core::pipeline::{BindingDesc, Blend, Bound, DescriptorKind, GraphicsPipeline, GraphicsPipelineDesc};
use vk_core::{vk, Context};

/// How the hair fragment shader evaluates the scattering function.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum ShadingMode {
    /// The seed's factored lookup tables.
    #[default]
    Lut,
    /// The full model per pixel (for error and cost measurements).
    Analytic,
}

/// Pipeline variant (specialization constants: a switched-off feature is compiled out).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct HairVariant {
    /// Opacity-map shadows on.
    pub shadows: bool,
    /// Tables or analytic.
    pub shading: ShadingMode,
    /// Table axes.
    pub lut_variant: LutVariant,
    /// Lobes evaluated: [`LOBE_R`] | [`LOBE_TT`] | [`LOBE_TRT`] (hair.frag's `LOBES`). A lobe
    /// with strength 0 is left out (see [`lobe_mask`]) and costs nothing per pixel.
    pub lobes: u32,
    /// Multiple scattering by dual scattering (the table at binding 7) instead of the stand-in
    /// diffuse lobe (hair.frag's `DUAL`).
    pub dual: bool,
}

/// Lobe-mask bit of the R (surface reflection) lobe.
pub const LOBE_R: u32 = 1;
/// Lobe-mask bit of the TT (transmission) lobe.
pub const LOBE_TT: u32 = 2;
/// Lobe-mask bit of the TRT (internal reflection) lobe.
pub const LOBE_TRT: u32 = 4;
/// Every lobe: the unmasked shader.
pub const ALL_LOBES: u32 = LOBE_R | LOBE_TT | LOBE_TRT;

/// The mask of the lobes whose strength (R, TT, TRT) is not zero.
pub fn lobe_mask(strength: [f64; 3]) -> u32 {
    [LOBE_R, LOBE_TT, LOBE_TRT]
        .into_iter()
        .zip(strength)
        .filter(|&(_, s)| s != 0.0)
        .fold(0, |mask, (bit, _)| mask | bit)
}

/// Binding of the frame uniform block (`frame_common.glsl`).
pub const FRAME_BINDING: BindingDesc = BindingDesc {
    binding: 0,
    kind: DescriptorKind::UniformBuffer,
    name: "frame",
};

/// Binding of the dual-scattering table (`DualTable` in hair_shading.glsl).
pub const DUAL_TABLE_BINDING: u32 = 7;

/// First binding of the opacity-map look-up (`OSM_BINDING_BASE` in hair.frag and surface.frag).
pub const OSM_BINDING_BASE: u32 = 8;

/// Bindings of hair.vert + hair.frag, declared once.
pub fn hair_bindings() -> Vec<BindingDesc> {
    let mut b = vec![
        FRAME_BINDING,
        BindingDesc {
            binding: 1,
            kind: DescriptorKind::UniformBuffer,
            name: "marschner",
        },
        BindingDesc {
            binding: 2,
            kind: DescriptorKind::CombinedImageSampler,
            name: "m_table",
        },
        BindingDesc {
            binding: 3,
            kind: DescriptorKind::CombinedImageSampler,
            name: "n0_table",
        },
        BindingDesc {
            binding: 4,
            kind: DescriptorKind::CombinedImageSampler,
            name: "n1_table",
        },
        BindingDesc {
            binding: DUAL_TABLE_BINDING,
            kind: DescriptorKind::CombinedImageSampler,
            name: "dual_table",
        },
    ];
    b.extend(crate::shadow::gpu::lookup_bindings(OSM_BINDING_BASE));
    b
}

/// Vertex input of the hair pass: every field of [`crate::hair_vertex::HairVertex`] (hair_geom's
/// `RenderVertex`): position at location 0, `s` at 1, tangent at 2, `hair_id` at 3.
pub fn render_vertex_input() -> (
    [vk::VertexInputBindingDescription; 1],
    [vk::VertexInputAttributeDescription; 4],
) {
    use crate::hair_vertex::{hair_id_at, hair_vertex_input, position_at, s_at, tangent_at};
    hair_vertex_input([position_at(0), s_at(1), tangent_at(2), hair_id_at(3)])
}

/// What one hair draw binds.
pub struct HairDraw<'a> {
    /// Frame uniforms (UBO).
    pub frame_ubo: vk::Buffer,
    /// MarschnerGpuParams (UBO).
    pub marschner_ubo: vk::Buffer,
    /// The lookup tables, in SHADER_READ_ONLY_OPTIMAL.
    pub luts: &'a crate::marschner::gpu_pass::MarschnerLuts,
    /// The opacity maps, in SHADER_READ_ONLY_OPTIMAL.
    pub osm: &'a crate::shadow::gpu::OpacityMaps,
    /// Render-hair vertices.
    pub vertex_buffer: vk::Buffer,
    /// u32 line-list indices.
    pub index_buffer: vk::Buffer,
    /// Number of indices.
    pub index_count: u32,
}

/// The look-up a pipeline is specialised for: the maps' kind with shadows on; with them off the
/// look-up is compiled out, so one kind keys every such pipeline (no copy per kind).
pub(crate) fn lookup_kind_for(shadows: bool, osm: &crate::shadow::gpu::OpacityMaps) -> OsmLookupKind {
    if shadows {
        osm.lookup_kind()
    } else {
        OsmLookupKind::default()
    }
}

/// The specialization constants of `hair_shading.glsl` for `variant` reading maps of `lookup`.
pub(crate) fn shading_spec(variant: HairVariant, lookup: OsmLookupKind) -> [(u32, u32); 6] {
    [
        (0, u32::from(variant.shadows)),
        (
            1,
            match variant.shading {
                ShadingMode::Lut => 0,
                ShadingMode::Analytic => 1,
            },
        ),
        (
            2,
            match variant.lut_variant {
                LutVariant::Sine => 0,
                LutVariant::Angle => 1,
            },
        ),
        (3, variant.lobes & ALL_LOBES),
        (4, u32::from(variant.dual)),
        lookup.spec_constant(),
    ]
}

/// The hair pass: one pipeline per variant, made on first use.
pub struct HairPass {
    ctx: Arc<Context>,
    color_format: vk::Format,
    depth_format: vk::Format,
    pipelines: HashMap<(HairVariant, OsmLookupKind), GraphicsPipeline>,
}

impl HairPass {
    /// How [`Self::record`] reads the render vertices.
    pub const VERTICES_ACCESS: AccessType = AccessType::VertexBuffer;
    /// How it reads the lookup tables and the opacity maps.
    pub const SAMPLED_ACCESS: AccessType = AccessType::FragmentShaderReadSampledImage;
    /// How it reads the dual-scattering table.
    pub const DUAL_TABLE_ACCESS: AccessType = AccessType::FragmentShaderReadSampledImage;
    /// How it uses the colour attachment (blended over the head).
    pub const COLOR_ACCESS: AccessType = AccessType::ColorAttachmentReadWrite;
    /// How it uses the depth attachment (tested; the head wrote it).
    pub const DEPTH_ACCESS: AccessType = AccessType::DepthAttachmentWrite;

    /// A pass drawing into `color_format` with a `depth_format` depth attachment (test only).
    pub fn new(ctx: &Arc<Context>, color_format: vk::Format, depth_format: vk::Format) -> Self {
        Self {
            ctx: Arc::clone(ctx),
            color_format,
            depth_format,
            pipelines: HashMap::new(),
        }
    }

    fn pipeline(
        &mut self,
        variant: HairVariant,
        lookup: OsmLookupKind,
    ) -> vk_core::Result<&GraphicsPipeline> {
        let key = (variant, lookup);
        if !self.pipelines.contains_key(&key) {
            let (vb, va) = render_vertex_input();
            let spec = shading_spec(variant, lookup);
            let bindings = hair_bindings();
            let p = GraphicsPipeline::new(
                &self.ctx,
                &GraphicsPipelineDesc {
                    name: "hair",
                    vertex: crate::shaders::HAIR_VERT,
                    fragment: crate::shaders::HAIR_FRAG,
                    bindings: &bindings,
                    push_size: 0,
                    vertex_bindings: &vb,
                    vertex_attributes: &va,
                    topology: vk::PrimitiveTopology::LINE_LIST,
                    primitive_restart: false,
                    color: &[(self.color_format, Blend::PremultipliedOver)],
                    depth_format: Some(self.depth_format),
                    depth_test: true,
                    depth_write: false,
                    cull: vk::CullModeFlags::NONE,
                    spec: &spec,
                },
            )?;
            self.pipelines.insert(key, p);
        }
        Ok(&self.pipelines[&key])
    }

    /// Records the draw inside an active dynamic-rendering scope. Reads: the vertex buffer
    /// (VertexBuffer), indices (IndexBuffer), frame/marschner UBOs, tables and opacity maps
    /// (FragmentShaderReadSampledImage); writes the colour attachment (blend) and tests depth.
    pub fn record(
        &mut self,
        cmd: vk::CommandBuffer,
        variant: HairVariant,
        draw: &HairDraw<'_>,
    ) -> vk_core::Result<()> {
        if draw.index_count == 0 {
            return Ok(());
        }
        let mut resources = vec![Bound::Buffer(draw.frame_ubo), Bound::Buffer(draw.marschner_ubo)];
        resources.extend(draw.luts.shading_bound());
        resources.extend(draw.osm.lookup_bound());
        let ctx = Arc::clone(&self.ctx);
        let p = self.pipeline(variant, lookup_kind_for(variant.shadows, draw.osm))?;
        p.bind(cmd, &resources, &[]);
        // SAFETY: inside dynamic rendering with the pipeline bound; buffers are live.
        unsafe {
            ctx.device().cmd_set_line_width(cmd, 1.0);
            ctx.device()
                .cmd_bind_vertex_buffers(cmd, 0, &[draw.vertex_buffer], &[0]);
            ctx.device()
                .cmd_bind_index_buffer(cmd, draw.index_buffer, 0, vk::IndexType::UINT32);
            ctx.device().cmd_draw_indexed(cmd, draw.index_count, 1, 0, 0, 0);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hair_bindings_match_the_shaders() {
        let all = hair_bindings();
        // Each stage sees a subset; together they use exactly the declared set.
        let vs: Vec<_> = all.iter().copied().filter(|b| b.binding == 0).collect();
        vk_core::reflect::check_bindings(crate::shaders::HAIR_VERT, &vs).unwrap();
        vk_core::reflect::check_bindings(crate::shaders::HAIR_FRAG, &all).unwrap();
    }

    #[test]
    fn lobe_mask_leaves_out_exactly_the_zero_strengths() {
        assert_eq!(lobe_mask([1.0, 1.0, 1.0]), ALL_LOBES);
        assert_eq!(lobe_mask([0.0, 0.5, 2.0]), LOBE_TT | LOBE_TRT);
        assert_eq!(lobe_mask([0.3, 0.0, 0.0]), LOBE_R);
        assert_eq!(lobe_mask([0.0, 0.0, 0.0]), 0);
        // A negative strength is not zero: the lobe is still evaluated.
        assert_eq!(lobe_mask([-1.0, 0.0, 1.0]), LOBE_R | LOBE_TRT);
    }

    #[test]
    fn frame_uniforms_layout_matches_the_shader() {
        use crate::frame_uniforms::FrameUniforms as F;
        use std::mem::offset_of;
        vk_core::reflect::check_struct(
            crate::shaders::HAIR_FRAG,
            "FrameUniforms",
            &[
                ("view_proj", offset_of!(F, view_proj)),
                ("head_model", offset_of!(F, head_model)),
                ("camera_pos", offset_of!(F, camera_pos)),
                ("light_dir", offset_of!(F, light_dir)),
                ("light_radiance", offset_of!(F, light_radiance)),
                ("ambient", offset_of!(F, ambient)),
                ("hair_style", offset_of!(F, hair_style)),
                ("hair_ambient", offset_of!(F, hair_ambient)),
                ("dual", offset_of!(F, dual)),
                ("lod", offset_of!(F, lod)),
            ],
            std::mem::size_of::<F>(),
        )
        .unwrap();
    }
}
