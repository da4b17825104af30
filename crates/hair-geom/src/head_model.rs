//! The project's own procedural head and skull-cap (scalp) meshes.
//!
//! # Frame
//! Metres, right-handed, **Y up, the face looking toward +Z**, +X to the head's left. The origin
//! ([`HEAD_CENTRE`]) is inside the cranium at about ear height: the crown is at y = +0.125 m and the
//! chin at y = -0.105 m (0.23 m crown to chin); the neck runs down to y = [`NECK_BOTTOM_Y_M`].
//!
//! # Construction
//! The head is star-shaped about the origin: every direction `d` has one surface radius `r(d)`.
//! `r(d)` is a smooth maximum (log-sum-exp, blend width about 1/[`BLEND_SHARPNESS_PER_M`] = 8 mm) of the
//! far ray intersections with a set of ellipsoids (cranium, jaw, chin, brow ridge, cheek bones,
//! nose, lips, ears) and an elliptic neck column, minus small Gaussian dents for the eye sockets.
//! A union of shapes visible from the origin is star-shaped, so a latitude/longitude grid of
//! directions displaced to `r(d)` gives a closed, non-self-intersecting mesh. Longitudes are
//! packed twice as densely at the face as at the back. Winding is counter-clockwise seen from
//! outside; normals are area-weighted face normals.
//!
//! The scalp is the subset of head triangles above a hairline height that depends on the azimuth
//! (forehead, temples, above the ears, the nape); it shares the head's vertices exactly.

use std::path::Path;

use glam::{DMat3, DVec3, Vec3};

use crate::{obj::write_obj, GeomError, TriMesh};

/// The head centre (origin of the head frame), metres.
pub const HEAD_CENTRE: Vec3 = Vec3::ZERO;
/// Height of the flat bottom of the neck column, metres.
pub const NECK_BOTTOM_Y_M: f64 = -0.22;
/// Sharpness `k` of the log-sum-exp union, 1/m: shapes blend over about 1/k = 8 mm.
pub const BLEND_SHARPNESS_PER_M: f64 = 130.0;
/// Number of latitude bands of the default head mesh (pole to pole).
pub const DEFAULT_LATITUDE_BANDS: usize = 80;
/// Number of longitude columns of the default head mesh.
pub const DEFAULT_LONGITUDE_COLUMNS: usize = 124;

/// An ellipsoid primitive, optionally pitched about its local X axis.
struct Ellipsoid {
    centre: DVec3,
    radii: DVec3,
    /// Rotation about X (radians, positive tips local +Y toward +Z).
    pitch_rad: f64,
}

impl Ellipsoid {
    const fn new(c: [f64; 3], r: [f64; 3], pitch_rad: f64) -> Self {
        Self {
            centre: DVec3::new(c[0], c[1], c[2]),
            radii: DVec3::new(r[0], r[1], r[2]),
            pitch_rad,
        }
    }

    /// Far intersection distance of the ray `t d` (t > 0) from the origin, if any.
    fn far_hit(&self, d: DVec3) -> Option<f64> {
        let rot = DMat3::from_rotation_x(self.pitch_rad);
        let inv = rot.transpose();
        let o = inv * (-self.centre) / self.radii;
        let v = inv * d / self.radii;
        let a = v.dot(v);
        let b = o.dot(v);
        let c = o.dot(o) - 1.0;
        let disc = b * b - a * c;
        if disc < 0.0 {
            return None;
        }
        let t = (-b + disc.sqrt()) / a;
        (t > 0.0).then_some(t)
    }
}

/// Primitives of the head, in the head frame (metres).
const HEAD_SHAPES: [Ellipsoid; 13] = [
    // Cranium: 0.15 wide, 0.21 tall, 0.195 deep.
    Ellipsoid::new([0.0, 0.02, -0.01], [0.075, 0.105, 0.098], 0.0),
    // Jaw and lower face, tipped so the front reaches down to the chin.
    Ellipsoid::new([0.0, -0.045, 0.024], [0.057, 0.06, 0.072], 0.35),
    // Chin.
    Ellipsoid::new([0.0, -0.087, 0.064], [0.024, 0.018, 0.022], 0.0),
    // Brow ridge.
    Ellipsoid::new([0.0, 0.033, 0.076], [0.05, 0.014, 0.015], 0.0),
    // Cheek bones.
    Ellipsoid::new([0.04, -0.014, 0.052], [0.022, 0.019, 0.024], 0.0),
    Ellipsoid::new([-0.04, -0.014, 0.052], [0.022, 0.019, 0.024], 0.0),
    // Nose bridge, tipped so its lower end comes forward.
    Ellipsoid::new([0.0, -0.01, 0.094], [0.01, 0.03, 0.014], 0.45),
    // Nose tip and nostrils.
    Ellipsoid::new([0.0, -0.034, 0.103], [0.017, 0.011, 0.013], 0.0),
    // Lips.
    Ellipsoid::new([0.0, -0.062, 0.083], [0.022, 0.009, 0.011], 0.0),
    // Ears (volume only), tipped back a little.
    Ellipsoid::new([0.071, -0.004, -0.01], [0.013, 0.03, 0.019], -0.2),
    Ellipsoid::new([-0.071, -0.004, -0.01], [0.013, 0.03, 0.019], -0.2),
    // Back of the skull (occipital bulge).
    Ellipsoid::new([0.0, 0.0, -0.05], [0.066, 0.07, 0.06], 0.0),
    // Forehead fullness.
    Ellipsoid::new([0.0, 0.06, 0.03], [0.065, 0.06, 0.06], 0.0),
];

/// Neck column: elliptic cylinder about a vertical axis through (0, *, NECK_AXIS_Z_M).
const NECK_AXIS_Z_M: f64 = -0.02;
const NECK_RADIUS_X_M: f64 = 0.056;
const NECK_RADIUS_Z_M: f64 = 0.052;
const NECK_TOP_Y_M: f64 = 0.02;

fn neck_far_hit(d: DVec3) -> Option<f64> {
    // Origin is inside the column, so the far hit is the nearest exit through side or cap.
    let ox = 0.0 / NECK_RADIUS_X_M;
    let oz = -NECK_AXIS_Z_M / NECK_RADIUS_Z_M;
    let vx = d.x / NECK_RADIUS_X_M;
    let vz = d.z / NECK_RADIUS_Z_M;
    let a = vx * vx + vz * vz;
    let b = ox * vx + oz * vz;
    let c = ox * ox + oz * oz - 1.0;
    let side = if a > 1e-15 {
        (-b + (b * b - a * c).sqrt()) / a
    } else {
        f64::INFINITY
    };
    let cap = if d.y < 0.0 {
        NECK_BOTTOM_Y_M / d.y
    } else if d.y > 0.0 {
        NECK_TOP_Y_M / d.y
    } else {
        f64::INFINITY
    };
    Some(side.min(cap))
}

/// Eye-socket dents: (unit direction, depth m, angular sigma rad).
fn eye_dent(d: DVec3) -> f64 {
    let mut dent = 0.0;
    for sx in [1.0, -1.0] {
        let c = DVec3::new(0.033 * sx, 0.012, 0.088).normalize();
        let ang = d.dot(c).clamp(-1.0, 1.0).acos();
        let sigma = 0.11;
        dent += 0.006 * (-(ang * ang) / (2.0 * sigma * sigma)).exp();
    }
    dent
}

/// Surface radius (m) of the head in unit direction `d` from [`HEAD_CENTRE`].
pub fn head_radius(d: DVec3) -> f64 {
    let k = BLEND_SHARPNESS_PER_M;
    let hits: Vec<f64> = HEAD_SHAPES
        .iter()
        .filter_map(|e| e.far_hit(d))
        .chain(neck_far_hit(d))
        .collect();
    let tmax = hits.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let sum: f64 = hits.iter().map(|t| (k * (t - tmax)).exp()).sum();
    tmax + sum.ln() / k - eye_dent(d)
}

/// Direction for polar angle `theta` from +Y and azimuth `phi` from +Z toward +X.
fn direction(theta: f64, phi: f64) -> DVec3 {
    DVec3::new(theta.sin() * phi.sin(), theta.cos(), theta.sin() * phi.cos())
}

/// Azimuth of column `j` of `cols`: denser at the face (phi = 0) than at the back.
fn column_azimuth(j: usize, cols: usize) -> f64 {
    let s = -std::f64::consts::PI + std::f64::consts::TAU * j as f64 / cols as f64;
    s - 0.5 * s.sin()
}

/// Generates the head mesh on a `bands` x `cols` latitude/longitude grid (see the module docs).
/// Triangles: `2 cols (bands - 1)`.
pub fn generate_head(bands: usize, cols: usize) -> Result<TriMesh, GeomError> {
    if bands < 3 || cols < 3 {
        return Err(GeomError::InvalidParams {
            what: format!("head grid {bands} x {cols}: need at least 3 x 3"),
        });
    }
    let mut positions = Vec::with_capacity((bands - 1) * cols + 2);
    positions.push(Vec3::new(0.0, head_radius(DVec3::Y) as f32, 0.0));
    for i in 1..bands {
        let theta = std::f64::consts::PI * i as f64 / bands as f64;
        for j in 0..cols {
            let d = direction(theta, column_azimuth(j, cols));
            positions.push((d * head_radius(d)).as_vec3());
        }
    }
    let bottom = positions.len() as u32;
    positions.push(Vec3::new(0.0, -head_radius(-DVec3::Y) as f32, 0.0));
    let ring = |i: usize, j: usize| (1 + (i - 1) * cols + j % cols) as u32;
    let mut indices = Vec::with_capacity(6 * cols * (bands - 1));
    // Azimuth grows from +Z toward +X, which seen from above (outside, at the crown) is
    // counter-clockwise, so the outward order is pole -> this column -> next column.
    for j in 0..cols {
        indices.extend([0, ring(1, j), ring(1, j + 1)]);
    }
    for i in 1..bands - 1 {
        for j in 0..cols {
            let (a, b) = (ring(i, j), ring(i, j + 1));
            let (c, d) = (ring(i + 1, j), ring(i + 1, j + 1));
            indices.extend([a, c, d, a, d, b]);
        }
    }
    for j in 0..cols {
        indices.extend([bottom, ring(bands - 1, j + 1), ring(bands - 1, j)]);
    }
    let normals = TriMesh::compute_vertex_normals(&positions, &indices);
    Ok(TriMesh {
        positions,
        normals,
        indices,
    })
}

/// Hairline height (m) as a function of azimuth `|phi|` (0 = forehead, pi = nape): piecewise
/// linear through (|phi| rad, y m) knots.
pub fn hairline_height_m(phi_abs_rad: f64) -> f64 {
    const KNOTS: [(f64, f64); 8] = [
        (0.0, 0.086),
        (0.45, 0.078),
        (0.8, 0.058),
        (1.1, 0.046),
        (1.35, 0.04),
        (2.05, 0.04),
        (2.45, -0.02),
        (std::f64::consts::PI, -0.058),
    ];
    let x = phi_abs_rad.clamp(0.0, std::f64::consts::PI);
    for w in KNOTS.windows(2) {
        let ((x0, y0), (x1, y1)) = (w[0], w[1]);
        if x <= x1 {
            return y0 + (y1 - y0) * (x - x0) / (x1 - x0);
        }
    }
    KNOTS[KNOTS.len() - 1].1
}

/// True where hair grows: above the hairline and not below the skull (the neck).
pub fn is_scalp_point(p: Vec3) -> bool {
    let phi = f64::from(p.x).atan2(f64::from(p.z)).abs();
    f64::from(p.y) > hairline_height_m(phi)
}

/// The scalp: head triangles whose three corners are all scalp points.
pub fn scalp_from_head(head: &TriMesh) -> TriMesh {
    let keep = (0..head.triangle_count()).filter(|&t| head.triangle(t).iter().all(|p| is_scalp_point(*p)));
    head.submesh(keep)
}

/// Writes `head.obj` and `scalp.obj` (default resolution) into `dir`; returns their paths.
pub fn write_default_assets(dir: &Path) -> Result<[std::path::PathBuf; 2], GeomError> {
    let head = generate_head(DEFAULT_LATITUDE_BANDS, DEFAULT_LONGITUDE_COLUMNS)?;
    let scalp = scalp_from_head(&head);
    let head_path = dir.join("head.obj");
    let scalp_path = dir.join("scalp.obj");
    let note = "generated by hair-geom head_model (cargo run -p hair-geom --example gen_assets)\n\
                frame: metres, Y up, face toward +Z, origin at the head centre";
    write_obj(&head_path, &head, &format!("nalu-rs head mesh\n{note}"))?;
    write_obj(
        &scalp_path,
        &scalp,
        &format!("nalu-rs scalp (skull cap) mesh\n{note}"),
    )?;
    Ok([head_path, scalp_path])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::obj::obj_string;

    fn default_head() -> TriMesh {
        generate_head(DEFAULT_LATITUDE_BANDS, DEFAULT_LONGITUDE_COLUMNS).unwrap()
    }

    #[test]
    fn head_has_human_proportions() {
        let h = default_head();
        let crown = head_radius(DVec3::Y);
        // Chin: lowest point of the face, searched over forward-down directions (independent of
        // the mesh).
        let chin = h
            .positions
            .iter()
            .filter(|p| p.z > 0.05)
            .map(|p| p.y)
            .fold(f32::INFINITY, f32::min);
        let (lo, hi) = h.bounds().unwrap();
        let width = hi.x - lo.x;
        let depth = hi.z - lo.z;
        let height = crown as f32 - chin;
        println!(
            "head: {} tris, {} verts, crown {crown:.4} m, chin {chin:.4} m, crown-chin {height:.4} m, \
             width {width:.4} m (with ears), depth {depth:.4} m (with nose), neck to {:.3} m",
            h.triangle_count(),
            h.positions.len(),
            lo.y
        );
        assert!((5_000..=20_000).contains(&h.triangle_count()));
        assert!((0.21..=0.25).contains(&height), "crown to chin {height}");
        assert!((0.14..=0.20).contains(&width));
        assert!((0.19..=0.25).contains(&depth));
        // The nose is the most forward point, near the face's midline and below the eyes.
        let nose = h
            .positions
            .iter()
            .copied()
            .max_by(|a, b| a.z.total_cmp(&b.z))
            .unwrap();
        println!("nose tip at {nose:?}");
        assert!(nose.x.abs() < 0.01 && (-0.06..0.0).contains(&nose.y));
    }

    #[test]
    fn head_is_closed_and_outward() {
        let h = default_head();
        let vol = h.signed_volume();
        println!("head volume {:.5} m^3 ({:.2} l)", vol, vol * 1e3);
        // An adult head + neck stub: roughly 4-6 litres.
        assert!((0.003..0.008).contains(&vol));
        // Every edge shared by exactly two triangles, in opposite directions (closed, consistent).
        let mut edges = std::collections::HashMap::new();
        for t in h.indices.chunks_exact(3) {
            for k in 0..3 {
                *edges.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
            }
        }
        assert!(edges
            .iter()
            .all(|(&(a, b), &n)| n == 1 && edges.get(&(b, a)) == Some(&1)));
        // Face normals point away from the centre (star-shaped).
        let inward = (0..h.triangle_count())
            .filter(|&t| {
                let [a, b, c] = h.triangle(t);
                (b - a).cross(c - a).dot(a + b + c) <= 0.0
            })
            .count();
        println!("inward-facing triangles: {inward}");
        assert_eq!(inward, 0);
    }

    #[test]
    fn scalp_is_the_top_and_back() {
        let h = default_head();
        let s = scalp_from_head(&h);
        let frac = s.area() / h.area();
        println!(
            "scalp: {} tris, {} verts, area {:.4} m^2 = {:.1} % of the head",
            s.triangle_count(),
            s.positions.len(),
            s.area(),
            100.0 * frac
        );
        assert!((0.2..0.5).contains(&frac));
        // No scalp on the face (front, below the hairline) or the neck.
        assert!(s
            .positions
            .iter()
            .all(|p| !(p.z > 0.06 && p.y < 0.05) && p.y > -0.07));
        // The crown is in.
        assert!(s.positions.iter().any(|p| p.y > 0.12));
    }

    #[test]
    fn committed_assets_are_regenerated_byte_identically() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets");
        let out = std::env::temp_dir().join(format!("hair-geom-assets-{}", std::process::id()));
        std::fs::create_dir_all(&out).unwrap();
        write_default_assets(&out).unwrap();
        for name in ["head.obj", "scalp.obj"] {
            let committed = std::fs::read(dir.join(name)).unwrap();
            let fresh = std::fs::read(out.join(name)).unwrap();
            println!(
                "{name}: {} bytes committed, {} regenerated",
                committed.len(),
                fresh.len()
            );
            assert!(committed == fresh, "{name} differs from a fresh generation");
        }
        // And the in-memory head formats to the same text as the file body.
        let text = obj_string(&default_head(), "x");
        assert!(String::from_utf8(std::fs::read(dir.join("head.obj")).unwrap())
            .unwrap()
            .ends_with(text.split_once("\nv ").map(|(_, b)| b).unwrap()));
    }

    #[test]
    fn bad_grid_is_error() {
        assert!(generate_head(2, 10).is_err());
    }
}
