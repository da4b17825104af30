//! Tests of the drawn head's parts: geometry checked by casting rays at the meshes that are drawn.

use std::collections::HashMap;

use glam::{DVec3, Vec2, Vec3};

use super::*;
use crate::head_model::{
    carve_eye_sockets, generate_head, head_radius, NECK_BOTTOM_Y_M, SKIN_NECK_BOTTOM_Y_M,
};
use crate::mesh::ray_far_hit;

/// Nearest hit of the ray `o + t d` (t > 0) with triangle `[a, b, c]`: `(t, front)`, `front`
/// when the ray meets the triangle's outer side.
fn hit(o: Vec3, d: Vec3, [a, b, c]: [Vec3; 3]) -> Option<(f32, bool)> {
    let (e1, e2) = (b - a, c - a);
    let h = d.cross(e2);
    let det = e1.dot(h);
    if det.abs() < 1e-14 {
        return None;
    }
    let s = (o - a) / det;
    let u = s.dot(h);
    let q = s.cross(e1);
    let v = d.dot(q);
    if u < 0.0 || v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = e2.dot(q);
    (t > 0.0).then(|| (t, e1.cross(e2).dot(d) < 0.0))
}

/// What a ray meets first.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Seen {
    Nothing,
    /// Surface index, hit point, and whether it is the surface's outer side.
    Surface(usize, Vec3, bool),
}

/// Triangle soups binned for rays along one direction: each triangle in the cells of a grid
/// across the direction that its shadow covers, so a ray tests only its own cell's triangles.
struct View {
    d: Vec3,
    u: Vec3,
    v: Vec3,
    lo: Vec2,
    cols: usize,
    rows: usize,
    cells: Vec<Vec<(usize, [Vec3; 3])>>,
}

/// Grid cell of [`View`], m.
const CELL_M: f32 = 0.0005;

impl View {
    fn new(parts: &[Vec<[Vec3; 3]>], d: Vec3) -> Self {
        let (u, v) = d.any_orthonormal_pair();
        let flat = |p: Vec3| Vec2::new(p.dot(u), p.dot(v));
        let all = parts.iter().flatten().flatten().map(|&p| flat(p));
        let (lo, hi) = all.fold((Vec2::splat(f32::MAX), Vec2::splat(f32::MIN)), |(l, h), p| {
            (l.min(p), h.max(p))
        });
        let (cols, rows) = (
            ((hi.x - lo.x) / CELL_M) as usize + 1,
            ((hi.y - lo.y) / CELL_M) as usize + 1,
        );
        let mut cells = vec![Vec::new(); cols * rows];
        for (k, tris) in parts.iter().enumerate() {
            for &tri in tris {
                let f = tri.map(flat);
                let (a, b) = (f[0].min(f[1]).min(f[2]) - lo, f[0].max(f[1]).max(f[2]) - lo);
                for i in (a.x / CELL_M) as usize..=((b.x / CELL_M) as usize).min(cols - 1) {
                    for j in (a.y / CELL_M) as usize..=((b.y / CELL_M) as usize).min(rows - 1) {
                        cells[j * cols + i].push((k, tri));
                    }
                }
            }
        }
        Self {
            d,
            u,
            v,
            lo,
            cols,
            rows,
            cells,
        }
    }

    /// What the ray through `o` along the view's direction meets first.
    fn first_seen(&self, o: Vec3) -> Seen {
        let f = (Vec2::new(o.dot(self.u), o.dot(self.v)) - self.lo) / CELL_M;
        if f.x < 0.0 || f.y < 0.0 || f.x as usize >= self.cols || f.y as usize >= self.rows {
            return Seen::Nothing;
        }
        let mut best = (f32::INFINITY, Seen::Nothing);
        for &(k, tri) in &self.cells[f.y as usize * self.cols + f.x as usize] {
            if let Some((t, front)) = hit(o, self.d, tri) {
                if t < best.0 {
                    best = (t, Seen::Surface(k, o + self.d * t, front));
                }
            }
        }
        best.1
    }
}

/// The triangles of `mesh` with a corner within `radius` of `centre`.
fn near(mesh: &TriMesh, centre: Vec3, radius: f32) -> Vec<[Vec3; 3]> {
    (0..mesh.triangle_count())
        .map(|t| mesh.triangle(t))
        .filter(|tri| tri.iter().any(|p| p.distance(centre) < radius))
        .collect()
}

/// The parts seen around `eye`: skin, its eyeball, lids (indices 0, 1, 2).
fn eye_parts(eye: EyeFrame, skin: &TriMesh, lids: &TriMesh) -> Vec<Vec<[Vec3; 3]>> {
    let c = eye.centre.as_vec3();
    let ball = eyeball(eye).unwrap().mesh;
    vec![near(skin, c, 0.07), near(&ball, c, 0.02), near(lids, c, 0.02)]
}

#[test]
fn the_cornea_stands_just_proud_of_the_socket() {
    let skin = skin_mesh().unwrap();
    for eye in EyeFrame::both() {
        // The skin crossing the pupil axis, on the drawn mesh and on the analytic surface.
        let t = ray_far_hit(&skin, eye.centre.as_vec3(), eye.axis.as_vec3()).unwrap();
        let mesh_gap_mm = (EYE_RADIUS_M - f64::from(t)) * 1e3;
        let apex = eye.centre + eye.axis * EYE_RADIUS_M;
        let (mut lo, mut hi) = (0.0, EYE_RADIUS_M + 0.01);
        for _ in 0..60 {
            let m = 0.5 * (lo + hi);
            let p = eye.centre + eye.axis * m;
            if p.length() < skin_radius(p.normalize()) {
                lo = m;
            } else {
                hi = m;
            }
        }
        let gap_mm = (EYE_RADIUS_M - lo) * 1e3;
        println!(
            "eye at {:?}: apex {apex:.4}, skin {gap_mm:.2} mm behind the cornea's front along the pupil axis \
             ({mesh_gap_mm:.2} mm on the mesh)",
            eye.centre
        );
        assert!((0.5..=3.0).contains(&gap_mm) && (0.5..=3.0).contains(&mesh_gap_mm));
    }
}

#[test]
fn seen_from_the_front_the_eye_shows_only_through_the_almond_and_no_gap() {
    let skin = skin_mesh().unwrap();
    let lids = eyelids_mesh().unwrap();
    for eye in EyeFrame::both() {
        let view = View::new(&eye_parts(eye, &skin, &lids), Vec3::NEG_Z);
        let c = eye.centre.as_vec3();
        let step = 0.0003;
        let (mut seen_ball, mut back_faces, mut rays) = (Vec::new(), 0, 0);
        for i in -60..=60 {
            for j in -46..=46 {
                let o = c + Vec3::new(i as f32 * step, j as f32 * step, 0.2);
                rays += 1;
                match view.first_seen(o) {
                    Seen::Surface(_, _, false) => back_faces += 1,
                    Seen::Surface(1, p, true) => seen_ball.push(p),
                    _ => {}
                }
            }
        }
        let (lo, hi) = seen_ball
            .iter()
            .fold((Vec3::splat(1.0), Vec3::splat(-1.0)), |(l, h), p| {
                (l.min(*p), h.max(*p))
            });
        let (width_mm, top_mm, bottom_mm) = ((hi.x - lo.x) * 1e3, (hi.y - c.y) * 1e3, (c.y - lo.y) * 1e3);
        // The farthest any visible eyeball point lies from the pupil axis, as a polar angle.
        let widest_deg = seen_ball
            .iter()
            .map(|p| {
                f64::from((*p - c).normalize().dot(eye.axis.as_vec3()))
                    .acos()
                    .to_degrees()
            })
            .fold(0.0, f64::max);
        println!(
            "eye {:+.3}: {} of {rays} rays see the eyeball, {back_faces} a back face; opening {width_mm:.1} mm \
             wide, {top_mm:.1} mm above and {bottom_mm:.1} mm below the pupil; widest visible point {widest_deg:.0} \
             deg off the pupil axis",
            eye.centre.x,
            seen_ball.len()
        );
        assert_eq!(back_faces, 0, "a gap shows the inside of a surface");
        // An almond opening: wider than tall, its width a good part of the 24 mm eyeball, its
        // height about that of a human lid opening (9-12 mm), the upper lid over the top of the
        // 6 mm iris and the lower one near the lower limbus.
        assert!((17.0..=24.0).contains(&width_mm), "width {width_mm}");
        assert!(
            (2.5..=5.5).contains(&top_mm) && (5.0..=8.0).contains(&bottom_mm),
            "{top_mm} {bottom_mm}"
        );
        // Nothing behind the eyeball's equator shows.
        assert!(widest_deg < 90.0);
        // The pupil and the iris around it (3 mm about the axis) are seen whole.
        let apex = (eye.centre + eye.axis * EYE_RADIUS_M).as_vec3();
        for (dx, dy) in [
            (0.0, 0.0),
            (0.003, 0.0),
            (-0.003, 0.0),
            (0.0, 0.003),
            (0.0, -0.003),
        ] {
            let o = Vec3::new(apex.x + dx, apex.y + dy, 0.2);
            assert!(matches!(view.first_seen(o), Seen::Surface(1, _, true)));
        }
    }
}

#[test]
fn seen_at_an_angle_no_gap_shows_around_the_eyes() {
    let skin = skin_mesh().unwrap();
    let lids = eyelids_mesh().unwrap();
    let eye = EyeFrame::new(1.0);
    let parts = eye_parts(eye, &skin, &lids);
    let c = eye.centre.as_vec3();
    // Looking from the side (toward either side), from above and from below.
    for from in [
        Vec3::new(0.6, 0.0, 1.0),
        Vec3::new(-0.4, 0.0, 1.0),
        Vec3::new(0.0, 0.5, 1.0),
        Vec3::new(0.0, -0.5, 1.0),
    ] {
        let d = -from.normalize();
        let view = View::new(&parts, d);
        let (u, v) = (view.u, view.v);
        let mut back_faces = 0;
        for i in -40..=40 {
            for j in -40..=40 {
                let o = c - d * 0.2 + (u * i as f32 + v * j as f32) * 0.0004;
                if let Seen::Surface(k, p, false) = view.first_seen(o) {
                    back_faces += 1;
                    println!("  back face of part {k} at {p:?}");
                }
            }
        }
        println!("view from {from}: {back_faces} rays of 6561 see a back face");
        assert_eq!(back_faces, 0);
    }
}

#[test]
fn the_eyeball_is_behind_the_skin_or_under_the_lids_outside_the_almond() {
    let lids = eyelids_mesh().unwrap();
    for eye in EyeFrame::both() {
        let ball = eyeball(eye).unwrap().mesh;
        let own_lid = near(&lids, eye.centre.as_vec3(), 0.02);
        let (mut in_front, mut exposed, mut off_axis) = (0, 0, 0);
        for p in &ball.positions {
            let q = (p.as_dvec3() - eye.centre).normalize();
            let behind_skin = p.as_dvec3().length() < skin_radius(p.as_dvec3().normalize());
            // This eye's lid over the vertex, seen from the eye centre.
            let under_lid = own_lid.iter().any(|&tri| {
                hit(eye.centre.as_vec3(), q.as_vec3(), tri).is_some_and(|(t, _)| f64::from(t) > EYE_RADIUS_M)
            });
            // Off the pupil axis by more than 3 mm, and outside the almond with a degree to spare.
            let axis_distance = (q - eye.axis * q.dot(eye.axis)).length() * EYE_RADIUS_M;
            let p_socket = eye.socket_coords(q);
            let outside = !almond_contains(p_socket * (1.0 - 0.02)) && axis_distance > 0.003;
            off_axis += usize::from(outside);
            if !behind_skin {
                in_front += 1;
                if outside && !under_lid {
                    exposed += 1;
                    println!("  exposed {p:?}: socket coords {:?} deg", p_socket * 57.3);
                }
            }
        }
        println!(
            "eye {:+.3}: {in_front} of {} eyeball vertices in front of the skin, {off_axis} outside the almond, \
             {exposed} of those neither behind the skin nor under a lid",
            eye.centre.x,
            ball.positions.len()
        );
        assert!(in_front > 0 && off_axis > ball.positions.len() / 2);
        assert_eq!(exposed, 0);
    }
}

#[test]
fn the_lids_clear_the_eyeball_and_reach_back_into_the_head() {
    let lids = eyelids_mesh().unwrap();
    let (mut min_gap, mut max_gap, mut back_outside, mut wrong_way) = (f64::INFINITY, 0.0f64, 0, 0);
    for t in 0..lids.triangle_count() {
        let tri = lids.triangle(t);
        let centroid = (tri[0] + tri[1] + tri[2]) / 3.0;
        let eye = EyeFrame::both()
            .into_iter()
            .min_by(|a, b| {
                centroid
                    .as_dvec3()
                    .distance(a.centre)
                    .total_cmp(&centroid.as_dvec3().distance(b.centre))
            })
            .unwrap();
        let c = eye.centre.as_vec3();
        // A flat triangle dips below its corners' sphere by its sagitta; the centroid samples
        // that for these small cells.
        for p in tri.iter().chain([&centroid]) {
            let gap = f64::from(p.distance(c)) - EYE_RADIUS_M;
            min_gap = min_gap.min(gap);
            max_gap = max_gap.max(gap);
            let polar = f64::from((*p - c).normalize().dot(eye.axis.as_vec3())).acos();
            if polar > LID_BACK_POLAR_RAD - 0.05
                && p.as_dvec3().length() >= skin_radius(p.as_dvec3().normalize())
            {
                back_outside += 1;
            }
        }
        // The outer surface (over 0.25 mm out) faces away from the eyeball, the inner one (under
        // 0.2 mm) toward it.
        let out = (tri[1] - tri[0]).cross(tri[2] - tri[0]).dot(centroid - c) > 0.0;
        let gap = f64::from(centroid.distance(c)) - EYE_RADIUS_M;
        if (gap > 0.00025 && !out) || (gap < 0.0002 && out) {
            wrong_way += 1;
        }
    }
    println!(
        "lids: {} triangles, {:.2}-{:.2} mm outside the eyeball, {back_outside} back-edge points outside the \
         skin, {wrong_way} facing the wrong way",
        lids.triangle_count(),
        min_gap * 1e3,
        max_gap * 1e3
    );
    // The lids never cut into the eyeball (nor its cornea) and stay a thin shell over it.
    assert!(min_gap > 0.00005 && max_gap < 0.002);
    assert_eq!(back_outside, 0);
    assert_eq!(wrong_way, 0);
}

/// Every directed edge used once and its reverse once: closed and consistently wound.
fn is_closed(mesh: &TriMesh) -> bool {
    let mut edges = HashMap::new();
    for t in mesh.indices.chunks_exact(3) {
        for k in 0..3 {
            *edges.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
        }
    }
    edges
        .iter()
        .all(|(&(a, b), &n)| n == 1 && edges.get(&(b, a)) == Some(&1))
}

#[test]
fn skin_and_shoulders_are_closed_and_wound_outward() {
    for (name, mesh, centre, litres) in [
        ("skin", skin_mesh().unwrap(), Vec3::ZERO, 4.0..7.0),
        (
            "shoulders",
            shoulders_mesh().unwrap(),
            BUST_CENTRE_M.as_vec3(),
            5.0..25.0,
        ),
    ] {
        let vol = mesh.signed_volume() * 1e3;
        // Star-shaped about `centre`: every face looks away from it.
        let inward = (0..mesh.triangle_count())
            .filter(|&t| {
                let [a, b, c] = mesh.triangle(t);
                (b - a).cross(c - a).dot((a + b + c) / 3.0 - centre) <= 0.0
            })
            .count();
        println!(
            "{name}: {} triangles, {vol:.2} l, {inward} facing inward",
            mesh.triangle_count()
        );
        assert!(is_closed(&mesh), "{name} is not closed");
        assert!(litres.contains(&vol), "{name}: {vol} l");
        assert_eq!(inward, 0);
    }
}

#[test]
fn the_shoulders_hide_the_neck_cuts_and_stay_below_the_face() {
    let skin = skin_mesh().unwrap();
    let head = generate_head(DEFAULT_LATITUDE_BANDS, DEFAULT_LONGITUDE_COLUMNS).unwrap();
    // The drawn skin's cut and the collision head's cut (with their chamfered, jagged last
    // rings, which reach a few centimetres up the column) lie inside the shoulders.
    let junction_y = -0.205;
    for (name, mesh, cut) in [
        ("skin", &skin, SKIN_NECK_BOTTOM_Y_M),
        ("collision head", &head, NECK_BOTTOM_Y_M),
    ] {
        let low: Vec<&Vec3> = mesh
            .positions
            .iter()
            .filter(|p| f64::from(p.y) < junction_y)
            .collect();
        let out = low.iter().filter(|p| !is_inside_shoulders(p.as_dvec3())).count();
        println!(
            "{name} (cut at {cut} m): {} vertices below y {junction_y}, {out} outside the shoulders",
            low.len()
        );
        assert!(!low.is_empty() && out == 0);
    }
    // The shoulders come out of the neck only well below the chin (y -0.105): whatever of them
    // lies outside the skin is low.
    let bust = shoulders_mesh().unwrap();
    let highest_out = bust
        .positions
        .iter()
        .filter(|p| p.as_dvec3().length() > skin_radius(p.as_dvec3().normalize()))
        .map(|p| p.y)
        .fold(f32::NEG_INFINITY, f32::max);
    let (lo, hi) = bust.bounds().unwrap();
    // Top of the shoulders at x = +-0.15 m (straight down from above, at the widest depth).
    let top_at = |x: f64| {
        (0..400)
            .map(|i| -0.1 - 0.0005 * f64::from(i))
            .find(|&y| is_inside_shoulders(DVec3::new(x, y, -0.02)))
            .unwrap()
    };
    let (left, right) = (top_at(0.15), top_at(-0.15));
    println!(
        "shoulders: {:.3} m wide, from y {:.3} to {:.3}, highest point outside the skin y {highest_out:.3}, \
         top at x = +-0.15 m y {left:.3} / {right:.3}",
        hi.x - lo.x,
        lo.y,
        hi.y
    );
    assert!((0.32..=0.39).contains(&(hi.x - lo.x)));
    assert!(lo.y < -0.33 && highest_out < -0.15);
    assert!((-0.26..=-0.20).contains(&left) && (left - right).abs() < 1e-9);
}

#[test]
fn the_default_grooms_rest_pose_against_the_shoulders() {
    let scene =
        crate::scene::default_scene_geometry(&crate::scene::default_assets_dir(), &Default::default())
            .unwrap();
    let g = &scene.guides;
    let n = g.vertices_per_guide;
    let inside: Vec<Vec3> = g
        .positions
        .iter()
        .copied()
        .filter(|p| is_inside_shoulders(p.as_dvec3()))
        .collect();
    let under_neck = inside
        .iter()
        .filter(|p| (p.x / 0.056).powi(2) + ((p.z + 0.02) / 0.052).powi(2) < 1.0)
        .count();
    let in_head = g
        .positions
        .iter()
        .enumerate()
        .filter(|(i, p)| i % n != 0 && p.as_dvec3().length() < head_radius(p.as_dvec3().normalize()))
        .count();
    let tips = (0..g.guide_count())
        .filter(|&i| is_inside_shoulders(g.guide(i)[n - 1].as_dvec3()))
        .count();
    let lowest_tip = (0..g.guide_count())
        .map(|i| g.guide(i)[n - 1].y)
        .fold(f32::INFINITY, f32::min);
    let highest_inside = inside.iter().map(|p| p.y).fold(f32::NEG_INFINITY, f32::max);
    println!(
        "rest pose: {} of {} guide vertices inside the shoulders ({under_neck} straight under the neck column, \
         highest at y {highest_inside:.3}), {tips} of {} tips; lowest tip y {lowest_tip:.3}; {in_head} non-root \
         vertices already inside the collision head",
        inside.len(),
        g.positions.len(),
        g.guide_count()
    );
    // The groom hangs to y = -0.40 through where any body under the neck would be (it already
    // passes through the collision head's neck), so the count cannot be zero with shoulders in
    // the frame; this bound keeps the shoulders from rising further into the hair (raising the
    // shoulder line by 2 cm takes it past the bound).
    assert!(inside.len() * 100 < g.positions.len() * 15, "{}", inside.len());
}

#[test]
fn the_sockets_are_continuous() {
    // On a constant face, so only the carving varies: the largest change between neighbouring
    // directions along lines across each socket, horizontally and vertically. Where the socket
    // is continuous, ten times finer steps give changes about ten times smaller; a jump would stay.
    let worst_change = |step_deg: f64, per_line: i32| {
        let step = step_deg.to_radians();
        let mut worst = 0.0f64;
        for eye in EyeFrame::both() {
            let c = eye.centre.normalize();
            let (u, v) = (
                DVec3::Y.cross(c).normalize(),
                c.cross(DVec3::Y.cross(c)).normalize(),
            );
            for line in -20..=20 {
                for (a, b) in [(u, v), (v, u)] {
                    let off = b * f64::from(line) * 0.01;
                    let mut prev: Option<f64> = None;
                    for k in -per_line..=per_line {
                        let r = carve_eye_sockets((c + off + a * f64::from(k) * step).normalize(), 0.09);
                        if let Some(p) = prev {
                            worst = worst.max((r - p).abs());
                        }
                        prev = Some(r);
                    }
                }
            }
        }
        worst
    };
    let coarse = worst_change(0.03, 1000);
    let fine = worst_change(0.003, 10_000);
    println!(
        "largest change between neighbouring directions: {:.3} mm at 0.03 deg, {:.4} mm at 0.003 deg",
        coarse * 1e3,
        fine * 1e3
    );
    assert!(coarse > 0.0 && fine < coarse / 5.0);
}

#[test]
fn the_eye_texture_has_pupil_iris_and_sclera_where_the_eyeball_has_them() {
    let size = 512u32;
    let tex = eye_texture_srgba8(size);
    assert_eq!(tex.len(), (4 * size * size) as usize);
    // The texel at polar angle `deg` from the pupil (v = 1 - deg / 180, row 0 at v = 1).
    let at = |deg: f64, u: f64| {
        let row = ((deg / 180.0) * f64::from(size)).floor().min(f64::from(size - 1)) as usize;
        let col = (u * f64::from(size)) as usize;
        let o = 4 * (row * size as usize + col);
        [tex[o], tex[o + 1], tex[o + 2], tex[o + 3]]
    };
    // Polar angles on the 12 mm eyeball of points 1, 4.5, 5.8 mm off the axis, and of the sclera.
    let deg = |mm: f64| (mm / 12.0f64).asin().to_degrees();
    let pupil = at(deg(1.0), 0.3);
    let iris = (0..16)
        .map(|k| at(deg(4.5), f64::from(k) / 16.0))
        .collect::<Vec<_>>();
    let limbus = at(deg(5.8), 0.3);
    let sclera = at(60.0, 0.3);
    let back = at(170.0, 0.3);
    println!(
        "pupil {pupil:?}, iris {:?}, limbus {limbus:?}, sclera {sclera:?}, back {back:?}",
        &iris[..4]
    );
    assert!(pupil[..3].iter().all(|&c| c < 12) && pupil[3] == 255);
    // Hazel: a dark green-brown, red and green over blue, not grey.
    for c in &iris {
        assert!(
            c[0] < 170 && c[1] < 170 && c[0] > c[2] + 25 && c[1] > c[2] + 25,
            "{c:?}"
        );
    }
    // Radial fibres: the iris varies around the axis.
    let greens: Vec<u8> = iris.iter().map(|c| c[1]).collect();
    assert!(greens.iter().max().unwrap() - greens.iter().min().unwrap() > 15);
    // The limbal ring is darker than the iris inside it.
    let luma = |c: [u8; 4]| u32::from(c[0]) + u32::from(c[1]) + u32::from(c[2]);
    assert!(luma(limbus) < iris.iter().map(|&c| luma(c)).min().unwrap());
    // Sclera: linear (0.85, 0.82, 0.80) is sRGB (237, 234, 231); off-white, redder at the back.
    let want = [237i32, 234, 231];
    assert!(
        (0..3).all(|k| (i32::from(sclera[k]) - want[k]).abs() <= 3),
        "{sclera:?}"
    );
    assert!(i32::from(back[0]) - i32::from(back[1]) > i32::from(sclera[0]) - i32::from(sclera[1]) + 10);
    // Deterministic.
    assert!(tex == eye_texture_srgba8(size));
}

#[test]
fn the_surfaces_are_the_skin_the_shoulders_two_eyes_and_their_lids() {
    let surfaces = default_head_surfaces().unwrap();
    let kinds: Vec<(&str, SurfaceKind, bool)> = surfaces
        .iter()
        .map(|s| (s.name.as_str(), s.kind, s.has_uvs()))
        .collect();
    println!("{kinds:?}");
    assert_eq!(
        kinds,
        [
            ("skin", SurfaceKind::Skin, false),
            ("shoulders", SurfaceKind::Skin, false),
            ("left eye", SurfaceKind::Eye, true),
            ("right eye", SurfaceKind::Eye, true),
            ("eyelids", SurfaceKind::Skin, false),
        ]
    );
    // The eyeballs' v = 1 is the pupil, where the texture has it.
    for (s, eye) in surfaces[2..4].iter().zip(EyeFrame::both()) {
        let top = (0..s.uvs.len())
            .max_by(|&a, &b| s.uvs[a].y.total_cmp(&s.uvs[b].y))
            .unwrap();
        let apex = (eye.centre + eye.axis * EYE_RADIUS_M).as_vec3();
        assert!(s.mesh.positions[top].distance(apex) < 1e-6);
    }
}
