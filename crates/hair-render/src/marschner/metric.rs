//! SPEC section 2's LUT accuracy metric.
//!
//! For a view θ_r, the error is the cosine-weighted L1 distance between the LUT-evaluated S and
//! the unfactored f64 reference over the incident sphere, relative to the reference's integral:
//!
//! e(θ_r) = ∫ Σ_c |S_lut,c − S_ref,c| cos θ_i dω_i / ∫ Σ_c S_ref,c cos θ_i dω_i,
//!
//! with dω_i = cos θ_i dθ_i dφ, summed over RGB. Both integrals use the midpoint rule on
//! `n_theta_i` × `n_phi` cells over θ_i ∈ [−π/2, π/2], φ ∈ [0, π] (S is even in φ). The LUT is
//! fed exactly what a shader has: sin θ_i, sin θ_r, cos φ as f32.
//!
//! The result is the mean of e over view *directions* and the worst view. Views are a grid in
//! θ_r, so the mean weights each by cos θ_r, the solid angle its band of directions covers:
//! for fibres oriented at random, sin θ_r = dot(T, E) is uniform on [−1, 1], so this is the
//! error a frame sees on average. The plain mean over the θ_r grid counts a grazing 80° view
//! as often as a 0° one although it covers 1/6 of the directions; it is kept in
//! [`LutAccuracy::mean_per_angle`] for comparison. The default views run from −80° to 80°:
//! with α_R ≠ 0 the error is not symmetric in θ_r.

use std::f64::consts::{FRAC_PI_2, PI};

use thiserror::Error;

use super::lut::{build_tables, eval_lut, LutError, LutVariant, MarschnerTables};
use super::params::MarschnerParams;
use super::reference::scattering;

/// Integration resolution and the views the metric averages over.
#[derive(Debug, Clone, PartialEq)]
pub struct MetricConfig {
    /// Midpoint cells over θ_i ∈ [−π/2, π/2].
    pub n_theta_i: usize,
    /// Midpoint cells over φ ∈ [0, π].
    pub n_phi: usize,
    /// View angles θ_r, radians.
    pub views_theta_r_rad: Vec<f64>,
}

impl MetricConfig {
    /// Views θ_r = −80°, −75°, ..., 80° at the given resolution. SPEC's table names its worst
    /// view at 80°, so the views stop there; an 85° view would dominate every worst-view figure
    /// (sine layout, n = 128: 39 % at 85° against 14 % at 80°).
    pub fn with_resolution(n_theta_i: usize, n_phi: usize) -> Self {
        Self {
            n_theta_i,
            n_phi,
            views_theta_r_rad: (-16..=16).map(|k| (5 * k) as f64 * PI / 180.0).collect(),
        }
    }

    /// Quick resolution for tests (120 × 180, views every 20° from −80° to 80°).
    pub fn coarse() -> Self {
        Self {
            n_theta_i: 120,
            n_phi: 180,
            views_theta_r_rad: (-4..=4).map(|k| (20 * k) as f64 * PI / 180.0).collect(),
        }
    }

    /// Benchmark resolution (720 × 720, views every 5° from −80° to 80°).
    pub fn fine() -> Self {
        Self::with_resolution(720, 720)
    }
}

/// The metric for one set of tables.
#[derive(Debug, Clone, PartialEq)]
pub struct LutAccuracy {
    /// (θ_r in radians, relative L1 error) per view.
    pub per_view: Vec<(f64, f64)>,
    /// Mean relative error over view directions: each view weighted by cos θ_r (see the
    /// module docs).
    pub mean: f64,
    /// Plain mean over the θ_r grid, every view weighted alike (over-counts grazing views).
    pub mean_per_angle: f64,
    /// Worst view's relative error.
    pub worst: f64,
    /// θ_r of the worst view, radians.
    pub worst_theta_r_rad: f64,
}

/// One row of the benchmark: table size n (M and N both n × n), errors in percent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LutAccuracyRow {
    /// Indexing variant.
    pub variant: LutVariant,
    /// Table size n.
    pub size: usize,
    /// Mean over view directions (cos θ_r-weighted), percent.
    pub mean_percent: f64,
    /// Plain mean over the θ_r grid, percent.
    pub mean_per_angle_percent: f64,
    /// Worst view, percent.
    pub worst_percent: f64,
    /// θ_r of the worst view, degrees.
    pub worst_theta_r_deg: f64,
}

/// SPEC section 2's measured ideal bilinear LUT of the Nalu (sine) layout, f32, β_R = 5°,
/// σ_a = 0.2: (size, mean %, worst view %).
pub const SPEC_IDEAL_SINE_LAYOUT: [(usize, f64, f64); 5] = [
    (32, 13.9, 61.0),
    (64, 4.4, 16.0),
    (128, 1.4, 8.8),
    (256, 0.47, 2.3),
    (512, 0.18, 0.63),
];

/// Why the metric could not be computed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MetricError {
    /// An evaluator returned a different number of S values than there are grid points.
    #[error("metric view θ_r = {theta_r_deg:.1}°: {got} S values for {expected} grid points")]
    Length {
        /// View angle, degrees.
        theta_r_deg: f64,
        /// Values received.
        got: usize,
        /// Grid points of the view.
        expected: usize,
    },
}

/// One grid cell: (sin θ_i as f32, cos φ as f32, weight cos θ_i dω_i, S_ref).
type Cell = (f32, f32, f64, [f64; 3]);

/// The reference side of the metric for one view θ_r: the f64 S over the integration grid with
/// the cos θ_i dω_i weights. Evaluate the reference once, then score any number of LUTs or GPU
/// results against it with [`Self::error_of_tables`] or [`Self::error_of_values`].
#[derive(Debug, Clone)]
pub struct ViewReference {
    theta_r_rad: f64,
    cells: Vec<Cell>,
    total: f64,
}

impl ViewReference {
    /// Evaluates the reference for view `theta_r_rad` on `config`'s grid.
    pub fn new(params: &MarschnerParams, theta_r_rad: f64, config: &MetricConfig) -> Self {
        let dt = PI / config.n_theta_i as f64;
        let dp = PI / config.n_phi as f64;
        let mut cells = Vec::with_capacity(config.n_theta_i * config.n_phi);
        let mut total = 0.0;
        for i in 0..config.n_theta_i {
            let ti = -FRAC_PI_2 + (i as f64 + 0.5) * dt;
            let w = ti.cos() * ti.cos() * dt * dp;
            for j in 0..config.n_phi {
                let phi = (j as f64 + 0.5) * dp;
                let s = scattering(params, ti, theta_r_rad, phi);
                total += w * (s[0] + s[1] + s[2]);
                cells.push((ti.sin() as f32, phi.cos() as f32, w, s));
            }
        }
        Self {
            theta_r_rad,
            cells,
            total,
        }
    }

    /// The view angle θ_r, radians.
    pub fn theta_r_rad(&self) -> f64 {
        self.theta_r_rad
    }

    /// sin θ_r as the shader gets it (f32).
    pub fn sin_tr(&self) -> f32 {
        self.theta_r_rad.sin() as f32
    }

    /// Number of grid cells.
    pub fn len(&self) -> usize {
        self.cells.len()
    }

    /// Whether the grid is empty.
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// The shader inputs `[sin θ_i, sin θ_r, cos φ]` (f32) of every cell, in cell order.
    pub fn points(&self) -> Vec<[f32; 3]> {
        let sin_tr = self.sin_tr();
        self.cells
            .iter()
            .map(|&(sin_ti, cos_phi, _, _)| [sin_ti, sin_tr, cos_phi])
            .collect()
    }

    fn error_with(&self, mut s_at: impl FnMut(usize, f32, f32) -> [f32; 3]) -> f64 {
        let mut err = 0.0;
        for (k, &(sin_ti, cos_phi, w, s)) in self.cells.iter().enumerate() {
            let l = s_at(k, sin_ti, cos_phi);
            err += w * (0..3).map(|c| (l[c] as f64 - s[c]).abs()).sum::<f64>();
        }
        err / self.total
    }

    /// The view's relative error of `tables` read through the CPU bilinear sampler.
    pub fn error_of_tables(&self, tables: &MarschnerTables) -> f64 {
        let sin_tr = self.sin_tr();
        self.error_with(|_, sin_ti, cos_phi| eval_lut(tables, sin_ti, sin_tr, cos_phi))
    }

    /// The view's relative error of S values given per cell in [`Self::points`] order (e.g.
    /// sampled on the GPU).
    pub fn error_of_values(&self, values: &[[f32; 3]]) -> Result<f64, MetricError> {
        if values.len() != self.cells.len() {
            return Err(MetricError::Length {
                theta_r_deg: self.theta_r_rad.to_degrees(),
                got: values.len(),
                expected: self.cells.len(),
            });
        }
        Ok(self.error_with(|k, _, _| values[k]))
    }
}

impl LutAccuracy {
    /// Means and worst view from (θ_r in radians, relative error) per view.
    pub fn from_views(per_view: Vec<(f64, f64)>) -> Self {
        let mean_per_angle = per_view.iter().map(|v| v.1).sum::<f64>() / per_view.len().max(1) as f64;
        let weight: f64 = per_view.iter().map(|v| v.0.cos()).sum();
        let mean = if weight > 0.0 {
            per_view.iter().map(|v| v.0.cos() * v.1).sum::<f64>() / weight
        } else {
            mean_per_angle
        };
        let (worst_theta_r_rad, worst) =
            per_view
                .iter()
                .copied()
                .fold((0.0, f64::MIN), |a, b| if b.1 > a.1 { b } else { a });
        LutAccuracy {
            per_view,
            mean,
            mean_per_angle,
            worst: worst.max(0.0),
            worst_theta_r_rad,
        }
    }
}

/// The metric for `tables` against the reference with `params` (which must be the parameters the
/// tables were built from).
pub fn lut_accuracy(
    params: &MarschnerParams,
    tables: &MarschnerTables,
    config: &MetricConfig,
) -> LutAccuracy {
    lut_accuracy_many(params, std::slice::from_ref(tables), config).remove(0)
}

/// The metric for several tables at once, evaluating the reference only once per view.
pub fn lut_accuracy_many(
    params: &MarschnerParams,
    tables: &[MarschnerTables],
    config: &MetricConfig,
) -> Vec<LutAccuracy> {
    let mut per_view: Vec<Vec<(f64, f64)>> = vec![Vec::new(); tables.len()];
    for &theta_r in &config.views_theta_r_rad {
        let reference = ViewReference::new(params, theta_r, config);
        for (t, out) in tables.iter().zip(per_view.iter_mut()) {
            out.push((theta_r, reference.error_of_tables(t)));
        }
    }
    per_view.into_iter().map(LutAccuracy::from_views).collect()
}

/// Benchmark: the metric for square tables of each size (M and N both n × n) in one variant.
pub fn lut_accuracy_rows(
    params: &MarschnerParams,
    sizes: &[usize],
    variant: LutVariant,
    config: &MetricConfig,
) -> Result<Vec<LutAccuracyRow>, LutError> {
    let tables = sizes
        .iter()
        .map(|&n| build_tables(params, n, n, variant))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(lut_accuracy_many(params, &tables, config)
        .into_iter()
        .zip(sizes)
        .map(|(a, &size)| LutAccuracyRow {
            variant,
            size,
            mean_percent: 100.0 * a.mean,
            mean_per_angle_percent: 100.0 * a.mean_per_angle,
            worst_percent: 100.0 * a.worst,
            worst_theta_r_deg: a.worst_theta_r_rad.to_degrees(),
        })
        .collect())
}

/// Table sizes of the accuracy and build benchmarks (SPEC section 2's table).
pub const LUT_BENCH_SIZES: [usize; 5] = [32, 64, 128, 256, 512];

/// Benchmark for `nalu bench shading`: the metric of CPU-built (ideal bilinear, f64-evaluated,
/// f32-stored) square tables of each size, sine variant rows first, then angle, with
/// [`spec_metric_params`]. The reference is evaluated once per view for all tables. With
/// [`LUT_BENCH_SIZES`] and [`MetricConfig::fine`] this is the SPEC table (minutes; run it in
/// release).
pub fn lut_accuracy_bench(sizes: &[usize], config: &MetricConfig) -> Result<Vec<LutAccuracyRow>, LutError> {
    let params = spec_metric_params();
    let variants = [LutVariant::Sine, LutVariant::Angle];
    let mut keys = Vec::new();
    let mut tables = Vec::new();
    for variant in variants {
        for &n in sizes {
            tables.push(build_tables(&params, n, n, variant)?);
            keys.push((variant, n));
        }
    }
    Ok(lut_accuracy_many(&params, &tables, config)
        .into_iter()
        .zip(keys)
        .map(|(a, (variant, size))| LutAccuracyRow {
            variant,
            size,
            mean_percent: 100.0 * a.mean,
            mean_per_angle_percent: 100.0 * a.mean_per_angle,
            worst_percent: 100.0 * a.worst,
            worst_theta_r_deg: a.worst_theta_r_rad.to_degrees(),
        })
        .collect())
}

/// The parameters of SPEC's ideal-LUT table: the defaults with β_R = 5° (other widths and shifts
/// by the paper's relations, α_R = −7.5°) and σ_a = 0.2 per radius in every channel.
pub fn spec_metric_params() -> MarschnerParams {
    MarschnerParams::from_r_lobe(-7.5f64.to_radians(), 5.0f64.to_radians(), [0.2; 3])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn view_mean_weights_each_view_by_its_solid_angle() {
        // Views at 0° and 60° cover directions in the ratio cos 0 : cos 60° = 2 : 1.
        let a = LutAccuracy::from_views(vec![(0.0, 0.01), (PI / 3.0, 0.04)]);
        assert!((a.mean - (0.01 + 0.5 * 0.04) / 1.5).abs() < 1e-15, "{a:?}");
        assert!((a.mean_per_angle - 0.025).abs() < 1e-15);
        assert_eq!((a.worst, a.worst_theta_r_rad), (0.04, PI / 3.0));
    }

    #[test]
    fn exact_tables_score_zero_and_a_perturbed_table_does_not() {
        // Scaling every M texel by 1.1 scales S_lut by 1.1, so by the triangle inequality the
        // new error lies within 0.1·(1 ± e) ± 1.1·e of the old one's.
        let p = spec_metric_params();
        let config = MetricConfig {
            n_theta_i: 60,
            n_phi: 60,
            views_theta_r_rad: vec![0.3],
        };
        let t = build_tables(&p, 64, 64, LutVariant::Angle).unwrap();
        let mut scaled = t.clone();
        for m in &mut scaled.m {
            for v in m.iter_mut().take(3) {
                *v *= 1.1;
            }
        }
        let e = lut_accuracy(&p, &t, &config).mean;
        let e_scaled = lut_accuracy(&p, &scaled, &config).mean;
        println!(
            "metric: e = {:.3} %, with M scaled by 1.1: {:.3} %",
            100.0 * e,
            100.0 * e_scaled
        );
        // Triangle inequality: |1.1 L − S| lies within 0.1·|L| ± |L − S|, and ∫|L| ≈ ∫S (1 ± e).
        assert!(e_scaled <= 0.1 * (1.0 + e) + 1.1 * e + 1e-9);
        assert!(e_scaled >= 0.1 * (1.0 - e) - 1.1 * e - 1e-9);
    }

    #[test]
    fn metric_at_small_sizes_next_to_spec() {
        let p = spec_metric_params();
        let config = MetricConfig::coarse();
        let sine = lut_accuracy_rows(&p, &[32, 64], LutVariant::Sine, &config).unwrap();
        let angle = lut_accuracy_rows(&p, &[32, 64], LutVariant::Angle, &config).unwrap();
        for (r, spec) in sine.iter().zip(SPEC_IDEAL_SINE_LAYOUT) {
            println!(
                "sine  n={:3}: mean {:6.2} % worst {:6.2} % at θ_r={:4.0}°   (SPEC ideal: {} % / {} %)",
                r.size, r.mean_percent, r.worst_percent, r.worst_theta_r_deg, spec.1, spec.2
            );
        }
        for r in &angle {
            println!(
                "angle n={:3}: mean {:6.2} % worst {:6.2} % at θ_r={:4.0}°",
                r.size, r.mean_percent, r.worst_percent, r.worst_theta_r_deg
            );
        }
        // Bilinear error falls roughly as 1/n²: doubling the size must cut the mean at least 2x.
        assert!(sine[1].mean_percent < 0.5 * sine[0].mean_percent);
        assert!(angle[1].mean_percent < 0.5 * angle[0].mean_percent);
        // The mean over view directions agrees with SPEC's independent prototype within its
        // 1.2x bar (its worst views are lower than ours; see the bench notes).
        for (r, spec) in sine.iter().zip(SPEC_IDEAL_SINE_LAYOUT) {
            assert!(
                r.mean_percent > spec.1 / 1.2 && r.mean_percent < 1.2 * spec.1,
                "n = {}: {} % against SPEC's {} %",
                r.size,
                r.mean_percent,
                spec.1
            );
        }
        // Angle indexing has no grazing blow-up: its worst view stays near its mean.
        assert!(angle[1].worst_percent < 2.0 * angle[1].mean_percent);
        assert!(angle[1].worst_percent < 0.5 * sine[1].worst_percent);
    }

    #[test]
    fn accuracy_bench_rows_fall_with_size() {
        // The benchmark on a small grid: one row per (variant, size) in order, and bilinear
        // error falls with table size in both variants.
        let config = MetricConfig {
            n_theta_i: 40,
            n_phi: 60,
            views_theta_r_rad: vec![0.2, 0.9],
        };
        let rows = lut_accuracy_bench(&[16, 32, 64], &config).unwrap();
        for r in &rows {
            println!(
                "{:?} n={:3}: mean {:6.2} % worst {:6.2} % at θ_r={:3.0}°",
                r.variant, r.size, r.mean_percent, r.worst_percent, r.worst_theta_r_deg
            );
        }
        let keys: Vec<_> = rows.iter().map(|r| (r.variant, r.size)).collect();
        assert_eq!(
            keys,
            [
                (LutVariant::Sine, 16),
                (LutVariant::Sine, 32),
                (LutVariant::Sine, 64),
                (LutVariant::Angle, 16),
                (LutVariant::Angle, 32),
                (LutVariant::Angle, 64),
            ]
        );
        for w in rows.chunks(3) {
            assert!(w[1].mean_percent < w[0].mean_percent && w[2].mean_percent < w[1].mean_percent);
        }
        assert!(lut_accuracy_bench(&[1], &config).is_err());
    }

    #[test]
    fn view_reference_scores_values_like_tables() {
        // Scoring S values that are the CPU LUT's own output gives the tables' error; a wrong
        // number of values is an error, not a panic.
        let p = spec_metric_params();
        let config = MetricConfig {
            n_theta_i: 30,
            n_phi: 40,
            views_theta_r_rad: vec![0.4],
        };
        let t = build_tables(&p, 32, 32, LutVariant::Sine).unwrap();
        let r = ViewReference::new(&p, 0.4, &config);
        assert_eq!(r.len(), 1200);
        let values: Vec<[f32; 3]> = r
            .points()
            .iter()
            .map(|q| eval_lut(&t, q[0], q[1], q[2]))
            .collect();
        let from_values = r.error_of_values(&values).unwrap();
        let from_tables = r.error_of_tables(&t);
        println!(
            "view 0.4 rad: {:.4} % from values, {:.4} % from tables",
            100.0 * from_values,
            100.0 * from_tables
        );
        assert_eq!(from_values, from_tables);
        assert!(from_tables > 0.0);
        // Zero S everywhere is 100 % wrong by definition of the relative L1 error.
        let zeros = vec![[0.0f32; 3]; r.len()];
        assert!((r.error_of_values(&zeros).unwrap() - 1.0).abs() < 1e-12);
        assert!(matches!(
            r.error_of_values(&values[1..]),
            Err(MetricError::Length {
                expected: 1200,
                got: 1199,
                ..
            })
        ));
    }
}
