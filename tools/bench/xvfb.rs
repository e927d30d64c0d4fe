//! A private Xvfb screen for the benchmarks that open windows: the tests'
//! harness (`tests/it/common/harness.rs`), and the frame rate a run reports.

#[path = "../../tests/it/common/harness.rs"]
mod harness;

#[allow(unused_imports)] // Only the animator benchmark reads the address.
pub use harness::{Screen, listening_address};

/// Runs the binary with `args` on a fresh `width`×`height` screen;
/// the frame rate it reports and its "presented ..." line.
#[allow(dead_code)] // Not every benchmark that opens a screen reads frame rates.
pub fn presented(width: u32, height: u32, args: &[&str]) -> Option<(f64, String)> {
    presented_by(env!("CARGO_BIN_EXE_toonface"), width, height, args)
}

/// [`presented`], with another build of toonface (a baseline to compare).
#[allow(dead_code)]
pub fn presented_by(bin: &str, width: u32, height: u32, args: &[&str]) -> Option<(f64, String)> {
    let screen = Screen::start(width, height).ok()?;
    let out = std::process::Command::new(bin)
        .args(args)
        .env("DISPLAY", &screen.display)
        .env_remove("WAYLAND_DISPLAY")
        .env("RUST_LOG", "warn")
        .output();
    drop(screen);
    let text = String::from_utf8_lossy(&out.ok()?.stdout).into_owned();
    Some((fps_of(&text)?, text.trim().to_string()))
}

/// The frame rate in a "presented N frames in T s (F fps)" line.
pub fn fps_of(text: &str) -> Option<f64> {
    text.split('(').nth(1)?.split(' ').next()?.parse().ok()
}
