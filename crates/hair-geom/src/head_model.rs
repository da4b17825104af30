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
//!
//! # The drawn skin
//! [`head_radius`] is the collision head (`assets/head.obj`): the hair grows from its scalp and
//! its collision spheres are fitted greedily inside it, so any change moves them all. The skin
//! the main pass draws ([`crate::head_parts`]) has its own radius, [`skin_radius`]: the same
//! shapes with eye sockets deep enough to seat the eyeballs ([`EyeFrame`],
//! [`carve_eye_sockets`]) and the neck run on into the shoulders.

use std::path::Path;

use glam::{DMat3, DVec2, DVec3, Vec3};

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

fn neck_far_hit(d: DVec3, bottom_y_m: f64) -> Option<f64> {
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
        bottom_y_m / d.y
    } else if d.y > 0.0 {
        NECK_TOP_Y_M / d.y
    } else {
        f64::INFINITY
    };
    Some(side.min(cap))
}

/// Shallow eye-socket dents `depth_m` deep at their centres (angular sigma 0.11 rad).
fn eye_dent(d: DVec3, depth_m: f64) -> f64 {
    let mut dent = 0.0;
    for sx in [1.0, -1.0] {
        let c = DVec3::new(0.033 * sx, 0.012, 0.088).normalize();
        let ang = d.dot(c).clamp(-1.0, 1.0).acos();
        let sigma = 0.11;
        dent += depth_m * (-(ang * ang) / (2.0 * sigma * sigma)).exp();
    }
    dent
}

/// Depth of the collision head's eye dents, m.
const HEAD_EYE_DENT_M: f64 = 0.006;
/// Depth of the drawn skin's eye dents, m: shallower, so the face stands in front of the eyeball
/// around the sockets that [`carve_eye_sockets`] cuts.
const SKIN_EYE_DENT_M: f64 = 0.002;
/// The drawn skin's neck column is cut here (m), inside the shoulders of
/// [`crate::head_parts`], where the cut is never seen.
pub const SKIN_NECK_BOTTOM_Y_M: f64 = -0.27;

/// Radius of each eyeball, m (an adult's is 12 mm).
pub const EYE_RADIUS_M: f64 = 0.012;
/// Centre of the left eyeball (+X), m; the right one mirrors it in X. 64 mm apart, at the
/// height between brow ridge and cheek bones, deep enough that the cornea sits just in front of
/// the socket (see [`carve_eye_sockets`]).
pub const LEFT_EYE_CENTRE_M: DVec3 = DVec3::new(0.032, 0.012, 0.0635);
/// Each pupil axis turns this far (rad) from +Z toward the nose: a slight convergence, as on a
/// subject looking at something a metre or so away.
pub const EYE_CONVERGENCE_RAD: f64 = 0.03;
/// The socket's floor lies this far (m) inside the eyeball surface, so the skin never shows
/// through the eye, and the cornea stands this far in front of it along the pupil axis.
pub const SOCKET_FLOOR_DEPTH_M: f64 = 0.0015;

/// Socket opening in the eye's socket coordinates (see [`EyeFrame::socket_coords`], rad):
/// half-widths lateral, medial, up, down, where the skin is back on the face. Each ends at least
/// 15 degrees short of where the lid sphere turns edge-on seen from the origin (medially at about
/// 70 degrees: the eye lies 28 degrees off +Z seen from there), where the mask's coordinates
/// would change too fast with the direction for the head grid.
const SOCKET_HALF_ANGLES_RAD: [f64; 4] = [1.9, 0.96, 0.96, 1.18];
/// The socket floor's half-widths (as [`SOCKET_HALF_ANGLES_RAD`]): each at least one head-grid
/// cell (10-15 degrees of the eyeball) outside the lids' opening, so only the finely meshed lids
/// draw the eye's outline, never the coarse head grid. Between floor and opening edge the skin
/// lies just under the lid shell ([`SOCKET_BAND_RADIUS_M`]), so it comes out from under the lid
/// at a shallow angle.
const SOCKET_FLOOR_HALF_ANGLES_RAD: [f64; 4] = [1.66, 0.89, 0.58, 0.84];
/// The skin blends between levels over this angle (rad) inside each edge.
const SOCKET_EDGE_RAD: f64 = 0.17;
/// Radius (m) of the sphere about the eye centre on which the socket opening is masked: the lid
/// shell's, near the skin the mask decides about.
const SOCKET_MASK_RADIUS_M: f64 = EYE_RADIUS_M + 0.0015;
/// Radius (m) about the eye centre of the skin between the floor and the opening's edge: 0.7 mm
/// under the lid shell.
const SOCKET_BAND_RADIUS_M: f64 = EYE_RADIUS_M + 0.0008;
/// Smoothing (m^2) of the square roots at a sphere's outline seen from the origin (about 1 mm).
const SOCKET_OUTLINE_SMOOTHING_M2: f64 = 2e-6;
/// Sharpness of the soft maximum laying the skin into the socket, 1/m (0.5 mm).
const SOCKET_SOFTNESS_PER_M: f64 = 2000.0;

/// One eye's frame in the head frame: unit pupil axis, up and lateral (away from the nose).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EyeFrame {
    /// Centre of the eyeball, m.
    pub centre: DVec3,
    /// Unit pupil axis (looking forward, slightly converged).
    pub axis: DVec3,
    /// Unit up, orthogonal to the axis.
    pub up: DVec3,
    /// Unit lateral (toward the temple), orthogonal to both.
    pub lateral: DVec3,
}

impl EyeFrame {
    /// The left eye (`side` = 1, +X) or the right one (`side` = -1).
    pub fn new(side: f64) -> Self {
        let side = side.signum();
        let centre = DVec3::new(
            LEFT_EYE_CENTRE_M.x * side,
            LEFT_EYE_CENTRE_M.y,
            LEFT_EYE_CENTRE_M.z,
        );
        let (s, c) = EYE_CONVERGENCE_RAD.sin_cos();
        let axis = DVec3::new(-side * s, 0.0, c);
        let up = DVec3::Y;
        Self {
            centre,
            axis,
            up,
            lateral: up.cross(axis) * side,
        }
    }

    /// Both eyes, left (+X) first.
    pub fn both() -> [Self; 2] {
        [Self::new(1.0), Self::new(-1.0)]
    }

    /// Socket coordinates of the unit direction `q` from the eye centre: the polar angle from
    /// the pupil axis along the direction's azimuth, as (lateral, up) components (rad). Polar
    /// coordinates about the pupil, so equal angles are equal arcs on the eyeball.
    pub fn socket_coords(&self, q: DVec3) -> DVec2 {
        let polar = q.dot(self.axis).clamp(-1.0, 1.0).acos();
        let side = DVec2::new(q.dot(self.lateral), q.dot(self.up));
        side.try_normalize().map_or(DVec2::ZERO, |s| s * polar)
    }

    /// The unit direction from the eye centre with socket coordinates `p` (inverse of
    /// [`Self::socket_coords`]).
    pub fn direction_at(&self, p: DVec2) -> DVec3 {
        let polar = p.length();
        let side = p.try_normalize().unwrap_or(DVec2::X);
        self.axis * polar.cos() + (self.lateral * side.x + self.up * side.y) * polar.sin()
    }
}

/// 1 inside the region of socket coordinates `p` with half-widths `half` (lateral, medial,
/// up, down; quarter ellipses), falling smoothly to 0 over [`SOCKET_EDGE_RAD`] inside its edge.
fn socket_mask(p: DVec2, half: [f64; 4]) -> f64 {
    let [lat, med, up, down] = half;
    let u = p.x / if p.x > 0.0 { lat } else { med };
    let v = p.y / if p.y > 0.0 { up } else { down };
    let rho = (u * u + v * v).sqrt();
    if rho >= 1.0 {
        return 0.0;
    }
    // Angular distance to the edge along the direction from the pupil.
    let to_edge = if rho > 0.0 {
        (1.0 - rho) * p.length() / rho
    } else {
        f64::INFINITY
    };
    let s = (to_edge / SOCKET_EDGE_RAD).min(1.0);
    s * s * (3.0 - 2.0 * s)
}

/// `radius` (m, of the head without sockets in unit direction `d`) with the eye sockets carved.
/// Inside each socket's floor region the skin lies on the far side (seen from the origin) of a
/// sphere [`SOCKET_FLOOR_DEPTH_M`] inside the eyeball, so the cornea stands that far proud of it
/// and no skin shows through the eye; around it, out to the opening's edge, just under the lid
/// shell; then it blends back to the face. Rays from the origin meet the eye obliquely and toward
/// the nose they pass beside these spheres, so their square roots are smoothed past the
/// outlines, where the skin follows the ray's points nearest the eye centre (still inside the
/// eyeball or under the lid). The masks end well inside the lid sphere's outline, so the radius
/// stays a continuous single-valued function of `d`; outside both openings `radius` is
/// returned unchanged (bit for bit).
pub fn carve_eye_sockets(d: DVec3, radius: f64) -> f64 {
    let mut r = radius;
    for eye in EyeFrame::both() {
        // Along the ray t d the point nearest the eye centre is at t = b, at squared distance
        // `miss2` from it.
        let b = d.dot(eye.centre);
        let miss2 = eye.centre.length_squared() - b * b;
        let mask_disc = SOCKET_MASK_RADIUS_M * SOCKET_MASK_RADIUS_M - miss2;
        if mask_disc <= 0.0 {
            continue;
        }
        let p = eye.socket_coords((d * (b + mask_disc.sqrt()) - eye.centre) / SOCKET_MASK_RADIUS_M);
        let opening = socket_mask(p, SOCKET_HALF_ANGLES_RAD);
        if opening == 0.0 {
            continue;
        }
        // Far crossing of a sphere about the eye centre, smoothed past its outline.
        let far = |radius: f64| {
            let x = radius * radius - miss2;
            let e = SOCKET_OUTLINE_SMOOTHING_M2;
            b + (0.5 * (x + (x * x + e * e).sqrt())).sqrt()
        };
        let floor = socket_mask(p, SOCKET_FLOOR_HALF_ANGLES_RAD);
        let t_band = far(SOCKET_BAND_RADIUS_M);
        let target = t_band + (far(EYE_RADIUS_M - SOCKET_FLOOR_DEPTH_M) - t_band) * floor;
        // A soft max(0, r - target): where the face already lies behind the target it stays.
        let excess = r - target;
        let soft =
            excess.max(0.0) + (-excess.abs() * SOCKET_SOFTNESS_PER_M).exp().ln_1p() / SOCKET_SOFTNESS_PER_M;
        r -= opening * soft;
    }
    r
}

/// Surface radius (m) of the (collision) head in unit direction `d` from [`HEAD_CENTRE`]: the
/// head that `assets/head.obj` holds, which the hair grows from and collides with.
pub fn head_radius(d: DVec3) -> f64 {
    union_radius(d, NECK_BOTTOM_Y_M) - eye_dent(d, HEAD_EYE_DENT_M)
}

/// Surface radius (m) of the drawn skin in unit direction `d`: [`head_radius`] with the eye
/// sockets of [`carve_eye_sockets`] (and shallower dents around them) and the neck run on down to
/// [`SKIN_NECK_BOTTOM_Y_M`]. Kept apart from the collision head, whose collision spheres (fitted
/// greedily, so a change anywhere moves them everywhere) and scalp stay as they were.
pub fn skin_radius(d: DVec3) -> f64 {
    carve_eye_sockets(
        d,
        union_radius(d, SKIN_NECK_BOTTOM_Y_M) - eye_dent(d, SKIN_EYE_DENT_M),
    )
}

/// Smooth union radius (m) of the head's shapes, the neck column cut at `neck_bottom_y_m`.
fn union_radius(d: DVec3, neck_bottom_y_m: f64) -> f64 {
    let k = BLEND_SHARPNESS_PER_M;
    let hits: Vec<f64> = HEAD_SHAPES
        .iter()
        .filter_map(|e| e.far_hit(d))
        .chain(neck_far_hit(d, neck_bottom_y_m))
        .collect();
    let tmax = hits.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let sum: f64 = hits.iter().map(|t| (k * (t - tmax)).exp()).sum();
    tmax + sum.ln() / k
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
    generate_radial_mesh(bands, cols, DVec3::ZERO, head_radius)
}

/// The closed mesh of a surface star-shaped about `centre` whose radius in unit direction `d`
/// is `radius(d)`, on the head's `bands` x `cols` latitude/longitude grid (poles on the Y axis,
/// longitudes denser toward +Z), wound outward. Triangles: `2 cols (bands - 1)`.
pub(crate) fn generate_radial_mesh(
    bands: usize,
    cols: usize,
    centre: DVec3,
    radius: impl Fn(DVec3) -> f64,
) -> Result<TriMesh, GeomError> {
    if bands < 3 || cols < 3 {
        return Err(GeomError::InvalidParams {
            what: format!("head grid {bands} x {cols}: need at least 3 x 3"),
        });
    }
    // Adding the centre also turns the poles' -0.0 coordinates into +0.0, as the OBJ expects.
    let at = |d: DVec3| (centre + d * radius(d)).as_vec3();
    let mut positions = Vec::with_capacity((bands - 1) * cols + 2);
    positions.push(at(DVec3::Y));
    for i in 1..bands {
        let theta = std::f64::consts::PI * i as f64 / bands as f64;
        for j in 0..cols {
            positions.push(at(direction(theta, column_azimuth(j, cols))));
        }
    }
    let bottom = positions.len() as u32;
    positions.push(at(-DVec3::Y));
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
