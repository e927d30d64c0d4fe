//! toonface: interactive cartoon faces, after ToonFace (Thórisson, 1996).
//!
//! This crate is everything that talks to the world: the live Animator
//! ([`app`]: the server, the voices, the loop, `record`), the terminal
//! [`console`], the Editor's window ([`editor::gui`]) and the command line
//! ([`cli`], the only place that prints). The pure core (`toonface-core`)
//! and the renderer (`toonface-render`) are re-exported here under their
//! own module names, so that `toonface::face::Face` and
//! `toonface::render::Renderer` name the same items as
//! `toonface_core::face::Face` and `toonface_render::Renderer`.
//!
//! `docs/ARCHITECTURE.md` is the map: what each crate and module holds,
//! why, and the data flow from a socket to the pixels and back.

#![deny(unsafe_code)]
#![warn(missing_debug_implementations)]

pub mod app;
pub mod cli;
pub mod console;
pub mod editor;

pub use toonface_core::{
    bml, engine, face, files, geometry, head, import, mesh, protocol, scheduler, speech, stage,
};
pub use toonface_render as render;
pub use toonface_render::window;

pub use face::{Face, Motor, MotorState};
pub use geometry::{Scene, View};
