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
    /// Boots to `multi-user.target`, a bare one here: journald and what is
    /// enabled in `etc` (the machine's /etc/systemd/system, kept from one
    /// boot to the next as a disk would be), and `runtime` units (name,
    /// text) in /run/systemd/system for this boot only.
    fn boot(dir: &std::path::Path, etc: &std::path::Path, runtime: &[(&str, &str)]) -> Systemd {
        let units_dir = dir.join("runtime");
        let _ = std::fs::remove_dir_all(&units_dir);
        std::fs::create_dir_all(&units_dir).expect("runtime units folder");
        std::fs::create_dir_all(etc).expect("the etc folder");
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
        // The machine's own units are hidden behind the test's folder.
        script.push_str(&format!(
            "mount --bind '{}' /etc/systemd/system\n",
            etc.display()
        ));
        script.push_str("chmod 1777 /tmp /var/tmp\nU=/run/systemd/system\nmkdir -p $U\n");
        // What a booting machine does to itself (devices, sysctls, kernel
        // modules, users, /tmp's cleaning, logins) is masked: this systemd
        // only runs services.
        for unit in MASKED {
            script.push_str(&format!("ln -s /dev/null $U/{unit}\n"));
        }
        let target = "[Unit]\nDescription=a bare multi-user system for toonface's test\n\
             DefaultDependencies=no\nWants=systemd-journald.socket\nAfter=systemd-journald.socket\n";
        for (name, text) in [("multi-user.target", target)].iter().chain(runtime) {
            let file = units_dir.join(name);
            if let Some(parent) = file.parent() {
                std::fs::create_dir_all(parent).expect("drop-in folder");
            }
            std::fs::write(&file, text).expect("unit");
        }
        script.push_str(&format!("cp -r {}/. $U/\n", units_dir.display()));
        script.push_str(&format!("exec {SYSTEMD} --unit=multi-user.target\n"));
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

    /// Runs `command` inside the namespaces, in the repository; its
    /// stdout.
    fn run(&self, command: &[&str]) -> String {
        bin::text(&self.run_output(command).stdout)
    }

    /// Runs `command` inside the namespaces, in the repository.
    fn run_output(&self, command: &[&str]) -> std::process::Output {
        Command::new("/usr/bin/nsenter")
            .args(["-t", &self.init.to_string(), "-m", "-p", "--"])
            .args(command)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .expect("nsenter runs")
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
    "dbus.service",
    "systemd-logind.service",
    "systemd-update-utmp-runlevel.service",
    "systemd-user-sessions.service",
    "systemd-ask-password-wall.path",
];

/// A free TCP port on 127.0.0.1 (free when asked; the Animator binds it
/// a moment later).
fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .expect("a free port")
        .port()
}

/// The README's kiosk on a real systemd: `service install --system` run
/// on the booted machine writes, enables and starts the unit; after a
/// "reboot" (that systemd killed, a new one booted on the same
/// /etc/systemd/system) the face runs with nobody starting it; a frozen
/// loop is restarted on the watchdog; the journal has the Animator's lines
/// at their levels.
#[test]
fn the_installed_kiosk_runs_after_a_reboot_and_a_frozen_loop_is_restarted() {
    if let Some(why) = no_systemd() {
        eprintln!("skipped: a real systemd cannot be booted here ({why})");
        return;
    }
    let dir = scratch("service_systemd");
    let etc = dir.join("etc-systemd-system");
    let port = free_port().to_string();
    let addr = format!("127.0.0.1:{port}");
    // For the test's boots: the unit without the default dependencies of
    // a full boot (this systemd boots nothing else), no core dump of a
    // killed process.
    let drop_in = (
        "toonface.service.d/test.conf",
        "[Unit]\nDefaultDependencies=no\n[Service]\nLimitCORE=0\n",
    );
    let first_boot = Systemd::boot(&dir, &etc, &[drop_in]);
    let t = Instant::now();
    while first_boot.property("multi-user.target", "ActiveState") != "active" {
        assert!(
            t.elapsed() < Duration::from_secs(30),
            "no boot:\n{}",
            first_boot.run(&["journalctl", "--no-pager"])
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    // As the README says, on the booted machine.
    let install = first_boot.run_output(&[
        bin::PATH,
        "service",
        "install",
        "--system",
        "--user",
        "root",
        "--watchdog",
        "2",
        "--",
        "--size",
        "160x120",
        "--port",
        &port,
    ]);
    assert!(install.status.success(), "{}", bin::text(&install.stderr));
    let said = bin::text(&install.stdout);
    assert!(
        said.contains("wrote /etc/systemd/system/toonface.service"),
        "{said}"
    );
    assert!(
        said.contains("enabled toonface.service; logs: journalctl -u toonface.service -f"),
        "{said}"
    );
    assert!(etc.join("toonface.service").is_file());
    // (A link to /etc/systemd/system/toonface.service, which is the test's
    // folder only inside the namespaces.)
    let link = std::fs::read_link(etc.join("multi-user.target.wants/toonface.service"));
    assert_eq!(
        link.ok().as_deref(),
        Some(std::path::Path::new("/etc/systemd/system/toonface.service")),
        "not enabled"
    );
    first_boot
        .active("toonface.service", "", Duration::from_secs(60))
        .unwrap_or_else(|e| panic!("{e}"));
    drop(first_boot);

    // The reboot: nobody starts the face.
    let systemd = Systemd::boot(&dir, &etc, &[drop_in]);
    // Type=notify: active only once the Animator said READY=1.
    let first = systemd
        .active("toonface.service", "", Duration::from_secs(60))
        .unwrap_or_else(|e| panic!("after the reboot: {e}"));
    let status = systemd.property("toonface.service", "StatusText");
    assert_eq!(status, format!("animating default on {addr}"));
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
        "installed, rebooted, running; systemd restarted the frozen Animator (PID {first} → {second}) {took:.1?} after SIGSTOP"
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
