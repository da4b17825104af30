//! What a frame takes and gives back across the embedding API: the caller's targets, the
//! recorded frame's report, a pass run on its own.

use vk_core::access::AccessType;
use vk_core::vk;

/// Colour and depth targets owned by the caller of
/// [`Renderer::record_frame`](super::Renderer::record_frame): at least the renderer's size
/// ([`Renderer::size`](super::Renderer::size)), in [`COLOR_FORMAT`](super::COLOR_FORMAT) (with
/// `COLOR_ATTACHMENT` usage) and [`DEPTH_FORMAT`](super::DEPTH_FORMAT)
/// (`DEPTH_STENCIL_ATTACHMENT`), one mip level and layer each.
#[derive(Debug, Clone, Copy)]
pub struct FrameTargets {
    /// The colour image.
    pub color_image: vk::Image,
    /// A 2D view of it.
    pub color_view: vk::ImageView,
    /// How the caller last used the colour image ([`AccessType::Nothing`] for a new one); its
    /// contents are dropped: the main pass clears it.
    pub color_last: AccessType,
    /// The depth image ([`DEPTH_FORMAT`](super::DEPTH_FORMAT); with the compute rasterizer,
    /// `render.raster = "compute"` or `render.path = "auto"` (the default), it must also have
    /// SAMPLED usage: the rasterizer reads the head's depth from it).
    pub depth_image: vk::Image,
    /// A 2D view of it.
    pub depth_view: vk::ImageView,
    /// How the caller last used the depth image.
    pub depth_last: AccessType,
}

/// What [`Renderer::record_frame`](super::Renderer::record_frame) recorded.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedFrame {
    /// Every pass in frame order, with whether it ran and why (or why not).
    pub passes: Vec<PassReport>,
    /// The access the colour target is left in (the main pass's attachment write): the
    /// caller's next barrier starts from it.
    pub color_access: AccessType,
    /// The access the depth target is left in.
    pub depth_access: AccessType,
}

/// One pass of a frame run pass by pass
/// ([`Renderer::frame_isolated`](super::Renderer::frame_isolated)).
#[derive(Debug, Clone, PartialEq)]
pub struct IsolatedPass {
    /// The pass name.
    pub name: String,
    /// Wall-clock time of its submission, from recording to the fence (ms).
    pub wall_ms: f64,
    /// Its GPU time by timestamps (ms; `None` for a pass the profiler does not time).
    pub gpu_ms: Option<f64>,
}

/// One pass of a recorded frame.
#[derive(Debug, Clone, PartialEq)]
pub struct PassReport {
    /// The pass name (its debug label and timestamp scope).
    pub name: String,
    /// Whether it was recorded.
    pub ran: bool,
    /// Why it ran or was skipped.
    pub why: String,
}

impl RecordedFrame {
    /// Names of the passes that ran.
    pub fn ran(&self) -> Vec<&str> {
        self.passes
            .iter()
            .filter(|p| p.ran)
            .map(|p| p.name.as_str())
            .collect()
    }
}
