//! The foundation's error type.

use ash::vk;

/// Errors from the Vulkan foundation. Each names what failed and why.
#[derive(Debug, thiserror::Error)]
pub enum VkError {
    /// The Vulkan loader (libvulkan.so.1) could not be loaded.
    #[error("cannot load the Vulkan loader (is libvulkan1 installed? run tools/setup.sh): {0}")]
    Loader(String),
    /// A Vulkan call failed.
    #[error("{call} failed: {result}")]
    Call {
        /// The Vulkan entry point or operation.
        call: &'static str,
        /// The result code.
        result: vk::Result,
    },
    /// No usable device: none found, none matching `NALU_DEVICE`, or missing a feature.
    #[error(transparent)]
    DeviceSelect(#[from] crate::device_select::DeviceSelectError),
    /// The validation layer was requested but is not installed.
    #[error("NALU_VALIDATION=1 but VK_LAYER_KHRONOS_validation is not installed (apt-get install vulkan-validationlayers, or run tools/setup.sh)")]
    ValidationLayerMissing,
    /// gpu-allocator failed.
    #[error("allocating {name}")]
    Allocation {
        /// Name of the allocation.
        name: String,
        /// The allocator's error.
        source: gpu_allocator::AllocationError,
    },
    /// A size or usage mismatch in an API call (a bug in the caller, reported instead of UB).
    #[error("{0}")]
    Usage(String),
    /// SPIR-V reflection failed.
    #[error("reflecting SPIR-V: {0}")]
    Reflect(String),
}

/// Result with [`VkError`].
pub type Result<T> = std::result::Result<T, VkError>;

/// Adds the call name to a raw `vk::Result`.
pub(crate) trait VkResultExt<T> {
    fn ctx(self, call: &'static str) -> Result<T>;
}

impl<T> VkResultExt<T> for std::result::Result<T, vk::Result> {
    fn ctx(self, call: &'static str) -> Result<T> {
        self.map_err(|result| VkError::Call { call, result })
    }
}
