//! The character's textures: a colour map (sRGB) or a specular mask (linear) read through the
//! `image` crate (JPEG and PNG), its mip chain built on the CPU (2 x 2 box filter in linear
//! light, so an sRGB map does not darken as it shrinks), uploaded as a sampled image.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::fragment_list::{linear, srgb_level};
use vk_core::access::AccessType;
use vk_core::{vk, Context, Image};

/// Largest side of a texture the engine reads (texels): larger maps are refused by name rather
/// than held (an 8k RGBA map and its chain are 350 MB).
pub const MAX_TEXTURE_SIDE: u32 = 8192;

/// How a texture's values are read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TextureEncoding {
    /// Colour in sRGB (a diffuse map): sampled through an `_SRGB` format into linear light.
    Srgb,
    /// Data (a specular mask): sampled as stored, 0..1.
    Linear,
}

impl TextureEncoding {
    /// The Vulkan format of a texture so encoded (RGBA, 8 bits a channel).
    pub fn format(self) -> vk::Format {
        match self {
            Self::Srgb => vk::Format::R8G8B8A8_SRGB,
            Self::Linear => vk::Format::R8G8B8A8_UNORM,
        }
    }
}

/// Why a texture cannot be used; every message names the file.
#[derive(Debug, thiserror::Error)]
pub enum TextureError {
    /// The file is missing or unreadable.
    #[error("texture {path}: {what}")]
    Unreadable {
        /// The file.
        path: PathBuf,
        /// What went wrong (the reader's message).
        what: String,
    },
    /// The image is empty or too large.
    #[error("texture {path}: {width}x{height} texels, allowed 1..={MAX_TEXTURE_SIDE} per side")]
    BadSize {
        /// The file.
        path: PathBuf,
        /// Width in texels.
        width: u32,
        /// Height in texels.
        height: u32,
    },
    /// The GPU upload failed.
    #[error("texture {name}: upload failed")]
    Upload {
        /// The texture's name.
        name: String,
        /// The device's error.
        source: vk_core::VkError,
    },
}

/// A decoded texture: RGBA8 texels, row-major, top row first (an OBJ's v = 1).
#[derive(Debug, Clone, PartialEq)]
pub struct SurfaceImage {
    /// Where it came from (a file, or a generator's name), for messages.
    pub name: String,
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// RGBA8, `width * height * 4` bytes.
    pub rgba8: Vec<u8>,
    /// How the values are read.
    pub encoding: TextureEncoding,
}

fn unreadable(path: &Path, what: impl std::fmt::Display) -> TextureError {
    TextureError::Unreadable {
        path: path.to_path_buf(),
        what: what.to_string(),
    }
}

/// Checks that `path` is a readable image of a usable size from its header alone (no decode):
/// what a scene checks before any device work.
pub fn probe_texture(path: &Path) -> Result<(u32, u32), TextureError> {
    let reader = image::ImageReader::open(path)
        .map_err(|e| unreadable(path, e))?
        .with_guessed_format()
        .map_err(|e| unreadable(path, e))?;
    if reader.format().is_none() {
        return Err(unreadable(path, "not a JPEG or PNG image"));
    }
    let (width, height) = reader.into_dimensions().map_err(|e| unreadable(path, e))?;
    check_size(path, width, height)?;
    Ok((width, height))
}

fn check_size(path: &Path, width: u32, height: u32) -> Result<(), TextureError> {
    if width == 0 || height == 0 || width > MAX_TEXTURE_SIDE || height > MAX_TEXTURE_SIDE {
        return Err(TextureError::BadSize {
            path: path.to_path_buf(),
            width,
            height,
        });
    }
    Ok(())
}

impl SurfaceImage {
    /// Reads a JPEG or PNG file (the format from its content), `encoding` saying how its values
    /// are meant.
    pub fn load(path: &Path, encoding: TextureEncoding) -> Result<Self, TextureError> {
        probe_texture(path)?;
        let decoded = image::ImageReader::open(path)
            .map_err(|e| unreadable(path, e))?
            .with_guessed_format()
            .map_err(|e| unreadable(path, e))?
            .decode()
            .map_err(|e| unreadable(path, e))?
            .into_rgba8();
        let (width, height) = decoded.dimensions();
        Ok(Self {
            name: path.display().to_string(),
            width,
            height,
            rgba8: decoded.into_raw(),
            encoding,
        })
    }

    /// A 1 x 1 texture of one RGBA8 value (what an untextured surface samples).
    pub fn solid(name: &str, rgba8: [u8; 4], encoding: TextureEncoding) -> Self {
        Self {
            name: name.to_string(),
            width: 1,
            height: 1,
            rgba8: rgba8.to_vec(),
            encoding,
        }
    }

    /// The full mip chain, level 0 first, down to 1 x 1: each level the 2 x 2 box average of
    /// the one above in linear light (an odd side's last texel averages with itself), encoded
    /// back as stored. Alpha is averaged as stored.
    pub fn mip_chain(&self) -> Vec<Vec<u8>> {
        let decode: Vec<f32> = (0..=255u8)
            .map(|l| match self.encoding {
                TextureEncoding::Srgb => linear(l) as f32,
                TextureEncoding::Linear => f32::from(l) / 255.0,
            })
            .collect();
        let encode = |x: f32| -> u8 {
            match self.encoding {
                TextureEncoding::Srgb => srgb_level(f64::from(x)).round() as u8,
                TextureEncoding::Linear => (x.clamp(0.0, 1.0) * 255.0).round() as u8,
            }
        };
        let mut levels = vec![self.rgba8.clone()];
        let mut current: Vec<f32> = self
            .rgba8
            .chunks_exact(4)
            .flat_map(|t| {
                [
                    decode[t[0] as usize],
                    decode[t[1] as usize],
                    decode[t[2] as usize],
                    f32::from(t[3]) / 255.0,
                ]
            })
            .collect();
        let (mut w, mut h) = (self.width as usize, self.height as usize);
        while w > 1 || h > 1 {
            let (nw, nh) = ((w / 2).max(1), (h / 2).max(1));
            let mut next = vec![0.0f32; nw * nh * 4];
            for y in 0..nh {
                for x in 0..nw {
                    for c in 0..4 {
                        let at = |xx: usize, yy: usize| current[(yy.min(h - 1) * w + xx.min(w - 1)) * 4 + c];
                        next[(y * nw + x) * 4 + c] = 0.25
                            * (at(2 * x, 2 * y)
                                + at(2 * x + 1, 2 * y)
                                + at(2 * x, 2 * y + 1)
                                + at(2 * x + 1, 2 * y + 1));
                    }
                }
            }
            levels.push(
                next.chunks_exact(4)
                    .flat_map(|t| {
                        [
                            encode(t[0]),
                            encode(t[1]),
                            encode(t[2]),
                            (t[3].clamp(0.0, 1.0) * 255.0).round() as u8,
                        ]
                    })
                    .collect(),
            );
            (current, w, h) = (next, nw, nh);
        }
        levels
    }

    /// Mean of each channel in linear light over the image (what its last mip holds).
    pub fn mean_linear(&self) -> [f64; 3] {
        let n = (self.width as f64) * (self.height as f64);
        let mut sum = [0.0f64; 3];
        for t in self.rgba8.chunks_exact(4) {
            for c in 0..3 {
                sum[c] += match self.encoding {
                    TextureEncoding::Srgb => linear(t[c]),
                    TextureEncoding::Linear => f64::from(t[c]) / 255.0,
                };
            }
        }
        sum.map(|s| s / n)
    }

    /// Texel (x, y) (top row first) in linear light, RGB.
    pub fn texel_linear(&self, x: u32, y: u32) -> [f64; 3] {
        let i = ((y.min(self.height - 1) * self.width + x.min(self.width - 1)) * 4) as usize;
        std::array::from_fn(|c| match self.encoding {
            TextureEncoding::Srgb => linear(self.rgba8[i + c]),
            TextureEncoding::Linear => f64::from(self.rgba8[i + c]) / 255.0,
        })
    }
}

/// A texture on the device: the image with its whole mip chain, sampled in
/// `SHADER_READ_ONLY_OPTIMAL`.
pub struct SurfaceTexture {
    image: Image,
}

impl SurfaceTexture {
    /// How the surface pass reads it.
    pub const ACCESS: AccessType = AccessType::FragmentShaderReadSampledImage;

    /// Uploads `texture` and its mip chain.
    pub fn upload(ctx: &Arc<Context>, texture: &SurfaceImage) -> Result<Self, TextureError> {
        let chain = texture.mip_chain();
        let levels: Vec<&[u8]> = chain.iter().map(Vec::as_slice).collect();
        let image = Image::new_2d_mipped(
            ctx,
            &texture.name,
            texture.encoding.format(),
            (texture.width, texture.height),
            &levels,
            4,
            Self::ACCESS,
        )
        .map_err(|source| TextureError::Upload {
            name: texture.name.clone(),
            source,
        })?;
        Ok(Self { image })
    }

    /// The sampled view.
    pub fn view(&self) -> vk::ImageView {
        self.image.view()
    }

    /// The image (for the frame graph's uses).
    pub fn image(&self) -> &Image {
        &self.image
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_chain_keeps_the_mean_in_linear_light() {
        // A checkerboard of black and white: its mean is 0.5 in linear light, which sRGB
        // encodes as level 188, not the 128 a mean of the stored levels would give.
        let (w, h) = (8u32, 4u32);
        let rgba8: Vec<u8> = (0..w * h)
            .flat_map(|i| {
                let v = if (i % w + i / w) % 2 == 0 { 255 } else { 0 };
                [v, v, v, 255]
            })
            .collect();
        let image = SurfaceImage {
            name: "checker".into(),
            width: w,
            height: h,
            rgba8,
            encoding: TextureEncoding::Srgb,
        };
        let chain = image.mip_chain();
        assert_eq!(chain.len() as u32, vk_core::texture::full_mip_count(w, h));
        assert_eq!(chain[1].len(), 4 * 2 * 4);
        assert!(
            chain[1].chunks_exact(4).all(|t| t[0] == 188 && t[3] == 255),
            "{:?}",
            &chain[1][..8]
        );
        assert_eq!(chain.last().unwrap().len(), 4);
        let data = SurfaceImage {
            encoding: TextureEncoding::Linear,
            ..image
        };
        assert!(data.mip_chain()[1].chunks_exact(4).all(|t| t[0] == 128));
    }

    #[test]
    fn missing_and_broken_files_are_refused_by_name() {
        let dir = std::env::temp_dir().join(format!("nalu-texture-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let missing = dir.join("no_such_skin.jpg");
        let e = SurfaceImage::load(&missing, TextureEncoding::Srgb)
            .unwrap_err()
            .to_string();
        assert!(e.contains("no_such_skin.jpg"), "{e}");
        let broken = dir.join("broken.png");
        std::fs::write(&broken, b"\x89PNG\r\n\x1a\nnot really").unwrap();
        let e = probe_texture(&broken).unwrap_err().to_string();
        assert!(e.contains("broken.png"), "{e}");
        let text = dir.join("notes.jpg");
        std::fs::write(&text, b"hello").unwrap();
        let e = probe_texture(&text).unwrap_err().to_string();
        assert!(e.contains("notes.jpg"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
