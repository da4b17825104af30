//! The numbers the opacity-shadow-map shaders and the CPU model share, and their std140 block.

use std::f32::consts::PI;

use bytemuck::{Pod, Zeroable};

use super::{BoundingSphere, Light, LightFrame, LightProjection, ShadowError, SlicePlanes};

/// Slices one GPU build pass writes: 4 RGBA32F colour targets x 4 channels.
pub const GPU_SLICES_PER_PASS: usize = 16;

/// Most slices the GPU maps hold: 4 layers of [`GPU_SLICES_PER_PASS`], one build pass per layer.
pub const MAX_GPU_SLICES: usize = 64;

/// Build passes (array layers of each of the 4 targets) for `slices` planes.
pub const fn gpu_layers(slices: usize) -> usize {
    slices.div_ceil(GPU_SLICES_PER_PASS)
}

/// The plane the build gives slot `k` of `slice_count` planes, in `depth01`: uniform planes
/// (`deep_spacing01 == 0`) at `(k + 1) * plane_spacing01`; deep planes at `(k + 1) *
/// deep_spacing01` behind the texel's first hair depth (the caller adds it). Slots past the slice
/// count, and deep's last plane (which takes everything behind it), get [`UNUSED_PLANE01`]: the
/// build adds every fragment to them. The one formula of the CPU model
/// (the CPU model's `osm_cpu::build_plane01`) and the GPU build's push constants
/// ([`OsmUniforms::build_layer_planes01`]).
pub fn build_plane_offset01(slice_count: usize, plane_spacing01: f32, deep_spacing01: f32, k: usize) -> f32 {
    let deep = deep_spacing01 > 0.0;
    if k >= slice_count || (deep && k + 1 == slice_count) {
        UNUSED_PLANE01
    } else if deep {
        (k + 1) as f32 * deep_spacing01
    } else {
        (k + 1) as f32 * plane_spacing01
    }
}

/// Where the slicing planes sit.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum OsmMethod {
    /// The seed's opacity shadow maps: N planes spread uniformly through the groom's bounding
    /// sphere, `depth01 = (k + 1) / N`, the same in every texel.
    #[default]
    Uniform,
    /// Deep opacity maps (Yuksel & Keyser 2008): per texel the planes start at the first hair
    /// depth `z0` (a depth pre-pass) and sit at `z0 + (k + 1) span01 / N`; the last one also
    /// takes everything behind it. Spends the same N planes where the hair is.
    Deep {
        /// Depth the layers cover behind `z0`, `depth01` units (a fraction of the bounding
        /// sphere's depth range), in (0, 1].
        span01: f32,
    },
    /// A light-space density volume built by compute ([`super::volume_cpu`],
    /// `osm_volume_splat.comp`): every render-hair segment splatted, linearly in depth, into `R x
    /// R x N` slabs spread uniformly through the bounding sphere like the seed's planes, then summed
    /// front to back into `N` cumulative layers; the look-up reads the two layers around the
    /// point (the planes at `(k + 1) / N`, as [`Self::Uniform`]'s). No lines are rasterised, so
    /// the cost follows the segments rather than their fragments, and the slab count (up to
    /// [`MAX_VOLUME_SLABS`]) costs memory, not passes.
    Volume,
    /// The density volume with deep opacity maps' placement: per texel the slabs start at the
    /// first hair depth `z0` (found by the same compute walk over the segments) and are `span01
    /// / N` deep, the last also taking everything behind it. The surface layer of a dense groom
    /// then sits in the first slabs instead of sharing one with the hair behind it.
    DeepVolume {
        /// Depth the slabs cover behind `z0`, `depth01` units, in (0, 1].
        span01: f32,
    },
}

impl OsmMethod {
    /// Whether the planes are a density volume's layers (built by compute).
    pub const fn is_volume(self) -> bool {
        matches!(self, Self::Volume | Self::DeepVolume { .. })
    }
}

/// Most slabs a density volume ([`OsmMethod::Volume`]) holds.
pub const MAX_VOLUME_SLABS: usize = super::light_space::MAX_SLICES;

/// Specialization-constant id of `OSM_LOOKUP` in osm_lookup.glsl (checked by reflection in the
/// pass tests).
pub const OSM_LOOKUP_CONSTANT_ID: u32 = 8;

/// Which of the three look-ups in osm_lookup.glsl a shader is specialised for: a pipeline
/// constant chosen from the block the maps were written with, never a branch on that block.
/// lavapipe (Mesa 22.3) recompiles a shader at every bind when large branches depend only on
/// uniform values and never frees the copies: a branch on `deep_spacing01` or `slice_count` grew
/// a viewer by ~4 MB a frame (issue 18).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum OsmLookupKind {
    /// Uniform planes in one build layer (<= 16 slices): the seed's 16 look-ups and 5 dot4s.
    #[default]
    Seed,
    /// Uniform planes over several build layers (> 16 slices).
    Layered,
    /// Deep planes, per-tap first depths.
    Deep,
    /// A density volume's cumulative layers ([`OsmMethod::Volume`]), one R32F layer per plane.
    Volume,
    /// A deep density volume's layers ([`OsmMethod::DeepVolume`]), per-tap first depths.
    DeepVolume,
}

impl OsmLookupKind {
    /// The look-up that reads maps built from `u`.
    pub fn of(u: &OsmUniforms) -> Self {
        if u.volume != 0 && u.deep_spacing01 > 0.0 {
            Self::DeepVolume
        } else if u.volume != 0 {
            Self::Volume
        } else if u.deep_spacing01 > 0.0 {
            Self::Deep
        } else if u.slice_count as usize <= GPU_SLICES_PER_PASS {
            Self::Seed
        } else {
            Self::Layered
        }
    }

    /// The value of `OSM_LOOKUP` (osm_lookup.glsl's `OSM_LOOKUP_SEED`, `_LAYERED`, `_DEEP`).
    pub const fn spec_value(self) -> u32 {
        match self {
            Self::Seed => 0,
            Self::Layered => 1,
            Self::Deep => 2,
            Self::Volume => 3,
            Self::DeepVolume => 4,
        }
    }

    /// The `(constant_id, value)` pair a pipeline that includes osm_lookup.glsl is made with.
    pub const fn spec_constant(self) -> (u32, u32) {
        (OSM_LOOKUP_CONSTANT_ID, self.spec_value())
    }
}

/// Largest opacity map side the code accepts, texels.
pub const MAX_MAP_SIZE: usize = 8192;

/// `depth01` given to plane slots beyond the slice count: far behind everything, so their hat
/// weight is always 0 (every fragment still adds to them; nothing reads them).
pub const UNUSED_PLANE01: f32 = 1.0e30;

/// Floor on a segment's screen-space slope, in texels of major-axis travel per texel of length:
/// a segment pointing at the light rasterises into ~`L * slope / texel` fragments, so the
/// per-fragment opacity is divided by the slope; the floor keeps it finite. Only segments within
/// ~7 degrees of the light axis (about 1 % of random directions) reach it, and they lose mass.
pub const MIN_TANGENT_TEXELS: f32 = 0.125;

/// How the rasteriser turns a 1-pixel-wide line into fragments, which sets how many fragments
/// (and so how much opacity) a segment deposits. vk-core enables no line-rasterization
/// extension, so Vulkan's default rule applies: [`LineRule::Rectangular`] where the device
/// reports `strictLines` (lavapipe), parallelograms ([`LineRule::MajorAxis`]) otherwise.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum LineRule {
    /// One fragment per major-axis pixel centre the segment crosses (Bresenham-style lines and
    /// non-strict parallelograms): `L max(|cos|, |sin|)` fragments for `L` pixels of length.
    #[default]
    MajorAxis,
    /// Every pixel centre inside the 1-pixel-wide rectangle around the segment (no end caps):
    /// on average `L` fragments for `L` pixels of length, 1 or 2 per major-axis column.
    Rectangular,
}

impl LineRule {
    /// `OsmUniforms::line_rule`: `OSM_LINE_MAJOR_AXIS` (0) or `OSM_LINE_RECTANGULAR` (1) of
    /// `osm_common.glsl`.
    pub const fn gpu_code(self) -> u32 {
        match self {
            Self::MajorAxis => 0,
            Self::Rectangular => 1,
        }
    }

    /// The rule of a device: rectangular when it reports `strictLines`.
    pub const fn from_strict_lines(strict_lines: bool) -> Self {
        if strict_lines {
            Self::Rectangular
        } else {
            Self::MajorAxis
        }
    }
}

/// Extinction per metre of map chord of opaque strands `strand_width_m` wide, the shadow that
/// dual scattering's direct term assumes (light through a strand is its forward-scattered
/// term): each fragment adds the chord-area `pi r^2` per metre of strand while the strand
/// blocks its width `2 r`, so randomly placed strands let `exp(-2 / (pi r) * opacity)` through.
pub fn opaque_fibre_kappa_per_m(strand_width_m: f32) -> f32 {
    4.0 / (PI * strand_width_m)
}

/// What the caller chooses for one set of opacity maps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OsmSettings {
    /// Slicing planes (4, 8, 16 on the GPU; up to [`super::light_space::MAX_SLICES`] on the CPU).
    pub slices: usize,
    /// Map side, texels (R x R).
    pub map_size: usize,
    /// Extinction per metre of hair chord: `tau = exp(-kappa * optical depth)`.
    pub kappa_per_m: f32,
    /// Look-up depth shift towards the light, metres (the shadow-map z-bias), added to
    /// `z_bias_planes`'s.
    pub z_bias_m: f32,
    /// Look-up depth shift towards the light in plane spacings (uniform planes: the bounding
    /// sphere's depth / N; deep planes: the deep spacing). A point on a strand finds its own
    /// strand's fragment in the plane behind it; shifting by a share of a spacing lowers the
    /// weight of that self-shadow, and scales with the groom (a bias in metres does not).
    pub z_bias_planes: f32,
    /// Strand radius, metres: the cylinder whose cross-section `pi r^2` each fragment spreads.
    pub strand_radius_m: f32,
    /// Where the planes sit.
    pub method: OsmMethod,
}

/// Every number the build and look-up use, in f32 exactly as the shaders see them. The CPU model
/// ([`super::osm_cpu`]) reads these; [`OsmUniforms`] packs the same values for the GPU.
#[derive(Debug, Clone, PartialEq)]
pub struct OsmParams {
    /// Light frame fitted to the groom's bounding sphere.
    pub frame: LightFrame,
    /// Slicing planes.
    pub planes: SlicePlanes,
    /// Map side, texels.
    pub map_size: usize,
    /// Extinction per metre.
    pub kappa_per_m: f32,
    /// z-bias in `depth01` units (`z_bias_m / (far_m - near_m)` plus `z_bias_planes` plane
    /// spacings).
    pub z_bias01: f32,
    /// `pi r^2`, m^2: chord-area per metre of strand.
    pub fragment_mass_m2: f32,
    /// Texel side at light depth 0, metres (orthographic: the texel side).
    pub texel_m_at_zero_depth: f32,
    /// Texel side growth per metre of light depth (perspective).
    pub texel_m_per_m_depth: f32,
    /// How the build's lines rasterise ([`LineRule::MajorAxis`] unless set: the GPU side
    /// replaces it with the device's rule, see `shadow::gpu::OpacityMaps::line_rule`).
    pub line_rule: LineRule,
    /// Where the planes sit.
    pub method: OsmMethod,
}

impl OsmParams {
    /// Fits the maps to `sphere` for `light`.
    pub fn new(light: &Light, sphere: &BoundingSphere, settings: &OsmSettings) -> Result<Self, ShadowError> {
        if settings.map_size == 0 || settings.map_size > MAX_MAP_SIZE {
            return Err(ShadowError::BadMapSize {
                size: settings.map_size,
                max: MAX_MAP_SIZE,
            });
        }
        check("kappa_per_m", settings.kappa_per_m, settings.kappa_per_m >= 0.0)?;
        check("z_bias_m", settings.z_bias_m, true)?;
        check("z_bias_planes", settings.z_bias_planes, true)?;
        check(
            "strand_radius_m",
            settings.strand_radius_m,
            settings.strand_radius_m > 0.0,
        )?;
        if let OsmMethod::Deep { span01 } | OsmMethod::DeepVolume { span01 } = settings.method {
            check("deep span01", span01, span01 > 0.0 && span01 <= 1.0)?;
        }
        let frame = LightFrame::new(light, sphere)?;
        let planes = frame.slice_planes(settings.slices)?;
        let (a, b) = frame.texel_size_coefficients(settings.map_size);
        let spacing01 = match settings.method {
            OsmMethod::Uniform | OsmMethod::Volume => 1.0 / planes.count() as f32,
            OsmMethod::Deep { span01 } | OsmMethod::DeepVolume { span01 } => span01 / planes.count() as f32,
        };
        Ok(Self {
            frame,
            planes,
            map_size: settings.map_size,
            kappa_per_m: settings.kappa_per_m,
            z_bias01: settings.z_bias_m / (frame.far_m - frame.near_m) + settings.z_bias_planes * spacing01,
            fragment_mass_m2: PI * settings.strand_radius_m * settings.strand_radius_m,
            texel_m_at_zero_depth: a,
            texel_m_per_m_depth: b,
            line_rule: LineRule::default(),
            method: settings.method,
        })
    }

    /// Spacing of deep planes, `depth01` (`span01 / N`, as the CPU model computes it); 0 for
    /// uniform planes.
    pub fn deep_spacing01(&self) -> f32 {
        match self.method {
            OsmMethod::Uniform | OsmMethod::Volume => 0.0,
            OsmMethod::Deep { span01 } | OsmMethod::DeepVolume { span01 } => {
                span01 / self.planes.count() as f32
            }
        }
    }

    /// The same parameters for lines rasterised by `rule`.
    pub fn with_line_rule(mut self, rule: LineRule) -> Self {
        self.line_rule = rule;
        self
    }
}

fn check(name: &'static str, value: f32, sign_ok: bool) -> Result<(), ShadowError> {
    if value.is_finite() && sign_ok {
        Ok(())
    } else {
        Err(ShadowError::BadParameter {
            name,
            value: f64::from(value),
            reason: "must be finite (and non-negative / positive as documented)",
        })
    }
}

/// Uniform block `OsmUniforms` of `shaders/render/osm_common.glsl` (std140; every member is a
/// mat4, a vec4 array or a 4-byte scalar, so std140 and std430 agree). 272 bytes:
///
/// | offset | GLSL | field |
/// |---|---|---|
/// | 0 | `mat4 light_view_proj` | world -> Vulkan clip of the light |
/// | 64 | `mat4 light_view` | world -> light view (light depth `D = -z`) |
/// | 128 | `vec4 planes01[4]` | `depth01` of plane `k` at `planes01[k / 4][k % 4]`; unused = 1e30 |
/// | 192 | `float near_m` | light depth of `depth01 = 0` |
/// | 196 | `float inv_depth_range_per_m` | `1 / (far_m - near_m)` |
/// | 200 | `float z_bias01` | look-up shift towards the light, `depth01` units |
/// | 204 | `float kappa_per_m` | extinction |
/// | 208 | `float inv_plane_spacing01` | `N`, i.e. `1 / spacing` |
/// | 212 | `float last_plane01` | `depth01` of plane `N - 1` (1.0) |
/// | 216 | `float fragment_mass_m2` | `pi r^2` |
/// | 220 | `float min_tangent_texels` | [`MIN_TANGENT_TEXELS`] |
/// | 224 | `float texel_m_at_zero_depth` | texel side `a` in `a + b D` |
/// | 228 | `float texel_m_per_m_depth` | texel side `b` in `a + b D` |
/// | 232 | `uint slice_count` | `N` (<= 64; 16 per build layer) |
/// | 236 | `uint map_size` | `R` |
/// | 240 | `uint is_perspective` | 1 for a point light |
/// | 244 | `uint line_rule` | [`LineRule::gpu_code`] |
/// | 248 | `float plane_spacing01` | uniform plane spacing `1 / N` (plane `k` at `(k + 1)` times it) |
/// | 252 | `float deep_spacing01` | 0: uniform planes; > 0: deep planes at `z0 + (k + 1)` times it |
/// | 256 | `uint volume` | 1: the planes are a density volume's layers ([`OsmMethod::Volume`]) |
/// | 260 | `uint pad0..pad2` | zero |
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct OsmUniforms {
    /// World to light clip (column-major).
    pub light_view_proj: [[f32; 4]; 4],
    /// World to light view (column-major).
    pub light_view: [[f32; 4]; 4],
    /// Plane depths, 4 per vec4.
    pub planes01: [[f32; 4]; 4],
    /// Light depth of `depth01 = 0`, metres.
    pub near_m: f32,
    /// `1 / (far_m - near_m)`, per metre.
    pub inv_depth_range_per_m: f32,
    /// z-bias, `depth01` units.
    pub z_bias01: f32,
    /// Extinction per metre.
    pub kappa_per_m: f32,
    /// `1 / plane spacing` in `depth01`.
    pub inv_plane_spacing01: f32,
    /// `depth01` of the last plane.
    pub last_plane01: f32,
    /// `pi r^2`, m^2.
    pub fragment_mass_m2: f32,
    /// Floor on the screen slope, see [`MIN_TANGENT_TEXELS`].
    pub min_tangent_texels: f32,
    /// Texel side at light depth 0, metres.
    pub texel_m_at_zero_depth: f32,
    /// Texel side growth per metre of light depth.
    pub texel_m_per_m_depth: f32,
    /// Number of slicing planes in use.
    pub slice_count: u32,
    /// Map side, texels.
    pub map_size: u32,
    /// 1 for a perspective (point-light) frame, 0 otherwise.
    pub is_perspective: u32,
    /// [`LineRule::gpu_code`] of the device that builds the maps.
    pub line_rule: u32,
    /// Uniform plane spacing in `depth01` (`1 / N` as the CPU computes it).
    pub plane_spacing01: f32,
    /// Deep plane spacing in `depth01` ([`OsmParams::deep_spacing01`]); 0 for uniform planes.
    pub deep_spacing01: f32,
    /// 1 when the planes are a density volume's cumulative layers ([`OsmMethod::Volume`]).
    pub volume: u32,
    /// Padding to a 16-byte multiple (zero).
    pub pad: [u32; 3],
}

impl OsmUniforms {
    /// Packs `params`; refuses more slices than the GPU maps hold ([`MAX_GPU_SLICES`], or
    /// [`MAX_VOLUME_SLABS`] for a density volume). `planes01` holds the first build layer's
    /// planes (the seed's single pass).
    pub fn from_params(params: &OsmParams) -> Result<Self, ShadowError> {
        let n = params.planes.count();
        let volume = params.method.is_volume();
        let max = if volume { MAX_VOLUME_SLABS } else { MAX_GPU_SLICES };
        if n > max {
            return Err(ShadowError::BadSliceCount { count: n, max });
        }
        let mut planes01 = [[UNUSED_PLANE01; 4]; 4];
        for (k, &d) in params
            .planes
            .depths01
            .iter()
            .take(GPU_SLICES_PER_PASS)
            .enumerate()
        {
            planes01[k / 4][k % 4] = d;
        }
        let frame = &params.frame;
        Ok(Self {
            light_view_proj: frame.view_proj.to_cols_array_2d(),
            light_view: frame.view.to_cols_array_2d(),
            planes01,
            near_m: frame.near_m,
            inv_depth_range_per_m: 1.0 / (frame.far_m - frame.near_m),
            z_bias01: params.z_bias01,
            kappa_per_m: params.kappa_per_m,
            inv_plane_spacing01: 1.0 / params.planes.spacing01,
            last_plane01: *params.planes.depths01.last().unwrap_or(&1.0),
            fragment_mass_m2: params.fragment_mass_m2,
            min_tangent_texels: MIN_TANGENT_TEXELS,
            texel_m_at_zero_depth: params.texel_m_at_zero_depth,
            texel_m_per_m_depth: params.texel_m_per_m_depth,
            slice_count: n as u32,
            map_size: params.map_size as u32,
            is_perspective: u32::from(frame.projection == LightProjection::Perspective),
            line_rule: params.line_rule.gpu_code(),
            plane_spacing01: params.planes.spacing01,
            deep_spacing01: params.deep_spacing01(),
            volume: u32::from(volume),
            pad: [0; 3],
        })
    }
}

impl OsmUniforms {
    /// The 16 planes of build layer `layer` (target `t` channel `c` in `[t][c]`), as
    /// [`build_plane_offset01`] gives them: what one build scope pushes to `osm_build.frag`.
    pub fn build_layer_planes01(&self, layer: u32) -> [[f32; 4]; 4] {
        std::array::from_fn(|t| {
            std::array::from_fn(|c| {
                let k = GPU_SLICES_PER_PASS * layer as usize + 4 * t + c;
                build_plane_offset01(
                    self.slice_count as usize,
                    self.plane_spacing01,
                    self.deep_spacing01,
                    k,
                )
            })
        })
    }
}

/// The uniform block for `light` and the groom's bounding `sphere`.
pub fn osm_uniforms(
    light: &Light,
    sphere: &BoundingSphere,
    settings: &OsmSettings,
) -> Result<OsmUniforms, ShadowError> {
    OsmUniforms::from_params(&OsmParams::new(light, sphere, settings)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;
    use std::mem::{offset_of, size_of};

    #[test]
    fn std140_layout_matches_the_glsl_block() {
        assert_eq!(size_of::<OsmUniforms>(), 272);
        assert_eq!(offset_of!(OsmUniforms, light_view_proj), 0);
        assert_eq!(offset_of!(OsmUniforms, light_view), 64);
        assert_eq!(offset_of!(OsmUniforms, planes01), 128);
        assert_eq!(offset_of!(OsmUniforms, near_m), 192);
        assert_eq!(offset_of!(OsmUniforms, inv_depth_range_per_m), 196);
        assert_eq!(offset_of!(OsmUniforms, z_bias01), 200);
        assert_eq!(offset_of!(OsmUniforms, kappa_per_m), 204);
        assert_eq!(offset_of!(OsmUniforms, inv_plane_spacing01), 208);
        assert_eq!(offset_of!(OsmUniforms, last_plane01), 212);
        assert_eq!(offset_of!(OsmUniforms, fragment_mass_m2), 216);
        assert_eq!(offset_of!(OsmUniforms, min_tangent_texels), 220);
        assert_eq!(offset_of!(OsmUniforms, texel_m_at_zero_depth), 224);
        assert_eq!(offset_of!(OsmUniforms, texel_m_per_m_depth), 228);
        assert_eq!(offset_of!(OsmUniforms, slice_count), 232);
        assert_eq!(offset_of!(OsmUniforms, map_size), 236);
        assert_eq!(offset_of!(OsmUniforms, is_perspective), 240);
        assert_eq!(offset_of!(OsmUniforms, line_rule), 244);
        assert_eq!(offset_of!(OsmUniforms, plane_spacing01), 248);
        assert_eq!(offset_of!(OsmUniforms, deep_spacing01), 252);
        assert_eq!(offset_of!(OsmUniforms, volume), 256);
        assert_eq!(offset_of!(OsmUniforms, pad), 260);
    }

    #[test]
    fn builder_packs_planes_and_refuses_too_many() {
        let sphere = BoundingSphere {
            center: Vec3::ZERO,
            radius_m: 0.2,
        };
        let light = Light::Directional {
            toward_light: Vec3::Y,
        };
        let mut s = OsmSettings {
            slices: 8,
            map_size: 512,
            kappa_per_m: 100.0,
            z_bias_m: 0.004,
            z_bias_planes: 0.0,
            strand_radius_m: 5e-5,
            method: OsmMethod::Uniform,
        };
        let u = osm_uniforms(&light, &sphere, &s).unwrap();
        assert_eq!(u.planes01[0], [0.125, 0.25, 0.375, 0.5]);
        assert_eq!(u.planes01[1], [0.625, 0.75, 0.875, 1.0]);
        assert_eq!(u.planes01[2], [UNUSED_PLANE01; 4]);
        assert_eq!(u.inv_plane_spacing01, 8.0);
        // Orthographic depth range is the diameter: 0.004 m of bias is 0.01 of it.
        assert!((u.z_bias01 - 0.01).abs() < 1e-6);
        assert!((u.texel_m_at_zero_depth - 0.4 / 512.0).abs() < 1e-9);
        assert_eq!((u.slice_count, u.map_size, u.is_perspective), (8, 512, 0));
        assert_eq!((u.plane_spacing01, u.deep_spacing01), (0.125, 0.0));
        // 32 planes: two build layers; planes01 holds the first layer's 16.
        s.slices = 32;
        let u = osm_uniforms(&light, &sphere, &s).unwrap();
        assert_eq!(u.planes01[3], [13.0 / 32.0, 14.0 / 32.0, 15.0 / 32.0, 0.5]);
        assert_eq!((u.slice_count, gpu_layers(32), gpu_layers(33)), (32, 2, 3));
        s.slices = 65;
        assert!(matches!(
            osm_uniforms(&light, &sphere, &s),
            Err(ShadowError::BadSliceCount { max: 64, .. })
        ));
        // Deep planes: span / N apart; a span outside (0, 1] is refused.
        s.slices = 16;
        s.method = OsmMethod::Deep { span01: 0.25 };
        let u = osm_uniforms(&light, &sphere, &s).unwrap();
        assert_eq!(u.deep_spacing01, 0.25 / 16.0);
        s.method = OsmMethod::Deep { span01: 0.0 };
        assert!(osm_uniforms(&light, &sphere, &s).is_err());
        s.method = OsmMethod::Uniform;
        s.slices = 16;
        s.kappa_per_m = f32::NAN;
        assert!(osm_uniforms(&light, &sphere, &s).is_err());
    }
}
