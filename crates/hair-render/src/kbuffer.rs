//! The k-buffer path of the main pass (hybrid transparency, Maule et al. 2013): per pixel the
//! K nearest hair fragments as 64-bit keys kept sorted by an `atomicMin` cascade, and the tail
//! behind them accumulated order-independently ([`tail_term`]'s four sums, blended additively);
//! the resolve is a fixed cost per pixel (K loads and one texel fetch) instead of a list walk.
//! 1. [`KBuffer::record_clear`]: every slot to [`KB_EMPTY`];
//! 2. [`HairKBufferPass`] (`hair_list.vert`, `hair_kbuffer.frag`): the hair lines with the
//!    colours [`crate::resolve::HairShadePass`] shaded per vertex, each fragment offered to its
//!    pixel's K nearest; what falls out blends into the tail target;
//! 3. [`KBufferResolvePass`] (`fullscreen.vert`, `hair_kbuffer_resolve.frag`): the K nearest
//!    front to back, then the tail as one layer, "over" the colour target.
//!
//! Layout and key format: `shaders/render/kbuffer.glsl`; [`pack_fragment`] and
//! [`unpack_fragment`] are its Rust mirror, and [`resolve_model`] the CPU model of the whole
//! path on read-back fragment lists (its device test compares the two).

use crate::fragment_list::{over_front_to_back, Composite, CpuFragmentLists};
use crate::hair_pass::FRAME_BINDING;
use crate::push_constants::{push_size, HairKBufferPush, KBufferRectPush};
use crate::resolve::HairListDraw;
use std::collections::HashMap;
use std::sync::Arc;
use vk_core::access::AccessType;
use vk_core::pipeline::{
    BindingDesc, Blend, Bound, DescriptorKind, GraphicsPipeline, GraphicsPipelineDesc, Sampler,
};
use vk_core::{vk, Buffer, Context, Image, MemoryLocation};

/// The empty slot (`KB_EMPTY`): behind every key.
pub const KB_EMPTY: u64 = u64::MAX;
/// Most slots per pixel (the cascade and the resolve unroll K steps).
pub const MAX_K: u32 = 16;
/// Largest depth code (`KB_DEPTH_MAX`): 2^24 - 2, so no key is [`KB_EMPTY`].
const DEPTH_MAX: f64 = 16_777_214.0;
/// Binding of the slots (`KB_BINDING_BASE`).
pub const KB_BINDING_BASE: u32 = 1;
/// Format of the tail's sums ([`tail_term`]), blended additively.
pub const TAIL_SUM_FORMAT: vk::Format = vk::Format::R32G32B32A32_SFLOAT;
/// Alpha cap of a tail fragment's optical depth (`KB_TAIL_MAX_ALPHA`): -log2(1 - a) <= 16.6.
pub const TAIL_MAX_ALPHA: f64 = 0.99999;

fn unorm10(x: f64) -> u64 {
    (x.clamp(0.0, 1.0) * 1023.0 + 0.5) as u64
}

/// The key of a premultiplied colour at window depth `depth` (`kb_pack`): depth in the top 24
/// bits, then sqrt of the unpremultiplied r, g, b and the alpha, 10 bits each.
pub fn pack_fragment(premultiplied: [f64; 4], depth: f64) -> u64 {
    let a = premultiplied[3].clamp(0.0, 1.0);
    let c = |i: usize| {
        if a > 0.0 {
            unorm10((premultiplied[i] / a).clamp(0.0, 1.0).sqrt())
        } else {
            0
        }
    };
    let d = (depth.clamp(0.0, 1.0) * DEPTH_MAX + 0.5) as u64;
    (d << 40) | (c(0) << 30) | (c(1) << 20) | (c(2) << 10) | unorm10(a)
}

/// The 10-bit field of `key` at `shift`, as 0..1 (`kb_field`).
fn key_field(key: u64, shift: u32) -> f64 {
    ((key >> shift) & 1023) as f64 / 1023.0
}

/// The unpremultiplied colour of a key, its sqrt-coded fields squared (`kb_rgb`).
fn key_rgb(key: u64) -> [f64; 3] {
    [30, 20, 10].map(|shift| key_field(key, shift).powi(2))
}

/// The premultiplied colour of a key (`kb_colour`).
pub fn unpack_fragment(key: u64) -> [f64; 4] {
    let a = key_field(key, 0);
    let [r, g, b] = key_rgb(key).map(|c| c * a);
    [r, g, b, a]
}

/// A tail fragment's share of its pixel's tail sums (`kb_tail_term`): its optical depth
/// `od = -log2(1 - a)` (alpha capped at [`TAIL_MAX_ALPHA`]) last, its unpremultiplied colour
/// times `od` first. Added in any order they give the tail's transmittance exactly
/// (`2^-sum od = prod(1 - a)`) and its colour as the od-weighted mean, in four sums: the
/// compute rasterizer's atomics fit two 64-bit words and the hardware build one target.
pub fn tail_term(key: u64) -> [f64; 4] {
    let od = -(1.0 - key_field(key, 0).min(TAIL_MAX_ALPHA)).log2();
    let [r, g, b] = key_rgb(key).map(|c| c * od);
    [r, g, b, od]
}

/// The tail as one premultiplied layer from its sums (`kb_tail_layer`): coverage
/// `1 - 2^-sum od`, colour the od-weighted mean.
pub fn tail_layer(sums: [f64; 4]) -> [f64; 4] {
    if sums[3] > 0.0 {
        let a = 1.0 - (-sums[3]).exp2();
        let s = a / sums[3];
        [sums[0] * s, sums[1] * s, sums[2] * s, a]
    } else {
        [0.0; 4]
    }
}

/// A pixel's composite from all its keys (sorted here) with `k` slots: the `k` smallest front
/// to back, then the rest as one layer ([`tail_layer`] of the sum of their [`tail_term`]s:
/// `hair_kbuffer_resolve.frag`).
pub fn composite_keys(mut keys: Vec<u64>, k: usize) -> Composite {
    keys.sort_unstable();
    let split = keys.len().min(k.max(1));
    let mut sums = [0.0f64; 4];
    for term in keys[split..].iter().map(|&key| tail_term(key)) {
        for ch in 0..4 {
            sums[ch] += term[ch];
        }
    }
    over_front_to_back(
        keys[..split].iter().map(|&key| unpack_fragment(key)),
        tail_layer(sums),
    )
}

/// What the k-buffer path composites with `k` slots from every fragment of `lists`, in f64
/// from the same keys: per pixel the `k` smallest keys front to back, then the rest as one
/// layer ([`composite_keys`]).
pub fn resolve_model(lists: &CpuFragmentLists, k: usize) -> Vec<Composite> {
    (0..lists.height)
        .flat_map(|y| (0..lists.width).map(move |x| (x, y)))
        .map(|(x, y)| {
            let keys = lists
                .fragments(x, y)
                .iter()
                .map(|(c, d)| pack_fragment(*c, f64::from(*d)))
                .collect();
            composite_keys(keys, k)
        })
        .collect()
}

/// The slots' binding (`KSlots` in kbuffer.glsl).
pub fn kbuffer_bindings() -> [BindingDesc; 1] {
    [BindingDesc {
        binding: KB_BINDING_BASE,
        kind: DescriptorKind::StorageBuffer,
        name: "kb",
    }]
}

/// Bindings of the k-buffer build (hair_list.vert + hair_kbuffer.frag).
pub fn hair_kbuffer_bindings() -> Vec<BindingDesc> {
    let mut b = vec![FRAME_BINDING];
    b.extend(kbuffer_bindings());
    b
}

/// Bindings of the resolve (hair_kbuffer_resolve.frag): the slots and the tail target.
pub fn kbuffer_resolve_bindings() -> Vec<BindingDesc> {
    let mut b = kbuffer_bindings().to_vec();
    b.push(BindingDesc {
        binding: 2,
        kind: DescriptorKind::CombinedImageSampler,
        name: "tail_sum",
    });
    b
}

/// Who rasterizes the hair into the k-buffer, and so where its tail is summed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum KRaster {
    /// The hardware's lines ([`HairKBufferPass`]): the tail blended into a colour target.
    Hardware,
    /// [`crate::kbuffer_raster::HairRasterPass`]: the tail summed by atomics into each pixel's
    /// record beside its slots.
    Compute,
}

impl KRaster {
    /// Words (u64) of a pixel's record with `k` slots: the slots, then for
    /// [`KRaster::Compute`] the tail's two words (`KB_RECORD` in kbuffer.glsl).
    pub fn record_words(self, k: u32) -> u32 {
        match self {
            KRaster::Hardware => k,
            KRaster::Compute => k + 2,
        }
    }
}

/// Bytes before the slots' records (`KSlots` in kbuffer.glsl: `uvec4 bounds`, the min x, min
/// y, complemented max x, complemented max y of the pixels the compute rasterizer wrote).
pub const SLOTS_HEADER_BYTES: u64 = 16;

/// Bindings of the resolve of a compute-rasterized k-buffer (its fragment shader and
/// `kbuffer_rect.vert`): the slots alone, the tail being in each pixel's record.
pub fn kbuffer_record_tail_resolve_bindings() -> Vec<BindingDesc> {
    kbuffer_bindings().to_vec()
}

/// The per-pixel storage of one `width` x `height` target with `k` slots per pixel: the slots
/// (8 bytes each; with the tail's sums for the compute rasterizer) and, for the hardware lines,
/// the tail target.
pub struct KBuffer {
    slots: Buffer,
    tail_sum: Image,
    raster: KRaster,
    sampler: Sampler,
    width: u32,
    height: u32,
    k: u32,
}

impl KBuffer {
    /// How [`Self::record_clear`] writes the slots.
    pub const CLEAR_ACCESS: AccessType = AccessType::TransferWrite;
    /// How the build reads and writes the slots (atomics).
    pub const BUILD_ACCESS: AccessType = AccessType::FragmentShaderWrite;
    /// How the build uses the tail target (cleared, then blended).
    pub const TAIL_BUILD_ACCESS: AccessType = AccessType::ColorAttachmentReadWrite;
    /// How the resolve reads the slots.
    pub const RESOLVE_ACCESS: AccessType = AccessType::FragmentShaderReadOther;
    /// How the resolve reads the tail target.
    pub const TAIL_RESOLVE_ACCESS: AccessType = AccessType::FragmentShaderReadSampledImage;

    /// How the compute rasterizer's resolve rectangle (`kbuffer_rect.vert`) reads the slots'
    /// bounds.
    pub const RECT_ACCESS: AccessType = AccessType::VertexShaderReadOther;

    /// Storage for `k` (1..=[`MAX_K`]) slots per pixel, its tail where `raster` sums it (the
    /// target is made either way, 1 x 1 when unused, so the graph always has it).
    pub fn new(
        ctx: &Arc<Context>,
        width: u32,
        height: u32,
        k: u32,
        raster: KRaster,
    ) -> vk_core::Result<Self> {
        if !(1..=MAX_K).contains(&k) {
            return Err(vk_core::VkError::Usage(format!(
                "k-buffer with {k} slots per pixel: K must lie in 1..={MAX_K}"
            )));
        }
        if !ctx.info().int64_atomics {
            return Err(vk_core::VkError::Usage(format!(
                "the k-buffer needs 64-bit storage-buffer atomics (shaderInt64 and shaderBufferInt64Atomics), which {} lacks",
                ctx.info().name
            )));
        }
        let bytes = Self::slots_bytes(width, height, k, raster);
        let limit = u64::from(ctx.info().max_storage_buffer_range);
        if bytes > limit {
            return Err(vk_core::VkError::Usage(format!(
                "a {width}x{height} k-buffer with {k} slots per pixel needs {bytes} bytes in one storage buffer; {} allows {limit} (maxStorageBufferRange): lower K or the render size",
                ctx.info().name
            )));
        }
        let slots = Buffer::new(
            ctx,
            "k-buffer slots",
            bytes,
            vk::BufferUsageFlags::STORAGE_BUFFER
                | vk::BufferUsageFlags::TRANSFER_DST
                | vk::BufferUsageFlags::TRANSFER_SRC,
            MemoryLocation::GpuOnly,
        )?;
        let (tw, th) = match raster {
            KRaster::Hardware => (width, height),
            KRaster::Compute => (1, 1),
        };
        let tail_sum = Image::new_2d(
            ctx,
            "k-buffer tail sum",
            TAIL_SUM_FORMAT,
            tw,
            th,
            1,
            vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::SAMPLED,
        )?;
        Ok(Self {
            slots,
            tail_sum,
            raster,
            sampler: Sampler::nearest_clamp(ctx, "k-buffer tail sampler")?,
            width,
            height,
            k,
        })
    }

    /// Bytes of the slots buffer for a `width` x `height` target with `k` slots per pixel:
    /// the header and a record per pixel (one storage-buffer binding, so at most the device's
    /// `maxStorageBufferRange`).
    pub fn slots_bytes(width: u32, height: u32, k: u32, raster: KRaster) -> u64 {
        SLOTS_HEADER_BYTES + u64::from(width) * u64::from(height) * u64::from(raster.record_words(k)) * 8
    }

    /// Target size and slots per pixel the storage was made for.
    pub fn shape(&self) -> (u32, u32, u32) {
        (self.width, self.height, self.k)
    }

    /// Who it was made for.
    pub fn raster(&self) -> KRaster {
        self.raster
    }

    /// The slots and the tail target, for a frame graph.
    pub fn resources(&self) -> (&Buffer, &Image) {
        (&self.slots, &self.tail_sum)
    }

    /// Every word of the slots buffer to all ones, written as [`Self::CLEAR_ACCESS`], outside a
    /// rendering scope: empty bounds, every slot [`KB_EMPTY`] and every tail sum 0 (they are
    /// stored complemented).
    pub fn record_clear(&self, ctx: &Context, cmd: vk::CommandBuffer) {
        // SAFETY: cmd is recording outside a rendering scope; the graph put the buffer in
        // TransferWrite.
        unsafe {
            ctx.device()
                .cmd_fill_buffer(cmd, self.slots.raw(), 0, vk::WHOLE_SIZE, u32::MAX);
        }
    }

    /// The bounds the compute rasterizer left after the last submitted frame:
    /// `Some([min x, min y, max x, max y])` (inclusive) of the pixels it wrote, `None` when it
    /// wrote none (or the lines were the hardware's).
    pub fn read_bounds(&self) -> vk_core::Result<Option<[u32; 4]>> {
        let words: Vec<u32> = self.slots.download()?;
        let b = [words[0], words[1], !words[2], !words[3]];
        Ok((b[0] <= b[2] && b[1] <= b[3]).then_some(b))
    }
}

/// Pass 2: the k-buffer build (one pipeline per K, made on first use).
pub struct HairKBufferPass {
    ctx: Arc<Context>,
    depth_format: vk::Format,
    pipelines: HashMap<u32, GraphicsPipeline>,
}

impl HairKBufferPass {
    /// How it reads the render vertices and the shaded colours.
    pub const VERTICES_ACCESS: AccessType = AccessType::VertexBuffer;
    /// How it uses the depth attachment (the head's depth, tested, not written).
    pub const DEPTH_ACCESS: AccessType = AccessType::DepthAttachmentRead;

    /// The pass for `depth_format` depth targets.
    pub fn new(ctx: &Arc<Context>, depth_format: vk::Format) -> Self {
        Self {
            ctx: Arc::clone(ctx),
            depth_format,
            pipelines: HashMap::new(),
        }
    }

    /// Records the build with `kb`'s K into it (cleared before) inside an active rendering
    /// scope whose colour attachment is `kb`'s tail target (cleared to 0) and whose depth is
    /// the head's, loaded.
    pub fn record(
        &mut self,
        cmd: vk::CommandBuffer,
        d: &HairListDraw<'_>,
        kb: &KBuffer,
    ) -> vk_core::Result<()> {
        if d.index_count == 0 {
            return Ok(());
        }
        let k = kb.k;
        if !self.pipelines.contains_key(&k) {
            let (vb, va) = crate::resolve::shaded_line_inputs();
            let p = GraphicsPipeline::new(
                &self.ctx,
                &GraphicsPipelineDesc {
                    name: "hair k-buffer",
                    vertex: crate::shaders::HAIR_LIST_VERT,
                    fragment: crate::shaders::HAIR_KBUFFER_FRAG,
                    bindings: &hair_kbuffer_bindings(),
                    push_size: push_size::<HairKBufferPush>(),
                    vertex_bindings: &vb,
                    vertex_attributes: &va,
                    topology: vk::PrimitiveTopology::LINE_LIST,
                    primitive_restart: false,
                    color: &[(TAIL_SUM_FORMAT, Blend::Additive)],
                    depth_format: Some(self.depth_format),
                    depth_test: true,
                    depth_write: false,
                    cull: vk::CullModeFlags::NONE,
                    spec: &[(0, k)],
                },
            )?;
            self.pipelines.insert(k, p);
        }
        let resources = [Bound::Buffer(d.frame_ubo), Bound::Buffer(kb.slots.raw())];
        let push = HairKBufferPush { width: kb.width };
        self.pipelines[&k].bind(cmd, &resources, bytemuck::bytes_of(&push));
        // SAFETY: inside dynamic rendering with the pipeline bound; buffers are live.
        unsafe {
            let dev = self.ctx.device();
            dev.cmd_set_line_width(cmd, 1.0);
            dev.cmd_bind_vertex_buffers(cmd, 0, &[d.vertices, d.shaded], &[0, 0]);
            dev.cmd_bind_index_buffer(cmd, d.index_buffer, 0, vk::IndexType::UINT32);
            dev.cmd_draw_indexed(cmd, d.index_count, 1, 0, 0, 0);
        }
        Ok(())
    }
}

/// Pass 3: the resolve (one pipeline per K, made on first use).
pub struct KBufferResolvePass {
    ctx: Arc<Context>,
    color_format: vk::Format,
    pipelines: HashMap<(u32, KRaster), GraphicsPipeline>,
}

impl KBufferResolvePass {
    /// How it uses the colour attachment (blended over what is there).
    pub const COLOR_ACCESS: AccessType = AccessType::ColorAttachmentReadWrite;

    /// A resolve into `color_format` targets.
    pub fn new(ctx: &Arc<Context>, color_format: vk::Format) -> Self {
        Self {
            ctx: Arc::clone(ctx),
            color_format,
            pipelines: HashMap::new(),
        }
    }

    /// Records the full-screen resolve of `kb` inside an active rendering scope over the colour
    /// target (loaded, no depth); the slots are read as [`KBuffer::RESOLVE_ACCESS`] and the tail
    /// target as [`KBuffer::TAIL_RESOLVE_ACCESS`].
    pub fn record(&mut self, cmd: vk::CommandBuffer, kb: &KBuffer) -> vk_core::Result<()> {
        let k = kb.k;
        let key = (k, kb.raster);
        if !self.pipelines.contains_key(&key) {
            // The compute rasterizer's resolve covers only the pixels it wrote.
            let (vertex, fragment, bindings) = match kb.raster {
                KRaster::Hardware => (
                    crate::shaders::FULLSCREEN_VERT,
                    crate::shaders::HAIR_KBUFFER_RESOLVE_FRAG,
                    kbuffer_resolve_bindings(),
                ),
                KRaster::Compute => (
                    crate::shaders::KBUFFER_RECT_VERT,
                    crate::shaders::HAIR_KBUFFER_RESOLVE_FRAG_BUFFER_TAIL,
                    kbuffer_record_tail_resolve_bindings(),
                ),
            };
            let p = crate::resolve::screen_over_pipeline(
                &self.ctx,
                "k-buffer resolve",
                vertex,
                fragment,
                push_size::<KBufferRectPush>(),
                &bindings,
                self.color_format,
                k,
            )?;
            self.pipelines.insert(key, p);
        }
        let s = kb.sampler.raw();
        let resources = match kb.raster {
            KRaster::Hardware => vec![
                Bound::Buffer(kb.slots.raw()),
                Bound::Sampled(kb.tail_sum.view(), s),
            ],
            KRaster::Compute => vec![Bound::Buffer(kb.slots.raw())],
        };
        let push = KBufferRectPush {
            width: kb.width,
            height: kb.height,
        };
        self.pipelines[&key].bind(cmd, &resources, bytemuck::bytes_of(&push));
        // One triangle over the target, or kbuffer_rect.vert's two over the written pixels.
        let vertices = match kb.raster {
            KRaster::Hardware => 3,
            KRaster::Compute => 6,
        };
        // SAFETY: inside dynamic rendering with the pipeline bound; no vertex buffers needed.
        unsafe { self.ctx.device().cmd_draw(cmd, vertices, 1, 0, 0) };
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use vk_core::reflect::check_bindings;

    #[test]
    fn bindings_match_the_shaders() {
        check_bindings(crate::shaders::HAIR_KBUFFER_FRAG, &kbuffer_bindings()).unwrap();
        check_bindings(
            crate::shaders::HAIR_KBUFFER_RESOLVE_FRAG,
            &kbuffer_resolve_bindings(),
        )
        .unwrap();
        check_bindings(
            crate::shaders::HAIR_KBUFFER_RESOLVE_FRAG_BUFFER_TAIL,
            &kbuffer_record_tail_resolve_bindings(),
        )
        .unwrap();
        check_bindings(
            crate::shaders::KBUFFER_RECT_VERT,
            &kbuffer_record_tail_resolve_bindings(),
        )
        .unwrap();
    }

    #[test]
    fn the_tail_sums_give_the_product_of_transmittances_and_a_depth_weighted_colour() {
        // Alphas 0.5 and 0.75 (exact in 10 bits? 0.5 -> 512/1023, so read them back): optical
        // depths -log2(1 - a), about 1 and 2.
        let a = pack_fragment([0.5 * 0.25, 0.0, 0.0, 0.5], 0.3);
        let b = pack_fragment([0.0, 0.75 * 0.64, 0.0, 0.75], 0.4);
        let (ca, cb) = (unpack_fragment(a), unpack_fragment(b));
        let (ta, tb) = (tail_term(a), tail_term(b));
        let sums: [f64; 4] = std::array::from_fn(|i| ta[i] + tb[i]);
        let layer = tail_layer(sums);
        let keep = (1.0 - ca[3]) * (1.0 - cb[3]);
        assert!((layer[3] - (1.0 - keep)).abs() < 1e-12, "{layer:?}");
        assert!(
            (ta[3] - 1.0).abs() < 2e-3 && (tb[3] - 2.0).abs() < 4e-3,
            "{ta:?} {tb:?}"
        );
        // Colour: the unpremultiplied colours averaged with weights od, times the coverage.
        let (ua, ub) = (ca[0] / ca[3], cb[1] / cb[3]);
        let w = ta[3] + tb[3];
        assert!((layer[0] - ua * ta[3] / w * layer[3]).abs() < 1e-12);
        assert!((layer[1] - ub * tb[3] / w * layer[3]).abs() < 1e-12);
        assert_eq!(layer[2], 0.0);
        // The order of the fragments does not matter, an opaque one stays finite, none is empty.
        let sums_ba: [f64; 4] = std::array::from_fn(|i| tb[i] + ta[i]);
        assert_eq!(tail_layer(sums_ba), layer);
        let opaque = tail_term(pack_fragment([1.0; 4], 0.5));
        assert!(opaque[3].is_finite() && opaque[3] <= 16.7, "{opaque:?}");
        assert_eq!(tail_layer([0.0; 4]), [0.0; 4]);
    }

    #[test]
    fn keys_sort_by_depth_and_round_trip_the_colour() {
        let c = [0.02, 0.1, 0.3, 0.4];
        let near = pack_fragment(c, 0.25);
        let far = pack_fragment([0.0, 0.0, 0.0, 0.01], 0.2500001);
        assert!(near < far, "depth decides before colour");
        assert!(pack_fragment([1.0; 4], 1.0) < KB_EMPTY);
        assert_eq!(near >> 40, (0.25 * DEPTH_MAX + 0.5) as u64);
        let back = unpack_fragment(near);
        // sqrt coding: a dark channel keeps a relative precision of about 1/500.
        for ch in 0..3 {
            assert!(
                (back[ch] - c[ch]).abs() <= c[ch] * 4e-3 + 1e-6,
                "{back:?} vs {c:?}"
            );
        }
        assert!((back[3] - 0.4).abs() <= 0.5 / 1023.0 + 1e-12);
        assert_eq!(
            unpack_fragment(pack_fragment([0.3, 0.3, 0.3, 0.0], 0.5)),
            [0.0; 4]
        );
    }
}
