//! Choosing a physical device: a pure function over what each device reports, so the policy
//! (real GPU first, lavapipe as fallback, `NALU_DEVICE` override, clear errors) is tested
//! without a GPU.

use ash::vk;

/// What the engine needs from a device. Each field is checked and a missing one is named.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FeatureSupport {
    /// Vulkan 1.3 (`apiVersion >= 1.3`).
    pub vulkan_1_3: bool,
    /// `synchronization2` (core 1.3 feature bit).
    pub synchronization2: bool,
    /// `dynamicRendering` (core 1.3 feature bit).
    pub dynamic_rendering: bool,
    /// `timelineSemaphore` (core 1.2 feature bit).
    pub timeline_semaphore: bool,
    /// `VK_KHR_push_descriptor`.
    pub push_descriptor: bool,
    /// A queue family with graphics + compute and valid timestamp bits.
    pub graphics_compute_queue_with_timestamps: bool,
    /// `VK_KHR_swapchain` (only needed by the viewer).
    pub swapchain: bool,
}

impl FeatureSupport {
    /// Names of the required features this device lacks (empty when usable).
    pub fn missing(&self, need_swapchain: bool) -> Vec<&'static str> {
        let mut missing = Vec::new();
        let checks = [
            (self.vulkan_1_3, "Vulkan 1.3"),
            (self.synchronization2, "synchronization2"),
            (self.dynamic_rendering, "dynamicRendering"),
            (self.timeline_semaphore, "timelineSemaphore"),
            (self.push_descriptor, "VK_KHR_push_descriptor"),
            (
                self.graphics_compute_queue_with_timestamps,
                "a graphics+compute queue with timestamps",
            ),
        ];
        for (ok, name) in checks {
            if !ok {
                missing.push(name);
            }
        }
        if need_swapchain && !self.swapchain {
            missing.push("VK_KHR_swapchain");
        }
        missing
    }
}

/// One physical device as the selection policy sees it.
#[derive(Debug, Clone)]
pub struct DeviceCandidate {
    /// `deviceName`.
    pub name: String,
    /// Discrete, integrated, virtual, CPU...
    pub device_type: vk::PhysicalDeviceType,
    /// What it supports.
    pub features: FeatureSupport,
}

/// Why no device could be chosen.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum DeviceSelectError {
    /// The loader found no Vulkan device at all.
    #[error("no Vulkan device found (install mesa-vulkan-drivers for lavapipe: run tools/setup.sh)")]
    NoDevices,
    /// `NALU_DEVICE` matched nothing.
    #[error("NALU_DEVICE={wanted:?} matches no Vulkan device; available: {available}")]
    NoMatch {
        /// The requested substring.
        wanted: String,
        /// The device names that exist, comma-separated.
        available: String,
    },
    /// Devices exist but none has everything the engine needs.
    #[error("no usable Vulkan device: {details}")]
    MissingFeatures {
        /// Per device: its name and the missing features.
        details: String,
    },
}

fn type_rank(t: vk::PhysicalDeviceType) -> u32 {
    match t {
        vk::PhysicalDeviceType::DISCRETE_GPU => 0,
        vk::PhysicalDeviceType::INTEGRATED_GPU => 1,
        vk::PhysicalDeviceType::VIRTUAL_GPU => 2,
        vk::PhysicalDeviceType::CPU => 3,
        _ => 4,
    }
}

/// Picks a device index: with `wanted` (the `NALU_DEVICE` value) the first usable device whose
/// name contains it (case-insensitive); otherwise the best usable device, discrete over
/// integrated over virtual over CPU (lavapipe). Ties keep enumeration order.
pub fn choose_device(
    candidates: &[DeviceCandidate],
    wanted: Option<&str>,
    need_swapchain: bool,
) -> Result<usize, DeviceSelectError> {
    if candidates.is_empty() {
        return Err(DeviceSelectError::NoDevices);
    }
    let pool: Vec<usize> = match wanted {
        Some(w) => {
            let w = w.to_lowercase();
            let matching: Vec<usize> = (0..candidates.len())
                .filter(|&i| candidates[i].name.to_lowercase().contains(&w))
                .collect();
            if matching.is_empty() {
                return Err(DeviceSelectError::NoMatch {
                    wanted: wanted.unwrap_or_default().to_string(),
                    available: candidates
                        .iter()
                        .map(|c| c.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", "),
                });
            }
            matching
        }
        None => (0..candidates.len()).collect(),
    };
    let usable = pool
        .iter()
        .copied()
        .filter(|&i| candidates[i].features.missing(need_swapchain).is_empty())
        .min_by_key(|&i| (type_rank(candidates[i].device_type), i));
    usable.ok_or_else(|| DeviceSelectError::MissingFeatures {
        details: pool
            .iter()
            .map(|&i| {
                format!(
                    "{} lacks {}",
                    candidates[i].name,
                    candidates[i].features.missing(need_swapchain).join(", ")
                )
            })
            .collect::<Vec<_>>()
            .join("; "),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all() -> FeatureSupport {
        FeatureSupport {
            vulkan_1_3: true,
            synchronization2: true,
            dynamic_rendering: true,
            timeline_semaphore: true,
            push_descriptor: true,
            graphics_compute_queue_with_timestamps: true,
            swapchain: true,
        }
    }

    fn cand(name: &str, t: vk::PhysicalDeviceType, f: FeatureSupport) -> DeviceCandidate {
        DeviceCandidate {
            name: name.into(),
            device_type: t,
            features: f,
        }
    }

    #[test]
    fn prefers_a_real_gpu_over_lavapipe() {
        let c = [
            cand(
                "llvmpipe (LLVM 15.0.6, 256 bits)",
                vk::PhysicalDeviceType::CPU,
                all(),
            ),
            cand("NVIDIA H100", vk::PhysicalDeviceType::DISCRETE_GPU, all()),
        ];
        assert_eq!(choose_device(&c, None, false), Ok(1));
    }

    #[test]
    fn falls_back_to_lavapipe_when_the_gpu_lacks_a_feature() {
        let mut old = all();
        old.vulkan_1_3 = false;
        let c = [
            cand("Old GPU", vk::PhysicalDeviceType::DISCRETE_GPU, old),
            cand("llvmpipe", vk::PhysicalDeviceType::CPU, all()),
        ];
        assert_eq!(choose_device(&c, None, false), Ok(1));
    }

    #[test]
    fn override_matches_a_substring_case_insensitively() {
        let c = [
            cand("NVIDIA H100", vk::PhysicalDeviceType::DISCRETE_GPU, all()),
            cand("llvmpipe (LLVM 15)", vk::PhysicalDeviceType::CPU, all()),
        ];
        assert_eq!(choose_device(&c, Some("LLVMPIPE"), false), Ok(1));
    }

    #[test]
    fn override_without_match_lists_the_devices() {
        let c = [cand("llvmpipe", vk::PhysicalDeviceType::CPU, all())];
        let err = choose_device(&c, Some("nonexistent"), false).unwrap_err();
        let text = err.to_string();
        assert!(
            text.contains("nonexistent") && text.contains("llvmpipe"),
            "{text}"
        );
    }

    #[test]
    fn missing_feature_is_named() {
        let mut f = all();
        f.synchronization2 = false;
        let c = [cand("Some GPU", vk::PhysicalDeviceType::DISCRETE_GPU, f)];
        let text = choose_device(&c, None, false).unwrap_err().to_string();
        assert!(text.contains("Some GPU lacks synchronization2"), "{text}");
    }

    #[test]
    fn swapchain_only_required_when_asked() {
        let mut f = all();
        f.swapchain = false;
        let c = [cand("Headless", vk::PhysicalDeviceType::CPU, f)];
        assert_eq!(choose_device(&c, None, false), Ok(0));
        assert!(choose_device(&c, None, true).is_err());
    }

    #[test]
    fn no_devices_is_an_error() {
        assert_eq!(choose_device(&[], None, false), Err(DeviceSelectError::NoDevices));
    }
}
