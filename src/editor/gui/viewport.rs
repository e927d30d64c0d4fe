//! The viewport: the face (drawn by our renderer under the panels), the
//! editing overlays over it, and what the mouse does there. A drag is one
//! gesture: mouse-down opens a history step, each move is an action,
//! mouse-up commits it, Esc aborts it.

use egui::{Color32, Id, Pos2, Sense, Stroke, Ui};
use glam::Vec2;

use super::{Editor, Mode};
use crate::editor::action::Action;
use crate::editor::apply::{State, Target};
use crate::face::{ControlPoint, Direction, Motor, PolygonKind, Unit};
use crate::geometry::Projection;

/// A drag in progress.
#[derive(Debug, Clone)]
pub enum Drag {
    Vertex { polygon: String, index: usize },
    Control { point: ControlPoint, last: Vec2 },
    RangeEnd { motor: Motor, max: bool },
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

/// The reference actions use for a target.
pub fn reference(t: Target) -> String {
    match t {
        Target::Face => "face".into(),
        Target::Hole(i) => format!("hole:{i}"),
        Target::Pupil(0) => "pupil:right".into(),
        Target::Pupil(_) => "pupil:left".into(),
        Target::Free(i) => format!("free:{i}"),
        Target::Point(i, State::Max) => format!("point:{i}@max"),
        Target::Point(i, _) => format!("point:{i}@min"),
        Target::Feature(i) => format!("feature:{i}"),
    }
}

/// The reference for a whole polygon (both states of a point-attached one).
pub fn polygon_ref(t: Target) -> String {
    match t {
        Target::Point(i, _) => format!("point:{i}"),
        other => reference(other),
    }
}

fn target_of(kind: PolygonKind, index: usize, point_max: bool) -> Target {
    match kind {
        PolygonKind::Hole => Target::Hole(index),
        PolygonKind::Pupil => Target::Pupil(index),
        PolygonKind::Face => Target::Face,
        PolygonKind::Free => Target::Free(index),
        PolygonKind::PointAttached => {
            Target::Point(index, if point_max { State::Max } else { State::Min })
        }
        PolygonKind::FeatureAttached => Target::Feature(index),
    }
}

impl Editor {
    fn mapping(&self, ui: &Ui) -> Option<Mapping> {
        Some(Mapping {
            projection: self.projection?,
            ppp: ui.ctx().pixels_per_point(),
        })
    }

    /// The topmost polygon under `at` (screen points).
    pub fn polygon_at(&self, m: &Mapping, at: Pos2) -> Option<Target> {
        let s = &self.scene;
        s.polygons.iter().rev().find_map(|p| {
            let outline: Vec<Vec2> = s.image(p).iter().map(|v| *v / m.ppp).collect();
            crate::editor::doc::contains(&outline, Vec2::new(at.x, at.y))
                .then(|| target_of(p.kind, p.index, self.point_max))
        })
    }

    /// The selected polygon's outline as drawn, in screen points.
    fn selected_outline(&self, m: &Mapping) -> Option<Vec<Pos2>> {
        let t = self.session.selected?;
        let p = self
            .scene
            .polygons
            .iter()
            .find(|p| target_of(p.kind, p.index, self.point_max) == t)?;
        Some(
            self.scene
                .image(p)
                .iter()
                .map(|v| Pos2::new(v.x / m.ppp, v.y / m.ppp))
                .collect(),
        )
    }

    /// Where each percent motor's range line runs, in face units.
    fn range_line(&self, m: Motor) -> Option<(Vec2, Vec2)> {
        if m.unit() != Unit::Percent {
            return None;
        }
        let d = &self.session.doc.design;
        let p = d.point(m.point());
        let l = d.limits(m);
        Some(match m.direction() {
            Direction::Horizontal => (Vec2::new(l.min, p.y), Vec2::new(l.max, p.y)),
            Direction::Vertical => (Vec2::new(p.x, l.min), Vec2::new(p.x, l.max)),
        })
    }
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

pub fn show(ed: &mut Editor, ui: &mut Ui) {
    egui::CentralPanel::no_frame().show(ui, |ui| {
        let rect = ui.max_rect();
        let response = ui.interact(rect, Id::new("viewport"), Sense::click_and_drag());
        let Some(m) = ed.mapping(ui) else { return };
        pointer(ed, ui, &m, &response);
        keys(ed, ui);
        paint(ed, ui, &m);
    });
}

fn pointer(ed: &mut Editor, ui: &Ui, m: &Mapping, r: &egui::Response) {
    let at = r.interact_pointer_pos();
    // A drag is recognised once the pointer has moved a little: it starts
    // where the button went down.
    let origin = ui.input(|i| i.pointer.press_origin()).or(at);
    if r.drag_started()
        && let Some(origin) = origin
    {
        start_drag(ed, m, origin);
    }
    if r.dragged()
        && let (Some(at), Some(drag)) = (at, ed.drag.clone())
    {
        continue_drag(ed, m, at, drag);
    }
    if r.drag_stopped() && ed.drag.take().is_some() {
        ed.session.commit();
    }
    if r.clicked()
        && let Some(at) = at
    {
        let hit = ed.polygon_at(m, at);
        match ed.mode {
            Mode::Shape => ed.session.selected = hit,
            Mode::Colours => {
                if let Some(t) = hit {
                    ed.session.selected = Some(t);
                    let polygon = polygon_ref(t);
                    ed.act(Action::SetColor {
                        polygon,
                        color: ed.paint,
                    });
                }
            }
            _ => {}
        }
    }
    if r.secondary_clicked()
        && ed.mode == Mode::Shape
        && let (Some(at), Some(t), Some(outline)) =
            (at, ed.session.selected, ed.selected_outline(m))
        && let Some(index) = outline.iter().position(|v| near(*v, at, 8.0))
    {
        ed.act(Action::DeletePoint {
            polygon: reference(t),
            index,
        });
    }
    let _ = ui;
}

fn start_drag(ed: &mut Editor, m: &Mapping, at: Pos2) {
    match ed.mode {
        Mode::Shape => {
            let Some(t) = ed.session.selected else {
                ed.session.selected = ed.polygon_at(m, at);
                return;
            };
            let Some(outline) = ed.selected_outline(m) else {
                return;
            };
            let polygon = reference(t);
            if let Some(index) = outline.iter().position(|v| near(*v, at, 8.0)) {
                ed.session.begin(&format!("drag a point of {polygon}"));
                ed.drag = Some(Drag::Vertex { polygon, index });
            } else if let Some(index) = edge_near(&outline, at, 6.0) {
                ed.session.begin(&format!("add a point to {polygon}"));
                ed.act(Action::InsertPoint {
                    polygon: polygon.clone(),
                    index,
                    at: m.to_face(at),
                });
                ed.drag = Some(Drag::Vertex { polygon, index });
            } else {
                ed.session.selected = ed.polygon_at(m, at);
            }
        }
        Mode::ControlPoints => {
            let d = &ed.session.doc.design;
            let hit = ControlPoint::ALL
                .into_iter()
                .find(|p| near(m.to_screen(d.point(*p)), at, 10.0));
            if let Some(point) = hit {
                ed.selected_point = Some(point);
                ed.session
                    .begin(&format!("drag control point {}", point.code()));
                ed.drag = Some(Drag::Control {
                    point,
                    last: m.to_face(at),
                });
            }
        }
        Mode::Ranges => {
            let hit = Motor::ALL.into_iter().find_map(|motor| {
                let (lo, hi) = ed.range_line(motor)?;
                if near(m.to_screen(lo), at, 8.0) {
                    Some((motor, false))
                } else if near(m.to_screen(hi), at, 8.0) {
                    Some((motor, true))
                } else {
                    None
                }
            });
            if let Some((motor, max)) = hit {
                ed.session.begin(&format!("drag {motor}'s range"));
                ed.drag = Some(Drag::RangeEnd { motor, max });
            }
        }
        Mode::Colours | Mode::Preview => {}
    }
}

fn continue_drag(ed: &mut Editor, m: &Mapping, at: Pos2, drag: Drag) {
    let to = m.to_face(at);
    match drag {
        Drag::Vertex { polygon, index } => ed.act(Action::MovePoint { polygon, index, to }),
        Drag::Control { point, last } => {
            ed.act(Action::MoveControlPoint {
                point,
                by: to - last,
            });
            ed.drag = Some(Drag::Control { point, last: to });
        }
        Drag::RangeEnd { motor, max } => {
            let l = ed.session.doc.design.limits(motor);
            let v = match motor.direction() {
                Direction::Horizontal => to.x,
                Direction::Vertical => to.y,
            };
            let (min, max) = if max { (l.min, v) } else { (v, l.max) };
            ed.act(Action::SetRange { motor, min, max });
        }
    }
}

fn keys(ed: &mut Editor, ui: &Ui) {
    if ui.input(|i| i.key_pressed(egui::Key::Escape)) && ed.drag.take().is_some() {
        ed.session.abort();
    }
    if ed.mode == Mode::Shape {
        // Up and down step through the free polygons, as in the paper.
        let n = ed.session.doc.design.free.len();
        let step = |i: usize, up: bool| if up { (i + 1) % n } else { (i + n - 1) % n };
        for (key, up) in [(egui::Key::ArrowUp, true), (egui::Key::ArrowDown, false)] {
            if n > 0 && ui.input(|i| i.key_pressed(key)) {
                let next = match ed.session.selected {
                    Some(Target::Free(i)) => step(i, up),
                    _ => 0,
                };
                ed.session.selected = Some(Target::Free(next));
            }
        }
    }
    if ed.mode != Mode::ControlPoints {
        return;
    }
    let Some(point) = ed.selected_point else {
        return;
    };
    let step = if ed.fast { 5.0 } else { 1.0 };
    let arrows = [
        (egui::Key::ArrowUp, Vec2::new(0.0, step)),
        (egui::Key::ArrowDown, Vec2::new(0.0, -step)),
        (egui::Key::ArrowLeft, Vec2::new(-step, 0.0)),
        (egui::Key::ArrowRight, Vec2::new(step, 0.0)),
    ];
    for (key, by) in arrows {
        if ui.input(|i| i.key_pressed(key)) {
            let a = Action::MoveControlPoint { point, by };
            let _ = ed
                .session
                .run_keyed(&a, Some(&format!("nudge {}", point.code())));
        }
    }
}

fn paint(ed: &Editor, ui: &Ui, m: &Mapping) {
    let painter = ui.painter();
    let accent = Color32::from_rgb(255, 200, 0);
    match ed.mode {
        Mode::Shape | Mode::Colours => {
            if let Some(outline) = ed.selected_outline(m) {
                let mut closed = outline.clone();
                closed.extend(outline.first());
                painter.add(egui::Shape::line(closed, Stroke::new(1.5, accent)));
                if ed.mode == Mode::Shape {
                    for v in &outline {
                        painter.circle(*v, 3.5, Color32::WHITE, Stroke::new(1.0, Color32::BLACK));
                    }
                }
            }
        }
        Mode::ControlPoints => {
            let d = &ed.session.doc.design;
            for p in ControlPoint::ALL {
                let at = m.to_screen(d.point(p));
                let selected = ed.selected_point == Some(p);
                let fill = if selected {
                    accent
                } else {
                    Color32::from_rgb(0, 200, 255)
                };
                painter.circle(at, 5.0, fill, Stroke::new(1.0, Color32::BLACK));
                painter.text(
                    at + egui::vec2(7.0, -7.0),
                    egui::Align2::LEFT_BOTTOM,
                    p.code(),
                    egui::FontId::proportional(12.0),
                    Color32::WHITE,
                );
            }
        }
        Mode::Ranges => {
            for motor in Motor::ALL {
                let Some((lo, hi)) = ed.range_line(motor) else {
                    continue;
                };
                let (a, b) = (m.to_screen(lo), m.to_screen(hi));
                painter.line_segment([a, b], Stroke::new(1.5, accent));
                for end in [a, b] {
                    painter.circle(end, 4.0, Color32::WHITE, Stroke::new(1.0, Color32::BLACK));
                }
                painter.text(
                    b + egui::vec2(5.0, 0.0),
                    egui::Align2::LEFT_CENTER,
                    motor.code(),
                    egui::FontId::proportional(11.0),
                    Color32::WHITE,
                );
            }
        }
        Mode::Preview => {}
    }
}
