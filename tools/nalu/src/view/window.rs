//! The viewer's window and its swapchain: the surface comes from `ash-window` (so vk-core stays
//! free of windowing crates) and is handed to [`vk_core::swapchain::Swapchain`], which
//! recreates itself on resize, minimise and out-of-date.

use anyhow::Context as _;
use raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use std::ffi::{CStr, CString};
use std::sync::Arc;
use vk_core::swapchain::{Swapchain, SwapchainConfig};
use vk_core::{vk, Context};
use winit::window::Window;

/// The instance extensions a surface of this display needs (`VK_KHR_surface` plus the
/// platform's, e.g. `VK_KHR_xlib_surface`).
pub fn surface_extensions(display: &dyn HasDisplayHandle) -> anyhow::Result<Vec<CString>> {
    let handle = display
        .display_handle()
        .context("the windowing system has no display handle")?
        .as_raw();
    let names = ash_window::enumerate_required_extensions(handle)
        .context("this windowing system has no Vulkan surface extension")?;
    Ok(names
        .iter()
        // SAFETY: ash-window returns pointers to its static NUL-terminated extension names.
        .map(|&p| unsafe { CStr::from_ptr(p) }.to_owned())
        .collect())
}

/// Swapchain usage: the composite pass clears and blits into the image (transfer), draws the
/// panel into it (colour attachment) and, when the surface allows, copies it out for
/// screenshots (transfer source).
pub fn swapchain_config(vsync: bool) -> SwapchainConfig {
    SwapchainConfig {
        required_usage: vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_DST,
        optional_usage: vk::ImageUsageFlags::TRANSFER_SRC,
        srgb: true,
        vsync,
    }
}

/// A window and the swapchain presenting to it.
pub struct WindowTarget {
    /// The swapchain (declared first: dropped before the window it presents to).
    pub swapchain: Swapchain,
    /// The window.
    pub window: Arc<Window>,
}

impl WindowTarget {
    /// Creates the surface of `window` and its swapchain.
    pub fn new(ctx: &Arc<Context>, window: Arc<Window>, vsync: bool) -> anyhow::Result<Self> {
        let display = window
            .display_handle()
            .context("the window has no display handle")?
            .as_raw();
        let handle = window
            .window_handle()
            .context("the window has no native handle")?
            .as_raw();
        // SAFETY: the handles belong to a live window that outlives the surface (the swapchain,
        // which owns the surface, is dropped before the window); the instance was created with
        // the extensions `surface_extensions` named for this display.
        let surface =
            unsafe { ash_window::create_surface(ctx.entry(), ctx.instance(), display, handle, None) }
                .context("creating the window surface")?;
        let swapchain = Swapchain::new(ctx, surface, size_px(&window), swapchain_config(vsync))
            .context("creating the swapchain")?;
        Ok(Self { swapchain, window })
    }

    /// The window's drawable size in pixels (zero when minimised).
    pub fn size_px(&self) -> vk::Extent2D {
        size_px(&self.window)
    }
}

fn size_px(window: &Window) -> vk::Extent2D {
    let s = window.inner_size();
    vk::Extent2D {
        width: s.width,
        height: s.height,
    }
}
