//! The traced image: mean linear radiance per pixel and the shares of camera paths whose first
//! hit is a fibre (the hair mask) or skin, written as OpenEXR (image crate) or PFM.

use std::io::Write as _;
use std::path::Path;

use crate::TraceError;

/// A traced image, rows top to bottom.
#[derive(Debug, Clone, PartialEq)]
pub struct TraceImage {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// Samples per pixel it was traced with.
    pub samples_per_pixel: u32,
    /// Mean radiance per pixel, linear RGB.
    pub radiance: Vec<[f32; 3]>,
    /// Share of the pixel's camera paths that first hit a fibre, 0..1.
    pub hair_coverage: Vec<f32>,
    /// Share of the pixel's camera paths that first hit skin, 0..1.
    pub skin_coverage: Vec<f32>,
}

impl TraceImage {
    /// A black image.
    pub fn new(width: u32, height: u32, samples_per_pixel: u32) -> Self {
        let n = width as usize * height as usize;
        Self {
            width,
            height,
            samples_per_pixel,
            radiance: vec![[0.0; 3]; n],
            hair_coverage: vec![0.0; n],
            skin_coverage: vec![0.0; n],
        }
    }

    /// Writes the radiance to `path`: `.exr` (32-bit float RGB) or `.pfm` (portable float map).
    pub fn write(&self, path: &Path) -> Result<(), TraceError> {
        let fail = |reason: String| TraceError::Write {
            path: path.display().to_string(),
            reason,
        };
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        match ext.as_str() {
            "exr" => {
                let flat: Vec<f32> = self.radiance.iter().flatten().copied().collect();
                let img = image::Rgb32FImage::from_raw(self.width, self.height, flat)
                    .ok_or_else(|| fail("pixel count does not match the size".into()))?;
                img.save(path).map_err(|e| fail(e.to_string()))
            }
            "pfm" => {
                let mut out = Vec::with_capacity(self.radiance.len() * 12 + 32);
                // Little-endian (negative scale); PFM stores rows bottom to top.
                write!(out, "PF\n{} {}\n-1.0\n", self.width, self.height).map_err(|e| fail(e.to_string()))?;
                for row in self.radiance.chunks(self.width as usize).rev() {
                    for px in row {
                        for c in px {
                            out.extend_from_slice(&c.to_le_bytes());
                        }
                    }
                }
                std::fs::write(path, out).map_err(|e| fail(e.to_string()))
            }
            _ => Err(fail("the extension must be .exr or .pfm".into())),
        }
    }

    /// Writes the hair mask (coverage 0..1 as 8-bit grey) to a PNG.
    pub fn write_hair_mask(&self, path: &Path) -> Result<(), TraceError> {
        let grey: Vec<u8> = self
            .hair_coverage
            .iter()
            .map(|c| (c.clamp(0.0, 1.0) * 255.0).round() as u8)
            .collect();
        image::GrayImage::from_raw(self.width, self.height, grey)
            .ok_or_else(|| TraceError::Write {
                path: path.display().to_string(),
                reason: "pixel count does not match the size".into(),
            })?
            .save(path)
            .map_err(|e| TraceError::Write {
                path: path.display().to_string(),
                reason: e.to_string(),
            })
    }
}
