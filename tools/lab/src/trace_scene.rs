//! The path tracer's copy of a scene (`nalu trace`, `nalu bench light`): the render hairs the
//! renderer draws after settling (read back from the GPU geometry passes), the head mesh, the
//! renderer's camera, key light, ambient (as a uniform environment), skin albedo, material and
//! background, in the renderer's world frame (the head at rest).

use std::sync::Arc;

use anyhow::Context as _;
use glam::DMat4;
use hair_render::fragment_list::srgb_level;
use hair_trace::{TraceCamera, TraceLight, TraceScene};
use vk_core::Context;

use crate::settled_hair::{render_hair_points, settled_guides};
use hair_engine::renderer::{material_params, scene_camera, scene_lighting, BACKGROUND};
use hair_engine::scene::{Scene, SurfaceSpec, PLAIN_SKIN_ALBEDO};
use hair_trace::{AlbedoMap, SkinMaterial, SkinShading};

/// A scene and its camera, ready for [`hair_trace::Tracer`].
#[derive(Debug, Clone)]
pub struct TraceInputs {
    /// Geometry, light and materials.
    pub scene: TraceScene,
    /// The renderer's camera at the traced size.
    pub camera: TraceCamera,
}

/// The frame's film curve, `1 - exp(-radiance * exposure)` (`frame_tonemap` in
/// frame_common.glsl), for showing a traced image as the frame shows its own.
pub fn film(radiance: f64, exposure: f64) -> f64 {
    1.0 - (-radiance * exposure).exp()
}

/// The film curve's inverse: the radiance that [`film`] maps to `display`.
pub fn radiance_of_display(display: f64, exposure: f64) -> f64 {
    -(1.0 - display.clamp(0.0, 1.0 - 1e-7)).ln() / exposure.max(1e-9)
}

/// Linear radiance through [`film`], encoded as 8-bit sRGB (RGB8, row-major).
pub fn srgb8_through_film(radiance: &[[f32; 3]], exposure: f64) -> Vec<u8> {
    radiance
        .iter()
        .flat_map(|rgb| rgb.map(|c| srgb_level(film(f64::from(c), exposure)).round() as u8))
        .collect()
}

/// Builds the tracer's scene for `scene` at `width` x `height` (settles the hair on the GPU as
/// the renderer does).
pub fn trace_inputs(
    ctx: &Arc<Context>,
    scene: &Scene,
    width: u32,
    height: u32,
) -> anyhow::Result<TraceInputs> {
    let geometry = scene.build_geometry()?;
    let guides = settled_guides(ctx, scene, &geometry)?;
    let (points, per_hair) = render_hair_points(ctx, &geometry, &guides)?;
    let material = material_params(&scene.material)?;
    let lighting = scene_lighting(scene);
    let surfaces = scene.surface_specs(&geometry.head)?;
    let (skin_triangles, skin_shading) = traced_surfaces(&surfaces);
    let exposure = f64::from(lighting.exposure);
    let to3 = |v: glam::Vec3| v.as_dvec3().to_array();
    let traced = TraceScene {
        hair_points: points.iter().map(|p| p.as_dvec3()).collect(),
        points_per_hair: per_hair,
        fibre_radius_m: 0.5 * f64::from(lighting.strand_width_m),
        material,
        skin_triangles,
        skin_albedo: PLAIN_SKIN_ALBEDO.map(f64::from),
        skin_shading,
        light: Some(TraceLight {
            toward: lighting.toward_light.as_dvec3().normalize(),
            irradiance: to3(lighting.light_radiance),
        }),
        environment: to3(lighting.ambient),
        background: [0, 1, 2].map(|c| radiance_of_display(f64::from(BACKGROUND[c]), exposure)),
    };
    traced
        .validate()
        .context("the scene as the path tracer sees it")?;
    let camera = scene_camera(scene);
    let aspect = width as f32 / height.max(1) as f32;
    let view_proj = DMat4::from_cols_array(&camera.view_proj(aspect).to_cols_array().map(f64::from));
    Ok(TraceInputs {
        scene: traced,
        camera: TraceCamera::new(camera.eye_m.as_dvec3(), view_proj, width, height),
    })
}

/// The character's surfaces as the tracer's skin: every triangle with its corners' normals,
/// texture coordinates (image rows top-down, as the frame samples them) and its surface's
/// material (the tint times the colour map's finest level in linear light). Every surface is
/// Lambert there, eyes included.
pub fn traced_surfaces(surfaces: &[SurfaceSpec]) -> (Vec<[glam::DVec3; 3]>, SkinShading) {
    let mut triangles = Vec::new();
    let mut shading = SkinShading::default();
    for (m, s) in surfaces.iter().enumerate() {
        let mesh = &s.mesh;
        let map = (s.colour.width > 1 || s.colour.height > 1).then(|| {
            Arc::new(AlbedoMap {
                width: s.colour.width,
                height: s.colour.height,
                texels: (0..s.colour.width * s.colour.height)
                    .map(|i| {
                        s.colour
                            .texel_linear(i % s.colour.width, i / s.colour.width)
                            .map(|c| c as f32)
                    })
                    .collect(),
            })
        });
        // A 1 x 1 map is one colour: fold it into the tint.
        let one = s.colour.texel_linear(0, 0);
        let tint = std::array::from_fn(|c| f64::from(s.tint[c]) * if map.is_some() { 1.0 } else { one[c] });
        shading.materials.push(SkinMaterial { tint, colour: map });
        for t in mesh.mesh.indices.chunks_exact(3) {
            let corner = |k: usize| t[k] as usize;
            triangles.push([0, 1, 2].map(|k| mesh.mesh.positions[corner(k)].as_dvec3()));
            shading
                .normals
                .push([0, 1, 2].map(|k| mesh.mesh.normals[corner(k)].as_dvec3()));
            shading.uvs.push([0, 1, 2].map(|k| {
                mesh.uvs.get(corner(k)).map_or(glam::DVec2::ZERO, |uv| {
                    glam::DVec2::new(f64::from(uv.x), 1.0 - f64::from(uv.y))
                })
            }));
            shading.material.push(m as u32);
        }
    }
    (triangles, shading)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn film_inverse_undoes_the_film() {
        for x in [0.0_f64, 0.05, 0.4, 1.3, 4.0] {
            for exposure in [0.5_f64, 1.0, 2.0] {
                let display = film(x, exposure);
                assert!((radiance_of_display(display, exposure) - x).abs() < 1e-9 * (1.0 + x));
            }
        }
    }
}
