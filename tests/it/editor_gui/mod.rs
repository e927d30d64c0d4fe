//! The Editor's window, for real: under Xvfb on lavapipe with the
//! validation layer on, create a polygon and drag a control point with
//! real mouse events (xdotool), save with Ctrl+S, and check the saved file
//! and a screenshot. And its panel and viewport logic headless, with
//! synthetic egui input.

mod gestures;
mod headless;
mod monkey;
mod second_pass;

use crate::common;

use std::process::Stdio;
use std::time::{Duration, Instant};

use crate::common::x11::Xvfb;
use toonface::editor::gui::{Editor, Mode};
use toonface::editor::{Doc, Session, file};
use toonface::face::{ControlPoint, Face};
use toonface::geometry::{Scene, View};
use toonface::window::FrameSource;

const W: u32 = 1280;
const H: u32 = 800;
/// The Editor draws the face at this scale, so the panel leaves it clear.
const SCALE: f32 = 0.85;

/// Where a face point is on the screen at rest.
fn on_screen(face: &Face, p: glam::Vec2) -> (i32, i32) {
    let scene = face.pose(
        &face.rest(),
        View {
            width: W,
            height: H,
            scale: SCALE,
        },
    );
    let s = scene.projection.project(p);
    (s.x.round() as i32, s.y.round() as i32)
}

/// Starts `toonface edit FILE` on `x`'s screen, logging to `log`, and waits
/// (a busy machine may take a while) for its window. An editor that exits
/// before its window shows (the new X server refused its first connection)
/// is started again, twice at most.
fn open_editor(x: &Xvfb, file: &std::path::Path, log: &std::path::Path) -> std::process::Child {
    open_editor_with(x, &["edit", file.to_str().expect("utf8")], log)
}

/// Like [`open_editor`], with the command line's arguments given.
fn open_editor_with(x: &Xvfb, args: &[&str], log: &std::path::Path) -> std::process::Child {
    for attempt in 1..=3 {
        // A widgets file left by an earlier window must not pass for this
        // one's.
        let _ = std::fs::remove_file(log.with_extension("widgets"));
        let mut child = common::bin::toonface()
            .args(args)
            .env("TOONFACE_EDITOR_WIDGETS", log.with_extension("widgets"))
            .env("DISPLAY", &x.display)
            .env_remove("WAYLAND_DISPLAY")
            .env("RUST_LOG", "info")
            .stdout(Stdio::null())
            .stderr(std::fs::File::create(log).expect("log"))
            .spawn()
            .expect("runs");
        let t = Instant::now();
        while t.elapsed() < Duration::from_secs(60) {
            if !x
                .xdotool(&["search", "--name", "toonface edit"])
                .trim()
                .is_empty()
            {
                return child;
            }
            if let Ok(Some(status)) = child.try_wait() {
                let why = std::fs::read_to_string(log).unwrap_or_default();
                eprintln!(
                    "attempt {attempt}: the editor exited ({status}) before its window: {why}"
                );
                break;
            }
            std::thread::sleep(Duration::from_millis(100));
        }
        let _ = child.kill();
        let _ = child.wait();
        std::thread::sleep(Duration::from_millis(500));
    }
    panic!(
        "no editor window after three tries: {}",
        std::fs::read_to_string(log).unwrap_or_default()
    );
}

/// Where the Editor (started with `log`) drew the control `name`.
fn control(log: &std::path::Path, name: &str) -> (i32, i32) {
    common::editor_control(&log.with_extension("widgets"), name)
}

/// Ctrl+Shift+Q (the face saved), then the Editor must exit at once,
/// cleanly, and its log hold no validation message.
fn quit_cleanly(x: &Xvfb, child: &mut std::process::Child, log: &std::path::Path) {
    x.xdotool(&["key", "ctrl+shift+q"]);
    let status = wait_exit(child);
    let log = std::fs::read_to_string(log).unwrap_or_default();
    assert!(status.success(), "{log}");
    assert!(
        !log.contains("vulkan validation:"),
        "validation layer messages: {log}"
    );
}

/// Waits (at most 10 s) for the Editor to exit.
fn wait_exit(child: &mut std::process::Child) -> std::process::ExitStatus {
    let t = Instant::now();
    loop {
        if let Ok(Some(s)) = child.try_wait() {
            return s;
        }
        assert!(t.elapsed() < Duration::from_secs(10), "the Editor quits");
        std::thread::sleep(Duration::from_millis(50));
    }
}

fn wait_for(what: &str, timeout: Duration, mut ready: impl FnMut() -> bool) {
    let t = Instant::now();
    while !ready() {
        assert!(t.elapsed() < timeout, "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(100));
    }
}

#[test]
fn in_a_real_window_make_a_polygon_drag_a_control_point_and_save() {
    let x = Xvfb::start(W, H);
    let dir = std::env::temp_dir().join(format!("toonface-editor-gui-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("tmp");
    let tfo = dir.join("robot.tfo");
    std::fs::copy(common::root().join("faces/default.tfo"), &tfo).expect("copies");
    let log = dir.join("editor.log");
    let mut child = open_editor(&x, &tfo, &log);
    let id = x.window_id();
    std::thread::sleep(Duration::from_millis(1500));
    let shot = |name: &str| {
        let img = x.screenshot();
        let path = std::env::temp_dir().join(format!("toonface-editor-{name}.png"));
        std::fs::write(&path, img.to_png().expect("png")).expect("writes");
        img
    };
    let click = |px: i32, py: i32| {
        x.xdotool(&["mousemove", "--sync", &px.to_string(), &py.to_string()]);
        x.xdotool(&["click", "1"]);
        std::thread::sleep(Duration::from_millis(300));
    };
    // The first frames can be slow on a busy machine: wait for the panel.
    wait_for("the panel", Duration::from_secs(30), || {
        let img = x.screenshot();
        img.pixel(150, 700) != img.pixel(1200, 700)
    });
    // "New shape" (free): an octagon of the panel's colour at the centre.
    let (nx, ny) = control(&log, "New shape");
    click(nx, ny);
    let brown = |img: &toonface::render::Image| {
        let [r, g, b, _] = img.pixel(W / 2, H / 2);
        (r as i32 - 0x99).abs() < 8 && (g as i32 - 0x66).abs() < 8 && (b as i32 - 0x33).abs() < 8
    };
    wait_for(
        "the new polygon at the centre",
        Duration::from_secs(15),
        || brown(&x.screenshot()),
    );
    let img = shot("new-polygon");
    assert!(
        brown(&img),
        "the new polygon is drawn at the centre: {:?}",
        img.pixel(W / 2, H / 2)
    );
    // The panel is there, left of the face.
    assert_ne!(
        img.pixel(150, 700),
        img.pixel(1200, 700),
        "the panel covers the left"
    );
    // "Control points", then drag Mb down by 30 pixels.
    let (cx, cy) = control(&log, "mode Control points");
    click(cx, cy);
    let face = Face::default_face();
    let mb = face.design().point(ControlPoint::Mb);
    let (mx, my) = on_screen(&face, mb);
    x.xdotool(&["mousemove", "--sync", &mx.to_string(), &my.to_string()]);
    x.xdotool(&["mousedown", "1"]);
    for k in 1..=6 {
        std::thread::sleep(Duration::from_millis(60));
        x.xdotool(&[
            "mousemove",
            "--sync",
            &mx.to_string(),
            &(my + 5 * k).to_string(),
        ]);
    }
    std::thread::sleep(Duration::from_millis(200));
    x.xdotool(&["mouseup", "1"]);
    std::thread::sleep(Duration::from_millis(300));
    shot("dragged");
    // Ctrl+S saves robot.face beside the .tfo.
    x.xdotool(&["windowfocus", "--sync", &id]);
    x.xdotool(&["key", "ctrl+s"]);
    let saved = dir.join("robot.face");
    wait_for("the saved .face", Duration::from_secs(10), || {
        saved.exists()
    });
    let doc = file::load(&saved).expect("the saved face opens");
    let rest = face.design();
    assert_eq!(doc.design.free.len(), rest.free.len() + 1);
    assert_eq!(
        doc.design.free.last().map(|p| p.name.as_str()),
        Some("shape")
    );
    let moved = doc.design.point(ControlPoint::Mb);
    let per_pixel = 1.0
        / face
            .pose(
                &face.rest(),
                View {
                    width: W,
                    height: H,
                    scale: SCALE,
                },
            )
            .projection
            .pixels_per_unit;
    assert!(
        (mb.y - moved.y - 30.0 * per_pixel).abs() < 3.0 * per_pixel,
        "Mb moved down 30 px: {mb} -> {moved}"
    );
    assert!((moved.x - mb.x).abs() < 3.0 * per_pixel);
    // Saved, so Ctrl+Shift+Q quits at once, cleanly.
    quit_cleanly(&x, &mut child, &log);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_broken_file_opens_the_window_with_its_errors_and_is_left_alone() {
    let x = Xvfb::start(W, H);
    let dir = std::env::temp_dir().join(format!("toonface-editor-broken-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("tmp");
    let broken = dir.join("broken.face");
    let text = "format = 1\nname = \"x\"\ncanvas = [10, 10]\n";
    std::fs::write(&broken, text).expect("writes");
    let out = dir.join("out.log");
    let mut child = open_editor(&x, &broken, &out);
    std::thread::sleep(Duration::from_millis(1500));
    let shot = x.screenshot();
    std::fs::write(
        std::env::temp_dir().join("toonface-editor-broken.png"),
        shot.to_png().expect("png"),
    )
    .expect("writes");
    x.xdotool(&["windowfocus", "--sync", &x.window_id()]);
    x.xdotool(&["key", "ctrl+shift+q"]);
    let status = wait_exit(&mut child);
    let log = std::fs::read_to_string(&out).unwrap_or_default();
    assert!(status.success(), "{log}");
    assert!(
        log.contains("broken.face:1:1: missing `points`"),
        "every error is listed: {log}"
    );
    assert_eq!(
        std::fs::read_to_string(&broken).expect("still there"),
        text,
        "nothing lost"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn in_a_real_window_edit_import_shows_the_drawing_rigged_and_ctrl_s_saves_it() {
    let dir = std::env::temp_dir().join(format!("toonface-import-gui-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let svg = dir.join("flushed.svg");
    std::fs::copy(common::root().join("tests/svg/twemoji/1f633.svg"), &svg).expect("copy");
    let log = dir.join("editor.log");
    let x = Xvfb::start(W, H);
    let mut child = open_editor_with(&x, &["edit", "--import", svg.to_str().expect("utf8")], &log);
    // The drawing fills the viewport: its yellow, its white eyes, its pink
    // cheeks are on the screen.
    let mut shot = x.screenshot();
    let count = |im: &toonface::render::Image, rgb: [u8; 3]| {
        im.rgba
            .chunks(4)
            .filter(|p| (0..3).all(|c| (p[c] as i32 - rgb[c] as i32).abs() <= 6))
            .count()
    };
    let t = Instant::now();
    while count(&shot, [0xff, 0xcc, 0x4d]) < 50_000 && t.elapsed() < Duration::from_secs(20) {
        std::thread::sleep(Duration::from_millis(200));
        shot = x.screenshot();
    }
    std::fs::write(dir.join("window.png"), shot.to_png().expect("png")).expect("write");
    assert!(
        count(&shot, [0xff, 0xcc, 0x4d]) >= 50_000,
        "the yellow face is drawn"
    );
    assert!(
        count(&shot, [0xf5, 0xf8, 0xfa]) >= 2_000,
        "the white eyes are drawn"
    );
    assert!(
        count(&shot, [0xff, 0x78, 0x92]) >= 2_000,
        "the pink cheeks are drawn"
    );
    // Ctrl+S saves flushed.face beside the drawing.
    let id = x.window_id();
    x.xdotool(&["windowfocus", "--sync", &id]);
    x.xdotool(&["key", "ctrl+s"]);
    let saved = dir.join("flushed.face");
    wait_for("the saved .face", Duration::from_secs(10), || {
        saved.exists()
    });
    let doc = file::load(&saved).expect("the saved face opens");
    assert_eq!(doc.design.name, "flushed");
    assert_eq!(
        doc.design
            .holes
            .iter()
            .filter(|h| h.feature.is_some())
            .count(),
        3
    );
    quit_cleanly(&x, &mut child, &log);
    let _ = std::fs::remove_dir_all(&dir);
}

// Five seeds, 1,500 random events each: a test each, so they run side by
// side and a failing seed runs by name.

/// With nothing happening the window draws nothing: a few frames as it
/// opens, then none over four seconds with no input, where a window that
/// drew continuously would show some 120 (the benchmark measures the CPU).
#[test]
fn in_a_real_window_the_idle_editor_sits_still() {
    let x = Xvfb::start(W, H);
    let dir = std::env::temp_dir().join(format!("toonface-idle-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    let log = dir.join("editor.log");
    let mut child = open_editor(&x, &dir.join("idle.face"), &log);
    wait_for("the panel", Duration::from_secs(60), || {
        log.with_extension("widgets").exists()
    });
    std::thread::sleep(Duration::from_secs(4));
    // Keys go to the focused window; a bare X server focuses none.
    let id = x.window_id();
    x.xdotool(&["windowfocus", "--sync", &id]);
    quit_cleanly(&x, &mut child, &log);
    let text = std::fs::read_to_string(&log).unwrap_or_default();
    // "presented N frames in T s", the window's last line.
    let frames: u64 = text
        .rsplit("presented ")
        .next()
        .and_then(|s| s.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no frame count in {text}"));
    assert!(frames < 30, "{frames} frames drawn by an idle Editor");
    let _ = std::fs::remove_dir_all(&dir);
}
