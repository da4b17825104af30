//! The engine's error for embedders: which kind of thing went wrong, so an application can tell
//! a bad scene key from a lost device, with the whole message chain (every context the engine
//! added: the file, the key, the pass) in its `Display`.

use vk_core::VkError;

/// Why a call into hair-engine failed. `Display` prints the whole chain of context, from the
/// outermost step to the cause (as anyhow's `{:#}`); [`EngineError::vk_error`] gives the
/// Vulkan error behind a `Device` failure.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum EngineError {
    /// A scene file, key or value the engine refuses, or one the device cannot hold (the
    /// message names the file, the key and what would fit). Nothing on the device changed.
    #[error("{0:#}")]
    Scene(anyhow::Error),
    /// The Vulkan device failed: no device, out of device memory, device lost, a driver error.
    #[error("{0:#}")]
    Device(anyhow::Error),
    /// The groom or head could not be built: an unreadable or broken asset, a degenerate groom
    /// (the message names the file).
    #[error("{0:#}")]
    Geometry(anyhow::Error),
    /// The simulation refused its state or parameters.
    #[error("{0:#}")]
    Sim(anyhow::Error),
    /// A call the engine cannot take in this state or with these arguments (a frame recorded
    /// and not finished, a target of the wrong size, an internal invariant).
    #[error("{0:#}")]
    Usage(anyhow::Error),
}

/// A refusal of a scene's key, value or file (what [`EngineError::Scene`] is made from).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub(crate) struct SceneError(pub(crate) String);

/// `Result` with [`EngineError`].
pub type EngineResult<T> = std::result::Result<T, EngineError>;

impl EngineError {
    /// Sorts an internal error by the first cause in its chain the engine knows: a scene
    /// refusal, a Vulkan error (its `Usage` kind is a usage error), a geometry or simulation
    /// error, or an `EngineError` already sorted; anything else is a usage error.
    pub(crate) fn classify(error: anyhow::Error) -> Self {
        #[derive(Clone, Copy)]
        enum Kind {
            Scene,
            Device,
            Geometry,
            Sim,
            Usage,
        }
        let kind = error.chain().find_map(|e| {
            if e.is::<SceneError>() {
                Some(Kind::Scene)
            } else if let Some(v) = e.downcast_ref::<VkError>() {
                Some(if matches!(v, VkError::Usage(_)) {
                    Kind::Usage
                } else {
                    Kind::Device
                })
            } else if e.is::<hair_geom::GeomError>() {
                Some(Kind::Geometry)
            } else if e.is::<hair_sim::SimError>() {
                Some(Kind::Sim)
            } else {
                e.downcast_ref::<EngineError>().map(|inner| match inner {
                    Self::Scene(_) => Kind::Scene,
                    Self::Device(_) => Kind::Device,
                    Self::Geometry(_) => Kind::Geometry,
                    Self::Sim(_) => Kind::Sim,
                    Self::Usage(_) => Kind::Usage,
                })
            }
        });
        match kind.unwrap_or(Kind::Usage) {
            Kind::Scene => Self::Scene(error),
            Kind::Device => Self::Device(error),
            Kind::Geometry => Self::Geometry(error),
            Kind::Sim => Self::Sim(error),
            Kind::Usage => Self::Usage(error),
        }
    }

    /// A scene refusal with this message.
    pub(crate) fn scene(error: anyhow::Error) -> Self {
        Self::Scene(anyhow::Error::new(SceneError(format!("{error:#}"))))
    }

    fn inner(&self) -> &anyhow::Error {
        match self {
            Self::Scene(e) | Self::Device(e) | Self::Geometry(e) | Self::Sim(e) | Self::Usage(e) => e,
        }
    }

    /// The Vulkan error behind this one, if any (e.g. `VkError::Call` with
    /// `ERROR_DEVICE_LOST`).
    pub fn vk_error(&self) -> Option<&VkError> {
        self.inner().chain().find_map(|e| {
            e.downcast_ref::<VkError>()
                .or_else(|| e.downcast_ref::<EngineError>().and_then(EngineError::vk_error))
        })
    }
}

/// Sorts an internal result's error ([`EngineError::classify`]).
pub(crate) trait Classify<T> {
    /// The result with its error sorted.
    fn classified(self) -> EngineResult<T>;
}

impl<T> Classify<T> for anyhow::Result<T> {
    fn classified(self) -> EngineResult<T> {
        self.map_err(EngineError::classify)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use anyhow::Context as _;

    #[test]
    fn errors_are_sorted_by_their_first_known_cause_and_keep_their_context() {
        let device = Err::<(), _>(VkError::Call {
            call: "vkQueueSubmit",
            result: vk_core::vk::Result::ERROR_DEVICE_LOST,
        })
        .context("frame")
        .classified()
        .unwrap_err();
        assert!(matches!(device, EngineError::Device(_)), "{device:?}");
        assert!(device.to_string().starts_with("frame: "), "{device}");
        assert!(matches!(
            device.vk_error(),
            Some(VkError::Call {
                result: vk_core::vk::Result::ERROR_DEVICE_LOST,
                ..
            })
        ));
        let usage = Err::<(), _>(VkError::Usage("K must lie in 1..=16".into()))
            .context("k-buffer")
            .classified()
            .unwrap_err();
        assert!(matches!(usage, EngineError::Usage(_)), "{usage:?}");
        let scene = EngineError::scene(anyhow::anyhow!("shadows.slices must be 4, 8, 16, 32 or 64"));
        // Sorted once, an error keeps its kind through later context.
        let again = Err::<(), _>(scene)
            .context("apply_scene")
            .classified()
            .unwrap_err();
        assert!(matches!(again, EngineError::Scene(_)), "{again:?}");
        assert!(again.to_string().contains("shadows.slices"), "{again}");
        let other = Err::<(), _>(anyhow::anyhow!("finish_frame without a recorded frame"))
            .classified()
            .unwrap_err();
        assert!(matches!(other, EngineError::Usage(_)));
    }
}
