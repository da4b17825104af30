//! A GPU probe of `surface_shading.glsl` (`surface_probe.comp`): the shader's
//! `surface_radiance()` with the real skin table at a list of inputs, for tests that hold it to
//! the f64 mirror [`super::shading::radiance`].

use std::sync::Arc;

use vk_core::access::{cmd_buffer_barrier, AccessType};
use vk_core::pipeline::{BindingDesc, Bound, ComputePipeline, DescriptorKind, Sampler};
use vk_core::{group_count, vk, Buffer, Context, MemoryLocation};

use super::shading::SurfaceInputs;
use super::skin_lut::SkinLut;
use super::SurfaceModel;

/// Bindings of `surface_probe.comp`.
pub const SURFACE_PROBE_BINDINGS: [BindingDesc; 3] = [
    BindingDesc {
        binding: 0,
        kind: DescriptorKind::CombinedImageSampler,
        name: "skin_lut",
    },
    BindingDesc {
        binding: 1,
        kind: DescriptorKind::StorageBuffer,
        name: "probe_points",
    },
    BindingDesc {
        binding: 2,
        kind: DescriptorKind::StorageBuffer,
        name: "probe_results",
    },
];

/// The probe: the skin table and one pipeline per model.
pub struct SurfaceProbe {
    lut: SkinLut,
    sampler: Sampler,
    pipelines: Vec<(SurfaceModel, ComputePipeline)>,
}

impl SurfaceProbe {
    /// Uploads the table and builds the three pipelines.
    pub fn new(ctx: &Arc<Context>) -> vk_core::Result<Self> {
        let pipelines = [SurfaceModel::Lambert, SurfaceModel::Skin, SurfaceModel::Eye]
            .into_iter()
            .map(|m| {
                ComputePipeline::new(
                    ctx,
                    "surface probe",
                    crate::shaders::SURFACE_PROBE_COMP,
                    &SURFACE_PROBE_BINDINGS,
                    4,
                    &[(0, m.spec_value())],
                )
                .map(|p| (m, p))
            })
            .collect::<vk_core::Result<Vec<_>>>()?;
        Ok(Self {
            lut: SkinLut::new(ctx)?,
            sampler: Sampler::linear_clamp(ctx, "surface probe table sampler")?,
            pipelines,
        })
    }

    /// `surface_radiance(model, s, irradiance, environment)` on the GPU for each input.
    pub fn evaluate(
        &self,
        ctx: &Arc<Context>,
        model: SurfaceModel,
        inputs: &[(SurfaceInputs, [f64; 3], [f64; 3])],
    ) -> vk_core::Result<Vec<[f32; 3]>> {
        if inputs.is_empty() {
            return Ok(Vec::new());
        }
        let f = |x: f64| x as f32;
        let packed: Vec<[f32; 4]> = inputs
            .iter()
            .flat_map(|(s, e, env)| {
                [
                    [f(s.n.x), f(s.n.y), f(s.n.z), f(s.curvature_per_m)],
                    [f(s.l.x), f(s.l.y), f(s.l.z), f(s.light_transmittance)],
                    [f(s.v.x), f(s.v.y), f(s.v.z), f(s.environment_visibility)],
                    [f(s.albedo[0]), f(s.albedo[1]), f(s.albedo[2]), f(s.specular)],
                    [f(e[0]), f(e[1]), f(e[2]), 0.0],
                    [f(env[0]), f(env[1]), f(env[2]), 0.0],
                ]
            })
            .collect();
        let count = inputs.len() as u32;
        let pipeline = &self
            .pipelines
            .iter()
            .find(|(m, _)| *m == model)
            .expect("one pipeline per model")
            .1;
        let values: Vec<[f32; 4]> = run_probe(
            ctx,
            "surface probe",
            &packed,
            u64::from(count) * 16,
            |cmd, input, output| {
                let resources = [
                    Bound::Sampled(self.lut.view(), self.sampler.raw()),
                    Bound::Buffer(input),
                    Bound::Buffer(output),
                ];
                pipeline.dispatch_linear(
                    cmd,
                    &resources,
                    bytemuck::bytes_of(&count),
                    group_count(count, 64),
                );
            },
        )?;
        Ok(values.iter().map(|v| [v[0], v[1], v[2]]).collect())
    }
}

/// Bindings of `surface_occlusion_probe.comp`: the points, the results, then the opacity maps'
/// look-up from binding 2.
pub fn visibility_probe_bindings() -> Vec<BindingDesc> {
    let mut b = vec![SURFACE_PROBE_BINDINGS[1], SURFACE_PROBE_BINDINGS[2]];
    b[0].binding = 0;
    b[1].binding = 1;
    b.extend(crate::shadow::gpu::lookup_bindings(2));
    b
}

/// Push constants of `surface_occlusion_probe.comp` (32 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct HairVisibilityProbePush {
    /// Unit vector toward the light, w unused.
    pub toward_light: [f32; 4],
    /// Number of points.
    pub count: u32,
    /// Padding to 32 bytes.
    pub pad: [u32; 3],
}

/// A GPU probe of `surface_hair_visibility` through built opacity maps.
pub struct HairVisibilityProbe {
    ctx: Arc<Context>,
}

impl HairVisibilityProbe {
    /// The probe (its pipeline is built per call, for the maps' look-up kind).
    pub fn new(ctx: &Arc<Context>) -> Self {
        Self { ctx: Arc::clone(ctx) }
    }

    /// The visibility at each `(point, normal)` through `maps` (left in
    /// `ComputeShaderReadSampledImage` by a finished submission), the light toward
    /// `toward_light`.
    pub fn run(
        &self,
        maps: &crate::shadow::gpu::OpacityMaps,
        points: &[(glam::Vec3, glam::Vec3)],
        toward_light: glam::Vec3,
    ) -> vk_core::Result<Vec<f32>> {
        let ctx = &self.ctx;
        if points.is_empty() {
            return Ok(Vec::new());
        }
        let pipeline = ComputePipeline::new(
            ctx,
            "hair visibility probe",
            crate::shaders::SURFACE_OCCLUSION_PROBE_COMP,
            &visibility_probe_bindings(),
            std::mem::size_of::<HairVisibilityProbePush>() as u32,
            &[maps.lookup_kind().spec_constant()],
        )?;
        let packed: Vec<[f32; 4]> = points
            .iter()
            .flat_map(|(p, n)| [p.extend(1.0).to_array(), n.extend(0.0).to_array()])
            .collect();
        let count = points.len() as u32;
        let push = HairVisibilityProbePush {
            toward_light: toward_light.extend(0.0).to_array(),
            count,
            pad: [0; 3],
        };
        run_probe(
            ctx,
            "visibility probe",
            &packed,
            u64::from(count) * 4,
            |cmd, input, output| {
                let mut resources = vec![Bound::Buffer(input), Bound::Buffer(output)];
                resources.extend(maps.lookup_bound());
                pipeline.dispatch_linear(cmd, &resources, bytemuck::bytes_of(&push), group_count(count, 64));
            },
        )
    }
}

/// Uploads `packed` as a probe's points, records `dispatch(cmd, points, results)` with a result
/// buffer of `result_bytes`, waits, and reads the results back.
fn run_probe<T: bytemuck::Pod>(
    ctx: &Arc<Context>,
    name: &str,
    packed: &[[f32; 4]],
    result_bytes: u64,
    dispatch: impl FnOnce(vk::CommandBuffer, vk::Buffer, vk::Buffer),
) -> vk_core::Result<Vec<T>> {
    let input = Buffer::from_slice(
        ctx,
        &format!("{name} points"),
        vk::BufferUsageFlags::STORAGE_BUFFER,
        packed,
    )?;
    let output = Buffer::new(
        ctx,
        &format!("{name} results"),
        result_bytes,
        vk::BufferUsageFlags::STORAGE_BUFFER | vk::BufferUsageFlags::TRANSFER_SRC,
        MemoryLocation::GpuOnly,
    )?;
    ctx.submit_and_wait(|cmd| {
        dispatch(cmd, input.raw(), output.raw());
        cmd_buffer_barrier(
            ctx,
            cmd,
            output.raw(),
            &[AccessType::ComputeShaderWrite],
            &[AccessType::TransferRead],
        );
        Ok(())
    })?;
    output.download()
}
