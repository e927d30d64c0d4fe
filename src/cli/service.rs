//! `toonface service`: the kiosk as a systemd service.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use clap::{Args, Parser as _, Subcommand};

use crate::app::service::Unit;

/// Install the Animator as a systemd service (restarted on failure, with a
/// watchdog on its loop; logs in the journal), or remove it.
#[derive(Debug, Args)]
pub struct Service {
    #[command(subcommand)]
    action: Action,
}

#[derive(Debug, Subcommand)]
enum Action {
    Install(Install),
    Uninstall(Uninstall),
}

/// Where the unit goes.
#[derive(Debug, Args)]
struct Place {
    /// A system service (in /etc/systemd/system, started at boot, headless
    /// unless the run arguments say otherwise) instead of a user service
    /// started with the graphical session (fullscreen on its display).
    #[arg(long)]
    system: bool,
    /// The unit's name (NAME.service).
    #[arg(long, default_value = "toonface")]
    name: String,
}

/// Write the unit, then (where systemd runs) reload it, enable it and
/// start it. Give `toonface run`'s arguments after `--`; relative paths are
/// read from the directory this is run in.
#[derive(Debug, Args)]
struct Install {
    #[command(flatten)]
    place: Place,
    /// A system service's user (default: the one who ran sudo, else the
    /// current one).
    #[arg(long, value_name = "USER", requires = "system")]
    user: Option<String>,
    /// Seconds a loop may go silent before systemd restarts the Animator.
    #[arg(long, value_name = "S", default_value_t = 10, value_parser = clap::value_parser!(u32).range(2..=3600))]
    watchdog: u32,
    /// A system service's display (X), for a window or fullscreen.
    #[arg(long, value_name = "DISPLAY", requires = "system")]
    display: Option<String>,
    /// Print the unit instead of writing it.
    #[arg(long)]
    print: bool,
    /// Write and enable the unit but do not start it now.
    #[arg(long)]
    no_start: bool,
    /// `toonface run`'s arguments (default: --fullscreen for a user
    /// service, --headless for a system one).
    #[arg(last = true, value_name = "RUN ARGS")]
    run: Vec<String>,
}

/// Stop and disable the unit and remove its file.
#[derive(Debug, Args)]
struct Uninstall {
    #[command(flatten)]
    place: Place,
}

impl Service {
    pub fn run(self) -> Result<ExitCode> {
        match self.action {
            Action::Install(i) => i.run(),
            Action::Uninstall(u) => u.run(),
        }
    }
}

impl Place {
    fn file(&self) -> Result<PathBuf> {
        if self.name.is_empty()
            || !self
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_.@".contains(c))
        {
            bail!(
                "--name {:?}: a unit name is letters, digits and - _ . @",
                self.name
            );
        }
        let dir = if self.system {
            PathBuf::from("/etc/systemd/system")
        } else {
            let config = std::env::var_os("XDG_CONFIG_HOME")
                .map(PathBuf::from)
                .or_else(|| std::env::var_os("HOME").map(|h| Path::new(&h).join(".config")))
                .context(
                    "neither XDG_CONFIG_HOME nor HOME is set: where is the user's systemd folder?",
                )?;
            config.join("systemd/user")
        };
        Ok(dir.join(format!("{}.service", self.name)))
    }

    /// `systemctl` for this unit's manager; false (and said) when systemd
    /// is not running here.
    fn systemctl(&self, args: &[&str]) -> Result<bool> {
        if !Path::new("/run/systemd/system").is_dir() {
            eprintln!(
                "systemd is not running here: run `systemctl {}` where it is",
                args.join(" ")
            );
            return Ok(false);
        }
        let mut c = std::process::Command::new("systemctl");
        if !self.system {
            c.arg("--user");
        }
        let status = c.args(args).status().context("running systemctl")?;
        if !status.success() {
            bail!("systemctl {} failed ({status})", args.join(" "));
        }
        Ok(true)
    }
}

impl Install {
    fn run(self) -> Result<ExitCode> {
        let mut args = self.run.clone();
        if !args
            .iter()
            .any(|a| matches!(a.as_str(), "--window" | "--fullscreen" | "--headless"))
        {
            let mode = if self.place.system && self.display.is_none() {
                "--headless"
            } else {
                "--fullscreen"
            };
            args.insert(0, mode.to_string());
        }
        if args.iter().any(|a| a == "--console") {
            bail!(
                "--console needs a terminal; a service has none (connect with `toonface console` instead)"
            );
        }
        if args
            .iter()
            .any(|a| a == "--loops" || a.starts_with("--loops="))
        {
            bail!("--loops stops the Animator, and the service would restart it: leave it out");
        }
        // The arguments are checked now, as `run` would read them, and the
        // faces loaded: a mistake is told here, not in the journal later.
        let mut line = vec!["toonface".to_string(), "run".to_string()];
        line.extend(args.iter().cloned());
        let cli = super::Cli::try_parse_from(&line).map_err(|e| {
            anyhow::anyhow!("the run arguments: {}", e.render().to_string().trim_end())
        })?;
        let super::Command::Run(run) = cli.command else {
            bail!("the run arguments were not read as `toonface run`'s");
        };
        run.check_faces()?;
        let run_as = match (&self.user, self.place.system) {
            (Some(u), _) => Some(u.clone()),
            (None, true) => std::env::var("SUDO_USER")
                .ok()
                .or_else(|| std::env::var("USER").ok())
                .filter(|u| !u.is_empty()),
            (None, false) => None,
        };
        let mut env = Vec::new();
        if let Some(d) = &self.display {
            env.push(format!("DISPLAY={d}"));
        }
        let unit = Unit {
            name: self.place.name.clone(),
            user: !self.place.system,
            run_as,
            program: std::env::current_exe().context("finding this program's path")?,
            dir: std::env::current_dir().context("reading the current directory")?,
            args,
            watchdog_s: self.watchdog,
            env,
        };
        let file = self.place.file()?;
        let text = unit.text();
        if self.print {
            super::print_line(text.trim_end());
            return Ok(ExitCode::SUCCESS);
        }
        if let Some(dir) = file.parent() {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        std::fs::write(&file, &text).with_context(|| format!("writing {}", file.display()))?;
        super::print_line(format_args!("wrote {}", file.display()));
        let unit_name = format!("{}.service", self.place.name);
        if self.place.systemctl(&["daemon-reload"])? {
            let mut enable = vec!["enable", unit_name.as_str()];
            if !self.no_start {
                enable.insert(1, "--now");
            }
            self.place.systemctl(&enable)?;
            let scope = if self.place.system { "" } else { "--user " };
            super::print_line(format_args!(
                "enabled {unit_name}; logs: journalctl {scope}-u {unit_name} -f"
            ));
        }
        Ok(ExitCode::SUCCESS)
    }
}

impl Uninstall {
    fn run(self) -> Result<ExitCode> {
        let file = self.place.file()?;
        if !file.exists() {
            bail!("{} is not there: nothing to remove", file.display());
        }
        let unit_name = format!("{}.service", self.place.name);
        self.place.systemctl(&["disable", "--now", &unit_name])?;
        std::fs::remove_file(&file).with_context(|| format!("removing {}", file.display()))?;
        self.place.systemctl(&["daemon-reload"])?;
        super::print_line(format_args!("removed {}", file.display()));
        Ok(ExitCode::SUCCESS)
    }
}
