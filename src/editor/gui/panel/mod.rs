//! The control panel (the paper's Figure 8): modes, items, colours,
//! pupils, preview motion, files, and the help line. It reads the session
//! and runs actions; nothing here changes the document directly.

mod dialogs;
mod items;

use egui::{Color32, Key, KeyboardShortcut, Modifiers, Ui};
use glam::Vec2;

use dialogs::{
    import_dialog, load_errors, overwrite_dialog, pending_dialog, quit_dialog, restore_dialog,
};
use items::{list, new_shapes, selection};

use super::preview::Preview;
use super::{ImportDialog, Mode, Shared, sketch};
use crate::editor::action::{Action, PupilKind};
use crate::face::{Color, Motor, PupilShape};

const PANEL_WIDTH: f32 = 300.0;

/// What a File menu item does.
type FileCommand = fn(&mut Shared);

fn to_egui(c: Color) -> Color32 {
    Color32::from_rgba_unmultiplied(c.r, c.g, c.b, c.a)
}

fn from_egui(c: Color32) -> Color {
    let [r, g, b, a] = c.to_srgba_unmultiplied();
    Color { r, g, b, a }
}

/// A new polygon of eight points around `centre`, as the paper's Editor
/// makes one.
fn octagon(centre: Vec2, radius: f32) -> Vec<Vec2> {
    (0..8)
        .map(|k| {
            let a = std::f32::consts::TAU * k as f32 / 8.0;
            centre + Vec2::new(a.cos(), a.sin()) * radius
        })
        .collect()
}

/// The panel's own state: its dialogs.
#[derive(Debug, Default)]
pub struct Panel {
    /// The Import SVG dialog while it is open.
    pub import_dialog: Option<ImportDialog>,
    /// The window was asked to close with unsaved changes.
    pub quit_asked: bool,
}

impl Panel {
    /// The panel and the help line, with `preview`'s controls in Preview
    /// mode.
    pub fn show(&mut self, ed: &mut Shared, preview: &mut Preview, ui: &mut Ui) {
        shortcuts(self, ed, ui);
        egui::Panel::left("controls")
            .resizable(false)
            .exact_size(PANEL_WIDTH)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    // Nothing may widen the panel past its edge (a long
                    // path, an import's report): it wraps instead.
                    ui.set_max_width(PANEL_WIDTH - 18.0);
                    header(self, ed, ui);
                    ui.separator();
                    modes(ed, ui);
                    imported(ed, ui);
                    ui.separator();
                    match ed.mode {
                        Mode::Preview => preview.panel(ed, ui),
                        _ => sections(ed, ui),
                    }
                });
            });
        egui::Panel::bottom("help").show(ui, |ui| {
            // Two rows always, so the viewport does not move with a message.
            ui.set_min_height(36.0);
            ui.label(ed.mode.help());
            let message = if ed.session.message.is_empty() {
                " "
            } else {
                ed.session.message.as_str()
            };
            ui.colored_label(Color32::from_rgb(255, 210, 120), message);
        });
        quit_dialog(&mut self.quit_asked, ed, ui);
        load_errors(ed, ui);
        import_dialog(&mut self.import_dialog, ed, ui);
        pending_dialog(ed, ui);
        overwrite_dialog(ed, ui);
        restore_dialog(ed, ui);
        ed.file_dialog(ui.ctx());
    }
}

/// The sections of every mode but Preview.
fn sections(ed: &mut Shared, ui: &mut Ui) {
    let mut on = ed.session.doc.symmetric;
    let r = ui
        .checkbox(&mut on, "Symmetric: edit both sides at once")
        .on_hover_text("a control point or a range on one side moves or changes its mirror on the other; shapes follow their mirror links");
    ed.widget("symmetric", &r);
    if r.changed() {
        ed.act(Action::Symmetric(on));
    }
    // What Ranges mode edits in the panel comes first, in the window.
    if ed.mode == Mode::Ranges {
        degree_ranges(ed, ui);
        ui.separator();
    }
    selection(ed, ui);
    ui.separator();
    new_shapes(ed, ui);
    ui.separator();
    list(ed, ui);
    ui.separator();
    colour(ed, ui);
    pupils(ed, ui);
    curves(ed, ui);
    parts(ed, ui);
    sway(ed, ui);
    ui.separator();
    sketch::panel(ed, ui);
}

fn shortcuts(panel: &mut Panel, ed: &mut Shared, ui: &mut Ui) {
    let pressed = |ui: &mut Ui, m: Modifiers, k: Key| {
        ui.input_mut(|i| i.consume_shortcut(&KeyboardShortcut::new(m, k)))
    };
    let shift = Modifiers::COMMAND | Modifiers::SHIFT;
    if pressed(ui, shift, Key::Z) || pressed(ui, Modifiers::COMMAND, Key::Y) {
        ed.act(Action::Redo);
    } else if pressed(ui, Modifiers::COMMAND, Key::Z) {
        ed.act(Action::Undo);
    }
    if pressed(ui, shift, Key::S) {
        ed.save_as();
    } else if pressed(ui, Modifiers::COMMAND, Key::S) {
        ed.save();
    }
    if pressed(ui, shift, Key::E) {
        ed.export_as();
    } else if pressed(ui, Modifiers::COMMAND, Key::E) {
        ed.export();
    }
    if pressed(ui, Modifiers::COMMAND, Key::N) {
        ed.new_file();
    }
    if pressed(ui, Modifiers::COMMAND, Key::O) {
        ed.open_file();
    }
    if pressed(ui, Modifiers::COMMAND, Key::I) && panel.import_dialog.is_none() {
        panel.import_dialog = Some(Default::default());
    }
}

/// A text field that runs `act` with its text when Enter is pressed or it
/// loses the focus changed; `key` keeps what is typed between frames, reset
/// when `now` (what the field shows) changes.
fn name_field(
    ui: &mut Ui,
    key: &str,
    now: &str,
    enabled: bool,
    width: f32,
) -> (egui::Response, Option<String>) {
    let id = egui::Id::new(key);
    let (mut shown, mut text): (String, String) = ui
        .data_mut(|d| d.get_temp(id))
        .unwrap_or_else(|| (now.to_string(), now.to_string()));
    if shown != now {
        (shown, text) = (now.to_string(), now.to_string());
    }
    let r = ui.add_enabled(
        enabled,
        // Tab stays in the field (it never reaches the viewport).
        egui::TextEdit::singleline(&mut text)
            .desired_width(width)
            .lock_focus(true),
    );
    let done = r.lost_focus() && text.trim() != now && !text.trim().is_empty();
    let out = done.then(|| text.trim().to_string());
    if r.lost_focus() && out.is_none() {
        text = now.to_string();
    }
    ui.data_mut(|d| d.insert_temp(id, (shown, text)));
    (r, out)
}

fn header(panel: &mut Panel, ed: &mut Shared, ui: &mut Ui) {
    ui.horizontal(|ui| {
        ui.label("Face");
        let name = ed.session.doc.design.name.clone();
        let (r, renamed) = name_field(ui, "face name", &name, true, 170.0);
        ed.widget("face name", &r);
        if let Some(name) = renamed {
            ed.act(Action::Rename { name });
        }
        if ed.session.dirty() {
            ui.label("*").on_hover_text("unsaved changes");
        }
    });
    ui.add(
        egui::Label::new(
            egui::RichText::new(ed.path.display().to_string())
                .small()
                .weak(),
        )
        .truncate(),
    );
    ui.horizontal(|ui| {
        let file = ui.menu_button("File", |ui| {
            let items: [(&str, FileCommand); 6] = [
                ("New (Ctrl+N)", Shared::new_file),
                ("Open... (Ctrl+O)", Shared::open_file),
                ("Save (Ctrl+S)", Shared::save),
                ("Save As... (Ctrl+Shift+S)", Shared::save_as),
                ("Export .tfo (Ctrl+E)", Shared::export),
                ("Export As... (Ctrl+Shift+E)", Shared::export_as),
            ];
            for (label, what) in items {
                let r = ui.button(label);
                ed.widget(label, &r);
                if r.clicked() {
                    what(ed);
                    ui.close();
                }
            }
            let label = "Import SVG... (Ctrl+I)";
            let r = ui.button(label);
            ed.widget(label, &r);
            if r.clicked() {
                panel.import_dialog = Some(Default::default());
                ui.close();
            }
        });
        ed.widget("File", &file.response);
        let undo = ui.add_enabled(ed.session.history.can_undo(), egui::Button::new("Undo"));
        ed.widget("Undo", &undo);
        if undo.clicked() {
            ed.act(Action::Undo);
        }
        let redo = ui.add_enabled(ed.session.history.can_redo(), egui::Button::new("Redo"));
        ed.widget("Redo", &redo);
        if redo.clicked() {
            ed.act(Action::Redo);
        }
        let save = ui.button("Save");
        ed.widget("Save", &save);
        if save.clicked() {
            ed.save();
        }
        let export = ui.button("Export .tfo");
        ed.widget("Export .tfo", &export);
        if export.clicked() {
            ed.export();
        }
    });
}

/// What the last SVG import recognized, for correction: each name selects
/// its polygon; what was not found and what was approximated in colour.
fn imported(ed: &mut Shared, ui: &mut Ui) {
    let Some(import) = ed.session.doc.import.clone() else {
        return;
    };
    let r = &import.report.recognized;
    let file = std::path::Path::new(&import.path)
        .file_name()
        .map_or(import.path.clone(), |f| f.to_string_lossy().into_owned());
    // In a space of its own, so the sections under it stay in the window.
    egui::CollapsingHeader::new(format!("Imported from {file}"))
        .default_open(true)
        .show(ui, |ui| {
            egui::ScrollArea::vertical()
                .id_salt("import report")
                .max_height(170.0)
                .show(ui, |ui| report(ed, ui, &import, r));
        });
}

/// The rows of an import's report.
fn report(
    ed: &mut Shared,
    ui: &mut Ui,
    import: &crate::editor::doc::Imported,
    r: &crate::import::Recognized,
) {
    for (label, pick) in crate::import::REPORT_ROWS {
        let names = r.named(pick);
        ui.horizontal_wrapped(|ui| {
            ui.label(format!("{label}:"));
            if names.is_empty() {
                ui.weak("none");
            }
            for name in names {
                let target = crate::editor::apply::find(&ed.session.doc, name).ok();
                let selected = target.is_some() && target == ed.session.selected();
                if ui.selectable_label(selected, name).clicked() && target.is_some() {
                    ed.session.select(target);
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
}

fn modes(ed: &mut Shared, ui: &mut Ui) {
    ui.horizontal_wrapped(|ui| {
        for m in Mode::ALL {
            let r = ui.selectable_label(ed.mode == m, m.name());
            ed.widget(&format!("mode {}", m.name()), &r);
            if r.clicked() && ed.mode != m {
                ed.end_gesture();
                ed.mode = m;
            }
        }
    });
    // One row for every mode's options, so nothing below moves.
    ui.horizontal(|ui| {
        ui.set_min_height(20.0);
        match ed.mode {
            Mode::ControlPoints => {
                ui.checkbox(&mut ed.fast, "Fast (5x)");
                let r = ui.checkbox(&mut ed.alone, "Point alone (Alt)");
                r.on_hover_text("move the rig point only, not the drawing it governs");
            }
            Mode::Pen => {
                ui.label(format!(
                    "{} points placed; drawing: {}",
                    ed.pen.points.len(),
                    ed.pen.kind.name()
                ));
            }
            Mode::Shape => {
                let n = ed.session.selected_points().len();
                ui.label(match n {
                    0 => "no points selected".to_string(),
                    1 => "1 point selected".to_string(),
                    n => format!("{n} points selected"),
                });
            }
            _ => {}
        }
    });
}

/// The paint colour: a picker, its hex code to type, the last colour used,
/// and Apply (on the selected polygon). Every control is always there.
fn colour(ed: &mut Shared, ui: &mut Ui) {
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
        let hex = ed.paint.to_hex().trim_start_matches('#').to_string();
        let (r, typed) = name_field(ui, "paint hex", &hex, true, 64.0);
        ed.widget("colour hex", &r);
        if let Some(typed) = typed {
            match Color::parse(&typed) {
                Some(c) => ed.paint = c,
                None => {
                    ed.session.message =
                        format!("{typed:?} is not a colour: RRGGBB or RRGGBBAA in hex")
                }
            }
        }
        let last = ed.session.doc.last_color;
        let r = ui.add_enabled(last.is_some(), egui::Button::new("Last"));
        if let (true, Some(last)) = (r.clicked(), last) {
            ed.paint = last;
        }
        let selected = ed.session.selected();
        let r = ui.add_enabled(selected.is_some(), egui::Button::new("Apply"));
        ed.widget("Apply colour", &r);
        if let (true, Some(t)) = (r.clicked(), selected) {
            let polygon = t.polygon_reference();
            ed.act(Action::SetColor {
                polygon,
                color: ed.paint,
            });
        }
    });
    // The selected shape's own colour, to take; an eyedropper for any
    // colour on the canvas.
    ui.horizontal(|ui| {
        let selected = ed.session.selected();
        let own = selected.map(|t| *crate::editor::target::color_of(&ed.session.doc, t));
        ui.label("Selected:");
        let (rect, _) = ui.allocate_exact_size(egui::vec2(28.0, 16.0), egui::Sense::hover());
        match own {
            Some(c) => {
                ui.painter().rect_filled(rect, 2.0, to_egui(c));
                ui.painter().rect_stroke(
                    rect,
                    2.0,
                    egui::Stroke::new(1.0, Color32::GRAY),
                    egui::StrokeKind::Inside,
                );
            }
            None => drop(ui.painter().rect_stroke(
                rect,
                2.0,
                egui::Stroke::new(1.0, Color32::DARK_GRAY),
                egui::StrokeKind::Inside,
            )),
        }
        ed.widget(
            "selected swatch",
            &ui.interact(rect, egui::Id::new("selected swatch"), egui::Sense::hover()),
        );
        ui.label(own.map_or("none".to_string(), |c| c.to_hex()));
        let r = ui.add_enabled(own.is_some(), egui::Button::new("Take"));
        ed.widget("Take colour", &r);
        if let (true, Some(c)) = (r.clicked(), own) {
            ed.paint = c;
        }
        let r = ui
            .selectable_label(ed.eyedropper, "Eyedropper")
            .on_hover_text("click the canvas to take the colour there");
        ed.widget("Eyedropper", &r);
        if r.clicked() {
            ed.eyedropper = !ed.eyedropper;
        }
    });
}

fn pupils(ed: &mut Shared, ui: &mut Ui) {
    let circle = matches!(
        ed.session.doc.design.pupils[0].shape,
        PupilShape::Circle { .. }
    );
    ui.horizontal(|ui| {
        ui.label("Pupils");
        let r = ui.selectable_label(circle, "circle");
        ed.widget("pupils circle", &r);
        if r.clicked() && !circle {
            ed.act(Action::Pupils(PupilKind::Circle, None));
        }
        let r = ui.selectable_label(!circle, "polygon");
        ed.widget("pupils polygon", &r);
        if r.clicked() && circle {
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

/// Which features follow a smooth curve through their points rather than
/// straight lines: the mouth, the eyes (both) and the brows (both).
fn curves(ed: &mut Shared, ui: &mut Ui) {
    use crate::face::{Feature as F, Lines};
    ui.horizontal(|ui| {
        ui.label("Curved lines");
        let groups: [(&str, &[F]); 3] = [
            ("mouth", &[F::Mouth]),
            ("eyes", &[F::EyeRight, F::EyeLeft]),
            ("brows", &[F::BrowRight, F::BrowLeft]),
        ];
        for (label, features) in groups {
            let d = &ed.session.doc.design;
            let on = features.iter().all(|f| d.style(*f).lines == Lines::Curve);
            let r = ui
                .selectable_label(on, label)
                .on_hover_text("a smooth curve through the points, or the paper's straight lines");
            ed.widget(&format!("curve {label}"), &r);
            if r.clicked() {
                let lines = if on { Lines::Straight } else { Lines::Curve };
                let actions: Vec<Action> = features
                    .iter()
                    .map(|f| Action::SetLines { feature: *f, lines })
                    .collect();
                let label = format!("{label} lines {}", lines.name());
                // Setting a feature's lines cannot fail (no pupils here).
                let _ = ed.session.run_as_one(&label, &actions);
            }
        }
    });
}

/// A nose and ears, beyond the paper's features: on or off.
fn parts(ed: &mut Shared, ui: &mut Ui) {
    ui.horizontal(|ui| {
        ui.label("Parts");
        for part in crate::face::Part::OPTIONAL {
            let on = ed.session.doc.design.has(part);
            let r = ui
                .selectable_label(on, part.name())
                .on_hover_text(match part {
                    crate::face::Part::Nose => {
                        "a nose whose tip and wings move (a wrinkle, flared nostrils); its points and ranges are edited as the others'"
                    }
                    _ => "ears that turn about their bases (pricked, drooped, laid back)",
                });
            ed.widget(&format!("part {}", part.name()), &r);
            if r.clicked() {
                ed.act(Action::SetPart { part, on: !on });
            }
        }
    });
}

/// The selected polygon's secondary motion: whether it sways, and its
/// spring. The row is always there (greyed out for what cannot sway), so
/// the panel holds still under the pointer.
fn sway(ed: &mut Shared, ui: &mut Ui) {
    let t = ed.session.selected();
    let d = &ed.session.doc.design;
    let current = t.and_then(|t| match t {
        crate::editor::apply::Target::Free(i) => d.free.get(i).map(|p| p.sway),
        crate::editor::apply::Target::Feature(i) => {
            d.feature_attached.get(i).map(|p| p.polygon.sway)
        }
        crate::editor::apply::Target::Point(i, _) => d.point_attached.get(i).map(|p| p.sway),
        _ => None,
    });
    let can = current.is_some();
    let current = current.flatten();
    let name = t.map_or(String::new(), |t| {
        crate::editor::apply::name_of(&ed.session.doc, t).to_string()
    });
    let mut on = current.is_some();
    let mut s = current.unwrap_or(crate::face::Sway {
        stiffness: 150.0,
        damping: 0.3,
        limit: d.canvas.y.abs() / 16.0,
        anchor: None,
    });
    let before = (on, s);
    ui.add_enabled_ui(can, |ui| ui.horizontal(|ui| {
        let r = ui.checkbox(&mut on, "Sways").on_hover_text(
            "the selected shape lags behind the head and its feature on a spring, overshoots and settles",
        );
        ed.widget("sway", &r);
        ui.add_enabled_ui(on, |ui| {
            let r = ui
                .add(egui::DragValue::new(&mut s.stiffness).range(1.0..=2000.0).speed(2.0))
                .on_hover_text("stiffness (1/s²): 150 swings about twice a second");
            ed.widget("sway stiffness", &r);
            let r = ui
                .add(egui::DragValue::new(&mut s.damping).range(0.0..=2.0).speed(0.01))
                .on_hover_text("damping: 0 rings for ever, 1 settles without overshoot");
            ed.widget("sway damping", &r);
            let r = ui
                .add(egui::DragValue::new(&mut s.limit).range(1.0..=1000.0).speed(1.0))
                .on_hover_text("how far its far end may lag, face units");
            ed.widget("sway limit", &r);
        });
    }));
    if can && (on, s) != before {
        let a = Action::SetSway {
            polygon: name.clone(),
            sway: on.then_some(s),
        };
        // A drag of one spring's numbers is one undo step.
        let _ = ed.session.run_keyed(&a, Some(&format!("sway {name}")));
    }
}

/// Degree motors (pupils, head) have no line to drag: their ranges here.
fn degree_ranges(ed: &mut Shared, ui: &mut Ui) {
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
            ed.widget(&format!("range {} min", m.code()), &a);
            ed.widget(&format!("range {} max", m.code()), &b);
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
