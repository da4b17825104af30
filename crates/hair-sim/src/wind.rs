//! Deterministic wind gusts from an integer hash, written so the GLSL mirror computes the same bits
//! of hash (the float conversion then differs only by f32 rounding).

use glam::DVec3;

use crate::WindParams;

/// PCG-RXS-M-XS 32-bit hash (Jarzynski & Olano 2020, "Hash Functions for GPU Rendering").
pub fn pcg_hash(input: u32) -> u32 {
    let state = input.wrapping_mul(747_796_405).wrapping_add(2_891_336_453);
    let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277_803_737);
    (word >> 22) ^ word
}

/// Hash of (strand, key, axis) mapped to [-1, 1].
pub fn hash_unit(strand: u32, key: u32, axis: u32) -> f64 {
    let h = pcg_hash(strand ^ pcg_hash(key ^ pcg_hash(axis)));
    f64::from(h) * (2.0 / 4_294_967_295.0) - 1.0
}

/// Where the gust noise is at a given time: integer key and the smooth fraction towards the next.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GustPhase {
    /// floor(time * gust frequency), wrapped to 32 bits.
    pub key: u32,
    /// Fraction in [0, 1) from `key` to `key + 1`.
    pub fraction: f64,
}

impl GustPhase {
    /// Phase at simulated time `time_s`.
    pub fn at(time_s: f64, gust_frequency_hz: f64) -> Self {
        let x = (time_s * gust_frequency_hz).max(0.0);
        let k = x.floor();
        Self {
            key: (k % 4_294_967_296.0) as u32,
            fraction: x - k,
        }
    }
}

/// Air velocity (m/s) seen by one strand: mean wind plus smoothly interpolated value noise.
pub fn air_velocity(wind: &WindParams, strand: u32, phase: GustPhase) -> DVec3 {
    if wind.turbulence_mps == 0.0 {
        return wind.velocity_mps;
    }
    let t = phase.fraction;
    let smooth = t * t * (3.0 - 2.0 * t);
    let axis = |a: u32| {
        let n0 = hash_unit(strand, phase.key, a);
        let n1 = hash_unit(strand, phase.key.wrapping_add(1), a);
        n0 + (n1 - n0) * smooth
    };
    wind.velocity_mps + DVec3::new(axis(0), axis(1), axis(2)) * wind.turbulence_mps
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pcg_hash_known_values() {
        // Reference values from an independent Python evaluation of the same formula with
        // explicit 32-bit masking.
        assert_eq!(pcg_hash(0), 129_708_002);
        assert_eq!(pcg_hash(1), 2_831_084_092);
        assert_eq!(pcg_hash(12345), 4_099_845_390);
    }

    #[test]
    fn noise_is_bounded_and_continuous() {
        let wind = WindParams {
            velocity_mps: DVec3::new(1.0, 0.0, 0.0),
            turbulence_mps: 2.0,
            gust_frequency_hz: 3.0,
            drag_per_s: 1.0,
        };
        let mut worst_jump = 0.0_f64;
        let mut prev = air_velocity(&wind, 7, GustPhase::at(0.0, 3.0));
        for i in 1..3000 {
            let t = i as f64 * 1e-3;
            let w = air_velocity(&wind, 7, GustPhase::at(t, 3.0));
            assert!((w - wind.velocity_mps).abs().max_element() <= 2.0 + 1e-12);
            worst_jump = worst_jump.max((w - prev).length());
            prev = w;
        }
        // Smoothstep value noise: slope <= 1.5 * 2 (range) * 2 m/s * 3 Hz per axis = 18 m/s per s,
        // so a 1 ms step moves at most 0.018 * sqrt(3) m/s.
        println!("largest 1 ms change in gust velocity {worst_jump} m/s");
        assert!(worst_jump <= 0.018 * 3.0_f64.sqrt() + 1e-9);
    }
}
