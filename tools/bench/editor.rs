//! Benchmark: what the Editor costs at 1280x800 under Xvfb on the default
//! Vulkan device (lavapipe here), with the panel shown: the CPU it and the
//! X server take over 10 s with no input, and its frame rate while a
//! point is dragged (xdotool, a move every 10 ms for 4 s); the
//! continuous-drawing reference (`edit --redraw always`) in the same run.
//!
//! `cargo bench --bench editor`. Target: idle under 5 % of a core, the
//! Editor and the X server together.
//! `TOONFACE_BENCH_BASELINE=/path/to/an/older/toonface` also runs that
//! build, for a before and after.

#[path = "xvfb.rs"]
mod xvfb;

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const W: u32 = 1280;
const H: u32 = 800;
const IDLE_S: f64 = 10.0;
const DRAG_S: f64 = 4.0;

/// CPU seconds (user and system) a process has used so far.
fn cpu_seconds(pid: u32) -> Option<f64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The fields after the command's closing parenthesis; utime and stime
    // are the 14th and 15th of the whole line.
    let rest = stat.rsplit_once(')')?.1;
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// What one run did: idle CPU of the Editor and of the X server (% of a
/// core), and the frames it presented in all, over how many seconds.
#[derive(Debug)]
struct Run {
    idle_editor: f64,
    idle_x: f64,
    frames: f64,
    seconds: f64,
}

/// What one build did, with its frame rate while dragging.
#[derive(Debug)]
struct Figures {
    idle_editor: f64,
    idle_x: f64,
    drag_fps: f64,
}

fn xdotool(display: &str, args: &[&str]) {
    let _ = Command::new("xdotool")
        .args(args)
        .env("DISPLAY", display)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status();
}

/// Waits for the Editor's window; false if it did not come in 60 s.
fn window_up(display: &str) -> bool {
    let t = Instant::now();
    while t.elapsed() < Duration::from_secs(60) {
        let out = Command::new("xdotool")
            .args(["search", "--name", "toonface edit"])
            .env("DISPLAY", display)
            .output();
        if out.is_ok_and(|o| !o.stdout.is_empty()) {
            return true;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    false
}

/// Runs `bin edit` (with `extra` arguments) on a fresh screen: idle for
/// [`IDLE_S`], then (if `drag`) a drag of the face for [`DRAG_S`]; SIGTERM
/// ends it.
fn run(bin: &str, extra: &[&str], drag: bool) -> Result<Run, String> {
    let screen = xvfb::Screen::start(W, H)?;
    let dir = std::env::temp_dir().join(format!("toonface-bench-editor-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    let face = dir.join("bench.face");
    let _ = std::fs::remove_file(&face);
    let child = Command::new(bin)
        .arg("edit")
        .arg(&face)
        .args(extra)
        .env("DISPLAY", &screen.display)
        .env_remove("WAYLAND_DISPLAY")
        .env("RUST_LOG", "warn")
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .map_err(|e| format!("{bin}: {e}"))?;
    let pid = child.id();
    if !window_up(&screen.display) {
        return Err("the Editor's window did not open".into());
    }
    // The first frames (shaders, fonts) are not idle.
    std::thread::sleep(Duration::from_secs(3));
    let (e0, x0) = (cpu_seconds(pid), cpu_seconds(screen.pid()));
    let t0 = Instant::now();
    std::thread::sleep(Duration::from_secs_f64(IDLE_S));
    let (e1, x1) = (cpu_seconds(pid), cpu_seconds(screen.pid()));
    let idle = t0.elapsed().as_secs_f64();
    let share = |a: Option<f64>, b: Option<f64>| match (a, b) {
        (Some(a), Some(b)) => (b - a) / idle * 100.0,
        _ => f64::NAN,
    };
    let (idle_editor, idle_x) = (share(e0, e1), share(x0, x1));
    // Drag the middle of the face (the face polygon's body) back and forth.
    let (cx, cy) = (W / 2 + 150, H / 2);
    xdotool(
        &screen.display,
        &["mousemove", &cx.to_string(), &cy.to_string()],
    );
    xdotool(&screen.display, &["click", "1"]);
    std::thread::sleep(Duration::from_millis(300));
    xdotool(&screen.display, &["mousedown", "1"]);
    let t = Instant::now();
    let mut k = 0u32;
    while drag && t.elapsed().as_secs_f64() < DRAG_S {
        let dx = ((k % 40) as i32 - 20).abs();
        let (x, y) = (cx as i32 + dx, cy as i32 + dx / 2);
        xdotool(
            &screen.display,
            &["mousemove", &x.to_string(), &y.to_string()],
        );
        k += 1;
        std::thread::sleep(Duration::from_millis(10));
    }
    xdotool(&screen.display, &["mouseup", "1"]);
    let _ = Command::new("kill")
        .args(["-TERM", &pid.to_string()])
        .status();
    let out = child.wait_with_output().map_err(|e| e.to_string())?;
    drop(screen);
    let _ = std::fs::remove_dir_all(&dir);
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    // "presented N frames in T s": frames over the whole run.
    let frames: f64 = text
        .split("presented ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|n| n.parse().ok())
        .ok_or_else(|| format!("no frame count in {text:?}"))?;
    let total: f64 = text
        .split(" frames in ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or(f64::NAN);
    Ok(Run {
        idle_editor,
        idle_x,
        frames,
        seconds: total,
    })
}

/// A build's figures. One that draws continuously draws at one rate
/// throughout: its frames over its time. One that draws on changes is run
/// twice, with the drag and without: the drag's frames are the difference.
fn measure(bin: &str, extra: &[&str], continuous: bool) -> Result<Figures, String> {
    let dragged = run(bin, extra, true)?;
    let drag_fps = if continuous {
        dragged.frames / dragged.seconds
    } else {
        let still = run(bin, extra, false)?;
        (dragged.frames - still.frames) / DRAG_S
    };
    Ok(Figures {
        idle_editor: dragged.idle_editor,
        idle_x: dragged.idle_x,
        drag_fps,
    })
}

fn show(name: &str, f: &Result<Figures, String>) {
    match f {
        Ok(f) => println!(
            "  {name:<34} idle: editor {:5.1} % + X {:4.1} % = {:5.1} % of a core;  drag: {:5.1} fps",
            f.idle_editor,
            f.idle_x,
            f.idle_editor + f.idle_x,
            f.drag_fps
        ),
        Err(e) => println!("  {name:<34} could not run: {e}"),
    }
}

fn main() {
    println!(
        "editor benchmark: default face, {W}x{H} under Xvfb, panel shown; idle {IDLE_S} s, then a drag of {DRAG_S} s"
    );
    let bin = env!("CARGO_BIN_EXE_toonface");
    let always = measure(bin, &["--redraw", "always"], true);
    let changes = measure(bin, &[], false);
    show("this build, --redraw always", &always);
    show("this build (draws on changes)", &changes);
    if let Ok(baseline) = std::env::var("TOONFACE_BENCH_BASELINE") {
        // Builds before change-driven drawing drew continuously.
        let continuous = std::env::var("TOONFACE_BENCH_BASELINE_DRAWS").as_deref() != Ok("changes");
        let before = measure(&baseline, &[], continuous);
        show(&format!("baseline {baseline}"), &before);
        if let (Ok(b), Ok(c)) = (&before, &changes) {
            println!(
                "  ratio idle this/baseline: {:.3}; drag fps this/baseline: {:.2}",
                (c.idle_editor + c.idle_x) / (b.idle_editor + b.idle_x),
                c.drag_fps / b.drag_fps
            );
        }
    }
    if let Ok(c) = &changes {
        let idle = c.idle_editor + c.idle_x;
        println!(
            "  target idle <= 5 % of a core with the X server: {} ({idle:.1} %)",
            if idle <= 5.0 { "met" } else { "NOT met" }
        );
    }
}
