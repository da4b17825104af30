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

fn srgb8(image: &LinearImage) -> Vec<u8> {
    image
        .pixels
        .iter()
        .flat_map(|c| c.map(|v| srgb_level(f64::from(v)).round() as u8))
        .collect()
}

/// `test` against `reference` over `mask` (one flag per pixel; `None`: every pixel).
pub fn compare(
    reference: &LinearImage,
    test: &LinearImage,
    mask: Option<&[bool]>,
) -> Result<ImageComparison, CompareError> {
    let (w, h) = (reference.width, reference.height);
    if (test.width, test.height) != (w, h) {
        return Err(CompareError::SizeMismatch(w, h, test.width, test.height));
    }
    let n = (w * h) as usize;
    if let Some(m) = mask {
        if m.len() != n {
            let mh = (m.len() as u32).checked_div(w).unwrap_or(0);
            return Err(CompareError::MaskSize(w, mh, w, h));
        }
    }
    for (name, img) in [("reference", reference), ("test", test)] {
        if let Some(i) = img.pixels.iter().position(|c| !c.iter().all(|v| v.is_finite())) {
            return Err(CompareError::NonFinite(name, i as u32 % w, i as u32 / w));
        }
    }
    let selected: Vec<usize> = (0..n).filter(|&i| mask.is_none_or(|m| m[i])).collect();
    if selected.is_empty() {
        return Err(CompareError::EmptyMask);
    }
    let mut rel: Vec<f64> = selected
        .iter()
        .map(|&i| {
            let yr = luminance(reference.pixels[i]);
            (luminance(test.pixels[i]) - yr).abs() / yr.max(LUMINANCE_FLOOR)
        })
        .collect();
    rel.sort_by(f64::total_cmp);
    let count = selected.len() as f64;
    let luminance_rel_mean = rel.iter().sum::<f64>() / count;
    let luminance_rel_p99 = rel[((rel.len() as f64 * 0.99).ceil() as usize).clamp(1, rel.len()) - 1];
    let per_channel = |f: &dyn Fn(f32) -> f64| -> f64 {
        selected
            .iter()
            .map(|&i| {
                (0..3)
                    .map(|c| (f(test.pixels[i][c]) - f(reference.pixels[i][c])).abs())
                    .sum::<f64>()
            })
            .sum::<f64>()
            / (3.0 * count)
    };
    let rgb_linear_mean = per_channel(&|v| f64::from(v));
    let rgb_srgb_levels_mean = per_channel(&|v| srgb_level(f64::from(v)));
    let error = nv_flip::flip(
        nv_flip::FlipImageRgb8::with_data(w, h, &srgb8(reference)),
        nv_flip::FlipImageRgb8::with_data(w, h, &srgb8(test)),
        nv_flip::DEFAULT_PIXELS_PER_DEGREE,
    );
    let map = error.to_vec();
    let flip_mean = selected.iter().map(|&i| f64::from(map[i])).sum::<f64>() / count;
    let heatmap_rgb8 = error.apply_color_lut(&nv_flip::magma_lut()).to_vec();
    Ok(ImageComparison {
        pixels: selected.len(),
        luminance_rel_mean,
        luminance_rel_p99,
        rgb_linear_mean,
        rgb_srgb_levels_mean,
        flip_mean,
        heatmap_rgb8,
    })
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
