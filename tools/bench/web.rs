//! Benchmark: the web side. `cargo bench --bench web`.
//!
//! V. 64 WebSocket viewers (`/ws/view`, tungstenite clients on threads)
//!    watching the default face (1920×1080, idle life on) speak for 10 s:
//!    late loops against the same 10 s with no viewer, how far behind the
//!    animator each viewer's scenes are (arrival against the time the
//!    scene says it was sent: p50, p99, worst, in loops), and bytes per
//!    viewer per second.
//! L. Latency from a record sent to seeing it: over WebSocket, from
//!    `# Mb` sent to the first scene that differs; over TCP, from `# Mb`
//!    sent to the answer of the `? frame` sent after it (a PNG of the
//!    frame, rendered offscreen). 200 records each, p50 and p99.

use std::io::{BufRead, BufReader, Write};
use std::net::TcpStream;
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Barrier};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use tungstenite::Message;

const LOOP_MS: f64 = 1000.0 / 60.0;

struct Animator {
    child: Child,
    tcp: String,
    web: String,
}

impl Animator {
    fn start(args: &[&str]) -> Animator {
        let mut child = Command::new(env!("CARGO_BIN_EXE_toonface"))
            .args(["run", "--headless", "--port", "0", "--size", "1920x1080"])
            .args(["--web", "127.0.0.1:0", "--max-clients", "80"])
            .args(args)
            .env("RUST_LOG", "warn")
            .stdout(Stdio::piped())
            .spawn()
            .expect("toonface runs");
        let mut out = BufReader::new(child.stdout.take().expect("stdout"));
        let mut line = String::new();
        out.read_line(&mut line).expect("a line");
        let tcp = line
            .trim()
            .strip_prefix("listening on ")
            .expect("listening")
            .to_string();
        line.clear();
        out.read_line(&mut line).expect("a line");
        let web = line
            .trim()
            .strip_prefix("web viewer on http://")
            .and_then(|w| w.strip_suffix('/'))
            .expect("the viewer")
            .to_string();
        std::thread::spawn(move || for _ in out.lines() {});
        Animator { child, tcp, web }
    }
}

impl Drop for Animator {
    fn drop(&mut self) {
        let _ = Command::new("kill")
            .args(["-TERM", &self.child.id().to_string()])
            .status();
        let _ = self.child.wait();
    }
}

struct Line {
    r: BufReader<TcpStream>,
}

impl Line {
    fn new(addr: &str) -> Line {
        Line {
            r: BufReader::new(TcpStream::connect(addr).expect("connects")),
        }
    }

    fn send(&mut self, s: &str) {
        self.r.get_mut().write_all(s.as_bytes()).expect("sent");
    }

    fn line(&mut self) -> String {
        let mut l = String::new();
        self.r.read_line(&mut l).expect("a line");
        l.trim_end().to_string()
    }

    fn ask(&mut self, q: &str) -> serde_json::Value {
        self.send(&format!("{q}\r\n"));
        loop {
            let l = self.line();
            if l.starts_with('{') {
                return serde_json::from_str(&l).expect("JSON");
            }
        }
    }
}

fn now_ms() -> f64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64() * 1000.0)
}

fn pct(v: &mut [f64], p: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p).round() as usize]
}

fn socket(web: &str, path: &str) -> tungstenite::WebSocket<TcpStream> {
    let s = TcpStream::connect(web).expect("connects");
    let (ws, _) = tungstenite::client(format!("ws://{web}{path}"), s).expect("a socket");
    ws
}

const SPEECH: &str = "$ \"The quick brown fox jumps over the lazy dog, and then it runs all the way back home again to rest.\"\r\n";

/// Late loops over `secs` while the face speaks, as (late, loops).
fn speaking(a: &Animator, secs: f64) -> (u64, u64) {
    let mut c = Line::new(&a.tcp);
    let s0 = c.ask("? stats");
    let t = Instant::now();
    while t.elapsed().as_secs_f64() < secs {
        c.send(SPEECH);
        std::thread::sleep(Duration::from_millis(2500));
    }
    let s1 = c.ask("? stats");
    let late = s1["late"].as_u64().unwrap_or(0) - s0["late"].as_u64().unwrap_or(0);
    let loops = s1["frame"].as_u64().unwrap_or(0) - s0["frame"].as_u64().unwrap_or(0);
    (late, loops)
}

fn viewers() {
    let a = Animator::start(&["--no-render"]);
    let (late0, loops0) = speaking(&a, 10.0);
    println!(
        "V. no viewer: {late0} late of {loops0} loops ({:.2} %)",
        100.0 * late0 as f64 / loops0.max(1) as f64
    );
    let n = 64;
    let go = Arc::new(Barrier::new(n + 1));
    let secs = 10.0;
    let mut handles = Vec::new();
    for _ in 0..n {
        let (web, go) = (a.web.clone(), go.clone());
        handles.push(std::thread::spawn(move || {
            let mut ws = socket(&web, "/ws/view");
            go.wait();
            let (mut behind, mut bytes) = (Vec::new(), 0usize);
            let t = Instant::now();
            ws.get_mut()
                .set_read_timeout(Some(Duration::from_millis(200)))
                .ok();
            while t.elapsed().as_secs_f64() < secs {
                if let Ok(Message::Text(m)) = ws.read() {
                    bytes += m.len();
                    if let Some(json) = m.strip_prefix("SCENE ") {
                        let v: serde_json::Value = serde_json::from_str(json).expect("JSON");
                        if let Some(sent) = v["t"].as_f64() {
                            behind.push(now_ms() - sent);
                        }
                    }
                }
            }
            (behind, bytes)
        }));
    }
    go.wait();
    let (late, loops) = speaking(&a, secs);
    let mut all = Vec::new();
    let mut bytes = 0;
    for h in handles {
        let (b, n) = h.join().expect("a viewer");
        all.extend(b);
        bytes += n;
    }
    let scenes = all.len();
    let (p50, p99) = (pct(&mut all, 0.5), pct(&mut all, 0.99));
    let worst = all.last().copied().unwrap_or(f64::NAN);
    println!(
        "V. {n} viewers: {late} late of {loops} loops ({:.2} %); {scenes} scenes; behind p50 {p50:.1} ms, p99 {p99:.1} ms ({:.2} loops), worst {worst:.1} ms; {:.1} KiB per viewer per second",
        100.0 * late as f64 / loops.max(1) as f64,
        p99 / LOOP_MS,
        bytes as f64 / n as f64 / secs / 1024.0
    );
}

fn latency() {
    let a = Animator::start(&["--idle", "off"]);
    // Over WebSocket: the first scene that differs after the record.
    let mut ws = socket(&a.web, "/ws/view");
    ws.get_mut()
        .set_read_timeout(Some(Duration::from_secs(2)))
        .ok();
    let mut last = String::new();
    let mut scene = |ws: &mut tungstenite::WebSocket<TcpStream>| loop {
        if let Ok(Message::Text(m)) = ws.read()
            && let Some(json) = m.strip_prefix("SCENE ")
        {
            let body = json
                .rsplit_once(",\"t\":")
                .map_or(json, |x| x.0)
                .to_string();
            if body != last {
                last = body;
                return;
            }
        }
    };
    scene(&mut ws);
    let mut web = Vec::new();
    for k in 0..200 {
        let v = if k % 2 == 0 { 80 } else { 40 };
        let t = Instant::now();
        ws.send(Message::text(format!("# Mb {v} 1"))).expect("sent");
        scene(&mut ws);
        web.push(t.elapsed().as_secs_f64() * 1000.0);
    }
    // Over TCP: the record, then `? frame`.
    let mut c = Line::new(&a.tcp);
    let mut tcp = Vec::new();
    for k in 0..200 {
        let v = if k % 2 == 0 { 80 } else { 40 };
        let t = Instant::now();
        c.send(&format!("# Mb {v} 1\r\n? frame\r\n"));
        // One line `FRAME WxH BASE64-PNG`.
        while !c.line().starts_with("FRAME ") {}
        tcp.push(t.elapsed().as_secs_f64() * 1000.0);
    }
    println!(
        "L. record to seen: WebSocket scene p50 {:.1} ms, p99 {:.1} ms; TCP + ? frame p50 {:.1} ms, p99 {:.1} ms",
        pct(&mut web.clone(), 0.5),
        pct(&mut web, 0.99),
        pct(&mut tcp.clone(), 0.5),
        pct(&mut tcp, 0.99)
    );
}

fn main() {
    let only: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    let want = |k: &str| only.is_empty() || only.iter().any(|o| o == k);
    if want("viewers") {
        viewers();
    }
    if want("latency") {
        latency();
    }
}
