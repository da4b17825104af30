//! The image metric, in one place (`nalu compare`, and the light benches against a ground
//! truth): a test image against a reference, both linear RGB, over the pixels of a mask (the
//! hair; every pixel without one):
//! - relative luminance error `|Y_test - Y_ref| / max(Y_ref, LUMINANCE_FLOOR)` (Rec. 709 Y),
//!   mean and 99th percentile;
//! - mean absolute RGB error in linear light, and in 8-bit sRGB levels;
//! - FLIP (Andersson et al. 2020, NVIDIA's reference code through the `nv-flip` crate), the
//!   LDR variant on the two images encoded to 8-bit sRGB (values above 1 clip), at the crate's
//!   default viewing distance; its mean over the mask and its error map as a magma heat-map.
//!
//! The sRGB transfer functions are hair-render's (`fragment_list::{linear, srgb_level}`).

use hair_render::fragment_list::srgb_level;

/// Luminance below which the relative error divides by this instead (a black reference pixel
/// would make any difference infinite): about 1/1000 of the display's white.
pub const LUMINANCE_FLOOR: f64 = 1e-3;

/// An image in linear RGB, row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Linear RGB per pixel.
    pub pixels: Vec<[f32; 3]>,
}

/// What [`compare`] measured.
#[derive(Clone, Debug, PartialEq)]
pub struct ImageComparison {
    /// Pixels compared (the mask's).
    pub pixels: usize,
    /// Mean relative luminance error over them.
    pub luminance_rel_mean: f64,
    /// Its 99th percentile.
    pub luminance_rel_p99: f64,
    /// Mean absolute error per channel, linear light.
    pub rgb_linear_mean: f64,
    /// Mean absolute error per channel, 8-bit sRGB levels (unrounded).
    pub rgb_srgb_levels_mean: f64,
    /// Mean FLIP error over the compared pixels (0 identical .. 1).
    pub flip_mean: f64,
    /// The FLIP error map as a magma heat-map, RGB8 row-major.
    pub heatmap_rgb8: Vec<u8>,
}

/// Why two images cannot be compared.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CompareError {
    /// Different sizes.
    #[error("the images differ in size: reference {0}x{1}, test {2}x{3}")]
    SizeMismatch(u32, u32, u32, u32),
    /// A mask of another size.
    #[error("the mask is {0}x{1}, the images {2}x{3}")]
    MaskSize(u32, u32, u32, u32),
    /// Nothing to compare.
    #[error("the mask selects no pixel")]
    EmptyMask,
    /// A NaN or infinite value.
    #[error("the {0} image has a non-finite value at pixel ({1}, {2})")]
    NonFinite(&'static str, u32, u32),
}

/// Rec. 709 luminance of linear RGB.
pub fn luminance(c: [f32; 3]) -> f64 {
    0.2126 * f64::from(c[0]) + 0.7152 * f64::from(c[1]) + 0.0722 * f64::from(c[2])
}

/// An image [`compare`] reads pixel by pixel: linear RGB for the luminance and RGB errors, and
/// 8-bit sRGB for FLIP. `nalu compare` keeps a PNG as its 8-bit levels ([`Srgb8Image`], 3
/// bytes a pixel) and an EXR as linear floats ([`LinearImage`]), never a copy of either.
pub trait PixelSource: Sync {
    /// Width and height in pixels.
    fn size(&self) -> (u32, u32);
    /// Pixel `i` (row-major) in linear RGB.
    fn linear(&self, i: usize) -> [f32; 3];
    /// Pixel `i` encoded to 8-bit sRGB (values above 1 clip).
    fn srgb8(&self, i: usize) -> [u8; 3];
}

impl PixelSource for LinearImage {
    fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }
    fn linear(&self, i: usize) -> [f32; 3] {
        self.pixels[i]
    }
    fn srgb8(&self, i: usize) -> [u8; 3] {
        self.pixels[i].map(|v| srgb_level(f64::from(v)).round() as u8)
    }
}

/// An 8-bit sRGB image (a PNG as stored), row-major RGB.
#[derive(Clone, Debug, PartialEq)]
pub struct Srgb8Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// RGB levels, 3 bytes a pixel.
    pub rgb: Vec<u8>,
    /// Linear light of each level (hair-render's transfer function).
    table: [f32; 256],
}

impl Srgb8Image {
    /// `rgb` (3 bytes a pixel, row-major) as a `width` x `height` image; `None` when the sizes
    /// disagree.
    pub fn new(width: u32, height: u32, rgb: Vec<u8>) -> Option<Self> {
        if rgb.len() as u64 != u64::from(width) * u64::from(height) * 3 {
            return None;
        }
        let table = std::array::from_fn(|v| hair_render::fragment_list::linear(v as u8) as f32);
        Some(Self {
            width,
            height,
            rgb,
            table,
        })
    }
}

impl PixelSource for Srgb8Image {
    fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }
    fn linear(&self, i: usize) -> [f32; 3] {
        let p = &self.rgb[3 * i..3 * i + 3];
        [
            self.table[p[0] as usize],
            self.table[p[1] as usize],
            self.table[p[2] as usize],
        ]
    }
    fn srgb8(&self, i: usize) -> [u8; 3] {
        [self.rgb[3 * i], self.rgb[3 * i + 1], self.rgb[3 * i + 2]]
    }
}

/// Side of the square tiles FLIP runs on: the whole image is never converted at once, so an
/// 8192^2 comparison holds a few image-sized buffers (issue 32: 7.8 GB before).
pub const FLIP_TILE_PX: u32 = 1024;
/// Pixels of context around each FLIP tile: FLIP's filters at the default 67 pixels per degree
/// reach under 20 pixels, so every tile's own pixels see exactly what the whole image gives
/// them (`tiled_flip_matches_the_whole_image` holds it to the untiled result).
pub const FLIP_HALO_PX: u32 = 48;

/// `test` against `reference` over `mask` (one flag per pixel; `None`: every pixel), with the
/// FLIP heat-map.
pub fn compare(
    reference: &dyn PixelSource,
    test: &dyn PixelSource,
    mask: Option<&[bool]>,
) -> Result<ImageComparison, CompareError> {
    compare_with(reference, test, mask, true)
}

/// [`compare`], with the heat-map only when `heatmap` (it is an image-sized buffer).
pub fn compare_with(
    reference: &dyn PixelSource,
    test: &dyn PixelSource,
    mask: Option<&[bool]>,
    heatmap: bool,
) -> Result<ImageComparison, CompareError> {
    let (w, h) = reference.size();
    let (tw, th) = test.size();
    if (tw, th) != (w, h) {
        return Err(CompareError::SizeMismatch(w, h, tw, th));
    }
    let n = w as usize * h as usize;
    if let Some(m) = mask {
        if m.len() != n {
            let mh = (m.len() as u32).checked_div(w).unwrap_or(0);
            return Err(CompareError::MaskSize(w, mh, w, h));
        }
    }
    for (name, img) in [("reference", reference), ("test", test)] {
        if let Some(i) = (0..n).find(|&i| !img.linear(i).iter().all(|v| v.is_finite())) {
            return Err(CompareError::NonFinite(
                name,
                (i % w as usize) as u32,
                (i / w as usize) as u32,
            ));
        }
    }
    let selected = |i: usize| mask.is_none_or(|m| m[i]);
    // One pass over the pixels: the relative luminance errors kept (for the percentile),
    // the RGB errors summed.
    let mut rel: Vec<f64> = Vec::new();
    let (mut lin_sum, mut srgb_sum) = (0.0f64, 0.0f64);
    for i in (0..n).filter(|&i| selected(i)) {
        let (r, t) = (reference.linear(i), test.linear(i));
        let yr = luminance(r);
        rel.push((luminance(t) - yr).abs() / yr.max(LUMINANCE_FLOOR));
        for c in 0..3 {
            lin_sum += (f64::from(t[c]) - f64::from(r[c])).abs();
            srgb_sum += (srgb_level(f64::from(t[c])) - srgb_level(f64::from(r[c]))).abs();
        }
    }
    if rel.is_empty() {
        return Err(CompareError::EmptyMask);
    }
    let count = rel.len() as f64;
    let luminance_rel_mean = rel.iter().sum::<f64>() / count;
    let rank = ((rel.len() as f64 * 0.99).ceil() as usize).clamp(1, rel.len()) - 1;
    let luminance_rel_p99 = *rel.select_nth_unstable_by(rank, f64::total_cmp).1;
    drop(rel);
    let (flip_sum, heatmap_rgb8) = tiled_flip(reference, test, &selected, heatmap);
    Ok(ImageComparison {
        pixels: count as usize,
        luminance_rel_mean,
        luminance_rel_p99,
        rgb_linear_mean: lin_sum / (3.0 * count),
        rgb_srgb_levels_mean: srgb_sum / (3.0 * count),
        flip_mean: flip_sum / count,
        heatmap_rgb8,
    })
}

/// FLIP over [`FLIP_TILE_PX`] tiles with [`FLIP_HALO_PX`] of context (clamped at the image's
/// edges, where the whole-image FLIP clamps too), one band of tiles per core at a time: the
/// sum of the error over the selected pixels, and the magma heat-map when asked for (written
/// in place, band by band).
fn tiled_flip(
    reference: &dyn PixelSource,
    test: &dyn PixelSource,
    selected: &(dyn Fn(usize) -> bool + Sync),
    heatmap: bool,
) -> (f64, Vec<u8>) {
    use rayon::prelude::*;
    let (w, h) = reference.size();
    let lut = nv_flip::magma_lut();
    // One band: its tiles left to right; returns the band's error sum.
    let band = |y0: u32, mut out: Option<&mut [u8]>| -> f64 {
        let y1 = (y0 + FLIP_TILE_PX).min(h);
        let (hy0, hy1) = (y0.saturating_sub(FLIP_HALO_PX), (y1 + FLIP_HALO_PX).min(h));
        let mut sum = 0.0;
        for x0 in (0..w).step_by(FLIP_TILE_PX as usize) {
            let x1 = (x0 + FLIP_TILE_PX).min(w);
            let (hx0, hx1) = (x0.saturating_sub(FLIP_HALO_PX), (x1 + FLIP_HALO_PX).min(w));
            let (cw, ch) = (hx1 - hx0, hy1 - hy0);
            let crop = |img: &dyn PixelSource| -> Vec<u8> {
                (hy0..hy1)
                    .flat_map(|y| (hx0..hx1).map(move |x| y as usize * w as usize + x as usize))
                    .flat_map(|i| img.srgb8(i))
                    .collect()
            };
            let error = nv_flip::flip(
                nv_flip::FlipImageRgb8::with_data(cw, ch, &crop(reference)),
                nv_flip::FlipImageRgb8::with_data(cw, ch, &crop(test)),
                nv_flip::DEFAULT_PIXELS_PER_DEGREE,
            );
            let map = error.to_vec();
            let at = |x: u32, y: u32| ((y - hy0) * cw + (x - hx0)) as usize;
            for y in y0..y1 {
                for x in x0..x1 {
                    if selected(y as usize * w as usize + x as usize) {
                        sum += f64::from(map[at(x, y)]);
                    }
                }
            }
            if let Some(out) = out.as_deref_mut() {
                let colours = error.apply_color_lut(&lut).to_vec();
                let len = (x1 - x0) as usize * 3;
                for y in y0..y1 {
                    let src = at(x0, y) * 3;
                    let dst = ((y - y0) as usize * w as usize + x0 as usize) * 3;
                    out[dst..dst + len].copy_from_slice(&colours[src..src + len]);
                }
            }
        }
        sum
    };
    let band_bytes = FLIP_TILE_PX as usize * w as usize * 3;
    if heatmap {
        let mut map = vec![0u8; w as usize * h as usize * 3];
        let total = map
            .par_chunks_mut(band_bytes)
            .enumerate()
            .map(|(b, out)| band(b as u32 * FLIP_TILE_PX, Some(out)))
            .sum();
        (total, map)
    } else {
        let total = (0..h.div_ceil(FLIP_TILE_PX))
            .into_par_iter()
            .map(|b| band(b * FLIP_TILE_PX, None))
            .sum();
        (total, Vec::new())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(w: u32, h: u32, f: impl Fn(u32, u32) -> [f32; 3]) -> LinearImage {
        LinearImage {
            width: w,
            height: h,
            pixels: (0..h)
                .flat_map(|y| (0..w).map(move |x| (x, y)))
                .map(|(x, y)| f(x, y))
                .collect(),
        }
    }

    #[test]
    fn identical_images_have_no_error_and_a_known_change_has_its_own() {
        let r = image(32, 16, |x, y| [x as f32 / 40.0, y as f32 / 20.0, 0.25]);
        let same = compare(&r, &r, None).unwrap();
        assert_eq!(same.pixels, 512);
        assert_eq!(
            (same.luminance_rel_mean, same.rgb_linear_mean, same.flip_mean),
            (0.0, 0.0, 0.0)
        );
        // Every pixel 10 % brighter: relative luminance error 0.1 wherever Y >= the floor.
        let brighter = image(32, 16, |x, y| r.pixels[(y * 32 + x) as usize].map(|v| v * 1.1));
        let c = compare(&r, &brighter, None).unwrap();
        assert!((c.luminance_rel_p99 - 0.1).abs() < 1e-6, "{c:?}");
        let mean_lin: f64 = r
            .pixels
            .iter()
            .flat_map(|p| p.iter())
            .map(|&v| 0.1 * f64::from(v))
            .sum::<f64>()
            / 1536.0;
        assert!((c.rgb_linear_mean - mean_lin).abs() < 1e-6);
        assert!(c.flip_mean > 0.0 && c.flip_mean < 0.5, "{}", c.flip_mean);
        assert_eq!(c.heatmap_rgb8.len(), 32 * 16 * 3);
        // The mask limits the pixels: only the left half differs, so over the right half
        // nothing does.
        let half = image(32, 16, |x, y| {
            let p = r.pixels[(y * 32 + x) as usize];
            if x < 16 {
                p.map(|v| v + 0.2)
            } else {
                p
            }
        });
        let right: Vec<bool> = (0..512).map(|i| i % 32 >= 16).collect();
        let c = compare(&r, &half, Some(&right)).unwrap();
        assert_eq!(
            (c.pixels, c.luminance_rel_mean, c.rgb_linear_mean),
            (256, 0.0, 0.0)
        );
    }

    #[test]
    fn tiled_flip_matches_the_whole_image() {
        // 2 x 2 tiles, edges and strands crossing the tile borders, noise for FLIP's filters.
        let (w, h) = (FLIP_TILE_PX + 300, FLIP_TILE_PX + 77);
        let hash = |x: u32, y: u32| {
            ((x.wrapping_mul(73_856_093) ^ y.wrapping_mul(19_349_663)) % 1000) as f32 / 1000.0
        };
        let r = image(w, h, |x, y| {
            let strand = ((x + 2 * y) % 37 < 2) as u32 as f32;
            [
                0.2 + 0.6 * strand,
                0.3 * hash(x, y),
                (x as f32 / w as f32).powi(2),
            ]
        });
        let t = image(w, h, |x, y| {
            r.pixels[(y * w + x) as usize].map(|v| (v + 0.05 * hash(y, x)).min(1.0))
        });
        let tiled = compare(&r, &t, None).unwrap();
        let whole = nv_flip::flip(
            nv_flip::FlipImageRgb8::with_data(
                w,
                h,
                &(0..(w * h) as usize).flat_map(|i| r.srgb8(i)).collect::<Vec<_>>(),
            ),
            nv_flip::FlipImageRgb8::with_data(
                w,
                h,
                &(0..(w * h) as usize).flat_map(|i| t.srgb8(i)).collect::<Vec<_>>(),
            ),
            nv_flip::DEFAULT_PIXELS_PER_DEGREE,
        );
        let map = whole.to_vec();
        let mean = map.iter().map(|&e| f64::from(e)).sum::<f64>() / map.len() as f64;
        assert!(mean > 0.01, "{mean}");
        assert!(
            (tiled.flip_mean - mean).abs() < 1e-9,
            "tiled {} vs whole {mean}",
            tiled.flip_mean
        );
        assert_eq!(
            tiled.heatmap_rgb8,
            whole.apply_color_lut(&nv_flip::magma_lut()).to_vec()
        );
        // A PNG kept as its levels measures what its linear decoding does.
        let levels: Vec<u8> = (0..(w * h) as usize).flat_map(|i| r.srgb8(i)).collect();
        let png = Srgb8Image::new(w, h, levels).unwrap();
        let decoded = image(w, h, |x, y| png.linear((y * w + x) as usize));
        let a = compare_with(&png, &t, None, false).unwrap();
        let b = compare_with(&decoded, &t, None, false).unwrap();
        assert_eq!(a, b);
    }

    #[test]
    fn mismatched_or_broken_inputs_are_errors() {
        let a = image(4, 4, |_, _| [0.5; 3]);
        let b = image(4, 3, |_, _| [0.5; 3]);
        assert_eq!(
            compare(&a, &b, None).unwrap_err(),
            CompareError::SizeMismatch(4, 4, 4, 3)
        );
        assert_eq!(
            compare(&a, &a, Some(&[false; 16])).unwrap_err(),
            CompareError::EmptyMask
        );
        assert!(matches!(
            compare(&a, &a, Some(&[true; 3])),
            Err(CompareError::MaskSize(..))
        ));
        let mut nan = a.clone();
        nan.pixels[5][1] = f32::NAN;
        assert_eq!(
            compare(&a, &nan, None).unwrap_err(),
            CompareError::NonFinite("test", 1, 1)
        );
        // sRGB round trip of the transfer functions this metric uses.
        for level in [0u8, 1, 10, 128, 254, 255] {
            let back = hair_render::fragment_list::srgb_level(hair_render::fragment_list::linear(level));
            assert!((back - f64::from(level)).abs() < 1e-9, "{level}: {back}");
        }
    }
}
