//! A groom uploaded for the build pass, for tests and benchmarks (the engine draws hair_geom's
//! render-hair buffers directly).

use std::sync::Arc;

use vk_core::{vk, Buffer, Context};

use super::build::HairDraw;
use crate::shadow::{line_list_indices, ShadowError, Strands};

pub use crate::hair_vertex::HairVertex;

/// Vertices of `strands` with [`Strands::polyline_tangents`].
pub fn hair_vertices(strands: &Strands<'_>) -> Vec<HairVertex> {
    let n = strands.vertices_per_hair();
    strands
        .positions()
        .iter()
        .zip(strands.polyline_tangents())
        .enumerate()
        .map(|(i, (p, t))| HairVertex {
            position: p.to_array(),
            s: (i % n) as f32 / (n - 1) as f32,
            tangent: t.to_array(),
            hair_id: (i / n) as u32,
        })
        .collect()
}

/// Device-local vertex and index buffers of a groom.
pub struct GpuGroom {
    vertices: Buffer,
    indices: Buffer,
    index_count: u32,
}

impl GpuGroom {
    /// Uploads `strands` (an empty groom gets 4-byte placeholder buffers and draws nothing).
    pub fn upload(ctx: &Arc<Context>, strands: &Strands<'_>) -> Result<Self, ShadowError> {
        let vertices = hair_vertices(strands);
        let indices = line_list_indices(strands.hair_count() as u32, strands.vertices_per_hair() as u32);
        let placeholder = [0_u32];
        let vertex_bytes: &[u8] = if vertices.is_empty() {
            bytemuck::cast_slice(&placeholder)
        } else {
            bytemuck::cast_slice(&vertices)
        };
        let index_data: &[u32] = if indices.is_empty() {
            &placeholder
        } else {
            &indices
        };
        Ok(Self {
            vertices: Buffer::from_slice(
                ctx,
                "groom vertices",
                // Storage too: the density volume's splat reads them by compute.
                vk::BufferUsageFlags::VERTEX_BUFFER | vk::BufferUsageFlags::STORAGE_BUFFER,
                vertex_bytes,
            )?,
            indices: Buffer::from_slice(
                ctx,
                "groom indices",
                vk::BufferUsageFlags::INDEX_BUFFER | vk::BufferUsageFlags::STORAGE_BUFFER,
                index_data,
            )?,
            index_count: indices.len() as u32,
        })
    }

    /// The draw for [`super::OsmBuildPass::record`].
    pub fn draw(&self) -> HairDraw {
        HairDraw {
            vertex_buffer: self.vertices.raw(),
            index_buffer: self.indices.raw(),
            index_count: self.index_count,
        }
    }
}
