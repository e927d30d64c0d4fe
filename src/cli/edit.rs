//! `toonface edit`: the Editor. With `--apply`, `--save` or `--export` it
//! runs without a window: actions from a file, then the files written.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::Args;

use super::args::RenderArgs;
use crate::editor::action::Action;
use crate::editor::{Doc, Session, file, script};
use crate::import::Rigging;

impl Edit {
    /// Where Ctrl+S saves the .face: beside what was opened (under another
    /// name when what was opened could not be read), beside a drawing
    /// imported, or where a new file was named.
    fn save_path(&self, file: Option<&PathBuf>, broken: bool, new: bool) -> PathBuf {
        match (file, broken) {
            _ if self.import.is_some() => self
                .import
                .as_ref()
                .map(|f| f.with_extension("face"))
                .unwrap_or_default(),
            (Some(f), false) if new => f.clone(),
            (Some(f), false) => f.with_extension("face"),
            (Some(f), true) => f.with_extension("recovered.face"),
            (None, _) if self.file.is_some() => PathBuf::from("default.face"),
            (None, _) => PathBuf::from("untitled.face"),
        }
    }
}

/// What a new file starts from (`--template`).
fn template(name: &str) -> Result<Doc> {
    match name {
        "default" => Ok(Doc::default_face()),
        "blank" => {
            let mut doc = Doc::default_face();
            let d = &mut doc.design;
            d.name = "Blank".into();
            d.free.clear();
            d.behind = 0;
            d.point_attached.clear();
            d.feature_attached.clear();
            Ok(doc)
        }
        path => {
            let mut doc = file::load(std::path::Path::new(path))
                .with_context(|| format!("the template {path}"))?;
            doc.import = None;
            Ok(doc)
        }
    }
}

/// The help's list of actions, from the table the parser reads.
pub fn actions_help() -> String {
    let mut out = String::from(
        "Actions (--apply FILE: one a line, # comments; every change in the window is one):\n",
    );
    for a in crate::editor::table::ACTIONS {
        out.push_str(&format!("  {} {}\n      {}\n", a.name, a.args, a.help));
    }
    out
}

/// How `--import` rigs the drawing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Rig {
    Auto,
    None,
}

/// The Editor: build faces point-and-click. With --apply, --save or
/// --export it runs without a window; the actions are listed below.
#[derive(Debug, Args)]
pub struct Edit {
    /// A .face or .tfo file (a new one when it does not exist yet, saved
    /// there by Ctrl+S); `default` or nothing: the embedded default face.
    #[arg(value_name = "FILE.face|FILE.tfo|default", conflicts_with = "import")]
    file: Option<PathBuf>,
    /// What a new file starts from: a face file, `default` (the embedded
    /// face) or `blank` (its head, eyes, pupils and mouth only).
    #[arg(long, value_name = "FILE|default|blank", default_value = "default")]
    template: String,
    /// Start from an SVG drawing: its shapes as polygons, rigged
    /// automatically (see --rig); prints what was recognized.
    #[arg(long, value_name = "FILE.svg")]
    import: Option<PathBuf>,
    /// With --import: `auto` recognizes the face, eyes, pupils, mouth and
    /// brows; `none` keeps every shape a free polygon.
    #[arg(long, value_enum, default_value_t = Rig::Auto, requires = "import")]
    rig: Rig,
    /// Run the actions in this file, one a line (`#` comments), stopping at
    /// the first that fails (then nothing is saved).
    #[arg(long, value_name = "ACTIONS.txt")]
    apply: Option<PathBuf>,
    /// Write the working .face file (everything needed to go on editing).
    #[arg(long, value_name = "OUT.face")]
    save: Option<PathBuf>,
    /// Write the .tfo the Animator reads.
    #[arg(long, value_name = "OUT.tfo")]
    export: Option<PathBuf>,
    /// Close the window after this many frames (for tests and benchmarks).
    #[arg(long, value_name = "N")]
    frames: Option<u64>,
    /// `changes`: draw only when something happens (input, a playing
    /// preview, an autosave falling due), so an idle Editor sleeps;
    /// `always`: a frame every time the display takes one (to measure).
    #[arg(long, value_name = "changes|always", default_value = "changes", value_parser = super::args::parse_redraw, action = clap::ArgAction::Set)]
    redraw: bool,
    #[command(flatten)]
    render: RenderArgs,
}

impl Edit {
    pub fn run(self) -> Result<ExitCode> {
        let windowed = self.apply.is_none() && self.save.is_none() && self.export.is_none();
        let file = self.file.as_ref().filter(|f| f.as_os_str() != "default");
        let (doc, errors, new) = match file {
            Some(path) if !path.exists() => (template(&self.template)?, None, true),
            Some(path) => match file::load(path) {
                Ok(doc) => (doc, None, false),
                // The window opens anyway, listing every error, on the default
                // face; the broken file is never written.
                Err(e) if windowed => (Doc::default_face(), Some(e.to_string()), false),
                Err(e) => return Err(e.into()),
            },
            None => (Doc::default_face(), None, false),
        };
        let mut session = Session::new(doc);
        if let Some(svg) = &self.import {
            let rigging = match self.rig {
                Rig::Auto => Rigging::Auto,
                Rig::None => Rigging::None,
            };
            let path = svg.to_string_lossy().into_owned();
            session
                .run(&Action::ImportSvg { path, rigging })
                .map_err(anyhow::Error::msg)?;
            if let Some(import) = &session.doc.import {
                super::print_line(format_args!("imported {}", svg.display()));
                for line in import.report.to_string().lines() {
                    super::print_line(format_args!("  {line}"));
                }
            }
        }
        if windowed {
            let path = self.save_path(file, errors.is_some(), new);
            if new {
                log::info!(
                    "{} does not exist yet: a new face from {}; Ctrl+S saves it there",
                    path.display(),
                    self.template
                );
            }
            if let Some(e) = &errors {
                eprintln!("{e}");
            }
            let render = self.render.options();
            let stats =
                crate::editor::gui::run(session, path, errors, &render, self.frames, self.redraw)?;
            super::print_line(format_args!(
                "presented {} frames in {:.2} s ({:.1} fps)",
                stats.frames,
                stats.seconds,
                stats.fps()
            ));
            return Ok(ExitCode::SUCCESS);
        }
        if let Some(actions) = &self.apply {
            let name = actions.display().to_string();
            let text =
                std::fs::read_to_string(actions).with_context(|| format!("reading {name}"))?;
            let n = script::run(&mut session, &text, &name).map_err(anyhow::Error::msg)?;
            log::info!("applied {n} action(s) from {name}");
        }
        if let Some(out) = &self.save {
            file::write_atomic(out, file::save_face(&session.doc).as_bytes())?;
            log::info!("saved {}", out.display());
        }
        if let Some(out) = &self.export {
            file::write_atomic(out, file::export_tfo(&session.doc).as_bytes())?;
            log::info!("exported {}", out.display());
        }
        Ok(ExitCode::SUCCESS)
    }
}
