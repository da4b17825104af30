//! `nalu profile`: per-pass GPU timestamps over N frames and the frame graph.

use crate::cli::ProfileArgs;
use anyhow::Context as _;
use hair_engine::renderer::Renderer;
use hair_engine::scene::Scene;
use std::collections::BTreeMap;
use vk_core::{Context, ContextOptions};

/// Median, min and max of one pass over the measured frames.
#[derive(Debug, Clone, serde::Serialize)]
pub struct PassStats {
    /// Pass name.
    pub name: String,
    /// Frames the pass ran in.
    pub frames: usize,
    /// Median ms.
    pub median_ms: f64,
    /// Minimum ms.
    pub min_ms: f64,
    /// Maximum ms.
    pub max_ms: f64,
}

/// Summarises per-frame samples (`name -> ms per frame`), in first-seen order.
pub fn summarise(order: &[String], samples: &BTreeMap<String, Vec<f64>>) -> Vec<PassStats> {
    order
        .iter()
        .filter_map(|name| {
            let mut v = samples.get(name)?.clone();
            let median = vk_core::profiler::median(&v)?;
            v.sort_by(f64::total_cmp);
            Some(PassStats {
                name: name.clone(),
                frames: v.len(),
                median_ms: median,
                min_ms: v[0],
                max_ms: v[v.len() - 1],
            })
        })
        .collect()
}

/// Runs the profile.
pub fn run(args: &ProfileArgs) -> anyhow::Result<()> {
    let scene = Scene::load_or_default(args.scene.as_deref())?;
    let ctx = Context::new(&ContextOptions::from_env()).context("creating the Vulkan context")?;
    let dt = scene.motion.dt_s;
    let settle = scene.sim.settle_s;
    let mut r = crate::progress::with_spinner("building the scene", || {
        Renderer::new(&ctx, scene, args.width, args.height)
    })?;
    let settled = settle_for_profile(&mut r, settle, args.moving)?;
    let bar = crate::progress::terminal_bar(u64::from(args.frames), "frames", "frames");
    let mut order: Vec<String> = Vec::new();
    let mut samples: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    // Resident memory after the first frame (pipelines made, every buffer allocated) and after
    // the last: a long run must hold it flat.
    let mut rss_first_mib = None;
    let mut isolated = Isolated::default();
    for _ in 0..args.frames {
        let started = std::time::Instant::now();
        let timings = r.frame(dt)?;
        isolated.frame_wall_ms.push(started.elapsed().as_secs_f64() * 1e3);
        rss_first_mib = rss_first_mib.or_else(resident_mib);
        if args.isolate {
            isolated.add(&r.frame_isolated(dt)?);
        }
        bar.inc(1);
        let total: f64 = timings.iter().map(|t| t.ms).sum();
        for t in timings
            .iter()
            .map(|t| (t.name.clone(), t.ms))
            .chain([("frame total".to_string(), total)])
        {
            if !order.contains(&t.0) {
                order.push(t.0.clone());
            }
            samples.entry(t.0).or_default().push(t.1);
        }
    }
    bar.finish_and_clear();
    let rss_last_mib = resident_mib();
    let stats = summarise(&order, &samples);
    let (w, h) = r.size();
    if args.json {
        let doc = serde_json::json!({
            "device": ctx.info().name,
            "width": w,
            "height": h,
            "frames": args.frames,
            "hairs": r.geometry().layout.hairs.len(),
            "settle": settled,
            "rss_mib": { "after_first_frame": rss_first_mib, "after_last_frame": rss_last_mib },
            "passes": stats,
            "frame_wall_ms": vk_core::profiler::median(&isolated.frame_wall_ms),
            "isolated": args.isolate.then(|| isolated.to_json()),
            "graph": r.graph().log().iter().map(|p| serde_json::json!({
                "name": p.name,
                "status": format!("{:?}", p.status),
                "barriers": p.barriers,
            })).collect::<Vec<_>>(),
        });
        println!("{}", serde_json::to_string_pretty(&doc)?);
    } else {
        println!(
            "device: {}  {}x{}  {} frames  {} render hairs",
            ctx.info().name,
            w,
            h,
            args.frames,
            r.geometry().layout.hairs.len()
        );
        println!("{}", settled.describe());
        if let (Some(a), Some(b)) = (rss_first_mib, rss_last_mib) {
            println!("resident memory: {a:.1} MiB after the first frame, {b:.1} MiB after the last");
        }
        println!("| pass | frames | median ms | min ms | max ms |");
        println!("|---|---|---|---|---|");
        for s in &stats {
            println!(
                "| {} | {} | {:.3} | {:.3} | {:.3} |",
                s.name, s.frames, s.median_ms, s.min_ms, s.max_ms
            );
        }
        if args.isolate {
            isolated.print();
        }
        if args.print_graph {
            println!("\nframe graph (last frame):\n{}", r.graph().describe());
        }
    }
    Ok(())
}

/// The frames run pass by pass (`--isolate`), beside the whole frames' wall times.
#[derive(Default)]
struct Isolated {
    /// Wall time of each whole frame (ms).
    frame_wall_ms: Vec<f64>,
    /// Sum of the isolated passes' wall times of each isolated frame (ms).
    sum_wall_ms: Vec<f64>,
    /// Pass names in first-seen order.
    order: Vec<String>,
    /// Per pass: wall ms and GPU ms (where timed) of each isolated frame it ran in.
    wall: BTreeMap<String, Vec<f64>>,
    gpu: BTreeMap<String, Vec<f64>>,
}

impl Isolated {
    fn add(&mut self, passes: &[hair_engine::renderer::IsolatedPass]) {
        self.sum_wall_ms.push(passes.iter().map(|p| p.wall_ms).sum());
        for p in passes {
            if !self.order.contains(&p.name) {
                self.order.push(p.name.clone());
            }
            self.wall.entry(p.name.clone()).or_default().push(p.wall_ms);
            if let Some(g) = p.gpu_ms {
                self.gpu.entry(p.name.clone()).or_default().push(g);
            }
        }
    }

    /// Median isolated sum over the median whole frame, and whether it is within 10 %.
    fn check(&self) -> Option<(f64, f64, f64, bool)> {
        let frame = vk_core::profiler::median(&self.frame_wall_ms)?;
        let sum = vk_core::profiler::median(&self.sum_wall_ms)?;
        let ratio = sum / frame;
        Some((frame, sum, ratio, (ratio - 1.0).abs() <= 0.10))
    }

    /// Per pass in frame order: its isolated wall-clock times ([`summarise`]) and its GPU
    /// median where the profiler times it.
    fn rows(&self) -> Vec<(PassStats, Option<f64>)> {
        let gpu = summarise(&self.order, &self.gpu);
        summarise(&self.order, &self.wall)
            .into_iter()
            .map(|wall| {
                let g = gpu.iter().find(|g| g.name == wall.name).map(|g| g.median_ms);
                (wall, g)
            })
            .collect()
    }

    fn to_json(&self) -> serde_json::Value {
        let check = self.check();
        serde_json::json!({
            "passes": self.rows().iter().map(|(wall, gpu)| serde_json::json!({
                "name": wall.name,
                "frames": wall.frames,
                "wall_median_ms": wall.median_ms,
                "gpu_median_ms": gpu,
            })).collect::<Vec<_>>(),
            "sum_wall_median_ms": check.map(|c| c.1),
            "sum_over_frame_wall": check.map(|c| c.2),
            "within_10_percent": check.map(|c| c.3),
        })
    }

    fn print(&self) {
        println!("\nisolated passes (each in its own submission behind a fence):");
        println!("| pass | frames | wall median ms | GPU median ms |");
        println!("|---|---|---|---|");
        for (wall, gpu) in self.rows() {
            let gpu = gpu.map_or("-".to_string(), |g| format!("{g:.3}"));
            println!(
                "| {} | {} | {:.3} | {gpu} |",
                wall.name, wall.frames, wall.median_ms
            );
        }
        if let Some((frame, sum, ratio, ok)) = self.check() {
            println!(
                "check: isolated sum {sum:.2} ms against the whole frame's wall time {frame:.2} ms (medians): \
                 {ratio:.3}x, {} 10 %",
                if ok { "within" } else { "NOT within" }
            );
        }
    }
}

/// What was simulated before the measured frames.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ProfileSettle {
    /// The scene's `sim.settle_s`.
    pub scene_settle_s: f64,
    /// Seconds simulated after it until the hair came to rest (0 when not asked for).
    pub until_rest_s: f64,
    /// Whether the measured frames start from hair at rest; `None` when the simulation is off,
    /// the head moves or the wind blows (no rest to wait for), or `--moving` was given.
    pub at_rest: Option<bool>,
}

impl ProfileSettle {
    /// One line for the table output: what the frames measure.
    pub fn describe(&self) -> String {
        match self.at_rest {
            Some(true) => format!(
                "settled {:.1} s + {:.1} s until at rest: the frames measure a scene at rest (a \
                 settled frame skips the simulation and what follows it)",
                self.scene_settle_s, self.until_rest_s
            ),
            Some(false) => format!(
                "settled {:.1} s + {:.1} s without coming to rest: the frames measure moving hair",
                self.scene_settle_s, self.until_rest_s
            ),
            None => format!(
                "settled {:.1} s (sim.settle_s); the frames measure the hair as it moves",
                self.scene_settle_s
            ),
        }
    }
}

/// Settles for the scene's `sim.settle_s`, then, for a still scene, on until the hair is at
/// rest (at most [`hair_engine::scene::limits::SETTLE_S_MAX`] more, with progress): the first
/// command a user runs then measures what a settled frame costs, not the last seconds of the
/// hair falling. `moving` keeps the scene's settle alone.
fn settle_for_profile(r: &mut Renderer, settle_s: f64, moving: bool) -> anyhow::Result<ProfileSettle> {
    let mut out = ProfileSettle {
        scene_settle_s: settle_s,
        until_rest_s: 0.0,
        at_rest: None,
    };
    if !r.scene().sim.enabled {
        return Ok(out);
    }
    crate::progress::settle_with_bar(r, settle_s)?;
    if moving || !r.is_still() {
        return Ok(out);
    }
    let max_s = hair_engine::scene::limits::SETTLE_S_MAX;
    let bar = crate::progress::terminal_bar(
        (max_s * 10.0).round() as u64,
        "settling",
        "tenths of a second simulated",
    );
    let outcome = r.settle_until_rest(max_s, |t, speed| {
        bar.set_position((t * 10.0).round() as u64);
        bar.set_message(format!(
            "{t:.1} s simulated, max speed {speed:.1e} m/s (rest below {:.0e})",
            hair_engine::renderer::REST_SPEED_MPS
        ));
    })?;
    bar.finish_and_clear();
    out.until_rest_s = outcome.simulated_s;
    out.at_rest = Some(outcome.at_rest);
    Ok(out)
}

/// This process's resident set size, MiB (Linux `/proc/self/status`; `None` elsewhere).
pub fn resident_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_statistics() {
        let order = vec!["a".to_string(), "b".to_string()];
        let mut s = BTreeMap::new();
        s.insert("a".to_string(), vec![3.0, 1.0, 2.0]);
        s.insert("b".to_string(), vec![4.0, 1.0]);
        let st = summarise(&order, &s);
        assert_eq!((st[0].median_ms, st[0].min_ms, st[0].max_ms), (2.0, 1.0, 3.0));
        assert_eq!(st[1].median_ms, 2.5);
    }
}
