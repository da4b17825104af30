//! The foundation's own passes: a compute round trip (`shaders/core/scale_buffer.comp`) and a
//! test triangle (`shaders/core/triangle.*`), used by `nalu render` before the hair passes
//! land and by the foundation tests.

use crate::pipeline::{BindingDesc, ComputePipeline, DescriptorKind};
use crate::{Context, Result};
use std::sync::Arc;

/// One element of the round-trip buffer (`struct Sample` in `scale_buffer.comp`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Sample {
    /// The value transformed in place.
    pub value: f32,
    /// Written by the shader with its invocation index.
    pub index: u32,
}

/// Push constants of `scale_buffer.comp` (`ScalePush`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ScalePush {
    /// Multiplier.
    pub scale: f32,
    /// Added after scaling.
    pub offset: f32,
    /// Number of valid samples (the dispatch rounds up; the shader bounds-checks).
    pub count: u32,
}

/// Bindings of `scale_buffer.comp`.
pub const SCALE_BINDINGS: &[BindingDesc] = &[BindingDesc {
    binding: 0,
    kind: DescriptorKind::StorageBuffer,
    name: "values",
}];

/// Workgroup size of `scale_buffer.comp`.
pub const SCALE_GROUP_SIZE: u32 = 64;

/// The CPU reference of `scale_buffer.comp`.
pub fn scale_reference(input: &[Sample], push: &ScalePush) -> Vec<Sample> {
    input
        .iter()
        .enumerate()
        .map(|(i, s)| {
            if (i as u32) < push.count {
                Sample {
                    value: s.value * push.scale + push.offset,
                    index: i as u32,
                }
            } else {
                *s
            }
        })
        .collect()
}

/// Builds the round-trip pipeline.
pub fn scale_pipeline(ctx: &Arc<Context>) -> Result<ComputePipeline> {
    ComputePipeline::new(
        ctx,
        "scale_buffer",
        crate::shaders::SCALE_BUFFER_COMP,
        SCALE_BINDINGS,
        std::mem::size_of::<ScalePush>() as u32,
        &[],
    )
}

/// Clear colour of the test-triangle image (linear RGBA).
pub const TRIANGLE_CLEAR: [f32; 4] = [0.05, 0.06, 0.08, 1.0];

/// The test triangle's corners in normalised device coordinates (Vulkan: x right, y down),
/// as in `triangle.vert`.
pub const TRIANGLE_NDC: [[f32; 2]; 3] = [[0.0, -0.6], [0.6, 0.5], [-0.6, 0.5]];

/// Renders the test triangle into a `width` x `height` RGBA8 (UNORM) image and reads it back,
/// row-major, 4 bytes per pixel. Uses dynamic rendering and named-access barriers.
pub fn render_triangle(ctx: &Arc<Context>, width: u32, height: u32) -> Result<Vec<u8>> {
    use crate::access::{cmd_image_barrier, AccessType};
    use crate::pipeline::{Blend, GraphicsPipeline, GraphicsPipelineDesc};
    use ash::vk;
    let format = vk::Format::R8G8B8A8_UNORM;
    let target = crate::Image::new_2d(
        ctx,
        "triangle target",
        format,
        width,
        height,
        1,
        vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC,
    )?;
    let pipeline = GraphicsPipeline::new(
        ctx,
        &GraphicsPipelineDesc {
            name: "test triangle",
            vertex: crate::shaders::TRIANGLE_VERT,
            fragment: crate::shaders::TRIANGLE_FRAG,
            bindings: &[],
            push_size: 0,
            vertex_bindings: &[],
            vertex_attributes: &[],
            topology: vk::PrimitiveTopology::TRIANGLE_LIST,
            primitive_restart: false,
            color: &[(format, Blend::Opaque)],
            depth_format: None,
            depth_test: false,
            depth_write: false,
            cull: vk::CullModeFlags::NONE,
            spec: &[],
        },
    )?;
    ctx.submit_and_wait(|cmd| {
        let range = target.full_range();
        cmd_image_barrier(
            ctx,
            cmd,
            target.raw(),
            range,
            &[AccessType::Nothing],
            &[AccessType::ColorAttachmentWrite],
            true,
        );
        let attachments = [crate::rendering::cleared_colour(target.view(), TRIANGLE_CLEAR)];
        let device = ctx.device();
        ctx.cmd_begin_label(cmd, "test triangle");
        let extent = vk::Extent2D { width, height };
        // SAFETY: cmd is recording; the target is in COLOR_ATTACHMENT_OPTIMAL after the barrier.
        unsafe { crate::rendering::cmd_begin_full(ctx, cmd, extent, &attachments, None) };
        pipeline.bind(cmd, &[], &[]);
        // SAFETY: inside the rendering scope with the pipeline bound.
        unsafe {
            device.cmd_draw(cmd, 3, 1, 0, 0);
            device.cmd_end_rendering(cmd);
        }
        ctx.cmd_end_label(cmd);
        Ok(())
    })?;
    target.download_layer(0, AccessType::ColorAttachmentWrite, 4)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::{offset_of, size_of};

    #[test]
    fn bindings_match_the_shader() {
        crate::reflect::check_bindings(crate::shaders::SCALE_BUFFER_COMP, SCALE_BINDINGS).unwrap();
    }

    #[test]
    fn sample_layout_matches_the_shader() {
        crate::reflect::check_struct(
            crate::shaders::SCALE_BUFFER_COMP,
            "Sample",
            &[
                ("value", offset_of!(Sample, value)),
                ("index", offset_of!(Sample, index)),
            ],
            size_of::<Sample>(),
        )
        .unwrap();
    }

    #[test]
    fn push_layout_matches_the_shader() {
        crate::reflect::check_struct(
            crate::shaders::SCALE_BUFFER_COMP,
            "ScalePush",
            &[
                ("scale", offset_of!(ScalePush, scale)),
                ("offset", offset_of!(ScalePush, offset)),
                ("count", offset_of!(ScalePush, count)),
            ],
            size_of::<ScalePush>(),
        )
        .unwrap();
    }

    #[test]
    fn a_wrong_offset_is_caught() {
        let err = crate::reflect::check_struct(
            crate::shaders::SCALE_BUFFER_COMP,
            "Sample",
            &[("value", 0), ("index", 8)],
            12,
        )
        .unwrap_err();
        assert!(err.contains("index") && err.contains("stride"), "{err}");
    }

    #[test]
    fn a_wrong_binding_is_caught() {
        let wrong = [BindingDesc {
            binding: 1,
            kind: DescriptorKind::StorageBuffer,
            name: "values",
        }];
        assert!(crate::reflect::check_bindings(crate::shaders::SCALE_BUFFER_COMP, &wrong).is_err());
    }
}
