//! The Vulkan instance, the validation messenger, the chosen device, its
//! queue and the memory allocator: everything a renderer shares.
//!
//! Created in this order and destroyed in reverse by [`Gpu`]'s `Drop`:
//! entry (loader) → instance → debug messenger → surface → device → allocator.
//! See <https://registry.khronos.org/vulkan/specs/1.3/html/vkspec.html#fundamentals-objectmodel-lifetime>.

use std::ffi::{CStr, CString, c_void};
use std::mem::ManuallyDrop;
use std::sync::{Arc, Mutex};

use ash::vk;

use super::vk_err;
use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};
use raw_window_handle::{RawDisplayHandle, RawWindowHandle};

use super::super::{GpuChoice, RenderError, Validation};

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

/// Messages from the validation layer (severity warning or error).
pub type Messages = Arc<Mutex<Vec<String>>>;

/// The shared Vulkan objects.
pub struct Gpu {
    _entry: ash::Entry,
    pub instance: ash::Instance,
    debug: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    /// Kept alive for the messenger's user-data pointer.
    messages: Box<Messages>,
    pub surface: Option<(ash::khr::surface::Instance, vk::SurfaceKHR)>,
    pub physical: vk::PhysicalDevice,
    pub device_name: String,
    pub device: ash::Device,
    pub queue: vk::Queue,
    pub queue_family: u32,
    pub allocator: ManuallyDrop<Mutex<Allocator>>,
    pub stencil_format: vk::Format,
    pub max_samples: vk::SampleCountFlags,
}

impl std::fmt::Debug for Gpu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Gpu")
            .field("device", &self.device_name)
            .finish()
    }
}

/// A window to present to: its raw handles, taken from winit.
#[derive(Debug, Clone, Copy)]
pub struct WindowHandles {
    pub display: RawDisplayHandle,
    pub window: RawWindowHandle,
}

unsafe extern "system" fn on_message(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut c_void,
) -> vk::Bool32 {
    // SAFETY: the layer passes a valid callback-data struct for the length
    // of the call; `user` is the Box<Messages> this module registered, which
    // outlives the messenger (destroyed first in Drop).
    let (text, messages) = unsafe {
        let text = if data.is_null() || (*data).p_message.is_null() {
            "(no message)".to_string()
        } else {
            CStr::from_ptr((*data).p_message)
                .to_string_lossy()
                .into_owned()
        };
        (text, &*(user as *const Messages))
    };
    let line = format!("{severity:?}: {text}");
    log::error!("vulkan validation: {line}");
    if let Ok(mut m) = messages.lock() {
        m.push(line);
    }
    vk::FALSE
}

impl Gpu {
    /// Loads Vulkan and picks a device. With `window`, also creates the
    /// surface and picks a device and queue that can present to it.
    pub fn new(
        gpu: &GpuChoice,
        validation: Validation,
        window: Option<WindowHandles>,
    ) -> Result<Gpu, RenderError> {
        // SAFETY: loading the system's Vulkan loader library; ash keeps the
        // library loaded for the life of the entry, which Gpu owns.
        let entry =
            unsafe { ash::Entry::load() }.map_err(|e| RenderError::NoVulkan(e.to_string()))?;

        // SAFETY: plain queries on a loaded entry.
        let layers = unsafe { entry.enumerate_instance_layer_properties() }.unwrap_or_default();
        let has_layer = layers
            .iter()
            .any(|l| l.layer_name_as_c_str().is_ok_and(|n| n == VALIDATION_LAYER));
        let validate = match validation {
            Validation::Off => false,
            Validation::IfAvailable => has_layer,
            Validation::Required if has_layer => true,
            Validation::Required => return Err(RenderError::NoValidationLayer),
        };

        let mut extensions: Vec<*const i8> = Vec::new();
        if let Some(w) = window {
            let required = ash_window::enumerate_required_extensions(w.display)
                .map_err(vk_err("listing the surface extensions"))?;
            extensions.extend_from_slice(required);
        }
        if validate {
            extensions.push(ash::ext::debug_utils::NAME.as_ptr());
        }
        let layer_names = if validate {
            vec![VALIDATION_LAYER.as_ptr()]
        } else {
            vec![]
        };
        let app_name = CString::new("toonface").unwrap_or_default();
        let app = vk::ApplicationInfo::default()
            .application_name(&app_name)
            .application_version(1)
            .engine_name(&app_name)
            .api_version(vk::API_VERSION_1_1);
        let create = vk::InstanceCreateInfo::default()
            .application_info(&app)
            .enabled_layer_names(&layer_names)
            .enabled_extension_names(&extensions);
        // SAFETY: the create info and everything it points to live until the
        // call returns.
        let instance =
            unsafe { entry.create_instance(&create, None) }.map_err(|result| match result {
                vk::Result::ERROR_INCOMPATIBLE_DRIVER => {
                    RenderError::NoDevice("no Vulkan driver is installed".into())
                }
                result => RenderError::Vulkan {
                    what: "creating the Vulkan instance",
                    result,
                },
            })?;

        let messages: Box<Messages> = Box::default();
        let debug = if validate {
            let loader = ash::ext::debug_utils::Instance::new(&entry, &instance);
            let info = vk::DebugUtilsMessengerCreateInfoEXT::default()
                .message_severity(
                    vk::DebugUtilsMessageSeverityFlagsEXT::WARNING
                        | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR,
                )
                .message_type(
                    vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                        | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                        | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
                )
                .pfn_user_callback(Some(on_message))
                .user_data(&*messages as *const Messages as *mut c_void);
            // SAFETY: the user data is the boxed Messages Gpu keeps until
            // after the messenger is destroyed.
            let messenger = unsafe { loader.create_debug_utils_messenger(&info, None) }
                .map_err(vk_err("creating the validation messenger"))?;
            Some((loader, messenger))
        } else {
            None
        };

        // From here on, a failure must clean up what exists: build a partial
        // Gpu-like guard by hand.
        let cleanup = |surface: Option<(ash::khr::surface::Instance, vk::SurfaceKHR)>| {
            // SAFETY: destroying objects created above, in reverse order,
            // none of which is in use.
            unsafe {
                if let Some((loader, s)) = surface {
                    loader.destroy_surface(s, None);
                }
                if let Some((loader, m)) = &debug {
                    loader.destroy_debug_utils_messenger(*m, None);
                }
                instance.destroy_instance(None);
            }
        };

        let surface = match window {
            Some(w) => {
                // SAFETY: the handles come from a live winit window that the
                // caller keeps alive longer than this Gpu.
                let s = unsafe {
                    ash_window::create_surface(&entry, &instance, w.display, w.window, None)
                };
                match s {
                    Ok(s) => Some((ash::khr::surface::Instance::new(&entry, &instance), s)),
                    Err(result) => {
                        cleanup(None);
                        return Err(RenderError::Vulkan {
                            what: "creating the window surface",
                            result,
                        });
                    }
                }
            }
            None => None,
        };

        let picked = match pick_device(&instance, gpu, surface.as_ref()) {
            Ok(p) => p,
            Err(e) => {
                cleanup(surface);
                return Err(e);
            }
        };
        let (physical, queue_family, device_name) = picked;

        let priorities = [1.0f32];
        let queues = [vk::DeviceQueueCreateInfo::default()
            .queue_family_index(queue_family)
            .queue_priorities(&priorities)];
        let device_extensions = if surface.is_some() {
            vec![ash::khr::swapchain::NAME.as_ptr()]
        } else {
            vec![]
        };
        let device_info = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queues)
            .enabled_extension_names(&device_extensions);
        // SAFETY: the physical device came from this instance; the create
        // info lives until the call returns.
        let device = match unsafe { instance.create_device(physical, &device_info, None) } {
            Ok(d) => d,
            Err(result) => {
                cleanup(surface);
                return Err(RenderError::Vulkan {
                    what: "creating the device",
                    result,
                });
            }
        };
        // SAFETY: queue 0 of a family the device was created with.
        let queue = unsafe { device.get_device_queue(queue_family, 0) };

        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance.clone(),
            device: device.clone(),
            physical_device: physical,
            debug_settings: Default::default(),
            buffer_device_address: false,
            allocation_sizes: Default::default(),
        });
        let allocator = match allocator {
            Ok(a) => a,
            Err(e) => {
                // SAFETY: the device is idle and unused.
                unsafe { device.destroy_device(None) };
                cleanup(surface);
                return Err(RenderError::Allocation(e));
            }
        };

        let stencil_format = [
            vk::Format::S8_UINT,
            vk::Format::D24_UNORM_S8_UINT,
            vk::Format::D32_SFLOAT_S8_UINT,
        ]
        .into_iter()
        .find(|f| {
            // SAFETY: a plain query on a valid physical device.
            let props = unsafe { instance.get_physical_device_format_properties(physical, *f) };
            props
                .optimal_tiling_features
                .contains(vk::FormatFeatureFlags::DEPTH_STENCIL_ATTACHMENT)
        })
        .unwrap_or(vk::Format::D24_UNORM_S8_UINT);
        // SAFETY: a plain query on a valid physical device.
        let limits = unsafe { instance.get_physical_device_properties(physical) }.limits;
        let max_samples =
            limits.framebuffer_color_sample_counts & limits.framebuffer_stencil_sample_counts;

        log::info!(
            "rendering on {device_name} (stencil {stencil_format:?}, validation {validate})"
        );
        Ok(Gpu {
            _entry: entry,
            instance,
            debug,
            messages,
            surface,
            physical,
            device_name,
            device,
            queue,
            queue_family,
            allocator: ManuallyDrop::new(Mutex::new(allocator)),
            stencil_format,
            max_samples,
        })
    }

    /// What the validation layer has reported so far.
    pub fn validation_messages(&self) -> Vec<String> {
        self.messages.lock().map(|m| m.clone()).unwrap_or_default()
    }

    /// Waits until the device has finished all submitted work.
    pub fn wait_idle(&self) {
        // SAFETY: waiting on a valid device; an error (device lost) leaves
        // nothing else to do before destruction.
        let _ = unsafe { self.device.device_wait_idle() };
    }
}

/// The device `choice` asks for: a named one, or the best kind available
/// (discrete, integrated, virtual, then CPU), with a graphics queue that
/// can present to `surface` when there is one.
fn pick_device(
    instance: &ash::Instance,
    choice: &GpuChoice,
    surface: Option<&(ash::khr::surface::Instance, vk::SurfaceKHR)>,
) -> Result<(vk::PhysicalDevice, u32, String), RenderError> {
    // SAFETY: enumerating devices of a valid instance.
    let devices =
        unsafe { instance.enumerate_physical_devices() }.map_err(vk_err("listing devices"))?;
    let mut candidates = Vec::new();
    for physical in devices {
        // SAFETY: plain queries on a device this instance enumerated.
        let (props, families) = unsafe {
            (
                instance.get_physical_device_properties(physical),
                instance.get_physical_device_queue_family_properties(physical),
            )
        };
        let name = props
            .device_name_as_c_str()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|_| "unnamed device".into());
        let family = families.iter().enumerate().position(|(i, f)| {
            let graphics = f.queue_flags.contains(vk::QueueFlags::GRAPHICS);
            let present = match surface {
                // SAFETY: the surface and device belong to this instance.
                Some((loader, s)) => unsafe {
                    loader
                        .get_physical_device_surface_support(physical, i as u32, *s)
                        .unwrap_or(false)
                },
                None => true,
            };
            graphics && present
        });
        let rank = match props.device_type {
            vk::PhysicalDeviceType::DISCRETE_GPU => 0,
            vk::PhysicalDeviceType::INTEGRATED_GPU => 1,
            vk::PhysicalDeviceType::VIRTUAL_GPU => 2,
            vk::PhysicalDeviceType::CPU => 3,
            _ => 4,
        };
        candidates.push((rank, physical, family, name));
    }
    let names: Vec<String> = candidates.iter().map(|c| c.3.clone()).collect();
    if candidates.is_empty() {
        return Err(RenderError::NoDevice(
            "the Vulkan loader found no device".into(),
        ));
    }
    let usable = |c: &&(i32, vk::PhysicalDevice, Option<usize>, String)| c.2.is_some();
    let chosen = match choice {
        GpuChoice::Auto => candidates.iter().filter(usable).min_by_key(|c| c.0),
        GpuChoice::Named(want) => {
            let want = want.to_lowercase();
            let found = candidates
                .iter()
                .filter(|c| c.3.to_lowercase().contains(&want))
                .find(usable);
            if found.is_none() {
                return Err(RenderError::NoSuchGpu {
                    wanted: want,
                    available: names,
                });
            }
            found
        }
    };
    match chosen {
        Some((_, physical, Some(family), name)) => Ok((*physical, *family as u32, name.clone())),
        _ => Err(RenderError::NoDevice(format!(
            "no device can draw{} (found: {})",
            if surface.is_some() {
                " to this window"
            } else {
                ""
            },
            names.join(", ")
        ))),
    }
}

impl Drop for Gpu {
    fn drop(&mut self) {
        self.wait_idle();
        // SAFETY: every object created from the device has been destroyed
        // by its owner before this Gpu drops (owners hold the Gpu and
        // destroy their resources first); the allocator goes before the
        // device, the device before the surface and instance.
        unsafe {
            ManuallyDrop::drop(&mut self.allocator);
            self.device.destroy_device(None);
            if let Some((loader, s)) = self.surface.take() {
                loader.destroy_surface(s, None);
            }
            if let Some((loader, m)) = self.debug.take() {
                loader.destroy_debug_utils_messenger(m, None);
            }
            self.instance.destroy_instance(None);
        }
    }
}
