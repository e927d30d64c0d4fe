//! Benchmark: the Editor's frame rate while editing, at 1280x800 under
//! Xvfb on the default Vulkan device (lavapipe here), with the panel open,
//! against `toonface show` (the face alone, no panel) in the same run.
//!
//! `cargo bench --bench editor`. Target: at least 60 fps with the panel.

#[path = "xvfb.rs"]
mod xvfb;

use std::process::Command;

const W: u32 = 1280;
const H: u32 = 800;
const FRAMES: &str = "600";

/// Runs the binary with `args` on a fresh Xvfb; its "presented ..." line.
fn fps(args: &[&str]) -> Option<(f64, String)> {
    let screen = xvfb::Screen::start(500 + std::process::id() % 100, W, H)?;
    let out = Command::new(env!("CARGO_BIN_EXE_toonface"))
        .args(args)
        .env("DISPLAY", &screen.display)
        .env_remove("WAYLAND_DISPLAY")
        .env("RUST_LOG", "warn")
        .output();
    drop(screen);
    let text = String::from_utf8_lossy(&out.ok()?.stdout).into_owned();
    Some((xvfb::fps_of(&text)?, text.trim().to_string()))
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
