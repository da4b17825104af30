//! The device buffers of the geometry stage for one groom, and the counts that size them.

use std::sync::Arc;

use vk_core::{vk, Buffer, Context, MemoryLocation};

use crate::gpu_layout::{
    guide_positions_vec4, hair_interp_params, InterpolatePush, RenderVertex, SmoothVertex, TessellatePush,
    GEOM_WORKGROUP_SIZE,
};
use crate::scene::SceneGeometry;
use crate::{GeomError, GuideHairs, RenderHairLayout};

/// The sizes of one groom's geometry stage, validated so every shader index fits in `u32` and
/// every buffer in `maxStorageBufferRange` (dispatches of any count are split over a 2D grid of
/// workgroups: `vk_core::dispatch_grid`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GeomCounts {
    /// Number of guides.
    pub guide_count: u32,
    /// Vertices per guide (>= 2).
    pub vertices_per_guide: u32,
    /// Tessellation samples per Bezier segment (>= 1).
    pub points_per_segment: u32,
    /// Samples per smooth guide and per render hair: `(vertices_per_guide - 1) * points_per_segment`.
    pub points_per_hair: u32,
    /// Number of render hairs.
    pub hair_count: u32,
}

impl GeomCounts {
    /// Validates `guides` and `layout` (non-empty, guide indices in range, finite weights) and the
    /// resulting sizes against `max_storage_buffer_range` bytes.
    pub fn new(
        guides: &GuideHairs,
        layout: &RenderHairLayout,
        points_per_segment: usize,
        max_storage_buffer_range: u64,
    ) -> Result<Self, GeomError> {
        let invalid = |what: String| GeomError::InvalidInput {
            what: format!("GPU geometry: {what}"),
        };
        let n = guides.vertices_per_guide;
        if n < 2 || guides.positions.is_empty() || !guides.positions.len().is_multiple_of(n) {
            return Err(invalid(format!(
                "{} guide vertices at {n} per guide (need n >= 2 and a non-zero multiple of n)",
                guides.positions.len()
            )));
        }
        if points_per_segment == 0 {
            return Err(invalid("points_per_segment is 0".into()));
        }
        if layout.hairs.is_empty() {
            return Err(invalid("the render-hair layout is empty".into()));
        }
        let guide_count = guides.guide_count();
        for (h, hair) in layout.hairs.iter().enumerate() {
            if let Some(&g) = hair.guides.iter().find(|&&g| g as usize >= guide_count) {
                return Err(invalid(format!(
                    "hair {h}: guide index {g} >= guide count {guide_count}"
                )));
            }
            if !hair.weights.iter().all(|w| w.is_finite()) || !hair.offset_tip_m.is_finite() {
                return Err(invalid(format!(
                    "hair {h}: weights {:?} / offset {} not finite",
                    hair.weights, hair.offset_tip_m
                )));
            }
        }
        let points_per_hair = (n - 1).checked_mul(points_per_segment);
        if points_per_hair.is_some_and(|p| p < 2) {
            // s = j / (P - 1) needs two samples; the interpolation shader writes nothing below.
            return Err(invalid(format!(
                "{} points per hair (need >= 2)",
                (n - 1) * points_per_segment
            )));
        }
        let to_u32 = |v: Option<usize>, what: &str| {
            v.and_then(|v| u32::try_from(v).ok())
                .ok_or_else(|| invalid(format!("{what} does not fit in u32")))
        };
        let counts = Self {
            guide_count: to_u32(Some(guide_count), "guide count")?,
            vertices_per_guide: to_u32(Some(n), "vertices per guide")?,
            points_per_segment: to_u32(Some(points_per_segment), "points per segment")?,
            points_per_hair: to_u32(points_per_hair, "points per hair")?,
            hair_count: to_u32(Some(layout.hairs.len()), "hair count")?,
        };
        let smooth = to_u32(
            guide_count.checked_mul(counts.points_per_hair as usize),
            "smooth sample count",
        )?;
        to_u32(
            layout.hairs.len().checked_mul(counts.points_per_hair as usize),
            "render vertex count",
        )?;
        // Tessellation runs one invocation per sample, interpolation one per hair, each on a
        // 2D grid of workgroups past 65,535 (vk_core::dispatch_grid): any u32 count fits.
        debug_assert!(vk_core::dispatch_grid(vk_core::group_count(smooth, GEOM_WORKGROUP_SIZE)).is_some());
        for (what, bytes) in [
            ("smooth guides", counts.smooth_bytes()),
            ("render vertices", counts.vertex_bytes()),
            ("hair params", counts.hair_params_bytes()),
            ("guide positions", counts.guide_position_bytes()),
        ] {
            if bytes > max_storage_buffer_range {
                return Err(invalid(format!(
                    "{what}: {bytes} bytes exceed maxStorageBufferRange ({max_storage_buffer_range})"
                )));
            }
        }
        Ok(counts)
    }

    /// Smooth samples: `guide_count * points_per_hair`.
    pub fn smooth_count(&self) -> u32 {
        self.guide_count * self.points_per_hair
    }

    /// Render vertices: `hair_count * points_per_hair`.
    pub fn vertex_count(&self) -> u32 {
        self.hair_count * self.points_per_hair
    }

    /// Bytes of the guide position buffer (`vec4` per guide vertex).
    pub fn guide_position_bytes(&self) -> u64 {
        u64::from(self.guide_count) * u64::from(self.vertices_per_guide) * 16
    }

    /// Bytes of [`GeomBuffers::smooth`].
    pub fn smooth_bytes(&self) -> u64 {
        u64::from(self.smooth_count()) * std::mem::size_of::<SmoothVertex>() as u64
    }

    /// Bytes of [`GeomBuffers::vertices`].
    pub fn vertex_bytes(&self) -> u64 {
        u64::from(self.vertex_count()) * std::mem::size_of::<RenderVertex>() as u64
    }

    /// Bytes of [`GeomBuffers::hair_params`].
    pub fn hair_params_bytes(&self) -> u64 {
        u64::from(self.hair_count) * std::mem::size_of::<crate::gpu_layout::HairInterpParams>() as u64
    }

    /// Push constants of `tessellate.comp`.
    pub fn tessellate_push(&self) -> TessellatePush {
        TessellatePush {
            guide_count: self.guide_count,
            vertices_per_guide: self.vertices_per_guide,
            points_per_segment: self.points_per_segment,
            points_per_hair: self.points_per_hair,
        }
    }

    /// Push constants of `interpolate.comp`.
    pub fn interpolate_push(&self) -> InterpolatePush {
        InterpolatePush {
            hair_count: self.hair_count,
            guide_count: self.guide_count,
            points_per_hair: self.points_per_hair,
            kept_points: self.points_per_hair,
        }
    }
}

/// One groom's device buffers (device-local, named, freed on drop):
/// - `smooth`: [`SmoothVertex`] per tessellated guide sample, guide-major (STORAGE);
/// - `hair_params`: [`crate::gpu_layout::HairInterpParams`] per render hair, uploaded here (STORAGE);
/// - `vertices`: [`RenderVertex`] per render vertex, hair-major (STORAGE | VERTEX_BUFFER).
///
/// All three also have TRANSFER_SRC | TRANSFER_DST, so tools and tests can read them back or
/// preset them. The guide positions are not owned here: the simulation's position buffer (or
/// [`guide_position_buffer`] for a static groom) is passed to the tessellation pass.
pub struct GeomBuffers {
    smooth: Buffer,
    hair_params: Buffer,
    vertices: Buffer,
    sample_map: Buffer,
    kept_points: u32,
    counts: GeomCounts,
}

impl GeomBuffers {
    /// Allocates the buffers for `guides` tessellated at `points_per_segment` and the render
    /// hairs of `layout`, and uploads the per-hair interpolation parameters (waits for the upload).
    pub fn new(
        ctx: &Arc<Context>,
        guides: &GuideHairs,
        layout: &RenderHairLayout,
        points_per_segment: usize,
    ) -> Result<Self, GeomError> {
        let counts = GeomCounts::new(
            guides,
            layout,
            points_per_segment,
            u64::from(ctx.info().max_storage_buffer_range),
        )?;
        let transfer = vk::BufferUsageFlags::TRANSFER_SRC | vk::BufferUsageFlags::TRANSFER_DST;
        let smooth = Buffer::new(
            ctx,
            "geom smooth guides",
            counts.smooth_bytes(),
            vk::BufferUsageFlags::STORAGE_BUFFER | transfer,
            MemoryLocation::GpuOnly,
        )?;
        let hair_params = Buffer::from_slice(
            ctx,
            "geom hair params",
            vk::BufferUsageFlags::STORAGE_BUFFER,
            &hair_interp_params(layout),
        )?;
        let vertices = Buffer::new(
            ctx,
            "geom render vertices",
            counts.vertex_bytes(),
            vk::BufferUsageFlags::STORAGE_BUFFER | vk::BufferUsageFlags::VERTEX_BUFFER | transfer,
            MemoryLocation::GpuOnly,
        )?;
        let every: Vec<u32> = (0..counts.points_per_hair).collect();
        let mut sample_map = Buffer::new(
            ctx,
            "geom sample map",
            u64::from(counts.points_per_hair) * 4,
            vk::BufferUsageFlags::STORAGE_BUFFER,
            MemoryLocation::CpuToGpu,
        )?;
        sample_map.write_pod(&every)?;
        Ok(Self {
            smooth,
            hair_params,
            vertices,
            sample_map,
            kept_points: counts.points_per_hair,
            counts,
        })
    }

    /// [`Self::new`] for a scene's guides, layout and tessellation rate.
    pub fn for_scene(ctx: &Arc<Context>, scene: &SceneGeometry) -> Result<Self, GeomError> {
        Self::new(ctx, &scene.guides, &scene.layout, scene.params.points_per_segment)
    }

    /// Tessellated guide samples ([`SmoothVertex`], guide-major).
    pub fn smooth(&self) -> &Buffer {
        &self.smooth
    }

    /// Per-hair interpolation parameters.
    pub fn hair_params(&self) -> &Buffer {
        &self.hair_params
    }

    /// Render-hair vertices ([`RenderVertex`], hair-major); the hair pass's vertex buffer.
    pub fn vertices(&self) -> &Buffer {
        &self.vertices
    }

    /// The curve level of detail's sample map (host-written `u32`s: vertex `q` of every hair
    /// at smooth sample `map[q]`; every sample at first).
    pub fn sample_map(&self) -> &Buffer {
        &self.sample_map
    }

    /// Vertices per render hair as the sample map stands.
    pub fn kept_points(&self) -> u32 {
        self.kept_points
    }

    /// Writes the sample map: the smooth samples every hair keeps, increasing, the root first
    /// and the tip last (`hair_geom::curve_lod::CurveLevels::kept`). Host-visible: call it
    /// with no interpolation in flight.
    pub fn write_sample_map(&mut self, kept: &[u32]) -> Result<(), GeomError> {
        let p = self.counts.points_per_hair;
        let ordered = kept.windows(2).all(|w| w[0] < w[1]);
        if kept.len() < 2 || !ordered || kept[0] != 0 || kept[kept.len() - 1] != p - 1 {
            return Err(GeomError::InvalidInput {
                what: format!("sample map {kept:?}: increasing from 0 to {} needed", p - 1),
            });
        }
        self.sample_map.write_pod(kept)?;
        self.kept_points = kept.len() as u32;
        Ok(())
    }

    /// The interpolation's push constants at the sample map's level of detail.
    pub fn interpolate_push(&self) -> InterpolatePush {
        InterpolatePush {
            kept_points: self.kept_points,
            ..self.counts.interpolate_push()
        }
    }

    /// The counts the buffers were sized for.
    pub fn counts(&self) -> &GeomCounts {
        &self.counts
    }
}

/// A device-local STORAGE buffer of `guides`' positions as `vec4` (guide-major, the layout of the
/// simulation's position buffer), for a static groom or tests.
pub fn guide_position_buffer(ctx: &Arc<Context>, guides: &GuideHairs) -> Result<Buffer, GeomError> {
    Ok(Buffer::from_slice(
        ctx,
        "geom guide positions",
        vk::BufferUsageFlags::STORAGE_BUFFER,
        &guide_positions_vec4(guides),
    )?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scalp_triangulation::RenderHair;
    use glam::{Vec2, Vec3};

    fn guides(count: usize, n: usize) -> GuideHairs {
        GuideHairs {
            vertices_per_guide: n,
            positions: (0..count * n).map(|i| Vec3::new(i as f32, 0.0, 0.0)).collect(),
            root_normals: vec![Vec3::Y; count],
        }
    }

    fn layout(hairs: usize, guide: u32) -> RenderHairLayout {
        RenderHairLayout {
            hairs: vec![
                RenderHair {
                    triangle: 0,
                    guides: [0, 1, guide],
                    weights: [0.2, 0.3, 0.5],
                    offset_tip_m: Vec2::ZERO,
                };
                hairs
            ],
        }
    }

    #[test]
    fn counts_of_the_default_groom() {
        let c = GeomCounts::new(&guides(762, 7), &layout(4095, 2), 5, 1 << 27).unwrap();
        // The seed's numbers: 762 x 30 smooth samples, 4,095 x 30 = 122,850 render vertices.
        assert_eq!(
            (c.points_per_hair, c.smooth_count(), c.vertex_count()),
            (30, 22_860, 122_850)
        );
        assert_eq!(c.vertex_bytes(), 122_850 * 32);
        assert_eq!(c.smooth_bytes(), 22_860 * 32);
        assert_eq!(c.hair_params_bytes(), 4095 * 48);
        assert_eq!(c.guide_position_bytes(), 5334 * 16);
        assert_eq!(c.tessellate_push().group_count(), 358);
        assert_eq!(c.interpolate_push().group_count(), 64);
    }

    #[test]
    fn bad_inputs_are_errors_naming_the_problem() {
        let msg = |r: Result<GeomCounts, GeomError>| r.unwrap_err().to_string();
        let e = msg(GeomCounts::new(&guides(3, 7), &layout(5, 3), 5, 1 << 27));
        assert!(e.contains("guide index 3"), "{e}");
        let e = msg(GeomCounts::new(&guides(3, 1), &layout(5, 2), 5, 1 << 27));
        assert!(e.contains("n >= 2"), "{e}");
        let e = msg(GeomCounts::new(&guides(3, 7), &layout(5, 2), 0, 1 << 27));
        assert!(e.contains("points_per_segment"), "{e}");
        let e = msg(GeomCounts::new(&guides(3, 2), &layout(5, 2), 1, 1 << 27));
        assert!(e.contains("1 points per hair"), "{e}");
        let e = msg(GeomCounts::new(&guides(3, 7), &layout(0, 2), 5, 1 << 27));
        assert!(e.contains("empty"), "{e}");
        let mut nan = layout(2, 2);
        nan.hairs[1].weights[0] = f32::NAN;
        let e = msg(GeomCounts::new(&guides(3, 7), &nan, 5, 1 << 27));
        assert!(e.contains("hair 1"), "{e}");
        // 4,095 x 30 x 32 B = 3.93 MB of vertices against a 1 MB limit.
        let e = msg(GeomCounts::new(&guides(762, 7), &layout(4095, 2), 5, 1 << 20));
        assert!(
            e.contains("render vertices") && e.contains("maxStorageBufferRange"),
            "{e}"
        );
        // 2 guides x 2,097,152 samples need 65,536 groups of 64, one past what one dimension
        // of a dispatch guarantees: accepted, and dispatched on two rows of groups.
        let c = GeomCounts::new(&guides(2, 2), &layout(1, 1), 65_536 * 32, u64::MAX).unwrap();
        assert_eq!(c.tessellate_push().group_count(), 65_536);
        assert_eq!(vk_core::dispatch_grid(65_536), Some([32_768, 2, 1]));
    }
}
