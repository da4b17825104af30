//! Recording a planned frame through the frame graph: each pass's reads and writes beside its
//! record call, so the graph places every barrier.

use super::*;

impl Renderer {
    /// Records the planned frame into `cmd`; the main pass draws into `targets` when given, else
    /// into the renderer's own colour and depth images.
    pub(super) fn record(
        &mut self,
        cmd: vk::CommandBuffer,
        dt_s: f64,
        plan: &Plan,
        targets: Option<&FrameTargets>,
    ) -> anyhow::Result<()> {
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
        let (color_id, depth_id, color_view, depth_view) = match targets {
            Some(t) => (ids.caller_color, ids.caller_depth, t.color_view, t.depth_view),
            None => (ids.color, ids.depth, self.color.view(), self.depth.view()),
        };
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
            overwrite(color_id, AccessType::ColorAttachmentReadWrite),
            overwrite(depth_id, AccessType::DepthAttachmentWrite),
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
            draw_result = record_main(&ctx, cmd, color_view, depth_view, width, height, |cmd| {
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
}

fn record_main(
    ctx: &Context,
    cmd: vk::CommandBuffer,
    color_view: vk::ImageView,
    depth_view: vk::ImageView,
    width: u32,
    height: u32,
    draw: impl FnOnce(vk::CommandBuffer) -> vk_core::Result<()>,
) -> vk_core::Result<()> {
    let color_att = [vk_core::rendering::cleared_colour(color_view, BACKGROUND)];
    let depth_att = vk_core::rendering::cleared_depth(depth_view);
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
