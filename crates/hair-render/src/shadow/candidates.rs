//! Shadow candidates against the exact transmittance, on grooms they were tuned on and on grooms
//! they were not: per candidate (the seed's 16 uniform slices, more slices, deep opacity maps,
//! the density volume at several slab counts and map sizes) the per-vertex error of tau against
//! [`super::reference`] at the scene's real extinction, and a banding measure.
//!
//! Banding. A sliced structure makes an error that repeats with the plane spacing along the
//! light: a strand just behind a plane sees a different share of its slab than one just in front.
//! [`banding_amplitude`] fits one sine per plane spacing to the per-vertex error against the
//! vertex's phase between planes (`fract(depth01 * planes)`) and reports its amplitude: a
//! structure whose error does not depend on where a vertex sits between planes scores the fit's
//! sampling noise ([`banding_noise`]), a banded one the amplitude of its bands. It is measured
//! at the seed's 16-plane spacing (the bands the issue saw) and at the candidate's own.
//!
//! The error is CPU-model error: the GPU builds match their CPU models (the volume to 5e-6 in
//! tau, `tests/tests/shadow_volume_gpu.rs`; the rasterised maps within their line-rule tolerance,
//! `shadow_gpu.rs`), so the models stand in for the devices here.

use super::osm_cpu::{transmittance, Lookup, OpacityFragments};
use super::reference::parallel_map;
use super::test_groom::TestGroom;
use super::volume_cpu::DensityVolume;
use super::{
    error_stats, reference_grid_at, BoundingSphere, ErrorStats, Light, LightFrame, OsmMethod, OsmParams,
    OsmSettings, ShadowError, Strands,
};

/// Plane count of the seed, at whose spacing every candidate's banding is also measured.
pub const SEED_PLANES: usize = 16;

/// The banding bar: the amplitude of the plane-periodic error, in tau. Bands of this amplitude
/// are at the edge of what shows on smooth hair (a 2 % ripple in the key light's shadow).
pub const BANDING_BAR: f64 = 0.02;

/// A groom under a light with its exact transmittance at sample vertices.
pub struct ShadowCase {
    /// Name for the tables.
    pub name: String,
    /// Whether the candidates' biases are chosen on it (the rest are held out).
    pub tuning: bool,
    /// The groom.
    pub groom: TestGroom,
    /// The key light.
    pub light: Light,
    /// Extinction per metre of chord (the scene's: opaque fibres of its strand width).
    pub kappa_per_m: f32,
    sphere: BoundingSphere,
    /// The sampled vertices (every vertex of a small groom, an even stride of a large one).
    samples: Vec<usize>,
    reference_tau: Vec<f64>,
    depth01: Vec<f32>,
}

impl ShadowCase {
    /// Measures the exact transmittance of `groom` at up to `max_samples` vertices (an even
    /// stride through the groom).
    pub fn new(
        name: &str,
        tuning: bool,
        groom: TestGroom,
        light: Light,
        kappa_per_m: f32,
        max_samples: usize,
    ) -> Result<Self, ShadowError> {
        let strands = Strands::new(&groom.positions, groom.vertices_per_hair, groom.radius_m)?;
        let count = groom.positions.len();
        let stride = count.div_ceil(max_samples.max(1)).max(1);
        let samples: Vec<usize> = (0..count).step_by(stride).collect();
        let reference = reference_grid_at(&strands, &light, None, &samples)?;
        let kappa = f64::from(kappa_per_m);
        let reference_tau = reference.iter().map(|s| s.transmittance(kappa)).collect();
        let sphere = BoundingSphere::of_strands(&strands);
        let frame = LightFrame::new(&light, &sphere)?;
        let depth01 = samples
            .iter()
            .map(|&v| frame.depth01(groom.positions[v]))
            .collect();
        Ok(Self {
            name: name.to_string(),
            tuning,
            groom,
            light,
            kappa_per_m,
            sphere,
            samples,
            reference_tau,
            depth01,
        })
    }

    /// Sampled vertices.
    pub fn sample_count(&self) -> usize {
        self.samples.len()
    }

    /// The exact tau at the samples.
    pub fn reference_tau(&self) -> &[f64] {
        &self.reference_tau
    }

    fn strands(&self) -> Strands<'_> {
        Strands::new(
            &self.groom.positions,
            self.groom.vertices_per_hair,
            self.groom.radius_m,
        )
        .unwrap_or_else(|_| unreachable!("validated at construction"))
    }

    /// The map parameters of `candidate` with a bias of `z_bias_planes` plane spacings.
    pub fn params(&self, candidate: &Candidate, z_bias_planes: f32) -> Result<OsmParams, ShadowError> {
        OsmParams::new(
            &self.light,
            &self.sphere,
            &OsmSettings {
                slices: candidate.planes,
                map_size: candidate.map_size,
                kappa_per_m: self.kappa_per_m,
                z_bias_m: 0.0,
                z_bias_planes,
                strand_radius_m: self.groom.radius_m,
                method: candidate.method,
            },
        )
    }

    /// Builds `candidate` once and looks it up at the samples for each bias.
    pub fn evaluate(&self, candidate: &Candidate, biases: &[f32]) -> Result<Vec<CandidateRow>, ShadowError> {
        let taus = self.taus(candidate, biases)?;
        biases
            .iter()
            .zip(&taus)
            .map(|(&bias, tau)| self.row(candidate, bias, tau))
            .collect()
    }

    /// `candidate`'s tau at the samples, one list per bias (one build).
    pub fn taus(&self, candidate: &Candidate, biases: &[f32]) -> Result<Vec<Vec<f64>>, ShadowError> {
        let strands = self.strands();
        let positions = &self.groom.positions;
        let first = self.params(candidate, biases.first().copied().unwrap_or(0.0))?;
        enum Built {
            Maps(OpacityFragments),
            Volume(DensityVolume),
        }
        let built = match candidate.method {
            OsmMethod::Volume => Built::Volume(DensityVolume::build(&strands, &first)?),
            _ => Built::Maps(OpacityFragments::rasterize(
                &strands,
                &strands.polyline_tangents(),
                &first,
            )?),
        };
        let mut out = Vec::with_capacity(biases.len());
        for &bias in biases {
            let params = self.params(candidate, bias)?;
            let lookup = Lookup::mirroring(&params);
            out.push(parallel_map(self.samples.len(), |i| {
                let p = positions[self.samples[i]];
                f64::from(match &built {
                    Built::Maps(maps) => transmittance(maps, None, &params, p, lookup),
                    Built::Volume(volume) => volume.transmittance(None, &params, p),
                })
            }));
        }
        Ok(out)
    }

    fn row(&self, candidate: &Candidate, bias: f32, tau: &[f64]) -> Result<CandidateRow, ShadowError> {
        let errors: Vec<f64> = tau.iter().zip(&self.reference_tau).map(|(a, r)| a - r).collect();
        let mean_abs = errors.iter().map(|e| e.abs()).sum::<f64>() / errors.len().max(1) as f64;
        Ok(CandidateRow {
            case: self.name.clone(),
            tuning: self.tuning,
            candidate: *candidate,
            z_bias_planes: bias,
            stats: error_stats(&self.reference_tau, tau)?,
            mean_abs,
            banding_seed: banding_amplitude(&errors, &self.depth01, SEED_PLANES),
            banding_own: banding_amplitude(&errors, &self.depth01, candidate.planes),
            banding_noise: banding_noise(&errors),
        })
    }
}

/// One shadow structure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    /// Name for the tables (`seed osm`, `osm`, `deep 0.5`, `volume`).
    pub label: &'static str,
    /// Planes (slabs for the volume).
    pub planes: usize,
    /// Map side, texels.
    pub map_size: usize,
    /// Where the planes sit.
    pub method: OsmMethod,
}

/// One candidate on one case at one bias.
#[derive(Debug, Clone, PartialEq)]
pub struct CandidateRow {
    /// The case's name.
    pub case: String,
    /// Whether the case is in the tuning set.
    pub tuning: bool,
    /// The candidate.
    pub candidate: Candidate,
    /// Its look-up bias, plane spacings.
    pub z_bias_planes: f32,
    /// Error of tau against the exact reference.
    pub stats: ErrorStats,
    /// Mean absolute error of tau.
    pub mean_abs: f64,
    /// [`banding_amplitude`] at the seed's plane spacing.
    pub banding_seed: f64,
    /// [`banding_amplitude`] at the candidate's own plane spacing.
    pub banding_own: f64,
    /// [`banding_noise`] of this row's errors: what a band-free structure scores.
    pub banding_noise: f64,
}

/// The amplitude of the error's component that repeats with the plane spacing: with the
/// phase `theta = 2 pi fract(depth01 * planes)` of each sample and its error `e` less the mean
/// error, `2 |mean(e exp(i theta))|` (the peak of the best-fitting sine of one period per
/// spacing). A constant or depth-smooth error scores its sampling noise, about `2 sigma /
/// sqrt(n)` ([`banding_noise`]); bands of amplitude `A` score `A`. 0 for no samples.
pub fn banding_amplitude(errors: &[f64], depth01: &[f32], planes: usize) -> f64 {
    let n = errors.len().min(depth01.len());
    if n == 0 {
        return 0.0;
    }
    let mean = errors[..n].iter().sum::<f64>() / n as f64;
    let (mut re, mut im) = (0.0_f64, 0.0_f64);
    for (&e, &d) in errors[..n].iter().zip(&depth01[..n]) {
        let x = f64::from(d) * planes as f64;
        let theta = std::f64::consts::TAU * (x - x.floor());
        re += (e - mean) * theta.cos();
        im += (e - mean) * theta.sin();
    }
    2.0 * (re * re + im * im).sqrt() / n as f64
}

/// The sampling noise of [`banding_amplitude`] for errors without bands: `2 sigma / sqrt(n)`.
pub fn banding_noise(errors: &[f64]) -> f64 {
    let n = errors.len();
    if n == 0 {
        return 0.0;
    }
    let mean = errors.iter().sum::<f64>() / n as f64;
    let var = errors.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / n as f64;
    2.0 * var.sqrt() / (n as f64).sqrt()
}

/// For each distinct candidate (label, planes, map), the bias with the lowest summed RMS over
/// the tuning cases' rows, of those in `rows`.
pub fn tuned_biases(rows: &[CandidateRow]) -> Vec<(Candidate, f32)> {
    let mut out: Vec<(Candidate, f32, f64)> = Vec::new();
    let mut keys: Vec<Candidate> = Vec::new();
    for r in rows {
        if !keys.contains(&r.candidate) {
            keys.push(r.candidate);
        }
    }
    for c in keys {
        let mut biases: Vec<f32> = rows
            .iter()
            .filter(|r| r.candidate == c)
            .map(|r| r.z_bias_planes)
            .collect();
        biases.sort_by(f32::total_cmp);
        biases.dedup();
        let best = biases
            .iter()
            .map(|&b| {
                let score: f64 = rows
                    .iter()
                    .filter(|r| r.tuning && r.candidate == c && r.z_bias_planes == b)
                    .map(|r| r.stats.rms)
                    .sum();
                (b, score)
            })
            .min_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((b, score)) = best {
            out.push((c, b, score));
        }
    }
    out.into_iter().map(|(c, b, _)| (c, b)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    /// An error that repeats with the plane spacing scores its amplitude; a constant or a
    /// depth-smooth error of the same size scores (near) nothing: the measure tells banded from
    /// smooth.
    #[test]
    fn banding_amplitude_sees_slab_periodic_error_only() {
        let n = 20_000;
        let depth01: Vec<f32> = (0..n).map(|i| (i as f32 + 0.5) / n as f32).collect();
        let planes = 16;
        let banded: Vec<f64> = depth01
            .iter()
            .map(|&d| 0.05 * (std::f64::consts::TAU * f64::from(d) * planes as f64).sin())
            .collect();
        let a = banding_amplitude(&banded, &depth01, planes);
        assert!((a - 0.05).abs() < 1e-3, "{a}");
        // A saw-tooth of the same spacing (a slab's linear ramp) is seen too.
        let saw: Vec<f64> = depth01
            .iter()
            .map(|&d| 0.05 * ((f64::from(d) * planes as f64).fract() - 0.5))
            .collect();
        assert!(banding_amplitude(&saw, &depth01, planes) > 0.01);
        let offset = vec![0.05; n];
        assert!(banding_amplitude(&offset, &depth01, planes) < 1e-12);
        let ramp: Vec<f64> = depth01.iter().map(|&d| 0.1 * f64::from(d)).collect();
        let r = banding_amplitude(&ramp, &depth01, planes);
        assert!(r < 0.1 / planes as f64, "{r}");
        // Seen at another spacing, the 16-plane bands average out.
        assert!(banding_amplitude(&banded, &depth01, 7) < 0.005);
        // Noise without bands scores about banding_noise.
        let mut state = 1_u64;
        let noise: Vec<f64> = (0..n)
            .map(|_| {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                ((state >> 11) as f64 / (1_u64 << 53) as f64 - 0.5) * 0.6
            })
            .collect();
        let score = banding_amplitude(&noise, &depth01, planes);
        assert!(
            score < 3.0 * banding_noise(&noise),
            "{score} {}",
            banding_noise(&noise)
        );
    }

    #[test]
    fn sampled_reference_is_the_full_reference_at_those_vertices() {
        use super::super::reference_grid;
        use super::super::test_groom::draped_sphere_groom;
        let groom = draped_sphere_groom(60, 8, 7);
        let light = Light::Directional {
            toward_light: Vec3::new(0.3, 1.0, 0.5),
        };
        let case = ShadowCase::new("t", true, groom.clone(), light, 800.0, 100).unwrap();
        let strands = Strands::new(&groom.positions, 8, groom.radius_m).unwrap();
        let full = reference_grid(&strands, &light, None).unwrap();
        assert_eq!(case.sample_count(), 96);
        for (i, &v) in case.samples.iter().enumerate() {
            assert_eq!(case.reference_tau()[i], full[v].transmittance(800.0));
        }
        let bad = reference_grid_at(&strands, &light, None, &[480]);
        assert!(bad.is_err());
    }
}
