//! The render pass and the four graphics pipelines, one per stencil mode of
//! section 3.2's drawing order (mark holes, inside holes, outside holes,
//! ignore). The shaders are the GLSL in `shaders/`, compiled by build.rs.
//! See <https://registry.khronos.org/vulkan/specs/1.3/html/vkspec.html#renderpass>
//! and <https://registry.khronos.org/vulkan/specs/1.3/html/vkspec.html#fragops-stencil>.

use std::ffi::CStr;

use ash::vk;

use super::vk_err;

use super::gpu::Gpu;
use crate::RenderError;
use toonface_core::mesh::{Stencil, Vertex};

const VERTEX_SPV: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/face.vert.spv"));
const FRAGMENT_SPV: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/face.frag.spv"));

/// Push constants: pixels to clip space, `ndc = pos · scale + offset`.
#[derive(Debug, Clone, Copy)]
#[repr(C)]
pub struct Push {
    pub scale: [f32; 2],
    pub offset: [f32; 2],
}

impl Push {
    pub fn for_extent(extent: vk::Extent2D) -> Push {
        let (w, h) = (extent.width.max(1) as f32, extent.height.max(1) as f32);
        Push {
            scale: [2.0 / w, 2.0 / h],
            offset: [-1.0, -1.0],
        }
    }

    pub fn bytes(&self) -> [u8; 16] {
        let mut out = [0u8; 16];
        for (i, v) in [self.scale[0], self.scale[1], self.offset[0], self.offset[1]]
            .iter()
            .enumerate()
        {
            out[i * 4..i * 4 + 4].copy_from_slice(&v.to_le_bytes());
        }
        out
    }
}

/// The render pass, its layout and one pipeline per stencil mode, each in
/// two variants: blending (fringes, translucent colors) and not (opaque
/// fills, which then never read the framebuffer: cheaper on CPU drivers).
#[derive(Debug)]
pub struct Pipelines {
    pub render_pass: vk::RenderPass,
    /// The same pass keeping the colour image's contents outside the render
    /// area (for damage redraws); null with MSAA, whose samples are not
    /// kept. Compatible with `render_pass`, so the pipelines and
    /// framebuffers serve both.
    pub render_pass_keep: vk::RenderPass,
    pub layout: vk::PipelineLayout,
    /// Indexed by `stencil.index() * 2 + blend as usize`.
    pipelines: [vk::Pipeline; 2 * Stencil::ALL.len()],
    pub samples: vk::SampleCountFlags,
    pub color_format: vk::Format,
}

/// One vertex buffer of [`Vertex`]: position (2 × f32), then RGBA8.
const VERTEX_BINDINGS: [vk::VertexInputBindingDescription; 1] =
    [vk::VertexInputBindingDescription {
        binding: 0,
        stride: std::mem::size_of::<Vertex>() as u32,
        input_rate: vk::VertexInputRate::VERTEX,
    }];

const VERTEX_ATTRIBUTES: [vk::VertexInputAttributeDescription; 2] = [
    vk::VertexInputAttributeDescription {
        location: 0,
        binding: 0,
        format: vk::Format::R32G32_SFLOAT,
        offset: 0,
    },
    vk::VertexInputAttributeDescription {
        location: 1,
        binding: 0,
        format: vk::Format::R8G8B8A8_UNORM,
        offset: 8,
    },
];

/// Straight alpha "over": the frame stays opaque over an opaque clear.
const BLEND_OVER: vk::PipelineColorBlendAttachmentState = vk::PipelineColorBlendAttachmentState {
    blend_enable: vk::TRUE,
    src_color_blend_factor: vk::BlendFactor::SRC_ALPHA,
    dst_color_blend_factor: vk::BlendFactor::ONE_MINUS_SRC_ALPHA,
    color_blend_op: vk::BlendOp::ADD,
    src_alpha_blend_factor: vk::BlendFactor::ONE,
    dst_alpha_blend_factor: vk::BlendFactor::ONE_MINUS_SRC_ALPHA,
    alpha_blend_op: vk::BlendOp::ADD,
    color_write_mask: vk::ColorComponentFlags::RGBA,
};

/// Opaque fills never read the framebuffer.
const OPAQUE: vk::PipelineColorBlendAttachmentState = vk::PipelineColorBlendAttachmentState {
    blend_enable: vk::FALSE,
    src_color_blend_factor: vk::BlendFactor::ONE,
    dst_color_blend_factor: vk::BlendFactor::ZERO,
    color_blend_op: vk::BlendOp::ADD,
    src_alpha_blend_factor: vk::BlendFactor::ONE,
    dst_alpha_blend_factor: vk::BlendFactor::ZERO,
    alpha_blend_op: vk::BlendOp::ADD,
    color_write_mask: vk::ColorComponentFlags::RGBA,
};

/// The stencil test of each mode of section 3.2. Bit 0 marks holes, bit 1
/// the face: holes write bit 0, pupils draw where it is set, the face
/// polygon where it is not (and sets bit 1 there), polygons kept on the face
/// draw where either bit is set, the rest ignore it. Vulkan compares
/// `reference & compare_mask` with `stencil & compare_mask` and writes the
/// reference's bits under the write mask.
fn depth_stencil(mode: Stencil) -> vk::PipelineDepthStencilStateCreateInfo<'static> {
    use vk::{CompareOp as C, StencilOp as O};
    // (test, compare, reference, compare mask, pass op, write mask)
    let (test, compare, reference, compare_mask, pass, write) = match mode {
        Stencil::Mark => (true, C::ALWAYS, 1, 1, O::REPLACE, 1),
        Stencil::InsideHoles => (true, C::EQUAL, 1, 1, O::KEEP, 0),
        Stencil::OutsideHoles => (true, C::NOT_EQUAL, 3, 1, O::REPLACE, 2),
        Stencil::InsideFace => (true, C::NOT_EQUAL, 0, 3, O::KEEP, 0),
        Stencil::Ignore => (false, C::ALWAYS, 0, 0, O::KEEP, 0),
    };
    let s = vk::StencilOpState {
        fail_op: vk::StencilOp::KEEP,
        pass_op: pass,
        depth_fail_op: vk::StencilOp::KEEP,
        compare_op: compare,
        compare_mask,
        write_mask: write,
        reference,
    };
    vk::PipelineDepthStencilStateCreateInfo::default()
        .depth_test_enable(false)
        .depth_write_enable(false)
        .stencil_test_enable(test)
        .front(s)
        .back(s)
}

/// The attachments: colour (multisampled when MSAA, then resolved into a
/// third), and stencil.
/// With `keep`, the colour image holds the last frame (in `final_layout`),
/// and what lies outside the render area is kept.
fn attachments(
    gpu: &Gpu,
    color_format: vk::Format,
    final_layout: vk::ImageLayout,
    samples: vk::SampleCountFlags,
    keep: bool,
) -> Vec<vk::AttachmentDescription> {
    let msaa = samples != vk::SampleCountFlags::TYPE_1;
    let (color_store, color_final) = if msaa {
        (
            vk::AttachmentStoreOp::DONT_CARE,
            vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
        )
    } else {
        (vk::AttachmentStoreOp::STORE, final_layout)
    };
    // The clear covers only the render area; coming from the last
    // frame's layout (not UNDEFINED) keeps the pixels outside it.
    let color_initial = if keep && !msaa {
        final_layout
    } else {
        vk::ImageLayout::UNDEFINED
    };
    let mut attachments = vec![
        vk::AttachmentDescription::default()
            .format(color_format)
            .samples(samples)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .store_op(color_store)
            .initial_layout(color_initial)
            .final_layout(color_final),
        // Both aspects are cleared (cheaper on lavapipe than clearing
        // stencil alone) and neither is kept.
        vk::AttachmentDescription::default()
            .format(gpu.stencil_format)
            .samples(samples)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .store_op(vk::AttachmentStoreOp::DONT_CARE)
            .stencil_load_op(vk::AttachmentLoadOp::CLEAR)
            .stencil_store_op(vk::AttachmentStoreOp::DONT_CARE)
            .initial_layout(vk::ImageLayout::UNDEFINED)
            .final_layout(vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL),
    ];
    if msaa {
        attachments.push(
            vk::AttachmentDescription::default()
                .format(color_format)
                .samples(vk::SampleCountFlags::TYPE_1)
                .load_op(vk::AttachmentLoadOp::DONT_CARE)
                .store_op(vk::AttachmentStoreOp::STORE)
                .initial_layout(vk::ImageLayout::UNDEFINED)
                .final_layout(final_layout),
        );
    }
    attachments
}

/// Earlier work (an acquire, a previous frame) before we write; our writes
/// before a copy, a host read (readback) or presentation.
fn dependencies() -> [vk::SubpassDependency; 2] {
    let before = vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT
        | vk::PipelineStageFlags::EARLY_FRAGMENT_TESTS;
    [
        vk::SubpassDependency::default()
            .src_subpass(vk::SUBPASS_EXTERNAL)
            .dst_subpass(0)
            .src_stage_mask(before)
            .dst_stage_mask(before)
            .dst_access_mask(
                vk::AccessFlags::COLOR_ATTACHMENT_WRITE
                    | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_WRITE,
            ),
        vk::SubpassDependency::default()
            .src_subpass(0)
            .dst_subpass(vk::SUBPASS_EXTERNAL)
            .src_stage_mask(vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT)
            .dst_stage_mask(vk::PipelineStageFlags::TRANSFER | vk::PipelineStageFlags::HOST)
            .src_access_mask(vk::AccessFlags::COLOR_ATTACHMENT_WRITE)
            .dst_access_mask(vk::AccessFlags::TRANSFER_READ | vk::AccessFlags::HOST_READ),
    ]
}

/// The one-subpass render pass.
/// <https://registry.khronos.org/vulkan/specs/1.3/html/vkspec.html#vkCreateRenderPass>
fn create_render_pass(
    gpu: &Gpu,
    color_format: vk::Format,
    final_layout: vk::ImageLayout,
    samples: vk::SampleCountFlags,
    keep: bool,
) -> Result<vk::RenderPass, RenderError> {
    let attachments = attachments(gpu, color_format, final_layout, samples, keep);
    let color_ref = [vk::AttachmentReference {
        attachment: 0,
        layout: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
    }];
    let stencil_ref = vk::AttachmentReference {
        attachment: 1,
        layout: vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL,
    };
    let resolve_ref = [vk::AttachmentReference {
        attachment: 2,
        layout: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
    }];
    let mut subpass = vk::SubpassDescription::default()
        .pipeline_bind_point(vk::PipelineBindPoint::GRAPHICS)
        .color_attachments(&color_ref)
        .depth_stencil_attachment(&stencil_ref);
    if samples != vk::SampleCountFlags::TYPE_1 {
        subpass = subpass.resolve_attachments(&resolve_ref);
    }
    let subpasses = [subpass];
    let dependencies = dependencies();
    let info = vk::RenderPassCreateInfo::default()
        .attachments(&attachments)
        .subpasses(&subpasses)
        .dependencies(&dependencies);
    // SAFETY: the create info and its arrays live until the call returns.
    unsafe { gpu.device.create_render_pass(&info, None) }
        .map_err(vk_err("creating the render pass"))
}

/// The layout: one 16-byte push constant ([`Push`]) for the vertex stage.
fn create_layout(gpu: &Gpu) -> Result<vk::PipelineLayout, RenderError> {
    let ranges = [vk::PushConstantRange {
        stage_flags: vk::ShaderStageFlags::VERTEX,
        offset: 0,
        size: 16,
    }];
    let info = vk::PipelineLayoutCreateInfo::default().push_constant_ranges(&ranges);
    // SAFETY: the create info lives until the call returns.
    unsafe { gpu.device.create_pipeline_layout(&info, None) }
        .map_err(vk_err("creating the pipeline layout"))
}

pub(crate) fn shader(gpu: &Gpu, spv: &[u8]) -> Result<vk::ShaderModule, RenderError> {
    let words: Vec<u32> = spv
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    let info = vk::ShaderModuleCreateInfo::default().code(&words);
    // SAFETY: the words are SPIR-V validated by naga at build time.
    unsafe { gpu.device.create_shader_module(&info, None) }
        .map_err(vk_err("creating a shader module"))
}

impl Pipelines {
    /// `final_layout` is the color image's layout after the pass:
    /// TRANSFER_SRC_OPTIMAL for reading back, PRESENT_SRC_KHR for a window.
    pub fn new(
        gpu: &Gpu,
        color_format: vk::Format,
        final_layout: vk::ImageLayout,
        samples: vk::SampleCountFlags,
    ) -> Result<Pipelines, RenderError> {
        let render_pass = create_render_pass(gpu, color_format, final_layout, samples, false)?;
        let mut p = Pipelines {
            render_pass,
            render_pass_keep: vk::RenderPass::null(),
            layout: vk::PipelineLayout::null(),
            pipelines: [vk::Pipeline::null(); 2 * Stencil::ALL.len()],
            samples,
            color_format,
        };
        // On failure, destroy what was made (null handles are ignored).
        let msaa = samples != vk::SampleCountFlags::TYPE_1;
        let made = (if msaa {
            Ok(vk::RenderPass::null())
        } else {
            create_render_pass(gpu, color_format, final_layout, samples, true)
        })
        .map(|keep| p.render_pass_keep = keep)
        .and_then(|()| create_layout(gpu))
        .map(|layout| p.layout = layout)
        .and_then(|()| p.create_pipelines(gpu));
        if let Err(e) = made {
            p.destroy(gpu);
            return Err(e);
        }
        Ok(p)
    }

    /// One pipeline per stencil mode and blending, in [`Stencil::ALL`]'s
    /// order, opaque before blending.
    fn create_pipelines(&mut self, gpu: &Gpu) -> Result<(), RenderError> {
        let vert = shader(gpu, VERTEX_SPV)?;
        let frag = shader(gpu, FRAGMENT_SPV).inspect_err(|_| {
            // SAFETY: an unused module.
            unsafe { gpu.device.destroy_shader_module(vert, None) };
        })?;
        let result = self.create_with(gpu, vert, frag);
        // SAFETY: pipelines keep no reference to their shader modules.
        unsafe {
            gpu.device.destroy_shader_module(vert, None);
            gpu.device.destroy_shader_module(frag, None);
        }
        for (slot, p) in self.pipelines.iter_mut().zip(result?) {
            *slot = p;
        }
        Ok(())
    }

    fn create_with(
        &self,
        gpu: &Gpu,
        vert: vk::ShaderModule,
        frag: vk::ShaderModule,
    ) -> Result<Vec<vk::Pipeline>, RenderError> {
        let entry: &CStr = c"main";
        let stages = [
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::VERTEX)
                .module(vert)
                .name(entry),
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::FRAGMENT)
                .module(frag)
                .name(entry),
        ];
        let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
            .vertex_binding_descriptions(&VERTEX_BINDINGS)
            .vertex_attribute_descriptions(&VERTEX_ATTRIBUTES);
        let assembly = vk::PipelineInputAssemblyStateCreateInfo::default()
            .topology(vk::PrimitiveTopology::TRIANGLE_LIST);
        let viewport = vk::PipelineViewportStateCreateInfo::default()
            .viewport_count(1)
            .scissor_count(1);
        let raster = vk::PipelineRasterizationStateCreateInfo::default()
            .polygon_mode(vk::PolygonMode::FILL)
            .cull_mode(vk::CullModeFlags::NONE)
            .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
            .line_width(1.0);
        let multisample =
            vk::PipelineMultisampleStateCreateInfo::default().rasterization_samples(self.samples);
        let blend_attachments = [BLEND_OVER];
        let blend =
            vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend_attachments);
        let opaque_attachments = [OPAQUE];
        let opaque =
            vk::PipelineColorBlendStateCreateInfo::default().attachments(&opaque_attachments);
        let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
        let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
        let states = Stencil::ALL.map(depth_stencil);
        let infos: Vec<vk::GraphicsPipelineCreateInfo> = states
            .iter()
            .flat_map(|ds| [(ds, &opaque), (ds, &blend)])
            .map(|(ds, blend)| {
                vk::GraphicsPipelineCreateInfo::default()
                    .stages(&stages)
                    .vertex_input_state(&vertex_input)
                    .input_assembly_state(&assembly)
                    .viewport_state(&viewport)
                    .rasterization_state(&raster)
                    .multisample_state(&multisample)
                    .depth_stencil_state(ds)
                    .color_blend_state(blend)
                    .dynamic_state(&dynamic)
                    .layout(self.layout)
                    .render_pass(self.render_pass)
                    .subpass(0)
            })
            .collect();
        // SAFETY: all state structs live until the call returns.
        let result = unsafe {
            gpu.device
                .create_graphics_pipelines(vk::PipelineCache::null(), &infos, None)
        };
        result.map_err(|(partial, result)| {
            for p in partial {
                // SAFETY: never used.
                unsafe { gpu.device.destroy_pipeline(p, None) };
            }
            RenderError::Vulkan {
                what: "creating the pipelines",
                result,
            }
        })
    }

    pub fn for_mode(&self, mode: Stencil, blend: bool) -> vk::Pipeline {
        self.pipelines[mode.index() * 2 + blend as usize]
    }

    /// Destroys in reverse creation order; safe to call on a partial value.
    pub fn destroy(&mut self, gpu: &Gpu) {
        // SAFETY: the owner guarantees the device no longer uses these; null
        // handles are ignored by Vulkan.
        unsafe {
            for p in self.pipelines.iter().rev() {
                gpu.device.destroy_pipeline(*p, None);
            }
            gpu.device.destroy_pipeline_layout(self.layout, None);
            gpu.device.destroy_render_pass(self.render_pass_keep, None);
            gpu.device.destroy_render_pass(self.render_pass, None);
        }
        self.render_pass_keep = vk::RenderPass::null();
        self.pipelines = [vk::Pipeline::null(); 2 * Stencil::ALL.len()];
        self.layout = vk::PipelineLayout::null();
        self.render_pass = vk::RenderPass::null();
    }
}
