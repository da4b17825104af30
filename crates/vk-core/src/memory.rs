//! GPU memory: [`Buffer`] and [`Image`] own a named gpu-allocator allocation and free it in
//! `Drop`, plus staging upload and readback helpers.

use crate::access::{self, AccessType};
use crate::error::{Result, VkError, VkResultExt};
use crate::Context;
use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};
pub use gpu_allocator::MemoryLocation;
use std::sync::Arc;

fn allocate(
    ctx: &Context,
    name: &str,
    requirements: vk::MemoryRequirements,
    location: MemoryLocation,
    linear: bool,
) -> Result<Allocation> {
    ctx.allocator()
        .allocate(&AllocationCreateDesc {
            name,
            requirements,
            location,
            linear,
            allocation_scheme: AllocationScheme::GpuAllocatorManaged,
        })
        .map_err(|source| VkError::Allocation {
            name: name.to_string(),
            source,
        })
}

fn free(ctx: &Context, allocation: Option<Allocation>) {
    if let Some(a) = allocation {
        // Freeing only fails for an allocation of another allocator, which cannot happen here.
        let _ = ctx.allocator().free(a);
    }
}

/// Who the frame graph knows a [`Buffer`] or [`Image`] as: a serial no other object of the
/// process shares, a token that dies with the object (the graph forgets it then), and the
/// access its creator left it in.
#[derive(Debug)]
pub struct GraphToken {
    serial: u64,
    alive: Arc<()>,
    initial: AccessType,
}

impl GraphToken {
    pub(crate) fn new(initial: AccessType) -> Self {
        static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
        Self {
            serial: NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            alive: Arc::new(()),
            initial,
        }
    }

    /// The object's serial (unique in the process).
    pub fn serial(&self) -> u64 {
        self.serial
    }

    /// A handle that stops upgrading once the object is dropped.
    pub fn watch(&self) -> std::sync::Weak<()> {
        Arc::downgrade(&self.alive)
    }

    /// The access the object is in before any graph pass uses it.
    pub fn initial_access(&self) -> AccessType {
        self.initial
    }
}

/// A buffer and its memory.
pub struct Buffer {
    ctx: Arc<Context>,
    raw: vk::Buffer,
    allocation: Option<Allocation>,
    size: u64,
    name: String,
    token: GraphToken,
}

impl Buffer {
    /// Creates a buffer of `size` bytes. `name` labels the allocation and the Vulkan object.
    pub fn new(
        ctx: &Arc<Context>,
        name: &str,
        size: u64,
        usage: vk::BufferUsageFlags,
        location: MemoryLocation,
    ) -> Result<Self> {
        if size == 0 {
            return Err(VkError::Usage(format!("buffer {name}: size 0")));
        }
        let info = vk::BufferCreateInfo::default()
            .size(size)
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        let device = ctx.device();
        // SAFETY: valid create info on a live device.
        let raw = unsafe { device.create_buffer(&info, None) }.ctx("vkCreateBuffer")?;
        // SAFETY: `raw` was just created on this device.
        let requirements = unsafe { device.get_buffer_memory_requirements(raw) };
        let allocation = match allocate(ctx, name, requirements, location, true) {
            Ok(a) => a,
            Err(e) => {
                // SAFETY: the buffer is unused.
                unsafe { device.destroy_buffer(raw, None) };
                return Err(e);
            }
        };
        // SAFETY: memory comes from the allocator for these requirements; offset is aligned.
        let bound = unsafe { device.bind_buffer_memory(raw, allocation.memory(), allocation.offset()) };
        let buffer = Self {
            ctx: Arc::clone(ctx),
            raw,
            allocation: Some(allocation),
            size,
            name: name.to_string(),
            // Written (if at all) by the creator's waited-on submissions or the host: a first
            // graph use still waits for anything before it.
            token: GraphToken::new(AccessType::General),
        };
        bound.ctx("vkBindBufferMemory")?;
        ctx.set_name(raw, name);
        Ok(buffer)
    }

    /// A device-local buffer filled with `data` through a staging buffer. `usage` gets
    /// TRANSFER_DST and TRANSFER_SRC added (so it can also be read back).
    pub fn from_slice<T: bytemuck::Pod>(
        ctx: &Arc<Context>,
        name: &str,
        usage: vk::BufferUsageFlags,
        data: &[T],
    ) -> Result<Self> {
        let bytes: &[u8] = bytemuck::cast_slice(data);
        let buffer = Self::new(
            ctx,
            name,
            bytes.len().max(4) as u64,
            usage | vk::BufferUsageFlags::TRANSFER_DST | vk::BufferUsageFlags::TRANSFER_SRC,
            MemoryLocation::GpuOnly,
        )?;
        buffer.upload(bytes)?;
        Ok(buffer)
    }

    /// Copies `bytes` to the start of the buffer through a staging buffer and waits. Ends with a
    /// barrier from the transfer write to every later access, so the caller needs none.
    pub fn upload(&self, bytes: &[u8]) -> Result<()> {
        if bytes.len() as u64 > self.size {
            return Err(VkError::Usage(format!(
                "upload of {} bytes into {} ({} bytes)",
                bytes.len(),
                self.name,
                self.size
            )));
        }
        if bytes.is_empty() {
            return Ok(());
        }
        let mut staging = Self::new(
            &self.ctx,
            &format!("{} staging", self.name),
            bytes.len() as u64,
            vk::BufferUsageFlags::TRANSFER_SRC,
            MemoryLocation::CpuToGpu,
        )?;
        staging.write_bytes(bytes)?;
        self.ctx.submit_and_wait(|cmd| {
            access::cmd_buffer_barrier(
                &self.ctx,
                cmd,
                self.raw,
                &[AccessType::General],
                &[AccessType::TransferWrite],
            );
            let region = [vk::BufferCopy::default().size(bytes.len() as u64)];
            // SAFETY: both buffers are live and large enough; cmd is recording.
            unsafe {
                self.ctx
                    .device()
                    .cmd_copy_buffer(cmd, staging.raw, self.raw, &region)
            };
            access::cmd_buffer_barrier(
                &self.ctx,
                cmd,
                self.raw,
                &[AccessType::TransferWrite],
                &[AccessType::General],
            );
            Ok(())
        })
    }

    /// Reads the whole buffer back through a staging buffer (the buffer needs TRANSFER_SRC).
    /// Orders after every earlier access on the queue.
    pub fn download<T: bytemuck::Pod>(&self) -> Result<Vec<T>> {
        let staging = Self::new(
            &self.ctx,
            &format!("{} readback", self.name),
            self.size,
            vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuToCpu,
        )?;
        self.ctx.submit_and_wait(|cmd| {
            access::cmd_buffer_barrier(
                &self.ctx,
                cmd,
                self.raw,
                &[AccessType::General],
                &[AccessType::TransferRead],
            );
            let region = [vk::BufferCopy::default().size(self.size)];
            // SAFETY: both buffers are live and `size` bytes long; cmd is recording.
            unsafe {
                self.ctx
                    .device()
                    .cmd_copy_buffer(cmd, self.raw, staging.raw, &region)
            };
            access::cmd_buffer_barrier(
                &self.ctx,
                cmd,
                staging.raw,
                &[AccessType::TransferWrite],
                &[AccessType::HostRead],
            );
            access::cmd_buffer_barrier(
                &self.ctx,
                cmd,
                self.raw,
                &[AccessType::TransferRead],
                &[AccessType::General],
            );
            Ok(())
        })?;
        staging.read_pod()
    }

    /// Writes into a host-visible buffer.
    pub fn write_bytes(&mut self, bytes: &[u8]) -> Result<()> {
        let name = self.name.clone();
        let slice = self
            .mapped_mut()
            .ok_or_else(|| VkError::Usage(format!("{name} is not host-visible")))?;
        if bytes.len() > slice.len() {
            return Err(VkError::Usage(format!("{} bytes do not fit {name}", bytes.len())));
        }
        slice[..bytes.len()].copy_from_slice(bytes);
        Ok(())
    }

    /// Writes plain data into a host-visible buffer.
    pub fn write_pod<T: bytemuck::Pod>(&mut self, data: &[T]) -> Result<()> {
        self.write_bytes(bytemuck::cast_slice(data))
    }

    /// Reads a host-visible buffer as `T`s (the size must be a multiple of `size_of::<T>()`).
    pub fn read_pod<T: bytemuck::Pod>(&self) -> Result<Vec<T>> {
        let slice = self
            .allocation
            .as_ref()
            .and_then(|a| a.mapped_slice())
            .ok_or_else(|| VkError::Usage(format!("{} is not host-visible", self.name)))?;
        let slice = &slice[..self.size as usize];
        let n = std::mem::size_of::<T>();
        if n == 0 || slice.len() % n != 0 {
            return Err(VkError::Usage(format!(
                "{}: {} bytes is not a whole number of {n}-byte items",
                self.name,
                slice.len()
            )));
        }
        // Mapped memory may be unaligned for T, so copy through pod_collect.
        Ok(bytemuck::pod_collect_to_vec(slice))
    }

    fn mapped_mut(&mut self) -> Option<&mut [u8]> {
        let size = self.size as usize;
        self.allocation
            .as_mut()?
            .mapped_slice_mut()
            .map(|s| &mut s[..size])
    }

    /// The Vulkan handle.
    pub fn raw(&self) -> vk::Buffer {
        self.raw
    }
    /// Size in bytes.
    pub fn size(&self) -> u64 {
        self.size
    }
    /// The debug name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Who the frame graph knows it as.
    pub fn graph_token(&self) -> &GraphToken {
        &self.token
    }
}

impl Drop for Buffer {
    fn drop(&mut self) {
        // SAFETY: callers keep buffers alive until the GPU is done with them (submissions here
        // wait for completion; frame resources are dropped after a fence/idle wait).
        unsafe { self.ctx.device().destroy_buffer(self.raw, None) };
        free(&self.ctx, self.allocation.take());
    }
}

/// A 2D image (optionally layered) with one mip level, or a mip chain
/// ([`Image::new_2d_mipped`], `texture.rs`), its default view and memory; an array image
/// ([`Image::new_2d_array`]) also has a 2D view per layer, for rendering into one layer.
pub struct Image {
    pub(crate) ctx: Arc<Context>,
    pub(crate) raw: vk::Image,
    pub(crate) mips: u32,
    view: vk::ImageView,
    layer_views: Vec<vk::ImageView>,
    allocation: Option<Allocation>,
    format: vk::Format,
    extent: vk::Extent2D,
    layers: u32,
    name: String,
    token: GraphToken,
}

/// The aspect of a format: depth for depth formats, colour otherwise.
pub fn aspect_of(format: vk::Format) -> vk::ImageAspectFlags {
    match format {
        vk::Format::D16_UNORM | vk::Format::D32_SFLOAT | vk::Format::X8_D24_UNORM_PACK32 => {
            vk::ImageAspectFlags::DEPTH
        }
        vk::Format::D24_UNORM_S8_UINT | vk::Format::D32_SFLOAT_S8_UINT | vk::Format::D16_UNORM_S8_UINT => {
            vk::ImageAspectFlags::DEPTH | vk::ImageAspectFlags::STENCIL
        }
        _ => vk::ImageAspectFlags::COLOR,
    }
}

impl Image {
    /// Creates a `width` x `height` image with `layers` array layers (a 2D-array view when > 1).
    pub fn new_2d(
        ctx: &Arc<Context>,
        name: &str,
        format: vk::Format,
        width: u32,
        height: u32,
        layers: u32,
        usage: vk::ImageUsageFlags,
    ) -> Result<Self> {
        Self::create(ctx, name, format, (width, height, layers, 1), usage, layers > 1)
    }

    /// Creates a `width` x `height` array image of `layers` layers whose default view is a 2D
    /// array even for one layer (so a shader's `sampler2DArray` binds whatever the count), with
    /// a 2D view of each layer ([`Image::layer_view`]) to render into.
    pub fn new_2d_array(
        ctx: &Arc<Context>,
        name: &str,
        format: vk::Format,
        width: u32,
        height: u32,
        layers: u32,
        usage: vk::ImageUsageFlags,
    ) -> Result<Self> {
        let mut image = Self::create(ctx, name, format, (width, height, layers, 1), usage, true)?;
        for layer in 0..layers {
            let range = image.full_range().base_array_layer(layer).layer_count(1);
            let info = vk::ImageViewCreateInfo::default()
                .image(image.raw)
                .view_type(vk::ImageViewType::TYPE_2D)
                .format(format)
                .subresource_range(range);
            // SAFETY: the image is bound to memory; the one-layer range is within it.
            let view = unsafe { ctx.device().create_image_view(&info, None) }.ctx("vkCreateImageView")?;
            ctx.set_name(view, &format!("{name} layer {layer} view"));
            image.layer_views.push(view);
        }
        Ok(image)
    }

    pub(crate) fn create(
        ctx: &Arc<Context>,
        name: &str,
        format: vk::Format,
        (width, height, layers, mips): (u32, u32, u32, u32),
        usage: vk::ImageUsageFlags,
        array_view: bool,
    ) -> Result<Self> {
        if width == 0 || height == 0 || layers == 0 || mips == 0 {
            return Err(VkError::Usage(format!(
                "image {name}: zero extent {width}x{height}x{layers} or no mip level"
            )));
        }
        let device = ctx.device();
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(format)
            .extent(vk::Extent3D {
                width,
                height,
                depth: 1,
            })
            .mip_levels(mips)
            .array_layers(layers)
            .samples(vk::SampleCountFlags::TYPE_1)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(usage)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        // SAFETY: valid create info.
        let raw = unsafe { device.create_image(&info, None) }.ctx("vkCreateImage")?;
        // SAFETY: `raw` was just created.
        let requirements = unsafe { device.get_image_memory_requirements(raw) };
        let allocation = match allocate(ctx, name, requirements, MemoryLocation::GpuOnly, false) {
            Ok(a) => a,
            Err(e) => {
                // SAFETY: the image is unused.
                unsafe { device.destroy_image(raw, None) };
                return Err(e);
            }
        };
        let mut image = Self {
            ctx: Arc::clone(ctx),
            raw,
            mips,
            view: vk::ImageView::null(),
            layer_views: Vec::new(),
            allocation: None,
            format,
            extent: vk::Extent2D { width, height },
            layers,
            name: name.to_string(),
            token: GraphToken::new(AccessType::Nothing),
        };
        // SAFETY: memory from the allocator for these requirements.
        unsafe { device.bind_image_memory(raw, allocation.memory(), allocation.offset()) }
            .ctx("vkBindImageMemory")?;
        image.allocation = Some(allocation);
        let view_info = vk::ImageViewCreateInfo::default()
            .image(raw)
            .view_type(if array_view {
                vk::ImageViewType::TYPE_2D_ARRAY
            } else {
                vk::ImageViewType::TYPE_2D
            })
            .format(format)
            .subresource_range(image.full_range());
        // SAFETY: the image is bound to memory; the range is within it.
        image.view = unsafe { device.create_image_view(&view_info, None) }.ctx("vkCreateImageView")?;
        ctx.set_name(raw, name);
        ctx.set_name(image.view, &format!("{name} view"));
        Ok(image)
    }

    /// The whole subresource range (all layers, every mip level).
    pub fn full_range(&self) -> vk::ImageSubresourceRange {
        vk::ImageSubresourceRange::default()
            .aspect_mask(aspect_of(self.format))
            .base_mip_level(0)
            .level_count(self.mips)
            .base_array_layer(0)
            .layer_count(self.layers)
    }

    /// A buffer <-> image copy of `count` whole layers from `first`, tightly packed.
    fn layers_copy(&self, first: u32, count: u32) -> vk::BufferImageCopy {
        vk::BufferImageCopy::default()
            .image_subresource(
                vk::ImageSubresourceLayers::default()
                    .aspect_mask(aspect_of(self.format))
                    .mip_level(0)
                    .base_array_layer(first)
                    .layer_count(count),
            )
            .image_extent(vk::Extent3D {
                width: self.extent.width,
                height: self.extent.height,
                depth: 1,
            })
    }

    /// Copies layer `layer` into host memory as tightly packed texels, assuming the image was
    /// last accessed as `last` (it is left in `last`'s layout). Needs TRANSFER_SRC usage.
    pub fn download_layer(&self, layer: u32, last: AccessType, texel_bytes: u64) -> Result<Vec<u8>> {
        let size = self.extent.width as u64 * self.extent.height as u64 * texel_bytes;
        let staging = Buffer::new(
            &self.ctx,
            &format!("{} readback", self.name),
            size,
            vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuToCpu,
        )?;
        self.ctx.submit_and_wait(|cmd| {
            let range = self.full_range();
            access::cmd_image_barrier(
                &self.ctx,
                cmd,
                self.raw,
                range,
                &[last],
                &[AccessType::TransferRead],
                false,
            );
            let region = [self.layers_copy(layer, 1)];
            // SAFETY: image in TRANSFER_SRC_OPTIMAL after the barrier; staging is large enough.
            unsafe {
                self.ctx.device().cmd_copy_image_to_buffer(
                    cmd,
                    self.raw,
                    vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                    staging.raw(),
                    &region,
                )
            };
            access::cmd_buffer_barrier(
                &self.ctx,
                cmd,
                staging.raw(),
                &[AccessType::TransferWrite],
                &[AccessType::HostRead],
            );
            access::cmd_image_barrier(
                &self.ctx,
                cmd,
                self.raw,
                range,
                &[AccessType::TransferRead],
                &[last],
                false,
            );
            Ok(())
        })?;
        staging.read_pod::<u8>()
    }

    /// Writes every layer from host memory (`bytes`: tightly packed texels, layer after layer,
    /// `texel_bytes` each), assuming the image was last accessed as `last`, and leaves it ready
    /// for `next`. Needs TRANSFER_DST usage; waits for the copy.
    pub fn upload_all_layers(
        &self,
        bytes: &[u8],
        texel_bytes: u64,
        last: AccessType,
        next: AccessType,
    ) -> Result<()> {
        let size = self.extent.width as u64 * self.extent.height as u64 * self.layers as u64 * texel_bytes;
        if bytes.len() as u64 != size {
            return Err(VkError::Usage(format!(
                "image {}: upload of {} bytes, expected {size}",
                self.name,
                bytes.len()
            )));
        }
        let mut staging = Buffer::new(
            &self.ctx,
            &format!("{} upload", self.name),
            size,
            vk::BufferUsageFlags::TRANSFER_SRC,
            MemoryLocation::CpuToGpu,
        )?;
        staging.write_bytes(bytes)?;
        self.ctx.submit_and_wait(|cmd| {
            let range = self.full_range();
            // Every texel is replaced: the old contents are discarded.
            access::cmd_image_barrier(
                &self.ctx,
                cmd,
                self.raw,
                range,
                &[last],
                &[AccessType::TransferWrite],
                true,
            );
            let region = [self.layers_copy(0, self.layers)];
            // SAFETY: image in TRANSFER_DST_OPTIMAL after the barrier; staging holds every texel
            // of every layer (checked above) and the host wrote it before this submission.
            unsafe {
                self.ctx.device().cmd_copy_buffer_to_image(
                    cmd,
                    staging.raw(),
                    self.raw,
                    vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                    &region,
                )
            };
            access::cmd_image_barrier(
                &self.ctx,
                cmd,
                self.raw,
                range,
                &[AccessType::TransferWrite],
                &[next],
                false,
            );
            Ok(())
        })
    }

    /// The Vulkan handle.
    pub fn raw(&self) -> vk::Image {
        self.raw
    }
    /// The default view (2D, or 2D array when layered or made by [`Image::new_2d_array`]).
    pub fn view(&self) -> vk::ImageView {
        self.view
    }
    /// The 2D view of one layer of an [`Image::new_2d_array`] image; `None` past the last layer
    /// or for an image made by [`Image::new_2d`].
    pub fn layer_view(&self, layer: u32) -> Option<vk::ImageView> {
        self.layer_views.get(layer as usize).copied()
    }
    /// The format.
    pub fn format(&self) -> vk::Format {
        self.format
    }
    /// Width and height in texels.
    pub fn extent(&self) -> vk::Extent2D {
        self.extent
    }
    /// Array layers.
    pub fn layers(&self) -> u32 {
        self.layers
    }
    /// The debug name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Who the frame graph knows it as.
    pub fn graph_token(&self) -> &GraphToken {
        &self.token
    }

    /// Records the access the image's creator left it in (a one-time transition or upload
    /// after creating it), which a frame graph starts from when a pass first uses it; images
    /// start as [`AccessType::Nothing`] (UNDEFINED).
    pub fn set_initial_access(&mut self, access: AccessType) {
        self.token.initial = access;
    }
}

impl Drop for Image {
    fn drop(&mut self) {
        // SAFETY: as for Buffer: the owner guarantees the GPU no longer uses the image.
        unsafe {
            for &view in &self.layer_views {
                self.ctx.device().destroy_image_view(view, None);
            }
            self.ctx.device().destroy_image_view(self.view, None);
            self.ctx.device().destroy_image(self.raw, None);
        }
        free(&self.ctx, self.allocation.take());
    }
}
