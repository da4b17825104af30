//! Strand level of detail: which render hairs a frame draws when they are thinner than a pixel,
//! and how much wider (in coverage) each drawn one is, so the groom covers what it covered.
//!
//! A render hair far thinner than a pixel is drawn as a one-pixel line of alpha `a0` (its
//! coverage, `hair_style` in the frame uniforms). `N` such hairs over a pixel leave about
//! `exp(-N a0)` of it uncovered, and so do `F` hairs of alpha `a0 N / F`: the groom can draw a
//! fraction `f = F / N` of its hairs with their coverage scaled by `1 / f` and keep its look, as
//! long as `a0 / f` stays at most one (a line is a pixel wide; wider strands would need ribbons,
//! which the raster does not draw). [`StrandLod::for_coverage`] picks `f` so each drawn hair
//! covers [`LodSettings::coverage`] of a pixel (Unreal's strand decimation with a thickness
//! scale works the same way).
//!
//! Which hairs: the render hairs are stored in level-of-detail order (`hair_geom::lod_order`): every
//! prefix spreads over the scalp in proportion to root area, so a frame draws the first `K`.
//! Popping: the kept count `F` is real, not whole; hairs below `F` draw at full weight, those in
//! the next `B` (the fade band, [`LodSettings::fade`] of `F`) fade linearly to nothing, so a slow
//! zoom adds hairs gradually instead of switching them on. [`StrandLod::weight`] is the CPU
//! mirror of `hair_lod_weight` in `shaders/render/hair_shading.glsl`.
//!
//! Shadows keep the groom's mass: the opacity maps and the density volume scale every drawn
//! hair's deposit by `N / K` ([`StrandLod::mass_scale`]; K whole, so one hair joining changes
//! every deposit by `1 / K`, far below a texel's noise).

/// The scene's level-of-detail switches (`render.lod`, `render.lod_coverage`,
/// `render.lod_fade`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LodSettings {
    /// Whether the frame fits the strand count to the pixels.
    pub enabled: bool,
    /// The coverage each drawn hair aims at, in (0, 1] of a pixel: lower keeps more hairs.
    pub coverage: f32,
    /// The fade band as a fraction of the kept count, in [0, 1].
    pub fade: f32,
    /// The fewest hairs a frame keeps (the groom's silhouette needs some).
    pub min_hairs: u32,
}

impl Default for LodSettings {
    fn default() -> Self {
        Self {
            enabled: true,
            coverage: 0.25,
            fade: 0.25,
            min_hairs: 64,
        }
    }
}

/// This frame's strand level of detail over `N` render hairs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StrandLod {
    /// Render hairs of the groom, `N`.
    pub hair_count: u32,
    /// Hairs kept at full weight, `F` (real; `N` at full detail).
    pub kept: f32,
    /// Width of the fade band after `F`, hairs (at least 1).
    pub band: f32,
    /// Hairs drawn: the first `K = min(N, ceil(F + B))`.
    pub drawn: u32,
    /// The sum of every drawn hair's weight.
    pub weight_sum: f64,
}

impl StrandLod {
    /// Every hair at full weight.
    pub fn full(hair_count: u32) -> Self {
        Self {
            hair_count,
            kept: hair_count as f32,
            band: 1.0,
            drawn: hair_count,
            weight_sum: f64::from(hair_count),
        }
    }

    /// The level for hairs whose full-detail coverage is `full_coverage` of a pixel (clamped
    /// as the shader clamps it, so at least the minimum coverage): the fraction `full_coverage /
    /// settings.coverage` of them, at least `min_hairs`, at most all. Full detail when
    /// `settings.enabled` is false or the coverage is not finite.
    pub fn for_coverage(hair_count: u32, full_coverage: f32, settings: &LodSettings) -> Self {
        let fraction = full_coverage / settings.coverage;
        if !settings.enabled || !fraction.is_finite() || fraction >= 1.0 || hair_count == 0 {
            return Self::full(hair_count);
        }
        let n = hair_count as f32;
        let kept = (fraction.max(0.0) * n).max(settings.min_hairs as f32).min(n);
        Self::with_kept(hair_count, kept, settings.fade)
    }

    /// `kept` hairs at full weight, a band of `fade * kept` after them.
    pub fn with_kept(hair_count: u32, kept: f32, fade: f32) -> Self {
        let n = hair_count as f32;
        let kept = kept.clamp(0.0, n);
        let band = (fade.clamp(0.0, 1.0) * kept).max(1.0);
        let drawn = ((kept + band).ceil() as u32).min(hair_count);
        let mut lod = Self {
            hair_count,
            kept,
            band,
            drawn,
            weight_sum: 0.0,
        };
        let full = (kept.floor() as u32).min(drawn);
        lod.weight_sum = f64::from(full) + (full..drawn).map(|h| f64::from(lod.weight(h))).sum::<f64>();
        lod
    }

    /// Whether every hair is drawn at full weight.
    pub fn is_full(&self) -> bool {
        self.drawn == self.hair_count && self.kept >= self.hair_count as f32
    }

    /// Hair `h`'s weight: 1 below `F`, falling linearly to 0 over the band.
    pub fn weight(&self, h: u32) -> f32 {
        ((self.kept - h as f32) / self.band + 1.0).clamp(0.0, 1.0)
    }

    /// The coverage scale of every drawn hair, `N / sum of weights` (1 at full detail).
    pub fn coverage_scale(&self) -> f32 {
        if self.weight_sum > 0.0 {
            (f64::from(self.hair_count) / self.weight_sum) as f32
        } else {
            1.0
        }
    }

    /// The shadow deposit scale of every drawn hair, `N / K`.
    pub fn mass_scale(&self) -> f32 {
        self.hair_count as f32 / self.drawn.max(1) as f32
    }

    /// The frame uniforms' `lod` vector: `(F, 1 / B, coverage scale, 0)`.
    pub fn uniform(&self) -> [f32; 4] {
        [self.kept, 1.0 / self.band, self.coverage_scale(), 0.0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_fade_over_the_band_and_the_scales_keep_the_groom() {
        let full = StrandLod::full(1000);
        assert!(full.is_full());
        assert_eq!((full.weight(0), full.weight(999)), (1.0, 1.0));
        assert_eq!((full.coverage_scale(), full.mass_scale()), (1.0, 1.0));
        // A quarter kept, a band of 50: hairs 0..250 full, 250..300 fading, the rest not drawn.
        let s = LodSettings {
            coverage: 0.4,
            fade: 0.2,
            min_hairs: 10,
            enabled: true,
        };
        let lod = StrandLod::for_coverage(1000, 0.1, &s);
        assert_eq!((lod.kept, lod.band, lod.drawn), (250.0, 50.0, 300));
        assert_eq!((lod.weight(249), lod.weight(250)), (1.0, 1.0));
        assert!((lod.weight(275) - 0.5).abs() < 1e-6);
        assert_eq!(lod.weight(300), 0.0);
        // The band's weights are the ramp's samples 1 - k / 50, k = 0..50: 25.5 after the 250.
        assert!((lod.weight_sum - 275.5).abs() < 1e-3, "{}", lod.weight_sum);
        let total: f64 = (0..lod.drawn)
            .map(|h| f64::from(lod.weight(h) * lod.coverage_scale()))
            .sum();
        assert!((total - 1000.0).abs() < 1e-2, "coverage kept: {total}");
        assert!((lod.mass_scale() * lod.drawn as f32 - 1000.0).abs() < 1e-3);
        // Thick enough, switched off, or a NaN: full detail; never fewer than min_hairs.
        assert!(StrandLod::for_coverage(1000, 0.4, &s).is_full());
        assert!(StrandLod::for_coverage(1000, 0.1, &LodSettings { enabled: false, ..s }).is_full());
        assert!(StrandLod::for_coverage(1000, f32::NAN, &s).is_full());
        assert_eq!(StrandLod::for_coverage(1000, 1e-6, &s).kept, 10.0);
    }

    #[test]
    fn the_level_moves_continuously_with_the_coverage() {
        // A slow zoom (the full-detail coverage a0 up by 0.001 a frame): no hair's drawn alpha,
        // min(1, a0 x scale) x weight as the shader draws it, jumps between frames.
        let s = LodSettings::default();
        let mut last: Option<StrandLod> = None;
        let mut worst_jump = 0.0f32;
        for k in 0..400 {
            let a0 = 0.05 + 0.4 * k as f32 / 400.0;
            let lod = StrandLod::for_coverage(4095, a0, &s);
            if let Some(prev) = last {
                for h in 0..4095 {
                    let alpha = |l: &StrandLod, a: f32| {
                        if h < l.drawn {
                            (a * l.coverage_scale()).min(1.0) * l.weight(h)
                        } else {
                            0.0
                        }
                    };
                    worst_jump = worst_jump.max((alpha(&lod, a0) - alpha(&prev, a0 - 0.001)).abs());
                }
            }
            last = Some(lod);
        }
        println!("largest per-hair alpha change in a step of 0.1 % of a pixel: {worst_jump:.4}");
        assert!(worst_jump < 0.05, "{worst_jump}");
    }
}
