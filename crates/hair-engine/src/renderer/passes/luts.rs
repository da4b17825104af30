//! The material's tables (hair-render): the Marschner lookup tables M and N, and, when the
//! scene shades with dual scattering, its table, all built on the GPU from the material and
//! only when it changed.

use super::{FrameInputs, FramePass};
use crate::renderer::plan::{Need, Plan};
use crate::renderer::{Renderer, PASS_LUTS};
use anyhow::Context as _;
use hair_render::marschner::dual_scattering_gpu::DualScatteringBuild;
use hair_render::marschner::gpu_pass::MarschnerLutPass;
use vk_core::graph::{overwrite, Use};
use vk_core::vk;

/// See the module docs.
pub(super) struct Luts;

/// Whether the frame needs the dual-scattering table and it holds another material's.
fn dual_stale(r: &Renderer) -> bool {
    r.scene.material.dual_scattering && r.luts.dual_needs_build(&r.material)
}

impl FramePass for Luts {
    fn name(&self) -> &'static str {
        PASS_LUTS
    }

    fn plan(&self, r: &mut Renderer, _: &Plan) -> anyhow::Result<Need> {
        let need = Need::forced_or(r.force_all, || {
            if r.luts.built_params().is_none() {
                Need::Run("first build".into())
            } else if r.luts.needs_rebuild(&r.material) {
                Need::Run("material changed".into())
            } else if dual_stale(r) {
                Need::Run("dual scattering switched on".into())
            } else {
                Need::Skip("material unchanged".into())
            }
        });
        if need.runs() {
            r.lut_generation += 1;
        }
        Ok(need)
    }

    fn uses(&self, r: &Renderer, _: &FrameInputs) -> Vec<Use> {
        // Every texel is rewritten: the old contents are dropped.
        let mut uses: Vec<Use> = r
            .ids
            .luts
            .iter()
            .map(|id| overwrite(*id, MarschnerLutPass::TABLES_ACCESS))
            .collect();
        if r.scene.material.dual_scattering {
            uses.push(overwrite(r.ids.dual_table, DualScatteringBuild::TABLE_ACCESS));
        }
        uses
    }

    fn record(&self, r: &mut Renderer, cmd: vk::CommandBuffer, _: &FrameInputs) -> anyhow::Result<()> {
        let luts = &mut r.luts;
        let gpu = r
            .material
            .to_gpu(luts.m_size(), luts.n_size(), luts.variant())
            .context("lookup tables")?;
        r.lut_pass.record(cmd, luts, &gpu).context("lookup tables")?;
        luts.mark_built(&r.material);
        if r.scene.material.dual_scattering {
            r.dual_build.record(&r.ctx, cmd, luts, &gpu, &r.material);
        }
        Ok(())
    }
}
