//! One frame from the host's side: plan, record (into the renderer's own command buffer, the
//! caller's, or one submission per pass), submit, and the read-back after it.

use super::*;

/// The frame clock and how this frame is run.
pub(super) struct FrameState {
    /// The head motion preset (`None`: the head stays still).
    pub(super) motion: Option<SceneId>,
    /// Seconds of frames so far (the motion preset's clock).
    pub(super) time_s: f64,
    /// This frame's head pose.
    pub(super) head_pose: HeadPose,
    /// The frame [`Renderer::record_frame`] recorded and [`Renderer::finish_frame`] has not
    /// finished yet.
    pub(super) pending: Option<Plan>,
    /// This frame draws into the caller's targets (the main pass always runs then: they are
    /// not known to hold the last image).
    pub(super) into_caller_targets: bool,
    /// The debug switches ([`Renderer::set_debug_options`]).
    pub(super) debug: DebugOptions,
}

impl FrameState {
    /// The first frame's state for the head motion `motion`.
    pub(super) fn new(motion: Option<SceneId>) -> Self {
        Self {
            motion,
            time_s: 0.0,
            head_pose: HeadPose::IDENTITY,
            pending: None,
            into_caller_targets: false,
            debug: DebugOptions::default(),
        }
    }
}

impl Renderer {
    /// Plans, records, submits and waits for one frame `dt_s` after the last into the
    /// renderer's own colour target ([`Self::read_pixels`], [`Self::color_target`]); returns
    /// the GPU time of each pass that ran.
    pub fn frame(&mut self, dt_s: f64) -> EngineResult<Vec<PassTiming>> {
        (|| -> anyhow::Result<Vec<PassTiming>> {
            let plan = self.prepare_own_frame(dt_s)?;
            let mut result: anyhow::Result<()> = Ok(());
            let ctx = Arc::clone(&self.ctx);
            ctx.submit_and_wait(|cmd| {
                result = self.record(cmd, dt_s, &plan, None);
                Ok(())
            })?;
            result?;
            self.complete_frame(&plan)
        })()
        .classified()
    }

    /// [`Self::frame`] with every pass in its own submission behind a fence: per-pass costs to
    /// trust on any device (lavapipe's timestamps place compute work between the wrong
    /// scopes when passes share a command buffer), at the price of no overlap between passes.
    /// Returns each pass that ran with its wall-clock and GPU time.
    pub fn frame_isolated(&mut self, dt_s: f64) -> EngineResult<Vec<IsolatedPass>> {
        (|| -> anyhow::Result<Vec<IsolatedPass>> {
            let plan = self.prepare_own_frame(dt_s)?;
            let passes = self.record_isolated(dt_s, &plan)?;
            self.complete_frame(&plan)?;
            Ok(passes)
        })()
        .classified()
    }

    /// The plan of a frame into the renderer's own targets (none recorded for a caller's may be
    /// pending).
    fn prepare_own_frame(&mut self, dt_s: f64) -> anyhow::Result<Plan> {
        anyhow::ensure!(
            self.frame.pending.is_none(),
            "a frame from record_frame is not finished: call finish_frame after its submission"
        );
        self.frame.into_caller_targets = false;
        self.prepare_frame(dt_s, None)
    }

    /// Embedding: plans the frame `dt_s` after the last and records it into the caller's
    /// command buffer `cmd` (recording, outside any rendering scope), drawing into the caller's
    /// `targets`. Every barrier the frame needs is in `cmd`, including the transitions of the
    /// targets from their `*_last` accesses; afterwards they are in the returned accesses. The
    /// caller submits `cmd` to the context's queue and, once that submission has completed,
    /// calls [`Self::finish_frame`] before the next frame (the renderer writes host-visible
    /// buffers while planning, so one frame is in flight at a time).
    pub fn record_frame(
        &mut self,
        cmd: vk::CommandBuffer,
        dt_s: f64,
        targets: &FrameTargets,
    ) -> EngineResult<RecordedFrame> {
        (|| -> anyhow::Result<RecordedFrame> {
            anyhow::ensure!(
                self.frame.pending.is_none(),
                "the last recorded frame is not finished: call finish_frame after its submission"
            );
            self.frame.into_caller_targets = true;
            // The caller's targets have the shape of the renderer's own: one level, one layer.
            self.targets.import_caller(&mut self.graph, targets);
            let plan = self.prepare_frame(dt_s, Some(*targets))?;
            self.record(cmd, dt_s, &plan, Some(targets))?;
            self.frame.pending = Some(plan);
            let passes = self
                .graph
                .log()
                .iter()
                .map(|p| match &p.status {
                    vk_core::graph::PassStatus::Ran => PassReport {
                        name: p.name.clone(),
                        ran: true,
                        why: p.why.clone().unwrap_or_default(),
                    },
                    vk_core::graph::PassStatus::Skipped(why) => PassReport {
                        name: p.name.clone(),
                        ran: false,
                        why: why.clone(),
                    },
                })
                .collect();
            Ok(RecordedFrame {
                passes,
                color_access: self.caller_colour_access(),
                depth_access: AccessType::DepthAttachmentWrite,
            })
        })()
        .classified()
    }

    /// Embedding: finishes the frame [`Self::record_frame`] recorded, once the caller's
    /// submission of it has completed: reads back the guide bounds (rest detection, the
    /// opacity maps' sphere) and returns the GPU time of each pass that ran.
    pub fn finish_frame(&mut self) -> EngineResult<Vec<PassTiming>> {
        (|| -> anyhow::Result<Vec<PassTiming>> {
            let plan = self
                .frame
                .pending
                .take()
                .context("finish_frame without a recorded frame (call record_frame first)")?;
            self.complete_frame(&plan)
        })()
        .classified()
    }

    /// What the graph last left `target` in (a read-back or a caller orders against it): for
    /// the colour target the main pass's attachment write, or a debug view's copy into it.
    pub(super) fn target_access(&self, target: impl Into<vk_core::graph::Target>) -> AccessType {
        // Several reads share one layout, and none has written since: any of them will do.
        self.graph
            .last_access(target)
            .first()
            .copied()
            .unwrap_or(AccessType::Nothing)
    }

    /// [`Self::target_access`] of the caller's colour target.
    fn caller_colour_access(&self) -> AccessType {
        match self.targets.caller() {
            Some([colour, _]) => self.target_access(colour),
            None => AccessType::Nothing,
        }
    }

    /// The host side of a frame before recording: the clock and head pose, the uniform blocks
    /// and the plan.
    fn prepare_frame(&mut self, dt_s: f64, targets: Option<FrameTargets>) -> anyhow::Result<Plan> {
        self.sync_resources()?;
        self.frame.time_s += dt_s.max(0.0);
        if let Some(m) = self.frame.motion {
            self.frame.head_pose = m.head_pose(self.frame.time_s + hair_sim::scenes::MOTION_START_S);
        }
        let lighting = self.lighting();
        let camera = self.camera();
        let mut uniforms = FrameUniforms::new(
            &camera,
            self.targets.width,
            self.targets.height,
            pose_matrix(&self.frame.head_pose),
            &lighting,
        );
        uniforms.lod = self.plan_level_of_detail(&camera, &lighting)?;
        self.main.frame_ubo.write_pod(&[uniforms])?;
        let variant = self.tables.luts.variant();
        let gpu_material =
            self.tables
                .material
                .to_gpu(self.tables.luts.m_size(), self.tables.luts.n_size(), variant)?;
        self.tables.ubo.write_pod(&[gpu_material])?;
        let inputs = PlanInputs {
            camera,
            toward_light: lighting.toward_light,
            frame: uniforms,
            material: gpu_material,
        };
        self.plan(inputs, dt_s, targets)
    }

    /// The host side of a frame after its submission completed: the read-back and timings.
    fn complete_frame(&mut self, plan: &Plan) -> anyhow::Result<Vec<PassTiming>> {
        if plan.runs(PASS_GUIDE_BOUNDS) {
            let positions: Vec<[f32; 4]> = self.sim.bounds_readback.read_pod()?;
            self.update_sphere(&positions);
            if plan.runs(PASS_SIM) {
                self.sim.rest.observe(positions, self.sim.simulated_s);
            }
        }
        let profiler = self.profiler.as_mut().context("the profiler is in use")?;
        Ok(profiler.resolve(0)?)
    }

    /// The opacity maps' sphere after a read-back: kept while it holds the hair with the full
    /// pad (see [`SPHERE_KEEP_TOL_M`]) and is not looser than a fresh one by more than a pad.
    fn update_sphere(&mut self, positions: &[[f32; 4]]) {
        let points = points_of(positions);
        let tight = BoundingSphere::from_points(&points, 0.0);
        let old = self.shadows.sphere;
        let holds = old.center.distance(tight.center) + tight.radius_m + SPHERE_PAD_M
            <= old.radius_m + SPHERE_KEEP_TOL_M;
        let snug = old.radius_m <= tight.radius_m + 2.0 * SPHERE_PAD_M;
        if !(holds && snug) {
            self.shadows.sphere = BoundingSphere::from_points(&points, SPHERE_PAD_M);
        }
    }
}

/// The view camera of `scene` (what the renderer draws from; the path tracer uses it too).
pub fn scene_camera(scene: &Scene) -> Camera {
    let c = &scene.camera;
    let mut cam = Camera::orbit(
        Vec3::from_array(c.target_m),
        c.distance_m,
        c.yaw_deg.to_radians(),
        c.pitch_deg.to_radians(),
    );
    cam.fov_y_rad = c.fov_y_deg.to_radians();
    // A camera far away (a head a tenth of the screen high is 11 m off at 30 degrees) still
    // sees the groom: the far plane stays 5 m behind the target at least.
    cam.far_m = cam.far_m.max(c.distance_m + 5.0);
    cam
}

/// The frame lighting of `scene`: key light, ambient, film and the hair and skin colours.
pub fn scene_lighting(scene: &Scene) -> FrameLighting {
    let l = &scene.light;
    FrameLighting {
        toward_light: Vec3::from_array(l.toward).normalize(),
        light_radiance: Vec3::from_array(l.radiance),
        ambient: Vec3::from_array(l.ambient),
        exposure: l.exposure,
        strand_width_m: scene.material.strand_width_m,
        hair_ambient: hair_ambient_colour(&scene.material.absorption),
        multiple_scattering: scene.material.multiple_scattering,
        strands_per_optical_depth: hair_render::frame_uniforms::strands_per_optical_depth(
            scene.shadows.kappa_per_m,
            scene.material.strand_width_m,
        ),
        ..FrameLighting::default()
    }
}
