//! When the hair has come to rest: the guide positions the renderer reads back every frame the
//! simulation runs ("guide bounds"), compared with the previous read-back on the CPU. The
//! largest vertex speed over a frame, `max |x_now - x_before| / simulated time`, below
//! [`REST_SPEED_MPS`] for [`REST_FRAMES`] frames in a row means the hair is at rest, and the
//! simulation may sleep until something wakes it (head motion, wind, a parameter change).
//!
//! Why 1e-4 m/s: at rest the sleeping hair stops where it is, so the threshold bounds the
//! creep that is frozen: 0.1 mm per second, far below a pixel (the default view's pixel is
//! ~2 mm at the head) and below the jitter bound of the sim's own rest test (T10: second
//! differences <= 1e-5 m). Three frames so that one slow frame in a swing (a turning point)
//! does not count as rest.

/// Largest vertex speed at which the hair counts as still, m/s.
pub const REST_SPEED_MPS: f64 = 1e-4;
/// Consecutive still frames before the simulation sleeps.
pub const REST_FRAMES: u32 = 3;

/// Speeds of one frame's read-back against the previous one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameMotion {
    /// Largest vertex speed, m/s.
    pub max_speed_mps: f64,
    /// Kinetic energy per unit mass, `sum |v|^2 / 2` over the vertices, J/kg (m^2/s^2).
    pub kinetic_energy_per_kg: f64,
}

/// Tracks the read-backs and decides rest.
#[derive(Debug, Clone, Default)]
pub struct RestDetector {
    previous: Option<Vec<[f32; 4]>>,
    quiet_frames: u32,
    last: Option<FrameMotion>,
}

/// Speeds between two read-backs `simulated_s` apart (positions as vec4, xyz metres).
pub fn frame_motion(before: &[[f32; 4]], after: &[[f32; 4]], simulated_s: f64) -> FrameMotion {
    let mut max_d2 = 0.0f64;
    let mut sum_d2 = 0.0f64;
    for (a, b) in before.iter().zip(after) {
        let d2: f64 = (0..3)
            .map(|k| {
                let d = f64::from(b[k]) - f64::from(a[k]);
                d * d
            })
            .sum();
        max_d2 = max_d2.max(d2);
        sum_d2 += d2;
    }
    let inv_t2 = 1.0 / (simulated_s * simulated_s);
    FrameMotion {
        max_speed_mps: max_d2.sqrt() / simulated_s,
        kinetic_energy_per_kg: 0.5 * sum_d2 * inv_t2,
    }
}

impl RestDetector {
    /// Starts over from `positions` (after a settle, a reset or a rebuild): not at rest until
    /// [`REST_FRAMES`] still frames have been seen.
    pub fn restart(&mut self, positions: Vec<[f32; 4]>) {
        self.previous = Some(positions);
        self.quiet_frames = 0;
        self.last = None;
    }

    /// Something will move the hair (head motion, wind, new parameters): not at rest.
    pub fn wake(&mut self) {
        self.quiet_frames = 0;
    }

    /// Takes the read-back of a frame that simulated `simulated_s` seconds. A frame that
    /// simulated nothing (or whose read-back has a different size) proves nothing and is only
    /// kept as the new reference. Returns the frame's motion when measured.
    pub fn observe(&mut self, positions: Vec<[f32; 4]>, simulated_s: f64) -> Option<FrameMotion> {
        let motion = match &self.previous {
            Some(prev) if prev.len() == positions.len() && simulated_s > 0.0 => {
                Some(frame_motion(prev, &positions, simulated_s))
            }
            _ => None,
        };
        if let Some(m) = motion {
            if m.max_speed_mps.is_finite() && m.max_speed_mps < REST_SPEED_MPS {
                self.quiet_frames = self.quiet_frames.saturating_add(1);
            } else {
                self.quiet_frames = 0;
            }
            self.last = Some(m);
        }
        self.previous = Some(positions);
        motion
    }

    /// Whether the hair has been still for [`REST_FRAMES`] frames.
    pub fn at_rest(&self) -> bool {
        self.quiet_frames >= REST_FRAMES
    }

    /// The last measured frame's motion.
    pub fn last(&self) -> Option<FrameMotion> {
        self.last
    }

    /// The last read-back (or restart) positions.
    pub fn positions(&self) -> Option<&[[f32; 4]]> {
        self.previous.as_deref()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shifted(base: &[[f32; 4]], k: usize, d: f32) -> Vec<[f32; 4]> {
        let mut v = base.to_vec();
        v[k][1] += d;
        v
    }

    #[test]
    fn speed_and_energy_of_a_known_displacement() {
        let a = vec![[0.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 1.0]];
        // Vertex 1 moves 3 mm in x and 4 mm in y over 0.5 s: 5 mm / 0.5 s = 0.01 m/s.
        let b = vec![[0.0, 0.0, 0.0, 1.0], [1.003, 0.004, 0.0, 1.0]];
        let m = frame_motion(&a, &b, 0.5);
        println!(
            "max speed {:.6e} m/s, energy {:.6e} J/kg",
            m.max_speed_mps, m.kinetic_energy_per_kg
        );
        assert!((m.max_speed_mps - 0.01).abs() < 1e-6);
        assert!((m.kinetic_energy_per_kg - 0.5 * 1e-4).abs() < 1e-8);
    }

    #[test]
    fn rest_needs_consecutive_still_frames_and_motion_or_wake_resets_it() {
        let base = vec![[0.0f32, 0.5, 0.0, 1.0]; 4];
        let mut r = RestDetector::default();
        r.restart(base.clone());
        let dt = 1.0 / 60.0;
        // 1e-6 m per 1/60 s frame = 6e-5 m/s: still.
        let still = 1e-6f32;
        let mut p = base.clone();
        for k in 0..REST_FRAMES {
            assert!(!r.at_rest(), "at rest after {k} frames");
            p = shifted(&p, 2, still);
            let m = r.observe(p.clone(), dt).unwrap();
            assert!(m.max_speed_mps < REST_SPEED_MPS, "{m:?}");
        }
        assert!(r.at_rest());
        // A frame that simulated nothing changes nothing.
        assert!(r.observe(p.clone(), 0.0).is_none());
        assert!(r.at_rest());
        // 1e-5 m per frame = 6e-4 m/s: moving.
        p = shifted(&p, 0, 1e-5);
        r.observe(p.clone(), dt);
        assert!(!r.at_rest());
        for _ in 0..REST_FRAMES {
            r.observe(p.clone(), dt);
        }
        assert!(r.at_rest());
        r.wake();
        assert!(!r.at_rest());
        r.restart(p);
        assert!(!r.at_rest() && r.last().is_none());
    }
}
