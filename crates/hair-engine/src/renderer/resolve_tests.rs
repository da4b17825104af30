//! The resolve path on a device (validation and synchronization validation on): the GPU
//! resolve equals the CPU model of its algorithm on the read-back fragment lists, and comes
//! closer to every fragment sorted exactly than the same colours blended unsorted. Its scene and
//! frames are the k-buffer tests' too.

use super::*;
use crate::scene::RenderPath;
use hair_render::fragment_list::{over_srgb8, srgb8_error, LIST_END};

pub(super) const W: u32 = 96;
pub(super) const H: u32 = 72;
pub(super) const DT: f64 = 1.0 / 60.0;

pub(super) fn scene(path: RenderPath, k: u32) -> Scene {
    let mut s = Scene::default();
    s.shadows.map_size = 128;
    s.sim.settle_s = 0.5;
    s.render.path = path;
    s.render.resolve_k = k;
    // The whole groom in 96 x 72 pixels: ~20 fragments per pixel on average.
    s.render.fragments_per_pixel = 64;
    s
}

/// Two frames of `path` from the same settled state (the GPU simulation is deterministic, so
/// every renderer draws the same hair), the last without the resolve when `skip_resolve`; the
/// image and the renderer.
pub(super) fn drawn(ctx: &Arc<Context>, path: RenderPath, k: u32, skip_resolve: bool) -> (Vec<u8>, Renderer) {
    let s = scene(path, k);
    let mut r = Renderer::new(ctx, s.clone(), W, H).unwrap();
    r.settle(s.sim.settle_s).unwrap();
    r.frame(DT).unwrap();
    r.set_skip_resolve(skip_resolve);
    r.frame(DT).unwrap();
    (r.read_pixels().unwrap(), r)
}

#[test]
fn the_gpu_resolve_is_its_cpu_model_and_beats_the_unsorted_blend() {
    let ctx = nalu_tests::gpu();
    // 133 fragments per hair pixel at this size: 16 kept exactly.
    let k = 16;
    let (resolved, r) = drawn(&ctx, RenderPath::Resolve, k, false);
    assert!(r.graph().ran().contains(&PASS_RESOLVE), "{:?}", r.graph().ran());
    drop(r);
    // What lies under the hair in the same frame, and its lists.
    let (under, r) = drawn(&ctx, RenderPath::Resolve, k, true);
    assert!(!r.graph().ran().contains(&PASS_RESOLVE), "{:?}", r.graph().ran());
    let lists = r.fragment_lists().unwrap().unwrap();
    assert_eq!(lists.dropped(), 0);
    let hair: Vec<bool> = lists.heads.iter().map(|&h| h != LIST_END).collect();
    let hair_pixels = hair.iter().filter(|&&h| h).count();
    let model = over_srgb8(&lists.resolve_k_nearest(k as usize), &under);
    let exact = over_srgb8(&lists.resolve_exact(), &under);
    let (model_mean, model_max) = {
        let (mean, _) = srgb8_error(&resolved, &model, &hair);
        let max = resolved
            .chunks_exact(4)
            .zip(&model)
            .zip(&hair)
            .filter(|(_, &h)| h)
            .map(|((p, m), _)| (0..3).map(|c| (f64::from(p[c]) - m[c]).abs()).fold(0.0, f64::max))
            .fold(0.0, f64::max);
        (mean, max)
    };
    let (unsorted, _) = drawn(&ctx, RenderPath::VertexUnsorted, k, false);
    let resolve_err = srgb8_error(&resolved, &exact, &hair);
    let unsorted_err = srgb8_error(&unsorted, &exact, &hair);
    println!(
        "{hair_pixels} hair pixels, {} fragments; GPU resolve (K = {k}) vs its CPU model: mean {model_mean:.3}, max \
         {model_max:.2} levels; vs the exact sort: resolve mean {:.3} p99 {:.2}, unsorted mean {:.3} p99 {:.2}",
        lists.count, resolve_err.0, resolve_err.1, unsorted_err.0, unsorted_err.1
    );
    assert!(hair_pixels > 500, "{hair_pixels}");
    // Half-float colours, f32 against f64 arithmetic and 8-bit rounding: at most a level and a
    // half anywhere.
    assert!(
        model_max <= 1.5,
        "GPU resolve differs from its model by {model_max} levels"
    );
    assert!(
        resolve_err.0 * 4.0 < unsorted_err.0,
        "the resolve ({resolve_err:?}) must be at least 4x closer to the exact sort than the unsorted blend ({unsorted_err:?})"
    );
    drop(r);
    drop(ctx);
}
