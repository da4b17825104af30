//! The frame: sim -> tessellate -> interpolate -> guide bounds -> marschner luts -> opacity
//! maps -> main (head, hair), recorded through the frame graph so barriers follow the declared
//! accesses and every pass gets a label and a timestamp scope.
//!
//! A frame runs only what the scene needs; every pass is logged as ran (and why) or skipped
//! (and why), see `nalu profile --print-graph`:
//! - **sim** sleeps once the hair is at rest ([`REST_SPEED_MPS`] for [`REST_FRAMES`] frames,
//!   measured on the CPU from the guide read-back, see `renderer/rest.rs`), and wakes when the
//!   head moves, while wind blows, when the simulation settings change or it is switched on;
//! - **tessellate** and **guide bounds** (the read-back) run only when the guides moved;
//! - **interpolate** runs only for hairs that need writing: the view-frustum culling of
//!   `renderer/cull.rs` keeps hairs whose root triangle's bounds (or their shadow) can be seen;
//!   kept hairs are interpolated when the guides moved or they come into view, culled hairs are
//!   collapsed once, the rest are left alone; with no hair to write it is skipped;
//! - **marschner luts** run only when a material parameter changed;
//! - **opacity maps** are rebuilt only when the hair's vertices, the light frame (direction,
//!   bounds, slices, strand width) or the head pose changed; kappa and the z-bias only enter the
//!   look-up and need no rebuild;
//! - **main** redraws the image only when something it reads changed: its uniforms (camera,
//!   light, exposure, material, the shadow look-up's kappa and z-bias), its shader variant, or
//!   what an upstream pass rewrote this frame (hair vertices, tables, opacity maps); otherwise
//!   the colour target keeps last frame's image, which is the same picture. A lobe whose
//!   strength is 0 is compiled out of its shader.
//!
//! [`Renderer::set_force_all`] runs every pass every frame without culling, the reference the
//! skipping is tested against.

mod character;
mod cull;
mod debug;
#[cfg(test)]
mod device_limit_tests;
#[cfg(test)]
mod error_tests;
mod frame;
mod frame_types;
#[cfg(test)]
mod isolate_tests;
#[cfg(test)]
mod kbuffer_tests;
mod lod;
mod params;
mod passes;
mod path;
mod plan;
#[cfg(any(test, feature = "bench"))]
mod raster_model;
mod record;
#[cfg(test)]
mod resolve_tests;
mod rest;
mod scene_sync;
mod settle;
mod targets;
#[cfg(test)]
mod tests;

pub use params::{hair_ambient_colour, material_params, pose_matrix, sim_colliders, sim_params_of};
use params::{lut_variant_of, motion_of, new_opacity_maps, points_of, wind_blows};
use plan::{Plan, PlanInputs};

pub use debug::DebugOptions;
pub use frame::{scene_camera, scene_lighting};
pub use frame_types::{FrameTargets, IsolatedPass, PassReport, RecordedFrame};
pub use path::{resolved_path, resolved_raster, DrawPath, PathLimits};
pub use rest::{REST_FRAMES, REST_SPEED_MPS};

use crate::error::{Classify as _, EngineResult};
use crate::scene::{
    GroomSettings, HeadSettings, LutAxes, MaterialSettings, MotionPreset, PlaneMethod, RasterKey, Scene,
    ShadowSettings,
};
use anyhow::Context as _;
use glam::{DQuat, DVec3, Mat4, Quat, Vec3};
use hair_geom::scene::SceneGeometry;
use hair_render::camera::Camera;
use hair_render::frame_uniforms::{FrameLighting, FrameUniforms};
use hair_render::marschner::gpu::MarschnerGpuParams;
use hair_render::marschner::gpu_pass::MarschnerLuts;
use hair_render::marschner::params::MarschnerParams;
use hair_render::marschner::LutVariant;
use hair_render::shadow::gpu::OpacityMaps;
use hair_render::shadow::light_space::BoundingSphere;
use hair_render::shadow::uniforms::OsmMethod;
use hair_sim::gpu::SimGpu;
use hair_sim::scenes::SceneId;
use hair_sim::{EllipsoidCollider, HeadPose, SimParams};
use std::sync::Arc;
use vk_core::access::AccessType;
use vk_core::graph::FrameGraph;
use vk_core::profiler::{GpuProfiler, PassTiming};
use vk_core::{vk, Context, Image};

/// Colour target format: linear shading written to an sRGB image (the PNG is sRGB).
pub const COLOR_FORMAT: vk::Format = vk::Format::R8G8B8A8_SRGB;
/// Depth format.
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;
/// The main pass's clear colour (linear).
pub const BACKGROUND: [f32; 4] = [0.055, 0.06, 0.07, 1.0];
/// Padding of the opacity maps' bounding sphere around last frame's guides (m): covers the
/// hair's motion over one frame.
const SPHERE_PAD_M: f32 = 0.03;
/// A read-back keeps the current opacity-map sphere while that still holds the hair with the
/// full pad, to within this (m): hair at rest creeps by far less, so the light frame (and the
/// maps built in it) stays put instead of being rebuilt for a micron of drift.
const SPHERE_KEEP_TOL_M: f32 = 0.001;

/// Pass name: the guide simulation.
pub const PASS_SIM: &str = "sim";
/// Pass name: guide tessellation.
pub const PASS_TESSELLATE: &str = hair_geom::gpu::TESSELLATE_SCOPE;
/// Pass name: render-hair interpolation.
pub const PASS_INTERPOLATE: &str = hair_geom::gpu::INTERPOLATE_SCOPE;
/// Pass name: the copy of the guide positions read back for bounds and rest detection.
pub const PASS_GUIDE_BOUNDS: &str = "guide bounds";
/// Pass name: the (empty) pass that makes the read-back visible to the host.
pub const PASS_HOST_READ: &str = "host read bounds";
/// Pass name: the Marschner lookup tables.
pub const PASS_LUTS: &str = "marschner luts";
/// Simulated seconds per settle step (the simulation subdivides it into its substeps).
pub const SETTLE_STEP_S: f64 = 0.1;

/// How [`Renderer::settle_until_rest`] ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SettleOutcome {
    /// Seconds simulated by it.
    pub simulated_s: f64,
    /// Max vertex speed over its last step, m/s.
    pub max_speed_mps: f64,
    /// Whether the hair came to rest before the bound.
    pub at_rest: bool,
}

/// Pass name: the opacity shadow maps.
pub const PASS_OSM: &str = "opacity maps";
/// Pass name: the deep opacity maps' first-depth pre-pass (skipped for uniform planes).
pub const PASS_OSM_FIRST_DEPTH: &str = "opacity first depth";
/// Pass name: the density volume's compute build (`shadows.method = "volume"` or
/// `"deep-volume"`; skipped otherwise).
pub const PASS_OSM_VOLUME: &str = "opacity volume";
/// Pass name: the character's depth from the key light (its own shadow).
pub const PASS_SURFACE_SHADOW: &str = "surface shadow";
/// Pass name: head and hair into the colour target.
pub const PASS_MAIN: &str = "main";
/// Pass name: the resolve path's shading once per render vertex.
pub const PASS_SHADE: &str = "hair shade";
/// Pass name: the resolve path's fragment lists emptied.
pub const PASS_LIST_CLEAR: &str = "fragment lists clear";
/// Pass name: the resolve path's per-pixel composite of the lists.
pub const PASS_RESOLVE: &str = "hair resolve";
/// Pass name: the k-buffer path's slots emptied.
pub const PASS_KBUFFER_CLEAR: &str = "k-buffer clear";
/// Pass name: the k-buffer path's K nearest and tail, drawn over the head's depth.
pub const PASS_KBUFFER: &str = "hair k-buffer";
/// Pass name: the k-buffer path's per-pixel composite.
pub const PASS_KBUFFER_RESOLVE: &str = "k-buffer resolve";
/// Every pass's name of any render path, each once, in frame order.
pub fn all_passes() -> Vec<&'static str> {
    passes::union_of_frames()
}

/// The passes of `path`'s frame, in order.
pub fn frame_passes(path: DrawPath) -> Vec<&'static str> {
    passes::frame(path).iter().map(|p| p.name()).collect()
}

/// How the hair moved over the last simulated frame (from the read-back).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HairMotion {
    /// Largest guide-vertex speed over the last measured frame, m/s (None before any).
    pub max_speed_mps: Option<f64>,
    /// Kinetic energy per unit mass of the guides over that frame, J/kg.
    pub kinetic_energy_per_kg: Option<f64>,
    /// The simulation sleeps (the hair has been still for [`REST_FRAMES`] frames).
    pub at_rest: bool,
}

/// The groom and head the renderer's geometry was built from.
struct Groom {
    /// The scene's groom and head keys (a change rebuilds everything).
    built_from: (GroomSettings, HeadSettings),
    geometry: SceneGeometry,
}

/// Everything one view of the scene needs on the GPU: the context, the scene, each feature's
/// state (simulation, geometry, tables, shadows, the main pass with its paths), the targets,
/// the frame graph, the profiler and the frame's clock.
pub struct Renderer {
    ctx: Arc<Context>,
    /// The scene as loaded and checked ([`Renderer::scene`]; changed only through
    /// [`Renderer::apply_scene`], which checks it against the device first).
    pub(crate) scene: Scene,
    groom: Groom,
    sim: passes::sim::SimState,
    geom: passes::interpolate::GeomState,
    tables: passes::luts::TableState,
    shadows: passes::opacity_maps::ShadowState,
    main: passes::main_pass::MainState,
    targets: targets::Targets,
    graph: FrameGraph,
    /// Taken out while a frame is recorded (see `record.rs`).
    profiler: Option<GpuProfiler>,
    frame: frame::FrameState,
}

impl Renderer {
    /// The path the main pass draws with: `render.path`, "auto" made concrete for this device
    /// and render size ([`resolved_path`]).
    pub fn render_path(&self) -> DrawPath {
        let info = self.ctx.info();
        let limits = PathLimits {
            int64_atomics: info.int64_atomics,
            max_storage_buffer_range: info.max_storage_buffer_range,
            size: (self.targets.width, self.targets.height),
        };
        resolved_path(&self.scene.render, &limits)
    }

    /// The scene being drawn (change it with [`Self::apply_scene`]).
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// Who rasterizes the k-buffer's lines ([`resolved_raster`]).
    pub fn raster(&self) -> RasterKey {
        resolved_raster(&self.scene.render)
    }

    /// Builds the scene's geometry and every GPU resource for a `width` x `height` view.
    pub fn new(ctx: &Arc<Context>, scene: Scene, width: u32, height: u32) -> EngineResult<Self> {
        (|| -> anyhow::Result<Self> {
            // The buffers the render size sets, then (once the groom is built, on the CPU) the
            // groom's: both before any GPU resource.
            let limits = crate::scene::DeviceLimits::of(ctx.info());
            scene.check_device_limits((width, height), None, &limits)?;
            // The groom source of the scene: generated, or a head OBJ with .tfx / .hair guides.
            let geometry = scene.build_geometry_within(Some(limits.max_storage_buffer_range))?;
            let counts = crate::scene::GroomCounts::of(&geometry);
            scene.check_device_limits((width, height), Some(&counts), &limits)?;
            let vertices = geometry.layout.hairs.len() as u64 * geometry.points_per_hair() as u64;
            let graph = FrameGraph::new();
            let sim = passes::sim::SimState::new(ctx, &scene, &geometry)?;
            let geom = passes::interpolate::GeomState::new(ctx, &geometry)?;
            let tables = passes::luts::TableState::new(ctx, &scene)?;
            let start = sim.rest.positions().context("the guides' start positions")?;
            let shadows = passes::opacity_maps::ShadowState::new(ctx, &scene, start)?;
            let surfaces = scene.surface_specs(&geometry.head)?;
            let main = passes::main_pass::MainState::new(ctx, &scene, &surfaces, vertices)?;
            let targets = targets::Targets::new(ctx, width, height)?;
            Ok(Self {
                ctx: Arc::clone(ctx),
                frame: frame::FrameState::new(motion_of(scene.motion.preset)),
                groom: Groom {
                    built_from: (scene.groom.clone(), scene.head.clone()),
                    geometry,
                },
                scene,
                sim,
                geom,
                tables,
                shadows,
                main,
                targets,
                graph,
                profiler: Some(GpuProfiler::new(ctx, 1, 32)?),
            })
        })()
        .classified()
    }

    /// The scene geometry (head, guides, layout).
    pub fn geometry(&self) -> &SceneGeometry {
        &self.groom.geometry
    }

    /// How the hair moved over the last simulated frame, and whether the simulation sleeps.
    pub fn hair_motion(&self) -> HairMotion {
        let last = self.sim.rest.last();
        HairMotion {
            max_speed_mps: last.map(|m| m.max_speed_mps),
            kinetic_energy_per_kg: last.map(|m| m.kinetic_energy_per_kg),
            at_rest: self.sim.rest.at_rest(),
        }
    }

    /// The last frame's strand level of detail (how many render hairs it drew, and their
    /// weights and scales).
    pub fn strand_lod(&self) -> hair_render::strand_lod::StrandLod {
        self.geom.lod
    }

    /// Vertices per render hair in the last frame (fewer than the smooth guides' samples where
    /// the curve level of detail sampled them more coarsely).
    pub fn curve_points(&self) -> u32 {
        self.geom.drawn_points()
    }

    /// Render hairs culled by the last frame's view-frustum test (0 when forced).
    pub fn culled_hairs(&self) -> usize {
        self.geom.culled
    }

    /// Whether nothing but the hair's own motion moves it: no head motion preset and no wind, so
    /// it can come to rest.
    pub fn is_still(&self) -> bool {
        self.frame.motion.is_none() && !wind_blows(self.sim.gpu.params())
    }

    fn camera(&self) -> Camera {
        scene_camera(&self.scene)
    }

    fn lighting(&self) -> FrameLighting {
        scene_lighting(&self.scene)
    }

    /// Reads the colour target (RGBA8 sRGB, row-major).
    pub fn read_pixels(&mut self) -> EngineResult<Vec<u8>> {
        (|| -> anyhow::Result<Vec<u8>> {
            let last = self.target_access(&self.targets.color);
            let pixels = self.targets.color.download_layer(0, last, 4)?;
            Ok(pixels)
        })()
        .classified()
    }

    /// The colour target and its access after a frame (the main pass's colour attachment
    /// write, or a debug view's copy), for a caller that copies it: put it back in that access
    /// afterwards.
    pub fn color_target(&self) -> (&Image, AccessType) {
        (&self.targets.color, self.target_access(&self.targets.color))
    }

    /// The resolve path's fragment lists as the last frame left them (`None` before that path
    /// drew).
    #[cfg_attr(not(any(test, feature = "bench")), allow(dead_code))]
    pub(crate) fn fragment_lists(
        &self,
    ) -> anyhow::Result<Option<hair_render::fragment_list::CpuFragmentLists>> {
        match &self.main.resolve.lists {
            // Any earlier access: read-back barriers start from all commands.
            Some(l) => Ok(Some(l.read_back(&self.ctx, AccessType::General)?)),
            None => Ok(None),
        }
    }

    /// The frame graph's log of the last frame.
    pub fn graph(&self) -> &FrameGraph {
        &self.graph
    }

    /// Leaves the resolve out of the next frames (`true`): the benchmark's reference reads the
    /// target under the hair.
    #[cfg(any(test, feature = "bench"))]
    pub(crate) fn set_skip_resolve(&mut self, skip: bool) {
        self.main.skip_resolve = skip;
    }

    /// Image size.
    pub fn size(&self) -> (u32, u32) {
        (self.targets.width, self.targets.height)
    }
}
