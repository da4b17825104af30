//! The light's frame: the hair's bounding sphere, view and projection matrices, slicing planes.
//!
//! Conventions, shared by the Rust code and `shaders/render/osm_common.glsl`:
//! - World space is right-handed, metres.
//! - The light view matrix is `look_at_rh`: light view space has the light looking down -Z, +Y up,
//!   +X right. "Light depth" `D` is the distance along the light axis, `D = -z_view` (metres).
//! - The projection is Vulkan clip space: NDC x right, NDC **y down** (light-view +Y lands on image
//!   row 0), depth 0..1. Texture coordinates are `uv = ndc.xy * 0.5 + 0.5` with no flip, so texel
//!   `(i, j)` (row `j` from the top of the image) covers `uv` in `[i, i+1) / R x [j, j+1) / R`.
//! - Slicing uses a *linear* normalised light depth, `depth01 = (D - near_m) / (far_m - near_m)`,
//!   0 at the front of the bounding sphere and 1 at its back, for both light kinds. For the
//!   orthographic frame this equals NDC z; for the perspective frame it does not (NDC z is
//!   hyperbolic), which is why the shaders carry `depth01` as a varying and never read
//!   `gl_FragCoord.z`.
//! - Slicing planes `k = 0..N-1` sit at `depth01 = (k + 1) / N`; an implicit plane at depth 0 holds
//!   zero opacity. Plane `N - 1` is the back of the sphere, so it holds the whole groom.

use glam::{Mat4, Vec3, Vec4};

use super::{ShadowError, Strands};

/// Smallest bounding-sphere radius, metres: a single point, or a groom of one short hair, still
/// gets a non-degenerate light frame.
pub const MIN_SPHERE_RADIUS_M: f32 = 1e-3;

/// Widest half field of view of the perspective light frame, radians (60 degrees). A point light
/// closer to the hair than `radius / sin(60 deg)`, or inside it, gets this frustum, centred on the
/// sphere: hair outside it is not covered by the maps and looks up as unshadowed.
pub const MAX_HALF_FOV_RAD: f32 = std::f32::consts::FRAC_PI_3;

/// Nearest slicing depth of a perspective frame whose light sits inside (or at the front surface
/// of) the sphere, as a fraction of the sphere radius: keeps `near_m` positive and the matrices finite.
pub const MIN_NEAR_FRACTION: f32 = 1e-3;

/// Most slicing planes the CPU model accepts.
pub const MAX_SLICES: usize = 256;

/// A sphere, world metres: the bounds of a groom (cylinders included) or of part of one, or an
/// opaque occluder such as the head (any ray through it is blocked) in the shadow reference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundingSphere {
    /// Centre, world metres.
    pub center: Vec3,
    /// Radius, metres (>= [`MIN_SPHERE_RADIUS_M`]).
    pub radius_m: f32,
}

impl BoundingSphere {
    /// Bounding sphere of a set of points, each padded by `pad_m`: centre of the axis-aligned box,
    /// radius the largest distance to it (cheap and deterministic; at most sqrt(3) times the optimum
    /// for a box-shaped cloud, near-tight for a head of hair). An empty set gives the sphere of
    /// radius [`MIN_SPHERE_RADIUS_M`] at the origin: every slice is then empty and every look-up
    /// returns full transmittance.
    pub fn from_points(points: &[Vec3], pad_m: f32) -> Self {
        let finite = points.iter().copied().filter(|p| p.is_finite());
        let (lo, hi) = finite.fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(lo, hi), p| (lo.min(p), hi.max(p)),
        );
        if !(lo.is_finite() && hi.is_finite()) {
            return Self {
                center: Vec3::ZERO,
                radius_m: MIN_SPHERE_RADIUS_M,
            };
        }
        let center = (lo + hi) * 0.5;
        let max_distance = points
            .iter()
            .filter(|p| p.is_finite())
            .map(|p| p.distance(center))
            .fold(0.0_f32, f32::max);
        // The f32 distance may round down by an ulp; the relative pad keeps every point inside.
        let radius_m = (max_distance * (1.0 + 1e-6) + pad_m.max(0.0)).max(MIN_SPHERE_RADIUS_M);
        Self { center, radius_m }
    }

    /// Bounding sphere of a groom: its vertices padded by the strand radius.
    pub fn of_strands(strands: &Strands<'_>) -> Self {
        Self::from_points(strands.positions(), strands.radius_m())
    }

    /// Whether `point` lies inside or on the sphere.
    pub fn contains(&self, point: Vec3) -> bool {
        point.distance(self.center) <= self.radius_m
    }
}

/// A light that casts hair shadows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Light {
    /// A light at infinity (the default): parallel rays, orthographic maps.
    Directional {
        /// Direction from the scene towards the light (need not be normalised).
        toward_light: Vec3,
    },
    /// A point light: rays from one position, perspective maps.
    Point {
        /// Light position, world metres.
        position: Vec3,
    },
}

impl Light {
    /// Unit direction from `point` towards the light, and the distance to it (infinite for a
    /// directional light). `None` when `point` is at a point light's position.
    pub fn ray_to_light(&self, point: Vec3) -> Option<(Vec3, f32)> {
        match *self {
            Light::Directional { toward_light } => Some((toward_light.normalize_or_zero(), f32::INFINITY)),
            Light::Point { position } => {
                let to = position - point;
                let distance = to.length();
                (distance > 0.0).then(|| (to / distance, distance))
            }
        }
    }

    fn validate(&self) -> Result<(), ShadowError> {
        match *self {
            Light::Directional { toward_light } => {
                if !toward_light.is_finite() || toward_light.length_squared() < 1e-20 {
                    return Err(ShadowError::BadLight {
                        reason: "directional light direction is zero or not finite",
                    });
                }
            }
            Light::Point { position } => {
                if !position.is_finite() {
                    return Err(ShadowError::BadLight {
                        reason: "point light position is not finite",
                    });
                }
            }
        }
        Ok(())
    }
}

/// How the light frame projects.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LightProjection {
    /// Directional light: orthographic, the sphere's square bounding box fills the map.
    Orthographic,
    /// Point light: perspective, the sphere's silhouette cone inscribed in the frustum.
    Perspective,
}

/// The light's view of the groom's bounding sphere.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LightFrame {
    /// World to light view space (right-handed, light looking down -Z).
    pub view: Mat4,
    /// Light view to Vulkan clip space (y down, depth 0..1 over `near_m..far_m`).
    pub proj: Mat4,
    /// `proj * view`.
    pub view_proj: Mat4,
    /// Which projection this is.
    pub projection: LightProjection,
    /// Light depth (metres along the light axis) of `depth01 = 0`: the front of the sphere, or
    /// `MIN_NEAR_FRACTION * radius` when a point light is inside the sphere.
    pub near_m: f32,
    /// Light depth of `depth01 = 1`: the back of the sphere.
    pub far_m: f32,
    /// Orthographic: half the side of the map's square footprint, metres. Perspective: the tangent
    /// of the half field of view.
    pub half_extent: f32,
    /// True when part of the sphere falls outside the frustum (point light inside or very close):
    /// hair there looks up as unshadowed.
    pub sphere_clipped: bool,
}

impl LightFrame {
    /// The light frame that fits `sphere`.
    pub fn new(light: &Light, sphere: &BoundingSphere) -> Result<Self, ShadowError> {
        light.validate()?;
        if !(sphere.center.is_finite() && sphere.radius_m.is_finite() && sphere.radius_m > 0.0) {
            return Err(ShadowError::BadParameter {
                name: "sphere.radius_m",
                value: f64::from(sphere.radius_m),
                reason: "bounding sphere must be finite with a positive radius",
            });
        }
        let r = sphere.radius_m.max(MIN_SPHERE_RADIUS_M);
        // Vulkan NDC has y down; glam's projections put +y up, so flip y afterwards.
        let flip_y = Mat4::from_diagonal(Vec4::new(1.0, -1.0, 1.0, 1.0));
        match *light {
            Light::Directional { toward_light } => {
                let axis = toward_light.normalize();
                // The eye sits one radius in front of the sphere: near = r, far = 3r, both positive.
                let eye = sphere.center + axis * (2.0 * r);
                let view = Mat4::look_at_rh(eye, sphere.center, up_for(-axis));
                let (near_m, far_m) = (r, 3.0 * r);
                let proj = flip_y * Mat4::orthographic_rh(-r, r, -r, r, near_m, far_m);
                Ok(Self {
                    view,
                    proj,
                    view_proj: proj * view,
                    projection: LightProjection::Orthographic,
                    near_m,
                    far_m,
                    half_extent: r,
                    sphere_clipped: false,
                })
            }
            Light::Point { position } => {
                let to_center = sphere.center - position;
                let distance = to_center.length();
                // A light at the sphere centre has no preferred axis: look down world -Y.
                let forward = if distance > 1e-6 * r {
                    to_center / distance
                } else {
                    Vec3::NEG_Y
                };
                let fits = distance > r && (r / distance) <= MAX_HALF_FOV_RAD.sin();
                let half_fov = if fits {
                    (r / distance).asin()
                } else {
                    MAX_HALF_FOV_RAD
                };
                let near_m = (distance - r).max(MIN_NEAR_FRACTION * r);
                let far_m = (distance + r).max(near_m * (1.0 + 1e-3));
                let view = Mat4::look_at_rh(position, position + forward, up_for(forward));
                let proj = flip_y * Mat4::perspective_rh(2.0 * half_fov, 1.0, near_m, far_m);
                Ok(Self {
                    view,
                    proj,
                    view_proj: proj * view,
                    projection: LightProjection::Perspective,
                    near_m,
                    far_m,
                    half_extent: half_fov.tan(),
                    sphere_clipped: !fits,
                })
            }
        }
    }

    /// Light depth of a world point, metres along the light axis.
    pub fn light_depth_m(&self, world: Vec3) -> f32 {
        -self.view.transform_point3(world).z
    }

    /// Linear normalised light depth of a world point (0 front of sphere, 1 back).
    pub fn depth01(&self, world: Vec3) -> f32 {
        (self.light_depth_m(world) - self.near_m) / (self.far_m - self.near_m)
    }

    /// Side of one map texel, metres, in the plane of constant light depth `light_depth_m`, for a
    /// map of `map_size` texels: `a + b * light_depth_m` with `(a, b)` from
    /// [`LightFrame::texel_size_coefficients`].
    pub fn texel_size_m(&self, light_depth_m: f32, map_size: usize) -> f32 {
        let (a, b) = self.texel_size_coefficients(map_size);
        a + b * light_depth_m
    }

    /// `(a, b)` such that a texel's side is `a + b * D` metres at light depth `D`: `(2 r / R, 0)`
    /// orthographic, `(0, 2 tan(half_fov) / R)` perspective.
    pub fn texel_size_coefficients(&self, map_size: usize) -> (f32, f32) {
        let per_texel = 2.0 * self.half_extent / map_size.max(1) as f32;
        match self.projection {
            LightProjection::Orthographic => (per_texel, 0.0),
            LightProjection::Perspective => (0.0, per_texel),
        }
    }

    /// `count` slicing planes uniform in `depth01` through the sphere.
    pub fn slice_planes(&self, count: usize) -> Result<SlicePlanes, ShadowError> {
        SlicePlanes::uniform(count)
    }
}

/// Slicing planes in normalised light depth.
#[derive(Debug, Clone, PartialEq)]
pub struct SlicePlanes {
    /// `depth01` of plane `k`, `(k + 1) / N`, increasing away from the light.
    pub depths01: Vec<f32>,
    /// Distance between neighbouring planes, `1 / N`.
    pub spacing01: f32,
}

impl SlicePlanes {
    /// `count` planes at `(k + 1) / count`, `k = 0..count-1`.
    pub fn uniform(count: usize) -> Result<Self, ShadowError> {
        if count == 0 || count > MAX_SLICES {
            return Err(ShadowError::BadSliceCount {
                count,
                max: MAX_SLICES,
            });
        }
        let spacing01 = 1.0 / count as f32;
        let depths01 = (0..count).map(|k| (k + 1) as f32 * spacing01).collect();
        Ok(Self { depths01, spacing01 })
    }

    /// Number of planes.
    pub fn count(&self) -> usize {
        self.depths01.len()
    }
}

/// An up vector that is not parallel to `forward`.
fn up_for(forward: Vec3) -> Vec3 {
    if forward.y.abs() < 0.99 {
        Vec3::Y
    } else {
        Vec3::Z
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ndc(frame: &LightFrame, p: Vec3) -> Vec3 {
        frame.view_proj.project_point3(p)
    }

    #[test]
    fn sphere_contains_every_point_and_has_a_floor() {
        let pts = [
            Vec3::new(0.1, 0.2, -0.3),
            Vec3::new(-0.2, 0.0, 0.1),
            Vec3::new(0.05, -0.1, 0.0),
        ];
        let s = BoundingSphere::from_points(&pts, 0.0);
        assert!(pts.iter().all(|p| s.contains(*p)));
        let single = BoundingSphere::from_points(&[Vec3::ONE], 0.0);
        assert_eq!(single.center, Vec3::ONE);
        assert_eq!(single.radius_m, MIN_SPHERE_RADIUS_M);
        let empty = BoundingSphere::from_points(&[], 1e-4);
        assert_eq!(empty.center, Vec3::ZERO);
        assert_eq!(empty.radius_m, MIN_SPHERE_RADIUS_M);
    }

    #[test]
    fn directional_frame_maps_sphere_to_unit_square_and_depth() {
        let sphere = BoundingSphere {
            center: Vec3::new(0.0, 1.6, 0.0),
            radius_m: 0.2,
        };
        let toward = Vec3::new(0.3, 1.0, 0.5).normalize();
        let frame = LightFrame::new(&Light::Directional { toward_light: toward }, &sphere).unwrap();
        let c = ndc(&frame, sphere.center);
        assert!(c.x.abs() < 1e-5 && c.y.abs() < 1e-5 && (c.z - 0.5).abs() < 1e-5);
        // Nearest point of the sphere to the light: depth 0; farthest: depth 1.
        let front = sphere.center + toward * 0.2;
        assert!(frame.depth01(front).abs() < 1e-5);
        assert!((frame.depth01(sphere.center - toward * 0.2) - 1.0).abs() < 1e-5);
        // Orthographic: NDC z is the linear depth.
        assert!((ndc(&frame, front).z - frame.depth01(front)).abs() < 1e-5);
        // y down: a point above the centre (light-view +Y is close to world +Y here, light mostly
        // from above so take the view's own up) lands at negative NDC y.
        let up_world = frame.view.inverse().transform_vector3(Vec3::Y);
        assert!(ndc(&frame, sphere.center + up_world * 0.1).y < -0.4);
        assert_eq!(frame.texel_size_m(0.0, 256), 0.4 / 256.0);
    }

    #[test]
    fn perspective_frame_contains_the_sphere() {
        let sphere = BoundingSphere {
            center: Vec3::ZERO,
            radius_m: 0.2,
        };
        let light = Light::Point {
            position: Vec3::new(0.0, 1.0, 0.5),
        };
        let frame = LightFrame::new(&light, &sphere).unwrap();
        assert!(!frame.sphere_clipped);
        let c = ndc(&frame, sphere.center);
        assert!(c.x.abs() < 1e-5 && c.y.abs() < 1e-5);
        // Points on the sphere: inside the map and within depth01 0..1.
        for i in 0..200 {
            let a = i as f32 * 0.7;
            let b = i as f32 * 1.3;
            let dir = Vec3::new(a.cos() * b.sin(), a.sin() * b.sin(), b.cos());
            let p = sphere.center + dir * 0.2;
            let n = ndc(&frame, p);
            assert!(n.x.abs() <= 1.0 + 1e-4 && n.y.abs() <= 1.0 + 1e-4, "{n}");
            let d = frame.depth01(p);
            assert!((-1e-4..=1.0 + 1e-4).contains(&d), "{d}");
        }
    }

    #[test]
    fn point_light_inside_the_sphere_stays_finite() {
        let sphere = BoundingSphere {
            center: Vec3::ZERO,
            radius_m: 0.2,
        };
        for position in [Vec3::ZERO, Vec3::new(0.05, 0.0, 0.0)] {
            let frame = LightFrame::new(&Light::Point { position }, &sphere).unwrap();
            assert!(frame.sphere_clipped);
            assert!(frame.view_proj.is_finite());
            assert!(frame.near_m > 0.0 && frame.far_m > frame.near_m);
            assert!((frame.half_extent - MAX_HALF_FOV_RAD.tan()).abs() < 1e-6);
        }
    }

    #[test]
    fn planes_are_uniform_and_counts_checked() {
        for n in [4, 8, 16, 32, 64] {
            let p = SlicePlanes::uniform(n).unwrap();
            assert_eq!(p.count(), n);
            assert_eq!(*p.depths01.last().unwrap(), 1.0);
            assert!((p.depths01[0] - 1.0 / n as f32).abs() < 1e-7);
        }
        assert!(SlicePlanes::uniform(0).is_err());
        assert!(SlicePlanes::uniform(MAX_SLICES + 1).is_err());
        assert!(LightFrame::new(
            &Light::Directional {
                toward_light: Vec3::ZERO
            },
            &BoundingSphere {
                center: Vec3::ZERO,
                radius_m: 1.0
            }
        )
        .is_err());
    }
}
