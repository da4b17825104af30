//! Interpolation (hair-geom): 3 smooth guides per render hair into the render vertices; with
//! culling, only the hairs the visibility flags ask for.

use super::{FrameInputs, FramePass};
use crate::renderer::cull::{self, Frustum, HairWritten};
use crate::renderer::plan::{Need, Plan};
use crate::renderer::{Renderer, PASS_INTERPOLATE, PASS_SIM, PASS_TESSELLATE, SPHERE_PAD_M};
use glam::{DVec3, Vec3};
use hair_geom::curve_lod::CurveLevels;
use hair_geom::gpu::{GeomBuffers, GeomPasses, InterpolatePass, INTERPOLATE_BINDINGS};
use hair_geom::gpu_layout::InterpolatePush;
use hair_geom::scene::SceneGeometry;
use hair_render::camera::Camera;
use hair_render::strand_lod::StrandLod;
use std::sync::Arc;
use vk_core::access::AccessType;
use vk_core::graph::{access, PassScope, Use};
use vk_core::pipeline::{Bound, ComputePipeline};
use vk_core::{vk, Buffer, Context, MemoryLocation};

/// The geometry's state (tessellation and interpolation): the passes, the smooth guides and
/// render vertices, the hair line indices every hair draw reads, and the culling's record of
/// which hairs hold current vertices.
pub(in crate::renderer) struct GeomState {
    pub(in crate::renderer) passes: GeomPasses,
    pub(in crate::renderer) buffers: GeomBuffers,
    /// `interpolate.comp` with the visibility flags.
    pub(in crate::renderer) interpolate_culled: ComputePipeline,
    /// One flag per render hair: interpolate it, collapse it or leave it.
    pub(in crate::renderer) visibility: Buffer,
    /// The render hairs as line lists, one per curve level of detail used so far (vertices per
    /// hair, the buffer): every hair; a frame draws the first [`Self::drawn_index_count`] of
    /// [`Self::indices`].
    index_buffers: Vec<(u32, Buffer)>,
    /// The guide positions changed since the last tessellation.
    pub(in crate::renderer) smooth_stale: bool,
    /// Per render hair: what its vertices hold.
    pub(in crate::renderer) written: Vec<HairWritten>,
    /// This frame's visibility flags as written.
    pub(in crate::renderer) flags: Vec<u32>,
    /// Render hairs culled by this frame's test.
    pub(in crate::renderer) culled: usize,
    /// This frame interpolates with the visibility flags (false: every hair, the plain shader).
    pub(in crate::renderer) culled_interpolation: bool,
    /// This frame's strand level of detail: the first `lod.drawn` hairs are interpolated,
    /// shaded, drawn and shadowed.
    pub(in crate::renderer) lod: StrandLod,
    /// The rest groom's nested curve levels (`hair_geom::curve_lod`).
    pub(in crate::renderer) curve: CurveLevels,
    /// This frame's curve level: the smooth samples removed (the first of `curve.removal`).
    pub(in crate::renderer) removed: usize,
}

impl GeomState {
    /// The passes and buffers for `geometry`'s render hairs.
    pub(in crate::renderer) fn new(ctx: &Arc<Context>, geometry: &SceneGeometry) -> anyhow::Result<Self> {
        use anyhow::Context as _;
        let passes = GeomPasses::new(ctx).context("geometry passes")?;
        let buffers = GeomBuffers::for_scene(ctx, geometry).context("geometry buffers")?;
        let mut culled_bindings = INTERPOLATE_BINDINGS.to_vec();
        culled_bindings.push(hair_geom::gpu::INTERPOLATE_VISIBILITY_BINDING);
        let interpolate_culled = ComputePipeline::new(
            ctx,
            "interpolate culled",
            hair_geom::shaders::INTERPOLATE_CULLED_COMP,
            &culled_bindings,
            std::mem::size_of::<hair_geom::gpu_layout::InterpolatePush>() as u32,
            &[],
        )?;
        let hair_count = geometry.layout.hairs.len();
        let visibility = Buffer::new(
            ctx,
            "hair visibility flags",
            (hair_count * 4) as u64,
            vk::BufferUsageFlags::STORAGE_BUFFER,
            MemoryLocation::CpuToGpu,
        )?;
        let points = geometry.points_per_hair() as u32;
        let hair_indices = line_indices(ctx, hair_count as u32, points)?;
        debug_assert_eq!(buffers.counts().vertex_count(), hair_count as u32 * points);
        let rest = hair_geom::tessellate::tessellate_ref(
            &hair_geom::tessellate::guides_f64(&geometry.guides),
            geometry.guides.vertices_per_guide,
            geometry.params.points_per_segment,
        )
        .context("the rest groom's curves")?;
        let curve = CurveLevels::new(&rest, geometry.guides.guide_count(), points as usize);
        Ok(Self {
            passes,
            buffers,
            interpolate_culled,
            visibility,
            index_buffers: vec![(points, hair_indices)],
            smooth_stale: true,
            written: vec![HairWritten::Stale; hair_count],
            flags: Vec::with_capacity(hair_count),
            culled: 0,
            culled_interpolation: false,
            lod: StrandLod::full(hair_count as u32),
            curve,
            removed: 0,
        })
    }

    /// Vertices per render hair at this frame's curve level of detail.
    pub(in crate::renderer) fn drawn_points(&self) -> u32 {
        self.buffers.kept_points()
    }

    /// The line-list indices of the hairs this frame draws (the first `lod.drawn`).
    pub(in crate::renderer) fn drawn_index_count(&self) -> u32 {
        self.lod.drawn * self.drawn_points().saturating_sub(1) * 2
    }

    /// The render vertices of the hairs this frame draws.
    pub(in crate::renderer) fn drawn_vertex_count(&self) -> u32 {
        self.lod.drawn * self.drawn_points()
    }

    /// The line list of this frame's curve level of detail.
    pub(in crate::renderer) fn indices(&self) -> &Buffer {
        let points = self.drawn_points();
        self.index_buffers
            .iter()
            .find(|(p, _)| *p == points)
            .map_or(&self.index_buffers[0].1, |(_, b)| b)
    }

    /// Moves to the curve level that removes `removed` samples: every hair's vertices are laid
    /// out anew (so none is current), and its line list is made the first time it is used.
    pub(in crate::renderer) fn set_curve_level(
        &mut self,
        ctx: &Arc<Context>,
        removed: usize,
    ) -> anyhow::Result<()> {
        let removed = removed.min(self.curve.removal.len());
        if removed == self.removed {
            return Ok(());
        }
        self.buffers.write_sample_map(&self.curve.kept(removed))?;
        self.removed = removed;
        self.written.fill(HairWritten::Stale);
        let points = self.drawn_points();
        if !self.index_buffers.iter().any(|(p, _)| *p == points) {
            let hairs = self.written.len() as u32;
            self.index_buffers
                .push((points, line_indices(ctx, hairs, points)?));
        }
        Ok(())
    }
}

/// The line list of `hairs` render hairs of `points` vertices each.
fn line_indices(ctx: &Arc<Context>, hairs: u32, points: u32) -> anyhow::Result<Buffer> {
    let indices = hair_render::shadow::line_list_indices(hairs, points);
    Ok(Buffer::from_slice(
        ctx,
        &format!("hair line indices ({points} per hair)"),
        // Read as storage by the k-buffer's compute rasterizer.
        vk::BufferUsageFlags::INDEX_BUFFER | vk::BufferUsageFlags::STORAGE_BUFFER,
        &indices,
    )?)
}

/// See the module docs.
pub(super) struct Interpolate;

impl FramePass for Interpolate {
    fn name(&self) -> &'static str {
        PASS_INTERPOLATE
    }

    fn plan(&self, r: &mut Renderer, plan: &Plan) -> anyhow::Result<Need> {
        let need = if r.frame.debug.force_all {
            r.geom.written.fill(HairWritten::Current);
            r.geom.culled = 0;
            r.geom.culled_interpolation = false;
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
            let drawn = r.geom.lod.drawn as usize;
            r.geom.culled = visible[..drawn].iter().filter(|&&v| !v).count();
            let work = cull::interpolation_flags(
                &visible[..drawn],
                &mut r.geom.written,
                plan.runs(PASS_TESSELLATE),
                &mut r.geom.flags,
            );
            r.geom.culled_interpolation = true;
            let (culled, hairs) = (r.geom.culled, r.geom.written.len());
            let lod = if drawn < hairs {
                format!(", {drawn} of {hairs} drawn")
            } else {
                String::new()
            };
            if work > 0 {
                Need::Run(format!("{work} hairs to write ({culled} of {hairs} culled{lod})"))
            } else {
                Need::Skip(format!(
                    "no hair to write: guides and visibility unchanged ({culled} of {hairs} culled{lod})"
                ))
            }
        };
        Ok(need)
    }

    fn uses(&self, r: &Renderer, _: &FrameInputs) -> Vec<Use> {
        let mut uses = InterpolatePass::uses(&r.geom.buffers);
        if r.geom.culled_interpolation {
            uses.push(access(&r.geom.visibility, AccessType::ComputeShaderReadOther));
        }
        uses
    }

    fn prepare(&self, r: &mut Renderer) -> anyhow::Result<()> {
        if r.geom.culled_interpolation {
            r.geom.visibility.write_pod(&r.geom.flags)?;
        }
        Ok(())
    }

    fn record(&self, r: &mut Renderer, scope: &mut PassScope<'_>, _: &FrameInputs) -> anyhow::Result<()> {
        let cmd = scope.cmd();
        let geom = &r.geom.buffers;
        if r.geom.culled_interpolation {
            // The flags cover the drawn hairs only.
            let push = InterpolatePush {
                hair_count: r.geom.lod.drawn,
                ..geom.interpolate_push()
            };
            r.geom.interpolate_culled.dispatch_linear(
                cmd,
                &[
                    Bound::Buffer(scope.buffer(geom.smooth())),
                    Bound::Buffer(scope.buffer(geom.hair_params())),
                    Bound::Buffer(scope.buffer(geom.vertices())),
                    Bound::Buffer(scope.buffer(geom.sample_map())),
                    Bound::Buffer(scope.buffer(&r.geom.visibility)),
                ],
                bytemuck::bytes_of(&push),
                push.group_count(),
            );
        } else {
            r.geom.passes.interpolate.record(cmd, geom);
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
    let hairs = &r.groom.geometry.layout.hairs;
    let Some(positions) = r.sim.rest.positions() else {
        return vec![true; hairs.len()];
    };
    // The sphere comes from the guides as last read back; when the simulation runs this frame
    // they move on: by about the last frame's displacement (doubled), the opacity maps'
    // one-frame pad, and the head's own motion carried to the farthest guide vertex.
    let motion_pad = if sim_runs {
        let last_disp = r
            .sim
            .rest
            .last()
            .map_or(0.0, |m| m.max_speed_mps * r.sim.simulated_s);
        let from = r.sim.gpu.clock().pose();
        let reach = positions
            .iter()
            .map(|p| (DVec3::new(p[0].into(), p[1].into(), p[2].into()) - from.translation_m).length())
            .fold(0.0f64, f64::max);
        let turn = (r.frame.head_pose.rotation * from.rotation.inverse())
            .to_axis_angle()
            .1;
        let turn = if turn > std::f64::consts::PI {
            std::f64::consts::TAU - turn
        } else {
            turn
        };
        let head = (r.frame.head_pose.translation_m - from.translation_m).length() + turn.abs() * reach;
        (2.0 * last_disp + head) as f32 + SPHERE_PAD_M
    } else {
        0.0
    };
    let bounds = cull::triangle_bounds(
        positions,
        r.groom.geometry.guides.vertices_per_guide,
        hairs,
        motion_pad,
    );
    let aspect = r.targets.width as f32 / r.targets.height.max(1) as f32;
    let frustum = Frustum::new(
        camera.view_proj(aspect),
        camera.eye_m,
        camera.pixel_size_m(1.0, r.targets.height),
    );
    let sweep = if shadows {
        -toward_light * (2.0 * r.shadows.sphere.radius_m)
    } else {
        Vec3::ZERO
    };
    cull::visible_hairs(hairs, &bounds, &frustum, sweep)
}
