//! The compute rasterizer's CPU model on a renderer's own last frame (for its test and for
//! `nalu bench main`): the render vertices, their shaded colours, the frame's matrix and the
//! head's depth read back, the vertices projected in f64, stepped by
//! `hair_render::kbuffer_raster::raster_segments` and composited by `resolve_raster_model`.

use super::Renderer;
use hair_render::fragment_list::Composite;
use hair_render::frame_uniforms::FrameUniforms;
use hair_render::hair_vertex::HairVertex;
use hair_render::kbuffer_raster::{raster_segments, resolve_raster_model};

impl Renderer {
    /// What the compute-rasterized k-buffer path composites from the last frame's inputs with
    /// `k` slots (`None`: every fragment sorted, the path's exact reference), and the number of
    /// fragments. The last frame must have run the compute rasterizer (its depth is then in
    /// the rasterizer's read access).
    pub(crate) fn compute_raster_model(&self, k: Option<usize>) -> anyhow::Result<(Vec<Composite>, usize)> {
        let frame: FrameUniforms = self.frame_ubo.read_pod()?[0];
        let vertices: Vec<HairVertex> = self.geom.vertices().download()?;
        let colours: Vec<[f32; 4]> = self.resolve.shaded.download()?;
        let last = hair_render::kbuffer_raster::HairRasterPass::DEPTH_ACCESS;
        let depth: Vec<f32> = bytemuck::pod_collect_to_vec(&self.depth.download_layer(0, last, 4)?);
        let per_hair = self.geometry.points_per_hair();
        let indices =
            hair_render::shadow::line_list_indices((vertices.len() / per_hair) as u32, per_hair as u32);
        let (w, h) = (self.width, self.height);
        let m = frame.view_proj.map(|c| c.map(f64::from));
        let window = |p: [f32; 3]| {
            let clip: [f64; 4] = std::array::from_fn(|row| {
                (0..3).map(|c| m[c][row] * f64::from(p[c])).sum::<f64>() + m[3][row]
            });
            [
                (clip[0] / clip[3] * 0.5 + 0.5) * f64::from(w),
                (clip[1] / clip[3] * 0.5 + 0.5) * f64::from(h),
                clip[2] / clip[3],
            ]
        };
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
        let fragments = raster_segments(&segments, w, h);
        let k = k.unwrap_or(usize::MAX);
        Ok((resolve_raster_model(&fragments, &depth, w, h, k), fragments.len()))
    }
}
