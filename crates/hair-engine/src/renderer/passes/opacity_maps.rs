//! The opacity shadow maps (hair-render): for deep planes the first-hair-depth pre-pass, then
//! the build: the head as occluder and the hair lines into the slice targets; for a density
//! volume the head alone, then the segments splatted and summed by compute.

use super::{FrameInputs, FramePass};
use crate::renderer::params::osm_method_of;
use crate::renderer::params::{new_opacity_maps, points_of};
use crate::renderer::plan::{Need, Plan};
use crate::renderer::SPHERE_PAD_M;
use crate::renderer::{pose_matrix, Renderer, PASS_OSM, PASS_OSM_FIRST_DEPTH, PASS_OSM_VOLUME};
use crate::scene::Scene;
use anyhow::Context as _;
use glam::Mat4;
use hair_render::shadow::gpu::{HairDraw, OccluderDraw, OpacityMaps, OsmBuildPass, VolumeBuildPass};
use hair_render::shadow::light_space::{BoundingSphere, Light};
use hair_render::shadow::uniforms::{osm_uniforms, OsmLookupKind, OsmSettings, OsmUniforms};
use std::sync::Arc;
use vk_core::graph::{access, PassScope, Use};
use vk_core::Context;

/// The shadows' state: the build pass, the maps, their light frame's sphere, and what they
/// were last built from.
pub(in crate::renderer) struct ShadowState {
    pub(in crate::renderer) pass: OsmBuildPass,
    pub(in crate::renderer) maps: OpacityMaps,
    /// The bounding sphere the planes are laid in (from the guides' read-back).
    pub(in crate::renderer) sphere: BoundingSphere,
    /// What the maps hold, and the block as written for that build.
    pub(in crate::renderer) built: Option<(OsmBuild, OsmUniforms)>,
    /// The block as written for this frame's look-up.
    pub(in crate::renderer) lookup: OsmUniforms,
    /// What the density volume was last built from: the build's light frame and slabs (the
    /// block with the look-up-only members zeroed) and the render vertices' version. The head
    /// is not in it: the volume holds hair alone, the occluder map the head.
    pub(in crate::renderer) volume_built: Option<(OsmUniforms, u64)>,
    /// The maps' side this frame (the scene's `map_size`, or less where the level of detail
    /// follows the groom's pixels: `renderer/lod.rs`).
    pub(in crate::renderer) map_size: u32,
}

impl ShadowState {
    /// Maps of `scene`'s size and slices around the guides at `start` (not built yet).
    pub(in crate::renderer) fn new(
        ctx: &Arc<Context>,
        scene: &Scene,
        start: &[[f32; 4]],
    ) -> anyhow::Result<Self> {
        let maps = new_opacity_maps(ctx, &scene.shadows)?;
        Ok(Self {
            pass: OsmBuildPass::new(ctx).context("opacity-map pass")?,
            maps,
            sphere: BoundingSphere::from_points(&points_of(start), SPHERE_PAD_M),
            built: None,
            lookup: bytemuck::Zeroable::zeroed(),
            volume_built: None,
            map_size: scene.shadows.map_size,
        })
    }

    /// New maps of another size or slice count in place of the old (the next frame builds
    /// them).
    pub(in crate::renderer) fn replace_maps(&mut self, maps: OpacityMaps) {
        self.maps = maps;
        self.built = None;
        self.volume_built = None;
    }
}

/// The hair lines as the build draws them.
fn hair_draw(r: &Renderer, scope: &PassScope<'_>) -> HairDraw {
    HairDraw {
        vertex_buffer: scope.buffer(r.geom.buffers.vertices()),
        index_buffer: scope.buffer(r.geom.indices()),
        index_count: r.geom.drawn_index_count(),
    }
}

/// What the opacity maps were last built from. `uniforms` holds the block as written for the
/// build, with the look-up-only members (kappa, z-bias) zeroed.
#[derive(Debug, Clone, PartialEq)]
pub(in crate::renderer) struct OsmBuild {
    pub(in crate::renderer) uniforms: OsmUniforms,
    pub(in crate::renderer) head_model: Mat4,
    /// The render vertices' version (passes that wrote them) the build drew.
    pub(in crate::renderer) vertices_version: u64,
}

/// Whether the maps are rebuilt this frame (the same for both passes), with the build key and
/// the uniform block the scene asks for now. Rebuilt only when the hair's vertices, the light
/// frame or the head pose changed: kappa and the z-bias enter the look-up alone.
fn rebuild(r: &Renderer, plan: &Plan) -> anyhow::Result<(Need, OsmBuild, OsmUniforms)> {
    let toward_light = plan.inputs.toward_light;
    let shadows = r.scene.shadows.enabled;
    let s = &r.scene.shadows;
    let settings = OsmSettings {
        slices: s.slices as usize,
        map_size: r.shadows.map_size as usize,
        kappa_per_m: if shadows { s.kappa_per_m } else { 0.0 },
        z_bias_m: s.z_bias_m,
        z_bias_planes: s.z_bias_planes(),
        // The drawn hairs carry the groom's mass: a cross-section N / K times the strand's.
        strand_radius_m: r.scene.material.strand_width_m * 0.5 * r.geom.lod.mass_scale().sqrt(),
        method: osm_method_of(s),
    };
    let light = Light::Directional { toward_light };
    let want = osm_uniforms(&light, &r.shadows.sphere, &settings).context("opacity-map light frame")?;
    let key = OsmBuild {
        uniforms: OsmUniforms {
            kappa_per_m: 0.0,
            z_bias01: 0.0,
            ..want
        },
        head_model: pose_matrix(&r.frame.head_pose),
        vertices_version: plan.version_at(r, r.geom.buffers.vertices()),
    };
    let need = if !shadows {
        Need::Skip("shadows switched off".into())
    } else if r.frame.debug.force_all {
        Need::Run("forced".into())
    } else {
        match &r.shadows.built {
            None => Need::Run("first build".into()),
            Some((built, _)) if *built == key => Need::Skip("hair, light and head unchanged".into()),
            Some((built, _)) => {
                let mut why = Vec::new();
                if built.vertices_version != key.vertices_version {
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
    Ok((need, key, want))
}

/// Deep planes: the first hair depth per texel, before the slices.
pub(super) struct FirstDepth;

impl FramePass for FirstDepth {
    fn name(&self) -> &'static str {
        PASS_OSM_FIRST_DEPTH
    }

    fn plan(&self, r: &mut Renderer, plan: &Plan) -> anyhow::Result<Need> {
        // Deep or not as the block this frame writes (the build's plan writes it afterwards).
        let (need, _, want) = rebuild(r, plan)?;
        Ok(match need {
            Need::Run(_) if OsmLookupKind::of(&want) != OsmLookupKind::Deep => {
                Need::Skip("uniform planes".into())
            }
            need => need,
        })
    }

    fn uses(&self, r: &Renderer, _: &FrameInputs) -> Vec<Use> {
        let mut uses = vec![
            access(r.geom.buffers.vertices(), OsmBuildPass::VERTICES_ACCESS),
            access(r.geom.indices(), OsmBuildPass::INDICES_ACCESS),
        ];
        uses.extend(OsmBuildPass::first_depth_uses(&r.shadows.maps));
        uses
    }

    fn record(&self, r: &mut Renderer, scope: &mut PassScope<'_>, _: &FrameInputs) -> anyhow::Result<()> {
        let cmd = scope.cmd();
        r.shadows
            .pass
            .record_first_depth(&r.ctx, cmd, &r.shadows.maps, &hair_draw(r, scope));
        Ok(())
    }
}

/// The slices and the occluder.
pub(super) struct Build;

impl FramePass for Build {
    fn name(&self) -> &'static str {
        PASS_OSM
    }

    fn plan(&self, r: &mut Renderer, plan: &Plan) -> anyhow::Result<Need> {
        let (need, key, want) = rebuild(r, plan)?;
        let lookup = if need.runs() {
            r.shadows.built = Some((key, want));
            want
        } else if let Some((_, built)) = &r.shadows.built {
            // The maps stay as built; only the look-up's own numbers follow the scene.
            OsmUniforms {
                kappa_per_m: want.kappa_per_m,
                z_bias01: want.z_bias01,
                ..*built
            }
        } else {
            want
        };
        r.shadows.maps.write_uniforms(&lookup)?;
        r.shadows.lookup = lookup;
        Ok(need)
    }

    fn uses(&self, r: &Renderer, _: &FrameInputs) -> Vec<Use> {
        let mut uses = vec![
            access(r.geom.buffers.vertices(), OsmBuildPass::VERTICES_ACCESS),
            access(r.geom.indices(), OsmBuildPass::INDICES_ACCESS),
            access(&r.main.character.vertices, OsmBuildPass::VERTICES_ACCESS),
            access(&r.main.character.indices, OsmBuildPass::INDICES_ACCESS),
        ];
        uses.extend(OsmBuildPass::build_uses(&r.shadows.maps));
        uses
    }

    fn record(&self, r: &mut Renderer, scope: &mut PassScope<'_>, _: &FrameInputs) -> anyhow::Result<()> {
        let cmd = scope.cmd();
        let occluder = OccluderDraw {
            vertex_buffer: scope.buffer(&r.main.character.vertices),
            index_buffer: scope.buffer(&r.main.character.indices),
            index_count: r.main.character.head_indices(),
            model_to_world: pose_matrix(&r.frame.head_pose),
        };
        let hair = hair_draw(r, scope);
        r.shadows
            .pass
            .record(&r.ctx, cmd, &r.shadows.maps, &hair, Some(&occluder));
        Ok(())
    }
}

/// A density volume (`shadows.method = "volume"`): the segments splatted into the voxels,
/// summed, copied into the layers the look-up reads, the voxels zeroed; after [`Build`], which
/// drew the head alone.
pub(super) struct Volume;

impl FramePass for Volume {
    fn name(&self) -> &'static str {
        PASS_OSM_VOLUME
    }

    fn plan(&self, r: &mut Renderer, plan: &Plan) -> anyhow::Result<Need> {
        // The build's plan has written this frame's block and decided the rebuild; the volume
        // follows it unless only the head moved (the occluder map holds the head).
        if !r.shadows.maps.is_volume() {
            return Ok(Need::Skip("opacity planes, not a volume".into()));
        }
        if !plan.runs(PASS_OSM) {
            return Ok(Need::Skip("the opacity maps keep their build".into()));
        }
        let Some((built, _)) = &r.shadows.built else {
            return Ok(Need::Skip("no build planned".into()));
        };
        let key = (built.uniforms, built.vertices_version);
        let need = if r.frame.debug.force_all {
            Need::Run("forced".into())
        } else if r.shadows.volume_built == Some(key) {
            Need::Skip("hair and light unchanged (the head is the occluder map's)".into())
        } else {
            Need::Run("the hair or the light frame changed".into())
        };
        if need.runs() {
            r.shadows.volume_built = Some(key);
        }
        Ok(need)
    }

    fn uses(&self, r: &Renderer, _: &FrameInputs) -> Vec<Use> {
        let mut uses = vec![
            access(r.geom.buffers.vertices(), VolumeBuildPass::HAIR_ACCESS),
            access(r.geom.indices(), VolumeBuildPass::HAIR_ACCESS),
        ];
        uses.extend(VolumeBuildPass::splat_uses(&r.shadows.maps));
        uses
    }

    fn record(&self, r: &mut Renderer, scope: &mut PassScope<'_>, _: &FrameInputs) -> anyhow::Result<()> {
        let hair = hair_draw(r, scope);
        r.shadows.pass.volume().record_all(scope, &r.shadows.maps, &hair);
        Ok(())
    }
}
