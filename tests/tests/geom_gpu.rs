//! The geometry stage on a real Vulkan device (lavapipe in CI) with validation on: GPU
//! tessellation and interpolation against the f64 references of hair-geom.
//!
//! Tolerances come from f32 rounding (unit roundoff u = 2^-24 = 6.0e-8) on the values involved:
//! - positions: every output is a short sum (Bezier: 4 Bernstein terms of control points built
//!   with 2 more operations; interpolation: 3 weighted samples plus an offset of a few mm) of
//!   quantities at most [`MAX_COORD_M`] = 0.5 m, about 30 roundings of at most u x 0.5 m =
//!   3e-8 m each in the worst case: 9e-7 m. [`POSITION_TOL_M`] = 2e-6 m leaves a 2x margin.
//! - tangents: the direction of a vector whose components carry the position errors above, so
//!   the angle error is at most about (30 u x 0.5 m) / |d| for a derivative of length |d|;
//!   [`tangent_tol_rad`] evaluates that bound (doubled) per sample from the f64 derivative.
//! - the curve parameter u and the hair parameter s: one division each, <= 2 u relative.

use std::sync::OnceLock;

use glam::{DVec3, Vec2, Vec3};
use hair_geom::gpu::{
    guide_position_buffer, run_geometry, GeomBuffers, GeomPasses, InterpolatePass, TessellatePass,
};
use hair_geom::gpu_layout::{RenderVertex, SmoothVertex};
use hair_geom::interpolate::{interpolate_ref, RenderVertex64};
use hair_geom::scalp_triangulation::RenderHair;
use hair_geom::scene::{default_assets_dir, default_scene_geometry, SceneGeometry, SceneParams};
use hair_geom::tessellate::{eval_guide_curve, guides_f64, tessellate_ref, SmoothVertex64};
use hair_geom::{GuideHairs, RenderHairLayout};
use nalu_tests::gpu;
use vk_core::access::{cmd_buffer_barrier, AccessType};
use vk_core::Context;

/// Largest coordinate magnitude the tolerances assume, metres (checked on every input).
const MAX_COORD_M: f64 = 0.5;
/// Position tolerance, metres (see the module docs).
const POSITION_TOL_M: f64 = 2e-6;
/// Tolerance on u (in [0, n - 1]) and on s (in [0, 1]): a few roundings of values <= 6.
const PARAM_TOL: f64 = 6.0 * 4.0 * f32::EPSILON as f64;

/// The per-sample tangent tolerance for a curve derivative of length `deriv_len` (metres per
/// unit parameter): twice the bound of the module docs, plus 1e-6 rad for the normalisation.
fn tangent_tol_rad(deriv_len: f64) -> f64 {
    2.0 * 30.0 * (f32::EPSILON as f64 / 2.0) * MAX_COORD_M / deriv_len + 1e-6
}

fn angle_rad(a: DVec3, b: DVec3) -> f64 {
    a.cross(b).length().atan2(a.dot(b))
}

fn widen(v: [f32; 3]) -> DVec3 {
    Vec3::from_array(v).as_dvec3()
}

/// The default scene, built once per test binary.
fn default_scene() -> &'static SceneGeometry {
    static SCENE: OnceLock<SceneGeometry> = OnceLock::new();
    SCENE.get_or_init(|| {
        let t = std::time::Instant::now();
        let s = default_scene_geometry(&default_assets_dir(), &SceneParams::default()).unwrap();
        println!("default scene built in {:.0} ms", t.elapsed().as_secs_f64() * 1e3);
        s
    })
}

/// `count` curved guides of `n` vertices, 5 cm segments, roots on a 10 cm sphere: smooth,
/// distinct, within [`MAX_COORD_M`], with no degenerate segment (closed-form positions).
fn synthetic_guides(count: usize, n: usize) -> GuideHairs {
    let mut positions = Vec::with_capacity(count * n);
    let mut root_normals = Vec::with_capacity(count);
    for g in 0..count {
        let (theta, phi) = (0.3 + 1.1 * g as f32 / count as f32, 2.39996 * g as f32);
        let normal = Vec3::new(theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin());
        let mut p = normal * 0.1;
        let mut dir = normal;
        for k in 0..n {
            positions.push(p);
            // Bend down and twist a little per vertex so tangents vary along the guide.
            let bend = 0.25 + 0.05 * (g % 5) as f32;
            dir =
                (dir + Vec3::new(0.05 * (k as f32 + phi).sin(), -bend, 0.05 * (k as f32).cos())).normalize();
            p += dir * 0.05;
        }
        root_normals.push(normal);
    }
    GuideHairs {
        vertices_per_guide: n,
        positions,
        root_normals,
    }
}

/// `hairs` render hairs over neighbouring guide triples with weights summing to 1 and tip
/// offsets of up to 3 mm (closed-form, no randomness).
fn synthetic_layout(hairs: usize, guide_count: usize) -> RenderHairLayout {
    let hairs = (0..hairs)
        .map(|h| {
            let g0 = (h * 7) % guide_count;
            let (a, b) = (
                0.1 + 0.8 * ((h * 37) % 100) as f32 / 100.0,
                0.1 + 0.8 * ((h * 61) % 100) as f32 / 100.0,
            );
            let (w1, w2) = if a + b > 1.0 { (1.0 - a, 1.0 - b) } else { (a, b) };
            RenderHair {
                triangle: h as u32,
                guides: [g0, (g0 + 1) % guide_count, (g0 + 2) % guide_count].map(|g| g as u32),
                weights: [1.0 - w1 - w2, w1, w2],
                offset_tip_m: Vec2::new(0.003 * (h as f32 * 0.7).cos(), 0.003 * (h as f32 * 1.3).sin()),
            }
        })
        .collect();
    RenderHairLayout { hairs }
}

fn check_inputs_in_range(guides: &GuideHairs) {
    let max = guides
        .positions
        .iter()
        .map(|p| p.abs().max_element())
        .fold(0.0f32, f32::max);
    assert!(
        f64::from(max) <= MAX_COORD_M,
        "coordinates up to {max} m exceed the tolerance model"
    );
}

fn nan_smooth(count: u32) -> Vec<SmoothVertex> {
    vec![
        SmoothVertex {
            position_u: [f32::NAN; 4],
            tangent: [f32::NAN; 4],
        };
        count as usize
    ]
}

fn nan_vertices(count: u32) -> Vec<RenderVertex> {
    vec![
        RenderVertex {
            position: [f32::NAN; 3],
            s: f32::NAN,
            tangent: [f32::NAN; 3],
            hair_id: u32::MAX,
        };
        count as usize
    ]
}

/// Maximum errors of GPU samples against the reference.
#[derive(Default, Debug)]
struct Errors {
    position_m: f64,
    tangent_rad: f64,
    /// Largest tangent error as a fraction of its per-sample tolerance.
    tangent_tol_fraction: f64,
    param: f64,
}

/// GPU smooth samples vs the f64 reference; tangent tolerances from the reference derivative.
fn smooth_errors(gpu: &[SmoothVertex], reference: &[SmoothVertex64], guides64: &[DVec3], n: usize) -> Errors {
    assert_eq!(gpu.len(), reference.len());
    let per_guide = reference.len() / (guides64.len() / n);
    let mut e = Errors::default();
    for (i, (g, r)) in gpu.iter().zip(reference).enumerate() {
        // f64::max ignores NaN, so an unwritten (NaN-preset) sample must fail here.
        assert!(
            g.position_u.iter().chain(&g.tangent).all(|x| x.is_finite()),
            "sample {i} not finite: {g:?}"
        );
        let p = DVec3::new(
            g.position_u[0].into(),
            g.position_u[1].into(),
            g.position_u[2].into(),
        );
        let t = DVec3::new(g.tangent[0].into(), g.tangent[1].into(), g.tangent[2].into());
        let guide = &guides64[i / per_guide * n..][..n];
        let (_, deriv, _) = eval_guide_curve(guide, r.u);
        let angle = angle_rad(t, r.tangent);
        e.position_m = e.position_m.max(p.distance(r.position));
        e.tangent_rad = e.tangent_rad.max(angle);
        e.tangent_tol_fraction = e
            .tangent_tol_fraction
            .max(angle / tangent_tol_rad(deriv.length()));
        e.param = e.param.max((f64::from(g.position_u[3]) - r.u).abs());
        assert_eq!(g.tangent[3], 0.0, "sample {i}: tangent.w");
    }
    e
}

/// GPU render vertices vs the f64 reference (exact hair ids).
fn vertex_errors(gpu: &[RenderVertex], reference: &[RenderVertex64]) -> Errors {
    assert_eq!(gpu.len(), reference.len());
    let mut e = Errors::default();
    for (i, (g, r)) in gpu.iter().zip(reference).enumerate() {
        // f64::max ignores NaN, so an unwritten (NaN-preset) vertex must fail here.
        assert!(
            g.position
                .iter()
                .chain(&g.tangent)
                .chain([&g.s])
                .all(|x| x.is_finite()),
            "vertex {i} not finite: {g:?}"
        );
        assert_eq!(g.hair_id, r.hair_id, "vertex {i}: hair id");
        e.position_m = e.position_m.max(widen(g.position).distance(r.position));
        e.tangent_rad = e.tangent_rad.max(angle_rad(widen(g.tangent), r.tangent));
        e.param = e.param.max((f64::from(g.s) - r.s).abs());
    }
    e
}

/// Records one pass between barriers from and back to `General`, and waits.
fn submit_between_barriers(
    ctx: &Context,
    buffers: &[(vk_core::vk::Buffer, AccessType)],
    record: impl FnOnce(vk_core::vk::CommandBuffer),
) {
    ctx.submit_and_wait(|cmd| {
        for &(b, access) in buffers {
            cmd_buffer_barrier(ctx, cmd, b, &[AccessType::General], &[access]);
        }
        record(cmd);
        for &(b, access) in buffers {
            cmd_buffer_barrier(ctx, cmd, b, &[access], &[AccessType::General]);
        }
        Ok(())
    })
    .unwrap();
}

#[test]
fn tessellation_matches_the_f64_reference_on_the_default_guides() {
    let scene = default_scene();
    check_inputs_in_range(&scene.guides);
    let gpu = gpu();
    let pass = TessellatePass::new(&gpu).unwrap();
    let bufs = GeomBuffers::for_scene(&gpu, scene).unwrap();
    let guides = guide_position_buffer(&gpu, &scene.guides).unwrap();
    bufs.smooth()
        .upload(bytemuck::cast_slice(&nan_smooth(bufs.counts().smooth_count())))
        .unwrap();
    submit_between_barriers(
        &gpu,
        &[
            (guides.raw(), TessellatePass::GUIDE_POSITIONS_ACCESS),
            (bufs.smooth().raw(), TessellatePass::SMOOTH_ACCESS),
        ],
        |cmd| pass.record(cmd, guides.raw(), &bufs),
    );
    let out: Vec<SmoothVertex> = bufs.smooth().download().unwrap();
    let g64 = guides_f64(&scene.guides);
    let n = scene.guides.vertices_per_guide;
    let reference = tessellate_ref(&g64, n, scene.params.points_per_segment).unwrap();
    let e = smooth_errors(&out, &reference, &g64, n);
    println!(
        "tessellate, {} guides x {} samples: max |dp| {:.2e} m (tol {POSITION_TOL_M:.0e}), max tangent \
         angle {:.2e} rad ({:.3} of its per-sample tol), max |du| {:.2e} (tol {PARAM_TOL:.1e})",
        scene.guides.guide_count(),
        bufs.counts().points_per_hair,
        e.position_m,
        e.tangent_rad,
        e.tangent_tol_fraction,
        e.param
    );
    assert!(e.position_m <= POSITION_TOL_M, "{e:?}");
    assert!(e.tangent_tol_fraction <= 1.0, "{e:?}");
    assert!(e.param <= PARAM_TOL, "{e:?}");
}

/// `guides` tessellated by the f64 reference and rounded to the GPU's f32 samples, with those
/// samples widened back (what the f64 interpolation reads, so only the pass's own arithmetic
/// differs).
fn rounded_smooth(guides: &GuideHairs) -> (Vec<SmoothVertex>, Vec<SmoothVertex64>) {
    let smooth64 = tessellate_ref(&guides_f64(guides), guides.vertices_per_guide, 5).unwrap();
    let smooth32: Vec<SmoothVertex> = smooth64.iter().map(SmoothVertex::from).collect();
    let widened = smooth32
        .iter()
        .map(|v| SmoothVertex64 {
            position: widen([v.position_u[0], v.position_u[1], v.position_u[2]]),
            u: v.position_u[3].into(),
            tangent: widen([v.tangent[0], v.tangent[1], v.tangent[2]]),
        })
        .collect();
    (smooth32, widened)
}

/// Fills `bufs`' render vertices with NaNs, runs the interpolation over them and reads them back.
fn interpolate_over_nans(gpu: &Context, pass: &InterpolatePass, bufs: &GeomBuffers) -> Vec<RenderVertex> {
    bufs.vertices()
        .upload(bytemuck::cast_slice(&nan_vertices(bufs.counts().vertex_count())))
        .unwrap();
    submit_between_barriers(
        gpu,
        &[
            (bufs.smooth().raw(), InterpolatePass::SMOOTH_ACCESS),
            (bufs.hair_params().raw(), InterpolatePass::HAIR_PARAMS_ACCESS),
            (bufs.vertices().raw(), InterpolatePass::VERTICES_ACCESS),
        ],
        |cmd| pass.record(cmd, bufs),
    );
    bufs.vertices().download().unwrap()
}

#[test]
fn interpolation_matches_the_f64_reference() {
    // The GPU interpolates the f32-rounded reference samples; the f64 reference interpolates the
    // same f32 values widened, so only the pass's own arithmetic differs.
    let guides = synthetic_guides(40, 7);
    check_inputs_in_range(&guides);
    let layout = synthetic_layout(300, 40);
    let (smooth32, smooth_in) = rounded_smooth(&guides);
    let reference = interpolate_ref(&smooth_in, 40, 30, &layout).unwrap();
    let gpu = gpu();
    let pass = InterpolatePass::new(&gpu).unwrap();
    let bufs = GeomBuffers::new(&gpu, &guides, &layout, 5).unwrap();
    bufs.smooth().upload(bytemuck::cast_slice(&smooth32)).unwrap();
    let out = interpolate_over_nans(&gpu, &pass, &bufs);
    let e = vertex_errors(&out, &reference);
    // Tangents: T = normalize(sum w_k T_k) of unit f32 tangents; the sum carries ~3 u absolute
    // error and the normalisation ~2 u, so the angle error is <= 8 u / |sum| (doubled here).
    let tol_fraction = reference
        .iter()
        .zip(&out)
        .enumerate()
        .map(|(k, (r, g))| {
            let hair = &layout.hairs[k / 30];
            let tsum: DVec3 = (0..3)
                .map(|i| {
                    smooth_in[hair.guides[i] as usize * 30 + k % 30].tangent * f64::from(hair.weights[i])
                })
                .sum();
            angle_rad(widen(g.tangent), r.tangent) / (16.0 * f64::from(f32::EPSILON) / 2.0 / tsum.length())
        })
        .fold(0.0, f64::max);
    println!(
        "interpolate, {} hairs x 30: max |dp| {:.2e} m (tol {POSITION_TOL_M:.0e}), max tangent angle \
         {:.2e} rad ({tol_fraction:.3} of its per-vertex tol), max |ds| {:.2e} (tol {PARAM_TOL:.1e})",
        layout.hairs.len(),
        e.position_m,
        e.tangent_rad,
        e.param
    );
    assert!(e.position_m <= POSITION_TOL_M, "{e:?}");
    assert!(
        tol_fraction <= 1.0,
        "{e:?}, tangent tolerance fraction {tol_fraction}"
    );
    assert!(e.param <= PARAM_TOL, "{e:?}");
}

/// The curve level of detail: each hair's vertices at the sample map's smooth samples,
/// hair-major at the map's count, against the f64 reference on the same samples; the buffer past
/// them is not touched. Then the identity map again: every sample, as before.
#[test]
fn sampled_interpolation_matches_the_f64_reference_on_its_samples() {
    let guides = synthetic_guides(40, 7);
    let layout = synthetic_layout(300, 40);
    let (smooth32, smooth_in) = rounded_smooth(&guides);
    let gpu = gpu();
    let pass = InterpolatePass::new(&gpu).unwrap();
    let mut bufs = GeomBuffers::new(&gpu, &guides, &layout, 5).unwrap();
    bufs.smooth().upload(bytemuck::cast_slice(&smooth32)).unwrap();
    let every: Vec<u32> = (0..30).collect();
    let maps: [Vec<u32>; 4] = [
        (0..30).step_by(3).chain([29]).collect(),
        vec![0, 1, 2, 4, 7, 12, 20, 29],
        vec![0, 29],
        every.clone(),
    ];
    for kept in &maps {
        bufs.write_sample_map(kept).unwrap();
        let reference =
            hair_geom::interpolate::interpolate_ref_sampled(&smooth_in, 40, 30, kept, &layout).unwrap();
        assert_eq!(reference.len(), 300 * kept.len());
        let out = interpolate_over_nans(&gpu, &pass, &bufs);
        let e = vertex_errors(&out[..reference.len()], &reference);
        println!(
            "interpolate on {} samples: max |dp| {:.2e} m, max tangent angle {:.2e} rad, max |ds| {:.2e}",
            kept.len(),
            e.position_m,
            e.tangent_rad,
            e.param
        );
        assert!(e.position_m <= POSITION_TOL_M && e.param <= PARAM_TOL, "{e:?}");
        assert!(e.tangent_rad <= 1e-5, "{e:?}");
        // A kept vertex is the full-detail one (the frame is carried through every sample).
        let full = interpolate_ref(&smooth_in, 40, 30, &layout).unwrap();
        for (h, hair) in reference.chunks(kept.len()).enumerate() {
            for (v, &j) in hair.iter().zip(kept) {
                assert_eq!(*v, full[h * 30 + j as usize], "hair {h}, sample {j}");
            }
        }
        // Each hair ends at its tip (s = 1); nothing past the kept vertices was written.
        assert!(reference.chunks(kept.len()).all(|h| h[kept.len() - 1].s == 1.0));
        assert!(out[reference.len()..].iter().all(|v| v.position[0].is_nan()));
    }
    // The identity map is the plain interpolation's output.
    let plain = interpolate_ref(&smooth_in, 40, 30, &layout).unwrap();
    let last = hair_geom::interpolate::interpolate_ref_sampled(&smooth_in, 40, 30, &every, &layout).unwrap();
    assert_eq!(plain, last);
    // A map that skips the root or the tip, or goes back, is refused by name.
    for bad in [vec![1u32, 29], vec![0, 28], vec![0, 5, 3, 29], vec![0]] {
        let err = bufs.write_sample_map(&bad).unwrap_err().to_string();
        assert!(err.contains("sample map"), "{err}");
    }
}

#[test]
fn counts_that_are_not_multiples_of_64_write_every_element() {
    // 37 guides x 30 = 1,110 samples (17.3 groups of 64 samples) and 101 hairs (1.6 groups of
    // 64 hairs, 3,030 vertices): rounding the dispatches down would leave the last 22 samples
    // and the last 37 hairs' 1,110 vertices NaN.
    let guides = synthetic_guides(37, 7);
    let layout = synthetic_layout(101, 37);
    let gpu = gpu();
    let passes = GeomPasses::new(&gpu).unwrap();
    let bufs = GeomBuffers::new(&gpu, &guides, &layout, 5).unwrap();
    let c = *bufs.counts();
    assert_eq!((c.smooth_count(), c.vertex_count()), (1110, 3030));
    let guide_buf = guide_position_buffer(&gpu, &guides).unwrap();
    bufs.smooth()
        .upload(bytemuck::cast_slice(&nan_smooth(c.smooth_count())))
        .unwrap();
    bufs.vertices()
        .upload(bytemuck::cast_slice(&nan_vertices(c.vertex_count())))
        .unwrap();
    run_geometry(&gpu, &passes, &guide_buf, &bufs).unwrap();
    let smooth: Vec<SmoothVertex> = bufs.smooth().download().unwrap();
    let verts: Vec<RenderVertex> = bufs.vertices().download().unwrap();
    let unwritten_smooth = smooth
        .iter()
        .filter(|v| !v.position_u.iter().chain(&v.tangent).all(|x| x.is_finite()))
        .count();
    let unwritten_verts = verts
        .iter()
        .filter(|v| {
            !v.position
                .iter()
                .chain(&v.tangent)
                .chain([&v.s])
                .all(|x| x.is_finite())
        })
        .count();
    println!(
        "37 guides / 101 hairs: {unwritten_smooth} unwritten samples, {unwritten_verts} unwritten vertices"
    );
    assert_eq!((unwritten_smooth, unwritten_verts), (0, 0));
    // The last elements hold the right values, not merely finite ones: the tip of the last
    // guide is its last vertex (the curve interpolates it), the last vertex belongs to hair 100
    // with s = 1.
    let last_tip = widen(guides.positions.last().unwrap().to_array());
    let last = smooth.last().unwrap();
    let tip_err = widen([last.position_u[0], last.position_u[1], last.position_u[2]]).distance(last_tip);
    println!(
        "last sample vs last guide vertex: {tip_err:.2e} m; last vertex {:?}",
        verts.last().unwrap()
    );
    assert!(tip_err <= POSITION_TOL_M && last.position_u[3] == 6.0);
    assert_eq!(
        (verts.last().unwrap().hair_id, verts.last().unwrap().s),
        (100, 1.0)
    );

    // The shaders bounds-check: a dispatch for 36 guides / 100 hairs on the same buffers leaves
    // the last guide's samples and the last hair's vertices untouched.
    bufs.smooth()
        .upload(bytemuck::cast_slice(&nan_smooth(c.smooth_count())))
        .unwrap();
    bufs.vertices()
        .upload(bytemuck::cast_slice(&nan_vertices(c.vertex_count())))
        .unwrap();
    let mut tp = c.tessellate_push();
    tp.guide_count = 36;
    let mut ip = c.interpolate_push();
    ip.hair_count = 100;
    submit_between_barriers(
        &gpu,
        &[
            (guide_buf.raw(), AccessType::ComputeShaderReadOther),
            (bufs.smooth().raw(), AccessType::ComputeShaderWrite),
        ],
        |cmd| {
            passes
                .tessellate
                .record_raw(cmd, guide_buf.raw(), bufs.smooth().raw(), &tp)
        },
    );
    submit_between_barriers(
        &gpu,
        &[
            (bufs.smooth().raw(), AccessType::ComputeShaderReadOther),
            (bufs.hair_params().raw(), AccessType::ComputeShaderReadOther),
            (bufs.vertices().raw(), AccessType::ComputeShaderWrite),
        ],
        |cmd| {
            passes.interpolate.record_raw(
                cmd,
                [
                    bufs.smooth().raw(),
                    bufs.hair_params().raw(),
                    bufs.vertices().raw(),
                    bufs.sample_map().raw(),
                ],
                &ip,
            )
        },
    );
    let smooth: Vec<SmoothVertex> = bufs.smooth().download().unwrap();
    let verts: Vec<RenderVertex> = bufs.vertices().download().unwrap();
    let (head_s, tail_s) = smooth.split_at(36 * 30);
    let (head_v, tail_v) = verts.split_at(100 * 30);
    assert!(
        head_s.iter().all(|v| v.position_u[0].is_finite()),
        "samples of guides 0..36 written"
    );
    assert!(
        tail_s.iter().all(|v| v.position_u[0].is_nan()),
        "samples of guide 36 untouched"
    );
    assert!(
        head_v.iter().all(|v| v.hair_id < 100),
        "vertices of hairs 0..100 written"
    );
    assert!(
        tail_v.iter().all(|v| v.hair_id == u32::MAX && v.s.is_nan()),
        "vertices of hair 100 untouched"
    );
}

#[test]
fn a_job_past_65535_workgroups_is_split_over_rows_and_every_sample_matches() {
    // 4 guides x 6 segments x 174,762 points = 4,194,288 samples: 65,536 groups of 64, one
    // past what one dimension of a dispatch guarantees (the limit a 200,000-strand groom hit),
    // in a 128 MiB buffer (lavapipe's maxStorageBufferRange).
    let guides = synthetic_guides(4, 7);
    let layout = synthetic_layout(1, 4);
    let gpu = gpu();
    let pass = TessellatePass::new(&gpu).unwrap();
    let bufs = GeomBuffers::new(&gpu, &guides, &layout, 174_762).unwrap();
    let push = bufs.counts().tessellate_push();
    assert_eq!(push.group_count(), 65_536);
    assert_eq!(vk_core::dispatch_grid(push.group_count()), Some([32_768, 2, 1]));
    let guide_buf = guide_position_buffer(&gpu, &guides).unwrap();
    bufs.smooth()
        .upload(bytemuck::cast_slice(&nan_smooth(bufs.counts().smooth_count())))
        .unwrap();
    submit_between_barriers(
        &gpu,
        &[
            (guide_buf.raw(), TessellatePass::GUIDE_POSITIONS_ACCESS),
            (bufs.smooth().raw(), TessellatePass::SMOOTH_ACCESS),
        ],
        |cmd| pass.record(cmd, guide_buf.raw(), &bufs),
    );
    let out: Vec<SmoothVertex> = bufs.smooth().download().unwrap();
    let g64 = guides_f64(&guides);
    let reference = tessellate_ref(&g64, 7, 174_762).unwrap();
    // Every sample written (NaN-preset), in both rows, each where the f64 chain puts it.
    let e = smooth_errors(&out, &reference, &g64, 7);
    println!(
        "{} samples on a 32,768 x 2 grid: max |dp| {:.2e} m, tangent {:.3} of its tol, max |du| {:.2e}",
        out.len(),
        e.position_m,
        e.tangent_tol_fraction,
        e.param
    );
    assert!(e.position_m <= POSITION_TOL_M, "{e:?}");
    assert!(e.tangent_tol_fraction <= 1.0, "{e:?}");
    assert!(e.param <= PARAM_TOL, "{e:?}");
}

#[test]
fn default_groom_gives_122850_finite_vertices_matching_the_f64_chain() {
    let scene = default_scene();
    check_inputs_in_range(&scene.guides);
    let gpu = gpu();
    let passes = GeomPasses::new(&gpu).unwrap();
    let bufs = GeomBuffers::for_scene(&gpu, scene).unwrap();
    let guides = guide_position_buffer(&gpu, &scene.guides).unwrap();
    let c = *bufs.counts();
    bufs.vertices()
        .upload(bytemuck::cast_slice(&nan_vertices(c.vertex_count())))
        .unwrap();
    run_geometry(&gpu, &passes, &guides, &bufs).unwrap();
    let verts: Vec<RenderVertex> = bufs.vertices().download().unwrap();
    // The seed's numbers: 4,095 hairs x 30 vertices.
    assert_eq!((c.hair_count, c.points_per_hair), (4095, 30));
    assert_eq!(verts.len(), 122_850);
    let finite = verts
        .iter()
        .filter(|v| {
            v.position
                .iter()
                .chain(&v.tangent)
                .chain([&v.s])
                .all(|x| x.is_finite())
        })
        .count();
    let worst_unit = verts
        .iter()
        .map(|v| (Vec3::from_array(v.tangent).length() - 1.0).abs())
        .fold(0.0f32, f32::max);
    // The whole chain in f64 from the same f32 guides: the GPU position error is tessellation's
    // (carried through the weights, which sum to 1) plus interpolation's, so twice the tolerance.
    // The offset frame adds nothing measurable: it is set at the root from a triangle edge of
    // about 1 cm and then transported, so a 5e-8 m input error turns it by ~5e-6 rad, 3e-8 m
    // at a 6 mm offset.
    let smooth64 = tessellate_ref(&guides_f64(&scene.guides), 7, 5).unwrap();
    let reference = interpolate_ref(&smooth64, scene.guides.guide_count(), 30, &scene.layout).unwrap();
    let e = vertex_errors(&verts, &reference);
    // Tangents: each smooth tangent carries at most its tessellation tolerance; the weighted
    // sum divides that (and interpolation's own 16 u) by |sum w_k T_k|.
    let g64 = guides_f64(&scene.guides);
    let deriv_len: Vec<f64> = smooth64
        .iter()
        .enumerate()
        .map(|(i, x)| eval_guide_curve(&g64[i / 30 * 7..][..7], x.u).1.length())
        .collect();
    let tangent_fraction = verts
        .iter()
        .zip(&reference)
        .enumerate()
        .map(|(k, (g, r))| {
            let hair = &scene.layout.hairs[k / 30];
            let idx = |i: usize| hair.guides[i] as usize * 30 + k % 30;
            let w = |i: usize| f64::from(hair.weights[i]);
            let tsum: DVec3 = (0..3).map(|i| smooth64[idx(i)].tangent * w(i)).sum();
            let carried: f64 = (0..3)
                .map(|i| w(i).abs() * tangent_tol_rad(deriv_len[idx(i)]))
                .sum();
            let tol = (carried + 16.0 * f64::from(f32::EPSILON) / 2.0) / tsum.length();
            angle_rad(widen(g.tangent), r.tangent) / tol
        })
        .fold(0.0, f64::max);
    println!(
        "default groom: {} vertices, {finite} finite, max ||T| - 1| {worst_unit:.2e}; vs f64 chain: max |dp| \
         {:.2e} m (tol {:.0e}), max tangent angle {:.2e} rad ({tangent_fraction:.3} of its per-vertex tol), \
         max |ds| {:.2e}",
        verts.len(),
        e.position_m,
        2.0 * POSITION_TOL_M,
        e.tangent_rad,
        e.param
    );
    assert_eq!(finite, 122_850);
    assert!(worst_unit <= 1e-6);
    assert!(e.position_m <= 2.0 * POSITION_TOL_M, "{e:?}");
    assert!(
        tangent_fraction <= 1.0,
        "{e:?}, tangent tolerance fraction {tangent_fraction}"
    );
    assert!(e.param <= PARAM_TOL, "{e:?}");
    // Hair-major order: vertex k belongs to hair k / 30 at s = (k % 30) / 29.
    assert!(verts
        .iter()
        .enumerate()
        .all(|(k, v)| v.hair_id as usize == k / 30));
}

#[test]
fn gpu_geometry_timings_report_both_scopes() {
    let scene = default_scene();
    let gpu = gpu();
    let rows = hair_geom::bench::gpu_geometry_timings(&gpu, scene, 2).unwrap();
    for (name, ms) in &rows {
        println!("{name}: {ms:.3} ms");
    }
    assert_eq!(rows.len(), 6);
    // Real dispatches take time: every GPU scope and CPU reference row is positive.
    assert!(rows.iter().all(|(_, ms)| *ms > 0.0 && ms.is_finite()), "{rows:?}");
    assert!(rows[0].0.starts_with("tessellate gpu") && rows[2].0.starts_with("interpolate gpu"));
    assert!(hair_geom::bench::gpu_geometry_timings(&gpu, scene, 0).is_err());
}
