//! What the viewport draws over the face: feature lines, outlines and
//! handles, the selection, the pen's path.

use egui::{Color32, Pos2, Stroke, Ui};

use super::{
    Drag, Mapping, control_handles, curve_handles, drawn_outline, range_handles, range_line,
    selected_outline,
};
use crate::editor::gui::handles::{self, outlined_text};
use crate::editor::gui::{Mode, Shared};
use crate::face::Motor;

/// The lines (or curves) joining each feature's control points at rest,
/// as the rig follows them.
fn paint_feature_lines(ed: &Shared, painter: &egui::Painter, m: &Mapping) {
    let face = ed.face();
    let rig = face.rig();
    let lines = rig.lines(&face.design().points);
    let stroke = Stroke::new(1.0, Color32::from_rgba_unmultiplied(255, 255, 255, 150));
    for f in crate::face::Feature::ALL {
        for c in 0..crate::face::rig::MAX_CHAINS {
            let points = rig.chain_outline(&lines, f, c, 32);
            for pair in points.windows(2) {
                painter.line_segment([m.to_screen(pair[0]), m.to_screen(pair[1])], stroke);
            }
        }
    }
}

/// Draws the overlays of `ed`'s mode (with the selection box of `drag`).
pub(super) fn paint(ed: &Shared, drag: Option<&Drag>, ui: &Ui, m: &Mapping) {
    let painter = ui.painter();
    let accent = Color32::from_rgb(255, 200, 0);
    match ed.mode {
        Mode::Shape | Mode::Colours => paint_selection(ed, drag, painter, m, accent),
        Mode::Pen => {
            paint_pen(ed, ui, painter, m, accent);
            if let Some(Drag::Stroke { path }) = drag {
                let line: Vec<Pos2> = path.iter().map(|p| m.to_screen(*p)).collect();
                painter.add(egui::Shape::line(line, Stroke::new(2.0, accent)));
            }
        }
        Mode::ControlPoints => {
            paint_feature_lines(ed, painter, m);
            for (p, at, shown) in control_handles(ed, m) {
                if shown != at {
                    painter.line_segment([at, shown], Stroke::new(1.0, Color32::WHITE));
                    painter.circle_filled(at, 2.0, Color32::WHITE);
                }
                let selected = ed.selected_point == Some(p);
                let fill = if selected {
                    accent
                } else {
                    Color32::from_rgb(0, 200, 255)
                };
                painter.circle(shown, 5.0, fill, Stroke::new(1.0, Color32::BLACK));
                outlined_text(
                    painter,
                    shown + egui::vec2(7.0, -7.0),
                    egui::Align2::LEFT_BOTTOM,
                    p.code(),
                    12.0,
                );
            }
        }
        Mode::Ranges => {
            let motors: Vec<Motor> = ed.session.doc.design.motor_list().collect();
            for motor in motors {
                let Some((lo, hi)) = range_line(ed, motor) else {
                    continue;
                };
                let (a, b) = (m.to_screen(lo), m.to_screen(hi));
                painter.line_segment([a, b], Stroke::new(1.5, accent));
            }
            for (motor, max, at, shown) in range_handles(ed, m) {
                if shown != at {
                    painter.line_segment([at, shown], Stroke::new(1.0, Color32::WHITE));
                }
                painter.circle(shown, 4.0, Color32::WHITE, Stroke::new(1.0, Color32::BLACK));
                let label = format!("{motor} {}", if max { "100 %" } else { "0 %" });
                outlined_text(
                    painter,
                    shown + egui::vec2(6.0, 0.0),
                    egui::Align2::LEFT_CENTER,
                    &label,
                    11.0,
                );
            }
        }
        Mode::Preview => {}
    }
}

fn paint_selection(
    ed: &Shared,
    drag: Option<&Drag>,
    painter: &egui::Painter,
    m: &Mapping,
    accent: Color32,
) {
    let Some(outline) = selected_outline(ed, m) else {
        return;
    };
    in_context(ed, painter, m);
    let mut closed = drawn_outline(ed, m).unwrap_or_else(|| outline.clone());
    closed.extend(closed.first().copied());
    painter.add(egui::Shape::line(closed, Stroke::new(1.5, accent)));
    if ed.mode != Mode::Shape {
        return;
    }
    // A curve's handles: a line from its point to a small square.
    for (_, _, at, tip) in curve_handles(ed, m) {
        painter.line_segment([at, tip], Stroke::new(1.0, accent));
        let r = egui::Rect::from_center_size(tip, egui::vec2(6.0, 6.0));
        painter.rect_filled(r, 0.0, accent);
    }
    if let Some((rect, hs)) = handles::frame_handles(&outline) {
        handles::paint_frame(painter, rect, &hs, accent);
    }
    let chosen = ed.session.selected_points();
    for (i, v) in outline.iter().enumerate() {
        let fill = if chosen.contains(&i) {
            accent
        } else {
            Color32::WHITE
        };
        painter.circle(*v, 3.5, fill, Stroke::new(1.0, Color32::BLACK));
    }
    if let Some(Drag::Box { from, to }) = drag {
        let r = egui::Rect::from_two_pos(*from, *to);
        painter.rect_stroke(
            r,
            0.0,
            Stroke::new(1.0, Color32::WHITE),
            egui::StrokeKind::Middle,
        );
    }
}

/// A motor-attached shape (a lid, a lash) is edited in one state, with
/// its feature moved there (a shut eye is gone): its other state and its
/// feature's shapes at rest are drawn faintly, so it is seen in context.
fn in_context(ed: &Shared, painter: &egui::Painter, m: &Mapping) {
    let Some(crate::editor::apply::Target::Point(i, _)) = ed.session.selected() else {
        return;
    };
    let d = &ed.session.doc.design;
    let Some(p) = d.point_attached.get(i) else {
        return;
    };
    let faint = Stroke::new(1.0, Color32::from_rgba_unmultiplied(255, 255, 255, 110));
    let ring = |vs: &[glam::Vec2]| {
        let mut line: Vec<Pos2> = vs.iter().map(|v| m.to_screen(*v)).collect();
        line.extend(line.first().copied());
        line
    };
    let other = if ed.point_max { &p.min } else { &p.max };
    for seg in ring(other).windows(2).step_by(2) {
        painter.line_segment([seg[0], seg[1]], faint);
    }
    let feature = p.motor.point().feature();
    for h in d
        .holes
        .iter()
        .filter(|h| h.feature.is_some() && h.feature == feature)
    {
        painter.add(egui::Shape::line(ring(&h.polygon.vertices), faint));
    }
}

fn paint_pen(ed: &Shared, ui: &Ui, painter: &egui::Painter, m: &Mapping, accent: Color32) {
    let mut line: Vec<Pos2> = ed.pen.points.iter().map(|p| m.to_screen(*p)).collect();
    if let Some(hover) = ui.input(|i| i.pointer.hover_pos()) {
        line.push(hover);
    }
    painter.add(egui::Shape::line(line.clone(), Stroke::new(1.5, accent)));
    for (i, p) in ed.pen.points.iter().enumerate() {
        let r = if i == 0 { 5.0 } else { 3.5 };
        painter.circle(
            m.to_screen(*p),
            r,
            Color32::WHITE,
            Stroke::new(1.0, Color32::BLACK),
        );
    }
}
