//! Named access types in the spirit of vk-sync: a pass says *how* it touches a resource
//! ([`AccessType::ComputeShaderWrite`], [`AccessType::VertexBuffer`], ...) and pure functions
//! turn a previous/next pair into the synchronization2 barrier (stages, access masks, image
//! layouts). The mapping is a table tested without a GPU.

use ash::vk;

/// How a command touches a resource.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum AccessType {
    /// No access (a resource's state before first use: contents undefined).
    Nothing,
    /// Read as an indirect-dispatch/draw argument buffer.
    IndirectBuffer,
    /// Read as an index buffer.
    IndexBuffer,
    /// Read as a vertex buffer.
    VertexBuffer,
    /// Read as a uniform buffer by a vertex shader.
    VertexShaderReadUniformBuffer,
    /// Sampled by a vertex shader.
    VertexShaderReadSampledImage,
    /// Storage buffer/image read by a vertex shader.
    VertexShaderReadOther,
    /// Read as a uniform buffer by a fragment shader.
    FragmentShaderReadUniformBuffer,
    /// Sampled by a fragment shader.
    FragmentShaderReadSampledImage,
    /// Storage buffer/image read by a fragment shader.
    FragmentShaderReadOther,
    /// Storage buffer/image written (and possibly read, atomics included) by a fragment shader.
    FragmentShaderWrite,
    /// Colour attachment read (blending reads the destination).
    ColorAttachmentRead,
    /// Colour attachment write.
    ColorAttachmentWrite,
    /// Colour attachment read and write (additive blending, as the opacity maps do).
    ColorAttachmentReadWrite,
    /// Depth attachment read (depth test without writes).
    DepthAttachmentRead,
    /// Depth attachment read and write (test and write).
    DepthAttachmentWrite,
    /// Read as a uniform buffer by a compute shader.
    ComputeShaderReadUniformBuffer,
    /// Sampled by a compute shader.
    ComputeShaderReadSampledImage,
    /// Storage buffer/image read by a compute shader.
    ComputeShaderReadOther,
    /// Storage buffer/image written (and possibly read) by a compute shader.
    ComputeShaderWrite,
    /// Source of a copy/blit.
    TransferRead,
    /// Destination of a copy/blit/clear/fill.
    TransferWrite,
    /// Read by the host after the GPU wrote it.
    HostRead,
    /// Written by the host before the GPU reads it.
    HostWrite,
    /// Presented to a swapchain.
    Present,
    /// Any access by any command (a catch-all for uploads/readbacks; general layout).
    General,
}

/// Stage, access mask and image layout of one [`AccessType`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AccessInfo {
    /// Pipeline stages that perform the access.
    pub stage: vk::PipelineStageFlags2,
    /// Memory access bits.
    pub access: vk::AccessFlags2,
    /// Image layout the access needs (UNDEFINED for `Nothing`).
    pub layout: vk::ImageLayout,
}

/// The table: what each named access means to synchronization2.
pub const fn access_info(access: AccessType) -> AccessInfo {
    use vk::AccessFlags2 as A;
    use vk::ImageLayout as L;
    use vk::PipelineStageFlags2 as S;
    let (stage, access, layout) = match access {
        AccessType::Nothing => (S::NONE, A::NONE, L::UNDEFINED),
        AccessType::IndirectBuffer => (S::DRAW_INDIRECT, A::INDIRECT_COMMAND_READ, L::UNDEFINED),
        AccessType::IndexBuffer => (S::INDEX_INPUT, A::INDEX_READ, L::UNDEFINED),
        AccessType::VertexBuffer => (S::VERTEX_ATTRIBUTE_INPUT, A::VERTEX_ATTRIBUTE_READ, L::UNDEFINED),
        AccessType::VertexShaderReadUniformBuffer => (S::VERTEX_SHADER, A::UNIFORM_READ, L::UNDEFINED),
        AccessType::VertexShaderReadSampledImage => (
            S::VERTEX_SHADER,
            A::SHADER_SAMPLED_READ,
            L::SHADER_READ_ONLY_OPTIMAL,
        ),
        AccessType::VertexShaderReadOther => (S::VERTEX_SHADER, A::SHADER_STORAGE_READ, L::GENERAL),
        AccessType::FragmentShaderReadUniformBuffer => (S::FRAGMENT_SHADER, A::UNIFORM_READ, L::UNDEFINED),
        AccessType::FragmentShaderReadSampledImage => (
            S::FRAGMENT_SHADER,
            A::SHADER_SAMPLED_READ,
            L::SHADER_READ_ONLY_OPTIMAL,
        ),
        AccessType::FragmentShaderReadOther => (S::FRAGMENT_SHADER, A::SHADER_STORAGE_READ, L::GENERAL),
        AccessType::FragmentShaderWrite => (
            S::FRAGMENT_SHADER,
            A::from_raw(A::SHADER_STORAGE_READ.as_raw() | A::SHADER_STORAGE_WRITE.as_raw()),
            L::GENERAL,
        ),
        AccessType::ColorAttachmentRead => (
            S::COLOR_ATTACHMENT_OUTPUT,
            A::COLOR_ATTACHMENT_READ,
            L::COLOR_ATTACHMENT_OPTIMAL,
        ),
        AccessType::ColorAttachmentWrite => (
            S::COLOR_ATTACHMENT_OUTPUT,
            A::COLOR_ATTACHMENT_WRITE,
            L::COLOR_ATTACHMENT_OPTIMAL,
        ),
        AccessType::ColorAttachmentReadWrite => (
            S::COLOR_ATTACHMENT_OUTPUT,
            A::from_raw(A::COLOR_ATTACHMENT_READ.as_raw() | A::COLOR_ATTACHMENT_WRITE.as_raw()),
            L::COLOR_ATTACHMENT_OPTIMAL,
        ),
        AccessType::DepthAttachmentRead => (
            S::from_raw(S::EARLY_FRAGMENT_TESTS.as_raw() | S::LATE_FRAGMENT_TESTS.as_raw()),
            A::DEPTH_STENCIL_ATTACHMENT_READ,
            L::DEPTH_ATTACHMENT_OPTIMAL,
        ),
        AccessType::DepthAttachmentWrite => (
            S::from_raw(S::EARLY_FRAGMENT_TESTS.as_raw() | S::LATE_FRAGMENT_TESTS.as_raw()),
            A::from_raw(
                A::DEPTH_STENCIL_ATTACHMENT_READ.as_raw() | A::DEPTH_STENCIL_ATTACHMENT_WRITE.as_raw(),
            ),
            L::DEPTH_ATTACHMENT_OPTIMAL,
        ),
        AccessType::ComputeShaderReadUniformBuffer => (S::COMPUTE_SHADER, A::UNIFORM_READ, L::UNDEFINED),
        AccessType::ComputeShaderReadSampledImage => (
            S::COMPUTE_SHADER,
            A::SHADER_SAMPLED_READ,
            L::SHADER_READ_ONLY_OPTIMAL,
        ),
        AccessType::ComputeShaderReadOther => (S::COMPUTE_SHADER, A::SHADER_STORAGE_READ, L::GENERAL),
        AccessType::ComputeShaderWrite => (
            S::COMPUTE_SHADER,
            A::from_raw(A::SHADER_STORAGE_READ.as_raw() | A::SHADER_STORAGE_WRITE.as_raw()),
            L::GENERAL,
        ),
        AccessType::TransferRead => (S::ALL_TRANSFER, A::TRANSFER_READ, L::TRANSFER_SRC_OPTIMAL),
        AccessType::TransferWrite => (S::ALL_TRANSFER, A::TRANSFER_WRITE, L::TRANSFER_DST_OPTIMAL),
        AccessType::HostRead => (S::HOST, A::HOST_READ, L::GENERAL),
        AccessType::HostWrite => (S::HOST, A::HOST_WRITE, L::GENERAL),
        AccessType::Present => (S::NONE, A::NONE, L::PRESENT_SRC_KHR),
        AccessType::General => (
            S::ALL_COMMANDS,
            A::from_raw(A::MEMORY_READ.as_raw() | A::MEMORY_WRITE.as_raw()),
            L::GENERAL,
        ),
    };
    AccessInfo {
        stage,
        access,
        layout,
    }
}

/// Whether the access writes memory (writes must be made available before later accesses).
pub const fn is_write(access: AccessType) -> bool {
    matches!(
        access,
        AccessType::ColorAttachmentWrite
            | AccessType::ColorAttachmentReadWrite
            | AccessType::DepthAttachmentWrite
            | AccessType::ComputeShaderWrite
            | AccessType::FragmentShaderWrite
            | AccessType::TransferWrite
            | AccessType::HostWrite
            | AccessType::General
    )
}

/// Write bits of an access mask (what a barrier's source must make available).
fn write_bits(a: vk::AccessFlags2) -> vk::AccessFlags2 {
    a & (vk::AccessFlags2::SHADER_STORAGE_WRITE
        | vk::AccessFlags2::COLOR_ATTACHMENT_WRITE
        | vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_WRITE
        | vk::AccessFlags2::TRANSFER_WRITE
        | vk::AccessFlags2::HOST_WRITE
        | vk::AccessFlags2::MEMORY_WRITE)
}

/// The synchronisation a previous/next access pair needs, independent of the resource kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Dependency {
    /// Source stages (the previous accesses).
    pub src_stage: vk::PipelineStageFlags2,
    /// Source access: only the writes, which is what must be made available.
    pub src_access: vk::AccessFlags2,
    /// Destination stages (the next accesses).
    pub dst_stage: vk::PipelineStageFlags2,
    /// Destination access: empty for a write-after-read (an execution dependency suffices).
    pub dst_access: vk::AccessFlags2,
    /// Layout before (images).
    pub old_layout: vk::ImageLayout,
    /// Layout after (images).
    pub new_layout: vk::ImageLayout,
}

fn combine(list: &[AccessType]) -> (vk::PipelineStageFlags2, vk::AccessFlags2, vk::ImageLayout) {
    let mut stage = vk::PipelineStageFlags2::NONE;
    let mut access = vk::AccessFlags2::NONE;
    let mut layout = vk::ImageLayout::UNDEFINED;
    for &a in list {
        let i = access_info(a);
        stage |= i.stage;
        access |= i.access;
        if layout == vk::ImageLayout::UNDEFINED {
            layout = i.layout;
        } else if i.layout != layout && i.layout != vk::ImageLayout::UNDEFINED {
            // Accesses that disagree on the layout share GENERAL.
            layout = vk::ImageLayout::GENERAL;
        }
    }
    (stage, access, layout)
}

/// The dependency from `prev` to `next` for a buffer, or `None` when none is needed (only
/// reads on both sides).
pub fn buffer_dependency(prev: &[AccessType], next: &[AccessType]) -> Option<Dependency> {
    let prev_writes = prev.iter().any(|&a| is_write(a));
    let next_writes = next.iter().any(|&a| is_write(a));
    if !prev_writes && !next_writes {
        return None;
    }
    let (src_stage, src_access, _) = combine(prev);
    let (dst_stage, dst_access, _) = combine(next);
    if src_stage == vk::PipelineStageFlags2::NONE {
        // Nothing happened before: no hazard to guard against.
        return None;
    }
    Some(Dependency {
        src_stage,
        src_access: write_bits(src_access),
        dst_stage,
        dst_access: if prev_writes {
            dst_access
        } else {
            vk::AccessFlags2::NONE
        },
        old_layout: vk::ImageLayout::UNDEFINED,
        new_layout: vk::ImageLayout::UNDEFINED,
    })
}

/// The dependency from `prev` to `next` for an image. A layout change is a write, so it always
/// needs a barrier; `discard` (or `prev == [Nothing]`) transitions from UNDEFINED, dropping the
/// contents.
pub fn image_dependency(prev: &[AccessType], next: &[AccessType], discard: bool) -> Option<Dependency> {
    let (src_stage, src_access, old) = combine(prev);
    let (dst_stage, dst_access, new) = combine(next);
    let old_layout = if discard { vk::ImageLayout::UNDEFINED } else { old };
    let prev_writes = prev.iter().any(|&a| is_write(a));
    let next_writes = next.iter().any(|&a| is_write(a));
    let transition = old_layout != new;
    if !transition && !prev_writes && !next_writes {
        return None;
    }
    Some(Dependency {
        src_stage,
        src_access: write_bits(src_access),
        dst_stage: if dst_stage == vk::PipelineStageFlags2::NONE {
            // Present: the transition must finish before the semaphore signal.
            vk::PipelineStageFlags2::ALL_COMMANDS
        } else {
            dst_stage
        },
        dst_access: if prev_writes || transition {
            dst_access
        } else {
            vk::AccessFlags2::NONE
        },
        old_layout,
        new_layout: new,
    })
}

/// A buffer memory barrier for `prev` -> `next` on the whole buffer, or `None`.
pub fn buffer_barrier(
    buffer: vk::Buffer,
    prev: &[AccessType],
    next: &[AccessType],
) -> Option<vk::BufferMemoryBarrier2<'static>> {
    let d = buffer_dependency(prev, next)?;
    Some(
        vk::BufferMemoryBarrier2::default()
            .src_stage_mask(d.src_stage)
            .src_access_mask(d.src_access)
            .dst_stage_mask(d.dst_stage)
            .dst_access_mask(d.dst_access)
            .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .buffer(buffer)
            .offset(0)
            .size(vk::WHOLE_SIZE),
    )
}

/// An image memory barrier for `prev` -> `next`, or `None`.
pub fn image_barrier(
    image: vk::Image,
    range: vk::ImageSubresourceRange,
    prev: &[AccessType],
    next: &[AccessType],
    discard: bool,
) -> Option<vk::ImageMemoryBarrier2<'static>> {
    let d = image_dependency(prev, next, discard)?;
    Some(
        vk::ImageMemoryBarrier2::default()
            .src_stage_mask(d.src_stage)
            .src_access_mask(d.src_access)
            .dst_stage_mask(d.dst_stage)
            .dst_access_mask(d.dst_access)
            .old_layout(d.old_layout)
            .new_layout(d.new_layout)
            .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .image(image)
            .subresource_range(range),
    )
}

/// Records the buffer barriers and image barriers as one `vkCmdPipelineBarrier2`.
pub fn cmd_barriers(
    ctx: &crate::Context,
    cmd: vk::CommandBuffer,
    buffers: &[vk::BufferMemoryBarrier2<'_>],
    images: &[vk::ImageMemoryBarrier2<'_>],
) {
    if buffers.is_empty() && images.is_empty() {
        return;
    }
    let dep = vk::DependencyInfo::default()
        .buffer_memory_barriers(buffers)
        .image_memory_barriers(images);
    // SAFETY: `cmd` is recording (caller contract); the barriers reference live resources.
    unsafe { ctx.device().cmd_pipeline_barrier2(cmd, &dep) };
}

/// Records the barrier for one buffer, if one is needed.
pub fn cmd_buffer_barrier(
    ctx: &crate::Context,
    cmd: vk::CommandBuffer,
    buffer: vk::Buffer,
    prev: &[AccessType],
    next: &[AccessType],
) {
    if let Some(b) = buffer_barrier(buffer, prev, next) {
        cmd_barriers(ctx, cmd, &[b], &[]);
    }
}

/// Records the barrier for one image, if one is needed.
pub fn cmd_image_barrier(
    ctx: &crate::Context,
    cmd: vk::CommandBuffer,
    image: vk::Image,
    range: vk::ImageSubresourceRange,
    prev: &[AccessType],
    next: &[AccessType],
    discard: bool,
) {
    if let Some(b) = image_barrier(image, range, prev, next, discard) {
        cmd_barriers(ctx, cmd, &[], &[b]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use vk::AccessFlags2 as A;
    use vk::ImageLayout as L;
    use vk::PipelineStageFlags2 as S;

    #[test]
    fn table_rows() {
        let rows = [
            (
                AccessType::VertexBuffer,
                S::VERTEX_ATTRIBUTE_INPUT,
                A::VERTEX_ATTRIBUTE_READ,
                L::UNDEFINED,
            ),
            (
                AccessType::ComputeShaderWrite,
                S::COMPUTE_SHADER,
                A::SHADER_STORAGE_READ | A::SHADER_STORAGE_WRITE,
                L::GENERAL,
            ),
            (
                AccessType::ColorAttachmentWrite,
                S::COLOR_ATTACHMENT_OUTPUT,
                A::COLOR_ATTACHMENT_WRITE,
                L::COLOR_ATTACHMENT_OPTIMAL,
            ),
            (
                AccessType::FragmentShaderReadSampledImage,
                S::FRAGMENT_SHADER,
                A::SHADER_SAMPLED_READ,
                L::SHADER_READ_ONLY_OPTIMAL,
            ),
            (
                AccessType::TransferRead,
                S::ALL_TRANSFER,
                A::TRANSFER_READ,
                L::TRANSFER_SRC_OPTIMAL,
            ),
            (
                AccessType::FragmentShaderWrite,
                S::FRAGMENT_SHADER,
                A::SHADER_STORAGE_READ | A::SHADER_STORAGE_WRITE,
                L::GENERAL,
            ),
            (AccessType::Present, S::NONE, A::NONE, L::PRESENT_SRC_KHR),
        ];
        for (a, s, acc, l) in rows {
            assert_eq!(
                access_info(a),
                AccessInfo {
                    stage: s,
                    access: acc,
                    layout: l
                },
                "{a:?}"
            );
        }
    }

    #[test]
    fn compute_write_to_vertex_buffer() {
        let d = buffer_dependency(&[AccessType::ComputeShaderWrite], &[AccessType::VertexBuffer]).unwrap();
        assert_eq!(d.src_stage, S::COMPUTE_SHADER);
        assert_eq!(
            d.src_access,
            A::SHADER_STORAGE_WRITE,
            "only the write needs making available"
        );
        assert_eq!(d.dst_stage, S::VERTEX_ATTRIBUTE_INPUT);
        assert_eq!(d.dst_access, A::VERTEX_ATTRIBUTE_READ);
    }

    #[test]
    fn read_after_read_needs_nothing() {
        assert!(
            buffer_dependency(&[AccessType::VertexBuffer], &[AccessType::ComputeShaderReadOther]).is_none()
        );
    }

    #[test]
    fn write_after_read_is_execution_only() {
        let d = buffer_dependency(&[AccessType::VertexBuffer], &[AccessType::ComputeShaderWrite]).unwrap();
        assert_eq!(d.src_access, A::NONE);
        assert_eq!(d.dst_access, A::NONE);
        assert_eq!(d.src_stage, S::VERTEX_ATTRIBUTE_INPUT);
        assert_eq!(d.dst_stage, S::COMPUTE_SHADER);
    }

    #[test]
    fn write_after_write_makes_writes_visible() {
        let d = buffer_dependency(
            &[AccessType::ComputeShaderWrite],
            &[AccessType::ComputeShaderWrite],
        )
        .unwrap();
        assert_eq!(d.src_access, A::SHADER_STORAGE_WRITE);
        assert_eq!(d.dst_access, A::SHADER_STORAGE_READ | A::SHADER_STORAGE_WRITE);
    }

    #[test]
    fn first_use_of_a_buffer_needs_no_barrier() {
        assert!(buffer_dependency(&[AccessType::Nothing], &[AccessType::ComputeShaderWrite]).is_none());
    }

    #[test]
    fn attachment_to_sampled_transitions_layout() {
        let d = image_dependency(
            &[AccessType::ColorAttachmentReadWrite],
            &[AccessType::FragmentShaderReadSampledImage],
            false,
        )
        .unwrap();
        assert_eq!(d.old_layout, L::COLOR_ATTACHMENT_OPTIMAL);
        assert_eq!(d.new_layout, L::SHADER_READ_ONLY_OPTIMAL);
        assert_eq!(d.src_access, A::COLOR_ATTACHMENT_WRITE);
        assert_eq!(d.dst_access, A::SHADER_SAMPLED_READ);
    }

    #[test]
    fn discard_transitions_from_undefined() {
        let d = image_dependency(
            &[AccessType::FragmentShaderReadSampledImage],
            &[AccessType::ColorAttachmentWrite],
            true,
        )
        .unwrap();
        assert_eq!(d.old_layout, L::UNDEFINED);
        assert_eq!(d.new_layout, L::COLOR_ATTACHMENT_OPTIMAL);
    }

    #[test]
    fn sampled_to_sampled_needs_no_barrier_but_a_layout_change_does() {
        assert!(image_dependency(
            &[AccessType::FragmentShaderReadSampledImage],
            &[AccessType::ComputeShaderReadSampledImage],
            false
        )
        .is_none());
        let d = image_dependency(
            &[AccessType::FragmentShaderReadSampledImage],
            &[AccessType::TransferRead],
            false,
        )
        .unwrap();
        assert_eq!(
            (d.old_layout, d.new_layout),
            (L::SHADER_READ_ONLY_OPTIMAL, L::TRANSFER_SRC_OPTIMAL)
        );
    }

    #[test]
    fn present_waits_for_all_commands() {
        let d = image_dependency(&[AccessType::ColorAttachmentWrite], &[AccessType::Present], false).unwrap();
        assert_eq!(d.new_layout, L::PRESENT_SRC_KHR);
        assert_eq!(d.dst_stage, S::ALL_COMMANDS);
    }

    #[test]
    fn every_write_type_has_a_write_bit() {
        let all = [
            AccessType::ColorAttachmentWrite,
            AccessType::ColorAttachmentReadWrite,
            AccessType::DepthAttachmentWrite,
            AccessType::ComputeShaderWrite,
            AccessType::TransferWrite,
            AccessType::HostWrite,
            AccessType::General,
        ];
        for a in all {
            assert!(is_write(a));
            assert_ne!(write_bits(access_info(a).access), A::NONE, "{a:?}");
        }
    }
}
