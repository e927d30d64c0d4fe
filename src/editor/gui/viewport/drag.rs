//! Dragging in the viewport: points, shapes and their frames' handles,
//! control points, and the selection box.

use egui::Pos2;
use glam::Vec2;

use super::{
    Drag, Mapping, control_handles, curve_handles, near, range_handles, selected_edge_near,
    selected_outline,
};
use crate::editor::action::Action;
use crate::editor::apply::middle;
use crate::editor::gui::handles::{self, Handle};
use crate::editor::gui::{Mode, Shared};
use crate::face::Direction;

/// The drag a button pressed at `at` starts, if any.
pub(super) fn start_drag(
    ed: &mut Shared,
    m: &Mapping,
    at: Pos2,
    mods: egui::Modifiers,
) -> Option<Drag> {
    let to = m.to_face(at);
    match ed.mode {
        Mode::Shape => Some(start_shape_drag(ed, m, at, mods.shift)),
        Mode::ControlPoints => {
            let hit = control_handles(ed, m)
                .into_iter()
                .find(|(_, _, shown)| near(*shown, at, 8.0));
            let (point, _, _) = hit?;
            ed.selected_point = Some(point);
            ed.session
                .begin(&format!("drag control point {}", point.code()));
            Some(Drag::Control {
                point,
                last: to,
                alone: ed.alone || mods.alt,
            })
        }
        Mode::Ranges => {
            let hit = range_handles(ed, m)
                .into_iter()
                .find(|(_, _, _, shown)| near(*shown, at, 7.0));
            let (motor, max, _, _) = hit?;
            ed.session.begin(&format!("drag {motor}'s range"));
            Some(Drag::RangeEnd { motor, max })
        }
        Mode::Pen if ed.pen.stroke.is_some() => Some(Drag::Stroke { path: vec![to] }),
        Mode::Pen | Mode::Colours | Mode::Preview => None,
    }
}

/// The drag a button pressed at `at` in Shape mode starts: of a handle,
/// points, the selected polygon, or else a selection box.
fn start_shape_drag(ed: &mut Shared, m: &Mapping, at: Pos2, shift: bool) -> Drag {
    let to = m.to_face(at);
    let selected = ed.session.selected();
    let outline = selected_outline(ed, m);
    if let (Some(t), Some(outline)) = (selected, outline) {
        let polygon = t.reference();
        let frame = handles::frame_handles(&outline);
        let handle = frame
            .as_ref()
            .and_then(|(_, hs)| hs.iter().find(|(_, p)| near(*p, at, 6.0)).map(|h| h.0));
        if let Some(handle) = handle {
            ed.session.begin(&format!("transform {polygon}"));
            return Drag::Frame {
                polygon,
                handle,
                last: to,
            };
        }
        if let Some((index, after, _, _)) = curve_handles(ed, m)
            .into_iter()
            .find(|(_, _, _, tip)| near(*tip, at, 6.0))
        {
            ed.session.begin(&format!("drag a handle of {polygon}"));
            return Drag::CurveHandle {
                polygon,
                index,
                after,
            };
        }
        if let Some(index) = outline.iter().position(|v| near(*v, at, 8.0)) {
            let chosen = ed.session.selected_points();
            let indices = if chosen.contains(&index) {
                chosen.to_vec()
            } else {
                vec![index]
            };
            ed.session.select_points(indices.clone());
            ed.session.begin(&format!("drag points of {polygon}"));
            return Drag::Points {
                polygon,
                indices,
                last: to,
            };
        }
        // Not at a point: an edge bends, the inside moves the shape.
        if !matches!(
            t,
            crate::editor::apply::Target::Point(..) | crate::editor::apply::Target::Pupil(_)
        ) && let Some(edge) = selected_edge_near(ed, m, at, 5.0)
        {
            ed.session.begin(&format!("bend {polygon}"));
            return Drag::Bend { polygon, edge };
        }
        let inside = crate::editor::doc::contains(
            &outline
                .iter()
                .map(|p| Vec2::new(p.x, p.y))
                .collect::<Vec<_>>(),
            Vec2::new(at.x, at.y),
        );
        if inside && !shift {
            ed.session.begin(&format!("move {polygon}"));
            return Drag::Body { polygon, last: to };
        }
    }
    // Elsewhere: a box that selects points of the selected polygon.
    Drag::Box { from: at, to: at }
}

/// The pointer moved to `at` during `drag`: its change, and the drag from
/// here on (as it was where the change is refused).
pub(super) fn continue_drag(ed: &mut Shared, m: &Mapping, at: Pos2, drag: Drag) -> Drag {
    let to = m.to_face(at);
    match drag {
        Drag::Points {
            polygon,
            indices,
            last,
        } => {
            let by = to - last;
            let action = match indices.as_slice() {
                [index] => Action::MovePoint {
                    polygon: polygon.clone(),
                    index: *index,
                    to: current_vertex(ed, &polygon, *index).unwrap_or(last) + by,
                },
                _ => Action::MovePoints {
                    polygon: polygon.clone(),
                    by,
                    indices: indices.clone(),
                },
            };
            // A refused move (a hole leaving the face) waits where it was.
            let last = if ed.session.run(&action).is_ok() {
                to
            } else {
                last
            };
            Drag::Points {
                polygon,
                indices,
                last,
            }
        }
        Drag::Body { polygon, last } => {
            let a = Action::MovePolygon {
                polygon: polygon.clone(),
                by: to - last,
            };
            let last = if ed.session.run(&a).is_ok() { to } else { last };
            Drag::Body { polygon, last }
        }
        Drag::Frame {
            polygon,
            handle,
            last,
        } => drag_box(ed, polygon, handle, last, to),
        Drag::Control { point, last, alone } => {
            ed.act(Action::MoveControlPoint {
                point,
                by: to - last,
                rig_only: alone,
            });
            Drag::Control {
                point,
                last: to,
                alone,
            }
        }
        Drag::RangeEnd { motor, max } => {
            let l = ed.session.doc.design.limits(motor);
            let v = match motor.direction() {
                Direction::Horizontal => to.x,
                Direction::Vertical => to.y,
            };
            let (min, hi) = if max { (l.min, v) } else { (v, l.max) };
            ed.act(Action::SetRange {
                motor,
                min,
                max: hi,
            });
            Drag::RangeEnd { motor, max }
        }
        Drag::Bend { polygon, edge } => {
            // A refused bend (a hole leaving the face) waits where it was.
            let _ = ed.session.run(&Action::Bend {
                polygon: polygon.clone(),
                edge,
                through: to,
            });
            Drag::Bend { polygon, edge }
        }
        Drag::CurveHandle {
            polygon,
            index,
            after,
        } => {
            let knot = crate::editor::apply::find(&ed.session.doc, &polygon)
                .ok()
                .and_then(|t| crate::editor::apply::knots(&ed.session.doc, t))
                .and_then(|k| k.get(index).copied());
            if let Some(k) = knot {
                let _ = ed.session.run(&Action::SetHandle {
                    polygon: polygon.clone(),
                    index,
                    after,
                    to: to - k.at,
                });
            }
            Drag::CurveHandle {
                polygon,
                index,
                after,
            }
        }
        Drag::Box { from, .. } => Drag::Box { from, to: at },
        Drag::Stroke { mut path } => {
            path.push(to);
            Drag::Stroke { path }
        }
    }
}

/// A frame handle dragged on from `last` to `to` (face units): the scale
/// or turn it makes about the polygon's middle; the drag from here on.
fn drag_box(ed: &mut Shared, polygon: String, handle: Handle, last: Vec2, to: Vec2) -> Drag {
    let mid = crate::editor::apply::find(&ed.session.doc, &polygon)
        .ok()
        .and_then(|t| crate::editor::target::outline(&ed.session.doc, t))
        .map(middle);
    let moved = mid
        .and_then(|mid| box_action(&polygon, handle, mid, last, to))
        .is_some_and(|a| ed.session.run(&a).is_ok());
    Drag::Frame {
        polygon,
        handle,
        last: if moved { to } else { last },
    }
}

/// A vertex of a polygon as it is now.
fn current_vertex(ed: &Shared, polygon: &str, index: usize) -> Option<Vec2> {
    let t = crate::editor::apply::find(&ed.session.doc, polygon).ok()?;
    crate::editor::target::outline(&ed.session.doc, t)?
        .get(index)
        .copied()
}

/// The scale or turn a frame handle makes when dragged from `last` to
/// `to` (face units) about `mid`.
fn box_action(polygon: &str, handle: Handle, mid: Vec2, last: Vec2, to: Vec2) -> Option<Action> {
    let (a, b) = (last - mid, to - mid);
    let ratio = |x: f32, y: f32| (x.abs() > 0.5).then(|| (y.abs() / x.abs()).clamp(0.2, 5.0));
    let polygon = polygon.to_string();
    let factor = match handle {
        Handle::Turn => {
            if a.length() < 0.5 || b.length() < 0.5 {
                return None;
            }
            let degrees = a.angle_to(b).to_degrees();
            return Some(Action::RotatePolygon { polygon, degrees });
        }
        Handle::Corner => Vec2::splat(ratio(a.length(), b.length())?),
        Handle::SideX => Vec2::new(ratio(a.x, b.x)?, 1.0),
        Handle::SideY => Vec2::new(1.0, ratio(a.y, b.y)?),
    };
    Some(Action::ScalePolygon { polygon, factor })
}

pub(super) fn select_in_box(ed: &mut Shared, m: &Mapping, from: Pos2, to: Pos2, add: bool) {
    let rect = egui::Rect::from_two_pos(from, to);
    let Some(outline) = selected_outline(ed, m) else {
        return;
    };
    let mut points: Vec<usize> = if add {
        ed.session.selected_points().to_vec()
    } else {
        Vec::new()
    };
    points.extend(
        outline
            .iter()
            .enumerate()
            .filter(|(_, p)| rect.contains(**p))
            .map(|(i, _)| i),
    );
    ed.session.select_points(points);
}
