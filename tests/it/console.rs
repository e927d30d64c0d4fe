//! The terminal console: drawn into ratatui's TestBackend and compared with
//! snapshots, and end to end in a real terminal (tmux) against a running
//! Animator.

use crate::common;

use std::process::Command;
use std::time::{Duration, Instant};

use crate::common::net::{Animator, Client};
use crate::common::tmux::Tmux;

use ratatui::Terminal;
use ratatui::backend::TestBackend;
use toonface::console::app::{App, Key, KeyCode, Link};
use toonface::console::ui;

const MOTORS: &str = r#"{"face":"default","title":"Default","motors":[{"code":"Brm","cp":1,"dir":1,"name":"brow right medial","unit":"percent","min":0,"max":100,"rest":40},{"code":"Brc","cp":2,"dir":1,"name":"brow right central","unit":"percent","min":0,"max":100,"rest":46.7},{"code":"Brl","cp":3,"dir":1,"name":"brow right lateral","unit":"percent","min":0,"max":100,"rest":43.3},{"code":"Mb","cp":12,"dir":1,"name":"mouth bottom","unit":"percent","min":0,"max":100,"rest":60},{"code":"Hh","cp":17,"dir":0,"name":"head turn","unit":"degrees","min":-40,"max":40,"rest":0}]}"#;
const STATE: &str = r#"{"expressions":[{"name":"happy","intensity":40,"target":80}],"frame":1200,"loop_ms":16.667,"late":2,"clients":3,"speech":{"speaking":true,"text":"Hello world","word":"world"},"motors":[{"code":"Brm","cp":1,"dir":1,"value":40,"target":40,"pending":0},{"code":"Brl","cp":3,"dir":1,"value":62.5,"target":100,"pending":9},{"code":"Mb","cp":12,"dir":1,"layers":{"speech":-10},"value":35,"target":20,"pending":30},{"code":"Hh","cp":17,"dir":0,"value":-12,"target":-30,"pending":4}]}"#;

fn sample() -> App {
    let mut app = App::new("127.0.0.1:4050");
    app.link = Link::Connected;
    let t = Instant::now();
    app.on_line(MOTORS, t);
    app.on_line(
        r#"{"expressions":[{"name":"happy","units":"6C+12"},{"name":"sad","units":"1+4B+15"}],"face":"default","title":"Default","units":[]}"#,
        t,
    );
    app.on_line(STATE, t);
    app.on_line(
        r#"{"records":12,"clients":3,"peers":["127.0.0.1:50214","127.0.0.1:50230","10.0.0.7:41002"]}"#,
        t,
    );
    app.on_line("OK Brl 100 in 30 slices", t);
    app.on_line(
        "ERR col 3: unknown control point 18; control points are 1 to 17",
        t,
    );
    app
}

fn render(app: &App, w: u16, h: u16) -> String {
    let mut t = Terminal::new(TestBackend::new(w, h)).expect("terminal");
    t.draw(|f| {
        ui::draw(f, app);
    })
    .expect("draws");
    let buf = t.backend().buffer().clone();
    let mut out = String::new();
    for y in 0..h {
        let line: String = (0..w).map(|x| buf[(x, y)].symbol().to_string()).collect();
        out.push_str(line.trim_end());
        out.push('\n');
    }
    out
}

/// Compares with `tests/console/<name>.txt`; `TOONFACE_BLESS=1` rewrites it.
fn snapshot(name: &str, actual: &str) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/console")
        .join(format!("{name}.txt"));
    if std::env::var("TOONFACE_BLESS").is_ok_and(|v| v == "1") {
        std::fs::create_dir_all(path.parent().expect("dir")).expect("mkdir");
        std::fs::write(&path, actual).expect("bless");
        return;
    }
    let expected = std::fs::read_to_string(&path).unwrap_or_else(|_| {
        panic!(
            "{} missing; bless with TOONFACE_BLESS=1 after checking:\n{actual}",
            path.display()
        )
    });
    if expected != actual {
        let actual_path = path.with_extension("actual.txt");
        std::fs::write(&actual_path, actual).expect("write actual");
        panic!(
            "{name}: the screen differs from {}; see {}",
            path.display(),
            actual_path.display()
        );
    }
}

#[test]
fn the_screen_as_a_function_of_state() {
    let app = sample();
    let screen = render(&app, 120, 40);
    // Independent of the snapshot: what must be on it.
    assert!(
        screen.contains("connected  face \"default\"  frame 1200  loop 16.67 ms  late 2"),
        "{screen}"
    );
    assert!(screen.contains("clients 3"));
    assert!(screen.contains("speaking: Hello world") && screen.contains("word: world"));
    assert!(screen.contains("▶ Brm"), "the first motor is selected");
    assert!(
        screen.contains("▮▮▮▮▮▮▮▮▮ 9"),
        "Brl's queue of 9 slices:\n{screen}"
    );
    assert!(screen.contains("ERR col 3"));
    assert!(screen.contains("q quit"));
    assert!(
        screen.contains(" 1 happy 80% "),
        "the expression keys:\n{screen}"
    );
    assert!(screen.contains(" 2 sad "));
    assert!(
        screen.contains("Clients (3)") && screen.contains("10.0.0.7:41002"),
        "{screen}"
    );
    snapshot("connected", &screen);
}

#[test]
fn a_lost_connection_and_the_command_line_are_shown() {
    let mut app = sample();
    app.link = Link::Lost("Connection refused (os error 111)".into());
    app.handle_key(Key::new(KeyCode::Tab));
    for c in "# 3 1 100 500".chars() {
        app.handle_key(Key::new(KeyCode::Char(c)));
    }
    let screen = render(&app, 100, 36);
    assert!(
        screen.contains("connection lost (Connection refused (os error 111)); retrying"),
        "{screen}"
    );
    assert!(screen.contains("> # 3 1 100 500"));
    assert!(screen.contains("Enter sends"));
    snapshot("lost-and-typing", &screen);
}

#[test]
fn a_small_terminal_does_not_panic_and_says_what_it_needs() {
    let app = sample();
    for (w, h) in [(20, 5), (60, 20), (1, 1), (59, 30), (200, 15)] {
        let screen = render(&app, w, h);
        if w < ui::MIN_WIDTH || h < ui::MIN_HEIGHT {
            let flat = screen.split_whitespace().collect::<Vec<_>>().join(" ");
            assert!(
                w < 20 || flat.contains("needs at least 60×16"),
                "{w}x{h}:\n{screen}"
            );
        }
    }
}

/// The rows of the motor list that show a motor, and which one has the
/// marker.
fn motor_rows(screen: &str) -> (Vec<&str>, Option<&str>) {
    let codes = toonface::console::app::display_order();
    let rows: Vec<&str> = screen
        .lines()
        .filter(|l| codes.iter().any(|c| l.contains(&format!(" {} ", c.code()))))
        .collect();
    let marked = rows.iter().copied().find(|l| l.contains('▶'));
    (rows, marked)
}

/// At 80×24 (a default ssh terminal), 100×30 and 160×48, every motor can be
/// reached: the list scrolls with the selection and says where it is, and
/// the log has whole lines.
#[test]
fn every_motor_is_reachable_at_80x24_100x30_and_160x48() {
    for (w, h) in [(80u16, 24u16), (100, 30), (160, 48)] {
        let mut app = sample();
        let first = render(&app, w, h);
        snapshot(&format!("size-{w}x{h}"), &first);
        for line in first.lines() {
            assert!(
                line.chars().count() <= w as usize,
                "{w}x{h}: a line too long"
            );
        }
        let order = toonface::console::app::display_order();
        for (i, code) in order.iter().enumerate() {
            let screen = render(&app, w, h);
            let (_, marked) = motor_rows(&screen);
            let marked = marked.unwrap_or_else(|| panic!("{w}x{h}: no ▶ on {code}:\n{screen}"));
            assert!(
                marked.contains(&format!(" {} ", code.code())),
                "{w}x{h}: {code}:\n{screen}"
            );
            assert!(
                screen.contains(&format!("Motors {}/{}", i + 1, order.len())),
                "{w}x{h}: where it is:\n{screen}"
            );
            app.handle_key(Key::new(KeyCode::Down));
        }
        // The error line is whole, wrapped if need be.
        let flat: String = render(&app, w, h)
            .lines()
            .map(|l| l.trim_matches(['│', ' ']))
            .collect::<Vec<_>>()
            .join(" ");
        assert!(
            flat.contains("control points are 1 to 17")
                || !matches!(app.pane, toonface::console::app::Pane::Log),
            "{w}x{h}: the whole error:\n{}",
            render(&app, w, h)
        );
    }
}

/// Waits for a screen of the console's (15 s at most).
fn wait_screen(term: &Tmux, what: &str, pred: impl Fn(&str) -> bool) -> String {
    term.wait_for(what, Duration::from_secs(15), pred)
}

fn brl_line(screen: &str) -> String {
    // The motor's row (the list's title names the selected motor too).
    screen
        .lines()
        .find(|l| l.contains(" Brl  "))
        .unwrap_or("")
        .to_string()
}

#[test]
fn in_tmux_the_console_moves_a_motor_and_shows_its_queue_draining() {
    let a = Animator::start(&["--no-render", "--loop-ms", "20"]);
    let cmd = format!("{} console {}", common::bin::PATH, a.addr);
    let session = Tmux::start("toonface-console", (120, 40), &[&cmd]);
    wait_screen(&session, "the console to connect", |s| {
        s.contains("connected  face \"default\"")
    });
    let mut c = a.connect();

    // Pick Brl (two down) and send it to its max with the keyboard.
    session.keys(&["Down", "Down", "]"]);
    let t = Instant::now();
    loop {
        let s = c.ask("? state");
        if Client::motor(&s, "Brl")["target"] == 100.0 {
            break;
        }
        assert!(
            t.elapsed() < Duration::from_secs(5),
            "Brl never targeted 100: {}",
            session.screen()
        );
    }
    c.settle("Brl");

    // A slow command typed on the command line: its queue appears...
    session.keys(&["Tab", "# 3 1 0 2000", "Enter"]);
    // The queue on screen is the typed command's: it heads for 0.
    let s = wait_screen(&session, "Brl's queue", |s| {
        s.contains("> # 3 1 0 2000")
            && brl_line(s).contains('▮')
            && brl_line(s).contains("   0.0  ▮")
    });
    assert!(s.contains("> # 3 1 0 2000"), "{s}");
    let queued = c.ask("? state");
    assert!(
        Client::motor(&queued, "Brl")["pending"]
            .as_u64()
            .unwrap_or(0)
            > 0
    );
    // ...and drains.
    let s = wait_screen(&session, "the queue to drain", |s| {
        let l = brl_line(s);
        !l.contains('▮') && l.contains("0.0    0.0")
    });
    assert!(brl_line(&s).contains("▶ Brl"), "{s}");
    let done = c.settle("Brl");
    assert_eq!(Client::motor(&done, "Brl")["value"], 0.0);

    // Key 1 puts the first expression (happy) on; @ opens the command
    // line with an @ already typed.
    // (Escape alone: an escape followed at once by a key reads as Alt.)
    session.keys(&["Escape"]);
    std::thread::sleep(Duration::from_millis(300));
    session.keys(&["1"]);
    let t = Instant::now();
    while c.ask("? state")["expressions"][0]["name"] != "happy" {
        assert!(t.elapsed() < Duration::from_secs(5), "{}", session.screen());
    }
    wait_screen(&session, "the key lit", |s| s.contains(" 1 happy 100% "));
    session.keys(&["@", " sad 50 0", "Enter"]);
    let t = Instant::now();
    while c.ask("? state")["expressions"][1]["name"] != "sad" {
        assert!(t.elapsed() < Duration::from_secs(5), "{}", session.screen());
    }

    // A resize redraws; q quits and restores the terminal.
    session.resize(100, 30);
    wait_screen(&session, "a redraw at 100 columns", |s| {
        s.lines().any(|l| l.chars().count() == 100) && !s.lines().any(|l| l.chars().count() > 100)
    });
    session.keys(&["Escape", "q"]);
}

/// In a real 80×24 terminal (a default ssh window): every motor is
/// reached, the head's too, and five quick nudges are five steps.
#[test]
fn in_an_80x24_tmux_every_motor_is_reached_and_quick_nudges_add_up() {
    let a = Animator::start(&["--no-render", "--loop-ms", "20"]);
    let cmd = format!("{} console {}", common::bin::PATH, a.addr);
    let session = Tmux::start("toonface-console-80x24", (80, 24), &[&cmd]);
    wait_screen(&session, "the console to connect", |s| {
        s.contains("connected  face \"default\"") && s.contains("brow right")
    });
    session.keys(&["Down"; 20]);
    let s = wait_screen(&session, "the last motor", |s| s.contains("Motors 21/21"));
    assert!(
        s.lines().any(|l| l.contains("▶ Hv")),
        "the head's vertical motor is on screen and marked:\n{s}"
    );
    for line in s.lines() {
        assert!(line.chars().count() <= 80, "{line}");
    }
    // Up to the head's turn; five quick presses right.
    session.keys(&["Up", "Right", "Right", "Right", "Right", "Right"]);
    let mut c = a.connect();
    let motors = c.ask("? motors");
    let hh = motors["motors"]
        .as_array()
        .and_then(|m| m.iter().find(|m| m["code"] == "Hh"))
        .cloned()
        .expect("Hh");
    let f = |k: &str| hh[k].as_f64().expect(k);
    let want = f("rest") + 5.0 * (f("max") - f("min")) / 50.0;
    let t = Instant::now();
    let target = loop {
        let state = c.ask("? state");
        let hh = state["motors"]
            .as_array()
            .and_then(|m| m.iter().find(|m| m["code"] == "Hh"))
            .map(|m| m["target"].as_f64().unwrap_or(0.0))
            .unwrap_or(0.0);
        if (hh - want).abs() < 0.01 || t.elapsed() > Duration::from_secs(10) {
            break hh;
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    // A fiftieth of the head's range, five times.
    assert!(
        (target - want).abs() < 0.01,
        "five steps: {target}, not {want}"
    );
    let _ = session.screen();
}

#[test]
fn the_console_shows_a_lost_animator_and_reconnects() {
    let a = Animator::start(&["--no-render", "--loop-ms", "20"]);
    let addr = a.addr.clone();
    let cmd = format!("{} console {addr}", common::bin::PATH);
    let session = Tmux::start("toonface-console-lost", (120, 40), &[&cmd]);
    wait_screen(&session, "connected", |s| s.contains("connected  face"));
    let (code, _) = a.terminate();
    assert_eq!(code, Some(0));
    wait_screen(&session, "the lost connection", |s| {
        s.contains("connection lost")
    });
    // Nothing listens there now: the log says so, and what to start.
    wait_screen(&session, "not listening", |s| {
        s.contains("nothing is listening on")
    });
    // A new animator on the same port: the console finds it again.
    let port = addr.rsplit(':').next().expect("port").to_string();
    let b = Animator::start(&["--no-render", "--loop-ms", "20", "--port", &port]);
    wait_screen(&session, "reconnected", |s| s.contains("connected  face"));
    drop(b);
}

#[test]
fn run_console_in_process_quits_cleanly_with_q_and_on_sigterm() {
    for how in ["q", "sigterm"] {
        let marker = std::env::temp_dir().join(format!(
            "toonface-run-console-{how}-{}.pid",
            std::process::id()
        ));
        let _ = std::fs::remove_file(&marker);
        let cmd = format!(
            "{} run --headless --no-render --console --port 0 --loop-ms 20 & echo $! > {}; wait $!; echo EXIT=$?; sleep 30",
            common::bin::PATH,
            marker.display()
        );
        let name = format!("toonface-run-console-{how}");
        let session = Tmux::start(&name, (120, 40), &["bash", "-c", &cmd]);
        wait_screen(&session, "the in-process console", |s| {
            s.contains("connected  face")
        });
        match how {
            "q" => {
                session.keys(&["q"]);
            }
            _ => {
                let pid = std::fs::read_to_string(&marker)
                    .expect("pid")
                    .trim()
                    .to_string();
                Command::new("kill")
                    .args(["-TERM", &pid])
                    .status()
                    .expect("kill");
            }
        }
        let s = wait_screen(&session, "a clean exit", |s| s.contains("EXIT="));
        assert!(s.contains("EXIT=0"), "{how}: {s}");
        assert!(
            s.contains("stopped after"),
            "{how}: the terminal is back to normal text:\n{s}"
        );
        assert!(
            !s.contains("Motors —"),
            "{how}: the console's screen is gone:\n{s}"
        );
    }
}

/// The console against a fake server that sends what no animator would:
/// a motor whose min is above its max, huge numbers, control bytes and an
/// escape sequence, bytes that are not UTF-8, JSON that is not a reply,
/// and then a line that never ends. The console keeps drawing, its keys
/// still work, it drops the connection past its line bound and dials
/// again, and it quits cleanly.
#[test]
fn the_console_survives_a_hostile_server() {
    use std::io::{BufRead, BufReader, Write};
    use std::net::TcpListener;
    let listener = TcpListener::bind("127.0.0.1:0").expect("listens");
    let addr = listener.local_addr().expect("addr").to_string();
    let (tx, rx) = std::sync::mpsc::channel::<String>();
    let server = std::thread::spawn(move || {
        for round in 0..2 {
            let (stream, _) = listener.accept().expect("the console connects");
            let mut w = stream.try_clone().expect("clone");
            let mut r = BufReader::new(stream);
            let mut first = String::new();
            r.read_line(&mut first).expect("a first line");
            tx.send(first.trim_end().to_string()).expect("report");
            // What the console sends from now on is read and dropped.
            std::thread::spawn(move || for _ in r.lines() {});
            if round == 1 {
                let _ = w.write_all(MOTORS.as_bytes());
                let _ = w.write_all(b"\r\n");
                std::thread::sleep(Duration::from_secs(30));
                return;
            }
            let evil_state = format!(
                r#"{{"frame":18446744073709551615,"loop_ms":1e308,"late":0,"clients":1,"speech":{{"speaking":true,"text":"{}","word":"\u001b[2J"}},"motors":[{{"code":"Brm","cp":1,"dir":1,"value":1e308,"target":-1e308,"pending":4294967295}}]}}"#,
                "\\u0001\\u001b[31mEVIL".repeat(500)
            );
            let lines: Vec<Vec<u8>> = vec![
                br#"{"face":"Evil\u001b[2J","motors":[{"code":"Brm","cp":1,"dir":1,"name":"brow","unit":"percent","min":100,"max":0,"rest":1e308},{"code":"Hh","cp":17,"dir":0,"name":"turn","unit":"degrees","min":1e308,"max":-1e308,"rest":0}]}"#.to_vec(),
                evil_state.into_bytes(),
                b"\xff\xfe\xfd not UTF-8".to_vec(),
                b"{not json".to_vec(),
                br#"{"motors":5}"#.to_vec(),
                b"\x1b[2J\x1b[31mthe screen is mine".to_vec(),
            ];
            for l in lines {
                let _ = w.write_all(&l);
                let _ = w.write_all(b"\r\n");
            }
            std::thread::sleep(Duration::from_millis(1500));
            // A line that never ends: 2 MiB without a newline.
            let chunk = vec![b'x'; 64 * 1024];
            for _ in 0..32 {
                if w.write_all(&chunk).is_err() {
                    break;
                }
            }
        }
    });
    let cmd = format!(
        "{} console {addr}; echo EXIT=$?; sleep 30",
        common::bin::PATH
    );
    let session = Tmux::start("toonface-console-hostile", (120, 40), &["bash", "-c", &cmd]);
    let first = rx
        .recv_timeout(Duration::from_secs(10))
        .expect("a first line");
    assert_eq!(first, "! console", "the console claims its slot first");
    let s = wait_screen(&session, "the hostile lines", |s| {
        s.contains("the screen is mine")
    });
    assert!(
        s.contains("^[[2J"),
        "escape sequences are shown, not obeyed:\n{s}"
    );
    // Nudge the motor whose limits are upside down, and the one with
    // enormous ones: no panic.
    session.keys(&["Right", "Left", "]", "[", "r", "+", "Right"]);
    session.keys(&["End", "j", "Right", "Left", "]", "["]);
    let s = wait_screen(&session, "the endless line to be cut off", |s| {
        s.contains("a reply longer than 1048576 bytes")
    });
    assert!(!s.contains("EXIT="), "still running:\n{s}");
    let again = rx
        .recv_timeout(Duration::from_secs(10))
        .expect("it dials again");
    assert_eq!(again, "! console");
    wait_screen(&session, "the good server", |s| {
        s.contains("face \"default\"")
    });
    session.keys(&["q"]);
    let s = wait_screen(&session, "the exit", |s| s.contains("EXIT="));
    assert!(s.contains("EXIT=0"), "{s}");
    drop(server);
}

/// The speech panel shows the DECtalk as the Animator has learned it.
#[test]
fn the_speech_panel_shows_the_learned_unit() {
    let mut app = sample();
    let state = STATE.replace(
        r#""word":"world""#,
        r#""word":"world","unit_latency_ms":152.6,"unit_syllables_per_second":4.11"#,
    );
    app.on_line(&state, Instant::now());
    let screen = render(&app, 120, 40);
    assert!(screen.contains("unit: 153 ms, 4.11 syl/s"), "{screen}");
    // The rest of the panel is still there.
    assert!(screen.contains("word: world"), "{screen}");
}

/// A kiosk that has run for weeks, seen from a remote 80×24 terminal: the
/// header still fits, counts in short, dropping figures from the end
/// rather than cutting one in half.
#[test]
fn the_header_fits_80_columns_after_weeks() {
    let mut app = sample();
    app.addr = "192.168.100.200:4050".into();
    app.frame = 108_864_123;
    app.late = 12_345;
    app.fps = 60.0;
    let screen = render(&app, 80, 24);
    let header = screen.lines().next().unwrap_or("");
    assert_eq!(
        header, " 192.168.100.200:4050 connected  frame 108.8M  late 12345  fps 60.0",
        "{screen}"
    );
    // A four-digit frame count on the usual address: every figure.
    let mut young = sample();
    young.frame = 1234;
    young.fps = 59.9;
    let screen = render(&young, 80, 24);
    let header = screen.lines().next().unwrap_or("");
    assert_eq!(
        header,
        " 127.0.0.1:4050 connected  face \"default\"  frame 1234  16.7 ms  late 2  fps 59.9",
        "{screen}"
    );
    // The expression keys: whole ones, then an ellipsis.
    app.expressions = [
        "happy",
        "sad",
        "surprised",
        "afraid",
        "angry",
        "disgusted",
        "contempt",
        "thinking",
        "sleepy",
    ]
    .map(String::from)
    .to_vec();
    let screen = render(&app, 80, 24);
    let keys = screen
        .lines()
        .find(|l| l.starts_with(" Expressions"))
        .unwrap_or("");
    assert_eq!(
        keys, " Expressions  1 happy 80%  2 sad  3 surprised  4 afraid  5 angry  6 disgusted  …",
        "{screen}"
    );
    // Wide, everything fits in full.
    let screen = render(&app, 160, 48);
    assert!(screen.contains("9 sleepy  0 none"), "{screen}");
    let header = screen.lines().next().unwrap_or("");
    assert!(
        header.ends_with("frame 108864123  loop 16.67 ms  late 12345  fps 60.0  clients 3"),
        "{header}"
    );
}

/// A console address that is no address is an error at once, with the
/// form it takes; it never retries a typo.
#[test]
fn a_bad_console_address_is_an_error_at_once() {
    for addr in [
        "localhost",
        "localhost:4799x",
        ":4050",
        "nosuchhost.invalid:4050",
    ] {
        let out = common::bin::run(&["console", addr]);
        let err = common::bin::text(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{addr}: {err}");
        assert!(
            err.contains("console: ") && err.contains("give HOST:PORT"),
            "{addr}: {err}"
        );
    }
}

/// An animator that needs a token, a console without one: the log says
/// which option to give.
#[test]
fn a_console_without_the_token_is_told_to_pass_it() {
    let dir = std::env::temp_dir().join(format!("toonface-console-token-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let token = dir.join("token");
    common::token_file(&token, "s3cret-for-the-test");
    let path = token.to_str().expect("utf8").to_string();
    let a = Animator::start(&["--no-render", "--loop-ms", "20", "--token", &path]);
    let cmd = format!("{} console {}", common::bin::PATH, a.addr);
    let session = Tmux::start("toonface-console-token", (120, 40), &[&cmd]);
    wait_screen(&session, "the hint", |s| s.contains("--token FILE"));
    drop(a);
    let _ = std::fs::remove_dir_all(&dir);
}

/// At 80×24 the key rows name every key, and `z` gives the log the whole
/// screen between the header and the expressions.
#[test]
fn at_80x24_every_key_is_named_and_the_log_can_have_the_screen() {
    let mut app = sample();
    let screen = render(&app, 80, 24);
    for key in [
        "↑↓ pick",
        "←→ nudge",
        "f fast",
        "[ ] min/max",
        "r rest",
        "-/+ time",
        "1-9 expression",
        "0 none",
        "Tab cmd",
        "#$@?! type",
        "PgUp/PgDn log",
        "z log only",
        "v pane",
        "n next face",
        "q quit",
    ] {
        assert!(screen.contains(key), "{key:?} is not named:\n{screen}");
    }
    assert!(ui::KEYS_TWO.iter().all(|k| k.chars().count() <= 80));
    assert!(
        ui::KEYS_NARROW
            .iter()
            .all(|k| k.chars().count() <= usize::from(ui::MIN_WIDTH))
    );
    let narrow = render(&app, 60, 24);
    for key in [
        "f fast",
        "-+ ms",
        "1-9 0 expr",
        "z zoom",
        "n face",
        "q quit",
    ] {
        assert!(
            narrow.contains(key),
            "{key:?} is not named at 60 columns:\n{narrow}"
        );
    }
    for n in 0..40 {
        app.push_log(format!("HELP line {n}"));
    }
    app.handle_key(Key::new(KeyCode::Char('z')));
    let screen = render(&app, 80, 24);
    let shown = screen.lines().filter(|l| l.contains("HELP line")).count();
    // 24 rows less the header, the expressions, the command line, two
    // rows of keys and the pane's borders.
    assert_eq!(shown, 24 - 1 - 1 - 3 - 2 - 2, "{screen}");
    assert!(screen.contains("z gives the motors back"), "{screen}");
    assert!(!screen.contains("Motors 1/"), "{screen}");
}

/// In a real 80×24 terminal, the whole of `? help` can be read: in the
/// four-row log pane by paging, and with `z` on most of the screen.
#[test]
fn in_an_80x24_tmux_every_line_of_help_can_be_read() {
    let a = Animator::start(&["--no-render"]);
    let mut c = a.connect();
    c.send(b"? help\r\n");
    let mut help = Vec::new();
    while help
        .last()
        .is_none_or(|l: &String| !l.starts_with("HELP ! feedback"))
    {
        help.push(c.line());
    }
    let cmd = format!("{} console {}", common::bin::PATH, a.addr);
    let session = Tmux::start("toonface-console-help", (80, 24), &[&cmd]);
    wait_screen(&session, "the console to connect", |s| {
        s.contains("connected")
    });
    session.keys(&["Tab", "?", " ", "h", "e", "l", "p", "Enter"]);
    wait_screen(&session, "the last help line", |s| {
        s.contains("HELP ! feedback")
    });
    // The log pane's rows as the console wraps them (78 columns inside
    // its borders): each screen's rows, paging up to the first.
    let seen_all = |session: &Tmux, zoom: bool| {
        let mut seen = String::new();
        for _ in 0..60 {
            let s = session.screen();
            seen.push_str(&s);
            if s.contains("HELP # CONTROLPOINT") {
                return seen;
            }
            session.keys(&["PageUp"]);
            std::thread::sleep(Duration::from_millis(150));
        }
        panic!("the first help line never came into view (zoom {zoom}):\n{seen}");
    };
    let flat = |s: &str| s.split_whitespace().collect::<Vec<_>>().join(" ");
    let seen = flat(&seen_all(&session, false).replace('│', " "));
    for line in &help {
        // Each line's words are on some screen, wrapped at most.
        for word in line.split_whitespace().filter(|w| w.len() > 3) {
            assert!(seen.contains(word), "{word:?} of {line:?} was never shown");
        }
    }
    // Back to the newest, then the log alone: fewer pages.
    session.keys(&["PageDown"; 30]);
    session.keys(&["z"]);
    let s = wait_screen(&session, "the log on the whole screen", |s| {
        s.contains("z gives the motors back")
    });
    assert!(!s.contains("Motors 1/"), "{s}");
    // The pane's rows: between its top border and its bottom one.
    let rows = s
        .lines()
        .skip_while(|l| !l.starts_with("┌ Log"))
        .skip(1)
        .take_while(|l| !l.starts_with('└'))
        .filter(|l| {
            !l.trim_matches(|c: char| c == '│' || c.is_whitespace())
                .is_empty()
        })
        .count();
    assert_eq!(rows, 15, "rows of the zoomed log:\n{s}");
    seen_all(&session, true);
}
