//! The curve level of detail: which smooth samples a render hair keeps when its curve may stray
//! by a share of a pixel, the same samples for every hair (`interpolate.comp`'s sample map,
//! [`crate::interpolate::interpolate_ref_sampled`]).
//!
//! [`CurveLevels`] removes the samples one at a time, each time the one whose removal strays
//! least over every guide, so the levels are nested (a coarser level is a finer one less some
//! samples: a zoom adds or drops a sample, never reshuffles them) and dense where the groom
//! bends (at the roots, in curls) and sparse where it hangs straight. A uniform stride would
//! spend its samples alike on both: on the default groom the worst guide strays 2.9 mm at
//! stride 2, so a stride would buy nothing until a pixel is 6 mm wide.
//!
//! The error is parametric: sample `j` between kept samples `a` and `b` against the point
//! `(j - a) / (b - a)` along the chord (at least the distance to the chord). It is linear in the
//! curve, so a render hair's, a convex blend of three guides' samples, is at most the largest of
//! its guides': measuring the rest guides bounds every hair at rest, but for the tip offset's
//! turn with the hair (a few millimetres at the tip, turning as slowly as the hair does). A
//! moving groom bends otherwise; the levels stay those of its rest pose.

use crate::tessellate::SmoothVertex64;

/// The nested levels of one groom's curves.
#[derive(Clone, Debug, PartialEq)]
pub struct CurveLevels {
    /// Samples per smooth guide, `P`.
    pub points_per_hair: usize,
    /// Interior samples in the order they are removed.
    pub removal: Vec<u32>,
    /// After removing the first `k + 1` of them, the largest deviation so far (m; never
    /// decreasing).
    pub error_m: Vec<f64>,
}

/// The largest parametric deviation from the chord `a..b` of the samples between, over every
/// guide (`smooth` guide-major, `p` samples each).
fn chord_error(smooth: &[SmoothVertex64], guide_count: usize, p: usize, a: usize, b: usize) -> f64 {
    let mut worst = 0.0f64;
    for g in 0..guide_count {
        let curve = &smooth[g * p..(g + 1) * p];
        let (pa, pb) = (curve[a].position, curve[b].position);
        for (j, x) in curve.iter().enumerate().take(b).skip(a + 1) {
            let t = (j - a) as f64 / (b - a) as f64;
            worst = worst.max(x.position.distance(pa.lerp(pb, t)));
        }
    }
    worst
}

impl CurveLevels {
    /// The levels of `guide_count` smooth guides of `points_per_hair` samples (guide-major):
    /// greedy, the root and the tip always kept.
    pub fn new(smooth: &[SmoothVertex64], guide_count: usize, points_per_hair: usize) -> Self {
        let p = points_per_hair;
        let mut out = Self {
            points_per_hair: p,
            removal: Vec::new(),
            error_m: Vec::new(),
        };
        if p < 3 || guide_count == 0 || smooth.len() < guide_count * p {
            return out;
        }
        let mut kept: Vec<usize> = (0..p).collect();
        // What removing kept[k] (0 < k < len - 1) strays: its neighbours' chord.
        let cost = |kept: &[usize], k: usize| chord_error(smooth, guide_count, p, kept[k - 1], kept[k + 1]);
        let mut costs: Vec<f64> = (0..kept.len())
            .map(|k| {
                if k == 0 || k + 1 == kept.len() {
                    f64::INFINITY
                } else {
                    cost(&kept, k)
                }
            })
            .collect();
        let mut worst = 0.0f64;
        while kept.len() > 2 {
            let (k, &c) = costs
                .iter()
                .enumerate()
                .min_by(|a, b| a.1.total_cmp(b.1))
                .expect("at least three kept");
            worst = worst.max(c);
            out.removal.push(kept[k] as u32);
            out.error_m.push(worst);
            kept.remove(k);
            costs.remove(k);
            for n in [k - 1, k] {
                if n > 0 && n + 1 < kept.len() {
                    costs[n] = cost(&kept, n);
                }
            }
        }
        out
    }

    /// How many samples may go while the curves stray at most `tolerance_m`.
    pub fn removable(&self, tolerance_m: f64) -> usize {
        self.error_m.partition_point(|&e| e <= tolerance_m)
    }

    /// The samples kept once the first `removed` are gone, increasing (the sample map).
    pub fn kept(&self, removed: usize) -> Vec<u32> {
        let gone = &self.removal[..removed.min(self.removal.len())];
        (0..self.points_per_hair as u32)
            .filter(|j| !gone.contains(j))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    fn sample(position: DVec3) -> SmoothVertex64 {
        SmoothVertex64 {
            position,
            u: 0.0,
            tangent: DVec3::Y,
        }
    }

    #[test]
    fn a_straight_run_goes_first_and_a_bend_stays() {
        // One guide of 31 samples: straight down 20 samples, then a quarter circle of 5 cm
        // radius over the last 10 (9 degrees a sample).
        let mut smooth: Vec<SmoothVertex64> = (0..=20)
            .map(|j| sample(DVec3::new(0.0, -0.01 * j as f64, 0.0)))
            .collect();
        let r = 0.05;
        for k in 1..=10 {
            let a = k as f64 * 9f64.to_radians();
            smooth.push(sample(DVec3::new(r * (1.0 - a.cos()), -0.2 - r * a.sin(), 0.0)));
        }
        let levels = CurveLevels::new(&smooth, 1, 31);
        assert_eq!(levels.removal.len(), 29);
        assert!(levels.error_m.windows(2).all(|w| w[1] >= w[0]));
        // The straight run's 19 interior samples cost nothing and go first.
        let free = levels.removable(1e-12);
        assert!(free >= 19, "{free}");
        assert!(
            levels.removal[..19].iter().all(|&j| j < 20),
            "{:?}",
            &levels.removal[..19]
        );
        // Within a sagitta of the 9-degree step, r (1 - cos 9 deg), the arc keeps every other
        // sample at most; the kept samples always start at the root and end at the tip.
        let sagitta = r * (1.0 - 9f64.to_radians().cos());
        let kept = levels.kept(levels.removable(sagitta * 1.001));
        println!("kept within {sagitta:.2e} m: {kept:?}");
        assert_eq!((kept[0], *kept.last().unwrap()), (0, 30));
        assert!(kept.iter().filter(|&&j| j > 20).count() >= 4, "{kept:?}");
        assert!(kept.windows(2).all(|w| w[1] > w[0]));
        // Everything but the ends, at any tolerance; nothing at a negative one.
        assert_eq!(levels.kept(levels.removable(1.0)), vec![0, 30]);
        assert_eq!(levels.kept(levels.removable(-1.0)).len(), 31);
    }

    #[test]
    fn the_levels_are_nested_and_bound_the_error_they_report() {
        // Three guides of a helix of different pitch.
        let smooth: Vec<SmoothVertex64> = (0..3)
            .flat_map(|g| {
                (0..25).map(move |j| {
                    let a = j as f64 * 0.3 * (g + 1) as f64;
                    sample(DVec3::new(0.02 * a.cos(), -0.01 * j as f64, 0.02 * a.sin()))
                })
            })
            .collect();
        let levels = CurveLevels::new(&smooth, 3, 25);
        for removed in 0..=levels.removal.len() {
            let kept = levels.kept(removed);
            assert_eq!(kept.len(), 25 - removed);
            // The error of the kept samples, measured afresh, is what the levels report.
            let measured = kept
                .windows(2)
                .map(|w| chord_error(&smooth, 3, 25, w[0] as usize, w[1] as usize))
                .fold(0.0, f64::max);
            let reported = if removed == 0 {
                0.0
            } else {
                levels.error_m[removed - 1]
            };
            assert!(measured <= reported + 1e-15, "{removed}: {measured} > {reported}");
            if removed > 0 {
                let finer = levels.kept(removed - 1);
                assert!(kept.iter().all(|j| finer.contains(j)), "nested");
            }
        }
    }
}
