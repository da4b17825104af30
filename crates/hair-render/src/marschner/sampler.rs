//! CPU model of a Vulkan linear sampler (`VK_FILTER_LINEAR`, `VK_SAMPLER_MIPMAP_MODE_NEAREST` on a
//! single level, `VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE`, normalised coordinates) on an RGBA float
//! texture, so the CPU can predict exactly what the fragment shader reads.
//!
//! Vulkan spec, "Texel Coordinate Systems" and "Linear Filtering": for width w, u' = u·w − 0.5,
//! i0 = ⌊u'⌋, i1 = i0 + 1, α = frac(u'), each index clamped to [0, w − 1]; texel i's centre is
//! at u = (i + 0.5)/w. Hardware quantises α to `subTexelPrecisionBits` (at least 4, typically 8);
//! [`sample_linear_clamp_quantised`] models that, [`sample_linear_clamp`] uses exact weights.

/// A row-major RGBA f32 texture: texel (x, y) is `texels[y * width + x]`; x runs along u.
#[derive(Debug, Clone, Copy)]
pub struct TextureView<'a> {
    /// Texel data, `width * height` entries.
    pub texels: &'a [[f32; 4]],
    /// Texels along u.
    pub width: usize,
    /// Texels along v.
    pub height: usize,
}

fn axis(coord: f32, size: usize, subtexel_bits: Option<u32>) -> (usize, usize, f32) {
    let x = coord * size as f32 - 0.5;
    let x0 = x.floor();
    let mut frac = x - x0;
    if let Some(bits) = subtexel_bits {
        let scale = (1u32 << bits.min(16)) as f32;
        frac = (frac * scale).round() / scale;
    }
    let last = size as i64 - 1;
    let clamp = |i: i64| i.clamp(0, last) as usize;
    // NaN coordinates clamp to texel 0, as `as i64` maps NaN to 0.
    let i0 = x0 as i64;
    (
        clamp(i0),
        clamp(i0.saturating_add(1)),
        if frac.is_finite() { frac } else { 0.0 },
    )
}

fn sample(tex: TextureView<'_>, u: f32, v: f32, bits: Option<u32>) -> [f32; 4] {
    if tex.width == 0 || tex.height == 0 || tex.texels.len() < tex.width * tex.height {
        return [0.0; 4];
    }
    let (x0, x1, a) = axis(u, tex.width, bits);
    let (y0, y1, b) = axis(v, tex.height, bits);
    let t = |x: usize, y: usize| tex.texels[y * tex.width + x];
    let (t00, t10, t01, t11) = (t(x0, y0), t(x1, y0), t(x0, y1), t(x1, y1));
    [0, 1, 2, 3].map(|c| {
        let top = (1.0 - a) * t00[c] + a * t10[c];
        let bottom = (1.0 - a) * t01[c] + a * t11[c];
        (1.0 - b) * top + b * bottom
    })
}

/// Bilinear sample with clamp-to-edge and exact f32 weights. An empty or short texture reads 0.
pub fn sample_linear_clamp(tex: TextureView<'_>, u: f32, v: f32) -> [f32; 4] {
    sample(tex, u, v, None)
}

/// As [`sample_linear_clamp`], with the filter weights rounded to `subtexel_bits` fractional bits
/// as the device does (`VkPhysicalDeviceLimits::subTexelPrecisionBits`).
pub fn sample_linear_clamp_quantised(tex: TextureView<'_>, u: f32, v: f32, subtexel_bits: u32) -> [f32; 4] {
    sample(tex, u, v, Some(subtexel_bits))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(w: usize, h: usize) -> Vec<[f32; 4]> {
        (0..w * h)
            .map(|k| [(k % w) as f32, (k / w) as f32, 1.0, 0.0])
            .collect()
    }

    #[test]
    fn texel_centres_return_the_texel_and_edges_clamp() {
        let data = ramp(4, 3);
        let tex = TextureView {
            texels: &data,
            width: 4,
            height: 3,
        };
        for y in 0..3 {
            for x in 0..4 {
                let s = sample_linear_clamp(tex, (x as f32 + 0.5) / 4.0, (y as f32 + 0.5) / 3.0);
                assert_eq!(s, [x as f32, y as f32, 1.0, 0.0]);
            }
        }
        // Outside the first and last centres the value is held (clamp-to-edge), not wrapped.
        assert_eq!(sample_linear_clamp(tex, 0.0, 0.0)[0], 0.0);
        assert_eq!(sample_linear_clamp(tex, 1.0, 1.0), [3.0, 2.0, 1.0, 0.0]);
        assert_eq!(sample_linear_clamp(tex, -5.0, 7.0)[..2], [0.0, 2.0]);
        // Half way between centres 1 and 2 (u = 2/4) reads their mean.
        assert_eq!(sample_linear_clamp(tex, 0.5, 0.5 / 3.0)[0], 1.5);
        // A quarter texel past centre 0: weight 0.25.
        let s = sample_linear_clamp(tex, (0.5 + 0.25) / 4.0, 0.5 / 3.0)[0];
        assert!((s - 0.25).abs() < 1e-6);
    }

    #[test]
    fn quantised_weights_round_to_the_subtexel_grid() {
        let data = ramp(2, 1);
        let tex = TextureView {
            texels: &data,
            width: 2,
            height: 1,
        };
        // u' = 0.3 texels past centre 0: 4 bits give round(0.3 * 16)/16 = 5/16.
        let u = (0.5 + 0.3) / 2.0;
        let s = sample_linear_clamp_quantised(tex, u, 0.5, 4)[0];
        assert!((s - 5.0 / 16.0).abs() < 1e-6, "{s}");
        assert!((sample_linear_clamp(tex, u, 0.5)[0] - 0.3).abs() < 1e-6);
    }

    #[test]
    fn bad_inputs_do_not_panic() {
        let data = ramp(2, 2);
        let tex = TextureView {
            texels: &data,
            width: 2,
            height: 2,
        };
        let s = sample_linear_clamp(tex, f32::NAN, f32::INFINITY);
        assert!(s.iter().all(|v| v.is_finite()));
        let short = TextureView {
            texels: &data[..1],
            width: 2,
            height: 2,
        };
        assert_eq!(sample_linear_clamp(short, 0.5, 0.5), [0.0; 4]);
    }
}
