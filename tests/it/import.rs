//! SVG import as a designer uses it: `toonface edit --import`
//! on real emoji drawings (Twemoji, vendored under `tests/svg/twemoji`),
//! `toonface render` of the export on lavapipe with the validation layer
//! on, compared with resvg, the reference SVG renderer; and the automatic
//! rig: two eyes that blink to the face colour and a mouth that opens.

use crate::common;

use std::path::{Path, PathBuf};

use crate::common::bin::{run, text};
use glam::Vec2;
use toonface::face::{Color, PolygonKind};
use toonface::import::{self, Rigging, Role};
use toonface::render::Image;
use toonface::{Face, Motor, View};

const SIZE: u32 = 256;

/// The vendored smileys, in file name order.
fn smileys() -> Vec<PathBuf> {
    let dir = common::root().join("tests/svg/twemoji");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("tests/svg/twemoji")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "svg"))
        .collect();
    files.sort();
    assert_eq!(files.len(), 10, "ten smileys vendored");
    files
}

fn out_dir() -> PathBuf {
    let dir = common::root().join("target/import-check");
    std::fs::create_dir_all(&dir).expect("target/import-check");
    dir
}

fn stem(p: &Path) -> String {
    p.file_stem().expect("stem").to_string_lossy().into_owned()
}

/// `toonface edit --import` then `toonface render`, as a user runs them.
fn import_and_render(svg: &Path, rig: &str, set: &[&str]) -> Image {
    let dir = out_dir();
    let tfo = dir.join(format!("{}-{rig}.tfo", stem(svg)));
    let o = run(&[
        "edit",
        "--import",
        svg.to_str().expect("utf8"),
        "--rig",
        rig,
        "--export",
        tfo.to_str().expect("utf8"),
    ]);
    assert!(
        o.status.success(),
        "import {}: {}",
        svg.display(),
        text(&o.stderr)
    );
    let png = dir.join(format!("{}-{rig}{}.png", stem(svg), set.join("")));
    let (w, h, _) = size_of(&tree(svg));
    let size = format!("{w}x{h}");
    let mut args = vec![
        "render",
        tfo.to_str().expect("utf8"),
        "--size",
        &size,
        "--background",
        "ffffff",
        "--out",
        png.to_str().expect("utf8"),
    ];
    for s in set {
        args.extend(["--set", s]);
    }
    let o = run(&args);
    assert!(o.status.success(), "render: {}", text(&o.stderr));
    assert!(
        !text(&o.stderr).contains("validation"),
        "validation messages: {}",
        text(&o.stderr)
    );
    Image::from_png(&std::fs::read(&png).expect("png")).expect("decodes")
}

/// The drawing as resvg reads it.
fn tree(svg: &Path) -> resvg::usvg::Tree {
    let data = std::fs::read(svg).expect("svg");
    resvg::usvg::Tree::from_data(
        &data,
        &resvg::usvg::Options::default(),
        &resvg::usvg::Resolvers::default(),
    )
    .expect("resvg parses it")
}

/// The image size for a drawing, 256 on its longer side, and its scale.
fn size_of(tree: &resvg::usvg::Tree) -> (u32, u32, f32) {
    let size = tree.size();
    let s = SIZE as f32 / size.width().max(size.height());
    let (w, h) = (size.width() * s, size.height() * s);
    (w.round() as u32, h.round() as u32, s)
}

/// resvg's rendering of the drawing at that size, over white.
fn reference(svg: &Path) -> Image {
    let tree = tree(svg);
    let (w, h, s) = size_of(&tree);
    let mut pixmap = resvg::tiny_skia::Pixmap::new(w, h).expect("pixmap");
    pixmap.fill(resvg::tiny_skia::Color::WHITE);
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::from_scale(s, s),
        &mut pixmap.as_mut(),
    );
    // Opaque everywhere (over white), so premultiplied is straight.
    Image {
        width: w,
        height: h,
        rgba: pixmap.data().to_vec(),
    }
}

/// Channel difference within which two pixels are the same.
const SAME: i32 = 16;

/// The share of pixels that differ beyond anti-aliasing: a pixel counts
/// when its colour is not within the range of the other image's 3x3
/// neighbourhood (both ways round), so edges placed within a pixel and
/// smoothed differently do not count, and a missing or miscoloured shape
/// does.
fn differ_beyond_aa(a: &Image, b: &Image) -> (f64, Image) {
    assert_eq!((a.width, a.height), (b.width, b.height));
    let (w, h) = (a.width as i32, a.height as i32);
    let px = |im: &Image, x: i32, y: i32| {
        let i = ((y.clamp(0, h - 1) * w + x.clamp(0, w - 1)) * 4) as usize;
        [im.rgba[i], im.rgba[i + 1], im.rgba[i + 2]].map(i32::from)
    };
    let explained = |of: &Image, by: &Image, x: i32, y: i32| {
        let v = px(of, x, y);
        (0..3).all(|c| {
            let around = (-1..=1).flat_map(|dy| (-1..=1).map(move |dx| (dx, dy)));
            let (lo, hi) = around.fold((255, 0), |(lo, hi), (dx, dy)| {
                let n = px(by, x + dx, y + dy)[c];
                (lo.min(n), hi.max(n))
            });
            v[c] >= lo - SAME && v[c] <= hi + SAME
        })
    };
    let mut diff = Image {
        width: a.width,
        height: a.height,
        rgba: vec![255; a.rgba.len()],
    };
    let mut count = 0usize;
    for y in 0..h {
        for x in 0..w {
            if !(explained(a, b, x, y) && explained(b, a, x, y)) {
                count += 1;
                let i = ((y * w + x) * 4) as usize;
                diff.rgba[i..i + 3].copy_from_slice(&[255, 0, 0]);
            }
        }
    }
    (count as f64 / (w * h) as f64, diff)
}

/// Drawn for the tests: strokes, ring eyes (even-odd), translucency.
fn made() -> PathBuf {
    common::root().join("tests/svg/made/strokes-and-holes.svg")
}

#[test]
fn imports_render_like_resvg_pixel_for_pixel() {
    let mut rows = Vec::new();
    let mut worst: f64 = 0.0;
    for svg in smileys().into_iter().chain([made()]) {
        let expected = reference(&svg);
        for rig in ["auto", "none"] {
            let actual = import_and_render(&svg, rig, &[]);
            let (share, diff) = differ_beyond_aa(&actual, &expected);
            let dir = out_dir();
            let name = format!("{}-{rig}", stem(&svg));
            std::fs::write(
                dir.join(format!("{name}-resvg.png")),
                expected.to_png().unwrap(),
            )
            .expect("write");
            std::fs::write(dir.join(format!("{name}-diff.png")), diff.to_png().unwrap())
                .expect("write");
            rows.push(format!(
                "{name}: {:.3} % of pixels differ beyond anti-aliasing",
                share * 100.0
            ));
            worst = worst.max(share);
        }
    }
    println!("{}", rows.join("\n"));
    assert!(
        worst <= 0.02,
        "at most 2 % of pixels may differ (images in target/import-check):\n{}",
        rows.join("\n")
    );
}

fn load(svg: &Path) -> Result<(Face, import::Report), String> {
    let data = std::fs::read(svg).map_err(|e| e.to_string())?;
    let imported = import::svg(&data, &stem(svg), Rigging::Auto).map_err(|e| e.to_string())?;
    Ok((Face::new(imported.design), imported.report))
}

fn hole_area(face: &Face, set: &[(Motor, f32)], name: &str) -> f32 {
    let mut m = face.rest();
    for (motor, v) in set {
        m.set(*motor, *v);
    }
    let scene = face.pose(
        &m,
        View {
            width: SIZE,
            height: SIZE,
            scale: 1.0,
        },
    );
    let index = face
        .design()
        .holes
        .iter()
        .position(|h| h.polygon.name == name)
        .unwrap_or_else(|| panic!("hole {name:?} in the design"));
    let p = scene
        .polygons
        .iter()
        .find(|p| p.kind == PolygonKind::Hole && p.index == index)
        .expect("the hole in the scene");
    toonface::geometry::signed_area(scene.face(p)).abs()
}

/// Pixels whose centre is inside `outline` (face units) that show `color`.
fn pixels_of(image: &Image, face: &Face, outline: &[Vec2], color: Color) -> (usize, usize) {
    let canvas = face.design().canvas;
    let s = SIZE as f32 / canvas.max_element();
    let mut inside = 0;
    let mut showing = 0;
    for y in 0..SIZE {
        for x in 0..SIZE {
            let f = Vec2::new(
                (x as f32 + 0.5) / s - canvas.x / 2.0,
                canvas.y / 2.0 - (y as f32 + 0.5) / s,
            );
            if !import::contours::inside(outline, f) {
                continue;
            }
            inside += 1;
            let i = ((y * SIZE + x) * 4) as usize;
            let px = &image.rgba[i..i + 3];
            let close = [color.r, color.g, color.b]
                .iter()
                .zip(px)
                .all(|(a, b)| (*a as i32 - *b as i32).abs() <= 40);
            if close {
                showing += 1;
            }
        }
    }
    (inside, showing)
}

#[test]
fn auto_rig_finds_eyes_and_a_mouth_that_blink_and_open() {
    let mut failed = Vec::new();
    let mut rigged = 0;
    for svg in smileys() {
        let name = stem(&svg);
        let (face, report) = match load(&svg) {
            Ok(x) => x,
            Err(e) => {
                failed.push(format!("{name}: {e}"));
                continue;
            }
        };
        let r = &report.recognized;
        if !r.has_eyes_and_mouth() {
            failed.push(format!("{name}: {}", r.missing.join("; ")));
            continue;
        }
        // Blink: both upper lids to 0 leave no eye colour inside the eyes.
        let closed = import_and_render(&svg, "auto", &["Eru=0", "Elu=0"]);
        for eye in r.named(|x| matches!(x, Role::Eye(_))) {
            let hole = face
                .design()
                .holes
                .iter()
                .find(|h| h.polygon.name == eye)
                .expect("the eye is a hole");
            let (inside, showing) =
                pixels_of(&closed, &face, &hole.polygon.vertices, hole.polygon.color);
            assert!(
                inside > 20,
                "{name}: the eye {eye:?} covers {inside} pixels"
            );
            assert_eq!(
                showing, 0,
                "{name}: {showing} of {inside} pixels inside the closed eye {eye:?} still show its colour"
            );
            let open = import_and_render(&svg, "auto", &[]);
            let (_, at_rest) = pixels_of(&open, &face, &hole.polygon.vertices, hole.polygon.color);
            assert!(
                at_rest * 2 > inside,
                "{name}: the open eye {eye:?} shows its colour"
            );
        }
        // Mb opens the mouth.
        let mouth = r.named(|x| x == Role::Mouth)[0].to_string();
        let rest = hole_area(&face, &[], &mouth);
        let open = hole_area(&face, &[(Motor::Mb, 0.0)], &mouth);
        let change = (open - rest) / rest;
        println!(
            "{name}: mouth hole {rest:.0} -> {open:.0} face units² with Mb 0 ({:+.0} %)",
            change * 100.0
        );
        // Unless the mouth could not open without leaving the face, and
        // the report says so.
        let kept_on = r.notes.iter().any(|n| n.starts_with("Mb: its low end"));
        assert!(
            change >= 0.2 || kept_on,
            "{name}: Mb 0 changes the mouth's area by {change}"
        );
        rigged += 1;
    }
    // The record of what failed and why, beside the images.
    let record = format!("rigged {rigged} of 10\n{}\n", failed.join("\n"));
    std::fs::write(out_dir().join("rig.txt"), &record).expect("write");
    println!("{record}");
    assert!(
        rigged >= 8,
        "at least 8 of 10 rigged; failed:\n{}",
        failed.join("\n")
    );
}

#[test]
fn a_drawing_with_strokes_ring_eyes_and_brows_is_rigged_whole() {
    let (face, report) = load(&made()).expect("imports");
    let r = &report.recognized;
    let names = |pick: fn(Role) -> bool| r.named(pick).len();
    assert_eq!(names(|x| matches!(x, Role::Eye(_))), 2, "{report}");
    assert_eq!(names(|x| matches!(x, Role::Pupil(_))), 2, "{report}");
    assert_eq!(names(|x| matches!(x, Role::Brow(_))), 2, "{report}");
    assert_eq!(names(|x| x == Role::Mouth), 1, "{report}");
    // The outlined head and the cheeks stay free.
    assert_eq!(names(|x| x == Role::Free), 3, "{report}");
    // Ring eyes: the ring in its colour, its middle in the face's.
    let d = face.design();
    assert_eq!(d.holes.len(), 5, "two rings, their middles, the mouth");
    assert!(
        d.holes
            .iter()
            .filter(|h| h.polygon.color == d.face.color)
            .count()
            == 2
    );
    let printed = report.to_string();
    assert!(printed.contains("translucent group"), "{printed}");
}

/// Runs `edit --import` expecting a failure; nothing may be written.
fn refused(svg_text: &[u8], name: &str, extra: &[&str]) -> String {
    let dir = out_dir().join("refused");
    std::fs::create_dir_all(&dir).expect("dir");
    let svg = dir.join(name);
    std::fs::write(&svg, svg_text).expect("write");
    let out = dir.join(format!("{name}.tfo"));
    let face = dir.join(format!("{name}.face"));
    let _ = std::fs::remove_file(&out);
    let _ = std::fs::remove_file(&face);
    let mut args = vec![
        "edit",
        "--import",
        svg.to_str().expect("utf8"),
        "--export",
        out.to_str().expect("utf8"),
        "--save",
        face.to_str().expect("utf8"),
    ];
    args.extend(extra);
    let o = run(&args);
    let err = text(&o.stderr);
    assert!(
        !o.status.success(),
        "{name} was imported: {}",
        text(&o.stdout)
    );
    assert!(
        !out.exists() && !face.exists(),
        "{name}: an output file was written"
    );
    assert!(!err.contains("panicked"), "{err}");
    err
}

#[test]
fn bad_drawings_are_clear_errors_and_write_nothing() {
    let err = refused(b"GIF89a not a drawing", "picture.svg", &[]);
    assert!(err.contains("not an SVG drawing"), "{err}");
    let err = refused(b"<html><body>hello</body></html>", "page.svg", &[]);
    assert!(err.contains("not an SVG drawing"), "{err}");
    let empty = br##"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10">
        <path d="M1 1 L9 9" fill="none" stroke="none"/><rect width="4" height="4" fill="#f00" opacity="0"/></svg>"##;
    let err = refused(empty, "empty.svg", &[]);
    assert!(err.contains("no filled shape"), "{err}");
    // Two shapes side by side: neither encloses the other.
    let apart = br##"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 40 20">
        <circle cx="10" cy="10" r="8" fill="#fc0"/><circle cx="30" cy="10" r="8" fill="#0cf"/></svg>"##;
    let err = refused(apart, "apart.svg", &[]);
    assert!(
        err.contains("no shape encloses the others") && err.contains("--rig none"),
        "{err}"
    );
    // ... which --rig none imports as they are.
    let dir = out_dir().join("refused");
    let svg = dir.join("apart.svg");
    let out = dir.join("apart-none.tfo");
    let o = run(&[
        "edit",
        "--import",
        svg.to_str().expect("utf8"),
        "--rig",
        "none",
        "--export",
        out.to_str().expect("utf8"),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(
        text(&o.stdout).contains("free shapes: \"shape 1\", \"shape 2\""),
        "{}",
        text(&o.stdout)
    );
    toonface::face::tfo::load(&out).expect("the export loads");
    // Too many shapes.
    let mut many =
        String::from(r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 1000 1000">"#);
    for i in 0..2001 {
        many.push_str(&format!(
            r##"<rect x="{}" y="{}" width="10" height="10" fill="#123"/>"##,
            (i % 50) * 20,
            (i / 50) * 20
        ));
    }
    many.push_str("</svg>");
    let err = refused(many.as_bytes(), "many.svg", &[]);
    assert!(err.contains("more than 2000 polygons"), "{err}");
    let err = refused(b"", "missing.svg", &[]);
    assert!(err.contains("not an SVG drawing"), "{err}");
}

/// Shapes drawn before the face (hair behind a head) come in behind it, in
/// the drawing's order, and are drawn first.
#[test]
fn shapes_drawn_under_the_face_stay_behind_it() {
    let svg = br##"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
  <path id="hair" fill="#4a2e1e" d="M10 45 Q50 -5 90 45 L90 70 L10 70 Z"/>
  <circle id="head" cx="50" cy="52" r="36" fill="#f2c9a0"/>
  <ellipse id="eye-r" cx="37" cy="45" rx="6" ry="4" fill="#ffffff"/>
  <ellipse id="eye-l" cx="63" cy="45" rx="6" ry="4" fill="#ffffff"/>
  <circle cx="37" cy="45" r="2" fill="#222222"/>
  <circle cx="63" cy="45" r="2" fill="#222222"/>
  <ellipse id="mouth" cx="50" cy="68" rx="12" ry="4" fill="#7a2030"/>
  <circle id="mole" cx="70" cy="60" r="1.5" fill="#7a5030"/>
</svg>"##;
    let imported = import::svg(svg, "haired", Rigging::Auto).expect("imports");
    let d = &imported.design;
    assert!(
        imported.report.recognized.has_eyes_and_mouth(),
        "{}",
        imported.report
    );
    let free: Vec<&str> = d.free.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(d.behind, 1, "the hair behind: {free:?}");
    assert_eq!(free[0], "hair");
    assert!(
        free[1..].contains(&"mole"),
        "the mole over the face: {free:?}"
    );
    let face = Face::new(d.clone());
    let scene = face.pose(
        &face.rest(),
        toonface::geometry::View {
            width: 200,
            height: 200,
            scale: 1.0,
        },
    );
    use toonface::face::PolygonKind;
    assert_eq!(
        (scene.polygons[0].kind, scene.polygons[0].index),
        (PolygonKind::Free, 0),
        "the hair is drawn first"
    );
    let printed = imported.report.to_string();
    assert!(!printed.contains("over it here"), "{printed}");
}

#[test]
fn highlights_follow_the_gaze_and_close_with_the_eye() {
    let svg = common::root().join("tests/svg/made/highlights.svg");
    let (face, report) = load(&svg).expect("imports");
    let details = report.recognized.named(|x| matches!(x, Role::EyeDetail(_)));
    assert_eq!(details.len(), 2, "two highlights: {details:?}");
    let d = face.design();
    let view = View {
        width: SIZE,
        height: SIZE,
        scale: 1.0,
    };
    let rest = face.pose(&face.rest(), view);
    let mut look = face.rest();
    look.set(Motor::Prh, d.limits(Motor::Prh).max);
    look.set(Motor::Plh, d.limits(Motor::Plh).max);
    let looking = face.pose(&look, view);
    let of = |scene: &toonface::geometry::Scene, name: &str| {
        let p = scene
            .polygons
            .iter()
            .find(|p| {
                p.kind == PolygonKind::FeatureAttached
                    && d.feature_attached[p.index].polygon.name == name
            })
            .expect("the highlight is drawn");
        (scene.face(p).to_vec(), p.clip)
    };
    for (name, point) in details.iter().zip([
        toonface::face::ControlPoint::Pr,
        toonface::face::ControlPoint::Pl,
    ]) {
        let (at_rest, clip) = of(&rest, name);
        let (moved, _) = of(&looking, name);
        assert_eq!(
            clip,
            toonface::face::Clip::Hole,
            "{name} shows only in the eye"
        );
        let gaze = looking.points[point.index()] - rest.points[point.index()];
        assert!(gaze.length() > 1.0, "the pupil moved by {gaze}");
        for (a, b) in at_rest.iter().zip(&moved) {
            assert!(
                ((*b - *a) - gaze).length() < 1e-3,
                "{name} moves with its pupil"
            );
        }
    }
    // Shut, the highlights are gone with the eye: no white left inside the
    // eyes' rest outlines but the lid line.
    let shut = import_and_render(&svg, "auto", &["Eru=0", "Elu=0"]);
    for eye in report.recognized.named(|x| matches!(x, Role::Eye(_))) {
        let hole = d.holes.iter().find(|h| h.polygon.name == eye).expect("eye");
        let (inside, white) = pixels_of(
            &shut,
            &face,
            &hole.polygon.vertices,
            Color::rgb(255, 255, 255),
        );
        assert!(
            inside > 20 && white == 0,
            "{eye}: {white} of {inside} pixels white when shut"
        );
    }
}

/// How far (pixels) `p` lies outside `outline`: 0 inside.
fn outside_by(p: Vec2, outline: &[Vec2]) -> f32 {
    let n = outline.len();
    let mut inside = false;
    for i in 0..n {
        let (a, b) = (outline[i], outline[(i + 1) % n]);
        if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x) {
            inside = !inside;
        }
    }
    if inside {
        return 0.0;
    }
    (0..n)
        .map(|i| {
            let (a, b) = (outline[i], outline[(i + 1) % n]);
            let ab = b - a;
            let t = ((p - a).dot(ab) / ab.length_squared().max(1e-12)).clamp(0.0, 1.0);
            (a + ab * t - p).length()
        })
        .fold(f32::INFINITY, f32::min)
}

/// Every mouth motor at both ends of its range keeps the mouth, and what
/// is drawn over it, on the face (at 400×400); a range the rig shortened
/// says so.
#[test]
fn the_mouth_stays_on_the_face_at_every_end_of_every_range() {
    use toonface::face::{Clip, Feature};
    let view = View {
        width: 400,
        height: 400,
        scale: 1.0,
    };
    let mut worst: (f32, String) = (0.0, String::new());
    let mut told = Vec::new();
    for svg in smileys() {
        let name = stem(&svg);
        let Ok((face, report)) = load(&svg) else {
            continue;
        };
        told.extend(
            report
                .recognized
                .notes
                .iter()
                .map(|n| format!("{name}: {n}")),
        );
        let d = face.design();
        for motor in [Motor::Mb, Motor::Mrh, Motor::Mlh, Motor::Mrv, Motor::Mlv] {
            for v in [0.0, 100.0] {
                let mut m = face.rest();
                m.set(motor, v);
                let scene = face.pose(&m, view);
                let outline = scene
                    .polygons
                    .iter()
                    .find(|p| p.kind == PolygonKind::Face)
                    .map(|p| scene.image(p).to_vec())
                    .expect("a face");
                for p in &scene.polygons {
                    let mouth = match p.kind {
                        PolygonKind::Hole => d.holes[p.index].feature == Some(Feature::Mouth),
                        PolygonKind::FeatureAttached => {
                            d.feature_attached[p.index].feature == Feature::Mouth
                                && p.clip != Clip::Hole
                        }
                        _ => false,
                    };
                    if !mouth {
                        continue;
                    }
                    for v2 in scene.image(p) {
                        let by = outside_by(*v2, &outline);
                        if by > worst.0 {
                            worst = (by, format!("{name}: {motor:?}={v}"));
                        }
                    }
                }
            }
        }
    }
    eprintln!(
        "the mouth's worst reach past the face: {:.1} px ({})",
        worst.0, worst.1
    );
    eprintln!("shortened: {told:#?}");
    assert!(
        worst.0 <= 1.0,
        "{:.1} px past the face at {}",
        worst.0,
        worst.1
    );
    // 😛's tongue hangs to its chin: its jaw was kept from dropping, and
    // the report says so.
    assert!(
        told.iter()
            .any(|n| n.starts_with("1f61b: Mb: its low end was brought in")),
        "{told:?}"
    );
}

/// The survey of Twemoji's animal faces (vendored under
/// `tests/svg/twemoji-animals`): which get a rigged nose and ears, and why
/// the others do not. The figures go in the README; the test holds them.
#[test]
fn twemoji_animal_faces_get_their_noses_and_ears_rigged() {
    use toonface::face::{ControlPoint as P, Part};
    let dir = common::root().join("tests/svg/twemoji-animals");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("tests/svg/twemoji-animals")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "svg"))
        .collect();
    files.sort();
    assert_eq!(files.len(), 24, "the animal faces vendored");
    let (mut noses, mut ears, mut rows) = (Vec::new(), Vec::new(), Vec::new());
    for f in &files {
        let name = stem(f);
        let (face, report) = match load(f) {
            Ok(x) => x,
            Err(e) => {
                rows.push(format!("{name}: not rigged: {e}"));
                continue;
            }
        };
        let d = face.design();
        let why = |what: &str| {
            report
                .recognized
                .missing
                .iter()
                .find(|m| m.starts_with(what))
                .cloned()
                .unwrap_or_default()
        };
        if d.has(Part::Nose) {
            noses.push(name.clone());
            // The wrinkle moves the nose's shape.
            let rest = face.pose(&face.rest(), View::default());
            let mut m = face.rest();
            m.set(Motor::Nt, 100.0);
            let up = face.pose(&m, View::default());
            assert_ne!(
                rest.face_vertices, up.face_vertices,
                "{name}: the nose moves"
            );
        }
        if d.has(Part::Ears) {
            ears.push(name.clone());
            // The ears' tips lie above their bases, one each side.
            let (r, l) = (d.point(P::Ear), d.point(P::Eal));
            assert!(r.x < l.x, "{name}: the right ear is on the viewer's left");
        }
        rows.push(format!(
            "{name}: nose {}, ears {}{}{}",
            if d.has(Part::Nose) { "yes" } else { "no" },
            if d.has(Part::Ears) { "yes" } else { "no" },
            if d.has(Part::Nose) {
                String::new()
            } else {
                format!("; {}", why("nose"))
            },
            if d.has(Part::Ears) {
                String::new()
            } else {
                format!("; {}", why("ears"))
            },
        ));
    }
    eprintln!(
        "Twemoji animal faces: {} of {} with a rigged nose, {} with rigged ears\n{}",
        noses.len(),
        files.len(),
        ears.len(),
        rows.join("\n")
    );
    // The bear gets both; the cat, whose ears are part of its head's
    // outline, a nose only; the fox ears (its nose sits on its muzzle's
    // outline, not a shape of its own).
    for (name, nose, ear) in [
        ("1f43b", true, true),
        ("1f431", true, false),
        ("1f98a", false, true),
    ] {
        assert_eq!(noses.contains(&name.to_string()), nose, "{name} nose");
        assert_eq!(ears.contains(&name.to_string()), ear, "{name} ears");
    }
    assert!(
        noses.len() >= 7 && ears.len() >= 12,
        "{} noses, {} ears",
        noses.len(),
        ears.len()
    );
    // No smiley gets a nose or ears it does not have.
    for f in smileys() {
        let (face, _) = load(&f).expect("imports");
        let d = face.design();
        assert!(!d.has(Part::Nose) && !d.has(Part::Ears), "{}", stem(&f));
    }
}
