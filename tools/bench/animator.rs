//! Benchmark: the Animator's latency and loop jitter, headless on the
//! default Vulkan device (lavapipe here).
//!
//! `cargo bench --bench animator`. Starts `toonface run --headless` at the
//! default loop time (1000/60 ms), rendering 1920×1080 offscreen, sends a
//! motor record every 37 ms for 10 s over TCP, then reads `? stats`:
//! latency from a record's arrival to the end of the frame that shows its
//! first slice (target: p99 below one loop time plus one frame's render
//! time), loop jitter (how late each loop wakes past its deadline), render
//! time and late loops.

use std::io::{BufRead, BufReader, Write};
use std::net::TcpStream;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn main() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_toonface"))
        .args(["run", "--headless", "--port", "0", "--size", "1920x1080"])
        .env("RUST_LOG", "warn")
        .stdout(Stdio::piped())
        .spawn()
        .expect("toonface runs");
    let mut out = BufReader::new(child.stdout.take().expect("stdout"));
    let mut first = String::new();
    out.read_line(&mut first).expect("listening line");
    let addr = first
        .trim()
        .strip_prefix("listening on ")
        .expect("address")
        .to_string();
    let stream = TcpStream::connect(&addr).expect("connects");
    let mut reader = BufReader::new(stream.try_clone().expect("clone"));
    let mut w = stream;
    // Let the renderer warm up before measuring.
    std::thread::sleep(Duration::from_secs(1));
    let t = Instant::now();
    let mut sent: i32 = 0;
    while t.elapsed() < Duration::from_secs(10) {
        let v = (sent * 17) % 100;
        write!(w, "# Mb {v} 100 # Hh {} 200\r\n", (sent % 60) - 30).expect("writes");
        sent += 2;
        std::thread::sleep(Duration::from_millis(37));
    }
    write!(w, "? stats\r\n").expect("writes");
    let mut line = String::new();
    loop {
        line.clear();
        reader.read_line(&mut line).expect("reply");
        if line.starts_with('{') {
            break;
        }
    }
    let _ = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status();
    let _ = child.wait();
    let s: serde_json::Value = serde_json::from_str(&line).expect("JSON");
    let loop_ms = s["loop_ms"].as_f64().unwrap_or(0.0);
    let render_p50 = s["render_ms"]["p50"].as_f64().unwrap_or(0.0);
    let lat99 = s["latency_ms"]["p99"].as_f64().unwrap_or(f64::NAN);
    println!(
        "animator benchmark: headless, 1920x1080 on the default device, loop {loop_ms:.3} ms, {sent} records in 10 s"
    );
    println!(
        "  latency record -> frame end: p50 {} ms, p99 {} ms, max {} ms ({} samples)",
        s["latency_ms"]["p50"],
        s["latency_ms"]["p99"],
        s["latency_ms"]["max"],
        s["latency_ms"]["samples"]
    );
    println!(
        "  loop jitter (wake-up past deadline): p50 {} ms, p99 {} ms, max {} ms",
        s["jitter_ms"]["p50"], s["jitter_ms"]["p99"], s["jitter_ms"]["max"]
    );
    println!(
        "  render per frame: p50 {} ms, p99 {} ms",
        s["render_ms"]["p50"], s["render_ms"]["p99"]
    );
    println!("  frames {}, late {}", s["frame"], s["late"]);
    let bound = loop_ms + render_p50;
    println!(
        "  target p99 latency < loop + render ({bound:.2} ms): {}",
        if lat99 < bound { "met" } else { "NOT met" }
    );
}
