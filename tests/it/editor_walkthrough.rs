//! The README's designer's walkthrough, done for real: a cat face built
//! from `toonface edit cat.face` (a file that does not exist yet) in a real
//! window under Xvfb, with xdotool's mouse and keys only: the pen, ears
//! behind the head, renaming, mirroring, slit pupils, the preview, save and
//! export. The saved file passes `check` and renders as the README shows
//! (`tests/images/cat/rest.png`). With `TOONFACE_WALKTHROUGH=DIR` each
//! step's screenshot is written there (half size), as the README's are.
//!
//! And a short monkey test in the real window: random clicks, drags and
//! keys, after which the Editor still runs and quits cleanly.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant};

use crate::common::x11::Xvfb;
use toonface::editor::file;
use toonface::face::{ControlPoint, Face, PupilShape};
use toonface::geometry::View;
use toonface::render::Image;

const W: u32 = 1280;
const H: u32 = 800;
const SCALE: f32 = 0.85;

struct Window {
    x: Xvfb,
    child: std::process::Child,
    log: PathBuf,
    face: Face,
}

impl Window {
    fn open(args: &[&str], dir: &Path) -> Window {
        let x = Xvfb::start(W, H);
        let log = dir.join("editor.log");
        for _ in 0..3 {
            // A widgets file left by an earlier window of this folder must
            // not pass for this one's.
            let _ = std::fs::remove_file(log.with_extension("widgets"));
            let mut child = common::bin::toonface()
                .args(args)
                .current_dir(dir)
                .env("TOONFACE_EDITOR_WIDGETS", log.with_extension("widgets"))
                .env("DISPLAY", &x.display)
                .env_remove("WAYLAND_DISPLAY")
                .env("RUST_LOG", "info")
                .stdout(Stdio::null())
                .stderr(std::fs::File::create(&log).expect("log"))
                .spawn()
                .expect("runs");
            let t = Instant::now();
            while t.elapsed() < Duration::from_secs(60) {
                let up = !x
                    .xdotool(&["search", "--name", "toonface edit"])
                    .trim()
                    .is_empty();
                if up && log.with_extension("widgets").exists() {
                    // The blank template is the default face's geometry.
                    let face = Face::default_face();
                    std::thread::sleep(Duration::from_millis(800));
                    return Window {
                        x,
                        child,
                        log,
                        face,
                    };
                }
                if let Ok(Some(_)) = child.try_wait() {
                    break;
                }
                std::thread::sleep(Duration::from_millis(100));
            }
            let _ = child.kill();
            let _ = child.wait();
        }
        panic!(
            "no editor window: {}",
            std::fs::read_to_string(&log).unwrap_or_default()
        );
    }

    /// The middle of the control the Editor drew as `name`.
    fn control(&self, name: &str) -> (i32, i32) {
        common::editor_control(&self.log.with_extension("widgets"), name)
    }

    fn move_to(&self, (x, y): (i32, i32)) {
        self.x
            .xdotool(&["mousemove", "--sync", &x.to_string(), &y.to_string()]);
    }

    fn click_at(&self, at: (i32, i32)) {
        self.move_to(at);
        std::thread::sleep(Duration::from_millis(60));
        self.x.xdotool(&["click", "1"]);
        // More than egui's double-click window, so clicks stay single.
        std::thread::sleep(Duration::from_millis(450));
    }

    fn press(&self, name: &str) {
        let at = self.control(name);
        self.click_at(at);
    }

    /// Keys go to the focused window; a bare X server focuses none.
    fn focus(&self) {
        self.x
            .xdotool(&["windowfocus", "--sync", &self.x.window_id()]);
    }

    fn key(&self, keys: &str) {
        self.focus();
        self.x.xdotool(&["key", keys]);
        std::thread::sleep(Duration::from_millis(300));
    }

    fn type_text(&self, text: &str) {
        self.focus();
        self.x.xdotool(&["type", "--delay", "40", text]);
        std::thread::sleep(Duration::from_millis(300));
    }

    fn drag(&self, from: (i32, i32), to: (i32, i32)) {
        self.move_to(from);
        self.x.xdotool(&["mousedown", "1"]);
        for k in 1..=8 {
            std::thread::sleep(Duration::from_millis(50));
            let x = from.0 + (to.0 - from.0) * k / 8;
            let y = from.1 + (to.1 - from.1) * k / 8;
            self.move_to((x, y));
        }
        std::thread::sleep(Duration::from_millis(150));
        self.x.xdotool(&["mouseup", "1"]);
        std::thread::sleep(Duration::from_millis(400));
    }

    /// Where a point of the face (units) is on the screen at rest.
    fn at(&self, x: f32, y: f32) -> (i32, i32) {
        let scene = self.face.pose(
            &self.face.rest(),
            View {
                width: W,
                height: H,
                scale: SCALE,
            },
        );
        let s = scene.projection.project(glam::Vec2::new(x, y));
        (s.x.round() as i32, s.y.round() as i32)
    }

    /// Draws a polygon with the pen through these face points.
    fn pen(&self, points: &[(f32, f32)]) {
        for (x, y) in points {
            self.click_at(self.at(*x, *y));
        }
        self.key("Return");
    }

    /// Gives the selected polygon a colour, typed as its hex code.
    fn colour(&self, hex: &str) {
        self.press("colour hex");
        self.key("ctrl+a");
        self.type_text(hex);
        self.key("Return");
        self.press("Apply colour");
    }

    /// Renames the selected polygon.
    fn rename(&self, name: &str) {
        self.press("polygon name");
        self.key("ctrl+a");
        self.type_text(name);
        self.key("Return");
    }

    fn quit(mut self) {
        self.focus();
        self.x.xdotool(&["key", "ctrl+shift+q"]);
        self.exits();
    }

    /// Waits (15 s at most) for a clean exit with no validation message
    /// and no panic in the log.
    fn exits(&mut self) {
        let t = Instant::now();
        let status = loop {
            if let Ok(Some(s)) = self.child.try_wait() {
                break s;
            }
            assert!(t.elapsed() < Duration::from_secs(15), "the Editor quits");
            std::thread::sleep(Duration::from_millis(50));
        };
        let log = std::fs::read_to_string(&self.log).unwrap_or_default();
        assert!(status.success(), "{log}");
        assert!(!log.contains("vulkan validation:"), "{log}");
        assert!(!log.contains("panicked"), "{log}");
    }
}

/// Half size, for the README.
fn half(img: &Image) -> Image {
    let (w, h) = (img.width / 2, img.height / 2);
    let mut rgba = Vec::with_capacity((w * h * 4) as usize);
    for y in 0..h {
        for x in 0..w {
            for c in 0..4 {
                let p = |dx: u32, dy: u32| {
                    img.rgba[(((2 * y + dy) * img.width + 2 * x + dx) * 4 + c) as usize] as u32
                };
                rgba.push(((p(0, 0) + p(1, 0) + p(0, 1) + p(1, 1) + 2) / 4) as u8);
            }
        }
    }
    Image {
        width: w,
        height: h,
        rgba,
    }
}

#[test]
fn a_designer_builds_a_cat_in_the_window_from_a_new_file() {
    let dir = std::env::temp_dir().join(format!("toonface-cat-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    let shots = std::env::var_os("TOONFACE_WALKTHROUGH").map(PathBuf::from);
    let w = Window::open(&["edit", "cat.face", "--template", "blank"], &dir);
    let shot = |name: &str| {
        std::thread::sleep(Duration::from_millis(400));
        let img = w.x.screenshot();
        if let Some(out) = &shots {
            std::fs::create_dir_all(out).expect("dir");
            let png = half(&img).to_png().expect("png");
            std::fs::write(out.join(format!("{name}.png")), png).expect("writes");
        }
        img
    };
    let title = w.x.xdotool(&["getwindowname", &w.x.window_id()]);
    assert!(
        title.contains("cat.face"),
        "the title names the file: {title}"
    );
    shot("1-new");

    // Ears behind the head: the pen, kind "behind", three points.
    w.press("kind behind");
    w.press("mode Pen");
    w.pen(&[(95.0, 210.0), (215.0, 370.0), (230.0, 150.0)]);
    w.rename("ear left");
    w.colour("b8743f");
    w.press("Mirror onto");
    w.press("mirror onto a new copy");
    shot("2-ears-behind");

    // A nose and whiskers over the face.
    w.press("kind free");
    w.pen(&[(-22.0, 45.0), (22.0, 45.0), (0.0, 18.0)]);
    w.rename("nose");
    w.colour("e0788a");
    w.pen(&[(45.0, 20.0), (230.0, 45.0), (45.0, 12.0)]);
    w.rename("whisker left");
    w.colour("3b2a26");
    w.press("Mirror onto");
    w.press("mirror onto a new copy");
    w.pen(&[(45.0, 2.0), (230.0, -20.0), (45.0, -6.0)]);
    w.rename("whisker low left");
    w.colour("3b2a26");
    w.press("Mirror onto");
    w.press("mirror onto a new copy");
    shot("3-nose-whiskers");

    // A round muzzle from four smooth points, made a hole that follows
    // nothing (cut out of the face, it stays put when the mouth opens).
    w.press("smooth points");
    w.pen(&[(-78.0, -32.0), (0.0, -100.0), (78.0, -32.0), (0.0, 28.0)]);
    w.press("smooth points");
    w.rename("muzzle");
    w.colour("f6dcc0");
    w.press("Role");
    w.move_to(w.control("role menu hole"));
    std::thread::sleep(Duration::from_millis(400));
    w.press("role hole none");
    shot("3a-muzzle-hole");
    // The nose is the nose: its tip and wings fitted to it, it wrinkles.
    w.press("mode Shape");
    // Away from the muzzle's top point (a click near it selects the point).
    w.key("Escape");
    w.key("Escape");
    w.click_at(w.at(0.0, 41.0));
    w.press("Role");
    w.move_to(w.control("role menu the feature itself"));
    std::thread::sleep(Duration::from_millis(400));
    w.press("role nose");
    shot("3b-muzzle-nose");

    // Slit pupils: polygons, then squeezed by the frame's side handle and
    // stretched by its top one (the other pupil follows, mirrored).
    w.press("mode Shape");
    w.press("pupils polygon");
    let d = Face::default_face().design().clone();
    let pr = d.point(ControlPoint::Pr);
    w.click_at(w.at(pr.x, pr.y));
    // The pupil's middle to its left handle, squeezed to a third.
    let (mx, _) = w.at(pr.x, pr.y);
    let (lx, ly) = w.control("frame left");
    w.drag((lx, ly), (mx - (mx - lx) / 3, ly));
    let (tx, ty) = w.control("frame top");
    w.drag((tx, ty), (tx, ty - 8));
    shot("4-slit-pupils");

    // Cat's eyes: each eye hole yellow-green (a click on the white of it).
    // (The white beside each pupil, between the lids.)
    let lids = (d.point(ControlPoint::Eru).y + d.point(ControlPoint::Erl).y) / 2.0;
    for x in [pr.x - 28.0, -(pr.x - 28.0)] {
        w.click_at(w.at(x, lids));
        w.colour("c9d65a");
    }
    shot("4b-colours");

    // Symmetric lids: the right upper lid dragged down a little, the left
    // one follows.
    w.press("symmetric");
    w.press("mode Control points");
    let eru = d.point(ControlPoint::Eru);
    let from = w.at(eru.x, eru.y);
    w.drag(from, (from.0, from.1 + 6));
    shot("4c-symmetric-lids");

    // The preview: the face as the Animator moves it.
    w.press("mode Preview");
    w.press("Smile");
    shot("5-preview");
    w.press("mode Shape");

    // Save and export.
    w.x.xdotool(&["windowfocus", "--sync", &w.x.window_id()]);
    w.key("ctrl+s");
    w.key("ctrl+e");
    let saved = dir.join("cat.face");
    let t = Instant::now();
    while !(saved.exists() && dir.join("cat.tfo").exists()) {
        assert!(t.elapsed() < Duration::from_secs(10), "saved and exported");
        std::thread::sleep(Duration::from_millis(100));
    }
    shot("6-saved");
    w.quit();

    let doc = file::load(&saved).expect("the saved face opens");
    let d = &doc.design;
    let names: Vec<&str> = d.free.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(d.behind, 2, "both ears behind: {names:?}");
    assert_eq!(&names[..2], ["ear left", "ear right"]);
    for n in [
        "whisker left",
        "whisker right",
        "whisker low left",
        "whisker low right",
    ] {
        assert!(names.contains(&n), "{n} in {names:?}");
    }
    assert!(
        doc.mirrors
            .contains(&("ear left".into(), "ear right".into()))
    );
    // The muzzle: a hole that follows nothing, a curve through its four
    // smooth points, round (many vertices).
    let muzzle = d
        .holes
        .iter()
        .find(|h| h.polygon.name == "muzzle")
        .expect("the muzzle is a hole");
    assert_eq!(muzzle.feature, None);
    let curve = muzzle.polygon.curve.as_ref().expect("drawn as a curve");
    assert!(curve.knots.len() == 4 && curve.knots.iter().all(|k| k.smooth));
    assert!(
        muzzle.polygon.vertices.len() >= 24,
        "{}",
        muzzle.polygon.vertices.len()
    );
    // The nose follows the nose's points.
    let nose = d.feature_attached.iter().find(|p| p.polygon.name == "nose");
    assert!(nose.is_some_and(|n| n.feature == toonface::face::Feature::Nose));
    assert!(d.has(toonface::face::Part::Nose));
    // Both upper lids moved, by the same.
    let start = Face::default_face().design().clone();
    let (r, l) = (d.point(ControlPoint::Eru), d.point(ControlPoint::Elu));
    let (dr, dl) = (
        r - start.point(ControlPoint::Eru),
        l - start.point(ControlPoint::Elu),
    );
    assert!(
        dr.y < -1.0 && (dr.y - dl.y).abs() < 1e-3 && (dr.x + dl.x).abs() < 1e-3,
        "{dr} {dl}"
    );
    assert!(doc.symmetric);
    let PupilShape::Polygon(vs) = &d.pupils[0].shape else {
        panic!("polygon pupils");
    };
    let (min, max) = vs
        .iter()
        .fold((glam::Vec2::MAX, glam::Vec2::MIN), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    let size = max - min;
    assert!(size.x < 0.6 * size.y, "slit pupils: {size}");
    // The export passes check and renders as the README shows.
    let check = common::bin::toonface()
        .args(["check", "cat.tfo"])
        .current_dir(&dir)
        .output()
        .expect("runs");
    assert!(
        check.status.success(),
        "{}",
        String::from_utf8_lossy(&check.stdout)
    );
    let png = dir.join("cat.png");
    let render = common::bin::toonface()
        .args(["render", "cat.tfo", "--out", "cat.png", "--size", "480x480"])
        .current_dir(&dir)
        .output()
        .expect("runs");
    assert!(
        render.status.success(),
        "{}",
        String::from_utf8_lossy(&render.stderr)
    );
    let img = Image::from_png(&std::fs::read(&png).expect("rendered")).expect("png");
    common::check_golden("cat/rest", &img).unwrap_or_else(|e| panic!("{e}"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_monkey_in_the_real_window_cannot_break_it() {
    use rand::{Rng, SeedableRng};
    let dir = std::env::temp_dir().join(format!("toonface-xmonkey-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    let w = Window::open(&["edit", "monkey.face"], &dir);
    let mut rng = rand::rngs::SmallRng::seed_from_u64(23);
    let keys = [
        "ctrl+z",
        "ctrl+z",
        "ctrl+y",
        "ctrl+shift+z",
        "Delete",
        "BackSpace",
        "Escape",
        "Return",
        "Tab",
        "Up",
        "Left",
        "bracketleft",
        "plus",
        "minus",
        "a",
    ];
    let events = 300;
    w.focus();
    for _ in 0..events {
        let at = (rng.random_range(0..W as i32), rng.random_range(0..H as i32));
        match rng.random_range(0..4) {
            0 => {
                w.move_to(at);
                w.x.xdotool(&["click", if rng.random_bool(0.8) { "1" } else { "3" }]);
            }
            1 => {
                let to = (
                    at.0 + rng.random_range(-60..60),
                    at.1 + rng.random_range(-60..60),
                );
                w.move_to(at);
                w.x.xdotool(&["mousedown", "1"]);
                w.move_to(to);
                w.x.xdotool(&["mouseup", "1"]);
            }
            2 => {
                w.x.xdotool(&["key", keys[rng.random_range(0..keys.len())]]);
            }
            _ => w.move_to(at),
        }
    }
    // Still there, and still answering: Escape closes any menu, and a
    // quit with unsaved changes asks first.
    std::thread::sleep(Duration::from_millis(500));
    let mut w = w;
    assert!(
        w.child.try_wait().expect("waits").is_none(),
        "the Editor survived {events} random events: {}",
        std::fs::read_to_string(&w.log).unwrap_or_default()
    );
    w.key("Escape");
    w.key("Escape");
    w.quit_without_saving();
    let _ = std::fs::remove_dir_all(&dir);
}

/// Killed with unsaved work, the next `edit` of the file offers the
/// autosave, and restoring it gives the work back.
#[test]
fn after_a_kill_the_next_edit_offers_the_work_back() {
    let dir = std::env::temp_dir().join(format!("toonface-restore-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    let mut w = Window::open(&["edit", "lost.face"], &dir);
    // Select the nose (a click on it); 25 nudges up: past the autosave's
    // 20 actions.
    let d = Face::default_face().design().clone();
    let nose = &d
        .free
        .iter()
        .find(|p| p.name == "nose")
        .expect("nose")
        .vertices;
    let mid = nose.iter().copied().sum::<glam::Vec2>() / nose.len() as f32;
    w.click_at(w.at(mid.x, mid.y));
    w.move_to((1000, 700));
    w.focus();
    for _ in 0..25 {
        w.x.xdotool(&["key", "Up"]);
        std::thread::sleep(Duration::from_millis(40));
    }
    let autosave = dir.join(".lost.face.autosave");
    let t = Instant::now();
    while !autosave.exists() {
        assert!(
            t.elapsed() < Duration::from_secs(10),
            "the autosave is written"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    std::thread::sleep(Duration::from_millis(500));
    w.child.kill().expect("killed");
    let _ = w.child.wait();
    assert!(!dir.join("lost.face").exists(), "never saved");
    drop(w);
    let w = Window::open(&["edit", "lost.face"], &dir);
    w.press("Restore it");
    w.x.xdotool(&["windowfocus", "--sync", &w.x.window_id()]);
    w.key("ctrl+s");
    let saved = dir.join("lost.face");
    let t = Instant::now();
    while !saved.exists() {
        assert!(t.elapsed() < Duration::from_secs(10), "saved");
        std::thread::sleep(Duration::from_millis(100));
    }
    w.quit();
    let doc = file::load(&saved).expect("opens");
    let nose = |d: &toonface::face::Design| {
        d.free
            .iter()
            .find(|p| p.name == "nose")
            .expect("nose")
            .vertices[0]
    };
    let moved = nose(&doc.design) - nose(Face::default_face().design());
    assert!(
        moved.y >= 20.0 && moved.x == 0.0,
        "the nudges came back: {moved}"
    );
    assert!(!autosave.exists(), "saved: the autosave is gone");
    let _ = std::fs::remove_dir_all(&dir);
}

impl Window {
    /// Ctrl+Shift+Q, and "Quit without saving" when it asks.
    fn quit_without_saving(mut self) {
        self.focus();
        self.x.xdotool(&["key", "ctrl+shift+q"]);
        std::thread::sleep(Duration::from_millis(500));
        if self.child.try_wait().expect("waits").is_none() {
            self.press("Quit without saving");
        }
        self.exits();
    }
}

/// A sketch is drawn over the face at its opacity, for tracing; under it
/// by the toggle (then the opaque face hides it).
#[test]
fn the_sketch_is_over_the_face_at_half_opacity_and_under_it_by_the_toggle() {
    let dir = std::env::temp_dir().join(format!("toonface-sketch-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    // A red square, 200 face units wide, over the face's middle.
    let red = Image {
        width: 100,
        height: 100,
        rgba: [255, 0, 0, 255].repeat(100 * 100),
    };
    std::fs::write(dir.join("red.png"), red.to_png().expect("png")).expect("writes");
    let mut doc = toonface::editor::Doc::default_face();
    for line in ["sketch red.png", "scale-sketch 2"] {
        let a = toonface::editor::Action::parse(line).expect("parses");
        toonface::editor::apply::apply(&mut doc, &a).expect(line);
    }
    let face_file = dir.join("traced.face");
    std::fs::write(&face_file, file::save_face(&doc)).expect("writes");
    let w = Window::open(&["edit", "traced.face"], &dir);
    let skin = doc.design.face.color;
    // A point of the face under the sketch (below the nose, above the
    // mouth), on the screen.
    let (x, y) = w.at(60.0, -40.0);
    let pixel = |img: &Image| img.pixel(x as u32, y as u32);
    let t = Instant::now();
    let mut over = pixel(&w.x.screenshot());
    while over[1] as i32 > skin.g as i32 - 40 && t.elapsed() < Duration::from_secs(20) {
        std::thread::sleep(Duration::from_millis(200));
        over = pixel(&w.x.screenshot());
    }
    // Half red, half skin.
    let half = |s: u8, r: u8| ((s as u32 + r as u32) / 2) as i32;
    assert!(
        (over[0] as i32 - half(skin.r, 255)).abs() <= 12
            && (over[1] as i32 - half(skin.g, 0)).abs() <= 12,
        "over the face at half opacity: {over:?} (skin {skin:?})"
    );
    w.press("Under the face");
    std::thread::sleep(Duration::from_millis(600));
    let under = pixel(&w.x.screenshot());
    assert!(
        (under[0] as i32 - skin.r as i32).abs() <= 6
            && (under[1] as i32 - skin.g as i32).abs() <= 6,
        "under the opaque face, hidden: {under:?}"
    );
    w.quit_without_saving();
    let _ = std::fs::remove_dir_all(&dir);
}
