//! The `toonface` command line, one file per command; `args` holds the
//! argument groups several commands share. This is the only place that
//! prints, and no type here is used outside it.

mod args;
mod bml;
mod check;
mod console;
mod edit;
mod pose;
mod record;
mod render;
mod run;
mod service;
mod show;
mod speech_plan;

use std::process::ExitCode;

use anyhow::Result;
use clap::{Parser, Subcommand};

#[derive(Debug, Parser)]
#[command(
    name = "toonface",
    version,
    about = "Interactive cartoon faces, after ToonFace (Thórisson, 1996)",
    long_about = "Interactive cartoon faces, after ToonFace (Thórisson, 1996).\n\n\
                  Logs go to stderr; set RUST_LOG=debug for more."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    Run(run::Run),
    Console(console::Console),
    Bml(bml::Bml),
    Record(record::Record),
    Check(check::Check),
    Render(render::Render),
    SpeechPlan(speech_plan::SpeechPlan),
    Show(show::Show),
    Pose(pose::Pose),
    Edit(edit::Edit),
    Service(service::Service),
}

/// Prints a line on stdout; a reader that has gone away (`toonface run |
/// head -1`) is no error, and never a panic.
fn print_line(text: impl std::fmt::Display) {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{text}").and_then(|()| out.flush());
}

/// Runs the command line; the exit code is 0 on success, 1 on an error.
pub fn main() -> ExitCode {
    use clap::{CommandFactory, FromArgMatches};
    let command = Cli::command().mut_subcommand("edit", |c| c.after_help(edit::actions_help()));
    let names: Vec<String> = command
        .get_subcommands()
        .map(|c| c.get_name().to_string())
        .collect();
    let matches = command
        .try_get_matches()
        .unwrap_or_else(|e| suggest(e, &names).exit());
    let cli = match Cli::from_arg_matches(&matches) {
        Ok(cli) => cli,
        Err(e) => e.exit(),
    };
    let level = match &cli.command {
        Command::Record(r) if r.quiet() => "warn",
        _ => "info",
    };
    let mut logger =
        env_logger::Builder::from_env(env_logger::Env::default().default_filter_or(level));
    logger.format_timestamp_millis();
    if journal_stream() {
        // The journal keeps the time and reads the level from a `<N>`
        // prefix (sd-daemon(3)): one line per event, its level first.
        logger.format(|out, record| {
            use std::io::Write as _;
            let priority = match record.level() {
                log::Level::Error => 3,
                log::Level::Warn => 4,
                log::Level::Info => 6,
                log::Level::Debug | log::Level::Trace => 7,
            };
            let text = record.args().to_string().replace('\n', " | ");
            writeln!(out, "<{priority}>{} {text}", record.level())
        });
    }
    // An in-process console covers the terminal: logs go to its pane.
    if matches!(&cli.command, Command::Run(r) if r.console()) {
        logger.target(env_logger::Target::Pipe(Box::new(crate::console::LogPane)));
    }
    logger.init();
    match dispatch(cli.command) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// An unknown command with a tip naming the nearest one (`rnu`: `run`),
/// by edits with letters swapped counting once (in place of clap's own
/// tip, which misses swapped letters and takes `rn` for `render`).
fn suggest(mut e: clap::Error, names: &[String]) -> clap::Error {
    use clap::error::{ContextKind, ContextValue, ErrorKind};
    if e.kind() != ErrorKind::InvalidSubcommand {
        return e;
    }
    let Some(ContextValue::String(typed)) = e.get(ContextKind::InvalidSubcommand) else {
        return e;
    };
    let near = names
        .iter()
        .map(|n| (strsim::osa_distance(typed, n), n))
        .filter(|(d, n)| *d <= 2 && *d < n.len())
        .min_by_key(|(d, _)| *d);
    if let Some((_, name)) = near {
        e.insert(
            ContextKind::SuggestedSubcommand,
            ContextValue::Strings(vec![name.clone()]),
        );
    }
    e
}

/// Whether stderr is the journal's stream (systemd sets `JOURNAL_STREAM`
/// to its device and inode; a child whose stderr was redirected keeps the
/// variable but not the stream).
fn journal_stream() -> bool {
    use std::os::unix::fs::MetadataExt as _;
    let Some(v) = std::env::var_os("JOURNAL_STREAM") else {
        return false;
    };
    let Some((dev, ino)) = v.to_str().and_then(|v| v.split_once(':')) else {
        return false;
    };
    std::fs::metadata("/proc/self/fd/2")
        .is_ok_and(|m| dev.parse() == Ok(m.dev()) && ino.parse() == Ok(m.ino()))
}

fn dispatch(command: Command) -> Result<ExitCode> {
    match command {
        Command::Run(c) => c.run(),
        Command::Console(c) => c.run(),
        Command::Bml(c) => c.run(),
        Command::Record(c) => c.run(),
        Command::Check(c) => c.run(),
        Command::Render(c) => c.run(),
        Command::SpeechPlan(c) => c.run(),
        Command::Show(c) => c.run(),
        Command::Pose(c) => c.run(),
        Command::Edit(c) => c.run(),
        Command::Service(c) => c.run(),
    }
}
