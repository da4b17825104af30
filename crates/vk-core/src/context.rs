//! The Vulkan context: instance (with validation when asked), the chosen device and its one
//! graphics+compute queue, the allocator, and one-shot submissions synchronised by a timeline
//! semaphore.

use crate::device_select::{choose_device, DeviceCandidate, FeatureSupport};
use crate::error::{Result, VkError, VkResultExt};
use crate::validation::{debug_callback, ValidationLog, ValidationMessage};
use ash::vk;
use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};
use std::ffi::{CStr, CString};
use std::mem::ManuallyDrop;
use std::sync::{Arc, Mutex, MutexGuard};

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

/// How to create a [`Context`].
#[derive(Debug, Clone, Default)]
pub struct ContextOptions {
    /// Enable VK_LAYER_KHRONOS_validation with synchronization validation.
    pub validation: bool,
    /// Use the first device whose name contains this (case-insensitive).
    pub device_name: Option<String>,
    /// Extra instance extensions (the viewer's surface extensions).
    pub instance_extensions: Vec<CString>,
    /// Enable VK_KHR_swapchain (and require it of the device).
    pub swapchain: bool,
}

impl ContextOptions {
    /// Options from the environment: `NALU_VALIDATION=1` and `NALU_DEVICE=<substring>`.
    pub fn from_env() -> Self {
        let validation = std::env::var("NALU_VALIDATION").is_ok_and(|v| v != "0" && !v.is_empty());
        let device_name = std::env::var("NALU_DEVICE").ok().filter(|s| !s.is_empty());
        Self {
            validation,
            device_name,
            ..Default::default()
        }
    }
}

/// What `nalu info` prints and what the engine relies on.
#[derive(Debug, Clone)]
pub struct DeviceInfo {
    /// `deviceName`.
    pub name: String,
    /// Device type.
    pub device_type: vk::PhysicalDeviceType,
    /// Driver name and info (e.g. `llvmpipe`, `Mesa 22.3.6`).
    pub driver: String,
    /// Supported API version (packed).
    pub api_version: u32,
    /// Nanoseconds per timestamp tick.
    pub timestamp_period_ns: f32,
    /// Valid timestamp bits on the queue we use.
    pub timestamp_valid_bits: u32,
    /// `maxColorAttachments` (the opacity maps need 4).
    pub max_color_attachments: u32,
    /// `maxStorageBufferRange` in bytes.
    pub max_storage_buffer_range: u32,
    /// `maxImageDimension2D` in texels.
    pub max_image_dimension_2d: u32,
    /// Bytes of the largest `DEVICE_LOCAL` memory heap (what one device can hold at most; the
    /// engine checks its buffers against it before allocating them).
    pub device_local_heap_bytes: u64,
    /// `maxPushConstantsSize` in bytes.
    pub max_push_constants_size: u32,
    /// Subgroup size (8 on lavapipe; do not assume 32 or 64).
    pub subgroup_size: u32,
    /// `lineWidthRange` when `wideLines` is supported.
    pub line_width_range: Option<[f32; 2]>,
    /// Whether `shaderInt64` and `shaderBufferInt64Atomics` are enabled (the k-buffer path of
    /// the main pass needs them).
    pub int64_atomics: bool,
    /// Whether validation is on for this context.
    pub validation: bool,
}

impl DeviceInfo {
    /// `major.minor.patch` of [`Self::api_version`].
    pub fn api_version_string(&self) -> String {
        format!(
            "{}.{}.{}",
            vk::api_version_major(self.api_version),
            vk::api_version_minor(self.api_version),
            vk::api_version_patch(self.api_version)
        )
    }
}

struct Submitter {
    queue: vk::Queue,
    pool: vk::CommandPool,
    timeline: vk::Semaphore,
    value: u64,
}

/// Instance, device, queue and allocator. Create it with [`Context::new`]; resources hold an
/// `Arc<Context>`, so it is destroyed after the last of them.
pub struct Context {
    _entry: ash::Entry,
    instance: ash::Instance,
    messenger: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    debug_device: Option<ash::ext::debug_utils::Device>,
    physical_device: vk::PhysicalDevice,
    device: ash::Device,
    push_descriptor: ash::khr::push_descriptor::Device,
    queue_family: u32,
    allocator: ManuallyDrop<Mutex<Allocator>>,
    submitter: Mutex<Submitter>,
    validation_log: Arc<ValidationLog>,
    info: DeviceInfo,
    /// Whether dropping the context destroys the device and instance (false for a caller's
    /// device, [`Context::from_external`]).
    owns_device: bool,
}

/// The Vulkan objects the context is made of, before its own allocator, pool and semaphore.
pub(crate) struct ContextParts {
    pub(crate) entry: ash::Entry,
    pub(crate) instance: ash::Instance,
    pub(crate) messenger: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    pub(crate) debug_utils: bool,
    pub(crate) physical_device: vk::PhysicalDevice,
    pub(crate) device: ash::Device,
    pub(crate) queue_family: u32,
    pub(crate) queue: vk::Queue,
    pub(crate) validation_log: Arc<ValidationLog>,
    pub(crate) info: DeviceInfo,
    pub(crate) owns_device: bool,
}

fn has_extension(props: &[vk::ExtensionProperties], name: &CStr) -> bool {
    props
        .iter()
        .any(|p| p.extension_name_as_c_str().is_ok_and(|n| n == name))
}

impl Context {
    /// Creates the context. Errors name what is missing: the loader, the validation layer, a
    /// matching device or a feature.
    pub fn new(options: &ContextOptions) -> Result<Arc<Self>> {
        // SAFETY: loading libvulkan runs its initialisers; the loader is a trusted system library.
        let entry = unsafe { ash::Entry::load() }.map_err(|e| VkError::Loader(e.to_string()))?;
        let validation_log = Arc::new(ValidationLog::default());

        // SAFETY: plain enumeration calls on a loaded entry.
        let layers = unsafe { entry.enumerate_instance_layer_properties() }
            .ctx("vkEnumerateInstanceLayerProperties")?;
        // SAFETY: as above.
        let inst_exts = unsafe { entry.enumerate_instance_extension_properties(None) }
            .ctx("vkEnumerateInstanceExtensionProperties")?;
        let have_layer = layers
            .iter()
            .any(|l| l.layer_name_as_c_str().is_ok_and(|n| n == VALIDATION_LAYER));
        if options.validation && !have_layer {
            return Err(VkError::ValidationLayerMissing);
        }
        let debug_utils = has_extension(&inst_exts, ash::ext::debug_utils::NAME) || options.validation;

        let mut ext_ptrs: Vec<*const std::ffi::c_char> =
            options.instance_extensions.iter().map(|e| e.as_ptr()).collect();
        if debug_utils {
            ext_ptrs.push(ash::ext::debug_utils::NAME.as_ptr());
        }
        let mut layer_ptrs = Vec::new();
        if options.validation {
            layer_ptrs.push(VALIDATION_LAYER.as_ptr());
            ext_ptrs.push(ash::ext::validation_features::NAME.as_ptr());
        }
        let app = vk::ApplicationInfo::default()
            .application_name(c"nalu")
            .engine_name(c"nalu-rs")
            .api_version(vk::API_VERSION_1_3);
        let enabled_features = [vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
        let mut validation_features =
            vk::ValidationFeaturesEXT::default().enabled_validation_features(&enabled_features);
        let severities =
            vk::DebugUtilsMessageSeverityFlagsEXT::WARNING | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR;
        let types = vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
            | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
            | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE;
        let log_ptr = Arc::as_ptr(&validation_log) as *mut std::ffi::c_void;
        let mut messenger_info = vk::DebugUtilsMessengerCreateInfoEXT::default()
            .message_severity(severities)
            .message_type(types)
            .pfn_user_callback(Some(debug_callback))
            .user_data(log_ptr);
        let mut create = vk::InstanceCreateInfo::default()
            .application_info(&app)
            .enabled_layer_names(&layer_ptrs)
            .enabled_extension_names(&ext_ptrs);
        if options.validation {
            // Chaining the messenger info also catches messages from instance creation itself.
            create = create
                .push_next(&mut validation_features)
                .push_next(&mut messenger_info);
        }
        // SAFETY: every pointer in `create` refers to locals that outlive the call.
        let instance = unsafe { entry.create_instance(&create, None) }.ctx("vkCreateInstance")?;

        let messenger = if options.validation {
            let du = ash::ext::debug_utils::Instance::new(&entry, &instance);
            // The chained copy above had its pNext linked into the instance chain; use a fresh one.
            let info = vk::DebugUtilsMessengerCreateInfoEXT::default()
                .message_severity(severities)
                .message_type(types)
                .pfn_user_callback(Some(debug_callback))
                .user_data(log_ptr);
            // SAFETY: valid create info; the log it points to is kept alive by `self`.
            match unsafe { du.create_debug_utils_messenger(&info, None) } {
                Ok(m) => Some((du, m)),
                Err(result) => {
                    // SAFETY: nothing else was created from this instance yet.
                    unsafe { instance.destroy_instance(None) };
                    return Err(VkError::Call {
                        call: "vkCreateDebugUtilsMessengerEXT",
                        result,
                    });
                }
            }
        } else {
            None
        };

        // From here on, failures must tear down what was made; `Partial` does it in Drop.
        let partial = Partial {
            instance: Some(instance),
            messenger,
        };
        let device_setup = Self::create_device(&entry, partial.instance(), options);
        let (physical_device, device, queue_family, info) = match device_setup {
            Ok(d) => d,
            Err(e) => {
                drop(partial);
                return Err(e);
            }
        };
        let (instance, messenger) = partial.into_parts();
        let mut info = info;
        info.validation = options.validation;
        // SAFETY: queue family index and queue index 0 were requested at device creation.
        let queue = unsafe { device.get_device_queue(queue_family, 0) };
        Self::assemble(ContextParts {
            entry,
            instance,
            messenger,
            debug_utils,
            physical_device,
            device,
            queue_family,
            queue,
            validation_log,
            info,
            owns_device: true,
        })
    }

    /// The context's own objects (allocator, one-shot pool, timeline) on a device.
    pub(crate) fn assemble(parts: ContextParts) -> Result<Arc<Self>> {
        let ContextParts {
            entry,
            instance,
            messenger,
            debug_utils,
            physical_device,
            device,
            queue_family,
            queue,
            validation_log,
            info,
            owns_device,
        } = parts;
        let debug_device = debug_utils.then(|| ash::ext::debug_utils::Device::new(&instance, &device));
        let push_descriptor = ash::khr::push_descriptor::Device::new(&instance, &device);

        let mut debug_settings = gpu_allocator::AllocatorDebugSettings::default();
        debug_settings.log_leaks_on_shutdown = true;
        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance.clone(),
            device: device.clone(),
            physical_device,
            debug_settings,
            buffer_device_address: false,
            allocation_sizes: Default::default(),
        })
        .map_err(|source| VkError::Allocation {
            name: "allocator".into(),
            source,
        })?;

        let pool_info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(queue_family)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        // SAFETY: valid device and create info.
        let pool = unsafe { device.create_command_pool(&pool_info, None) }.ctx("vkCreateCommandPool")?;
        let mut timeline_type = vk::SemaphoreTypeCreateInfo::default()
            .semaphore_type(vk::SemaphoreType::TIMELINE)
            .initial_value(0);
        let sem_info = vk::SemaphoreCreateInfo::default().push_next(&mut timeline_type);
        // SAFETY: valid device and create info.
        let timeline = unsafe { device.create_semaphore(&sem_info, None) }.ctx("vkCreateSemaphore")?;

        let ctx = Arc::new(Self {
            _entry: entry,
            instance,
            messenger,
            debug_device,
            physical_device,
            device,
            push_descriptor,
            queue_family,
            allocator: ManuallyDrop::new(Mutex::new(allocator)),
            submitter: Mutex::new(Submitter {
                queue,
                pool,
                timeline,
                value: 0,
            }),
            validation_log,
            info,
            owns_device,
        });
        ctx.set_name(queue, "main queue");
        ctx.set_name(pool, "one-shot command pool");
        ctx.set_name(timeline, "one-shot timeline");
        Ok(ctx)
    }

    fn create_device(
        entry: &ash::Entry,
        instance: &ash::Instance,
        options: &ContextOptions,
    ) -> Result<(vk::PhysicalDevice, ash::Device, u32, DeviceInfo)> {
        let _ = entry;
        // SAFETY: valid instance.
        let physicals = unsafe { instance.enumerate_physical_devices() }.ctx("vkEnumeratePhysicalDevices")?;
        let mut candidates = Vec::new();
        let mut queue_families = Vec::new();
        for &pd in &physicals {
            let (cand, family) = Self::describe(instance, pd)?;
            candidates.push(cand);
            queue_families.push(family);
        }
        let index = choose_device(&candidates, options.device_name.as_deref(), options.swapchain)?;
        let pd = physicals[index];
        let queue_family = queue_families[index].expect("chosen device has a queue family");

        let priorities = [1.0f32];
        let queue_infos = [vk::DeviceQueueCreateInfo::default()
            .queue_family_index(queue_family)
            .queue_priorities(&priorities)];
        let mut dev_exts: Vec<_> = crate::external::REQUIRED_DEVICE_EXTENSIONS
            .iter()
            .map(|e| e.as_ptr())
            .collect();
        if options.swapchain {
            dev_exts.push(ash::khr::swapchain::NAME.as_ptr());
        }
        let mut features = crate::external::device_features(instance, pd);
        let create = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queue_infos)
            .enabled_extension_names(&dev_exts)
            .enabled_features(&features.core)
            .push_next(&mut features.vulkan12)
            .push_next(&mut features.vulkan13);
        // SAFETY: all pointers refer to locals alive for the call; features were checked.
        let device = unsafe { instance.create_device(pd, &create, None) }.ctx("vkCreateDevice")?;
        let info = Self::device_info(
            instance,
            pd,
            queue_family,
            features.wide_lines,
            features.int64_atomics,
        );
        Ok((pd, device, queue_family, info))
    }

    /// What the context reports of the device `pd` with its queue family `queue_family`.
    pub(crate) fn device_info(
        instance: &ash::Instance,
        pd: vk::PhysicalDevice,
        queue_family: u32,
        wide_lines: bool,
        int64_atomics: bool,
    ) -> DeviceInfo {
        // SAFETY: valid physical device; the chained structs are locals.
        let props = unsafe { instance.get_physical_device_properties(pd) };
        let mut driver = vk::PhysicalDeviceDriverProperties::default();
        let mut subgroup = vk::PhysicalDeviceSubgroupProperties::default();
        let mut props2 = vk::PhysicalDeviceProperties2::default()
            .push_next(&mut driver)
            .push_next(&mut subgroup);
        // SAFETY: as above.
        unsafe { instance.get_physical_device_properties2(pd, &mut props2) };
        // SAFETY: as above.
        let families = unsafe { instance.get_physical_device_queue_family_properties(pd) };
        let limits = props.limits;
        // SAFETY: valid physical device.
        let memory = unsafe { instance.get_physical_device_memory_properties(pd) };
        let device_local_heap_bytes = memory.memory_heaps[..memory.memory_heap_count as usize]
            .iter()
            .filter(|h| h.flags.contains(vk::MemoryHeapFlags::DEVICE_LOCAL))
            .map(|h| h.size)
            .max()
            .unwrap_or(0);
        DeviceInfo {
            name: props
                .device_name_as_c_str()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default(),
            device_type: props.device_type,
            driver: format!(
                "{} ({})",
                driver
                    .driver_name_as_c_str()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default(),
                driver
                    .driver_info_as_c_str()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default()
            ),
            api_version: props.api_version,
            timestamp_period_ns: limits.timestamp_period,
            timestamp_valid_bits: families[queue_family as usize].timestamp_valid_bits,
            max_color_attachments: limits.max_color_attachments,
            max_storage_buffer_range: limits.max_storage_buffer_range,
            max_image_dimension_2d: limits.max_image_dimension2_d,
            device_local_heap_bytes,
            max_push_constants_size: limits.max_push_constants_size,
            subgroup_size: subgroup.subgroup_size,
            line_width_range: wide_lines.then_some(limits.line_width_range),
            int64_atomics,
            validation: false,
        }
    }

    pub(crate) fn describe(
        instance: &ash::Instance,
        pd: vk::PhysicalDevice,
    ) -> Result<(DeviceCandidate, Option<u32>)> {
        // SAFETY: valid physical device handle from enumeration.
        let props = unsafe { instance.get_physical_device_properties(pd) };
        let mut f12 = vk::PhysicalDeviceVulkan12Features::default();
        let mut f13 = vk::PhysicalDeviceVulkan13Features::default();
        let vulkan_1_3 = props.api_version >= vk::API_VERSION_1_3;
        if vulkan_1_3 {
            let mut f2 = vk::PhysicalDeviceFeatures2::default()
                .push_next(&mut f12)
                .push_next(&mut f13);
            // SAFETY: the chained structs are locals; the device supports 1.3 structs.
            unsafe { instance.get_physical_device_features2(pd, &mut f2) };
        }
        // SAFETY: valid physical device.
        let exts = unsafe { instance.enumerate_device_extension_properties(pd) }
            .ctx("vkEnumerateDeviceExtensionProperties")?;
        // SAFETY: valid physical device.
        let families = unsafe { instance.get_physical_device_queue_family_properties(pd) };
        let family = families.iter().position(|f| {
            f.queue_flags
                .contains(vk::QueueFlags::GRAPHICS | vk::QueueFlags::COMPUTE)
                && f.timestamp_valid_bits > 0
        });
        let features = FeatureSupport {
            vulkan_1_3,
            synchronization2: f13.synchronization2 == vk::TRUE,
            dynamic_rendering: f13.dynamic_rendering == vk::TRUE,
            timeline_semaphore: f12.timeline_semaphore == vk::TRUE,
            push_descriptor: has_extension(&exts, ash::khr::push_descriptor::NAME),
            graphics_compute_queue_with_timestamps: family.is_some(),
            swapchain: has_extension(&exts, ash::khr::swapchain::NAME),
        };
        let name = props
            .device_name_as_c_str()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        Ok((
            DeviceCandidate {
                name,
                device_type: props.device_type,
                features,
            },
            family.map(|f| f as u32),
        ))
    }

    /// The logical device.
    pub fn device(&self) -> &ash::Device {
        &self.device
    }
    /// The instance.
    pub fn instance(&self) -> &ash::Instance {
        &self.instance
    }
    /// The entry (loader) the instance came from.
    pub fn entry(&self) -> &ash::Entry {
        &self._entry
    }
    /// The physical device.
    pub fn physical_device(&self) -> vk::PhysicalDevice {
        self.physical_device
    }
    /// The queue family of the one queue.
    pub fn queue_family(&self) -> u32 {
        self.queue_family
    }
    /// VK_KHR_push_descriptor functions.
    pub fn push_descriptor(&self) -> &ash::khr::push_descriptor::Device {
        &self.push_descriptor
    }
    /// Device facts and limits.
    pub fn info(&self) -> &DeviceInfo {
        &self.info
    }
    /// The validation log shared with the messenger (empty and unused without validation).
    pub fn validation_log(&self) -> Arc<ValidationLog> {
        Arc::clone(&self.validation_log)
    }
    /// Messages recorded so far.
    pub fn validation_messages(&self) -> Vec<ValidationMessage> {
        self.validation_log.messages()
    }

    /// Locks the allocator.
    pub fn allocator(&self) -> MutexGuard<'_, Allocator> {
        self.allocator.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// Names of all live allocations (empty when everything was freed).
    pub fn live_allocations(&self) -> Vec<String> {
        self.allocator()
            .generate_report()
            .allocations
            .into_iter()
            .map(|a| a.name)
            .collect()
    }

    /// Gives a Vulkan object a debug name (shown by validation messages and RenderDoc).
    pub fn set_name<H: vk::Handle>(&self, handle: H, name: &str) {
        if let Some(du) = &self.debug_device {
            let Ok(name) = CString::new(name) else { return };
            let info = vk::DebugUtilsObjectNameInfoEXT::default()
                .object_handle(handle)
                .object_name(&name);
            // SAFETY: `handle` is a live object of this device; naming is advisory.
            let _ = unsafe { du.set_debug_utils_object_name(&info) };
        }
    }

    /// Opens a debug label region in `cmd` (RenderDoc shows it as a pass).
    pub fn cmd_begin_label(&self, cmd: vk::CommandBuffer, name: &str) {
        if let Some(du) = &self.debug_device {
            let name = CString::new(name).unwrap_or_default();
            let label = vk::DebugUtilsLabelEXT::default().label_name(&name);
            // SAFETY: `cmd` is in the recording state (caller contract of every cmd_* helper).
            unsafe { du.cmd_begin_debug_utils_label(cmd, &label) };
        }
    }

    /// Closes the label region opened by [`Self::cmd_begin_label`].
    pub fn cmd_end_label(&self, cmd: vk::CommandBuffer) {
        if let Some(du) = &self.debug_device {
            // SAFETY: pairs with a begin on the same recording command buffer.
            unsafe { du.cmd_end_debug_utils_label(cmd) };
        }
    }

    /// Runs `queue` access under the queue lock (presentation and frame submits use it).
    pub fn with_queue<R>(&self, f: impl FnOnce(vk::Queue) -> R) -> R {
        let s = self.submitter.lock().unwrap_or_else(|p| p.into_inner());
        f(s.queue)
    }

    /// Records commands with `record`, submits them and waits for completion (timeline
    /// semaphore). For uploads, readbacks, tests and headless frames.
    pub fn submit_and_wait(&self, record: impl FnOnce(vk::CommandBuffer) -> Result<()>) -> Result<()> {
        let mut s = self.submitter.lock().unwrap_or_else(|p| p.into_inner());
        let alloc = vk::CommandBufferAllocateInfo::default()
            .command_pool(s.pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: the pool belongs to this device and is used only under this lock.
        let cmd = unsafe { self.device.allocate_command_buffers(&alloc) }.ctx("vkAllocateCommandBuffers")?[0];
        let result = (|| {
            let begin =
                vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
            // SAFETY: freshly allocated command buffer.
            unsafe { self.device.begin_command_buffer(cmd, &begin) }.ctx("vkBeginCommandBuffer")?;
            record(cmd)?;
            // SAFETY: recording started above.
            unsafe { self.device.end_command_buffer(cmd) }.ctx("vkEndCommandBuffer")?;
            s.value += 1;
            let cmd_infos = [vk::CommandBufferSubmitInfo::default().command_buffer(cmd)];
            let signal = [vk::SemaphoreSubmitInfo::default()
                .semaphore(s.timeline)
                .value(s.value)
                .stage_mask(vk::PipelineStageFlags2::ALL_COMMANDS)];
            let submit = [vk::SubmitInfo2::default()
                .command_buffer_infos(&cmd_infos)
                .signal_semaphore_infos(&signal)];
            // SAFETY: the queue is externally synchronised by the submitter lock.
            unsafe { self.device.queue_submit2(s.queue, &submit, vk::Fence::null()) }
                .ctx("vkQueueSubmit2")?;
            let sems = [s.timeline];
            let values = [s.value];
            let wait = vk::SemaphoreWaitInfo::default().semaphores(&sems).values(&values);
            // SAFETY: waiting on our own timeline semaphore.
            unsafe { self.device.wait_semaphores(&wait, u64::MAX) }.ctx("vkWaitSemaphores")
        })();
        if result.is_err() {
            // SAFETY: on failure make sure nothing still uses the buffer before freeing it.
            let _ = unsafe { self.device.queue_wait_idle(s.queue) };
        }
        // SAFETY: the submission completed (or never started), so the buffer is idle.
        unsafe { self.device.free_command_buffers(s.pool, &[cmd]) };
        result
    }

    /// Waits until the device is idle.
    pub fn wait_idle(&self) -> Result<()> {
        // SAFETY: valid device; the queue lock makes this safe against concurrent submits.
        self.with_queue(|_| unsafe { self.device.device_wait_idle() })
            .ctx("vkDeviceWaitIdle")
    }
}

/// Instance and messenger made before the device; destroyed if device creation fails.
struct Partial {
    instance: Option<ash::Instance>,
    messenger: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
}

impl Partial {
    fn instance(&self) -> &ash::Instance {
        self.instance.as_ref().expect("instance present until into_parts")
    }
    #[allow(clippy::type_complexity)]
    fn into_parts(
        mut self,
    ) -> (
        ash::Instance,
        Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    ) {
        (self.instance.take().expect("instance"), self.messenger.take())
    }
}

impl Drop for Partial {
    fn drop(&mut self) {
        if let Some((du, m)) = self.messenger.take() {
            // SAFETY: the messenger was created from this instance and is unused now.
            unsafe { du.destroy_debug_utils_messenger(m, None) };
        }
        if let Some(instance) = self.instance.take() {
            // SAFETY: no device was created from it (or it failed); nothing else refers to it.
            unsafe { instance.destroy_instance(None) };
        }
    }
}

impl Drop for Context {
    fn drop(&mut self) {
        // SAFETY: last reference: no resource or command buffer of this device is alive.
        unsafe {
            let _ = self.device.device_wait_idle();
            let s = self.submitter.get_mut().unwrap_or_else(|p| p.into_inner());
            self.device.destroy_semaphore(s.timeline, None);
            self.device.destroy_command_pool(s.pool, None);
            ManuallyDrop::drop(&mut self.allocator);
            if !self.owns_device {
                // The caller's device and instance are the caller's to destroy.
                return;
            }
            self.device.destroy_device(None);
            if self.info.validation && std::env::var_os("NALU_VALIDATION_PRINT").is_none() {
                // Tools run with NALU_VALIDATION=1 say what the layer found, so a script or
                // test can fail on it; the test harness reads the log itself as well.
                for m in self.validation_log.messages() {
                    eprintln!("[vulkan validation {:?}] {}: {}", m.severity, m.id_name, m.text);
                }
            }
            if let Some((du, m)) = self.messenger.take() {
                du.destroy_debug_utils_messenger(m, None);
            }
            self.instance.destroy_instance(None);
        }
    }
}
