//! Guides chosen from a dense loaded groom: production grooms hold 50k-150k strands, and
//! simulating every one as a guide costs seconds a frame (a 100,000 x 32 groom: 35 s of sim per
//! frame on lavapipe). [`select_guides`] keeps `count` strands spread over the scalp by
//! farthest-point sampling on their roots (each pick the root farthest from every root picked so
//! far), so the simulated guides cover the scalp as evenly as the file allows; the render hairs
//! are then interpolated between them like the generated groom's.

use glam::Vec3;

use crate::GuideHairs;

/// Above this many strands a loaded groom is simulated through this many guides unless the
/// scene says otherwise (`sim.guide_count`; the seed simulates 762).
pub const AUTO_LOADED_GUIDES: usize = 4096;

/// How many of `strands` loaded strands to simulate for a requested `guide_count` (0:
/// automatic, every strand up to [`AUTO_LOADED_GUIDES`], that many above).
pub fn loaded_guide_target(strands: usize, guide_count: usize) -> usize {
    let wanted = if guide_count == 0 {
        AUTO_LOADED_GUIDES
    } else {
        guide_count
    };
    strands.min(wanted)
}

/// `count` strand indices of `guides` (increasing), chosen by farthest-point sampling on the
/// roots from the strand nearest the roots' centroid; every strand when `count` is at least the
/// strand count. Deterministic: ties go to the lower index.
pub fn select_guides(guides: &GuideHairs, count: usize) -> Vec<usize> {
    let n = guides.guide_count();
    if count >= n {
        return (0..n).collect();
    }
    let roots: Vec<Vec3> = (0..n).map(|g| guides.root(g)).collect();
    let centroid = roots.iter().copied().sum::<Vec3>() / n as f32;
    // The root farthest from every pick so far (the first on ties).
    let farthest = |d2: &[f32]| {
        let mut best = 0;
        for (i, &d) in d2.iter().enumerate() {
            if d > d2[best] {
                best = i;
            }
        }
        best
    };
    let first = roots
        .iter()
        .enumerate()
        .min_by(|a, b| {
            a.1.distance_squared(centroid)
                .total_cmp(&b.1.distance_squared(centroid))
        })
        .map_or(0, |(i, _)| i);
    // Squared distance of every root to the nearest picked one.
    let mut d2 = vec![f32::INFINITY; n];
    let mut picked = Vec::with_capacity(count);
    let mut next = first;
    for _ in 0..count {
        picked.push(next);
        let p = roots[next];
        for (d, r) in d2.iter_mut().zip(&roots) {
            *d = d.min(r.distance_squared(p));
        }
        next = farthest(&d2);
    }
    picked.sort_unstable();
    picked
}

/// `loaded` with only the strands `picked` (positions, root normals, inverse masses, strand UVs).
pub fn keep_strands(
    loaded: &crate::groom_scene::LoadedGuides,
    picked: &[usize],
) -> crate::groom_scene::LoadedGuides {
    let g = &loaded.guides;
    let n = g.vertices_per_guide;
    crate::groom_scene::LoadedGuides {
        guides: GuideHairs {
            vertices_per_guide: n,
            positions: picked.iter().flat_map(|&k| g.guide(k).iter().copied()).collect(),
            root_normals: picked.iter().map(|&k| g.root_normals[k]).collect(),
        },
        inverse_masses: picked
            .iter()
            .flat_map(|&k| loaded.inverse_masses[k * n..(k + 1) * n].iter().copied())
            .collect(),
        strand_uvs: loaded
            .strand_uvs
            .as_ref()
            .map(|uv| picked.iter().map(|&k| uv[k]).collect()),
    }
}

/// The largest distance from any root of `guides` to the nearest root among `picked` (m): how
/// far a strand lies from the guide that drives its neighbourhood.
pub fn coverage_radius_m(guides: &GuideHairs, picked: &[usize]) -> f32 {
    (0..guides.guide_count())
        .map(|g| {
            let r = guides.root(g);
            picked
                .iter()
                .map(|&k| guides.root(k).distance(r))
                .fold(f32::INFINITY, f32::min)
        })
        .fold(0.0, f32::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid_groom(side: usize) -> GuideHairs {
        // Roots on a side x side grid 1 cm apart, two vertices per strand.
        let mut positions = Vec::new();
        for i in 0..side * side {
            let root = Vec3::new((i % side) as f32 * 0.01, 0.0, (i / side) as f32 * 0.01);
            positions.push(root);
            positions.push(root + Vec3::Y * 0.05);
        }
        GuideHairs {
            vertices_per_guide: 2,
            positions,
            root_normals: vec![Vec3::Y; side * side],
        }
    }

    #[test]
    fn farthest_points_cover_the_scalp_evenly() {
        let g = grid_groom(40);
        let picked = select_guides(&g, 100);
        assert_eq!(picked.len(), 100);
        assert!(picked.windows(2).all(|w| w[0] < w[1]), "distinct and increasing");
        assert_eq!(picked, select_guides(&g, 100), "deterministic");
        // 100 of a 40 x 40 grid: an even 10 x 10 spread leaves every root within about half a
        // 4 cm cell's diagonal (2.8 cm, measured 3.2) of a guide; a strided pick (every 16th
        // strand) leaves whole rows uncovered.
        let fps = coverage_radius_m(&g, &picked);
        let strided: Vec<usize> = (0..100).map(|k| k * 16).collect();
        let naive = coverage_radius_m(&g, &strided);
        println!("coverage radius: farthest points {fps:.4} m, every 16th strand {naive:.4} m");
        assert!(fps <= 0.035, "{fps}");
        assert!(fps < 0.5 * naive);
        // Asking for all (or more) keeps every strand.
        assert_eq!(select_guides(&g, 5000).len(), 1600);
        assert_eq!(loaded_guide_target(100_000, 0), AUTO_LOADED_GUIDES);
        assert_eq!(loaded_guide_target(1_000, 0), 1_000);
        assert_eq!(loaded_guide_target(100_000, 500), 500);
    }
}
