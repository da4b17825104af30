//! Orbit camera and light control: pure functions on the scene's camera and light settings
//! (orbit around the target, zoom, pan in the view plane, swing the light), so a viewer, the
//! CLI's or an embedding application's, only maps its input events to these calls.

use glam::Vec3;
use hair_engine::scene::{CameraSettings, LightSettings};

/// Degrees of yaw/pitch per pixel dragged.
pub const ORBIT_DEG_PER_PX: f32 = 0.3;
/// Light azimuth/elevation degrees per pixel dragged.
pub const LIGHT_DEG_PER_PX: f32 = 0.4;
/// Distance factor per wheel line (one notch zooms in by 10 %).
pub const ZOOM_PER_LINE: f32 = 0.9;
/// Closest and farthest camera distance (m).
pub const DISTANCE_RANGE_M: (f32, f32) = (0.15, 5.0);
/// Pitch and light elevation stay inside +-this (deg): at +-90 the view's up vector degenerates.
pub const PITCH_LIMIT_DEG: f32 = 85.0;

/// Whether the sphere (`centre_m`, `radius_m`) lies wholly inside the view of `camera` at
/// `aspect` (width over height): its angular radius plus its angle off the view axis within the
/// smaller half field of view.
pub fn sphere_in_view(camera: &CameraSettings, centre_m: Vec3, radius_m: f32, aspect: f32) -> bool {
    let (eye, forward) = eye_and_forward(camera);
    let to_centre = centre_m - eye;
    let d = to_centre.length();
    if d <= radius_m {
        return false;
    }
    let off_axis = forward.angle_between(to_centre);
    off_axis + (radius_m / d).asin() <= half_fov_rad(camera, aspect)
}

/// `camera` turned on the sphere (`centre_m`, `radius_m`) and moved along its view direction
/// so that the sphere's angular radius is `fill` (0..1) of the smaller half field of view at
/// `aspect`: the whole sphere in view with a margin (the viewer frames the groom so on start).
pub fn frame_sphere(
    camera: &CameraSettings,
    centre_m: Vec3,
    radius_m: f32,
    aspect: f32,
    fill: f32,
) -> CameraSettings {
    let half = half_fov_rad(camera, aspect) * fill.clamp(0.05, 1.0);
    let distance = (radius_m / half.sin()).clamp(DISTANCE_RANGE_M.0, DISTANCE_RANGE_M.1);
    CameraSettings {
        target_m: centre_m.to_array(),
        distance_m: distance,
        ..camera.clone()
    }
}

/// The smaller of the half vertical and half horizontal fields of view (rad).
fn half_fov_rad(camera: &CameraSettings, aspect: f32) -> f32 {
    let half_y = camera.fov_y_deg.to_radians() * 0.5;
    let half_x = (half_y.tan() * aspect).atan();
    half_y.min(half_x)
}

/// The eye position and the unit view direction of the orbit camera.
fn eye_and_forward(camera: &CameraSettings) -> (Vec3, Vec3) {
    let (yaw, pitch) = (camera.yaw_deg.to_radians(), camera.pitch_deg.to_radians());
    let dir = Vec3::new(yaw.sin() * pitch.cos(), pitch.sin(), yaw.cos() * pitch.cos());
    let target = Vec3::from_array(camera.target_m);
    (target + dir * camera.distance_m, -dir)
}

/// Orbits: dragging right turns the head to the viewer's right (the camera moves left),
/// dragging down looks from higher up.
pub fn orbit(camera: &mut CameraSettings, dx_px: f32, dy_px: f32) {
    camera.yaw_deg = wrap_deg(camera.yaw_deg - dx_px * ORBIT_DEG_PER_PX);
    camera.pitch_deg = (camera.pitch_deg + dy_px * ORBIT_DEG_PER_PX).clamp(-PITCH_LIMIT_DEG, PITCH_LIMIT_DEG);
}

/// Zooms by `lines` wheel lines (positive = in), within [`DISTANCE_RANGE_M`].
pub fn zoom(camera: &mut CameraSettings, lines: f32) {
    let d = camera.distance_m * ZOOM_PER_LINE.powf(lines);
    camera.distance_m = d.clamp(DISTANCE_RANGE_M.0, DISTANCE_RANGE_M.1);
}

/// The camera's forward, right and up unit vectors (world space).
pub fn camera_basis(camera: &CameraSettings) -> (Vec3, Vec3, Vec3) {
    let (yaw, pitch) = (camera.yaw_deg.to_radians(), camera.pitch_deg.to_radians());
    // Same parametrisation as hair_render::camera::Camera::orbit: eye = target + dir * d.
    let to_eye = Vec3::new(yaw.sin() * pitch.cos(), pitch.sin(), yaw.cos() * pitch.cos());
    let forward = -to_eye;
    let right = forward.cross(Vec3::Y).normalize();
    let up = right.cross(forward);
    (forward, right, up)
}

/// Pans the target in the view plane so the scene follows the cursor.
pub fn pan(camera: &mut CameraSettings, dx_px: f32, dy_px: f32, viewport_height_px: f32) {
    let (_, right, up) = camera_basis(camera);
    // Metres per pixel at the target's depth.
    let m_per_px =
        2.0 * camera.distance_m * (camera.fov_y_deg.to_radians() * 0.5).tan() / viewport_height_px.max(1.0);
    let t = Vec3::from_array(camera.target_m) - right * dx_px * m_per_px + up * dy_px * m_per_px;
    camera.target_m = t.to_array();
}

/// Azimuth and elevation (deg) of a direction, in the camera's convention (azimuth 0 = +Z,
/// positive toward +X; elevation positive = up).
pub fn angles_of(toward: [f32; 3]) -> (f32, f32) {
    let v = Vec3::from_array(toward).normalize_or_zero();
    if v == Vec3::ZERO {
        return (0.0, 0.0);
    }
    let azimuth = v.x.atan2(v.z).to_degrees();
    let elevation = v.y.clamp(-1.0, 1.0).asin().to_degrees();
    (azimuth, elevation)
}

/// The unit direction at `azimuth_deg`, `elevation_deg` (inverse of [`angles_of`]).
pub fn direction_of(azimuth_deg: f32, elevation_deg: f32) -> [f32; 3] {
    let (a, e) = (azimuth_deg.to_radians(), elevation_deg.to_radians());
    [a.sin() * e.cos(), e.sin(), a.cos() * e.cos()]
}

/// Swings the light: horizontal drags turn it around the vertical axis (dragging right
/// increases its azimuth), dragging up raises it.
pub fn swing_light(light: &mut LightSettings, dx_px: f32, dy_px: f32) {
    let (az, el) = angles_of(light.toward);
    let az = wrap_deg(az + dx_px * LIGHT_DEG_PER_PX);
    let el = (el - dy_px * LIGHT_DEG_PER_PX).clamp(-PITCH_LIMIT_DEG, PITCH_LIMIT_DEG);
    light.toward = direction_of(az, el);
}

/// Wraps an angle into (-180, 180] degrees.
pub fn wrap_deg(deg: f32) -> f32 {
    let w = (deg + 180.0).rem_euclid(360.0) - 180.0;
    if w == -180.0 {
        180.0
    } else {
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orbit_turns_and_clamps_pitch() {
        let mut c = CameraSettings::default();
        let (yaw0, pitch0) = (c.yaw_deg, c.pitch_deg);
        orbit(&mut c, 10.0, 0.0);
        assert!((c.yaw_deg - (yaw0 - 3.0)).abs() < 1e-4, "{}", c.yaw_deg);
        assert_eq!(c.pitch_deg, pitch0);
        orbit(&mut c, 0.0, 1.0e4);
        assert_eq!(c.pitch_deg, PITCH_LIMIT_DEG);
        orbit(&mut c, 0.0, -1.0e5);
        assert_eq!(c.pitch_deg, -PITCH_LIMIT_DEG);
        // 1200 px right = 360 deg: back where it started.
        let mut d = CameraSettings::default();
        orbit(&mut d, 1200.0, 0.0);
        assert!((d.yaw_deg - yaw0).abs() < 1e-3, "{}", d.yaw_deg);
    }

    #[test]
    fn zoom_is_geometric_and_bounded() {
        let mut c = CameraSettings::default();
        let d0 = c.distance_m;
        zoom(&mut c, 2.0);
        assert!((c.distance_m - d0 * 0.81).abs() < 1e-5);
        zoom(&mut c, -2.0);
        assert!((c.distance_m - d0).abs() < 1e-5);
        zoom(&mut c, 1000.0);
        assert_eq!(c.distance_m, DISTANCE_RANGE_M.0);
        zoom(&mut c, -1000.0);
        assert_eq!(c.distance_m, DISTANCE_RANGE_M.1);
    }

    #[test]
    fn basis_matches_the_orbit_eye() {
        // yaw 0, pitch 0: the eye is on +Z looking down -Z; right is +X.
        let c = CameraSettings {
            yaw_deg: 0.0,
            pitch_deg: 0.0,
            ..Default::default()
        };
        let (f, r, u) = camera_basis(&c);
        assert!((f - Vec3::NEG_Z).length() < 1e-6);
        assert!((r - Vec3::X).length() < 1e-6);
        assert!((u - Vec3::Y).length() < 1e-6);
    }

    #[test]
    fn pan_moves_the_target_in_the_view_plane_by_the_pixel_footprint() {
        let mut c = CameraSettings {
            yaw_deg: 0.0,
            pitch_deg: 0.0,
            distance_m: 1.0,
            fov_y_deg: 90.0,
            target_m: [0.0; 3],
        };
        // fov 90 at 1 m: the view is 2 m tall; 100 px of 200 px = 1 m.
        pan(&mut c, 100.0, 0.0, 200.0);
        assert!((c.target_m[0] + 1.0).abs() < 1e-5, "{:?}", c.target_m);
        assert!(c.target_m[1].abs() < 1e-6 && c.target_m[2].abs() < 1e-6);
        pan(&mut c, 0.0, 50.0, 200.0);
        assert!((c.target_m[1] - 0.5).abs() < 1e-5, "{:?}", c.target_m);
    }

    #[test]
    fn light_angles_round_trip() {
        for &(az, el) in &[(0.0, 0.0), (90.0, 30.0), (-135.0, -60.0), (179.0, 80.0)] {
            let d = direction_of(az, el);
            let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            assert!((len - 1.0).abs() < 1e-6);
            let (a2, e2) = angles_of(d);
            assert!(
                (a2 - az).abs() < 1e-3 && (e2 - el).abs() < 1e-3,
                "{az},{el} -> {a2},{e2}"
            );
        }
        // +X is azimuth 90, straight up is elevation 90.
        assert!((angles_of([1.0, 0.0, 0.0]).0 - 90.0).abs() < 1e-4);
        assert!((angles_of([0.0, 2.0, 0.0]).1 - 90.0).abs() < 1e-4);
    }

    #[test]
    fn light_drag_changes_azimuth_and_clamps_elevation() {
        let mut l = LightSettings::default();
        let (az0, el0) = angles_of(l.toward);
        swing_light(&mut l, 25.0, 0.0);
        let (az1, el1) = angles_of(l.toward);
        assert!((wrap_deg(az1 - az0) - 10.0).abs() < 1e-3, "{az0} -> {az1}");
        assert!((el1 - el0).abs() < 1e-3);
        swing_light(&mut l, 0.0, -1.0e4);
        assert!((angles_of(l.toward).1 - PITCH_LIMIT_DEG).abs() < 1e-3);
    }

    #[test]
    fn wrap_deg_range() {
        assert_eq!(wrap_deg(190.0), -170.0);
        assert_eq!(wrap_deg(-190.0), 170.0);
        assert_eq!(wrap_deg(180.0), 180.0);
        assert_eq!(wrap_deg(-180.0), 180.0);
        assert_eq!(wrap_deg(540.0), 180.0);
    }

    #[test]
    fn a_framed_sphere_is_in_view_and_a_cut_one_is_not() {
        let camera = CameraSettings::default();
        let (centre, radius) = (Vec3::new(0.1, -0.2, 0.05), 0.4);
        for aspect in [0.5, 1.36, 2.0] {
            let framed = frame_sphere(&camera, centre, radius, aspect, 0.9);
            assert!(sphere_in_view(&framed, centre, radius, aspect), "aspect {aspect}");
            // Closer than the framing: the sphere is cut.
            let mut close = framed.clone();
            close.distance_m *= 0.7;
            assert!(!sphere_in_view(&close, centre, radius, aspect), "aspect {aspect}");
            assert_eq!(
                (framed.yaw_deg, framed.pitch_deg),
                (camera.yaw_deg, camera.pitch_deg)
            );
        }
    }
}
