//! `render.path = "auto"` (the default) made concrete: the k-buffer with the compute
//! rasterizer where the device can hold it, the forward pass where it cannot. Pure, so the
//! choice is tested without a device and every pass reads the same answer.

use crate::scene::{RasterKey, RenderPath, RenderSettings};
use hair_render::kbuffer::{KBuffer, KRaster};

/// A path the main pass draws with: `render.path` without "auto", so no pass handles a case
/// that cannot reach it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DrawPath {
    /// `render.path = "forward"`.
    Forward,
    /// `render.path = "resolve"`.
    Resolve,
    /// `render.path = "vertex-unsorted"`.
    VertexUnsorted,
    /// `render.path = "kbuffer"` (and "auto" where the device allows).
    KBuffer,
}

impl DrawPath {
    /// The scene file's word for it.
    pub fn path(self) -> RenderPath {
        match self {
            Self::Forward => RenderPath::Forward,
            Self::Resolve => RenderPath::Resolve,
            Self::VertexUnsorted => RenderPath::VertexUnsorted,
            Self::KBuffer => RenderPath::KBuffer,
        }
    }
}

impl std::fmt::Display for DrawPath {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.path().fmt(f)
    }
}

/// What the choice depends on besides the scene: the device's 64-bit atomics and storage
/// buffer range, and the render size.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PathLimits {
    /// `shaderBufferInt64Atomics` (the k-buffer's slots are 64-bit atomics).
    pub int64_atomics: bool,
    /// `maxStorageBufferRange` in bytes (the slots are one binding).
    pub max_storage_buffer_range: u32,
    /// Render width and height in pixels.
    pub size: (u32, u32),
}

/// The path `settings` draws with under `limits`: `render.path` itself, or for "auto" the
/// k-buffer (`render.resolve_k` slots, compute-rasterized) when the device has 64-bit atomics
/// and its slots fit one storage buffer at this size, else the forward pass.
pub fn resolved_path(settings: &RenderSettings, limits: &PathLimits) -> DrawPath {
    match settings.path {
        RenderPath::Forward => DrawPath::Forward,
        RenderPath::Resolve => DrawPath::Resolve,
        RenderPath::VertexUnsorted => DrawPath::VertexUnsorted,
        RenderPath::KBuffer => DrawPath::KBuffer,
        RenderPath::Auto => {
            let (w, h) = limits.size;
            let bytes = KBuffer::slots_bytes(w, h, settings.resolve_k, KRaster::Compute);
            if limits.int64_atomics && bytes <= u64::from(limits.max_storage_buffer_range) {
                DrawPath::KBuffer
            } else {
                DrawPath::Forward
            }
        }
    }
}

/// Who rasterizes the k-buffer's lines: `render.raster`, except that "auto" picks the compute
/// rasterizer over the device's lines (faster on every device measured: `nalu bench main`).
pub fn resolved_raster(settings: &RenderSettings) -> RasterKey {
    if settings.path == RenderPath::Auto && settings.raster == RasterKey::Hardware {
        RasterKey::Compute
    } else {
        settings.raster
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits(int64_atomics: bool, max: u32, size: (u32, u32)) -> PathLimits {
        PathLimits {
            int64_atomics,
            max_storage_buffer_range: max,
            size,
        }
    }

    #[test]
    fn auto_takes_the_kbuffer_where_it_fits_and_forward_elsewhere() {
        let auto = RenderSettings::default();
        assert_eq!(auto.path, RenderPath::Auto, "auto is the default");
        let big = u32::MAX;
        assert_eq!(
            resolved_path(&auto, &limits(true, big, (1280, 720))),
            DrawPath::KBuffer
        );
        assert_eq!(resolved_raster(&auto), RasterKey::Compute);
        // No 64-bit atomics: forward.
        assert_eq!(
            resolved_path(&auto, &limits(false, big, (1280, 720))),
            DrawPath::Forward
        );
        // K = 4 at 3840x2160: 16 + 8.3M pixels x 6 words x 8 bytes = 398 MB, past a 128 MiB
        // range (Vulkan's minimum maximum), inside 512 MiB.
        let k4 = RenderSettings {
            resolve_k: 4,
            ..RenderSettings::default()
        };
        let bytes = 16 + 3840 * 2160 * 6 * 8;
        assert_eq!(KBuffer::slots_bytes(3840, 2160, 4, KRaster::Compute), bytes);
        assert_eq!(
            resolved_path(&k4, &limits(true, 1 << 27, (3840, 2160))),
            DrawPath::Forward
        );
        assert_eq!(
            resolved_path(&k4, &limits(true, 1 << 29, (3840, 2160))),
            DrawPath::KBuffer
        );
        // Exactly at the limit still fits.
        let exact = u32::try_from(KBuffer::slots_bytes(640, 480, 4, KRaster::Compute)).unwrap();
        assert_eq!(
            resolved_path(&k4, &limits(true, exact, (640, 480))),
            DrawPath::KBuffer
        );
        assert_eq!(
            resolved_path(&k4, &limits(true, exact - 1, (640, 480))),
            DrawPath::Forward
        );
    }

    #[test]
    fn an_explicit_path_and_rasterizer_are_kept() {
        let big = limits(true, u32::MAX, (640, 480));
        for path in [
            RenderPath::Forward,
            RenderPath::Resolve,
            RenderPath::KBuffer,
            RenderPath::VertexUnsorted,
        ] {
            let s = RenderSettings {
                path,
                ..RenderSettings::default()
            };
            assert_eq!(resolved_path(&s, &big).path(), path);
            // Even without the atomics: the k-buffer's own error says what is missing.
            assert_eq!(resolved_path(&s, &limits(false, 0, (640, 480))).path(), path);
            assert_eq!(resolved_raster(&s), s.raster);
        }
        let aa = RenderSettings {
            raster: RasterKey::ComputeAa,
            ..RenderSettings::default()
        };
        assert_eq!(resolved_raster(&aa), RasterKey::ComputeAa);
    }
}
