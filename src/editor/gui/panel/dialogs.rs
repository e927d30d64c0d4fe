//! The panel's dialogs: load errors, a pending question, the restore
//! offer after a crash, the SVG import, quitting with unsaved work.

use egui::{Color32, Key, Ui};

use crate::editor::gui::{ImportDialog, Shared};

/// The file asked for could not be opened: every error, with its place.
pub(super) fn load_errors(ed: &mut Shared, ui: &mut Ui) {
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
                "The file is left as it is. Editing {}; Ctrl+S saves to {}.",
                ed.session.doc.design.name,
                ed.path.display()
            ));
            if ui.button("OK").clicked() {
                ed.load_errors = None;
            }
        });
}

/// New or Open with unsaved changes: save them first, drop them, or not.
pub(super) fn pending_dialog(ed: &mut Shared, ui: &mut Ui) {
    if ed.files.pending.is_none() {
        return;
    }
    let mut answer = None;
    egui::Window::new("Save the changes first?")
        .collapsible(false)
        .resizable(false)
        .show(ui.ctx(), |ui| {
            ui.label(format!(
                "{} has changes that are not saved.",
                ed.session.doc.design.name
            ));
            ui.horizontal(|ui| {
                if ui.button("Save").clicked() {
                    answer = Some(Some(true));
                }
                if ui.button("Don't save").clicked() {
                    answer = Some(Some(false));
                }
                if ui.button("Cancel").clicked() {
                    answer = Some(None);
                }
            });
        });
    if let Some(a) = answer {
        ed.answer_pending(a);
    }
}

/// An autosave newer than the file was found: restore it or not.
pub(super) fn restore_dialog(ed: &mut Shared, ui: &mut Ui) {
    let Some(r) = &ed.files.restore else {
        return;
    };
    let from = r.from.display().to_string();
    let mut answer = None;
    egui::Window::new("Restore unsaved work?")
        .collapsible(false)
        .resizable(false)
        .show(ui.ctx(), |ui| {
            ui.label(format!(
                "The Editor did not close cleanly last time. Work that was not saved is in {from}."
            ));
            ui.horizontal(|ui| {
                let r = ui.button("Restore it");
                ed.widget("Restore it", &r);
                if r.clicked() {
                    answer = Some(true);
                }
                if ui.button("Discard it").clicked() {
                    answer = Some(false);
                }
            });
        });
    if let Some(a) = answer {
        ed.answer_restore(a);
    }
}

/// The Import SVG dialog (File menu, Ctrl+I): a path, whether to rig, and
/// the import as one undoable action.
pub(super) fn import_dialog(open: &mut Option<ImportDialog>, ed: &mut Shared, ui: &mut Ui) {
    let Some(mut d) = open.clone() else {
        return;
    };
    let mut close = false;
    egui::Window::new("Import SVG")
        .collapsible(false)
        .show(ui.ctx(), |ui| {
            ui.label(
                "A drawing to make into this face (it replaces the face; Undo brings it back).",
            );
            if let Some(picked) = ed.files.picked_import.take() {
                d.path = picked.display().to_string();
            }
            let mut field = None;
            ui.horizontal(|ui| {
                let f = ui.add(
                    egui::TextEdit::singleline(&mut d.path)
                        .desired_width(200.0)
                        .hint_text("drawing.svg"),
                );
                ed.widget("import path", &f);
                let r = ui.button("Browse...");
                ed.widget("import browse", &r);
                if r.clicked() {
                    ed.browse_import();
                }
                field = Some(f);
            });
            let Some(field) = field else { return };
            if !field.has_focus() && d.path.is_empty() && ed.files.dialog().is_none() {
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
                    // On failure the dialog stays open with the reason below;
                    // on success Ctrl+S saves the drawing's .face beside it,
                    // not over the face that was open.
                    match ed.import(d.path.trim(), rigging) {
                        Ok(()) => close = true,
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
    *open = (!close).then_some(d);
}

/// An export would write over a file the Editor did not export: ask.
pub(super) fn overwrite_dialog(ed: &mut Shared, ui: &mut Ui) {
    let Some(path) = ed.files.overwrite.clone() else {
        return;
    };
    egui::Window::new("Write over this file?")
        .collapsible(false)
        .resizable(false)
        .show(ui.ctx(), |ui| {
            ui.label(format!(
                "{} exists and was not exported from this face. Export writes the face over it.",
                path.display()
            ));
            ui.horizontal(|ui| {
                let r = ui.button("Write over it");
                ed.widget("Write over it", &r);
                if r.clicked() {
                    ed.files.overwrite = None;
                    ed.write_export(&path);
                }
                let r = ui.button("Export As...");
                ed.widget("Export As instead", &r);
                if r.clicked() {
                    ed.files.overwrite = None;
                    ed.export_as();
                }
                let r = ui.button("Cancel");
                ed.widget("Cancel export", &r);
                if r.clicked() {
                    ed.files.overwrite = None;
                    ed.session.message = format!("{} left as it was", path.display());
                }
            });
        });
}

pub(super) fn quit_dialog(asked: &mut bool, ed: &mut Shared, ui: &mut Ui) {
    if !*asked {
        return;
    }
    egui::Window::new("Unsaved changes")
        .collapsible(false)
        .resizable(false)
        .show(ui.ctx(), |ui| {
            ui.label("The face has changes that are not saved.");
            ui.horizontal(|ui| {
                let r = ui.button("Save and quit");
                ed.widget("Save and quit", &r);
                if r.clicked() {
                    ed.save();
                    ed.quit = !ed.session.dirty();
                    *asked = false;
                }
                let r = ui.button("Quit without saving");
                ed.widget("Quit without saving", &r);
                if r.clicked() {
                    ed.quit = true;
                    *asked = false;
                }
                if ui.button("Cancel").clicked() {
                    *asked = false;
                }
            });
        });
}
