//! Drawing into a window: the surface's swapchain, recreated whenever it is
//! out of date, suboptimal or resized, and skipped while the window has no
//! area (minimised). Two frames in flight.
//!
//! Owns, in creation order: the [`Gpu`] (with the surface), the frames
//! (command buffer, fence, mesh buffers, then an "acquired" semaphore), the
//! swapchain (images, views, a stencil and optional MSAA image,
//! framebuffers, one "rendered" semaphore per image), and the pipelines
//! (made for the swapchain's format). `Drop` waits for the device and
//! destroys them in reverse.
//! See <https://registry.khronos.org/vulkan/specs/1.3/html/vkspec.html#_wsi_swapchain>.

use ash::vk;

use super::vk_err;

use super::frame::{Frame, vk_rect};
use super::gpu::{Gpu, WindowHandles};
use super::memory::{Attachment, Kind, image_view};
use super::offscreen::sample_count;
use super::overlay::{Overlay, UiFrame};
use super::pipeline::Pipelines;
use super::surface;
use crate::{Antialias, RenderError, RenderOptions};
use toonface_core::geometry::Scene;
use toonface_core::geometry::damage::{DEFAULT_TOLERANCE_PX, Damage, Rect, damage};
use toonface_core::mesh::Mesh;

/// What a call to [`WindowRenderer::draw`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Presented {
    /// A frame reached the screen.
    Frame,
    /// Nothing to draw into (minimised, or the swapchain was just found out
    /// of date and will be recreated on the next call).
    Skipped,
    /// Nothing visible changed since the frame on the screen: nothing was
    /// drawn or presented.
    Unchanged,
}

#[derive(Debug)]
struct Swapchain {
    handle: vk::SwapchainKHR,
    format: vk::Format,
    extent: vk::Extent2D,
    images: Vec<vk::Image>,
    views: Vec<vk::ImageView>,
    stencil: Attachment,
    msaa: Option<Attachment>,
    framebuffers: Vec<vk::Framebuffer>,
    rendered: Vec<vk::Semaphore>,
    /// The scene each image shows (None: unknown, so it is redrawn whole).
    shown: Vec<Option<Scene>>,
    /// The image presented last.
    last: Option<usize>,
}

impl Swapchain {
    /// Whether the screen already shows `scene` (within the damage
    /// tolerance).
    fn shows(&self, scene: &Scene) -> bool {
        self.last
            .and_then(|i| self.shown[i].as_ref())
            .is_some_and(|old| damage(old, scene, DEFAULT_TOLERANCE_PX) == Damage::None)
    }

    /// Image `index` was presented showing `scene`.
    fn presented(&mut self, index: usize, scene: &Scene) {
        match &mut self.shown[index] {
            Some(s) => s.clone_from(scene),
            shown => *shown = Some(scene.clone()),
        }
        self.last = Some(index);
    }

    /// The rectangle image `index` lacks to show `scene`; None: redraw it
    /// whole (it shows nothing known, or already shows the scene because
    /// the pose came back to it, which is rare).
    fn lacks(&self, index: usize, scene: &Scene) -> Option<Rect> {
        let old = self.shown[index].as_ref()?;
        match damage(old, scene, DEFAULT_TOLERANCE_PX) {
            Damage::Area(r) => Some(r),
            Damage::None | Damage::Full => None,
        }
    }

    fn destroy(&mut self, gpu: &Gpu, loader: &ash::khr::swapchain::Device) {
        // SAFETY: the owner waited for the device; these objects are unused.
        unsafe {
            for s in self.rendered.drain(..) {
                gpu.device.destroy_semaphore(s, None);
            }
            for f in self.framebuffers.drain(..) {
                gpu.device.destroy_framebuffer(f, None);
            }
        }
        if let Some(m) = &mut self.msaa {
            m.destroy(gpu);
        }
        self.stencil.destroy(gpu);
        // SAFETY: as above; the images belong to the swapchain.
        unsafe {
            for v in self.views.drain(..) {
                gpu.device.destroy_image_view(v, None);
            }
            loader.destroy_swapchain(self.handle, None);
        }
        self.handle = vk::SwapchainKHR::null();
    }
}

#[derive(Debug)]
struct Slot {
    frame: Frame,
    acquired: vk::Semaphore,
}

/// Renders scenes into a window.
pub struct WindowRenderer {
    frames: Vec<Slot>,
    pipelines: Option<Pipelines>,
    swapchain: Option<Swapchain>,
    loader: ash::khr::swapchain::Device,
    current: usize,
    mesh: Mesh,
    options: RenderOptions,
    vsync: bool,
    size: (u32, u32),
    stale: bool,
    samples: vk::SampleCountFlags,
    /// egui over the face (the Editor), made on the first frame with panels.
    overlay: Option<Overlay>,
    /// egui texture changes not yet applied.
    ui_textures: egui::TexturesDelta,
    // Last: dropped after everything above has been destroyed in Drop.
    gpu: Gpu,
}

impl std::fmt::Debug for WindowRenderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WindowRenderer")
            .field("gpu", &self.gpu)
            .field("size", &self.size)
            .field("vsync", &self.vsync)
            .finish()
    }
}

impl WindowRenderer {
    /// `size` is the window's inner size in pixels; `vsync` false asks for
    /// the fastest present mode there is (mailbox, else immediate).
    pub fn new(
        handles: WindowHandles,
        size: (u32, u32),
        options: &RenderOptions,
        vsync: bool,
    ) -> Result<WindowRenderer, RenderError> {
        let gpu = Gpu::new(&options.gpu, options.validation, Some(handles))?;
        let samples = match options.antialias {
            Antialias::Msaa(n) => sample_count(&gpu, n)?,
            _ => vk::SampleCountFlags::TYPE_1,
        };
        let loader = ash::khr::swapchain::Device::new(&gpu.instance, &gpu.device);
        let mut r = WindowRenderer {
            frames: Vec::new(),
            pipelines: None,
            swapchain: None,
            loader,
            current: 0,
            mesh: Mesh::default(),
            options: options.clone(),
            vsync,
            size,
            stale: true,
            samples,
            overlay: None,
            ui_textures: egui::TexturesDelta::default(),
            gpu,
        };
        for _ in 0..2 {
            let frame = Frame::new(&r.gpu)?;
            let info = vk::SemaphoreCreateInfo::default();
            // SAFETY: valid create info on a live device.
            let acquired = match unsafe { r.gpu.device.create_semaphore(&info, None) } {
                Ok(s) => s,
                Err(result) => {
                    let mut frame = frame;
                    frame.destroy(&r.gpu);
                    return Err(RenderError::Vulkan {
                        what: "creating a semaphore",
                        result,
                    });
                }
            };
            r.frames.push(Slot { frame, acquired });
        }
        Ok(r)
    }

    pub fn device_name(&self) -> &str {
        &self.gpu.device_name
    }

    pub fn validation_messages(&self) -> Vec<String> {
        self.gpu.validation_messages()
    }

    /// The window changed size; the swapchain follows on the next draw.
    pub fn resize(&mut self, width: u32, height: u32) {
        if (width, height) != self.size {
            self.size = (width, height);
            self.stale = true;
        }
    }

    /// Draws one frame. `pose` fills `scene` for the image size it is given
    /// (the swapchain's, which can differ from the window's for a moment).
    /// With `ui`, egui's panels are drawn over the face.
    pub fn draw(
        &mut self,
        pose: &mut dyn FnMut(u32, u32, &mut Scene),
        scene: &mut Scene,
        ui: Option<UiFrame>,
    ) -> Result<Presented, RenderError> {
        // egui's texture changes wait here until a frame applies them (a
        // skipped frame must not lose the font texture).
        let ui = ui.map(|mut u| {
            self.ui_textures.append(std::mem::take(&mut u.textures));
            u
        });
        let ui = ui.as_ref();
        if self.size.0 == 0 || self.size.1 == 0 {
            return Ok(Presented::Skipped);
        }
        if self.stale || self.swapchain.is_none() {
            self.recreate()?;
        }
        if ui.is_some() {
            self.prepare_overlay()?;
        }
        let (Some(sc), Some(pipelines)) = (&mut self.swapchain, &self.pipelines) else {
            return Ok(Presented::Skipped);
        };
        pose(sc.extent.width, sc.extent.height, scene);
        // Damage redraws keep the rest of an image; the Editor's panels
        // (and MSAA) redraw whole frames.
        let keep = ui.is_none() && pipelines.render_pass_keep != vk::RenderPass::null();
        if keep && sc.shows(scene) {
            return Ok(Presented::Unchanged);
        }
        let slot = &mut self.frames[self.current];
        slot.frame.wait(&self.gpu)?;
        let Some((index, suboptimal)) = acquire(&self.loader, sc.handle, slot.acquired)? else {
            self.stale = true;
            return Ok(Presented::Skipped);
        };
        self.stale |= suboptimal;
        let damaged = sc.lacks(index, scene).filter(|_| keep);
        self.mesh.build(scene, self.options.antialias.edges());
        slot.frame.upload(&self.gpu, &self.mesh)?;
        slot.frame.begin(&self.gpu)?;
        let target = super::frame::Target {
            framebuffer: sc.framebuffers[index],
            extent: sc.extent,
            clear: self.options.clear_color(),
            damage: damaged.map(vk_rect),
        };
        let (gpu, overlay) = (&self.gpu, &mut self.overlay);
        record(&slot.frame, gpu, pipelines, target, &self.mesh, overlay, ui);
        let rendered = sc.rendered[index];
        let stage = vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT;
        slot.frame
            .submit(&self.gpu, Some((slot.acquired, stage)), Some(rendered))?;
        let region = damaged.filter(|_| self.gpu.incremental_present);
        let result = present(
            &self.loader,
            self.gpu.queue,
            sc.handle,
            index,
            rendered,
            region,
        );
        sc.presented(index, scene);
        if let (Some(o), Some(_)) = (self.overlay.as_mut(), ui) {
            o.free(&self.gpu, &self.ui_textures)?;
            self.ui_textures.free.clear();
        }
        self.current = (self.current + 1) % self.frames.len();
        self.presented(result)
    }

    /// What a present's result means: out of date or suboptimal marks the
    /// swapchain for recreation (the frame still counts).
    fn presented(&mut self, result: Result<bool, vk::Result>) -> Result<Presented, RenderError> {
        match result {
            Ok(false) => Ok(Presented::Frame),
            Ok(true) | Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => {
                self.stale = true;
                Ok(Presented::Frame)
            }
            Err(result) => Err(RenderError::Vulkan {
                what: "presenting",
                result,
            }),
        }
    }

    /// Forgets what the images show, so the next draw redraws and presents
    /// a whole frame (the window system lost the window's contents).
    pub fn invalidate(&mut self) {
        if let Some(sc) = &mut self.swapchain {
            sc.shown.iter_mut().for_each(|s| *s = None);
        }
    }

    /// Makes the egui overlay (or points it at a new render pass) and
    /// uploads the frame's new textures.
    fn prepare_overlay(&mut self) -> Result<(), RenderError> {
        let Some(pipelines) = &self.pipelines else {
            return Ok(());
        };
        if self.samples != vk::SampleCountFlags::TYPE_1 {
            return Err(RenderError::Unsupported(
                "panels draw over single-sampled frames; use --antialias fringe".into(),
            ));
        }
        match &mut self.overlay {
            Some(o) => o.set_render_pass(pipelines.render_pass)?,
            None => {
                // Two egui draws a frame (under and over the face) per frame in flight.
                let o = Overlay::new(&self.gpu, pipelines.render_pass, 2 * self.frames.len())?;
                self.overlay = Some(o);
            }
        }
        if let Some(o) = &mut self.overlay {
            o.upload(&self.gpu, &self.ui_textures)?;
            self.ui_textures.set.clear();
        }
        Ok(())
    }

    /// Builds the swapchain for the current window size, replacing any old
    /// one.
    /// <https://registry.khronos.org/vulkan/specs/1.3/html/vkspec.html#vkCreateSwapchainKHR>
    fn recreate(&mut self) -> Result<(), RenderError> {
        self.gpu.wait_idle();
        let Some(c) = surface::choose(&self.gpu, self.size, self.vsync)? else {
            // Minimised: keep the old swapchain (if any) until we have area.
            return Ok(());
        };
        let old = self
            .swapchain
            .as_ref()
            .map(|s| s.handle)
            .unwrap_or_default();
        let info = vk::SwapchainCreateInfoKHR::default()
            .surface(c.surface)
            .min_image_count(c.count)
            .image_format(c.format.format)
            .image_color_space(c.format.color_space)
            .image_extent(c.extent)
            .image_array_layers(1)
            .image_usage(vk::ImageUsageFlags::COLOR_ATTACHMENT)
            .image_sharing_mode(vk::SharingMode::EXCLUSIVE)
            .pre_transform(c.transform)
            .composite_alpha(c.alpha)
            .present_mode(c.mode)
            .clipped(true)
            .old_swapchain(old);
        // SAFETY: the surface is live; the old swapchain (if any) is retired
        // by this call and destroyed below after the device is idle.
        let handle = unsafe { self.loader.create_swapchain(&info, None) }
            .map_err(vk_err("creating the swapchain"))?;
        if let Some(mut old) = self.swapchain.take() {
            old.destroy(&self.gpu, &self.loader);
        }
        let mut sc = Swapchain {
            handle,
            format: c.format.format,
            extent: c.extent,
            images: Vec::new(),
            views: Vec::new(),
            stencil: Attachment::default(),
            msaa: None,
            framebuffers: Vec::new(),
            rendered: Vec::new(),
            shown: Vec::new(),
            last: None,
        };
        let built = self
            .pipelines_for(c.format.format)
            .and_then(|()| self.fill(&mut sc));
        if let Err(e) = built {
            sc.destroy(&self.gpu, &self.loader);
            return Err(e);
        }
        log::info!(
            "swapchain {}x{} {:?} {:?}, {} images",
            c.extent.width,
            c.extent.height,
            c.format.format,
            c.mode,
            sc.images.len()
        );
        self.swapchain = Some(sc);
        self.stale = false;
        Ok(())
    }

    /// Pipelines for `format`: a new format needs new ones (their render
    /// pass names it).
    fn pipelines_for(&mut self, format: vk::Format) -> Result<(), RenderError> {
        if self
            .pipelines
            .as_ref()
            .is_some_and(|p| p.color_format != format)
            && let Some(mut p) = self.pipelines.take()
        {
            p.destroy(&self.gpu);
        }
        if self.pipelines.is_none() {
            self.pipelines = Some(Pipelines::new(
                &self.gpu,
                format,
                vk::ImageLayout::PRESENT_SRC_KHR,
                self.samples,
            )?);
        }
        Ok(())
    }

    fn fill(&self, sc: &mut Swapchain) -> Result<(), RenderError> {
        let Some(pipelines) = &self.pipelines else {
            return Err(RenderError::Unsupported("no pipelines".into()));
        };
        // SAFETY: the swapchain was just created.
        sc.images = unsafe { self.loader.get_swapchain_images(sc.handle) }
            .map_err(vk_err("listing swapchain images"))?;
        for image in &sc.images {
            sc.views.push(image_view(
                &self.gpu,
                *image,
                sc.format,
                vk::ImageAspectFlags::COLOR,
            )?);
        }
        let stencil = Kind::stencil(self.gpu.stencil_format, self.samples);
        sc.stencil = Attachment::new(&self.gpu, sc.extent, stencil, "window stencil")?;
        if self.samples != vk::SampleCountFlags::TYPE_1 {
            let msaa = Kind {
                format: sc.format,
                usage: vk::ImageUsageFlags::COLOR_ATTACHMENT
                    | vk::ImageUsageFlags::TRANSIENT_ATTACHMENT,
                aspect: vk::ImageAspectFlags::COLOR,
                samples: self.samples,
            };
            sc.msaa = Some(Attachment::new(&self.gpu, sc.extent, msaa, "window msaa")?);
        }
        for view in &sc.views {
            let views = match &sc.msaa {
                Some(m) => vec![m.view, sc.stencil.view, *view],
                None => vec![*view, sc.stencil.view],
            };
            let info = vk::FramebufferCreateInfo::default()
                .render_pass(pipelines.render_pass)
                .attachments(&views)
                .width(sc.extent.width)
                .height(sc.extent.height)
                .layers(1);
            // SAFETY: the views match the render pass's attachments.
            let fb = unsafe { self.gpu.device.create_framebuffer(&info, None) }
                .map_err(vk_err("creating a framebuffer"))?;
            sc.framebuffers.push(fb);
            // SAFETY: valid create info.
            let s = unsafe {
                self.gpu
                    .device
                    .create_semaphore(&vk::SemaphoreCreateInfo::default(), None)
            }
            .map_err(vk_err("creating a semaphore"))?;
            sc.rendered.push(s);
            sc.shown.push(None);
        }
        Ok(())
    }
}

/// The next swapchain image and whether the swapchain is suboptimal; None
/// when it is out of date.
/// <https://registry.khronos.org/vulkan/specs/1.3/html/vkspec.html#vkAcquireNextImageKHR>
fn acquire(
    loader: &ash::khr::swapchain::Device,
    swapchain: vk::SwapchainKHR,
    signal: vk::Semaphore,
) -> Result<Option<(usize, bool)>, RenderError> {
    // SAFETY: the swapchain is live and the semaphore unsignalled (its last
    // use was waited on by the frame whose fence the caller just waited).
    let acquired =
        unsafe { loader.acquire_next_image(swapchain, u64::MAX, signal, vk::Fence::null()) };
    match acquired {
        Ok((index, suboptimal)) => Ok(Some((index as usize, suboptimal))),
        Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => Ok(None),
        Err(result) => Err(vk_err("acquiring a swapchain image")(result)),
    }
}

/// Records a frame into `frame`'s command buffer: egui's layer under the
/// face (the Editor's sketch), the face, then egui's panels over it.
fn record(
    frame: &Frame,
    gpu: &Gpu,
    pipelines: &Pipelines,
    target: super::frame::Target,
    mesh: &Mesh,
    overlay: &mut Option<Overlay>,
    ui: Option<&UiFrame>,
) {
    let overlay = std::cell::RefCell::new(overlay);
    let draw = |cmd, prims: &[egui::ClippedPrimitive], ppp| {
        if let Some(o) = overlay.borrow_mut().as_mut()
            && let Err(e) = o.record(cmd, target.extent, ppp, prims)
        {
            log::warn!("{e}");
        }
    };
    let mut under = |cmd| {
        if let Some(ui) = ui.filter(|u| !u.under.is_empty()) {
            draw(cmd, &ui.under, ui.pixels_per_point);
        }
    };
    let mut over = |cmd| {
        if let Some(ui) = ui {
            draw(cmd, &ui.primitives, ui.pixels_per_point);
        }
    };
    frame.record_pass(
        gpu,
        pipelines,
        target,
        mesh,
        Some(&mut under),
        Some(&mut over),
    );
}

/// Queues image `index` for presentation once `rendered` is signalled.
/// <https://registry.khronos.org/vulkan/specs/1.3/html/vkspec.html#vkQueuePresentKHR>
/// With `region` (incremental present on), only that rectangle is named as
/// changed, so the window system need not copy the rest.
fn present(
    loader: &ash::khr::swapchain::Device,
    queue: vk::Queue,
    swapchain: vk::SwapchainKHR,
    index: usize,
    rendered: vk::Semaphore,
    region: Option<Rect>,
) -> Result<bool, vk::Result> {
    let waits = [rendered];
    let swapchains = [swapchain];
    let indices = [index as u32];
    let rects: Vec<vk::RectLayerKHR> = region
        .map(vk_rect)
        .map(|r| vk::RectLayerKHR {
            offset: r.offset,
            extent: r.extent,
            layer: 0,
        })
        .into_iter()
        .collect();
    let regions = [vk::PresentRegionKHR::default().rectangles(&rects)];
    let mut incremental = vk::PresentRegionsKHR::default().regions(&regions);
    let mut info = vk::PresentInfoKHR::default()
        .wait_semaphores(&waits)
        .swapchains(&swapchains)
        .image_indices(&indices);
    if region.is_some() {
        info = info.push_next(&mut incremental);
    }
    // SAFETY: the image was acquired and its rendering is submitted to
    // signal `rendered`, which presentation waits on.
    unsafe { loader.queue_present(queue, &info) }
}

impl Drop for WindowRenderer {
    fn drop(&mut self) {
        self.gpu.wait_idle();
        // Reverse creation order: the overlay (it shares the allocator),
        // pipelines (made for the first swapchain's format), the swapchain,
        // then the frames.
        if let Some(o) = self.overlay.take() {
            o.destroy(&self.gpu);
        }
        self.ui_textures.clear();
        if let Some(mut p) = self.pipelines.take() {
            p.destroy(&self.gpu);
        }
        if let Some(mut sc) = self.swapchain.take() {
            sc.destroy(&self.gpu, &self.loader);
        }
        for slot in self.frames.iter_mut().rev() {
            // SAFETY: the device is idle.
            unsafe { self.gpu.device.destroy_semaphore(slot.acquired, None) };
            slot.frame.destroy(&self.gpu);
        }
        // The Gpu (allocator, device, surface, instance) drops after this.
    }
}
