//! Scalp structure for guides that come without a scalp (TressFX and `.hair` files): root
//! normals, the root triangulation the 3-guide interpolation needs, and a scalp mesh made of it.
//!
//! Roots of a groom lie on a skull-like cap, so they are fitted with a sphere (algebraic least
//! squares: `|p|^2 = 2 c.p + k`, solved in f64 about the centroid). Root normals point away from
//! the sphere's centre. The triangulation is [`triangulate_roots`], the default groom's azimuthal
//! equidistant projection + Delaunay, about that centre along the mean root direction: the
//! projection centre sits where the default head's does (inside the skull), rather than at the
//! roots' centroid, which for a cap lies near the cap's rim plane and would flatten the rim.
//! When the roots do not determine a sphere (fewer than 4, coplanar, or a radius over
//! [`MAX_SPHERE_RADIUS_FACTOR`] times their spread), the centre falls back to the centroid moved
//! against the mean growth direction by the roots' spread.

use glam::{DMat4, DVec3, DVec4, Vec3};

use crate::scalp_triangulation::{triangulate_roots, TriangulationParams};
use crate::{GeomError, GuideHairs, ScalpTriangulation, TriMesh};

/// A sphere fit whose radius exceeds this many root spreads (RMS distance from the centroid) is
/// treated as a plane.
pub const MAX_SPHERE_RADIUS_FACTOR: f64 = 20.0;

/// A sphere through (near) the guide roots.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RootSphere {
    /// Centre, same frame and units as the roots.
    pub centre: Vec3,
    /// Radius (RMS distance of the roots from the centre).
    pub radius: f32,
    /// Whether the sphere came from the fit (false: the planar fallback of the module docs).
    pub fitted: bool,
}

/// Fits [`RootSphere`] to `roots` with `growth` (unit-ish mean root-to-tip direction) for the
/// fallback. `None` for no roots or non-finite input.
pub fn fit_root_sphere(roots: &[Vec3], growth: Vec3) -> Option<RootSphere> {
    if roots.is_empty() || roots.iter().any(|p| !p.is_finite()) {
        return None;
    }
    let n = roots.len() as f64;
    let centroid: DVec3 = roots.iter().map(|p| p.as_dvec3()).sum::<DVec3>() / n;
    let spread = (roots
        .iter()
        .map(|p| p.as_dvec3().distance_squared(centroid))
        .sum::<f64>()
        / n)
        .sqrt();
    let rms_radius = |c: DVec3| {
        (roots
            .iter()
            .map(|p| p.as_dvec3().distance_squared(c))
            .sum::<f64>()
            / n)
            .sqrt()
    };
    // Normal equations of [2x 2y 2z 1] . [c k] = |x|^2 in coordinates about the centroid (and
    // scaled by the spread) so the 4x4 system is well conditioned at any unit or position.
    let scale = if spread > 0.0 { spread } else { 1.0 };
    let (mut ata, mut atb) = (DMat4::ZERO, DVec4::ZERO);
    for p in roots {
        let q = (p.as_dvec3() - centroid) / scale;
        let row = DVec4::new(2.0 * q.x, 2.0 * q.y, 2.0 * q.z, 1.0);
        ata += DMat4::from_cols(row * row.x, row * row.y, row * row.z, row * row.w);
        atb += row * q.length_squared();
    }
    let fitted = (roots.len() >= 4 && ata.determinant().abs() > 1e-9 * n.powi(4))
        .then(|| ata.inverse() * atb)
        .map(|x| centroid + x.truncate() * scale)
        .filter(|c| c.is_finite() && rms_radius(*c) <= MAX_SPHERE_RADIUS_FACTOR * spread);
    let (centre, was_fitted) = match fitted {
        Some(c) => (c, true),
        None => {
            let g = growth.as_dvec3().try_normalize().unwrap_or(DVec3::NEG_Y);
            (centroid - g * spread.max(1e-6), false)
        }
    };
    Some(RootSphere {
        centre: centre.as_vec3(),
        radius: rms_radius(centre) as f32,
        fitted: was_fitted,
    })
}

/// Mean of the guides' unit root-to-tip directions (zero-length guides skipped).
fn mean_growth(positions: &[Vec3], n: usize) -> Vec3 {
    positions
        .chunks_exact(n)
        .map(|g| (g[n - 1] - g[0]).normalize_or_zero())
        .sum::<Vec3>()
        .normalize_or(Vec3::NEG_Y)
}

/// Guides from guide-major strand positions: root normals point away from the roots'
/// [`RootSphere`] centre (falling back to the guide's own direction for a root at the centre).
pub fn guides_from_strands(positions: Vec<Vec3>, vertices_per_guide: usize) -> Result<GuideHairs, GeomError> {
    let n = vertices_per_guide;
    if n < 2 || positions.is_empty() || !positions.len().is_multiple_of(n) {
        return Err(GeomError::InvalidInput {
            what: format!(
                "guides from strands: {} positions at {n} per guide (need n >= 2 and a non-zero multiple)",
                positions.len()
            ),
        });
    }
    if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
        return Err(GeomError::InvalidInput {
            what: format!(
                "guides from strands: guide {} vertex {} is {}",
                i / n,
                i % n,
                positions[i]
            ),
        });
    }
    let roots: Vec<Vec3> = positions.iter().step_by(n).copied().collect();
    let sphere =
        fit_root_sphere(&roots, mean_growth(&positions, n)).ok_or_else(|| GeomError::InvalidInput {
            what: "guides from strands: no root sphere".into(),
        })?;
    let root_normals = positions
        .chunks_exact(n)
        .map(|g| {
            (g[0] - sphere.centre)
                .try_normalize()
                .or_else(|| (g[n - 1] - g[0]).try_normalize())
                .unwrap_or(Vec3::Y)
        })
        .collect();
    Ok(GuideHairs {
        vertices_per_guide: n,
        positions,
        root_normals,
    })
}

/// [`TriangulationParams`] for `guides`: `base`'s filters, projected about the roots' sphere
/// centre along the mean root direction from it.
pub fn triangulation_params_for(guides: &GuideHairs, base: &TriangulationParams) -> TriangulationParams {
    let roots: Vec<Vec3> = (0..guides.guide_count()).map(|g| guides.root(g)).collect();
    let growth = mean_growth(&guides.positions, guides.vertices_per_guide.max(1));
    let centre = fit_root_sphere(&roots, growth).map_or(Vec3::ZERO, |s| s.centre);
    let axis = roots
        .iter()
        .map(|r| (*r - centre).normalize_or_zero())
        .sum::<Vec3>()
        .normalize_or(Vec3::Y);
    TriangulationParams {
        centre,
        axis,
        ..base.clone()
    }
}

/// Triangulates the roots of guides that have no scalp (see the module docs).
pub fn triangulate_loaded_guides(
    guides: &GuideHairs,
    base: &TriangulationParams,
) -> Result<ScalpTriangulation, GeomError> {
    triangulate_roots(guides, &triangulation_params_for(guides, base))
}

/// The root triangles as a mesh (vertex `g` = root of guide `g`, normal = its root normal):
/// the scalp of a groom that came without one.
pub fn root_mesh(guides: &GuideHairs, triangulation: &ScalpTriangulation) -> TriMesh {
    TriMesh {
        positions: (0..guides.guide_count()).map(|g| guides.root(g)).collect(),
        normals: guides.root_normals.clone(),
        indices: triangulation.triangles.iter().flatten().copied().collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Guides on a cap of the sphere of radius `r` about `c`: roots on a golden-angle spiral
    /// down to `cap_deg` from the pole `+Y`, each growing 5 segments along its normal.
    fn cap_guides(c: Vec3, r: f32, count: usize, cap_deg: f32) -> Vec<Vec3> {
        let mut out = Vec::new();
        for i in 0..count {
            let theta = cap_deg.to_radians() * ((i as f32 + 0.5) / count as f32).sqrt();
            let phi = 2.399_963 * i as f32;
            let d = Vec3::new(theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin());
            for k in 0..6 {
                out.push(c + d * (r + 0.01 * k as f32));
            }
        }
        out
    }

    #[test]
    fn sphere_fit_recovers_a_cap_at_any_scale() {
        for (c, r) in [
            (Vec3::new(0.1, 0.3, -0.05), 0.09f32),
            (Vec3::new(3.0, 350.0, -4.0), 9.2),
        ] {
            let pts = cap_guides(c, r, 300, 100.0);
            let roots: Vec<Vec3> = pts.iter().step_by(6).copied().collect();
            let s = fit_root_sphere(&roots, Vec3::Y).unwrap();
            let err = s.centre.distance(c) / r;
            println!(
                "sphere fit: centre error {err:.2e} radii, radius {} (want {r})",
                s.radius
            );
            assert!(s.fitted);
            // Exact points on a sphere: only f32 input rounding (~1e-7 relative at 350 units).
            assert!(err < 1e-4, "{err}");
            assert!((s.radius - r).abs() < 1e-4 * r);
        }
    }

    #[test]
    fn flat_roots_fall_back_below_the_plane() {
        // Roots on the plane y = 1 growing up: the centre goes below it, normals point up-ish.
        let mut pts = Vec::new();
        for i in 0..10 {
            for j in 0..10 {
                let p = Vec3::new(i as f32 * 0.01, 1.0, j as f32 * 0.01);
                pts.extend([p, p + Vec3::Y * 0.05]);
            }
        }
        let g = guides_from_strands(pts, 2).unwrap();
        let roots: Vec<Vec3> = (0..100).map(|i| g.root(i)).collect();
        let s = fit_root_sphere(&roots, Vec3::Y).unwrap();
        println!("planar fallback centre {} fitted {}", s.centre, s.fitted);
        assert!(!s.fitted && s.centre.y < 1.0);
        assert!(g.root_normals.iter().all(|n| n.y > 0.0));
        let tri = triangulate_loaded_guides(&g, &TriangulationParams::default()).unwrap();
        // A 10 x 10 grid has 9 x 9 x 2 = 162 Delaunay triangles (some may be dropped as slivers
        // by the filters, none added).
        println!("{} triangles over the grid", tri.triangles.len());
        assert!(tri.triangles.len() <= 162 && tri.triangles.len() >= 100);
    }

    #[test]
    fn cap_triangulation_is_outward_and_covers_the_roots() {
        let c = Vec3::new(0.0, 36.6, -0.4);
        let g = guides_from_strands(cap_guides(c, 9.2, 228, 110.0), 6).unwrap();
        for i in 0..g.guide_count() {
            // Normals radial from the true centre (closed form), within fit error.
            let want = (g.root(i) - c).normalize();
            assert!(g.root_normals[i].dot(want) > 0.9999);
        }
        let tri = triangulate_loaded_guides(&g, &TriangulationParams::default()).unwrap();
        let used: std::collections::HashSet<u32> = tri.triangles.iter().flatten().copied().collect();
        println!(
            "{} triangles over {} of 228 roots",
            tri.triangles.len(),
            used.len()
        );
        assert!(used.len() >= 220);
        // Euler: a triangulated disc of n points has at most 2n - 5 triangles.
        assert!(tri.triangles.len() <= 2 * 228 - 5 && tri.triangles.len() >= 228);
        let mesh = root_mesh(&g, &tri);
        mesh.validate("root mesh").unwrap();
        for t in 0..mesh.triangle_count() {
            let [a, b, cc] = mesh.triangle(t);
            let face_n = (b - a).cross(cc - a);
            assert!(
                face_n.dot((a + b + cc) / 3.0 - c) > 0.0,
                "triangle {t} faces inward"
            );
        }
    }

    #[test]
    fn bad_strands_are_errors() {
        assert!(guides_from_strands(vec![Vec3::ZERO; 5], 2).is_err());
        assert!(guides_from_strands(vec![], 2).is_err());
        assert!(guides_from_strands(vec![Vec3::ZERO; 4], 1).is_err());
        let e = guides_from_strands(vec![Vec3::ZERO, Vec3::NAN], 2).unwrap_err();
        assert!(e.to_string().contains("guide 0 vertex 1"), "{e}");
    }
}
