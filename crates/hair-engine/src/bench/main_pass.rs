//! `nalu bench main`: the main pass's paths side by side on one scene with the head shaking,
//! each measured from the same simulated state (the GPU simulation is deterministic, so frame N
//! of every path draws the same hair):
//! - **forward**: every fragment shaded, blended unsorted in draw order (today's path);
//! - **vertex-unsorted**: shaded once per render vertex, blended unsorted: the shading's change;
//! - **resolve K**: shaded once per render vertex, per-pixel lists, K nearest in depth order;
//! - **kbuffer K**: shaded once per render vertex, the K nearest kept by 64-bit atomics and the
//!   tail blended order-independently (K up to `hair_render::kbuffer::MAX_K`);
//! - **kbuffer-compute K**: the same with the lines stepped by the compute rasterizer;
//! - **kbuffer-compute-aa K=4**: the compute rasterizer sharing each fragment between two pixels.
//!
//! Per path: the GPU ms of each main-path pass (median over the frames), their sum (the main
//! pass in the sense), the frame's GPU total and its wall clock; and its image error
//! against the exact reference: the last frame's fragment lists read back, every fragment of
//! every pixel sorted and composited in f64 over the head and background as the target holds
//! them (`CpuFragmentLists::resolve_exact`), in 8-bit sRGB levels, mean and p99 over the hair
//! pixels (those with a fragment). The compute rasterizer picks its pixels by its own rule, so
//! its reference is its own fragments sorted exactly (its CPU model with every fragment kept,
//! on the last frame's read-back inputs); its difference from the hardware lines' reference is
//! reported beside it ([`MainPassBench::compute_vs_lines`]).

use std::time::Instant;

use crate::renderer::{
    Renderer, PASS_KBUFFER, PASS_KBUFFER_CLEAR, PASS_KBUFFER_RESOLVE, PASS_LIST_CLEAR, PASS_MAIN,
    PASS_RESOLVE, PASS_SHADE,
};
use crate::scene::{MotionPreset, RasterKey, RenderPath, Scene};
use anyhow::Context as _;
use hair_render::fragment_list::{over_srgb8, srgb8_error};
use vk_core::profiler::median;

/// A compute rasterizer's own exact composite over what lies under the hair (sRGB levels) and
/// its hair pixels.
type OwnReference = (Vec<[f64; 3]>, Vec<bool>);

/// Median of a list (0 for none: `frames` is at least 1).
fn mid(v: &[f64]) -> f64 {
    median(v).unwrap_or(0.0)
}

/// The passes a main path may run, in frame order.
pub const MAIN_PATH_PASSES: [&str; 7] = [
    PASS_SHADE,
    PASS_LIST_CLEAR,
    PASS_KBUFFER_CLEAR,
    PASS_MAIN,
    PASS_RESOLVE,
    PASS_KBUFFER,
    PASS_KBUFFER_RESOLVE,
];

/// GPU ms of each of [`MAIN_PATH_PASSES`] in one frame's `timings` (0 where it did not run).
fn main_path_pass_ms(timings: &[vk_core::profiler::PassTiming]) -> [f64; 7] {
    MAIN_PATH_PASSES.map(|p| timings.iter().find(|t| t.name == p).map_or(0.0, |t| t.ms))
}

/// GPU ms of the main path (the sum of [`MAIN_PATH_PASSES`]) in one frame's `timings`.
pub(super) fn main_path_ms(timings: &[vk_core::profiler::PassTiming]) -> f64 {
    main_path_pass_ms(timings).iter().sum()
}

/// One path of [`main_pass_bench`].
#[derive(Debug, Clone, PartialEq)]
pub struct MainPathRow {
    /// `forward`, `vertex-unsorted`, `resolve K=k` or `kbuffer K=k`.
    pub path: String,
    /// Median GPU ms of each of [`MAIN_PATH_PASSES`] (0 where it did not run).
    pub pass_ms: [f64; 7],
    /// Median over frames of their sum.
    pub main_ms: f64,
    /// Median GPU ms of the whole frame.
    pub frame_ms: f64,
    /// Median wall-clock ms of `Renderer::frame`.
    pub wall_ms: f64,
    /// Mean and 99th percentile over hair pixels of the largest channel difference from the
    /// exact sort, 8-bit sRGB levels.
    pub error_mean: f64,
    /// See `error_mean`.
    pub error_p99: f64,
}

/// What [`main_pass_bench`] measured.
#[derive(Debug, Clone, PartialEq)]
pub struct MainPassBench {
    /// One row per path.
    pub rows: Vec<MainPathRow>,
    /// Hair pixels (with at least one fragment).
    pub hair_pixels: usize,
    /// Fragments of the reference frame, and how many the pool dropped.
    pub fragments: u64,
    /// See `fragments`.
    pub dropped: u64,
    /// Per compute-rasterized row: its name and its image's mean and p99 error against the
    /// hardware lines' exact reference (a difference of rasterization rule, not of sorting).
    pub compute_vs_lines: Vec<(String, f64, f64)>,
}

/// Measures the forward path, the vertex-shaded unsorted blend, the resolve at each of `ks` and
/// the k-buffer at each of `ks` it allows (all of them when the device has 64-bit atomics) on
/// `scene` (its head shaking) at `width` x `height`: `frames` timed frames after settling.
pub fn main_pass_bench(
    ctx: &std::sync::Arc<vk_core::Context>,
    scene: &Scene,
    width: u32,
    height: u32,
    frames: usize,
    ks: &[u32],
) -> anyhow::Result<MainPassBench> {
    let mut base = scene.clone();
    base.motion.preset = MotionPreset::Shake;
    let dt = base.motion.dt_s;
    let with_path = |path: RenderPath, k: u32| {
        let mut s = base.clone();
        s.render.path = path;
        s.render.resolve_k = k;
        s
    };
    let compute_with = |k: u32, raster: RasterKey| {
        let mut s = with_path(RenderPath::KBuffer, k);
        s.render.raster = raster;
        s
    };
    let compute = |k: u32| compute_with(k, RasterKey::Compute);
    let start = |s: Scene| -> anyhow::Result<Renderer> {
        let settle = s.sim.settle_s;
        let mut r = Renderer::new(ctx, s, width, height).context("renderer for bench main")?;
        r.settle(settle)?;
        Ok(r)
    };

    // The reference: the last frame's lists composited exactly over the head as drawn.
    let (exact, hair, fragments, dropped) = {
        let mut r = start(with_path(RenderPath::Resolve, ks.first().copied().unwrap_or(8)))?;
        // The measured paths' last frame, with the resolve left out: the target holds what lies
        // under the hair, and the lists that frame's fragments.
        for i in 0..frames {
            r.set_skip_resolve(i + 1 == frames);
            r.frame(dt)?;
        }
        let under = r.read_pixels()?;
        let lists = r
            .fragment_lists()?
            .context("the resolve path kept no fragment lists")?;
        let exact = over_srgb8(&lists.resolve_exact(), &under);
        let hair: Vec<bool> = lists
            .heads
            .iter()
            .map(|&h| h != hair_render::fragment_list::LIST_END)
            .collect();
        (exact, hair, u64::from(lists.count), u64::from(lists.dropped()))
    };

    let mut configs = vec![
        ("forward".to_string(), with_path(RenderPath::Forward, 8)),
        (
            "vertex-unsorted".to_string(),
            with_path(RenderPath::VertexUnsorted, 8),
        ),
    ];
    configs.extend(
        ks.iter()
            .map(|&k| (format!("resolve K={k}"), with_path(RenderPath::Resolve, k))),
    );
    let kb_ks: Vec<u32> = if ctx.info().int64_atomics {
        ks.iter()
            .copied()
            .filter(|&k| k <= hair_render::kbuffer::MAX_K)
            .collect()
    } else {
        Vec::new()
    };
    configs.extend(
        kb_ks
            .iter()
            .map(|&k| (format!("kbuffer K={k}"), with_path(RenderPath::KBuffer, k))),
    );
    configs.extend(
        kb_ks
            .iter()
            .map(|&k| (format!("kbuffer-compute K={k}"), compute(k))),
    );
    // The splitting rasterizer at K = 4 (its cost against the plain one's; bench aa has its
    // anti-aliasing).
    if kb_ks.contains(&4) {
        configs.push((
            "kbuffer-compute-aa K=4".to_string(),
            compute_with(4, RasterKey::ComputeAa),
        ));
    }
    // Each compute rasterizer's own reference, from the same frame.
    let own_exact = |raster: RasterKey| -> anyhow::Result<Option<OwnReference>> {
        let Some(&k) = kb_ks.first() else {
            return Ok(None);
        };
        let mut r = start(compute_with(k, raster))?;
        for i in 0..frames {
            r.set_skip_resolve(i + 1 == frames);
            r.frame(dt)?;
        }
        let under = r.read_pixels()?;
        let (composite, _) = r.compute_raster_model(None)?;
        let hair: Vec<bool> = composite.iter().map(|c| c[3] > 0.0).collect();
        Ok(Some((over_srgb8(&composite, &under), hair)))
    };
    let compute_exact = own_exact(RasterKey::Compute)?;
    let split_exact = if kb_ks.contains(&4) {
        own_exact(RasterKey::ComputeAa)?
    } else {
        None
    };
    let mut compute_vs_lines = Vec::new();
    let mut rows = Vec::new();
    for (name, s) in configs {
        let mut r = start(s)?;
        let (mut per_pass, mut main, mut total, mut wall) = (
            vec![Vec::new(); MAIN_PATH_PASSES.len()],
            Vec::new(),
            Vec::new(),
            Vec::new(),
        );
        for _ in 0..frames {
            let t0 = Instant::now();
            let timings = r.frame(dt)?;
            wall.push(t0.elapsed().as_secs_f64() * 1e3);
            let here = main_path_pass_ms(&timings);
            for (k, v) in here.iter().enumerate() {
                per_pass[k].push(*v);
            }
            main.push(main_path_ms(&timings));
            total.push(timings.iter().map(|t| t.ms).sum());
        }
        let image = r.read_pixels()?;
        let own = match r.raster() {
            RasterKey::Compute => compute_exact.as_ref(),
            RasterKey::ComputeAa => split_exact.as_ref(),
            RasterKey::Hardware => None,
        };
        let (error_mean, error_p99) = match own {
            Some((own, own_hair)) => {
                let (m, p) = srgb8_error(&image, &exact, &hair);
                compute_vs_lines.push((name.clone(), m, p));
                srgb8_error(&image, own, own_hair)
            }
            None => srgb8_error(&image, &exact, &hair),
        };
        rows.push(MainPathRow {
            path: name,
            pass_ms: std::array::from_fn(|k| mid(&per_pass[k])),
            main_ms: mid(&main),
            frame_ms: mid(&total),
            wall_ms: mid(&wall),
            error_mean,
            error_p99,
        });
    }
    Ok(MainPassBench {
        rows,
        hair_pixels: hair.iter().filter(|&&h| h).count(),
        fragments,
        dropped,
        compute_vs_lines,
    })
}
