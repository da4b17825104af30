//! The compute rasterizer's CPU model on a renderer's own last frame (for its test and for
//! `nalu bench main`): the render vertices, their shaded colours, the frame's matrix and the
//! head's depth read back, the vertices projected in f64, stepped by
//! `hair_render::kbuffer_raster::raster_segments` and composited by `resolve_raster_model`.

use super::Renderer;
use hair_render::fragment_list::Composite;
use hair_render::frame_uniforms::FrameUniforms;
use hair_render::hair_vertex::HairVertex;
use hair_render::kbuffer_raster::{raster_segments, resolve_raster_model};

/// World point `p` in window space of a `width` x `height` target (x, y in pixels, z window
/// depth) through the column-major world-to-clip matrix `m` (as hair_raster.comp), and its clip w.
fn to_window(m: &[[f64; 4]; 4], p: [f64; 3], width: f64, height: f64) -> ([f64; 3], f64) {
    let clip: [f64; 4] = std::array::from_fn(|row| (0..3).map(|c| m[c][row] * p[c]).sum::<f64>() + m[3][row]);
    (
        [
            (clip[0] / clip[3] * 0.5 + 0.5) * width,
            (clip[1] / clip[3] * 0.5 + 0.5) * height,
            clip[2] / clip[3],
        ],
        clip[3],
    )
}

/// The last frame's inputs of the compute rasterizer, read back.
struct RasterInputs {
    frame: FrameUniforms,
    vertices: Vec<HairVertex>,
    colours: Vec<[f32; 4]>,
    /// The head's depth, row-major.
    depth: Vec<f32>,
    per_hair: usize,
}

impl Renderer {
    /// Reads back [`RasterInputs`]; the last frame must have run the compute rasterizer (its
    /// depth is then in the rasterizer's read access).
    fn raster_inputs(&self) -> anyhow::Result<RasterInputs> {
        let last = hair_render::kbuffer_raster::HairRasterPass::DEPTH_ACCESS;
        let drawn = self.geom.drawn_vertex_count() as usize;
        Ok(RasterInputs {
            frame: self.main.frame_ubo.read_pod()?[0],
            // The hairs the frame drew, at its level of detail.
            vertices: self.geom.buffers.vertices().download()?[..drawn].to_vec(),
            colours: self.main.resolve.shaded.download()?[..drawn].to_vec(),
            depth: bytemuck::pod_collect_to_vec(&self.targets.depth.download_layer(0, last, 4)?),
            per_hair: self.geom.drawn_points() as usize,
        })
    }

    /// What the compute-rasterized k-buffer path composites from the last frame's inputs with
    /// `k` slots (`None`: every fragment sorted, the path's exact reference), and the number of
    /// fragments. The last frame must have run the compute rasterizer (its depth is then in
    /// the rasterizer's read access).
    pub(crate) fn compute_raster_model(&self, k: Option<usize>) -> anyhow::Result<(Vec<Composite>, usize)> {
        let RasterInputs {
            frame,
            vertices,
            colours,
            depth,
            per_hair,
        } = self.raster_inputs()?;
        let indices =
            hair_render::shadow::line_list_indices((vertices.len() / per_hair) as u32, per_hair as u32);
        let (w, h) = (self.targets.width, self.targets.height);
        let m = frame.view_proj.map(|c| c.map(f64::from));
        let window = |p: [f32; 3]| to_window(&m, p.map(f64::from), f64::from(w), f64::from(h)).0;
        let segments: Vec<_> = indices
            .chunks_exact(2)
            .map(|s| {
                let (a, b) = (s[0] as usize, s[1] as usize);
                let colour = |i: usize| colours[i].map(f64::from);
                (
                    window(vertices[a].position),
                    window(vertices[b].position),
                    colour(a),
                    colour(b),
                )
            })
            .collect();
        let split = self.raster() == crate::scene::RasterKey::ComputeAa;
        let fragments = raster_segments(&segments, w, h, split);
        let k = k.unwrap_or(usize::MAX);
        Ok((resolve_raster_model(&fragments, &depth, w, h, k), fragments.len()))
    }
}

/// A supersampled reference of the hair ([`Renderer::supersampled_reference`]).
pub(crate) struct SupersampledReference {
    /// Per pixel, the average of its samples in linear light, as unrounded sRGB levels.
    pub image: Vec<[f64; 3]>,
    /// Pixels with at least one sample on a strand.
    pub hair: Vec<bool>,
}

impl Renderer {
    /// The last frame's hair as `ss` x `ss` samples per pixel of opaque ribbons of the strands'
    /// true width (`material.strand_width_m`, no minimum coverage), each sample the nearest
    /// ribbon in front of the head or `under` (the frame without hair, RGBA8 sRGB) where none
    /// is, averaged per pixel in linear light. The ground truth a one-pixel line with coverage
    /// alpha approximates. Inputs as [`Self::compute_raster_model`]'s.
    pub(crate) fn supersampled_reference(
        &self,
        ss: u32,
        under: &[u8],
    ) -> anyhow::Result<SupersampledReference> {
        use hair_render::fragment_list::{linear, srgb_level};
        let RasterInputs {
            frame,
            vertices,
            colours,
            depth,
            per_hair,
        } = self.raster_inputs()?;
        let (w, h) = (self.targets.width as usize, self.targets.height as usize);
        let (sw, sh) = (w * ss as usize, h * ss as usize);
        let m = frame.view_proj.map(|c| c.map(f64::from));
        let eye = [0, 1, 2].map(|c| f64::from(frame.camera_pos[c]));
        let [width_m, pixel_at_1m] = [0, 1].map(|c| f64::from(frame.hair_style[c]));
        let s = f64::from(ss);
        // Window position in samples, depth, and the ribbon's half width in samples.
        let project = |v: &HairVertex| {
            let p = v.position.map(f64::from);
            let (window, clip_w) = to_window(&m, p, sw as f64, sh as f64);
            let dist = (0..3).map(|c| (p[c] - eye[c]).powi(2)).sum::<f64>().sqrt();
            let width_px = width_m / (pixel_at_1m * dist).max(1e-12);
            (window, 0.5 * width_px * s, clip_w > 1e-6)
        };
        let unpremultiplied = |c: [f32; 4]| -> [f64; 3] {
            let a = f64::from(c[3]).max(1e-12);
            [0, 1, 2].map(|i| (f64::from(c[i]) / a).clamp(0.0, 1.0))
        };
        let mut nearest = vec![f64::INFINITY; sw * sh];
        let mut colour = vec![[0.0f64; 3]; sw * sh];
        for hair in vertices
            .chunks_exact(per_hair)
            .zip(colours.chunks_exact(per_hair))
        {
            let (hv, hc) = hair;
            for i in 0..per_hair - 1 {
                let (a, ra, va) = project(&hv[i]);
                let (b, rb, vb) = project(&hv[i + 1]);
                if !(va && vb) {
                    continue;
                }
                let (ca, cb) = (unpremultiplied(hc[i]), unpremultiplied(hc[i + 1]));
                let r = ra.max(rb);
                let x0 = (a[0].min(b[0]) - r).floor().max(0.0) as usize;
                let x1 = ((a[0].max(b[0]) + r).ceil().max(0.0) as usize).min(sw);
                let y0 = (a[1].min(b[1]) - r).floor().max(0.0) as usize;
                let y1 = ((a[1].max(b[1]) + r).ceil().max(0.0) as usize).min(sh);
                let d = [b[0] - a[0], b[1] - a[1]];
                let len2 = (d[0] * d[0] + d[1] * d[1]).max(1e-18);
                for y in y0..y1 {
                    for x in x0..x1 {
                        let p = [x as f64 + 0.5 - a[0], y as f64 + 0.5 - a[1]];
                        let t = ((p[0] * d[0] + p[1] * d[1]) / len2).clamp(0.0, 1.0);
                        let off = [p[0] - t * d[0], p[1] - t * d[1]];
                        let half = ra + (rb - ra) * t;
                        if off[0] * off[0] + off[1] * off[1] > half * half {
                            continue;
                        }
                        let z = a[2] + (b[2] - a[2]) * t;
                        let at = y * sw + x;
                        let base = (y / ss as usize) * w + x / ss as usize;
                        if !(0.0..=1.0).contains(&z) || z > f64::from(depth[base]) || z >= nearest[at] {
                            continue;
                        }
                        nearest[at] = z;
                        colour[at] = std::array::from_fn(|c| ca[c] + (cb[c] - ca[c]) * t);
                    }
                }
            }
        }
        let n = f64::from(ss * ss);
        let mut image = vec![[0.0f64; 3]; w * h];
        let mut hair = vec![false; w * h];
        for y in 0..h {
            for x in 0..w {
                let at = y * w + x;
                let bg = [0, 1, 2].map(|c| linear(under[at * 4 + c]));
                let mut sum = [0.0f64; 3];
                for sy in 0..ss as usize {
                    for sx in 0..ss as usize {
                        let sample = (y * ss as usize + sy) * sw + x * ss as usize + sx;
                        let c = if nearest[sample].is_finite() {
                            hair[at] = true;
                            colour[sample]
                        } else {
                            bg
                        };
                        for ch in 0..3 {
                            sum[ch] += c[ch];
                        }
                    }
                }
                image[at] = sum.map(|v| srgb_level(v / n));
            }
        }
        Ok(SupersampledReference { image, hair })
    }
}
