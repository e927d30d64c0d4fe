//! The render pass and the four graphics pipelines, one per stencil mode of
//! section 3.2's drawing order (mark holes, inside holes, outside holes,
//! ignore). The shaders are the GLSL in `shaders/`, compiled by build.rs.
//! See <https://registry.khronos.org/vulkan/specs/1.3/html/vkspec.html#renderpass>
//! and <https://registry.khronos.org/vulkan/specs/1.3/html/vkspec.html#fragops-stencil>.

use std::ffi::CStr;

use ash::vk;

use super::vk_err;

use super::gpu::Gpu;
use crate::mesh::{Stencil, Vertex};
use crate::render::RenderError;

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
    pub layout: vk::PipelineLayout,
    /// Indexed by [`mode_index`]`(stencil) * 2 + blend as usize`.
    pipelines: [vk::Pipeline; 8],
    pub samples: vk::SampleCountFlags,
    pub color_format: vk::Format,
}

fn shader(gpu: &Gpu, spv: &[u8]) -> Result<vk::ShaderModule, RenderError> {
    let words: Vec<u32> = spv
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    let info = vk::ShaderModuleCreateInfo::default().code(&words);
    // SAFETY: the words are SPIR-V validated by naga at build time.
    unsafe { gpu.device.create_shader_module(&info, None) }
        .map_err(vk_err("creating a shader module"))
}

/// The order pipelines are created in: the stencil modes of section 3.2.
pub fn mode_index(mode: Stencil) -> usize {
    match mode {
        Stencil::Mark => 0,
        Stencil::InsideHoles => 1,
        Stencil::OutsideHoles => 2,
        Stencil::Ignore => 3,
    }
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
        let msaa = samples != vk::SampleCountFlags::TYPE_1;
        let mut attachments = vec![
            // 0: color (multisampled when MSAA, then resolved into 2).
            vk::AttachmentDescription::default()
                .format(color_format)
                .samples(samples)
                .load_op(vk::AttachmentLoadOp::CLEAR)
                .store_op(if msaa {
                    vk::AttachmentStoreOp::DONT_CARE
                } else {
                    vk::AttachmentStoreOp::STORE
                })
                .initial_layout(vk::ImageLayout::UNDEFINED)
                .final_layout(if msaa {
                    vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL
                } else {
                    final_layout
                }),
            // 1: stencil. Both aspects are cleared (cheaper on lavapipe than
            // clearing stencil alone) and neither is kept.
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
        if msaa {
            subpass = subpass.resolve_attachments(&resolve_ref);
        }
        let subpasses = [subpass];
        let dependencies = [
            // Earlier work (an acquire, a previous frame) before we write.
            vk::SubpassDependency::default()
                .src_subpass(vk::SUBPASS_EXTERNAL)
                .dst_subpass(0)
                .src_stage_mask(
                    vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT
                        | vk::PipelineStageFlags::EARLY_FRAGMENT_TESTS,
                )
                .dst_stage_mask(
                    vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT
                        | vk::PipelineStageFlags::EARLY_FRAGMENT_TESTS,
                )
                .dst_access_mask(
                    vk::AccessFlags::COLOR_ATTACHMENT_WRITE
                        | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_WRITE,
                ),
            // Our writes before a copy or a host read (readback) or
            // presentation.
            vk::SubpassDependency::default()
                .src_subpass(0)
                .dst_subpass(vk::SUBPASS_EXTERNAL)
                .src_stage_mask(vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT)
                .dst_stage_mask(vk::PipelineStageFlags::TRANSFER | vk::PipelineStageFlags::HOST)
                .src_access_mask(vk::AccessFlags::COLOR_ATTACHMENT_WRITE)
                .dst_access_mask(vk::AccessFlags::TRANSFER_READ | vk::AccessFlags::HOST_READ),
        ];
        let info = vk::RenderPassCreateInfo::default()
            .attachments(&attachments)
            .subpasses(&subpasses)
            .dependencies(&dependencies);
        // SAFETY: the create info and its arrays live until the call returns.
        let render_pass = unsafe { gpu.device.create_render_pass(&info, None) }
            .map_err(vk_err("creating the render pass"))?;

        let ranges = [vk::PushConstantRange {
            stage_flags: vk::ShaderStageFlags::VERTEX,
            offset: 0,
            size: 16,
        }];
        let layout_info = vk::PipelineLayoutCreateInfo::default().push_constant_ranges(&ranges);
        // SAFETY: as above.
        let layout = match unsafe { gpu.device.create_pipeline_layout(&layout_info, None) } {
            Ok(l) => l,
            Err(result) => {
                // SAFETY: the render pass is unused.
                unsafe { gpu.device.destroy_render_pass(render_pass, None) };
                return Err(RenderError::Vulkan {
                    what: "creating the pipeline layout",
                    result,
                });
            }
        };
        let mut p = Pipelines {
            render_pass,
            layout,
            pipelines: [vk::Pipeline::null(); 8],
            samples,
            color_format,
        };
        if let Err(e) = p.create_pipelines(gpu) {
            p.destroy(gpu);
            return Err(e);
        }
        Ok(p)
    }

    fn create_pipelines(&mut self, gpu: &Gpu) -> Result<(), RenderError> {
        let vert = shader(gpu, VERTEX_SPV)?;
        let frag = match shader(gpu, FRAGMENT_SPV) {
            Ok(f) => f,
            Err(e) => {
                // SAFETY: unused module.
                unsafe { gpu.device.destroy_shader_module(vert, None) };
                return Err(e);
            }
        };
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
        let bindings = [vk::VertexInputBindingDescription {
            binding: 0,
            stride: std::mem::size_of::<Vertex>() as u32,
            input_rate: vk::VertexInputRate::VERTEX,
        }];
        let attributes = [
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
        let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
            .vertex_binding_descriptions(&bindings)
            .vertex_attribute_descriptions(&attributes);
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
        // Straight alpha "over": the frame stays opaque over an opaque clear.
        let blend_attachments = [vk::PipelineColorBlendAttachmentState::default()
            .blend_enable(true)
            .src_color_blend_factor(vk::BlendFactor::SRC_ALPHA)
            .dst_color_blend_factor(vk::BlendFactor::ONE_MINUS_SRC_ALPHA)
            .color_blend_op(vk::BlendOp::ADD)
            .src_alpha_blend_factor(vk::BlendFactor::ONE)
            .dst_alpha_blend_factor(vk::BlendFactor::ONE_MINUS_SRC_ALPHA)
            .alpha_blend_op(vk::BlendOp::ADD)
            .color_write_mask(vk::ColorComponentFlags::RGBA)];
        let blend =
            vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend_attachments);
        let opaque_attachments = [vk::PipelineColorBlendAttachmentState::default()
            .blend_enable(false)
            .color_write_mask(vk::ColorComponentFlags::RGBA)];
        let opaque =
            vk::PipelineColorBlendStateCreateInfo::default().attachments(&opaque_attachments);
        let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
        let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);

        let stencil =
            |compare: vk::CompareOp, pass: vk::StencilOp, write: u32| vk::StencilOpState {
                fail_op: vk::StencilOp::KEEP,
                pass_op: pass,
                depth_fail_op: vk::StencilOp::KEEP,
                compare_op: compare,
                compare_mask: 1,
                write_mask: write,
                reference: 1,
            };
        let depth_stencil = |mode: Stencil| {
            let (test, s) = match mode {
                Stencil::Mark => (
                    true,
                    stencil(vk::CompareOp::ALWAYS, vk::StencilOp::REPLACE, 1),
                ),
                Stencil::InsideHoles => {
                    (true, stencil(vk::CompareOp::EQUAL, vk::StencilOp::KEEP, 0))
                }
                Stencil::OutsideHoles => (
                    true,
                    stencil(vk::CompareOp::NOT_EQUAL, vk::StencilOp::KEEP, 0),
                ),
                Stencil::Ignore => (
                    false,
                    stencil(vk::CompareOp::ALWAYS, vk::StencilOp::KEEP, 0),
                ),
            };
            vk::PipelineDepthStencilStateCreateInfo::default()
                .depth_test_enable(false)
                .depth_write_enable(false)
                .stencil_test_enable(test)
                .front(s)
                .back(s)
        };
        let modes = [
            Stencil::Mark,
            Stencil::InsideHoles,
            Stencil::OutsideHoles,
            Stencil::Ignore,
        ];
        let states: Vec<_> = modes.iter().map(|m| depth_stencil(*m)).collect();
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
        // SAFETY: all state structs live until the call returns; the modules
        // are destroyed only after pipeline creation.
        let result = unsafe {
            gpu.device
                .create_graphics_pipelines(vk::PipelineCache::null(), &infos, None)
        };
        // SAFETY: pipelines keep no reference to their shader modules.
        unsafe {
            gpu.device.destroy_shader_module(vert, None);
            gpu.device.destroy_shader_module(frag, None);
        }
        let pipelines = match result {
            Ok(p) => p,
            Err((partial, result)) => {
                for p in partial {
                    // SAFETY: never used.
                    unsafe { gpu.device.destroy_pipeline(p, None) };
                }
                return Err(RenderError::Vulkan {
                    what: "creating the pipelines",
                    result,
                });
            }
        };
        for (slot, p) in self.pipelines.iter_mut().zip(pipelines) {
            *slot = p;
        }
        Ok(())
    }

    pub fn for_mode(&self, mode: Stencil, blend: bool) -> vk::Pipeline {
        self.pipelines[mode_index(mode) * 2 + blend as usize]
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
            gpu.device.destroy_render_pass(self.render_pass, None);
        }
        self.pipelines = [vk::Pipeline::null(); 8];
        self.layout = vk::PipelineLayout::null();
        self.render_pass = vk::RenderPass::null();
    }
}
