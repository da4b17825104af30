//! How the geometry stage scales with the render-hair count, for `nalu bench scale`: a synthetic
//! dense groom (the default guides and root triangles with `n` render hairs laid out over them)
//! timed on the GPU, its device memory per render vertex, and the log-log slope of cost against
//! `n`.
//!
//! Tessellation works on the guides only, so its cost should not depend on `n` at all (slope
//! about 0); interpolation is one invocation per render hair writing `points_per_hair` vertices,
//! so it should grow linearly (slope about 1 once the fixed dispatch cost is amortised).

use std::sync::Arc;

use vk_core::profiler::GpuProfiler;
use vk_core::Context;

use crate::gpu::{
    guide_position_buffer, record_geometry_in_graph, GeomBuffers, GeomPasses, INTERPOLATE_SCOPE,
    TESSELLATE_SCOPE,
};
use crate::gpu_layout::{HairInterpParams, RenderVertex};
use crate::scalp_triangulation::{layout_render_hairs, LayoutParams};
use crate::scene::SceneGeometry;
use crate::GeomError;
use vk_core::profiler::median;

/// The hair counts of the sweep: 1,024 doubling up to `max_hairs`.
pub fn hair_counts(max_hairs: usize) -> Vec<usize> {
    std::iter::successors(Some(1024usize), |n| n.checked_mul(2))
        .take_while(|&n| n <= max_hairs)
        .collect()
}

/// `scene` with `hair_count` render hairs laid out over its guides (same seed and offsets).
pub fn dense_groom(scene: &SceneGeometry, hair_count: usize) -> Result<SceneGeometry, GeomError> {
    let layout = layout_render_hairs(
        &scene.guides,
        &scene.triangulation,
        &LayoutParams {
            hair_count,
            ..scene.params.layout.clone()
        },
    )?;
    let mut dense = scene.clone();
    dense.params.layout.hair_count = hair_count;
    dense.layout = layout;
    Ok(dense)
}

/// One size of the sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct GeomScaleRow {
    /// Render hairs.
    pub hairs: usize,
    /// Render vertices (`hairs * points_per_hair`).
    pub vertices: usize,
    /// Median GPU time of tessellation, ms.
    pub tessellate_ms: f64,
    /// Median GPU time of interpolation, ms.
    pub interpolate_ms: f64,
    /// Median wall time of one submission of both passes (record, submit, wait), ms: the
    /// host's view of the same work, a check on the timestamps.
    pub wall_ms: f64,
    /// Device bytes of the stage's per-hair buffers (render vertices and hair parameters) per
    /// render vertex.
    pub bytes_per_vertex: f64,
}

/// Times the geometry stage of [`dense_groom`]`(scene, hairs)`: `iterations` submissions (after
/// one untimed warm-up), medians of the two profiler scopes.
pub fn geometry_scale_row(
    ctx: &Arc<Context>,
    scene: &SceneGeometry,
    hairs: usize,
    iterations: usize,
) -> Result<GeomScaleRow, GeomError> {
    if iterations == 0 {
        return Err(GeomError::InvalidParams {
            what: "geometry_scale_row: iterations must be at least 1".into(),
        });
    }
    let dense = dense_groom(scene, hairs)?;
    let passes = GeomPasses::new(ctx)?;
    let bufs = GeomBuffers::for_scene(ctx, &dense)?;
    let guides = guide_position_buffer(ctx, &dense.guides)?;
    let mut profiler = GpuProfiler::new(ctx, 1, 4)?;
    let mut graph = vk_core::graph::FrameGraph::new();
    let (mut tess, mut interp, mut wall) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..=iterations {
        let start = std::time::Instant::now();
        ctx.submit_and_wait(|cmd| {
            profiler.begin_frame(cmd, 0);
            record_geometry_in_graph(ctx, cmd, &mut graph, &passes, &guides, &bufs, Some(&mut profiler));
            Ok(())
        })?;
        if i == 0 {
            continue;
        }
        wall.push(start.elapsed().as_secs_f64() * 1e3);
        for t in profiler.resolve(0)? {
            match t.name.as_str() {
                TESSELLATE_SCOPE => tess.push(t.ms),
                INTERPOLATE_SCOPE => interp.push(t.ms),
                _ => {}
            }
        }
    }
    let c = *bufs.counts();
    let vertices = c.vertex_count() as usize;
    let per_hair_bytes = vertices * std::mem::size_of::<RenderVertex>()
        + dense.layout.hairs.len() * std::mem::size_of::<HairInterpParams>();
    Ok(GeomScaleRow {
        hairs,
        vertices,
        tessellate_ms: median(&tess).unwrap_or(0.0),
        interpolate_ms: median(&interp).unwrap_or(0.0),
        wall_ms: median(&wall).unwrap_or(0.0),
        bytes_per_vertex: per_hair_bytes as f64 / vertices as f64,
    })
}

/// A log-log slope above this is reported as worse than linear.
pub const WORSE_THAN_LINEAR: f64 = 1.1;

/// What a log-log slope of cost against count says, in words.
pub fn slope_verdict(slope: Option<f64>) -> &'static str {
    match slope {
        None => "-",
        Some(s) if s < 0.2 => "flat (independent of the count)",
        Some(s) if s < 0.9 => "sublinear (fixed costs still large)",
        Some(s) if s <= WORSE_THAN_LINEAR => "linear",
        Some(_) => "worse than linear",
    }
}

/// Least-squares slope of `ln y` against `ln x` over the points with `x, y > 0`; `None` with
/// fewer than two such points or no spread in x.
pub fn log_log_slope(points: &[(f64, f64)]) -> Option<f64> {
    let logs: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, y)| *x > 0.0 && *y > 0.0 && x.is_finite() && y.is_finite())
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    if logs.len() < 2 {
        return None;
    }
    let n = logs.len() as f64;
    let (mx, my) = (
        logs.iter().map(|p| p.0).sum::<f64>() / n,
        logs.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxx: f64 = logs.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = logs.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// Least-squares slope and intercept of `y` against `x` (e.g. bytes against render vertices:
/// the marginal bytes per vertex and the fixed cost); `None` without spread in x.
pub fn linear_fit(points: &[(f64, f64)]) -> Option<(f64, f64)> {
    if points.len() < 2 {
        return None;
    }
    let n = points.len() as f64;
    let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (sxx > 0.0).then(|| {
        let slope = sxy / sxx;
        (slope, my - slope * mx)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slopes_of_power_laws() {
        // y = 3 x^1.5 exactly: slope 1.5; y = 7 (constant): slope 0; y = 2 + 5 x: (5, 2).
        let pts: Vec<(f64, f64)> = [1.0, 2.0, 4.0, 8.0]
            .iter()
            .map(|&x: &f64| (x, 3.0 * x.powf(1.5)))
            .collect();
        assert!((log_log_slope(&pts).unwrap() - 1.5).abs() < 1e-12);
        let flat: Vec<(f64, f64)> = [1.0, 10.0, 100.0].iter().map(|&x| (x, 7.0)).collect();
        assert!(log_log_slope(&flat).unwrap().abs() < 1e-12);
        assert!(log_log_slope(&[(1.0, 1.0)]).is_none());
        assert!(log_log_slope(&[(2.0, 1.0), (2.0, 3.0)]).is_none());
        let (m, c) = linear_fit(&[(0.0, 2.0), (1.0, 7.0), (3.0, 17.0)]).unwrap();
        assert!((m - 5.0).abs() < 1e-12 && (c - 2.0).abs() < 1e-12);
    }

    #[test]
    fn counts_double_from_1k() {
        assert_eq!(hair_counts(8192), vec![1024, 2048, 4096, 8192]);
        assert_eq!(hair_counts(1000), Vec::<usize>::new());
        assert_eq!(hair_counts(131_072).len(), 8);
    }

    #[test]
    fn dense_groom_has_the_requested_hairs() {
        let scene = crate::scene::default_scene_geometry(
            &crate::scene::default_assets_dir(),
            &crate::scene::SceneParams::default(),
        )
        .unwrap();
        let d = dense_groom(&scene, 20_000).unwrap();
        assert_eq!(d.layout.hairs.len(), 20_000);
        assert_eq!(d.guides, scene.guides);
        assert!(d
            .layout
            .hairs
            .iter()
            .all(|h| (h.triangle as usize) < scene.triangulation.triangles.len()));
    }
}

/// One size of the groom-load sweep ([`groom_load_row`]).
#[derive(Clone, Debug, PartialEq)]
pub struct GroomLoadRow {
    /// Strands in the file.
    pub strands: usize,
    /// Points per strand.
    pub vertices_per_strand: usize,
    /// Wall seconds of [`crate::groom_scene::build_scene_geometry`] on the file and the
    /// project's head: parse, transform, checks, collider fit, root triangulation and the
    /// render-hair layout (all single-threaded: CPU seconds too).
    pub load_s: f64,
    /// Colliders fitted.
    pub colliders: usize,
    /// Render hairs laid out.
    pub render_hairs: usize,
}

/// A synthetic groom of `strands` x `vertices_per_strand` grown on the project's scalp (the
/// default groom's growth with that many guides), written as a `.tfx` under `dir` (generated,
/// never committed), then loaded back on the project's head and timed.
pub fn groom_load_row(
    strands: usize,
    vertices_per_strand: usize,
    dir: &std::path::Path,
) -> Result<GroomLoadRow, GeomError> {
    use crate::formats::tfx::TfxGroom;
    use crate::groom_scene::{build_scene_geometry, GroomSource, GuideSource};
    let assets = crate::scene::default_assets_dir();
    let scalp = crate::load_obj(&assets.join("scalp.obj"))?;
    let guides = crate::guides::grow_guides(
        &scalp,
        &crate::GroomParams {
            guide_count: strands,
            vertices_per_guide: vertices_per_strand,
            ..crate::GroomParams::default()
        },
    )?;
    let path = dir.join(format!("synthetic_{strands}x{vertices_per_strand}.tfx"));
    TfxGroom::from_guides(&guides).write(&path)?;
    let source = GroomSource {
        guides: GuideSource::Tfx(path.clone()),
        head_obj: Some(assets.join("head.obj")),
        ..Default::default()
    };
    let t = std::time::Instant::now();
    let geometry = build_scene_geometry(&source, &crate::scene::SceneParams::default());
    let load_s = t.elapsed().as_secs_f64();
    std::fs::remove_file(&path).ok();
    let geometry = geometry?;
    Ok(GroomLoadRow {
        strands,
        vertices_per_strand,
        load_s,
        colliders: geometry.colliders.len(),
        render_hairs: geometry.layout.hairs.len(),
    })
}
