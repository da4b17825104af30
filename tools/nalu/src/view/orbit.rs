//! Orbit camera and light control from the mouse: left-drag orbits the camera around its
//! target, the wheel zooms, right-drag swings the light, middle-drag (or shift + left-drag)
//! pans the target. The moves are hair-engine's `scene_controls` (pure functions on the
//! scene's camera and light settings); this maps the window's mouse state to them.

pub use super::scene_controls::{angles_of, direction_of, orbit, pan, swing_light, zoom, PITCH_LIMIT_DEG};
use hair_engine::scene::{CameraSettings, LightSettings};

/// What a mouse drag does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DragMode {
    /// Orbit the camera (left button).
    Orbit,
    /// Swing the light (right button).
    Light,
    /// Pan the target (middle button, or shift + left).
    Pan,
}

/// Mouse state between events: which drag is active and where the cursor was.
#[derive(Debug, Default, Clone)]
pub struct OrbitInput {
    drag: Option<DragMode>,
    last_px: Option<(f64, f64)>,
}

impl OrbitInput {
    /// Starts (`Some`) or ends (`None`) a drag.
    pub fn set_drag(&mut self, drag: Option<DragMode>) {
        self.drag = drag;
    }

    /// The cursor moved to `pos_px`; applies the active drag. `viewport_height_px` scales
    /// panning so the point under the cursor follows it. Returns whether anything changed.
    pub fn cursor_moved(
        &mut self,
        pos_px: (f64, f64),
        viewport_height_px: f32,
        camera: &mut CameraSettings,
        light: &mut LightSettings,
    ) -> bool {
        let last = self.last_px.replace(pos_px);
        let (Some(drag), Some(last)) = (self.drag, last) else {
            return false;
        };
        let dx = (pos_px.0 - last.0) as f32;
        let dy = (pos_px.1 - last.1) as f32;
        if dx == 0.0 && dy == 0.0 {
            return false;
        }
        match drag {
            DragMode::Orbit => orbit(camera, dx, dy),
            DragMode::Light => swing_light(light, dx, dy),
            DragMode::Pan => pan(camera, dx, dy, viewport_height_px),
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hair_engine::scene::{CameraSettings, LightSettings};

    #[test]
    fn drags_apply_only_while_a_button_is_down() {
        let mut input = OrbitInput::default();
        let (mut c, mut l) = (CameraSettings::default(), LightSettings::default());
        assert!(!input.cursor_moved((10.0, 10.0), 480.0, &mut c, &mut l));
        input.set_drag(Some(DragMode::Orbit));
        assert!(input.cursor_moved((20.0, 10.0), 480.0, &mut c, &mut l));
        assert!((c.yaw_deg - (CameraSettings::default().yaw_deg - 3.0)).abs() < 1e-4);
        input.set_drag(None);
        assert!(!input.cursor_moved((40.0, 10.0), 480.0, &mut c, &mut l));
    }
}
