//! The viewport's keys: nudging and deleting points and shapes, moving
//! control points.

use egui::Ui;
use glam::Vec2;

use crate::editor::action::Action;
use crate::editor::gui::{Mode, Shared};

/// What the keys do in `ed`'s mode (a drag's Esc is the pointer's).
pub(super) fn keys(ed: &mut Shared, ui: &Ui) {
    let pressed = |k: egui::Key| ui.input(|i| i.key_pressed(k));
    if pressed(egui::Key::Escape) {
        if !ed.pen.points.is_empty() {
            ed.pen.cancel();
        } else if !ed.session.selected_points().is_empty() {
            ed.session.select_points(Vec::new());
        } else if ed.mode == Mode::Shape {
            ed.session.select(None);
        }
    }
    match ed.mode {
        Mode::Shape => shape_keys(ed, ui),
        Mode::Pen => {
            if pressed(egui::Key::Enter) {
                ed.close_pen();
            }
            if pressed(egui::Key::Backspace) {
                ed.pen.points.pop();
            }
        }
        Mode::ControlPoints => control_keys(ed, ui),
        _ => {}
    }
}

/// Arrows move the selected points or polygon (Shift: 10 units), `[` and
/// `]` turn it, `+` and `-` scale it, Delete (or Backspace) removes the
/// selected points, or the selected shape when no point is selected, Tab
/// selects the next polygon in the drawing order.
fn shape_keys(ed: &mut Shared, ui: &Ui) {
    let pressed = |k: egui::Key| ui.input(|i| i.key_pressed(k));
    if pressed(egui::Key::Tab) {
        let order = crate::editor::target::drawing_order(&ed.session.doc);
        let now = order
            .iter()
            .position(|(t, _)| Some(*t) == ed.session.selected());
        let back = ui.input(|i| i.modifiers.shift);
        let n = order.len();
        let next = match (now, back) {
            (None, _) => 0,
            (Some(i), false) => (i + 1) % n,
            (Some(i), true) => (i + n - 1) % n,
        };
        ed.session.select(order.get(next).map(|r| r.0));
    }
    let Some(t) = ed.session.selected() else {
        return;
    };
    let step = if ui.input(|i| i.modifiers.shift) {
        10.0
    } else {
        1.0
    };
    let points = ed.session.selected_points().to_vec();
    let polygon = t.reference();
    for (key, by) in [
        (egui::Key::ArrowUp, Vec2::new(0.0, step)),
        (egui::Key::ArrowDown, Vec2::new(0.0, -step)),
        (egui::Key::ArrowLeft, Vec2::new(-step, 0.0)),
        (egui::Key::ArrowRight, Vec2::new(step, 0.0)),
    ] {
        if pressed(key) {
            // The state being edited, as a drag moves it.
            let a = if points.is_empty() {
                Action::MovePolygon {
                    polygon: polygon.clone(),
                    by,
                }
            } else {
                Action::MovePoints {
                    polygon: polygon.clone(),
                    by,
                    indices: points.clone(),
                }
            };
            let _ = ed.session.run_keyed(&a, Some(&format!("nudge {polygon}")));
        }
    }
    let whole = t.polygon_reference();
    let turn = [
        (egui::Key::OpenBracket, 5.0),
        (egui::Key::CloseBracket, -5.0),
    ];
    for (key, degrees) in turn {
        if pressed(key) {
            let a = Action::RotatePolygon {
                polygon: whole.clone(),
                degrees,
            };
            let _ = ed.session.run_keyed(&a, Some(&format!("turn {whole}")));
        }
    }
    let scale = [
        (egui::Key::Plus, 1.1),
        (egui::Key::Equals, 1.1),
        (egui::Key::Minus, 1.0 / 1.1),
    ];
    for (key, f) in scale {
        if pressed(key) {
            let a = Action::ScalePolygon {
                polygon: whole.clone(),
                factor: Vec2::splat(f),
            };
            let _ = ed.session.run_keyed(&a, Some(&format!("scale {whole}")));
        }
    }
    if pressed(egui::Key::C) && !points.is_empty() {
        toggle_corners(ed, t, &points);
    }
    if pressed(egui::Key::Delete) || pressed(egui::Key::Backspace) {
        if !points.is_empty() {
            delete_points(ed, &polygon, &points);
        } else if !matches!(
            t,
            crate::editor::apply::Target::Face | crate::editor::apply::Target::Pupil(_)
        ) {
            // The shape itself, as in every drawing tool.
            let a = Action::DeletePolygon { polygon: whole };
            if ed.session.run(&a).is_ok() {
                ed.session.select(None);
            }
        } else {
            ed.session.message = format!(
                "{} cannot be deleted: every face has its face polygon and two pupils",
                crate::editor::apply::name_of(&ed.session.doc, t)
            );
        }
    }
}

/// C: the selected points smooth, or corners when they all are smooth
/// already; one step.
fn toggle_corners(ed: &mut Shared, t: crate::editor::apply::Target, points: &[usize]) {
    let knots = crate::editor::apply::knots(&ed.session.doc, t);
    let all_smooth =
        knots.is_some_and(|k| points.iter().all(|i| k.get(*i).is_some_and(|k| k.smooth)));
    let polygon = t.reference();
    let actions: Vec<Action> = points
        .iter()
        .map(|&index| Action::SetKnot {
            polygon: polygon.clone(),
            index: Some(index),
            smooth: !all_smooth,
        })
        .collect();
    let what = if all_smooth { "corners" } else { "smooth" };
    if ed
        .session
        .run_as_one(&format!("make points of {polygon} {what}"), &actions)
        .is_ok()
    {
        ed.session.message = format!("{} point(s) of {polygon} made {what}", points.len());
    }
}

/// Removes the selected points of a polygon: one action, refused (with
/// its reason on the help line) if fewer than 3 would remain.
fn delete_points(ed: &mut Shared, polygon: &str, points: &[usize]) {
    let a = Action::DeletePoints {
        polygon: polygon.to_string(),
        indices: points.to_vec(),
    };
    if ed.session.run(&a).is_ok() {
        ed.session.select_points(Vec::new());
    }
}

fn control_keys(ed: &mut Shared, ui: &Ui) {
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
            let a = Action::MoveControlPoint {
                point,
                by,
                rig_only: ed.alone,
            };
            let _ = ed
                .session
                .run_keyed(&a, Some(&format!("nudge {}", point.code())));
        }
    }
}
