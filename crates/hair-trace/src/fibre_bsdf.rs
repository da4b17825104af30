//! The fibre's scattering for the tracer: the engine's pinned f64 Marschner function
//! (`hair_render::marschner::reference::scattering`), evaluated exactly, and a sampler for it.
//!
//! Radiance leaving a fibre toward `wo` is `L_o = ∫ S(wi, wo) L_i(wi) cos θ_i dω_i` (θ_i the
//! angle of `wi` to the fibre's normal plane), the radiometry the engine's shader uses
//! (`S * cos_ti`). The sampler draws from a mixture with a closed-form density:
//!
//! - a table per view angle θ_r (2-degree bins): the luminance of `S cos θ_i` integrated over
//!   (θ_i, |φ|) cells at the bin's centre, drawn cell by cell and uniformly inside a cell;
//! - a uniform-sphere part, so the density is positive wherever S is and the estimator is
//!   unbiased whatever the table misses (lobes narrower than a cell, the view inside a bin).
//!
//! A fixed proposal (Gaussian lobes in θ_i, simple azimuths) had a weight spread of 1.9 at
//! θ_r = 80 degrees and 3.6 at 88 (S's 1/cos²θ_D and the Bravais indices reshape the lobes
//! there); the table keeps it near the cells' own variation.

use std::f64::consts::PI;

use glam::DVec3;
use hair_render::marschner::curves::luminance;
use hair_render::marschner::params::MarschnerParams;
use hair_render::marschner::reference::{directional_albedo, scattering, scattering_from_dots};

/// Share of the uniform-sphere part of the sampling mixture.
pub const UNIFORM_SHARE: f64 = 0.1;

/// View-angle bins of the sampling table, over θ_r in [−π/2, π/2].
const TABLE_VIEW_BINS: usize = 90;
/// θ_i cells of the sampling table, over [−π/2, π/2].
const TABLE_THETA_CELLS: usize = 96;
/// |φ| cells of the sampling table, over [0, π].
const TABLE_PHI_CELLS: usize = 48;

/// θ_r (degrees) of the albedo table of [`FibreBsdf::normalised`]: every degree, and every
/// 0.05 degree within 2 degrees of grazing, where the albedo turns sharply (0.70 at 85.6
/// degrees, 0.80 at 89.5).
fn albedo_table_degrees() -> Vec<f64> {
    let mut deg: Vec<f64> = (0..=180).map(|k| k as f64 - 90.0).collect();
    for k in 1..40 {
        let d = 88.0 + 0.05 * k as f64;
        deg.push(d);
        deg.push(-d);
    }
    deg.sort_by(f64::total_cmp);
    deg
}

/// Per view bin: cumulative probabilities of the θ_i rows, and within each row of its |φ|
/// cells; the probability of each cell.
#[derive(Debug, Clone)]
struct SamplingTable {
    row_cdf: Vec<f64>,
    cell_cdf: Vec<f64>,
    cell_p: Vec<f64>,
}

impl SamplingTable {
    fn new(params: &MarschnerParams) -> Self {
        let (nv, nt, np) = (TABLE_VIEW_BINS, TABLE_THETA_CELLS, TABLE_PHI_CELLS);
        let mut row_cdf = Vec::with_capacity(nv * (nt + 1));
        let mut cell_cdf = Vec::with_capacity(nv * nt * (np + 1));
        let mut cell_p = Vec::with_capacity(nv * nt * np);
        for view in 0..nv {
            let theta_r = -PI / 2.0 + (view as f64 + 0.5) * PI / nv as f64;
            let mut w = vec![0.0; nt * np];
            for i in 0..nt {
                let ti = -PI / 2.0 + (i as f64 + 0.5) * PI / nt as f64;
                for j in 0..np {
                    let phi = (j as f64 + 0.5) * PI / np as f64;
                    // S cos θ_i per solid angle, times cos θ_i for dω = cos θ_i dθ dφ.
                    w[i * np + j] =
                        luminance(scattering(params, ti, theta_r, phi)).max(0.0) * ti.cos() * ti.cos();
                }
            }
            let total: f64 = w.iter().sum::<f64>().max(1e-300);
            let mut acc = 0.0;
            row_cdf.push(0.0);
            for i in 0..nt {
                let row: f64 = w[i * np..(i + 1) * np].iter().sum();
                let mut racc = 0.0;
                cell_cdf.push(0.0);
                for j in 0..np {
                    racc += w[i * np + j];
                    cell_cdf.push(if row > 0.0 {
                        racc / row
                    } else {
                        (j + 1) as f64 / np as f64
                    });
                    cell_p.push(w[i * np + j] / total);
                }
                acc += row / total;
                row_cdf.push(acc);
            }
        }
        Self {
            row_cdf,
            cell_cdf,
            cell_p,
        }
    }

    fn view_bin(theta_r: f64) -> usize {
        (((theta_r + PI / 2.0) / PI * TABLE_VIEW_BINS as f64) as usize).min(TABLE_VIEW_BINS - 1)
    }

    /// Density per unit (θ_i, φ) with φ over [−π, π].
    fn density(&self, theta_r: f64, theta_i: f64, phi_abs: f64) -> f64 {
        let (nt, np) = (TABLE_THETA_CELLS, TABLE_PHI_CELLS);
        let i = (((theta_i + PI / 2.0) / PI * nt as f64) as usize).min(nt - 1);
        let j = ((phi_abs / PI * np as f64) as usize).min(np - 1);
        let p = self.cell_p[(Self::view_bin(theta_r) * nt + i) * np + j];
        // A cell spans PI/nt in θ and PI/np in |φ|, so 2 PI/np in φ.
        p / ((PI / nt as f64) * (2.0 * PI / np as f64))
    }

    /// (θ_i, φ) from three uniforms.
    fn sample(&self, theta_r: f64, xi: [f64; 3]) -> (f64, f64) {
        let (nt, np) = (TABLE_THETA_CELLS, TABLE_PHI_CELLS);
        let v = Self::view_bin(theta_r);
        let rows = &self.row_cdf[v * (nt + 1)..(v + 1) * (nt + 1)];
        let i = (rows.partition_point(|&c| c <= xi[0]).max(1) - 1).min(nt - 1);
        let base = (v * nt + i) * (np + 1);
        let cells = &self.cell_cdf[base..base + np + 1];
        let u = xi[1];
        let j = (cells.partition_point(|&c| c <= u).max(1) - 1).min(np - 1);
        // Uniform inside the cell: reuse the remainders of the two draws.
        let fi = ((xi[0] - rows[i]) / (rows[i + 1] - rows[i]).max(1e-300)).clamp(0.0, 1.0);
        let fj = ((u - cells[j]) / (cells[j + 1] - cells[j]).max(1e-300)).clamp(0.0, 1.0);
        let theta_i = -PI / 2.0 + (i as f64 + fi) * PI / nt as f64;
        let phi_abs = (j as f64 + fj) * PI / np as f64;
        let phi = if xi[2] < 0.5 { phi_abs } else { -phi_abs };
        (theta_i, phi)
    }
}

/// The fibre BSDF of one material.
#[derive(Debug, Clone)]
pub struct FibreBsdf {
    params: MarschnerParams,
    table: SamplingTable,
    /// (θ_r rad, 1 / directional albedo per channel), increasing θ_r, when normalised.
    inverse_albedo: Option<Vec<(f64, [f64; 3])>>,
}

/// Angles of a pair of directions about a fibre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FibreAngles {
    /// sin θ_i = T · wi.
    pub sin_ti: f64,
    /// sin θ_r = T · wo.
    pub sin_tr: f64,
    /// cos φ of the two directions' projections on the normal plane (1 when either is along T).
    pub cos_phi: f64,
}

impl FibreAngles {
    /// The angles of `wi` (toward the light) and `wo` (toward the eye) about unit tangent `t`.
    pub fn new(t: DVec3, wi: DVec3, wo: DVec3) -> Self {
        let sin_ti = t.dot(wi).clamp(-1.0, 1.0);
        let sin_tr = t.dot(wo).clamp(-1.0, 1.0);
        let pi = wi - t * sin_ti;
        let po = wo - t * sin_tr;
        let norm = (pi.length_squared() * po.length_squared()).sqrt();
        let cos_phi = if norm > 1e-24 {
            (pi.dot(po) / norm).clamp(-1.0, 1.0)
        } else {
            1.0
        };
        Self {
            sin_ti,
            sin_tr,
            cos_phi,
        }
    }
}

/// Orthonormal frame about a fibre for a view direction: `u` the view's projection on the
/// normal plane, `v = t x u`.
fn azimuth_frame(t: DVec3, wo: DVec3) -> (DVec3, DVec3) {
    let po = wo - t * t.dot(wo);
    let u = if po.length_squared() > 1e-20 {
        po.normalize()
    } else {
        t.any_orthonormal_vector()
    };
    (u, t.cross(u))
}

impl FibreBsdf {
    /// The BSDF of `params` and its sampling table.
    pub fn new(params: &MarschnerParams) -> Self {
        Self {
            params: *params,
            table: SamplingTable::new(params),
            inverse_albedo: None,
        }
    }

    /// `params` divided by its own directional albedo (tabulated over θ_r, interpolated
    /// linearly): a fibre that scatters exactly all the light it receives when σ_a = 0, for the
    /// white furnace.
    pub fn normalised(params: &MarschnerParams) -> Self {
        let table = albedo_table_degrees()
            .into_iter()
            .map(|deg| {
                let theta_r = deg.to_radians();
                (
                    theta_r,
                    directional_albedo(params, theta_r, 90, 180).map(|a| 1.0 / a.max(1e-9)),
                )
            })
            .collect();
        Self {
            inverse_albedo: Some(table),
            ..Self::new(params)
        }
    }

    /// The Marschner parameters.
    pub fn params(&self) -> &MarschnerParams {
        &self.params
    }

    fn inverse_albedo(&self, sin_tr: f64) -> [f64; 3] {
        let Some(table) = &self.inverse_albedo else {
            return [1.0; 3];
        };
        let theta = sin_tr.clamp(-1.0, 1.0).asin();
        let i = table
            .partition_point(|(t, _)| *t <= theta)
            .clamp(1, table.len() - 1)
            - 1;
        let ((t0, a0), (t1, a1)) = (table[i], table[i + 1]);
        let f = ((theta - t0) / (t1 - t0)).clamp(0.0, 1.0);
        [0, 1, 2].map(|c| a0[c] * (1.0 - f) + a1[c] * f)
    }

    /// `S(wi, wo) cos θ_i`, RGB: radiance toward `wo` per unit irradiance-per-solid-angle from
    /// `wi`, for the fibre of unit tangent `t`.
    pub fn eval_cos(&self, t: DVec3, wi: DVec3, wo: DVec3) -> [f64; 3] {
        let a = FibreAngles::new(t, wi, wo);
        let s = scattering_from_dots(&self.params, a.sin_ti, a.sin_tr, a.cos_phi);
        let cos_ti = (1.0 - a.sin_ti * a.sin_ti).max(0.0).sqrt();
        let k = self.inverse_albedo(a.sin_tr);
        [0, 1, 2].map(|c| s[c] * cos_ti * k[c])
    }

    /// Density (per steradian) with which [`Self::sample`] draws `wi` given `wo`.
    pub fn pdf(&self, t: DVec3, wi: DVec3, wo: DVec3) -> f64 {
        let theta_i = t.dot(wi).clamp(-1.0, 1.0).asin();
        let theta_r = t.dot(wo).clamp(-1.0, 1.0).asin();
        let (u, v) = azimuth_frame(t, wo);
        let phi = wi.dot(v).atan2(wi.dot(u));
        let table = self.table.density(theta_r, theta_i, phi.abs()) / theta_i.cos().max(1e-12);
        UNIFORM_SHARE / (4.0 * PI) + (1.0 - UNIFORM_SHARE) * table
    }

    /// Draws an incident direction for view `wo` from four uniform numbers in [0, 1).
    pub fn sample(&self, t: DVec3, wo: DVec3, xi: [f64; 4]) -> Option<DVec3> {
        let (u, v) = azimuth_frame(t, wo);
        let (theta_i, phi) = if xi[0] < UNIFORM_SHARE {
            // Uniform sphere: sin θ uniform in [-1, 1].
            ((2.0 * xi[1] - 1.0).asin(), 2.0 * PI * xi[2] - PI)
        } else {
            let theta_r = t.dot(wo).clamp(-1.0, 1.0).asin();
            let x0 = (xi[0] - UNIFORM_SHARE) / (1.0 - UNIFORM_SHARE);
            self.table.sample(theta_r, [x0, xi[1], xi[2]])
        };
        let (s, c) = theta_i.sin_cos();
        Some((t * s + (u * phi.cos() + v * phi.sin()) * c).normalize())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn fibre() -> (DVec3, DVec3) {
        let t = DVec3::new(0.3, 0.9, -0.2).normalize();
        let wo = DVec3::new(0.8, -0.1, 0.5).normalize();
        (t, wo)
    }

    /// The sampler's density integrates to the share of draws that land on the sphere (at most
    /// 1), and a histogram of draws matches it: otherwise every weight S cos / pdf is wrong.
    #[test]
    fn density_matches_the_draws() {
        let bsdf = FibreBsdf::new(&MarschnerParams::default());
        let (t, wo) = fibre();
        let (u, v) = azimuth_frame(t, wo);
        // Quadrature of the density over the sphere in (θ, φ) cells that split the table's (exact
        // for the table part; the uniform part has the midpoint rule's 1e-6).
        let (nt, np) = (2 * TABLE_THETA_CELLS, 2 * TABLE_PHI_CELLS);
        let mut integral = 0.0;
        let mut cells = vec![0.0; nt * np];
        for i in 0..nt {
            let th = -PI / 2.0 + (i as f64 + 0.5) * PI / nt as f64;
            for j in 0..np {
                let ph = -PI + (j as f64 + 0.5) * 2.0 * PI / np as f64;
                let wi = t * th.sin() + (u * ph.cos() + v * ph.sin()) * th.cos();
                let d_omega = th.cos() * (PI / nt as f64) * (2.0 * PI / np as f64);
                let p = bsdf.pdf(t, wi, wo) * d_omega;
                cells[i * np + j] = p;
                integral += p;
            }
        }
        let mut rng = rand_pcg::Pcg64::seed_from_u64(11);
        let draws = 400_000;
        let mut counts = vec![0u32; nt * np];
        let mut landed = 0;
        for _ in 0..draws {
            let xi = [rng.gen(), rng.gen(), rng.gen(), rng.gen()];
            if let Some(wi) = bsdf.sample(t, wo, xi) {
                landed += 1;
                let th = t.dot(wi).clamp(-1.0, 1.0).asin();
                let ph = wi.dot(v).atan2(wi.dot(u));
                let i = (((th + PI / 2.0) / PI * nt as f64) as usize).min(nt - 1);
                let j = (((ph + PI) / (2.0 * PI) * np as f64) as usize).min(np - 1);
                counts[i * np + j] += 1;
            }
        }
        let landed_share = landed as f64 / draws as f64;
        println!("density integral {integral:.5}, share of draws on the sphere {landed_share:.5}");
        assert!(
            (integral - 1.0).abs() < 1e-5 && landed_share == 1.0,
            "{integral} {landed_share}"
        );
        // Coarse histogram (8 x 8 blocks of cells) against the density.
        let mut worst: f64 = 0.0;
        for bi in 0..nt / 8 {
            for bj in 0..np / 8 {
                let (mut expect, mut got) = (0.0, 0.0);
                for i in bi * 8..bi * 8 + 8 {
                    for j in bj * 8..bj * 8 + 8 {
                        expect += cells[i * np + j];
                        got += counts[i * np + j] as f64 / draws as f64;
                    }
                }
                let sigma = (expect / draws as f64).sqrt();
                worst = worst.max((got - expect).abs() / (sigma + 1e-7));
            }
        }
        println!("worst block deviation: {worst:.2} sigma");
        assert!(worst < 5.5, "draws and density disagree by {worst} sigma");
    }

    /// Importance-sampled estimate of the directional albedo against the quadrature.
    #[test]
    fn sampled_albedo_matches_quadrature() {
        let params = MarschnerParams::default();
        let bsdf = FibreBsdf::new(&params);
        let (t, wo) = fibre();
        let theta_r = t.dot(wo).asin();
        let expect = directional_albedo(&params, theta_r, 240, 480);
        let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
        let n = 200_000;
        let mut sum = [0.0; 3];
        for _ in 0..n {
            let xi = [rng.gen(), rng.gen(), rng.gen(), rng.gen()];
            if let Some(wi) = bsdf.sample(t, wo, xi) {
                let f = bsdf.eval_cos(t, wi, wo);
                let p = bsdf.pdf(t, wi, wo);
                for c in 0..3 {
                    sum[c] += f[c] / p;
                }
            }
        }
        for c in 0..3 {
            let got = sum[c] / n as f64;
            println!("channel {c}: sampled {got:.5}, quadrature {:.5}", expect[c]);
            assert!(
                (got - expect[c]).abs() < 0.01 * expect[c],
                "channel {c}: {got} vs {}",
                expect[c]
            );
        }
    }

    #[test]
    fn normalised_lossless_fibre_has_unit_albedo() {
        let params = MarschnerParams {
            sigma_a_per_radius: [0.0; 3],
            ..MarschnerParams::default()
        };
        let bsdf = FibreBsdf::normalised(&params);
        // Between the table's 1-degree points.
        for theta_r_deg in [-89.87_f64, -80.4, -33.3, 0.5, 21.7, 62.2, 85.6, 89.53] {
            let tr = theta_r_deg.to_radians();
            let raw = directional_albedo(&params, tr, 90, 180)[1];
            let k = bsdf.inverse_albedo(tr.sin())[1];
            println!("θ_r {theta_r_deg}°: albedo {raw:.4}, normalised {:.4}", raw * k);
            assert!((raw * k - 1.0).abs() < 4e-3, "θ_r {theta_r_deg}: {}", raw * k);
        }
    }
}
