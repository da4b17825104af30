//! Compute and graphics pipelines over one push-descriptor set, so recording a pass is "bind,
//! push the resources, push constants, dispatch/draw" with no descriptor pools to manage.
//! Each pipeline lists its bindings once as [`BindingDesc`] (number, kind and the GLSL variable
//! name); [`crate::reflect::check_bindings`] verifies them against the SPIR-V in tests.

use crate::error::{Result, VkError, VkResultExt};
use crate::Context;
use ash::vk;
use std::sync::Arc;

/// What sits at a binding.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DescriptorKind {
    /// `buffer` block (std430).
    StorageBuffer,
    /// `uniform` block (std140).
    UniformBuffer,
    /// `image2D` etc.
    StorageImage,
    /// `sampler2D` etc.
    CombinedImageSampler,
}

impl DescriptorKind {
    /// The Vulkan descriptor type.
    pub const fn vk(self) -> vk::DescriptorType {
        match self {
            Self::StorageBuffer => vk::DescriptorType::STORAGE_BUFFER,
            Self::UniformBuffer => vk::DescriptorType::UNIFORM_BUFFER,
            Self::StorageImage => vk::DescriptorType::STORAGE_IMAGE,
            Self::CombinedImageSampler => vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
        }
    }
}

/// One binding of set 0, as the Rust side declares it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BindingDesc {
    /// `layout(binding = N)`.
    pub binding: u32,
    /// Descriptor kind.
    pub kind: DescriptorKind,
    /// GLSL instance/variable name (checked against the SPIR-V by reflection tests).
    pub name: &'static str,
}

/// A resource bound at record time, in the order of the pipeline's [`BindingDesc`]s.
#[derive(Debug, Clone, Copy)]
pub enum Bound {
    /// A whole buffer.
    Buffer(vk::Buffer),
    /// A storage image view in GENERAL layout.
    StorageImage(vk::ImageView),
    /// A sampled view in SHADER_READ_ONLY_OPTIMAL with its sampler.
    Sampled(vk::ImageView, vk::Sampler),
}

/// Descriptor set layout (push) + pipeline layout.
pub struct PipelineLayout {
    ctx: Arc<Context>,
    set_layout: vk::DescriptorSetLayout,
    layout: vk::PipelineLayout,
    bindings: Vec<BindingDesc>,
    push_size: u32,
    push_stages: vk::ShaderStageFlags,
}

impl PipelineLayout {
    /// Creates the layout for `bindings` visible to `stages` and `push_size` bytes of push
    /// constants.
    pub fn new(
        ctx: &Arc<Context>,
        name: &str,
        bindings: &[BindingDesc],
        push_size: u32,
        stages: vk::ShaderStageFlags,
    ) -> Result<Self> {
        if push_size > ctx.info().max_push_constants_size {
            return Err(VkError::Usage(format!(
                "{name}: {push_size} bytes of push constants exceed the device's {}",
                ctx.info().max_push_constants_size
            )));
        }
        let vk_bindings: Vec<_> = bindings
            .iter()
            .map(|b| {
                vk::DescriptorSetLayoutBinding::default()
                    .binding(b.binding)
                    .descriptor_type(b.kind.vk())
                    .descriptor_count(1)
                    .stage_flags(stages)
            })
            .collect();
        let info = vk::DescriptorSetLayoutCreateInfo::default()
            .flags(vk::DescriptorSetLayoutCreateFlags::PUSH_DESCRIPTOR_KHR)
            .bindings(&vk_bindings);
        // SAFETY: valid create info.
        let set_layout = unsafe { ctx.device().create_descriptor_set_layout(&info, None) }
            .ctx("vkCreateDescriptorSetLayout")?;
        let ranges = [vk::PushConstantRange::default()
            .stage_flags(stages)
            .offset(0)
            .size(push_size)];
        let set_layouts = [set_layout];
        let mut info = vk::PipelineLayoutCreateInfo::default().set_layouts(&set_layouts);
        if push_size > 0 {
            info = info.push_constant_ranges(&ranges);
        }
        // SAFETY: valid create info.
        let layout = match unsafe { ctx.device().create_pipeline_layout(&info, None) } {
            Ok(l) => l,
            Err(result) => {
                // SAFETY: unused set layout.
                unsafe { ctx.device().destroy_descriptor_set_layout(set_layout, None) };
                return Err(VkError::Call {
                    call: "vkCreatePipelineLayout",
                    result,
                });
            }
        };
        ctx.set_name(set_layout, &format!("{name} set layout"));
        ctx.set_name(layout, &format!("{name} layout"));
        Ok(Self {
            ctx: Arc::clone(ctx),
            set_layout,
            layout,
            bindings: bindings.to_vec(),
            push_size,
            push_stages: stages,
        })
    }

    /// The raw pipeline layout.
    pub fn raw(&self) -> vk::PipelineLayout {
        self.layout
    }

    /// Pushes `resources` (one per binding, in declaration order) and `push` constants.
    pub fn push(
        &self,
        cmd: vk::CommandBuffer,
        bind_point: vk::PipelineBindPoint,
        resources: &[Bound],
        push: &[u8],
    ) {
        assert_eq!(
            resources.len(),
            self.bindings.len(),
            "one resource per declared binding"
        );
        assert_eq!(push.len() as u32, self.push_size, "push constant size");
        let mut buffer_infos = Vec::with_capacity(resources.len());
        let mut image_infos = Vec::with_capacity(resources.len());
        for r in resources {
            match *r {
                Bound::Buffer(b) => buffer_infos.push([vk::DescriptorBufferInfo::default()
                    .buffer(b)
                    .offset(0)
                    .range(vk::WHOLE_SIZE)]),
                Bound::StorageImage(v) => image_infos.push([vk::DescriptorImageInfo::default()
                    .image_view(v)
                    .image_layout(vk::ImageLayout::GENERAL)]),
                Bound::Sampled(v, s) => image_infos.push([vk::DescriptorImageInfo::default()
                    .image_view(v)
                    .sampler(s)
                    .image_layout(vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL)]),
            }
        }
        let (mut bi, mut ii) = (0, 0);
        let writes: Vec<_> = self
            .bindings
            .iter()
            .zip(resources)
            .map(|(b, r)| {
                let w = vk::WriteDescriptorSet::default()
                    .dst_binding(b.binding)
                    .descriptor_type(b.kind.vk());
                match r {
                    Bound::Buffer(_) => {
                        bi += 1;
                        w.buffer_info(&buffer_infos[bi - 1])
                    }
                    _ => {
                        ii += 1;
                        w.image_info(&image_infos[ii - 1])
                    }
                }
            })
            .collect();
        // SAFETY: cmd is recording with a pipeline of this layout bound; the infos outlive the call.
        unsafe {
            if !writes.is_empty() {
                self.ctx
                    .push_descriptor()
                    .cmd_push_descriptor_set(cmd, bind_point, self.layout, 0, &writes);
            }
            if !push.is_empty() {
                self.ctx
                    .device()
                    .cmd_push_constants(cmd, self.layout, self.push_stages, 0, push);
            }
        }
    }
}

impl Drop for PipelineLayout {
    fn drop(&mut self) {
        // SAFETY: owners drop pipelines only after the GPU finished using them.
        unsafe {
            self.ctx.device().destroy_pipeline_layout(self.layout, None);
            self.ctx
                .device()
                .destroy_descriptor_set_layout(self.set_layout, None);
        }
    }
}

/// A shader module that lives only for pipeline creation.
struct TempModule<'a> {
    ctx: &'a Context,
    module: vk::ShaderModule,
}

impl<'a> TempModule<'a> {
    fn new(ctx: &'a Context, spirv: &[u32]) -> Result<Self> {
        let info = vk::ShaderModuleCreateInfo::default().code(spirv);
        // SAFETY: the SPIR-V comes from shaderc and is valid.
        let module = unsafe { ctx.device().create_shader_module(&info, None) }.ctx("vkCreateShaderModule")?;
        Ok(Self { ctx, module })
    }
}

impl Drop for TempModule<'_> {
    fn drop(&mut self) {
        // SAFETY: modules may be destroyed once the pipelines using them are created.
        unsafe { self.ctx.device().destroy_shader_module(self.module, None) };
    }
}

/// Specialization constants: `(constant_id, u32 value)` pairs (floats via `f32::to_bits`).
fn specialization(constants: &[(u32, u32)]) -> (Vec<vk::SpecializationMapEntry>, Vec<u8>) {
    let entries = constants
        .iter()
        .enumerate()
        .map(|(i, (id, _))| {
            vk::SpecializationMapEntry::default()
                .constant_id(*id)
                .offset(4 * i as u32)
                .size(4)
        })
        .collect();
    let data = constants.iter().flat_map(|(_, v)| v.to_ne_bytes()).collect();
    (entries, data)
}

/// A compute pipeline and its layout.
pub struct ComputePipeline {
    layout: PipelineLayout,
    pipeline: vk::Pipeline,
    name: String,
}

impl ComputePipeline {
    /// Builds the pipeline from SPIR-V with `bindings`, `push_size` bytes of push constants and
    /// specialization constants.
    pub fn new(
        ctx: &Arc<Context>,
        name: &str,
        spirv: &[u32],
        bindings: &[BindingDesc],
        push_size: u32,
        spec: &[(u32, u32)],
    ) -> Result<Self> {
        let layout = PipelineLayout::new(ctx, name, bindings, push_size, vk::ShaderStageFlags::COMPUTE)?;
        let module = TempModule::new(ctx, spirv)?;
        let (entries, data) = specialization(spec);
        let spec_info = vk::SpecializationInfo::default()
            .map_entries(&entries)
            .data(&data);
        let stage = vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::COMPUTE)
            .module(module.module)
            .name(c"main")
            .specialization_info(&spec_info);
        let info = [vk::ComputePipelineCreateInfo::default()
            .stage(stage)
            .layout(layout.raw())];
        // SAFETY: valid create info referencing live module and layout.
        let pipeline = unsafe {
            ctx.device()
                .create_compute_pipelines(vk::PipelineCache::null(), &info, None)
        }
        .map_err(|(_, result)| VkError::Call {
            call: "vkCreateComputePipelines",
            result,
        })?[0];
        ctx.set_name(pipeline, name);
        Ok(Self {
            layout,
            pipeline,
            name: name.to_string(),
        })
    }

    /// Binds the pipeline, pushes `resources` and `push`, and dispatches `groups`.
    pub fn dispatch(&self, cmd: vk::CommandBuffer, resources: &[Bound], push: &[u8], groups: [u32; 3]) {
        let device = self.layout.ctx.device();
        // SAFETY: cmd is recording outside a render pass.
        unsafe { device.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, self.pipeline) };
        self.layout
            .push(cmd, vk::PipelineBindPoint::COMPUTE, resources, push);
        if groups.iter().all(|&g| g > 0) {
            // SAFETY: pipeline and descriptors bound above.
            unsafe { device.cmd_dispatch(cmd, groups[0], groups[1], groups[2]) };
        }
    }

    /// [`Self::dispatch`] of a one-dimensional job of `groups` workgroups, laid out by
    /// [`crate::dispatch_grid`] so that no dimension passes the 65,535 every device allows;
    /// the shader takes its index from `shaders/common/dispatch.glsl`. A job past 65,535^2
    /// groups (more than a `u32` count of items in groups of two or more) is cut to that.
    pub fn dispatch_linear(&self, cmd: vk::CommandBuffer, resources: &[Bound], push: &[u8], groups: u32) {
        let m = crate::MAX_GROUPS_PER_DIMENSION;
        let grid = crate::dispatch_grid(groups).unwrap_or([m, m, 1]);
        self.dispatch(cmd, resources, push, grid);
    }

    /// The debug name.
    pub fn name(&self) -> &str {
        &self.name
    }
}

impl Drop for ComputePipeline {
    fn drop(&mut self) {
        // SAFETY: the GPU no longer uses the pipeline (owner contract).
        unsafe { self.layout.ctx.device().destroy_pipeline(self.pipeline, None) };
    }
}

/// How a colour attachment blends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Blend {
    /// Overwrite.
    Opaque,
    /// `dst + src` on all channels (the opacity maps' accumulation).
    Additive,
    /// Premultiplied-alpha "over".
    PremultipliedOver,
    /// Not written (write mask 0): a pass in the scope that writes storage instead.
    NoWrite,
}

/// Everything a graphics pipeline needs (dynamic rendering, dynamic viewport and scissor).
pub struct GraphicsPipelineDesc<'a> {
    /// Debug name.
    pub name: &'a str,
    /// Vertex shader SPIR-V.
    pub vertex: &'a [u32],
    /// Fragment shader SPIR-V.
    pub fragment: &'a [u32],
    /// Descriptor bindings (visible to both stages).
    pub bindings: &'a [BindingDesc],
    /// Push-constant bytes (both stages).
    pub push_size: u32,
    /// Vertex buffer bindings.
    pub vertex_bindings: &'a [vk::VertexInputBindingDescription],
    /// Vertex attributes.
    pub vertex_attributes: &'a [vk::VertexInputAttributeDescription],
    /// Primitive topology.
    pub topology: vk::PrimitiveTopology,
    /// Primitive restart (for strips separated by 0xFFFFFFFF indices).
    pub primitive_restart: bool,
    /// Colour attachment formats, one blend mode each.
    pub color: &'a [(vk::Format, Blend)],
    /// Depth format, if any.
    pub depth_format: Option<vk::Format>,
    /// Depth test (LESS_OR_EQUAL).
    pub depth_test: bool,
    /// Depth writes.
    pub depth_write: bool,
    /// Face culling.
    pub cull: vk::CullModeFlags,
    /// Specialization constants for both stages.
    pub spec: &'a [(u32, u32)],
}

/// A graphics pipeline and its layout.
pub struct GraphicsPipeline {
    layout: PipelineLayout,
    pipeline: vk::Pipeline,
}

impl GraphicsPipeline {
    /// Builds the pipeline.
    pub fn new(ctx: &Arc<Context>, desc: &GraphicsPipelineDesc<'_>) -> Result<Self> {
        let stages_flags = vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT;
        let layout = PipelineLayout::new(ctx, desc.name, desc.bindings, desc.push_size, stages_flags)?;
        let vs = TempModule::new(ctx, desc.vertex)?;
        let fs = TempModule::new(ctx, desc.fragment)?;
        let (entries, data) = specialization(desc.spec);
        let spec_info = vk::SpecializationInfo::default()
            .map_entries(&entries)
            .data(&data);
        let stages = [
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::VERTEX)
                .module(vs.module)
                .name(c"main")
                .specialization_info(&spec_info),
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::FRAGMENT)
                .module(fs.module)
                .name(c"main")
                .specialization_info(&spec_info),
        ];
        let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
            .vertex_binding_descriptions(desc.vertex_bindings)
            .vertex_attribute_descriptions(desc.vertex_attributes);
        let input_assembly = vk::PipelineInputAssemblyStateCreateInfo::default()
            .topology(desc.topology)
            .primitive_restart_enable(desc.primitive_restart);
        let viewport = vk::PipelineViewportStateCreateInfo::default()
            .viewport_count(1)
            .scissor_count(1);
        let raster = vk::PipelineRasterizationStateCreateInfo::default()
            .polygon_mode(vk::PolygonMode::FILL)
            .cull_mode(desc.cull)
            .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
            .line_width(1.0);
        let multisample = vk::PipelineMultisampleStateCreateInfo::default()
            .rasterization_samples(vk::SampleCountFlags::TYPE_1);
        let depth = vk::PipelineDepthStencilStateCreateInfo::default()
            .depth_test_enable(desc.depth_test)
            .depth_write_enable(desc.depth_write)
            .depth_compare_op(vk::CompareOp::LESS_OR_EQUAL);
        let attachments: Vec<_> = desc
            .color
            .iter()
            .map(|(_, blend)| {
                let a = vk::PipelineColorBlendAttachmentState::default()
                    .color_write_mask(vk::ColorComponentFlags::RGBA);
                match blend {
                    Blend::Opaque => a,
                    Blend::NoWrite => a.color_write_mask(vk::ColorComponentFlags::empty()),
                    Blend::Additive => a
                        .blend_enable(true)
                        .src_color_blend_factor(vk::BlendFactor::ONE)
                        .dst_color_blend_factor(vk::BlendFactor::ONE)
                        .color_blend_op(vk::BlendOp::ADD)
                        .src_alpha_blend_factor(vk::BlendFactor::ONE)
                        .dst_alpha_blend_factor(vk::BlendFactor::ONE)
                        .alpha_blend_op(vk::BlendOp::ADD),
                    Blend::PremultipliedOver => a
                        .blend_enable(true)
                        .src_color_blend_factor(vk::BlendFactor::ONE)
                        .dst_color_blend_factor(vk::BlendFactor::ONE_MINUS_SRC_ALPHA)
                        .color_blend_op(vk::BlendOp::ADD)
                        .src_alpha_blend_factor(vk::BlendFactor::ONE)
                        .dst_alpha_blend_factor(vk::BlendFactor::ONE_MINUS_SRC_ALPHA)
                        .alpha_blend_op(vk::BlendOp::ADD),
                }
            })
            .collect();
        let blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(&attachments);
        let mut dynamic_states = vec![vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
        if matches!(
            desc.topology,
            vk::PrimitiveTopology::LINE_LIST | vk::PrimitiveTopology::LINE_STRIP
        ) {
            dynamic_states.push(vk::DynamicState::LINE_WIDTH);
        }
        let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
        let formats: Vec<_> = desc.color.iter().map(|(f, _)| *f).collect();
        let mut rendering = vk::PipelineRenderingCreateInfo::default().color_attachment_formats(&formats);
        if let Some(d) = desc.depth_format {
            rendering = rendering.depth_attachment_format(d);
        }
        let info = [vk::GraphicsPipelineCreateInfo::default()
            .push_next(&mut rendering)
            .stages(&stages)
            .vertex_input_state(&vertex_input)
            .input_assembly_state(&input_assembly)
            .viewport_state(&viewport)
            .rasterization_state(&raster)
            .multisample_state(&multisample)
            .depth_stencil_state(&depth)
            .color_blend_state(&blend)
            .dynamic_state(&dynamic)
            .layout(layout.raw())];
        // SAFETY: every pointer refers to locals alive for the call.
        let pipeline = unsafe {
            ctx.device()
                .create_graphics_pipelines(vk::PipelineCache::null(), &info, None)
        }
        .map_err(|(_, result)| VkError::Call {
            call: "vkCreateGraphicsPipelines",
            result,
        })?[0];
        ctx.set_name(pipeline, desc.name);
        Ok(Self { layout, pipeline })
    }

    /// Binds the pipeline and pushes resources and constants (inside dynamic rendering).
    pub fn bind(&self, cmd: vk::CommandBuffer, resources: &[Bound], push: &[u8]) {
        // SAFETY: cmd is recording.
        unsafe {
            self.layout
                .ctx
                .device()
                .cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline)
        };
        self.layout
            .push(cmd, vk::PipelineBindPoint::GRAPHICS, resources, push);
    }
}

impl Drop for GraphicsPipeline {
    fn drop(&mut self) {
        // SAFETY: the GPU no longer uses the pipeline (owner contract).
        unsafe { self.layout.ctx.device().destroy_pipeline(self.pipeline, None) };
    }
}

/// A sampler that destroys itself.
pub struct Sampler {
    ctx: Arc<Context>,
    raw: vk::Sampler,
}

impl Sampler {
    /// Bilinear, clamp-to-edge, no anisotropy (anisotropy has crashed llvmpipe's compiler),
    /// unnormalised off: the lookup tables use texel centres at (i + 0.5) / n.
    pub fn linear_clamp(ctx: &Arc<Context>, name: &str) -> Result<Self> {
        Self::clamp_to_edge(ctx, name, vk::Filter::LINEAR)
    }

    /// Nearest, clamp-to-edge, no anisotropy: render targets read texel by texel.
    pub fn nearest_clamp(ctx: &Arc<Context>, name: &str) -> Result<Self> {
        Self::clamp_to_edge(ctx, name, vk::Filter::NEAREST)
    }

    fn clamp_to_edge(ctx: &Arc<Context>, name: &str, filter: vk::Filter) -> Result<Self> {
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(filter)
            .min_filter(filter)
            .mipmap_mode(vk::SamplerMipmapMode::NEAREST)
            .address_mode_u(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .anisotropy_enable(false)
            .max_lod(0.0);
        // SAFETY: valid create info.
        let raw = unsafe { ctx.device().create_sampler(&info, None) }.ctx("vkCreateSampler")?;
        ctx.set_name(raw, name);
        Ok(Self {
            ctx: Arc::clone(ctx),
            raw,
        })
    }

    /// Bilinear, clamp-to-border with transparent black (0 outside the image), no anisotropy,
    /// normalised coordinates: the opacity maps, where "outside the map" means "no hair".
    pub fn linear_border(ctx: &Arc<Context>, name: &str) -> Result<Self> {
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(vk::Filter::LINEAR)
            .min_filter(vk::Filter::LINEAR)
            .mipmap_mode(vk::SamplerMipmapMode::NEAREST)
            .address_mode_u(vk::SamplerAddressMode::CLAMP_TO_BORDER)
            .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_BORDER)
            .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_BORDER)
            .border_color(vk::BorderColor::FLOAT_TRANSPARENT_BLACK)
            .anisotropy_enable(false)
            .max_lod(0.0);
        // SAFETY: valid create info.
        let raw = unsafe { ctx.device().create_sampler(&info, None) }.ctx("vkCreateSampler")?;
        ctx.set_name(raw, name);
        Ok(Self {
            ctx: Arc::clone(ctx),
            raw,
        })
    }

    /// Takes ownership of `raw`, made on `ctx`'s device (destroyed on drop).
    pub(crate) fn from_raw(ctx: &Arc<Context>, raw: vk::Sampler) -> Self {
        Self {
            ctx: Arc::clone(ctx),
            raw,
        }
    }

    /// The raw handle.
    pub fn raw(&self) -> vk::Sampler {
        self.raw
    }
}

impl Drop for Sampler {
    fn drop(&mut self) {
        // SAFETY: the GPU no longer uses the sampler (owner contract).
        unsafe { self.ctx.device().destroy_sampler(self.raw, None) };
    }
}
