//! The GPU build of the Marschner tables: [`MarschnerLuts`] owns the M, N0 and N1 images and
//! their sampler, [`MarschnerLutPass`] writes them with `shaders/render/marschner_lut.comp`
//! (the f32 mirror of [`build_tables`](super::lut::build_tables)), leaving them ready for the
//! hair fragment shader's `marschner_lut_sample()`.
//!
//! The tables depend only on [`MarschnerParams`] (and the sizes and variant fixed at creation),
//! so a frame records the build only when a parameter changed:
//! [`MarschnerLutPass::record_in_graph_if_changed`] checks [`MarschnerLuts::needs_rebuild`], records the
//! dispatch through the caller's frame graph and remembers the parameters.

use std::sync::Arc;

use thiserror::Error;
use vk_core::access::AccessType;
use vk_core::graph::{access, overwrite, FrameGraph, Use};
use vk_core::pipeline::{BindingDesc, Bound, ComputePipeline, DescriptorKind, Sampler};
use vk_core::{group_count, vk, Context, Image, VkError};

use super::dual_scattering::{DUAL_TABLE_ROWS, DUAL_TABLE_SIZE};
use super::gpu::MarschnerGpuParams;
use super::lut::{LutError, LutVariant, MarschnerTables};
use super::params::MarschnerParams;

/// Storage of all three tables: float, because M holds 1/cos²θ_D (up to 10⁶) and unorm cannot
/// (SPEC section 2); 32-bit so the GPU tables equal the CPU model's f32 texels.
pub const LUT_FORMAT: vk::Format = vk::Format::R32G32B32A32_SFLOAT;

/// Bytes per texel of [`LUT_FORMAT`].
pub const LUT_TEXEL_BYTES: u64 = 16;

/// Workgroup edge of `marschner_lut.comp` (8 × 8 invocations).
pub const LUT_GROUP_SIZE: u32 = 8;

/// Descriptor bindings of `marschner_lut.comp`: the three tables as storage images, in
/// [`MarschnerLuts::storage_bindings`] order.
pub const LUT_BINDINGS: [BindingDesc; 3] = [
    BindingDesc {
        binding: 0,
        kind: DescriptorKind::StorageImage,
        name: "m_table",
    },
    BindingDesc {
        binding: 1,
        kind: DescriptorKind::StorageImage,
        name: "n0_table",
    },
    BindingDesc {
        binding: 2,
        kind: DescriptorKind::StorageImage,
        name: "n1_table",
    },
];

/// Why a GPU table operation failed.
#[derive(Debug, Error)]
pub enum MarschnerGpuError {
    /// A Vulkan call failed.
    #[error("Marschner tables: {0}")]
    Vk(#[from] VkError),
    /// Sizes or parameters are invalid.
    #[error(transparent)]
    Lut(#[from] LutError),
    /// The parameter block's `lut` field does not describe the images it would write.
    #[error(
        "MarschnerGpuParams.lut = {params:?} but the tables are M {m_size}², N {n_size}², \
         variant code {variant_code}"
    )]
    Mismatch {
        /// `MarschnerGpuParams::lut` as passed.
        params: [u32; 4],
        /// M size of the images.
        m_size: u32,
        /// N size of the images.
        n_size: u32,
        /// [`LutVariant::gpu_code`] of the images.
        variant_code: u32,
    },
    /// The tables were read before any build was recorded.
    #[error("the Marschner tables have not been built yet")]
    NotBuilt,
    /// A read-back image had an unexpected byte count.
    #[error("reading back {table}: {got} bytes, expected {expected}")]
    Readback {
        /// Which image.
        table: &'static str,
        /// Bytes received.
        got: usize,
        /// Bytes expected.
        expected: usize,
    },
}

/// The three Marschner tables on the GPU (RGBA32F, usage STORAGE | SAMPLED | TRANSFER_SRC) and
/// the bilinear clamp-to-edge sampler the fragment shader reads them with. Layout and
/// coordinates as in [`super::lut`]: M is `m_size²`, N0 and N1 are `n_size²`.
pub struct MarschnerLuts {
    m: Image,
    n0: Image,
    n1: Image,
    sampler: Sampler,
    m_size: u32,
    n_size: u32,
    variant: LutVariant,
    /// Parameters of the last recorded build; `None` until the first.
    built: Option<MarschnerParams>,
    /// The dual-scattering table ([`super::dual_scattering`]): [`DUAL_TABLE_SIZE`] x 1
    /// texels of [`LUT_FORMAT`], one layer per row; built on the GPU by
    /// [`super::dual_scattering_gpu::DualScatteringBuild`], or written from the host's f64
    /// table by [`Self::update_dual_table`]; zeros in [`Self::DUAL_CREATED_ACCESS`] until
    /// either, so a shader may bind it before any build.
    dual: Image,
    dual_built: Option<MarschnerParams>,
}

impl MarschnerLuts {
    /// Creates the (unbuilt) images and the sampler. Sizes must lie in 2..=4096.
    pub fn new(
        ctx: &Arc<Context>,
        m_size: u32,
        n_size: u32,
        variant: LutVariant,
    ) -> Result<Self, MarschnerGpuError> {
        for (table, size) in [("M", m_size), ("N", n_size)] {
            if !(2..=4096).contains(&size) {
                return Err(LutError::BadSize {
                    table,
                    size: size as usize,
                }
                .into());
            }
        }
        let usage =
            vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_SRC;
        let image = |name: &str, n: u32| Image::new_2d(ctx, name, LUT_FORMAT, n, n, 1, usage);
        let mut dual = Image::new_2d(
            ctx,
            "dual scattering table",
            LUT_FORMAT,
            DUAL_TABLE_SIZE as u32,
            1,
            DUAL_TABLE_ROWS as u32,
            usage | vk::ImageUsageFlags::TRANSFER_DST,
        )?;
        let zeros = vec![0u8; DUAL_TABLE_ROWS * DUAL_TABLE_SIZE * LUT_TEXEL_BYTES as usize];
        dual.upload_all_layers(
            &zeros,
            LUT_TEXEL_BYTES,
            AccessType::Nothing,
            Self::DUAL_CREATED_ACCESS,
        )?;
        dual.set_initial_access(Self::DUAL_CREATED_ACCESS);
        Ok(Self {
            m: image("marschner lut M", m_size)?,
            n0: image("marschner lut N0", n_size)?,
            n1: image("marschner lut N1", n_size)?,
            sampler: Sampler::linear_clamp(ctx, "marschner lut sampler")?,
            m_size,
            n_size,
            variant,
            built: None,
            dual,
            dual_built: None,
        })
    }

    /// Whether the dual-scattering table holds another material's (or nothing).
    pub fn dual_needs_build(&self, params: &MarschnerParams) -> bool {
        self.dual_built.as_ref() != Some(params)
    }

    /// Records that a GPU build of the dual-scattering table for `params` was recorded.
    pub fn mark_dual_built(&mut self, params: &MarschnerParams) {
        self.dual_built = Some(*params);
    }

    /// The dual-scattering table as it is now, in
    /// [`super::dual_scattering::DualScatteringTable::gpu_texels`] order (one submission per
    /// row; call after the GPU finished any build). `last`: how the image was last accessed,
    /// the access it is left in.
    pub fn download_dual(&self, last: AccessType) -> Result<Vec<[f32; 4]>, MarschnerGpuError> {
        let mut texels = Vec::with_capacity(DUAL_TABLE_ROWS * DUAL_TABLE_SIZE);
        for row in 0..DUAL_TABLE_ROWS as u32 {
            let bytes = self.dual.download_layer(row, last, LUT_TEXEL_BYTES)?;
            let expected = DUAL_TABLE_SIZE * LUT_TEXEL_BYTES as usize;
            if bytes.len() != expected {
                return Err(MarschnerGpuError::Readback {
                    table: "dual scattering",
                    got: bytes.len(),
                    expected,
                });
            }
            texels.extend(bytemuck::pod_collect_to_vec::<u8, [f32; 4]>(&bytes));
        }
        Ok(texels)
    }

    /// How [`Self::new`] leaves the table (zeros): ready for the hair fragment shader.
    pub const DUAL_CREATED_ACCESS: AccessType = AccessType::FragmentShaderReadSampledImage;

    /// How [`Self::update_dual_table`] leaves the table: sampled by a compute shader (the
    /// probe's read).
    pub const DUAL_HOST_WRITTEN_ACCESS: AccessType = AccessType::ComputeShaderReadSampledImage;

    /// Integrates the dual-scattering table for `params` (f64, on the CPU, every core: about
    /// 40 ms) and copies it from the host (one submission, waited for), unless it already
    /// holds them; returns whether it wrote. `last`: how the table was last accessed
    /// ([`AccessType::Nothing`] for a new one); it is left in
    /// [`Self::DUAL_HOST_WRITTEN_ACCESS`]. The GPU must not be using the table meanwhile. (The
    /// frame builds it on the GPU, [`super::dual_scattering_gpu`]; this path feeds the probe's
    /// test the f64 table itself.)
    pub fn update_dual_table(
        &mut self,
        params: &MarschnerParams,
        last: AccessType,
    ) -> Result<bool, MarschnerGpuError> {
        if !self.dual_needs_build(params) {
            return Ok(false);
        }
        let texels = super::dual_scattering::DualScatteringTable::build(params).gpu_texels();
        self.dual.upload_all_layers(
            bytemuck::cast_slice(&texels),
            LUT_TEXEL_BYTES,
            last,
            Self::DUAL_HOST_WRITTEN_ACCESS,
        )?;
        self.dual_built = Some(*params);
        Ok(true)
    }

    /// The tables as the hair shading binds them: M, N0, N1 samplers (bindings 2-4) and the
    /// dual-scattering table (binding 7).
    pub fn shading_bound(&self) -> [Bound; 4] {
        let [m, n0, n1] = self.bound();
        [m, n0, n1, self.dual_bound()]
    }

    /// The dual-scattering table's image (one layer per row), for a frame graph that tracks
    /// its accesses.
    pub fn dual_image(&self) -> &Image {
        &self.dual
    }

    /// The dual-scattering table through the linear clamp-to-edge sampler (`dual_table` in
    /// dual_scattering.glsl, a `sampler2DArray`).
    pub fn dual_bound(&self) -> Bound {
        Bound::Sampled(self.dual.view(), self.sampler.raw())
    }

    /// The dual-scattering table as a storage image (the GPU build's output).
    pub fn dual_storage_bound(&self) -> Bound {
        Bound::StorageImage(self.dual.view())
    }

    /// Whether the tables must be (re)built for `params`: true before the first build and
    /// whenever `params` differs in any field from the parameters of the last recorded build.
    /// Sizes and variant are fixed per [`MarschnerLuts`], so changing them means a new one.
    /// [`MarschnerLutPass::record_in_graph_if_changed`] uses this; after a plain
    /// [`MarschnerLutPass::record`] call [`MarschnerLuts::mark_built`].
    pub fn needs_rebuild(&self, params: &MarschnerParams) -> bool {
        self.built.as_ref() != Some(params)
    }

    /// Records that a build for `params` has been recorded (so [`Self::needs_rebuild`] is false
    /// for them). The command buffer must then be submitted before the tables are read.
    pub fn mark_built(&mut self, params: &MarschnerParams) {
        self.built = Some(*params);
    }

    /// Parameters of the last recorded build.
    pub fn built_params(&self) -> Option<&MarschnerParams> {
        self.built.as_ref()
    }

    /// The access the images were left in: [`AccessType::Nothing`] before the first build,
    /// [`AccessType::FragmentShaderReadSampledImage`] after (what the next build's `prev` is).
    pub fn current_access(&self) -> AccessType {
        if self.built.is_some() {
            AccessType::FragmentShaderReadSampledImage
        } else {
            AccessType::Nothing
        }
    }

    /// The M image.
    pub fn m(&self) -> &Image {
        &self.m
    }
    /// The N0 image, (N_TT.rgb, N_R).
    pub fn n0(&self) -> &Image {
        &self.n0
    }
    /// The N1 image, (N_TRT.rgb, 0).
    pub fn n1(&self) -> &Image {
        &self.n1
    }
    /// The linear clamp-to-edge sampler.
    pub fn sampler(&self) -> &Sampler {
        &self.sampler
    }
    /// M is `m_size × m_size`.
    pub fn m_size(&self) -> u32 {
        self.m_size
    }
    /// N0 and N1 are `n_size × n_size`.
    pub fn n_size(&self) -> u32 {
        self.n_size
    }
    /// The indexing variant.
    pub fn variant(&self) -> LutVariant {
        self.variant
    }

    /// M, N0 and N1, for a frame graph that tracks their accesses.
    pub fn images(&self) -> [&Image; 3] {
        [&self.m, &self.n0, &self.n1]
    }

    /// The three images as storage images (the build pass's bindings, [`LUT_BINDINGS`]).
    pub fn storage_bindings(&self) -> [Bound; 3] {
        [&self.m, &self.n0, &self.n1].map(|i| Bound::StorageImage(i.view()))
    }

    /// The three tables as combined image samplers in M, N0, N1 order, for a shader that calls
    /// `marschner_lut_sample(m_table, n0_table, n1_table, ...)` (images in
    /// SHADER_READ_ONLY_OPTIMAL after a build).
    pub fn bound(&self) -> [Bound; 3] {
        let s = self.sampler.raw();
        [&self.m, &self.n0, &self.n1].map(|i| Bound::Sampled(i.view(), s))
    }

    /// Reads the built tables back (one submission per image; the images stay ready for
    /// sampling). The last build must have been submitted and completed.
    pub fn download(&self) -> Result<MarschnerTables, MarschnerGpuError> {
        if self.built.is_none() {
            return Err(MarschnerGpuError::NotBuilt);
        }
        let read = |image: &Image, table: &'static str, n: u32| {
            let bytes = image.download_layer(0, self.current_access(), LUT_TEXEL_BYTES)?;
            let expected = (n as usize).pow(2) * LUT_TEXEL_BYTES as usize;
            if bytes.len() != expected {
                return Err(MarschnerGpuError::Readback {
                    table,
                    got: bytes.len(),
                    expected,
                });
            }
            Ok(bytemuck::pod_collect_to_vec::<u8, [f32; 4]>(&bytes))
        };
        Ok(MarschnerTables {
            variant: self.variant,
            m_size: self.m_size as usize,
            n_size: self.n_size as usize,
            m: read(&self.m, "M", self.m_size)?,
            n0: read(&self.n0, "N0", self.n_size)?,
            n1: read(&self.n1, "N1", self.n_size)?,
        })
    }
}

/// The compute pipeline of `marschner_lut.comp`.
pub struct MarschnerLutPass {
    pipeline: ComputePipeline,
}

impl MarschnerLutPass {
    /// How [`Self::record`] uses the table images (every texel rewritten).
    pub const TABLES_ACCESS: AccessType = AccessType::ComputeShaderWrite;

    /// Builds the pipeline (bindings [`LUT_BINDINGS`], push constants [`MarschnerGpuParams`]).
    pub fn new(ctx: &Arc<Context>) -> Result<Self, MarschnerGpuError> {
        let pipeline = ComputePipeline::new(
            ctx,
            "marschner luts",
            crate::shaders::MARSCHNER_LUT_COMP,
            &LUT_BINDINGS,
            std::mem::size_of::<MarschnerGpuParams>() as u32,
            &[],
        )?;
        Ok(Self { pipeline })
    }

    /// Workgroups that cover both tables: ⌈max(M size, N size) / 8⌉ in x and y.
    pub fn groups(luts: &MarschnerLuts) -> [u32; 3] {
        let g = group_count(luts.m_size.max(luts.n_size), LUT_GROUP_SIZE);
        [g, g, 1]
    }

    /// What the build ([`Self::record`]) does to the tables, for a frame graph: all three
    /// rewritten (every texel), the old contents dropped.
    pub fn uses(luts: &MarschnerLuts) -> Vec<Use> {
        luts.images()
            .into_iter()
            .map(|image| overwrite(image, Self::TABLES_ACCESS))
            .collect()
    }

    /// The build of all three tables from `params` as a renderer's frame records it, for a
    /// caller without one (tests, probes, the benchmark), through `graph` (which the caller keeps
    /// with `luts`: it knows their last accesses): the build, then an empty pass that leaves the
    /// tables readable by fragment shaders ([`AccessType::FragmentShaderReadSampledImage`]) later
    /// in the submission or in later ones.
    ///
    /// `params.lut` must be `[m_size, n_size, variant code, _]` of `luts`
    /// ([`MarschnerParams::to_gpu`] with [`MarschnerLuts::m_size`] etc.). This does not update
    /// [`MarschnerLuts::needs_rebuild`]; use [`Self::record_in_graph_if_changed`] or
    /// [`MarschnerLuts::mark_built`].
    pub fn record_in_graph(
        &self,
        ctx: &Context,
        cmd: vk::CommandBuffer,
        graph: &mut FrameGraph,
        luts: &MarschnerLuts,
        params: &MarschnerGpuParams,
    ) -> Result<(), MarschnerGpuError> {
        Self::check(luts, params)?;
        let mut recorded = Ok(());
        graph.pass(ctx, cmd, None, "marschner luts", &Self::uses(luts), |pass| {
            recorded = self.record(pass.cmd(), luts, params);
        });
        let read = AccessType::FragmentShaderReadSampledImage;
        let readers: Vec<Use> = luts.images().into_iter().map(|i| access(i, read)).collect();
        graph.pass(ctx, cmd, None, "marschner luts: readers", &readers, |_| {});
        recorded
    }

    /// The build's dispatch alone, for a frame graph that derives the barriers: the three images
    /// must be in [`AccessType::ComputeShaderWrite`] (GENERAL layout) when it runs, and the
    /// caller orders later reads after it. Same parameter check as [`Self::record_in_graph`].
    pub fn record(
        &self,
        cmd: vk::CommandBuffer,
        luts: &MarschnerLuts,
        params: &MarschnerGpuParams,
    ) -> Result<(), MarschnerGpuError> {
        Self::check(luts, params)?;
        self.pipeline.dispatch(
            cmd,
            &luts.storage_bindings(),
            bytemuck::bytes_of(params),
            Self::groups(luts),
        );
        Ok(())
    }

    fn check(luts: &MarschnerLuts, params: &MarschnerGpuParams) -> Result<(), MarschnerGpuError> {
        let expect = [luts.m_size, luts.n_size, luts.variant.gpu_code()];
        if params.lut[..3] != expect {
            return Err(MarschnerGpuError::Mismatch {
                params: params.lut,
                m_size: luts.m_size,
                n_size: luts.n_size,
                variant_code: expect[2],
            });
        }
        Ok(())
    }

    /// Records a build ([`Self::record_in_graph`]) only if [`MarschnerLuts::needs_rebuild`]
    /// says `params` changed, and marks the tables built. Returns whether a build was recorded.
    /// Invalid parameters are an error and leave `luts` as they were.
    pub fn record_in_graph_if_changed(
        &self,
        ctx: &Context,
        cmd: vk::CommandBuffer,
        graph: &mut FrameGraph,
        luts: &mut MarschnerLuts,
        params: &MarschnerParams,
    ) -> Result<bool, MarschnerGpuError> {
        if !luts.needs_rebuild(params) {
            return Ok(false);
        }
        let gpu = params.to_gpu(luts.m_size, luts.n_size, luts.variant)?;
        self.record_in_graph(ctx, cmd, graph, luts, &gpu)?;
        luts.mark_built(params);
        Ok(true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::{offset_of, size_of};
    use vk_core::reflect::{check_bindings, check_struct};

    #[test]
    fn lut_bindings_match_the_shader() {
        check_bindings(crate::shaders::MARSCHNER_LUT_COMP, &LUT_BINDINGS).unwrap();
        // The check is not vacuous: a swapped pair is reported.
        let mut swapped = LUT_BINDINGS;
        swapped.swap(1, 2);
        swapped[1].binding = 1;
        swapped[2].binding = 2;
        let err = check_bindings(crate::shaders::MARSCHNER_LUT_COMP, &swapped).unwrap_err();
        assert!(err.contains("n0_table"), "{err}");
    }

    #[test]
    fn gpu_params_layout_matches_the_shader() {
        let members = [
            ("sigma_a_eta", offset_of!(MarschnerGpuParams, sigma_a_eta)),
            ("alpha", offset_of!(MarschnerGpuParams, alpha)),
            ("beta", offset_of!(MarschnerGpuParams, beta)),
            ("strength", offset_of!(MarschnerGpuParams, strength)),
            ("caustic", offset_of!(MarschnerGpuParams, caustic)),
            ("lut", offset_of!(MarschnerGpuParams, lut)),
        ];
        let size = size_of::<MarschnerGpuParams>();
        check_struct(
            crate::shaders::MARSCHNER_LUT_COMP,
            "MarschnerGpuParams",
            &members,
            size,
        )
        .unwrap();
        // The push block holds exactly one MarschnerGpuParams at offset 0.
        check_struct(
            crate::shaders::MARSCHNER_LUT_COMP,
            "MarschnerLutPush",
            &[("params", 0)],
            size,
        )
        .unwrap();
        // A wrong offset is reported.
        let mut wrong = members;
        wrong[5].1 = 64;
        assert!(check_struct(
            crate::shaders::MARSCHNER_LUT_COMP,
            "MarschnerGpuParams",
            &wrong,
            size
        )
        .is_err());
    }
}
