//! The k-buffer path's compute rasterizer (`render.raster = "compute"`): the hair lines stepped
//! one pixel per pixel centre along their major axis by `shaders/render/hair_raster.comp`, each
//! fragment offered to its pixel's K nearest as the hardware path's fragment shader does, the
//! tail summed with two 64-bit fixed-point atomics into the pixel's record in [`KBuffer`]. A CPU device
//! rasterizes thin lines poorly (mostly empty fragment groups, one thread setting up every
//! primitive); the dispatch spreads the stepping over every core.
//!
//! [`raster_segments`] is the rasterization rule in f64 (the pass's CPU reference) and
//! [`resolve_raster_model`] the whole path's CPU model from the same inputs.

use crate::fragment_list::Composite;
use crate::hair_pass::FRAME_BINDING;
use crate::kbuffer::{composite_keys, pack_fragment, KBuffer, KRaster};
use crate::push_constants::{push_size, HairRasterPush};
use std::collections::HashMap;
use std::sync::Arc;
use vk_core::access::AccessType;
use vk_core::pipeline::{BindingDesc, Bound, ComputePipeline, DescriptorKind, Sampler};
use vk_core::{vk, Context};

/// Bindings of hair_raster.comp (see its header).
pub fn hair_raster_bindings() -> Vec<BindingDesc> {
    let storage = |binding, name| BindingDesc {
        binding,
        kind: DescriptorKind::StorageBuffer,
        name,
    };
    vec![
        FRAME_BINDING,
        storage(1, "kb"),
        BindingDesc {
            binding: 2,
            kind: DescriptorKind::CombinedImageSampler,
            name: "head_depth",
        },
        storage(3, "vertices"),
        storage(4, "shaded"),
        storage(5, "indices"),
    ]
}

/// What one rasterizer dispatch binds.
pub struct HairRasterDispatch {
    /// Frame uniforms (UBO: `view_proj`).
    pub frame_ubo: vk::Buffer,
    /// Render vertices ([`crate::hair_vertex::HairVertex`]).
    pub vertices: vk::Buffer,
    /// Shaded colours ([`crate::resolve::HairShadePass`]).
    pub shaded: vk::Buffer,
    /// u32 line-list indices (two per segment).
    pub index_buffer: vk::Buffer,
    /// Number of indices.
    pub index_count: u32,
    /// The head's depth (a view of a depth image with SAMPLED usage).
    pub head_depth: vk::ImageView,
    /// Share each fragment between the two pixels its line passes between
    /// ([`raster_segments`]'s `split`).
    pub split: bool,
}

/// The rasterizer (one pipeline per K, made on first use).
pub struct HairRasterPass {
    ctx: Arc<Context>,
    sampler: Sampler,
    /// By (K, split).
    pipelines: HashMap<(u32, bool), ComputePipeline>,
}

impl HairRasterPass {
    /// How it reads the render vertices, the shaded colours and the indices.
    pub const VERTICES_ACCESS: AccessType = AccessType::ComputeShaderReadOther;
    /// How it reads the head's depth.
    pub const DEPTH_ACCESS: AccessType = AccessType::ComputeShaderReadSampledImage;
    /// How it reads and writes the slots' records and bounds (atomics).
    pub const KBUFFER_ACCESS: AccessType = AccessType::ComputeShaderWrite;

    /// The pass.
    pub fn new(ctx: &Arc<Context>) -> vk_core::Result<Self> {
        Ok(Self {
            ctx: Arc::clone(ctx),
            sampler: Sampler::nearest_clamp(ctx, "hair raster depth sampler")?,
            pipelines: HashMap::new(),
        })
    }

    /// Records the dispatch into `kb` (cleared before; made for [`KRaster::Compute`]), 64
    /// segments a group; the caller's graph orders its accesses.
    pub fn record(
        &mut self,
        cmd: vk::CommandBuffer,
        d: &HairRasterDispatch,
        kb: &KBuffer,
    ) -> vk_core::Result<()> {
        let segments = d.index_count / 2;
        if kb.raster() != KRaster::Compute {
            return Err(vk_core::VkError::Usage(
                "the compute rasterizer needs a k-buffer made for it (KRaster::Compute)".into(),
            ));
        }
        if segments == 0 {
            return Ok(());
        }
        let (width, height, k) = kb.shape();
        let key = (k, d.split);
        if !self.pipelines.contains_key(&key) {
            let p = ComputePipeline::new(
                &self.ctx,
                "hair raster",
                crate::shaders::HAIR_RASTER_COMP,
                &hair_raster_bindings(),
                push_size::<HairRasterPush>(),
                &[(0, k), (1, u32::from(d.split))],
            )?;
            self.pipelines.insert(key, p);
        }
        let (slots, _) = kb.resources();
        let resources = [
            Bound::Buffer(d.frame_ubo),
            Bound::Buffer(slots.raw()),
            Bound::Sampled(d.head_depth, self.sampler.raw()),
            Bound::Buffer(d.vertices),
            Bound::Buffer(d.shaded),
            Bound::Buffer(d.index_buffer),
        ];
        let push = HairRasterPush {
            width,
            height,
            segment_count: segments,
        };
        self.pipelines[&key].dispatch_linear(
            cmd,
            &resources,
            bytemuck::bytes_of(&push),
            vk_core::group_count(segments, 64),
        );
        Ok(())
    }
}

/// One segment for [`raster_segments`]: its ends in window space (x, y in pixels, z window
/// depth) and their premultiplied colours.
pub type WindowSegment = ([f64; 3], [f64; 3], [f64; 4], [f64; 4]);

/// One fragment of [`raster_segments`]: pixel, window depth, premultiplied colour.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RasterFragment {
    /// Pixel column and row.
    pub pixel: (u32, u32),
    /// Window depth, 0 near .. 1 far.
    pub depth: f64,
    /// Premultiplied colour, interpolated linearly in the window.
    pub colour: [f64; 4],
}

/// The rasterizer's rule in f64: each segment `(a, b)` of window-space ends (x, y in pixels,
/// z window depth) with colours `(ca, cb)` gives one fragment per pixel centre `i + 0.5` of its
/// major axis with `min <= centre < max`, in the row (or column) the segment crosses there;
/// with `split`, that fragment is shared between the two rows whose centres `j + 0.5` lie on
/// either side of the crossing `m`, the colour (premultiplied) weighted `1 - f` and `f` for
/// `f = m - 0.5 - floor(m - 0.5)` (a zero weight gives no fragment). Fragments outside the
/// `width` x `height` target or outside depth 0..1 are dropped.
pub fn raster_segments(
    segments: &[WindowSegment],
    width: u32,
    height: u32,
    split: bool,
) -> Vec<RasterFragment> {
    let mut out = Vec::new();
    for &(a, b, ca, cb) in segments {
        let x_major = (b[0] - a[0]).abs() >= (b[1] - a[1]).abs();
        let (m, n) = if x_major { (0, 1) } else { (1, 0) };
        let (extent, minor_extent) = if x_major {
            (f64::from(width), f64::from(height))
        } else {
            (f64::from(height), f64::from(width))
        };
        if a[m] == b[m] {
            continue;
        }
        let (lo, hi) = (a[m].min(b[m]), a[m].max(b[m]));
        let first = ((lo - 0.5).ceil() as i64).max(0);
        let last = ((hi - 0.5).ceil() as i64).min(extent as i64);
        for i in first..last {
            let t = (i as f64 + 0.5 - a[m]) / (b[m] - a[m]);
            let minor = a[n] + (b[n] - a[n]) * t;
            let z = a[2] + (b[2] - a[2]) * t;
            if !(0.0..=1.0).contains(&z) {
                continue;
            }
            let colour: [f64; 4] = std::array::from_fn(|c| ca[c] + (cb[c] - ca[c]) * t);
            // The row the line crosses, weight 1; split: the two around it, 1 - f and f.
            let (below, f, rows) = if split {
                let below = (minor - 0.5).floor();
                (below, minor - 0.5 - below, 2)
            } else {
                (minor.floor(), 0.0, 1)
            };
            for s in 0..rows {
                let (row, weight) = (below + f64::from(s), if s == 0 { 1.0 - f } else { f });
                if weight <= 0.0 || !(0.0..minor_extent).contains(&row) {
                    continue;
                }
                let (major, minor) = (i as u32, row as u32);
                let pixel = if x_major { (major, minor) } else { (minor, major) };
                out.push(RasterFragment {
                    pixel,
                    depth: z,
                    colour: colour.map(|c| c * weight),
                });
            }
        }
    }
    out
}

/// What the compute-rasterized k-buffer path composites with `k` slots from `fragments` of a
/// `width` x `height` target, those behind `head_depth` (row-major) hidden: per pixel the `k`
/// smallest keys front to back, the rest as one layer (as [`crate::kbuffer::resolve_model`]).
pub fn resolve_raster_model(
    fragments: &[RasterFragment],
    head_depth: &[f32],
    width: u32,
    height: u32,
    k: usize,
) -> Vec<Composite> {
    let mut keys: Vec<Vec<u64>> = vec![Vec::new(); (width * height) as usize];
    for f in fragments {
        let at = (f.pixel.1 * width + f.pixel.0) as usize;
        if f.depth <= f64::from(head_depth[at]) {
            keys[at].push(pack_fragment(f.colour, f.depth));
        }
    }
    keys.into_iter().map(|keys| composite_keys(keys, k)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use vk_core::reflect::check_bindings;

    #[test]
    fn bindings_match_the_shader() {
        check_bindings(crate::shaders::HAIR_RASTER_COMP, &hair_raster_bindings()).unwrap();
    }

    #[test]
    fn a_line_gets_one_pixel_per_major_column_and_shared_ends_are_drawn_once() {
        let c = [0.1, 0.1, 0.1, 0.2];
        // x-major from (1.2, 2.5) to (6.2, 4.5), then on to (9.7, 4.5).
        let segs = [
            ([1.2, 2.5, 0.5], [6.2, 4.5, 0.5], c, c),
            ([6.2, 4.5, 0.5], [9.7, 4.5, 0.5], c, c),
        ];
        let f = raster_segments(&segs, 16, 8, false);
        let columns: Vec<u32> = f.iter().map(|f| f.pixel.0).collect();
        // Centres 1.5 ..= 5.5, then 6.5 ..= 9.5: every column once.
        assert_eq!(columns, (1..=9).collect::<Vec<u32>>());
        // Row at centre 1.5: y = 2.5 + 2 * 0.3 / 5 = 2.62 -> 2; at 5.5: 4.22 -> 4.
        assert_eq!(f[0].pixel, (1, 2));
        assert_eq!(f[4].pixel, (5, 4));
        // Clipped to the target; a y-major segment steps rows.
        let f = raster_segments(&[([-3.0, 0.5, 0.5], [2.0, 0.5, 0.5], c, c)], 16, 8, false);
        assert_eq!(f.len(), 2);
        let f = raster_segments(&[([3.5, 0.0, 0.5], [4.5, 6.0, 0.5], c, c)], 16, 8, false);
        assert_eq!(
            f.iter().map(|f| f.pixel.1).collect::<Vec<_>>(),
            (0..6).collect::<Vec<_>>()
        );
    }

    #[test]
    fn a_split_fragment_is_shared_by_distance_and_keeps_its_coverage() {
        let c = [0.1, 0.2, 0.3, 0.4];
        // x-major along y = 2.75: each column's fragment is shared by rows 2 (centre 2.5, weight
        // 0.75) and 3 (centre 3.5, weight 0.25).
        let f = raster_segments(&[([1.0, 2.75, 0.5], [5.0, 2.75, 0.5], c, c)], 16, 8, true);
        assert_eq!(f.len(), 8);
        for pair in f.chunks(2) {
            assert_eq!((pair[0].pixel.1, pair[1].pixel.1), (2, 3));
            assert!((pair[0].colour[3] - 0.3).abs() < 1e-12 && (pair[1].colour[3] - 0.1).abs() < 1e-12);
            let sum: f64 = pair.iter().map(|f| f.colour[0]).sum();
            assert!((sum - 0.1).abs() < 1e-12);
        }
        // On a row's centre the whole fragment stays there (the other share has weight 0).
        let f = raster_segments(&[([1.0, 2.5, 0.5], [5.0, 2.5, 0.5], c, c)], 16, 8, true);
        assert!(f.iter().all(|f| f.pixel.1 == 2 && f.colour == c), "{f:?}");
        // Off the target's edge only the inside share is kept.
        let f = raster_segments(&[([1.0, 0.25, 0.5], [5.0, 0.25, 0.5], c, c)], 16, 8, true);
        assert!(f
            .iter()
            .all(|f| f.pixel.1 == 0 && (f.colour[3] - 0.3).abs() < 1e-12));
    }
}
