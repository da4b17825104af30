//! `nalu bench aa`: strand anti-aliasing (`hair_engine::bench::strand_aa_bench`, which says what
//! is measured): the default scene held still under a 0.25 deg/frame orbit, each path against a
//! supersampled reference (640x480, 8 frames, 8 x 8 samples; `--quick`: 320x240, 3 frames, 4 x 4),
//! with the frame-to-frame shimmer beside the reference's.

use super::output::{Cell, SweepReport, Table};
use super::BenchEnv;
use hair_engine::scene::Scene;

/// Runs the sweep.
pub fn run(env: &BenchEnv) -> anyhow::Result<SweepReport> {
    let (aa_size, aa_frames, samples) = if env.quick {
        ((320, 240), 3, 4)
    } else {
        ((640, 480), 8, 8)
    };
    let aa = hair_engine::bench::strand_aa_bench(
        &env.ctx,
        &Scene::default(),
        aa_size.0,
        aa_size.1,
        aa_frames,
        samples,
    )?;
    let title = format!(
        "Strand anti-aliasing, default scene still, {}x{}, {aa_frames} frames orbiting {} deg/frame, against {} samples per pixel",
        aa_size.0,
        aa_size.1,
        hair_engine::bench::SLOW_ORBIT_DEG_PER_FRAME,
        aa.samples_per_pixel
    );
    let aa_columns = [
        ("path", "path"),
        ("error mean /255", "error_mean"),
        ("error p99 /255", "error_p99"),
        ("shimmer /255", "shimmer"),
        ("/ reference's", "shimmer_over_reference"),
        ("main-path GPU ms", "main_ms"),
    ];
    let mut t = Table::new(
        title,
        format!("main_strand_aa_{}x{}", aa_size.0, aa_size.1),
        &aa_columns,
    );
    for r in &aa.rows {
        t.push(vec![
            Cell::text(&r.path),
            Cell::Fixed(r.error_mean, 3),
            Cell::Fixed(r.error_p99, 2),
            Cell::Fixed(r.shimmer, 3),
            Cell::Fixed(r.shimmer / aa.reference_shimmer, 2),
            Cell::Fixed(r.main_ms, 2),
        ]);
    }
    let tables = vec![t];
    let notes = vec![
        format!("device: {}", env.ctx.info().name),
        format!(
        "strand AA: the reference is {} samples per pixel of opaque ribbons of the strands' true width (no minimum \
         coverage), the nearest per sample, averaged in linear light; its own frame-to-frame change is {:.3} levels \
         ({} hair pixels); shimmer = mean largest channel change between consecutive frames over hair pixels",
        aa.samples_per_pixel, aa.reference_shimmer, aa.hair_pixels
    ),
    ];
    Ok(SweepReport {
        name: "aa".into(),
        tables,
        plots: Vec::new(),
        notes,
    })
}
