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
pub mod texture;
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

/// Workgroups per dispatch dimension every Vulkan device supports
/// (`maxComputeWorkGroupCount[0..2]` are at least 65,535).
pub const MAX_GROUPS_PER_DIMENSION: u32 = 65_535;

/// The `[x, y, 1]` grid of a one-dimensional job of `groups` workgroups: `x` at most
/// [`MAX_GROUPS_PER_DIMENSION`], the rest spread over `y`, so a job's size is bounded by memory
/// and not by the 65,535-group limit of one dimension. Shaders take their linear index from
/// `shaders/common/dispatch.glsl` (x first, so a job that fits in x runs exactly as a 1D
/// dispatch); the groups past `groups` in the last row find an index past the job and return.
/// `None` past 65,535^2 groups (2.7e11 invocations of 64: no buffer holds that many items).
pub const fn dispatch_grid(groups: u32) -> Option<[u32; 3]> {
    if groups <= MAX_GROUPS_PER_DIMENSION {
        return Some([groups, 1, 1]);
    }
    let y = groups.div_ceil(MAX_GROUPS_PER_DIMENSION);
    if y > MAX_GROUPS_PER_DIMENSION {
        return None;
    }
    // The fewest groups in x for that many rows: the waste is under one row.
    Some([groups.div_ceil(y), y, 1])
}

#[cfg(test)]
mod tests {
    #[test]
    fn dispatch_grid_covers_every_group_within_the_limits() {
        use super::{dispatch_grid, MAX_GROUPS_PER_DIMENSION as M};
        assert_eq!(dispatch_grid(0), Some([0, 1, 1]));
        assert_eq!(dispatch_grid(12), Some([12, 1, 1]));
        assert_eq!(dispatch_grid(M), Some([M, 1, 1]));
        assert_eq!(dispatch_grid(M + 1), Some([32_768, 2, 1]));
        // 6 million samples in groups of 64 (a 200,000 x 16 groom's tessellation).
        assert_eq!(dispatch_grid(93_750), Some([46_875, 2, 1]));
        assert_eq!(dispatch_grid(u32::MAX), None);
        for groups in [M + 1, 93_750, 1 << 20, 123_456_789, M * M] {
            let [x, y, z] = dispatch_grid(groups).unwrap();
            assert!(x <= M && y <= M && z == 1, "{groups}: {x} x {y}");
            let total = u64::from(x) * u64::from(y);
            assert!(total >= u64::from(groups), "{groups}: {x} x {y} misses groups");
            assert!(
                total - u64::from(groups) < u64::from(x),
                "{groups}: a whole row wasted"
            );
        }
    }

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
