//! The Animator under a service manager (systemd's `Type=notify`): it says
//! `READY=1` once it listens and its first loop runs, `STATUS=` what it
//! shows, `WATCHDOG=1` from the loop itself at half the watchdog's time (so
//! a loop that freezes stops the pings, and the manager restarts it within
//! `WatchdogSec`), and `STOPPING=1` when it stops.
//!
//! Without `NOTIFY_SOCKET` in the environment (not started by a manager)
//! every call is nothing.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use sd_notify::NotifyState;

/// What the loop tells the service manager.
#[derive(Debug)]
pub struct Notifier {
    /// A manager is listening (`NOTIFY_SOCKET` is set).
    on: bool,
    /// How often to ping: half of `WATCHDOG_USEC`, when the watchdog is on.
    every: Option<Duration>,
    /// The last ping (or READY).
    last: Option<Instant>,
    ready: bool,
    /// The first failure to send, logged once.
    failed: bool,
}

impl Notifier {
    /// From the environment systemd gives a service.
    pub fn from_env() -> Notifier {
        let on = std::env::var_os("NOTIFY_SOCKET").is_some_and(|s| !s.is_empty());
        let every = sd_notify::watchdog_enabled().map(|d| d / 2);
        if let Some(d) = every {
            log::info!(
                "systemd watchdog on: the loop pings every {:.1} s",
                d.as_secs_f64()
            );
        }
        Notifier {
            on,
            every,
            last: None,
            ready: false,
            failed: false,
        }
    }

    /// Called at the start of every loop: READY (with `status`) at the
    /// first, then a watchdog ping whenever half the watchdog's time has
    /// passed since the last. `status` is only made when it is sent.
    pub fn loop_runs(&mut self, now: Instant, status: impl FnOnce() -> String) {
        if !self.on {
            return;
        }
        if !self.ready {
            self.ready = true;
            self.last = Some(now);
            let status = status();
            self.send(&[NotifyState::Ready, NotifyState::Status(&status)]);
            return;
        }
        let Some(every) = self.every else { return };
        if self
            .last
            .is_none_or(|l| now.saturating_duration_since(l) >= every)
        {
            self.last = Some(now);
            self.send(&[NotifyState::Watchdog]);
        }
    }

    /// The Animator is stopping (a signal, the window closed).
    pub fn stopping(&mut self) {
        if self.on {
            self.send(&[NotifyState::Stopping, NotifyState::Status("stopping")]);
        }
    }

    fn send(&mut self, state: &[NotifyState]) {
        if let Err(e) = sd_notify::notify(state)
            && !self.failed
        {
            self.failed = true;
            log::warn!("cannot tell the service manager (NOTIFY_SOCKET): {e}");
        }
    }
}

/// A unit for the kiosk: a user unit started with the graphical session
/// (fullscreen on its display), or a system unit (headless by default,
/// as `user`).
#[derive(Debug, Clone, PartialEq)]
pub struct Unit {
    /// The unit's name, without `.service`.
    pub name: String,
    /// `systemctl --user` (true) or the system's manager.
    pub user: bool,
    /// The system unit's user (`User=`).
    pub run_as: Option<String>,
    /// The toonface program, an absolute path.
    pub program: PathBuf,
    /// Where relative face paths are read from.
    pub dir: PathBuf,
    /// `toonface run`'s arguments.
    pub args: Vec<String>,
    /// `WatchdogSec=`: a loop silent this long is restarted.
    pub watchdog_s: u32,
    /// Environment lines (`DISPLAY=:0`).
    pub env: Vec<String>,
}

impl Unit {
    /// The unit file's text.
    pub fn text(&self) -> String {
        let mut exec = vec![quote(&self.program.display().to_string()), "run".into()];
        exec.extend(self.args.iter().map(|a| quote(a)));
        let graphical = self.user && !self.args.iter().any(|a| a == "--headless");
        let mut t = String::new();
        t.push_str(
            "# Written by `toonface service install`; `toonface service uninstall` removes it.\n",
        );
        t.push_str("[Unit]\n");
        t.push_str(&format!(
            "Description=toonface kiosk ({})\n",
            self.args.join(" ")
        ));
        if graphical {
            t.push_str("After=graphical-session.target\nPartOf=graphical-session.target\n");
        } else {
            t.push_str("After=network.target sound.target\n");
        }
        // Restarted for ever: a kiosk never gives up.
        t.push_str("StartLimitIntervalSec=0\n\n[Service]\n");
        t.push_str("Type=notify\nNotifyAccess=main\n");
        t.push_str(&format!("ExecStart={}\n", exec.join(" ")));
        t.push_str(&format!(
            "WorkingDirectory={}\n",
            quote(&self.dir.display().to_string())
        ));
        if let Some(u) = &self.run_as {
            t.push_str(&format!("User={u}\n"));
        }
        t.push_str(&format!("WatchdogSec={}\n", self.watchdog_s));
        t.push_str("Restart=always\nRestartSec=2\n");
        // Lavapipe and a first window take seconds; stopping takes a loop.
        t.push_str("TimeoutStartSec=120\nTimeoutStopSec=10\n");
        t.push_str("Environment=RUST_LOG=info\n");
        for e in &self.env {
            t.push_str(&format!("Environment={}\n", quote(e)));
        }
        t.push_str("SyslogIdentifier=toonface\n\n[Install]\n");
        let wanted = match (self.user, graphical) {
            (true, true) => "graphical-session.target",
            (true, false) => "default.target",
            (false, _) => "multi-user.target",
        };
        t.push_str(&format!("WantedBy={wanted}\n"));
        t
    }
}

/// A word of `ExecStart=` as systemd reads it: quoted when it has a space,
/// a quote, a backslash or a `$`/`%` (which systemd would expand).
fn quote(word: &str) -> String {
    let plain = !word.is_empty()
        && word
            .chars()
            .all(|c| !c.is_whitespace() && !matches!(c, '"' | '\'' | '\\' | '$' | '%' | ';'));
    if plain {
        return word.to_string();
    }
    let mut q = String::from("\"");
    for c in word.chars() {
        match c {
            '"' | '\\' => {
                q.push('\\');
                q.push(c);
            }
            '$' => q.push_str("$$"),
            '%' => q.push_str("%%"),
            c => q.push(c),
        }
    }
    q.push('"');
    q
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn without_a_manager_nothing_is_sent() {
        let mut n = Notifier {
            on: false,
            every: Some(Duration::from_secs(1)),
            last: None,
            ready: false,
            failed: false,
        };
        n.loop_runs(Instant::now(), || {
            unreachable!("no status without a manager")
        });
        assert!(!n.ready);
    }

    fn unit(user: bool, args: &[&str]) -> Unit {
        Unit {
            name: "toonface".into(),
            user,
            run_as: (!user).then(|| "kiosk".to_string()),
            program: "/opt/toon face/toonface".into(),
            dir: "/srv/faces".into(),
            args: args.iter().map(|a| a.to_string()).collect(),
            watchdog_s: 10,
            env: vec![],
        }
    }

    #[test]
    fn a_user_unit_runs_with_the_graphical_session() {
        let t = unit(true, &["--fullscreen", "kit.tfo"]).text();
        assert!(t.contains("\nType=notify\n"), "{t}");
        assert!(t.contains("\nWatchdogSec=10\n"), "{t}");
        assert!(t.contains("\nRestart=always\n"), "{t}");
        assert!(t.contains("\nPartOf=graphical-session.target\n"), "{t}");
        assert!(t.contains("\nWantedBy=graphical-session.target\n"), "{t}");
        assert!(
            t.contains("\nExecStart=\"/opt/toon face/toonface\" run --fullscreen kit.tfo\n"),
            "{t}"
        );
        assert!(!t.contains("User="), "{t}");
    }

    #[test]
    fn a_system_unit_is_headless_for_a_user() {
        let t = unit(false, &["--headless"]).text();
        assert!(t.contains("\nUser=kiosk\n"), "{t}");
        assert!(t.contains("\nWantedBy=multi-user.target\n"), "{t}");
        assert!(!t.contains("graphical-session"), "{t}");
    }

    #[test]
    fn exec_words_are_quoted_as_systemd_reads_them() {
        assert_eq!(quote("kit.tfo"), "kit.tfo");
        assert_eq!(quote("a b"), "\"a b\"");
        assert_eq!(quote("100%"), "\"100%%\"");
        assert_eq!(quote("$HOME"), "\"$$HOME\"");
        assert_eq!(quote("say \"hi\""), "\"say \\\"hi\\\"\"");
        assert_eq!(quote(""), "\"\"");
    }
}
