//! The Marschner lookup tables (hair-render): M and N rebuilt from the material, and the
//! dual-scattering table written from the host when the scene uses it.

use super::{FrameInputs, FramePass};
use crate::renderer::plan::{Need, Plan};
use crate::renderer::{Renderer, PASS_LUTS};
use anyhow::Context as _;
use hair_render::marschner::gpu_pass::MarschnerLutPass;
use vk_core::graph::{overwrite, Use};
use vk_core::vk;

/// See the module docs.
pub(super) struct Luts;

impl FramePass for Luts {
    fn name(&self) -> &'static str {
        PASS_LUTS
    }

    fn plan(&self, r: &mut Renderer, _: &Plan) -> anyhow::Result<Need> {
        // The dual-scattering table is host-written (no pass of its own): before recording,
        // while no frame reads it.
        if r.scene.material.dual_scattering {
            r.luts
                .update_dual_table(&r.material)
                .context("dual-scattering table")?;
        }
        let need = Need::forced_or(r.force_all, || {
            if !r.luts.needs_rebuild(&r.material) {
                Need::Skip("material unchanged".into())
            } else if r.luts.built_params().is_some() {
                Need::Run("material changed".into())
            } else {
                Need::Run("first build".into())
            }
        });
        if need.runs() {
            r.lut_generation += 1;
        }
        Ok(need)
    }

    fn uses(&self, r: &Renderer, _: &FrameInputs) -> Vec<Use> {
        // Every texel is rewritten: the old contents are dropped.
        r.ids
            .luts
            .iter()
            .map(|id| overwrite(*id, MarschnerLutPass::TABLES_ACCESS))
            .collect()
    }

    fn record(&self, r: &mut Renderer, cmd: vk::CommandBuffer, _: &FrameInputs) -> anyhow::Result<()> {
        let luts = &mut r.luts;
        let gpu = r
            .material
            .to_gpu(luts.m_size(), luts.n_size(), luts.variant())
            .context("lookup tables")?;
        r.lut_pass.record(cmd, luts, &gpu).context("lookup tables")?;
        luts.mark_built(&r.material);
        Ok(())
    }
}
