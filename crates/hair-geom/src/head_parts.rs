//! The character the main pass draws for the project's own head: the skin (the head of
//! [`crate::head_model`], its neck run on into the shoulders), the shoulders, two eyeballs and
//! their lids, and the eyeballs' colour texture. Head frame: metres, Y up, face toward +Z.
//!
//! # Eyes
//! Each eyeball ([`EYE_RADIUS_M`], placed by [`EyeFrame`]) sits in the socket that
//! [`crate::head_model::carve_eye_sockets`] cuts into the skin: across a floor wider than the
//! lids' opening the skin lies [`crate::head_model::SOCKET_FLOOR_DEPTH_M`] inside the eyeball, so the cornea stands that far proud of it
//! and the coarse head grid never shows through the eye. The lids are one shell per eye,
//! [`LID_GAP_M`] outside the eyeball, with an almond hole (the upper lid over the top of the
//! iris, the lower one at the lower limbus); the shell runs back past the equator into the head,
//! so wherever the socket has cut the face away there is lid over the eyeball, and the eye shows
//! only through the almond, outlined by the finely meshed lid margin.
//!
//! # Neck and shoulders
//! A bust is not star-shaped about the head centre (a ray from there toward a shoulder leaves
//! the neck and enters the shoulder), so the shoulders are a separate closed surface, star-shaped
//! about [`BUST_CENTRE_M`]: a smooth union of a neck stem just inside the head's neck column, the
//! base of the neck, a sloping trapezius-and-shoulder ellipsoid per side and a flattened chest
//! superellipsoid, closed below the frame. The
//! drawn skin's neck runs down to [`crate::head_model::SKIN_NECK_BOTTOM_Y_M`], inside the shoulders, so its cut (and
//! the jagged cut of the collision head at [`crate::head_model::NECK_BOTTOM_Y_M`], were it drawn)
//! is never seen; the skin and the shoulders meet where the neck column enters the trapezius.
//!
//! The collision head (`assets/head.obj`, [`crate::head_model::generate_head`]) is unchanged by
//! all this: the hair still grows from and collides with it.

use glam::{DVec2, DVec3};

use crate::head_model::{
    generate_radial_mesh, skin_radius, EyeFrame, DEFAULT_LATITUDE_BANDS, DEFAULT_LONGITUDE_COLUMNS,
    EYE_RADIUS_M,
};
use crate::surface::{uv_sphere, SurfaceKind, SurfaceMesh};
use crate::{GeomError, TriMesh};

/// The point the shoulders are star-shaped about (m): inside the neck stem, the trapezius and
/// the chest.
pub const BUST_CENTRE_M: DVec3 = DVec3::new(0.0, -0.25, -0.015);
/// Sharpness of the shoulders' smooth union, 1/m: the neck flares into the trapezius over about
/// 1/k = 14 mm.
const BUST_BLEND_PER_M: f64 = 70.0;
/// Grid of the shoulders' mesh (latitude bands, longitude columns) about [`BUST_CENTRE_M`].
const BUST_GRID: (usize, usize) = (40, 64);

/// Clearance of the lid shells over the eyeball (m), away from the margin.
pub const LID_GAP_M: f64 = 0.0015;
/// Clearance at the lid margin (m): the lid rolls onto the eyeball there, so no dark slit shows
/// between them.
const LID_MARGIN_GAP_M: f64 = 0.0003;
/// The roll from the margin clearance to [`LID_GAP_M`] spans this polar angle (rad).
const LID_ROLL_RAD: f64 = 0.16;
/// The lid shells run back to this polar angle from the pupil axis (rad, 110 degrees): behind
/// the equator, inside the head on every side.
pub const LID_BACK_POLAR_RAD: f64 = 1.92;
/// Medial and lateral corners of the lids' almond opening, as polar angles from the pupil axis
/// (rad): 40 and 80 degrees, inside the socket floor ([`crate::head_model::carve_eye_sockets`];
/// toward the nose the floor cannot reach much further, see there).
const ALMOND_CORNERS_RAD: [f64; 2] = [0.70, 1.40];
/// Upper and lower lid margins above and below the pupil centre, m: the upper lid covers the top
/// 2 mm of the 6 mm iris, the lower one lies at the lower limbus.
const ALMOND_MARGINS_AT_PUPIL_M: [f64; 2] = [0.0038, 0.0065];
/// Exponent of the almond's margins `(1 - s^2)^e` across its width: below 1 the corners are
/// pointed.
const ALMOND_EXPONENT: f64 = 0.7;
/// Clearance of the lids' inner surface over the eyeball (m).
const LID_INNER_GAP_M: f64 = 0.00015;
/// The lid's rim stands this far (rad) into the almond beyond the margin, rounding the edge.
const LID_RIM_RAD: f64 = 0.012;
/// Rings of each lid's outer and inner surfaces.
const LID_RINGS: (usize, usize) = (22, 16);
/// Segments of each lid around the pupil axis.
const LID_SEGMENTS: usize = 144;
/// How much the lid's segments crowd toward the almond's corners: there they are
/// `1 - LID_CORNER_CROWDING` times as far apart as on average.
const LID_CORNER_CROWDING: f64 = 0.6;
/// Rings and segments of each eyeball's sphere.
const EYEBALL_GRID: (usize, usize) = (36, 72);

/// The surfaces drawn for the generated head, in this order: the skin (head, neck run on into the
/// shoulders; kind Skin, no texture coordinates), the shoulders (Skin), the left and right
/// eyeballs (Eye, texture coordinates of [`uv_sphere`], pupil at v = 1; texture
/// [`eye_texture_srgba8`]) and the eyelids of both eyes (Skin).
pub fn default_head_surfaces() -> Result<Vec<SurfaceMesh>, GeomError> {
    let [left, right] = EyeFrame::both().map(eyeball);
    Ok(vec![
        SurfaceMesh::new("skin", SurfaceKind::Skin, skin_mesh()?, Vec::new())?,
        SurfaceMesh::new("shoulders", SurfaceKind::Skin, shoulders_mesh()?, Vec::new())?,
        left?,
        right?,
        SurfaceMesh::new("eyelids", SurfaceKind::Skin, eyelids_mesh()?, Vec::new())?,
    ])
}

/// The drawn skin: the default head grid over [`skin_radius`] (eye sockets, the neck run down to
/// [`crate::head_model::SKIN_NECK_BOTTOM_Y_M`] inside the shoulders); closed, wound outward.
pub fn skin_mesh() -> Result<TriMesh, GeomError> {
    generate_radial_mesh(
        DEFAULT_LATITUDE_BANDS,
        DEFAULT_LONGITUDE_COLUMNS,
        DVec3::ZERO,
        skin_radius,
    )
}

/// One eyeball of `eye`: a sphere of [`EYE_RADIUS_M`] with its pole on the pupil axis.
pub fn eyeball(eye: EyeFrame) -> Result<SurfaceMesh, GeomError> {
    let name = if eye.centre.x > 0.0 {
        "left eye"
    } else {
        "right eye"
    };
    uv_sphere(
        name,
        SurfaceKind::Eye,
        eye.centre.as_vec3(),
        EYE_RADIUS_M as f32,
        eye.axis.as_vec3(),
        EYEBALL_GRID,
    )
}

/// A convex solid given by a level function that is 1 on its surface, below 1 inside and grows
/// along every ray from an inside point.
struct Solid {
    centre: DVec3,
    radii: DVec3,
    /// Rotation about Z (rad, positive turns local +X toward +Y).
    roll_rad: f64,
    /// Superellipsoid exponent (2: an ellipsoid); `None`: an elliptic cylinder about Y.
    exponent: Option<f64>,
}

impl Solid {
    fn level(&self, p: DVec3) -> f64 {
        let (s, c) = self.roll_rad.sin_cos();
        let v = p - self.centre;
        let local = DVec3::new(c * v.x + s * v.y, -s * v.x + c * v.y, v.z);
        let q = (local / self.radii).abs();
        match self.exponent {
            Some(e) => q.x.powf(e) + q.y.powf(e) + q.z.powf(e),
            None => (q.x * q.x + q.z * q.z).max(q.y),
        }
    }

    /// Distance from `origin` (inside) along unit `d` to the surface, by bisection (the level
    /// grows monotonically along the ray).
    fn exit(&self, origin: DVec3, d: DVec3) -> f64 {
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..48 {
            let mid = 0.5 * (lo + hi);
            if self.level(origin + d * mid) < 1.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }
}

/// The shoulders' parts, each containing [`BUST_CENTRE_M`].
const BUST_PARTS: [Solid; 5] = [
    // Neck stem, 1.5 mm inside the head's neck column (0.056 x 0.052 about z = -0.02), from inside
    // the neck down through the chest: it starts the shoulders inside the head's skin.
    Solid {
        centre: DVec3::new(0.0, -0.255, -0.02),
        radii: DVec3::new(0.0545, 0.105, 0.0505),
        roll_rad: 0.0,
        exponent: None,
    },
    // Base of the neck, front to back between the trapezii.
    Solid {
        centre: DVec3::new(0.0, -0.232, -0.015),
        radii: DVec3::new(0.08, 0.032, 0.075),
        roll_rad: 0.0,
        exponent: Some(2.0),
    },
    // Trapezius and shoulder, one per side, rolled so the top slopes from the neck down to the
    // deltoid at x = 0.17 m.
    Solid {
        centre: DVec3::new(0.08, -0.236, -0.02),
        radii: DVec3::new(0.10, 0.036, 0.08),
        roll_rad: -0.42,
        exponent: Some(2.0),
    },
    Solid {
        centre: DVec3::new(-0.08, -0.236, -0.02),
        radii: DVec3::new(0.10, 0.036, 0.08),
        roll_rad: 0.42,
        exponent: Some(2.0),
    },
    // Chest and upper back, flattened and squared off, closed below the frame.
    Solid {
        centre: DVec3::new(0.0, -0.31, 0.0),
        radii: DVec3::new(0.165, 0.07, 0.09),
        roll_rad: 0.0,
        exponent: Some(2.5),
    },
];

/// Radius (m) of the shoulders from [`BUST_CENTRE_M`] in unit direction `d`: a log-sum-exp smooth
/// maximum of the parts' exits, so the union stays star-shaped about the centre.
pub fn shoulders_radius(d: DVec3) -> f64 {
    let exits = BUST_PARTS.map(|s| s.exit(BUST_CENTRE_M, d));
    let tmax = exits.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let sum: f64 = exits.iter().map(|t| (BUST_BLEND_PER_M * (t - tmax)).exp()).sum();
    tmax + sum.ln() / BUST_BLEND_PER_M
}

/// Whether `p` (head frame, m) lies inside the shoulders.
pub fn is_inside_shoulders(p: DVec3) -> bool {
    let v = p - BUST_CENTRE_M;
    let r = v.length();
    r < 1e-9 || r < shoulders_radius(v / r)
}

/// The shoulders' closed mesh (star-shaped about [`BUST_CENTRE_M`]), wound outward.
pub fn shoulders_mesh() -> Result<TriMesh, GeomError> {
    generate_radial_mesh(BUST_GRID.0, BUST_GRID.1, BUST_CENTRE_M, shoulders_radius)
}

/// Height (rad, socket coordinates) of the almond's upper (`upper`) or lower margin at lateral
/// socket coordinate `x` (rad); `None` beyond the corners.
fn almond_margin(x: f64, upper: bool) -> Option<f64> {
    let [medial, lateral] = ALMOND_CORNERS_RAD;
    let half = 0.5 * (medial + lateral);
    let s = (x - 0.5 * (lateral - medial)) / half;
    if s.abs() >= 1.0 {
        return None;
    }
    let profile = |s: f64| (1.0 - s * s).powf(ALMOND_EXPONENT);
    // Scaled so the margin passes the wanted distance above or below the pupil centre.
    let s0 = -0.5 * (lateral - medial) / half;
    let at_pupil = (ALMOND_MARGINS_AT_PUPIL_M[usize::from(!upper)] / EYE_RADIUS_M).asin();
    Some(at_pupil * profile(s) / profile(s0))
}

/// Whether socket coordinates `p` (rad, [`EyeFrame::socket_coords`]) lie inside the lids' almond
/// opening.
pub fn almond_contains(p: DVec2) -> bool {
    match (almond_margin(p.x, true), almond_margin(p.x, false)) {
        (Some(top), Some(bottom)) => p.y < top && p.y > -bottom,
        _ => false,
    }
}

/// Polar angle (rad) of the lid margin at socket azimuth `psi` (0 lateral, pi/2 up): where the
/// ray from the pupil leaves the almond (the almond is star-shaped about the pupil).
fn margin_polar(psi: f64) -> f64 {
    let dir = DVec2::new(psi.cos(), psi.sin());
    let (mut lo, mut hi) = (0.0, std::f64::consts::PI);
    for _ in 0..48 {
        let mid = 0.5 * (lo + hi);
        if almond_contains(dir * mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// One lid's cross-section at socket azimuth `psi`: (polar angle rad, radius m) from the back
/// edge of the outer surface, forward to the margin (rolling onto the eyeball), round the rim and
/// back along the inner surface.
fn lid_profile(psi: f64) -> Vec<(f64, f64)> {
    let (outer, inner) = LID_RINGS;
    let margin = margin_polar(psi);
    // Denser toward the margin, where the lid rolls.
    let polar = |f: f64| margin + (LID_BACK_POLAR_RAD - margin) * f.powf(1.7);
    let mut profile = Vec::with_capacity(outer + inner + 3);
    for i in 0..=outer {
        let theta = polar(1.0 - i as f64 / outer as f64);
        let roll = ((theta - margin) / LID_ROLL_RAD).min(1.0);
        let gap =
            LID_MARGIN_GAP_M + (LID_GAP_M - LID_MARGIN_GAP_M) * (roll * std::f64::consts::FRAC_PI_2).sin();
        profile.push((theta, EYE_RADIUS_M + gap));
    }
    profile.push((
        margin - LID_RIM_RAD,
        EYE_RADIUS_M + 0.5 * (LID_MARGIN_GAP_M + LID_INNER_GAP_M),
    ));
    for i in 0..=inner {
        profile.push((polar(i as f64 / inner as f64), EYE_RADIUS_M + LID_INNER_GAP_M));
    }
    profile
}

/// Both eyes' lids (upper and lower lid of each joined at the corners) in one mesh. Each is a
/// thin shell over the eyeball with an almond hole: its outer surface [`LID_GAP_M`] outside the
/// eyeball rolls onto it at the margin, turns round a rim and runs back as an inner surface just
/// over the eyeball, so a view grazing into the slit between lid and eyeball meets the lid's
/// inside, not a back face; both run back to [`LID_BACK_POLAR_RAD`], inside the head, where the
/// shell is left open. Wound with the outer surface outward (so the inner one faces the
/// eyeball).
pub fn eyelids_mesh() -> Result<TriMesh, GeomError> {
    let segments = LID_SEGMENTS;
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for eye in EyeFrame::both() {
        let base = positions.len() as u32;
        let mut rows = 0;
        for j in 0..segments {
            // Denser toward the corners (psi = 0, pi), where the margin turns sharply.
            let s = std::f64::consts::TAU * j as f64 / segments as f64;
            let psi = s - 0.5 * LID_CORNER_CROWDING * (2.0 * s).sin();
            let profile = lid_profile(psi);
            rows = profile.len();
            for (polar, radius) in profile {
                let q = eye.direction_at(DVec2::new(psi.cos(), psi.sin()) * polar);
                positions.push((eye.centre + q * radius).as_vec3());
            }
        }
        let at = |i: usize, j: usize| base + ((j % segments) * rows + i) as u32;
        let first = indices.len();
        for j in 0..segments {
            for i in 0..rows - 1 {
                let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i, j + 1), at(i + 1, j + 1));
                indices.extend([a, b, d, a, d, c]);
            }
        }
        // Outer surface outward whatever the frame's handedness: the first triangle (on the
        // outer surface's back edge) must face away from the eyeball's centre.
        let [p0, p1, p2] = [0, 1, 2].map(|k| positions[indices[first + k] as usize]);
        if (p1 - p0).cross(p2 - p0).dot(p0 - eye.centre.as_vec3()) < 0.0 {
            for t in indices[first..].chunks_exact_mut(3) {
                t.swap(1, 2);
            }
        }
    }
    let normals = TriMesh::compute_vertex_normals(&positions, &indices);
    Ok(TriMesh {
        positions,
        normals,
        indices,
    })
}

/// sRGB encoding of a linear value in [0, 1], as an 8-bit code.
fn srgb8(linear: f64) -> u8 {
    let x = linear.clamp(0.0, 1.0);
    let e = if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    };
    (e * 255.0).round() as u8
}

/// Smooth 0 -> 1 as `x` goes from `a` to `b`.
fn smoothstep(a: f64, b: f64, x: f64) -> f64 {
    let s = ((x - a) / (b - a)).clamp(0.0, 1.0);
    s * s * (3.0 - 2.0 * s)
}

/// Pupil radius on the eyeball, m.
const PUPIL_RADIUS_M: f64 = 0.002;
/// Iris radius on the eyeball, m.
const IRIS_RADIUS_M: f64 = 0.006;

/// Linear RGB of the eyeball at polar angle `polar` (rad) from the pupil and azimuth fraction `u`.
fn eye_colour(polar: f64, u: f64) -> [f64; 3] {
    // Distance from the pupil axis on the eyeball (the chord radius the iris sizes are given in).
    let rho = EYE_RADIUS_M * polar.min(std::f64::consts::FRAC_PI_2).sin();
    let front = polar < std::f64::consts::FRAC_PI_2;
    // Sclera: off-white, warming to a faint red toward the back.
    let back = smoothstep(1.0, std::f64::consts::PI, polar);
    let sclera = [0.85, 0.82 - 0.17 * back, 0.80 - 0.2 * back];
    if !front || rho > IRIS_RADIUS_M + 0.0004 {
        return sclera;
    }
    // Iris: hazel, brown around the pupil (the collarette) fading to green-brown, with radial
    // fibres: a few incommensurate frequencies around the axis (deterministic, seamless in u).
    let tau = std::f64::consts::TAU;
    let fibres = 0.5
        + 0.22 * (tau * 29.0 * u).sin()
        + 0.16 * (tau * 47.0 * u + 1.3).sin()
        + 0.12 * (tau * 83.0 * u + 0.4).sin() * (rho * 900.0).sin();
    let t = smoothstep(PUPIL_RADIUS_M + 0.0006, PUPIL_RADIUS_M + 0.0024, rho);
    let brown = [0.2, 0.1, 0.035];
    let green = [0.13, 0.15, 0.05];
    let shade = 0.7 + 0.6 * fibres.clamp(0.0, 1.0);
    let mut c = [0.0; 3];
    for k in 0..3 {
        c[k] = (brown[k] + (green[k] - brown[k]) * t) * shade;
    }
    // Limbal ring: the iris darkens over its outer 0.6 mm, then gives way to the sclera.
    let limbus = smoothstep(IRIS_RADIUS_M - 0.0012, IRIS_RADIUS_M - 0.0002, rho);
    let ring = [0.035, 0.03, 0.02];
    let to_sclera = smoothstep(IRIS_RADIUS_M - 0.0001, IRIS_RADIUS_M + 0.0004, rho);
    let pupil = 1.0 - smoothstep(PUPIL_RADIUS_M - 0.0001, PUPIL_RADIUS_M + 0.0001, rho);
    for k in 0..3 {
        c[k] += (ring[k] - c[k]) * limbus;
        c[k] += (sclera[k] - c[k]) * to_sclera;
        c[k] += (0.002 - c[k]) * pupil;
    }
    c
}

/// The eyeball's colour texture, `size` x `size` RGBA8 sRGB (rows top-down from v = 1, so row 0
/// is the pupil), in [`uv_sphere`]'s convention: u around the pupil axis, v from 0 at the back
/// pole to 1 at the pupil. Off-white sclera (linear 0.85, 0.82, 0.80, reddening toward the back),
/// a hazel iris of radius 6 mm with radial fibres and a dark limbal ring, and a black pupil of
/// radius 2 mm, on the 12 mm eyeball. Deterministic.
pub fn eye_texture_srgba8(size: u32) -> Vec<u8> {
    let n = size as usize;
    let mut out = Vec::with_capacity(4 * n * n);
    for row in 0..n {
        let v = 1.0 - (row as f64 + 0.5) / n as f64;
        let polar = std::f64::consts::PI * (1.0 - v);
        for col in 0..n {
            let u = (col as f64 + 0.5) / n as f64;
            let [r, g, b] = eye_colour(polar, u);
            out.extend([srgb8(r), srgb8(g), srgb8(b), 255]);
        }
    }
    out
}

#[cfg(test)]
mod tests;

/// The shoulders' volume as one ellipsoid (head frame), under the drawn shoulders' top: 0.4 m
/// wide, its top at y = -0.205 m on the spine, -0.24 at x = 0.15 and -0.254 at 0.17 (the drawn
/// trapezius: -0.204, -0.237, -0.26), 0.2 m deep: what [`keep_guides_off_shoulders`] keeps the
/// rest shape out of. (As a collider in the simulation, one of four per part made hair lying
/// across their creases jitter at 0.06-0.08 m/s; this one left it creeping at 1.4e-4 m/s after
/// 50 s, over the rest threshold, so the frame does not collide with it.)
pub fn shoulder_colliders() -> Vec<hair_sim::EllipsoidCollider> {
    vec![hair_sim::EllipsoidCollider {
        centre_head_m: DVec3::new(0.0, -0.308, -0.01),
        rotation_head: glam::DQuat::IDENTITY,
        radii_m: DVec3::new(0.2, 0.103, 0.1),
    }]
}

/// How far outside the shoulders [`keep_guides_off_shoulders`] leaves a guide vertex (m): the
/// growth's own collider clearance.
pub const SHOULDER_CLEARANCE_M: f64 = 0.004;

/// Moves the guides' rest shape out of [`shoulder_colliders`], root to tip, without moving it
/// into `head` (the growth's collision spheres): a vertex inside (or within
/// [`SHOULDER_CLEARANCE_M`] of) one is carried out along the ray from that collider's centre,
/// its segment turned about the vertex above to keep its length, and every vertex below it
/// follows by the same move. The simulation pulls the hair toward this shape, so a rest shape
/// inside the body would have it fight the contacts for ever (the hair never comes to rest).
/// Returns the vertices moved.
pub fn keep_guides_off_shoulders(guides: &mut crate::GuideHairs, head: &[hair_sim::Collider]) -> usize {
    let colliders = shoulder_colliders();
    let n = guides.vertices_per_guide;
    let mut moved = 0;
    // Where a point inside something must go: out of the first shoulder ellipsoid or head sphere
    // it is within the clearance of, along the ray from its centre.
    let exit = |r: glam::DVec3| -> Option<glam::DVec3> {
        if let Some(c) = colliders
            .iter()
            .find(|c| c.signed_distance_m(r) < SHOULDER_CLEARANCE_M)
        {
            let local = c.rotation_head.inverse() * (r - c.centre_head_m);
            let level = (local / c.radii_m).length().max(1e-9);
            let grow = 1.0 + (SHOULDER_CLEARANCE_M + 1e-4) / c.radii_m.min_element();
            return Some(c.centre_head_m + c.rotation_head * (local * (grow / level)));
        }
        let s = head
            .iter()
            .find(|s| r.distance(s.centre_head_m) < s.radius_m + SHOULDER_CLEARANCE_M)?;
        let out = (r - s.centre_head_m).normalize_or(glam::DVec3::NEG_Z);
        Some(s.centre_head_m + out * (s.radius_m + SHOULDER_CLEARANCE_M + 1e-4))
    };
    for g in 0..guides.guide_count() {
        for k in 1..n {
            let i = g * n + k;
            let (p, q) = (guides.positions[i - 1].as_dvec3(), guides.positions[i].as_dvec3());
            // Only vertices the shoulders reach: the growth already keeps the rest off the head.
            if !colliders
                .iter()
                .any(|c| c.signed_distance_m(q) < SHOULDER_CLEARANCE_M)
            {
                continue;
            }
            let seg = q.distance(p);
            let mut r = q;
            for _ in 0..16 {
                let Some(out) = exit(r) else { break };
                r = p + (out - p).normalize_or(glam::DVec3::NEG_Y) * seg;
            }
            if r != q {
                moved += 1;
                let shift = (r - q).as_vec3();
                for v in &mut guides.positions[i..(g + 1) * n] {
                    *v += shift;
                }
            }
        }
    }
    moved
}
