//! Unidirectional path tracing with next-event estimation of the key light.
//!
//! At every vertex the key light (a delta direction) is sampled explicitly through a shadow ray
//! that any fibre or triangle blocks (no opacity maps: fibres are opaque cylinders, and light
//! crossing the hair arrives through the paths that scatter through it). The uniform environment
//! is reached by BSDF-sampled rays that escape. Paths end only by Russian roulette (from the
//! fourth bounce, survival = the throughput's largest channel, at most 0.95): no bounce cap, so
//! the estimate is unbiased.

use std::sync::atomic::{AtomicUsize, Ordering};

use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use rayon::prelude::*;

use crate::accel::{Hit, SceneAccel, SkipSegments, Surface};
use crate::fibre_bsdf::FibreBsdf;
use crate::{TraceCamera, TraceError, TraceImage, TraceScene};

/// Bounce at which Russian roulette starts.
pub const ROULETTE_FROM_BOUNCE: u32 = 4;

/// Which light transport to compute.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Transport {
    /// Everything: single and multiple scattering between fibres and skin, environment light.
    Full,
    /// Only the key light scattered once at the first surface the camera sees (the engine's
    /// Marschner term with exact, opaque-fibre shadows): the check against the f64 chain.
    SingleScattering,
}

/// How to trace.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceSettings {
    /// Samples (camera paths) per pixel, jittered uniformly over the pixel (box filter).
    pub samples_per_pixel: u32,
    /// Light transport.
    pub transport: Transport,
    /// Random seed; a pixel's numbers depend only on it and the pixel, not on threads.
    pub seed: u64,
}

impl TraceSettings {
    fn validate(&self) -> Result<(), TraceError> {
        if self.samples_per_pixel == 0 || self.samples_per_pixel > 1 << 20 {
            return Err(TraceError::OutOfRange {
                what: "samples per pixel",
                value: self.samples_per_pixel.to_string(),
                range: "1..=1048576",
            });
        }
        Ok(())
    }
}

/// A scene ready to trace: its hierarchy and its fibre BSDF.
pub struct Tracer<'a> {
    scene: &'a TraceScene,
    accel: SceneAccel,
    bsdf: FibreBsdf,
}

/// Radiance of one camera path and whether its first hit was a fibre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathSample {
    /// Radiance, RGB.
    pub radiance: [f64; 3],
    /// The camera ray's first hit is a fibre.
    pub first_hit_fibre: bool,
    /// The camera ray's first hit is skin.
    pub first_hit_skin: bool,
}

impl<'a> Tracer<'a> {
    /// Validates `scene` and builds its hierarchy, with the material's own BSDF.
    pub fn new(scene: &'a TraceScene) -> Result<Self, TraceError> {
        scene.validate()?;
        Ok(Self::with_bsdf(scene, FibreBsdf::new(&scene.material)))
    }

    /// As [`Self::new`] with another fibre BSDF (the furnace's normalised one); `scene` must be
    /// valid.
    pub fn with_bsdf(scene: &'a TraceScene, bsdf: FibreBsdf) -> Self {
        Self {
            scene,
            accel: SceneAccel::new(scene),
            bsdf,
        }
    }

    /// The hierarchy.
    pub fn accel(&self) -> &SceneAccel {
        &self.accel
    }

    /// The image seen by `camera`, rows on every core; `progress(rows_done, rows)` after each
    /// row.
    pub fn render(
        &self,
        camera: &TraceCamera,
        settings: &TraceSettings,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<TraceImage, TraceError> {
        settings.validate()?;
        let (w, h) = (camera.width as usize, camera.height as usize);
        let done = AtomicUsize::new(0);
        let rows: Vec<Vec<([f32; 3], f32, f32)>> = (0..h)
            .into_par_iter()
            .map(|y| {
                let row = (0..w).map(|x| self.pixel(camera, settings, x, y)).collect();
                progress(done.fetch_add(1, Ordering::Relaxed) + 1, h);
                row
            })
            .collect();
        let mut image = TraceImage::new(camera.width, camera.height, settings.samples_per_pixel);
        for (y, row) in rows.into_iter().enumerate() {
            for (x, (rgb, cover, skin)) in row.into_iter().enumerate() {
                image.radiance[y * w + x] = rgb;
                image.hair_coverage[y * w + x] = cover;
                image.skin_coverage[y * w + x] = skin;
            }
        }
        Ok(image)
    }

    fn pixel(
        &self,
        camera: &TraceCamera,
        settings: &TraceSettings,
        x: usize,
        y: usize,
    ) -> ([f32; 3], f32, f32) {
        let index = (y * camera.width as usize + x) as u64;
        let mut rng = Pcg64::seed_from_u64(settings.seed ^ index.wrapping_mul(0x9E37_79B9_7F4A_7C15));
        let mut sum = [0.0; 3];
        let (mut fibre, mut skin) = (0u32, 0u32);
        for _ in 0..settings.samples_per_pixel {
            let dir = camera.direction(x as f64 + rng.gen::<f64>(), y as f64 + rng.gen::<f64>());
            let s = self.path(camera.eye_m, dir, settings.transport, &mut rng);
            for (acc, l) in sum.iter_mut().zip(s.radiance) {
                *acc += l;
            }
            fibre += s.first_hit_fibre as u32;
            skin += s.first_hit_skin as u32;
        }
        let n = settings.samples_per_pixel as f64;
        (
            sum.map(|s| (s / n) as f32),
            fibre as f32 / n as f32,
            skin as f32 / n as f32,
        )
    }

    /// Direct radiance of the key light toward `wo` from a fibre of tangent `tangent` at
    /// `point`, skipping `skip` in the shadow ray: `S cos θ_i E` if nothing blocks the light.
    pub fn direct_fibre(
        &self,
        point: DVec3,
        tangent: DVec3,
        wo: DVec3,
        skip: Option<SkipSegments>,
    ) -> [f64; 3] {
        let Some(light) = self.scene.light else {
            return [0.0; 3];
        };
        let f = self.bsdf.eval_cos(tangent, light.toward, wo);
        if f.iter().all(|&v| v <= 0.0) || self.accel.occluded(point, light.toward, f64::INFINITY, skip) {
            return [0.0; 3];
        }
        [0, 1, 2].map(|c| f[c] * light.irradiance[c])
    }

    fn direct_skin(&self, point: DVec3, normal: DVec3, a: [f64; 3]) -> [f64; 3] {
        let Some(light) = self.scene.light else {
            return [0.0; 3];
        };
        let cos = normal.dot(light.toward);
        if cos <= 0.0 || self.accel.occluded(point, light.toward, f64::INFINITY, None) {
            return [0.0; 3];
        }
        [0, 1, 2].map(|c| a[c] / std::f64::consts::PI * cos * light.irradiance[c])
    }

    /// One camera path from `origin` along unit `dir`.
    pub fn path(&self, origin: DVec3, dir: DVec3, transport: Transport, rng: &mut Pcg64) -> PathSample {
        let mut radiance = [0.0; 3];
        let mut throughput = [1.0; 3];
        let (mut origin, mut dir) = (origin, dir);
        let mut skip = None;
        let (mut first_hit_fibre, mut first_hit_skin) = (false, false);
        for bounce in 0u32.. {
            let Some(Hit { point, surface, .. }) = self.accel.closest_hit(origin, dir, skip) else {
                let sky = if bounce == 0 {
                    self.scene.background
                } else {
                    self.scene.environment
                };
                for c in 0..3 {
                    radiance[c] += throughput[c] * sky[c];
                }
                break;
            };
            let wo = -dir;
            let (direct, next) = match surface {
                Surface::Fibre {
                    hair,
                    segment,
                    tangent,
                } => {
                    first_hit_fibre |= bounce == 0;
                    let skip_here = SkipSegments::around(hair, segment);
                    let direct = self.direct_fibre(point, tangent, wo, Some(skip_here));
                    let next = (transport == Transport::Full)
                        .then(|| self.scatter_fibre(tangent, wo, rng))
                        .flatten()
                        .map(|(wi, weight)| (wi, weight, Some(skip_here), point));
                    (direct, next)
                }
                Surface::Skin {
                    normal,
                    triangle,
                    bary,
                } => {
                    first_hit_skin |= bounce == 0;
                    let n = if normal.dot(wo) >= 0.0 { normal } else { -normal };
                    let lifted = point + n * 1e-7;
                    let shading = &self.scene.skin_shading;
                    // The smooth normal on the viewer's side, as the raster interpolates it.
                    let ns = shading
                        .normal(triangle, bary)
                        .map_or(n, |s| if s.dot(n) >= 0.0 { s } else { -s });
                    let albedo = shading.albedo(triangle, bary, self.scene.skin_albedo);
                    let corners = &self.scene.skin_triangles[triangle as usize];
                    let shadow_from = shading.shadow_origin(triangle, bary, corners, point) + n * 1e-7;
                    let direct = self.direct_skin(shadow_from, ns, albedo);
                    let next = (transport == Transport::Full).then(|| {
                        let wi = cosine_hemisphere(n, rng.gen(), rng.gen());
                        (wi, albedo, None, lifted)
                    });
                    (direct, next)
                }
            };
            for c in 0..3 {
                radiance[c] += throughput[c] * direct[c];
            }
            let Some((wi, weight, next_skip, next_origin)) = next else {
                break;
            };
            for c in 0..3 {
                throughput[c] *= weight[c];
            }
            if bounce + 1 >= ROULETTE_FROM_BOUNCE {
                let survive = throughput.iter().cloned().fold(0.0, f64::max).min(0.95);
                if survive <= 0.0 || rng.gen::<f64>() >= survive {
                    break;
                }
                throughput = throughput.map(|t| t / survive);
            }
            origin = next_origin;
            dir = wi;
            skip = next_skip;
        }
        PathSample {
            radiance,
            first_hit_fibre,
            first_hit_skin,
        }
    }

    /// A BSDF-sampled direction and its weight `S cos / pdf`.
    fn scatter_fibre(&self, tangent: DVec3, wo: DVec3, rng: &mut Pcg64) -> Option<(DVec3, [f64; 3])> {
        let wi = self
            .bsdf
            .sample(tangent, wo, [rng.gen(), rng.gen(), rng.gen(), rng.gen()])?;
        let pdf = self.bsdf.pdf(tangent, wi, wo);
        if pdf.is_nan() || pdf <= 0.0 {
            return None;
        }
        let f = self.bsdf.eval_cos(tangent, wi, wo);
        Some((wi, f.map(|v| v / pdf)))
    }
}

/// A cosine-distributed direction about unit `n`.
fn cosine_hemisphere(n: DVec3, u1: f64, u2: f64) -> DVec3 {
    let r = u1.sqrt();
    let a = 2.0 * std::f64::consts::PI * u2;
    let (t, b) = n.any_orthonormal_pair();
    (t * (r * a.cos()) + b * (r * a.sin()) + n * (1.0 - u1).max(0.0).sqrt()).normalize()
}
