//! Planning a frame on the CPU: which passes run and why, before anything is recorded.

use super::*;

/// Whether a pass runs this frame, and why.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Need {
    Run(String),
    Skip(String),
}

impl Need {
    pub(super) fn runs(&self) -> bool {
        matches!(self, Need::Run(_))
    }
}

/// This frame's decisions (made on the CPU before recording).
pub(super) struct Plan {
    pub(super) sim: Need,
    pub(super) tessellate: Need,
    pub(super) interpolate: Need,
    /// Interpolate with the visibility flags (false: every hair, the plain shader).
    pub(super) culled_interpolation: bool,
    pub(super) bounds: Need,
    pub(super) luts: Need,
    pub(super) osm: Need,
    pub(super) main: Need,
    pub(super) variant: HairVariant,
}

/// Everything the main pass reads that can change between frames: the image is redrawn only
/// when this differs from the last drawn frame's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct MainInputs {
    pub(super) frame: FrameUniforms,
    pub(super) material: MarschnerGpuParams,
    pub(super) osm_lookup: OsmUniforms,
    pub(super) variant: HairVariant,
    /// Bumped by every interpolation, table build and opacity-map build.
    pub(super) vertex_generation: u64,
    pub(super) lut_generation: u64,
    pub(super) osm_generation: u64,
}

/// What the opacity maps were last built from. `uniforms` holds the block as written for the
/// build, with the look-up-only members (kappa, z-bias) zeroed.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct OsmBuild {
    pub(super) uniforms: OsmUniforms,
    pub(super) head_model: Mat4,
    pub(super) vertex_generation: u64,
}

impl Renderer {
    /// Decides every pass of this frame and writes the host-side inputs that depend on the
    /// decisions (visibility flags, opacity-map uniforms).
    pub(super) fn plan(
        &mut self,
        camera: &Camera,
        toward_light: Vec3,
        frame: FrameUniforms,
        material: MarschnerGpuParams,
    ) -> anyhow::Result<Plan> {
        let force = self.force_all;
        let shadows = self.scene.shadows.enabled;

        // Simulation. `wakes`: something other than the hair's own motion moves it, so the
        // rest count starts over.
        let (sim, wakes) = if !self.scene.sim.enabled {
            (Need::Skip("simulation switched off".into()), false)
        } else if force {
            (Need::Run("forced".into()), false)
        } else if let Some(why) = self.wake.clone() {
            (Need::Run(why), true)
        } else if self.pose != self.sim_pose {
            (Need::Run("head moved".into()), true)
        } else if wind_blows(self.sim.params()) {
            (Need::Run("wind".into()), true)
        } else if !self.rest.at_rest() {
            let why = match self.rest.last() {
                Some(m) => format!(
                    "hair moving (max speed {:.2e} m/s; rest: below {REST_SPEED_MPS:.0e} m/s for {REST_FRAMES} frames)",
                    m.max_speed_mps
                ),
                None => "hair released (rest not measured yet)".into(),
            };
            (Need::Run(why), false)
        } else {
            let why = format!(
                "hair at rest (max speed {:.2e} m/s < {REST_SPEED_MPS:.0e} m/s for {REST_FRAMES} frames)",
                self.rest.last().map_or(0.0, |m| m.max_speed_mps)
            );
            (Need::Skip(why), false)
        };
        if wakes {
            self.rest.wake();
        }

        // Tessellation and the read-back follow the guides.
        let tessellate = if force {
            Need::Run("forced".into())
        } else if sim.runs() {
            Need::Run("guides simulated this frame".into())
        } else if self.smooth_stale {
            Need::Run("guides changed since the last tessellation".into())
        } else {
            Need::Skip("guides unchanged".into())
        };
        let bounds = if force {
            Need::Run("forced".into())
        } else if sim.runs() {
            Need::Run("guides simulated this frame".into())
        } else {
            Need::Skip("guides unchanged".into())
        };

        // Culling and interpolation.
        let (interpolate, culled_interpolation) = if force {
            self.written.fill(HairWritten::Current);
            self.culled = 0;
            (Need::Run("forced (every hair, no culling)".into()), false)
        } else {
            let visible = self.visible_hairs(camera, toward_light, sim.runs(), shadows);
            self.culled = visible.iter().filter(|&&v| !v).count();
            let work =
                cull::interpolation_flags(&visible, &mut self.written, tessellate.runs(), &mut self.flags);
            if work > 0 {
                self.visibility.write_pod(&self.flags)?;
                (
                    Need::Run(format!(
                        "{work} hairs to write ({} of {} culled)",
                        self.culled,
                        self.flags.len()
                    )),
                    true,
                )
            } else {
                (
                    Need::Skip(format!(
                        "no hair to write: guides and visibility unchanged ({} of {} culled)",
                        self.culled,
                        self.flags.len()
                    )),
                    true,
                )
            }
        };
        if interpolate.runs() {
            self.vertex_generation += 1;
        }

        // Lookup tables.
        let luts = if force {
            Need::Run("forced".into())
        } else if self.luts.needs_rebuild(&self.material) {
            Need::Run(if self.luts.built_params().is_some() {
                "material changed".into()
            } else {
                "first build".into()
            })
        } else {
            Need::Skip("material unchanged".into())
        };
        if luts.runs() {
            self.lut_generation += 1;
        }

        // Opacity maps.
        let s = &self.scene.shadows;
        let settings = OsmSettings {
            slices: s.slices as usize,
            map_size: s.map_size as usize,
            kappa_per_m: if shadows { s.kappa_per_m } else { 0.0 },
            z_bias_m: s.z_bias_m,
            strand_radius_m: self.scene.material.strand_width_m * 0.5,
            method: osm_method_of(s),
        };
        let light = Light::Directional { toward_light };
        let want = osm_uniforms(&light, &self.sphere, &settings).context("opacity-map light frame")?;
        let key = OsmBuild {
            uniforms: OsmUniforms {
                kappa_per_m: 0.0,
                z_bias01: 0.0,
                ..want
            },
            head_model: pose_matrix(&self.pose),
            vertex_generation: self.vertex_generation,
        };
        let osm = if !shadows {
            Need::Skip("shadows switched off".into())
        } else if force {
            Need::Run("forced".into())
        } else {
            match &self.osm_built {
                None => Need::Run("first build".into()),
                Some((built, _)) if *built == key => Need::Skip("hair, light and head unchanged".into()),
                Some((built, _)) => {
                    let mut why = Vec::new();
                    if built.vertex_generation != key.vertex_generation {
                        why.push("hair moved");
                    }
                    if built.uniforms != key.uniforms {
                        why.push("light frame changed");
                    }
                    if built.head_model != key.head_model {
                        why.push("head moved");
                    }
                    Need::Run(why.join(", "))
                }
            }
        };
        let osm_lookup = if osm.runs() {
            self.osm_generation += 1;
            self.osm_built = Some((key, want));
            want
        } else if let Some((_, built)) = &self.osm_built {
            // The maps stay as built; only the look-up's own numbers follow the scene.
            OsmUniforms {
                kappa_per_m: want.kappa_per_m,
                z_bias01: want.z_bias01,
                ..*built
            }
        } else {
            want
        };
        self.osm.write_uniforms(&osm_lookup)?;

        let m = &self.scene.material;
        let variant = HairVariant {
            shadows,
            shading: match m.shading {
                Shading::Lut => ShadingMode::Lut,
                Shading::Analytic => ShadingMode::Analytic,
            },
            lut_variant: self.luts.variant(),
            lobes: if self.mask_lobes {
                lobe_mask(m.strength)
            } else {
                hair_render::hair_pass::ALL_LOBES
            },
        };

        // Main pass: redrawn only when one of its inputs differs from the drawn image's.
        let inputs = MainInputs {
            frame,
            material,
            osm_lookup,
            variant,
            vertex_generation: self.vertex_generation,
            lut_generation: self.lut_generation,
            osm_generation: self.osm_generation,
        };
        let main = if force {
            Need::Run("forced".into())
        } else if self.into_caller_targets {
            Need::Run("drawing into the caller's targets (not known to hold the last image)".into())
        } else {
            match &self.main_drawn {
                None => Need::Run("first frame".into()),
                Some(drawn) if *drawn == inputs => {
                    Need::Skip("image unchanged: its inputs are those of the last drawn frame".into())
                }
                Some(drawn) => Need::Run(main_changes(drawn, &inputs)),
            }
        };
        if main.runs() {
            // The renderer's own target holds what it drew; after drawing elsewhere it holds
            // an older image, so the next own frame redraws.
            self.main_drawn = (!self.into_caller_targets).then_some(inputs);
        }
        Ok(Plan {
            sim,
            tessellate,
            interpolate,
            culled_interpolation,
            bounds,
            luts,
            osm,
            main,
            variant,
        })
    }

    /// The view-frustum test of every render hair (see `renderer/cull.rs`).
    pub(super) fn visible_hairs(
        &self,
        camera: &Camera,
        toward_light: Vec3,
        sim_runs: bool,
        shadows: bool,
    ) -> Vec<bool> {
        let hairs = &self.geometry.layout.hairs;
        let Some(positions) = self.rest.positions() else {
            return vec![true; hairs.len()];
        };
        // The sphere comes from the guides as last read back; when the simulation runs this
        // frame they move on: by about the last frame's displacement (doubled), the opacity
        // maps' one-frame pad, and the head's own motion carried to the farthest guide vertex.
        let motion_pad = if sim_runs {
            let last_disp = self
                .rest
                .last()
                .map_or(0.0, |m| m.max_speed_mps * self.simulated_s);
            let from = self.sim.clock().pose();
            let reach = positions
                .iter()
                .map(|p| (DVec3::new(p[0].into(), p[1].into(), p[2].into()) - from.translation_m).length())
                .fold(0.0f64, f64::max);
            let turn = (self.pose.rotation * from.rotation.inverse()).to_axis_angle().1;
            let turn = if turn > std::f64::consts::PI {
                std::f64::consts::TAU - turn
            } else {
                turn
            };
            let head = (self.pose.translation_m - from.translation_m).length() + turn.abs() * reach;
            (2.0 * last_disp + head) as f32 + SPHERE_PAD_M
        } else {
            0.0
        };
        let bounds = cull::triangle_bounds(
            positions,
            self.geometry.guides.vertices_per_guide,
            hairs,
            motion_pad,
        );
        let aspect = self.width as f32 / self.height.max(1) as f32;
        let frustum = Frustum::new(
            camera.view_proj(aspect),
            camera.eye_m,
            camera.pixel_size_m(1.0, self.height),
        );
        let sweep = if shadows {
            -toward_light * (2.0 * self.sphere.radius_m)
        } else {
            Vec3::ZERO
        };
        cull::visible_hairs(hairs, &bounds, &frustum, sweep)
    }
}

/// Why the main pass redraws: the inputs that differ from the drawn image's.
pub(super) fn main_changes(drawn: &MainInputs, now: &MainInputs) -> String {
    let mut why = Vec::new();
    if drawn.frame != now.frame {
        why.push("camera, light or exposure changed");
    }
    if drawn.material != now.material {
        why.push("material changed");
    }
    if drawn.osm_lookup != now.osm_lookup {
        why.push("shadow look-up changed");
    }
    if drawn.variant != now.variant {
        why.push("shader variant changed");
    }
    if drawn.vertex_generation != now.vertex_generation {
        why.push("hair vertices rewritten");
    }
    if drawn.lut_generation != now.lut_generation {
        why.push("tables rebuilt");
    }
    if drawn.osm_generation != now.osm_generation {
        why.push("opacity maps rebuilt");
    }
    why.join(", ")
}
