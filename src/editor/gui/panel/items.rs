//! The panel's item rows: the selection and its buttons, new shapes,
//! mirror links, the drawing-order list.

use egui::Ui;

use super::{PANEL_WIDTH, name_field, octagon};
use crate::editor::action::{Action, Role};
use crate::editor::apply::{State, Target};
use crate::editor::gui::Shared;
use crate::editor::gui::pen::PenKind;
use crate::face::{Feature, Motor};
use glam::Vec2;

/// The selected polygon: its name, what can be done to it. Every row is
/// always there, disabled when it does not apply, so the panel holds still.
pub(super) fn selection(ed: &mut Shared, ui: &mut Ui) {
    let selected = ed.session.selected();
    let doc = &ed.session.doc;
    let name = selected.map_or(String::new(), |t| {
        crate::editor::apply::name_of(doc, t).to_string()
    });
    let kind = selected.map_or("nothing selected", |t| {
        crate::editor::target::kind_of(doc, t)
    });
    ui.horizontal(|ui| {
        ui.label(format!("{kind:<8}"));
        let (r, renamed) = name_field(ui, "polygon name", &name, selected.is_some(), 200.0);
        ed.widget("polygon name", &r);
        if let (Some(t), Some(name)) = (selected, renamed) {
            let polygon = t.polygon_reference();
            ed.act(Action::RenamePolygon { polygon, name });
        }
    });
    selection_buttons(ed, ui, selected);
    // Each row reads the selection as the rows above left it (a Delete, a
    // new role).
    ed.session.revalidate();
    role(ed, ui, ed.session.selected());
    ed.session.revalidate();
    mirror(ed, ui, ed.session.selected());
    ui.add_enabled_ui(matches!(selected, Some(Target::Point(..))), |ui| {
        ui.horizontal(|ui| {
            ui.label("Editing state:");
            ui.radio_value(&mut ed.point_max, false, "min");
            ui.radio_value(&mut ed.point_max, true, "max");
        });
    });
    if let Some(Target::Point(i, _)) = ed.session.selected() {
        let state = if ed.point_max { State::Max } else { State::Min };
        ed.session.select(Some(Target::Point(i, state)));
    }
}

/// Copy, Forward, Back, the layer and Delete for the selected polygon;
/// disabled where they do not apply.
pub(super) fn selection_buttons(ed: &mut Shared, ui: &mut Ui, selected: Option<Target>) {
    let free = match selected {
        Some(Target::Free(i)) => Some(i),
        _ => None,
    };
    let d = &ed.session.doc.design;
    let (behind, n) = (d.behind, d.free.len());
    // Forward: drawn later (over more); back: drawn earlier. Each within
    // its kind (free polygons within their layer; the layer button moves
    // between them).
    let (i, start, end, at): (usize, usize, usize, fn(usize) -> Target) = match selected {
        Some(Target::Free(i)) if i < behind => (i, 0, behind, Target::Free),
        Some(Target::Free(i)) => (i, behind, n, Target::Free),
        Some(Target::Hole(i)) => (i, 0, d.holes.len(), Target::Hole),
        Some(Target::Feature(i)) => (i, 0, d.feature_attached.len(), Target::Feature),
        _ => (0, 0, 0, Target::Free),
    };
    let orderable = end > start;
    ui.horizontal(|ui| {
        let b = |ui: &mut Ui, on: bool, label: &str| ui.add_enabled(on, egui::Button::new(label));
        let copyable = selected.is_some_and(|t| !matches!(t, Target::Face | Target::Pupil(_)));
        let r = b(ui, copyable, "Copy").on_hover_text("a copy, drawn just over it");
        ed.widget("Copy", &r);
        if let (true, Some(t)) = (r.clicked(), selected) {
            let base = crate::editor::apply::name_of(&ed.session.doc, t).to_string();
            let name = crate::editor::target::fresh_name(&ed.session.doc, &format!("{base} copy"));
            ed.act(Action::DuplicatePolygon {
                polygon: t.polygon_reference(),
                name,
            });
        }
        let r = b(ui, orderable && i + 1 < end, "Forward");
        ed.widget("Forward", &r);
        if r.clicked() {
            swap(ed, at(i), at(i + 1));
        }
        let r = b(ui, orderable && i > start, "Back");
        ed.widget("Back", &r);
        if r.clicked() {
            swap(ed, at(i), at(i - 1));
        }
        let is_behind = free.is_some_and(|i| i < behind);
        let label = if is_behind { "To front" } else { "Behind" };
        let r = b(ui, free.is_some(), label).on_hover_text("draw it behind the face, or over it");
        ed.widget("layer", &r);
        if let (true, Some(i)) = (r.clicked(), free) {
            let name = ed.session.doc.design.free[i].name.clone();
            ed.act(Action::SetLayer {
                polygon: format!("free:{i}"),
                behind: !is_behind,
            });
            ed.session
                .select(crate::editor::apply::find(&ed.session.doc, &name).ok());
        }
        let deletable = selected.is_some_and(|t| !matches!(t, Target::Face | Target::Pupil(_)));
        let r = b(ui, deletable, "Delete");
        ed.widget("Delete", &r);
        if let (true, Some(t)) = (r.clicked(), selected) {
            let polygon = t.polygon_reference();
            ed.act(Action::DeletePolygon { polygon });
            ed.session.select(None);
        }
    });
}

/// Swaps polygons `i` and `j` of one kind in the drawing order; the
/// selection goes with the one moved.
pub(super) fn swap(ed: &mut Shared, i: Target, j: Target) {
    ed.act(Action::SwapOrder {
        a: i.reference(),
        b: j.reference(),
    });
    ed.session.select(Some(j));
}

/// What the selected shape is, and a menu to make it something else: a
/// free shape, a hole, a shape that follows a feature, one that moves with
/// a motor (a lid, a lash), or a feature itself. One step each; what
/// cannot be is refused with the reason on the help line.
pub(super) fn role(ed: &mut Shared, ui: &mut Ui, selected: Option<Target>) {
    let changeable = selected.is_some_and(|t| !matches!(t, Target::Face | Target::Pupil(_)));
    let d = &ed.session.doc.design;
    let now = match selected {
        None => String::new(),
        Some(Target::Face) => "the face".into(),
        Some(Target::Pupil(0)) => "the right pupil".into(),
        Some(Target::Pupil(_)) => "the left pupil".into(),
        Some(Target::Free(i)) if i < d.behind => "free, behind the face".into(),
        Some(Target::Free(_)) => "free".into(),
        Some(Target::Hole(i)) => match d.holes.get(i).and_then(|h| h.feature) {
            Some(f) => format!("hole in the {f}"),
            None => "hole, follows nothing".into(),
        },
        Some(Target::Feature(i)) => d
            .feature_attached
            .get(i)
            .map_or(String::new(), |p| format!("follows the {}", p.feature)),
        Some(Target::Point(i, _)) => d
            .point_attached
            .get(i)
            .map_or(String::new(), |p| format!("moves with {}", p.motor)),
    };
    let features: Vec<Feature> = Feature::ALL
        .into_iter()
        .filter(|f| d.has_feature(*f))
        .collect();
    let motors: Vec<Motor> = d
        .motor_list()
        .filter(|m| m.unit() == crate::face::Unit::Percent)
        .collect();
    let mut chosen = None;
    ui.add_enabled_ui(changeable, |ui| {
        ui.horizontal(|ui| {
            ui.label("Role:");
            let r = ui.menu_button(format!("{now} ⏷"), |ui| {
                let mut item = |ui: &mut Ui, ed: &mut Shared, label: &str, role: Role| {
                    let r = ui.button(label);
                    ed.widget(&format!("role {}", role.words().join(" ")), &r);
                    if r.clicked() {
                        chosen = Some(role);
                        ui.close();
                    }
                };
                item(ui, ed, "free shape", Role::Free);
                let sub = ui.menu_button("the feature itself", |ui| {
                    for f in Feature::ALL {
                        item(ui, ed, &format!("the {f}"), Role::Is(f));
                    }
                });
                ed.widget("role menu the feature itself", &sub.response);
                let sub = ui.menu_button("hole (cut out)", |ui| {
                    item(ui, ed, "follows nothing", Role::Hole(None));
                    for f in [Feature::EyeRight, Feature::EyeLeft, Feature::Mouth] {
                        item(ui, ed, &format!("in the {f}"), Role::Hole(Some(f)));
                    }
                });
                ed.widget("role menu hole", &sub.response);
                let sub = ui.menu_button("follows a feature", |ui| {
                    for f in &features {
                        item(ui, ed, &format!("the {f}"), Role::Follows(*f));
                    }
                });
                ed.widget("role menu follows a feature", &sub.response);
                let sub = ui.menu_button("moves with a motor (lid, lash)", |ui| {
                    egui::ScrollArea::vertical()
                        .max_height(300.0)
                        .show(ui, |ui| {
                            for m in &motors {
                                item(
                                    ui,
                                    ed,
                                    &format!("{m}: {}", m.description()),
                                    Role::Motor(*m),
                                );
                            }
                        });
                });
                ed.widget("role menu moves with a motor", &sub.response);
            });
            ed.widget("Role", &r.response);
        });
    });
    if let (Some(role), Some(t)) = (chosen, selected) {
        let name = crate::editor::apply::name_of(&ed.session.doc, t).to_string();
        ed.act(Action::SetRole {
            polygon: t.polygon_reference(),
            role,
        });
        // The selection follows the shape into its new kind.
        let found = crate::editor::apply::find(&ed.session.doc, &name).ok();
        if found.is_some() {
            ed.session.select(found);
        }
    }
}

/// The kind a new shape has (the pen draws it too), and the button that
/// makes one at the middle of the face.
pub(super) fn new_shapes(ed: &mut Shared, ui: &mut Ui) {
    ui.label("New shapes (the Pen draws them point by point)");
    ui.horizontal_wrapped(|ui| {
        for (k, label) in [
            (PenKind::Free, "free"),
            (PenKind::Behind, "behind"),
            (PenKind::Hole, "hole"),
            (PenKind::Feature, "feature"),
            (PenKind::Point, "motor"),
        ] {
            let r = ui
                .selectable_label(ed.pen.kind == k, label)
                .on_hover_text(k.name());
            ed.widget(&format!("kind {label}"), &r);
            if r.clicked() {
                ed.pen.kind = k;
                ed.pen.settle();
            }
        }
    });
    let r = ui
        .checkbox(&mut ed.pen.smooth, "Smooth points (curves)")
        .on_hover_text("the outline a curve through the points: four make a round shape; C toggles a selected point");
    ed.widget("smooth points", &r);
    ui.horizontal(|ui| {
        let mut on = ed.pen.stroke.is_some();
        let r = ui
            .checkbox(&mut on, "Stroke: drag to draw, width")
            .on_hover_text("a whisker, a brow, a strand of hair in one drag, thin at its ends");
        ed.widget("stroke", &r);
        let default = ed.session.doc.design.canvas.abs().max_element() / 100.0;
        let mut width = ed.pen.stroke.unwrap_or(default);
        let w = ui.add_enabled(
            on,
            egui::DragValue::new(&mut width)
                .range(0.5..=100.0)
                .speed(0.2),
        );
        ed.widget("stroke width", &w);
        ed.pen.stroke = on.then_some(width);
    });
    ui.horizontal(|ui| {
        let feature_kind = matches!(ed.pen.kind, PenKind::Hole | PenKind::Feature);
        ui.add_enabled_ui(feature_kind, |ui| {
            let d = &ed.session.doc.design;
            let features: Vec<Feature> = ed
                .pen
                .features()
                .iter()
                .copied()
                .filter(|f| d.has_feature(*f))
                .collect();
            egui::ComboBox::from_id_salt("pen feature")
                .width(95.0)
                .selected_text(ed.pen.feature.name())
                .show_ui(ui, |ui| {
                    for f in &features {
                        let r = ui.selectable_value(&mut ed.pen.feature, *f, f.name());
                        ed.widget(&format!("feature {}", f.name()), &r);
                    }
                });
        });
        ui.add_enabled_ui(ed.pen.kind == PenKind::Point, |ui| {
            egui::ComboBox::from_id_salt("pen motor")
                .width(50.0)
                .selected_text(ed.pen.motor.code())
                .show_ui(ui, |ui| {
                    let motors: Vec<Motor> = ed.session.doc.design.motor_list().collect();
                    for m in motors {
                        let r = ui
                            .selectable_value(&mut ed.pen.motor, m, m.code())
                            .on_hover_text(m.description());
                        ed.widget(&format!("motor {}", m.code()), &r);
                    }
                });
        });
        let r = ui.button("New shape");
        ed.widget("New shape", &r);
        if r.clicked() {
            new_shape(ed);
        }
    });
}

/// A shape of the chosen kind where its kind makes sense (the face's
/// middle, a feature's point, a motor's point), large enough to grab, in a
/// colour that stands out.
pub(super) fn new_shape(ed: &mut Shared) {
    use crate::face::ControlPoint as P;
    let d = &ed.session.doc.design;
    let size = d.canvas.min_element() * 0.06;
    let at = match ed.pen.kind {
        PenKind::Free | PenKind::Behind => Vec2::ZERO,
        PenKind::Hole | PenKind::Feature => match ed.pen.feature {
            Feature::BrowRight => d.point(P::Brc),
            Feature::BrowLeft => d.point(P::Blc),
            Feature::EyeRight | Feature::PupilRight => (d.point(P::Eru) + d.point(P::Erl)) / 2.0,
            Feature::EyeLeft | Feature::PupilLeft => (d.point(P::Elu) + d.point(P::Ell)) / 2.0,
            Feature::Mouth => (d.point(P::Mt) + d.point(P::Mb)) / 2.0,
            Feature::Nose => d.point(P::Nt),
            Feature::EarRight => (d.point(P::Ear) + d.point(P::EarBase)) / 2.0,
            Feature::EarLeft => (d.point(P::Eal) + d.point(P::EalBase)) / 2.0,
        },
        PenKind::Point => d.point(ed.pen.motor.point()),
    };
    let mut pen = ed.pen.clone();
    pen.points = octagon(at, size);
    std::mem::swap(&mut ed.pen, &mut pen);
    ed.close_pen();
    // The pen's own points (if it was drawing) come back.
    ed.pen.points = pen.points;
}

/// Links the selected polygon to another as its mirror image, or unlinks it.
pub(super) fn mirror(ed: &mut Shared, ui: &mut Ui, t: Option<Target>) {
    let linkable = t.is_some_and(|t| !matches!(t, Target::Face | Target::Pupil(_)));
    let name = t.map_or(String::new(), |t| {
        crate::editor::apply::name_of(&ed.session.doc, t).to_string()
    });
    let other = linkable
        .then(|| ed.session.doc.mirror_of(&name).map(String::from))
        .flatten();
    ui.add_enabled_ui(linkable, |ui| {
        ui.horizontal(|ui| match other {
            Some(other) => {
                let r = ui.button("Unmirror");
                ed.widget("Unmirror", &r);
                if r.clicked() {
                    ed.act(Action::Unmirror {
                        polygon: name.clone(),
                    });
                }
                ui.label(format!("mirrored with {other:?}"));
            }
            None => {
                let names = mirror_targets(ed, t);
                let combo = egui::ComboBox::from_id_salt("mirror with")
                    .selected_text("Mirror onto...")
                    .show_ui(ui, |ui| {
                        let r = ui.selectable_label(false, "a new copy");
                        ed.widget("mirror onto a new copy", &r);
                        if r.clicked() {
                            mirrored_copy(ed, &name);
                        }
                        for other in names {
                            let r = ui.selectable_label(false, &other);
                            ed.widget(&format!("mirror onto {other}"), &r);
                            if r.clicked() {
                                ed.act(Action::Mirror {
                                    a: name.clone(),
                                    b: other,
                                });
                            }
                        }
                    });
                ed.widget("Mirror onto", &combo.response);
                ui.weak("(it takes this shape, mirrored)");
            }
        });
    });
}

/// What the selected shape may sensibly mirror onto: shapes of its kind
/// (a shape following the feature on the other side, one moving with the
/// other side's motor) on the other side of the face, not linked yet.
fn mirror_targets(ed: &Shared, t: Option<Target>) -> Vec<String> {
    let doc = &ed.session.doc;
    let d = &doc.design;
    let Some(t) = t else { return Vec::new() };
    let side = |t: Target| {
        crate::editor::target::outline(doc, t).map_or(0.0, |vs| crate::editor::apply::middle(vs).x)
    };
    let here = side(t);
    let opposite = |o: Target| here.abs() < 1.0 || side(o) * here < 0.0;
    let candidates: Vec<Target> = match t {
        Target::Free(_) => (0..d.free.len()).map(Target::Free).collect(),
        Target::Hole(i) => {
            let Some(h) = d.holes.get(i) else {
                return Vec::new();
            };
            (0..d.holes.len())
                .filter(|&j| d.holes[j].feature.map(|f| f.mirror()) == h.feature)
                .map(Target::Hole)
                .collect()
        }
        Target::Feature(i) => {
            let Some(p) = d.feature_attached.get(i) else {
                return Vec::new();
            };
            (0..d.feature_attached.len())
                .filter(|&j| d.feature_attached[j].feature == p.feature.mirror())
                .map(Target::Feature)
                .collect()
        }
        Target::Point(i, _) => {
            let Some(p) = d.point_attached.get(i) else {
                return Vec::new();
            };
            let m = p.motor;
            (0..d.point_attached.len())
                .filter(|&j| d.point_attached[j].motor == m.mirror().unwrap_or(m))
                .map(|j| Target::Point(j, State::Both))
                .collect()
        }
        Target::Face | Target::Pupil(_) => Vec::new(),
    };
    candidates
        .into_iter()
        .filter(|o| !same_polygon(*o, t) && opposite(*o))
        .map(|o| crate::editor::apply::name_of(doc, o).to_string())
        .filter(|n| !n.is_empty() && doc.mirror_of(n).is_none())
        .collect()
}

fn same_polygon(a: Target, b: Target) -> bool {
    match (a, b) {
        (Target::Point(i, _), Target::Point(j, _)) => i == j,
        _ => a == b,
    }
}

/// A copy of shape `name` on the other side, linked to it as its mirror
/// image: one step. The copy follows the other side's feature or motor,
/// and is named for its side (`lash right` → `lash left`).
pub(super) fn mirrored_copy(ed: &mut Shared, name: &str) {
    let doc = &ed.session.doc;
    let copy = crate::editor::target::mirrored_name(doc, name);
    let d = &doc.design;
    let role = match crate::editor::apply::find(doc, name) {
        Ok(Target::Hole(i)) => d.holes[i]
            .feature
            .filter(|f| f.mirror() != *f)
            .map(|f| Role::Hole(Some(f.mirror()))),
        Ok(Target::Feature(i)) => {
            let f = d.feature_attached[i].feature;
            (f.mirror() != f).then(|| Role::Follows(f.mirror()))
        }
        Ok(Target::Point(i, _)) => d.point_attached[i].motor.mirror().map(Role::Motor),
        _ => None,
    };
    let mut actions = vec![Action::DuplicatePolygon {
        polygon: name.to_string(),
        name: copy.clone(),
    }];
    actions.extend(role.map(|role| Action::SetRole {
        polygon: copy.clone(),
        role,
    }));
    actions.push(Action::Mirror {
        a: name.to_string(),
        b: copy.clone(),
    });
    let label = format!("mirror {name} onto a copy");
    if ed.session.run_as_one(&label, &actions).is_ok() {
        ed.session
            .select(crate::editor::apply::find(&ed.session.doc, &copy).ok());
    }
}

/// Every polygon in drawing order, as kind and name; a click selects. The
/// list scrolls in a space of its own, so the rows under it hold still.
pub(super) fn list(ed: &mut Shared, ui: &mut Ui) {
    ui.label("Drawing order (first drawn at the top)");
    let rows = crate::editor::target::drawing_order(&ed.session.doc);
    let list_id = egui::Id::new("drawing order shown");
    let shown: Option<String> = ui.data(|d| d.get_temp(list_id)).flatten();
    let mut now: Option<String> = None;
    egui::ScrollArea::vertical()
        .id_salt("drawing order")
        .min_scrolled_height(150.0)
        .max_height(150.0)
        .show(ui, |ui| {
            ui.set_min_height(150.0);
            ui.set_width(PANEL_WIDTH - 24.0);
            for (t, label) in rows {
                let same = match (ed.session.selected(), t) {
                    (Some(Target::Point(a, _)), Target::Point(b, _)) => a == b,
                    (s, t) => s == Some(t),
                };
                let r = ui.selectable_label(same, &label);
                // The selected row is brought into view when it becomes
                // the selection, however it was chosen.
                if same {
                    if shown.as_deref() != Some(label.as_str()) {
                        r.scroll_to_me_animation(None, egui::style::ScrollAnimation::none());
                    }
                    now = Some(label.clone());
                }
                ed.widget(&format!("row {label}"), &r);
                if r.clicked() {
                    ed.session.select(Some(t));
                }
            }
        });
    ui.data_mut(|d| d.insert_temp(list_id, now));
}
