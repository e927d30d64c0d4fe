//! The Animator over real sockets on 127.0.0.1: the paper's examples, every
//! error case, telnet in tmux, 64 clients, clients that misbehave, signals,
//! and `record`.

mod common;

use std::io::Read;
use std::process::Command;
use std::time::{Duration, Instant};

use common::net::{Animator, Client};
use serde_json::Value;

/// Watch lines after sending `record`, until `code` reaches `until`.
fn watch_sequence(c: &mut Client, record: &str, code: &str, until: f64) -> Vec<(u64, f64)> {
    c.send(b"! watch on\r\n");
    c.send(format!("{record}\r\n").as_bytes());
    let mut seen = Vec::new();
    let t = Instant::now();
    loop {
        let l = c.line();
        if !l.starts_with('{') {
            continue;
        }
        let s: Value = serde_json::from_str(&l).expect("JSON");
        let m = Client::motor(&s, code);
        let v = m["value"].as_f64().expect("value");
        seen.push((s["frame"].as_u64().expect("frame"), v));
        if v == until && m["pending"] == 0 {
            break;
        }
        assert!(t.elapsed() < Duration::from_secs(10), "{seen:?}");
    }
    c.send(b"! watch off\r\n");
    seen
}

/// The frames in which the value changed, with the values.
fn steps(seen: &[(u64, f64)]) -> Vec<(u64, f64)> {
    let mut out: Vec<(u64, f64)> = Vec::new();
    for &(f, v) in seen {
        if out.last().is_none_or(|l| l.1 != v) {
            out.push((f, v));
        }
    }
    out
}

#[test]
fn the_papers_examples_at_100_ms_loops() {
    let a = Animator::start(&["--loop-ms", "100"]);
    let mut c = a.connect();
    // Brl to 0 at once, then the paper's `# 3 1 100 500`.
    c.send(b"# 3 1 0 0\r\n");
    c.settle("Brl");
    let seen = watch_sequence(&mut c, "# 3 1 100 500", "Brl", 100.0);
    let s = steps(&seen);
    let values: Vec<f64> = s.iter().map(|x| x.1).filter(|v| *v > 0.0).collect();
    assert_eq!(values, vec![20.0, 40.0, 60.0, 80.0, 100.0], "{seen:?}");
    let frames: Vec<u64> = s.iter().filter(|x| x.1 > 0.0).map(|x| x.0).collect();
    assert!(
        frames.windows(2).all(|w| w[1] == w[0] + 1),
        "one slice per loop: {frames:?}"
    );

    // Closing the left eye from fully open: `# 8 1 0 500`, 20 % per loop.
    c.send(b"# 8 1 100 0\r\n");
    c.settle("Elu");
    let s = steps(&watch_sequence(&mut c, "# 8 1 0 500", "Elu", 0.0));
    let values: Vec<f64> = s.iter().map(|x| x.1).filter(|v| *v < 100.0).collect();
    assert_eq!(values, vec![80.0, 60.0, 40.0, 20.0, 0.0]);

    // Both eyes in 500 ms: both lids move on the same five loops.
    c.send(b"# 7 1 100 0 # 8 1 100 0\r\n");
    c.settle("Eru");
    c.send(b"! watch on\r\n# 7 1 0 500 # 8 1 0 500\r\n");
    let mut both = Vec::new();
    while both.len() < 40 {
        let l = c.line();
        if let Ok(s) = serde_json::from_str::<Value>(&l) {
            let (r, l) = (
                Client::motor(&s, "Eru")["value"].clone(),
                Client::motor(&s, "Elu")["value"].clone(),
            );
            assert_eq!(r, l, "the lids move together");
            both.push(r.as_f64().expect("value"));
            if both.last() == Some(&0.0) {
                break;
            }
        }
    }
    assert!(both.contains(&20.0) && both.contains(&60.0), "{both:?}");
    let (code, _) = a.terminate();
    assert_eq!(code, Some(0));
}

/// The replies to every kind of bad record, each followed by a good one,
/// are the session `tests/sessions/bad-records`; here, what the good
/// records beside bad ones did to the face, and the error count.
#[test]
fn records_beside_bad_ones_take_effect_and_errors_are_counted() {
    let a = Animator::start(&["--loop-ms", "20"]);
    let mut c = a.connect();
    let input = std::fs::read(common::root().join("tests/sessions/bad-records/input.txt"))
        .expect("the session's input");
    c.send(&input);
    let s = c.settle("Bll");
    assert_eq!(Client::motor(&s, "Bll")["value"], 70.0);
    assert_eq!(Client::motor(&s, "Blc")["value"], 18.0);
    let stats = c.ask("? stats");
    assert!(stats["errors"].as_u64().expect("errors") >= 10, "{stats}");
}

#[test]
fn queries_answer_with_json() {
    let a = Animator::start(&["--loop-ms", "20"]);
    let mut c = a.connect();
    let m = c.ask("? motors");
    let motors = m["motors"].as_array().expect("motors");
    assert_eq!(motors.len(), 21);
    let hh = motors.iter().find(|x| x["code"] == "Hh").expect("Hh");
    assert_eq!(
        (hh["min"].as_f64(), hh["max"].as_f64(), hh["unit"].as_str()),
        (Some(-40.0), Some(40.0), Some("degrees"))
    );
    let brl = motors.iter().find(|x| x["code"] == "Brl").expect("Brl");
    assert_eq!(
        (brl["cp"].as_u64(), brl["dir"].as_u64(), brl["max"].as_f64()),
        (Some(3), Some(1), Some(100.0))
    );
    let s = c.ask("? state");
    assert_eq!(s["loop_ms"], 20.0);
    assert!(s["frame"].as_u64().is_some() && s["late"].as_u64().is_some());
    let st = c.ask("? stats");
    for key in ["latency_ms", "jitter_ms", "render_ms"] {
        assert!(
            st[key]["p99"].is_number() || st[key]["samples"] == 0,
            "{key}: {st}"
        );
    }
    c.send(b"$ \"Hello world\"\r\n");
    let t = Instant::now();
    loop {
        if c.ask("? state")["speech"]["text"] == "Hello world" {
            break;
        }
        assert!(t.elapsed() < Duration::from_secs(5));
    }
}

#[test]
fn sixty_four_clients_at_once_and_the_next_is_refused() {
    let a = Animator::start(&["--loop-ms", "20"]);
    let mut clients: Vec<Client> = (0..64).map(|_| a.connect()).collect();
    for (i, c) in clients.iter_mut().enumerate() {
        c.send(format!("! ack on\r\n# Mb {} 0\r\n", i % 100).as_bytes());
    }
    for (i, c) in clients.iter_mut().enumerate() {
        assert_eq!(c.line(), "OK ack on", "client {i}");
        assert_eq!(
            c.line(),
            format!("OK Mb {} in 1 slice", i % 100),
            "client {i}"
        );
    }
    // The 65th, which does not claim the operator's slot, is told why
    // within a second.
    let mut extra = a.connect();
    let t = Instant::now();
    let refused = extra.line();
    assert!(
        refused.starts_with("ERR too many clients: 64 are connected"),
        "{refused}"
    );
    assert!(
        t.elapsed() < Duration::from_millis(1500),
        "{:?}",
        t.elapsed()
    );
    // The operator's console still gets in, as the 65th from this machine...
    let mut operator = a.connect();
    operator.send(b"! console\r\n? stats\r\n");
    assert_eq!(operator.line(), "OK console");
    let stats = operator.line();
    assert!(stats.contains("(operator)"), "{stats}");
    // ...but only one: the slot is taken.
    let mut second = a.connect();
    second.send(b"! console\r\n");
    let refused = second.line();
    assert!(refused.starts_with("ERR too many clients"), "{refused}");
    drop(operator);
    // One leaves; a newcomer is welcome again.
    drop(clients.pop());
    let t = Instant::now();
    loop {
        let mut c = a.connect();
        c.send(b"? state\r\n");
        let l = c.line();
        if l.starts_with('{') {
            break;
        }
        assert!(t.elapsed() < Duration::from_secs(5), "{l}");
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn misbehaving_clients_never_stall_the_loop_or_anyone_else() {
    let a = Animator::start(&["--loop-ms", "10"]);
    // One asks for a state line every loop and never reads one.
    let mut deaf = a.connect();
    deaf.send(b"! watch on\r\n");
    // One sends a byte now and then, never finishing its line.
    let mut slow = a.connect();
    // One vanishes in the middle of a line.
    {
        let mut gone = a.connect();
        gone.send(b"# 3 1 10");
    }
    let mut good = a.connect();
    let start = good.ask("? state")["frame"].as_u64().expect("frame");
    let t = Instant::now();
    let mut worst = Duration::ZERO;
    let mut n = 0;
    while t.elapsed() < Duration::from_secs(3) {
        slow.send(b"#");
        let q = Instant::now();
        let s = good.ask("? state");
        worst = worst.max(q.elapsed());
        assert!(s["frame"].as_u64().is_some());
        n += 1;
    }
    let end = good.ask("? state")["frame"].as_u64().expect("frame");
    // 3 s at 10 ms is 300 loops; the loop kept going.
    assert!(end - start >= 200, "only {} loops in 3 s", end - start);
    assert!(worst < Duration::from_millis(500), "a query took {worst:?}");
    assert!(n > 20, "{n} queries");
    let stats = good.ask("? stats");
    assert!(stats["dropped_replies"].is_u64(), "{stats}");
    drop(deaf);
    let (code, err) = a.terminate();
    assert_eq!(code, Some(0), "{err}");
}

#[test]
fn sigterm_closes_clients_and_exits_0() {
    let a = Animator::start(&["--loop-ms", "20"]);
    let mut c = a.connect();
    c.send(b"? state\r\n");
    assert!(c.line().starts_with('{'));
    let (code, err) = a.terminate();
    assert_eq!(code, Some(0), "{err}");
    // The connection was closed by the server.
    let mut buf = [0u8; 64];
    let n = c.stream.read(&mut buf).unwrap_or(0);
    assert_eq!(n, 0, "the server closed the connection");
}

/// The case: 20,000 random lines over 8 connections (records,
/// quotes, control and telnet bytes, invalid UTF-8), then a full house:
/// the animator still answers at once, and the 65th connection is told
/// why it is refused within a second.
#[test]
fn random_lines_then_a_full_house() {
    let a = Animator::start(&["--no-render", "--loop-ms", "20"]);
    const ALPHABET: &[u8] =
        b"#$?!+\" 0123456789.-abcdefgiklmnorstuwBEMHPrlumchv\t\x00\x03\x1b\xff\xfe\xc3";
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    let mut clients: Vec<Client> = (0..8).map(|_| a.connect()).collect();
    for k in 0..20_000 {
        let n = (next() % 60) as usize;
        let mut line: Vec<u8> = (0..n)
            .map(|_| ALPHABET[(next() % ALPHABET.len() as u64) as usize])
            .collect();
        line.extend_from_slice(b"\r\n");
        clients[k % 8].send(&line);
    }
    let mut probe = a.connect();
    let t = Instant::now();
    assert!(probe.ask("? state")["frame"].as_u64().is_some());
    assert!(
        t.elapsed() < Duration::from_millis(500),
        "{:?}",
        t.elapsed()
    );
    clients.extend((0..55).map(|_| a.connect()));
    let t = Instant::now();
    let mut extra = a.connect();
    let refused = extra.line();
    assert!(refused.starts_with("ERR too many clients"), "{refused}");
    assert!(
        t.elapsed() < Duration::from_millis(1500),
        "{:?}",
        t.elapsed()
    );
    assert!(!a.log().contains("panicked"), "{}", a.log());
    let (code, log) = a.terminate();
    assert_eq!(code, Some(0), "{log}");
}

/// SIGINT and SIGTERM stop the animator within a second in a bad state: a
/// loop time of seconds, a client flooding, one that never reads, one
/// stuck mid-line.
#[test]
fn signals_stop_it_within_a_second_in_any_state() {
    use std::io::Write as _;
    for signal in ["INT", "TERM"] {
        let a = Animator::start(&["--loop-ms", "5000"]);
        let mut flood = std::net::TcpStream::connect(&a.addr).expect("connects");
        flood
            .set_write_timeout(Some(Duration::from_millis(100)))
            .expect("timeout");
        let flooding = std::thread::spawn(move || {
            let chunk = "?stats ?state\n".repeat(300);
            while flood.write_all(chunk.as_bytes()).is_ok() {}
        });
        let mut deaf = a.connect();
        deaf.send(b"! watch on\r\n");
        let mut stuck = a.connect();
        stuck.send(b"# 3 1 1");
        std::thread::sleep(Duration::from_millis(1500));
        let (code, log, took) = a.signal(signal);
        assert_eq!(code, Some(0), "SIG{signal}: {log}");
        assert!(took < Duration::from_secs(1), "SIG{signal}: {took:?}");
        let _ = flooding.join();
    }
}

#[test]
fn a_real_telnet_session_in_tmux_moves_the_brow_and_speaks() {
    // The paper's manual test, with a DECtalk (the emulator on a pty).
    let unit = common::dectalk::Emulator::start(common::dectalk::Replies::Express, 300);
    let speech = format!("dectalk:{}", unit.path.display());
    let a = Animator::start(&["--loop-ms", "20", "--speech", &speech]);
    let session = format!("toonface-telnet-{}", std::process::id());
    let port = a.addr.rsplit(':').next().expect("port").to_string();
    let tmux = |args: &[&str]| {
        Command::new("tmux")
            .args(args)
            .output()
            .expect("tmux runs (apt-get install tmux)")
    };
    let out = tmux(&[
        "new-session",
        "-d",
        "-s",
        &session,
        "-x",
        "120",
        "-y",
        "30",
        &format!("telnet 127.0.0.1 {port}"),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let capture = || {
        String::from_utf8_lossy(&tmux(&["capture-pane", "-p", "-t", &session]).stdout).into_owned()
    };
    let t = Instant::now();
    while !capture().contains("Connected to") {
        assert!(t.elapsed() < Duration::from_secs(10), "{}", capture());
        std::thread::sleep(Duration::from_millis(50));
    }
    tmux(&["send-keys", "-t", &session, "! ack on", "Enter"]);
    tmux(&["send-keys", "-t", &session, "# 3 1 100 500", "Enter"]);
    tmux(&["send-keys", "-t", &session, "$ \"Hello world\"", "Enter"]);
    let t = Instant::now();
    while !capture().contains("OK speech") {
        assert!(t.elapsed() < Duration::from_secs(10), "{}", capture());
        std::thread::sleep(Duration::from_millis(50));
    }
    let screen = capture();
    assert!(screen.contains("OK Brl 100 in 25 slices"), "{screen}");
    let mut c = a.connect();
    let s = c.settle("Brl");
    assert_eq!(Client::motor(&s, "Brl")["value"], 100.0);
    assert_eq!(s["speech"]["text"], "Hello world");
    assert!(
        unit.wait_for(
            b"[:i r 1]Hello [:i r 2]world[:i r 3]\x0b",
            Duration::from_secs(3)
        ),
        "the unit was asked to say it"
    );
    tmux(&["kill-session", "-t", &session]);
}

fn actl_frames(png: &[u8]) -> u32 {
    let i = png
        .windows(4)
        .position(|w| w == b"acTL")
        .expect("an animated PNG");
    u32::from_be_bytes([png[i + 4], png[i + 5], png[i + 6], png[i + 7]])
}

#[test]
fn record_writes_the_same_animated_png_every_time() {
    let dir = std::env::temp_dir().join(format!("toonface-record-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let script = dir.join("blink.txt");
    std::fs::write(&script, "// blink, raise a brow, smile\nat 0s # 3 1 100 200\nat 100ms # Eru 0 100 # Elu 0 100\nat 300ms # Eru 100 100 # Elu 100 100\nat 500ms @ happy 100 300\nend 1s\n").expect("script");
    let mut outputs = Vec::new();
    // Idle behaviour is on, with the same seed each time unless told.
    let runs: [(&str, &[&str]); 4] = [
        ("a.png", &[]),
        ("b.png", &[]),
        ("c.png", &["--seed", "7"]),
        ("d.png", &["--idle", "off"]),
    ];
    for (name, extra) in runs {
        let out = dir.join(name);
        let o = common::bin::toonface()
            .args([
                "record",
                "--script",
                script.to_str().expect("utf8"),
                "--out",
                out.to_str().expect("utf8"),
                "--loop-ms",
                "50",
                "--size",
                "160x120",
            ])
            .args(extra)
            .output()
            .expect("runs");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        outputs.push(std::fs::read(&out).expect("written"));
    }
    assert_eq!(outputs[0], outputs[1], "deterministic");
    assert_ne!(outputs[0], outputs[2], "another seed, other idle motion");
    // With idle off, only the @ record moves anything after 0.4 s.
    let still = apng_frames(&outputs[3]);
    assert_eq!(still[8], still[9], "nothing moves before the @ record");
    assert_ne!(still[9], still[19], "the smile of the @ record shows");
    assert_eq!(actl_frames(&outputs[0]), 20, "1 s at 50 ms per frame");
    // A bad script names file:line:col.
    std::fs::write(&script, "at 0s # 3 1 100 200\nat later # 3 1 0 0\n").expect("script");
    let o = common::bin::toonface()
        .args([
            "record",
            "--script",
            script.to_str().expect("utf8"),
            "--out",
            "/dev/null",
        ])
        .output()
        .expect("runs");
    assert_eq!(o.status.code(), Some(1));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("blink.txt:2:4: expected a time"), "{e}");
}

/// Every frame of an APNG, as RGBA.
fn apng_frames(bytes: &[u8]) -> Vec<Vec<u8>> {
    let mut dec = png::Decoder::new(std::io::Cursor::new(bytes));
    dec.set_transformations(png::Transformations::EXPAND);
    let mut reader = dec.read_info().expect("PNG");
    let n = reader
        .info()
        .animation_control()
        .map(|a| a.num_frames)
        .unwrap_or(1);
    let mut frames = Vec::new();
    for _ in 0..n {
        let mut buf = vec![0; reader.output_buffer_size().expect("size")];
        let info = reader.next_frame(&mut buf).expect("frame");
        buf.truncate(info.buffer_size());
        frames.push(buf);
    }
    frames
}

/// The README's animation is a golden test of `record`: its frames match
/// `tests/images/demo.png` within the golden tolerance (mean channel
/// difference < 0.5, at most 0.1 % of pixels off by more than 24).
/// Re-bless with TOONFACE_BLESS=1.
#[test]
fn the_readme_animation_is_what_record_makes() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let reference = root.join("tests/images/demo.png");
    let out = std::env::temp_dir().join(format!("toonface-demo-{}.png", std::process::id()));
    let o = common::bin::toonface()
        .args([
            "record",
            "--script",
            "tools/demo.script",
            "--out",
            out.to_str().expect("utf8"),
            "--loop-ms",
            "80",
            "--size",
            "200x200",
        ])
        .current_dir(root)
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let actual = std::fs::read(&out).expect("written");
    if std::env::var("TOONFACE_BLESS").is_ok_and(|v| v == "1") {
        std::fs::write(&reference, &actual).expect("bless");
        return;
    }
    let want = apng_frames(&std::fs::read(&reference).expect("tests/images/demo.png"));
    let got = apng_frames(&actual);
    assert_eq!(want.len(), got.len(), "frame count");
    assert_eq!(got.len(), 45, "3.6 s at 80 ms");
    for (i, (a, b)) in want.iter().zip(&got).enumerate() {
        let (mut sum, mut bad) = (0u64, 0usize);
        for (p, q) in a.chunks_exact(4).zip(b.chunks_exact(4)) {
            let worst = (0..3).map(|c| p[c].abs_diff(q[c])).max().unwrap_or(0);
            sum += (0..3).map(|c| p[c].abs_diff(q[c]) as u64).sum::<u64>();
            bad += (worst > 24) as usize;
        }
        let pixels = a.len() / 4;
        let mean = sum as f64 / (pixels * 3) as f64;
        if mean >= 0.5 || bad > pixels / 1000 {
            std::fs::write(root.join("tests/images/demo-actual.png"), &actual)
                .expect("write actual");
            panic!("frame {i}: mean {mean:.3}, {bad} bad pixels; see tests/images/demo-actual.png");
        }
    }
}

/// A web page posting to the port gets an error, and its body never runs.
#[test]
fn an_http_request_is_refused_and_runs_nothing() {
    let a = Animator::start(&["--loop-ms", "20"]);
    let mut web = a.connect();
    web.send(b"POST / HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n# 3 1 100 0 # 4 1 100 0\r\n");
    assert_eq!(web.line(), "ERR this is not an HTTP server; closing");
    let mut c = a.connect();
    let s = c.settle("Brl");
    let rest = toonface::Face::default_face().rest();
    let value = |code: &str| Client::motor(&s, code)["value"].as_f64().map(|v| v as f32);
    assert_eq!(
        value("Brl"),
        Some(rest.get(toonface::Motor::Brl)),
        "the body did not run"
    );
    assert_eq!(value("Blm"), Some(rest.get(toonface::Motor::Blm)));
}

/// `toonface run | head -1`: the reader goes away; stopping later must not
/// panic on the closed stdout.
#[test]
fn a_closed_stdout_is_no_panic() {
    use std::io::BufRead as _;
    let mut child = common::bin::toonface()
        .args(["run", "--headless", "--no-render", "--port", "0"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("runs");
    let mut first = String::new();
    std::io::BufReader::new(child.stdout.take().expect("stdout"))
        .read_line(&mut first)
        .expect("a line");
    assert!(first.starts_with("listening on"), "{first}");
    // The BufReader (and with it the pipe) is gone now.
    std::thread::sleep(Duration::from_millis(200));
    Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .expect("kill");
    let out = child.wait_with_output().expect("exits");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success() && !stderr.contains("panicked"),
        "{stderr}"
    );
}

/// Resident memory of process `pid`, in MiB.
fn rss_mib(pid: u32) -> f64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).expect("/proc status");
    let kb: f64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmRSS");
    kb / 1024.0
}

/// The flood: one client sends `?stats` as fast as the socket takes
/// it, for 3 s, and never reads. The engine's own counters show the loop
/// kept its frames, another client's records reached their frames within
/// a loop plus 50 ms, and its queries were answered as fast.
#[test]
fn a_query_flood_from_one_client_costs_the_others_nothing() {
    use std::io::Write as _;
    let loop_ms = 20.0;
    let a = Animator::start(&["--loop-ms", "20"]);
    let mut b = a.connect();
    b.send(b"! ack on\r\n");
    assert_eq!(b.line(), "OK ack on");
    let before = b.ask("? stats");
    let (t0, rss0) = (Instant::now(), rss_mib(a.child.id()));
    let flood = {
        let mut s = std::net::TcpStream::connect(&a.addr).expect("connects");
        // Once the socket is full, TCP holds the sender back: a write that
        // waits this long ends the flood.
        s.set_write_timeout(Some(Duration::from_millis(200)))
            .expect("timeout");
        std::thread::spawn(move || {
            let chunk = "?stats\n".repeat(600);
            let mut sent = 0usize;
            while t0.elapsed() < Duration::from_secs(3) {
                if s.write_all(chunk.as_bytes()).is_err() {
                    break;
                }
                sent += 600;
            }
            sent
        })
    };
    let (mut worst, mut k) = (Duration::ZERO, 0);
    while t0.elapsed() < Duration::from_secs(3) {
        b.send(format!("# Brl {} 0\r\n", k % 100).as_bytes());
        assert_eq!(b.line(), format!("OK Brl {} in 1 slice", k % 100));
        let t = Instant::now();
        let s = b.ask("? state");
        worst = worst.max(t.elapsed());
        assert!(s["frame"].as_u64().is_some());
        k += 1;
        std::thread::sleep(Duration::from_millis(30));
    }
    let after = b.ask("? stats");
    let wall_ms = t0.elapsed().as_secs_f64() * 1000.0;
    let rss1 = rss_mib(a.child.id());
    let sent = flood.join().expect("flood thread");
    let frames = after["frame"].as_u64().unwrap() - before["frame"].as_u64().unwrap();
    let expected = wall_ms / loop_ms;
    let latency_max = after["latency_ms"]["max"].as_f64().unwrap();
    eprintln!(
        "flood of {sent} queries: {frames} frames of {expected:.0} ({:.1} %), record latency max {latency_max} ms, worst query {worst:?}, RSS {rss0:.1} -> {rss1:.1} MiB",
        100.0 * frames as f64 / expected
    );
    assert!(sent > 10_000, "the flood flooded: {sent}");
    assert!(
        frames as f64 >= 0.95 * expected,
        "{frames} frames in {wall_ms:.0} ms"
    );
    assert!(
        latency_max <= loop_ms + 50.0,
        "record to frame: {latency_max} ms"
    );
    assert!(
        worst <= Duration::from_millis(70),
        "another client's query: {worst:?}"
    );
    assert!(rss1 - rss0 < 64.0, "RSS {rss0:.1} -> {rss1:.1} MiB");
}

fn token_file(secret: &str) -> std::path::PathBuf {
    let p = std::env::temp_dir().join(format!(
        "toonface-token-{}-{}",
        std::process::id(),
        secret.len()
    ));
    std::fs::write(&p, format!("{secret}\n")).expect("token file");
    p
}

/// Off loopback the animator needs a token (or an explicit --no-auth);
/// with one, a client's first line must be `! auth SECRET`.
#[test]
fn a_token_guards_the_port_and_a_lan_bind_needs_one() {
    let out = common::bin::run(&[
        "run",
        "--headless",
        "--no-render",
        "--bind",
        "0.0.0.0",
        "--port",
        "0",
    ]);
    assert!(!out.status.success());
    let err = common::bin::text(&out.stderr);
    assert!(
        err.contains("accepts other machines: give --token FILE"),
        "{err}"
    );

    let open = Animator::start(&["--no-render", "--bind", "0.0.0.0", "--no-auth"]);
    let port = open.addr.rsplit(':').next().expect("port").to_string();
    let mut c = Client::new(
        std::net::TcpStream::connect(("127.0.0.1", port.parse::<u16>().unwrap()))
            .expect("connects"),
    );
    assert!(
        c.ask("? state")["frame"].as_u64().is_some(),
        "--no-auth serves"
    );
    drop(open);

    let token = token_file("open sesame");
    let a = Animator::start(&["--no-render", "--token", token.to_str().unwrap()]);
    let rest = toonface::Face::default_face()
        .rest()
        .get(toonface::Motor::Brl) as f64;
    // No auth line: closed, and the record did not run.
    let mut bare = a.connect();
    bare.send(b"# Brl 100 0\r\n");
    assert_eq!(
        bare.line(),
        "ERR this animator needs `! auth SECRET` as the first line; closing"
    );
    assert_eq!(bare.line(), "", "closed");
    // A wrong secret: the same.
    let mut wrong = a.connect();
    wrong.send(b"! auth open sesam\r\n# Brl 100 0\r\n");
    assert_eq!(wrong.line(), "ERR auth: wrong secret; closing");
    assert_eq!(wrong.line(), "", "closed");
    // The secret: in, and everything works.
    let mut good = a.connect();
    good.send(b"! auth open sesame\r\n! ack on\r\n");
    assert_eq!(good.line(), "OK auth");
    assert_eq!(good.line(), "OK ack on");
    let s = good.settle("Brl");
    let brl = Client::motor(&s, "Brl")["value"].as_f64().unwrap();
    assert!((brl - rest).abs() < 1e-3, "nothing ran before: {brl}");
    good.send(b"# Brl 100 0\r\n");
    assert_eq!(good.line(), "OK Brl 100 in 1 slice");
    let log = a.log();
    assert!(
        !log.contains("open sesame"),
        "the secret is never logged: {log}"
    );
    let _ = std::fs::remove_file(token);
}

/// `? frame` renders the face as it is now, on demand, into one line.
#[test]
fn a_frame_is_rendered_on_demand_as_one_line() {
    use base64::Engine as _;
    use toonface::render::Image;
    let a = Animator::start(&["--loop-ms", "20"]);
    let mut c = a.connect();
    let frame = |c: &mut Client, q: &str| -> Image {
        c.send(format!("{q}\r\n").as_bytes());
        let line = c.line();
        let mut words = line.splitn(3, ' ');
        assert_eq!(
            words.next(),
            Some("FRAME"),
            "{}",
            &line[..line.len().min(80)]
        );
        let size = words.next().expect("a size").to_string();
        let png = base64::engine::general_purpose::STANDARD
            .decode(words.next().expect("base64").trim_end())
            .expect("base64");
        let image = Image::from_png(&png).expect("a PNG");
        assert_eq!(size, format!("{}x{}", image.width, image.height));
        image
    };
    let rest = frame(&mut c, "? frame");
    assert_eq!((rest.width, rest.height), (160, 120));
    // The same pixels as the renderer draws for the rest pose.
    let face = common::load("faces/default.tfo");
    let mut r = common::renderer(toonface::render::RenderOptions::default().background);
    let expected = r
        .render(&common::pose(&face, &[], 160, 120))
        .expect("renders");
    let d = common::diff(&expected, &rest);
    assert!(d.mean < 0.5 && d.bad_pixels <= d.pixels / 1000, "{d:?}");
    // At another size, and after a move.
    c.send(b"# Mb 100 0\r\n");
    c.settle("Mb");
    let open = frame(&mut c, "? frame 320x240");
    assert_eq!((open.width, open.height), (320, 240));
    let small = frame(&mut c, "? frame");
    assert!(
        common::diff(&rest, &small).bad_pixels > 50,
        "the mouth opened"
    );
    // A bad size is an error, and the connection carries on.
    c.send(b"? frame 0x10\r\n");
    assert!(c.line().starts_with("ERR"), "a bad size");
    assert_eq!(c.ask("? state")["loop_ms"], 20.0);
}
