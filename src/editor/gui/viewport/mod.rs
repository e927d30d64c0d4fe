//! The viewport: the face (drawn by our renderer under the panels), the
//! editing overlays over it, and what the mouse and keys do there. A drag
//! is one gesture: mouse-down opens a history step, each move is an action,
//! mouse-up commits it, Esc aborts it.

mod drag;
mod keys;
mod paint;

use egui::{Id, Pos2, Sense, Ui};
use glam::Vec2;

use drag::{continue_drag, select_in_box, start_drag};
use keys::keys;
use paint::paint;

use super::handles::{self, Handle, fan_out};
use super::{Mode, Shared};
use crate::editor::action::Action;
use crate::editor::apply::{State, Target};
use crate::face::{Color, ControlPoint, Direction, Motor, PolygonKind, Unit};
use crate::geometry::Projection;

/// A drag in progress.
#[derive(Debug, Clone)]
pub enum Drag {
    /// Vertices of one polygon (one, or the selected ones together).
    Points {
        polygon: String,
        indices: Vec<usize>,
        last: Vec2,
    },
    /// A whole polygon.
    Body {
        polygon: String,
        last: Vec2,
    },
    /// A handle of the selected polygon's frame.
    Frame {
        polygon: String,
        handle: Handle,
        last: Vec2,
    },
    Control {
        point: ControlPoint,
        last: Vec2,
        alone: bool,
    },
    RangeEnd {
        motor: Motor,
        max: bool,
    },
    /// An edge of a polygon, bent through the pointer.
    Bend {
        polygon: String,
        edge: usize,
    },
    /// A handle of a curved polygon's point.
    CurveHandle {
        polygon: String,
        index: usize,
        after: bool,
    },
    /// The pen's stroke: the path dragged so far (face units).
    Stroke {
        path: Vec<Vec2>,
    },
    /// A box selecting points (screen points), no change to the document.
    Box {
        from: Pos2,
        to: Pos2,
    },
}

/// Face units and screen points, both ways (the face is edited at rest, so
/// the projection is a scale and a shift).
#[derive(Debug, Clone, Copy)]
pub struct Mapping {
    projection: Projection,
    ppp: f32,
}

impl Mapping {
    pub fn to_screen(self, v: Vec2) -> Pos2 {
        let p = self.projection.project(v) / self.ppp;
        Pos2::new(p.x, p.y)
    }

    pub fn to_face(self, p: Pos2) -> Vec2 {
        let o = self.projection.project(Vec2::ZERO);
        let x = self.projection.project(Vec2::X) - o;
        let y = self.projection.project(Vec2::Y) - o;
        let px = Vec2::new(p.x, p.y) * self.ppp - o;
        let det = x.perp_dot(y);
        if det.abs() < 1e-9 {
            return Vec2::ZERO;
        }
        // Solve px = a·x + b·y.
        Vec2::new(px.perp_dot(y) / det, x.perp_dot(px) / det)
    }
}

fn target_of(kind: PolygonKind, index: usize, point_max: bool) -> Target {
    match kind {
        // A shut mouth's line is the mouth.
        PolygonKind::Hole | PolygonKind::ClosedLine => Target::Hole(index),
        PolygonKind::Pupil => Target::Pupil(index),
        PolygonKind::Face => Target::Face,
        PolygonKind::Free => Target::Free(index),
        PolygonKind::PointAttached => {
            Target::Point(index, if point_max { State::Max } else { State::Min })
        }
        PolygonKind::FeatureAttached => Target::Feature(index),
    }
}

fn mapping(ed: &Shared, ui: &Ui) -> Option<Mapping> {
    Some(Mapping {
        projection: ed.drawn.projection?,
        ppp: ui.ctx().pixels_per_point(),
    })
}

/// The topmost polygon under `at` (screen points). The face polygon is
/// not under a point in one of its holes (it is cut out there): a click
/// on a pupil or an eye finds the pupil or the eye.
pub(super) fn polygon_at(ed: &Shared, m: &Mapping, at: Pos2) -> Option<Target> {
    let s = &ed.drawn.scene;
    let point = Vec2::new(at.x, at.y);
    let hit = |p: &crate::geometry::ScenePolygon| {
        let outline: Vec<Vec2> = s.image(p).iter().map(|v| *v / m.ppp).collect();
        crate::editor::doc::contains(&outline, point)
    };
    let in_hole = || {
        s.polygons
            .iter()
            .any(|p| p.kind == PolygonKind::Hole && hit(p))
    };
    s.polygons.iter().rev().find_map(|p| {
        let cut = p.kind == PolygonKind::Face && in_hole();
        (hit(p) && !cut).then(|| target_of(p.kind, p.index, ed.point_max))
    })
}

/// The selected polygon's outline as drawn, in screen points.
/// A curved polygon's points are its knots.
fn selected_outline(ed: &Shared, m: &Mapping) -> Option<Vec<Pos2>> {
    let t = ed.session.selected()?;
    if let Some(knots) = crate::editor::apply::knots(&ed.session.doc, t) {
        return Some(knots.iter().map(|k| m.to_screen(k.at)).collect());
    }
    drawn_outline(ed, m)
}

/// The selected polygon's outline as drawn (a curve flattened), in screen
/// points.
fn drawn_outline(ed: &Shared, m: &Mapping) -> Option<Vec<Pos2>> {
    let t = ed.session.selected()?;
    let p = ed
        .drawn
        .scene
        .polygons
        .iter()
        .find(|p| target_of(p.kind, p.index, ed.point_max) == t)?;
    Some(
        ed.drawn
            .scene
            .image(p)
            .iter()
            .map(|v| Pos2::new(v.x / m.ppp, v.y / m.ppp))
            .collect(),
    )
}

/// Where each percent motor's range line runs, in face units.
fn range_line(ed: &Shared, m: Motor) -> Option<(Vec2, Vec2)> {
    if m.unit() != Unit::Percent {
        return None;
    }
    let d = &ed.session.doc.design;
    let p = d.point(m.point());
    let l = d.limits(m);
    Some(match m.direction() {
        Direction::Horizontal => (Vec2::new(l.min, p.y), Vec2::new(l.max, p.y)),
        Direction::Vertical => (Vec2::new(p.x, l.min), Vec2::new(p.x, l.max)),
    })
}

/// Every control point and where its handle is drawn (fanned out where
/// points sit on each other).
fn control_handles(ed: &Shared, m: &Mapping) -> Vec<(ControlPoint, Pos2, Pos2)> {
    let d = &ed.session.doc.design;
    let points: Vec<ControlPoint> = ControlPoint::ALL
        .into_iter()
        .filter(|p| d.has_point(*p))
        .collect();
    let at: Vec<Pos2> = points.iter().map(|p| m.to_screen(d.point(*p))).collect();
    let shown = fan_out(&at);
    points
        .into_iter()
        .zip(at)
        .zip(shown)
        .map(|((p, a), s)| (p, a, s))
        .collect()
}

/// Every range end (motor, which end, where it is, where it is drawn).
fn range_handles(ed: &Shared, m: &Mapping) -> Vec<(Motor, bool, Pos2, Pos2)> {
    let ends: Vec<(Motor, bool, Pos2)> = ed
        .session
        .doc
        .design
        .motor_list()
        .filter_map(|motor| range_line(ed, motor).map(|l| (motor, l)))
        .flat_map(|(motor, (lo, hi))| {
            [
                (motor, false, m.to_screen(lo)),
                (motor, true, m.to_screen(hi)),
            ]
        })
        .collect();
    let at: Vec<Pos2> = ends.iter().map(|e| e.2).collect();
    ends.into_iter()
        .zip(fan_out(&at))
        .map(|((motor, max, a), s)| (motor, max, a, s))
        .collect()
}

fn near(a: Pos2, b: Pos2, r: f32) -> bool {
    a.distance(b) <= r
}

/// The edge of `outline` within `r` of `at`: (index of its second vertex).
fn edge_near(outline: &[Pos2], at: Pos2, r: f32) -> Option<usize> {
    let n = outline.len();
    (0..n)
        .find(|&i| {
            let (a, b) = (outline[i], outline[(i + 1) % n]);
            let ab = b - a;
            let t = ((at - a).dot(ab) / ab.length_sq().max(1e-6)).clamp(0.0, 1.0);
            (a + ab * t).distance(at) <= r
        })
        .map(|i| i + 1)
}

/// The selected curved polygon's handles: (knot, after, the knot and the
/// handle's end, screen points), for those that are out.
fn curve_handles(ed: &Shared, m: &Mapping) -> Vec<(usize, bool, Pos2, Pos2)> {
    let Some(knots) = ed
        .session
        .selected()
        .and_then(|t| crate::editor::apply::knots(&ed.session.doc, t))
    else {
        return Vec::new();
    };
    knots
        .iter()
        .enumerate()
        .flat_map(|(i, k)| {
            let at = m.to_screen(k.at);
            [(false, k.before), (true, k.after)]
                .into_iter()
                .filter(|(_, h)| *h != Vec2::ZERO)
                .map(move |(after, h)| (i, after, at, m.to_screen(k.at + h)))
        })
        .collect()
}

/// The edge of the selected polygon within `r` of `at` (screen points):
/// the index of the point it starts from. A curved polygon's edges are
/// its segments as drawn.
fn selected_edge_near(ed: &Shared, m: &Mapping, at: Pos2, r: f32) -> Option<usize> {
    let t = ed.session.selected()?;
    let doc = &ed.session.doc;
    let Some(knots) = crate::editor::apply::knots(doc, t) else {
        let outline = selected_outline(ed, m)?;
        let n = outline.len();
        return edge_near(&outline, at, r).map(|i| (i + n - 1) % n);
    };
    let curve = crate::face::curve::Curve {
        knots: knots.to_vec(),
    };
    let tol = crate::face::curve::tolerance(doc.design.canvas);
    let (flat, starts) = curve.flatten_with_knots(tol);
    let screen: Vec<Pos2> = flat.iter().map(|v| m.to_screen(*v)).collect();
    let n = screen.len();
    let piece = (edge_near(&screen, at, r)? + n - 1) % n;
    starts.iter().rposition(|s| *s <= piece)
}

/// The viewport's own state: the gesture in progress.
#[derive(Debug, Default)]
pub struct Viewport {
    drag: Option<Drag>,
}

impl Viewport {
    pub fn show(&mut self, ed: &mut Shared, ui: &mut Ui) {
        if ed.take_ended_gesture() {
            self.drag = None;
        }
        egui::CentralPanel::no_frame().show(ui, |ui| {
            let rect = ui.max_rect();
            let response = ui.interact(rect, Id::new("viewport"), Sense::click_and_drag());
            let Some(m) = mapping(ed, ui) else { return };
            self.pointer(ed, ui, &m, &response);
            // Keys go to a text field that has them, not to the viewport.
            if !ui.ctx().text_edit_focused() && !ed.typing {
                keys(ed, ui);
            }
            paint(ed, self.drag.as_ref(), ui, &m);
            // Where the frame's handles are, for scripts (as the panel's
            // controls are).
            if ed.mode == Mode::Shape
                && let Some((_, hs)) =
                    selected_outline(ed, &m).and_then(|o| handles::frame_handles(&o))
            {
                for ((_, at), name) in hs.iter().zip(handles::HANDLE_NAMES) {
                    let r = egui::Rect::from_center_size(*at, egui::vec2(8.0, 8.0));
                    ed.widgets.insert(name.to_string(), r);
                }
            }
        });
    }

    /// Ends whatever drag is open, putting the document back.
    fn cancel(&mut self, ed: &mut Shared) {
        if self.drag.take().is_some() {
            ed.session.abort();
        }
    }

    fn pointer(&mut self, ed: &mut Shared, ui: &Ui, m: &Mapping, r: &egui::Response) {
        // Esc ends egui's drag too (it reports it stopped): cancel ours
        // first, so it is not committed.
        if ui.input(|i| i.key_pressed(egui::Key::Escape)) {
            self.cancel(ed);
        }
        let at = r.interact_pointer_pos();
        let mods = ui.input(|i| i.modifiers);
        // A drag is recognised once the pointer has moved a little: it
        // starts where the button went down.
        let origin = ui.input(|i| i.pointer.press_origin()).or(at);
        if r.drag_started_by(egui::PointerButton::Primary)
            && let Some(origin) = origin
        {
            self.drag = start_drag(ed, m, origin, mods);
        }
        if r.dragged_by(egui::PointerButton::Primary)
            && let (Some(at), Some(drag)) = (at, self.drag.take())
        {
            self.drag = Some(continue_drag(ed, m, at, drag));
        }
        if r.drag_stopped()
            && let Some(drag) = self.drag.take()
        {
            match drag {
                Drag::Box { from, to } => select_in_box(ed, m, from, to, mods.shift),
                Drag::Stroke { path } => ed.close_stroke(&path),
                _ => ed.session.commit(),
            }
        }
        // A double-click soon after another click counts as a third: the
        // same.
        if (r.double_clicked() || r.triple_clicked())
            && let Some(at) = at
        {
            double_click(ed, m, at);
        } else if r.clicked()
            && let Some(at) = at
        {
            click(ed, m, at, mods.shift);
        }
        if r.secondary_clicked()
            && matches!(ed.mode, Mode::Shape)
            && let (Some(at), Some(t), Some(outline)) =
                (at, ed.session.selected(), selected_outline(ed, m))
            && let Some(index) = outline.iter().position(|v| near(*v, at, 8.0))
        {
            ed.act(Action::DeletePoint {
                polygon: t.reference(),
                index,
            });
        }
    }
}

fn click(ed: &mut Shared, m: &Mapping, at: Pos2, shift: bool) {
    if ed.eyedropper {
        let c = ed.drawn.colour_at(m.to_face(at), ed.background);
        ed.paint = Color { a: 255, ..c };
        ed.eyedropper = false;
        ed.session.message = format!("took {} as the paint colour", ed.paint.to_hex());
        return;
    }
    let hit = polygon_at(ed, m, at);
    match ed.mode {
        Mode::Shape => {
            // A point of the selected polygon: select it (Shift: add it or
            // take it away); elsewhere, the polygon there.
            let vertex =
                selected_outline(ed, m).and_then(|o| o.iter().position(|v| near(*v, at, 8.0)));
            match (vertex, shift) {
                (Some(i), true) => {
                    let mut points = ed.session.selected_points().to_vec();
                    match points.iter().position(|p| *p == i) {
                        Some(k) => drop(points.remove(k)),
                        None => points.push(i),
                    }
                    ed.session.select_points(points);
                }
                (Some(i), false) => ed.session.select_points(vec![i]),
                (None, _) => ed.session.select(hit),
            }
        }
        Mode::Pen => pen_click(ed, m, at),
        Mode::Colours => {
            if let Some(t) = hit {
                ed.session.select(Some(t));
                let polygon = t.polygon_reference();
                ed.act(Action::SetColor {
                    polygon,
                    color: ed.paint,
                });
            }
        }
        _ => {}
    }
}

/// Double-clicking an edge of the selected polygon adds a point there.
fn double_click(ed: &mut Shared, m: &Mapping, at: Pos2) {
    if ed.mode != Mode::Shape {
        return;
    }
    let (Some(t), Some(outline)) = (ed.session.selected(), selected_outline(ed, m)) else {
        return;
    };
    if outline.iter().any(|v| near(*v, at, 8.0)) {
        return;
    }
    if let Some(index) = selected_edge_near(ed, m, at, 6.0).map(|i| i + 1) {
        ed.act(Action::InsertPoint {
            polygon: t.reference(),
            index,
            at: m.to_face(at),
        });
        ed.session.select_points(vec![index]);
    }
}

fn pen_click(ed: &mut Shared, m: &Mapping, at: Pos2) {
    let closes = ed.pen.points.len() >= 3
        && ed
            .pen
            .points
            .first()
            .is_some_and(|p| near(m.to_screen(*p), at, 8.0));
    if closes {
        ed.close_pen();
    } else {
        ed.pen.points.push(m.to_face(at));
    }
}
