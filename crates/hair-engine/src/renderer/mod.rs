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

mod cull;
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
#[cfg(test)]
mod tests;

pub use params::{hair_ambient_colour, material_params, pose_matrix, sim_colliders, sim_params_of};
use params::{lut_variant_of, motion_of, new_opacity_maps, points_of, wind_blows};
use passes::main_pass::MainInputs;
use passes::opacity_maps::OsmBuild;
use plan::{Plan, PlanInputs};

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
use cull::HairWritten;
use glam::{DQuat, DVec3, Mat4, Quat, Vec3};
use hair_geom::gpu::{GeomBuffers, GeomPasses, INTERPOLATE_BINDINGS};
use hair_geom::scene::SceneGeometry;
use hair_render::camera::Camera;
use hair_render::frame_uniforms::{FrameLighting, FrameUniforms};
use hair_render::hair_pass::{HairPass, HairVariant, ShadingMode};
use hair_render::head_pass::{HeadPass, HeadVertex};
use hair_render::marschner::gpu::MarschnerGpuParams;
use hair_render::marschner::gpu_pass::{MarschnerLutPass, MarschnerLuts};
use hair_render::marschner::params::MarschnerParams;
use hair_render::marschner::LutVariant;
use hair_render::shadow::gpu::{BuildTarget, OpacityMaps, OsmBuildPass, BUILD_TARGETS, FIRST_DEPTH_TARGETS};
use hair_render::shadow::light_space::BoundingSphere;
use hair_render::shadow::uniforms::{OsmMethod, OsmUniforms};
use hair_sim::gpu::SimGpu;
use hair_sim::scenes::SceneId;
use hair_sim::{EllipsoidCollider, HeadPose, SimParams};
use std::sync::Arc;
use vk_core::access::AccessType;
use vk_core::graph::{FrameGraph, ResourceId};
use vk_core::pipeline::{BindingDesc, ComputePipeline, DescriptorKind};
use vk_core::profiler::{GpuProfiler, PassTiming};
use vk_core::{vk, Buffer, Context, Image, MemoryLocation};

/// Colour target format: linear shading written to an sRGB image (the PNG is sRGB).
pub const COLOR_FORMAT: vk::Format = vk::Format::R8G8B8A8_SRGB;
/// Depth format.
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;
/// The main pass's clear colour (linear).
pub(crate) const BACKGROUND: [f32; 4] = [0.055, 0.06, 0.07, 1.0];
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
/// Every pass's name, in frame order.
pub fn all_passes() -> Vec<&'static str> {
    passes::FRAME.iter().map(|p| p.name()).collect()
}

/// Binding of the per-hair visibility flags of `interpolate.comp` built with `HAIR_VISIBILITY`.
const VISIBILITY_BINDING: BindingDesc = BindingDesc {
    binding: 3,
    kind: DescriptorKind::StorageBuffer,
    name: "hair_visibility",
};

struct Ids {
    positions: ResourceId,
    /// The simulation's other state buffers: previous positions and the XPBD lambda scratch.
    sim_scratch: [ResourceId; 2],
    smooth: ResourceId,
    hair_params: ResourceId,
    vertices: ResourceId,
    hair_indices: ResourceId,
    head_vertices: ResourceId,
    bounds: ResourceId,
    color: ResourceId,
    depth: ResourceId,
    /// The caller's colour and depth targets of [`Renderer::record_frame`] (rebound each call).
    caller_color: ResourceId,
    caller_depth: ResourceId,
    /// M, N0, N1.
    luts: [ResourceId; 3],
    /// The dual-scattering table.
    dual_table: ResourceId,
    /// The opacity maps' build targets, in `OpacityMaps::build_targets` order.
    osm: [ResourceId; BUILD_TARGETS],
    /// The deep maps' first-depth targets, in `OpacityMaps::first_depth_targets` order.
    osm_first: [ResourceId; FIRST_DEPTH_TARGETS],
}

/// Names of the tables in the frame graph.
const LUT_NAMES: [&str; 3] = ["lut M", "lut N0", "lut N1"];
/// How a new opacity-map image was left: the sampled ones readable (OpacityMaps::new), the depth
/// buffer untouched.
fn osm_created(t: &BuildTarget) -> AccessType {
    if t.sampled {
        AccessType::FragmentShaderReadSampledImage
    } else {
        AccessType::Nothing
    }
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

/// Everything one view of the scene needs on the GPU.
pub struct Renderer {
    ctx: Arc<Context>,
    /// The scene as loaded and checked ([`Renderer::scene`]; changed only through
    /// [`Renderer::apply_scene`], which checks it against the device first).
    pub(crate) scene: Scene,
    /// The groom and head the geometry was built from (a change rebuilds everything).
    built_from: (GroomSettings, HeadSettings),
    geometry: SceneGeometry,
    sim: SimGpu,
    geom_passes: GeomPasses,
    geom: GeomBuffers,
    interpolate_culled: ComputePipeline,
    visibility: Buffer,
    lut_pass: MarschnerLutPass,
    dual_build: hair_render::marschner::dual_scattering_gpu::DualScatteringBuild,
    luts: MarschnerLuts,
    material: MarschnerParams,
    osm_pass: OsmBuildPass,
    osm: OpacityMaps,
    hair_pass: HairPass,
    head_pass: HeadPass,
    /// The resolve path's pipelines and buffers (`render.path`).
    resolve: passes::resolve::ResolveState,
    /// The k-buffer path's pipelines and storage.
    kbuffer: passes::kbuffer::KBufferState,
    /// Leave the resolve out (the benchmark's reference reads the target under the hair).
    #[cfg_attr(not(any(test, feature = "bench")), allow(dead_code))]
    pub(crate) skip_resolve: bool,
    head_vertices: Buffer,
    head_indices: Buffer,
    head_index_count: u32,
    hair_indices: Buffer,
    hair_index_count: u32,
    frame_ubo: Buffer,
    marschner_ubo: Buffer,
    bounds_readback: Buffer,
    color: Image,
    depth: Image,
    width: u32,
    height: u32,
    graph: FrameGraph,
    ids: Ids,
    /// Taken out while a frame is recorded (see `record.rs`).
    profiler: Option<GpuProfiler>,
    motion: Option<SceneId>,
    time_s: f64,
    pose: HeadPose,
    sphere: BoundingSphere,
    force_all: bool,
    rest: rest::RestDetector,
    /// Why the simulation must run next frame although the hair may be at rest.
    wake: Option<String>,
    sim_was_enabled: bool,
    /// The guide positions changed since the last tessellation.
    smooth_stale: bool,
    written: Vec<HairWritten>,
    flags: Vec<u32>,
    culled: usize,
    /// This frame interpolates with the visibility flags (false: every hair, the plain shader).
    culled_interpolation: bool,
    vertex_generation: u64,
    osm_built: Option<(OsmBuild, OsmUniforms)>,
    /// The opacity-map block as written for this frame's look-up.
    osm_lookup: OsmUniforms,
    /// Seconds simulated by the last frame that ran the simulation.
    simulated_s: f64,
    /// The head pose last handed to the simulation (its clock keeps a renormalised copy, so
    /// comparing with that would see motion in a held pose).
    sim_pose: HeadPose,
    /// Leave zero-strength lobes out of the hair shader (false: always the full shader, to
    /// check the masked variants against it).
    mask_lobes: bool,
    /// This frame's hair shader variant (planned by the main pass).
    hair_variant: HairVariant,
    /// Table builds and opacity-map builds so far (see [`MainInputs`]).
    lut_generation: u64,
    osm_generation: u64,
    /// What the image in the colour target was drawn from (None: not drawn yet).
    main_drawn: Option<MainInputs>,
    /// The frame [`Renderer::record_frame`] recorded and [`Renderer::finish_frame`] has not
    /// finished yet.
    pending: Option<Plan>,
    /// This frame draws into the caller's targets (the main pass always runs then: they are
    /// not known to hold the last image).
    into_caller_targets: bool,
}

impl Renderer {
    /// The path the main pass draws with: `render.path`, "auto" made concrete for this device
    /// and render size ([`resolved_path`]).
    pub fn render_path(&self) -> DrawPath {
        let info = self.ctx.info();
        let limits = PathLimits {
            int64_atomics: info.int64_atomics,
            max_storage_buffer_range: info.max_storage_buffer_range,
            size: (self.width, self.height),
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

            // Simulation state from the guides (head space == world at the identity pose).
            let strands = geometry.sim_strands().context("guide hairs for the simulation")?;
            let colliders = sim_colliders(&scene, &geometry)?;
            let motion = motion_of(scene.motion.preset);
            let sim = SimGpu::new(
                ctx,
                &strands,
                &sim_params_of(&scene),
                &colliders,
                HeadPose::IDENTITY,
            )
            .context("simulation")?;

            let geom_passes = GeomPasses::new(ctx).context("geometry passes")?;
            let geom = GeomBuffers::for_scene(ctx, &geometry).context("geometry buffers")?;
            let mut culled_bindings = INTERPOLATE_BINDINGS.to_vec();
            culled_bindings.push(VISIBILITY_BINDING);
            let interpolate_culled = ComputePipeline::new(
                ctx,
                "interpolate culled",
                hair_geom::shaders::INTERPOLATE_CULLED_COMP,
                &culled_bindings,
                std::mem::size_of::<hair_geom::gpu_layout::InterpolatePush>() as u32,
                &[],
            )?;
            let hair_count = geometry.layout.hairs.len();
            let visibility = Buffer::new(
                ctx,
                "hair visibility flags",
                (hair_count * 4) as u64,
                vk::BufferUsageFlags::STORAGE_BUFFER,
                MemoryLocation::CpuToGpu,
            )?;

            let material = material_params(&scene.material)?;
            let lut_pass = MarschnerLutPass::new(ctx).context("lookup-table pass")?;
            let dual_build = hair_render::marschner::dual_scattering_gpu::DualScatteringBuild::new(ctx)
                .context("dual-scattering table build")?;
            let m = &scene.material;
            let luts = MarschnerLuts::new(ctx, m.lut_size, m.lut_size, lut_variant_of(m))
                .context("lookup tables")?;

            let osm_pass = OsmBuildPass::new(ctx).context("opacity-map pass")?;
            let osm = new_opacity_maps(ctx, scene.shadows.map_size, scene.shadows.slices)?;

            let head_vertices_cpu: Vec<HeadVertex> = geometry
                .head
                .positions
                .iter()
                .zip(&geometry.head.normals)
                .map(|(p, n)| HeadVertex {
                    position: p.to_array(),
                    normal: n.to_array(),
                })
                .collect();
            let head_vertices = Buffer::from_slice(
                ctx,
                "head vertices",
                vk::BufferUsageFlags::VERTEX_BUFFER,
                &head_vertices_cpu,
            )?;
            let head_indices = Buffer::from_slice(
                ctx,
                "head indices",
                vk::BufferUsageFlags::INDEX_BUFFER,
                &geometry.head.indices,
            )?;
            let head_index_count = geometry.head.indices.len() as u32;
            let counts = geom.counts();
            let indices =
                hair_render::shadow::line_list_indices(hair_count as u32, geometry.points_per_hair() as u32);
            let hair_indices = Buffer::from_slice(
                ctx,
                "hair line indices",
                // Read as storage by the k-buffer's compute rasterizer.
                vk::BufferUsageFlags::INDEX_BUFFER | vk::BufferUsageFlags::STORAGE_BUFFER,
                &indices,
            )?;
            let hair_index_count = indices.len() as u32;
            debug_assert_eq!(
                counts.vertex_count(),
                hair_count as u32 * geometry.points_per_hair() as u32
            );

            let frame_ubo = Buffer::new(
                ctx,
                "frame uniforms",
                std::mem::size_of::<FrameUniforms>() as u64,
                vk::BufferUsageFlags::UNIFORM_BUFFER,
                MemoryLocation::CpuToGpu,
            )?;
            let marschner_ubo = Buffer::new(
                ctx,
                "marschner uniforms",
                std::mem::size_of::<hair_render::marschner::gpu::MarschnerGpuParams>() as u64,
                vk::BufferUsageFlags::UNIFORM_BUFFER,
                MemoryLocation::CpuToGpu,
            )?;
            let bounds_readback = Buffer::new(
                ctx,
                "guide bounds readback",
                sim.positions_buffer().size(),
                vk::BufferUsageFlags::TRANSFER_DST,
                MemoryLocation::GpuToCpu,
            )?;
            let color = Image::new_2d(
                ctx,
                "main colour",
                COLOR_FORMAT,
                width,
                height,
                1,
                vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC,
            )?;
            let depth = Image::new_2d(
                ctx,
                "main depth",
                DEPTH_FORMAT,
                width,
                height,
                1,
                // Sampled by the k-buffer's compute rasterizer (read back by its test).
                vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT
                    | vk::ImageUsageFlags::SAMPLED
                    | vk::ImageUsageFlags::TRANSFER_SRC,
            )?;

            let mut graph = FrameGraph::new();
            let ids = Ids {
                positions: graph.buffer(
                    "guide positions",
                    sim.positions_buffer().raw(),
                    AccessType::General,
                ),
                sim_scratch: {
                    let [_, prev, lambda] = sim.state_buffers();
                    [
                        graph.buffer("previous guide positions", prev.raw(), AccessType::General),
                        graph.buffer("xpbd lambda", lambda.raw(), AccessType::General),
                    ]
                },
                smooth: graph.buffer("smooth guides", geom.smooth().raw(), AccessType::General),
                hair_params: graph.buffer("hair params", geom.hair_params().raw(), AccessType::General),
                vertices: graph.buffer("render vertices", geom.vertices().raw(), AccessType::General),
                hair_indices: graph.buffer("hair indices", hair_indices.raw(), AccessType::General),
                head_vertices: graph.buffer("head vertices", head_vertices.raw(), AccessType::General),
                bounds: graph.buffer(
                    "guide bounds readback",
                    bounds_readback.raw(),
                    AccessType::Nothing,
                ),
                color: graph.image(
                    "main colour",
                    color.raw(),
                    color.full_range(),
                    AccessType::Nothing,
                ),
                depth: graph.image("main depth", depth.raw(), depth.full_range(), AccessType::Nothing),
                caller_color: graph.image(
                    "caller colour",
                    color.raw(),
                    color.full_range(),
                    AccessType::Nothing,
                ),
                caller_depth: graph.image(
                    "caller depth",
                    depth.raw(),
                    depth.full_range(),
                    AccessType::Nothing,
                ),
                luts: {
                    let images = luts.images();
                    std::array::from_fn(|k| {
                        graph.image(
                            LUT_NAMES[k],
                            images[k].raw(),
                            images[k].full_range(),
                            luts.current_access(),
                        )
                    })
                },
                dual_table: graph.image(
                    "dual scattering table",
                    luts.dual_image().raw(),
                    luts.dual_image().full_range(),
                    MarschnerLuts::DUAL_CREATED_ACCESS,
                ),
                osm: osm
                    .build_targets()
                    .map(|t| graph.image(t.name, t.image.raw(), t.image.full_range(), osm_created(&t))),
                osm_first: osm
                    .first_depth_targets()
                    .map(|t| graph.image(t.name, t.image.raw(), t.image.full_range(), osm_created(&t))),
            };
            let resolve =
                passes::resolve::ResolveState::new(ctx, &mut graph, vertices, COLOR_FORMAT, DEPTH_FORMAT)?;
            let kbuffer = passes::kbuffer::KBufferState::new(ctx, &mut graph, COLOR_FORMAT, DEPTH_FORMAT)?;
            let start = sim.download_positions().context("reading guide positions")?;
            let sphere = BoundingSphere::from_points(&points_of(&start), SPHERE_PAD_M);
            let mut rest = rest::RestDetector::default();
            rest.restart(start);
            let sim_enabled = scene.sim.enabled;
            // Replaced by the main pass's plan every frame.
            let hair_variant = HairVariant {
                shadows: scene.shadows.enabled,
                shading: ShadingMode::Lut,
                lut_variant: luts.variant(),
                lobes: hair_render::hair_pass::ALL_LOBES,
                dual: false,
            };
            Ok(Self {
                ctx: Arc::clone(ctx),
                built_from: (scene.groom.clone(), scene.head.clone()),
                scene,
                geometry,
                sim,
                geom_passes,
                geom,
                interpolate_culled,
                visibility,
                lut_pass,
                dual_build,
                luts,
                material,
                osm_pass,
                osm,
                hair_pass: HairPass::new(ctx, COLOR_FORMAT, DEPTH_FORMAT),
                head_pass: HeadPass::new(ctx, COLOR_FORMAT, DEPTH_FORMAT),
                resolve,
                kbuffer,
                skip_resolve: false,
                head_vertices,
                head_indices,
                head_index_count,
                hair_indices,
                hair_index_count,
                frame_ubo,
                marschner_ubo,
                bounds_readback,
                color,
                depth,
                width,
                height,
                graph,
                pending: None,
                into_caller_targets: false,
                ids,
                profiler: Some(GpuProfiler::new(ctx, 1, 32)?),
                motion,
                time_s: 0.0,
                pose: HeadPose::IDENTITY,
                sphere,
                force_all: false,
                rest,
                wake: None,
                sim_was_enabled: sim_enabled,
                smooth_stale: true,
                written: vec![HairWritten::Stale; hair_count],
                flags: Vec::with_capacity(hair_count),
                culled: 0,
                culled_interpolation: false,
                vertex_generation: 0,
                osm_built: None,
                osm_lookup: bytemuck::Zeroable::zeroed(),
                simulated_s: 0.0,
                sim_pose: HeadPose::IDENTITY,
                mask_lobes: true,
                hair_variant,
                lut_generation: 0,
                osm_generation: 0,
                main_drawn: None,
            })
        })()
        .classified()
    }

    /// The scene geometry (head, guides, layout).
    pub fn geometry(&self) -> &SceneGeometry {
        &self.geometry
    }

    /// Runs every pass every frame, without culling (`true`), or only what the scene needs
    /// (`false`, the default). The forced frame is the reference the skipping is checked against.
    pub fn set_force_all(&mut self, force: bool) {
        self.force_all = force;
    }

    /// How the hair moved over the last simulated frame, and whether the simulation sleeps.
    pub fn hair_motion(&self) -> HairMotion {
        let last = self.rest.last();
        HairMotion {
            max_speed_mps: last.map(|m| m.max_speed_mps),
            kinetic_energy_per_kg: last.map(|m| m.kinetic_energy_per_kg),
            at_rest: self.rest.at_rest(),
        }
    }

    /// Render hairs culled by the last frame's view-frustum test (0 when forced).
    pub fn culled_hairs(&self) -> usize {
        self.culled
    }

    /// Whether nothing but the hair's own motion moves it: no head motion preset and no wind, so
    /// it can come to rest.
    pub fn is_still(&self) -> bool {
        self.motion.is_none() && !wind_blows(self.sim.params())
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
            let pixels = self
                .color
                .download_layer(0, AccessType::ColorAttachmentReadWrite, 4)?;
            Ok(pixels)
        })()
        .classified()
    }

    /// The colour target and its access after a frame (the main pass's colour attachment
    /// write), for a caller that copies it: put it back in that access afterwards.
    pub fn color_target(&self) -> (&Image, AccessType) {
        (&self.color, AccessType::ColorAttachmentReadWrite)
    }

    /// The resolve path's fragment lists as the last frame left them (`None` before that path
    /// drew).
    #[cfg_attr(not(any(test, feature = "bench")), allow(dead_code))]
    pub(crate) fn fragment_lists(
        &self,
    ) -> anyhow::Result<Option<hair_render::fragment_list::CpuFragmentLists>> {
        match &self.resolve.lists {
            // Any earlier access: read-back barriers start from all commands.
            Some(l) => Ok(Some(l.read_back(&self.ctx, AccessType::General)?)),
            None => Ok(None),
        }
    }

    /// The frame graph's log of the last frame.
    pub fn graph(&self) -> &FrameGraph {
        &self.graph
    }

    /// Image size.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }
}
