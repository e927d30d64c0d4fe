//! What every part of the window reads and changes: the document session,
//! the mode and the tools, the frame drawn last, and where the named
//! controls are. The panels and the viewport each keep their own state
//! and take this.

use std::collections::BTreeMap;
use std::path::PathBuf;

use super::Mode;
use super::files::Files;
use super::pen::Pen;
use crate::editor::action::Action;
use crate::editor::session::Session;
use crate::face::{Color, ControlPoint, Face};
use crate::geometry::{Projection, Scene};

/// The frame drawn last: where the viewport finds what is under the
/// pointer.
#[derive(Debug, Clone, Default)]
pub struct Drawn {
    /// Its projection (None before the first frame).
    pub projection: Option<Projection>,
    pub scene: Scene,
}

impl Drawn {
    /// The colour of the topmost polygon drawn at `at` (face units), or
    /// `background`; in a hole, not the face polygon it cuts.
    pub fn colour_at(&self, at: glam::Vec2, background: Color) -> Color {
        let s = &self.scene;
        let within =
            |p: &crate::geometry::ScenePolygon| crate::editor::doc::contains(s.face(p), at);
        // The face polygon is cut out where a hole is: the hole shows there.
        let in_hole = s
            .polygons
            .iter()
            .any(|p| p.kind == crate::face::PolygonKind::Hole && within(p));
        s.polygons
            .iter()
            .rev()
            .filter(|p| !(p.kind == crate::face::PolygonKind::Face && in_hole))
            .find(|p| p.color.a > 0 && within(p))
            .map_or(background, |p| p.color)
    }
}

/// The shared state of the Editor's window.
pub struct Shared {
    pub session: Session,
    /// Where Ctrl+S saves the `.face`.
    pub path: PathBuf,
    pub mode: Mode,
    pub fast: bool,
    /// The colour Colours mode paints with.
    pub paint: Color,
    /// The next click on the canvas takes the colour there as the paint.
    pub eyedropper: bool,
    /// Which state of a point-attached polygon Shape mode edits.
    pub point_max: bool,
    /// Control points mode moves the point alone (as Alt-drag does).
    pub alone: bool,
    /// The pen: the kind of polygon it draws and the points placed.
    pub pen: Pen,
    /// The control point Control points mode moves with the arrow keys.
    pub selected_point: Option<ControlPoint>,
    /// Files: the file dialog, autosave, what waits on unsaved changes.
    pub files: Files,
    /// What the viewport shows where no polygon is (a new shape's colour
    /// stands out from it).
    pub background: Color,
    /// Where the named controls were last drawn (screen points), so tests
    /// and scripts can find them: label to rectangle.
    pub widgets: BTreeMap<String, egui::Rect>,
    /// Seconds on the editor's clock (test motions run on it).
    pub clock: f64,
    /// Why the file asked for could not be opened (shown until dismissed).
    pub load_errors: Option<String>,
    /// The window closes.
    pub quit: bool,
    /// A text field had the keyboard as this frame began: its Enter and
    /// Tab are the field's, never the viewport's (the pen's Enter).
    pub typing: bool,
    pub drawn: Drawn,
    /// The face of the document as it is (rebuilt when the design changes).
    face: Face,
    /// A gesture was ended from outside the viewport (a new mode, another
    /// file): the viewport lets go of its drag.
    gesture_ended: bool,
}

impl std::fmt::Debug for Shared {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Shared")
            .field("path", &self.path)
            .field("mode", &self.mode)
            .finish_non_exhaustive()
    }
}

impl Shared {
    pub fn new(session: Session, path: PathBuf, background: Color) -> Shared {
        let face = Face::new(session.doc.design.clone());
        let paint = session
            .doc
            .last_color
            .unwrap_or(Color::rgb(0x99, 0x66, 0x33));
        Shared {
            session,
            path,
            mode: Mode::Shape,
            fast: false,
            paint,
            point_max: false,
            alone: false,
            pen: Pen::default(),
            selected_point: None,
            files: Files::default(),
            background,
            widgets: BTreeMap::new(),
            clock: 0.0,
            load_errors: None,
            quit: false,
            typing: false,
            eyedropper: false,
            drawn: Drawn::default(),
            face,
            gesture_ended: false,
        }
    }

    /// Runs one action, as every part of the window does.
    pub fn act(&mut self, action: Action) {
        let _ = self.session.run(&action);
    }

    /// The face as it is now (rebuilt when the design changed).
    pub fn current_face(&mut self) -> &Face {
        if *self.face.design() != self.session.doc.design {
            self.face = Face::new(self.session.doc.design.clone());
        }
        &self.face
    }

    /// The face as it was last drawn.
    pub fn face(&self) -> &Face {
        &self.face
    }

    /// Records where a named control was drawn (for tests and scripts).
    /// Only what can be clicked: a row scrolled out of view is left out.
    pub fn widget(&mut self, name: &str, r: &egui::Response) {
        let shown = r.interact_rect;
        if shown.is_positive() && shown.area() >= 0.5 * r.rect.area() {
            self.widgets.insert(name.to_string(), shown);
        }
    }

    /// Ends the gesture in progress, if any, putting the document back:
    /// for a change (of mode, of file) that a drag must not outlive.
    pub fn end_gesture(&mut self) {
        self.session.abort();
        self.gesture_ended = true;
    }

    /// Whether a gesture was ended since the viewport last asked.
    pub fn take_ended_gesture(&mut self) -> bool {
        std::mem::take(&mut self.gesture_ended)
    }

    /// Makes the polygon the pen drew: one step, selected afterwards.
    /// Ends a stroke drawn along `path`: its outline, closed as the pen's
    /// points are; too short a drag draws nothing.
    pub fn close_stroke(&mut self, path: &[glam::Vec2]) {
        let Some(width) = self.pen.stroke else { return };
        match super::pen::stroke_outline(path, width) {
            Some(outline) => {
                let smooth = std::mem::replace(&mut self.pen.smooth, false);
                self.pen.points = outline;
                self.close_pen();
                self.pen.smooth = smooth;
                self.pen.cancel();
            }
            None => {
                self.session.message = format!("a stroke is a drag longer than its width ({width})")
            }
        }
    }

    pub fn close_pen(&mut self) {
        if self.pen.points.len() < 3 {
            self.session.message = "a polygon needs at least 3 points".into();
            return;
        }
        let name = crate::editor::target::fresh_name(&self.session.doc, self.pen.kind.base_name());
        let under = self.drawn.colour_at(
            crate::editor::apply::middle(&self.pen.points),
            self.background,
        );
        let color = super::pen::stand_out(self.paint, under);
        let actions = self.pen.actions(name.clone(), color);
        let swapped = (color != self.paint).then(|| {
            format!(
                " in {} ({} could not be seen on the {} under it)",
                color.to_hex(),
                self.paint.to_hex(),
                under.to_hex()
            )
        });
        // On a refusal its reason stays on the help line, the points to fix.
        if self
            .session
            .run_as_one(&format!("draw {name}"), &actions)
            .is_ok()
        {
            self.session
                .select(crate::editor::apply::find(&self.session.doc, &name).ok());
            self.session.message = format!("drew {name}{}", swapped.unwrap_or_default());
            self.pen.cancel();
        }
    }
}
