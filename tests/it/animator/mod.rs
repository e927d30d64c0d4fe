//! The Animator over real sockets on 127.0.0.1: the paper's examples, every
//! error case, telnet in tmux, 64 clients, clients that misbehave, signals,
//! and `record`.

mod guard;
mod record;

use crate::common;

use std::io::Read;
use std::process::Command;
use std::time::{Duration, Instant};

use crate::common::net::{Animator, Client};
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

/// Hostile clients: 20,000 random lines over 8 connections (records,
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
    let port = a.addr.rsplit(':').next().expect("port").to_string();
    let telnet = format!("telnet 127.0.0.1 {port}");
    let session = crate::common::tmux::Tmux::start("toonface-telnet", (120, 30), &[&telnet]);
    let capture = || session.screen();
    let t = Instant::now();
    while !capture().contains("Connected to") {
        assert!(t.elapsed() < Duration::from_secs(10), "{}", capture());
        std::thread::sleep(Duration::from_millis(50));
    }
    session.keys(&["! ack on", "Enter"]);
    session.keys(&["# 3 1 100 500", "Enter"]);
    session.keys(&["$ \"Hello world\"", "Enter"]);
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
}

/// The field names of a JSON value, nested objects' as `outer.inner`, an
/// array's from its first element as `outer[].inner`.
fn fields(v: &Value, at: &str, out: &mut Vec<String>) {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                let name = if at.is_empty() {
                    k.clone()
                } else {
                    format!("{at}.{k}")
                };
                out.push(name.clone());
                fields(x, &name, out);
            }
        }
        Value::Array(a) => {
            if let Some(first) = a.first() {
                fields(first, &format!("{at}[]"), out);
            }
        }
        _ => {}
    }
}

/// The README's `? state` sample has the fields a live animator sends, no
/// more and no fewer, so the README cannot fall behind.
#[test]
fn the_readmes_state_sample_is_current() {
    let readme = std::fs::read_to_string(common::root().join("README.md")).expect("README");
    let session = readme
        .split("$ nc 127.0.0.1 4050\n")
        .nth(1)
        .expect("the netcat session");
    let sample = session
        .lines()
        .skip_while(|l| *l != "? state")
        .nth(1)
        .expect("the line after ? state");
    let sample: Value = serde_json::from_str(sample).expect("the sample is JSON");
    let a = Animator::start(&[]);
    let mut c = a.connect();
    let live = c.ask("? state");
    let (mut want, mut got) = (Vec::new(), Vec::new());
    fields(&live, "", &mut want);
    fields(&sample, "", &mut got);
    want.sort();
    got.sort();
    assert_eq!(got, want, "README.md's ? state sample against a live one");
}

/// The quick start's line that fetches a frame from a headless animator
/// works word for word (with the test animator's port).
#[test]
fn the_quick_starts_frame_line_makes_a_png() {
    let readme = std::fs::read_to_string(common::root().join("README.md")).expect("README");
    let line = readme
        .lines()
        .find(|l| l.starts_with("echo '? frame"))
        .expect("the frame line");
    let a = Animator::start(&[]);
    let port = a.addr.rsplit(':').next().expect("port");
    let dir = std::env::temp_dir().join(format!("toonface-quick-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let out = Command::new("bash")
        .args(["-c", &line.replace("4050", port)])
        .current_dir(&dir)
        .output()
        .expect("bash");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let png = std::fs::read(dir.join("face.png")).expect("face.png");
    let decoder = png::Decoder::new(std::io::Cursor::new(png));
    let info = decoder.read_info().expect("a PNG").info().clone();
    assert_eq!((info.width, info.height), (400, 400));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--no-render` makes no renderer at start: the first `? frame` makes
/// one (a frame), and where none can be made it answers with why.
#[test]
fn no_render_makes_the_renderer_at_the_first_frame_or_says_why_not() {
    let a = Animator::start(&["--no-render"]);
    let mut c = a.connect();
    c.send(b"? frame 8x8\r\n");
    assert!(c.line().starts_with("FRAME 8x8 "), "{}", a.log());
    drop(c);
    drop(a);
    let mut child = common::bin::toonface()
        .args(["run", "--headless", "--no-render", "--port", "0"])
        .env("VK_DRIVER_FILES", "/nonexistent/none.json")
        .env("VK_ICD_FILENAMES", "/nonexistent/none.json")
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("runs");
    let mut out = std::io::BufReader::new(child.stdout.take().expect("stdout"));
    let addr = common::harness::listening_address(&mut out).expect("listens without Vulkan");
    let mut c = Client::new(std::net::TcpStream::connect(&addr).expect("connects"));
    c.send(b"? frame 8x8\r\n");
    let reply = c.line();
    assert!(
        reply.starts_with("ERR") && reply.contains("no renderer"),
        "{reply}"
    );
    assert!(
        c.ask("? state")["frame"].as_u64().is_some(),
        "it carries on"
    );
    let _ = child.kill();
    let _ = child.wait();
}

/// The README's ten-line Python client, word for word (with the test
/// animator's port): it prints the lids open.
#[test]
fn the_readmes_python_client_sees_the_lids_open() {
    let readme = std::fs::read_to_string(common::root().join("README.md")).expect("README");
    let client = readme
        .split("A ten-line Python client")
        .nth(1)
        .and_then(|r| r.split("```python\n").nth(1))
        .and_then(|r| r.split("```").next())
        .expect("the client");
    let a = Animator::start(&[]);
    let port = a.addr.rsplit(':').next().expect("port");
    let out = Command::new("/usr/bin/python3")
        .args(["-c", &client.replace("4050", port)])
        .output()
        .expect("python3 runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        String::from_utf8_lossy(&out.stdout).trim(),
        "{'Eru': 100.0, 'Elu': 100.0}"
    );
}
