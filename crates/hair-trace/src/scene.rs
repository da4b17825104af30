//! What the tracer renders: render hairs as chains of cylinders, the head as Lambert triangles,
//! a directional key light, a uniform environment and a pinhole camera. Everything is f64, in
//! metres, in the frame the real-time renderer draws in (world = head frame at rest).

use std::sync::Arc;

use glam::{DMat4, DVec2, DVec3, DVec4};
use hair_render::marschner::params::MarschnerParams;

use crate::TraceError;

/// The directional key light: `irradiance` (RGB, W/m^2 per unit of the engine's scale) on a
/// surface facing `toward`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceLight {
    /// Unit vector toward the light.
    pub toward: DVec3,
    /// Irradiance at normal incidence, RGB.
    pub irradiance: [f64; 3],
}

/// A whole scene to trace.
#[derive(Debug, Clone, PartialEq)]
pub struct TraceScene {
    /// Render-hair points, hair after hair, metres.
    pub hair_points: Vec<DVec3>,
    /// Points per hair (every hair has the same count, as the engine's render hairs do).
    pub points_per_hair: usize,
    /// Radius of every fibre cylinder, metres (half the engine's strand width).
    pub fibre_radius_m: f64,
    /// The fibres' scattering model (the engine's pinned f64 Marschner).
    pub material: MarschnerParams,
    /// Head triangles, metres (any winding: both sides scatter).
    pub skin_triangles: Vec<[DVec3; 3]>,
    /// Lambert albedo of the skin, RGB (where [`Self::skin_shading`] gives no material).
    pub skin_albedo: [f64; 3],
    /// Smooth normals, texture coordinates and materials of the skin triangles (empty: flat
    /// triangles of [`Self::skin_albedo`]).
    pub skin_shading: SkinShading,
    /// The key light; `None` leaves the environment alone.
    pub light: Option<TraceLight>,
    /// Radiance of the uniform environment every escaping ray sees, RGB.
    pub environment: [f64; 3],
    /// Radiance a camera ray that hits nothing sees (the engine's clear colour), RGB.
    pub background: [f64; 3],
}

/// A colour map in linear RGB, rows top-down, sampled bilinearly with wrap-around (as the
/// frame's trilinear sampler reads its finest level).
#[derive(Debug, Clone, PartialEq)]
pub struct AlbedoMap {
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// Linear RGB, row-major.
    pub texels: Vec<[f32; 3]>,
}

impl AlbedoMap {
    /// The bilinear sample at `uv` (texel centres at `(i + 0.5) / n`, repeating).
    pub fn sample(&self, uv: DVec2) -> [f64; 3] {
        let (w, h) = (self.width as i64, self.height as i64);
        let x = uv.x * w as f64 - 0.5;
        let y = uv.y * h as f64 - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let at = |i: i64, j: i64| {
            let t = self.texels[(j.rem_euclid(h) * w + i.rem_euclid(w)) as usize];
            t.map(f64::from)
        };
        let (i, j) = (x0 as i64, y0 as i64);
        let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i, j + 1), at(i + 1, j + 1));
        std::array::from_fn(|k| {
            (a[k] * (1.0 - fx) + b[k] * fx) * (1.0 - fy) + (c[k] * (1.0 - fx) + d[k] * fx) * fy
        })
    }
}

/// One skin material: a tint times an optional colour map.
#[derive(Debug, Clone, PartialEq)]
pub struct SkinMaterial {
    /// Linear RGB multiplying the map (the albedo itself without one).
    pub tint: [f64; 3],
    /// The colour map, read by the triangles' texture coordinates.
    pub colour: Option<Arc<AlbedoMap>>,
}

/// Per skin triangle: its corners' normals (interpolated into a smooth shading normal), texture
/// coordinates (image rows top-down) and material. Each list is empty or has one entry per
/// triangle.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SkinShading {
    /// Corner normals (unit).
    pub normals: Vec<[DVec3; 3]>,
    /// Corner texture coordinates.
    pub uvs: Vec<[DVec2; 3]>,
    /// Index into [`Self::materials`].
    pub material: Vec<u32>,
    /// The materials.
    pub materials: Vec<SkinMaterial>,
}

impl SkinShading {
    /// The shading normal of `triangle` at barycentric `(u, v)` (weights `1 - u - v`, `u`, `v`
    /// of corners 0, 1, 2), or `None` without normals.
    pub fn normal(&self, triangle: u32, bary: DVec2) -> Option<DVec3> {
        let n = self.normals.get(triangle as usize)?;
        Some((n[0] * (1.0 - bary.x - bary.y) + n[1] * bary.x + n[2] * bary.y).normalize_or(n[0]))
    }

    /// Where a shadow ray from `point` on `triangle` (barycentric `bary`, corners `corners`)
    /// starts: lifted to the curved surface its corner normals describe (Hanika, "Hacking the
    /// Shadow Terminator", Ray Tracing Gems II, 2021), so a smooth-shaded point that faces the
    /// light is not shadowed by its own flat facet near the terminator, as the raster's
    /// interpolated normals are not. `point` itself without normals.
    pub fn shadow_origin(&self, triangle: u32, bary: DVec2, corners: &[DVec3; 3], point: DVec3) -> DVec3 {
        let Some(n) = self.normals.get(triangle as usize) else {
            return point;
        };
        let w = [1.0 - bary.x - bary.y, bary.x, bary.y];
        (0..3)
            .map(|i| {
                let mut d = point - corners[i];
                let below = d.dot(n[i]).min(0.0);
                d -= below * n[i];
                w[i] * (corners[i] + d)
            })
            .sum()
    }

    /// The albedo of `triangle` at `bary`, `fallback` without a material.
    pub fn albedo(&self, triangle: u32, bary: DVec2, fallback: [f64; 3]) -> [f64; 3] {
        let Some(m) = self
            .material
            .get(triangle as usize)
            .and_then(|&m| self.materials.get(m as usize))
        else {
            return fallback;
        };
        let map = match (&m.colour, self.uvs.get(triangle as usize)) {
            (Some(map), Some(uv)) => {
                map.sample(uv[0] * (1.0 - bary.x - bary.y) + uv[1] * bary.x + uv[2] * bary.y)
            }
            _ => [1.0; 3],
        };
        std::array::from_fn(|c| (m.tint[c] * map[c]).clamp(0.0, 1.0))
    }

    fn validate(&self, triangles: usize) -> Result<(), TraceError> {
        for (what, len) in [
            ("skin normals", self.normals.len()),
            ("skin texture coordinates", self.uvs.len()),
            ("skin materials per triangle", self.material.len()),
        ] {
            if len != 0 && len != triangles {
                return Err(TraceError::OutOfRange {
                    what,
                    value: len.to_string(),
                    range: "0 or one per skin triangle",
                });
            }
        }
        if let Some(&m) = self
            .material
            .iter()
            .find(|&&m| m as usize >= self.materials.len())
        {
            return Err(TraceError::OutOfRange {
                what: "skin material index",
                value: m.to_string(),
                range: "below the number of materials",
            });
        }
        for m in &self.materials {
            if m.tint.iter().any(|c| !c.is_finite() || !(0.0..=1.0).contains(c)) {
                return Err(not_finite("skin material tint".into(), m.tint));
            }
            if let Some(map) = &m.colour {
                if map.texels.len() as u64 != u64::from(map.width) * u64::from(map.height)
                    || map.texels.is_empty()
                {
                    return Err(TraceError::OutOfRange {
                        what: "colour map texels",
                        value: map.texels.len().to_string(),
                        range: "width x height, at least 1",
                    });
                }
            }
        }
        if self.normals.iter().flatten().any(|n| !n.is_finite())
            || self.uvs.iter().flatten().any(|uv| !uv.is_finite())
        {
            return Err(not_finite("skin normals or texture coordinates".into(), "NaN"));
        }
        Ok(())
    }
}

impl TraceScene {
    /// Number of hairs.
    pub fn hair_count(&self) -> usize {
        self.hair_points.len() / self.points_per_hair.max(1)
    }

    /// Checks every number the tracer relies on.
    pub fn validate(&self) -> Result<(), TraceError> {
        let n = self.points_per_hair;
        if n < 2 || !self.hair_points.len().is_multiple_of(n) {
            return Err(TraceError::BadHairLayout {
                points: self.hair_points.len(),
                per_hair: n,
            });
        }
        if let Some((i, p)) = self.hair_points.iter().enumerate().find(|(_, p)| !p.is_finite()) {
            return Err(not_finite(format!("fibre point {i}"), p));
        }
        if let Some((i, t)) = self
            .skin_triangles
            .iter()
            .enumerate()
            .find(|(_, t)| t.iter().any(|v| !v.is_finite()))
        {
            return Err(not_finite(format!("skin triangle {i}"), t));
        }
        if !(self.fibre_radius_m.is_finite() && self.fibre_radius_m > 0.0 && self.fibre_radius_m < 0.1) {
            return Err(TraceError::OutOfRange {
                what: "fibre radius (m)",
                value: format!("{}", self.fibre_radius_m),
                range: "(0, 0.1)",
            });
        }
        for (what, rgb) in [
            ("skin albedo", self.skin_albedo),
            ("environment radiance", self.environment),
            ("background radiance", self.background),
        ] {
            if rgb.iter().any(|c| !c.is_finite()) {
                return Err(not_finite(what.to_string(), rgb));
            }
            if rgb.iter().any(|&c| c < 0.0) {
                return Err(TraceError::OutOfRange {
                    what,
                    value: format!("{rgb:?}"),
                    range: "[0, inf) per channel",
                });
            }
        }
        if self.skin_albedo.iter().any(|&c| c > 1.0) {
            return Err(TraceError::OutOfRange {
                what: "skin albedo",
                value: format!("{:?}", self.skin_albedo),
                range: "[0, 1] per channel",
            });
        }
        if let Some(light) = &self.light {
            if !light.toward.is_finite() || (light.toward.length() - 1.0).abs() > 1e-6 {
                return Err(TraceError::OutOfRange {
                    what: "light direction",
                    value: format!("{}", light.toward),
                    range: "unit vectors",
                });
            }
            if light.irradiance.iter().any(|c| !c.is_finite() || *c < 0.0) {
                return Err(not_finite("light irradiance".into(), light.irradiance));
            }
        }
        self.skin_shading.validate(self.skin_triangles.len())?;
        self.material.validate()?;
        Ok(())
    }
}

fn not_finite(what: String, value: impl std::fmt::Debug) -> TraceError {
    TraceError::NotFinite {
        what,
        value: format!("{value:?}"),
    }
}

/// A pinhole camera: rays through jittered points of each pixel, from the inverse of the
/// engine's world-to-clip matrix (Vulkan clip space: y down, depth 0..1), so a traced pixel
/// sees what the rasterised pixel covers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceCamera {
    /// Eye position, metres.
    pub eye_m: DVec3,
    /// Clip to world.
    pub clip_to_world: DMat4,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
}

impl TraceCamera {
    /// The camera whose world-to-clip matrix is `view_proj`, at `width` x `height`.
    pub fn new(eye_m: DVec3, view_proj: DMat4, width: u32, height: u32) -> Self {
        Self {
            eye_m,
            clip_to_world: view_proj.inverse(),
            width,
            height,
        }
    }

    /// Unit direction of the ray through image point (`x_px`, `y_px`) (0, 0 = top-left corner
    /// of the top-left pixel).
    pub fn direction(&self, x_px: f64, y_px: f64) -> DVec3 {
        let ndc_x = 2.0 * x_px / self.width as f64 - 1.0;
        let ndc_y = 2.0 * y_px / self.height as f64 - 1.0;
        let far = self.clip_to_world * DVec4::new(ndc_x, ndc_y, 1.0, 1.0);
        let near = self.clip_to_world * DVec4::new(ndc_x, ndc_y, 0.0, 1.0);
        let d = far.truncate() / far.w - near.truncate() / near.w;
        d.normalize()
    }
}
