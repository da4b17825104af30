//! The frame: sim -> tessellate -> interpolate -> marschner luts -> opacity maps -> main
//! (head, hair), recorded through the frame graph so barriers follow the declared accesses and
//! every pass gets a label and a timestamp scope.

use crate::scene::Scene;
use anyhow::{bail, Context as _};
use glam::{DQuat, DVec3, Mat4, Quat, Vec3};
use hair_geom::gpu::{GeomBuffers, GeomPasses};
use hair_geom::scene::{default_assets_dir, default_scene_geometry, SceneGeometry, SceneParams};
use hair_render::camera::Camera;
use hair_render::frame_uniforms::{FrameLighting, FrameUniforms};
use hair_render::hair_pass::{HairDraw, HairPass, HairVariant, ShadingMode};
use hair_render::head_pass::{HeadDraw, HeadPass, HeadVertex};
use hair_render::marschner::gpu_pass::{MarschnerLutPass, MarschnerLuts};
use hair_render::marschner::params::MarschnerParams;
use hair_render::marschner::LutVariant;
use hair_render::shadow::gpu::{OccluderDraw, OpacityMaps, OsmBuildPass};
use hair_render::shadow::light_space::{BoundingSphere, Light};
use hair_render::shadow::uniforms::{osm_uniforms, OsmSettings};
use hair_sim::gpu::SimGpu;
use hair_sim::scenes::SceneId;
use hair_sim::StrandSet;
use hair_sim::{Collider, HeadPose};
use std::sync::Arc;
use vk_core::access::AccessType;
use vk_core::graph::{access, overwrite, FrameGraph, ResourceId};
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
}

/// Everything one view of the scene needs on the GPU.
pub struct Renderer {
    ctx: Arc<Context>,
    /// The scene as loaded.
    pub scene: Scene,
    geometry: SceneGeometry,
    sim: SimGpu,
    geom_passes: GeomPasses,
    geom: GeomBuffers,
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

impl Renderer {
    /// Builds the scene's geometry and every GPU resource for a `width` x `height` view.
    pub fn new(ctx: &Arc<Context>, scene: Scene, width: u32, height: u32) -> anyhow::Result<Self> {
        if width == 0 || height == 0 || width > 16384 || height > 16384 {
            bail!("image size must be within 1..=16384 (got {width}x{height})");
        }
        let mut params = SceneParams::default();
        params.groom.guide_count = scene.groom.guide_count;
        params.groom.length_m = scene.groom.length_m as f32;
        params.groom.seed = scene.groom.seed;
        params.layout.hair_count = scene.groom.hair_count;
        let geometry =
            default_scene_geometry(&default_assets_dir(), &params).context("building the default groom")?;

        // Simulation state from the guides (head space == world at the identity pose).
        let positions: Vec<[f32; 3]> = geometry.guides.positions.iter().map(|p| p.to_array()).collect();
        let strands = StrandSet::from_positions_f32(&positions, geometry.guides.vertices_per_guide)
            .context("guide hairs for the simulation")?;
        let colliders: Vec<Collider> = geometry
            .colliders
            .iter()
            .map(|c| Collider {
                centre_head_m: c.centre.as_dvec3(),
                radius_m: c.radius_m as f64,
            })
            .collect();
        let motion = motion_of(&scene.motion.preset);
        let defaults = hair_sim::SimParams::default();
        let sim_params = hair_sim::SimParams {
            iterations: scene.sim.iterations,
            substeps: scene.sim.substeps,
            damping_per_s: scene.sim.damping_per_s,
            gravity_mps2: DVec3::from_array(scene.sim.gravity_mps2),
            wind: motion.map_or(defaults.wind, |m| m.wind()),
            ..defaults
        };
        let sim =
            SimGpu::new(ctx, &strands, &sim_params, &colliders, HeadPose::IDENTITY).context("simulation")?;

        let geom_passes = GeomPasses::new(ctx).context("geometry passes")?;
        let geom = GeomBuffers::for_scene(ctx, &geometry).context("geometry buffers")?;

        let m = &scene.material;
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
        let variant = if m.lut_axes == "angle" {
            LutVariant::Angle
        } else {
            LutVariant::Sine
        };
        let lut_pass = MarschnerLutPass::new(ctx).context("lookup-table pass")?;
        let luts = MarschnerLuts::new(ctx, m.lut_size, m.lut_size, variant).context("lookup tables")?;

        let osm_pass = OsmBuildPass::new(ctx).context("opacity-map pass")?;
        let osm = OpacityMaps::new(ctx, scene.shadows.map_size as usize).context("opacity maps")?;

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
        let hair_count = geometry.layout.hairs.len() as u32;
        let indices = hair_render::shadow::line_list_indices(hair_count, geometry.points_per_hair() as u32);
        let hair_indices = Buffer::from_slice(
            ctx,
            "hair line indices",
            vk::BufferUsageFlags::INDEX_BUFFER,
            &indices,
        )?;
        let hair_index_count = indices.len() as u32;
        debug_assert_eq!(
            counts.vertex_count(),
            hair_count * geometry.points_per_hair() as u32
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
        };
        let sphere = BoundingSphere::from_points(&geometry.guides.positions, SPHERE_PAD_M);
        Ok(Self {
            ctx: Arc::clone(ctx),
            scene,
            geometry,
            sim,
            geom_passes,
            geom,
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
        })
    }

    /// The scene geometry (head, guides, layout).
    pub fn geometry(&self) -> &SceneGeometry {
        &self.geometry
    }

    /// Simulates `seconds` with the head still, in 0.1 s frames, without rendering.
    pub fn settle(&mut self, seconds: f64) -> anyhow::Result<()> {
        let mut left = seconds;
        while left > 1e-9 {
            let dt = left.min(0.1);
            left -= dt;
            let pose = self.pose;
            let sim = &mut self.sim;
            let mut result = Ok(());
            self.ctx.submit_and_wait(|cmd| {
                result = sim.record_frame(cmd, dt, pose).map(|_| ());
                Ok(())
            })?;
            result.context("settling the hair")?;
        }
        self.graph
            .set_last(self.ids.positions, AccessType::ComputeShaderWrite);
        self.update_sphere_from_gpu()?;
        Ok(())
    }

    fn update_sphere_from_gpu(&mut self) -> anyhow::Result<()> {
        let positions: Vec<[f32; 4]> = self.sim.download_positions().context("reading guide positions")?;
        let points: Vec<Vec3> = positions.iter().map(|p| Vec3::new(p[0], p[1], p[2])).collect();
        self.sphere = BoundingSphere::from_points(&points, SPHERE_PAD_M);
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
            ..FrameLighting::default()
        }
    }

    /// Advances the scene by `dt_s` (head motion from the preset) and renders one frame; waits
    /// for it. Returns the per-pass GPU timings.
    pub fn frame(&mut self, dt_s: f64) -> anyhow::Result<Vec<PassTiming>> {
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
        let shadows = &self.scene.shadows;
        let settings = OsmSettings {
            slices: shadows.slices as usize,
            map_size: shadows.map_size as usize,
            kappa_per_m: if shadows.enabled { shadows.kappa_per_m } else { 0.0 },
            z_bias_m: shadows.z_bias_m,
            strand_radius_m: self.scene.material.strand_width_m * 0.5,
        };
        let light = Light::Directional {
            toward_light: lighting.toward_light,
        };
        let osm_u = osm_uniforms(&light, &self.sphere, &settings).context("opacity-map light frame")?;
        self.osm.write_uniforms(&osm_u)?;

        let mut result: anyhow::Result<()> = Ok(());
        let ctx = Arc::clone(&self.ctx);
        ctx.submit_and_wait(|cmd| {
            result = self.record(cmd, dt_s);
            Ok(())
        })?;
        result?;
        self.update_sphere_from_readback()?;
        Ok(self.profiler.resolve(0)?)
    }

    fn update_sphere_from_readback(&mut self) -> anyhow::Result<()> {
        if self.graph.ran().contains(&"guide bounds") {
            let positions: Vec<[f32; 4]> = self.bounds_readback.read_pod()?;
            let points: Vec<Vec3> = positions.iter().map(|p| Vec3::new(p[0], p[1], p[2])).collect();
            self.sphere = BoundingSphere::from_points(&points, SPHERE_PAD_M);
        }
        Ok(())
    }

    fn record(&mut self, cmd: vk::CommandBuffer, dt_s: f64) -> anyhow::Result<()> {
        let ctx = Arc::clone(&self.ctx);
        let ids = &self.ids;
        let g = &mut self.graph;
        g.begin_frame();
        self.profiler.begin_frame(cmd, 0);
        let prof = &mut self.profiler;

        // 1. Simulation.
        let mut sim_result = Ok(());
        if self.scene.sim.enabled {
            let (sim, pose) = (&mut self.sim, self.pose);
            g.pass(
                &ctx,
                cmd,
                Some(prof),
                "sim",
                &[access(ids.positions, AccessType::ComputeShaderWrite)],
                |cmd| {
                    sim_result = sim.record_frame(cmd, dt_s, pose).map(|_| ());
                },
            );
        } else {
            g.skip("sim", "simulation switched off");
        }
        sim_result.context("simulation")?;

        // 2-3. Geometry.
        let (geom_passes, geom, positions) =
            (&self.geom_passes, &self.geom, self.sim.positions_buffer().raw());
        g.pass(
            &ctx,
            cmd,
            Some(prof),
            hair_geom::gpu::TESSELLATE_SCOPE,
            &[
                access(ids.positions, AccessType::ComputeShaderReadOther),
                overwrite(ids.smooth, AccessType::ComputeShaderWrite),
            ],
            |cmd| geom_passes.tessellate.record(cmd, positions, geom),
        );
        g.pass(
            &ctx,
            cmd,
            Some(prof),
            hair_geom::gpu::INTERPOLATE_SCOPE,
            &[
                access(ids.smooth, AccessType::ComputeShaderReadOther),
                access(ids.hair_params, AccessType::ComputeShaderReadOther),
                overwrite(ids.vertices, AccessType::ComputeShaderWrite),
            ],
            |cmd| geom_passes.interpolate.record(cmd, geom),
        );
        // Guide positions for next frame's opacity-map bounds (a 85 KB copy).
        let (src, dst, bytes) = (positions, self.bounds_readback.raw(), self.bounds_readback.size());
        g.pass(
            &ctx,
            cmd,
            Some(prof),
            "guide bounds",
            &[
                access(ids.positions, AccessType::TransferRead),
                overwrite(ids.bounds, AccessType::TransferWrite),
            ],
            |cmd| {
                // SAFETY: both buffers are live and `bytes` long; cmd is recording.
                unsafe {
                    ctx.device()
                        .cmd_copy_buffer(cmd, src, dst, &[vk::BufferCopy::default().size(bytes)])
                };
            },
        );
        g.pass(
            &ctx,
            cmd,
            None,
            "host read bounds",
            &[access(ids.bounds, AccessType::HostRead)],
            |_| {},
        );

        // 4. Lookup tables, only when the material changed.
        if self.luts.needs_rebuild(&self.material) {
            let (lut_pass, luts, material) = (&self.lut_pass, &mut self.luts, &self.material);
            let mut r = Ok(false);
            g.pass(&ctx, cmd, Some(prof), "marschner luts", &[], |cmd| {
                r = lut_pass.record_if_changed(&ctx, cmd, luts, material);
            });
            r.context("lookup tables")?;
        } else {
            g.skip("marschner luts", "material unchanged");
        }

        // 5. Opacity maps (head occluder + hair slices).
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
        if self.scene.shadows.enabled {
            let (osm_pass, osm) = (&self.osm_pass, &self.osm);
            let prev = if g.log().iter().any(|_| true) && self.time_s > 0.0 && osm.uniforms().is_some() {
                AccessType::FragmentShaderReadSampledImage
            } else {
                AccessType::Nothing
            };
            g.pass(
                &ctx,
                cmd,
                Some(prof),
                "opacity maps",
                &[
                    access(ids.vertices, AccessType::VertexBuffer),
                    access(ids.hair_indices, AccessType::IndexBuffer),
                    access(ids.head_vertices, AccessType::VertexBuffer),
                ],
                |cmd| {
                    osm_pass.record(
                        &ctx,
                        cmd,
                        osm,
                        &hair_draw,
                        Some(&occluder),
                        prev,
                        AccessType::FragmentShaderReadSampledImage,
                    )
                },
            );
        } else {
            g.skip("opacity maps", "shadows switched off");
        }

        // 6. Main pass: head then hair.
        let variant = HairVariant {
            shadows: self.scene.shadows.enabled,
            shading: if self.scene.material.shading == "analytic" {
                ShadingMode::Analytic
            } else {
                ShadingMode::Lut
            },
            lut_variant: self.luts.variant(),
        };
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
        g.pass(
            &ctx,
            cmd,
            Some(prof),
            "main",
            &[
                overwrite(ids.color, AccessType::ColorAttachmentReadWrite),
                overwrite(ids.depth, AccessType::DepthAttachmentWrite),
                access(ids.vertices, AccessType::VertexBuffer),
                access(ids.head_vertices, AccessType::VertexBuffer),
            ],
            |cmd| {
                draw_result = record_main(&ctx, cmd, color, depth, width, height, |cmd| {
                    ctx.cmd_begin_label(cmd, "head");
                    head_pass.record(cmd, variant.shadows, &head)?;
                    ctx.cmd_end_label(cmd);
                    ctx.cmd_begin_label(cmd, "hair");
                    hair_pass.record(cmd, variant, &hair)?;
                    ctx.cmd_end_label(cmd);
                    Ok(())
                });
            },
        );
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

    /// The frame graph's log of the last frame.
    pub fn graph(&self) -> &FrameGraph {
        &self.graph
    }

    /// Image size.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }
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
    let color_att = [vk::RenderingAttachmentInfo::default()
        .image_view(color.view())
        .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
        .load_op(vk::AttachmentLoadOp::CLEAR)
        .store_op(vk::AttachmentStoreOp::STORE)
        .clear_value(vk::ClearValue {
            color: vk::ClearColorValue { float32: BACKGROUND },
        })];
    let depth_att = vk::RenderingAttachmentInfo::default()
        .image_view(depth.view())
        .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
        .load_op(vk::AttachmentLoadOp::CLEAR)
        .store_op(vk::AttachmentStoreOp::DONT_CARE)
        .clear_value(vk::ClearValue {
            depth_stencil: vk::ClearDepthStencilValue {
                depth: 1.0,
                stencil: 0,
            },
        });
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
