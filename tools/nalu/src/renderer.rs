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
mod rest;
#[cfg(test)]
mod tests;

pub use rest::{REST_FRAMES, REST_SPEED_MPS};

use crate::scene::{GroomSettings, HeadSettings, MaterialSettings, Scene};
use anyhow::{bail, Context as _};
use cull::{Frustum, HairWritten};
use glam::{DQuat, DVec3, Mat4, Quat, Vec3};
use hair_geom::gpu::{GeomBuffers, GeomPasses, INTERPOLATE_BINDINGS};
use hair_geom::scene::SceneGeometry;
use hair_render::camera::Camera;
use hair_render::frame_uniforms::{FrameLighting, FrameUniforms};
use hair_render::hair_pass::{lobe_mask, HairDraw, HairPass, HairVariant, ShadingMode};
use hair_render::head_pass::{HeadDraw, HeadPass, HeadVertex};
use hair_render::marschner::gpu::MarschnerGpuParams;
use hair_render::marschner::gpu_pass::{MarschnerLutPass, MarschnerLuts};
use hair_render::marschner::params::MarschnerParams;
use hair_render::marschner::LutVariant;
use hair_render::shadow::gpu::{
    BuildTarget, OccluderDraw, OpacityMaps, OsmBuildPass, BUILD_TARGETS, FIRST_DEPTH_TARGETS,
};
use hair_render::shadow::light_space::{BoundingSphere, Light};
use hair_render::shadow::uniforms::{osm_uniforms, OsmMethod, OsmSettings, OsmUniforms};
use hair_sim::gpu::SimGpu;
use hair_sim::scenes::SceneId;
use hair_sim::{Collider, EllipsoidCollider, HeadPose, SimParams, StrandSet};
use std::sync::Arc;
use vk_core::access::AccessType;
use vk_core::graph::{access, overwrite, FrameGraph, ResourceId};
use vk_core::pipeline::{BindingDesc, Bound, ComputePipeline, DescriptorKind};
use vk_core::profiler::{GpuProfiler, PassTiming};
use vk_core::{vk, Buffer, Context, Image, MemoryLocation};

/// Colour target format: linear shading written to an sRGB image (the PNG is sRGB).
pub const COLOR_FORMAT: vk::Format = vk::Format::R8G8B8A8_SRGB;
/// Depth format.
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;
const BACKGROUND: [f32; 4] = [0.055, 0.06, 0.07, 1.0];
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
/// Every pass, in frame order.
pub const ALL_PASSES: [&str; 9] = [
    PASS_SIM,
    PASS_TESSELLATE,
    PASS_INTERPOLATE,
    PASS_GUIDE_BOUNDS,
    PASS_HOST_READ,
    PASS_LUTS,
    PASS_OSM_FIRST_DEPTH,
    PASS_OSM,
    PASS_MAIN,
];

/// Binding of the per-hair visibility flags of `interpolate.comp` built with `HAIR_VISIBILITY`.
const VISIBILITY_BINDING: BindingDesc = BindingDesc {
    binding: 3,
    kind: DescriptorKind::StorageBuffer,
    name: "hair_visibility",
};

struct Ids {
    positions: ResourceId,
    smooth: ResourceId,
    hair_params: ResourceId,
    vertices: ResourceId,
    hair_indices: ResourceId,
    head_vertices: ResourceId,
    bounds: ResourceId,
    color: ResourceId,
    depth: ResourceId,
    /// M, N0, N1.
    luts: [ResourceId; 3],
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

/// Whether a pass runs this frame, and why.
#[derive(Debug, Clone, PartialEq)]
enum Need {
    Run(String),
    Skip(String),
}

impl Need {
    fn runs(&self) -> bool {
        matches!(self, Need::Run(_))
    }
}

/// This frame's decisions (made on the CPU before recording).
struct Plan {
    sim: Need,
    tessellate: Need,
    interpolate: Need,
    /// Interpolate with the visibility flags (false: every hair, the plain shader).
    culled_interpolation: bool,
    bounds: Need,
    luts: Need,
    osm: Need,
    main: Need,
    variant: HairVariant,
}

/// Everything the main pass reads that can change between frames: the image is redrawn only
/// when this differs from the last drawn frame's.
#[derive(Debug, Clone, Copy, PartialEq)]
struct MainInputs {
    frame: FrameUniforms,
    material: MarschnerGpuParams,
    osm_lookup: OsmUniforms,
    variant: HairVariant,
    /// Bumped by every interpolation, table build and opacity-map build.
    vertex_generation: u64,
    lut_generation: u64,
    osm_generation: u64,
}

/// What the opacity maps were last built from. `uniforms` holds the block as written for the
/// build, with the look-up-only members (kappa, z-bias) zeroed.
#[derive(Debug, Clone, PartialEq)]
struct OsmBuild {
    uniforms: OsmUniforms,
    head_model: Mat4,
    vertex_generation: u64,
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
    /// The scene as loaded (change it with [`Renderer::apply_scene`]).
    pub scene: Scene,
    /// The groom and head the geometry was built from (a change rebuilds everything).
    built_from: (GroomSettings, HeadSettings),
    geometry: SceneGeometry,
    sim: SimGpu,
    geom_passes: GeomPasses,
    geom: GeomBuffers,
    interpolate_culled: ComputePipeline,
    visibility: Buffer,
    lut_pass: MarschnerLutPass,
    luts: MarschnerLuts,
    material: MarschnerParams,
    osm_pass: OsmBuildPass,
    osm: OpacityMaps,
    hair_pass: HairPass,
    head_pass: HeadPass,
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
    profiler: GpuProfiler,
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
    vertex_generation: u64,
    osm_built: Option<(OsmBuild, OsmUniforms)>,
    /// Seconds simulated by the last frame that ran the simulation.
    simulated_s: f64,
    /// The head pose last handed to the simulation (its clock keeps a renormalised copy, so
    /// comparing with that would see motion in a held pose).
    sim_pose: HeadPose,
    /// Leave zero-strength lobes out of the hair shader (false: always the full shader, to
    /// check the masked variants against it).
    mask_lobes: bool,
    /// Table builds and opacity-map builds so far (see [`MainInputs`]).
    lut_generation: u64,
    osm_generation: u64,
    /// What the image in the colour target was drawn from (None: not drawn yet).
    main_drawn: Option<MainInputs>,
}

fn to_f32_quat(q: DQuat) -> Quat {
    Quat::from_xyzw(q.x as f32, q.y as f32, q.z as f32, q.w as f32)
}

/// The head's rigid pose as a matrix.
pub fn pose_matrix(pose: &HeadPose) -> Mat4 {
    Mat4::from_rotation_translation(to_f32_quat(pose.rotation), pose.translation_m.as_vec3())
}

fn motion_of(preset: &str) -> Option<SceneId> {
    match preset {
        "shake" => Some(SceneId::Shake),
        "nod" => Some(SceneId::Nod),
        "dash" => Some(SceneId::Dash),
        "spin" => Some(SceneId::Spin),
        "wind" => Some(SceneId::Wind),
        "drape" => Some(SceneId::Drape),
        _ => None,
    }
}

/// The simulation parameters a scene asks for.
pub(crate) fn sim_params_of(scene: &Scene) -> SimParams {
    let defaults = SimParams::default();
    SimParams {
        iterations: scene.sim.iterations,
        substeps: scene.sim.substeps,
        damping_per_s: scene.sim.damping_per_s,
        gravity_mps2: DVec3::from_array(scene.sim.gravity_mps2),
        wind: motion_of(&scene.motion.preset).map_or(defaults.wind, |m| m.wind()),
        ..defaults
    }
}

/// Wind that moves the hair (drag on, and air that moves or gusts).
fn wind_blows(params: &SimParams) -> bool {
    let w = &params.wind;
    w.drag_per_s > 0.0 && (w.velocity_mps != DVec3::ZERO || w.turbulence_mps != 0.0)
}

/// The Marschner parameters of a material, validated.
pub(crate) fn material_params(m: &MaterialSettings) -> anyhow::Result<MarschnerParams> {
    let mut material = MarschnerParams::from_r_lobe(
        m.shift_r_deg.to_radians(),
        m.width_r_deg.to_radians(),
        m.absorption,
    );
    material.eta = m.eta;
    material.strength.r = m.strength[0];
    material.strength.tt = m.strength[1];
    material.strength.trt = m.strength[2];
    material.validate().context("material")?;
    Ok(material)
}

fn lut_variant_of(m: &MaterialSettings) -> LutVariant {
    if m.lut_axes == "angle" {
        LutVariant::Angle
    } else {
        LutVariant::Sine
    }
}

/// Where the scene's opacity-map planes sit.
fn osm_method_of(s: &crate::scene::ShadowSettings) -> OsmMethod {
    if s.method == "deep" {
        OsmMethod::Deep { span01: s.deep_span }
    } else {
        OsmMethod::Uniform
    }
}

/// Opacity maps for `slices` planes whose images are already in the sampled layout (contents
/// undefined), so the main pass may bind them before the first build (shadows off) and every
/// build starts from the same state.
fn new_opacity_maps(ctx: &Arc<Context>, map_size: u32, slices: u32) -> anyhow::Result<OpacityMaps> {
    let osm =
        OpacityMaps::with_slice_capacity(ctx, map_size as usize, slices as usize).context("opacity maps")?;
    ctx.submit_and_wait(|cmd| {
        for image in osm
            .slice_images()
            .iter()
            .chain([osm.occluder_image(), osm.first_depth_image()])
        {
            vk_core::access::cmd_image_barrier(
                ctx,
                cmd,
                image.raw(),
                image.full_range(),
                &[AccessType::Nothing],
                &[AccessType::FragmentShaderReadSampledImage],
                true,
            );
        }
        Ok(())
    })?;
    Ok(osm)
}

/// The simulation's colliders. For the project's own head: the ellipsoids fitted to its mesh
/// (what T15 measures against the mesh in tests/tests/sim_head.rs: 0 % of vertex-frames inside,
/// where the inscribed spheres leave 4.3 % inside, up to 6 mm deep); fitted once per process,
/// since the head is fixed. For a loaded head: the spheres placed for it (the fit's vertex
/// weights assume the project's head frame).
pub(crate) fn sim_colliders(
    scene: &Scene,
    geometry: &SceneGeometry,
) -> anyhow::Result<Vec<EllipsoidCollider>> {
    use hair_geom::collider::{default_ellipsoid_weight, fit_collision_ellipsoids, EllipsoidFitParams};
    static OWN_HEAD: std::sync::OnceLock<Vec<EllipsoidCollider>> = std::sync::OnceLock::new();
    let spheres = || {
        geometry
            .colliders
            .iter()
            .map(|c| {
                EllipsoidCollider::from(Collider {
                    centre_head_m: c.centre.as_dvec3(),
                    radius_m: c.radius_m as f64,
                })
            })
            .collect::<Vec<_>>()
    };
    if scene.head.obj.is_some() {
        return Ok(spheres());
    }
    if let Some(c) = OWN_HEAD.get() {
        return Ok(c.clone());
    }
    let fitted = fit_collision_ellipsoids(
        &geometry.head,
        &geometry.colliders,
        &EllipsoidFitParams::default(),
        default_ellipsoid_weight,
    )
    .context("fitting the collision ellipsoids to the head")?;
    let colliders: Vec<EllipsoidCollider> = fitted
        .iter()
        .map(|e| EllipsoidCollider {
            centre_head_m: e.centre.as_dvec3(),
            rotation_head: e.rotation.as_dquat(),
            radii_m: e.radii_m.as_dvec3(),
        })
        .collect();
    Ok(OWN_HEAD.get_or_init(|| colliders).clone())
}

fn points_of(positions: &[[f32; 4]]) -> Vec<Vec3> {
    positions.iter().map(|p| Vec3::new(p[0], p[1], p[2])).collect()
}

impl Renderer {
    /// Builds the scene's geometry and every GPU resource for a `width` x `height` view.
    pub fn new(ctx: &Arc<Context>, scene: Scene, width: u32, height: u32) -> anyhow::Result<Self> {
        if width == 0 || height == 0 || width > 16384 || height > 16384 {
            bail!("image size must be within 1..=16384 (got {width}x{height})");
        }
        // The groom source of the scene: generated, or a head OBJ with .tfx / .hair guides.
        let geometry = scene.build_geometry()?;
        let vertices = geometry.layout.hairs.len() as u64 * geometry.points_per_hair() as u64;
        scene.check_render_vertices(vertices, ctx.info())?;

        // Simulation state from the guides (head space == world at the identity pose).
        let positions: Vec<[f32; 3]> = geometry.guides.positions.iter().map(|p| p.to_array()).collect();
        let strands = StrandSet::from_positions_f32(&positions, geometry.guides.vertices_per_guide)
            .context("guide hairs for the simulation")?;
        let colliders = sim_colliders(&scene, &geometry)?;
        let motion = motion_of(&scene.motion.preset);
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
        let m = &scene.material;
        let luts =
            MarschnerLuts::new(ctx, m.lut_size, m.lut_size, lut_variant_of(m)).context("lookup tables")?;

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
            vk::BufferUsageFlags::INDEX_BUFFER,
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
            vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
        )?;

        let mut graph = FrameGraph::new();
        let ids = Ids {
            positions: graph.buffer(
                "guide positions",
                sim.positions_buffer().raw(),
                AccessType::General,
            ),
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
            osm: osm
                .build_targets()
                .map(|t| graph.image(t.name, t.image.raw(), t.image.full_range(), osm_created(&t))),
            osm_first: osm
                .first_depth_targets()
                .map(|t| graph.image(t.name, t.image.raw(), t.image.full_range(), osm_created(&t))),
        };
        let start = sim.download_positions().context("reading guide positions")?;
        let sphere = BoundingSphere::from_points(&points_of(&start), SPHERE_PAD_M);
        let mut rest = rest::RestDetector::default();
        rest.restart(start);
        let sim_enabled = scene.sim.enabled;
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
            luts,
            material,
            osm_pass,
            osm,
            hair_pass: HairPass::new(ctx, COLOR_FORMAT, DEPTH_FORMAT),
            head_pass: HeadPass::new(ctx, COLOR_FORMAT, DEPTH_FORMAT),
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
            ids,
            profiler: GpuProfiler::new(ctx, 1, 32)?,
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
            vertex_generation: 0,
            osm_built: None,
            simulated_s: 0.0,
            sim_pose: HeadPose::IDENTITY,
            mask_lobes: true,
            lut_generation: 0,
            osm_generation: 0,
            main_drawn: None,
        })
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

    /// Simulates `seconds` with the head still, in 0.1 s frames, without rendering.
    pub fn settle(&mut self, seconds: f64) -> anyhow::Result<()> {
        let mut left = seconds;
        while left > 1e-9 {
            let dt = left.min(SETTLE_STEP_S);
            left -= dt;
            self.settle_step(dt)?;
        }
        self.finish_settle()
    }

    /// Goes on settling (head still, no rendering, [`SETTLE_STEP_S`] steps) until the hair is at
    /// rest by the renderer's own test (max vertex speed below [`REST_SPEED_MPS`] for
    /// [`REST_FRAMES`] steps in a row) or `max_s` has been simulated. `progress` hears the
    /// seconds simulated so far and the last step's max speed. The frames after it then find
    /// the hair at rest within [`REST_FRAMES`] frames and skip the simulation.
    pub fn settle_until_rest(
        &mut self,
        max_s: f64,
        mut progress: impl FnMut(f64, f64),
    ) -> anyhow::Result<SettleOutcome> {
        let mut before: Vec<[f32; 4]> = self.sim.download_positions().context("reading guide positions")?;
        let (mut simulated_s, mut quiet) = (0.0, 0);
        let mut max_speed_mps = f64::INFINITY;
        while simulated_s < max_s - 1e-9 && quiet < REST_FRAMES {
            let dt = (max_s - simulated_s).min(SETTLE_STEP_S);
            self.settle_step(dt)?;
            simulated_s += dt;
            let now: Vec<[f32; 4]> = self.sim.download_positions().context("reading guide positions")?;
            max_speed_mps = rest::frame_motion(&before, &now, dt).max_speed_mps;
            quiet = if max_speed_mps < REST_SPEED_MPS {
                quiet + 1
            } else {
                0
            };
            progress(simulated_s, max_speed_mps);
            before = now;
        }
        self.finish_settle()?;
        Ok(SettleOutcome {
            simulated_s,
            max_speed_mps,
            at_rest: quiet >= REST_FRAMES,
        })
    }

    /// One settle step of `dt` seconds with the head still.
    fn settle_step(&mut self, dt: f64) -> anyhow::Result<()> {
        let pose = self.pose;
        let sim = &mut self.sim;
        let mut result = Ok(());
        self.ctx.submit_and_wait(|cmd| {
            result = sim.record_frame(cmd, dt, pose).map(|_| ());
            Ok(())
        })?;
        result.context("settling the hair")
    }

    /// After settling: the frame state follows the settled guides.
    fn finish_settle(&mut self) -> anyhow::Result<()> {
        self.sim_pose = self.pose;
        self.graph
            .set_last(self.ids.positions, AccessType::ComputeShaderWrite);
        let positions: Vec<[f32; 4]> = self.sim.download_positions().context("reading guide positions")?;
        self.sphere = BoundingSphere::from_points(&points_of(&positions), SPHERE_PAD_M);
        self.rest.restart(positions);
        self.smooth_stale = true;
        Ok(())
    }

    /// Applies a changed scene so that exactly the passes depending on what changed re-run next
    /// frame: material -> lookup tables (and the lobe mask of the main pass); light direction,
    /// strand width or shadow slices -> opacity maps; kappa, z-bias, exposure, radiance, camera
    /// -> only the main pass (the camera may bring culled hairs back: interpolation for those);
    /// simulation settings or wind -> the simulation wakes (its state is kept); motion preset ->
    /// the head follows it from the next frame. A different groom or head rebuilds everything and
    /// settles the new hair for `sim.settle_s`. Invalid scenes are refused before anything
    /// changes.
    pub fn apply_scene(&mut self, scene: Scene) -> anyhow::Result<()> {
        scene.validate().context("scene")?;
        material_params(&scene.material)?;
        self.scene = scene;
        self.sync_resources()
    }

    /// Brings the GPU resources in line with `self.scene` (sizes, variants, simulation
    /// parameters); cheap when nothing structural changed.
    fn sync_resources(&mut self) -> anyhow::Result<()> {
        if (&self.scene.groom, &self.scene.head) != (&self.built_from.0, &self.built_from.1) {
            let (w, h, force) = (self.width, self.height, self.force_all);
            let settle = self.scene.sim.settle_s;
            let mut fresh =
                Renderer::new(&self.ctx, self.scene.clone(), w, h).context("rebuilding the groom")?;
            if fresh.scene.sim.enabled {
                fresh.settle(settle)?;
            }
            fresh.force_all = force;
            *self = fresh;
            return Ok(());
        }
        let motion = motion_of(&self.scene.motion.preset);
        if motion != self.motion {
            self.motion = motion;
            self.add_wake("motion preset changed");
        }
        let params = sim_params_of(&self.scene);
        if params != *self.sim.params() {
            self.rebuild_sim(&params)?;
            self.add_wake("simulation settings changed");
        }
        if self.scene.sim.enabled && !self.sim_was_enabled {
            self.add_wake("simulation switched on");
        }
        self.sim_was_enabled = self.scene.sim.enabled;

        let m = &self.scene.material;
        self.material = material_params(m)?;
        let variant = lut_variant_of(m);
        if self.luts.m_size() != m.lut_size || self.luts.variant() != variant {
            self.luts =
                MarschnerLuts::new(&self.ctx, m.lut_size, m.lut_size, variant).context("lookup tables")?;
            for (id, image) in self.ids.luts.iter().zip(self.luts.images()) {
                self.graph
                    .rebind_image(*id, image.raw(), image.full_range(), self.luts.current_access());
            }
        }
        let s = &self.scene.shadows;
        if !self.osm.is_allocated_for(s.map_size, s.slices as usize) {
            self.osm = new_opacity_maps(&self.ctx, s.map_size, s.slices)?;
            self.osm_built = None;
            let ids = self.ids.osm.iter().chain(&self.ids.osm_first);
            let targets = self.osm.build_targets();
            let first = self.osm.first_depth_targets();
            for (id, t) in ids.zip(targets.iter().chain(&first)) {
                self.graph
                    .rebind_image(*id, t.image.raw(), t.image.full_range(), osm_created(t));
            }
        }
        Ok(())
    }

    /// Notes a reason for the simulation to run next frame (reasons add up).
    fn add_wake(&mut self, why: &str) {
        self.wake = Some(match self.wake.take() {
            Some(w) => format!("{w}; {why}"),
            None => why.into(),
        });
    }

    /// A new simulation with `params` continuing from the current state (positions and
    /// velocities kept; the frame clock restarts at the current pose).
    fn rebuild_sim(&mut self, params: &SimParams) -> anyhow::Result<()> {
        let pos = self.sim.download_positions()?;
        let prev = self.sim.download_previous_positions()?;
        let mut sim = SimGpu::new(
            &self.ctx,
            self.sim.strands(),
            params,
            self.sim.colliders(),
            self.sim.clock().pose(),
        )
        .context("simulation settings")?;
        sim.set_state(&hair_sim::gpu::xyz_m(&pos), &hair_sim::gpu::xyz_m(&prev))?;
        self.graph.rebind_buffer(
            self.ids.positions,
            sim.positions_buffer().raw(),
            AccessType::General,
        );
        self.sim = sim;
        Ok(())
    }

    fn camera(&self) -> Camera {
        let c = &self.scene.camera;
        let mut cam = Camera::orbit(
            Vec3::from_array(c.target_m),
            c.distance_m,
            c.yaw_deg.to_radians(),
            c.pitch_deg.to_radians(),
        );
        cam.fov_y_rad = c.fov_y_deg.to_radians();
        cam
    }

    fn lighting(&self) -> FrameLighting {
        let l = &self.scene.light;
        FrameLighting {
            toward_light: Vec3::from_array(l.toward).normalize(),
            light_radiance: Vec3::from_array(l.radiance),
            ambient: Vec3::from_array(l.ambient),
            exposure: l.exposure,
            strand_width_m: self.scene.material.strand_width_m,
            hair_ambient: hair_ambient_colour(&self.scene.material.absorption),
            multiple_scattering: self.scene.material.multiple_scattering,
            ..FrameLighting::default()
        }
    }

    /// Advances the scene by `dt_s` (head motion from the preset) and renders one frame; waits
    /// for it. Returns the GPU timings of the passes that ran ([`Renderer::graph`] says which
    /// were skipped and why).
    pub fn frame(&mut self, dt_s: f64) -> anyhow::Result<Vec<PassTiming>> {
        self.sync_resources()?;
        self.time_s += dt_s.max(0.0);
        if let Some(m) = self.motion {
            self.pose = m.head_pose(self.time_s + hair_sim::scenes::MOTION_START_S);
        }
        let lighting = self.lighting();
        let camera = self.camera();
        let uniforms = FrameUniforms::new(
            &camera,
            self.width,
            self.height,
            pose_matrix(&self.pose),
            &lighting,
        );
        self.frame_ubo.write_pod(&[uniforms])?;
        let variant = self.luts.variant();
        let gpu_material = self
            .material
            .to_gpu(self.luts.m_size(), self.luts.n_size(), variant)?;
        self.marschner_ubo.write_pod(&[gpu_material])?;

        let plan = self.plan(&camera, lighting.toward_light, uniforms, gpu_material)?;

        let mut result: anyhow::Result<()> = Ok(());
        let ctx = Arc::clone(&self.ctx);
        ctx.submit_and_wait(|cmd| {
            result = self.record(cmd, dt_s, &plan);
            Ok(())
        })?;
        result?;
        if plan.bounds.runs() {
            let positions: Vec<[f32; 4]> = self.bounds_readback.read_pod()?;
            self.update_sphere(&positions);
            if plan.sim.runs() {
                self.rest.observe(positions, self.simulated_s);
            }
        }
        Ok(self.profiler.resolve(0)?)
    }

    /// The opacity maps' sphere after a read-back: kept while it holds the hair with the full
    /// pad (see [`SPHERE_KEEP_TOL_M`]) and is not looser than a fresh one by more than a pad.
    fn update_sphere(&mut self, positions: &[[f32; 4]]) {
        let points = points_of(positions);
        let tight = BoundingSphere::from_points(&points, 0.0);
        let old = self.sphere;
        let holds = old.center.distance(tight.center) + tight.radius_m + SPHERE_PAD_M
            <= old.radius_m + SPHERE_KEEP_TOL_M;
        let snug = old.radius_m <= tight.radius_m + 2.0 * SPHERE_PAD_M;
        if !(holds && snug) {
            self.sphere = BoundingSphere::from_points(&points, SPHERE_PAD_M);
        }
    }

    /// Decides every pass of this frame and writes the host-side inputs that depend on the
    /// decisions (visibility flags, opacity-map uniforms).
    fn plan(
        &mut self,
        camera: &Camera,
        toward_light: Vec3,
        frame: FrameUniforms,
        material: MarschnerGpuParams,
    ) -> anyhow::Result<Plan> {
        let force = self.force_all;
        let shadows = self.scene.shadows.enabled;

        // Simulation. `wakes`: something other than the hair's own motion moves it, so the
        // rest count starts over.
        let (sim, wakes) = if !self.scene.sim.enabled {
            (Need::Skip("simulation switched off".into()), false)
        } else if force {
            (Need::Run("forced".into()), false)
        } else if let Some(why) = self.wake.clone() {
            (Need::Run(why), true)
        } else if self.pose != self.sim_pose {
            (Need::Run("head moved".into()), true)
        } else if wind_blows(self.sim.params()) {
            (Need::Run("wind".into()), true)
        } else if !self.rest.at_rest() {
            let why = match self.rest.last() {
                Some(m) => format!(
                    "hair moving (max speed {:.2e} m/s; rest: below {REST_SPEED_MPS:.0e} m/s for {REST_FRAMES} frames)",
                    m.max_speed_mps
                ),
                None => "hair released (rest not measured yet)".into(),
            };
            (Need::Run(why), false)
        } else {
            let why = format!(
                "hair at rest (max speed {:.2e} m/s < {REST_SPEED_MPS:.0e} m/s for {REST_FRAMES} frames)",
                self.rest.last().map_or(0.0, |m| m.max_speed_mps)
            );
            (Need::Skip(why), false)
        };
        if wakes {
            self.rest.wake();
        }

        // Tessellation and the read-back follow the guides.
        let tessellate = if force {
            Need::Run("forced".into())
        } else if sim.runs() {
            Need::Run("guides simulated this frame".into())
        } else if self.smooth_stale {
            Need::Run("guides changed since the last tessellation".into())
        } else {
            Need::Skip("guides unchanged".into())
        };
        let bounds = if force {
            Need::Run("forced".into())
        } else if sim.runs() {
            Need::Run("guides simulated this frame".into())
        } else {
            Need::Skip("guides unchanged".into())
        };

        // Culling and interpolation.
        let (interpolate, culled_interpolation) = if force {
            self.written.fill(HairWritten::Current);
            self.culled = 0;
            (Need::Run("forced (every hair, no culling)".into()), false)
        } else {
            let visible = self.visible_hairs(camera, toward_light, sim.runs(), shadows);
            self.culled = visible.iter().filter(|&&v| !v).count();
            let work =
                cull::interpolation_flags(&visible, &mut self.written, tessellate.runs(), &mut self.flags);
            if work > 0 {
                self.visibility.write_pod(&self.flags)?;
                (
                    Need::Run(format!(
                        "{work} hairs to write ({} of {} culled)",
                        self.culled,
                        self.flags.len()
                    )),
                    true,
                )
            } else {
                (
                    Need::Skip(format!(
                        "no hair to write: guides and visibility unchanged ({} of {} culled)",
                        self.culled,
                        self.flags.len()
                    )),
                    true,
                )
            }
        };
        if interpolate.runs() {
            self.vertex_generation += 1;
        }

        // Lookup tables.
        let luts = if force {
            Need::Run("forced".into())
        } else if self.luts.needs_rebuild(&self.material) {
            Need::Run(if self.luts.built_params().is_some() {
                "material changed".into()
            } else {
                "first build".into()
            })
        } else {
            Need::Skip("material unchanged".into())
        };
        if luts.runs() {
            self.lut_generation += 1;
        }

        // Opacity maps.
        let s = &self.scene.shadows;
        let settings = OsmSettings {
            slices: s.slices as usize,
            map_size: s.map_size as usize,
            kappa_per_m: if shadows { s.kappa_per_m } else { 0.0 },
            z_bias_m: s.z_bias_m,
            strand_radius_m: self.scene.material.strand_width_m * 0.5,
            method: osm_method_of(s),
        };
        let light = Light::Directional { toward_light };
        let want = osm_uniforms(&light, &self.sphere, &settings).context("opacity-map light frame")?;
        let key = OsmBuild {
            uniforms: OsmUniforms {
                kappa_per_m: 0.0,
                z_bias01: 0.0,
                ..want
            },
            head_model: pose_matrix(&self.pose),
            vertex_generation: self.vertex_generation,
        };
        let osm = if !shadows {
            Need::Skip("shadows switched off".into())
        } else if force {
            Need::Run("forced".into())
        } else {
            match &self.osm_built {
                None => Need::Run("first build".into()),
                Some((built, _)) if *built == key => Need::Skip("hair, light and head unchanged".into()),
                Some((built, _)) => {
                    let mut why = Vec::new();
                    if built.vertex_generation != key.vertex_generation {
                        why.push("hair moved");
                    }
                    if built.uniforms != key.uniforms {
                        why.push("light frame changed");
                    }
                    if built.head_model != key.head_model {
                        why.push("head moved");
                    }
                    Need::Run(why.join(", "))
                }
            }
        };
        let osm_lookup = if osm.runs() {
            self.osm_generation += 1;
            self.osm_built = Some((key, want));
            want
        } else if let Some((_, built)) = &self.osm_built {
            // The maps stay as built; only the look-up's own numbers follow the scene.
            OsmUniforms {
                kappa_per_m: want.kappa_per_m,
                z_bias01: want.z_bias01,
                ..*built
            }
        } else {
            want
        };
        self.osm.write_uniforms(&osm_lookup)?;

        let m = &self.scene.material;
        let variant = HairVariant {
            shadows,
            shading: if m.shading == "analytic" {
                ShadingMode::Analytic
            } else {
                ShadingMode::Lut
            },
            lut_variant: self.luts.variant(),
            lobes: if self.mask_lobes {
                lobe_mask(m.strength)
            } else {
                hair_render::hair_pass::ALL_LOBES
            },
        };

        // Main pass: redrawn only when one of its inputs differs from the drawn image's.
        let inputs = MainInputs {
            frame,
            material,
            osm_lookup,
            variant,
            vertex_generation: self.vertex_generation,
            lut_generation: self.lut_generation,
            osm_generation: self.osm_generation,
        };
        let main = if force {
            Need::Run("forced".into())
        } else {
            match &self.main_drawn {
                None => Need::Run("first frame".into()),
                Some(drawn) if *drawn == inputs => {
                    Need::Skip("image unchanged: its inputs are those of the last drawn frame".into())
                }
                Some(drawn) => Need::Run(main_changes(drawn, &inputs)),
            }
        };
        if main.runs() {
            self.main_drawn = Some(inputs);
        }
        Ok(Plan {
            sim,
            tessellate,
            interpolate,
            culled_interpolation,
            bounds,
            luts,
            osm,
            main,
            variant,
        })
    }

    /// The view-frustum test of every render hair (see `renderer/cull.rs`).
    fn visible_hairs(&self, camera: &Camera, toward_light: Vec3, sim_runs: bool, shadows: bool) -> Vec<bool> {
        let hairs = &self.geometry.layout.hairs;
        let Some(positions) = self.rest.positions() else {
            return vec![true; hairs.len()];
        };
        // The sphere comes from the guides as last read back; when the simulation runs this
        // frame they move on: by about the last frame's displacement (doubled), the opacity
        // maps' one-frame pad, and the head's own motion carried to the farthest guide vertex.
        let motion_pad = if sim_runs {
            let last_disp = self
                .rest
                .last()
                .map_or(0.0, |m| m.max_speed_mps * self.simulated_s);
            let from = self.sim.clock().pose();
            let reach = positions
                .iter()
                .map(|p| (DVec3::new(p[0].into(), p[1].into(), p[2].into()) - from.translation_m).length())
                .fold(0.0f64, f64::max);
            let turn = (self.pose.rotation * from.rotation.inverse()).to_axis_angle().1;
            let turn = if turn > std::f64::consts::PI {
                std::f64::consts::TAU - turn
            } else {
                turn
            };
            let head = (self.pose.translation_m - from.translation_m).length() + turn.abs() * reach;
            (2.0 * last_disp + head) as f32 + SPHERE_PAD_M
        } else {
            0.0
        };
        let bounds = cull::triangle_bounds(
            positions,
            self.geometry.guides.vertices_per_guide,
            hairs,
            motion_pad,
        );
        let aspect = self.width as f32 / self.height.max(1) as f32;
        let frustum = Frustum::new(
            camera.view_proj(aspect),
            camera.eye_m,
            camera.pixel_size_m(1.0, self.height),
        );
        let sweep = if shadows {
            -toward_light * (2.0 * self.sphere.radius_m)
        } else {
            Vec3::ZERO
        };
        cull::visible_hairs(hairs, &bounds, &frustum, sweep)
    }

    fn record(&mut self, cmd: vk::CommandBuffer, dt_s: f64, plan: &Plan) -> anyhow::Result<()> {
        let ctx = Arc::clone(&self.ctx);
        let ids = &self.ids;
        let g = &mut self.graph;
        g.begin_frame();
        self.profiler.begin_frame(cmd, 0);
        let prof = &mut self.profiler;

        // 1. Simulation.
        match &plan.sim {
            Need::Run(why) => {
                let (sim, pose) = (&mut self.sim, self.pose);
                let mut sim_result = Ok(Default::default());
                g.pass(
                    &ctx,
                    cmd,
                    Some(prof),
                    PASS_SIM,
                    &[access(ids.positions, AccessType::ComputeShaderWrite)],
                    |cmd| {
                        sim_result = sim.record_frame(cmd, dt_s, pose);
                    },
                );
                g.explain(why);
                let frame_plan: hair_sim::FramePlan = sim_result.context("simulation")?;
                self.simulated_s = frame_plan
                    .steps
                    .iter()
                    .filter(|s| !s.teleport)
                    .map(|s| s.step_s)
                    .sum();
                self.wake = None;
                self.sim_pose = self.pose;
                self.smooth_stale = true;
            }
            Need::Skip(why) => g.skip(PASS_SIM, why),
        }

        // 2-3. Geometry.
        let (geom_passes, geom, positions) =
            (&self.geom_passes, &self.geom, self.sim.positions_buffer().raw());
        match &plan.tessellate {
            Need::Run(why) => {
                g.pass(
                    &ctx,
                    cmd,
                    Some(prof),
                    PASS_TESSELLATE,
                    &[
                        access(ids.positions, AccessType::ComputeShaderReadOther),
                        overwrite(ids.smooth, AccessType::ComputeShaderWrite),
                    ],
                    |cmd| geom_passes.tessellate.record(cmd, positions, geom),
                );
                g.explain(why);
                self.smooth_stale = false;
            }
            Need::Skip(why) => g.skip(PASS_TESSELLATE, why),
        }
        match &plan.interpolate {
            Need::Run(why) => {
                let culled = (&self.interpolate_culled, self.visibility.raw());
                let uses = [
                    access(ids.smooth, AccessType::ComputeShaderReadOther),
                    access(ids.hair_params, AccessType::ComputeShaderReadOther),
                    overwrite(ids.vertices, AccessType::ComputeShaderWrite),
                ];
                g.pass(&ctx, cmd, Some(prof), PASS_INTERPOLATE, &uses, |cmd| {
                    if plan.culled_interpolation {
                        let push = geom.counts().interpolate_push();
                        culled.0.dispatch(
                            cmd,
                            &[
                                Bound::Buffer(geom.smooth().raw()),
                                Bound::Buffer(geom.hair_params().raw()),
                                Bound::Buffer(geom.vertices().raw()),
                                Bound::Buffer(culled.1),
                            ],
                            bytemuck::bytes_of(&push),
                            [push.group_count(), 1, 1],
                        );
                    } else {
                        geom_passes.interpolate.record(cmd, geom);
                    }
                });
                g.explain(why);
            }
            Need::Skip(why) => g.skip(PASS_INTERPOLATE, why),
        }
        // Guide positions for the next frame's bounds, culling and rest test (an 85 KB copy).
        match &plan.bounds {
            Need::Run(why) => {
                let (src, dst, bytes) = (positions, self.bounds_readback.raw(), self.bounds_readback.size());
                g.pass(
                    &ctx,
                    cmd,
                    Some(prof),
                    PASS_GUIDE_BOUNDS,
                    &[
                        access(ids.positions, AccessType::TransferRead),
                        overwrite(ids.bounds, AccessType::TransferWrite),
                    ],
                    |cmd| {
                        // SAFETY: both buffers are live and `bytes` long; cmd is recording.
                        unsafe {
                            ctx.device().cmd_copy_buffer(
                                cmd,
                                src,
                                dst,
                                &[vk::BufferCopy::default().size(bytes)],
                            )
                        };
                    },
                );
                g.explain(why);
                g.pass(
                    &ctx,
                    cmd,
                    None,
                    PASS_HOST_READ,
                    &[access(ids.bounds, AccessType::HostRead)],
                    |_| {},
                );
                g.explain("the guide bounds were copied");
            }
            Need::Skip(why) => {
                g.skip(PASS_GUIDE_BOUNDS, why);
                g.skip(PASS_HOST_READ, "no guide bounds copied");
            }
        }

        // 4. Lookup tables.
        match &plan.luts {
            Need::Run(why) => {
                let (lut_pass, luts, material) = (&self.lut_pass, &mut self.luts, &self.material);
                let mut r: anyhow::Result<()> = Ok(());
                // Every texel is rewritten: the old contents are dropped.
                let uses = ids.luts.map(|id| overwrite(id, AccessType::ComputeShaderWrite));
                g.pass(&ctx, cmd, Some(prof), PASS_LUTS, &uses, |cmd| {
                    r = (|| {
                        let gpu = material.to_gpu(luts.m_size(), luts.n_size(), luts.variant())?;
                        lut_pass.record_dispatch(cmd, luts, &gpu)?;
                        Ok(())
                    })();
                });
                r.context("lookup tables")?;
                luts.mark_built(material);
                g.explain(why);
            }
            Need::Skip(why) => g.skip(PASS_LUTS, why),
        }

        // 5. Opacity maps (head occluder + hair slices).
        match &plan.osm {
            Need::Run(why) => {
                let hair_draw = hair_render::shadow::gpu::HairDraw {
                    vertex_buffer: self.geom.vertices().raw(),
                    index_buffer: self.hair_indices.raw(),
                    index_count: self.hair_index_count,
                };
                let occluder = OccluderDraw {
                    vertex_buffer: self.head_vertices.raw(),
                    index_buffer: self.head_indices.raw(),
                    index_count: self.head_index_count,
                    model_to_world: pose_matrix(&self.pose),
                };
                let (osm_pass, osm) = (&self.osm_pass, &self.osm);
                if osm.is_deep() {
                    // Deep planes: the first hair depth per texel, before the slices.
                    let mut uses = vec![
                        access(ids.vertices, AccessType::VertexBuffer),
                        access(ids.hair_indices, AccessType::IndexBuffer),
                    ];
                    uses.extend(
                        ids.osm_first
                            .iter()
                            .zip(&osm.first_depth_targets())
                            .map(|(id, t)| overwrite(*id, t.access)),
                    );
                    g.pass(&ctx, cmd, Some(prof), PASS_OSM_FIRST_DEPTH, &uses, |cmd| {
                        osm_pass.record_first_depth(&ctx, cmd, osm, &hair_draw)
                    });
                    g.explain(why);
                } else {
                    g.skip(PASS_OSM_FIRST_DEPTH, "uniform planes");
                }
                let mut osm_uses = vec![
                    access(ids.vertices, AccessType::VertexBuffer),
                    access(ids.hair_indices, AccessType::IndexBuffer),
                    access(ids.head_vertices, AccessType::VertexBuffer),
                    access(ids.osm_first[0], AccessType::FragmentShaderReadSampledImage),
                ];
                // Cleared and redrawn: the old contents are dropped.
                let targets = osm.build_targets();
                osm_uses.extend(
                    ids.osm
                        .iter()
                        .zip(&targets)
                        .map(|(id, t)| overwrite(*id, t.access)),
                );
                g.pass(&ctx, cmd, Some(prof), PASS_OSM, &osm_uses, |cmd| {
                    osm_pass.record_draws(&ctx, cmd, osm, &hair_draw, Some(&occluder))
                });
                g.explain(why);
            }
            Need::Skip(why) => {
                g.skip(PASS_OSM_FIRST_DEPTH, why);
                g.skip(PASS_OSM, why);
            }
        }

        // 6. Main pass: head then hair.
        if let Need::Skip(why) = &plan.main {
            g.skip(PASS_MAIN, why);
            return Ok(());
        }
        let variant = plan.variant;
        let (width, height) = (self.width, self.height);
        let (color, depth) = (&self.color, &self.depth);
        let head = HeadDraw {
            frame_ubo: self.frame_ubo.raw(),
            osm: &self.osm,
            vertex_buffer: self.head_vertices.raw(),
            index_buffer: self.head_indices.raw(),
            index_count: self.head_index_count,
        };
        let hair = HairDraw {
            frame_ubo: self.frame_ubo.raw(),
            marschner_ubo: self.marschner_ubo.raw(),
            luts: &self.luts,
            osm: &self.osm,
            vertex_buffer: self.geom.vertices().raw(),
            index_buffer: self.hair_indices.raw(),
            index_count: self.hair_index_count,
        };
        let (head_pass, hair_pass) = (&mut self.head_pass, &mut self.hair_pass);
        let mut draw_result = Ok(());
        let mut main_uses = vec![
            overwrite(ids.color, AccessType::ColorAttachmentReadWrite),
            overwrite(ids.depth, AccessType::DepthAttachmentWrite),
            access(ids.vertices, AccessType::VertexBuffer),
            access(ids.head_vertices, AccessType::VertexBuffer),
        ];
        let sampled = AccessType::FragmentShaderReadSampledImage;
        main_uses.extend(ids.luts.iter().map(|id| access(*id, sampled)));
        let osm_targets = self.osm.build_targets();
        main_uses.extend(
            ids.osm
                .iter()
                .zip(&osm_targets)
                .filter(|(_, t)| t.sampled)
                .map(|(id, _)| access(*id, sampled)),
        );
        g.pass(&ctx, cmd, Some(prof), PASS_MAIN, &main_uses, |cmd| {
            draw_result = record_main(&ctx, cmd, color, depth, width, height, |cmd| {
                ctx.cmd_begin_label(cmd, "head");
                head_pass.record(cmd, variant.shadows, &head)?;
                ctx.cmd_end_label(cmd);
                ctx.cmd_begin_label(cmd, "hair");
                hair_pass.record(cmd, variant, &hair)?;
                ctx.cmd_end_label(cmd);
                Ok(())
            });
        });
        if let Need::Run(why) = &plan.main {
            g.explain(why);
        }
        draw_result.context("main pass")?;
        Ok(())
    }

    /// Reads the colour target (RGBA8 sRGB, row-major).
    pub fn read_pixels(&mut self) -> anyhow::Result<Vec<u8>> {
        let pixels = self
            .color
            .download_layer(0, AccessType::ColorAttachmentReadWrite, 4)?;
        Ok(pixels)
    }

    /// The colour target and its access after a frame (the main pass's colour attachment
    /// write), for a caller that copies it: put it back in that access afterwards.
    pub fn color_target(&self) -> (&Image, AccessType) {
        (&self.color, AccessType::ColorAttachmentReadWrite)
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

/// Why the main pass redraws: the inputs that differ from the drawn image's.
fn main_changes(drawn: &MainInputs, now: &MainInputs) -> String {
    let mut why = Vec::new();
    if drawn.frame != now.frame {
        why.push("camera, light or exposure changed");
    }
    if drawn.material != now.material {
        why.push("material changed");
    }
    if drawn.osm_lookup != now.osm_lookup {
        why.push("shadow look-up changed");
    }
    if drawn.variant != now.variant {
        why.push("shader variant changed");
    }
    if drawn.vertex_generation != now.vertex_generation {
        why.push("hair vertices rewritten");
    }
    if drawn.lut_generation != now.lut_generation {
        why.push("tables rebuilt");
    }
    if drawn.osm_generation != now.osm_generation {
        why.push("opacity maps rebuilt");
    }
    why.join(", ")
}

/// The hair's ambient colour from its absorption: one pass through the fibre centre.
fn hair_ambient_colour(sigma_a: &[f64; 3]) -> Vec3 {
    Vec3::new(
        (-2.0 * sigma_a[0]).exp() as f32,
        (-2.0 * sigma_a[1]).exp() as f32,
        (-2.0 * sigma_a[2]).exp() as f32,
    )
}

fn record_main(
    ctx: &Context,
    cmd: vk::CommandBuffer,
    color: &Image,
    depth: &Image,
    width: u32,
    height: u32,
    draw: impl FnOnce(vk::CommandBuffer) -> vk_core::Result<()>,
) -> vk_core::Result<()> {
    let color_att = [vk_core::rendering::cleared_colour(color.view(), BACKGROUND)];
    let depth_att = vk_core::rendering::cleared_depth(depth.view());
    let area = vk::Rect2D {
        offset: vk::Offset2D::default(),
        extent: vk::Extent2D { width, height },
    };
    let info = vk::RenderingInfo::default()
        .render_area(area)
        .layer_count(1)
        .color_attachments(&color_att)
        .depth_attachment(&depth_att);
    let d = ctx.device();
    // SAFETY: cmd is recording; the graph transitioned colour and depth to attachment layouts.
    unsafe {
        d.cmd_begin_rendering(cmd, &info);
        d.cmd_set_viewport(
            cmd,
            0,
            &[vk::Viewport {
                x: 0.0,
                y: 0.0,
                width: width as f32,
                height: height as f32,
                min_depth: 0.0,
                max_depth: 1.0,
            }],
        );
        d.cmd_set_scissor(cmd, 0, &[area]);
    }
    let r = draw(cmd);
    // SAFETY: pairs with cmd_begin_rendering above.
    unsafe { d.cmd_end_rendering(cmd) };
    r
}
