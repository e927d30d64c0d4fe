//! The control panel (the paper's Figure 8): modes, items, colours,
//! pupils, preview motion, files, and the help line. It reads the session
//! and runs actions; nothing here changes the document directly.

use egui::{Color32, Key, KeyboardShortcut, Modifiers, Ui};
use glam::Vec2;

use super::{Editor, Mode};
use crate::editor::action::{Action, PupilKind};
use crate::editor::apply::{State, Target};
use crate::face::{Color, Feature, Motor, PupilShape};

const PANEL_WIDTH: f32 = 300.0;

fn to_egui(c: Color) -> Color32 {
    Color32::from_rgba_unmultiplied(c.r, c.g, c.b, c.a)
}

fn from_egui(c: Color32) -> Color {
    let [r, g, b, a] = c.to_srgba_unmultiplied();
    Color { r, g, b, a }
}

/// A new polygon of eight points, as the paper's Editor makes one.
fn octagon(centre: Vec2, radius: f32) -> Vec<Vec2> {
    (0..8)
        .map(|k| {
            let a = std::f32::consts::TAU * k as f32 / 8.0;
            centre + Vec2::new(a.cos(), a.sin()) * radius
        })
        .collect()
}

/// A name not yet used: `base`, `base 2`, ...
fn fresh_name(ed: &Editor, base: &str) -> String {
    let taken = |n: &str| crate::editor::apply::find(&ed.session.doc, n).is_ok();
    if !taken(base) {
        return base.to_string();
    }
    (2..)
        .map(|k| format!("{base} {k}"))
        .find(|n| !taken(n))
        .unwrap_or_default()
}

pub fn show(ed: &mut Editor, ui: &mut Ui) {
    shortcuts(ed, ui);
    egui::Panel::left("controls")
        .resizable(false)
        .exact_size(PANEL_WIDTH)
        .show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| {
                header(ed, ui);
                ui.separator();
                modes(ed, ui);
                ui.separator();
                match ed.mode {
                    Mode::Preview => super::preview::panel(ed, ui),
                    _ => {
                        items(ed, ui);
                        ui.separator();
                        colour(ed, ui);
                        ui.separator();
                        pupils(ed, ui);
                        ui.separator();
                        super::sketch::panel(ed, ui);
                        if ed.mode == Mode::Ranges {
                            ui.separator();
                            degree_ranges(ed, ui);
                        }
                    }
                }
            });
        });
    egui::Panel::bottom("help").show(ui, |ui| {
        ui.label(ed.mode.help());
        if !ed.session.message.is_empty() {
            ui.colored_label(Color32::from_rgb(255, 210, 120), &ed.session.message);
        }
    });
    quit_dialog(ed, ui);
    load_errors(ed, ui);
    import_dialog(ed, ui);
}

/// The file asked for could not be opened: every error, with its place.
fn load_errors(ed: &mut Editor, ui: &mut Ui) {
    let Some(errors) = ed.load_errors.clone() else {
        return;
    };
    egui::Window::new("The file could not be opened")
        .collapsible(false)
        .show(ui.ctx(), |ui| {
            egui::ScrollArea::vertical()
                .max_height(300.0)
                .show(ui, |ui| {
                    ui.monospace(&errors);
                });
            ui.label(format!(
                "Showing the default face. The file is left as it is; Ctrl+S saves to {}.",
                ed.path.display()
            ));
            if ui.button("OK").clicked() {
                ed.load_errors = None;
            }
        });
}

fn shortcuts(ed: &mut Editor, ui: &mut Ui) {
    let pressed = |ui: &mut Ui, m: Modifiers, k: Key| {
        ui.input_mut(|i| i.consume_shortcut(&KeyboardShortcut::new(m, k)))
    };
    let shift = Modifiers::COMMAND | Modifiers::SHIFT;
    if pressed(ui, shift, Key::Z) || pressed(ui, Modifiers::COMMAND, Key::Y) {
        ed.act(Action::Redo);
    } else if pressed(ui, Modifiers::COMMAND, Key::Z) {
        ed.act(Action::Undo);
    }
    if pressed(ui, Modifiers::COMMAND, Key::S) {
        ed.save();
    }
    if pressed(ui, Modifiers::COMMAND, Key::E) {
        ed.export();
    }
    if pressed(ui, Modifiers::COMMAND, Key::I) && ed.import_dialog.is_none() {
        ed.import_dialog = Some(Default::default());
    }
}

fn header(ed: &mut Editor, ui: &mut Ui) {
    ui.heading(format!(
        "{}{}",
        ed.session.doc.design.name,
        if ed.session.dirty() { " *" } else { "" }
    ));
    ui.label(ed.path.display().to_string());
    ui.horizontal(|ui| {
        if ui
            .add_enabled(ed.session.history.can_undo(), egui::Button::new("Undo"))
            .clicked()
        {
            ed.act(Action::Undo);
        }
        if ui
            .add_enabled(ed.session.history.can_redo(), egui::Button::new("Redo"))
            .clicked()
        {
            ed.act(Action::Redo);
        }
        ui.menu_button("File", |ui| {
            if ui.button("Save (Ctrl+S)").clicked() {
                ed.save();
                ui.close();
            }
            if ui.button("Export .tfo (Ctrl+E)").clicked() {
                ed.export();
                ui.close();
            }
            if ui.button("Import SVG... (Ctrl+I)").clicked() {
                ed.import_dialog = Some(Default::default());
                ui.close();
            }
        });
        if ui.button("Save").clicked() {
            ed.save();
        }
        if ui.button("Export .tfo").clicked() {
            ed.export();
        }
    });
    imported(ed, ui);
}

/// What the last SVG import recognized, for correction: each name selects
/// its polygon; what was not found and what was approximated in colour.
fn imported(ed: &mut Editor, ui: &mut Ui) {
    let Some(import) = ed.session.doc.import.clone() else {
        return;
    };
    let r = &import.report.recognized;
    egui::CollapsingHeader::new(format!("Imported from {}", import.path))
        .default_open(true)
        .show(ui, |ui| {
            for (label, pick) in crate::import::REPORT_ROWS {
                let names = r.named(pick);
                ui.horizontal_wrapped(|ui| {
                    ui.label(format!("{label}:"));
                    if names.is_empty() {
                        ui.weak("none");
                    }
                    for name in names {
                        let target = crate::editor::apply::find(&ed.session.doc, name).ok();
                        let selected = target.is_some() && target == ed.session.selected;
                        if ui.selectable_label(selected, name).clicked() && target.is_some() {
                            ed.session.selected = target;
                        }
                    }
                });
            }
            let warn = Color32::from_rgb(255, 210, 120);
            for line in &r.missing {
                ui.colored_label(warn, format!("not found: {line}"));
            }
            for line in r.notes.iter().chain(&import.report.notes) {
                ui.colored_label(warn, format!("note: {line}"));
            }
        });
}

/// The Import SVG dialog (File menu, Ctrl+I): a path, whether to rig, and
/// the import as one undoable action.
fn import_dialog(ed: &mut Editor, ui: &mut Ui) {
    let Some(mut d) = ed.import_dialog.clone() else {
        return;
    };
    let mut close = false;
    egui::Window::new("Import SVG")
        .collapsible(false)
        .show(ui.ctx(), |ui| {
            ui.label(
                "A drawing to make into this face (it replaces the face; Undo brings it back).",
            );
            let field = ui.add(
                egui::TextEdit::singleline(&mut d.path)
                    .desired_width(260.0)
                    .hint_text("drawing.svg"),
            );
            if !field.has_focus() && d.path.is_empty() {
                field.request_focus();
            }
            ui.checkbox(
                &mut d.rig,
                "Rig it (find the face, eyes, pupils, mouth, brows)",
            );
            let enter = field.lost_focus() && ui.input(|i| i.key_pressed(Key::Enter));
            ui.horizontal(|ui| {
                if (ui.button("Import").clicked() || enter) && !d.path.trim().is_empty() {
                    let rigging = if d.rig {
                        crate::import::Rigging::Auto
                    } else {
                        crate::import::Rigging::None
                    };
                    let action = Action::ImportSvg {
                        path: d.path.trim().to_string(),
                        rigging,
                    };
                    // On failure the dialog stays open with the reason below.
                    match ed.session.run(&action) {
                        // Ctrl+S now saves the drawing's .face beside it,
                        // not over the face that was open.
                        Ok(()) => {
                            ed.session.selected = None;
                            ed.path = std::path::Path::new(d.path.trim()).with_extension("face");
                            close = true;
                        }
                        Err(e) => d.error = Some(e),
                    }
                }
                if ui.button("Cancel").clicked() {
                    close = true;
                }
            });
            if let Some(e) = &d.error {
                ui.colored_label(Color32::from_rgb(255, 210, 120), e);
            }
        });
    ed.import_dialog = (!close).then_some(d);
}

fn modes(ed: &mut Editor, ui: &mut Ui) {
    ui.horizontal_wrapped(|ui| {
        for m in Mode::ALL {
            if ui.selectable_label(ed.mode == m, m.name()).clicked() {
                ed.mode = m;
                ed.motion = None;
            }
        }
    });
    if ed.mode == Mode::ControlPoints {
        ui.checkbox(&mut ed.fast, "Fast (5x)");
    }
}

fn items(ed: &mut Editor, ui: &mut Ui) {
    ui.label("Items");
    new_items(ed, ui);
    let selected = ed.session.selected;
    ui.horizontal(|ui| {
        if let Some(Target::Free(i)) = selected {
            let polygon = format!("free:{i}");
            if ui.button("Duplicate").clicked() {
                let base = ed.session.doc.design.free[i].name.clone();
                let name = fresh_name(ed, &format!("{base} copy"));
                ed.act(Action::DuplicatePolygon {
                    polygon: polygon.clone(),
                    name,
                });
            }
            let n = ed.session.doc.design.free.len();
            if ui.add_enabled(i + 1 < n, egui::Button::new("Up")).clicked() {
                ed.act(Action::SwapOrder {
                    a: polygon.clone(),
                    b: format!("free:{}", i + 1),
                });
                ed.session.selected = Some(Target::Free(i + 1));
            }
            if ui.add_enabled(i > 0, egui::Button::new("Down")).clicked() {
                ed.act(Action::SwapOrder {
                    a: polygon.clone(),
                    b: format!("free:{}", i - 1),
                });
                ed.session.selected = Some(Target::Free(i - 1));
            }
        }
        if let Some(t) = selected
            && !matches!(t, Target::Face | Target::Pupil(_))
            && ui.button("Delete").clicked()
        {
            let polygon = super::viewport::polygon_ref(t);
            ed.act(Action::DeletePolygon { polygon });
            ed.session.selected = None;
        }
    });
    if let Some(t) = selected
        && !matches!(t, Target::Face | Target::Pupil(_))
    {
        mirror(ed, ui, t);
    }
    if let Some(Target::Point(..)) = selected {
        ui.horizontal(|ui| {
            ui.label("Editing state:");
            ui.radio_value(&mut ed.point_max, false, "min");
            ui.radio_value(&mut ed.point_max, true, "max");
        });
        if let Some(Target::Point(i, _)) = ed.session.selected {
            let state = if ed.point_max { State::Max } else { State::Min };
            ed.session.selected = Some(Target::Point(i, state));
        }
    }
    list(ed, ui);
}

/// The buttons that make new polygons (eight points, as in the paper).
fn new_items(ed: &mut Editor, ui: &mut Ui) {
    ui.horizontal_wrapped(|ui| {
        let centre = Vec2::new(0.0, 0.0);
        let color = ed.paint;
        if ui.button("New free polygon").clicked() {
            let name = fresh_name(ed, "polygon");
            ed.act(Action::NewFreePolygon {
                name,
                color,
                vertices: octagon(centre, 20.0),
            });
            ed.session.selected = Some(Target::Free(ed.session.doc.design.free.len() - 1));
        }
        if ui.button("New hole").clicked() {
            let name = fresh_name(ed, "hole");
            let vertices = octagon(
                ed.session.doc.design.point(crate::face::ControlPoint::Mb) + Vec2::new(0.0, 10.0),
                8.0,
            );
            ed.act(Action::NewHole {
                name,
                feature: Feature::Mouth,
                color: Color::rgb(0x30, 0x10, 0x10),
                vertices,
            });
        }
        if ui.button("New feature polygon").clicked() {
            let name = fresh_name(ed, "feature polygon");
            let at =
                ed.session.doc.design.point(crate::face::ControlPoint::Brc) + Vec2::new(0.0, 10.0);
            ed.act(Action::NewFeaturePolygon {
                name,
                feature: Feature::BrowRight,
                color,
                vertices: octagon(at, 8.0),
            });
        }
        if ui.button("New point polygon").clicked() {
            let name = fresh_name(ed, "point polygon");
            let at =
                ed.session.doc.design.point(crate::face::ControlPoint::Mb) - Vec2::new(0.0, 15.0);
            ed.act(Action::NewPointPolygon {
                name,
                motor: Motor::Mb,
                color,
                vertices: octagon(at, 8.0),
            });
        }
    });
}

/// Links the selected polygon to another as its mirror image, or unlinks it.
fn mirror(ed: &mut Editor, ui: &mut Ui, t: Target) {
    let name = crate::editor::apply::name_of(&ed.session.doc, t).to_string();
    ui.horizontal(
        |ui| match ed.session.doc.mirror_of(&name).map(String::from) {
            Some(other) => {
                ui.label(format!("Mirrored with {other:?}"));
                if ui.button("Unmirror").clicked() {
                    ed.act(Action::Unmirror {
                        polygon: name.clone(),
                    });
                }
            }
            None => {
                let d = &ed.session.doc.design;
                let names: Vec<String> = d
                    .free
                    .iter()
                    .map(|p| p.name.clone())
                    .chain(d.holes.iter().map(|h| h.polygon.name.clone()))
                    .chain(d.feature_attached.iter().map(|p| p.polygon.name.clone()))
                    .chain(d.point_attached.iter().map(|p| p.name.clone()))
                    .filter(|n| !n.is_empty() && *n != name)
                    .collect();
                egui::ComboBox::from_id_salt("mirror with")
                    .selected_text("Mirror with...")
                    .show_ui(ui, |ui| {
                        for other in names {
                            if ui.selectable_label(false, &other).clicked() {
                                ed.act(Action::Mirror {
                                    a: name.clone(),
                                    b: other,
                                });
                            }
                        }
                    });
            }
        },
    );
}

/// Every polygon in drawing order; free polygons' order is theirs to swap.
fn list(ed: &mut Editor, ui: &mut Ui) {
    let d = &ed.session.doc.design;
    let mut rows: Vec<(Target, String)> = Vec::new();
    rows.extend(
        d.holes
            .iter()
            .enumerate()
            .map(|(i, h)| (Target::Hole(i), format!("hole: {}", h.polygon.name))),
    );
    rows.extend(
        d.pupils
            .iter()
            .enumerate()
            .map(|(i, p)| (Target::Pupil(i), format!("pupil: {}", p.name))),
    );
    rows.push((Target::Face, format!("face: {}", d.face.name)));
    rows.extend(
        d.free
            .iter()
            .enumerate()
            .map(|(i, p)| (Target::Free(i), format!("free {i}: {}", p.name))),
    );
    rows.extend(d.point_attached.iter().enumerate().map(|(i, p)| {
        (
            Target::Point(i, State::Min),
            format!("point-attached: {}", p.name),
        )
    }));
    rows.extend(d.feature_attached.iter().enumerate().map(|(i, p)| {
        (
            Target::Feature(i),
            format!("feature-attached: {}", p.polygon.name),
        )
    }));
    egui::CollapsingHeader::new("Drawing order")
        .default_open(true)
        .show(ui, |ui| {
            for (t, label) in rows {
                let same = match (ed.session.selected, t) {
                    (Some(Target::Point(a, _)), Target::Point(b, _)) => a == b,
                    (s, t) => s == Some(t),
                };
                if ui.selectable_label(same, label).clicked() {
                    ed.session.selected = Some(t);
                }
            }
        });
}

fn colour(ed: &mut Editor, ui: &mut Ui) {
    ui.horizontal(|ui| {
        ui.label("Colour");
        let mut c = to_egui(ed.paint);
        if egui::color_picker::color_edit_button_srgba(
            ui,
            &mut c,
            egui::color_picker::Alpha::OnlyBlend,
        )
        .changed()
        {
            ed.paint = from_egui(c);
        }
        if let Some(last) = ed.session.doc.last_color
            && ui.button("Use last colour").clicked()
        {
            ed.paint = last;
        }
        if let Some(t) = ed.session.selected
            && ui.button("Apply").clicked()
        {
            let polygon = super::viewport::polygon_ref(t);
            ed.act(Action::SetColor {
                polygon,
                color: ed.paint,
            });
        }
    });
}

fn pupils(ed: &mut Editor, ui: &mut Ui) {
    let circle = matches!(
        ed.session.doc.design.pupils[0].shape,
        PupilShape::Circle { .. }
    );
    ui.horizontal(|ui| {
        ui.label("Pupils");
        if ui.selectable_label(circle, "circle").clicked() && !circle {
            ed.act(Action::Pupils(PupilKind::Circle, None));
        }
        if ui.selectable_label(!circle, "polygon").clicked() && circle {
            ed.act(Action::Pupils(PupilKind::Polygon, None));
        }
        if ui.button("Bigger").clicked() {
            ed.act(Action::PupilSize(1.1, None));
        }
        if ui.button("Smaller").clicked() {
            ed.act(Action::PupilSize(1.0 / 1.1, None));
        }
    });
    let mut mirrored = ed.session.doc.mirror_pupils;
    if ui.checkbox(&mut mirrored, "Mirror pupils").changed() {
        ed.act(Action::MirrorPupils(mirrored));
    }
}

/// Degree motors (pupils, head) have no line to drag: their ranges here.
fn degree_ranges(ed: &mut Editor, ui: &mut Ui) {
    ui.label("Degree ranges");
    for m in Motor::ALL
        .into_iter()
        .filter(|m| m.unit() == crate::face::Unit::Degrees)
    {
        let l = ed.session.doc.design.limits(m);
        let (mut lo, mut hi) = (l.min, l.max);
        ui.horizontal(|ui| {
            ui.label(format!("{m:<4}"));
            let a = ui.add(egui::DragValue::new(&mut lo).range(-80.0..=0.0).suffix("°"));
            let b = ui.add(egui::DragValue::new(&mut hi).range(0.0..=80.0).suffix("°"));
            if a.changed() || b.changed() {
                ed.act(Action::SetRange {
                    motor: m,
                    min: lo,
                    max: hi,
                });
            }
        });
    }
}

fn quit_dialog(ed: &mut Editor, ui: &mut Ui) {
    if !ed.quit_asked {
        return;
    }
    egui::Window::new("Unsaved changes")
        .collapsible(false)
        .resizable(false)
        .show(ui.ctx(), |ui| {
            ui.label("The face has changes that are not saved.");
            ui.horizontal(|ui| {
                if ui.button("Save and quit").clicked() {
                    ed.save();
                    ed.quit = !ed.session.dirty();
                    ed.quit_asked = false;
                }
                if ui.button("Quit without saving").clicked() {
                    ed.quit = true;
                    ed.quit_asked = false;
                }
                if ui.button("Cancel").clicked() {
                    ed.quit_asked = false;
                }
            });
        });
}
