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
use crate::groom_transform::{load_head_mesh_transformed, GroomTransform};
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
    /// Asset units/frame -> head frame, for the head (and the loaded guides unless
    /// `guide_transform` is set).
    pub transform: GroomTransform,
    /// The loaded guides' own transform, when the groom was not made in the head's frame;
    /// `None`: the head's.
    pub guide_transform: Option<GroomTransform>,
}

impl GroomSource {
    /// The transform the guides are loaded with.
    pub fn guides_transform(&self) -> &GroomTransform {
        self.guide_transform.as_ref().unwrap_or(&self.transform)
    }
}

impl Default for GroomSource {
    fn default() -> Self {
        Self {
            guides: GuideSource::Generated,
            head_obj: None,
            transform: GroomTransform::default(),
            guide_transform: None,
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
            ..GroomTransform::default()
        },
        guide_transform: None,
    }
}

/// Tessellation rate giving about [`TARGET_POINTS_PER_HAIR`] samples per hair:
/// `max(1, round(30 / (n - 1)))`, i.e. the seed's 5 for 7-vertex guides and 1 for 32.
pub fn auto_points_per_segment(vertices_per_guide: usize) -> usize {
    let segments = vertices_per_guide.saturating_sub(1).max(1);
    ((TARGET_POINTS_PER_HAIR + segments / 2) / segments).max(1)
}

/// Most a loaded groom's or head's coordinates may reach after the transform (m): a head is a
/// fraction of a metre; anything past this is the wrong units or a broken exporter.
pub const MAX_ASSET_COORDINATE_M: f32 = 100.0;
/// The median root must lie within this of the head's surface (m): hair grows from the skin
/// (Sintel's median is under a millimetre); farther means the groom misses the head.
pub const MAX_MEDIAN_ROOT_SKIN_M: f32 = 0.05;
/// The render hairs interpolate three guides at a time over a triangulation of the roots.
pub const MIN_LOADED_STRANDS: usize = 3;

/// Why a loaded groom cannot be used with its head, naming the groom file (and the head where
/// the two disagree); `Ok` for a usable one. Checks: at least [`MIN_LOADED_STRANDS`] strands of
/// two or more points, not every strand of zero length, coordinates within
/// [`MAX_ASSET_COORDINATE_M`], and the median root within [`MAX_MEDIAN_ROOT_SKIN_M`] of the head.
pub fn check_loaded_groom(
    guides: &GuideHairs,
    groom_path: &std::path::Path,
    head: &crate::TriMesh,
    head_path: &std::path::Path,
) -> Result<(), GeomError> {
    let bad = |what: String| GeomError::BadFile {
        path: groom_path.to_path_buf(),
        what,
    };
    let strands = guides.guide_count();
    if strands < MIN_LOADED_STRANDS {
        return Err(bad(format!(
            "{strands} strand(s): the render hairs interpolate three guides at a time, so a groom needs at least {MIN_LOADED_STRANDS}"
        )));
    }
    let far = |points: &[Vec3]| {
        points
            .iter()
            .map(|p| p.abs().max_element())
            .fold(0.0f32, f32::max)
    };
    let reach = far(&guides.positions);
    if reach.is_nan() || reach > MAX_ASSET_COORDINATE_M {
        return Err(bad(format!(
            "coordinates reach {reach:e} m after the groom transform (at most {MAX_ASSET_COORDINATE_M} m): wrong units or a broken file"
        )));
    }
    let head_reach = far(&head.positions);
    if head_reach.is_nan() || head_reach > MAX_ASSET_COORDINATE_M {
        return Err(GeomError::BadFile {
            path: head_path.to_path_buf(),
            what: format!(
                "head coordinates reach {head_reach:e} m after the groom transform (at most {MAX_ASSET_COORDINATE_M} m)"
            ),
        });
    }
    let n = guides.vertices_per_guide;
    let length = |g: usize| -> f32 { guides.guide(g).windows(2).map(|w| w[0].distance(w[1])).sum() };
    if (0..strands).all(|g| length(g) <= 1e-7) {
        return Err(bad(format!(
            "every one of its {strands} strands has zero length (all {n} points of each strand are equal)"
        )));
    }
    let index = crate::skin_index::SkinIndex::new(head);
    let mut d: Vec<f32> = (0..strands).map(|g| index.distance_m(guides.root(g))).collect();
    d.sort_by(f32::total_cmp);
    let median = d[strands / 2];
    if median.is_nan() || median > MAX_MEDIAN_ROOT_SKIN_M {
        return Err(bad(format!(
            "the strands miss the head {}: the median root lies {median:.3} m from its surface (at most {MAX_MEDIAN_ROOT_SKIN_M} m); check the head's and the groom's transforms (scale, up axis, rotation, offset: the scene's head.* and groom.* keys) or that the two files belong together",
            head_path.display()
        )));
    }
    Ok(())
}

/// Guides loaded from a file ([`load_guides`]) with what the file says beyond positions.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadedGuides {
    /// The guides, transformed.
    pub guides: GuideHairs,
    /// Per vertex: a TressFX file's inverse masses (0 = pinned), else roots pinned and every
    /// other vertex 1.
    pub inverse_masses: Vec<f32>,
    /// Per strand: a TressFX file's strand UVs, where it has them.
    pub strand_uvs: Option<Vec<glam::Vec2>>,
}

/// Loads guides from a file source and applies `transform` (positions and normals).
pub fn load_guides(source: &GuideSource, transform: &GroomTransform) -> Result<LoadedGuides, GeomError> {
    let mut masses = None;
    let mut strand_uvs = None;
    let (mut positions, n, name) = match source {
        GuideSource::Generated => {
            return Err(GeomError::InvalidParams {
                what: "load_guides: generated guides are grown, not loaded".into(),
            })
        }
        GuideSource::Tfx(path) => {
            let t = TfxGroom::load(path)?;
            masses = Some(t.inverse_mass);
            strand_uvs = t.strand_uv;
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
    let guides = guides_from_strands(positions, n).map_err(|e| GeomError::BadFile {
        path: name.clone(),
        what: e.to_string(),
    })?;
    let inverse_masses = masses.unwrap_or_else(|| crate::scene::root_pinned_inverse_masses(&guides));
    Ok(LoadedGuides {
        guides,
        inverse_masses,
        strand_uvs,
    })
}

/// Builds the scene geometry for `source` with `params` (the groom growth parameters apply to
/// generated guides only; `params.points_per_segment == 0` picks [`auto_points_per_segment`]).
pub fn build_scene_geometry(source: &GroomSource, params: &SceneParams) -> Result<SceneGeometry, GeomError> {
    let groom_path = match &source.guides {
        GuideSource::Generated => {
            if source.head_obj.is_some() {
                return Err(GeomError::InvalidParams {
                    what: "a head OBJ needs loaded guides (the generated groom grows on its own scalp)"
                        .into(),
                });
            }
            return default_scene_geometry(&default_assets_dir(), params);
        }
        GuideSource::Tfx(path) | GuideSource::CemHair(path) => path,
    };
    let head_path = source.head_obj.as_ref().ok_or_else(|| GeomError::InvalidParams {
        what: "loaded guides need a head OBJ (for the head pass, shadows and colliders)".into(),
    })?;
    let head = load_head_mesh_transformed(head_path, &source.transform)?;
    let loaded = load_guides(&source.guides, source.guides_transform())?;
    check_loaded_groom(&loaded.guides, groom_path, &head, head_path)?;
    let loaded_strand_count = loaded.guides.guide_count();
    let target = crate::guide_selection::loaded_guide_target(loaded_strand_count, params.loaded_guide_count);
    let loaded = if target < loaded_strand_count {
        let picked = crate::guide_selection::select_guides(&loaded.guides, target);
        crate::guide_selection::keep_strands(&loaded, &picked)
    } else {
        loaded
    };
    let LoadedGuides {
        guides,
        inverse_masses: guide_inverse_masses,
        strand_uvs: guide_strand_uvs,
    } = loaded;
    let mut params = params.clone();
    if params.points_per_segment == 0 {
        let n = guides.vertices_per_guide;
        let strands = guides.guide_count().max(params.layout.hair_count);
        params.points_per_segment = params.points_per_segment_within(auto_points_per_segment(n), strands, n);
    }
    params.triangulation.max_edge_factor = LOADED_MAX_EDGE_FACTOR;
    // What fails from here on fails for this groom on this head: say so.
    let in_groom = |e: GeomError| GeomError::BadFile {
        path: groom_path.clone(),
        what: format!("on the head {}: {e}", head_path.display()),
    };
    let colliders = fit_loaded_head_colliders(&head, &guides, &params.colliders).map_err(in_groom)?;
    let triangulation = triangulate_loaded_guides(&guides, &params.triangulation).map_err(in_groom)?;
    let layout = layout_render_hairs(&guides, &triangulation, &params.layout).map_err(in_groom)?;
    let scalp = root_mesh(&guides, &triangulation);
    Ok(SceneGeometry {
        head,
        scalp,
        colliders,
        guides,
        guide_inverse_masses,
        guide_strand_uvs,
        triangulation,
        layout,
        params,
        loaded_strand_count,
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
