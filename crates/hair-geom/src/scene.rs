//! The default scene's geometry in one call: head and scalp from the committed assets, collision
//! spheres, guides, root triangulation and render-hair layout.

use std::path::{Path, PathBuf};

use crate::collider::{default_collider_weight, fit_collision_spheres, ColliderFitParams};
use crate::guides::grow_guides_with_colliders;
use crate::scalp_triangulation::{layout_render_hairs, triangulate_roots, LayoutParams, TriangulationParams};
use crate::{load_obj, GeomError, GroomParams, GuideHairs, RenderHairLayout, ScalpTriangulation, TriMesh};
use hair_sim::Collider;

/// All parameters of [`default_scene_geometry`].
#[derive(Clone, Debug, Default)]
pub struct SceneParams {
    /// Guide growth.
    pub groom: GroomParams,
    /// Collider fit.
    pub colliders: ColliderFitParams,
    /// Root triangulation.
    pub triangulation: TriangulationParams,
    /// Render-hair layout.
    pub layout: LayoutParams,
    /// Tessellation samples per Bezier segment; 0 means the seed's 5 (a loaded groom's:
    /// [`crate::groom_scene::auto_points_per_segment`]), lowered where needed to keep the
    /// per-sample buffers within `max_buffer_bytes`.
    pub points_per_segment: usize,
    /// The largest buffer the device binds (`maxStorageBufferRange`), when known: an automatic
    /// `points_per_segment` keeps the smooth guides and the render vertices within it.
    pub max_buffer_bytes: Option<u64>,
    /// How many of a loaded groom's strands become simulated guides
    /// ([`crate::guide_selection::loaded_guide_target`]; 0: automatic).
    pub loaded_guide_count: usize,
}

impl SceneParams {
    /// `wanted` samples per segment, or fewer (at least 1) where `strands` strands of
    /// `vertices_per_strand` would otherwise need per-sample buffers over
    /// [`Self::max_buffer_bytes`]; the device check names the key when even 1 does not fit.
    pub fn points_per_segment_within(
        &self,
        wanted: usize,
        strands: usize,
        vertices_per_strand: usize,
    ) -> usize {
        let Some(max) = self.max_buffer_bytes else {
            return wanted;
        };
        let per_point = (strands.max(1) * vertices_per_strand.saturating_sub(1).max(1)) as u64
            * std::mem::size_of::<crate::gpu_layout::SmoothVertex>() as u64;
        let fits = usize::try_from(max / per_point).unwrap_or(usize::MAX);
        wanted.min(fits).max(1)
    }
}

/// Everything the app needs to build the hair.
#[derive(Clone, Debug)]
pub struct SceneGeometry {
    /// The head mesh.
    pub head: TriMesh,
    /// The scalp mesh.
    pub scalp: TriMesh,
    /// Collision spheres fitted inside the head.
    pub colliders: Vec<Collider>,
    /// Guide hairs (rest pose).
    pub guides: GuideHairs,
    /// Per guide vertex (guide-major) its inverse mass: 0 pinned to the head (every root, and
    /// what a TressFX file pins, such as the second vertex of every strand), else its weight in
    /// the simulation's constraints (1 unless the file says otherwise).
    pub guide_inverse_masses: Vec<f32>,
    /// Per guide, the strand's texture coordinate from its file (a TressFX `strandUV`), kept
    /// for export; `None` where the source has none.
    pub guide_strand_uvs: Option<Vec<glam::Vec2>>,
    /// Root triangles.
    pub triangulation: ScalpTriangulation,
    /// Render hairs.
    pub layout: RenderHairLayout,
    /// The parameters used (with `points_per_segment` resolved).
    pub params: SceneParams,
    /// Strands in the loaded groom file (0 for the generated groom); more than the guides when
    /// the groom is simulated through guides chosen from them
    /// ([`crate::guide_selection::select_guides`]).
    pub loaded_strand_count: usize,
}

/// The default inverse masses of `guides`: roots pinned (0), every other vertex 1.
pub fn root_pinned_inverse_masses(guides: &GuideHairs) -> Vec<f32> {
    let n = guides.vertices_per_guide.max(1);
    (0..guides.positions.len())
        .map(|i| if i % n == 0 { 0.0 } else { 1.0 })
        .collect()
}

impl SceneGeometry {
    /// The guides' rest shape and pins for the simulation (positions and
    /// [`Self::guide_inverse_masses`]).
    pub fn sim_strands(&self) -> Result<hair_sim::StrandSet, hair_sim::SimError> {
        let positions: Vec<[f32; 3]> = self.guides.positions.iter().map(|p| p.to_array()).collect();
        let masses: Vec<f64> = self.guide_inverse_masses.iter().map(|&w| f64::from(w)).collect();
        hair_sim::StrandSet::from_positions_f32(&positions, self.guides.vertices_per_guide)?
            .with_inverse_masses(&masses)
    }

    /// Samples per tessellated guide and per render hair.
    pub fn points_per_hair(&self) -> usize {
        (self.guides.vertices_per_guide - 1) * self.params.points_per_segment
    }

    /// The f64 reference of the geometry passes for the scene's own guides: tessellated, then
    /// interpolated into the render hairs (what the GPU passes are measured against).
    pub fn render_hairs_ref(&self) -> Result<Vec<crate::interpolate::RenderVertex64>, GeomError> {
        let smooth = crate::tessellate::tessellate_ref(
            &crate::tessellate::guides_f64(&self.guides),
            self.guides.vertices_per_guide,
            self.params.points_per_segment,
        )?;
        crate::interpolate::interpolate_ref(
            &smooth,
            self.guides.guide_count(),
            self.points_per_hair(),
            &self.layout,
        )
    }
}

/// The repository's `assets/` folder (compile-time path).
pub fn default_assets_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets")
}

/// Loads `head.obj` and `scalp.obj` from `assets_dir` and builds the default groom.
pub fn default_scene_geometry(assets_dir: &Path, params: &SceneParams) -> Result<SceneGeometry, GeomError> {
    let head = load_obj(&assets_dir.join("head.obj"))?;
    let scalp = load_obj(&assets_dir.join("scalp.obj"))?;
    let mut params = params.clone();
    let colliders = fit_collision_spheres(&head, &params.colliders, default_collider_weight)?;
    let guides = grow_guides_with_colliders(&scalp, &params.groom, &colliders)?;
    if params.points_per_segment == 0 {
        let strands = guides.guide_count().max(params.layout.hair_count);
        params.points_per_segment = params.points_per_segment_within(5, strands, guides.vertices_per_guide);
    }
    let triangulation = triangulate_roots(&guides, &params.triangulation)?;
    let layout = layout_render_hairs(&guides, &triangulation, &params.layout)?;
    Ok(SceneGeometry {
        head,
        scalp,
        colliders,
        guide_inverse_masses: root_pinned_inverse_masses(&guides),
        guide_strand_uvs: None,
        guides,
        triangulation,
        layout,
        params,
        loaded_strand_count: 0,
    })
}

/// Benchmark rows `(name, milliseconds)`: the default scene build and the f64 references for the
/// full default groom (for `nalu bench`).
pub fn bench_default_geometry() -> Result<Vec<(String, f64)>, GeomError> {
    use std::time::Instant;
    let t0 = Instant::now();
    let scene = default_scene_geometry(&default_assets_dir(), &SceneParams::default())?;
    let t1 = Instant::now();
    let smooth = crate::tessellate::tessellate_ref(
        &crate::tessellate::guides_f64(&scene.guides),
        scene.guides.vertices_per_guide,
        scene.params.points_per_segment,
    )?;
    let t2 = Instant::now();
    let verts = crate::interpolate::interpolate_ref(
        &smooth,
        scene.guides.guide_count(),
        scene.points_per_hair(),
        &scene.layout,
    )?;
    let t3 = Instant::now();
    let ms = |a: Instant, b: Instant| (b - a).as_secs_f64() * 1e3;
    Ok(vec![
        (
            "scene build (load, colliders, guides, triangulation, layout)".into(),
            ms(t0, t1),
        ),
        (format!("tessellate_ref ({} samples)", smooth.len()), ms(t1, t2)),
        (format!("interpolate_ref ({} vertices)", verts.len()), ms(t2, t3)),
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_scene_matches_the_seed_counts() {
        let t = std::time::Instant::now();
        let s = default_scene_geometry(&default_assets_dir(), &SceneParams::default()).unwrap();
        println!("default scene built in {:.0} ms", t.elapsed().as_secs_f64() * 1e3);
        assert_eq!(s.guides.guide_count() * s.guides.vertices_per_guide, 5334);
        assert_eq!(s.layout.hairs.len(), 4095);
        assert_eq!(s.points_per_hair(), 30);
        let smooth =
            crate::tessellate::tessellate_ref(&crate::tessellate::guides_f64(&s.guides), 7, 5).unwrap();
        let v = crate::interpolate::interpolate_ref(&smooth, 762, 30, &s.layout).unwrap();
        assert_eq!(v.len(), 122_850);
        assert!(v
            .iter()
            .all(|x| x.position.is_finite() && (x.tangent.length() - 1.0).abs() < 1e-9));
        // The across-strand offset turns no faster than the hair does: between consecutive
        // samples the offset direction (measured from the output: position minus the weighted
        // guide position) moves by at most twice the tangent's chord (a rotation taking T_j to
        // T_j+1 moves any unit vector by at most its angle, plus the transport's second-order
        // twist).
        let (mut worst_ratio, mut worst_step) = (0.0f64, 0.0f64);
        for (h, hair) in s.layout.hairs.iter().enumerate() {
            let dir = |j: usize| {
                let base: glam::DVec3 = (0..3)
                    .map(|k| smooth[hair.guides[k] as usize * 30 + j].position * f64::from(hair.weights[k]))
                    .sum();
                (v[h * 30 + j].position - base).normalize()
            };
            for j in 1..29 {
                let step = dir(j).distance(dir(j + 1));
                let t_step = v[h * 30 + j].tangent.distance(v[h * 30 + j + 1].tangent);
                worst_step = worst_step.max(step);
                worst_ratio = worst_ratio.max(step / (t_step + 1e-12));
            }
        }
        println!(
            "offset direction: max chord step {worst_step:.3} ({:.1} deg), max step / tangent step {worst_ratio:.2}",
            2.0 * (worst_step / 2.0).asin().to_degrees()
        );
        assert!(worst_ratio <= 2.0);
        // Guides kept clear of the colliders beyond the root.
        let worst = (0..s.guides.guide_count())
            .flat_map(|g| s.guides.guide(g)[1..].to_vec())
            .map(|p| {
                s.colliders
                    .iter()
                    .map(|c| p.distance(c.centre_head_m.as_vec3()) - c.radius_m as f32)
                    .fold(f32::INFINITY, f32::min)
            })
            .fold(f32::INFINITY, f32::min);
        println!(
            "{} colliders; min guide-vertex clearance {:.2} mm",
            s.colliders.len(),
            worst * 1e3
        );
        assert!(worst > 0.0);
    }

    #[test]
    fn missing_assets_name_the_file() {
        let e = default_scene_geometry(Path::new("/nonexistent-dir"), &SceneParams::default()).unwrap_err();
        println!("{e}");
        assert!(e.to_string().contains("head.obj"));
    }
}
