//! A context on a device the application created and keeps owning (an engine embedding the
//! hair): what that device must enable ([`REQUIRED_DEVICE_EXTENSIONS`], [`device_features`]) and
//! [`Context::from_external`].

use crate::context::{Context, ContextParts};
use crate::error::{Result, VkError};
use crate::validation::ValidationLog;
use ash::vk;
use std::ffi::CStr;
use std::sync::Arc;

/// Device extensions every pass needs enabled: descriptors are pushed, not allocated.
pub const REQUIRED_DEVICE_EXTENSIONS: [&CStr; 1] = [ash::khr::push_descriptor::NAME];

/// The device features a context uses: required ones set, optional ones set where the device
/// has them (wide lines, non-solid fill, independent blend, stores and atomics in vertex and
/// fragment stages, 64-bit integers and storage-buffer atomics for the k-buffer path). Chain
/// `vulkan12` and `vulkan13` into the `VkDeviceCreateInfo`.
pub struct DeviceFeatures {
    /// Core 1.0 features.
    pub core: vk::PhysicalDeviceFeatures,
    /// `timelineSemaphore` (required), `shaderBufferInt64Atomics` (optional).
    pub vulkan12: vk::PhysicalDeviceVulkan12Features<'static>,
    /// `synchronization2` and `dynamicRendering` (required).
    pub vulkan13: vk::PhysicalDeviceVulkan13Features<'static>,
    /// Whether `wideLines` is set (for [`ExternalDevice::wide_lines`]).
    pub wide_lines: bool,
    /// Whether `shaderInt64` and `shaderBufferInt64Atomics` are set (for
    /// [`ExternalDevice::int64_atomics`]).
    pub int64_atomics: bool,
}

/// See [`DeviceFeatures`]: what to enable on `physical_device` of `instance`.
pub fn device_features(instance: &ash::Instance, physical_device: vk::PhysicalDevice) -> DeviceFeatures {
    // SAFETY: a valid physical device of this instance (the caller's), the chained struct a local.
    let supported = unsafe { instance.get_physical_device_features(physical_device) };
    let mut supported12 = vk::PhysicalDeviceVulkan12Features::default();
    {
        let mut f2 = vk::PhysicalDeviceFeatures2::default().push_next(&mut supported12);
        // SAFETY: as above; Vulkan 1.1+ instances have vkGetPhysicalDeviceFeatures2.
        unsafe { instance.get_physical_device_features2(physical_device, &mut f2) };
    }
    let int64_atomics =
        supported.shader_int64 == vk::TRUE && supported12.shader_buffer_int64_atomics == vk::TRUE;
    DeviceFeatures {
        core: vk::PhysicalDeviceFeatures::default()
            .wide_lines(supported.wide_lines == vk::TRUE)
            .fill_mode_non_solid(supported.fill_mode_non_solid == vk::TRUE)
            .independent_blend(supported.independent_blend == vk::TRUE)
            .vertex_pipeline_stores_and_atomics(supported.vertex_pipeline_stores_and_atomics == vk::TRUE)
            .fragment_stores_and_atomics(supported.fragment_stores_and_atomics == vk::TRUE)
            .shader_int64(int64_atomics),
        vulkan12: vk::PhysicalDeviceVulkan12Features::default()
            .timeline_semaphore(true)
            .shader_buffer_int64_atomics(int64_atomics),
        vulkan13: vk::PhysicalDeviceVulkan13Features::default()
            .synchronization2(true)
            .dynamic_rendering(true),
        wide_lines: supported.wide_lines == vk::TRUE,
        int64_atomics,
    }
}

/// A device the caller made and keeps: the context uses it without destroying it.
pub struct ExternalDevice {
    /// The loader the instance came from.
    pub entry: ash::Entry,
    /// The caller's instance (Vulkan 1.3).
    pub instance: ash::Instance,
    /// Whether `VK_EXT_debug_utils` is enabled on the instance (the context then labels its
    /// objects and passes).
    pub debug_utils: bool,
    /// The physical device `device` was made on.
    pub physical_device: vk::PhysicalDevice,
    /// The caller's device.
    pub device: ash::Device,
    /// The family of `queue`: graphics and compute, with timestamps.
    pub queue_family: u32,
    /// The queue the context submits its own one-shot work to (uploads, read-backs).
    pub queue: vk::Queue,
    /// Whether `wideLines` was enabled.
    pub wide_lines: bool,
    /// Whether `shaderInt64` and `shaderBufferInt64Atomics` were enabled (the k-buffer path).
    pub int64_atomics: bool,
}

impl Context {
    /// A context on the caller's device. Checks what the physical device supports and the queue
    /// family, and fails naming what is missing; what was *enabled* cannot be queried, hence:
    ///
    /// # Safety
    /// - `device` was created from `instance` on `physical_device` with
    ///   [`REQUIRED_DEVICE_EXTENSIONS`] and the features of [`device_features`] enabled, and
    ///   `queue` is one of its queues of family `queue_family`;
    /// - the device and instance outlive the context and everything made from it (every buffer,
    ///   image and pipeline holds an `Arc<Context>`): destroy them after the last is dropped;
    /// - the caller's submissions to `queue` from other threads go through
    ///   [`Context::with_queue`], which the context's own submissions hold.
    pub unsafe fn from_external(external: ExternalDevice) -> Result<Arc<Self>> {
        let (candidate, family) = Self::describe(&external.instance, external.physical_device)?;
        let mut missing = candidate.features.missing(false);
        // SAFETY: valid physical device of this instance (the caller's contract).
        let families = unsafe {
            external
                .instance
                .get_physical_device_queue_family_properties(external.physical_device)
        };
        let usable = families.get(external.queue_family as usize).is_some_and(|f| {
            f.queue_flags
                .contains(vk::QueueFlags::GRAPHICS | vk::QueueFlags::COMPUTE)
                && f.timestamp_valid_bits > 0
        });
        if !usable {
            missing.push("graphics + compute queue family with timestamps (the one given)");
        }
        if !missing.is_empty() || family.is_none() {
            return Err(VkError::Usage(format!(
                "the caller's device {} cannot run the engine: it lacks {}",
                candidate.name,
                missing.join(", ")
            )));
        }
        let info = Self::device_info(
            &external.instance,
            external.physical_device,
            external.queue_family,
            external.wide_lines,
            external.int64_atomics,
        );
        Self::assemble(ContextParts {
            entry: external.entry,
            instance: external.instance,
            messenger: None,
            debug_utils: external.debug_utils,
            physical_device: external.physical_device,
            device: external.device,
            queue_family: external.queue_family,
            queue: external.queue,
            validation_log: Arc::new(ValidationLog::default()),
            info,
            owns_device: false,
        })
    }
}
