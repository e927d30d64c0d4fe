//! The Animator as a systemd service: its notify protocol heard on a real
//! datagram socket as systemd's would hear it, a real systemd (as PID 1 of
//! its own namespaces) restarting a frozen loop, and `toonface service`.

use std::io::BufReader;
use std::os::unix::net::UnixDatagram;
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use super::common::bin;

/// A folder for one test's files, outside /tmp (a systemd booted for a
/// test has its own /tmp).
fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

/// A service manager's end of `NOTIFY_SOCKET`: the datagrams it receives.
struct Manager {
    socket: UnixDatagram,
    path: PathBuf,
}

impl Manager {
    fn bind(dir: &std::path::Path) -> Manager {
        let path = dir.join("notify.sock");
        let socket = UnixDatagram::bind(&path).expect("binds the notify socket");
        Manager { socket, path }
    }

    /// The next message within `limit`, or None.
    fn next(&self, limit: Duration) -> Option<String> {
        self.socket.set_read_timeout(Some(limit)).expect("timeout");
        let mut buf = [0u8; 4096];
        let n = self.socket.recv(&mut buf).ok()?;
        Some(String::from_utf8_lossy(&buf[..n]).into_owned())
    }

    /// Every message within `span`.
    fn during(&self, span: Duration) -> Vec<String> {
        let end = Instant::now() + span;
        let mut got = Vec::new();
        while let Some(left) = end.checked_duration_since(Instant::now()) {
            if left.is_zero() {
                break;
            }
            match self.next(left) {
                Some(m) => got.push(m),
                None => break,
            }
        }
        got
    }
}

fn signal(pid: u32, sig: &str) {
    let ok = Command::new("kill")
        .args([&format!("-{sig}"), &pid.to_string()])
        .status()
        .expect("kill runs")
        .success();
    assert!(ok, "kill -{sig} {pid}");
}

#[test]
fn the_loop_tells_the_manager_ready_pings_the_watchdog_and_says_stopping() {
    let dir = scratch("service_notify");
    let manager = Manager::bind(&dir);
    let mut child = bin::toonface()
        .args(["run", "--headless", "--size", "160x120", "--port", "0"])
        .env("NOTIFY_SOCKET", &manager.path)
        // A one-second watchdog: a ping every half second.
        .env("WATCHDOG_USEC", "1000000")
        .env("RUST_LOG", "info")
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("toonface runs");
    let mut out = BufReader::new(child.stdout.take().expect("stdout"));
    let addr = super::common::harness::listening_address(&mut out).expect("listens");
    std::thread::spawn(move || for _ in std::io::BufRead::lines(out) {});

    let first = manager
        .next(Duration::from_secs(30))
        .expect("a first message within 30 s");
    assert!(first.lines().any(|l| l == "READY=1"), "{first:?}");
    let status = format!("STATUS=animating default on {addr}");
    assert!(
        first.lines().any(|l| l == status),
        "{first:?}, wanted {status}"
    );

    // Two seconds of a running loop: about four pings, none of them READY.
    let pings = manager.during(Duration::from_secs(2));
    let watchdog = pings.iter().filter(|m| m.trim() == "WATCHDOG=1").count();
    assert!(
        (3..=6).contains(&watchdog) && watchdog == pings.len(),
        "pings in 2 s: {pings:?}"
    );

    // A stopped loop stops pinging (the manager would restart it); when it
    // goes on, so do the pings.
    signal(child.id(), "STOP");
    // A ping already on its way may arrive.
    let _ = manager.during(Duration::from_millis(100));
    let silent = manager.during(Duration::from_millis(1500));
    signal(child.id(), "CONT");
    assert!(silent.is_empty(), "pings from a stopped loop: {silent:?}");
    let again = manager.next(Duration::from_secs(2));
    assert_eq!(again.as_deref().map(str::trim), Some("WATCHDOG=1"));

    signal(child.id(), "TERM");
    let rest = manager.during(Duration::from_secs(5));
    assert!(
        rest.iter().any(|m| m.lines().any(|l| l == "STOPPING=1")),
        "after SIGTERM: {rest:?}"
    );
    let status = child.wait().expect("exits");
    assert!(status.success(), "{status}");
}

/// Why a real systemd cannot be booted here, or None when it can: it needs
/// root (for its namespaces), Debian's systemd and util-linux's unshare.
fn no_systemd() -> Option<String> {
    let root = std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("Uid:"))
                .map(|l| l.split_whitespace().nth(1) == Some("0"))
        })
        .unwrap_or(false);
    if !root {
        return Some("not root".into());
    }
    for program in [SYSTEMD, "/usr/bin/unshare", "/usr/bin/nsenter"] {
        if !std::path::Path::new(program).exists() {
            return Some(format!("no {program}"));
        }
    }
    None
}

const SYSTEMD: &str = "/lib/systemd/systemd";

/// A systemd booted as PID 1 of its own PID, mount, UTS, IPC and cgroup
/// namespaces, with fresh /run, /tmp, /var/tmp, /var/log and
/// /var/lib/systemd, and nothing but journald and the units given: the
/// machine's own files and services are untouched, and it shares the
/// network, so the test reaches the Animator on 127.0.0.1.
struct Systemd {
    unshare: std::process::Child,
    /// PID 1 of the namespaces, as this machine numbers it.
    init: u32,
}

impl Systemd {
    /// Boots with `units` (name, text) in /run/systemd/system, each
    /// wanted by the boot target.
    fn boot(dir: &std::path::Path, units: &[(&str, String)]) -> Systemd {
        let units_dir = dir.join("units");
        std::fs::create_dir_all(&units_dir).expect("units folder");
        // The test's own folders (the program, its faces, this folder)
        // stay where they are when they lie under a folder replaced by a
        // fresh one (a clone in /tmp): bound aside in the new /run and
        // back in the new /tmp.
        let fresh = ["/tmp", "/var/tmp", "/var/log", "/var/lib/systemd"];
        let program_dir = std::path::Path::new(bin::PATH)
            .parent()
            .expect("the program's folder")
            .to_path_buf();
        let keep: Vec<String> = [
            PathBuf::from(env!("CARGO_MANIFEST_DIR")),
            program_dir,
            dir.to_path_buf(),
        ]
        .iter()
        .map(|p| p.display().to_string())
        .filter(|p| fresh.iter().any(|f| p.starts_with(&format!("{f}/"))))
        .collect();
        let mut script = String::from("set -e\nmount -t tmpfs -o mode=755 tmpfs /run\n");
        for p in &keep {
            script.push_str(&format!(
                "mkdir -p '/run/keep{p}'\nmount --bind '{p}' '/run/keep{p}'\n"
            ));
        }
        for f in fresh {
            script.push_str(&format!("mount -t tmpfs -o mode=755 tmpfs {f}\n"));
        }
        for p in &keep {
            script.push_str(&format!(
                "mkdir -p '{p}'\nmount --bind '/run/keep{p}' '{p}'\n"
            ));
        }
        script.push_str(
            "chmod 1777 /tmp /var/tmp\n\
             U=/run/systemd/system\n\
             mkdir -p $U/toonface-test.target.wants\n",
        );
        // What a booting machine does to itself (devices, sysctls, kernel
        // modules, users, /tmp's cleaning) is masked: this systemd only
        // runs services.
        for unit in MASKED {
            script.push_str(&format!("ln -s /dev/null $U/{unit}\n"));
        }
        std::fs::write(
            units_dir.join("toonface-test.target"),
            "[Unit]\nDescription=toonface's service test\nDefaultDependencies=no\n\
             Wants=systemd-journald.socket\nAfter=systemd-journald.socket\n",
        )
        .expect("target");
        script.push_str(&format!(
            "cp {}/toonface-test.target $U/\n",
            units_dir.display()
        ));
        for (name, text) in units {
            std::fs::write(units_dir.join(name), text).expect("unit");
            script.push_str(&format!(
                "cp {0}/{name} $U/{name}\nln -s $U/{name} $U/toonface-test.target.wants/{name}\n",
                units_dir.display()
            ));
        }
        script.push_str(&format!("exec {SYSTEMD} --unit=toonface-test.target\n"));
        let log = std::fs::File::create(dir.join("systemd.log")).expect("log");
        let unshare = Command::new("/usr/bin/unshare")
            .args([
                "--pid",
                "--mount",
                "--uts",
                "--ipc",
                "--cgroup",
                "--fork",
                "--mount-proc",
                "/bin/sh",
                "-c",
                &script,
            ])
            .stdin(Stdio::null())
            .stdout(log.try_clone().expect("log"))
            .stderr(log)
            .spawn()
            .expect("unshare runs");
        let children = format!("/proc/{0}/task/{0}/children", unshare.id());
        let t = Instant::now();
        let init = loop {
            let pid = std::fs::read_to_string(&children)
                .ok()
                .and_then(|c| c.split_whitespace().next().and_then(|p| p.parse().ok()));
            if let Some(pid) = pid {
                break pid;
            }
            assert!(
                t.elapsed() < Duration::from_secs(10),
                "unshare forked nothing"
            );
            std::thread::sleep(Duration::from_millis(20));
        };
        Systemd { unshare, init }
    }

    /// Runs `command` inside the namespaces; its stdout.
    fn run(&self, command: &[&str]) -> String {
        let out = Command::new("/usr/bin/nsenter")
            .args(["-t", &self.init.to_string(), "-m", "-p", "--"])
            .args(command)
            .output()
            .expect("nsenter runs");
        String::from_utf8_lossy(&out.stdout).into_owned()
    }

    /// `systemctl show UNIT -p PROPERTY`'s value.
    fn property(&self, unit: &str, property: &str) -> String {
        self.run(&["systemctl", "show", unit, "-p", property, "--value"])
            .trim()
            .to_string()
    }

    /// Waits up to `limit` for `unit` to be active with a main PID other
    /// than `not`; that PID.
    fn active(&self, unit: &str, not: &str, limit: Duration) -> Result<String, String> {
        let t = Instant::now();
        loop {
            let state = self.property(unit, "ActiveState");
            let pid = self.property(unit, "MainPID");
            if state == "active" && pid != "0" && pid != not {
                return Ok(pid);
            }
            if t.elapsed() > limit {
                return Err(format!(
                    "{unit} is {state:?} (main PID {pid}) after {limit:?}:\n{}",
                    self.run(&["journalctl", "--no-pager", "-n", "40"])
                ));
            }
            std::thread::sleep(Duration::from_millis(100));
        }
    }
}

impl Drop for Systemd {
    fn drop(&mut self) {
        // SIGKILL to a namespace's PID 1 ends every process in it.
        let _ = Command::new("kill")
            .args(["-KILL", &self.init.to_string()])
            .status();
        let _ = self.unshare.wait();
    }
}

const MASKED: &[&str] = &[
    "systemd-tmpfiles-setup.service",
    "systemd-tmpfiles-setup-dev.service",
    "systemd-tmpfiles-clean.timer",
    "systemd-tmpfiles-clean.service",
    "systemd-udevd.service",
    "systemd-udevd-control.socket",
    "systemd-udevd-kernel.socket",
    "systemd-udev-trigger.service",
    "systemd-udev-settle.service",
    "systemd-remount-fs.service",
    "systemd-sysusers.service",
    "systemd-sysctl.service",
    "systemd-modules-load.service",
    "systemd-random-seed.service",
    "systemd-journal-flush.service",
    "systemd-update-utmp.service",
    "systemd-firstboot.service",
    "systemd-machine-id-commit.service",
    "systemd-hwdb-update.service",
    "systemd-journal-catalog-update.service",
    "systemd-binfmt.service",
    "ldconfig.service",
    "kmod-static-nodes.service",
    "systemd-pstore.service",
    "getty.target",
];

/// A free TCP port on 127.0.0.1 (free when asked; the Animator binds it
/// a moment later).
fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .expect("a free port")
        .port()
}

#[test]
fn systemd_restarts_a_frozen_loop_on_its_watchdog() {
    if let Some(why) = no_systemd() {
        eprintln!("skipped: a real systemd cannot be booted here ({why})");
        return;
    }
    let dir = scratch("service_systemd");
    let port = free_port().to_string();
    // The unit as `service install` writes it (a system unit, headless,
    // a two-second watchdog), and a drop-in for the test's boot: no
    // default dependencies (this systemd boots nothing else) and no core
    // dump of the killed process.
    let out = bin::toonface()
        .args([
            "service", "install", "--system", "--user", "root", "--print",
        ])
        .args([
            "--watchdog",
            "2",
            "--",
            "--size",
            "160x120",
            "--port",
            &port,
        ])
        .output()
        .expect("service install runs");
    assert!(out.status.success(), "{}", bin::text(&out.stderr));
    let mut unit = bin::text(&out.stdout);
    assert!(unit.contains("\nExecStart="), "{unit}");
    assert!(
        unit.contains(" --headless "),
        "a system unit runs headless: {unit}"
    );
    unit = unit.replace("[Unit]\n", "[Unit]\nDefaultDependencies=no\n");
    unit = unit.replace("[Service]\n", "[Service]\nLimitCORE=0\n");
    let systemd = Systemd::boot(&dir, &[("toonface.service", unit)]);

    // Type=notify: active only once the Animator said READY=1.
    let first = systemd
        .active("toonface.service", "", Duration::from_secs(60))
        .unwrap_or_else(|e| panic!("{e}"));
    let status = systemd.property("toonface.service", "StatusText");
    assert_eq!(status, format!("animating default on 127.0.0.1:{port}"));
    let addr = format!("127.0.0.1:{port}");
    let mut client =
        super::common::net::Client::new(std::net::TcpStream::connect(&addr).expect("connects"));
    assert!(client.ask("? state")["motors"].is_array());
    drop(client);

    // Freeze the loop: the pings stop, and systemd kills it once its
    // two seconds are up and starts it again two seconds later.
    let frozen = Instant::now();
    systemd.run(&["kill", "-STOP", &first]);
    let second = systemd
        .active("toonface.service", &first, Duration::from_secs(30))
        .unwrap_or_else(|e| panic!("{e}"));
    let took = frozen.elapsed();
    assert!(
        took >= Duration::from_secs(2),
        "restarted after {took:?}, before the watchdog's time"
    );
    assert_eq!(systemd.property("toonface.service", "NRestarts"), "1");
    let journal = systemd.run(&[
        "journalctl",
        "--no-pager",
        "-o",
        "json",
        "-u",
        "toonface.service",
    ]);
    let entries: Vec<serde_json::Value> = journal
        .lines()
        .filter_map(|l| serde_json::from_str(l).ok())
        .collect();
    let message = |e: &serde_json::Value| e["MESSAGE"].as_str().unwrap_or("").to_string();
    assert!(
        entries
            .iter()
            .any(|e| message(e).contains("Watchdog timeout")),
        "no watchdog timeout in the journal:\n{journal}"
    );
    // The Animator's own lines, one per event, at their level.
    let info = entries
        .iter()
        .find(|e| message(e).starts_with("INFO systemd watchdog on"))
        .unwrap_or_else(|| panic!("no INFO line from the Animator:\n{journal}"));
    assert_eq!(info["PRIORITY"], "6", "{info}");
    assert_eq!(info["SYSLOG_IDENTIFIER"], "toonface", "{info}");
    assert!(
        entries.iter().all(|e| !message(e).starts_with('<')),
        "a level prefix the journal did not read:\n{journal}"
    );

    // The new process is the kiosk again.
    let t = Instant::now();
    let stream = loop {
        match std::net::TcpStream::connect(&addr) {
            Ok(s) => break s,
            Err(e) if t.elapsed() > Duration::from_secs(10) => {
                panic!("{addr} after the restart: {e}")
            }
            Err(_) => std::thread::sleep(Duration::from_millis(100)),
        }
    };
    let mut client = super::common::net::Client::new(stream);
    assert!(client.ask("? state")["motors"].is_array());
    eprintln!(
        "systemd restarted the frozen Animator (PID {first} → {second}) {took:.1?} after SIGSTOP"
    );
}

/// `service install`'s output: status, stdout, stderr.
fn install(config: &std::path::Path, args: &[&str]) -> (bool, String, String) {
    let out = bin::toonface()
        .args(["service", "install"])
        .args(args)
        .env("XDG_CONFIG_HOME", config)
        .output()
        .expect("service install runs");
    (
        out.status.success(),
        bin::text(&out.stdout),
        bin::text(&out.stderr),
    )
}

#[test]
fn service_install_tells_a_mistake_before_writing_anything() {
    let config = scratch("service_mistakes");
    let unit = config.join("systemd/user/toonface.service");
    let cases: &[(&[&str], &str)] = &[
        (
            &["--", "tests/tfo/bad/min-not-below-max.tfo"],
            "tests/tfo/bad/min-not-below-max.tfo:31:15: motor Brm",
        ),
        (&["--", "faces/no-such.tfo"], "faces/no-such.tfo"),
        (&["--", "--console"], "--console needs a terminal"),
        (&["--", "--loops", "10"], "--loops stops the Animator"),
        (
            &["--", "--bogus"],
            "the run arguments: error: unexpected argument '--bogus'",
        ),
        (
            &["--name", "kiosk/face"],
            "a unit name is letters, digits and - _ . @",
        ),
        (&["--user", "kiosk"], "--system"),
        (&["--watchdog", "1"], "1 is not in 2..=3600"),
    ];
    for (args, want) in cases {
        let (ok, _, err) = install(&config, args);
        assert!(!ok, "{args:?} was taken");
        assert!(err.contains(want), "{args:?}: wanted {want:?} in:\n{err}");
        assert!(!unit.exists(), "{args:?} wrote the unit");
    }
}

#[test]
fn service_install_writes_the_unit_run_would_start() {
    let config = scratch("service_user_unit");
    let (ok, unit, err) = install(
        &config,
        &["--print", "--", "faces/kit.tfo", "--speech", "none"],
    );
    assert!(ok, "{err}");
    let exec = format!(
        "\nExecStart={} run --fullscreen faces/kit.tfo --speech none\n",
        bin::PATH
    );
    assert!(unit.contains(&exec), "wanted {exec:?} in:\n{unit}");
    assert!(
        unit.contains(&format!(
            "\nWorkingDirectory={}\n",
            env!("CARGO_MANIFEST_DIR")
        )),
        "{unit}"
    );
    assert!(unit.contains("\nWatchdogSec=10\n"), "{unit}");
    assert!(
        unit.contains("\nWantedBy=graphical-session.target\n"),
        "{unit}"
    );
    assert!(!config.join("systemd").exists(), "--print wrote a file");

    // Where no systemd runs, the unit is written and the rest is said;
    // where one does, the test leaves the machine's services alone.
    if std::path::Path::new("/run/systemd/system").exists() {
        eprintln!("systemd runs here: writing and enabling a user unit not tried");
        return;
    }
    let file = config.join("systemd/user/kiosk.service");
    let (ok, out, err) = install(
        &config,
        &["--name", "kiosk", "--", "--window", "faces/kit.tfo"],
    );
    assert!(ok, "{err}");
    assert!(out.contains(&format!("wrote {}", file.display())), "{out}");
    assert!(
        err.contains("systemd is not running here: run `systemctl daemon-reload`"),
        "{err}"
    );
    let text = std::fs::read_to_string(&file).expect("the unit");
    assert!(text.contains(" run --window faces/kit.tfo\n"), "{text}");
    let out = bin::toonface()
        .args(["service", "uninstall", "--name", "kiosk"])
        .env("XDG_CONFIG_HOME", &config)
        .output()
        .expect("uninstall runs");
    assert!(out.status.success(), "{}", bin::text(&out.stderr));
    assert!(!file.exists(), "uninstall left the unit");
}
