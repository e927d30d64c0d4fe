//! toonface: interactive cartoon faces, after ToonFace (Thórisson, 1996).
//!
//! # Map
//!
//! The layers, from the bottom up, as [`LAYERS`] has them (a test reads
//! every `use` in `src/` and fails on an import that the table does not
//! allow, and on a pure layer importing GPU, window, terminal, socket,
//! serial, signal or thread code). A layer uses only layers above it in
//! this table.
//!
//! | layer | pure | owns |
//! | --- | --- | --- |
//! | [`files`] | yes | writing a file atomically (a temporary file beside it, then a rename) |
//! | [`face`] | yes | the coding scheme (features, control points, 21 motors), the face model and its rig, `MotorState`, the `.tfo` file format |
//! | [`geometry`] | yes | interpolation (section 3.3), the head projection, [`Face::pose`] |
//! | [`mesh`] | yes | tessellation and edge fringes |
//! | [`import`] | yes | SVG drawings to designs: shapes to polygons, automatic rigging |
//! | [`scheduler`] | yes | motor commands as per-loop slices (section 3.4) |
//! | [`protocol`] | yes | bytes to lines to records (section 4.2); the typed JSON replies |
//! | [`speech`] | yes | syllables, mouth plans, DECtalk bytes, the speech timeline |
//! | [`engine`] | yes | one step of the main loop, [`engine::Engine::tick`]: records, slices, speech, pose; loop timing, statistics |
//! | [`editor`] | yes | the Editor's document, actions, undo history and scripts (section 4.1) |
//! | [`render`] | no | options and images; `render::vulkan` holds `unsafe` code (as do `app::espeak` and `app::audio`, the only other places) |
//! | [`window`] | no | the winit window, windowed or fullscreen |
//! | [`app`] | no | the TCP server, the serial port thread, espeak-ng and ALSA (loaded at run time), the live loop, `record` |
//! | `console::app` | yes | the terminal console's state and keys |
//! | `console::ui` | no | drawing the console (ratatui widgets, any backend) |
//! | [`console`] | no | the console's terminal and connection |
//! | `editor::gui` | no | the Editor's window: the face by our renderer, egui panels |
//! | [`cli`] | no | the `toonface` command line (the only place that prints) |
//!
//! Data flows one way:
//!
//! ```text
//! faces/*.tfo --tfo::load--> Face
//! drawing.svg --import::svg--> Design (+ report) --editor--> .face / .tfo
//! TCP (app::server) / script (app::record) --Input--> Engine::tick
//!   Engine::tick: protocol::parse_line --> Record --> Scheduler (slices per motor)
//!                 Record($ speech) --> Speaker --plan, index marks--> due mouth moves --> Scheduler
//!                 Scheduler --one slice--> MotorState --Face::pose--> Scene (polygons in drawing order)
//! Speaker --ToPort--> app::serial (DECtalk) --FromPort--> Engine::tick
//! Scene --mesh--> Mesh --render::vulkan--> window | offscreen image --> PNG / APNG
//! ```

#![deny(unsafe_code)]
#![warn(missing_debug_implementations)]

pub mod app;
pub mod cli;
pub mod console;
pub mod editor;
pub mod engine;
pub mod face;
pub mod files;
pub mod geometry;
pub mod import;
pub mod mesh;
pub mod protocol;
pub mod render;
pub mod scheduler;
pub mod speech;
pub mod window;

pub use face::{Face, Motor, MotorState};
pub use geometry::{Scene, View};

/// One layer of the map: a module (or a sub-module with rules of its own),
/// the layers it may import, and whether it must stay pure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layer {
    /// The module path under the crate root, such as `console::app`.
    pub module: &'static str,
    /// The layers it may import besides itself; each is earlier in
    /// [`LAYERS`].
    pub uses: &'static [&'static str],
    /// A pure layer imports none of [`IMPURE`].
    pub pure: bool,
}

const fn layer(module: &'static str, pure: bool, uses: &'static [&'static str]) -> Layer {
    Layer { module, uses, pure }
}

/// The layer map, bottom up; the table in this page's docs says the same.
pub const LAYERS: &[Layer] = &[
    layer("files", true, &[]),
    layer("face", true, &[]),
    layer("geometry", true, &["face"]),
    layer("mesh", true, &["face", "geometry"]),
    layer("import", true, &["face", "geometry"]),
    layer("scheduler", true, &["face"]),
    layer("protocol", true, &["face", "scheduler"]),
    layer("speech", true, &["face", "geometry", "protocol"]),
    layer(
        "engine",
        true,
        &["face", "geometry", "scheduler", "protocol", "speech"],
    ),
    layer(
        "editor",
        true,
        &["files", "face", "geometry", "import", "speech"],
    ),
    layer("render", false, &["face", "geometry", "mesh"]),
    layer("window", false, &["geometry", "render"]),
    layer(
        "app",
        false,
        &[
            "files", "face", "geometry", "protocol", "speech", "engine", "render", "window",
        ],
    ),
    layer("console::app", true, &["face", "protocol"]),
    layer("console::ui", false, &["console::app", "face", "protocol"]),
    layer(
        "console",
        false,
        &["console::app", "console::ui", "face", "protocol"],
    ),
    layer(
        "editor::gui",
        false,
        &[
            "face", "geometry", "mesh", "import", "speech", "editor", "render", "window",
        ],
    ),
    layer(
        "cli",
        false,
        &[
            "files",
            "face",
            "geometry",
            "mesh",
            "import",
            "scheduler",
            "protocol",
            "speech",
            "engine",
            "editor",
            "render",
            "window",
            "app",
            "console",
            "console::app",
            "editor::gui",
        ],
    ),
];

/// What a pure layer must not import: GPU, window, terminal, socket,
/// serial, signal, process and thread code.
pub const IMPURE: &[&str] = &[
    "ash",
    "ash_window",
    "gpu_allocator",
    "raw_window_handle",
    "winit",
    "crossterm",
    "ratatui",
    "serialport",
    "signal_hook",
    "std::net",
    "std::thread",
    "std::process",
    "std::sync::mpsc",
];
