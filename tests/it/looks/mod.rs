//! The look book: every sample face and every vendored Twemoji
//! face as a viewer sees it while it talks and blinks, one contact sheet a
//! face, and the figures that say a shut mouth shows, an open one is round,
//! what is in the mouth stays in the face, shut eyes show a lid, and the
//! visemes read.

use glam::Vec2;
use toonface::Motor;
use toonface::face::{Color, Face, Feature, MotorState, PolygonKind};
use toonface::geometry::{Scene, View};
use toonface::import::{self, Rigging};
use toonface::render::{Image, Renderer};
use toonface::speech::viseme::Viseme;

use crate::common::{self, BACKGROUND};

/// The sample faces, then the Twemoji faces, imported as a designer would.
fn faces() -> Vec<(String, Face)> {
    let mut out: Vec<(String, Face)> = ["default", "kit", "professor", "robot"]
        .into_iter()
        .map(|n| (n.to_string(), common::load(&format!("faces/{n}.tfo"))))
        .collect();
    let dir = common::root().join("tests/svg/twemoji");
    let mut svgs: Vec<_> = std::fs::read_dir(&dir)
        .expect("tests/svg/twemoji")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "svg"))
        .collect();
    svgs.sort();
    for svg in svgs {
        let stem = svg.file_stem().unwrap().to_string_lossy().into_owned();
        let data = std::fs::read(&svg).expect("read svg");
        let imported = import::svg(&data, &stem, Rigging::Auto).expect("imports");
        out.push((stem, Face::new(imported.design)));
    }
    out
}

const SAMPLES: usize = 4;

/// The frames of a sheet: name and pose.
fn frames(face: &Face) -> Vec<(&'static str, MotorState)> {
    let set = |pairs: &[(Motor, f32)]| {
        let mut m = face.rest();
        for (motor, v) in pairs {
            m.set(*motor, *v);
        }
        m
    };
    vec![
        ("rest", face.rest()),
        ("wide open", set(&[(Motor::Mb, 0.0)])),
        ("shut", set(&[(Motor::Mb, 100.0)])),
        ("mid-blink", set(&[(Motor::Eru, 50.0), (Motor::Elu, 50.0)])),
        ("eyes shut", set(&[(Motor::Eru, 0.0), (Motor::Elu, 0.0)])),
        (
            "smile",
            set(&[
                (Motor::Mrv, 100.0),
                (Motor::Mlv, 100.0),
                (Motor::Mrh, 0.0),
                (Motor::Mlh, 100.0),
            ]),
        ),
        ("turn", set(&[(Motor::Hh, 30.0)])),
        ("viseme B", Viseme::B.pose(face)),
        ("viseme D", Viseme::D.pose(face)),
        ("viseme F", Viseme::F.pose(face)),
    ]
}

fn view(size: u32) -> View {
    View {
        width: size,
        height: size,
        scale: 1.0,
    }
}

/// Frames side by side, `columns` a row.
fn sheet(frames: &[Image], columns: u32) -> Image {
    let (w, h) = (frames[0].width, frames[0].height);
    let rows = (frames.len() as u32).div_ceil(columns);
    let (sw, sh) = (w * columns, h * rows);
    let mut rgba = vec![0u8; (sw * sh * 4) as usize];
    for (k, f) in frames.iter().enumerate() {
        let (ox, oy) = ((k as u32 % columns) * w, (k as u32 / columns) * h);
        for y in 0..h {
            let src = (y * w * 4) as usize..((y + 1) * w * 4) as usize;
            let at = (((oy + y) * sw + ox) * 4) as usize;
            rgba[at..at + (w * 4) as usize].copy_from_slice(&f.rgba[src]);
        }
    }
    Image {
        width: sw,
        height: sh,
        rgba,
    }
}

#[test]
fn every_face_has_a_look_book_that_matches_its_golden_sheet() {
    let mut r = common::renderer(BACKGROUND);
    let out = common::root().join("target/looks");
    std::fs::create_dir_all(&out).expect("target/looks");
    let mut failures = Vec::new();
    for (name, face) in faces() {
        let images: Vec<Image> = frames(&face)
            .iter()
            .map(|(_, m)| r.render(&face.pose(m, view(200))).expect("renders"))
            .collect();
        let sheet = sheet(&images, 5);
        std::fs::write(out.join(format!("{name}.png")), sheet.to_png().unwrap()).unwrap();
        if let Err(e) = common::check_golden(&format!("looks/{name}"), &sheet) {
            failures.push(e);
        }
    }
    common::assert_clean(&r);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The first hole of feature `f` as posed, in image pixels.
fn hole_of(face: &Face, scene: &Scene, f: Feature) -> Vec<Vec2> {
    let d = face.design();
    scene
        .polygons
        .iter()
        .find(|p| p.kind == PolygonKind::Hole && d.holes[p.index].feature == Some(f))
        .map(|p| scene.image(p).to_vec())
        .unwrap_or_default()
}

fn bounds(vs: &[Vec2]) -> (Vec2, Vec2) {
    let min = vs
        .iter()
        .copied()
        .fold(Vec2::splat(f32::INFINITY), Vec2::min);
    let max = vs
        .iter()
        .copied()
        .fold(Vec2::splat(f32::NEG_INFINITY), Vec2::max);
    (min, max)
}

/// How much of `color` shows in the box, in pixels: each pixel counts by
/// how far its colour has gone from `under` toward `color`.
fn coverage(image: &Image, (min, max): (Vec2, Vec2), under: Color, colors: &[Color]) -> f32 {
    let v = |c: Color| glam::Vec3::new(c.r as f32, c.g as f32, c.b as f32);
    let mut sum = 0.0;
    for y in (min.y.floor().max(0.0) as u32)..(max.y.ceil() as u32).min(image.height) {
        for x in (min.x.floor().max(0.0) as u32)..(max.x.ceil() as u32).min(image.width) {
            let [r, g, b, _] = image.pixel(x, y);
            let p = glam::Vec3::new(r as f32, g as f32, b as f32);
            let best = colors
                .iter()
                .map(|c| {
                    let axis = v(*c) - v(under);
                    ((p - v(under)).dot(axis) / axis.length_squared().max(1.0)).clamp(0.0, 1.0)
                })
                .fold(0.0f32, f32::max);
            sum += best;
        }
    }
    sum
}

/// The angle (degrees) at the outline's lowest point on screen, between the
/// points `reach` pixels away from it along the outline either way.
fn angle_at_bottom(outline: &[Vec2], reach: f32) -> f32 {
    let n = outline.len();
    let Some(low) = (0..n).max_by(|a, b| outline[*a].y.total_cmp(&outline[*b].y)) else {
        return 0.0;
    };
    let walk = |step: isize| {
        let (mut i, mut left) = (low, reach);
        loop {
            let j = (i as isize + step).rem_euclid(n as isize) as usize;
            let d = outline[i].distance(outline[j]);
            if d >= left || j == low {
                return outline[i].lerp(outline[j], (left / d.max(1e-6)).min(1.0));
            }
            left -= d;
            i = j;
        }
    };
    let (a, b, c) = (walk(-1), outline[low], walk(1));
    (a - b).angle_to(c - b).abs().to_degrees()
}

/// Colours a closed feature may show as: its closed line's, and those of
/// the polygons drawn on it (lashes, lids).
fn line_colors(face: &Face, f: Feature) -> Vec<Color> {
    let d = face.design();
    let mut out: Vec<Color> = d.closed_line(f).map(|(c, _)| c).into_iter().collect();
    out.extend(
        d.feature_attached
            .iter()
            .filter(|p| p.feature == f)
            .map(|p| p.polygon.color),
    );
    // Lashes that close with the upper lid.
    let lid = match f {
        Feature::EyeRight => Some(Motor::Eru),
        Feature::EyeLeft => Some(Motor::Elu),
        _ => None,
    };
    out.extend(
        d.point_attached
            .iter()
            .filter(|p| Some(p.motor) == lid)
            .map(|p| p.color),
    );
    if out.is_empty()
        && let Some(h) = d.holes.iter().find(|h| h.feature == Some(f))
    {
        out.push(h.polygon.color);
    }
    out
}

/// Whether any pixel more than 2 px outside the face outline differs
/// between the two images: something drawn in the mouth left the face.
fn leaves_the_face(a: &Image, b: &Image, outline: &[Vec2]) -> Option<(u32, u32)> {
    let near = |p: Vec2| {
        common::inside(outline, p)
            || (0..outline.len()).any(|i| {
                let (s, e) = (outline[i], outline[(i + 1) % outline.len()]);
                let t = ((p - s).dot(e - s) / (e - s).length_squared().max(1e-9)).clamp(0.0, 1.0);
                p.distance(s.lerp(e, t)) <= 2.0
            })
    };
    for y in 0..a.height {
        for x in 0..a.width {
            if a.pixel(x, y) != b.pixel(x, y) && !near(Vec2::new(x as f32 + 0.5, y as f32 + 0.5)) {
                return Some((x, y));
            }
        }
    }
    None
}

#[test]
fn faces_talk_and_blink_as_a_viewer_expects() {
    const SIZE: u32 = 400;
    let mut r = common::renderer(BACKGROUND);
    let mut problems = Vec::new();
    println!(
        "{:<10} {:>6} {:>7} {:>6} {:>9} {:>7} {:>7} {:>7}",
        "face", "shut", "open°", "eyes", "F width", "F h/w×", "D h×", "A"
    );
    for (k, (name, face)) in faces().into_iter().enumerate() {
        let d = face.design();
        let render = |r: &mut Renderer, m: &MotorState| {
            let scene = face.pose(m, view(SIZE));
            (r.render(&scene).expect("renders"), scene)
        };
        let set = |pairs: &[(Motor, f32)]| {
            let mut m = face.rest();
            for (motor, v) in pairs {
                m.set(*motor, *v);
            }
            m
        };
        let (rest_image, rest) = render(&mut r, &face.rest());
        let mouth_rest = hole_of(&face, &rest, Feature::Mouth);
        let mouth_box = bounds(&mouth_rest);
        let mouth_w = mouth_box.1.x - mouth_box.0.x;
        let skin = d.face.color;
        let mouth_colors = line_colors(&face, Feature::Mouth);
        let shut_of = |image: &Image| coverage(image, mouth_box, skin, &mouth_colors) / mouth_w;

        // Shut.
        let (shut_image, _) = render(&mut r, &set(&[(Motor::Mb, 100.0)]));
        let shut = shut_of(&shut_image);
        if shut < 1.5 {
            problems.push(format!(
                "{name}: shut mouth shows {shut:.2} px per px (at least 1.5)"
            ));
        }
        // Wide open: round at the bottom, and nothing leaves the face.
        let (open_image, open) = render(&mut r, &set(&[(Motor::Mb, 0.0)]));
        let mouth_open = hole_of(&face, &open, Feature::Mouth);
        let angle = angle_at_bottom(&mouth_open, 0.1 * mouth_w);
        if angle < 140.0 {
            problems.push(format!(
                "{name}: open mouth's bottom is {angle:.0}° (at least 140°)"
            ));
        }
        let face_outline = common::image_polygons(&open, PolygonKind::Face).remove(0);
        if let Some((x, y)) = leaves_the_face(&rest_image, &open_image, &face_outline) {
            problems.push(format!(
                "{name}: opening the mouth draws at ({x}, {y}), past the face"
            ));
        }
        // Eyes shut: a lid line in each eye's rest box.
        let (eyes_image, _) = render(&mut r, &set(&[(Motor::Eru, 0.0), (Motor::Elu, 0.0)]));
        let mut eyes = f32::INFINITY;
        for eye in [Feature::EyeRight, Feature::EyeLeft] {
            let outline = hole_of(&face, &rest, eye);
            let b = bounds(&outline);
            let colors = line_colors(&face, eye);
            let lid = coverage(&eyes_image, b, skin, &colors) / (b.1.x - b.0.x);
            eyes = eyes.min(lid);
        }
        if eyes < 1.0 {
            problems.push(format!(
                "{name}: shut eyes show {eyes:.2} px of lid per px (at least 1)"
            ));
        }
        // Visemes, on the sample faces.
        let size = |m: &MotorState| {
            let (lo, hi) = bounds(&hole_of(&face, &face.pose(m, view(SIZE)), Feature::Mouth));
            hi - lo
        };
        let rest_size = size(&face.rest());
        let f_size = size(&Viseme::F.pose(&face));
        let d_size = size(&Viseme::D.pose(&face));
        let f_width = f_size.x / rest_size.x;
        let f_ratio = (f_size.y / f_size.x) / (rest_size.y / rest_size.x);
        let d_height = d_size.y / rest_size.y;
        let (a_image, _) = render(&mut r, &Viseme::A.pose(&face));
        let a_line = shut_of(&a_image);
        println!(
            "{name:<10} {shut:>6.2} {angle:>7.0} {eyes:>6.2} {:>8.0}% {f_ratio:>7.2} {d_height:>7.2} {a_line:>7.2}",
            f_width * 100.0
        );
        if k < SAMPLES {
            if f_width > 0.7 {
                problems.push(format!(
                    "{name}: F is {:.0}% of the rest width (at most 70%)",
                    f_width * 100.0
                ));
            }
            if f_ratio < 2.0 {
                problems.push(format!(
                    "{name}: F's height/width is {f_ratio:.2}× rest's (at least 2)"
                ));
            }
            if d_height < 1.5 {
                problems.push(format!(
                    "{name}: D is {d_height:.2}× the rest height (at least 1.5)"
                ));
            }
            if a_line < 1.5 {
                problems.push(format!(
                    "{name}: A shows {a_line:.2} px per px (at least 1.5)"
                ));
            }
        }
    }
    common::assert_clean(&r);
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
