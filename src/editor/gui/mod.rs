//! The Editor's window: the face drawn by our renderer exactly as the
//! Animator draws it, editing overlays and the control panel (egui) over
//! it. Every change goes through [`Session::run`] as an [`Action`]; the
//! panels and the viewport only read the session and push actions.
//!
//! [`Editor::run_ui`] takes egui's raw input and returns its output, with
//! no window, so the tests drive the real panel with synthetic input.

pub mod files;
mod handles;
mod panel;
pub mod pen;
mod preview;
mod shared;
pub mod sketch;
mod viewport;

use std::path::PathBuf;
use std::time::Instant;

use winit::event::WindowEvent;
use winit::window::Window;

use super::action::Action;
use super::apply::Target;
use super::session::Session;
use crate::face::{Face, MotorState};
use crate::geometry::{Scene, View};
use crate::render::RenderOptions;
use crate::render::vulkan::overlay::UiFrame;
use crate::window::{self, FrameSource, WindowError, WindowOptions};
pub use preview::Shown;
pub use shared::{Drawn, Shared};

/// What the mouse does in the viewport.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Select polygons and points; move, scale and turn them.
    Shape,
    /// Click points to draw a new polygon.
    Pen,
    /// Select and drag control points (arrow keys nudge; Fast = 5x).
    ControlPoints,
    /// Each motor's range drawn full length; drag its ends.
    Ranges,
    /// Click a polygon to give it the current colour.
    Colours,
    /// Motor sliders and test motions; nothing is edited.
    Preview,
}

impl Mode {
    pub const ALL: [Mode; 6] = [
        Mode::Shape,
        Mode::Pen,
        Mode::ControlPoints,
        Mode::Ranges,
        Mode::Colours,
        Mode::Preview,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Mode::Shape => "Shape",
            Mode::Pen => "Pen",
            Mode::ControlPoints => "Control points",
            Mode::Ranges => "Ranges",
            Mode::Colours => "Colours",
            Mode::Preview => "Preview",
        }
    }

    /// One line: what the mouse and keys do (the paper printed this to a
    /// Listener window). `tests/it/editor_gui/` checks each against what the
    /// mode does.
    pub fn help(self) -> &'static str {
        match self {
            Mode::Shape => {
                "Click selects a polygon; drag it, its frame's handles, a point (Shift-click or a box adds points) or an edge (it bends: a curve; C makes the selected points smooth or corners); double-click an edge adds a point; right-click or Delete removes points (no point selected: the shape); arrows move, Esc clears."
            }
            Mode::Pen => {
                "Click to place points (Smooth points: a curve through them), or with Stroke on drag a thin shape; click the first point or press Enter to close the polygon; Backspace removes the last point; Esc cancels."
            }
            Mode::ControlPoints => {
                "Drag a control point: its drawing and its motors' ranges move with it (Alt-drag, or Point alone: the point only); arrows nudge the selected one, Fast 5x; Esc cancels a drag."
            }
            Mode::Ranges => {
                "Drag the ends of a motor's range line; degree motors (pupils, head) are set in the panel; Esc cancels a drag."
            }
            Mode::Colours => "Click a polygon to give it the colour in the panel.",
            Mode::Preview => {
                "Move the sliders or play a test motion; only the viseme sliders change the face."
            }
        }
    }
}

/// A built-in test motion for the preview.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Motion {
    Blink,
    LookAround,
    Smile,
    TurnAndNod,
    /// A sentence, with the mouth plan the Animator would use.
    Say,
    /// The nose wrinkles (AU 9) and lets go.
    WrinkleNose,
    /// The ears lie back (EAD 103) and come up again.
    EarsBack,
    /// A quick turn of the head and a hold, each way: what sways swings
    /// and settles.
    TurnAndSway,
}

/// The Editor: the shared session, each part of the window with its own
/// state, and the window's egui.
pub struct Editor {
    pub shared: Shared,
    pub panel: panel::Panel,
    viewport: viewport::Viewport,
    pub preview: preview::Preview,
    ctx: egui::Context,
    state: Option<egui_winit::State>,
    /// With `TOONFACE_EDITOR_WIDGETS=FILE`: where the named controls are
    /// written, and what was written last.
    widgets_file: Option<(PathBuf, String)>,
    started: Instant,
    scale: f32,
    title: String,
    /// The sketch's image as loaded: its path and texture.
    sketch: Option<(String, egui::TextureHandle)>,
    /// When the next frame is due: at once after input, when egui asks
    /// (an animation, a blinking cursor), while the preview moves, when an
    /// autosave falls due; otherwise the window sleeps.
    redraw: Redraw,
}

/// What wakes the Editor's window.
#[derive(Debug, Clone, Copy)]
struct Redraw {
    /// Input (or the window system) came since the last frame.
    woken: bool,
    /// When egui asked to be run again.
    asked: Option<Instant>,
    /// Draw every frame regardless (`--redraw always`, to measure).
    always: bool,
}

/// The Import SVG dialog's fields.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportDialog {
    pub path: String,
    /// Rig the drawing (else every shape a free polygon).
    pub rig: bool,
    /// Why the last try failed.
    pub error: Option<String>,
}

impl Default for ImportDialog {
    fn default() -> ImportDialog {
        ImportDialog {
            path: String::new(),
            rig: true,
            error: None,
        }
    }
}

impl std::fmt::Debug for Editor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Editor")
            .field("shared", &self.shared)
            .finish_non_exhaustive()
    }
}

impl Editor {
    pub fn new(session: Session, path: PathBuf) -> Editor {
        let shared = Shared::new(session, path, RenderOptions::default().background);
        let preview = preview::Preview::new(&Face::new(shared.session.doc.design.clone()));
        Editor {
            shared,
            panel: panel::Panel::default(),
            viewport: viewport::Viewport::default(),
            preview,
            ctx: egui::Context::default(),
            state: None,
            widgets_file: std::env::var_os("TOONFACE_EDITOR_WIDGETS")
                .map(|p| (PathBuf::from(p), String::new())),
            started: Instant::now(),
            scale: 0.85,
            title: String::new(),
            sketch: None,
            redraw: Redraw {
                woken: true,
                asked: None,
                always: false,
            },
        }
    }

    /// When the window should draw next ([`FrameSource::due`]).
    fn next_frame(&self) -> Instant {
        let now = Instant::now();
        let r = &self.redraw;
        let ed = &self.shared;
        if r.always || r.woken || ed.quit || (ed.mode == Mode::Preview && self.preview.animating())
        {
            return now;
        }
        // An hour stands for never: input wakes the window before it.
        let mut next = now + std::time::Duration::from_secs(3600);
        if let Some(asked) = r.asked {
            next = next.min(asked);
        }
        if let Some(at) = ed.files.autosave_due(&ed.session) {
            let left = (at - self.started.elapsed().as_secs_f64()).max(0.0);
            next = next.min(now + std::time::Duration::from_secs_f64(left));
        }
        next
    }

    /// Runs one action, as every part of the window does.
    pub fn act(&mut self, action: Action) {
        self.shared.act(action);
    }

    /// The motor values the face is drawn with: the preview's in Preview
    /// mode, else rest (with a point-attached polygon being edited shown
    /// in the state being edited).
    pub fn motors(&mut self) -> MotorState {
        let ed = &mut self.shared;
        let face = ed.current_face().clone();
        let rest = face.rest();
        match ed.mode {
            Mode::Preview => self.preview.motors(&face, ed.clock),
            _ => {
                let mut m = rest;
                if let Some(Target::Point(i, _)) = ed.session.selected()
                    && let Some(p) = ed.session.doc.design.point_attached.get(i)
                {
                    let (lo, hi) = face.design().command_range(p.motor);
                    m.set(p.motor, if ed.point_max { hi } else { lo });
                }
                m
            }
        }
    }

    /// One frame of the panels for `raw` input: what egui wants drawn.
    pub fn run_ui(&mut self, raw: egui::RawInput) -> egui::FullOutput {
        self.shared.clock = self.started.elapsed().as_secs_f64();
        self.sync_sketch();
        let ctx = self.ctx.clone();
        self.shared.widgets.clear();
        let out = ctx.run_ui(raw, |ui| {
            self.shared.typing = ui.ctx().text_edit_focused();
            self.panel.show(&mut self.shared, &mut self.preview, ui);
            self.viewport.show(&mut self.shared, ui);
        });
        let ed = &mut self.shared;
        if ed.mode != Mode::Preview {
            self.preview.stop();
            self.preview.left();
        }
        // Whatever the frame did, nothing the window holds points past
        // what the document has.
        ed.session.revalidate();
        ed.files.autosave(&ed.session, &ed.path, ed.clock);
        self.dump_widgets();
        out
    }

    /// With `TOONFACE_EDITOR_WIDGETS=FILE`, writes where each named control
    /// is (`x y width height name`, screen points, a line each) whenever it
    /// changes, for scripts that drive the window (xdotool).
    fn dump_widgets(&mut self) {
        let Some((path, dumped)) = &mut self.widgets_file else {
            return;
        };
        let text: String = self
            .shared
            .widgets
            .iter()
            .map(|(name, r)| {
                format!(
                    "{:.0} {:.0} {:.0} {:.0} {name}\n",
                    r.min.x,
                    r.min.y,
                    r.width(),
                    r.height()
                )
            })
            .collect();
        if text != *dumped {
            if let Err(e) = super::file::write_atomic(path, text.as_bytes()) {
                log::warn!("{}: {e}", path.display());
            }
            *dumped = text;
        }
    }

    /// Loads the sketch's image when the document names a new one.
    fn sync_sketch(&mut self) {
        let ed = &mut self.shared;
        let wanted = ed.session.doc.sketch.as_ref().map(|s| s.path.clone());
        if wanted == self.sketch.as_ref().map(|s| s.0.clone()) {
            return;
        }
        self.sketch = None;
        let Some(path) = wanted else { return };
        // A relative path is beside the .face file.
        let base = ed.path.parent().unwrap_or(std::path::Path::new("."));
        match sketch::load(&base.join(&path)) {
            Ok(image) => {
                let tex = self
                    .ctx
                    .load_texture("sketch", image, egui::TextureOptions::LINEAR);
                self.sketch = Some((path, tex));
            }
            Err(e) => ed.session.message = e,
        }
    }

    /// The sketch as egui meshes in screen pixels: drawn over the face at
    /// its opacity, or under it.
    fn sketch_primitives(&mut self, ppp: f32) -> Vec<egui::ClippedPrimitive> {
        let (Some(s), Some((_, tex)), Some(projection)) = (
            &self.shared.session.doc.sketch,
            &self.sketch,
            self.shared.drawn.projection,
        ) else {
            return Vec::new();
        };
        let size = tex.size_vec2() * s.scale;
        let (a, b) = (
            s.offset - glam::Vec2::new(size.x, -size.y) / 2.0,
            s.offset + glam::Vec2::new(size.x, -size.y) / 2.0,
        );
        let (pa, pb) = (projection.project(a) / ppp, projection.project(b) / ppp);
        let rect = egui::Rect::from_two_pos(egui::pos2(pa.x, pa.y), egui::pos2(pb.x, pb.y));
        let uv = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
        let tint = egui::Color32::from_white_alpha((s.opacity.clamp(0.0, 1.0) * 255.0) as u8);
        let shape = egui::Shape::image(tex.id(), rect, uv, tint);
        let clip = egui::Rect::EVERYTHING;
        self.ctx.tessellate(
            vec![egui::epaint::ClippedShape {
                clip_rect: clip,
                shape,
            }],
            ppp,
        )
    }

    /// The window's title: the file's name first, as editors show it.
    fn title_now(&self) -> String {
        let ed = &self.shared;
        let dirty = if ed.session.dirty() { "*" } else { "" };
        let file = ed.path.file_name().map_or_else(
            || ed.path.display().to_string(),
            |f| f.to_string_lossy().into_owned(),
        );
        let dir = ed
            .path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .map(|p| format!(" ({})", p.display()))
            .unwrap_or_default();
        format!(
            "{dirty}{file}{dir} — {} — toonface edit",
            ed.session.doc.design.name
        )
    }
}

impl FrameSource for Editor {
    fn wait(&mut self) -> bool {
        !self.shared.quit
    }

    fn frame(&mut self, width: u32, height: u32, scene: &mut Scene) {
        let view = View {
            width,
            height,
            scale: self.scale,
        };
        let motors = self.motors();
        let face = self.shared.current_face().clone();
        let sway = (self.shared.mode == Mode::Preview)
            .then(|| self.preview.sway(&face, &motors, self.shared.clock))
            .flatten();
        face.pose_swayed(&motors, sway, view, scene);
        self.shared.drawn.projection = Some(scene.projection);
        self.shared.drawn.scene.clone_from(scene);
    }

    fn due(&mut self) -> Option<Instant> {
        Some(self.next_frame())
    }

    fn event(&mut self, window: &Window, event: &WindowEvent) -> bool {
        self.redraw.woken = true;
        let state = self.state.get_or_insert_with(|| {
            egui_winit::State::new(
                self.ctx.clone(),
                egui::ViewportId::ROOT,
                window,
                Some(window.scale_factor() as f32),
                None,
                None,
            )
        });
        let used = state.on_window_event(window, event).consumed;
        // Escape aborts a drag here; it never closes the Editor.
        let escape = matches!(event, WindowEvent::KeyboardInput { event: k, .. }
            if k.logical_key == winit::keyboard::Key::Named(winit::keyboard::NamedKey::Escape));
        used || escape
    }

    fn ui(&mut self, window: &Window) -> Option<UiFrame> {
        let state = self.state.as_mut()?;
        let raw = state.take_egui_input(window);
        self.redraw.woken = false;
        let out = self.run_ui(raw);
        let delay = out
            .viewport_output
            .get(&egui::ViewportId::ROOT)
            .map_or(std::time::Duration::MAX, |v| v.repaint_delay);
        self.redraw.asked = Instant::now().checked_add(delay);
        if let Some(state) = self.state.as_mut() {
            state.handle_platform_output(window, out.platform_output);
        }
        let mut primitives = self.ctx.tessellate(out.shapes, out.pixels_per_point);
        let sketch = self.sketch_primitives(out.pixels_per_point);
        let under_face = (self.shared.session.doc.sketch.as_ref()).is_some_and(|s| s.under);
        let under = if under_face {
            sketch
        } else {
            // Over the face, under the overlays and the panels.
            primitives.splice(0..0, sketch);
            Vec::new()
        };
        Some(UiFrame {
            under,
            primitives,
            textures: out.textures_delta,
            pixels_per_point: out.pixels_per_point,
        })
    }

    fn close_requested(&mut self) -> bool {
        if self.shared.session.dirty() && !self.shared.quit {
            self.panel.quit_asked = true;
            return false;
        }
        true
    }

    fn title(&mut self) -> Option<String> {
        let t = self.title_now();
        (t != self.title).then(|| {
            self.title = t.clone();
            t
        })
    }
}

/// Opens the Editor's window on `session` (saving to `path`) until it is
/// closed.
pub fn run(
    session: Session,
    path: PathBuf,
    errors: Option<String>,
    render: &RenderOptions,
    frames: Option<u64>,
    redraw_always: bool,
) -> Result<window::WindowStats, WindowError> {
    let mut editor = Editor::new(session, path);
    editor.redraw.always = redraw_always;
    let ed = &mut editor.shared;
    ed.load_errors = errors;
    ed.background = render.background;
    ed.files.offer_restore(&ed.path, &ed.session.doc);
    let _recovery = files::Recovery::install(&ed.files);
    let options = WindowOptions {
        title: editor.title_now(),
        size: (1280, 800),
        fullscreen: false,
        vsync: true,
        frames,
        redraw_always: false,
        // The panels are drawn on the swapchain.
        present: window::PresentPath::Swapchain,
    };
    let stats = window::run(&options, render, &mut editor);
    // A clean exit leaves no autosave behind (whatever was not saved, the
    // designer chose to drop).
    let ed = &mut editor.shared;
    ed.files.clear_autosave(&ed.path);
    stats
}
