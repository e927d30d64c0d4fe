//! A face on a 3D head, headless: the face's image (drawn by
//! [`super::offscreen::Renderer`]) is a texture on the head's mesh, drawn
//! through a lens with a depth buffer and a key and a fill light, and read
//! back.
//!
//! Owns, in creation order: the [`Gpu`], the render pass, the descriptor
//! set layout, the pipeline layout and pipeline, the sampler, the
//! descriptor pool and set, the command pool, buffer and fence, the mesh's
//! buffers, the staging buffer, the texture, and a target sized to the last
//! frame (color, a multisampled color and depth, framebuffer, readback).
//! `Drop` waits for the device and destroys them in reverse.
//!
//! The head's outline is smoothed by 4× MSAA where the device offers it
//! (lavapipe does) and the options do not ask for hard edges
//! (`Antialias::None`), resolved into the image read back: the face's own
//! edges are smooth in its texture already, so only the silhouette needs
//! it.

use ash::vk;
use glam::{Mat4, Quat, Vec4};
use gpu_allocator::MemoryLocation;

use super::gpu::Gpu;
use super::memory::{Attachment, HostBuffer, Kind};
use super::vk_err;
use crate::{Image, RenderError, RenderOptions};
use toonface_core::head::camera::{Lens, Pose};
use toonface_core::head::shape::Mesh;

const VERTEX_SPV: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/head.vert.spv"));
const FRAGMENT_SPV: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/head.frag.spv"));

const COLOR_FORMAT: vk::Format = vk::Format::R8G8B8A8_UNORM;
/// Every Vulkan device can use D16 as a depth attachment.
const DEPTH_FORMAT: vk::Format = vk::Format::D16_UNORM;
/// A vertex: position, normal (3 floats each), the face image's u and v.
const VERTEX_BYTES: u32 = 32;

/// How the head is seen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadView {
    /// Where the eye is, in the head's frame (metres).
    pub pose: Pose,
    /// The lens; its size is the image's.
    pub lens: Lens,
    /// The head's turn (its motors `Hh`, `Hv`).
    pub turn: Quat,
    /// Lit by the key and fill lights (false: the face image as it is).
    pub shading: bool,
    /// What is behind the head.
    pub background: [f32; 4],
}

#[derive(Debug)]
struct Target {
    extent: vk::Extent2D,
    color: Attachment,
    /// Multisampled color, resolved into `color` (None without MSAA).
    msaa: Option<Attachment>,
    depth: Attachment,
    framebuffer: vk::Framebuffer,
    readback: HostBuffer,
}

impl Target {
    fn new(
        gpu: &Gpu,
        render_pass: vk::RenderPass,
        extent: vk::Extent2D,
        samples: vk::SampleCountFlags,
    ) -> Result<Target, RenderError> {
        let mut t = Target {
            extent,
            color: Attachment::default(),
            msaa: None,
            depth: Attachment::default(),
            framebuffer: vk::Framebuffer::null(),
            readback: HostBuffer::default(),
        };
        if let Err(e) = t.init(gpu, render_pass, samples) {
            t.destroy(gpu);
            return Err(e);
        }
        Ok(t)
    }

    fn init(
        &mut self,
        gpu: &Gpu,
        render_pass: vk::RenderPass,
        samples: vk::SampleCountFlags,
    ) -> Result<(), RenderError> {
        let color = Kind {
            format: COLOR_FORMAT,
            usage: vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC,
            aspect: vk::ImageAspectFlags::COLOR,
            samples: vk::SampleCountFlags::TYPE_1,
        };
        self.color = Attachment::new(gpu, self.extent, color, "head color")?;
        let msaa = samples != vk::SampleCountFlags::TYPE_1;
        if msaa {
            let kind = Kind {
                usage: vk::ImageUsageFlags::COLOR_ATTACHMENT
                    | vk::ImageUsageFlags::TRANSIENT_ATTACHMENT,
                samples,
                ..color
            };
            self.msaa = Some(Attachment::new(gpu, self.extent, kind, "head color msaa")?);
        }
        let depth = Kind {
            format: DEPTH_FORMAT,
            usage: vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
            aspect: vk::ImageAspectFlags::DEPTH,
            samples,
        };
        self.depth = Attachment::new(gpu, self.extent, depth, "head depth")?;
        let views = match &self.msaa {
            Some(m) => vec![m.view, self.depth.view, self.color.view],
            None => vec![self.color.view, self.depth.view],
        };
        let info = vk::FramebufferCreateInfo::default()
            .render_pass(render_pass)
            .attachments(&views)
            .width(self.extent.width)
            .height(self.extent.height)
            .layers(1);
        // SAFETY: the views match the render pass's two attachments.
        self.framebuffer = unsafe { gpu.device.create_framebuffer(&info, None) }
            .map_err(vk_err("creating the head's framebuffer"))?;
        let bytes = u64::from(self.extent.width) * u64::from(self.extent.height) * 4;
        self.readback = HostBuffer::new(
            gpu,
            bytes,
            vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuToCpu,
            "head readback",
        )?;
        Ok(())
    }

    fn destroy(&mut self, gpu: &Gpu) {
        self.readback.destroy(gpu);
        // SAFETY: the GPU is done with the framebuffer (the owner waited).
        unsafe { gpu.device.destroy_framebuffer(self.framebuffer, None) };
        self.framebuffer = vk::Framebuffer::null();
        self.depth.destroy(gpu);
        if let Some(m) = &mut self.msaa {
            m.destroy(gpu);
        }
        self.color.destroy(gpu);
    }
}

/// Draws a face's image on a head, headless.
#[derive(Debug)]
pub struct HeadRenderer {
    render_pass: vk::RenderPass,
    set_layout: vk::DescriptorSetLayout,
    layout: vk::PipelineLayout,
    pipeline: vk::Pipeline,
    sampler: vk::Sampler,
    descriptor_pool: vk::DescriptorPool,
    set: vk::DescriptorSet,
    command_pool: vk::CommandPool,
    cmd: vk::CommandBuffer,
    fence: vk::Fence,
    vertices: HostBuffer,
    indices: HostBuffer,
    index_count: u32,
    staging: HostBuffer,
    /// The face image's texture and its size.
    texture: Option<(Attachment, vk::Extent2D)>,
    target: Option<Target>,
    /// 4, or 1 where the device offers no 4× MSAA or `--antialias none`
    /// asks for hard edges.
    samples: vk::SampleCountFlags,
    smooth: bool,
    // Last: dropped after everything above has been destroyed in Drop.
    gpu: Gpu,
}

impl HeadRenderer {
    pub fn new(options: &RenderOptions) -> Result<HeadRenderer, RenderError> {
        let gpu = Gpu::new(&options.gpu, options.validation, None)?;
        let mut r = HeadRenderer {
            render_pass: vk::RenderPass::null(),
            set_layout: vk::DescriptorSetLayout::null(),
            layout: vk::PipelineLayout::null(),
            pipeline: vk::Pipeline::null(),
            sampler: vk::Sampler::null(),
            descriptor_pool: vk::DescriptorPool::null(),
            set: vk::DescriptorSet::null(),
            command_pool: vk::CommandPool::null(),
            cmd: vk::CommandBuffer::null(),
            fence: vk::Fence::null(),
            vertices: HostBuffer::default(),
            indices: HostBuffer::default(),
            index_count: 0,
            staging: HostBuffer::default(),
            texture: None,
            target: None,
            samples: vk::SampleCountFlags::TYPE_1,
            smooth: options.antialias != crate::Antialias::None,
            gpu,
        };
        // On an error Drop destroys what was made.
        r.init()?;
        Ok(r)
    }

    pub fn device_name(&self) -> &str {
        &self.gpu.device_name
    }

    /// What the validation layer has reported (empty when it is off).
    pub fn validation_messages(&self) -> Vec<String> {
        self.gpu.validation_messages()
    }

    fn init(&mut self) -> Result<(), RenderError> {
        // The head's outline is smoothed unless hard edges were asked for.
        if self.smooth && self.gpu.max_samples.contains(vk::SampleCountFlags::TYPE_4) {
            self.samples = vk::SampleCountFlags::TYPE_4;
        }
        let device = &self.gpu.device;
        self.render_pass = create_render_pass(&self.gpu, self.samples)?;
        let bindings = [
            vk::DescriptorSetLayoutBinding::default()
                .binding(0)
                .descriptor_type(vk::DescriptorType::SAMPLED_IMAGE)
                .descriptor_count(1)
                .stage_flags(vk::ShaderStageFlags::FRAGMENT),
            vk::DescriptorSetLayoutBinding::default()
                .binding(1)
                .descriptor_type(vk::DescriptorType::SAMPLER)
                .descriptor_count(1)
                .stage_flags(vk::ShaderStageFlags::FRAGMENT),
        ];
        let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings);
        // SAFETY: the create info lives until the call returns.
        self.set_layout = unsafe { device.create_descriptor_set_layout(&info, None) }
            .map_err(vk_err("creating the head's descriptor set layout"))?;
        let ranges = [vk::PushConstantRange {
            stage_flags: vk::ShaderStageFlags::VERTEX,
            offset: 0,
            size: 128,
        }];
        let layouts = [self.set_layout];
        let info = vk::PipelineLayoutCreateInfo::default()
            .set_layouts(&layouts)
            .push_constant_ranges(&ranges);
        // SAFETY: the create info and the set layout are live.
        self.layout = unsafe { device.create_pipeline_layout(&info, None) }
            .map_err(vk_err("creating the head's pipeline layout"))?;
        self.pipeline = create_pipeline(&self.gpu, self.render_pass, self.layout, self.samples)?;
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(vk::Filter::LINEAR)
            .min_filter(vk::Filter::LINEAR)
            .mipmap_mode(vk::SamplerMipmapMode::NEAREST)
            .address_mode_u(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .max_lod(0.0);
        // SAFETY: a valid create info on a live device.
        self.sampler = unsafe { device.create_sampler(&info, None) }
            .map_err(vk_err("creating the head's sampler"))?;
        let sizes = [
            vk::DescriptorPoolSize {
                ty: vk::DescriptorType::SAMPLED_IMAGE,
                descriptor_count: 1,
            },
            vk::DescriptorPoolSize {
                ty: vk::DescriptorType::SAMPLER,
                descriptor_count: 1,
            },
        ];
        let info = vk::DescriptorPoolCreateInfo::default()
            .max_sets(1)
            .pool_sizes(&sizes);
        // SAFETY: a valid create info on a live device.
        self.descriptor_pool = unsafe { device.create_descriptor_pool(&info, None) }
            .map_err(vk_err("creating the head's descriptor pool"))?;
        let info = vk::DescriptorSetAllocateInfo::default()
            .descriptor_pool(self.descriptor_pool)
            .set_layouts(&layouts);
        // SAFETY: the pool has room for this one set of this layout.
        self.set = unsafe { device.allocate_descriptor_sets(&info) }
            .map_err(vk_err("allocating the head's descriptor set"))?[0];
        let info = vk::CommandPoolCreateInfo::default()
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER)
            .queue_family_index(self.gpu.queue_family);
        // SAFETY: a valid create info for this device's queue family.
        self.command_pool = unsafe { device.create_command_pool(&info, None) }
            .map_err(vk_err("creating the head's command pool"))?;
        let info = vk::CommandBufferAllocateInfo::default()
            .command_pool(self.command_pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: the pool is live and owned by this renderer.
        self.cmd = unsafe { device.allocate_command_buffers(&info) }
            .map_err(vk_err("allocating the head's command buffer"))?[0];
        // SAFETY: a plain create on a live device.
        self.fence = unsafe { device.create_fence(&vk::FenceCreateInfo::default(), None) }
            .map_err(vk_err("creating the head's fence"))?;
        Ok(())
    }

    /// The head to draw from now on.
    pub fn set_mesh(&mut self, mesh: &Mesh) -> Result<(), RenderError> {
        let mut vertex_bytes = Vec::with_capacity(mesh.positions.len() * VERTEX_BYTES as usize);
        for ((p, n), uv) in mesh.positions.iter().zip(&mesh.normals).zip(&mesh.uvs) {
            for f in [p.x, p.y, p.z, n.x, n.y, n.z, uv.x, uv.y] {
                vertex_bytes.extend_from_slice(&f.to_le_bytes());
            }
        }
        let index_bytes: Vec<u8> = mesh.indices.iter().flat_map(|i| i.to_le_bytes()).collect();
        self.vertices.destroy(&self.gpu);
        self.indices.destroy(&self.gpu);
        self.vertices = upload(
            &self.gpu,
            &vertex_bytes,
            vk::BufferUsageFlags::VERTEX_BUFFER,
            "head vertices",
        )?;
        self.indices = upload(
            &self.gpu,
            &index_bytes,
            vk::BufferUsageFlags::INDEX_BUFFER,
            "head indices",
        )?;
        self.index_count = mesh.indices.len() as u32;
        Ok(())
    }

    /// Draws the head wearing `face` as `view` sees it, and reads it back.
    pub fn render(&mut self, face: &Image, view: &HeadView) -> Result<Image, RenderError> {
        if self.index_count == 0 {
            return Err(RenderError::NothingDrawn);
        }
        let extent = vk::Extent2D {
            width: view.lens.width.max(1),
            height: view.lens.height.max(1),
        };
        self.prepare(face, extent)?;
        let Some(target) = &self.target else {
            return Err(RenderError::NothingDrawn);
        };
        let Some((texture, face_extent)) = &self.texture else {
            return Err(RenderError::NothingDrawn);
        };
        let device = &self.gpu.device;
        let cmd = self.cmd;
        let begin = vk::CommandBufferBeginInfo::default()
            .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        // SAFETY: the fence was waited for (or never submitted), so the
        // buffer is not in use.
        unsafe { device.begin_command_buffer(cmd, &begin) }
            .map_err(vk_err("beginning the head's commands"))?;
        record_texture_upload(
            &self.gpu,
            cmd,
            self.staging.buffer,
            texture.image,
            *face_extent,
        );
        self.record_pass(target, view, extent);
        super::memory::record_readback(
            &self.gpu,
            cmd,
            target.color.image,
            &target.readback,
            target.extent,
        );
        // SAFETY: the buffer was begun above.
        unsafe { device.end_command_buffer(cmd) }.map_err(vk_err("ending the head's commands"))?;
        self.submit_and_wait()?;
        let bytes = target.readback.bytes()?;
        let size = extent.width as usize * extent.height as usize * 4;
        Ok(Image {
            width: extent.width,
            height: extent.height,
            rgba: bytes
                .get(..size)
                .ok_or(RenderError::FrameTooSmall {
                    width: extent.width,
                    height: extent.height,
                })?
                .to_vec(),
        })
    }

    /// Records the head's pass into the command buffer: cleared, the mesh
    /// drawn with the face's texture.
    fn record_pass(&self, target: &Target, view: &HeadView, extent: vk::Extent2D) {
        let device = &self.gpu.device;
        let cmd = self.cmd;
        let clear = [
            vk::ClearValue {
                color: vk::ClearColorValue {
                    float32: view.background,
                },
            },
            vk::ClearValue {
                depth_stencil: vk::ClearDepthStencilValue {
                    depth: 1.0,
                    stencil: 0,
                },
            },
        ];
        let area = vk::Rect2D {
            offset: vk::Offset2D::default(),
            extent,
        };
        let pass = vk::RenderPassBeginInfo::default()
            .render_pass(self.render_pass)
            .framebuffer(target.framebuffer)
            .render_area(area)
            .clear_values(&clear);
        let viewport = vk::Viewport {
            x: 0.0,
            y: 0.0,
            width: extent.width as f32,
            height: extent.height as f32,
            min_depth: 0.0,
            max_depth: 1.0,
        };
        let push = push_constants(view);
        // SAFETY: recording into our command buffer: the pass, pipeline,
        // set and buffers are live, the texture is in SHADER_READ_ONLY
        // after the upload's barrier, and the push constants match the
        // layout's 128-byte vertex range.
        unsafe {
            device.cmd_begin_render_pass(cmd, &pass, vk::SubpassContents::INLINE);
            device.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline);
            device.cmd_set_viewport(cmd, 0, &[viewport]);
            device.cmd_set_scissor(cmd, 0, &[area]);
            device.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::GRAPHICS,
                self.layout,
                0,
                &[self.set],
                &[],
            );
            device.cmd_bind_vertex_buffers(cmd, 0, &[self.vertices.buffer], &[0]);
            device.cmd_bind_index_buffer(cmd, self.indices.buffer, 0, vk::IndexType::UINT32);
            device.cmd_push_constants(cmd, self.layout, vk::ShaderStageFlags::VERTEX, 0, &push);
            device.cmd_draw_indexed(cmd, self.index_count, 1, 0, 0, 0);
            device.cmd_end_render_pass(cmd);
        }
    }

    /// Submits the command buffer and waits for it (the fence reset for
    /// the next frame).
    fn submit_and_wait(&self) -> Result<(), RenderError> {
        let device = &self.gpu.device;
        let cmd = self.cmd;
        let cmds = [cmd];
        let submit = vk::SubmitInfo::default().command_buffers(&cmds);
        // SAFETY: the queue and fence are live; the fence is unsignaled.
        unsafe { device.queue_submit(self.gpu.queue, &[submit], self.fence) }
            .map_err(vk_err("submitting the head"))?;
        // SAFETY: waiting on and then resetting our own fence.
        unsafe {
            device
                .wait_for_fences(&[self.fence], true, u64::MAX)
                .map_err(vk_err("waiting for the head"))?;
            device
                .reset_fences(&[self.fence])
                .map_err(vk_err("resetting the head's fence"))?;
        }
        Ok(())
    }

    /// The staging buffer holding `face`, a texture of its size (the
    /// descriptor set pointing at it) and a target of `extent`.
    fn prepare(&mut self, face: &Image, extent: vk::Extent2D) -> Result<(), RenderError> {
        let face_extent = vk::Extent2D {
            width: face.width.max(1),
            height: face.height.max(1),
        };
        let bytes = u64::from(face_extent.width) * u64::from(face_extent.height) * 4;
        if face.rgba.len() as u64 != bytes {
            return Err(RenderError::FrameTooSmall {
                width: face.width,
                height: face.height,
            });
        }
        if self.staging.capacity < bytes || self.staging.buffer == vk::Buffer::null() {
            self.staging.destroy(&self.gpu);
            self.staging = HostBuffer::new(
                &self.gpu,
                bytes,
                vk::BufferUsageFlags::TRANSFER_SRC,
                MemoryLocation::CpuToGpu,
                "face image",
            )?;
        }
        self.staging.bytes_mut()?[..face.rgba.len()].copy_from_slice(&face.rgba);
        if self.texture.as_ref().is_none_or(|(_, e)| *e != face_extent) {
            if let Some((mut old, _)) = self.texture.take() {
                old.destroy(&self.gpu);
            }
            let kind = Kind {
                format: COLOR_FORMAT,
                usage: vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST,
                aspect: vk::ImageAspectFlags::COLOR,
                samples: vk::SampleCountFlags::TYPE_1,
            };
            let texture = Attachment::new(&self.gpu, face_extent, kind, "face texture")?;
            let image_info = [vk::DescriptorImageInfo {
                sampler: vk::Sampler::null(),
                image_view: texture.view,
                image_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
            }];
            let sampler_info = [vk::DescriptorImageInfo {
                sampler: self.sampler,
                image_view: vk::ImageView::null(),
                image_layout: vk::ImageLayout::UNDEFINED,
            }];
            let writes = [
                vk::WriteDescriptorSet::default()
                    .dst_set(self.set)
                    .dst_binding(0)
                    .descriptor_type(vk::DescriptorType::SAMPLED_IMAGE)
                    .image_info(&image_info),
                vk::WriteDescriptorSet::default()
                    .dst_set(self.set)
                    .dst_binding(1)
                    .descriptor_type(vk::DescriptorType::SAMPLER)
                    .image_info(&sampler_info),
            ];
            // SAFETY: no submitted work uses the set (every render waits
            // for its fence), and the view and sampler are live.
            unsafe { self.gpu.device.update_descriptor_sets(&writes, &[]) };
            self.texture = Some((texture, face_extent));
        }
        if self.target.as_ref().is_none_or(|t| t.extent != extent) {
            if let Some(mut old) = self.target.take() {
                old.destroy(&self.gpu);
            }
            self.target = Some(Target::new(
                &self.gpu,
                self.render_pass,
                extent,
                self.samples,
            )?);
        }
        Ok(())
    }
}

/// The clip matrix (lens, eye, the head's turn) and the turn itself, its
/// last element the shading switch, as the vertex shader takes them.
fn push_constants(view: &HeadView) -> [u8; 128] {
    let turn = Mat4::from_quat(view.turn);
    let clip = view.lens.projection(0.02, 20.0) * view.pose.view() * turn;
    let shade = if view.shading { 1.0 } else { 0.0 };
    let turn = Mat4::from_cols(
        turn.x_axis,
        turn.y_axis,
        turn.z_axis,
        Vec4::new(0.0, 0.0, 0.0, shade),
    );
    let mut out = [0u8; 128];
    for (k, f) in clip
        .to_cols_array()
        .iter()
        .chain(turn.to_cols_array().iter())
        .enumerate()
    {
        out[k * 4..k * 4 + 4].copy_from_slice(&f.to_le_bytes());
    }
    out
}

/// A host-visible buffer holding `bytes`.
fn upload(
    gpu: &Gpu,
    bytes: &[u8],
    usage: vk::BufferUsageFlags,
    name: &str,
) -> Result<HostBuffer, RenderError> {
    let mut b = HostBuffer::new(
        gpu,
        bytes.len() as u64,
        usage,
        MemoryLocation::CpuToGpu,
        name,
    )?;
    match b.bytes_mut() {
        Ok(mapped) => {
            mapped[..bytes.len()].copy_from_slice(bytes);
            Ok(b)
        }
        Err(e) => {
            b.destroy(gpu);
            Err(e)
        }
    }
}

/// The face image from the staging buffer into the texture, which the
/// fragment shader then reads.
fn record_texture_upload(
    gpu: &Gpu,
    cmd: vk::CommandBuffer,
    staging: vk::Buffer,
    image: vk::Image,
    extent: vk::Extent2D,
) {
    let range = vk::ImageSubresourceRange {
        aspect_mask: vk::ImageAspectFlags::COLOR,
        base_mip_level: 0,
        level_count: 1,
        base_array_layer: 0,
        layer_count: 1,
    };
    let barrier = |access: (vk::AccessFlags, vk::AccessFlags),
                   layouts: (vk::ImageLayout, vk::ImageLayout)| {
        vk::ImageMemoryBarrier::default()
            .src_access_mask(access.0)
            .dst_access_mask(access.1)
            .old_layout(layouts.0)
            .new_layout(layouts.1)
            .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .image(image)
            .subresource_range(range)
    };
    // The whole image is written: what it held before does not matter.
    let to_transfer = barrier(
        (
            vk::AccessFlags::SHADER_READ,
            vk::AccessFlags::TRANSFER_WRITE,
        ),
        (
            vk::ImageLayout::UNDEFINED,
            vk::ImageLayout::TRANSFER_DST_OPTIMAL,
        ),
    );
    let to_shader = barrier(
        (
            vk::AccessFlags::TRANSFER_WRITE,
            vk::AccessFlags::SHADER_READ,
        ),
        (
            vk::ImageLayout::TRANSFER_DST_OPTIMAL,
            vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
        ),
    );
    let region = super::memory::whole_image(extent);
    // SAFETY: recording into our command buffer; the staging buffer holds
    // the whole image (prepare checked its size) and the barriers move the
    // texture through the layouts the copy and the shader need.
    unsafe {
        gpu.device.cmd_pipeline_barrier(
            cmd,
            vk::PipelineStageFlags::FRAGMENT_SHADER,
            vk::PipelineStageFlags::TRANSFER,
            vk::DependencyFlags::empty(),
            &[],
            &[],
            &[to_transfer],
        );
        gpu.device.cmd_copy_buffer_to_image(
            cmd,
            staging,
            image,
            vk::ImageLayout::TRANSFER_DST_OPTIMAL,
            &[region],
        );
        gpu.device.cmd_pipeline_barrier(
            cmd,
            vk::PipelineStageFlags::TRANSFER,
            vk::PipelineStageFlags::FRAGMENT_SHADER,
            vk::DependencyFlags::empty(),
            &[],
            &[],
            &[to_shader],
        );
    }
}

fn create_render_pass(
    gpu: &Gpu,
    samples: vk::SampleCountFlags,
) -> Result<vk::RenderPass, RenderError> {
    let msaa = samples != vk::SampleCountFlags::TYPE_1;
    let attachment = |format, samples, load, store, final_layout| {
        vk::AttachmentDescription::default()
            .format(format)
            .samples(samples)
            .load_op(load)
            .store_op(store)
            .stencil_load_op(vk::AttachmentLoadOp::DONT_CARE)
            .stencil_store_op(vk::AttachmentStoreOp::DONT_CARE)
            .initial_layout(vk::ImageLayout::UNDEFINED)
            .final_layout(final_layout)
    };
    use vk::{AttachmentLoadOp as Load, AttachmentStoreOp as Store, ImageLayout as Layout};
    // The image read back: drawn into, or (with MSAA) resolved into.
    let resolved = attachment(
        COLOR_FORMAT,
        vk::SampleCountFlags::TYPE_1,
        if msaa { Load::DONT_CARE } else { Load::CLEAR },
        Store::STORE,
        Layout::TRANSFER_SRC_OPTIMAL,
    );
    let multisampled = attachment(
        COLOR_FORMAT,
        samples,
        Load::CLEAR,
        Store::DONT_CARE,
        Layout::COLOR_ATTACHMENT_OPTIMAL,
    );
    let depth_attachment = attachment(
        DEPTH_FORMAT,
        samples,
        Load::CLEAR,
        Store::DONT_CARE,
        Layout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL,
    );
    // The framebuffer's order: [msaa color, depth, resolved] or [color, depth].
    let attachments = if msaa {
        vec![multisampled, depth_attachment, resolved]
    } else {
        vec![resolved, depth_attachment]
    };
    let color = [vk::AttachmentReference {
        attachment: 0,
        layout: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
    }];
    let resolve = [vk::AttachmentReference {
        attachment: 2,
        layout: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
    }];
    let depth = vk::AttachmentReference {
        attachment: 1,
        layout: vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL,
    };
    let mut subpass = vk::SubpassDescription::default()
        .pipeline_bind_point(vk::PipelineBindPoint::GRAPHICS)
        .color_attachments(&color)
        .depth_stencil_attachment(&depth);
    if msaa {
        subpass = subpass.resolve_attachments(&resolve);
    }
    let subpasses = [subpass];
    let stages = vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT
        | vk::PipelineStageFlags::EARLY_FRAGMENT_TESTS
        | vk::PipelineStageFlags::LATE_FRAGMENT_TESTS;
    let writes =
        vk::AccessFlags::COLOR_ATTACHMENT_WRITE | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_WRITE;
    let dependencies = [
        // The last frame's copy out of the color image, and its depth
        // tests, before this frame's clears.
        vk::SubpassDependency::default()
            .src_subpass(vk::SUBPASS_EXTERNAL)
            .dst_subpass(0)
            .src_stage_mask(vk::PipelineStageFlags::TRANSFER | stages)
            .dst_stage_mask(stages)
            .src_access_mask(vk::AccessFlags::TRANSFER_READ | writes)
            .dst_access_mask(writes | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_READ),
        // This frame's drawing before the copy out.
        vk::SubpassDependency::default()
            .src_subpass(0)
            .dst_subpass(vk::SUBPASS_EXTERNAL)
            .src_stage_mask(vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT)
            .dst_stage_mask(vk::PipelineStageFlags::TRANSFER)
            .src_access_mask(vk::AccessFlags::COLOR_ATTACHMENT_WRITE)
            .dst_access_mask(vk::AccessFlags::TRANSFER_READ),
    ];
    let info = vk::RenderPassCreateInfo::default()
        .attachments(&attachments)
        .subpasses(&subpasses)
        .dependencies(&dependencies);
    // SAFETY: the create info and what it points to live until the call
    // returns.
    unsafe { gpu.device.create_render_pass(&info, None) }
        .map_err(vk_err("creating the head's render pass"))
}

fn create_pipeline(
    gpu: &Gpu,
    render_pass: vk::RenderPass,
    layout: vk::PipelineLayout,
    samples: vk::SampleCountFlags,
) -> Result<vk::Pipeline, RenderError> {
    let vertex = super::pipeline::shader(gpu, VERTEX_SPV)?;
    let fragment = match super::pipeline::shader(gpu, FRAGMENT_SPV) {
        Ok(f) => f,
        Err(e) => {
            // SAFETY: the module is unused.
            unsafe { gpu.device.destroy_shader_module(vertex, None) };
            return Err(e);
        }
    };
    let entry = c"main";
    let stages = [
        vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::VERTEX)
            .module(vertex)
            .name(entry),
        vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::FRAGMENT)
            .module(fragment)
            .name(entry),
    ];
    let bindings = [vk::VertexInputBindingDescription {
        binding: 0,
        stride: VERTEX_BYTES,
        input_rate: vk::VertexInputRate::VERTEX,
    }];
    let attributes = [
        vk::VertexInputAttributeDescription {
            location: 0,
            binding: 0,
            format: vk::Format::R32G32B32_SFLOAT,
            offset: 0,
        },
        vk::VertexInputAttributeDescription {
            location: 1,
            binding: 0,
            format: vk::Format::R32G32B32_SFLOAT,
            offset: 12,
        },
        vk::VertexInputAttributeDescription {
            location: 2,
            binding: 0,
            format: vk::Format::R32G32_SFLOAT,
            offset: 24,
        },
    ];
    let input = vk::PipelineVertexInputStateCreateInfo::default()
        .vertex_binding_descriptions(&bindings)
        .vertex_attribute_descriptions(&attributes);
    let assembly = vk::PipelineInputAssemblyStateCreateInfo::default()
        .topology(vk::PrimitiveTopology::TRIANGLE_LIST);
    let viewport = vk::PipelineViewportStateCreateInfo::default()
        .viewport_count(1)
        .scissor_count(1);
    // The far side is culled, not only hidden by depth, so the silhouette
    // (where the near and far sides meet) shows no far-side pixels. A
    // mesh's triangles are counter-clockwise seen from outside (OBJ's and
    // glTF's rule, and the shapes'), and they stay so through the lens:
    // its projection turns y down as Vulkan's framebuffer has it, and
    // Vulkan reckons the winding in those coordinates.
    let raster = vk::PipelineRasterizationStateCreateInfo::default()
        .polygon_mode(vk::PolygonMode::FILL)
        .cull_mode(vk::CullModeFlags::BACK)
        .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
        .line_width(1.0);
    let multisample =
        vk::PipelineMultisampleStateCreateInfo::default().rasterization_samples(samples);
    let depth = vk::PipelineDepthStencilStateCreateInfo::default()
        .depth_test_enable(true)
        .depth_write_enable(true)
        .depth_compare_op(vk::CompareOp::LESS);
    let blend_attachments = [vk::PipelineColorBlendAttachmentState::default()
        .blend_enable(false)
        .color_write_mask(vk::ColorComponentFlags::RGBA)];
    let blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend_attachments);
    let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
    let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
    let info = [vk::GraphicsPipelineCreateInfo::default()
        .stages(&stages)
        .vertex_input_state(&input)
        .input_assembly_state(&assembly)
        .viewport_state(&viewport)
        .rasterization_state(&raster)
        .multisample_state(&multisample)
        .depth_stencil_state(&depth)
        .color_blend_state(&blend)
        .dynamic_state(&dynamic)
        .layout(layout)
        .render_pass(render_pass)
        .subpass(0)];
    // SAFETY: every state the create info points to lives until the call
    // returns; the shaders match the layout's set and push constants.
    let made = unsafe {
        gpu.device
            .create_graphics_pipelines(vk::PipelineCache::null(), &info, None)
    };
    // SAFETY: the modules are no longer needed once the pipeline is made.
    unsafe {
        gpu.device.destroy_shader_module(vertex, None);
        gpu.device.destroy_shader_module(fragment, None);
    }
    made.map(|p| p[0])
        .map_err(|(_, result)| vk_err("creating the head's pipeline")(result))
}

impl Drop for HeadRenderer {
    fn drop(&mut self) {
        self.gpu.wait_idle();
        if let Some(mut t) = self.target.take() {
            t.destroy(&self.gpu);
        }
        if let Some((mut t, _)) = self.texture.take() {
            t.destroy(&self.gpu);
        }
        self.staging.destroy(&self.gpu);
        self.indices.destroy(&self.gpu);
        self.vertices.destroy(&self.gpu);
        let device = &self.gpu.device;
        // SAFETY: the device is idle and each object is this renderer's
        // (a null handle is ignored by every destroy call).
        unsafe {
            device.destroy_fence(self.fence, None);
            device.destroy_command_pool(self.command_pool, None);
            device.destroy_descriptor_pool(self.descriptor_pool, None);
            device.destroy_sampler(self.sampler, None);
            device.destroy_pipeline(self.pipeline, None);
            device.destroy_pipeline_layout(self.layout, None);
            device.destroy_descriptor_set_layout(self.set_layout, None);
            device.destroy_render_pass(self.render_pass, None);
        }
        // The Gpu (allocator, device, instance) drops after this.
    }
}
