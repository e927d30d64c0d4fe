//! Benchmark: the Editor's frame rate while editing, at 1280x800 under
//! Xvfb on the default Vulkan device (lavapipe here), with the panel open,
//! against `toonface show` (the face alone, no panel) in the same run.
//!
//! `cargo bench --bench editor`. Target: at least 60 fps with the panel.

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const W: u32 = 1280;
const H: u32 = 800;
const FRAMES: &str = "600";

/// Runs the binary with `args` on a fresh Xvfb; its "presented ..." line.
fn fps(args: &[&str]) -> Option<(f64, String)> {
    let n = 500 + std::process::id() % 100;
    let mut xvfb = Command::new("Xvfb")
        .args([
            format!(":{n}"),
            "-screen".into(),
            "0".into(),
            format!("{W}x{H}x24"),
            "-nolisten".into(),
            "tcp".into(),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .ok()?;
    let socket = format!("/tmp/.X11-unix/X{n}");
    let t = Instant::now();
    while !std::path::Path::new(&socket).exists() && t.elapsed() < Duration::from_secs(10) {
        std::thread::sleep(Duration::from_millis(50));
    }
    let out = Command::new(env!("CARGO_BIN_EXE_toonface"))
        .args(args)
        .env("DISPLAY", format!(":{n}"))
        .env_remove("WAYLAND_DISPLAY")
        .env("RUST_LOG", "warn")
        .output();
    let _ = xvfb.kill();
    let _ = xvfb.wait();
    let text = String::from_utf8_lossy(&out.ok()?.stdout).into_owned();
    // "presented N frames in T s (F fps)"
    let f = text.split('(').nth(1)?.split(' ').next()?.parse().ok()?;
    Some((f, text.trim().to_string()))
}

fn main() {
    println!("editor benchmark: default face, {W}x{H} under Xvfb, {FRAMES} frames each");
    let size = format!("{W}x{H}");
    let editor = fps(&["edit", "--frames", FRAMES]);
    let show = fps(&["show", "--size", &size, "--frames", FRAMES]);
    match (&editor, &show) {
        (Some((e, et)), Some((s, st))) => {
            println!("  editor, panel open: {et}");
            println!("  show, no panel:     {st}");
            println!("  ratio editor/show: {:.2}", e / s);
            println!(
                "  target >= 60 fps with the panel: {}",
                if *e >= 60.0 { "met" } else { "NOT met" }
            );
        }
        _ => println!(
            "  could not run (needs Xvfb and a Vulkan driver): editor {editor:?}, show {show:?}"
        ),
    }
}
