//! The Vulkan foundation of nalu-rs.
//!
//! - [`Context`]: instance, device and queue selection (a real GPU preferred, lavapipe as the
//!   fallback, `NALU_DEVICE` to override), validation with synchronization validation
//!   (`NALU_VALIDATION=1`), the gpu-allocator allocator and one-shot submissions.
//! - [`memory`]: [`Buffer`] and [`Image`] own named allocations and free them in `Drop`.
//! - [`access`]: vk-sync style named access types mapped to synchronization2 barriers by pure
//!   functions.
//! - [`pipeline`]: compute and graphics pipelines over push descriptors, built from the SPIR-V
//!   that `shader-build` compiles from `shaders/`.
//! - [`profiler`]: per-pass GPU timestamps and debug labels.
//! - [`reflect`]: SPIR-V reflection so Rust/GLSL struct layouts and bindings are checked by tests.
//! - [`swapchain`]: a window surface's swapchain that survives resize, minimise and out-of-date.

pub mod access;
mod context;
pub mod device_select;
mod error;
pub mod external;
pub mod graph;
pub mod memory;
pub mod pipeline;
pub mod profiler;
pub mod reflect;
pub mod rendering;
pub mod swapchain;
pub mod validation;

pub use ash;
pub use ash::vk;
pub use context::{Context, ContextOptions, DeviceInfo};
pub use error::{Result, VkError};
pub use external::{device_features, DeviceFeatures, ExternalDevice, REQUIRED_DEVICE_EXTENSIONS};
pub use memory::{Buffer, Image, MemoryLocation};

/// SPIR-V of the foundation's own shaders (`shaders/core`).
pub mod shaders {
    include!(concat!(env!("OUT_DIR"), "/shaders.rs"));
}

/// Number of workgroups needed to cover `count` items with groups of `group_size`, rounded up
/// (so 762 strands in groups of 64 give 12 groups, not 11).
pub const fn group_count(count: u32, group_size: u32) -> u32 {
    count.div_ceil(group_size)
}

#[cfg(test)]
mod tests {
    #[test]
    fn group_count_rounds_up() {
        assert_eq!(super::group_count(762, 64), 12);
        assert_eq!(super::group_count(768, 64), 12);
        assert_eq!(super::group_count(769, 64), 13);
        assert_eq!(super::group_count(0, 64), 0);
        assert_eq!(super::group_count(228, 64), 4);
    }
}

pub mod demo;
