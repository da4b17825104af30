//! The opacity shadow maps (hair-render): for deep planes the first-hair-depth pre-pass, then
//! the build: the head as occluder and the hair lines into the slice targets.

use super::{FrameInputs, FramePass};
use crate::renderer::plan::{Need, Plan};
use crate::renderer::{pose_matrix, Renderer, PASS_OSM, PASS_OSM_FIRST_DEPTH};
use hair_render::shadow::gpu::{HairDraw, OccluderDraw, OsmBuildPass};
use vk_core::graph::{access, overwrite, Use};
use vk_core::vk;

/// The hair lines as the build draws them.
fn hair_draw(r: &Renderer) -> HairDraw {
    HairDraw {
        vertex_buffer: r.geom.vertices().raw(),
        index_buffer: r.hair_indices.raw(),
        index_count: r.hair_index_count,
    }
}

/// Deep planes: the first hair depth per texel, before the slices.
pub(super) struct FirstDepth;

impl FramePass for FirstDepth {
    fn name(&self) -> &'static str {
        PASS_OSM_FIRST_DEPTH
    }

    fn need(&self, r: &Renderer, plan: &Plan) -> Need {
        match &plan.osm {
            Need::Run(why) if r.osm.is_deep() => Need::Run(why.clone()),
            Need::Run(_) => Need::Skip("uniform planes".into()),
            skip => skip.clone(),
        }
    }

    fn uses(&self, r: &Renderer, _: &FrameInputs) -> Vec<Use> {
        let mut uses = vec![
            access(r.ids.vertices, OsmBuildPass::VERTICES_ACCESS),
            access(r.ids.hair_indices, OsmBuildPass::INDICES_ACCESS),
        ];
        uses.extend(
            r.ids
                .osm_first
                .iter()
                .zip(&r.osm.first_depth_targets())
                .map(|(id, t)| overwrite(*id, t.access)),
        );
        uses
    }

    fn record(&self, r: &mut Renderer, cmd: vk::CommandBuffer, _: &FrameInputs) -> anyhow::Result<()> {
        r.osm_pass.record_first_depth(&r.ctx, cmd, &r.osm, &hair_draw(r));
        Ok(())
    }
}

/// The slices and the occluder.
pub(super) struct Build;

impl FramePass for Build {
    fn name(&self) -> &'static str {
        PASS_OSM
    }

    fn need(&self, _: &Renderer, plan: &Plan) -> Need {
        plan.osm.clone()
    }

    fn uses(&self, r: &Renderer, _: &FrameInputs) -> Vec<Use> {
        let mut uses = vec![
            access(r.ids.vertices, OsmBuildPass::VERTICES_ACCESS),
            access(r.ids.hair_indices, OsmBuildPass::INDICES_ACCESS),
            access(r.ids.head_vertices, OsmBuildPass::VERTICES_ACCESS),
            access(r.ids.osm_first[0], OsmBuildPass::FIRST_DEPTH_READ_ACCESS),
        ];
        // Cleared and redrawn: the old contents are dropped.
        uses.extend(
            r.ids
                .osm
                .iter()
                .zip(&r.osm.build_targets())
                .map(|(id, t)| overwrite(*id, t.access)),
        );
        uses
    }

    fn record(&self, r: &mut Renderer, cmd: vk::CommandBuffer, _: &FrameInputs) -> anyhow::Result<()> {
        let occluder = OccluderDraw {
            vertex_buffer: r.head_vertices.raw(),
            index_buffer: r.head_indices.raw(),
            index_count: r.head_index_count,
            model_to_world: pose_matrix(&r.pose),
        };
        r.osm_pass
            .record_draws(&r.ctx, cmd, &r.osm, &hair_draw(r), Some(&occluder));
        Ok(())
    }
}
