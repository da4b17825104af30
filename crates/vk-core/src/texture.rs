//! Sampled textures with a mip chain, uploaded once from host memory (the character's colour
//! and specular maps), and the trilinear sampler they are read through.

use std::sync::Arc;

use crate::access::{self, AccessType};
use crate::error::{VkError, VkResultExt as _};
use crate::memory::{aspect_of, Buffer, Image};
use crate::{vk, Context, MemoryLocation, Result};

/// Mip levels of a full chain for a `width` x `height` image: down to 1 x 1.
pub fn full_mip_count(width: u32, height: u32) -> u32 {
    32 - width.max(height).max(1).leading_zeros()
}

/// Side of mip level `level` of a `side`-texel axis (at least 1).
pub fn mip_side(side: u32, level: u32) -> u32 {
    (side >> level.min(31)).max(1)
}

impl Image {
    /// A sampled `width` x `height` image of `mips` levels (each a tightly packed level of
    /// [`mip_side`] texels per axis), uploaded from `levels` and left ready for `next`. Its
    /// bytes per texel are `texel_bytes`. Waits for the copy.
    pub fn new_2d_mipped(
        ctx: &Arc<Context>,
        name: &str,
        format: vk::Format,
        (width, height): (u32, u32),
        levels: &[&[u8]],
        texel_bytes: u64,
        next: AccessType,
    ) -> Result<Self> {
        let mips = levels.len() as u32;
        if mips == 0 || mips > full_mip_count(width, height) {
            return Err(VkError::Usage(format!(
                "texture {name}: {mips} mip levels for {width}x{height} (1..={})",
                full_mip_count(width, height)
            )));
        }
        let mut offsets = Vec::with_capacity(levels.len());
        let mut total = 0u64;
        for (level, bytes) in levels.iter().enumerate() {
            let (w, h) = (mip_side(width, level as u32), mip_side(height, level as u32));
            let want = u64::from(w) * u64::from(h) * texel_bytes;
            if bytes.len() as u64 != want {
                return Err(VkError::Usage(format!(
                    "texture {name}: level {level} has {} bytes, {w}x{h} needs {want}",
                    bytes.len()
                )));
            }
            offsets.push(total);
            total += want;
        }
        let usage = vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST;
        let image = Self::create(ctx, name, format, (width, height, 1, mips), usage, false)?;
        let mut staging = Buffer::new(
            ctx,
            &format!("{name} upload"),
            total,
            vk::BufferUsageFlags::TRANSFER_SRC,
            MemoryLocation::CpuToGpu,
        )?;
        staging.write_bytes(&levels.concat())?;
        let regions: Vec<vk::BufferImageCopy> = offsets
            .iter()
            .enumerate()
            .map(|(level, &offset)| {
                vk::BufferImageCopy::default()
                    .buffer_offset(offset)
                    .image_subresource(
                        vk::ImageSubresourceLayers::default()
                            .aspect_mask(aspect_of(format))
                            .mip_level(level as u32)
                            .base_array_layer(0)
                            .layer_count(1),
                    )
                    .image_extent(vk::Extent3D {
                        width: mip_side(width, level as u32),
                        height: mip_side(height, level as u32),
                        depth: 1,
                    })
            })
            .collect();
        ctx.submit_and_wait(|cmd| {
            let range = image.full_range();
            access::cmd_image_barrier(
                ctx,
                cmd,
                image.raw,
                range,
                &[AccessType::Nothing],
                &[AccessType::TransferWrite],
                true,
            );
            // SAFETY: every level is in TRANSFER_DST_OPTIMAL after the barrier; the staging
            // buffer holds every region (sizes checked above), written by the host before
            // this submission.
            unsafe {
                ctx.device().cmd_copy_buffer_to_image(
                    cmd,
                    staging.raw(),
                    image.raw,
                    vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                    &regions,
                )
            };
            access::cmd_image_barrier(
                ctx,
                cmd,
                image.raw,
                range,
                &[AccessType::TransferWrite],
                &[next],
                false,
            );
            Ok(())
        })?;
        let mut image = image;
        image.set_initial_access(next);
        Ok(image)
    }

    /// Mip levels.
    pub fn mip_count(&self) -> u32 {
        self.mips
    }
}

/// A trilinear, repeating sampler over every mip level (no anisotropy: it has crashed
/// llvmpipe's compiler): the character's textures.
pub fn trilinear_repeat(ctx: &Arc<Context>, name: &str) -> Result<crate::pipeline::Sampler> {
    let info = vk::SamplerCreateInfo::default()
        .mag_filter(vk::Filter::LINEAR)
        .min_filter(vk::Filter::LINEAR)
        .mipmap_mode(vk::SamplerMipmapMode::LINEAR)
        .address_mode_u(vk::SamplerAddressMode::REPEAT)
        .address_mode_v(vk::SamplerAddressMode::REPEAT)
        .address_mode_w(vk::SamplerAddressMode::REPEAT)
        .anisotropy_enable(false)
        .min_lod(0.0)
        .max_lod(vk::LOD_CLAMP_NONE);
    // SAFETY: valid create info.
    let raw = unsafe { ctx.device().create_sampler(&info, None) }.ctx("vkCreateSampler")?;
    ctx.set_name(raw, name);
    Ok(crate::pipeline::Sampler::from_raw(ctx, raw))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_full_chain_ends_at_one_texel() {
        assert_eq!(full_mip_count(1, 1), 1);
        assert_eq!(full_mip_count(2048, 1024), 12);
        assert_eq!(full_mip_count(5, 3), 3);
        assert_eq!(mip_side(1024, 11), 1);
        assert_eq!(mip_side(2048, 11), 1);
        assert_eq!(mip_side(5, 1), 2);
    }
}
