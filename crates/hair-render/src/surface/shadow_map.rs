//! The character's own shadow: a depth map of every surface seen from the key light, over the
//! character's whole bounding sphere (the opacity maps cover the hair's sphere alone, so the
//! head's shadow on the shoulders fell outside them). The surfaces read it with a 4 x 4
//! percentage-closer filter (`surface.frag`: `surface_self_shadow`) and multiply the hair's
//! transmittance from the opacity maps into it.

use std::sync::Arc;

use glam::{Mat4, Vec3};
use vk_core::access::AccessType;
use vk_core::pipeline::{Blend, GraphicsPipeline, GraphicsPipelineDesc};
use vk_core::{vk, Context, Image};

use super::SurfaceVertex;

/// Side of the map (texels): 1024 over Sintel's 0.6 m bust is 0.6 mm a texel (at 2048 the pass
/// cost 54 ms a redraw on lavapipe at 640x480, about four times this).
pub const SURFACE_SHADOW_MAP_SIDE: u32 = 1024;
/// The map's depth format.
pub const SURFACE_SHADOW_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

/// The light's orthographic frame around a sphere: world to clip (Vulkan depth 0..1), looking
/// along `-toward_light`, the sphere filling the map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceShadowFrame {
    /// World to light clip.
    pub world_to_clip: Mat4,
    /// The sphere's radius (m): a texel is `2 r / side` wide, the depth range `2 r` deep.
    pub radius_m: f32,
}

impl SurfaceShadowFrame {
    /// The frame for a sphere at `centre_m` of `radius_m` and the unit `toward_light`.
    pub fn new(centre_m: Vec3, radius_m: f32, toward_light: Vec3) -> Self {
        let l = toward_light.normalize_or(Vec3::Y);
        let up = if l.y.abs() > 0.99 { Vec3::Z } else { Vec3::Y };
        let r = radius_m.max(1e-3);
        let view = Mat4::look_at_rh(centre_m + l * r, centre_m, up);
        let proj = Mat4::orthographic_rh(-r, r, -r, r, 0.0, 2.0 * r);
        Self {
            world_to_clip: proj * view,
            radius_m: r,
        }
    }

    /// Map coordinates of `world`: (u, v) in 0..1 (rows top-down, as the rasterizer lays clip
    /// y = -1 on row 0) and depth in 0..1 (0 nearest the light).
    pub fn map_coords(&self, world: Vec3) -> Vec3 {
        let c = self.world_to_clip.project_point3(world);
        Vec3::new(0.5 * c.x + 0.5, 0.5 * c.y + 0.5, c.z)
    }
}

/// The map: a depth image, rendered by [`SurfaceShadowPass`], sampled by the surface pass.
pub struct SurfaceShadowMap {
    image: Image,
}

impl SurfaceShadowMap {
    /// How the surface pass reads it.
    pub const SAMPLED_ACCESS: AccessType = AccessType::FragmentShaderReadSampledImage;
    /// How the pass writes it.
    pub const DEPTH_ACCESS: AccessType = AccessType::DepthAttachmentWrite;

    /// A map of [`SURFACE_SHADOW_MAP_SIDE`] squared (not drawn yet).
    pub fn new(ctx: &Arc<Context>) -> vk_core::Result<Self> {
        let side = SURFACE_SHADOW_MAP_SIDE;
        let usage = vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT | vk::ImageUsageFlags::SAMPLED;
        let image = Image::new_2d(
            ctx,
            "surface shadow map",
            SURFACE_SHADOW_FORMAT,
            side,
            side,
            1,
            usage,
        )?;
        Ok(Self { image })
    }

    /// The image.
    pub fn image(&self) -> &Image {
        &self.image
    }
}

/// Draws every surface's depth into a [`SurfaceShadowMap`].
pub struct SurfaceShadowPass {
    ctx: Arc<Context>,
    pipeline: GraphicsPipeline,
}

impl SurfaceShadowPass {
    /// How it reads the surfaces' vertices.
    pub const VERTICES_ACCESS: AccessType = AccessType::VertexBuffer;

    /// The depth-only pipeline.
    pub fn new(ctx: &Arc<Context>) -> vk_core::Result<Self> {
        let vb = [vk::VertexInputBindingDescription {
            binding: 0,
            stride: std::mem::size_of::<SurfaceVertex>() as u32,
            input_rate: vk::VertexInputRate::VERTEX,
        }];
        let va = [vk::VertexInputAttributeDescription {
            location: 0,
            binding: 0,
            format: vk::Format::R32G32B32_SFLOAT,
            offset: std::mem::offset_of!(SurfaceVertex, position) as u32,
        }];
        let pipeline = GraphicsPipeline::new(
            ctx,
            &GraphicsPipelineDesc {
                name: "surface shadow",
                vertex: crate::shaders::SURFACE_SHADOW_VERT,
                fragment: crate::shaders::SURFACE_SHADOW_FRAG,
                bindings: &[],
                push_size: 64,
                vertex_bindings: &vb,
                vertex_attributes: &va,
                topology: vk::PrimitiveTopology::TRIANGLE_LIST,
                primitive_restart: false,
                color: &[] as &[(vk::Format, Blend)],
                depth_format: Some(SURFACE_SHADOW_FORMAT),
                depth_test: true,
                depth_write: true,
                cull: vk::CullModeFlags::NONE,
                spec: &[],
            },
        )?;
        Ok(Self {
            ctx: Arc::clone(ctx),
            pipeline,
        })
    }

    /// Records the map's rendering scope (cleared to the far plane) and the draw of `index_count`
    /// indices of `vertex_buffer` / `index_buffer`, placed by `model_to_world` in `frame`. The
    /// map must be in `DEPTH_ATTACHMENT_OPTIMAL` ([`SurfaceShadowMap::DEPTH_ACCESS`]).
    pub fn record(
        &self,
        cmd: vk::CommandBuffer,
        map: &SurfaceShadowMap,
        (vertex_buffer, index_buffer, index_count): (vk::Buffer, vk::Buffer, u32),
        model_to_world: Mat4,
        frame: &SurfaceShadowFrame,
    ) {
        let side = SURFACE_SHADOW_MAP_SIDE;
        let depth = vk_core::rendering::cleared_depth_stored(map.image.view());
        let extent = vk::Extent2D {
            width: side,
            height: side,
        };
        // SAFETY: cmd is recording outside a scope; the graph put the map in its attachment
        // layout.
        unsafe { vk_core::rendering::cmd_begin_full(&self.ctx, cmd, extent, &[], Some(&depth)) };
        let push = (frame.world_to_clip * model_to_world).to_cols_array();
        self.pipeline.bind(cmd, &[], bytemuck::bytes_of(&push));
        // SAFETY: inside the scope with the pipeline bound; the buffers are live and hold
        // `index_count` indices of vertices in range (the caller's layout).
        unsafe {
            let d = self.ctx.device();
            d.cmd_bind_vertex_buffers(cmd, 0, &[vertex_buffer], &[0]);
            d.cmd_bind_index_buffer(cmd, index_buffer, 0, vk::IndexType::UINT32);
            d.cmd_draw_indexed(cmd, index_count, 1, 0, 0, 0);
            d.cmd_end_rendering(cmd);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sphere_fills_the_map_and_depth_grows_away_from_the_light() {
        let centre = Vec3::new(0.1, -0.2, 0.05);
        let toward = Vec3::new(0.45, 0.75, 0.5).normalize();
        let f = SurfaceShadowFrame::new(centre, 0.3, toward);
        let c = f.map_coords(centre);
        assert!((c - Vec3::new(0.5, 0.5, 0.5)).length() < 1e-5, "{c}");
        let near = f.map_coords(centre + toward * 0.3);
        let far = f.map_coords(centre - toward * 0.3);
        assert!(near.z.abs() < 1e-5 && (far.z - 1.0).abs() < 1e-5, "{near} {far}");
        // A point on the sphere's rim, across the light, lands on the map's edge.
        let side = toward.cross(Vec3::Y).normalize();
        let rim = f.map_coords(centre + side * 0.3);
        let edge = (rim.x - 0.5).abs().max((rim.y - 0.5).abs());
        assert!((edge - 0.5).abs() < 1e-4, "{rim}");
    }
}
