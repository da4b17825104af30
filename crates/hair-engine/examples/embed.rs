//! Hair in an application's own Vulkan frame: the application owns the command pool, the
//! command buffer, the fence and the colour and depth targets; hair-engine records its frame
//! (simulation, geometry, tables, opacity maps, the hair and head draws, and every barrier
//! between them) into that command buffer, and reports which passes ran. The application then
//! records its own work after it (here: a copy of the colour target to host memory), submits,
//! waits, and lets the engine finish the frame.
//!
//! `cargo run -p hair-engine --example embed -- [OUT.png]` (with `NALU_VALIDATION=1`, any
//! validation message makes it fail). `crates/hair-engine/tests/embed.rs` runs [`run`] under
//! the test harness's validation.

use anyhow::Context as _;
use hair_engine::renderer::{COLOR_FORMAT, DEPTH_FORMAT};
use hair_engine::{FrameTargets, Renderer, Scene};
use std::sync::Arc;
use vk_core::access::{cmd_buffer_barrier, cmd_image_barrier, AccessType};
use vk_core::{vk, Buffer, Context, ContextOptions, Image, MemoryLocation};

/// What the embedding run saw.
pub struct EmbedReport {
    /// The passes that ran, per frame.
    pub ran: Vec<Vec<String>>,
    /// The application's colour target after the last frame, RGBA8 sRGB, row-major.
    pub pixels: Vec<u8>,
}

/// The application's own command buffer and fence (what an engine would already have).
struct AppCommands {
    ctx: Arc<Context>,
    pool: vk::CommandPool,
    cmd: vk::CommandBuffer,
    fence: vk::Fence,
}

impl AppCommands {
    fn new(ctx: &Arc<Context>) -> anyhow::Result<Self> {
        let d = ctx.device();
        let info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(ctx.queue_family())
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        // SAFETY: valid create info on a live device.
        let pool = unsafe { d.create_command_pool(&info, None) }.context("vkCreateCommandPool")?;
        let alloc = vk::CommandBufferAllocateInfo::default()
            .command_pool(pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: the pool was just made on this device.
        let cmd = unsafe { d.allocate_command_buffers(&alloc) }.context("vkAllocateCommandBuffers")?[0];
        // SAFETY: valid create info on a live device.
        let fence =
            unsafe { d.create_fence(&vk::FenceCreateInfo::default(), None) }.context("vkCreateFence")?;
        Ok(Self {
            ctx: Arc::clone(ctx),
            pool,
            cmd,
            fence,
        })
    }

    fn begin(&self) -> anyhow::Result<()> {
        let begin = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        // SAFETY: the buffer is idle (the last submission was waited for) and resettable.
        unsafe { self.ctx.device().begin_command_buffer(self.cmd, &begin) }.context("vkBeginCommandBuffer")
    }

    fn submit_and_wait(&self) -> anyhow::Result<()> {
        let d = self.ctx.device();
        // SAFETY: recording was begun by `begin`.
        unsafe { d.end_command_buffer(self.cmd) }.context("vkEndCommandBuffer")?;
        let cmds = [vk::CommandBufferSubmitInfo::default().command_buffer(self.cmd)];
        let submit = [vk::SubmitInfo2::default().command_buffer_infos(&cmds)];
        self.ctx
            .with_queue(|queue| {
                // SAFETY: the queue is held under the context's queue lock; the fence is unsignalled.
                unsafe { d.queue_submit2(queue, &submit, self.fence) }
            })
            .context("vkQueueSubmit2")?;
        // SAFETY: waiting on and resetting our own fence.
        unsafe {
            d.wait_for_fences(&[self.fence], true, u64::MAX)
                .context("vkWaitForFences")?;
            d.reset_fences(&[self.fence]).context("vkResetFences")
        }
    }
}

impl Drop for AppCommands {
    fn drop(&mut self) {
        let d = self.ctx.device();
        // SAFETY: every submission was waited for; nothing uses the pool or the fence.
        unsafe {
            d.destroy_fence(self.fence, None);
            d.destroy_command_pool(self.pool, None);
        }
    }
}

/// Draws `frames` frames of the default scene into the application's own `width` x `height`
/// targets through [`Renderer::record_frame`] and reads the last one back.
pub fn run(ctx: &Arc<Context>, width: u32, height: u32, frames: u32) -> anyhow::Result<EmbedReport> {
    let scene = Scene::default();
    let settle_s = scene.sim.settle_s;
    let mut hair = Renderer::new(ctx, scene, width, height).context("the hair renderer")?;
    hair.settle(settle_s)?;

    // The application's resources.
    let color = Image::new_2d(
        ctx,
        "app colour",
        COLOR_FORMAT,
        width,
        height,
        1,
        vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC,
    )?;
    let depth = Image::new_2d(
        ctx,
        "app depth",
        DEPTH_FORMAT,
        width,
        height,
        1,
        vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
    )?;
    let readback = Buffer::new(
        ctx,
        "app readback",
        u64::from(width) * u64::from(height) * 4,
        vk::BufferUsageFlags::TRANSFER_DST,
        MemoryLocation::GpuToCpu,
    )?;
    let app = AppCommands::new(ctx)?;

    let (mut color_last, mut depth_last) = (AccessType::Nothing, AccessType::Nothing);
    let mut ran = Vec::new();
    for _ in 0..frames {
        app.begin()?;
        let targets = FrameTargets {
            color_image: color.raw(),
            color_view: color.view(),
            color_last,
            depth_image: depth.raw(),
            depth_view: depth.view(),
            depth_last,
        };
        let recorded = hair.record_frame(app.cmd, 1.0 / 60.0, &targets)?;
        // The application's own work after the hair: the colour target to host memory.
        cmd_image_barrier(
            ctx,
            app.cmd,
            color.raw(),
            color.full_range(),
            &[recorded.color_access],
            &[AccessType::TransferRead],
            false,
        );
        let region = [vk::BufferImageCopy::default()
            .image_subresource(
                vk::ImageSubresourceLayers::default()
                    .aspect_mask(vk::ImageAspectFlags::COLOR)
                    .layer_count(1),
            )
            .image_extent(vk::Extent3D {
                width,
                height,
                depth: 1,
            })];
        // SAFETY: the command buffer is recording; the image is in TRANSFER_SRC_OPTIMAL after the
        // barrier above and the buffer holds width * height RGBA8 texels.
        unsafe {
            ctx.device().cmd_copy_image_to_buffer(
                app.cmd,
                color.raw(),
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                readback.raw(),
                &region,
            )
        };
        cmd_buffer_barrier(
            ctx,
            app.cmd,
            readback.raw(),
            &[AccessType::TransferWrite],
            &[AccessType::HostRead],
        );
        app.submit_and_wait()?;
        hair.finish_frame()?;
        color_last = AccessType::TransferRead;
        depth_last = recorded.depth_access;
        ran.push(recorded.ran().into_iter().map(String::from).collect());
    }
    let pixels = readback.read_pod::<u8>()?;
    Ok(EmbedReport { ran, pixels })
}

#[allow(dead_code)] // the test includes this file as a module and calls `run` alone
fn main() -> anyhow::Result<()> {
    let out = std::env::args().nth(1).unwrap_or_else(|| "embed.png".into());
    let (width, height) = (320, 240);
    let report = {
        let ctx = Context::new(&ContextOptions::from_env()).context("creating the Vulkan context")?;
        run(&ctx, width, height, 3)?
    };
    for (i, passes) in report.ran.iter().enumerate() {
        println!("frame {i}: {}", passes.join(", "));
    }
    let image = image::RgbaImage::from_raw(width, height, report.pixels).context("readback size")?;
    image.save(&out).with_context(|| format!("writing {out}"))?;
    println!("wrote {out}");
    let messages = vk_core::validation::process_message_count();
    anyhow::ensure!(
        messages == 0,
        "the validation layer reported {messages} message(s)"
    );
    Ok(())
}
