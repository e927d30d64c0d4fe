//! toonface's pure core: everything that is data and arithmetic.
//!
//! This crate's `Cargo.toml` names no GPU, window, terminal, socket,
//! serial, signal or dynamic-loading crate, so nothing here can draw, open
//! a port or wait on a thread: the compiler keeps it pure. The renderer is
//! `toonface-render`; the live parts (server, serial port, espeak-ng,
//! console, the Editor's window, the command line) are the `toonface`
//! crate. `docs/ARCHITECTURE.md` says which crate holds what and why.
//!
//! # Map
//!
//! The modules, from the bottom up, as [`LAYERS`] has them: a module uses
//! only modules above it in this table (a test in `layers.rs` reads every
//! `crate::` path in this crate and fails on one the table does not allow).
//!
//! | module | owns |
//! | --- | --- |
//! | [`files`] | writing a file atomically (a temporary file beside it, then a rename) |
//! | [`face`] | the coding scheme (features, control points, 21 motors), the face model and its rig, `MotorState`, the `.tfo` file format |
//! | [`geometry`] | interpolation (section 3.3), the head projection, [`face::Face::pose`] |
//! | [`mesh`] | tessellation and edge fringes |
//! | [`head`] | a face on a 3D shape: head meshes and the face's texture coordinates on them, cameras and projector lenses, gaze toward a place in the room |
//! | [`import`] | SVG drawings to designs: shapes to polygons, automatic rigging |
//! | [`scheduler`] | motor commands as per-loop slices (section 3.4) |
//! | [`protocol`] | the wire format: bytes to lines to records (section 4.2), the reply lines, the JSON answers |
//! | [`speech`] | syllables, visemes, mouth plans, DECtalk bytes, the speech timeline |
//! | [`bml`] | the BML 1.0 realizer: blocks scheduled against the clock and speech marks, their motion, their feedback |
//! | [`engine`] | one face's step of the main loop, [`engine::Engine::tick`]: records, slices, speech, pose; loop timing, statistics; typed replies addressed to clients |
//! | [`stage`] | the faces on one clock and their clients: each client's sink and settings, records routed to the face addressed, replies delivered, one scene of every face in its place, listeners turned toward the speaker |
//! | [`editor`] | the Editor's document, actions (one table), undo history and scripts (section 4.1) |
//! | [`console`] | the terminal console's state and keys (drawn by the `toonface` crate) |
//!
//! The data flow through these modules is drawn in `docs/ARCHITECTURE.md`.

#![deny(unsafe_code)]
#![warn(missing_debug_implementations)]

pub mod bml;
pub mod console;
pub mod editor;
pub mod engine;
pub mod face;
pub mod files;
pub mod geometry;
pub mod head;
pub mod import;
pub mod mesh;
pub mod protocol;
pub mod scheduler;
pub mod speech;
pub mod stage;

#[cfg(test)]
mod layers;

/// One module of the map and the modules it may use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layer {
    /// The module's name under the crate root, such as `face`.
    pub module: &'static str,
    /// The modules it may use besides itself; each is earlier in
    /// [`LAYERS`].
    pub uses: &'static [&'static str],
}

const fn layer(module: &'static str, uses: &'static [&'static str]) -> Layer {
    Layer { module, uses }
}

/// The module map, bottom up; the table in this page's docs says the same.
pub const LAYERS: &[Layer] = &[
    layer("files", &[]),
    layer("face", &[]),
    layer("geometry", &["face"]),
    layer("mesh", &["face", "geometry"]),
    layer("head", &["face"]),
    layer("import", &["face", "geometry"]),
    layer("scheduler", &["face"]),
    layer("protocol", &["face", "scheduler"]),
    layer("speech", &["face", "geometry", "protocol"]),
    layer("bml", &["face", "protocol", "speech"]),
    layer(
        "engine",
        &["face", "geometry", "scheduler", "protocol", "speech", "bml"],
    ),
    layer(
        "stage",
        &["face", "geometry", "protocol", "speech", "engine"],
    ),
    layer("editor", &["files", "face", "geometry", "import", "speech"]),
    layer("console", &["face", "scheduler", "protocol"]),
];
