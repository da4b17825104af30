//! The character the main pass draws under the hair: every surface of the scene (the head or
//! bust, the eyeballs, the lids) in one vertex and one index buffer, which the character's
//! shadow map draws whole and the opacity maps' occluder in part ([`Character::head_indices`]),
//! and a draw per surface with its textures and model.

use std::sync::Arc;

use anyhow::Context as _;
use glam::{Mat4, Vec3};
use hair_render::surface::shadow_map::{SurfaceShadowFrame, SurfaceShadowMap, SurfaceShadowPass};
use hair_render::surface::skin_lut::SkinLut;
use hair_render::surface::texture::SurfaceTexture;
use hair_render::surface::{SurfaceModel, SurfacePass, SurfacePush, SurfaceVertex};
use vk_core::graph::{access, PassScope, Use};
use vk_core::pipeline::Sampler;
use vk_core::{vk, Buffer, Context};

use crate::scene::SurfaceSpec;

/// One surface's draw.
pub(in crate::renderer) struct CharacterDraw {
    /// What it is (the mesh's name), for the pass's label.
    pub(in crate::renderer) name: String,
    /// Its first index and index count in [`Character::indices`].
    pub(in crate::renderer) indices: (u32, u32),
    /// Its model.
    pub(in crate::renderer) model: SurfaceModel,
    /// Its colour map and specular mask in [`Character::textures`].
    pub(in crate::renderer) textures: [usize; 2],
    /// Multiplies its colour map (linear RGB).
    pub(in crate::renderer) tint: [f32; 3],
    /// Multiplies its specular mask.
    pub(in crate::renderer) specular_strength: f32,
}

impl CharacterDraw {
    /// Its push constants in this frame's shadow frame.
    pub(in crate::renderer) fn push(&self, frame: &SurfaceShadowFrame) -> SurfacePush {
        SurfacePush::new(self.tint, self.specular_strength, frame)
    }
}

/// The character on the device.
pub(in crate::renderer) struct Character {
    /// Every surface's [`SurfaceVertex`]es.
    pub(in crate::renderer) vertices: Buffer,
    /// Every surface's triangles, indexing [`Self::vertices`].
    pub(in crate::renderer) indices: Buffer,
    /// Indices over every surface (the character's shadow map draws them all).
    pub(in crate::renderer) index_count: u32,
    /// A draw per surface, in the scene's order.
    pub(in crate::renderer) draws: Vec<CharacterDraw>,
    /// The surfaces' textures, each uploaded once (the untextured surfaces share one white
    /// texel, the two eyes one map).
    pub(in crate::renderer) textures: Vec<SurfaceTexture>,
    /// Penner's table.
    pub(in crate::renderer) skin_lut: SkinLut,
    /// Trilinear, repeating: the textures.
    pub(in crate::renderer) texture_sampler: Sampler,
    /// Bilinear, clamped: the table.
    pub(in crate::renderer) table_sampler: Sampler,
    /// Nearest, clamped: the shadow map (read with texelFetch).
    pub(in crate::renderer) shadow_sampler: Sampler,
    /// Every surface's bounding sphere in the head frame (centre, radius m).
    pub(in crate::renderer) sphere: (Vec3, f32),
    /// The character's depth from the light.
    pub(in crate::renderer) shadow_map: SurfaceShadowMap,
    /// Draws it.
    pub(in crate::renderer) shadow_pass: SurfaceShadowPass,
    /// This frame's light frame of the map.
    pub(in crate::renderer) shadow_frame: SurfaceShadowFrame,
    /// The model-to-light-clip matrix the map was drawn with (None: not drawn).
    pub(in crate::renderer) shadow_drawn: Option<Mat4>,
}

/// A sphere holding every point: the bounds' centre and the farthest point from it.
fn bounding_sphere(points: impl Iterator<Item = Vec3> + Clone) -> (Vec3, f32) {
    let (lo, hi) = points
        .clone()
        .fold((Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)), |(lo, hi), p| {
            (lo.min(p), hi.max(p))
        });
    let centre = 0.5 * (lo + hi);
    let radius = points.map(|p| p.distance(centre)).fold(0.0f32, f32::max);
    (centre, radius * 1.01 + 1e-3)
}

impl Character {
    /// Uploads `surfaces` (their meshes in one pair of buffers, their textures with their mip
    /// chains) and the skin table.
    pub(in crate::renderer) fn new(ctx: &Arc<Context>, surfaces: &[SurfaceSpec]) -> anyhow::Result<Self> {
        anyhow::ensure!(!surfaces.is_empty(), "the scene has no surface to draw");
        let mut vertices: Vec<SurfaceVertex> = Vec::new();
        let mut indices: Vec<u32> = Vec::new();
        let mut draws = Vec::new();
        let mut textures = Vec::new();
        let mut uploaded: Vec<&hair_render::surface::texture::SurfaceImage> = Vec::new();
        for s in surfaces {
            let m = &s.mesh;
            let base = u32::try_from(vertices.len()).context("surface vertices exceed u32")?;
            let first = u32::try_from(indices.len()).context("surface indices exceed u32")?;
            vertices.extend((0..m.mesh.positions.len()).map(|i| SurfaceVertex {
                position: m.mesh.positions[i].to_array(),
                normal: m.mesh.normals[i].to_array(),
                // Image rows run top-down from the OBJ's v = 1.
                uv: m.uvs.get(i).map_or([0.0; 2], |uv| [uv.x, 1.0 - uv.y]),
                curvature_per_m: m.curvature_per_m[i],
            }));
            indices.extend(m.mesh.indices.iter().map(|&i| i + base));
            let mut slots = [0usize; 2];
            for (slot, image) in slots.iter_mut().zip([&s.colour, &s.specular]) {
                *slot = match uploaded.iter().position(|u| *u == image) {
                    Some(i) => i,
                    None => {
                        let texture = SurfaceTexture::upload(ctx, image)
                            .with_context(|| format!("surface {}", m.name))?;
                        textures.push(texture);
                        uploaded.push(image);
                        uploaded.len() - 1
                    }
                };
            }
            draws.push(CharacterDraw {
                name: m.name.clone(),
                indices: (first, m.mesh.indices.len() as u32),
                model: s.model,
                textures: slots,
                tint: s.tint,
                specular_strength: s.specular_strength,
            });
        }
        let sphere = bounding_sphere(vertices.iter().map(|v| Vec3::from_array(v.position)));
        Ok(Self {
            shadow_sampler: Sampler::nearest_clamp(ctx, "surface shadow sampler")?,
            sphere,
            shadow_map: SurfaceShadowMap::new(ctx)?,
            shadow_pass: SurfaceShadowPass::new(ctx)?,
            shadow_frame: SurfaceShadowFrame::new(sphere.0, sphere.1, Vec3::Y),
            shadow_drawn: None,
            vertices: Buffer::from_slice(
                ctx,
                "surface vertices",
                vk::BufferUsageFlags::VERTEX_BUFFER,
                &vertices,
            )?,
            indices: Buffer::from_slice(
                ctx,
                "surface indices",
                vk::BufferUsageFlags::INDEX_BUFFER,
                &indices,
            )?,
            index_count: indices.len() as u32,
            draws,
            textures,
            skin_lut: SkinLut::new(ctx)?,
            texture_sampler: vk_core::texture::trilinear_repeat(ctx, "surface texture sampler")?,
            table_sampler: Sampler::linear_clamp(ctx, "skin table sampler")?,
        })
    }

    /// The first surface's indices (from 0): the head or bust, what the opacity maps' occluder
    /// draws (the maps cover the hair's sphere; the rest of the character's shadow is its own
    /// map's).
    pub(in crate::renderer) fn head_indices(&self) -> u32 {
        self.draws[0].indices.1
    }

    /// What the surface draws read besides the frame block and the opacity maps.
    pub(in crate::renderer) fn uses(&self) -> Vec<Use> {
        let mut uses = vec![
            access(&self.vertices, SurfacePass::VERTICES_ACCESS),
            access(&self.indices, vk_core::access::AccessType::IndexBuffer),
            access(self.skin_lut.image(), SurfacePass::TEXTURE_ACCESS),
            access(self.shadow_map.image(), SurfaceShadowMap::SAMPLED_ACCESS),
        ];
        uses.extend(
            self.textures
                .iter()
                .map(|t| access(t.image(), SurfacePass::TEXTURE_ACCESS)),
        );
        uses
    }

    /// The views and samplers of `draw`'s colour map, specular mask, the skin table and the
    /// shadow map (each checked declared in `scope`).
    pub(in crate::renderer) fn bound_textures(
        &self,
        scope: &PassScope<'_>,
        draw: &CharacterDraw,
    ) -> [(vk::ImageView, vk::Sampler); 4] {
        scope.image(self.skin_lut.image());
        scope.image(self.shadow_map.image());
        let t = |i: usize| {
            scope.image(self.textures[i].image());
            (self.textures[i].view(), self.texture_sampler.raw())
        };
        [
            t(draw.textures[0]),
            t(draw.textures[1]),
            (self.skin_lut.view(), self.table_sampler.raw()),
            (self.shadow_map.image().view(), self.shadow_sampler.raw()),
        ]
    }
}
