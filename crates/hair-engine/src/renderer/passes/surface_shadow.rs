//! The character's own shadow (hair-render `surface::shadow_map`): every surface's depth seen
//! from the key light, over the character's bounding sphere. Redrawn only when the light or
//! the head moved.

use super::{FrameInputs, FramePass};
use crate::renderer::plan::{Need, Plan};
use crate::renderer::{pose_matrix, Renderer, PASS_SURFACE_SHADOW};
use hair_render::surface::shadow_map::{SurfaceShadowFrame, SurfaceShadowMap, SurfaceShadowPass};
use vk_core::graph::{access, overwrite, PassScope, Use};

/// See the module docs.
pub(super) struct SurfaceShadow;

impl FramePass for SurfaceShadow {
    fn name(&self) -> &'static str {
        PASS_SURFACE_SHADOW
    }

    fn plan(&self, r: &mut Renderer, plan: &Plan) -> anyhow::Result<Need> {
        let head_model = pose_matrix(&r.frame.head_pose);
        let c = &mut r.main.character;
        let (centre, radius) = c.sphere;
        c.shadow_frame = SurfaceShadowFrame::new(
            head_model.transform_point3(centre),
            radius,
            plan.inputs.toward_light,
        );
        let key = c.shadow_frame.world_to_clip * head_model;
        Ok(if !r.scene.shadows.enabled {
            Need::Skip("shadows switched off".into())
        } else if r.frame.debug.force_all {
            Need::Run("forced".into())
        } else {
            match c.shadow_drawn {
                None => Need::Run("first frame".into()),
                Some(drawn) if drawn == key => Need::Skip("light and head unchanged".into()),
                Some(_) => Need::Run("light or head moved".into()),
            }
        })
    }

    fn uses(&self, r: &Renderer, _: &FrameInputs) -> Vec<Use> {
        let c = &r.main.character;
        vec![
            access(&c.vertices, SurfaceShadowPass::VERTICES_ACCESS),
            access(&c.indices, vk_core::access::AccessType::IndexBuffer),
            overwrite(c.shadow_map.image(), SurfaceShadowMap::DEPTH_ACCESS),
        ]
    }

    fn record(&self, r: &mut Renderer, scope: &mut PassScope<'_>, _: &FrameInputs) -> anyhow::Result<()> {
        let head_model = pose_matrix(&r.frame.head_pose);
        let c = &mut r.main.character;
        scope.image(c.shadow_map.image());
        let buffers = (scope.buffer(&c.vertices), scope.buffer(&c.indices), c.index_count);
        c.shadow_pass
            .record(scope.cmd(), &c.shadow_map, buffers, head_model, &c.shadow_frame);
        c.shadow_drawn = Some(c.shadow_frame.world_to_clip * head_model);
        Ok(())
    }
}
