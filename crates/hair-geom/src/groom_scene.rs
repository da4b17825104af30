//! Scene geometry from a groom source: the project's generated groom, or a head OBJ with guides
//! from a TressFX `.tfx` or a `.hair` file, in any units and up axis.
//!
//! For loaded guides: the head and the guides get the same [`GroomTransform`]; root normals and
//! the root triangulation come from [`crate::root_triangulation`] (the files have no scalp), and
//! the root triangles double as the scalp mesh; collision spheres come from
//! [`crate::head_colliders`] (a cover of the head plus spheres under the roots); tessellation uses [`auto_points_per_segment`] unless set;
//! root triangles may be longer ([`LOADED_MAX_EDGE_FACTOR`]) than the generated groom's.

use std::path::PathBuf;

use glam::Vec3;

use crate::formats::cem_hair::CemHair;
use crate::formats::tfx::{TfxGroom, TFX_MAX_VERTICES_PER_STRAND};
use crate::groom_transform::{load_obj_transformed, GroomTransform};
use crate::head_colliders::fit_loaded_head_colliders;
use crate::root_triangulation::{guides_from_strands, root_mesh, triangulate_loaded_guides};
use crate::scalp_triangulation::layout_render_hairs;
use crate::scene::{default_assets_dir, default_scene_geometry, SceneGeometry, SceneParams};
use crate::{GeomError, GuideHairs};

/// Root-triangle edge limit (in median edges) for loaded guides, instead of the generated
/// groom's 2.5: artists place guides unevenly (Sintel's are sparser on the crown and the nape),
/// and 2.5 medians cut bald holes there (see the Sintel test's printed root-triangle areas).
pub const LOADED_MAX_EDGE_FACTOR: f32 = 4.0;

/// Samples per hair [`auto_points_per_segment`] aims at (the seed's ~30).
pub const TARGET_POINTS_PER_HAIR: usize = 30;

/// Where the guides come from.
#[derive(Clone, Debug, PartialEq)]
pub enum GuideSource {
    /// Grown on the project's own scalp ([`default_scene_geometry`]).
    Generated,
    /// A TressFX 4 `.tfx` file.
    Tfx(PathBuf),
    /// A Cem Yuksel `.hair` file (strands resampled to one point count if they differ).
    CemHair(PathBuf),
}

/// A whole groom source: guides, and for loaded guides the head mesh and the asset transform.
#[derive(Clone, Debug, PartialEq)]
pub struct GroomSource {
    /// The guides.
    pub guides: GuideSource,
    /// The head OBJ (required for loaded guides; must be `None` for generated ones).
    pub head_obj: Option<PathBuf>,
    /// Asset units/frame -> head frame, for the head and the loaded guides.
    pub transform: GroomTransform,
}

impl Default for GroomSource {
    fn default() -> Self {
        Self {
            guides: GuideSource::Generated,
            head_obj: None,
            transform: GroomTransform::default(),
        }
    }
}

/// Metres per unit of the Sintel assets (`shared/data/sintel`): her head, 24.2 units from the
/// chin (y = 21.3) to the crown (y = 45.5), becomes 0.230 m; the bust 0.41 m tall; the hair 4.8 to
/// 27 cm (mean 14 cm).
pub const SINTEL_SCALE_M_PER_UNIT: f32 = 0.0095;
/// Added after scaling: moves the centre of the sphere fitted to her roots ((0.04, 36.58, -0.42)
/// units, radius 9.2 units = 8.8 cm) to the origin, where the head pivots.
pub const SINTEL_OFFSET_M: Vec3 = Vec3::new(0.0, -0.3475, 0.004);

/// The shared Sintel data folder (`../shared/data/sintel` beside the repository), if present.
pub fn shared_sintel_dir() -> Option<PathBuf> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/sintel");
    (dir.join("sintel.obj").is_file() && dir.join("sintel_hair.tfx").is_file()).then_some(dir)
}

/// Sintel's bust and TressFX guides in `dir`, in metres with the skull centre at the origin
/// (the same numbers as `assets/scenes/sintel.toml`).
pub fn sintel_source(dir: &std::path::Path) -> GroomSource {
    GroomSource {
        guides: GuideSource::Tfx(dir.join("sintel_hair.tfx")),
        head_obj: Some(dir.join("sintel.obj")),
        transform: GroomTransform {
            scale: SINTEL_SCALE_M_PER_UNIT,
            up: crate::groom_transform::UpAxis::Y,
            offset_m: SINTEL_OFFSET_M,
        },
    }
}

/// Tessellation rate giving about [`TARGET_POINTS_PER_HAIR`] samples per hair:
/// `max(1, round(30 / (n - 1)))`, i.e. the seed's 5 for 7-vertex guides and 1 for 32.
pub fn auto_points_per_segment(vertices_per_guide: usize) -> usize {
    let segments = vertices_per_guide.saturating_sub(1).max(1);
    ((TARGET_POINTS_PER_HAIR + segments / 2) / segments).max(1)
}

/// Loads guides from a file source and applies `transform` (positions and normals).
pub fn load_guides(source: &GuideSource, transform: &GroomTransform) -> Result<GuideHairs, GeomError> {
    let (mut positions, n, name) = match source {
        GuideSource::Generated => {
            return Err(GeomError::InvalidParams {
                what: "load_guides: generated guides are grown, not loaded".into(),
            })
        }
        GuideSource::Tfx(path) => {
            let t = TfxGroom::load(path)?;
            (t.positions, t.vertices_per_strand, path)
        }
        GuideSource::CemHair(path) => {
            let h = CemHair::load(path)?;
            let (p, n) = h
                .uniform_strands(TFX_MAX_VERTICES_PER_STRAND as usize)
                .map_err(|e| GeomError::BadFile {
                    path: path.clone(),
                    what: e.to_string(),
                })?;
            (p, n, path)
        }
    };
    transform.apply_points(&mut positions, &name.display().to_string())?;
    guides_from_strands(positions, n)
}

/// Builds the scene geometry for `source` with `params` (the groom growth parameters apply to
/// generated guides only; `params.points_per_segment == 0` picks [`auto_points_per_segment`]).
pub fn build_scene_geometry(source: &GroomSource, params: &SceneParams) -> Result<SceneGeometry, GeomError> {
    if source.guides == GuideSource::Generated {
        if source.head_obj.is_some() {
            return Err(GeomError::InvalidParams {
                what: "a head OBJ needs loaded guides (the generated groom grows on its own scalp)".into(),
            });
        }
        return default_scene_geometry(&default_assets_dir(), params);
    }
    let head_path = source.head_obj.as_ref().ok_or_else(|| GeomError::InvalidParams {
        what: "loaded guides need a head OBJ (for the head pass, shadows and colliders)".into(),
    })?;
    let head = load_obj_transformed(head_path, &source.transform)?;
    let guides = load_guides(&source.guides, &source.transform)?;
    let mut params = params.clone();
    if params.points_per_segment == 0 {
        params.points_per_segment = auto_points_per_segment(guides.vertices_per_guide);
    }
    params.triangulation.max_edge_factor = LOADED_MAX_EDGE_FACTOR;
    let colliders = fit_loaded_head_colliders(&head, &guides, &params.colliders)?;
    let triangulation = triangulate_loaded_guides(&guides, &params.triangulation)?;
    let layout = layout_render_hairs(&guides, &triangulation, &params.layout)?;
    let scalp = root_mesh(&guides, &triangulation);
    Ok(SceneGeometry {
        head,
        scalp,
        colliders,
        guides,
        triangulation,
        layout,
        params,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auto_rate_matches_the_seed_and_sintel() {
        // The seed: 7 vertices x 5 = 30 samples; Sintel's 32 vertices: 31 x 1.
        assert_eq!(auto_points_per_segment(7), 5);
        assert_eq!(auto_points_per_segment(32), 1);
        assert_eq!(auto_points_per_segment(2), 30);
        assert_eq!(auto_points_per_segment(4), 10);
        assert_eq!(auto_points_per_segment(0), 30);
    }

    #[test]
    fn inconsistent_sources_are_errors() {
        let e = build_scene_geometry(
            &GroomSource {
                head_obj: Some("head.obj".into()),
                ..Default::default()
            },
            &SceneParams::default(),
        )
        .unwrap_err();
        assert!(e.to_string().contains("head OBJ"), "{e}");
        let e = build_scene_geometry(
            &GroomSource {
                guides: GuideSource::Tfx("x.tfx".into()),
                ..Default::default()
            },
            &SceneParams::default(),
        )
        .unwrap_err();
        assert!(e.to_string().contains("need a head OBJ"), "{e}");
    }
}
