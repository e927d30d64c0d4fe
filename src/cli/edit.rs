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

/// How `--import` rigs the drawing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Rig {
    Auto,
    None,
}

/// The Editor: build faces point-and-click. With --apply, --save or
/// --export it runs without a window (actions are listed in the README).
#[derive(Debug, Args)]
pub struct Edit {
    /// A .face or .tfo file; the embedded default face when left out.
    #[arg(value_name = "FILE.face|FILE.tfo", conflicts_with = "import")]
    file: Option<PathBuf>,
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
    #[command(flatten)]
    render: RenderArgs,
}

impl Edit {
    pub fn run(self) -> Result<ExitCode> {
        let windowed = self.apply.is_none() && self.save.is_none() && self.export.is_none();
        let (doc, errors) = match &self.file {
            Some(path) => match file::load(path) {
                Ok(doc) => (doc, None),
                // The window opens anyway, listing every error, on the default
                // face; the broken file is never written.
                Err(e) if windowed => (Doc::default_face(), Some(e.to_string())),
                Err(e) => return Err(e.into()),
            },
            None => (Doc::default_face(), None),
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
            // Ctrl+S saves the .face beside what was opened (beside it, under
            // another name, when what was opened could not be read).
            let path = match (&self.file, &errors) {
                _ if self.import.is_some() => self
                    .import
                    .as_ref()
                    .map(|f| f.with_extension("face"))
                    .unwrap_or_default(),
                (Some(f), None) => f.with_extension("face"),
                (Some(f), Some(_)) => f.with_extension("recovered.face"),
                (None, _) => PathBuf::from("untitled.face"),
            };
            if let Some(e) = &errors {
                eprintln!("{e}");
            }
            let render = self.render.options();
            let stats = crate::editor::gui::run(session, path, errors, &render, self.frames)?;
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
