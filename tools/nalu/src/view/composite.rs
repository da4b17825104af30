//! The viewer's second submission each frame: copy the renderer's colour image into the
//! acquired swapchain image (scaled, aspect kept, letterboxed), draw the egui panel on top,
//! optionally copy the result out for a screenshot, and hand the image to presentation.
//!
//! Synchronisation, all through vk-core's named accesses:
//! - renderer colour: its last access (`ColorAttachmentReadWrite`) -> `TransferRead` for the
//!   blit -> back to its last access, so the renderer's frame graph finds it as it left it;
//! - swapchain image: `Nothing` -> `TransferWrite` (clear, then blit, with a
//!   `TransferWrite -> TransferWrite` barrier between them) -> `ColorAttachmentReadWrite`
//!   (egui loads the blit and blends over it) -> [`TransferRead` for a screenshot] ->
//!   `Present`;
//! - the acquire semaphore is waited at the transfer stage, where the first barrier's source
//!   scope starts; the present semaphore is signalled after all commands; a fence tells the
//!   host when the command buffer, egui's vertex buffers and a screenshot buffer are free.

use super::screenshot::{self, PendingReadback};
use anyhow::Context as _;
use egui_ash_renderer::{DynamicRendering, Options, RenderMode};
use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};
use std::sync::{Arc, Mutex};
use vk_core::access::{self, AccessType};
use vk_core::profiler::{GpuProfiler, PassTiming};
use vk_core::swapchain::AcquiredImage;
use vk_core::{vk, Context, Image};

/// Colour of the bars around a render whose aspect differs from the window's (the renderer's
/// own background, so the bars do not show while the renderer catches up with a resize).
pub const LETTERBOX: [f32; 4] = [0.055, 0.06, 0.07, 1.0];

/// Scope names in the timing panel.
pub const BLIT_SCOPE: &str = "present blit";
/// Scope name of the panel draw.
pub const EGUI_SCOPE: &str = "egui panel";

/// The largest rectangle of `src`'s aspect centred in `dst`, as blit offsets
/// `[x0, y0, x1, y1]`.
pub fn fit_rect(src: vk::Extent2D, dst: vk::Extent2D) -> [i32; 4] {
    let (sw, sh) = (src.width.max(1) as f64, src.height.max(1) as f64);
    let (dw, dh) = (dst.width as f64, dst.height as f64);
    let scale = (dw / sw).min(dh / sh);
    let (w, h) = ((sw * scale).round(), (sh * scale).round());
    let (w, h) = (w.clamp(1.0, dw.max(1.0)), h.clamp(1.0, dh.max(1.0)));
    let x0 = ((dw - w) * 0.5).floor();
    let y0 = ((dh - h) * 0.5).floor();
    [x0 as i32, y0 as i32, (x0 + w) as i32, (y0 + h) as i32]
}

/// What one composite needs.
pub struct CompositeFrame<'a> {
    /// The renderer's colour image.
    pub source: &'a Image,
    /// Its last access (restored after the blit).
    pub source_last: AccessType,
    /// The acquired swapchain image.
    pub target: &'a AcquiredImage,
    /// Whether the swapchain images allow TRANSFER_SRC (screenshots of the presented image).
    pub target_copyable: bool,
    /// Where the render goes in the target, `[x0, y0, x1, y1]` (beside the docked panel):
    /// fitted into it with its aspect kept.
    pub view: [i32; 4],
    /// egui's tessellated panel.
    pub primitives: &'a [egui::ClippedPrimitive],
    /// egui's scale.
    pub pixels_per_point: f32,
    /// Copy the presented image out for a screenshot.
    pub screenshot: bool,
}

/// Owns the composite command buffer, its fence, the egui renderer and a timestamp profiler.
pub struct Compositor {
    pool: vk::CommandPool,
    cmd: vk::CommandBuffer,
    fence: vk::Fence,
    in_flight: bool,
    egui: egui_ash_renderer::Renderer<egui_ash_renderer::allocator::GpuAllocator>,
    egui_format: vk::Format,
    pending_free: Vec<egui::TextureId>,
    readback: Option<PendingReadback>,
    profiler: GpuProfiler,
    timings: Vec<PassTiming>,
    /// egui's allocator: its own gpu-allocator instance (vk-core's is not shared behind an
    /// `Arc<Mutex>`); freed when the egui renderer, its other owner, is gone.
    _egui_allocator: Arc<Mutex<Allocator>>,
    ctx: Arc<Context>,
}

impl Compositor {
    /// Creates the command buffer, fence, profiler and the egui renderer for swapchain images
    /// of `format`.
    pub fn new(ctx: &Arc<Context>, format: vk::Format) -> anyhow::Result<Self> {
        let d = ctx.device();
        let pool_info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(ctx.queue_family())
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        // SAFETY: valid device and create info.
        let pool =
            unsafe { d.create_command_pool(&pool_info, None) }.context("vkCreateCommandPool (viewer)")?;
        ctx.set_name(pool, "viewer command pool");
        let alloc = vk::CommandBufferAllocateInfo::default()
            .command_pool(pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: the pool was just created on this device.
        let cmd = match unsafe { d.allocate_command_buffers(&alloc) } {
            Ok(c) => c[0],
            Err(e) => {
                // SAFETY: nothing was allocated from the pool.
                unsafe { d.destroy_command_pool(pool, None) };
                return Err(e).context("vkAllocateCommandBuffers (viewer)");
            }
        };
        ctx.set_name(cmd, "viewer composite");
        // SAFETY: valid device and create info.
        let fence = match unsafe { d.create_fence(&vk::FenceCreateInfo::default(), None) } {
            Ok(f) => f,
            Err(e) => {
                // SAFETY: the pool and its buffer are unused.
                unsafe { d.destroy_command_pool(pool, None) };
                return Err(e).context("vkCreateFence (viewer)");
            }
        };
        ctx.set_name(fence, "viewer composite fence");
        let cleanup = |e: anyhow::Error| {
            // SAFETY: nothing was submitted; the objects are unused.
            unsafe {
                d.destroy_fence(fence, None);
                d.destroy_command_pool(pool, None);
            }
            e
        };
        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: ctx.instance().clone(),
            device: ctx.device().clone(),
            physical_device: ctx.physical_device(),
            debug_settings: Default::default(),
            buffer_device_address: false,
            allocation_sizes: Default::default(),
        })
        .context("creating the panel's allocator")
        .map_err(cleanup)?;
        let allocator = Arc::new(Mutex::new(allocator));
        let egui = egui_ash_renderer::Renderer::with_gpu_allocator(
            Arc::clone(&allocator),
            ctx.device().clone(),
            render_mode(format),
            egui_options(format),
        )
        .context("creating the egui renderer")
        .map_err(cleanup)?;
        let profiler = GpuProfiler::new(ctx, 1, 4)
            .context("composite profiler")
            .map_err(cleanup)?;
        Ok(Self {
            pool,
            cmd,
            fence,
            in_flight: false,
            egui,
            egui_format: format,
            pending_free: Vec::new(),
            readback: None,
            profiler,
            timings: Vec::new(),
            _egui_allocator: allocator,
            ctx: Arc::clone(ctx),
        })
    }

    /// Waits for the previous composite (if any), then frees the textures egui released and
    /// reads its timings. Returns the screenshot it copied, if it was asked for one.
    pub fn wait(&mut self) -> anyhow::Result<Option<image::RgbaImage>> {
        if self.in_flight {
            let d = self.ctx.device();
            // SAFETY: the fence belongs to this device and was submitted.
            unsafe { d.wait_for_fences(&[self.fence], true, u64::MAX) }
                .context("vkWaitForFences (viewer)")?;
            // SAFETY: signalled and no longer used by a pending submission.
            unsafe { d.reset_fences(&[self.fence]) }.context("vkResetFences (viewer)")?;
            self.in_flight = false;
            self.timings = self.profiler.resolve(0)?;
        }
        for id in std::mem::take(&mut self.pending_free) {
            self.egui.free_texture(id).context("freeing a panel texture")?;
        }
        self.readback.take().map(PendingReadback::finish).transpose()
    }

    /// Applies egui's texture changes: new and updated textures are uploaded now (call after
    /// [`Self::wait`], before [`Self::submit`]); freed ones are released after the next wait.
    pub fn update_textures(&mut self, mut delta: egui::TexturesDelta) -> anyhow::Result<()> {
        // Taken apart first: egui asserts that a delta is never dropped unapplied.
        let set = std::mem::take(&mut delta.set);
        self.pending_free.extend(delta.free.drain());
        let (egui, pool) = (&mut self.egui, self.pool);
        for (id, deltas) in &set {
            for image_delta in deltas {
                self.ctx
                    .with_queue(|queue| egui.set_texture(queue, pool, *id, image_delta))
                    .context("uploading a panel texture")?;
            }
        }
        Ok(())
    }

    /// GPU timings of the last completed composite.
    pub fn timings(&self) -> &[PassTiming] {
        &self.timings
    }

    /// Records and submits the composite of `frame`. Call [`Self::wait`] first.
    pub fn submit(&mut self, frame: &CompositeFrame<'_>) -> anyhow::Result<()> {
        anyhow::ensure!(!self.in_flight, "composite submitted twice without a wait");
        if frame.target.format != self.egui_format {
            self.egui
                .set_render_mode(render_mode(frame.target.format))
                .context("rebuilding the egui pipeline for a new swapchain format")?;
            self.egui_format = frame.target.format;
        }
        let ctx = Arc::clone(&self.ctx);
        let d = ctx.device();
        let cmd = self.cmd;
        // SAFETY: the previous submission of `cmd` completed (wait above / in_flight false).
        unsafe {
            d.reset_command_buffer(cmd, vk::CommandBufferResetFlags::empty())
                .context("vkResetCommandBuffer (viewer)")?;
            d.begin_command_buffer(
                cmd,
                &vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT),
            )
            .context("vkBeginCommandBuffer (viewer)")?;
        }
        let recorded = self.record(cmd, frame);
        // SAFETY: recording began above.
        let ended = unsafe { d.end_command_buffer(cmd) }.context("vkEndCommandBuffer (viewer)");
        self.readback = recorded?;
        ended?;

        let target = frame.target;
        let waits = [target.wait_info(AccessType::TransferWrite)];
        let signals = [target.signal_info()];
        let cmds = [vk::CommandBufferSubmitInfo::default().command_buffer(cmd)];
        let submit = [vk::SubmitInfo2::default()
            .wait_semaphore_infos(&waits)
            .command_buffer_infos(&cmds)
            .signal_semaphore_infos(&signals)];
        let fence = self.fence;
        // SAFETY: the queue is externally synchronised by the context's lock; every handle in
        // the submission is live until the fence signals.
        ctx.with_queue(|queue| unsafe { d.queue_submit2(queue, &submit, fence) })
            .context("vkQueueSubmit2 (viewer composite)")?;
        self.in_flight = true;
        Ok(())
    }

    fn record(
        &mut self,
        cmd: vk::CommandBuffer,
        frame: &CompositeFrame<'_>,
    ) -> anyhow::Result<Option<PendingReadback>> {
        let ctx = Arc::clone(&self.ctx);
        let d = ctx.device();
        let (src, dst) = (frame.source, frame.target);
        self.profiler.begin_frame(cmd, 0);

        access::cmd_image_barrier(
            &ctx,
            cmd,
            src.raw(),
            src.full_range(),
            &[frame.source_last],
            &[AccessType::TransferRead],
            false,
        );
        access::cmd_barriers(
            &ctx,
            cmd,
            &[],
            &[dst.first_use_barrier(AccessType::TransferWrite)],
        );
        let view = frame.view;
        let inside = fit_rect(
            src.extent(),
            vk::Extent2D {
                width: (view[2] - view[0]).max(1) as u32,
                height: (view[3] - view[1]).max(1) as u32,
            },
        );
        let rect = [
            view[0] + inside[0],
            view[1] + inside[1],
            view[0] + inside[2],
            view[1] + inside[3],
        ];
        let covers = rect == [0, 0, dst.extent.width as i32, dst.extent.height as i32];
        self.profiler.scope(cmd, BLIT_SCOPE, || {
            if !covers {
                // SAFETY: the image is in TRANSFER_DST_OPTIMAL after the barrier above.
                unsafe {
                    d.cmd_clear_color_image(
                        cmd,
                        dst.image,
                        vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                        &vk::ClearColorValue { float32: LETTERBOX },
                        &[dst.range()],
                    )
                };
                // The blit overwrites part of what the clear wrote.
                access::cmd_image_barrier(
                    &ctx,
                    cmd,
                    dst.image,
                    dst.range(),
                    &[AccessType::TransferWrite],
                    &[AccessType::TransferWrite],
                    false,
                );
            }
            let e = src.extent();
            let same_size = (rect[2] - rect[0]) as u32 == e.width && (rect[3] - rect[1]) as u32 == e.height;
            let layers = vk::ImageSubresourceLayers::default()
                .aspect_mask(vk::ImageAspectFlags::COLOR)
                .layer_count(1);
            let blit = vk::ImageBlit::default()
                .src_subresource(layers)
                .src_offsets([
                    vk::Offset3D::default(),
                    vk::Offset3D {
                        x: e.width as i32,
                        y: e.height as i32,
                        z: 1,
                    },
                ])
                .dst_subresource(layers)
                .dst_offsets([
                    vk::Offset3D {
                        x: rect[0],
                        y: rect[1],
                        z: 0,
                    },
                    vk::Offset3D {
                        x: rect[2],
                        y: rect[3],
                        z: 1,
                    },
                ]);
            // SAFETY: source in TRANSFER_SRC_OPTIMAL, target in TRANSFER_DST_OPTIMAL (barriers
            // above); both are 2D colour images of blittable 8-bit formats.
            unsafe {
                d.cmd_blit_image(
                    cmd,
                    src.raw(),
                    vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                    dst.image,
                    vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                    &[blit],
                    if same_size {
                        vk::Filter::NEAREST
                    } else {
                        vk::Filter::LINEAR
                    },
                )
            };
        });
        access::cmd_image_barrier(
            &ctx,
            cmd,
            src.raw(),
            src.full_range(),
            &[AccessType::TransferRead],
            &[frame.source_last],
            false,
        );
        access::cmd_image_barrier(
            &ctx,
            cmd,
            dst.image,
            dst.range(),
            &[AccessType::TransferWrite],
            &[AccessType::ColorAttachmentReadWrite],
            false,
        );

        let egui = &mut self.egui;
        let draw = self.profiler.scope(cmd, EGUI_SCOPE, || {
            let color = [vk::RenderingAttachmentInfo::default()
                .image_view(dst.view)
                .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                .load_op(vk::AttachmentLoadOp::LOAD)
                .store_op(vk::AttachmentStoreOp::STORE)];
            let info = vk::RenderingInfo::default()
                .render_area(vk::Rect2D {
                    offset: vk::Offset2D::default(),
                    extent: dst.extent,
                })
                .layer_count(1)
                .color_attachments(&color);
            // SAFETY: cmd is recording; the view is in COLOR_ATTACHMENT_OPTIMAL.
            unsafe { d.cmd_begin_rendering(cmd, &info) };
            let r = egui.cmd_draw(cmd, dst.extent, frame.pixels_per_point, frame.primitives);
            // SAFETY: pairs with cmd_begin_rendering.
            unsafe { d.cmd_end_rendering(cmd) };
            r
        });
        draw.context("drawing the panel")?;

        let mut last = AccessType::ColorAttachmentReadWrite;
        let mut readback = None;
        if frame.screenshot && frame.target_copyable {
            access::cmd_image_barrier(
                &ctx,
                cmd,
                dst.image,
                dst.range(),
                &[last],
                &[AccessType::TransferRead],
                false,
            );
            last = AccessType::TransferRead;
            readback = Some(screenshot::record_copy(
                &ctx, cmd, dst.image, dst.extent, dst.format,
            )?);
        }
        access::cmd_barriers(&ctx, cmd, &[], &[dst.present_barrier(last)]);
        Ok(readback)
    }
}

fn render_mode(format: vk::Format) -> RenderMode {
    RenderMode::DynamicRendering(DynamicRendering {
        color_attachment_format: format,
        depth_attachment_format: None,
        stencil_attachment_format: None,
    })
}

fn egui_options(format: vk::Format) -> Options {
    Options {
        in_flight_frames: 1,
        enable_depth_test: false,
        enable_depth_write: false,
        // An sRGB swapchain encodes egui's linear output itself.
        srgb_framebuffer: matches!(format, vk::Format::B8G8R8A8_SRGB | vk::Format::R8G8B8A8_SRGB),
    }
}

impl Drop for Compositor {
    fn drop(&mut self) {
        let d = self.ctx.device();
        if self.in_flight {
            // SAFETY: the fence belongs to this device.
            let _ = unsafe { d.wait_for_fences(&[self.fence], true, u64::MAX) };
        }
        // SAFETY: the submission completed; nothing uses the fence, pool or buffer.
        unsafe {
            d.destroy_fence(self.fence, None);
            d.destroy_command_pool(self.pool, None);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn e(width: u32, height: u32) -> vk::Extent2D {
        vk::Extent2D { width, height }
    }

    #[test]
    fn fit_rect_keeps_aspect_and_centres() {
        // Same aspect: fills.
        assert_eq!(fit_rect(e(160, 120), e(320, 240)), [0, 0, 320, 240]);
        // Wider window: pillarbox, 4:3 in 400x240 is 320 wide, 40 px each side.
        assert_eq!(fit_rect(e(160, 120), e(400, 240)), [40, 0, 360, 240]);
        // Taller window: letterbox.
        assert_eq!(fit_rect(e(320, 240), e(320, 400)), [0, 80, 320, 320]);
        // Degenerate sizes stay inside the target.
        let r = fit_rect(e(1, 1000), e(10, 10));
        assert!(r[0] >= 0 && r[2] <= 10 && r[2] > r[0] && r[3] > r[1]);
    }
}
