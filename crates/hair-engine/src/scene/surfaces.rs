//! The character's surfaces from the scene: the head mesh with its colour map and specular
//! mask (`[head] diffuse / specular / tint / specular_strength / shading`), and more meshes
//! drawn with it (`[[head.parts]]`: the eyeballs), all in the head's transform. The generated
//! groom's head brings its own eyes and lids (`hair_geom::head_parts`).

use std::path::PathBuf;

use anyhow::Context as _;
use serde::Deserialize;

use super::{Scene, SurfaceKindKey, SurfaceShadingKey};
use crate::error::{EngineError, EngineResult};
use hair_geom::surface::{SurfaceKind, SurfaceMesh};
use hair_render::surface::texture::{probe_texture, SurfaceImage, TextureEncoding};
use hair_render::surface::SurfaceModel;

/// One more mesh drawn with the head (`[[head.parts]]`).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct HeadPartSettings {
    /// The part's OBJ (relative paths: from the scene file's folder), in the head's units and
    /// frame.
    pub obj: PathBuf,
    /// "skin" or "eye".
    pub kind: SurfaceKindKey,
    /// Its colour map (JPEG or PNG, sRGB).
    pub diffuse: Option<PathBuf>,
    /// Its specular mask (the red channel).
    pub specular: Option<PathBuf>,
    /// Linear RGB multiplying the colour map (default 1 with a map, else a plain colour of the
    /// kind).
    #[serde(default, deserialize_with = "super::some_exactly3")]
    pub tint: Option<[f64; 3]>,
    /// Multiplies the specular mask (default 1).
    #[serde(default = "one")]
    pub specular_strength: f64,
}

fn one() -> f64 {
    1.0
}

/// A surface ready for the renderer: its mesh, textures, tint and model.
#[derive(Debug, Clone)]
pub struct SurfaceSpec {
    /// The mesh in the head frame.
    pub mesh: SurfaceMesh,
    /// Colour map (1 x 1 white without one).
    pub colour: SurfaceImage,
    /// Specular mask (1 x 1 white without one).
    pub specular: SurfaceImage,
    /// Multiplies the colour map (linear RGB).
    pub tint: [f32; 3],
    /// Multiplies the specular mask.
    pub specular_strength: f32,
    /// The shading model.
    pub model: SurfaceModel,
}

/// The untextured skin's colour (the project's head): a light skin tone in linear RGB.
pub const PLAIN_SKIN_ALBEDO: [f32; 3] = [0.55, 0.38, 0.3];
/// An untextured eyeball's colour: the sclera's off-white.
pub const PLAIN_EYE_ALBEDO: [f32; 3] = [0.8, 0.77, 0.75];

/// Texture files of the scene with the key naming each.
fn texture_keys(scene: &Scene) -> Vec<(String, &PathBuf)> {
    let h = &scene.head;
    let mut keys: Vec<(String, &PathBuf)> = Vec::new();
    keys.extend(h.diffuse.iter().map(|p| ("head.diffuse".to_string(), p)));
    keys.extend(h.specular.iter().map(|p| ("head.specular".to_string(), p)));
    for (i, part) in h.parts.iter().enumerate() {
        keys.extend(
            part.diffuse
                .iter()
                .map(|p| (format!("head.parts[{i}].diffuse"), p)),
        );
        keys.extend(
            part.specular
                .iter()
                .map(|p| (format!("head.parts[{i}].specular"), p)),
        );
    }
    keys
}

impl Scene {
    /// Checks that every texture the scene names is a readable JPEG or PNG of a usable size
    /// (from its header) and every part's OBJ exists, naming the key and the file: what a scene
    /// file is refused for before any device work.
    pub fn check_surface_files(&self) -> anyhow::Result<()> {
        for (i, part) in self.head.parts.iter().enumerate() {
            anyhow::ensure!(
                part.obj.is_file(),
                "head.parts[{i}].obj: {} is not a readable file",
                part.obj.display()
            );
            anyhow::ensure!(
                part.specular_strength.is_finite() && (0.0..=100.0).contains(&part.specular_strength),
                "head.parts[{i}].specular_strength must be in 0..=100, got {}",
                part.specular_strength
            );
        }
        for (key, path) in texture_keys(self) {
            probe_texture(path).with_context(|| key.clone())?;
        }
        Ok(())
    }

    /// The character's surfaces: for a loaded groom its head mesh (with the OBJ's texture
    /// coordinates) and `[[head.parts]]`, each with its textures read and checked; for the
    /// generated groom the project's head, eyes and lids. `head` is the geometry's head mesh (a
    /// `.tfxmesh` head is drawn as loaded, without texture coordinates).
    pub fn surface_specs(&self, head: &hair_geom::TriMesh) -> EngineResult<Vec<SurfaceSpec>> {
        self.build_surfaces(head).map_err(EngineError::scene)
    }

    fn build_surfaces(&self, head: &hair_geom::TriMesh) -> anyhow::Result<Vec<SurfaceSpec>> {
        // Reading each file names its key and path on failure: Scene::load's header check is
        // not repeated here.
        let h = &self.head;
        let lambert = h.shading == SurfaceShadingKey::Lambert;
        let model = |kind| match (lambert, kind) {
            (true, _) => SurfaceModel::Lambert,
            (false, SurfaceKind::Skin) => SurfaceModel::Skin,
            (false, SurfaceKind::Eye) => SurfaceModel::Eye,
        };
        let Some(obj) = &h.obj else {
            return generated_surfaces(model);
        };
        let transform = self.groom_source()?.transform;
        let is_obj = !obj.extension().is_some_and(|e| e.eq_ignore_ascii_case("tfxmesh"));
        let skin = if is_obj {
            SurfaceMesh::load_obj(obj, SurfaceKind::Skin, &transform)?
        } else {
            SurfaceMesh::new(
                &obj.display().to_string(),
                SurfaceKind::Skin,
                head.clone(),
                Vec::new(),
            )?
        };
        let mut out = vec![textured(
            skin,
            ("head", &h.diffuse, &h.specular),
            h.tint,
            h.specular_strength,
            model(SurfaceKind::Skin),
        )?];
        for (i, part) in h.parts.iter().enumerate() {
            let kind = match part.kind {
                SurfaceKindKey::Skin => SurfaceKind::Skin,
                SurfaceKindKey::Eye => SurfaceKind::Eye,
            };
            let mesh = SurfaceMesh::load_obj(&part.obj, kind, &transform)
                .with_context(|| format!("head.parts[{i}].obj"))?;
            let key = format!("head.parts[{i}]");
            out.push(textured(
                mesh,
                (&key, &part.diffuse, &part.specular),
                part.tint,
                part.specular_strength,
                model(kind),
            )?);
        }
        Ok(out)
    }
}

/// `mesh` with the maps `diffuse` and `specular` (keys under `key`) read.
fn textured(
    mesh: SurfaceMesh,
    (key, diffuse, specular): (&str, &Option<PathBuf>, &Option<PathBuf>),
    tint: Option<[f64; 3]>,
    specular_strength: f64,
    model: SurfaceModel,
) -> anyhow::Result<SurfaceSpec> {
    for (what, map) in [("diffuse", diffuse), ("specular", specular)] {
        anyhow::ensure!(
            map.is_none() || mesh.has_uvs(),
            "{key}.{what}: {} has no texture coordinates (vt) on every vertex to map it by",
            mesh.name
        );
    }
    let load = |map: &Option<PathBuf>, encoding, what: &str| -> anyhow::Result<SurfaceImage> {
        match map {
            Some(p) => SurfaceImage::load(p, encoding).with_context(|| format!("{key}.{what}")),
            None => Ok(SurfaceImage::solid("white", [255; 4], encoding)),
        }
    };
    let plain = match mesh.kind {
        SurfaceKind::Skin => PLAIN_SKIN_ALBEDO,
        SurfaceKind::Eye => PLAIN_EYE_ALBEDO,
    };
    let tint = match (tint, diffuse) {
        (Some(t), _) => t.map(|c| c as f32),
        (None, Some(_)) => [1.0; 3],
        (None, None) => plain,
    };
    anyhow::ensure!(
        tint.iter().all(|c| c.is_finite() && (0.0..=1.0).contains(c)),
        "{key}.tint must be linear RGB in 0..=1, got {tint:?}"
    );
    anyhow::ensure!(
        specular_strength.is_finite() && (0.0..=100.0).contains(&specular_strength),
        "{key}.specular_strength must be in 0..=100, got {specular_strength}"
    );
    Ok(SurfaceSpec {
        colour: load(diffuse, TextureEncoding::Srgb, "diffuse")?,
        specular: load(specular, TextureEncoding::Linear, "specular")?,
        mesh,
        tint,
        specular_strength: specular_strength as f32,
        model,
    })
}

/// Side of the generated eyeballs' colour map (texels).
const EYE_TEXTURE_SIDE: u32 = 256;

/// The generated groom's character (`hair_geom::head_parts`): the skin (the head with deep eye
/// sockets, its neck run into the shoulders), the shoulders, the eyeballs with their procedural
/// colour map, and the lids. The collision head (`SceneGeometry::head`) is not drawn: its face
/// would cover the eyes.
fn generated_surfaces(model: impl Fn(SurfaceKind) -> SurfaceModel) -> anyhow::Result<Vec<SurfaceSpec>> {
    let eye_map = SurfaceImage {
        name: "the project's eye".into(),
        width: EYE_TEXTURE_SIDE,
        height: EYE_TEXTURE_SIDE,
        rgba8: hair_geom::head_parts::eye_texture_srgba8(EYE_TEXTURE_SIDE),
        encoding: TextureEncoding::Srgb,
    };
    hair_geom::head_parts::default_head_surfaces()?
        .into_iter()
        .map(|mesh| {
            let kind = mesh.kind;
            let mut spec = textured(mesh, ("head", &None, &None), None, 1.0, model(kind))?;
            if kind == SurfaceKind::Eye {
                spec.colour = eye_map.clone();
                spec.tint = [1.0; 3];
            }
            Ok(spec)
        })
        .collect()
}
