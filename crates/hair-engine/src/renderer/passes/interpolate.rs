//! Interpolation (hair-geom): 3 smooth guides per render hair into the render vertices; with
//! culling, only the hairs the visibility flags ask for.

use super::{FrameInputs, FramePass};
use crate::renderer::cull::{self, Frustum, HairWritten};
use crate::renderer::plan::{Need, Plan};
use crate::renderer::{Renderer, PASS_INTERPOLATE, PASS_SIM, PASS_TESSELLATE, SPHERE_PAD_M};
use glam::{DVec3, Vec3};
use hair_geom::gpu::InterpolatePass;
use hair_render::camera::Camera;
use vk_core::graph::{access, overwrite, Use};
use vk_core::pipeline::Bound;
use vk_core::vk;

/// See the module docs.
pub(super) struct Interpolate;

impl FramePass for Interpolate {
    fn name(&self) -> &'static str {
        PASS_INTERPOLATE
    }

    fn plan(&self, r: &mut Renderer, plan: &Plan) -> anyhow::Result<Need> {
        let need = if r.force_all {
            r.written.fill(HairWritten::Current);
            r.culled = 0;
            r.culled_interpolation = false;
            Need::Run("forced (every hair, no culling)".into())
        } else {
            let inputs = &plan.inputs;
            let shadows = r.scene.shadows.enabled;
            let visible = visible_hairs(
                r,
                &inputs.camera,
                inputs.toward_light,
                plan.runs(PASS_SIM),
                shadows,
            );
            r.culled = visible.iter().filter(|&&v| !v).count();
            let work =
                cull::interpolation_flags(&visible, &mut r.written, plan.runs(PASS_TESSELLATE), &mut r.flags);
            r.culled_interpolation = true;
            let (culled, hairs) = (r.culled, r.flags.len());
            if work > 0 {
                r.visibility.write_pod(&r.flags)?;
                Need::Run(format!("{work} hairs to write ({culled} of {hairs} culled)"))
            } else {
                Need::Skip(format!(
                    "no hair to write: guides and visibility unchanged ({culled} of {hairs} culled)"
                ))
            }
        };
        if need.runs() {
            r.vertex_generation += 1;
        }
        Ok(need)
    }

    fn uses(&self, r: &Renderer, _: &FrameInputs) -> Vec<Use> {
        vec![
            access(r.ids.smooth, InterpolatePass::SMOOTH_ACCESS),
            access(r.ids.hair_params, InterpolatePass::HAIR_PARAMS_ACCESS),
            overwrite(r.ids.vertices, InterpolatePass::VERTICES_ACCESS),
        ]
    }

    fn record(&self, r: &mut Renderer, cmd: vk::CommandBuffer, _: &FrameInputs) -> anyhow::Result<()> {
        let geom = &r.geom;
        if r.culled_interpolation {
            let push = geom.counts().interpolate_push();
            r.interpolate_culled.dispatch_linear(
                cmd,
                &[
                    Bound::Buffer(geom.smooth().raw()),
                    Bound::Buffer(geom.hair_params().raw()),
                    Bound::Buffer(geom.vertices().raw()),
                    Bound::Buffer(r.visibility.raw()),
                ],
                bytemuck::bytes_of(&push),
                push.group_count(),
            );
        } else {
            r.geom_passes.interpolate.record(cmd, geom);
        }
        Ok(())
    }
}

/// The view-frustum test of every render hair (see `renderer/cull.rs`).
fn visible_hairs(
    r: &Renderer,
    camera: &Camera,
    toward_light: Vec3,
    sim_runs: bool,
    shadows: bool,
) -> Vec<bool> {
    let hairs = &r.geometry.layout.hairs;
    let Some(positions) = r.rest.positions() else {
        return vec![true; hairs.len()];
    };
    // The sphere comes from the guides as last read back; when the simulation runs this frame
    // they move on: by about the last frame's displacement (doubled), the opacity maps'
    // one-frame pad, and the head's own motion carried to the farthest guide vertex.
    let motion_pad = if sim_runs {
        let last_disp = r.rest.last().map_or(0.0, |m| m.max_speed_mps * r.simulated_s);
        let from = r.sim.clock().pose();
        let reach = positions
            .iter()
            .map(|p| (DVec3::new(p[0].into(), p[1].into(), p[2].into()) - from.translation_m).length())
            .fold(0.0f64, f64::max);
        let turn = (r.pose.rotation * from.rotation.inverse()).to_axis_angle().1;
        let turn = if turn > std::f64::consts::PI {
            std::f64::consts::TAU - turn
        } else {
            turn
        };
        let head = (r.pose.translation_m - from.translation_m).length() + turn.abs() * reach;
        (2.0 * last_disp + head) as f32 + SPHERE_PAD_M
    } else {
        0.0
    };
    let bounds = cull::triangle_bounds(positions, r.geometry.guides.vertices_per_guide, hairs, motion_pad);
    let aspect = r.width as f32 / r.height.max(1) as f32;
    let frustum = Frustum::new(
        camera.view_proj(aspect),
        camera.eye_m,
        camera.pixel_size_m(1.0, r.height),
    );
    let sweep = if shadows {
        -toward_light * (2.0 * r.sphere.radius_m)
    } else {
        Vec3::ZERO
    };
    cull::visible_hairs(hairs, &bounds, &frustum, sweep)
}
