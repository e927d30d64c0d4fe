//! toonface-render: drawing a posed face with raw Vulkan (`ash`), offscreen
//! or in a [`window`]. The core's `mesh` tessellates the face (pure); the
//! [`vulkan`] module draws it and holds this crate's `unsafe` blocks (each
//! with its SAFETY line); here are the options and the image they produce.

#![deny(unsafe_code)]
#![warn(missing_debug_implementations)]

mod painter;
pub mod soft;
pub mod vulkan;
pub mod window;

use toonface_core::face::Color;
use toonface_core::mesh::Edges;

pub use vulkan::gpu::WindowHandles;
pub use vulkan::head::{HeadRenderer, HeadView};
pub use vulkan::offscreen::{Pixels, Renderer};
pub use vulkan::swapchain::{Presented, WindowRenderer};

/// How edges are smoothed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Antialias {
    /// A one-pixel alpha fringe along outlines: cheap on a CPU driver.
    Fringe,
    /// `n`× multisampling (no fringe): for real GPUs.
    Msaa(u32),
    /// Hard edges.
    None,
}

impl Antialias {
    /// The mesh edges this smoothing draws.
    pub fn edges(self) -> Edges {
        match self {
            Antialias::Fringe => Edges::Fringe,
            Antialias::Msaa(_) | Antialias::None => Edges::Hard,
        }
    }
}

/// Which device to render on.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum GpuChoice {
    /// A real GPU when there is one, else the best there is (lavapipe).
    Auto,
    /// The first device whose name contains this (case-insensitive).
    Named(String),
}

/// Whether to load the Khronos validation layer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Validation {
    Off,
    /// When it is installed.
    IfAvailable,
    /// Fail if it is not installed.
    Required,
}

impl Validation {
    /// From `TOONFACE_VALIDATION`: `1`/`on` require it, `auto` uses it if
    /// installed; unset or anything else turns it off.
    pub fn from_env() -> Validation {
        match std::env::var("TOONFACE_VALIDATION").as_deref() {
            Ok("1" | "on" | "required") => Validation::Required,
            Ok("auto") => Validation::IfAvailable,
            _ => Validation::Off,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct RenderOptions {
    pub background: Color,
    pub antialias: Antialias,
    pub gpu: GpuChoice,
    pub validation: Validation,
}

impl Default for RenderOptions {
    fn default() -> RenderOptions {
        RenderOptions {
            background: Color::rgb(0x2d, 0x3b, 0x4f),
            antialias: Antialias::Fringe,
            gpu: GpuChoice::Auto,
            validation: Validation::from_env(),
        }
    }
}

impl RenderOptions {
    /// The colour a frame is cleared to, as Vulkan takes it.
    pub fn clear_color(&self) -> [f32; 4] {
        let bg = self.background;
        [bg.r, bg.g, bg.b, bg.a].map(|c| c as f32 / 255.0)
    }
}

/// Why rendering failed.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(
        "Vulkan is not available ({0}). Install the loader and a driver: \
         apt-get install libvulkan1 mesa-vulkan-drivers (lavapipe renders on the CPU)"
    )]
    NoVulkan(String),
    #[error(
        "no usable Vulkan device: {0}. Install mesa-vulkan-drivers for lavapipe, the CPU driver"
    )]
    NoDevice(String),
    #[error("no Vulkan device matches --gpu {wanted:?}; available: {}", available.join(", "))]
    NoSuchGpu {
        wanted: String,
        available: Vec<String>,
    },
    #[error(
        "the Khronos validation layer was asked for (TOONFACE_VALIDATION) but is not installed: \
         apt-get install vulkan-validationlayers"
    )]
    NoValidationLayer,
    #[error("{what} failed: {result}")]
    Vulkan {
        what: &'static str,
        result: ash::vk::Result,
    },
    #[error("GPU memory: {0}")]
    Allocation(#[from] gpu_allocator::AllocationError),
    #[error("{0}")]
    Unsupported(String),
    #[error("GPU memory that should be readable by the CPU is not mapped")]
    NotMapped,
    #[error("no frame has been drawn yet to read")]
    NothingDrawn,
    #[error("the frame in GPU memory is smaller than {width}x{height} pixels")]
    FrameTooSmall { width: u32, height: u32 },
    #[error("the allocator lock was poisoned by an earlier panic")]
    Poisoned,
    /// The software present path (softbuffer) failed.
    #[error("presenting through the window system's shared memory: {0}")]
    Present(String),
}

/// An RGBA8 image (straight alpha), rows top to bottom.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
}

impl Image {
    /// PNG bytes; the same image always gives the same bytes.
    pub fn to_png(&self) -> Result<Vec<u8>, png::EncodingError> {
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, self.width, self.height);
            enc.set_color(png::ColorType::Rgba);
            enc.set_depth(png::BitDepth::Eight);
            let mut w = enc.write_header()?;
            w.write_image_data(&self.rgba)?;
        }
        Ok(out)
    }

    /// Reads a PNG written by [`Image::to_png`] (8-bit RGBA or RGB).
    pub fn from_png(bytes: &[u8]) -> Result<Image, png::DecodingError> {
        let mut dec = png::Decoder::new(std::io::Cursor::new(bytes));
        dec.set_transformations(png::Transformations::EXPAND);
        let mut reader = dec.read_info()?;
        let mut buf = vec![0; reader.output_buffer_size().unwrap_or(0)];
        let info = reader.next_frame(&mut buf)?;
        buf.truncate(info.buffer_size());
        let rgba = match info.color_type {
            png::ColorType::Rgba => buf,
            png::ColorType::Rgb => buf
                .chunks_exact(3)
                .flat_map(|p| [p[0], p[1], p[2], 255])
                .collect(),
            other => {
                return Err(png::DecodingError::IoError(std::io::Error::other(format!(
                    "unsupported PNG color type {other:?}"
                ))));
            }
        };
        Ok(Image {
            width: info.width,
            height: info.height,
            rgba,
        })
    }

    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        let i = (y as usize * self.width as usize + x as usize) * 4;
        [
            self.rgba[i],
            self.rgba[i + 1],
            self.rgba[i + 2],
            self.rgba[i + 3],
        ]
    }
}
