//! A synthetic test groom: strands draped over a 0.1 m sphere, for measuring shadow error.

use glam::Vec3;

use super::BoundingSphere;

/// Head radius of [`draped_sphere_groom`], metres.
pub const TEST_HEAD_RADIUS_M: f32 = 0.1;

/// Strand radius of [`draped_sphere_groom`], metres. A render hair stands for a wisp of real
/// hairs (the seed draws 4,095 of them for a full head), so it is thick: with a few hundred
/// strands a ray through the layer crosses about one strand, and a texel of a 512 map (0.8 mm
/// for this groom) is about one strand diameter.
pub const TEST_STRAND_RADIUS_M: f32 = 4e-4;

/// A groom and the head it lies on.
#[derive(Debug, Clone)]
pub struct TestGroom {
    /// Vertex positions, hair after hair, metres.
    pub positions: Vec<Vec3>,
    /// Vertices per hair.
    pub vertices_per_hair: usize,
    /// Strand radius, metres.
    pub radius_m: f32,
    /// The head (centre at the origin).
    pub head: BoundingSphere,
}

/// splitmix64: a tiny deterministic generator, so the groom needs no RNG dependency.
struct SplitMix(u64);

impl SplitMix {
    fn next_f32(&mut self) -> f32 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// `hairs` strands of `vertices_per_hair` vertices rooted on the upper cap (polar angle up to 75
/// degrees) of a sphere of [`TEST_HEAD_RADIUS_M`] at the origin; each runs down the meridian a
/// few millimetres above the surface (the layer thickens towards the tips) and hangs straight down
/// below the equator, with millimetre jitter. Lengths 0.15-0.25 m. Deterministic for a `seed`.
pub fn draped_sphere_groom(hairs: usize, vertices_per_hair: usize, seed: u64) -> TestGroom {
    draped_groom(hairs, vertices_per_hair, seed, |u| u)
}

/// [`draped_sphere_groom`] with uneven density: the roots' azimuth is `2 pi u^2` for uniform
/// `u`, so the strands crowd towards azimuth 0 (density falling as `1 / sqrt(azimuth)`: about
/// 30 % of them in the first tenth of the turn, 5 % in the last) and thin out around the head.
pub fn uneven_draped_groom(hairs: usize, vertices_per_hair: usize, seed: u64) -> TestGroom {
    draped_groom(hairs, vertices_per_hair, seed, |u| u * u)
}

/// The draped groom with the roots' azimuth `2 pi azimuth01(u)`.
fn draped_groom(
    hairs: usize,
    vertices_per_hair: usize,
    seed: u64,
    azimuth01: impl Fn(f32) -> f32,
) -> TestGroom {
    let mut rng = SplitMix(seed);
    let r_head = TEST_HEAD_RADIUS_M;
    let n = vertices_per_hair.max(2);
    let mut positions = Vec::with_capacity(hairs * n);
    let cos_max = 75.0_f32.to_radians().cos();
    for _ in 0..hairs {
        let cos_theta = cos_max + (1.0 - cos_max) * rng.next_f32();
        let sin_theta = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
        let phi = std::f32::consts::TAU * azimuth01(rng.next_f32());
        let azimuth = Vec3::new(phi.cos(), 0.0, phi.sin());
        let normal = Vec3::new(sin_theta * phi.cos(), cos_theta, sin_theta * phi.sin());
        let length = 0.15 + 0.1 * rng.next_f32();
        let lift = 0.004 * rng.next_f32();
        let step = length / (n - 1) as f32;
        let mut p = normal * (r_head + 0.0005);
        positions.push(p);
        for k in 1..n {
            let s = k as f32 / (n - 1) as f32;
            let radial = p.normalize_or_zero();
            let down = if p.y > 0.0 {
                // Down the meridian: -Y projected on the tangent plane, nudged along the azimuth
                // so strands leave the pole.
                (Vec3::NEG_Y + radial * radial.y + azimuth * 0.05).normalize_or_zero()
            } else {
                Vec3::NEG_Y
            };
            let jitter = Vec3::new(rng.next_f32() - 0.5, rng.next_f32() - 0.5, rng.next_f32() - 0.5) * 0.002;
            p += down * step + jitter;
            let floor = r_head + 0.001 + lift + 0.006 * s;
            if p.length() < floor {
                p = p.normalize_or_zero() * floor;
            }
            positions.push(p);
        }
    }
    TestGroom {
        positions,
        vertices_per_hair: n,
        radius_m: TEST_STRAND_RADIUS_M,
        head: BoundingSphere {
            center: Vec3::ZERO,
            radius_m: r_head,
        },
    }
}
