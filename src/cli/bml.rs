//! `toonface bml`: BML documents to a running Animator, its feedback
//! printed as it comes, until every block has ended.

use std::collections::BTreeSet;
use std::io::{BufRead, BufReader, Write};
use std::net::TcpStream;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use clap::Args;

use crate::protocol::bml::{self, Collector, Feedback, Piece, WarningType};

/// Send BML 1.0 documents to a running Animator and print its feedback
/// (one line of BML XML each) until every block has ended.
#[derive(Debug, Args)]
pub struct Bml {
    /// Files of BML documents (one or more each; `-` reads stdin).
    #[arg(value_name = "FILE", required = true)]
    files: Vec<PathBuf>,
    /// The Animator's address.
    #[arg(long, value_name = "HOST:PORT", default_value = "127.0.0.1:4050")]
    addr: String,
    /// The file with the animator's secret (its `--token FILE`).
    #[arg(long, value_name = "FILE")]
    token: Option<PathBuf>,
    /// Exit 1 when any warning comes back.
    #[arg(long)]
    strict: bool,
}

/// The documents of `text`, as sent (`name` for messages).
fn documents(text: &str, name: &str) -> Result<Vec<String>> {
    // A file's lines all come at once: a document waits for nothing.
    let now = std::time::Instant::now();
    let mut c = Collector::new();
    let mut docs = Vec::new();
    for (n, line) in text.lines().enumerate() {
        for piece in c.feed(line, now) {
            match piece {
                Piece::Document(d) => docs.push(d),
                Piece::Records(r) if r.trim().is_empty() => {}
                Piece::Records(r) => bail!(
                    "{name}:{}: {:?} is not BML; a document starts with <",
                    n + 1,
                    r.trim()
                ),
                Piece::TooLong(_) => bail!(
                    "{name}:{}: a document is past the limit of {} bytes",
                    n + 1,
                    bml::MAX_DOCUMENT
                ),
                Piece::Unclosed(_) => bail!("{name}:{}: a document does not close", n + 1),
            }
        }
    }
    if c.in_document() {
        bail!("{name}: the last document does not end: its root element never closes");
    }
    Ok(docs)
}

impl Bml {
    fn read(&self) -> Result<Vec<String>> {
        let mut docs = Vec::new();
        for f in &self.files {
            let name = f.display().to_string();
            let text = if name == "-" {
                std::io::read_to_string(std::io::stdin()).context("stdin")?
            } else {
                std::fs::read_to_string(f).with_context(|| name.clone())?
            };
            docs.extend(documents(&text, &name)?);
        }
        Ok(docs)
    }

    pub fn run(self) -> Result<ExitCode> {
        let docs = self.read()?;
        // Blocks the animator will run; a document without one is
        // reported here and not sent.
        let mut waiting = BTreeSet::new();
        let mut warned = false;
        let mut send = Vec::new();
        for d in docs {
            let parsed = bml::parse(&d);
            match parsed.block {
                Some(b) => {
                    waiting.insert(b.id);
                    send.push(d);
                }
                None => {
                    for w in parsed.warnings {
                        warned = true;
                        super::print_line(Feedback::Warning(w));
                    }
                }
            }
        }
        if !waiting.is_empty() {
            warned |= self.talk(&send, &mut waiting)?;
        }
        Ok(if warned && self.strict {
            ExitCode::FAILURE
        } else {
            ExitCode::SUCCESS
        })
    }

    /// Sends the documents and prints the feedback until every block in
    /// `waiting` has ended (or cannot run); whether a warning came.
    fn talk(&self, docs: &[String], waiting: &mut BTreeSet<String>) -> Result<bool> {
        let stream = TcpStream::connect(&self.addr)
            .with_context(|| format!("connecting to the animator at {}", self.addr))?;
        let mut out = stream.try_clone()?;
        if let Some(path) = &self.token {
            let token = crate::app::server::Token::read(path)
                .map_err(|e| anyhow::anyhow!("--token: {e}"))?;
            writeln!(out, "! auth {}", token.secret())?;
        }
        for d in docs {
            writeln!(out, "{d}")?;
        }
        out.flush()?;
        let mut warned = false;
        let mut started = BTreeSet::new();
        for line in BufReader::new(stream).lines() {
            let line = line.context("reading the animator's feedback")?;
            if line.starts_with("ERR") {
                if self.token.is_none() && line.contains("! auth SECRET") {
                    bail!(
                        "the animator refused: {line}\nIt needs its secret: give --token FILE, the file it was started with."
                    );
                }
                bail!("the animator refused: {line}");
            }
            let Some(f) = Feedback::parse(&line) else {
                continue;
            };
            super::print_line(&line);
            match f {
                Feedback::Block { id, .. } => {
                    if let Some(b) = id.strip_suffix(":start") {
                        started.insert(b.to_string());
                    } else if let Some(b) = id.strip_suffix(":end") {
                        waiting.remove(b);
                    }
                }
                Feedback::Warning(w) => {
                    warned = true;
                    // A block's own IMPOSSIBLE_TO_SCHEDULE: it does not run.
                    if w.kind == WarningType::ImpossibleToSchedule && !started.contains(&w.id) {
                        waiting.remove(&w.id);
                    }
                }
                _ => {}
            }
            if waiting.is_empty() {
                return Ok(warned);
            }
        }
        bail!(
            "the animator closed the connection before {} ended",
            waiting.iter().cloned().collect::<Vec<_>>().join(", ")
        )
    }
}
