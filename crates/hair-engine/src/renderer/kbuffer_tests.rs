//! The k-buffer path on a device (validation and synchronization validation on): the GPU
//! k-buffer and its resolve equal their CPU model (`hair_render::kbuffer::resolve_model`) on the
//! read-back fragment lists of the same frame, and come closer to every fragment sorted exactly
//! than the same colours blended unsorted.

use super::*;
use crate::scene::RenderPath;
use hair_render::fragment_list::{over_srgb8, srgb8_error, LIST_END};

use super::resolve_tests::{drawn, scene, DT, H, W};

/// Largest channel difference over `hair` pixels, in levels.
fn max_error(image: &[u8], model: &[[f64; 3]], hair: &[bool]) -> f64 {
    image
        .chunks_exact(4)
        .zip(model)
        .zip(hair)
        .filter(|(_, &h)| h)
        .map(|((p, m), _)| (0..3).map(|c| (f64::from(p[c]) - m[c]).abs()).fold(0.0, f64::max))
        .fold(0.0, f64::max)
}

#[test]
fn the_gpu_kbuffer_is_its_cpu_model_and_beats_the_unsorted_blend() {
    let ctx = nalu_tests::gpu();
    if !ctx.info().int64_atomics {
        panic!(
            "{} lacks 64-bit buffer atomics: the k-buffer path cannot be tested here",
            ctx.info().name
        );
    }
    // About 130 fragments per hair pixel at this size: the most slots the path has.
    let k = hair_render::kbuffer::MAX_K;
    let (kbuffer, r) = drawn(&ctx, RenderPath::KBuffer, k, false);
    let ran = r.graph().ran();
    for pass in [
        PASS_SHADE,
        PASS_KBUFFER_CLEAR,
        PASS_MAIN,
        PASS_KBUFFER,
        PASS_KBUFFER_RESOLVE,
    ] {
        assert!(ran.contains(&pass), "{pass} did not run: {ran:?}");
    }
    assert!(
        !ran.contains(&PASS_RESOLVE) && !ran.contains(&PASS_LIST_CLEAR),
        "{ran:?}"
    );
    drop(r);
    // What lies under the hair in the same frame, and every fragment of it.
    let (under, r) = drawn(&ctx, RenderPath::Resolve, k, true);
    let lists = r.fragment_lists().unwrap().unwrap();
    assert_eq!(lists.dropped(), 0);
    let hair: Vec<bool> = lists.heads.iter().map(|&h| h != LIST_END).collect();
    let hair_pixels = hair.iter().filter(|&&h| h).count();
    let model = over_srgb8(&hair_render::kbuffer::resolve_model(&lists, k as usize), &under);
    let exact = over_srgb8(&lists.resolve_exact(), &under);
    let (model_mean, _) = srgb8_error(&kbuffer, &model, &hair);
    let model_max = max_error(&kbuffer, &model, &hair);
    // Pixels without hair keep what lies under it.
    let untouched = kbuffer
        .chunks_exact(4)
        .zip(under.chunks_exact(4))
        .zip(&hair)
        .filter(|(_, &h)| !h)
        .all(|((a, b), _)| a == b);
    let (unsorted, _) = drawn(&ctx, RenderPath::VertexUnsorted, k, false);
    let kbuffer_err = srgb8_error(&kbuffer, &exact, &hair);
    let unsorted_err = srgb8_error(&unsorted, &exact, &hair);
    println!(
        "{hair_pixels} hair pixels, {} fragments; GPU k-buffer (K = {k}) vs its CPU model: mean {model_mean:.3}, \
         max {model_max:.2} levels; vs the exact sort: k-buffer mean {:.3} p99 {:.2}, unsorted mean {:.3} p99 {:.2}",
        lists.count, kbuffer_err.0, kbuffer_err.1, unsorted_err.0, unsorted_err.1
    );
    assert!(hair_pixels > 500, "{hair_pixels}");
    assert!(untouched, "a pixel without hair changed");
    // 8-bit rounding alone is up to half a level (a quarter on average); besides, the model
    // codes the lists' half-float colours and the GPU the f32 ones (a key's colour code may
    // differ by one step), and the GPU sums the tail in f32 blending.
    assert!(
        model_mean <= 0.5,
        "GPU k-buffer differs from its model by {model_mean} levels on average"
    );
    assert!(
        model_max <= 1.5,
        "GPU k-buffer differs from its model by {model_max} levels"
    );
    assert!(
        kbuffer_err.0 * 4.0 < unsorted_err.0,
        "the k-buffer ({kbuffer_err:?}) must be at least 4x closer to the exact sort than the unsorted blend ({unsorted_err:?})"
    );
    drop(r);
    drop(ctx);
}

/// The compute rasterizer's frame against its CPU model on the frame's read-back inputs
/// (`Renderer::compute_raster_model`), composited over what the frame drew under the hair.
#[test]
fn the_compute_rasterizer_is_its_cpu_model() {
    compute_rasterizer_against_its_model(crate::scene::RasterKey::Compute);
}

/// As [`the_compute_rasterizer_is_its_cpu_model`], each fragment shared between two pixels.
#[test]
fn the_splitting_compute_rasterizer_is_its_cpu_model() {
    compute_rasterizer_against_its_model(crate::scene::RasterKey::ComputeAa);
}

fn compute_rasterizer_against_its_model(raster: crate::scene::RasterKey) {
    let ctx = nalu_tests::gpu();
    let k = 4;
    let compute = |skip_resolve: bool| {
        let mut s = scene(RenderPath::KBuffer, k);
        s.render.raster = raster;
        let mut r = Renderer::new(&ctx, s.clone(), W, H).unwrap();
        r.settle(s.sim.settle_s).unwrap();
        r.frame(DT).unwrap();
        r.set_skip_resolve(skip_resolve);
        r.frame(DT).unwrap();
        (r.read_pixels().unwrap(), r)
    };
    let (image, r) = compute(false);
    let ran = r.graph().ran();
    assert!(
        ran.contains(&PASS_KBUFFER) && ran.contains(&PASS_KBUFFER_RESOLVE),
        "{ran:?}"
    );
    drop(r);
    let (under, r) = compute(true);
    let (composite, fragments) = r.compute_raster_model(Some(k as usize)).unwrap();
    let model = over_srgb8(&composite, &under);
    let hair: Vec<bool> = composite.iter().map(|c| c[3] > 0.0).collect();
    let hair_pixels = hair.iter().filter(|&&h| h).count();
    let (mean, p99) = srgb8_error(&image, &model, &hair);
    let max = max_error(&image, &model, &hair);
    println!(
        "{hair_pixels} hair pixels, {} fragments: GPU compute rasterizer {raster} (K = {k}) vs its CPU model: mean {mean:.3}, p99 {p99:.2}, max {max:.1} levels",
        fragments
    );
    assert!(hair_pixels > 500, "{hair_pixels}");
    // f32 against f64 ends may put a fragment on the other side of a pixel boundary: a few
    // pixels may differ by a fragment, the mean and the 99th percentile may not.
    assert!(mean <= 0.5, "mean {mean}");
    assert!(p99 <= 2.0, "p99 {p99}");
    // The resolve covers only the rectangle the rasterizer reports: it must hold every hair
    // pixel of the model, and no more than a pixel's rounding beyond them.
    let bounds = r.main.kbuffer.kbuffer.as_ref().unwrap().read_bounds().unwrap();
    let (mut lo, mut hi) = ([u32::MAX; 2], [0u32; 2]);
    for (i, _) in hair.iter().enumerate().filter(|(_, &h)| h) {
        let p = [i as u32 % W, i as u32 / W];
        lo = [lo[0].min(p[0]), lo[1].min(p[1])];
        hi = [hi[0].max(p[0]), hi[1].max(p[1])];
    }
    let b = bounds.expect("the rasterizer wrote pixels");
    println!("rasterizer bounds {b:?}, the model's hair pixels span {lo:?}..={hi:?}");
    assert!(b[0] <= lo[0] && b[1] <= lo[1] && b[2] >= hi[0] && b[3] >= hi[1]);
    assert!(b[0] + 1 >= lo[0] && b[1] + 1 >= lo[1] && b[2] <= hi[0] + 1 && b[3] <= hi[1] + 1);
    drop(r);
    drop(ctx);
}
