//! The renderer's own colour and depth targets, and the graph's names for them and for a
//! caller's targets ([`super::Renderer::record_frame`]).

use super::{COLOR_FORMAT, DEPTH_FORMAT};
use std::sync::Arc;
use vk_core::access::AccessType;
use vk_core::graph::{FrameGraph, ResourceId};
use vk_core::{vk, Context, Image};

/// The render size and the renderer's own targets.
pub(super) struct Targets {
    pub(super) color: Image,
    pub(super) depth: Image,
    /// Render size in pixels.
    pub(super) width: u32,
    pub(super) height: u32,
    pub(super) ids: TargetIds,
}

/// The graph's names for this frame's targets.
pub(super) struct TargetIds {
    pub(super) color: ResourceId,
    pub(super) depth: ResourceId,
    /// The caller's colour and depth targets of `record_frame` (rebound each call).
    pub(super) caller_color: ResourceId,
    pub(super) caller_depth: ResourceId,
}

impl Targets {
    /// `width` x `height` targets, registered in `graph`.
    pub(super) fn new(
        ctx: &Arc<Context>,
        width: u32,
        height: u32,
        graph: &mut FrameGraph,
    ) -> anyhow::Result<Self> {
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
        let new = AccessType::Nothing;
        let ids = TargetIds {
            color: graph.image("main colour", color.raw(), color.full_range(), new),
            depth: graph.image("main depth", depth.raw(), depth.full_range(), new),
            caller_color: graph.image("caller colour", color.raw(), color.full_range(), new),
            caller_depth: graph.image("caller depth", depth.raw(), depth.full_range(), new),
        };
        Ok(Self {
            color,
            depth,
            width,
            height,
            ids,
        })
    }
}
