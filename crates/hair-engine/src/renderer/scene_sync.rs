//! Applying a changed scene: exactly the resources and passes that depend on what changed.

use super::*;
use crate::error::{Classify as _, EngineResult};

impl Renderer {
    /// Applies a changed scene so that exactly the passes depending on what changed re-run next
    /// frame: material -> lookup tables (and the lobe mask of the main pass); light direction,
    /// strand width or shadow slices -> opacity maps; kappa, z-bias, exposure, radiance, camera
    /// -> only the main pass (the camera may bring culled hairs back: interpolation for those);
    /// simulation settings or wind -> the simulation wakes (its state is kept); motion preset ->
    /// the head follows it from the next frame. A different groom or head rebuilds everything and
    /// settles the new hair for `sim.settle_s`. Invalid scenes are refused before anything
    /// changes.
    pub fn apply_scene(&mut self, scene: Scene) -> EngineResult<()> {
        (|| -> anyhow::Result<()> {
            // Includes the material's Marschner parameters (see Scene::validate).
            scene.validate().context("scene")?;
            // A changed groom is checked whole by the rebuild; here the buffers the keys and the
            // render size set (a bigger fragment pool, another path or K).
            let limits = crate::scene::DeviceLimits::of(self.ctx.info());
            scene
                .check_device_limits((self.targets.width, self.targets.height), None, &limits)
                .context("scene")?;
            self.scene = scene;
            self.sync_resources()
        })()
        .classified()
    }

    /// Brings the GPU resources in line with `self.scene` (sizes, variants, simulation
    /// parameters); cheap when nothing structural changed.
    pub(super) fn sync_resources(&mut self) -> anyhow::Result<()> {
        if (&self.scene.groom, &self.scene.head) != (&self.groom.built_from.0, &self.groom.built_from.1) {
            let (w, h, debug) = (self.targets.width, self.targets.height, self.frame.debug.clone());
            let settle = self.scene.sim.settle_s;
            let mut fresh =
                Renderer::new(&self.ctx, self.scene.clone(), w, h).context("rebuilding the groom")?;
            if fresh.scene.sim.enabled {
                fresh.settle(settle)?;
            }
            fresh.frame.debug = debug;
            *self = fresh;
            return Ok(());
        }
        let motion = motion_of(self.scene.motion.preset);
        if motion != self.frame.motion {
            self.frame.motion = motion;
            self.add_wake("motion preset changed");
        }
        let params = sim_params_of(&self.scene);
        if params != *self.sim.gpu.params() {
            self.rebuild_sim(&params)?;
            self.add_wake("simulation settings changed");
        }
        if self.scene.sim.enabled && !self.sim.was_enabled {
            self.add_wake("simulation switched on");
        }
        self.sim.was_enabled = self.scene.sim.enabled;

        let m = &self.scene.material;
        self.tables.material = material_params(m)?;
        let variant = lut_variant_of(m);
        if self.tables.luts.m_size() != m.lut_size || self.tables.luts.variant() != variant {
            let luts =
                MarschnerLuts::new(&self.ctx, m.lut_size, m.lut_size, variant).context("lookup tables")?;
            self.tables.replace_luts(luts);
        }
        self.shadows.map_size = self.shadows.map_size.min(self.scene.shadows.map_size);
        self.fit_opacity_maps()
    }

    /// New opacity maps where the allocated ones are not what the scene asks for at this
    /// frame's side (the shadows' `map_size`).
    pub(super) fn fit_opacity_maps(&mut self) -> anyhow::Result<()> {
        let s = crate::scene::ShadowSettings {
            map_size: self.shadows.map_size,
            ..self.scene.shadows.clone()
        };
        if !super::params::opacity_maps_fit(&self.shadows.maps, &s) {
            let maps = new_opacity_maps(&self.ctx, &s)?;
            self.shadows.replace_maps(maps);
        }
        Ok(())
    }

    /// Notes a reason for the simulation to run next frame (reasons add up).
    pub(super) fn add_wake(&mut self, why: &str) {
        self.sim.wake = Some(match self.sim.wake.take() {
            Some(w) => format!("{w}; {why}"),
            None => why.into(),
        });
    }

    /// A new simulation with `params` continuing from the current state (positions and
    /// velocities kept; the frame clock restarts at the current pose).
    fn rebuild_sim(&mut self, params: &SimParams) -> anyhow::Result<()> {
        let pos = self.sim.gpu.download_positions()?;
        let prev = self.sim.gpu.download_previous_positions()?;
        let mut sim = SimGpu::new(
            &self.ctx,
            self.sim.gpu.strands(),
            params,
            self.sim.gpu.colliders(),
            self.sim.gpu.clock().pose(),
        )
        .context("simulation settings")?;
        sim.set_state(&hair_sim::gpu::xyz_m(&pos), &hair_sim::gpu::xyz_m(&prev))?;
        // A new object: the graph tracks its buffers from their first use.
        self.sim.gpu = sim;
        Ok(())
    }
}
