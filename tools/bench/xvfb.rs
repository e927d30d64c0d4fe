//! A private Xvfb screen for the benchmarks that open windows.

use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// A running Xvfb; dropping it stops the server.
pub struct Screen {
    child: Child,
    pub display: String,
}

impl Screen {
    /// Starts Xvfb at `width`×`height` on display `:n`; None without Xvfb.
    pub fn start(n: u32, width: u32, height: u32) -> Option<Screen> {
        let child = Command::new("Xvfb")
            .args([
                format!(":{n}"),
                "-screen".into(),
                "0".into(),
                format!("{width}x{height}x24"),
                "-nolisten".into(),
                "tcp".into(),
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .ok()?;
        let socket = format!("/tmp/.X11-unix/X{n}");
        let t = Instant::now();
        // The server takes connections a moment after its socket appears.
        while std::os::unix::net::UnixStream::connect(&socket).is_err()
            && t.elapsed() < Duration::from_secs(10)
        {
            std::thread::sleep(Duration::from_millis(50));
        }
        Some(Screen {
            child,
            display: format!(":{n}"),
        })
    }
}

impl Screen {
    /// The server's process id.
    #[allow(dead_code)] // Only the animator benchmark counts the server's CPU.
    pub fn pid(&self) -> u32 {
        self.child.id()
    }
}

impl Drop for Screen {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Runs the binary with `args` on a fresh `width`×`height` screen `:n`;
/// the frame rate it reports and its "presented ..." line.
pub fn presented(n: u32, width: u32, height: u32, args: &[&str]) -> Option<(f64, String)> {
    presented_by(env!("CARGO_BIN_EXE_toonface"), n, width, height, args)
}

/// [`presented`], with another build of toonface (a baseline to compare).
#[allow(dead_code)]
pub fn presented_by(
    bin: &str,
    n: u32,
    width: u32,
    height: u32,
    args: &[&str],
) -> Option<(f64, String)> {
    let screen = Screen::start(n, width, height)?;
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
