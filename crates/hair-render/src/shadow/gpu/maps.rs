//! The GPU resources of one set of opacity maps: 4 RGBA32F slice targets (array images, one
//! layer per 16 planes), the R32F occluder map (with the depth buffer its pass needs), the R32F
//! first-hair-depth map of deep opacity maps (with its own depth buffer), the uniform block and
//! the look-up sampler.

use std::sync::Arc;

use bytemuck::Zeroable;

use vk_core::access::AccessType;
use vk_core::pipeline::{Bound, Sampler};
use vk_core::{vk, Buffer, Context, Image, MemoryLocation};

use super::LOOKUP_BINDING_COUNT;
use crate::shadow::uniforms::MAX_MAP_SIZE;
use crate::shadow::{
    gpu_layers, LineRule, OsmLookupKind, OsmUniforms, ShadowError, GPU_SLICES_PER_PASS, MAX_GPU_SLICES,
    MAX_VOLUME_SLABS,
};

/// Format of the 4 slice targets: f32, since f16 additive blending stalls after ~2048 fragments'
/// worth of opacity (SPEC section 3).
pub const SLICE_FORMAT: vk::Format = vk::Format::R32G32B32A32_SFLOAT;

/// Number of slice targets (4 planes each).
pub const SLICE_TARGETS: usize = 4;

/// Images the build writes: the slice targets, the occluder map and its depth buffer.
pub const BUILD_TARGETS: usize = SLICE_TARGETS + 2;

/// Images the deep maps' first-depth pre-pass writes: the first-depth map and its depth buffer.
pub const FIRST_DEPTH_TARGETS: usize = 2;

/// Format of the density volume's cumulative layers ([`crate::shadow::OsmMethod::Volume`]).
pub const VOLUME_FORMAT: vk::Format = vk::Format::R32_SFLOAT;

/// Format of the first-depth map: the smallest hair `depth01` per texel (+inf where none).
pub const FIRST_DEPTH_FORMAT: vk::Format = vk::Format::R32_SFLOAT;

/// One image the opacity-map build writes, with the access its rendering needs: the one list
/// the build's own barriers and a frame graph's declared uses are both made from.
#[derive(Clone, Copy)]
pub struct BuildTarget<'a> {
    /// A name for logs and graphs.
    pub name: &'static str,
    /// The image.
    pub image: &'a Image,
    /// Its access during the build (the contents are cleared, so the old ones can be dropped).
    pub access: AccessType,
    /// Whether later passes sample it (false: the depth buffer, which serves only the build).
    pub sampled: bool,
}

/// Format of the occluder map: `depth01` of the nearest opaque surface per texel.
pub const OCCLUDER_FORMAT: vk::Format = vk::Format::R32_SFLOAT;

/// The occluder pass's depth buffer (it keeps the nearest surface; see `osm_occluder.frag`).
pub const OCCLUDER_DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

/// Clear value of the occluder map: no occluder (the CPU model's `OccluderMap::empty`).
pub const OCCLUDER_CLEAR: f32 = f32::INFINITY;

/// The line rule of the device `ctx` drives: [`LineRule::Rectangular`] when it reports
/// `strictLines` (vk-core enables no line-rasterization extension, so the default mode applies).
pub fn device_line_rule(ctx: &Context) -> LineRule {
    // SAFETY: the physical device was enumerated from this live instance.
    let props = unsafe {
        ctx.instance()
            .get_physical_device_properties(ctx.physical_device())
    };
    LineRule::from_strict_lines(props.limits.strict_lines == vk::TRUE)
}

/// The opacity maps of one light: what the build pass writes and the look-up reads.
///
/// - `slices[t]`: R x R x L [`SLICE_FORMAT`] array images (L = capacity / 16 layers, 2D-array
///   views even for one layer), usage COLOR_ATTACHMENT | SAMPLED | TRANSFER_SRC; layer `l`
///   channel `c` holds plane `16 l + 4 t + c`.
/// - `occluder`: R x R [`OCCLUDER_FORMAT`], same usage, cleared to [`OCCLUDER_CLEAR`].
/// - `occluder_depth`: R x R [`OCCLUDER_DEPTH_FORMAT`], internal to the build pass.
/// - `first_depth`: R x R [`FIRST_DEPTH_FORMAT`], same usage as the slices, written by the deep
///   maps' pre-pass, cleared to +inf; `first_depth_depth` its depth buffer.
/// - `uniforms`: a 272-byte host-visible uniform buffer holding [`OsmUniforms`] (one copy: write
///   it only while no submission that reads it is in flight).
/// - `volume_units`: the density volume's fixed-point voxel masses (u32, R x R x N slab-major;
///   zero between builds; usage STORAGE | TRANSFER_SRC | TRANSFER_DST), `volume`: its N
///   cumulative layers (R x R x N [`VOLUME_FORMAT`] array, usage TRANSFER_DST | SAMPLED |
///   TRANSFER_SRC, copied from the summed voxels). 1 x 1 x 1 unless made by
///   [`OpacityMaps::with_volume_capacity`].
/// - `sampler`: linear, clamp-to-border transparent black (zero opacity outside the map).
pub struct OpacityMaps {
    slices: [Image; SLICE_TARGETS],
    occluder: Image,
    occluder_depth: Image,
    first_depth: Image,
    first_depth_depth: Image,
    volume_units: Buffer,
    volume_first: Buffer,
    volume: Image,
    volume_slabs: usize,
    uniforms: Buffer,
    sampler: Sampler,
    map_size: u32,
    line_rule: LineRule,
    written: Option<OsmUniforms>,
}

impl OpacityMaps {
    /// Allocates the maps for `map_size` x `map_size` texels (1..=8192) and up to 16 slices.
    pub fn new(ctx: &Arc<Context>, map_size: usize) -> Result<Self, ShadowError> {
        Self::with_slice_capacity(ctx, map_size, GPU_SLICES_PER_PASS)
    }

    /// Allocates the maps for `map_size` x `map_size` texels (1..=8192) and up to `slices`
    /// planes (1..=[`MAX_GPU_SLICES`], rounded up to whole layers of 16). The sampled images
    /// (slices, occluder, first depth) are left in `FragmentShaderReadSampledImage`, contents
    /// undefined until the first build, so the hair and head pipelines, which bind them whether or
    /// not shadows are on, can draw before any build.
    pub fn with_slice_capacity(
        ctx: &Arc<Context>,
        map_size: usize,
        slices: usize,
    ) -> Result<Self, ShadowError> {
        Self::allocate(ctx, map_size, slices, 0)
    }

    /// Allocates the maps for a density volume of `map_size` x `map_size` texels and up to
    /// `slabs` slabs (1..=[`MAX_VOLUME_SLABS`]), with slice targets for up to 16 uniform planes
    /// beside it (so the same maps serve the seed's look-up too).
    pub fn with_volume_capacity(
        ctx: &Arc<Context>,
        map_size: usize,
        slabs: usize,
    ) -> Result<Self, ShadowError> {
        if slabs == 0 || slabs > MAX_VOLUME_SLABS {
            return Err(ShadowError::BadSliceCount {
                count: slabs,
                max: MAX_VOLUME_SLABS,
            });
        }
        Self::allocate(ctx, map_size, GPU_SLICES_PER_PASS, slabs)
    }

    fn allocate(
        ctx: &Arc<Context>,
        map_size: usize,
        slices: usize,
        volume_slabs: usize,
    ) -> Result<Self, ShadowError> {
        if map_size == 0 || map_size > MAX_MAP_SIZE {
            return Err(ShadowError::BadMapSize {
                size: map_size,
                max: MAX_MAP_SIZE,
            });
        }
        if slices == 0 || slices > MAX_GPU_SLICES {
            return Err(ShadowError::BadSliceCount {
                count: slices,
                max: MAX_GPU_SLICES,
            });
        }
        let layers = gpu_layers(slices) as u32;
        let r = map_size as u32;
        let usage = vk::ImageUsageFlags::COLOR_ATTACHMENT
            | vk::ImageUsageFlags::SAMPLED
            | vk::ImageUsageFlags::TRANSFER_SRC;
        let slice = |t: usize| {
            Image::new_2d_array(
                ctx,
                &format!("opacity map {t}"),
                SLICE_FORMAT,
                r,
                r,
                layers,
                usage,
            )
        };
        let mut slices = [slice(0)?, slice(1)?, slice(2)?, slice(3)?];
        let mut occluder = Image::new_2d(ctx, "opacity occluder map", OCCLUDER_FORMAT, r, r, 1, usage)?;
        let occluder_depth = Image::new_2d(
            ctx,
            "opacity occluder depth",
            OCCLUDER_DEPTH_FORMAT,
            r,
            r,
            1,
            vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
        )?;
        let mut first_depth = Image::new_2d(
            ctx,
            "opacity first hair depth",
            FIRST_DEPTH_FORMAT,
            r,
            r,
            1,
            // Also a copy destination: a deep volume's first depths come from a buffer.
            usage | vk::ImageUsageFlags::TRANSFER_DST,
        )?;
        let first_depth_depth = Image::new_2d(
            ctx,
            "opacity first hair depth buffer",
            OCCLUDER_DEPTH_FORMAT,
            r,
            r,
            1,
            vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
        )?;
        // Without a volume, 1 x 1 x 1 stand-ins keep every binding valid.
        let (vr, vn) = if volume_slabs > 0 {
            (r, volume_slabs as u32)
        } else {
            (1, 1)
        };
        let volume_units = Buffer::new(
            ctx,
            "opacity volume units",
            u64::from(vr) * u64::from(vr) * u64::from(vn) * 4,
            vk::BufferUsageFlags::STORAGE_BUFFER
                | vk::BufferUsageFlags::TRANSFER_DST
                | vk::BufferUsageFlags::TRANSFER_SRC,
            MemoryLocation::GpuOnly,
        )?;
        // A deep volume's first hair depths (f32 bits, atomicMin), copied into `first_depth`.
        let volume_first = Buffer::new(
            ctx,
            "opacity volume first depth",
            u64::from(vr) * u64::from(vr) * 4,
            vk::BufferUsageFlags::STORAGE_BUFFER
                | vk::BufferUsageFlags::TRANSFER_DST
                | vk::BufferUsageFlags::TRANSFER_SRC,
            MemoryLocation::GpuOnly,
        )?;
        let mut volume = Image::new_2d_array(
            ctx,
            "opacity volume layers",
            VOLUME_FORMAT,
            vr,
            vr,
            vn,
            vk::ImageUsageFlags::TRANSFER_DST
                | vk::ImageUsageFlags::SAMPLED
                | vk::ImageUsageFlags::TRANSFER_SRC,
        )?;
        let mut uniforms = Buffer::new(
            ctx,
            "opacity map uniforms",
            std::mem::size_of::<OsmUniforms>() as u64,
            vk::BufferUsageFlags::UNIFORM_BUFFER,
            MemoryLocation::CpuToGpu,
        )?;
        // Defined (if useless) contents until the first write_uniforms.
        let blank = OsmUniforms {
            map_size: r,
            ..OsmUniforms::zeroed()
        };
        uniforms.write_pod(&[blank])?;
        ctx.submit_and_wait(|cmd| {
            // The splat adds to zero (each build fills the buffer again after its copy).
            super::volume::fill_buffer(ctx, cmd, &volume_units, 0);
            vk_core::access::cmd_buffer_barrier(
                ctx,
                cmd,
                volume_units.raw(),
                &[AccessType::TransferWrite],
                &[AccessType::ComputeShaderWrite],
            );
            for image in slices.iter().chain([&occluder, &first_depth, &volume]) {
                vk_core::access::cmd_image_barrier(
                    ctx,
                    cmd,
                    image.raw(),
                    image.full_range(),
                    &[AccessType::Nothing],
                    &[AccessType::FragmentShaderReadSampledImage],
                    true,
                );
            }
            Ok(())
        })?;
        // What a frame graph starts from.
        for image in slices
            .iter_mut()
            .chain([&mut occluder, &mut first_depth, &mut volume])
        {
            image.set_initial_access(AccessType::FragmentShaderReadSampledImage);
        }
        Ok(Self {
            slices,
            occluder,
            occluder_depth,
            first_depth,
            first_depth_depth,
            volume_units,
            volume_first,
            volume,
            volume_slabs,
            uniforms,
            sampler: Sampler::linear_border(ctx, "opacity map sampler")?,
            map_size: r,
            line_rule: device_line_rule(ctx),
            written: None,
        })
    }

    /// Stores the uniform block for the next submission, with `line_rule` set to this device's
    /// rule (the build's per-fragment opacity depends on it; see [`LineRule`]). Refuses a block
    /// for another map size or with a slice count outside 1..=[`Self::slice_capacity`] (for a
    /// density volume, 1..=[`Self::volume_capacity`]). Call only while no submission that reads
    /// the maps is in flight (one host-visible copy).
    pub fn write_uniforms(&mut self, uniforms: &OsmUniforms) -> Result<(), ShadowError> {
        if uniforms.map_size != self.map_size {
            return Err(ShadowError::LengthMismatch {
                what: "OsmUniforms::map_size against the allocated opacity maps (texels per side)",
                expected: self.map_size as usize,
                got: uniforms.map_size as usize,
            });
        }
        let slices = uniforms.slice_count as usize;
        let max = if uniforms.volume != 0 {
            self.volume_slabs
        } else {
            self.slice_capacity()
        };
        if slices == 0 || slices > max {
            return Err(ShadowError::BadSliceCount { count: slices, max });
        }
        let block = OsmUniforms {
            line_rule: self.line_rule.gpu_code(),
            ..*uniforms
        };
        self.uniforms.write_pod(&[block])?;
        self.written = Some(block);
        Ok(())
    }

    /// The block last stored by [`OpacityMaps::write_uniforms`] (with the device's line rule).
    pub fn uniforms(&self) -> Option<&OsmUniforms> {
        self.written.as_ref()
    }

    /// How this device rasterises the build's lines; give the CPU model the same rule
    /// ([`crate::shadow::OsmParams::with_line_rule`]) to compare against it.
    pub fn line_rule(&self) -> LineRule {
        self.line_rule
    }

    /// Texels per side.
    pub fn map_size(&self) -> u32 {
        self.map_size
    }

    /// Most slices the maps hold (16 per array layer).
    pub fn slice_capacity(&self) -> usize {
        self.slices[0].layers() as usize * GPU_SLICES_PER_PASS
    }

    /// Whether these maps are the ones [`Self::with_slice_capacity`] would make for
    /// `map_size` and `slices`: the same side and the same number of build layers.
    pub fn is_allocated_for(&self, map_size: u32, slices: usize) -> bool {
        self.map_size == map_size && self.slices[0].layers() as usize == gpu_layers(slices)
    }

    /// Most slabs the density volume holds (0: made without one).
    pub fn volume_capacity(&self) -> usize {
        self.volume_slabs
    }

    /// Whether these maps are the ones [`Self::with_volume_capacity`] would make for `map_size`
    /// and `slabs`.
    pub fn is_allocated_for_volume(&self, map_size: u32, slabs: usize) -> bool {
        self.map_size == map_size && self.volume_slabs == slabs
    }

    /// Whether the last written block asks for a density volume (the build then splats by
    /// compute and rasterises only the occluder).
    pub fn is_volume(&self) -> bool {
        matches!(
            self.lookup_kind(),
            OsmLookupKind::Volume | OsmLookupKind::DeepVolume
        )
    }

    /// Whether the last written block asks for a deep density volume (slabs behind each
    /// texel's first hair).
    pub fn is_deep_volume(&self) -> bool {
        self.lookup_kind() == OsmLookupKind::DeepVolume
    }

    /// A deep density volume's first hair depths per texel (f32 bits), R x R u32.
    pub fn volume_first(&self) -> &Buffer {
        &self.volume_first
    }

    /// The density volume's fixed-point voxel masses (zero between builds).
    pub fn volume_units(&self) -> &Buffer {
        &self.volume_units
    }

    /// The density volume's cumulative layers.
    pub fn volume_image(&self) -> &Image {
        &self.volume
    }

    /// Reads the density volume's layers back (layer-major, row-major, row 0 at the top, as
    /// [`crate::shadow::DensityVolume::layers`] lays them out); the first `slabs` layers.
    pub fn download_volume(&self, slabs: u32, last: AccessType) -> Result<Vec<f32>, ShadowError> {
        let mut out = Vec::new();
        for k in 0..slabs.min(self.volume.layers()) {
            let bytes = self.volume.download_layer(k, last, 4)?;
            out.extend_from_slice(&bytemuck::pod_collect_to_vec::<u8, f32>(&bytes));
        }
        Ok(out)
    }

    /// Every image a look-up may sample (whichever planes it reads): the slice targets, the
    /// occluder, the first-depth map and the volume's layers. A frame graph declares them all
    /// read where a shader that includes `osm_lookup.glsl` runs.
    pub fn sampled_images(&self) -> [&Image; SLICE_TARGETS + 3] {
        [
            &self.slices[0],
            &self.slices[1],
            &self.slices[2],
            &self.slices[3],
            &self.occluder,
            &self.first_depth,
            &self.volume,
        ]
    }

    /// Build layers the last written block uses (1 before any write).
    pub fn layers_in_use(&self) -> u32 {
        self.written
            .map_or(1, |u| gpu_layers(u.slice_count as usize) as u32)
    }

    /// Whether the last written block asks for deep planes (the build then runs the first-depth
    /// pre-pass).
    pub fn is_deep(&self) -> bool {
        self.lookup_kind() == OsmLookupKind::Deep
    }

    /// The look-up that reads these maps as last written ([`OsmLookupKind::Seed`] before any
    /// write): the `OSM_LOOKUP` constant of every pipeline that samples them.
    pub fn lookup_kind(&self) -> OsmLookupKind {
        self.written
            .as_ref()
            .map_or(OsmLookupKind::Seed, OsmLookupKind::of)
    }

    /// The first-depth map of deep opacity maps.
    pub fn first_depth_image(&self) -> &Image {
        &self.first_depth
    }

    /// The first-depth pre-pass's depth buffer.
    pub fn first_depth_depth_image(&self) -> &Image {
        &self.first_depth_depth
    }

    /// The images the deep maps' first-depth pre-pass writes (first-depth map, then its depth
    /// buffer), as [`Self::build_targets`] lists the build's. The build itself then reads the
    /// first-depth map as `FragmentShaderReadSampledImage`.
    pub fn first_depth_targets(&self) -> [BuildTarget<'_>; FIRST_DEPTH_TARGETS] {
        [
            BuildTarget {
                name: "osm first depth",
                image: &self.first_depth,
                access: AccessType::ColorAttachmentWrite,
                sampled: true,
            },
            BuildTarget {
                name: "osm first depth buffer",
                image: &self.first_depth_depth,
                access: AccessType::DepthAttachmentWrite,
                sampled: false,
            },
        ]
    }

    /// Slice target `t` (0..4).
    pub fn slice_image(&self, t: usize) -> &Image {
        &self.slices[t]
    }

    /// All four slice targets.
    pub fn slice_images(&self) -> &[Image; SLICE_TARGETS] {
        &self.slices
    }

    /// The occluder map.
    pub fn occluder_image(&self) -> &Image {
        &self.occluder
    }

    /// The occluder pass's depth buffer.
    pub fn occluder_depth_image(&self) -> &Image {
        &self.occluder_depth
    }

    /// Every image the build writes, slice targets first (see [`BuildTarget`]).
    pub fn build_targets(&self) -> [BuildTarget<'_>; BUILD_TARGETS] {
        const SLICE_NAMES: [&str; SLICE_TARGETS] = [
            "osm slices 0-3",
            "osm slices 4-7",
            "osm slices 8-11",
            "osm slices 12-15",
        ];
        std::array::from_fn(|k| match k {
            k if k < SLICE_TARGETS => BuildTarget {
                name: SLICE_NAMES[k],
                image: &self.slices[k],
                access: AccessType::ColorAttachmentReadWrite,
                sampled: true,
            },
            k if k == SLICE_TARGETS => BuildTarget {
                name: "osm occluder",
                image: &self.occluder,
                access: AccessType::ColorAttachmentWrite,
                sampled: true,
            },
            _ => BuildTarget {
                name: "osm occluder depth",
                image: &self.occluder_depth,
                access: AccessType::DepthAttachmentWrite,
                sampled: false,
            },
        })
    }

    /// The uniform buffer (272 bytes, [`OsmUniforms`]).
    pub fn uniform_buffer(&self) -> vk::Buffer {
        self.uniforms.raw()
    }

    /// The look-up sampler.
    pub fn sampler(&self) -> vk::Sampler {
        self.sampler.raw()
    }

    /// The resources of [`super::lookup_bindings`], in its order: uniforms, maps 0..3 (map 0 is
    /// the volume's layers when the block asks for a volume), occluder, first depth. The images must be in SHADER_READ_ONLY_OPTIMAL (what
    /// [`super::OsmBuildPass::record`] leaves).
    pub fn lookup_bound(&self) -> [Bound; LOOKUP_BINDING_COUNT] {
        let s = self.sampler.raw();
        // A density volume's layers take osm_map0's place (osm_lookup.glsl OSM_LOOKUP_VOLUME).
        let map0 = if self.is_volume() {
            self.volume.view()
        } else {
            self.slices[0].view()
        };
        [
            Bound::Buffer(self.uniforms.raw()),
            Bound::Sampled(map0, s),
            Bound::Sampled(self.slices[1].view(), s),
            Bound::Sampled(self.slices[2].view(), s),
            Bound::Sampled(self.slices[3].view(), s),
            Bound::Sampled(self.occluder.view(), s),
            Bound::Sampled(self.first_depth.view(), s),
        ]
    }

    /// Reads the 4 slice targets of build layer 0 back (row-major, row 0 at the top, as
    /// [`crate::shadow::osm_cpu::OpacityFragments::dense_layer_targets`] lays them out). `last`
    /// is the maps' last access (the `next` given to the build); they are left in it.
    pub fn download_slices(&self, last: AccessType) -> Result<[Vec<[f32; 4]>; SLICE_TARGETS], ShadowError> {
        self.download_layer(0, last)
    }

    /// Reads the 4 slice targets of build layer `layer` back, as [`Self::download_slices`]
    /// ([`crate::shadow::osm_cpu::OpacityFragments::dense_layer_targets`] lays them out alike).
    pub fn download_layer(
        &self,
        layer: u32,
        last: AccessType,
    ) -> Result<[Vec<[f32; 4]>; SLICE_TARGETS], ShadowError> {
        let read = |t: usize| -> Result<Vec<[f32; 4]>, ShadowError> {
            let bytes = self.slices[t].download_layer(layer, last, 16)?;
            Ok(bytemuck::pod_collect_to_vec(&bytes))
        };
        Ok([read(0)?, read(1)?, read(2)?, read(3)?])
    }

    /// Reads the first-depth map back (row-major, `depth01` or +inf), as
    /// [`Self::download_slices`].
    pub fn download_first_depth(&self, last: AccessType) -> Result<Vec<f32>, ShadowError> {
        let bytes = self.first_depth.download_layer(0, last, 4)?;
        Ok(bytemuck::pod_collect_to_vec(&bytes))
    }

    /// Reads the occluder map back (row-major, `depth01` or +inf), as [`OpacityMaps::download_slices`].
    pub fn download_occluder(&self, last: AccessType) -> Result<Vec<f32>, ShadowError> {
        let bytes = self.occluder.download_layer(0, last, 4)?;
        Ok(bytemuck::pod_collect_to_vec(&bytes))
    }
}
