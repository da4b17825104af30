//! Exact f64 transmittance of the groom at its own vertices.
//!
//! Each segment is a flat-capped cylinder of the strand radius around the segment (neighbouring
//! segments of a bent hair overlap or leave a wedge of order `radius * bend angle` at the joint:
//! negligible at render-hair bend angles). The optical depth of a sample point is the sum of the
//! chord lengths, metres, of the ray from the point to the light through every cylinder except
//! the (one or two) segments the point belongs to; `tau = exp(-kappa * optical_depth)`.
//!
//! This density is the one the opacity maps deposit: integrated over a texel's cross-section a
//! cylinder of length `L` holds `pi r^2 L` of chord-area, which is what [`super::osm_cpu`] and
//! `osm_build.vert` spread over the fragments of the segment.
//!
//! An optional opaque sphere (the head) blocks a ray completely: the sample is `occluded`.

use glam::DVec3;

use super::{BoundingSphere, Light, ShadowError, Strands};

/// Exact shadowing of one sample point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceSample {
    /// Sum of chord lengths through other hair segments on the way to the light, metres.
    pub optical_depth_m: f64,
    /// Whether an opaque occluder blocks the ray.
    pub occluded: bool,
}

impl ReferenceSample {
    /// Transmittance `exp(-kappa * optical_depth)`, 0 when occluded; exactly 1 for `kappa = 0`
    /// and an unoccluded point.
    pub fn transmittance(&self, kappa_per_m: f64) -> f64 {
        if self.occluded {
            0.0
        } else {
            (-kappa_per_m * self.optical_depth_m).exp()
        }
    }
}

/// Length of the part of the ray `origin + t * dir`, `0 <= t <= t_max`, inside the flat-capped
/// cylinder of `radius` around the segment `a..b`. `dir` must be a unit vector; `t_max` may be
/// infinite. A zero-length segment has no chord.
pub fn chord_length(origin: DVec3, dir: DVec3, t_max: f64, a: DVec3, b: DVec3, radius: f64) -> f64 {
    chord_interval(origin, dir, t_max, a, b, radius).map_or(0.0, |(lo, hi)| hi - lo)
}

/// The ray parameters `(t_in, t_out)` of [`chord_length`]'s chord, `None` when it is empty.
pub fn chord_interval(
    origin: DVec3,
    dir: DVec3,
    t_max: f64,
    a: DVec3,
    b: DVec3,
    radius: f64,
) -> Option<(f64, f64)> {
    let axis = b - a;
    let length = axis.length();
    if length <= 1e-15 {
        return None;
    }
    let axis = axis / length;
    let w = origin - a;
    let dir_along = dir.dot(axis);
    let w_along = w.dot(axis);
    let (mut lo, mut hi) = (0.0_f64, t_max);
    // Between the two cap planes.
    if dir_along.abs() < 1e-15 {
        if w_along < 0.0 || w_along > length {
            return None;
        }
    } else {
        let t0 = -w_along / dir_along;
        let t1 = (length - w_along) / dir_along;
        lo = lo.max(t0.min(t1));
        hi = hi.min(t0.max(t1));
    }
    // Inside the infinite cylinder: |w_perp + t dir_perp|^2 <= r^2.
    let dir_perp = dir - axis * dir_along;
    let w_perp = w - axis * w_along;
    let qa = dir_perp.length_squared();
    let half_b = w_perp.dot(dir_perp);
    let qc = w_perp.length_squared() - radius * radius;
    if qa < 1e-24 {
        if qc > 0.0 {
            return None;
        }
    } else {
        let disc = half_b * half_b - qa * qc;
        if disc <= 0.0 {
            return None;
        }
        let root = disc.sqrt();
        lo = lo.max((-half_b - root) / qa);
        hi = hi.min((-half_b + root) / qa);
    }
    (hi > lo).then_some((lo, hi))
}

/// Whether the ray `origin + t dir`, `0 < t <= t_max`, passes through `sphere` (a ray that only
/// grazes it, or starts on its surface and leaves, is not blocked).
pub fn ray_hits_sphere(origin: DVec3, dir: DVec3, t_max: f64, sphere: &BoundingSphere) -> bool {
    let r = f64::from(sphere.radius_m);
    let w = origin - sphere.center.as_dvec3();
    let half_b = w.dot(dir);
    let c = w.length_squared() - r * r;
    let disc = half_b * half_b - c;
    if disc <= 0.0 {
        return false;
    }
    let root = disc.sqrt();
    let inside = (-half_b + root).min(t_max) - (-half_b - root).max(0.0);
    inside > 1e-9 * r.max(1e-6)
}

/// The ray from a sample point to the light: unit direction and length (infinite for a
/// directional light); `None` when the point sits on a point light.
fn light_ray(light: &Light, point: DVec3) -> Option<(DVec3, f64)> {
    match *light {
        Light::Directional { toward_light } => Some((toward_light.as_dvec3().normalize(), f64::INFINITY)),
        Light::Point { position } => {
            let to = position.as_dvec3() - point;
            let distance = to.length();
            (distance > 0.0).then(|| (to / distance, distance))
        }
    }
}

fn validate_light(light: &Light) -> Result<(), ShadowError> {
    let ok = match *light {
        Light::Directional { toward_light } => {
            toward_light.is_finite() && toward_light.length_squared() > 1e-20
        }
        Light::Point { position } => position.is_finite(),
    };
    if ok {
        Ok(())
    } else {
        Err(ShadowError::BadLight {
            reason: "light direction is zero or light is not finite",
        })
    }
}

/// Optical depth of vertex `vertex` through the segments `candidates` yields.
fn sample_depth(
    strands: &Strands<'_>,
    light: &Light,
    occluder: Option<&BoundingSphere>,
    vertex: usize,
    candidates: impl Iterator<Item = usize>,
) -> ReferenceSample {
    let positions = strands.positions();
    let origin = positions[vertex].as_dvec3();
    let Some((dir, t_max)) = light_ray(light, origin) else {
        return ReferenceSample {
            optical_depth_m: 0.0,
            occluded: false,
        };
    };
    let radius = f64::from(strands.radius_m());
    let mut sum = 0.0;
    for segment in candidates {
        if strands.vertex_touches_segment(vertex, segment) {
            continue;
        }
        let (a, b) = strands.segment_vertices(segment);
        sum += chord_length(
            origin,
            dir,
            t_max,
            positions[a].as_dvec3(),
            positions[b].as_dvec3(),
            radius,
        );
    }
    ReferenceSample {
        optical_depth_m: sum,
        occluded: occluder.is_some_and(|s| ray_hits_sphere(origin, dir, t_max, s)),
    }
}

/// Exact reference by testing every segment against every vertex: O(vertices x segments), for
/// small grooms and for checking [`reference_grid`].
pub fn reference_brute_force(
    strands: &Strands<'_>,
    light: &Light,
    occluder: Option<&BoundingSphere>,
) -> Result<Vec<ReferenceSample>, ShadowError> {
    validate_light(light)?;
    let segments = strands.segment_count();
    Ok((0..strands.positions().len())
        .map(|v| sample_depth(strands, light, occluder, v, 0..segments))
        .collect())
}

/// Projection of world points onto the plane of rays to the light, in which every ray to the
/// light is a single point: light-plane coordinates for a directional light, `(x / z, y / z)`
/// about the light for a point light.
struct RayPlane {
    origin: DVec3,
    forward: DVec3,
    right: DVec3,
    up: DVec3,
    perspective: bool,
}

impl RayPlane {
    fn new(light: &Light, strands: &Strands<'_>) -> Self {
        let (origin, forward, perspective) = match *light {
            Light::Directional { toward_light } => (DVec3::ZERO, -toward_light.as_dvec3().normalize(), false),
            Light::Point { position } => {
                let p = position.as_dvec3();
                let sphere = super::BoundingSphere::of_strands(strands);
                let to = sphere.center.as_dvec3() - p;
                let f = if to.length() > 1e-9 {
                    to.normalize()
                } else {
                    DVec3::NEG_Y
                };
                (p, f, true)
            }
        };
        let helper = if forward.y.abs() < 0.99 {
            DVec3::Y
        } else {
            DVec3::Z
        };
        let right = forward.cross(helper).normalize();
        let up = right.cross(forward);
        Self {
            origin,
            forward,
            right,
            up,
            perspective,
        }
    }

    /// `(u, v, depth)`; for the perspective case `u, v` are only meaningful for depth > 0.
    fn project(&self, p: DVec3) -> (f64, f64, f64) {
        let q = p - self.origin;
        let depth = q.dot(self.forward);
        let (u, v) = (q.dot(self.right), q.dot(self.up));
        if self.perspective {
            (u / depth, v / depth, depth)
        } else {
            (u, v, depth)
        }
    }
}

/// A segment's conservative footprint in the ray plane: a 2D segment and a half-width.
struct Footprint {
    a: (f64, f64),
    b: (f64, f64),
    half_width: f64,
}

/// Segments binned by where they cross the rays to the light: a uniform grid in the ray plane
/// (each segment in the cells its conservatively widened projection touches). Segments a point
/// light is inside of or beside, and sample points at or behind a point light's plane, fall back
/// to testing everything, so a light inside the groom stays exact.
pub struct SegmentGrid {
    queries: Vec<Option<usize>>,
    offsets: Vec<u32>,
    entries: Vec<u32>,
    global: Vec<u32>,
    segment_count: usize,
}

/// Where a sample point's candidate segments are.
pub enum Candidates<'g> {
    /// The segments of the point's cell plus the global list.
    Cell(&'g [u32], &'g [u32]),
    /// Every segment (the point is at or behind a point light's plane).
    All(usize),
}

impl Candidates<'_> {
    /// Segment indices to test.
    pub fn iter(&self) -> Box<dyn Iterator<Item = usize> + '_> {
        match self {
            Candidates::Cell(local, global) => {
                Box::new(local.iter().chain(global.iter()).map(|&s| s as usize))
            }
            Candidates::All(n) => Box::new(0..*n),
        }
    }
}

impl SegmentGrid {
    /// Bins the segments of `strands` for rays from its vertices to `light`.
    pub fn new(strands: &Strands<'_>, light: &Light) -> Result<Self, ShadowError> {
        validate_light(light)?;
        let positions = strands.positions();
        let radius = f64::from(strands.radius_m());
        let plane = RayPlane::new(light, strands);
        let segment_count = strands.segment_count();

        let projected: Vec<Option<(f64, f64)>> = positions
            .iter()
            .map(|p| {
                let (u, v, depth) = plane.project(p.as_dvec3());
                (!plane.perspective || depth > 1e-9).then_some((u, v))
            })
            .collect();
        let (mut u0, mut v0, mut u1, mut v1) =
            (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
        for &(u, v) in projected.iter().flatten() {
            u0 = u0.min(u);
            v0 = v0.min(v);
            u1 = u1.max(u);
            v1 = v1.max(v);
        }
        let grid_n = ((segment_count as f64).sqrt().round() as usize).clamp(1, 2048);
        let extent = (u1 - u0).max(v1 - v0).max(1e-12);
        let cell = extent / grid_n as f64 * (1.0 + 1e-9);
        let queries = projected
            .iter()
            .map(|q| {
                q.map(|(u, v)| {
                    let i = (((u - u0) / cell) as usize).min(grid_n - 1);
                    let j = (((v - v0) / cell) as usize).min(grid_n - 1);
                    j * grid_n + i
                })
            })
            .collect();

        // None: the segment goes to the global list.
        let footprints: Vec<Option<Footprint>> = (0..segment_count)
            .map(|s| {
                let (ia, ib) = strands.segment_vertices(s);
                let (ua, va, da) = plane.project(positions[ia].as_dvec3());
                let (ub, vb, db) = plane.project(positions[ib].as_dvec3());
                let half_width = if plane.perspective {
                    let z_min = da.min(db) - radius;
                    if z_min <= 1e-6 * radius {
                        return None;
                    }
                    // |d(x/z)| <= r (1 + |x/z|) / (z - r) per axis; x2 covers the diagonal.
                    let spread = 1.0 + ua.abs().max(ub.abs()).max(va.abs()).max(vb.abs());
                    2.0 * radius * spread / z_min
                } else {
                    radius * (1.0 + 1e-9) + 1e-12
                };
                Some(Footprint {
                    a: ((ua - u0) / cell, (va - v0) / cell),
                    b: ((ub - u0) / cell, (vb - v0) / cell),
                    half_width: half_width / cell,
                })
            })
            .collect();

        // A segment that would cover more than a quarter of the grid goes global too.
        let cells = grid_n * grid_n;
        let is_global: Vec<bool> = footprints
            .iter()
            .map(|fp| match fp {
                None => true,
                Some(fp) => !for_each_cell(fp, grid_n, cells / 4 + 1, |_| {}),
            })
            .collect();
        let global: Vec<u32> = (0..segment_count)
            .filter(|&s| is_global[s])
            .map(|s| s as u32)
            .collect();
        let mut offsets = vec![0_u32; cells + 1];
        for (s, fp) in footprints.iter().enumerate() {
            if let (Some(fp), false) = (fp, is_global[s]) {
                for_each_cell(fp, grid_n, usize::MAX, |c| offsets[c + 1] += 1);
            }
        }
        for c in 0..cells {
            offsets[c + 1] += offsets[c];
        }
        let mut fill = offsets.clone();
        let mut entries = vec![0_u32; offsets[cells] as usize];
        for (s, fp) in footprints.iter().enumerate() {
            if let (Some(fp), false) = (fp, is_global[s]) {
                for_each_cell(fp, grid_n, usize::MAX, |c| {
                    entries[fill[c] as usize] = s as u32;
                    fill[c] += 1;
                });
            }
        }
        Ok(Self {
            queries,
            offsets,
            entries,
            global,
            segment_count,
        })
    }

    /// The segments the ray line through vertex `vertex` (towards and away from the light) may
    /// cross.
    pub fn candidates(&self, vertex: usize) -> Candidates<'_> {
        match self.queries.get(vertex).copied().flatten() {
            Some(c) => Candidates::Cell(
                &self.entries[self.offsets[c] as usize..self.offsets[c + 1] as usize],
                &self.global,
            ),
            None => Candidates::All(self.segment_count),
        }
    }
}

/// Exact reference accelerated by [`SegmentGrid`]: the same sums as [`reference_brute_force`]
/// (up to summation order) at a cost of about (vertices x segments per cell).
pub fn reference_grid(
    strands: &Strands<'_>,
    light: &Light,
    occluder: Option<&BoundingSphere>,
) -> Result<Vec<ReferenceSample>, ShadowError> {
    let grid = SegmentGrid::new(strands, light)?;
    Ok(parallel_map(strands.positions().len(), |v| {
        sample_depth(strands, light, occluder, v, grid.candidates(v).iter())
    }))
}

/// [`reference_grid`] at the listed vertices only (for grooms whose every vertex would take
/// minutes): entry `i` is vertex `vertices[i]`'s sample. An index past the groom is refused.
pub fn reference_grid_at(
    strands: &Strands<'_>,
    light: &Light,
    occluder: Option<&BoundingSphere>,
    vertices: &[usize],
) -> Result<Vec<ReferenceSample>, ShadowError> {
    let count = strands.positions().len();
    if let Some(&bad) = vertices.iter().find(|&&v| v >= count) {
        return Err(ShadowError::LengthMismatch {
            what: "sample vertex index against the groom's vertex count",
            expected: count,
            got: bad,
        });
    }
    let grid = SegmentGrid::new(strands, light)?;
    Ok(parallel_map(vertices.len(), |i| {
        let v = vertices[i];
        sample_depth(strands, light, occluder, v, grid.candidates(v).iter())
    }))
}

/// Every other segment the whole ray line through vertex `vertex` crosses, in front of and behind
/// the vertex: `(world midpoint of the chord, chord length m)`. This is what a map of ideal
/// resolution holds along the vertex's texel (less the vertex's own segments), used to measure
/// the slicing error alone.
pub fn ray_line_profile(
    strands: &Strands<'_>,
    light: &Light,
    grid: &SegmentGrid,
    vertex: usize,
) -> Vec<(DVec3, f64)> {
    let positions = strands.positions();
    let p = positions[vertex].as_dvec3();
    let (origin, dir) = match *light {
        Light::Directional { toward_light } => {
            let d = -toward_light.as_dvec3().normalize();
            let sphere = super::BoundingSphere::of_strands(strands);
            (
                p - d * (4.0 * f64::from(sphere.radius_m) + p.distance(sphere.center.as_dvec3())),
                d,
            )
        }
        Light::Point { position } => {
            let l = position.as_dvec3();
            let Some(d) = (p - l).try_normalize() else {
                return Vec::new();
            };
            (l, d)
        }
    };
    let radius = f64::from(strands.radius_m());
    grid.candidates(vertex)
        .iter()
        .filter(|&s| !strands.vertex_touches_segment(vertex, s))
        .filter_map(|s| {
            let (a, b) = strands.segment_vertices(s);
            let (lo, hi) = chord_interval(
                origin,
                dir,
                f64::INFINITY,
                positions[a].as_dvec3(),
                positions[b].as_dvec3(),
                radius,
            )?;
            Some((origin + dir * (0.5 * (lo + hi)), hi - lo))
        })
        .collect()
}

/// Calls `visit` for every grid cell the footprint may touch; returns false (and stops early)
/// once more than `max_cells` are visited.
fn for_each_cell(fp: &Footprint, n: usize, max_cells: usize, mut visit: impl FnMut(usize)) -> bool {
    let hw = fp.half_width;
    let ((x0, y0), (x1, y1)) = (fp.a, fp.b);
    let last = (n - 1) as f64;
    let row_lo = (y0.min(y1) - hw).floor().clamp(0.0, last) as usize;
    let row_hi = (y0.max(y1) + hw).floor().clamp(0.0, last) as usize;
    if y0.max(y1) + hw < 0.0 || y0.min(y1) - hw > n as f64 {
        return true;
    }
    let dy = y1 - y0;
    let mut visited = 0_usize;
    for row in row_lo..=row_hi {
        let (band_lo, band_hi) = (row as f64 - hw, row as f64 + 1.0 + hw);
        let (t_lo, t_hi) = if dy.abs() < 1e-300 {
            if y0 < band_lo || y0 > band_hi {
                continue;
            }
            (0.0, 1.0)
        } else {
            let ta = (band_lo - y0) / dy;
            let tb = (band_hi - y0) / dy;
            (ta.min(tb).max(0.0), ta.max(tb).min(1.0))
        };
        if t_lo > t_hi {
            continue;
        }
        let xa = x0 + (x1 - x0) * t_lo;
        let xb = x0 + (x1 - x0) * t_hi;
        let (xmin, xmax) = (xa.min(xb) - hw, xa.max(xb) + hw);
        if xmax < 0.0 || xmin > n as f64 {
            continue;
        }
        let col_lo = xmin.floor().clamp(0.0, last) as usize;
        let col_hi = xmax.floor().clamp(0.0, last) as usize;
        visited += col_hi - col_lo + 1;
        if visited > max_cells {
            return false;
        }
        for col in col_lo..=col_hi {
            visit(row * n + col);
        }
    }
    true
}

/// `(0..count).map(f)` over the available cores, order kept.
pub(super) fn parallel_map<T: Send, F: Fn(usize) -> T + Sync>(count: usize, f: F) -> Vec<T> {
    let threads = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
        .clamp(1, 16);
    if threads == 1 || count < 256 {
        return (0..count).map(f).collect();
    }
    let chunk = count.div_ceil(threads);
    let f = &f;
    std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|t| {
                scope.spawn(move || {
                    (t * chunk..((t + 1) * chunk).min(count))
                        .map(f)
                        .collect::<Vec<T>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap_or_default())
            .collect()
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    const R: f64 = 1e-3;

    #[test]
    fn chord_matches_hand_computed_cases() {
        let (a, b) = (DVec3::new(-1.0, 0.0, 0.0), DVec3::new(1.0, 0.0, 0.0));
        let down = DVec3::new(0.0, -1.0, 0.0);
        // Through the axis, perpendicular: the diameter.
        let c = chord_length(DVec3::new(0.0, 1.0, 0.0), down, f64::INFINITY, a, b, R);
        assert!((c - 2.0 * R).abs() < 1e-12, "{c}");
        // Offset by half a radius: 2 sqrt(r^2 - (r/2)^2) = sqrt(3) r.
        let o = DVec3::new(0.3, 1.0, 0.5 * R);
        let c = chord_length(o, down, f64::INFINITY, a, b, R);
        assert!((c - 3.0_f64.sqrt() * R).abs() < 1e-12, "{c}");
        // Missing it, beyond the caps, behind the origin, or cut by t_max.
        assert_eq!(
            chord_length(DVec3::new(0.0, 1.0, 2.0 * R), down, 9.0, a, b, R),
            0.0
        );
        assert_eq!(chord_length(DVec3::new(1.5, 1.0, 0.0), down, 9.0, a, b, R), 0.0);
        assert_eq!(chord_length(DVec3::new(0.0, -1.0, 0.0), down, 9.0, a, b, R), 0.0);
        assert_eq!(chord_length(DVec3::new(0.0, 1.0, 0.0), down, 0.5, a, b, R), 0.0);
        // Starting on the axis: one radius.
        let c = chord_length(DVec3::ZERO, down, 9.0, a, b, R);
        assert!((c - R).abs() < 1e-12);
        // Along the axis from outside: the full length 2.
        let c = chord_length(DVec3::new(-3.0, 0.0, 0.0), DVec3::X, 9.0, a, b, R);
        assert!((c - 2.0).abs() < 1e-12);
        // At 45 degrees through the axis: 2 r / sin(45 deg).
        let d = DVec3::new(1.0, -1.0, 0.0).normalize();
        let c = chord_length(DVec3::new(-1.0, 1.0, 0.0), d, 9.0, a, b, R);
        assert!((c - 2.0 * R * 2.0_f64.sqrt()).abs() < 1e-12, "{c}");
        // Degenerate segment.
        assert_eq!(chord_length(DVec3::Y, down, 9.0, a, a, R), 0.0);
    }

    #[test]
    fn sphere_blocks_rays_through_it_only() {
        let s = BoundingSphere {
            center: Vec3::ZERO,
            radius_m: 0.1,
        };
        let up = DVec3::Y;
        let pole = f64::from(0.1_f32);
        assert!(ray_hits_sphere(DVec3::new(0.0, -0.2, 0.0), up, f64::INFINITY, &s));
        assert!(!ray_hits_sphere(DVec3::new(0.0, 0.2, 0.0), up, f64::INFINITY, &s));
        assert!(!ray_hits_sphere(
            DVec3::new(0.2, -0.2, 0.0),
            up,
            f64::INFINITY,
            &s
        ));
        // On the lit pole, leaving: not blocked; on the dark pole, entering: blocked.
        assert!(!ray_hits_sphere(
            DVec3::new(0.0, pole, 0.0),
            up,
            f64::INFINITY,
            &s
        ));
        assert!(ray_hits_sphere(
            DVec3::new(0.0, -pole, 0.0),
            up,
            f64::INFINITY,
            &s
        ));
        // Light between the point and the sphere.
        assert!(!ray_hits_sphere(DVec3::new(0.0, -0.3, 0.0), up, 0.1, &s));
    }
}
