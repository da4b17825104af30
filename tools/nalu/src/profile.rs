//! `nalu profile`: per-pass GPU timestamps over N frames and the frame graph.

use crate::cli::ProfileArgs;
use crate::renderer::Renderer;
use crate::scene::Scene;
use anyhow::{bail, Context as _};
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
            if v.is_empty() {
                return None;
            }
            v.sort_by(f64::total_cmp);
            let median = if v.len() % 2 == 1 {
                v[v.len() / 2]
            } else {
                0.5 * (v[v.len() / 2 - 1] + v[v.len() / 2])
            };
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
    if args.frames == 0 {
        bail!("--frames must be at least 1");
    }
    let scene = match &args.scene {
        Some(p) => Scene::load(p)?,
        None => Scene::default(),
    };
    let ctx = Context::new(&ContextOptions::from_env()).context("creating the Vulkan context")?;
    let dt = scene.motion.dt_s;
    let settle = scene.sim.settle_s;
    let mut r = Renderer::new(&ctx, scene, args.width, args.height)?;
    if r.scene.sim.enabled {
        r.settle(settle)?;
    }
    let mut order: Vec<String> = Vec::new();
    let mut samples: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    for _ in 0..args.frames {
        let timings = r.frame(dt)?;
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
    let stats = summarise(&order, &samples);
    let (w, h) = r.size();
    if args.json {
        let doc = serde_json::json!({
            "device": ctx.info().name,
            "width": w,
            "height": h,
            "frames": args.frames,
            "hairs": r.geometry().layout.hairs.len(),
            "passes": stats,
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
        println!("| pass | frames | median ms | min ms | max ms |");
        println!("|---|---|---|---|---|");
        for s in &stats {
            println!(
                "| {} | {} | {:.3} | {:.3} | {:.3} |",
                s.name, s.frames, s.median_ms, s.min_ms, s.max_ms
            );
        }
        if args.print_graph {
            println!("\nframe graph (last frame):\n{}", r.graph().describe());
        }
    }
    Ok(())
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
