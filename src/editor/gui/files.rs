//! Files, as the window handles them: New, Open, Save, Save As, Export
//! and Export As (with a file dialog drawn by egui itself, so it works in a
//! bare X server), the autosave beside the file, the offer to restore it,
//! and the panic hook that writes the work there before the Editor dies.
//!
//! The file dialog is `egui-file-dialog`: drawn by egui, it needs no GTK
//! or desktop portal (a kiosk or a test machine has neither, where `rfd`
//! would open nothing), and the headless tests drive it like the panel.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use egui_file_dialog::FileDialog;

use super::Shared;
use crate::editor::{Doc, Session, file};

/// The autosave runs this often (seconds on the Editor's clock) while
/// there are unsaved changes, and on every `EVERY`th action.
pub const AUTOSAVE_SECONDS: f64 = 30.0;
pub const EVERY: u64 = 20;

/// Where the autosave of `path` is written: beside it, hidden.
pub fn autosave_path(path: &Path) -> PathBuf {
    let name = path.file_name().map_or_else(
        || "untitled.face".into(),
        |n| n.to_string_lossy().into_owned(),
    );
    path.with_file_name(format!(".{name}.autosave"))
}

/// What a file dialog is open for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Purpose {
    Open,
    SaveAs,
    ExportAs,
    /// An SVG drawing for the Import SVG dialog.
    Import,
}

/// What waits for an answer about unsaved changes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pending {
    New,
    Open,
}

/// An autosave found when the file was opened, newer than the file.
#[derive(Debug, Clone)]
pub struct Restore {
    pub doc: Doc,
    pub from: PathBuf,
}

/// The window's file state.
#[derive(Default)]
pub struct Files {
    dialog: Option<(Purpose, FileDialog)>,
    pub pending: Option<Pending>,
    pub restore: Option<Restore>,
    /// The clock and the session's change count at the last autosave.
    autosaved_at: (f64, u64),
    /// The latest document and its path, for the panic hook.
    shared: Arc<Mutex<Option<(PathBuf, Doc)>>>,
    shared_changes: Option<u64>,
    /// An export would overwrite a file the Editor did not write: it asks.
    pub overwrite: Option<PathBuf>,
    /// The drawing picked in the file dialog for the Import SVG dialog.
    pub picked_import: Option<PathBuf>,
}

impl std::fmt::Debug for Files {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Files")
            .field("dialog", &self.dialog.as_ref().map(|d| d.0))
            .field("pending", &self.pending)
            .finish_non_exhaustive()
    }
}

impl Files {
    /// What the open file dialog is for, if one is open.
    pub fn dialog(&self) -> Option<Purpose> {
        self.dialog.as_ref().map(|d| d.0)
    }

    /// Keeps the copy for the panic hook current and writes the autosave
    /// when it is due: every [`EVERY`] actions or [`AUTOSAVE_SECONDS`],
    /// while the document differs from the file.
    pub fn autosave(&mut self, session: &Session, path: &Path, clock: f64) {
        if self.shared_changes != Some(session.changes) {
            self.shared_changes = Some(session.changes);
            if let Ok(mut shared) = self.shared.lock() {
                *shared = Some((path.to_path_buf(), session.doc.clone()));
            }
        }
        let (at, changes) = self.autosaved_at;
        if !session.dirty() || changes == session.changes {
            return;
        }
        if session.changes >= changes + EVERY || clock >= at + AUTOSAVE_SECONDS {
            self.autosaved_at = (clock, session.changes);
            let text = file::save_face(&session.doc);
            if let Err(e) = file::write_atomic(&autosave_path(path), text.as_bytes()) {
                log::warn!("autosave: {e}");
            }
        }
    }

    /// When, on the clock [`Files::autosave`] is given, the next autosave
    /// is due by time alone (None while there is nothing to save).
    pub fn autosave_due(&self, session: &Session) -> Option<f64> {
        let (at, changes) = self.autosaved_at;
        (session.dirty() && changes != session.changes).then_some(at + AUTOSAVE_SECONDS)
    }

    /// Removes the autosave of `path` (the work is saved, or dropped).
    pub fn clear_autosave(&mut self, path: &Path) {
        let _ = std::fs::remove_file(autosave_path(path));
        self.autosaved_at.1 = 0;
    }

    /// Looks for an autosave of `path` that differs from `doc` (what was
    /// opened) and offers it.
    pub fn offer_restore(&mut self, path: &Path, doc: &Doc) {
        let from = autosave_path(path);
        let Ok(text) = std::fs::read_to_string(&from) else {
            return;
        };
        match file::parse(&text, &from.display().to_string()) {
            Ok(saved) if saved != *doc => self.restore = Some(Restore { doc: saved, from }),
            Ok(_) => {
                let _ = std::fs::remove_file(&from);
            }
            Err(e) => log::warn!("the autosave cannot be read: {e}"),
        }
    }

    fn open_dialog(&mut self, purpose: Purpose, path: &Path) {
        let dir = path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .map(Path::to_path_buf)
            .or_else(|| std::env::current_dir().ok())
            .unwrap_or_else(|| PathBuf::from("."));
        let dir = std::fs::canonicalize(&dir).unwrap_or(dir);
        let stem = path
            .file_stem()
            .map_or_else(|| "untitled".into(), |s| s.to_string_lossy().into_owned());
        let (title, name) = match purpose {
            Purpose::Open => ("Open a face", String::new()),
            Purpose::SaveAs => ("Save the face as", format!("{stem}.face")),
            Purpose::ExportAs => ("Export the face for the Animator", format!("{stem}.tfo")),
            Purpose::Import => ("Import an SVG drawing", String::new()),
        };
        let (filter, exts) = match purpose {
            Purpose::Import => ("Drawings (.svg)", vec!["svg"]),
            _ => ("Faces (.face, .tfo)", vec!["face", "tfo"]),
        };
        let mut d = FileDialog::new()
            .title(title)
            .initial_directory(dir)
            .default_file_name(&name)
            .add_file_filter_extensions(filter, exts)
            .default_file_filter(filter);
        match purpose {
            Purpose::Open | Purpose::Import => d.pick_file(),
            Purpose::SaveAs | Purpose::ExportAs => d.save_file(),
        }
        self.dialog = Some((purpose, d));
    }
}

/// Installs a panic hook that writes the latest document to the autosave
/// beside its file and says where, before the previous hook reports the
/// panic.
#[derive(Debug)]
pub struct Recovery;

impl Recovery {
    pub fn install(files: &Files) -> Recovery {
        let shared = files.shared.clone();
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if let Some(at) = write_recovery(&shared) {
                eprintln!(
                    "toonface edit: the Editor failed; your work is saved in {}, and the next \
                     `toonface edit` of the file offers to restore it",
                    at.display()
                );
            }
            previous(info);
        }));
        Recovery
    }
}

/// Writes the shared document to its autosave; where, if it could.
pub fn write_recovery(shared: &Mutex<Option<(PathBuf, Doc)>>) -> Option<PathBuf> {
    // A poisoned lock still holds the last document written whole.
    let guard = match shared.try_lock() {
        Ok(g) => g,
        Err(std::sync::TryLockError::Poisoned(p)) => p.into_inner(),
        Err(std::sync::TryLockError::WouldBlock) => return None,
    };
    let (path, doc) = guard.as_ref()?;
    let at = autosave_path(path);
    file::write_atomic(&at, file::save_face(doc).as_bytes()).ok()?;
    Some(at)
}

impl Shared {
    /// The copy of the document the panic hook would write.
    pub fn recovery_copy(&self) -> Arc<Mutex<Option<(PathBuf, Doc)>>> {
        self.files.shared.clone()
    }

    /// Saves the working `.face` (Ctrl+S).
    pub fn save(&mut self) {
        let text = file::save_face(&self.session.doc);
        self.session.message = match file::write_atomic(&self.path, text.as_bytes()) {
            Ok(()) => {
                self.session.mark_saved();
                let path = self.path.clone();
                self.files.clear_autosave(&path);
                format!("saved {}", self.path.display())
            }
            Err(e) => e.to_string(),
        };
    }

    /// Writes the `.tfo` beside the `.face` (Ctrl+E).
    pub fn export(&mut self) {
        let out = self.path.with_extension("tfo");
        self.export_to(&out);
    }

    /// The first line of a `.tfo` the Editor exports from this `.face`: how
    /// it knows the file is its own to write over.
    fn export_mark(&self) -> String {
        let from = self.path.file_name().map_or_else(
            || self.path.display().to_string(),
            |f| f.to_string_lossy().into_owned(),
        );
        format!("# Exported by toonface edit from {from}; edit that file, not this one.\n")
    }

    /// Exports to `out`, asking first when `out` is a file the Editor did
    /// not export from this face (a hand-made `.tfo` opened for editing).
    fn export_to(&mut self, out: &Path) {
        let mark = self.export_mark();
        let ours = match std::fs::read_to_string(out) {
            Ok(text) => text.starts_with(&mark),
            Err(e) => e.kind() == std::io::ErrorKind::NotFound,
        };
        if ours {
            self.write_export(out);
        } else {
            self.files.overwrite = Some(out.to_path_buf());
        }
    }

    /// Writes the export to `out` (the overwrite was asked or not needed).
    pub fn write_export(&mut self, out: &Path) {
        let text = format!(
            "{}{}",
            self.export_mark(),
            file::export_tfo(&self.session.doc)
        );
        self.session.message = match file::write_atomic(out, text.as_bytes()) {
            Ok(()) => format!("exported {}", out.display()),
            Err(e) => e.to_string(),
        };
    }

    /// The SVG at `svg` imported over the face (one undoable action): the
    /// drawing's `.face` beside it is where Ctrl+S saves from now on, and
    /// the autosave of the face imported over goes (that work is in the
    /// history, Undo gives it back).
    pub fn import(&mut self, svg: &str, rigging: crate::import::Rigging) -> Result<(), String> {
        let action = crate::editor::action::Action::ImportSvg {
            path: svg.to_string(),
            rigging,
        };
        self.session.run(&action).map_err(|e| e.to_string())?;
        self.session.select(None);
        let old = self.path.clone();
        self.files.clear_autosave(&old);
        self.path = Path::new(svg).with_extension("face");
        self.files.autosaved_at = (self.clock, 0);
        Ok(())
    }

    /// New (Ctrl+N): asks first when there are unsaved changes.
    pub fn new_file(&mut self) {
        if self.session.dirty() {
            self.files.pending = Some(Pending::New);
        } else {
            self.start_new();
        }
    }

    /// Open (Ctrl+O): asks first when there are unsaved changes.
    pub fn open_file(&mut self) {
        if self.session.dirty() {
            self.files.pending = Some(Pending::Open);
        } else {
            let path = self.path.clone();
            self.files.open_dialog(Purpose::Open, &path);
        }
    }

    /// Save As (Ctrl+Shift+S) and Export As: the file dialog.
    pub fn save_as(&mut self) {
        let path = self.path.clone();
        self.files.open_dialog(Purpose::SaveAs, &path);
    }

    pub fn export_as(&mut self) {
        let path = self.path.clone();
        self.files.open_dialog(Purpose::ExportAs, &path);
    }

    /// The file dialog, for a drawing to import.
    pub fn browse_import(&mut self) {
        let path = self.path.clone();
        self.files.open_dialog(Purpose::Import, &path);
    }

    /// The default face, to be saved as `untitled.face` (or the first
    /// `untitled N.face` not taken) beside the current file.
    fn start_new(&mut self) {
        let dir = self
            .path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default();
        let path = (1..)
            .map(|k| match k {
                1 => dir.join("untitled.face"),
                k => dir.join(format!("untitled {k}.face")),
            })
            .find(|p| !p.exists())
            .unwrap_or_else(|| dir.join("untitled.face"));
        self.replace(Session::new(Doc::default_face()), path);
        self.session.message = format!("a new face; Ctrl+S saves {}", self.path.display());
    }

    /// Opens `path` in place of the face; on failure nothing changes and
    /// the errors are shown. A `.tfo` is edited as the `.face` beside it.
    pub fn open_path(&mut self, path: &Path) {
        match file::load(path) {
            Ok(doc) => {
                let target = path.with_extension("face");
                self.replace(Session::new(doc), target);
                let (face, doc) = (self.path.clone(), self.session.doc.clone());
                self.files.offer_restore(&face, &doc);
                self.session.message = if path.extension().is_some_and(|e| e == "tfo") {
                    format!(
                        "opened {} (a .tfo: Ctrl+S saves the work as {}; Export asks before writing over the .tfo)",
                        path.display(),
                        face.display()
                    )
                } else {
                    format!("opened {}", path.display())
                };
            }
            Err(e) => self.load_errors = Some(e.to_string()),
        }
    }

    fn replace(&mut self, session: Session, path: PathBuf) {
        let old = self.path.clone();
        if !self.session.dirty() {
            self.files.clear_autosave(&old);
        }
        self.session = session;
        self.path = path;
        self.pen.cancel();
        self.end_gesture();
        self.files.autosaved_at = (self.clock, 0);
    }

    /// Answers the pending question: `save` first or not; `None` cancels.
    pub fn answer_pending(&mut self, save: Option<bool>) {
        let Some(pending) = self.files.pending.take() else {
            return;
        };
        match save {
            None => return,
            Some(true) => {
                self.save();
                if self.session.dirty() {
                    return; // The save failed: its reason is on the help line.
                }
            }
            Some(false) => {}
        }
        match pending {
            Pending::New => self.start_new(),
            Pending::Open => {
                // Dropped changes are dropped: the question was asked.
                self.session.mark_saved();
                let path = self.path.clone();
                self.files.open_dialog(Purpose::Open, &path);
            }
        }
    }

    /// Takes the autosave found at start (`true`) or throws it away.
    pub fn answer_restore(&mut self, restore: bool) {
        let Some(r) = self.files.restore.take() else {
            return;
        };
        if restore {
            // One step: Undo gives back the file as it was saved.
            self.session.begin("restore the autosave");
            self.session.doc = r.doc;
            self.session.commit();
            self.session.revalidate();
            self.session.message = format!("restored the autosave from {}", r.from.display());
        } else {
            let _ = std::fs::remove_file(&r.from);
        }
    }

    /// Draws the open file dialog and does what it was for once a file is
    /// picked.
    pub(super) fn file_dialog(&mut self, ctx: &egui::Context) {
        let Some((purpose, dialog)) = self.files.dialog.as_mut() else {
            return;
        };
        let purpose = *purpose;
        dialog.update(ctx);
        let picked = dialog.take_picked();
        let open = *dialog.state() == egui_file_dialog::DialogState::Open;
        if !open {
            self.files.dialog = None;
        }
        let Some(path) = picked else { return };
        match purpose {
            Purpose::Open => self.open_path(&path),
            Purpose::SaveAs => {
                let old = self.path.clone();
                self.path = with_extension(&path, "face");
                self.save();
                if !self.session.dirty() {
                    self.files.clear_autosave(&old);
                }
            }
            Purpose::ExportAs => self.export_to(&with_extension(&path, "tfo")),
            Purpose::Import => self.files.picked_import = Some(path),
        }
    }
}

/// `path`, given `ext` when it has no extension of its own.
fn with_extension(path: &Path, ext: &str) -> PathBuf {
    if path.extension().is_some() {
        path.to_path_buf()
    } else {
        path.with_extension(ext)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_autosave_sits_beside_the_file_hidden() {
        assert_eq!(
            autosave_path(Path::new("/tmp/faces/cat.face")),
            PathBuf::from("/tmp/faces/.cat.face.autosave")
        );
    }

    #[test]
    fn recovery_writes_the_shared_document_where_the_next_edit_looks() {
        let dir = std::env::temp_dir().join(format!("toonface-recovery-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let path = dir.join("cat.face");
        let mut doc = Doc::default_face();
        doc.design.name = "Cat".into();
        let shared = Mutex::new(Some((path.clone(), doc.clone())));
        let at = write_recovery(&shared).expect("written");
        assert_eq!(at, autosave_path(&path));
        let mut files = Files::default();
        files.offer_restore(&path, &Doc::default_face());
        let offered = files.restore.expect("offered");
        assert_eq!(offered.doc, doc);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
