//! Hair in an application's own Vulkan frame: the application owns the instance, the device and
//! its queue ([`AppDevice`], plain ash), the command pool, the command buffer, the fence and the
//! colour and depth targets; hair-engine gets a [`Context`] on that device
//! ([`Context::from_external`]), records its frame (simulation, geometry, tables, opacity maps,
//! the hair and head draws, and every barrier between them) into the application's command
//! buffer, and reports which passes ran. The application then records its own work after it
//! (here: a copy of the colour target to host memory), submits, waits, and lets the engine finish
//! the frame.
//!
//! `cargo run -p hair-engine --example embed -- [OUT.png]` (with `NALU_VALIDATION=1` the
//! application enables the validation layer with synchronization validation on its instance, and
//! any message makes it fail). `crates/hair-engine/tests/embed.rs` runs it with validation on.

use anyhow::Context as _;
use hair_engine::renderer::{COLOR_FORMAT, DEPTH_FORMAT};
use hair_engine::{FrameTargets, Renderer, Scene};
use std::ffi::c_void;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use vk_core::access::{cmd_buffer_barrier, cmd_image_barrier, AccessType};
use vk_core::{ash, vk, Buffer, Context, ExternalDevice, Image, MemoryLocation};

/// Validation messages the application's messenger has seen.
static VALIDATION_MESSAGES: AtomicUsize = AtomicUsize::new(0);

/// Validation messages (warnings and errors) reported to the application so far.
pub fn validation_messages() -> usize {
    VALIDATION_MESSAGES.load(Ordering::SeqCst)
}

/// The application's debug messenger callback: prints and counts.
unsafe extern "system" fn on_validation_message(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    _user: *mut c_void,
) -> vk::Bool32 {
    VALIDATION_MESSAGES.fetch_add(1, Ordering::SeqCst);
    // SAFETY: the layer passes a valid callback-data struct for the duration of the call.
    let text = unsafe { data.as_ref() }
        .and_then(|d| unsafe { d.message_as_c_str() })
        .map(|m| m.to_string_lossy().into_owned())
        .unwrap_or_default();
    eprintln!("[app validation {severity:?}] {text}");
    vk::FALSE
}

/// The application's own instance, device and queue, and the engine's context on them.
pub struct AppDevice {
    instance: ash::Instance,
    messenger: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    device: ash::Device,
    /// The engine's context on the device (dropped before the device is destroyed).
    ctx: Option<Arc<Context>>,
    /// The loader, kept until the instance is destroyed (the context holds a clone).
    _entry: ash::Entry,
}

impl AppDevice {
    /// Creates a Vulkan 1.3 instance (with the validation layer and synchronization validation
    /// when `validation`), picks the first device with a graphics + compute queue with
    /// timestamps, creates it with what the engine needs, and wraps it for the engine.
    pub fn new(validation: bool) -> anyhow::Result<Self> {
        // SAFETY: loading libvulkan runs its initialisers; the loader is a trusted library.
        let entry = unsafe { ash::Entry::load() }.context("loading the Vulkan loader")?;
        let app = vk::ApplicationInfo::default()
            .application_name(c"embed example")
            .api_version(vk::API_VERSION_1_3);
        let layers = [c"VK_LAYER_KHRONOS_validation".as_ptr()];
        let extensions = [
            ash::ext::debug_utils::NAME.as_ptr(),
            ash::ext::validation_features::NAME.as_ptr(),
        ];
        let sync = [vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
        let mut features = vk::ValidationFeaturesEXT::default().enabled_validation_features(&sync);
        let mut create = vk::InstanceCreateInfo::default().application_info(&app);
        if validation {
            create = create
                .enabled_layer_names(&layers)
                .enabled_extension_names(&extensions)
                .push_next(&mut features);
        }
        // SAFETY: every pointer in `create` refers to locals alive for the call.
        let instance = unsafe { entry.create_instance(&create, None) }.context("vkCreateInstance")?;
        let messenger = if validation {
            let du = ash::ext::debug_utils::Instance::new(&entry, &instance);
            let info = vk::DebugUtilsMessengerCreateInfoEXT::default()
                .message_severity(
                    vk::DebugUtilsMessageSeverityFlagsEXT::WARNING
                        | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR,
                )
                .message_type(
                    vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                        | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                        | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
                )
                .pfn_user_callback(Some(on_validation_message));
            // SAFETY: valid create info; the callback is a plain function.
            let m = unsafe { du.create_debug_utils_messenger(&info, None) }
                .context("vkCreateDebugUtilsMessengerEXT")?;
            Some((du, m))
        } else {
            None
        };

        // SAFETY: valid instance.
        let physicals =
            unsafe { instance.enumerate_physical_devices() }.context("vkEnumeratePhysicalDevices")?;
        let (physical_device, queue_family) = physicals
            .iter()
            .find_map(|&pd| {
                // SAFETY: valid physical device of this instance.
                let families = unsafe { instance.get_physical_device_queue_family_properties(pd) };
                families
                    .iter()
                    .position(|f| {
                        f.queue_flags
                            .contains(vk::QueueFlags::GRAPHICS | vk::QueueFlags::COMPUTE)
                            && f.timestamp_valid_bits > 0
                    })
                    .map(|family| (pd, family as u32))
            })
            .context("no device with a graphics + compute queue with timestamps")?;
        let mut needs = vk_core::device_features(&instance, physical_device);
        let extensions: Vec<_> = vk_core::REQUIRED_DEVICE_EXTENSIONS
            .iter()
            .map(|e| e.as_ptr())
            .collect();
        let priorities = [1.0f32];
        let queues = [vk::DeviceQueueCreateInfo::default()
            .queue_family_index(queue_family)
            .queue_priorities(&priorities)];
        let create = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queues)
            .enabled_extension_names(&extensions)
            .enabled_features(&needs.core)
            .push_next(&mut needs.vulkan12)
            .push_next(&mut needs.vulkan13);
        // SAFETY: every pointer in `create` refers to locals alive for the call.
        let device =
            unsafe { instance.create_device(physical_device, &create, None) }.context("vkCreateDevice")?;
        // SAFETY: queue 0 of this family was requested above.
        let queue = unsafe { device.get_device_queue(queue_family, 0) };
        let external = ExternalDevice {
            entry: entry.clone(),
            instance: instance.clone(),
            debug_utils: validation,
            physical_device,
            device: device.clone(),
            queue_family,
            queue,
            wide_lines: needs.wide_lines,
            int64_atomics: needs.int64_atomics,
        };
        // SAFETY: the device was made above with the engine's extensions and features on this
        // instance; both outlive the context (Drop destroys them after it); this application
        // submits from one thread only.
        let ctx = unsafe { Context::from_external(external) }
            .context("the engine's context on the app's device")?;
        Ok(Self {
            instance,
            messenger,
            device,
            ctx: Some(ctx),
            _entry: entry,
        })
    }

    /// The engine's context on the application's device.
    pub fn ctx(&self) -> &Arc<Context> {
        self.ctx.as_ref().expect("alive until drop")
    }
}

impl Drop for AppDevice {
    fn drop(&mut self) {
        // The engine's objects first: everything made from the context holds it.
        drop(self.ctx.take());
        // SAFETY: nothing made from the device or instance is alive any more.
        unsafe {
            let _ = self.device.device_wait_idle();
            self.device.destroy_device(None);
            if let Some((du, m)) = self.messenger.take() {
                du.destroy_debug_utils_messenger(m, None);
            }
            self.instance.destroy_instance(None);
        }
    }
}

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
        // Sampled too: the default path's compute rasterizer reads the head's depth.
        vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT | vk::ImageUsageFlags::SAMPLED,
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
    let validation = std::env::var("NALU_VALIDATION").is_ok_and(|v| v != "0" && !v.is_empty());
    let report = {
        let app = AppDevice::new(validation)?;
        run(app.ctx(), width, height, 3)?
    };
    for (i, passes) in report.ran.iter().enumerate() {
        println!("frame {i}: {}", passes.join(", "));
    }
    let image = image::RgbaImage::from_raw(width, height, report.pixels).context("readback size")?;
    image.save(&out).with_context(|| format!("writing {out}"))?;
    println!("wrote {out}");
    let messages = validation_messages();
    anyhow::ensure!(
        messages == 0,
        "the validation layer reported {messages} message(s)"
    );
    Ok(())
}
