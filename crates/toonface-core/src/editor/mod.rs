//! The Editor (section 4.1, Figure 8): build faces point-and-click.
//!
//! | module | owns |
//! | --- | --- |
//! | [`doc`] | the document: the design, the sketch, the last colour, mirror links; its rules |
//! | [`action`] | every change as a named action and the table of them; written back as a line |
//! | `words` | reading an action line: words, quotes, each kind of argument |
//! | `target` | which polygon an action means, by name or by kind and index |
//! | [`apply`] | what each action does to a document (mirror links included) |
//! | [`history`] | undo and redo: snapshots, one step per gesture |
//! | [`session`] | the document, its history and the selection; the one entry point |
//! | [`script`] | `--apply`: a file of actions, stopping at the first that fails |
//! | [`file`](mod@file) | the `.face` file (a `.tfo` design plus an `[editor]` table) and atomic writes |
//!
//! All of it is pure but for the file writes; the window is `editor::gui`.

pub mod action;
pub mod apply;
pub mod doc;
pub mod file;
pub mod history;
pub mod script;
pub mod session;
pub mod table;
pub mod target;
mod words;

pub use action::Action;
pub use doc::Doc;
pub use history::Refused;
pub use session::Session;
