//! GPU probes of the Marschner shaders at arbitrary points, for tests and benchmarks that
//! compare the GPU with the CPU model:
//!
//! * [`MarschnerLutProbe`] runs `marschner_lut_probe.comp`, which samples built
//!   [`MarschnerLuts`] through real `sampler2D`s with `marschner_lut_sample()` (what the hair
//!   fragment shader does); its CPU counterpart is [`eval_lut`](super::lut::eval_lut).
//! * [`MarschnerAnalyticProbe`] runs `marschner_analytic_probe.comp`, which evaluates the f32
//!   `marschner_analytic()`; its reference is
//!   [`scattering_from_dots`](super::reference::scattering_from_dots).
//!
//! A point is `[sin θ_i, sin θ_r, cos φ]` (the shader's dot products); a result is S (RGB).

use std::sync::Arc;

use bytemuck::{Pod, Zeroable};
use vk_core::access::{cmd_buffer_barrier, AccessType};
use vk_core::pipeline::{BindingDesc, Bound, ComputePipeline, DescriptorKind};
use vk_core::{group_count, vk, Buffer, Context, MemoryLocation};

use super::gpu::MarschnerGpuParams;
use super::gpu_pass::{MarschnerGpuError, MarschnerLuts};

/// Workgroup size of both probe shaders.
pub const PROBE_GROUP_SIZE: u32 = 64;

/// Bindings of `marschner_lut_probe.comp`: the three tables (combined image samplers, in
/// [`MarschnerLuts::bound`] order), the points and the results.
pub const LUT_PROBE_BINDINGS: [BindingDesc; 5] = [
    BindingDesc {
        binding: 0,
        kind: DescriptorKind::CombinedImageSampler,
        name: "m_table",
    },
    BindingDesc {
        binding: 1,
        kind: DescriptorKind::CombinedImageSampler,
        name: "n0_table",
    },
    BindingDesc {
        binding: 2,
        kind: DescriptorKind::CombinedImageSampler,
        name: "n1_table",
    },
    BindingDesc {
        binding: 3,
        kind: DescriptorKind::StorageBuffer,
        name: "probe_points",
    },
    BindingDesc {
        binding: 4,
        kind: DescriptorKind::StorageBuffer,
        name: "probe_results",
    },
];

/// Bindings of `marschner_analytic_probe.comp`: the points and the results.
pub const ANALYTIC_PROBE_BINDINGS: [BindingDesc; 2] = [
    BindingDesc {
        binding: 0,
        kind: DescriptorKind::StorageBuffer,
        name: "probe_points",
    },
    BindingDesc {
        binding: 1,
        kind: DescriptorKind::StorageBuffer,
        name: "probe_results",
    },
];

/// Bindings of `dual_scattering_probe.comp`: the points, the results and the table.
pub const DUAL_PROBE_BINDINGS: [BindingDesc; 3] = [
    BindingDesc {
        binding: 0,
        kind: DescriptorKind::StorageBuffer,
        name: "probe_points",
    },
    BindingDesc {
        binding: 1,
        kind: DescriptorKind::StorageBuffer,
        name: "probe_results",
    },
    BindingDesc {
        binding: crate::hair_pass::DUAL_TABLE_BINDING,
        kind: DescriptorKind::CombinedImageSampler,
        name: "dual_table",
    },
];

/// Push constants of `dual_scattering_probe.comp` (112 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct DualProbePush {
    /// Model parameters (its `lut` field is unused here).
    pub params: MarschnerGpuParams,
    /// Number of points.
    pub count: u32,
    /// Forward density factor.
    pub d_f: f32,
    /// Backward density factor.
    pub d_b: f32,
    /// Padding to a 16-byte multiple.
    pub pad: u32,
}

/// Push constants of `marschner_lut_probe.comp` (16 bytes):
///
/// ```glsl
/// layout(push_constant) uniform LutProbePush {
///     uint count;   // offset 0: number of points
///     uint variant; // offset 4: LutVariant::gpu_code
///     uint pad0;    // offset 8
///     uint pad1;    // offset 12
/// } pc;
/// ```
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Pod, Zeroable)]
pub struct LutProbePush {
    /// Number of points.
    pub count: u32,
    /// [`LutVariant::gpu_code`](super::lut::LutVariant::gpu_code) of the tables.
    pub variant: u32,
    /// Padding to 16 bytes.
    pub pad0: u32,
    /// Padding to 16 bytes.
    pub pad1: u32,
}

/// Push constants of `marschner_analytic_probe.comp` (112 bytes):
///
/// ```glsl
/// layout(push_constant) uniform AnalyticProbePush {
///     MarschnerGpuParams params; // offset 0, 96 bytes
///     uint count;                // offset 96: number of points
///     uint pad0, pad1, pad2;     // offsets 100, 104, 108
/// } pc;
/// ```
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct AnalyticProbePush {
    /// Model parameters (its `lut` field is unused here).
    pub params: MarschnerGpuParams,
    /// Number of points.
    pub count: u32,
    /// Padding to a 16-byte multiple.
    pub pad0: u32,
    /// Padding.
    pub pad1: u32,
    /// Padding.
    pub pad2: u32,
}

/// Uploads `points` as vec4s, runs `dispatch` with the points and a result buffer in one
/// submission and reads S back.
fn run_probe(
    ctx: &Arc<Context>,
    points: &[[f32; 3]],
    dispatch: impl FnOnce(vk::CommandBuffer, &Buffer, &Buffer, u32),
) -> Result<Vec<[f32; 3]>, MarschnerGpuError> {
    let padded: Vec<[f32; 4]> = points.iter().map(|p| [p[0], p[1], p[2], 0.0]).collect();
    run_probe_packed(ctx, &padded, points.len(), dispatch)
}

/// [`run_probe`] for `count` points already packed as vec4s (one or more per point), one vec4
/// result per point.
fn run_probe_packed(
    ctx: &Arc<Context>,
    packed: &[[f32; 4]],
    count: usize,
    dispatch: impl FnOnce(vk::CommandBuffer, &Buffer, &Buffer, u32),
) -> Result<Vec<[f32; 3]>, MarschnerGpuError> {
    if count == 0 {
        return Ok(Vec::new());
    }
    let count_u32 = u32::try_from(count)
        .map_err(|_| vk_core::VkError::Usage(format!("{count} probe points exceed u32")))?;
    let input = Buffer::from_slice(
        ctx,
        "marschner probe points",
        vk::BufferUsageFlags::STORAGE_BUFFER,
        packed,
    )?;
    let output = Buffer::new(
        ctx,
        "marschner probe results",
        (count * 16) as u64,
        vk::BufferUsageFlags::STORAGE_BUFFER | vk::BufferUsageFlags::TRANSFER_SRC,
        MemoryLocation::GpuOnly,
    )?;
    ctx.submit_and_wait(|cmd| {
        dispatch(cmd, &input, &output, count_u32);
        cmd_buffer_barrier(
            ctx,
            cmd,
            output.raw(),
            &[AccessType::ComputeShaderWrite],
            &[AccessType::TransferRead],
        );
        Ok(())
    })?;
    let values: Vec<[f32; 4]> = output.download()?;
    Ok(values.into_iter().map(|v| [v[0], v[1], v[2]]).collect())
}

/// The pipeline of `marschner_lut_probe.comp`.
pub struct MarschnerLutProbe {
    pipeline: ComputePipeline,
}

impl MarschnerLutProbe {
    /// Builds the pipeline.
    pub fn new(ctx: &Arc<Context>) -> Result<Self, MarschnerGpuError> {
        Ok(Self {
            pipeline: ComputePipeline::new(
                ctx,
                "marschner lut probe",
                crate::shaders::MARSCHNER_LUT_PROBE_COMP,
                &LUT_PROBE_BINDINGS,
                std::mem::size_of::<LutProbePush>() as u32,
                &[],
            )?,
        })
    }

    /// S sampled from `luts` at each point, through the tables' sampler. The tables must have
    /// been built in an earlier, completed submission (they are then in
    /// SHADER_READ_ONLY_OPTIMAL and need no further barrier for reading).
    pub fn sample(
        &self,
        ctx: &Arc<Context>,
        luts: &MarschnerLuts,
        points: &[[f32; 3]],
    ) -> Result<Vec<[f32; 3]>, MarschnerGpuError> {
        if luts.built_params().is_none() {
            return Err(MarschnerGpuError::NotBuilt);
        }
        let tables = luts.bound();
        run_probe(ctx, points, |cmd, input, output, count| {
            let push = LutProbePush {
                count,
                variant: luts.variant().gpu_code(),
                pad0: 0,
                pad1: 0,
            };
            let resources = [
                tables[0],
                tables[1],
                tables[2],
                Bound::Buffer(input.raw()),
                Bound::Buffer(output.raw()),
            ];
            self.pipeline.dispatch(
                cmd,
                &resources,
                bytemuck::bytes_of(&push),
                [group_count(count, PROBE_GROUP_SIZE), 1, 1],
            );
        })
    }
}

/// The pipeline of `marschner_analytic_probe.comp`.
pub struct MarschnerAnalyticProbe {
    pipeline: ComputePipeline,
}

impl MarschnerAnalyticProbe {
    /// Builds the pipeline.
    pub fn new(ctx: &Arc<Context>) -> Result<Self, MarschnerGpuError> {
        Ok(Self {
            pipeline: ComputePipeline::new(
                ctx,
                "marschner analytic probe",
                crate::shaders::MARSCHNER_ANALYTIC_PROBE_COMP,
                &ANALYTIC_PROBE_BINDINGS,
                std::mem::size_of::<AnalyticProbePush>() as u32,
                &[],
            )?,
        })
    }

    /// `marschner_analytic(params, ...)` (f32 GLSL) at each point.
    pub fn evaluate(
        &self,
        ctx: &Arc<Context>,
        params: &MarschnerGpuParams,
        points: &[[f32; 3]],
    ) -> Result<Vec<[f32; 3]>, MarschnerGpuError> {
        run_probe(ctx, points, |cmd, input, output, count| {
            let push = AnalyticProbePush {
                params: *params,
                count,
                pad0: 0,
                pad1: 0,
                pad2: 0,
            };
            self.pipeline.dispatch(
                cmd,
                &[Bound::Buffer(input.raw()), Bound::Buffer(output.raw())],
                bytemuck::bytes_of(&push),
                [group_count(count, PROBE_GROUP_SIZE), 1, 1],
            );
        })
    }
}

/// The pipeline of `dual_scattering_probe.comp`.
pub struct DualScatteringProbe {
    pipeline: ComputePipeline,
}

impl DualScatteringProbe {
    /// Builds the pipeline.
    pub fn new(ctx: &Arc<Context>) -> Result<Self, MarschnerGpuError> {
        Ok(Self {
            pipeline: ComputePipeline::new(
                ctx,
                "dual scattering probe",
                crate::shaders::DUAL_SCATTERING_PROBE_COMP,
                &DUAL_PROBE_BINDINGS,
                std::mem::size_of::<DualProbePush>() as u32,
                &[],
            )?,
        })
    }

    /// `dual_scattering(params, ...)` (f32 GLSL) at each point, reading the table of `luts`
    /// (written by [`crate::marschner::gpu_pass::MarschnerLuts::update_dual_table`]).
    pub fn evaluate(
        &self,
        ctx: &Arc<Context>,
        params: &MarschnerGpuParams,
        luts: &crate::marschner::gpu_pass::MarschnerLuts,
        points: &[crate::marschner::dual_scattering::DualInputs],
    ) -> Result<Vec<[f32; 3]>, MarschnerGpuError> {
        use crate::marschner::dual_scattering::{DENSITY_BACKWARD, DENSITY_FORWARD};
        let packed: Vec<[f32; 4]> = points
            .iter()
            .flat_map(|p| {
                let f = |v: f64| v as f32;
                [
                    [f(p.theta_i), f(p.theta_r), f(p.tau), f(p.strands_in_front)],
                    [f(p.single[0]), f(p.single[1]), f(p.single[2]), 0.0],
                ]
            })
            .collect();
        let table = luts.dual_bound();
        run_probe_packed(ctx, &packed, points.len(), |cmd, input, output, count| {
            let push = DualProbePush {
                params: *params,
                count,
                d_f: DENSITY_FORWARD as f32,
                d_b: DENSITY_BACKWARD as f32,
                pad: 0,
            };
            self.pipeline.dispatch(
                cmd,
                &[Bound::Buffer(input.raw()), Bound::Buffer(output.raw()), table],
                bytemuck::bytes_of(&push),
                [group_count(count, PROBE_GROUP_SIZE), 1, 1],
            );
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::{offset_of, size_of};
    use vk_core::reflect::{check_bindings, check_struct};

    #[test]
    fn dual_probe_layout_matches_the_shader() {
        check_bindings(crate::shaders::DUAL_SCATTERING_PROBE_COMP, &DUAL_PROBE_BINDINGS).unwrap();
        check_struct(
            crate::shaders::DUAL_SCATTERING_PROBE_COMP,
            "DualProbePush",
            &[
                ("params", offset_of!(DualProbePush, params)),
                ("count", offset_of!(DualProbePush, count)),
                ("d_f", offset_of!(DualProbePush, d_f)),
                ("d_b", offset_of!(DualProbePush, d_b)),
                ("pad", offset_of!(DualProbePush, pad)),
            ],
            size_of::<DualProbePush>(),
        )
        .unwrap();
    }

    #[test]
    fn probe_bindings_match_the_shaders() {
        check_bindings(crate::shaders::MARSCHNER_LUT_PROBE_COMP, &LUT_PROBE_BINDINGS).unwrap();
        check_bindings(
            crate::shaders::MARSCHNER_ANALYTIC_PROBE_COMP,
            &ANALYTIC_PROBE_BINDINGS,
        )
        .unwrap();
    }

    #[test]
    fn probe_push_layouts_match_the_shaders() {
        assert_eq!(size_of::<LutProbePush>(), 16);
        check_struct(
            crate::shaders::MARSCHNER_LUT_PROBE_COMP,
            "LutProbePush",
            &[
                ("count", offset_of!(LutProbePush, count)),
                ("variant", offset_of!(LutProbePush, variant)),
                ("pad0", offset_of!(LutProbePush, pad0)),
                ("pad1", offset_of!(LutProbePush, pad1)),
            ],
            size_of::<LutProbePush>(),
        )
        .unwrap();
        assert_eq!(size_of::<AnalyticProbePush>(), 112);
        let spirv = crate::shaders::MARSCHNER_ANALYTIC_PROBE_COMP;
        check_struct(
            spirv,
            "AnalyticProbePush",
            &[
                ("params", offset_of!(AnalyticProbePush, params)),
                ("count", offset_of!(AnalyticProbePush, count)),
                ("pad0", offset_of!(AnalyticProbePush, pad0)),
                ("pad1", offset_of!(AnalyticProbePush, pad1)),
                ("pad2", offset_of!(AnalyticProbePush, pad2)),
            ],
            size_of::<AnalyticProbePush>(),
        )
        .unwrap();
        check_struct(
            spirv,
            "MarschnerGpuParams",
            &[
                ("sigma_a_eta", offset_of!(MarschnerGpuParams, sigma_a_eta)),
                ("alpha", offset_of!(MarschnerGpuParams, alpha)),
                ("beta", offset_of!(MarschnerGpuParams, beta)),
                ("strength", offset_of!(MarschnerGpuParams, strength)),
                ("caustic", offset_of!(MarschnerGpuParams, caustic)),
                ("lut", offset_of!(MarschnerGpuParams, lut)),
            ],
            size_of::<MarschnerGpuParams>(),
        )
        .unwrap();
    }
}
