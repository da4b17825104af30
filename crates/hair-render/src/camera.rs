//! The view camera. Conventions (see ARCHITECTURE.md): right-handed world, metres, Y up;
//! Vulkan clip space (x right, y *down*, depth 0 at the near plane, 1 at the far plane).

use glam::{Mat4, Vec3};

/// A perspective camera looking from `eye_m` at `target_m`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Eye position (m).
    pub eye_m: Vec3,
    /// Point looked at (m).
    pub target_m: Vec3,
    /// Up direction (world).
    pub up: Vec3,
    /// Vertical field of view (rad).
    pub fov_y_rad: f32,
    /// Near plane distance (m).
    pub near_m: f32,
    /// Far plane distance (m).
    pub far_m: f32,
}

impl Default for Camera {
    /// A three-quarter view of the default head from the front-left, slightly above.
    fn default() -> Self {
        Self::orbit(Vec3::new(0.0, -0.02, 0.0), 0.95, 0.55, 0.12)
    }
}

impl Camera {
    /// A camera on a sphere of `distance_m` around `target_m` at `yaw_rad` (0 = in front, +Z)
    /// and `pitch_rad` (positive = above).
    pub fn orbit(target_m: Vec3, distance_m: f32, yaw_rad: f32, pitch_rad: f32) -> Self {
        let dir = Vec3::new(
            yaw_rad.sin() * pitch_rad.cos(),
            pitch_rad.sin(),
            yaw_rad.cos() * pitch_rad.cos(),
        );
        Self {
            eye_m: target_m + dir * distance_m,
            target_m,
            up: Vec3::Y,
            fov_y_rad: 30f32.to_radians(),
            near_m: 0.05,
            far_m: 10.0,
        }
    }

    /// World-to-view matrix (right-handed, looking down -Z).
    pub fn view(&self) -> Mat4 {
        Mat4::look_at_rh(self.eye_m, self.target_m, self.up)
    }

    /// View-to-clip for Vulkan: glam's right-handed 0..1-depth perspective with Y flipped, so
    /// world up appears at the top of the image.
    pub fn projection(&self, aspect: f32) -> Mat4 {
        let mut p = Mat4::perspective_rh(self.fov_y_rad, aspect, self.near_m, self.far_m);
        p.y_axis.y = -p.y_axis.y;
        p
    }

    /// World-to-clip.
    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        self.projection(aspect) * self.view()
    }

    /// Size of one pixel (m) at `distance_m` from the eye for an image `height_px` tall.
    pub fn pixel_size_m(&self, distance_m: f32, height_px: u32) -> f32 {
        2.0 * distance_m * (self.fov_y_rad * 0.5).tan() / height_px.max(1) as f32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn target_projects_to_the_centre_and_up_is_up() {
        let cam = Camera::orbit(Vec3::new(0.1, 0.2, -0.3), 1.0, 0.3, 0.2);
        let vp = cam.view_proj(1.5);
        let c = vp * cam.target_m.extend(1.0);
        assert!((c.x / c.w).abs() < 1e-6 && (c.y / c.w).abs() < 1e-6);
        let above = vp * (cam.target_m + Vec3::Y * 0.05).extend(1.0);
        assert!(
            above.y / above.w < 0.0,
            "Vulkan NDC y points down: world up must be negative"
        );
        let z = c.z / c.w;
        assert!(z > 0.0 && z < 1.0, "depth in 0..1, got {z}");
    }

    #[test]
    fn near_plane_maps_to_zero_depth() {
        let cam = Camera::orbit(Vec3::ZERO, 1.0, 0.0, 0.0);
        let p = cam.eye_m + (cam.target_m - cam.eye_m).normalize() * cam.near_m;
        let c = cam.view_proj(1.0) * p.extend(1.0);
        assert!((c.z / c.w).abs() < 1e-5);
    }

    #[test]
    fn pixel_size_matches_the_frustum() {
        let cam = Camera {
            fov_y_rad: std::f32::consts::FRAC_PI_2,
            ..Camera::default()
        };
        // 90 degrees: the frustum at distance 1 is 2 m tall.
        assert!((cam.pixel_size_m(1.0, 200) - 0.01).abs() < 1e-6);
    }
}
