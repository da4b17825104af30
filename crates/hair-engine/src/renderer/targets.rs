//! The renderer's own colour and depth targets, and the graph's names for them and for a
//! caller's targets ([`super::Renderer::record_frame`]).

use super::{FrameTargets, COLOR_FORMAT, DEPTH_FORMAT};
use std::sync::Arc;
use vk_core::graph::{FrameGraph, ResourceId};
use vk_core::{vk, Context, Image};

/// The render size, the renderer's own targets (which the graph tracks by themselves), and the
/// graph's names for a caller's targets.
pub(super) struct Targets {
    pub(super) color: Image,
    pub(super) depth: Image,
    /// Render size in pixels.
    pub(super) width: u32,
    pub(super) height: u32,
    /// The caller's colour and depth targets of `record_frame`: external images, imported into
    /// the graph by handle (registered by the first such frame, pointed at each call's after).
    caller: Option<[ResourceId; 2]>,
}

impl Targets {
    /// `width` x `height` targets.
    pub(super) fn new(ctx: &Arc<Context>, width: u32, height: u32) -> anyhow::Result<Self> {
        let color = Image::new_2d(
            ctx,
            "main colour",
            COLOR_FORMAT,
            width,
            height,
            1,
            // Copied out by read-backs and the viewer, into by the debug views.
            vk::ImageUsageFlags::COLOR_ATTACHMENT
                | vk::ImageUsageFlags::TRANSFER_SRC
                | vk::ImageUsageFlags::TRANSFER_DST,
        )?;
        let depth = Image::new_2d(
            ctx,
            "main depth",
            DEPTH_FORMAT,
            width,
            height,
            1,
            // Sampled by the k-buffer's compute rasterizer (read back by its test).
            vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT
                | vk::ImageUsageFlags::SAMPLED
                | vk::ImageUsageFlags::TRANSFER_SRC,
        )?;
        Ok(Self {
            color,
            depth,
            width,
            height,
            caller: None,
        })
    }

    /// Imports the caller's `targets` for this frame (of the renderer's own targets' shape),
    /// in their last accesses.
    pub(super) fn import_caller(&mut self, graph: &mut FrameGraph, targets: &FrameTargets) {
        let (colour_range, depth_range) = (self.color.full_range(), self.depth.full_range());
        match self.caller {
            Some([c, d]) => {
                graph.rebind_image(c, targets.color_image, colour_range, targets.color_last);
                graph.rebind_image(d, targets.depth_image, depth_range, targets.depth_last);
            }
            None => {
                let c = graph.image(
                    "caller colour",
                    targets.color_image,
                    colour_range,
                    targets.color_last,
                );
                let d = graph.image(
                    "caller depth",
                    targets.depth_image,
                    depth_range,
                    targets.depth_last,
                );
                self.caller = Some([c, d]);
            }
        }
    }

    /// The graph's names for the caller's colour and depth targets, once imported.
    pub(super) fn caller(&self) -> Option<[ResourceId; 2]> {
        self.caller
    }
}
