//! toonface: interactive cartoon faces, after ToonFace (Thórisson, 1996).
//!
//! # Map
//!
//! The layers, from the bottom up. Dependencies point down only: nothing in
//! a lower layer imports a higher one, and the pure layers import no GPU,
//! window, terminal, socket or serial code.
//!
//! | module | owns |
//! | --- | --- |
//! | [`face`] | the coding scheme (features, control points, 21 motors), the face model, the `.tfo` file format |
//! | [`geometry`] | interpolation (section 3.3), the head projection, [`Face::pose`] |
//! | [`mesh`] | tessellation and edge fringes (pure) |
//! | [`render`] | options and images; `render::vulkan` is the only `unsafe` code |
//! | [`window`] | the winit window, windowed or fullscreen |
//! | [`animator`] | scheduler and protocol (pure), the TCP server, the main loop, `record` |
//! | [`speech`] | syllables, mouth plans and DECtalk bytes (pure), the serial port thread |
//! | [`console`] | the terminal console: state and drawing (pure), terminal and connection |
//! | [`cli`] | the `toonface` command line (the only place that prints) |
//!
//! Data flows one way:
//!
//! ```text
//! faces/*.tfo --tfo::load--> Face
//! TCP / script --protocol--> Record --> Scheduler (slices per motor)
//! Record($ speech) --> SpeechEngine --plan, index marks--> Scheduler (mouth slices)
//! Scheduler --each loop--> MotorState --Face::pose--> Scene (polygons in drawing order)
//! Scene --mesh--> Mesh --render::vulkan--> window | offscreen image --> PNG / APNG
//! ```
#![deny(unsafe_code)]
#![warn(missing_debug_implementations)]

pub mod app;
pub mod cli;
pub mod console;
pub mod engine;
pub mod face;
pub mod geometry;
pub mod mesh;
pub mod protocol;
pub mod render;
pub mod scheduler;
pub mod speech;
pub mod window;

pub use face::{Face, Motor, MotorState};
pub use geometry::{Scene, View};
