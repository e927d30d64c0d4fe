//! Headless rendering: draw a scene into an image and read it back.
//!
//! Owns, in creation order: the [`Gpu`], the pipelines, a frame, and a
//! target sized to the last scene (color image, optional MSAA image,
//! stencil image, framebuffer, readback buffer). `Drop` waits for the device
//! and destroys them in reverse.

use ash::vk;

use super::vk_err;
use gpu_allocator::MemoryLocation;

use super::frame::Frame;
use super::gpu::Gpu;
use super::memory::{Attachment, HostBuffer, Kind, Placement};
use super::pipeline::Pipelines;
use crate::{Antialias, Image, RenderError, RenderOptions};
use toonface_core::geometry::Scene;
use toonface_core::geometry::damage::{Damage, damage};
use toonface_core::mesh::Mesh;

const COLOR_FORMAT: vk::Format = vk::Format::R8G8B8A8_UNORM;

/// How the rendered pixels reach the host.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Readback {
    /// The color image itself is linear and host-visible: read it in place
    /// (lavapipe: every memory type is host-visible, and this saves a copy).
    InPlace,
    /// Copy the (optimal) color image into a host buffer.
    Copy,
}

#[derive(Debug)]
struct Target {
    extent: vk::Extent2D,
    color: Attachment,
    msaa: Option<Attachment>,
    stencil: Attachment,
    framebuffer: vk::Framebuffer,
    readback: HostBuffer,
    mode: Readback,
}

impl Target {
    fn new(
        gpu: &Gpu,
        pipelines: &Pipelines,
        extent: vk::Extent2D,
        mode: Readback,
    ) -> Result<Target, RenderError> {
        let mut t = Target {
            extent,
            color: Attachment::default(),
            msaa: None,
            stencil: Attachment::default(),
            framebuffer: vk::Framebuffer::null(),
            readback: HostBuffer::default(),
            mode,
        };
        if let Err(e) = t.init(gpu, pipelines) {
            t.destroy(gpu);
            return Err(e);
        }
        Ok(t)
    }

    fn init(&mut self, gpu: &Gpu, pipelines: &Pipelines) -> Result<(), RenderError> {
        let samples = pipelines.samples;
        let msaa = samples != vk::SampleCountFlags::TYPE_1;
        let placement = match self.mode {
            Readback::InPlace => Placement::HostLinear,
            Readback::Copy => Placement::Device,
        };
        let color = Kind {
            format: COLOR_FORMAT,
            usage: vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC,
            aspect: vk::ImageAspectFlags::COLOR,
            samples: vk::SampleCountFlags::TYPE_1,
        };
        self.color = Attachment::placed(gpu, self.extent, color, placement, "color")?;
        if msaa {
            let kind = Kind {
                usage: vk::ImageUsageFlags::COLOR_ATTACHMENT
                    | vk::ImageUsageFlags::TRANSIENT_ATTACHMENT,
                samples,
                ..color
            };
            self.msaa = Some(Attachment::new(gpu, self.extent, kind, "color msaa")?);
        }
        let stencil = Kind::stencil(gpu.stencil_format, samples);
        self.stencil = Attachment::new(gpu, self.extent, stencil, "stencil")?;
        let views = match &self.msaa {
            Some(m) => vec![m.view, self.stencil.view, self.color.view],
            None => vec![self.color.view, self.stencil.view],
        };
        let info = vk::FramebufferCreateInfo::default()
            .render_pass(pipelines.render_pass)
            .attachments(&views)
            .width(self.extent.width)
            .height(self.extent.height)
            .layers(1);
        // SAFETY: the views match the render pass's attachments.
        self.framebuffer = unsafe { gpu.device.create_framebuffer(&info, None) }
            .map_err(vk_err("creating a framebuffer"))?;
        if self.mode == Readback::Copy {
            let bytes = self.extent.width as u64 * self.extent.height as u64 * 4;
            self.readback = HostBuffer::new(
                gpu,
                bytes,
                vk::BufferUsageFlags::TRANSFER_DST,
                MemoryLocation::GpuToCpu,
                "readback",
            )?;
        }
        Ok(())
    }

    fn destroy(&mut self, gpu: &Gpu) {
        self.readback.destroy(gpu);
        // SAFETY: the GPU is done with the framebuffer (owner waited).
        unsafe { gpu.device.destroy_framebuffer(self.framebuffer, None) };
        self.framebuffer = vk::Framebuffer::null();
        self.stencil.destroy(gpu);
        if let Some(m) = &mut self.msaa {
            m.destroy(gpu);
        }
        self.color.destroy(gpu);
    }
}

/// Renders scenes to images, headless.
#[derive(Debug)]
pub struct Renderer {
    readback: Readback,
    pipelines: Pipelines,
    frame: Frame,
    target: Option<Target>,
    /// The scene the target's image shows, when it shows a whole scene
    /// (drawn by [`Renderer::render`] or [`Renderer::draw_changes`]).
    shown: Option<Scene>,
    /// The last frame drawn was brought to host memory.
    read_back: bool,
    mesh: Mesh,
    options: RenderOptions,
    // Last: dropped after everything above has been destroyed in Drop.
    gpu: Gpu,
}

impl Renderer {
    pub fn new(options: &RenderOptions) -> Result<Renderer, RenderError> {
        let gpu = Gpu::new(&options.gpu, options.validation, None)?;
        let samples = match options.antialias {
            Antialias::Msaa(n) => sample_count(&gpu, n)?,
            _ => vk::SampleCountFlags::TYPE_1,
        };
        // TOONFACE_READBACK=copy forces the copy path real GPUs take, so it
        // can be tested on lavapipe.
        let force_copy = std::env::var("TOONFACE_READBACK").is_ok_and(|v| v == "copy");
        let readback = if linear_color_target(&gpu) && !force_copy {
            Readback::InPlace
        } else {
            Readback::Copy
        };
        let final_layout = match readback {
            Readback::InPlace => vk::ImageLayout::GENERAL,
            Readback::Copy => vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
        };
        log::debug!("readback: {readback:?}");
        let mut pipelines = Pipelines::new(&gpu, COLOR_FORMAT, final_layout, samples)?;
        let frame = match Frame::new(&gpu) {
            Ok(f) => f,
            Err(e) => {
                pipelines.destroy(&gpu);
                return Err(e);
            }
        };
        Ok(Renderer {
            readback,
            pipelines,
            frame,
            target: None,
            shown: None,
            read_back: false,
            mesh: Mesh::default(),
            options: options.clone(),
            gpu,
        })
    }

    pub fn device_name(&self) -> &str {
        &self.gpu.device_name
    }

    /// Whether it renders on a CPU device (lavapipe).
    pub fn cpu_device(&self) -> bool {
        self.gpu.cpu
    }

    /// What the validation layer has reported (empty when it is off).
    pub fn validation_messages(&self) -> Vec<String> {
        self.gpu.validation_messages()
    }

    /// The mesh of the last frame (for statistics).
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }

    /// Tessellates `scene` into this renderer's mesh; [`Renderer::draw`]
    /// draws it. Split so benchmarks can time the two halves.
    pub fn tessellate(&mut self, scene: &Scene) {
        self.mesh.build(scene, self.options.antialias.edges());
    }

    /// Draws `scene` and returns the image.
    pub fn render(&mut self, scene: &Scene) -> Result<Image, RenderError> {
        self.draw_scene(scene)?;
        self.read()
    }

    /// Draws all of `scene`, to be read with [`Renderer::read_into`] or
    /// [`Renderer::pixels`].
    pub fn draw_scene(&mut self, scene: &Scene) -> Result<(), RenderError> {
        self.tessellate(scene);
        self.draw(scene.projection.width, scene.projection.height, true)?;
        self.shown_now(scene);
        Ok(())
    }

    /// Brings the image up to `scene`, redrawing only what changed since
    /// the scene it shows (moves of at most `tolerance_px` pixels are
    /// left undrawn; see [`toonface_core::geometry::damage`]); with `readback`,
    /// the result is readable with [`Renderer::pixels`]. Returns what was
    /// redrawn: nothing at all (no GPU work) when nothing changed.
    pub fn draw_changes(
        &mut self,
        scene: &Scene,
        tolerance_px: f32,
        readback: bool,
    ) -> Result<Damage, RenderError> {
        let (w, h) = (scene.projection.width, scene.projection.height);
        let damaged = match &self.shown {
            Some(old) if self.pipelines.render_pass_keep != vk::RenderPass::null() => {
                damage(old, scene, tolerance_px)
            }
            _ => Damage::Full,
        };
        let area = match damaged {
            // In host memory already, or the image is read in place.
            Damage::None if !readback || self.read_back || self.readback == Readback::InPlace => {
                return Ok(Damage::None);
            }
            Damage::None => None,
            Damage::Area(r) => Some(super::frame::vk_rect(r)),
            Damage::Full => None,
        };
        self.tessellate(scene);
        self.draw_area(w, h, readback, area)?;
        self.shown_now(scene);
        Ok(if area.is_some() {
            damaged
        } else {
            Damage::Full
        })
    }

    fn shown_now(&mut self, scene: &Scene) {
        match &mut self.shown {
            Some(s) => s.clone_from(scene),
            None => self.shown = Some(scene.clone()),
        }
    }

    /// Draws the last tessellated mesh into a `width × height` image and
    /// waits for the GPU; with `readback`, also copies it to host memory.
    pub fn draw(&mut self, width: u32, height: u32, readback: bool) -> Result<(), RenderError> {
        // Which scene the mesh came from is not known here.
        self.shown = None;
        self.draw_area(width, height, readback, None)
    }

    /// [`Renderer::draw`] of only `area` (None: all), keeping the rest.
    fn draw_area(
        &mut self,
        width: u32,
        height: u32,
        readback: bool,
        area: Option<vk::Rect2D>,
    ) -> Result<(), RenderError> {
        let extent = vk::Extent2D {
            width: width.max(1),
            height: height.max(1),
        };
        self.frame.wait(&self.gpu)?;
        let mut area = area;
        if self.target.as_ref().is_none_or(|t| t.extent != extent) {
            if let Some(mut old) = self.target.take() {
                old.destroy(&self.gpu);
            }
            // A new image holds nothing to keep.
            area = None;
            self.target = Some(Target::new(
                &self.gpu,
                &self.pipelines,
                extent,
                self.readback,
            )?);
        }
        let Some(target) = &self.target else {
            return Err(RenderError::NothingDrawn);
        };
        self.frame.upload(&self.gpu, &self.mesh)?;
        self.frame.begin(&self.gpu)?;
        let clear = self.options.clear_color();
        self.frame.record_pass(
            &self.gpu,
            &self.pipelines,
            super::frame::Target {
                framebuffer: target.framebuffer,
                extent,
                clear,
                damage: area,
            },
            &self.mesh,
            None,
            None,
        );
        if readback && target.mode == Readback::Copy {
            record_copy(&self.gpu, self.frame.cmd, target, extent);
        }
        self.frame.submit(&self.gpu, None, None)?;
        self.read_back = readback;
        self.frame.wait(&self.gpu)
    }

    /// The pixels of the last frame drawn with readback.
    pub fn read(&self) -> Result<Image, RenderError> {
        let mut image = Image {
            width: 0,
            height: 0,
            rgba: Vec::new(),
        };
        self.read_into(&mut image)?;
        Ok(image)
    }

    /// The last frame's pixels where they are, without copying: in place in
    /// the mapped image on CPU drivers, in the readback buffer otherwise.
    pub fn pixels(&self) -> Result<Pixels<'_>, RenderError> {
        let target = self.target.as_ref().ok_or(RenderError::NothingDrawn)?;
        let (width, height) = (target.extent.width, target.extent.height);
        let (bytes, offset, stride) = match target.mode {
            Readback::Copy => (target.readback.bytes()?, 0, width as usize * 4),
            Readback::InPlace => {
                let sub = vk::ImageSubresource {
                    aspect_mask: vk::ImageAspectFlags::COLOR,
                    mip_level: 0,
                    array_layer: 0,
                };
                // SAFETY: a plain query on a live linear image.
                let layout = unsafe {
                    self.gpu
                        .device
                        .get_image_subresource_layout(target.color.image, sub)
                };
                let bytes = target.color.mapped().ok_or(RenderError::NotMapped)?;
                (bytes, layout.offset as usize, layout.row_pitch as usize)
            }
        };
        let needed = offset + stride * (height as usize).saturating_sub(1) + width as usize * 4;
        if bytes.len() < needed {
            return Err(RenderError::FrameTooSmall { width, height });
        }
        Ok(Pixels {
            width,
            height,
            stride,
            bytes: &bytes[offset..needed],
        })
    }

    /// Like [`Renderer::read`], reusing `image`'s buffer.
    pub fn read_into(&self, image: &mut Image) -> Result<(), RenderError> {
        self.pixels()?.copy_into(image);
        Ok(())
    }
}

/// A frame's RGBA8 pixels in host memory, borrowed from the renderer.
#[derive(Debug, Clone, Copy)]
pub struct Pixels<'a> {
    pub width: u32,
    pub height: u32,
    /// Bytes from one row to the next.
    pub stride: usize,
    bytes: &'a [u8],
}

impl<'a> Pixels<'a> {
    /// Every row, `stride` bytes apart (the last is `width × 4` long).
    pub fn bytes(&self) -> &'a [u8] {
        self.bytes
    }

    /// Copies the frame into `image`, reusing its buffer.
    pub fn copy_into(&self, image: &mut Image) {
        image.width = self.width;
        image.height = self.height;
        image.rgba.clear();
        for y in 0..self.height {
            image.rgba.extend_from_slice(self.row(y));
        }
    }

    /// Row `y`, `width × 4` bytes.
    pub fn row(&self, y: u32) -> &'a [u8] {
        let start = y as usize * self.stride;
        &self.bytes[start..start + self.width as usize * 4]
    }
}

/// Whether the device can render into a linear, host-visible RGBA8 image
/// (with blending), so frames can be read with no copy.
fn linear_color_target(gpu: &Gpu) -> bool {
    // SAFETY: plain queries on a valid physical device.
    let (props, memory) = unsafe {
        (
            gpu.instance
                .get_physical_device_format_properties(gpu.physical, COLOR_FORMAT),
            gpu.instance
                .get_physical_device_memory_properties(gpu.physical),
        )
    };
    let needed =
        vk::FormatFeatureFlags::COLOR_ATTACHMENT | vk::FormatFeatureFlags::COLOR_ATTACHMENT_BLEND;
    // Only worth it when device memory is host memory (a CPU driver or a
    // unified-memory GPU); over a bus, reading in place is slower.
    let unified = memory.memory_types[..memory.memory_type_count as usize]
        .iter()
        .all(|t| {
            !t.property_flags
                .contains(vk::MemoryPropertyFlags::DEVICE_LOCAL)
                || t.property_flags
                    .contains(vk::MemoryPropertyFlags::HOST_VISIBLE)
        });
    props.linear_tiling_features.contains(needed) && unified
}

/// The sample count for `n`× MSAA, if the device offers it.
pub(crate) fn sample_count(gpu: &Gpu, n: u32) -> Result<vk::SampleCountFlags, RenderError> {
    let flags = match n {
        1 => vk::SampleCountFlags::TYPE_1,
        2 => vk::SampleCountFlags::TYPE_2,
        4 => vk::SampleCountFlags::TYPE_4,
        8 => vk::SampleCountFlags::TYPE_8,
        16 => vk::SampleCountFlags::TYPE_16,
        _ => {
            return Err(RenderError::Unsupported(format!(
                "{n}x MSAA: use 1, 2, 4, 8 or 16"
            )));
        }
    };
    if !gpu.max_samples.contains(flags) {
        return Err(RenderError::Unsupported(format!(
            "{n}x MSAA is not offered by {} (it offers {:?})",
            gpu.device_name, gpu.max_samples
        )));
    }
    Ok(flags)
}

/// Records the copy of `target`'s colour image into its readback buffer,
/// made visible to the host once the frame's fence signals.
fn record_copy(gpu: &Gpu, cmd: vk::CommandBuffer, target: &Target, extent: vk::Extent2D) {
    super::memory::record_readback(gpu, cmd, target.color.image, &target.readback, extent);
}

impl Drop for Renderer {
    fn drop(&mut self) {
        self.gpu.wait_idle();
        if let Some(mut t) = self.target.take() {
            t.destroy(&self.gpu);
        }
        self.frame.destroy(&self.gpu);
        self.pipelines.destroy(&self.gpu);
        // The Gpu (allocator, device, instance) drops after this.
    }
}
