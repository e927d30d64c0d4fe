//! Raw Vulkan through `ash`: the renderer's only module where `unsafe` is
//! allowed (the binary's `app::synth::espeak` and `app::audio` are the others).
//! Every unsafe block carries a `// SAFETY:` line saying why it holds.
//!
//! One file per concept: [`gpu`] (instance, validation, device, allocator),
//! [`memory`] (buffers, images), [`pipeline`] (render pass, stencil
//! pipelines, shaders), [`frame`] (command buffer, fence, mesh buffers),
//! [`offscreen`] (headless rendering and readback), [`head`] (a face's
//! image on a 3D head, headless), [`swapchain`] (a
//! window's surface and swapchain), [`overlay`] (egui panels drawn over
//! the face, for the Editor).
//!
//! Destruction order: every owner destroys its objects in reverse creation
//! order after waiting for the device, and holds the [`gpu::Gpu`] last so
//! the allocator, device and instance go after everything made from them.
#![allow(unsafe_code)]

pub mod frame;
pub mod gpu;
pub mod head;
pub mod memory;
pub mod offscreen;
pub mod overlay;
pub mod pipeline;
pub mod surface;
pub mod swapchain;

/// Turns a failed Vulkan call into an error saying what was being done.
pub(crate) fn vk_err(what: &'static str) -> impl Fn(ash::vk::Result) -> crate::RenderError {
    move |result| crate::RenderError::Vulkan { what, result }
}
