//! Screenshots: a copy of the presented swapchain image (3D view and panel, exactly what the
//! window shows) into a host-visible buffer, recorded in the frame's own submission, then
//! converted to RGBA and written as PNG once that submission has completed.

use anyhow::{bail, Context as _};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use vk_core::access::{self, AccessType};
use vk_core::{vk, Buffer, Context, MemoryLocation};

/// A copy recorded into a submission that has not been waited for yet.
pub struct PendingReadback {
    buffer: Buffer,
    extent: vk::Extent2D,
    format: vk::Format,
}

/// Records the copy of `image` (already in `TRANSFER_SRC_OPTIMAL`, i.e. last accessed as
/// [`AccessType::TransferRead`]) into a new readback buffer, and the barrier that makes the
/// copy visible to the host.
pub fn record_copy(
    ctx: &Arc<Context>,
    cmd: vk::CommandBuffer,
    image: vk::Image,
    extent: vk::Extent2D,
    format: vk::Format,
) -> anyhow::Result<PendingReadback> {
    bytes_per_texel(format)?;
    let size = extent.width as u64 * extent.height as u64 * 4;
    let buffer = Buffer::new(
        ctx,
        "screenshot readback",
        size,
        vk::BufferUsageFlags::TRANSFER_DST,
        MemoryLocation::GpuToCpu,
    )?;
    let region = [vk::BufferImageCopy::default()
        .image_subresource(
            vk::ImageSubresourceLayers::default()
                .aspect_mask(vk::ImageAspectFlags::COLOR)
                .layer_count(1),
        )
        .image_extent(vk::Extent3D {
            width: extent.width,
            height: extent.height,
            depth: 1,
        })];
    // SAFETY: `cmd` is recording; the image is in TRANSFER_SRC_OPTIMAL (caller contract) and
    // the buffer holds width * height texels of 4 bytes.
    unsafe {
        ctx.device().cmd_copy_image_to_buffer(
            cmd,
            image,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            buffer.raw(),
            &region,
        )
    };
    access::cmd_buffer_barrier(
        ctx,
        cmd,
        buffer.raw(),
        &[AccessType::TransferWrite],
        &[AccessType::HostRead],
    );
    Ok(PendingReadback {
        buffer,
        extent,
        format,
    })
}

impl PendingReadback {
    /// Reads the buffer (call only after the submission completed) as an RGBA image.
    pub fn finish(self) -> anyhow::Result<image::RgbaImage> {
        let bytes: Vec<u8> = self.buffer.read_pod()?;
        let rgba = to_rgba8(self.format, bytes)?;
        image::RgbaImage::from_raw(self.extent.width, self.extent.height, rgba)
            .context("screenshot readback has the wrong size")
    }
}

fn bytes_per_texel(format: vk::Format) -> anyhow::Result<u32> {
    match format {
        vk::Format::R8G8B8A8_SRGB
        | vk::Format::R8G8B8A8_UNORM
        | vk::Format::B8G8R8A8_SRGB
        | vk::Format::B8G8R8A8_UNORM => Ok(4),
        other => bail!("screenshots of a {other:?} swapchain are not supported"),
    }
}

/// Reorders the texels of an 8-bit RGBA or BGRA image to RGBA and makes them opaque (the
/// window shows them opaque; blending of the panel leaves alpha values that mean nothing).
pub fn to_rgba8(format: vk::Format, mut bytes: Vec<u8>) -> anyhow::Result<Vec<u8>> {
    bytes_per_texel(format)?;
    if !bytes.len().is_multiple_of(4) {
        bail!("readback of {} bytes is not whole texels", bytes.len());
    }
    let bgra = matches!(format, vk::Format::B8G8R8A8_SRGB | vk::Format::B8G8R8A8_UNORM);
    for px in bytes.chunks_exact_mut(4) {
        if bgra {
            px.swap(0, 2);
        }
        px[3] = 255;
    }
    Ok(bytes)
}

/// Writes `image` as PNG, creating the parent folder.
pub fn write_png(path: &Path, image: &image::RgbaImage) -> anyhow::Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    crate::output::write_atomically(path, |partial| Ok(image.save(partial)?))
        .with_context(|| format!("writing screenshot {}", path.display()))
}

/// Names for the viewer's screenshots: every request gets a file of its own, even two in one
/// frame (P then F12 both wrote `nalu-screenshot-001.png` before, because the first file did not
/// exist yet when the second name was chosen). Interactive shots are `nalu-screenshot-NNN.png`
/// in `dir`, or `<stem>-NNN.<ext>` beside `--screenshot FILE` when one is given; NNN skips files
/// on disk and names already handed out. The `--exit-after` shot is FILE itself.
#[derive(Debug, Clone)]
pub struct ScreenshotNames {
    dir: PathBuf,
    explicit: Option<PathBuf>,
    handed_out: std::collections::HashSet<PathBuf>,
}

impl ScreenshotNames {
    /// Names in `dir` (the current folder for the viewer), or beside `explicit`.
    pub fn new(dir: &Path, explicit: Option<&Path>) -> Self {
        Self {
            dir: dir.to_path_buf(),
            explicit: explicit.map(Path::to_path_buf),
            handed_out: Default::default(),
        }
    }

    /// The next free name for an interactive screenshot.
    pub fn next(&mut self) -> PathBuf {
        let (dir, stem, ext) = match &self.explicit {
            Some(p) => (
                p.parent().map_or_else(|| self.dir.clone(), Path::to_path_buf),
                p.file_stem()
                    .map_or("nalu-screenshot".into(), |s| s.to_string_lossy().into_owned()),
                p.extension()
                    .map_or("png".into(), |s| s.to_string_lossy().into_owned()),
            ),
            None => (self.dir.clone(), "nalu-screenshot".to_string(), "png".to_string()),
        };
        let path = (1..)
            .map(|n| dir.join(format!("{stem}-{n:03}.{ext}")))
            .find(|p| !p.exists() && !self.handed_out.contains(p))
            .expect("an unbounded range has a free name");
        self.handed_out.insert(path.clone());
        path
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bgra_is_swizzled_and_made_opaque() {
        let px = vec![10, 20, 30, 40, 1, 2, 3, 0];
        assert_eq!(
            to_rgba8(vk::Format::B8G8R8A8_SRGB, px.clone()).unwrap(),
            vec![30, 20, 10, 255, 3, 2, 1, 255]
        );
        assert_eq!(
            to_rgba8(vk::Format::R8G8B8A8_SRGB, px).unwrap(),
            vec![10, 20, 30, 255, 1, 2, 3, 255]
        );
    }

    #[test]
    fn unsupported_formats_are_errors() {
        let err = to_rgba8(vk::Format::R16G16B16A16_SFLOAT, vec![0; 8]).unwrap_err();
        assert!(err.to_string().contains("R16G16B16A16_SFLOAT"), "{err}");
        assert!(to_rgba8(vk::Format::R8G8B8A8_UNORM, vec![0; 6]).is_err());
    }

    #[test]
    fn every_request_gets_its_own_file() {
        let dir = std::env::temp_dir().join(format!("nalu-shot-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut names = ScreenshotNames::new(&dir, None);
        // Two requests before either file is written (P then F12 in one frame).
        let (a, b) = (names.next(), names.next());
        assert!(a.ends_with("nalu-screenshot-001.png"), "{}", a.display());
        assert!(b.ends_with("nalu-screenshot-002.png"), "{}", b.display());
        // A file on disk is skipped as well.
        std::fs::write(dir.join("nalu-screenshot-003.png"), b"x").unwrap();
        assert!(names.next().ends_with("nalu-screenshot-004.png"));
        // Beside an explicit --screenshot path.
        let mut named = ScreenshotNames::new(&dir, Some(&dir.join("shot.png")));
        assert_eq!(named.next(), dir.join("shot-001.png"));
        assert_eq!(named.next(), dir.join("shot-002.png"));
        std::fs::remove_dir_all(&dir).ok();
    }
}
