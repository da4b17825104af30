//! The material's tables (hair-render): the Marschner lookup tables M and N, and, when the
//! scene shades with dual scattering, its table, all built on the GPU from the material and
//! only when it changed.

use super::{FrameInputs, FramePass};
use crate::renderer::params::{lut_variant_of, material_params};
use crate::renderer::plan::{Need, Plan};
use crate::renderer::{Renderer, PASS_LUTS};
use crate::scene::Scene;
use anyhow::Context as _;
use hair_render::marschner::dual_scattering_gpu::DualScatteringBuild;
use hair_render::marschner::gpu::MarschnerGpuParams;
use hair_render::marschner::gpu_pass::{MarschnerLutPass, MarschnerLuts};
use hair_render::marschner::params::MarschnerParams;
use std::sync::Arc;
use vk_core::graph::{overwrite, PassScope, Use};
use vk_core::{vk, Buffer, Context, MemoryLocation};

/// The material's state: its parameters and uniform block, the tables and their builds.
pub(in crate::renderer) struct TableState {
    pub(in crate::renderer) pass: MarschnerLutPass,
    pub(in crate::renderer) dual_build: DualScatteringBuild,
    pub(in crate::renderer) luts: MarschnerLuts,
    /// The scene's material as the tables and shaders take it.
    pub(in crate::renderer) material: MarschnerParams,
    /// The material's uniform block (written every frame).
    pub(in crate::renderer) ubo: Buffer,
}

impl TableState {
    /// The tables of `scene`'s size and variant (built by the first frame).
    pub(in crate::renderer) fn new(ctx: &Arc<Context>, scene: &Scene) -> anyhow::Result<Self> {
        let m = &scene.material;
        let luts =
            MarschnerLuts::new(ctx, m.lut_size, m.lut_size, lut_variant_of(m)).context("lookup tables")?;
        let ubo = Buffer::new(
            ctx,
            "marschner uniforms",
            std::mem::size_of::<MarschnerGpuParams>() as u64,
            vk::BufferUsageFlags::UNIFORM_BUFFER,
            MemoryLocation::CpuToGpu,
        )?;
        Ok(Self {
            pass: MarschnerLutPass::new(ctx).context("lookup-table pass")?,
            dual_build: DualScatteringBuild::new(ctx).context("dual-scattering table build")?,
            material: material_params(m)?,
            luts,
            ubo,
        })
    }

    /// New tables of another size or variant, in place of the old.
    pub(in crate::renderer) fn replace_luts(&mut self, luts: MarschnerLuts) {
        self.luts = luts;
    }
}

/// See the module docs.
pub(super) struct Luts;

/// Whether the frame needs the dual-scattering table and it holds another material's.
fn dual_stale(r: &Renderer) -> bool {
    r.scene.material.dual_scattering && r.tables.luts.dual_needs_build(&r.tables.material)
}

impl FramePass for Luts {
    fn name(&self) -> &'static str {
        PASS_LUTS
    }

    fn plan(&self, r: &mut Renderer, _: &Plan) -> anyhow::Result<Need> {
        let need = Need::forced_or(r.frame.debug.force_all, || {
            if r.tables.luts.built_params().is_none() {
                Need::Run("first build".into())
            } else if r.tables.luts.needs_rebuild(&r.tables.material) {
                Need::Run("material changed".into())
            } else if dual_stale(r) {
                Need::Run("dual scattering switched on".into())
            } else {
                Need::Skip("material unchanged".into())
            }
        });
        Ok(need)
    }

    fn uses(&self, r: &Renderer, _: &FrameInputs) -> Vec<Use> {
        // Every texel is rewritten: the old contents are dropped.
        let mut uses = MarschnerLutPass::uses(&r.tables.luts);
        if r.scene.material.dual_scattering {
            uses.push(overwrite(
                r.tables.luts.dual_image(),
                DualScatteringBuild::TABLE_ACCESS,
            ));
        }
        uses
    }

    fn record(&self, r: &mut Renderer, scope: &mut PassScope<'_>, _: &FrameInputs) -> anyhow::Result<()> {
        let cmd = scope.cmd();
        let luts = &mut r.tables.luts;
        let gpu = r
            .tables
            .material
            .to_gpu(luts.m_size(), luts.n_size(), luts.variant())
            .context("lookup tables")?;
        r.tables.pass.record(cmd, luts, &gpu).context("lookup tables")?;
        luts.mark_built(&r.tables.material);
        if r.scene.material.dual_scattering {
            r.tables.dual_build.record(scope, luts, &gpu, &r.tables.material);
        }
        Ok(())
    }
}
