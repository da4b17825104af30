//! The resolve path's per-pixel fragment lists (a per-pixel linked list, TressFX's PPLL): the
//! hair fragments of a frame, each a [`FragmentNode`] in one pool linked from its pixel's head
//! pointer, built by [`crate::resolve::HairListPass`] and composited by
//! [`crate::resolve::HairResolvePass`]. Shaders: `shaders/render/fragment_list.glsl` (layout),
//! `hair_list.vert|frag`, `hair_resolve.frag`.
//!
//! The CPU side reads the lists back ([`FragmentLists::read_back`]) and composites them in f64:
//! [`CpuFragmentLists::resolve_exact`] sorts every fragment of a pixel (the reference of the
//! transparency error) and [`CpuFragmentLists::resolve_k_nearest`] is the resolve shader's
//! algorithm (its test).

use std::sync::Arc;
use vk_core::access::{cmd_buffer_barrier, AccessType};
use vk_core::pipeline::{BindingDesc, Bound, DescriptorKind};
use vk_core::{vk, Buffer, Context, Image, MemoryLocation};

/// The end of a list (`LIST_END` in fragment_list.glsl): an empty pixel's head, a last node's
/// `next`.
pub const LIST_END: u32 = u32::MAX;

/// One hair fragment (std430, 16 bytes; `FragmentNode` in fragment_list.glsl).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct FragmentNode {
    /// Premultiplied RGBA as four IEEE halves: `packHalf2x16(rg)`, `packHalf2x16(ba)`.
    pub colour: [u32; 2],
    /// Window depth, 0 near .. 1 far.
    pub depth: f32,
    /// The pixel's next node ([`LIST_END`] at the last).
    pub next: u32,
}

impl FragmentNode {
    /// The premultiplied colour.
    pub fn rgba(&self) -> [f64; 4] {
        let half = |bits: u32| f64::from(half::f16::from_bits(bits as u16).to_f32());
        let [a, b] = self.colour;
        [half(a & 0xffff), half(a >> 16), half(b & 0xffff), half(b >> 16)]
    }
}

/// First binding of the lists in the list and resolve shaders (`FL_BINDING_BASE`).
pub const FRAGMENT_LIST_BINDING_BASE: u32 = 1;

/// The lists' bindings (count, pool, heads), at [`FRAGMENT_LIST_BINDING_BASE`].
pub fn fragment_list_bindings() -> [BindingDesc; 3] {
    let b = FRAGMENT_LIST_BINDING_BASE;
    [
        BindingDesc {
            binding: b,
            kind: DescriptorKind::StorageBuffer,
            name: "fragment_count",
        },
        BindingDesc {
            binding: b + 1,
            kind: DescriptorKind::StorageBuffer,
            name: "fragment_nodes",
        },
        BindingDesc {
            binding: b + 2,
            kind: DescriptorKind::StorageImage,
            name: "fragment_heads",
        },
    ]
}

/// The fragment lists of one `width` x `height` target: the pool, its counter, the heads.
pub struct FragmentLists {
    count: Buffer,
    nodes: Buffer,
    heads: Image,
    capacity: u32,
    width: u32,
    height: u32,
}

impl FragmentLists {
    /// How the clear ([`Self::record_clear`]) writes the counter and the heads.
    pub const CLEAR_ACCESS: AccessType = AccessType::TransferWrite;
    /// How the list build reads and writes all three.
    pub const BUILD_ACCESS: AccessType = AccessType::FragmentShaderWrite;
    /// How the resolve reads them.
    pub const RESOLVE_ACCESS: AccessType = AccessType::FragmentShaderReadOther;

    /// Lists for a `width` x `height` target with room for `fragments_per_pixel` fragments per
    /// pixel on average (16 bytes each); fragments beyond the pool are dropped and counted.
    pub fn new(
        ctx: &Arc<Context>,
        width: u32,
        height: u32,
        fragments_per_pixel: u32,
    ) -> vk_core::Result<Self> {
        let capacity = u64::from(width) * u64::from(height) * u64::from(fragments_per_pixel.max(1));
        let capacity = capacity.min(u64::from(u32::MAX - 1)) as u32;
        let bytes = u64::from(capacity) * std::mem::size_of::<FragmentNode>() as u64;
        let limit = u64::from(ctx.info().max_storage_buffer_range);
        if bytes > limit {
            return Err(vk_core::VkError::Usage(format!(
                "a {width}x{height} fragment pool of {fragments_per_pixel} per pixel needs {bytes} bytes in one \
                 storage buffer; {} allows {limit} (maxStorageBufferRange): lower the fragments per pixel or \
                 the render size",
                ctx.info().name
            )));
        }
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER | vk::BufferUsageFlags::TRANSFER_SRC;
        let count = Buffer::new(
            ctx,
            "fragment count",
            4,
            storage | vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuOnly,
        )?;
        let nodes = Buffer::new(
            ctx,
            "fragment nodes",
            u64::from(capacity) * std::mem::size_of::<FragmentNode>() as u64,
            storage,
            MemoryLocation::GpuOnly,
        )?;
        let heads = Image::new_2d(
            ctx,
            "fragment heads",
            vk::Format::R32_UINT,
            width,
            height,
            1,
            vk::ImageUsageFlags::STORAGE
                | vk::ImageUsageFlags::TRANSFER_DST
                | vk::ImageUsageFlags::TRANSFER_SRC,
        )?;
        Ok(Self {
            count,
            nodes,
            heads,
            capacity,
            width,
            height,
        })
    }

    /// The pool's size in fragments.
    pub fn capacity(&self) -> u32 {
        self.capacity
    }

    /// Target size the lists were made for.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// The counter, the pool and the heads image, for a frame graph.
    pub fn resources(&self) -> (&Buffer, &Buffer, &Image) {
        (&self.count, &self.nodes, &self.heads)
    }

    /// What the list and resolve shaders bind at [`FRAGMENT_LIST_BINDING_BASE`].
    pub fn bound(&self) -> [Bound; 3] {
        [
            Bound::Buffer(self.count.raw()),
            Bound::Buffer(self.nodes.raw()),
            Bound::StorageImage(self.heads.view()),
        ]
    }

    /// Empties the lists: the counter to 0 and every head to [`LIST_END`], both written as
    /// [`Self::CLEAR_ACCESS`] (the heads image in TRANSFER_DST layout). Record outside a
    /// rendering scope.
    pub fn record_clear(&self, ctx: &Context, cmd: vk::CommandBuffer) {
        let clear = vk::ClearColorValue {
            uint32: [LIST_END; 4],
        };
        // SAFETY: cmd is recording outside a rendering scope; the graph put both in
        // TransferWrite (the image in TRANSFER_DST_OPTIMAL).
        unsafe {
            ctx.device().cmd_fill_buffer(cmd, self.count.raw(), 0, 4, 0);
            ctx.device().cmd_clear_color_image(
                cmd,
                self.heads.raw(),
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &clear,
                &[self.heads.full_range()],
            );
        }
    }

    /// Copies the lists to the host; `last` is the access of all three since the last pass
    /// that touched them (they are left in it).
    pub fn read_back(&self, ctx: &Arc<Context>, last: AccessType) -> vk_core::Result<CpuFragmentLists> {
        let heads_bytes = self.heads.download_layer(0, last, 4)?;
        let count_buf = Buffer::new(
            ctx,
            "fragment count readback",
            4,
            vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuToCpu,
        )?;
        let count = {
            copy_to_host(ctx, &self.count, &count_buf, last)?;
            count_buf.read_pod::<u32>()?[0]
        };
        let used = count.min(self.capacity).max(1);
        let bytes = u64::from(used) * std::mem::size_of::<FragmentNode>() as u64;
        let nodes_buf = Buffer::new(
            ctx,
            "fragment nodes readback",
            bytes,
            vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuToCpu,
        )?;
        copy_to_host(ctx, &self.nodes, &nodes_buf, last)?;
        let mut nodes: Vec<FragmentNode> = nodes_buf.read_pod()?;
        nodes.truncate(count.min(self.capacity) as usize);
        Ok(CpuFragmentLists {
            width: self.width,
            height: self.height,
            heads: bytemuck::pod_collect_to_vec(&heads_bytes),
            nodes,
            count,
            capacity: self.capacity,
        })
    }
}

/// Copies the first `dst.size()` bytes of `src` (last used as `last`, left so) into `dst`.
fn copy_to_host(ctx: &Arc<Context>, src: &Buffer, dst: &Buffer, last: AccessType) -> vk_core::Result<()> {
    ctx.submit_and_wait(|cmd| {
        cmd_buffer_barrier(ctx, cmd, src.raw(), &[last], &[AccessType::TransferRead]);
        let region = [vk::BufferCopy::default().size(dst.size())];
        // SAFETY: both buffers are live and at least `dst.size()` long; cmd is recording.
        unsafe { ctx.device().cmd_copy_buffer(cmd, src.raw(), dst.raw(), &region) };
        cmd_buffer_barrier(
            ctx,
            cmd,
            dst.raw(),
            &[AccessType::TransferWrite],
            &[AccessType::HostRead],
        );
        cmd_buffer_barrier(ctx, cmd, src.raw(), &[AccessType::TransferRead], &[last]);
        Ok(())
    })
}

/// The fragment lists on the host.
#[derive(Debug, Clone)]
pub struct CpuFragmentLists {
    /// Target width.
    pub width: u32,
    /// Target height.
    pub height: u32,
    /// Head node per pixel, row-major ([`LIST_END`]: none).
    pub heads: Vec<u32>,
    /// The pool's used nodes.
    pub nodes: Vec<FragmentNode>,
    /// Fragments the build counted (more than `capacity` when some were dropped).
    pub count: u32,
    /// The pool's size.
    pub capacity: u32,
}

/// A pixel's hair composite: premultiplied RGB and coverage, to be put "over" what is behind.
pub type Composite = [f64; 4];

impl CpuFragmentLists {
    /// The fragments of pixel `(x, y)` in list order (colour, depth).
    pub fn fragments(&self, x: u32, y: u32) -> Vec<([f64; 4], f32)> {
        let mut out = Vec::new();
        let mut i = self.heads[(y * self.width + x) as usize];
        while i != LIST_END && (i as usize) < self.nodes.len() && out.len() <= self.nodes.len() {
            let n = self.nodes[i as usize];
            out.push((n.rgba(), n.depth));
            i = n.next;
        }
        out
    }

    /// Fragments dropped because the pool was full.
    pub fn dropped(&self) -> u32 {
        self.count.saturating_sub(self.capacity)
    }

    /// Every fragment of every pixel sorted by depth and composited front to back, in f64: the
    /// exact reference (equal depths keep list order).
    pub fn resolve_exact(&self) -> Vec<Composite> {
        self.per_pixel(|mut f| {
            f.sort_by(|a, b| a.1.total_cmp(&b.1));
            over_front_to_back(f.iter().map(|(c, _)| *c), [0.0; 4])
        })
    }

    /// What `hair_resolve.frag` computes with `k` kept fragments (see its comments), in f64.
    pub fn resolve_k_nearest(&self, k: usize) -> Vec<Composite> {
        let k = k.max(1);
        self.per_pixel(|f| {
            let mut near: Vec<([f64; 4], f32)> = Vec::with_capacity(k);
            let (mut tail_sum, mut tail_keep) = ([0.0f64; 4], 1.0f64);
            let to_tail = |c: [f64; 4], sum: &mut [f64; 4], keep: &mut f64| {
                for ch in 0..4 {
                    sum[ch] += c[ch];
                }
                *keep *= 1.0 - c[3];
            };
            for (c, d) in f {
                if near.len() == k && d >= near[k - 1].1 {
                    to_tail(c, &mut tail_sum, &mut tail_keep);
                    continue;
                }
                if near.len() == k {
                    let (far, _) = near.pop().expect("k >= 1");
                    to_tail(far, &mut tail_sum, &mut tail_keep);
                }
                // After every nearer-or-equal one, as the shader's insertion.
                let at = near.iter().position(|(_, nd)| *nd > d).unwrap_or(near.len());
                near.insert(at, (c, d));
            }
            let tail_a = 1.0 - tail_keep;
            let tail = if tail_sum[3] > 0.0 {
                let s = tail_a / tail_sum[3];
                [tail_sum[0] * s, tail_sum[1] * s, tail_sum[2] * s, tail_a]
            } else {
                [0.0; 4]
            };
            over_front_to_back(near.iter().map(|(c, _)| *c), tail)
        })
    }

    fn per_pixel(&self, f: impl Fn(Vec<([f64; 4], f32)>) -> Composite) -> Vec<Composite> {
        (0..self.height)
            .flat_map(|y| (0..self.width).map(move |x| (x, y)))
            .map(|(x, y)| f(self.fragments(x, y)))
            .collect()
    }
}

/// `c_0 over c_1 over ... over behind`, premultiplied.
pub(crate) fn over_front_to_back(colours: impl Iterator<Item = [f64; 4]>, behind: [f64; 4]) -> Composite {
    let (mut rgb, mut t) = ([0.0f64; 3], 1.0f64);
    for c in colours.chain(std::iter::once(behind)) {
        for ch in 0..3 {
            rgb[ch] += t * c[ch];
        }
        t *= 1.0 - c[3];
    }
    [rgb[0], rgb[1], rgb[2], 1.0 - t]
}

/// sRGB 8-bit level to linear.
pub fn linear(level: u8) -> f64 {
    let x = f64::from(level) / 255.0;
    if x <= 0.04045 {
        x / 12.92
    } else {
        ((x + 0.055) / 1.055).powf(2.4)
    }
}

/// Linear to sRGB, 0..255 (unrounded).
pub fn srgb_level(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    255.0
        * if x <= 0.003_130_8 {
            12.92 * x
        } else {
            1.055 * x.powf(1.0 / 2.4) - 0.055
        }
}

/// `hair` composited over the RGBA8 sRGB image `under` (in linear light, as the blend into an
/// sRGB target does), as unrounded sRGB levels per channel.
pub fn over_srgb8(hair: &[Composite], under: &[u8]) -> Vec<[f64; 3]> {
    hair.iter()
        .zip(under.chunks_exact(4))
        .map(|(h, u)| std::array::from_fn(|c| srgb_level(h[c] + (1.0 - h[3]) * linear(u[c]))))
        .collect()
}

/// Mean and p99 over the `hair` pixels of the largest channel difference between `image`
/// (RGBA8 sRGB) and `exact` (sRGB levels).
pub fn srgb8_error(image: &[u8], exact: &[[f64; 3]], hair: &[bool]) -> (f64, f64) {
    let mut d: Vec<f64> = image
        .chunks_exact(4)
        .zip(exact)
        .zip(hair)
        .filter(|(_, &h)| h)
        .map(|((px, e), _)| {
            (0..3)
                .map(|c| (f64::from(px[c]) - e[c]).abs())
                .fold(0.0, f64::max)
        })
        .collect();
    if d.is_empty() {
        return (0.0, 0.0);
    }
    d.sort_by(f64::total_cmp);
    let mean = d.iter().sum::<f64>() / d.len() as f64;
    let p99 = d[((d.len() - 1) as f64 * 0.99).round() as usize];
    (mean, p99)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn node(rgba: [f32; 4], depth: f32, next: u32) -> FragmentNode {
        let h = |x: f32| u32::from(half::f16::from_f32(x).to_bits());
        FragmentNode {
            colour: [h(rgba[0]) | h(rgba[1]) << 16, h(rgba[2]) | h(rgba[3]) << 16],
            depth,
            next,
        }
    }

    /// One pixel whose list is `frags` in list order.
    fn one_pixel(frags: &[([f32; 4], f32)]) -> CpuFragmentLists {
        let nodes = frags
            .iter()
            .enumerate()
            .map(|(i, (c, d))| {
                node(
                    *c,
                    *d,
                    if i + 1 < frags.len() {
                        i as u32 + 1
                    } else {
                        LIST_END
                    },
                )
            })
            .collect::<Vec<_>>();
        CpuFragmentLists {
            width: 1,
            height: 1,
            heads: vec![if frags.is_empty() { LIST_END } else { 0 }],
            count: nodes.len() as u32,
            capacity: 16,
            nodes,
        }
    }

    #[test]
    fn the_exact_resolve_sorts_and_the_k_nearest_equal_it_when_k_holds_the_list() {
        // Red near, green middle, blue far, listed far first.
        let l = one_pixel(&[
            ([0.0, 0.0, 0.5, 0.5], 0.9),
            ([0.5, 0.0, 0.0, 0.5], 0.1),
            ([0.0, 0.25, 0.0, 0.25], 0.5),
        ]);
        let exact = l.resolve_exact()[0];
        // red over green over blue by hand: 0.5 + 0.5 * (0.25 + 0.75 * 0.5 blue).
        let want = [0.5, 0.125, 0.5 * 0.75 * 0.5, 1.0 - 0.5 * 0.75 * 0.5];
        for c in 0..4 {
            assert!((exact[c] - want[c]).abs() < 1e-12, "{exact:?} vs {want:?}");
        }
        let k3 = l.resolve_k_nearest(3)[0];
        assert_eq!(k3, exact);
        // With one kept, the other two form the order-independent tail behind red.
        let k1 = l.resolve_k_nearest(1)[0];
        let tail_a = 1.0 - 0.5 * 0.75;
        let tail = [0.0, 0.25 * tail_a / 0.75, 0.5 * tail_a / 0.75];
        assert!((k1[0] - 0.5).abs() < 1e-12);
        assert!((k1[1] - 0.5 * tail[1]).abs() < 1e-12 && (k1[2] - 0.5 * tail[2]).abs() < 1e-12);
        assert!((k1[3] - exact[3]).abs() < 1e-12, "coverage is order independent");
    }

    #[test]
    fn an_empty_pixel_is_transparent_and_a_broken_link_ends_the_list() {
        assert_eq!(one_pixel(&[]).resolve_exact()[0], [0.0; 4]);
        let mut l = one_pixel(&[([0.5, 0.5, 0.5, 0.5], 0.3)]);
        l.nodes[0].next = 7; // past the pool
        assert_eq!(l.fragments(0, 0).len(), 1);
    }

    #[test]
    fn srgb_round_trips_and_the_error_counts_only_hair_pixels() {
        for level in [0u8, 1, 10, 128, 200, 255] {
            assert!((srgb_level(linear(level)) - f64::from(level)).abs() < 1e-9);
        }
        let image = [10u8, 20, 30, 255, 100, 100, 100, 255];
        let exact = [[10.0, 20.0, 33.0], [0.0, 0.0, 0.0]];
        assert_eq!(srgb8_error(&image, &exact, &[true, false]), (3.0, 3.0));
    }
}
