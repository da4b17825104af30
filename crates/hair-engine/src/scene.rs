//! Scene files (TOML): camera, light, material, shadows, groom, simulation and motion. Every
//! section and key is optional and defaults to the project's own scene; unknown keys are
//! errors, and a bad file reports its path, line and column.

use crate::error::{Classify as _, EngineError, EngineResult};
use anyhow::Context as _;
use serde::Deserialize;

mod device_limits;
#[cfg(test)]
mod message_tests;
mod surfaces;
#[cfg(test)]
mod tests;
mod validate;

use validate::shorten_lines;

pub use crate::scene_keys::{
    BendKey, GroomSourceKind, LutAxes, MotionPreset, PlaneMethod, RasterKey, RenderPath, Shading,
    SurfaceKindKey, SurfaceShadingKey, UpAxisKey,
};
pub use device_limits::{DeviceLimits, GroomCounts};
use std::path::{Path, PathBuf};
pub use surfaces::{HeadPartSettings, SurfaceSpec, PLAIN_EYE_ALBEDO, PLAIN_SKIN_ALBEDO};

/// A whole scene.
#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Scene {
    /// Where the camera is.
    pub camera: CameraSettings,
    /// The key light and ambient.
    pub light: LightSettings,
    /// Hair material (Marschner).
    pub material: MaterialSettings,
    /// Opacity shadow maps.
    pub shadows: ShadowSettings,
    /// The groom: generated, or guides from a file.
    pub groom: GroomSettings,
    /// The head mesh of a loaded groom, and the asset transform it shares with the guides.
    pub head: HeadSettings,
    /// Dynamics.
    pub sim: SimSettings,
    /// Head motion.
    pub motion: MotionSettings,
    /// How the main pass draws the hair.
    pub render: RenderSettings,
}

/// The main pass.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RenderSettings {
    /// "auto" (the default: the k-buffer where the device allows, else forward), "forward",
    /// "resolve", "kbuffer" or "vertex-unsorted".
    pub path: RenderPath,
    /// Fragments per pixel the resolve and the k-buffer composite in exact depth order (the
    /// rest approximated); at most 32 for the resolve, 16 for the k-buffer (and "auto").
    /// Default 4: `nalu bench main` puts the k-buffer's error at K = 4 within half a level of
    /// the exact sort's on the default scene at 640x480 and 1280x720.
    pub resolve_k: u32,
    /// Who rasterizes the hair for `path = "kbuffer"`: "hardware", "compute" or
    /// "compute-aa"; "auto" uses "compute" unless "compute-aa" is asked for.
    pub raster: RasterKey,
    /// Room in the fragment pool, per pixel on average (16 bytes each); fragments past it are
    /// dropped and counted.
    pub fragments_per_pixel: u32,
    /// Strand level of detail (`hair_render::strand_lod`): where render hairs are thinner than
    /// a pixel, draw a share of them with their coverage scaled up. Default on.
    pub lod: bool,
    /// The coverage of a pixel each hair the level of detail keeps aims at, in 0.05..=1 (lower
    /// keeps more hairs). Default 0.25 (`nalu bench lod`: the largest of 0.25, 0.35, 0.5 and 0.75
    /// whose FLIP against full detail stayed within 0.05 at every size on the default scene).
    pub lod_coverage: f32,
    /// The level of detail's fade band, a share of the hairs it keeps, in 0..=1 (hairs join
    /// and leave over it as the groom's size on screen changes). Default 0.25.
    pub lod_fade: f32,
    /// With `lod`: how far, in pixels, a render hair's curve may stray when the frame keeps
    /// fewer of its smooth samples (`hair_geom::curve_lod`: the straight runs first), in 0..=4;
    /// 0 keeps every sample. Default 0.25 (`nalu bench lod`: at 0.5 the tuning scene's FLIP
    /// against full detail passes 0.05 with the head a tenth of the screen high).
    pub lod_curve_px: f32,
}

impl RenderSettings {
    /// The level-of-detail switches as `hair_render::strand_lod` takes them.
    pub fn lod_settings(&self) -> hair_render::strand_lod::LodSettings {
        hair_render::strand_lod::LodSettings {
            enabled: self.lod,
            coverage: self.lod_coverage,
            fade: self.lod_fade,
            ..Default::default()
        }
    }
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            path: RenderPath::Auto,
            resolve_k: 4,
            raster: RasterKey::Hardware,
            fragments_per_pixel: 16,
            lod: true,
            lod_coverage: 0.25,
            lod_fade: 0.25,
            lod_curve_px: 0.25,
        }
    }
}

/// Orbit camera.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct CameraSettings {
    /// Point looked at (m).
    #[serde(deserialize_with = "exactly3")]
    pub target_m: [f32; 3],
    /// Distance from the target (m).
    pub distance_m: f32,
    /// Azimuth (deg, 0 = in front of the face, positive toward the head's left).
    pub yaw_deg: f32,
    /// Elevation (deg).
    pub pitch_deg: f32,
    /// Vertical field of view (deg).
    pub fov_y_deg: f32,
}

impl Default for CameraSettings {
    fn default() -> Self {
        Self {
            target_m: [0.0, -0.03, 0.0],
            distance_m: 0.95,
            yaw_deg: 115.0,
            pitch_deg: 8.0,
            fov_y_deg: 30.0,
        }
    }
}

/// Directional key light.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct LightSettings {
    /// Direction toward the light (normalised on use).
    #[serde(deserialize_with = "exactly3")]
    pub toward: [f32; 3],
    /// Irradiance (RGB).
    #[serde(deserialize_with = "exactly3")]
    pub radiance: [f32; 3],
    /// Ambient radiance (RGB).
    #[serde(deserialize_with = "exactly3")]
    pub ambient: [f32; 3],
    /// Exposure of the film curve.
    pub exposure: f32,
}

impl Default for LightSettings {
    fn default() -> Self {
        Self {
            toward: [0.45, 0.75, 0.5],
            radiance: [14.0, 14.0, 14.0],
            ambient: [0.2, 0.2, 0.2],
            exposure: 1.0,
        }
    }
}

/// Hair material.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct MaterialSettings {
    /// Index of refraction.
    pub eta: f64,
    /// Absorption coefficient per fibre radius (RGB).
    #[serde(deserialize_with = "exactly3")]
    pub absorption: [f64; 3],
    /// R lobe shift (deg; TT and TRT follow the paper's relations).
    pub shift_r_deg: f64,
    /// R lobe width (deg).
    pub width_r_deg: f64,
    /// Strengths of R, TT, TRT.
    #[serde(deserialize_with = "exactly3")]
    pub strength: [f64; 3],
    /// Lookup table size (texels per side).
    pub lut_size: u32,
    /// "sine" (the seed's axes) or "angle".
    pub lut_axes: LutAxes,
    /// "lut" or "analytic".
    pub shading: Shading,
    /// Rendered width of a render hair (m).
    pub strand_width_m: f32,
    /// Strength of the multiple-scattering stand-in (a diffuse lobe in the hair's colour, see
    /// `hair_render::frame_uniforms::multiple_scattering`); 0 = single scattering only.
    /// Ignored when `dual_scattering` is on.
    pub multiple_scattering: f32,
    /// Multiple scattering by dual scattering (Zinke et al. 2008,
    /// `hair_render::marschner::dual_scattering`) in place of the stand-in: forward scattering
    /// through the strands the opacity maps count toward the light, and local back-scattering.
    /// The default: against the path-traced reference (`nalu bench light`) it is far closer
    /// than the stand-in.
    pub dual_scattering: bool,
}

impl Default for MaterialSettings {
    fn default() -> Self {
        Self {
            eta: 1.55,
            // Golden blonde by the path-traced ground truth (`nalu trace`): multiple scattering
            // saturates the fibre's colour, so the 0.15, 0.30, 0.60 the stand-in was tuned with
            // traces auburn, and 0.06, 0.10, 0.20 ash blonde.
            absorption: [0.10, 0.16, 0.30],
            shift_r_deg: -7.5,
            width_r_deg: 7.5,
            strength: [1.0, 1.0, 1.0],
            lut_size: 128,
            lut_axes: LutAxes::Sine,
            shading: Shading::Lut,
            strand_width_m: DEFAULT_STRAND_WIDTH_M,
            multiple_scattering: 0.3,
            dual_scattering: true,
        }
    }
}

/// Rendered width of a render hair unless a scene says otherwise (m).
pub const DEFAULT_STRAND_WIDTH_M: f32 = 0.6e-3;

/// Opacity shadow maps.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct ShadowSettings {
    /// Shadows on.
    pub enabled: bool,
    /// Slicing planes: 4, 8, 16, 32 or 64 rasterised (one build pass per 16), 4..=256 slabs of
    /// a density volume.
    pub slices: u32,
    /// Where the planes sit: `"volume"` (the default: a density volume splatted by compute),
    /// `"deep-volume"` (the volume's slabs from the first hair depth in each texel), `"uniform"`
    /// (the seed's planes, spread through the hair's bounding sphere) or `"deep"` (deep opacity
    /// maps: from the first hair depth in each texel). The seed's shadows are
    /// `method = "uniform"`, `slices = 16`, `map_size = 512`.
    pub method: PlaneMethod,
    /// Depth the deep planes (or the deep volume's slabs) cover behind the first hair, as a
    /// fraction of the bounding sphere's depth range, in (0, 1].
    pub deep_span: f32,
    /// Map side (texels).
    pub map_size: u32,
    /// Extinction per metre of hair chord. The default, 2122, is that of opaque strands of the
    /// default 0.6 mm width (`hair_render::shadow::opaque_fibre_kappa_per_m`): the direct
    /// term's shadow that dual scattering assumes and the path tracer computes exactly.
    pub kappa_per_m: f32,
    /// Look-up z-bias toward the light (m), added to `z_bias_planes`'s.
    pub z_bias_m: f32,
    /// Look-up z-bias toward the light in plane spacings (scales with the groom's bounds); left
    /// out, the method's own ([`ShadowSettings::z_bias_planes`]).
    #[serde(rename = "z_bias_planes")]
    pub z_bias_planes_set: Option<f32>,
}

/// `shadows.z_bias_planes` of rasterised planes (uniform or deep) when the file leaves it out:
/// 3/8 of a spacing, the measured choice for the default (k-buffer) path with the seed's 16
/// planes: against the path-traced reference (`nalu bench light --quick`) it was the closest of
/// 1/4, 3/8 and 1/2 over the default, backlit, dark and Sintel scenes (dual scattering's
/// luminance ratio 0.93 / 0.98 / 1.01 / 1.07; 1/2 gave 1.00 / 1.06 / 1.16 / 1.16). The forward
/// pass's unsorted blend weighs the far strands more and was closest at 1/2.
pub const PLANES_Z_BIAS: f32 = 0.375;

/// `shadows.z_bias_planes` of a density volume when the file leaves it out: half a slab,
/// chosen on the default scene's key-light frame against the tracer's exact single scattering
/// (`nalu bench shadows`, 64 slabs of 256 texels): 1/4, 3/8, 1/2, 3/4 gave luminance ratios 0.83,
/// 0.94, 1.04, 1.23 (the seed's maps 1.04) and 8x8-block errors 1.17, 1.06, 0.97, 0.81 of the
/// seed's. 3/4 had the lowest block error and the lowest summed per-vertex RMS of tau over the
/// tuning grooms (where the vertices inside the groom weigh in), but brightens the lit surface
/// by a fifth over the seed; 1/2 keeps the frame's brightness where the seed's bias left it. On
/// Sintel (held out) 1/2 gave 0.87 of the seed's block error at a luminance ratio of 1.24
/// (seed 1.28).
pub const VOLUME_Z_BIAS: f32 = 0.5;

impl ShadowSettings {
    /// The look-up z-bias in plane spacings: the file's, or the method's default
    /// ([`PLANES_Z_BIAS`], [`VOLUME_Z_BIAS`]).
    pub fn z_bias_planes(&self) -> f32 {
        self.z_bias_planes_set.unwrap_or(match self.method {
            PlaneMethod::Volume | PlaneMethod::DeepVolume => VOLUME_Z_BIAS,
            PlaneMethod::Uniform | PlaneMethod::Deep => PLANES_Z_BIAS,
        })
    }
}

impl Default for ShadowSettings {
    fn default() -> Self {
        Self {
            enabled: true,
            slices: 64,
            method: PlaneMethod::Volume,
            deep_span: 0.5,
            map_size: 256,
            kappa_per_m: hair_render::shadow::opaque_fibre_kappa_per_m(DEFAULT_STRAND_WIDTH_M),
            z_bias_m: 0.0,
            z_bias_planes_set: None,
        }
    }
}

/// The groom.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct GroomSettings {
    /// Where the guides come from: "generated" (grown on the project's head), "tfx" (TressFX
    /// 4 file `tfx`) or "hair" (Cem Yuksel .hair file `hair`); loaded guides need `[head] obj`.
    pub source: GroomSourceKind,
    /// TressFX `.tfx` guide file (relative paths: from the scene file's folder).
    pub tfx: Option<PathBuf>,
    /// `.hair` guide file (relative paths: from the scene file's folder).
    pub hair: Option<PathBuf>,
    /// Tessellation samples per guide segment; 0 = about 30 samples per hair (5 for the
    /// generated 7-vertex guides, 1 for 32-vertex ones).
    pub points_per_segment: usize,
    /// Guide hairs (generated groom).
    pub guide_count: usize,
    /// Render hairs.
    pub hair_count: usize,
    /// Mean guide length (m).
    pub length_m: f64,
    /// Random seed.
    pub seed: u64,
    /// The loaded guides' own metres per asset unit (default: `head.scale`). Each of the
    /// groom's transform keys falls back to the head's: set them when the groom was not made in
    /// the head file's frame.
    pub scale: Option<f64>,
    /// The loaded guides' up axis (default: `head.up`).
    pub up: Option<UpAxisKey>,
    /// The loaded guides' turn about X, then Y, then Z (degrees; default: `head.rotation_deg`).
    #[serde(deserialize_with = "some_exactly3")]
    pub rotation_deg: Option<[f64; 3]>,
    /// The loaded guides' offset after scaling (m; default: `head.offset_m`).
    #[serde(deserialize_with = "some_exactly3")]
    pub offset_m: Option<[f64; 3]>,
}

impl GroomSettings {
    /// Whether any of the groom's own transform keys is given.
    pub fn has_own_transform(&self) -> bool {
        self.scale.is_some() || self.up.is_some() || self.rotation_deg.is_some() || self.offset_m.is_some()
    }
}

impl Default for GroomSettings {
    fn default() -> Self {
        Self {
            source: GroomSourceKind::Generated,
            tfx: None,
            hair: None,
            points_per_segment: 0,
            guide_count: 762,
            hair_count: 4095,
            length_m: 0.35,
            seed: 1,
            scale: None,
            up: None,
            rotation_deg: None,
            offset_m: None,
        }
    }
}

/// The head of a loaded groom: its mesh and how the asset's units and frame map to the head frame
/// (metres, Y up, face toward +Z): `p_m = scale * R(R_up(p)) + offset_m`, for the head and, unless
/// the `[groom]` section gives its own, the guides.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct HeadSettings {
    /// Head mesh: an OBJ, or a TressFX `.tfxmesh` by its extension (relative paths: from the
    /// scene file's folder).
    pub obj: Option<PathBuf>,
    /// Metres per asset unit.
    pub scale: f64,
    /// The asset's up axis: "y" or "z".
    pub up: UpAxisKey,
    /// Turns about X, then Y, then Z after the up-axis change (degrees).
    #[serde(deserialize_with = "exactly3")]
    pub rotation_deg: [f64; 3],
    /// Added after scaling (m): puts the skull centre at the origin, where head motion pivots.
    #[serde(deserialize_with = "exactly3")]
    pub offset_m: [f64; 3],
    /// The head mesh's colour map (JPEG or PNG, sRGB, by its `vt` coordinates).
    pub diffuse: Option<PathBuf>,
    /// Its specular mask (JPEG or PNG, the red channel, 0..1).
    pub specular: Option<PathBuf>,
    /// Linear RGB multiplying the colour map (default: 1 with a map, the project's skin colour
    /// without).
    #[serde(default, deserialize_with = "some_exactly3")]
    pub tint: Option<[f64; 3]>,
    /// Multiplies the specular mask (default 1: skin's own reflectance, F0 = 0.028).
    pub specular_strength: f64,
    /// "skin" (the default) or "lambert" (every surface as the path tracer shades it).
    pub shading: SurfaceShadingKey,
    /// More meshes drawn with the head in its transform (the eyeballs, ...).
    pub parts: Vec<HeadPartSettings>,
}

impl Default for HeadSettings {
    fn default() -> Self {
        Self {
            obj: None,
            scale: 1.0,
            up: UpAxisKey::Y,
            rotation_deg: [0.0; 3],
            offset_m: [0.0; 3],
            diffuse: None,
            specular: None,
            tint: None,
            specular_strength: 1.0,
            shading: SurfaceShadingKey::Skin,
            parts: Vec::new(),
        }
    }
}

/// Dynamics.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct SimSettings {
    /// Simulation on.
    pub enabled: bool,
    /// Constraint iterations.
    pub iterations: u32,
    /// Substeps per 1/60 s.
    pub substeps: u32,
    /// Velocity damping (1/s).
    pub damping_per_s: f64,
    /// Gravity (m/s^2).
    #[serde(deserialize_with = "exactly3")]
    pub gravity_mps2: [f64; 3],
    /// Seconds simulated before the first rendered frame so the hair rests on the head.
    pub settle_s: f64,
    /// Guides simulated for a loaded groom, chosen from its strands by farthest-point sampling
    /// on the roots (the render hairs are interpolated between them); 0: every strand up to
    /// 4,096, that many above (`hair_geom::guide_selection::AUTO_LOADED_GUIDES`).
    pub guide_count: usize,
    /// Global shape stiffness at the root (1/s^2): the pull of every vertex toward its
    /// head-carried rest position, linear from root to tip.
    pub shape_stiffness_root_per_s2: f64,
    /// Global shape stiffness at the tip (1/s^2).
    pub shape_stiffness_tip_per_s2: f64,
    /// The local bending term: "off", "xpbd" or "tressfx".
    pub bend: BendKey,
    /// Local bending stiffness at the root (1/s^2): a vertex whose parent is held sags `g / k`
    /// from its rest offset. Short upright styles want about 1e6 (a 7 cm mohawk keeps 99 % of
    /// its height), long hair that should swing far less.
    pub bend_stiffness_root_per_s2: f64,
    /// Local bending stiffness at the tip (1/s^2).
    pub bend_stiffness_tip_per_s2: f64,
    /// Damping ratio of the bending joints ("xpbd"; 1 is critical, below about 0.5 a shake
    /// resonates down stiff curls at 8 or more substeps).
    pub bend_damping_ratio: f64,
}

impl Default for SimSettings {
    fn default() -> Self {
        Self {
            enabled: true,
            iterations: 1,
            substeps: 4,
            damping_per_s: 2.0,
            gravity_mps2: [0.0, -9.81, 0.0],
            settle_s: 1.0,
            guide_count: 0,
            shape_stiffness_root_per_s2: hair_sim::SimParams::default().shape_stiffness_root_per_s2,
            shape_stiffness_tip_per_s2: hair_sim::SimParams::default().shape_stiffness_tip_per_s2,
            bend: BendKey::Off,
            bend_stiffness_root_per_s2: 0.0,
            bend_stiffness_tip_per_s2: 0.0,
            bend_damping_ratio: hair_sim::BEND_DAMPING_RATIO,
        }
    }
}

/// Head motion.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct MotionSettings {
    /// "none", "shake", "nod", "dash", "spin", "wind" or "drape".
    pub preset: MotionPreset,
    /// Frame time (s).
    pub dt_s: f64,
}

impl Default for MotionSettings {
    fn default() -> Self {
        Self {
            preset: MotionPreset::None,
            dt_s: 1.0 / 60.0,
        }
    }
}

impl Scene {
    /// Reads and checks a scene file ([`EngineError::Scene`] naming the file, and the line or
    /// key, on failure).
    pub fn load(path: &Path) -> EngineResult<Self> {
        let file = || format!("scene file {}", path.display());
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("reading {}", file()))
            .map_err(EngineError::scene)?;
        let mut scene =
            Self::parse(&text).map_err(|e| EngineError::scene(anyhow::Error::new(e).context(file())))?;
        scene.resolve_paths(path.parent().unwrap_or(Path::new("")));
        scene
            .check_surface_files()
            .map_err(|e| EngineError::scene(e.context(file())))?;
        Ok(scene)
    }

    /// The scene file at `path`, or the project's default scene without one.
    pub fn load_or_default(path: Option<&Path>) -> EngineResult<Self> {
        path.map_or_else(|| Ok(Self::default()), Self::load)
    }

    /// Parses and checks scene text.
    pub fn parse(text: &str) -> EngineResult<Self> {
        let scene: Scene = toml::from_str(text)
            .map_err(|e| EngineError::scene(anyhow::anyhow!("{}", shorten_lines(&e.to_string()))))?;
        scene.validate()?;
        Ok(scene)
    }
}

/// Ceilings on the scene's counts and durations, each with the reason it sits where it does.
pub mod limits {
    /// `material.eta`, as `MarschnerParams::validate` accepts it.
    pub const ETA: (f64, f64) = (1.01, 3.0);
    /// `material.absorption`, per fibre radius (the model's own ceiling).
    pub const ABSORPTION_MAX: f64 = 100.0;
    /// `|material.shift_r_deg|`: TRT's shift is 1.5 times it and the model takes shifts up to
    /// 30 deg.
    pub const SHIFT_R_MAX_DEG: f64 = 20.0;
    /// `material.width_r_deg`: TT's width is half of it (>= 0.5 deg) and TRT's twice it
    /// (<= 45 deg), the model's range.
    pub const WIDTH_R_DEG: (f64, f64) = (1.0, 22.5);
    /// `material.strength`, per lobe.
    pub const STRENGTH_MAX: f64 = 100.0;
    /// `shadows.map_size`: 4 RGBA32F targets of up to 4 layers at 4096^2 are 1 GiB already.
    pub const MAP_SIZE_MAX: u32 = 4096;
    /// `groom.guide_count` of the generated groom. Generation, the guides' triangulation and
    /// the interpolation set-up grow faster than linearly: 20,000 guides (26 times the seed's)
    /// built and rendered a first frame in 8.5 s on lavapipe (2 cores), while 100,000 took over
    /// 400 s without a word (issue 18).
    pub const GENERATED_GUIDES_MAX: usize = 20_000;
    /// `groom.hair_count`: the render vertices (~31 a hair, 32 bytes each) are held on the CPU
    /// as well as the GPU, so 2 million hairs are ~2 GiB of each; the device's own
    /// `maxStorageBufferRange` is checked as well once the groom is built
    /// ([`super::Scene::check_device_limits`]).
    pub const RENDER_HAIRS_MAX: usize = 2_000_000;
    /// `sim.settle_s`: one minute of simulated rest (600 GPU steps of 0.1 s), with progress.
    pub const SETTLE_S_MAX: f64 = 60.0;
    /// `motion.dt_s`: the frame time the simulation subdivides into `sim.substeps`; a second is
    /// already far past what its constraints hold together.
    pub const DT_S_MAX: f64 = 1.0;
    /// `sim.shape_stiffness_*` and `sim.bend_stiffness_*`, 1/s^2: both terms are implicit (any
    /// value is stable); past 1e9 a step's blend is 1 to f32 precision at every substep count.
    pub const STIFFNESS_PER_S2_MAX: f64 = 1e9;
    /// `render.fragments_per_pixel`: 64 at 1920x1080 is a 2 GiB pool already (the device's
    /// own buffer range and memory are checked once the render size is known:
    /// [`super::Scene::check_device_limits`]).
    pub const FRAGMENTS_PER_PIXEL_MAX: u32 = 64;
    /// `camera.target_m` and `head.offset_m`, per component (m): the hair is under a metre
    /// across, so a point a kilometre away frames nothing.
    pub const SCENE_EXTENT_M: f64 = 1e3;
    /// `head.scale` (metres per asset unit): from micrometre units to kilometre ones, so the
    /// f32 transform neither underflows nor overflows.
    pub const HEAD_SCALE: (f64, f64) = (1e-6, 1e3);
    /// Bytes of a scene file's error message kept per line: a parser error quotes the line it
    /// failed on, and a generated file's one line can be hundreds of kilobytes.
    pub const ERROR_LINE_BYTES: usize = 200;
}

/// Serde helper for the scene's fixed-size triples: a list of exactly three numbers, so a fourth
/// element is an error at its line instead of being dropped.
fn exactly3<'de, D, T>(d: D) -> Result<[T; 3], D::Error>
where
    D: serde::Deserializer<'de>,
    T: Deserialize<'de>,
{
    let v: Vec<T> = Vec::deserialize(d)?;
    let n = v.len();
    <[T; 3]>::try_from(v).map_err(|_| serde::de::Error::invalid_length(n, &"exactly 3 numbers"))
}

/// [`exactly3`] for a key that may be absent (`None`).
fn some_exactly3<'de, D, T>(d: D) -> Result<Option<[T; 3]>, D::Error>
where
    D: serde::Deserializer<'de>,
    T: Deserialize<'de>,
{
    exactly3(d).map(Some)
}

/// Groom sources: the keys `[groom] source / tfx / hair / points_per_segment` and `[head]`.
impl Scene {
    /// Makes the relative asset paths relative to `dir` (the scene file's folder).
    pub fn resolve_paths(&mut self, dir: &Path) {
        let h = &mut self.head;
        let parts = h
            .parts
            .iter_mut()
            .flat_map(|p| [Some(&mut p.obj), p.diffuse.as_mut(), p.specular.as_mut()]);
        for p in [
            self.groom.tfx.as_mut(),
            self.groom.hair.as_mut(),
            h.obj.as_mut(),
            h.diffuse.as_mut(),
            h.specular.as_mut(),
        ]
        .into_iter()
        .chain(parts)
        .flatten()
        {
            if p.is_relative() {
                *p = dir.join(&*p);
            }
        }
    }

    /// The groom source for [`hair_geom::groom_scene::build_scene_geometry`].
    pub fn groom_source(&self) -> anyhow::Result<hair_geom::groom_scene::GroomSource> {
        use hair_geom::groom_scene::{GroomSource, GuideSource};
        let (g, h) = (&self.groom, &self.head);
        let guides = match (g.source, &g.tfx, &g.hair) {
            (GroomSourceKind::Tfx, Some(p), _) => GuideSource::Tfx(p.clone()),
            (GroomSourceKind::Hair, _, Some(p)) => GuideSource::CemHair(p.clone()),
            _ => GuideSource::Generated,
        };
        let v3 = |a: [f64; 3]| glam::DVec3::from_array(a).as_vec3();
        let transform = hair_geom::groom_transform::GroomTransform {
            scale: h.scale as f32,
            up: h.up.into(),
            rotation_deg: v3(h.rotation_deg),
            offset_m: v3(h.offset_m),
        };
        let guide_transform = g
            .has_own_transform()
            .then(|| hair_geom::groom_transform::GroomTransform {
                scale: g.scale.map_or(transform.scale, |s| s as f32),
                up: g.up.map_or(transform.up, Into::into),
                rotation_deg: g.rotation_deg.map_or(transform.rotation_deg, v3),
                offset_m: g.offset_m.map_or(transform.offset_m, v3),
            });
        Ok(GroomSource {
            guides,
            head_obj: h.obj.clone(),
            transform,
            guide_transform,
        })
    }

    /// The geometry parameters of the groom keys.
    pub fn scene_params(&self) -> hair_geom::scene::SceneParams {
        let mut params = hair_geom::scene::SceneParams::default();
        params.groom.guide_count = self.groom.guide_count;
        params.groom.length_m = self.groom.length_m as f32;
        params.groom.seed = self.groom.seed;
        params.layout.hair_count = self.groom.hair_count;
        params.points_per_segment = self.groom.points_per_segment;
        params.loaded_guide_count = self.sim.guide_count;
        params
    }

    /// Builds the scene's head, guides, colliders and render-hair layout.
    pub fn build_geometry(&self) -> EngineResult<hair_geom::scene::SceneGeometry> {
        self.build_geometry_within(None)
    }

    /// [`Self::build_geometry`] for a device that binds at most `max_buffer_bytes` in one
    /// buffer: an automatic `groom.points_per_segment` (0) is lowered to fit it.
    pub fn build_geometry_within(
        &self,
        max_buffer_bytes: Option<u64>,
    ) -> EngineResult<hair_geom::scene::SceneGeometry> {
        let what = match self.groom.source {
            GroomSourceKind::Generated => "building the default groom".to_string(),
            s => format!("building the {s} groom"),
        };
        let mut params = self.scene_params();
        params.max_buffer_bytes = max_buffer_bytes;
        let source = self.groom_source().map_err(EngineError::scene)?;
        let mut geometry = hair_geom::groom_scene::build_scene_geometry(&source, &params)
            .context(what)
            .classified()?;
        if self.groom.source == GroomSourceKind::Generated {
            // The drawn shoulders hold the hair (their collider in the simulation): its rest
            // shape must lie outside them too, or the shape force pulls it into the body.
            hair_geom::head_parts::keep_guides_off_shoulders(&mut geometry.guides, &geometry.colliders);
        }
        Ok(geometry)
    }
}
