//! The per-frame uniform block of the hair and surface passes (`FrameUniforms` in
//! `shaders/render/frame_common.glsl`, std140; the layout is checked against the SPIR-V).

use crate::camera::Camera;
use glam::{Mat4, Vec3};

/// std140 mirror of `FrameUniforms`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct FrameUniforms {
    /// World to clip (column-major).
    pub view_proj: [[f32; 4]; 4],
    /// Head mesh to world.
    pub head_model: [[f32; 4]; 4],
    /// Eye position (m), w unused.
    pub camera_pos: [f32; 4],
    /// Unit vector toward the light, w unused.
    pub light_dir: [f32; 4],
    /// Key-light irradiance (RGB), w unused.
    pub light_radiance: [f32; 4],
    /// Ambient radiance (RGB); w = exposure.
    pub ambient: [f32; 4],
    /// x strand width (m), y pixel size at 1 m (m), z minimum coverage, w root darkening (0..1).
    pub hair_style: [f32; 4],
    /// Hair colour of the ambient and multiple-scattering terms (RGB); w multiple-scattering
    /// strength.
    pub hair_ambient: [f32; 4],
    /// Dual scattering: x strands per unit `-ln(tau)` (`1 / (kappa * mean chord)`), y `d_f`,
    /// z `d_b`, w unused.
    pub dual: [f32; 4],
    /// Strand level of detail ([`crate::strand_lod::StrandLod::uniform`]): x hairs kept, y one
    /// over the fade band, z coverage scale, w unused.
    pub lod: [f32; 4],
}

/// What the frame uniforms are made from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameLighting {
    /// Unit vector toward the (directional) key light.
    pub toward_light: Vec3,
    /// Key-light irradiance (RGB).
    pub light_radiance: Vec3,
    /// Ambient radiance (RGB).
    pub ambient: Vec3,
    /// Exposure of the per-fragment film curve `1 - exp(-x * exposure)`.
    pub exposure: f32,
    /// Rendered width of a render hair (m). A render hair stands for a wisp of real hairs.
    pub strand_width_m: f32,
    /// Smallest alpha a strand gets when it is far thinner than a pixel.
    pub min_coverage: f32,
    /// How much darker the ambient term is at the root (0 = none).
    pub root_darkening: f32,
    /// Hair colour of the ambient and multiple-scattering terms.
    pub hair_ambient: Vec3,
    /// Strength of the multiple-scattering term (see [`multiple_scattering`]); 0 leaves the
    /// hair to Marschner's single scattering and the ambient term.
    pub multiple_scattering: f32,
    /// Strands a light ray crosses per unit of optical depth `-ln(tau)` of the opacity maps:
    /// `1 / (kappa * mean chord)`, the mean chord of a strand of radius r being `pi r / 2`
    /// (dual scattering's `n`).
    pub strands_per_optical_depth: f32,
}

impl Default for FrameLighting {
    fn default() -> Self {
        Self {
            toward_light: Vec3::new(0.45, 0.75, 0.5).normalize(),
            light_radiance: Vec3::splat(3.0),
            ambient: Vec3::splat(0.25),
            exposure: 1.0,
            strand_width_m: 0.6e-3,
            min_coverage: 0.08,
            root_darkening: 0.6,
            hair_ambient: Vec3::new(0.75, 0.55, 0.3),
            multiple_scattering: 0.0,
            strands_per_optical_depth: strands_per_optical_depth(1500.0, 0.6e-3),
        }
    }
}

/// The hair's multiple-scattering term, radiance per unit key-light irradiance: `strength x
/// colour / pi x sin(T, L) x sqrt(tau)`, the CPU mirror of `hair_multiple_scattering` in
/// `shaders/render/hair.frag`.
///
/// Marschner's model is single scattering. Light-coloured hair gets most of its colour from
/// light scattered through many fibres (Moon and Marschner 2006), which a single-scattering
/// shader renders far too dark: with it alone the default blonde groom read dark grey-brown away
/// from the R highlight. This term stands in for it the simple way: a Kajiya-Kay diffuse lobe
/// (`sin(T, L)`, the fibre's projected area toward the light) in the fibre's own colour, lit
/// through the square root of the opacity-map transmittance, because multiply scattered light
/// is spread forward and reaches deeper into the hair than the direct beam. It is a heuristic,
/// not part of the f64 Marschner reference, and is measured by nothing but the image; it is a
/// scene tweakable (`material.multiple_scattering`) that 0 turns off.
pub fn multiple_scattering(strength: f32, colour: Vec3, sin_tl: f32, tau: f32) -> Vec3 {
    colour * (strength * std::f32::consts::FRAC_1_PI * sin_tl.max(0.0) * tau.max(0.0).sqrt())
}

/// [`FrameLighting::strands_per_optical_depth`] for extinction `kappa_per_m` and strands
/// `strand_width_m` wide.
pub fn strands_per_optical_depth(kappa_per_m: f32, strand_width_m: f32) -> f32 {
    let mean_chord_m = std::f32::consts::PI * (0.5 * strand_width_m) / 2.0;
    1.0 / (kappa_per_m * mean_chord_m).max(1e-12)
}

impl FrameUniforms {
    /// Builds the block for `camera` at `width` x `height` with the head at `head_model`.
    pub fn new(camera: &Camera, width: u32, height: u32, head_model: Mat4, lighting: &FrameLighting) -> Self {
        let aspect = width as f32 / height.max(1) as f32;
        let l = lighting;
        Self {
            view_proj: camera.view_proj(aspect).to_cols_array_2d(),
            head_model: head_model.to_cols_array_2d(),
            camera_pos: camera.eye_m.extend(1.0).to_array(),
            light_dir: l.toward_light.normalize_or(Vec3::Y).extend(0.0).to_array(),
            light_radiance: l.light_radiance.extend(0.0).to_array(),
            ambient: l.ambient.extend(l.exposure).to_array(),
            hair_style: [
                l.strand_width_m,
                camera.pixel_size_m(1.0, height),
                l.min_coverage,
                l.root_darkening,
            ],
            hair_ambient: l.hair_ambient.extend(l.multiple_scattering).to_array(),
            dual: [
                l.strands_per_optical_depth,
                crate::marschner::dual_scattering::DENSITY_FORWARD as f32,
                crate::marschner::dual_scattering::DENSITY_BACKWARD as f32,
                0.0,
            ],
            lod: crate::strand_lod::StrandLod::full(u32::MAX).uniform(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn multiple_scattering_by_hand() {
        let c = Vec3::new(0.8, 0.6, 0.4);
        // Strength 0.5, fibre across the light (sin 1), a quarter of the light through: sqrt 0.5.
        let m = multiple_scattering(0.5, c, 1.0, 0.25);
        let expect = c * (0.5 / std::f32::consts::PI * 0.5);
        assert!((m - expect).abs().max_element() < 1e-7, "{m:?} vs {expect:?}");
        // Off, along the light, or in full shadow: nothing.
        assert_eq!(multiple_scattering(0.0, c, 1.0, 1.0), Vec3::ZERO);
        assert_eq!(multiple_scattering(0.5, c, 0.0, 1.0), Vec3::ZERO);
        assert_eq!(multiple_scattering(0.5, c, 1.0, 0.0), Vec3::ZERO);
    }
}
