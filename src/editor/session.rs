//! A Session is the document being edited, its history and what is
//! selected; [`Session::run`] is the one way to change it, from the GUI or
//! from a script. Selection is not part of the document, so undo does not
//! move it.

use super::action::Action;
use super::apply::{Target, apply};
use super::doc::Doc;
use super::history::History;

#[derive(Debug, Clone)]
pub struct Session {
    pub doc: Doc,
    pub history: History,
    /// The document as last saved (or loaded): the title shows a change.
    saved: Doc,
    pub selected: Option<Target>,
    /// The last refusal or result, for the help line.
    pub message: String,
}

impl Session {
    pub fn new(doc: Doc) -> Session {
        Session {
            saved: doc.clone(),
            doc,
            history: History::default(),
            selected: None,
            message: String::new(),
        }
    }

    /// Runs one action as one step (undo and redo walk the history).
    pub fn run(&mut self, action: &Action) -> Result<(), String> {
        self.run_keyed(action, None)
    }

    /// Like [`Session::run`]; consecutive actions with the same `key` are
    /// one step (arrow-key nudges of one point).
    pub fn run_keyed(&mut self, action: &Action, key: Option<&str>) -> Result<(), String> {
        let result = match action {
            Action::Undo => self
                .history
                .undo(&mut self.doc)
                .map(|l| format!("undid {l}")),
            Action::Redo => self
                .history
                .redo(&mut self.doc)
                .map(|l| format!("redid {l}")),
            _ if self.history.is_open() => apply(&mut self.doc, action).map(|()| String::new()),
            _ => {
                let before = self.doc.clone();
                apply(&mut self.doc, action).map(|()| {
                    self.history
                        .record(before, &self.doc, &action.to_string(), key);
                    String::new()
                })
            }
        };
        self.message = match (&result, action) {
            (Ok(_), Action::ImportSvg { path, .. }) => self.import_summary(path),
            (Ok(m), _) => m.clone(),
            (Err(e), _) => e.clone(),
        };
        result.map(|_| ())
    }

    /// One line on what the last import recognized.
    fn import_summary(&self, path: &str) -> String {
        let Some(import) = &self.doc.import else {
            return String::new();
        };
        let r = &import.report.recognized;
        let count = |pick: fn(crate::import::Role) -> bool| r.named(pick).len();
        use crate::import::Role as R;
        format!(
            "imported {path}: face {}, eyes {}, pupils {}, mouth {}, brows {}, free {}",
            count(|x| x == R::Face),
            count(|x| matches!(x, R::Eye(_))),
            count(|x| matches!(x, R::Pupil(_))),
            count(|x| x == R::Mouth),
            count(|x| matches!(x, R::Brow(_))),
            count(|x| x == R::Free),
        )
    }

    /// Opens a gesture (a drag): the actions until [`Session::commit`] are
    /// one step.
    pub fn begin(&mut self, label: &str) {
        self.history.begin(&self.doc, label);
    }

    pub fn commit(&mut self) {
        self.history.commit(&self.doc);
    }

    /// Ends the gesture and puts the document back (Esc).
    pub fn abort(&mut self) {
        self.history.abort(&mut self.doc);
    }

    /// Whether the document differs from what was last saved.
    pub fn dirty(&self) -> bool {
        self.doc != self.saved
    }

    /// The document was saved as it is now.
    pub fn mark_saved(&mut self) {
        self.saved = self.doc.clone();
    }
}
