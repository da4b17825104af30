//! `nalu bench geom`: GPU timestamps of tessellation and interpolation on the default groom
//! ([`hair_geom::bench::gpu_geometry_timings`]), the f64 CPU timings
//! ([`hair_geom::scene::bench_default_geometry`]), and the GPU output's error against the f64
//! chain on the same f32 guides.

use anyhow::Context as _;
use glam::{DVec3, Vec3};
use hair_geom::gpu::{guide_position_buffer, run_geometry, GeomBuffers, GeomPasses};
use hair_geom::gpu_layout::RenderVertex;
use hair_geom::interpolate::RenderVertex64;
use hair_geom::scene::{bench_default_geometry, default_assets_dir, default_scene_geometry, SceneParams};

use super::output::{BarChart, Cell, Plot, Scale, SweepReport, Table};
use super::BenchEnv;

/// Timed GPU runs (after one warm-up) in a full and a quick sweep.
const ITERATIONS: (usize, usize) = (50, 3);

/// Error of the GPU render vertices against the f64 chain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeomError64 {
    /// Vertices compared.
    pub vertices: usize,
    /// Vertices whose position, tangent and s are all finite.
    pub finite: usize,
    /// Largest position distance, metres.
    pub position_m: f64,
    /// Largest tangent angle, radians.
    pub tangent_rad: f64,
    /// Largest |s_gpu - s_f64|.
    pub param: f64,
}

/// Compares GPU vertices with the f64 reference, vertex by vertex (both hair-major).
pub fn vertex_errors(gpu: &[RenderVertex], reference: &[RenderVertex64]) -> GeomError64 {
    let widen = |v: [f32; 3]| Vec3::from_array(v).as_dvec3();
    let angle = |a: DVec3, b: DVec3| a.cross(b).length().atan2(a.dot(b));
    let mut e = GeomError64 {
        vertices: gpu.len().min(reference.len()),
        finite: 0,
        position_m: 0.0,
        tangent_rad: 0.0,
        param: 0.0,
    };
    for (g, r) in gpu.iter().zip(reference) {
        let finite = g
            .position
            .iter()
            .chain(&g.tangent)
            .chain([&g.s])
            .all(|x| x.is_finite());
        if !finite {
            // A non-finite vertex is an unbounded error: say so instead of skipping it.
            e.position_m = f64::INFINITY;
            continue;
        }
        e.finite += 1;
        e.position_m = e.position_m.max(widen(g.position).distance(r.position));
        e.tangent_rad = e.tangent_rad.max(angle(widen(g.tangent), r.tangent));
        e.param = e.param.max((f64::from(g.s) - r.s).abs());
    }
    e
}

/// Runs the sweep.
pub fn run(env: &BenchEnv) -> anyhow::Result<SweepReport> {
    let iterations = if env.quick { ITERATIONS.1 } else { ITERATIONS.0 };
    let pb = env.bar(4, "geom");
    pb.set_message("f64 CPU timings (bench_default_geometry)");
    let cpu = bench_default_geometry().context("timing the f64 geometry chain")?;
    pb.inc(1);
    pb.set_message("default scene");
    let scene = default_scene_geometry(&default_assets_dir(), &SceneParams::default())
        .context("building the default scene")?;
    pb.inc(1);
    pb.set_message(format!("GPU timings ({iterations} runs)"));
    let gpu = hair_geom::bench::gpu_geometry_timings(&env.ctx, &scene, iterations)
        .context("timing the GPU geometry passes")?;
    pb.inc(1);
    pb.set_message("GPU vs f64");
    let passes = GeomPasses::new(&env.ctx)?;
    let bufs = GeomBuffers::for_scene(&env.ctx, &scene)?;
    let guides = guide_position_buffer(&env.ctx, &scene.guides)?;
    run_geometry(&env.ctx, &passes, &guides, &bufs)?;
    let verts: Vec<RenderVertex> = bufs.vertices().download()?;
    let reference = scene.render_hairs_ref()?;
    let err = vertex_errors(&verts, &reference);
    pb.inc(1);
    pb.finish_and_clear();

    let mut timings = Table::new(
        format!("geometry timings (default groom, GPU over {iterations} runs)"),
        "geom_timings",
        &[("measurement", "measurement"), ("source", "source"), ("ms", "ms")],
    );
    let mut bars = Vec::new();
    for (source, rows) in [("gpu_geometry_timings", &gpu), ("bench_default_geometry", &cpu)] {
        for (name, ms) in rows {
            timings.push(vec![Cell::text(name), Cell::text(source), Cell::Fixed(*ms, 3)]);
            // Scene build is setup, not a per-frame stage: left out of the plot.
            if !name.starts_with("scene build") {
                let group = usize::from(!name.contains("gpu"));
                bars.push((name.clone(), *ms, group));
            }
        }
    }
    let mut accuracy = Table::new(
        "GPU (f32) vs f64 chain on the same guides",
        "geom_accuracy",
        &[
            ("vertices", "vertices"),
            ("finite", "finite"),
            ("max |dp| m", "max_position_error_m"),
            ("max tangent angle rad", "max_tangent_angle_rad"),
            ("max |ds|", "max_param_error"),
        ],
    );
    accuracy.push(vec![
        Cell::count(err.vertices),
        Cell::count(err.finite),
        Cell::Sci(err.position_m, 2),
        Cell::Sci(err.tangent_rad, 2),
        Cell::Sci(err.param, 2),
    ]);
    let plot = Plot::Bars(BarChart {
        title: "geometry stage: GPU (blue) vs f64 CPU (orange)".into(),
        file_stem: "geom_timings".into(),
        value_label: "ms".into(),
        scale: Scale::Linear,
        bars,
    });
    Ok(SweepReport {
        name: "geom".into(),
        tables: vec![timings, accuracy],
        plots: vec![plot],
        notes: vec![format!(
            "{} render hairs x {} points; GPU error bound of the geometry tests: 4e-6 m position",
            scene.layout.hairs.len(),
            scene.points_per_hair()
        )],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vertex_errors_by_hand() {
        let g = |p: [f32; 3], t: [f32; 3], s: f32| RenderVertex {
            position: p,
            s,
            tangent: t,
            hair_id: 0,
        };
        let r = |p: [f64; 3], t: [f64; 3], s: f64| RenderVertex64 {
            position: DVec3::from_array(p),
            s,
            tangent: DVec3::from_array(t),
            hair_id: 0,
        };
        let gpu = [
            g([1.0, 0.0, 0.0], [1.0, 0.0, 0.0], 0.5),
            g([0.0, 0.0, 0.0], [0.0, 1.0, 0.0], 1.0),
        ];
        let reference = [
            r([1.0, 0.5, 0.0], [1.0, 0.0, 0.0], 0.25),
            r([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], 1.0),
        ];
        let e = vertex_errors(&gpu, &reference);
        // 0.5 m apart, a right angle between the second pair's tangents, s off by 0.25.
        assert_eq!((e.vertices, e.finite), (2, 2));
        assert!((e.position_m - 0.5).abs() < 1e-12);
        assert!((e.tangent_rad - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!((e.param - 0.25).abs() < 1e-12);
        let nan = [g([f32::NAN, 0.0, 0.0], [1.0, 0.0, 0.0], 0.0)];
        let e = vertex_errors(&nan, &reference[..1]);
        assert_eq!(e.finite, 0);
        assert!(e.position_m.is_infinite());
    }
}
