//! SVG import (issue 17) as a designer uses it: `toonface edit --import`
//! on real emoji drawings (Twemoji, vendored under `tests/svg/twemoji`),
//! `toonface render` of the export on lavapipe with the validation layer
//! on, compared with resvg, the reference SVG renderer; and the automatic
//! rig: two eyes that blink to the face colour and a mouth that opens.

mod common;

use std::path::{Path, PathBuf};

use common::bin::{run, text};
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
    let size = format!("{SIZE}x{SIZE}");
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

/// resvg's rendering of the drawing at the same size, over white.
fn reference(svg: &Path) -> Image {
    let data = std::fs::read(svg).expect("svg");
    let tree = resvg::usvg::Tree::from_data(
        &data,
        &resvg::usvg::Options::default(),
        &resvg::usvg::Resolvers::default(),
    )
    .expect("resvg parses it");
    let mut pixmap = resvg::tiny_skia::Pixmap::new(SIZE, SIZE).expect("pixmap");
    pixmap.fill(resvg::tiny_skia::Color::WHITE);
    let s = SIZE as f32 / tree.size().width().max(tree.size().height());
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::from_scale(s, s),
        &mut pixmap.as_mut(),
    );
    // Opaque everywhere (over white), so premultiplied is straight.
    Image {
        width: SIZE,
        height: SIZE,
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

#[test]
fn imports_render_like_resvg_pixel_for_pixel() {
    let mut rows = Vec::new();
    let mut worst: f64 = 0.0;
    for svg in smileys() {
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
        assert!(
            change >= 0.2,
            "{name}: Mb 0 changes the mouth's area by {change}"
        );
        rigged += 1;
    }
    println!("rigged {rigged} of 10; failed: {failed:?}");
    assert!(
        rigged >= 8,
        "at least 8 of 10 rigged; failed:\n{}",
        failed.join("\n")
    );
}
