//! A window surface's swapchain that survives resize, minimise and out-of-date.
//!
//! The caller creates the `vk::SurfaceKHR` (for example with `ash-window`, which keeps this
//! crate free of windowing dependencies) and hands it over; [`Swapchain`] owns it from then
//! on. Each frame [`Swapchain::acquire`] either returns an image or `None` when nothing can be
//! drawn now (a minimised window has a zero extent); a stale swapchain (out of date,
//! suboptimal, or a window size that no longer matches) is recreated inside `acquire`, so the
//! caller never handles `VK_ERROR_OUT_OF_DATE_KHR` itself.
//!
//! Synchronisation of one frame (what [`AcquiredImage`] provides):
//! - the acquire semaphore is waited at the stages of the image's first access this frame
//!   ([`AcquiredImage::wait_info`]), and [`AcquiredImage::first_use_barrier`] starts its
//!   layout transition at those same stages, so the transition is ordered after the
//!   presentation engine has released the image;
//! - [`AcquiredImage::present_barrier`] moves the image to `PRESENT_SRC` at the end of the
//!   frame with `ALL_COMMANDS` as its destination, which is where
//!   [`AcquiredImage::signal_info`] signals the present semaphore;
//! - present semaphores are per image: one is reused only when its image is acquired again,
//!   which implies its previous presentation has consumed it.
//!
//! The choice functions ([`choose_image_count`], [`choose_extent`], [`choose_format`],
//! [`choose_present_mode`]) are pure and tested without a device.

use crate::access::{self, AccessType};
use crate::error::{Result, VkError, VkResultExt};
use crate::Context;
use ash::vk;
use std::sync::Arc;

/// Swapchain images to ask for: one more than the minimum so the application does not wait on
/// the presentation engine, clamped to the maximum. A `max_image_count` of 0 means "no limit"
/// (Mesa reports that), so it must not clamp to 0.
pub fn choose_image_count(caps: &vk::SurfaceCapabilitiesKHR) -> u32 {
    let want = caps.min_image_count.max(1) + 1;
    if caps.max_image_count == 0 {
        want
    } else {
        want.min(caps.max_image_count)
    }
}

/// The swapchain extent: the surface's current extent when it has one, otherwise the window's
/// size in pixels clamped to the allowed range (`current_extent == u32::MAX` means the
/// swapchain decides). A zero component means the window is minimised: nothing to draw.
pub fn choose_extent(caps: &vk::SurfaceCapabilitiesKHR, window_px: vk::Extent2D) -> vk::Extent2D {
    if caps.current_extent.width != u32::MAX {
        return caps.current_extent;
    }
    vk::Extent2D {
        width: window_px
            .width
            .clamp(caps.min_image_extent.width, caps.max_image_extent.width.max(1)),
        height: window_px
            .height
            .clamp(caps.min_image_extent.height, caps.max_image_extent.height.max(1)),
    }
}

/// The surface format: an 8-bit sRGB format in the sRGB colour space when `srgb` (so linear
/// shader output is encoded by the hardware), otherwise an 8-bit UNORM one; the first listed
/// format when neither is offered. `None` only for an empty list.
pub fn choose_format(formats: &[vk::SurfaceFormatKHR], srgb: bool) -> Option<vk::SurfaceFormatKHR> {
    let wanted: &[vk::Format] = if srgb {
        &[vk::Format::B8G8R8A8_SRGB, vk::Format::R8G8B8A8_SRGB]
    } else {
        &[vk::Format::B8G8R8A8_UNORM, vk::Format::R8G8B8A8_UNORM]
    };
    // A single UNDEFINED entry means the surface takes any format.
    if formats.len() == 1 && formats[0].format == vk::Format::UNDEFINED {
        return Some(vk::SurfaceFormatKHR {
            format: wanted[0],
            color_space: vk::ColorSpaceKHR::SRGB_NONLINEAR,
        });
    }
    wanted
        .iter()
        .find_map(|&w| {
            formats
                .iter()
                .find(|f| f.format == w && f.color_space == vk::ColorSpaceKHR::SRGB_NONLINEAR)
                .copied()
        })
        .or_else(|| formats.first().copied())
}

/// The present mode: FIFO (always supported, vsync) when `vsync`, otherwise MAILBOX, then
/// IMMEDIATE, then FIFO.
pub fn choose_present_mode(modes: &[vk::PresentModeKHR], vsync: bool) -> vk::PresentModeKHR {
    if !vsync {
        for m in [vk::PresentModeKHR::MAILBOX, vk::PresentModeKHR::IMMEDIATE] {
            if modes.contains(&m) {
                return m;
            }
        }
    }
    vk::PresentModeKHR::FIFO
}

/// What the swapchain is for.
#[derive(Debug, Clone, Copy)]
pub struct SwapchainConfig {
    /// Image usage the caller cannot work without (creation fails if unsupported).
    pub required_usage: vk::ImageUsageFlags,
    /// Image usage added when the surface supports it (e.g. TRANSFER_SRC for screenshots);
    /// [`Swapchain::usage`] says what was granted.
    pub optional_usage: vk::ImageUsageFlags,
    /// Prefer an sRGB format.
    pub srgb: bool,
    /// FIFO (true) or the lowest-latency mode offered (false).
    pub vsync: bool,
}

impl Default for SwapchainConfig {
    fn default() -> Self {
        Self {
            required_usage: vk::ImageUsageFlags::COLOR_ATTACHMENT,
            optional_usage: vk::ImageUsageFlags::empty(),
            srgb: true,
            vsync: true,
        }
    }
}

/// One acquired image and the semaphores of its frame. Record
/// [`Self::first_use_barrier`] before the first access and [`Self::present_barrier`] after
/// the last one, submit with [`Self::wait_info`] and [`Self::signal_info`], then call
/// [`Swapchain::present`].
#[derive(Debug, Clone, Copy)]
pub struct AcquiredImage {
    /// Index into the swapchain's images.
    pub index: u32,
    /// The image.
    pub image: vk::Image,
    /// A colour view of it.
    pub view: vk::ImageView,
    /// Signalled when the presentation engine releases the image.
    pub acquire_semaphore: vk::Semaphore,
    /// Signalled by the frame's submission, waited by the presentation.
    pub present_semaphore: vk::Semaphore,
    /// The swapchain's extent.
    pub extent: vk::Extent2D,
    /// The swapchain's format.
    pub format: vk::Format,
}

impl AcquiredImage {
    /// The colour subresource range (one mip, one layer).
    pub fn range(&self) -> vk::ImageSubresourceRange {
        vk::ImageSubresourceRange::default()
            .aspect_mask(vk::ImageAspectFlags::COLOR)
            .level_count(1)
            .layer_count(1)
    }

    /// The transition from "whatever the presentation engine left" to `first`. Its source
    /// stages are `first`'s own stages, the stages [`Self::wait_info`] waits the acquire
    /// semaphore at, which chains the transition after the acquire.
    pub fn first_use_barrier(&self, first: AccessType) -> vk::ImageMemoryBarrier2<'static> {
        let stage = first_use_stage(first);
        access::image_barrier(self.image, self.range(), &[AccessType::Nothing], &[first], true)
            .unwrap_or_default()
            .image(self.image)
            .subresource_range(self.range())
            .src_stage_mask(stage)
            .src_access_mask(vk::AccessFlags2::NONE)
    }

    /// The wait on the acquire semaphore at the stages of `first` (the first access).
    pub fn wait_info(&self, first: AccessType) -> vk::SemaphoreSubmitInfo<'static> {
        vk::SemaphoreSubmitInfo::default()
            .semaphore(self.acquire_semaphore)
            .stage_mask(first_use_stage(first))
    }

    /// The transition from the frame's last access `last` to presentation.
    pub fn present_barrier(&self, last: AccessType) -> vk::ImageMemoryBarrier2<'static> {
        access::image_barrier(self.image, self.range(), &[last], &[AccessType::Present], false)
            .unwrap_or_default()
    }

    /// The signal of the present semaphore, after every command of the submission (the
    /// present barrier's destination is `ALL_COMMANDS`).
    pub fn signal_info(&self) -> vk::SemaphoreSubmitInfo<'static> {
        vk::SemaphoreSubmitInfo::default()
            .semaphore(self.present_semaphore)
            .stage_mask(vk::PipelineStageFlags2::ALL_COMMANDS)
    }
}

fn first_use_stage(first: AccessType) -> vk::PipelineStageFlags2 {
    let stage = access::access_info(first).stage;
    if stage == vk::PipelineStageFlags2::NONE {
        vk::PipelineStageFlags2::ALL_COMMANDS
    } else {
        stage
    }
}

/// The swapchain of one surface. Owns the surface, the images' views and the semaphores.
pub struct Swapchain {
    ctx: Arc<Context>,
    surface_fn: ash::khr::surface::Instance,
    device_fn: ash::khr::swapchain::Device,
    surface: vk::SurfaceKHR,
    handle: vk::SwapchainKHR,
    images: Vec<vk::Image>,
    views: Vec<vk::ImageView>,
    present_semaphores: Vec<vk::Semaphore>,
    acquire_semaphores: Vec<vk::Semaphore>,
    next_acquire: usize,
    format: vk::SurfaceFormatKHR,
    extent: vk::Extent2D,
    usage: vk::ImageUsageFlags,
    present_mode: vk::PresentModeKHR,
    config: SwapchainConfig,
    stale: bool,
    /// The window size the current swapchain was made for (the surface may report another).
    made_for_px: vk::Extent2D,
    generation: u64,
}

impl Swapchain {
    /// Takes ownership of `surface` (destroyed with the swapchain, also when this fails) and
    /// creates the swapchain for a window of `window_px` pixels. A minimised window (zero
    /// extent) is fine: the swapchain is created by the first [`Self::acquire`] that has a
    /// size. The context must have been created with `swapchain: true` and the surface's
    /// instance extensions.
    pub fn new(
        ctx: &Arc<Context>,
        surface: vk::SurfaceKHR,
        window_px: vk::Extent2D,
        config: SwapchainConfig,
    ) -> Result<Self> {
        let surface_fn = ash::khr::surface::Instance::new(ctx.entry(), ctx.instance());
        let device_fn = ash::khr::swapchain::Device::new(ctx.instance(), ctx.device());
        let mut this = Self {
            ctx: Arc::clone(ctx),
            surface_fn,
            device_fn,
            surface,
            handle: vk::SwapchainKHR::null(),
            images: Vec::new(),
            views: Vec::new(),
            present_semaphores: Vec::new(),
            acquire_semaphores: Vec::new(),
            next_acquire: 0,
            format: vk::SurfaceFormatKHR::default(),
            extent: vk::Extent2D::default(),
            usage: vk::ImageUsageFlags::empty(),
            present_mode: vk::PresentModeKHR::FIFO,
            config,
            stale: true,
            made_for_px: vk::Extent2D::default(),
            generation: 0,
        };
        // SAFETY: valid physical device, queue family and surface.
        let supported = unsafe {
            this.surface_fn.get_physical_device_surface_support(
                ctx.physical_device(),
                ctx.queue_family(),
                surface,
            )
        }
        .ctx("vkGetPhysicalDeviceSurfaceSupportKHR")?;
        if !supported {
            return Err(VkError::Usage(format!(
                "the queue family {} of {} cannot present to this window surface",
                ctx.queue_family(),
                ctx.info().name
            )));
        }
        this.recreate(window_px)?;
        Ok(this)
    }

    /// Acquires the next image for a window now `window_px` pixels large, recreating the
    /// swapchain first when it is stale or the size changed. `None`: nothing to draw this
    /// frame (minimised, or still out of date after one recreation); try again next frame.
    ///
    /// The acquire semaphore handed out is reused `image_count() + 1` acquires later: the
    /// submission that waits on it must have completed by then (keep fewer frames than
    /// that in flight), and every acquired image must be submitted and presented.
    pub fn acquire(&mut self, window_px: vk::Extent2D) -> Result<Option<AcquiredImage>> {
        if window_px.width == 0 || window_px.height == 0 {
            return Ok(None);
        }
        for _attempt in 0..2 {
            if (self.stale || window_px != self.made_for_px) && !self.recreate(window_px)? {
                return Ok(None);
            }
            let semaphore = self.acquire_semaphores[self.next_acquire];
            // SAFETY: live swapchain; the semaphore is unsignalled (its last wait completed).
            let result = unsafe {
                self.device_fn
                    .acquire_next_image(self.handle, u64::MAX, semaphore, vk::Fence::null())
            };
            match result {
                Ok((index, suboptimal)) => {
                    self.next_acquire = (self.next_acquire + 1) % self.acquire_semaphores.len();
                    if suboptimal {
                        // Still usable: draw and present it, then recreate.
                        self.stale = true;
                    }
                    let i = index as usize;
                    return Ok(Some(AcquiredImage {
                        index,
                        image: self.images[i],
                        view: self.views[i],
                        acquire_semaphore: semaphore,
                        present_semaphore: self.present_semaphores[i],
                        extent: self.extent,
                        format: self.format.format,
                    }));
                }
                Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => {
                    // The semaphore was not signalled; recreate and try once more.
                    self.stale = true;
                }
                Err(result) => {
                    return Err(VkError::Call {
                        call: "vkAcquireNextImageKHR",
                        result,
                    })
                }
            }
        }
        Ok(None)
    }

    /// Presents `image` on the context's queue (under the queue lock). Out of date and
    /// suboptimal mark the swapchain stale; the next [`Self::acquire`] recreates it.
    pub fn present(&mut self, image: &AcquiredImage) -> Result<()> {
        let swapchains = [self.handle];
        let indices = [image.index];
        let waits = [image.present_semaphore];
        let info = vk::PresentInfoKHR::default()
            .wait_semaphores(&waits)
            .swapchains(&swapchains)
            .image_indices(&indices);
        let device_fn = &self.device_fn;
        // SAFETY: the queue is externally synchronised by the context's queue lock; the image
        // was acquired from this swapchain and the present semaphore will be signalled by the
        // caller's submission.
        let result = self
            .ctx
            .with_queue(|queue| unsafe { device_fn.queue_present(queue, &info) });
        match result {
            Ok(false) => Ok(()),
            Ok(true) | Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => {
                self.stale = true;
                Ok(())
            }
            Err(result) => Err(VkError::Call {
                call: "vkQueuePresentKHR",
                result,
            }),
        }
    }

    /// Marks the swapchain for recreation at the next acquire (e.g. on a window resize event).
    pub fn invalidate(&mut self) {
        self.stale = true;
    }

    /// Recreates the swapchain for `window_px` now. `false`: the surface has a zero extent
    /// (minimised); nothing was created and the swapchain stays stale.
    pub fn recreate(&mut self, window_px: vk::Extent2D) -> Result<bool> {
        let pd = self.ctx.physical_device();
        // SAFETY: valid physical device and surface.
        let caps = unsafe {
            self.surface_fn
                .get_physical_device_surface_capabilities(pd, self.surface)
        }
        .ctx("vkGetPhysicalDeviceSurfaceCapabilitiesKHR")?;
        let extent = choose_extent(&caps, window_px);
        if extent.width == 0 || extent.height == 0 {
            self.stale = true;
            return Ok(false);
        }
        // SAFETY: as above.
        let formats = unsafe {
            self.surface_fn
                .get_physical_device_surface_formats(pd, self.surface)
        }
        .ctx("vkGetPhysicalDeviceSurfaceFormatsKHR")?;
        // SAFETY: as above.
        let modes = unsafe {
            self.surface_fn
                .get_physical_device_surface_present_modes(pd, self.surface)
        }
        .ctx("vkGetPhysicalDeviceSurfacePresentModesKHR")?;
        let format = choose_format(&formats, self.config.srgb)
            .ok_or_else(|| VkError::Usage("the window surface offers no formats".into()))?;
        let supported = caps.supported_usage_flags;
        if !supported.contains(self.config.required_usage) {
            return Err(VkError::Usage(format!(
                "the window surface supports image usage {supported:?}, the viewer needs {:?}",
                self.config.required_usage
            )));
        }
        let usage = self.config.required_usage | (self.config.optional_usage & supported);
        let present_mode = choose_present_mode(&modes, self.config.vsync);
        let composite_alpha = [
            vk::CompositeAlphaFlagsKHR::OPAQUE,
            vk::CompositeAlphaFlagsKHR::INHERIT,
            vk::CompositeAlphaFlagsKHR::PRE_MULTIPLIED,
            vk::CompositeAlphaFlagsKHR::POST_MULTIPLIED,
        ]
        .into_iter()
        .find(|&a| caps.supported_composite_alpha.contains(a))
        .unwrap_or(vk::CompositeAlphaFlagsKHR::OPAQUE);

        // Nothing may still use the old images, views or semaphores.
        self.ctx.wait_idle()?;
        let old = self.handle;
        let info = vk::SwapchainCreateInfoKHR::default()
            .surface(self.surface)
            .min_image_count(choose_image_count(&caps))
            .image_format(format.format)
            .image_color_space(format.color_space)
            .image_extent(extent)
            .image_array_layers(1)
            .image_usage(usage)
            .image_sharing_mode(vk::SharingMode::EXCLUSIVE)
            .pre_transform(caps.current_transform)
            .composite_alpha(composite_alpha)
            .present_mode(present_mode)
            .clipped(true)
            .old_swapchain(old);
        // SAFETY: valid create info for a live surface; `old` (if any) is retired by this call.
        let handle = unsafe { self.device_fn.create_swapchain(&info, None) }.ctx("vkCreateSwapchainKHR")?;
        self.destroy_images();
        if old != vk::SwapchainKHR::null() {
            // SAFETY: the device is idle and the old swapchain was retired above.
            unsafe { self.device_fn.destroy_swapchain(old, None) };
        }
        self.handle = handle;
        self.generation += 1;
        self.ctx
            .set_name(handle, &format!("swapchain #{}", self.generation));
        // SAFETY: live swapchain.
        self.images =
            unsafe { self.device_fn.get_swapchain_images(handle) }.ctx("vkGetSwapchainImagesKHR")?;
        for (i, &image) in self.images.iter().enumerate() {
            self.ctx.set_name(image, &format!("swapchain image {i}"));
            let view_info = vk::ImageViewCreateInfo::default()
                .image(image)
                .view_type(vk::ImageViewType::TYPE_2D)
                .format(format.format)
                .subresource_range(
                    vk::ImageSubresourceRange::default()
                        .aspect_mask(vk::ImageAspectFlags::COLOR)
                        .level_count(1)
                        .layer_count(1),
                );
            // SAFETY: the image belongs to the live swapchain.
            let view = unsafe { self.ctx.device().create_image_view(&view_info, None) }
                .ctx("vkCreateImageView (swapchain)")?;
            self.views.push(view);
            let sem = self.semaphore(&format!("present semaphore {i}"))?;
            self.present_semaphores.push(sem);
        }
        let want_acquire = self.images.len() + 1;
        while self.acquire_semaphores.len() < want_acquire {
            let n = self.acquire_semaphores.len();
            let sem = self.semaphore(&format!("acquire semaphore {n}"))?;
            self.acquire_semaphores.push(sem);
        }
        self.next_acquire %= self.acquire_semaphores.len();
        self.format = format;
        self.extent = extent;
        self.usage = usage;
        self.present_mode = present_mode;
        self.made_for_px = window_px;
        self.stale = false;
        Ok(true)
    }

    fn semaphore(&self, name: &str) -> Result<vk::Semaphore> {
        // SAFETY: valid device and default create info.
        let sem = unsafe {
            self.ctx
                .device()
                .create_semaphore(&vk::SemaphoreCreateInfo::default(), None)
        }
        .ctx("vkCreateSemaphore (swapchain)")?;
        self.ctx.set_name(sem, name);
        Ok(sem)
    }

    fn destroy_images(&mut self) {
        let d = self.ctx.device();
        for view in self.views.drain(..) {
            // SAFETY: callers made the device idle; nothing uses the view.
            unsafe { d.destroy_image_view(view, None) };
        }
        for sem in self.present_semaphores.drain(..) {
            // SAFETY: as above (idle device: presentation waits have completed).
            unsafe { d.destroy_semaphore(sem, None) };
        }
        self.images.clear();
    }

    /// Current extent (zero before the first successful creation).
    pub fn extent(&self) -> vk::Extent2D {
        self.extent
    }
    /// Current surface format.
    pub fn format(&self) -> vk::SurfaceFormatKHR {
        self.format
    }
    /// The image usage granted (required plus the supported optional usage).
    pub fn usage(&self) -> vk::ImageUsageFlags {
        self.usage
    }
    /// The present mode in use.
    pub fn present_mode(&self) -> vk::PresentModeKHR {
        self.present_mode
    }
    /// Number of swapchain images.
    pub fn image_count(&self) -> usize {
        self.images.len()
    }
    /// How many times the swapchain was (re)created.
    pub fn generation(&self) -> u64 {
        self.generation
    }
}

impl Drop for Swapchain {
    fn drop(&mut self) {
        let _ = self.ctx.wait_idle();
        self.destroy_images();
        let d = self.ctx.device();
        for sem in self.acquire_semaphores.drain(..) {
            // SAFETY: the device is idle; no submission waits on it any more.
            unsafe { d.destroy_semaphore(sem, None) };
        }
        if self.handle != vk::SwapchainKHR::null() {
            // SAFETY: idle device; the swapchain's images are no longer used.
            unsafe { self.device_fn.destroy_swapchain(self.handle, None) };
        }
        // SAFETY: the swapchain made from the surface is gone; we own the surface.
        unsafe { self.surface_fn.destroy_surface(self.surface, None) };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn caps(min: u32, max: u32) -> vk::SurfaceCapabilitiesKHR {
        vk::SurfaceCapabilitiesKHR {
            min_image_count: min,
            max_image_count: max,
            current_extent: vk::Extent2D {
                width: u32::MAX,
                height: u32::MAX,
            },
            min_image_extent: vk::Extent2D { width: 1, height: 1 },
            max_image_extent: vk::Extent2D {
                width: 4096,
                height: 4096,
            },
            ..Default::default()
        }
    }

    #[test]
    fn image_count_handles_unlimited_maximum() {
        // Mesa: min 3, max 0 (unlimited) -> 4, never 0.
        assert_eq!(choose_image_count(&caps(3, 0)), 4);
        assert_eq!(choose_image_count(&caps(2, 8)), 3);
        assert_eq!(choose_image_count(&caps(2, 2)), 2);
        assert_eq!(choose_image_count(&caps(0, 0)), 2);
    }

    #[test]
    fn extent_follows_surface_or_clamps_window() {
        let c = caps(2, 0);
        let e = choose_extent(
            &c,
            vk::Extent2D {
                width: 10_000,
                height: 300,
            },
        );
        assert_eq!((e.width, e.height), (4096, 300));
        let mut fixed = c;
        fixed.current_extent = vk::Extent2D {
            width: 640,
            height: 480,
        };
        let e = choose_extent(&fixed, vk::Extent2D { width: 1, height: 1 });
        assert_eq!((e.width, e.height), (640, 480));
        // A minimised X11 window reports a zero current extent: passed through as "skip".
        fixed.current_extent = vk::Extent2D { width: 0, height: 0 };
        let e = choose_extent(&fixed, vk::Extent2D::default());
        assert_eq!((e.width, e.height), (0, 0));
    }

    #[test]
    fn format_prefers_srgb_and_falls_back() {
        let f = |format| vk::SurfaceFormatKHR {
            format,
            color_space: vk::ColorSpaceKHR::SRGB_NONLINEAR,
        };
        let list = [f(vk::Format::B8G8R8A8_UNORM), f(vk::Format::B8G8R8A8_SRGB)];
        assert_eq!(
            choose_format(&list, true).unwrap().format,
            vk::Format::B8G8R8A8_SRGB
        );
        assert_eq!(
            choose_format(&list, false).unwrap().format,
            vk::Format::B8G8R8A8_UNORM
        );
        let odd = [f(vk::Format::A2B10G10R10_UNORM_PACK32)];
        assert_eq!(
            choose_format(&odd, true).unwrap().format,
            vk::Format::A2B10G10R10_UNORM_PACK32
        );
        assert_eq!(
            choose_format(&[f(vk::Format::UNDEFINED)], true).unwrap().format,
            vk::Format::B8G8R8A8_SRGB
        );
        assert!(choose_format(&[], true).is_none());
    }

    #[test]
    fn present_mode_fifo_unless_asked() {
        let all = [
            vk::PresentModeKHR::IMMEDIATE,
            vk::PresentModeKHR::MAILBOX,
            vk::PresentModeKHR::FIFO,
        ];
        assert_eq!(choose_present_mode(&all, true), vk::PresentModeKHR::FIFO);
        assert_eq!(choose_present_mode(&all, false), vk::PresentModeKHR::MAILBOX);
        assert_eq!(
            choose_present_mode(&[vk::PresentModeKHR::FIFO], false),
            vk::PresentModeKHR::FIFO
        );
    }

    #[test]
    fn acquire_barrier_chains_with_the_semaphore_wait() {
        let img = AcquiredImage {
            index: 0,
            image: vk::Image::null(),
            view: vk::ImageView::null(),
            acquire_semaphore: vk::Semaphore::null(),
            present_semaphore: vk::Semaphore::null(),
            extent: vk::Extent2D::default(),
            format: vk::Format::B8G8R8A8_SRGB,
        };
        let b = img.first_use_barrier(AccessType::TransferWrite);
        let w = img.wait_info(AccessType::TransferWrite);
        assert_eq!(b.src_stage_mask, vk::PipelineStageFlags2::ALL_TRANSFER);
        assert_eq!(w.stage_mask, b.src_stage_mask);
        assert_eq!(b.old_layout, vk::ImageLayout::UNDEFINED);
        assert_eq!(b.new_layout, vk::ImageLayout::TRANSFER_DST_OPTIMAL);
        assert_eq!(b.dst_access_mask, vk::AccessFlags2::TRANSFER_WRITE);
        let p = img.present_barrier(AccessType::ColorAttachmentReadWrite);
        assert_eq!(p.new_layout, vk::ImageLayout::PRESENT_SRC_KHR);
        assert_eq!(p.src_access_mask, vk::AccessFlags2::COLOR_ATTACHMENT_WRITE);
        assert!(p.dst_stage_mask.contains(img.signal_info().stage_mask));
    }
}
