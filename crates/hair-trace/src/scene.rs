//! What the tracer renders: render hairs as chains of cylinders, the head as Lambert triangles,
//! a directional key light, a uniform environment and a pinhole camera. Everything is f64, in
//! metres, in the frame the real-time renderer draws in (world = head frame at rest).

use glam::{DMat4, DVec3, DVec4};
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
    /// Lambert albedo of the skin, RGB.
    pub skin_albedo: [f64; 3],
    /// The key light; `None` leaves the environment alone.
    pub light: Option<TraceLight>,
    /// Radiance of the uniform environment every escaping ray sees, RGB.
    pub environment: [f64; 3],
    /// Radiance a camera ray that hits nothing sees (the engine's clear colour), RGB.
    pub background: [f64; 3],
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
