//! Interpolation (hair-geom): 3 smooth guides per render hair into the render vertices; with
//! culling, only the hairs the visibility flags ask for.

use super::{FrameInputs, FramePass};
use crate::renderer::plan::{Need, Plan};
use crate::renderer::{Renderer, PASS_INTERPOLATE};
use hair_geom::gpu::InterpolatePass;
use vk_core::graph::{access, overwrite, Use};
use vk_core::pipeline::Bound;
use vk_core::vk;

/// See the module docs.
pub(super) struct Interpolate;

impl FramePass for Interpolate {
    fn name(&self) -> &'static str {
        PASS_INTERPOLATE
    }

    fn need(&self, _: &Renderer, plan: &Plan) -> Need {
        plan.interpolate.clone()
    }

    fn uses(&self, r: &Renderer, _: &FrameInputs) -> Vec<Use> {
        vec![
            access(r.ids.smooth, InterpolatePass::SMOOTH_ACCESS),
            access(r.ids.hair_params, InterpolatePass::HAIR_PARAMS_ACCESS),
            overwrite(r.ids.vertices, InterpolatePass::VERTICES_ACCESS),
        ]
    }

    fn record(&self, r: &mut Renderer, cmd: vk::CommandBuffer, f: &FrameInputs) -> anyhow::Result<()> {
        let geom = &r.geom;
        if f.plan.culled_interpolation {
            let push = geom.counts().interpolate_push();
            r.interpolate_culled.dispatch(
                cmd,
                &[
                    Bound::Buffer(geom.smooth().raw()),
                    Bound::Buffer(geom.hair_params().raw()),
                    Bound::Buffer(geom.vertices().raw()),
                    Bound::Buffer(r.visibility.raw()),
                ],
                bytemuck::bytes_of(&push),
                [push.group_count(), 1, 1],
            );
        } else {
            r.geom_passes.interpolate.record(cmd, geom);
        }
        Ok(())
    }
}
