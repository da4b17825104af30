//! Attachments for dynamic rendering that every pass of the engine sets up the same way: a
//! colour target cleared and stored, and a depth buffer cleared to the far plane and dropped;
//! and a scope begun over a whole target with the viewport and scissor covering it.

use ash::vk;

/// A colour attachment in `COLOR_ATTACHMENT_OPTIMAL`, cleared to `rgba` and stored.
pub fn cleared_colour(view: vk::ImageView, rgba: [f32; 4]) -> vk::RenderingAttachmentInfo<'static> {
    vk::RenderingAttachmentInfo::default()
        .image_view(view)
        .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
        .load_op(vk::AttachmentLoadOp::CLEAR)
        .store_op(vk::AttachmentStoreOp::STORE)
        .clear_value(vk::ClearValue {
            color: vk::ClearColorValue { float32: rgba },
        })
}

/// A colour attachment in `COLOR_ATTACHMENT_OPTIMAL`, loaded (drawn over) and stored.
pub fn loaded_colour(view: vk::ImageView) -> vk::RenderingAttachmentInfo<'static> {
    vk::RenderingAttachmentInfo::default()
        .image_view(view)
        .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
        .load_op(vk::AttachmentLoadOp::LOAD)
        .store_op(vk::AttachmentStoreOp::STORE)
}

/// A depth attachment in `DEPTH_ATTACHMENT_OPTIMAL`, cleared to 1 (the far plane) and not
/// stored: it only orders one scope's fragments.
pub fn cleared_depth(view: vk::ImageView) -> vk::RenderingAttachmentInfo<'static> {
    vk::RenderingAttachmentInfo::default()
        .image_view(view)
        .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
        .load_op(vk::AttachmentLoadOp::CLEAR)
        .store_op(vk::AttachmentStoreOp::DONT_CARE)
        .clear_value(vk::ClearValue {
            depth_stencil: vk::ClearDepthStencilValue {
                depth: 1.0,
                stencil: 0,
            },
        })
}

/// [`cleared_depth`], stored: a later scope tests against it ([`loaded_depth`]).
pub fn cleared_depth_stored(view: vk::ImageView) -> vk::RenderingAttachmentInfo<'static> {
    cleared_depth(view).store_op(vk::AttachmentStoreOp::STORE)
}

/// A depth attachment in `DEPTH_ATTACHMENT_OPTIMAL` as an earlier scope stored it, tested
/// against and not written back (the scope's pipelines do not write depth).
pub fn loaded_depth(view: vk::ImageView) -> vk::RenderingAttachmentInfo<'static> {
    vk::RenderingAttachmentInfo::default()
        .image_view(view)
        .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
        .load_op(vk::AttachmentLoadOp::LOAD)
        .store_op(vk::AttachmentStoreOp::NONE)
}

/// Begins a dynamic-rendering scope over the whole `extent` with `colour` and `depth`
/// attachments, and sets the viewport (depth 0..1) and scissor to it.
///
/// # Safety
/// `cmd` must be recording outside any rendering scope, and the attachments' images must be in
/// the layouts the attachment infos name; the caller ends the scope with `cmd_end_rendering`.
pub unsafe fn cmd_begin_full(
    ctx: &crate::Context,
    cmd: vk::CommandBuffer,
    extent: vk::Extent2D,
    colour: &[vk::RenderingAttachmentInfo<'_>],
    depth: Option<&vk::RenderingAttachmentInfo<'_>>,
) {
    let area = vk::Rect2D {
        offset: vk::Offset2D::default(),
        extent,
    };
    let mut info = vk::RenderingInfo::default()
        .render_area(area)
        .layer_count(1)
        .color_attachments(colour);
    if let Some(d) = depth {
        info = info.depth_attachment(d);
    }
    let viewport = vk::Viewport {
        x: 0.0,
        y: 0.0,
        width: extent.width as f32,
        height: extent.height as f32,
        min_depth: 0.0,
        max_depth: 1.0,
    };
    let d = ctx.device();
    // SAFETY: the caller's contract (recording, outside a scope, attachments in their layouts).
    unsafe {
        d.cmd_begin_rendering(cmd, &info);
        d.cmd_set_viewport(cmd, 0, &[viewport]);
        d.cmd_set_scissor(cmd, 0, &[area]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colour_is_stored_and_depth_is_dropped() {
        let c = cleared_colour(vk::ImageView::null(), [0.25, 0.5, 0.75, 1.0]);
        assert_eq!(
            (c.load_op, c.store_op),
            (vk::AttachmentLoadOp::CLEAR, vk::AttachmentStoreOp::STORE)
        );
        assert_eq!(c.image_layout, vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL);
        // SAFETY: the union was written as float32 just above.
        assert_eq!(unsafe { c.clear_value.color.float32 }, [0.25, 0.5, 0.75, 1.0]);
        let d = cleared_depth(vk::ImageView::null());
        assert_eq!(
            (d.load_op, d.store_op, d.image_layout),
            (
                vk::AttachmentLoadOp::CLEAR,
                vk::AttachmentStoreOp::DONT_CARE,
                vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL
            )
        );
        // SAFETY: the union was written as depth_stencil just above.
        assert_eq!(unsafe { d.clear_value.depth_stencil.depth }, 1.0);
    }
}
