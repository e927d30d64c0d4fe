//! Buffers and images with their memory from gpu-allocator. Each owner calls
//! `destroy` (with the device idle or the resource's last use fenced) before
//! the [`Gpu`] goes; destroying twice is harmless.
//! See <https://registry.khronos.org/vulkan/specs/1.3/html/vkspec.html#resources>.

use ash::vk;

use super::vk_err;
use gpu_allocator::MemoryLocation;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};

use super::gpu::Gpu;
use crate::RenderError;

/// Memory for a resource from the allocator.
fn allocate(
    gpu: &Gpu,
    requirements: vk::MemoryRequirements,
    location: MemoryLocation,
    linear: bool,
    name: &str,
) -> Result<Allocation, RenderError> {
    let mut allocator = gpu.allocator.lock().map_err(|_| RenderError::Poisoned)?;
    Ok(allocator.allocate(&AllocationCreateDesc {
        name,
        requirements,
        location,
        linear,
        allocation_scheme: AllocationScheme::GpuAllocatorManaged,
    })?)
}

/// Returns memory to the allocator.
fn free(gpu: &Gpu, allocation: Allocation) {
    if let Ok(mut alloc) = gpu.allocator.lock() {
        let _ = alloc.free(allocation);
    }
}

/// A host-visible buffer, mapped for its whole life.
#[derive(Debug, Default)]
pub struct HostBuffer {
    pub buffer: vk::Buffer,
    allocation: Option<Allocation>,
    pub capacity: u64,
    usage: vk::BufferUsageFlags,
}

impl HostBuffer {
    pub fn new(
        gpu: &Gpu,
        size: u64,
        usage: vk::BufferUsageFlags,
        location: MemoryLocation,
        name: &str,
    ) -> Result<HostBuffer, RenderError> {
        let info = vk::BufferCreateInfo::default()
            .size(size.max(16))
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        // SAFETY: a valid create info on a live device.
        let buffer = unsafe { gpu.device.create_buffer(&info, None) }
            .map_err(vk_err("creating a buffer"))?;
        // SAFETY: the buffer was just created on this device.
        let requirements = unsafe { gpu.device.get_buffer_memory_requirements(buffer) };
        let allocation = match allocate(gpu, requirements, location, true, name) {
            Ok(a) => a,
            Err(e) => {
                // SAFETY: the buffer is unbound and unused.
                unsafe { gpu.device.destroy_buffer(buffer, None) };
                return Err(e);
            }
        };
        // SAFETY: binding fresh memory of the required size and alignment to
        // a fresh buffer; the allocation outlives the buffer (freed after it).
        let bound = unsafe {
            gpu.device
                .bind_buffer_memory(buffer, allocation.memory(), allocation.offset())
        };
        if let Err(result) = bound {
            // SAFETY: the buffer is unbound and unused.
            unsafe { gpu.device.destroy_buffer(buffer, None) };
            free(gpu, allocation);
            return Err(vk_err("binding buffer memory")(result));
        }
        Ok(HostBuffer {
            buffer,
            allocation: Some(allocation),
            capacity: size.max(16),
            usage,
        })
    }

    /// Makes room for `size` bytes, replacing the buffer if it is too small.
    /// The caller guarantees the GPU no longer reads the old one.
    pub fn reserve(&mut self, gpu: &Gpu, size: u64, name: &str) -> Result<(), RenderError> {
        if size <= self.capacity && self.allocation.is_some() {
            return Ok(());
        }
        let usage = self.usage;
        self.destroy(gpu);
        *self = HostBuffer::new(
            gpu,
            size.next_power_of_two(),
            usage,
            MemoryLocation::CpuToGpu,
            name,
        )?;
        Ok(())
    }

    /// The mapped bytes.
    pub fn bytes_mut(&mut self) -> Result<&mut [u8], RenderError> {
        self.allocation
            .as_mut()
            .and_then(|a| a.mapped_slice_mut())
            .ok_or(RenderError::NotMapped)
    }

    pub fn bytes(&self) -> Result<&[u8], RenderError> {
        self.allocation
            .as_ref()
            .and_then(|a| a.mapped_slice())
            .ok_or(RenderError::NotMapped)
    }

    pub fn destroy(&mut self, gpu: &Gpu) {
        if let Some(a) = self.allocation.take() {
            // SAFETY: the owner guarantees the GPU is done with the buffer.
            unsafe { gpu.device.destroy_buffer(self.buffer, None) };
            free(gpu, a);
        }
        self.buffer = vk::Buffer::null();
    }
}

/// An image used as a render attachment, with its view.
#[derive(Debug, Default)]
pub struct Attachment {
    pub image: vk::Image,
    pub view: vk::ImageView,
    allocation: Option<Allocation>,
}

/// Where an attachment's image lives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Placement {
    /// Optimal tiling in device memory: the usual case.
    Device,
    /// Linear tiling in host-visible memory, so the host can read the
    /// rendered pixels with no copy (fast on CPU drivers like lavapipe).
    HostLinear,
}

/// What an attachment's image is: its format, what it is used for, the
/// aspects its view sees and its samples a pixel.
#[derive(Debug, Clone, Copy)]
pub struct Kind {
    pub format: vk::Format,
    pub usage: vk::ImageUsageFlags,
    pub aspect: vk::ImageAspectFlags,
    pub samples: vk::SampleCountFlags,
}

impl Kind {
    /// A transient stencil (and depth, where the format has it)
    /// attachment.
    pub fn stencil(format: vk::Format, samples: vk::SampleCountFlags) -> Kind {
        Kind {
            format,
            usage: vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT
                | vk::ImageUsageFlags::TRANSIENT_ATTACHMENT,
            aspect: stencil_aspects(format),
            samples,
        }
    }
}

impl Attachment {
    /// An attachment of `kind` in device memory.
    pub fn new(
        gpu: &Gpu,
        extent: vk::Extent2D,
        kind: Kind,
        name: &str,
    ) -> Result<Attachment, RenderError> {
        Attachment::placed(gpu, extent, kind, Placement::Device, name)
    }

    pub fn placed(
        gpu: &Gpu,
        extent: vk::Extent2D,
        kind: Kind,
        placement: Placement,
        name: &str,
    ) -> Result<Attachment, RenderError> {
        let Kind {
            format,
            usage,
            aspect,
            samples,
        } = kind;
        let (tiling, location, linear) = match placement {
            Placement::Device => (vk::ImageTiling::OPTIMAL, MemoryLocation::GpuOnly, false),
            Placement::HostLinear => (vk::ImageTiling::LINEAR, MemoryLocation::GpuToCpu, true),
        };
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(format)
            .extent(vk::Extent3D {
                width: extent.width,
                height: extent.height,
                depth: 1,
            })
            .mip_levels(1)
            .array_layers(1)
            .samples(samples)
            .tiling(tiling)
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        // SAFETY: a valid create info on a live device.
        let image =
            unsafe { gpu.device.create_image(&info, None) }.map_err(vk_err("creating an image"))?;
        // SAFETY: the image was just created on this device.
        let requirements = unsafe { gpu.device.get_image_memory_requirements(image) };
        let allocation = match allocate(gpu, requirements, location, linear, name) {
            Ok(a) => a,
            Err(e) => {
                // SAFETY: the image is unbound and unused.
                unsafe { gpu.device.destroy_image(image, None) };
                return Err(e);
            }
        };
        // SAFETY: fresh memory of the required size bound to a fresh image.
        let bound = unsafe {
            gpu.device
                .bind_image_memory(image, allocation.memory(), allocation.offset())
        };
        if let Err(result) = bound {
            // SAFETY: the image is unbound and unused.
            unsafe { gpu.device.destroy_image(image, None) };
            free(gpu, allocation);
            return Err(vk_err("binding image memory")(result));
        }
        let view = match image_view(gpu, image, format, aspect) {
            Ok(v) => v,
            Err(e) => {
                // SAFETY: the image is unused; its memory goes after it.
                unsafe { gpu.device.destroy_image(image, None) };
                free(gpu, allocation);
                return Err(e);
            }
        };
        Ok(Attachment {
            image,
            view,
            allocation: Some(allocation),
        })
    }

    /// The image's memory, when it is host-visible.
    pub fn mapped(&self) -> Option<&[u8]> {
        self.allocation.as_ref().and_then(|a| a.mapped_slice())
    }

    pub fn destroy(&mut self, gpu: &Gpu) {
        if let Some(a) = self.allocation.take() {
            // SAFETY: the owner guarantees the GPU is done with the image;
            // the view goes before the image, the memory after.
            unsafe {
                gpu.device.destroy_image_view(self.view, None);
                gpu.device.destroy_image(self.image, None);
            }
            free(gpu, a);
        }
    }
}

/// A 2D view of a whole image.
pub fn image_view(
    gpu: &Gpu,
    image: vk::Image,
    format: vk::Format,
    aspect: vk::ImageAspectFlags,
) -> Result<vk::ImageView, RenderError> {
    let info = vk::ImageViewCreateInfo::default()
        .image(image)
        .view_type(vk::ImageViewType::TYPE_2D)
        .format(format)
        .subresource_range(vk::ImageSubresourceRange {
            aspect_mask: aspect,
            base_mip_level: 0,
            level_count: 1,
            base_array_layer: 0,
            layer_count: 1,
        });
    // SAFETY: the image is live and the view matches its format.
    unsafe { gpu.device.create_image_view(&info, None) }.map_err(vk_err("creating an image view"))
}

/// The aspects of a stencil format (combined formats also have depth).
pub fn stencil_aspects(format: vk::Format) -> vk::ImageAspectFlags {
    if format == vk::Format::S8_UINT {
        vk::ImageAspectFlags::STENCIL
    } else {
        vk::ImageAspectFlags::STENCIL | vk::ImageAspectFlags::DEPTH
    }
}

/// Records the copy of a colour `image` (in TRANSFER_SRC_OPTIMAL, the
/// layout a pass that is read back ends in) into `readback`, which must
/// hold all of it, made visible to the host once the fence signals.
pub fn record_readback(
    gpu: &Gpu,
    cmd: vk::CommandBuffer,
    image: vk::Image,
    readback: &HostBuffer,
    extent: vk::Extent2D,
) {
    let region = whole_image(extent);
    // The copy's writes must be visible to the host after the fence.
    let to_host = vk::BufferMemoryBarrier::default()
        .src_access_mask(vk::AccessFlags::TRANSFER_WRITE)
        .dst_access_mask(vk::AccessFlags::HOST_READ)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .buffer(readback.buffer)
        .offset(0)
        .size(vk::WHOLE_SIZE);
    // SAFETY: recording into the caller's command buffer; the image is in
    // TRANSFER_SRC_OPTIMAL and the buffer is large enough for all of it
    // (the caller's guarantees).
    unsafe {
        gpu.device.cmd_copy_image_to_buffer(
            cmd,
            image,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            readback.buffer,
            &[region],
        );
        gpu.device.cmd_pipeline_barrier(
            cmd,
            vk::PipelineStageFlags::TRANSFER,
            vk::PipelineStageFlags::HOST,
            vk::DependencyFlags::empty(),
            &[],
            &[to_host],
            &[],
        );
    }
}

/// A copy between a whole colour image of `extent` and a tightly packed
/// buffer.
pub fn whole_image(extent: vk::Extent2D) -> vk::BufferImageCopy {
    vk::BufferImageCopy {
        buffer_offset: 0,
        buffer_row_length: 0,
        buffer_image_height: 0,
        image_subresource: vk::ImageSubresourceLayers {
            aspect_mask: vk::ImageAspectFlags::COLOR,
            mip_level: 0,
            base_array_layer: 0,
            layer_count: 1,
        },
        image_offset: vk::Offset3D::default(),
        image_extent: vk::Extent3D {
            width: extent.width,
            height: extent.height,
            depth: 1,
        },
    }
}
