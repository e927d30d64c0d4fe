//! Shared helpers for the rendering tests: a lavapipe renderer with the
//! validation layer on when installed, golden-image comparison, and small
//! pixel utilities.
#![allow(dead_code)]

pub mod bin;
pub mod dectalk;
pub mod harness;
pub mod net;
pub mod tmux;
pub mod x11;

use std::path::{Path, PathBuf};

use glam::Vec2;
use toonface::face::{Color, PolygonKind, tfo};
use toonface::render::{Antialias, GpuChoice, Image, RenderOptions, Renderer, Validation};
use toonface::{Face, Motor, MotorState, Scene, View};

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn load(name: &str) -> Face {
    tfo::load(&root().join(name)).unwrap_or_else(|e| panic!("{e}"))
}

pub fn options(background: Color) -> RenderOptions {
    RenderOptions {
        background,
        antialias: Antialias::Fringe,
        // lavapipe is the reference driver; tests pin it.
        gpu: GpuChoice::Named("llvmpipe".into()),
        validation: Validation::IfAvailable,
    }
}

pub const BACKGROUND: Color = Color::rgb(0x2d, 0x3b, 0x4f);

pub fn renderer(background: Color) -> Renderer {
    Renderer::new(&options(background)).unwrap_or_else(|e| panic!("{e}"))
}

/// Fails the test if the validation layer said anything.
pub fn assert_clean(r: &Renderer) {
    let messages = r.validation_messages();
    assert!(
        messages.is_empty(),
        "validation layer messages:\n{}",
        messages.join("\n")
    );
}

pub fn pose(face: &Face, set: &[(Motor, f32)], width: u32, height: u32) -> Scene {
    let mut m: MotorState = face.rest();
    for (motor, v) in set {
        m.set(*motor, *v);
    }
    face.pose(
        &m,
        View {
            width,
            height,
            scale: 1.0,
        },
    )
}

/// The outlines of every polygon of `kind`, in face units.
pub fn face_polygons(scene: &Scene, kind: PolygonKind) -> Vec<Vec<Vec2>> {
    let of_kind = scene.polygons.iter().filter(|p| p.kind == kind);
    of_kind.map(|p| scene.face(p).to_vec()).collect()
}

/// The outlines of every polygon of `kind`, in image pixels.
pub fn image_polygons(scene: &Scene, kind: PolygonKind) -> Vec<Vec<Vec2>> {
    let of_kind = scene.polygons.iter().filter(|p| p.kind == kind);
    of_kind.map(|p| scene.image(p).to_vec()).collect()
}

/// Per-channel absolute differences between two same-sized images.
#[derive(Debug)]
pub struct Diff {
    pub mean: f64,
    pub max: u8,
    /// Pixels with any channel off by more than 24.
    pub bad_pixels: usize,
    pub pixels: usize,
}

pub fn diff(a: &Image, b: &Image) -> Diff {
    assert_eq!(
        (a.width, a.height),
        (b.width, b.height),
        "image sizes differ"
    );
    let mut sum = 0u64;
    let mut max = 0u8;
    let mut bad = 0;
    for (p, q) in a.rgba.chunks_exact(4).zip(b.rgba.chunks_exact(4)) {
        let mut worst = 0u8;
        for c in 0..3 {
            let d = p[c].abs_diff(q[c]);
            sum += d as u64;
            worst = worst.max(d);
        }
        max = max.max(worst);
        if worst > 24 {
            bad += 1;
        }
    }
    let pixels = (a.width * a.height) as usize;
    Diff {
        mean: sum as f64 / (pixels * 3) as f64,
        max,
        bad_pixels: bad,
        pixels,
    }
}

/// A visible difference image: black where equal, brighter where not.
pub fn difference_image(a: &Image, b: &Image) -> Image {
    let rgba = a
        .rgba
        .chunks_exact(4)
        .zip(b.rgba.chunks_exact(4))
        .flat_map(|(p, q)| {
            let d = (0..3).map(|c| p[c].abs_diff(q[c])).max().unwrap_or(0);
            let v = (d as u32 * 4).min(255) as u8;
            [v, v, v, 255]
        })
        .collect();
    Image {
        width: a.width,
        height: a.height,
        rgba,
    }
}

/// Compares with `tests/images/<case>.png`. Tolerance: mean channel
/// difference under 0.5 and at most 0.1 % of pixels off by more than 24.
/// On failure writes `<case>-actual.png` and `<case>-difference.png` beside
/// the reference. `TOONFACE_BLESS=1` writes the reference instead.
pub fn check_golden(case: &str, actual: &Image) -> Result<(), String> {
    let bless = std::env::var("TOONFACE_BLESS").is_ok_and(|v| v == "1");
    compare_golden(case, actual, bless)
}

/// [`check_golden`], blessing only when `bless` says so (a test that
/// compares a deliberately changed image never blesses it).
pub fn compare_golden(case: &str, actual: &Image, bless: bool) -> Result<(), String> {
    let reference = root().join("tests/images").join(format!("{case}.png"));
    let beside =
        |suffix: &str| reference.with_file_name(format!("{}-{suffix}.png", file_stem(&reference)));
    if bless {
        std::fs::create_dir_all(reference.parent().expect("has a parent")).expect("mkdir");
        std::fs::write(&reference, actual.to_png().expect("png")).expect("write reference");
        return Ok(());
    }
    let expected = match std::fs::read(&reference) {
        Ok(bytes) => {
            Image::from_png(&bytes).map_err(|e| format!("{}: {e}", reference.display()))?
        }
        Err(_) => {
            std::fs::create_dir_all(reference.parent().expect("has a parent")).expect("mkdir");
            std::fs::write(beside("actual"), actual.to_png().expect("png")).expect("write actual");
            return Err(format!(
                "{}: no reference image; the actual one is beside it. Bless with TOONFACE_BLESS=1 after looking at it",
                reference.display()
            ));
        }
    };
    let d = diff(&expected, actual);
    let allowed_bad = d.pixels / 1000;
    if d.mean < 0.5 && d.bad_pixels <= allowed_bad {
        return Ok(());
    }
    std::fs::write(beside("actual"), actual.to_png().expect("png")).expect("write actual");
    std::fs::write(
        beside("difference"),
        difference_image(&expected, actual).to_png().expect("png"),
    )
    .expect("write difference");
    Err(format!(
        "{}: mean difference {:.3} (limit 0.5), {} pixels off by more than 24 (limit {allowed_bad}), max {}; \
         see {}-actual.png and -difference.png",
        reference.display(),
        d.mean,
        d.bad_pixels,
        d.max,
        file_stem(&reference)
    ))
}

fn file_stem(p: &Path) -> String {
    p.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// Even-odd point-in-polygon test.
pub fn inside(poly: &[Vec2], p: Vec2) -> bool {
    let mut c = false;
    let n = poly.len();
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + n - 1) % n]);
        if (a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x {
            c = !c;
        }
    }
    c
}

/// Distance from `p` to the polygon's outline.
pub fn distance_to_outline(poly: &[Vec2], p: Vec2) -> f32 {
    let n = poly.len();
    (0..n)
        .map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            let ab = b - a;
            let t = if ab.length_squared() > 0.0 {
                ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
            } else {
                0.0
            };
            p.distance(a + ab * t)
        })
        .fold(f32::MAX, f32::min)
}

pub fn image_from_pixmap(p: &tiny_skia::Pixmap) -> Image {
    // tiny-skia stores premultiplied RGBA; the frames here are opaque.
    let rgba = p.pixels().iter().flat_map(|c| {
        let c = c.demultiply();
        [c.red(), c.green(), c.blue(), c.alpha()]
    });
    Image {
        width: p.width(),
        height: p.height(),
        rgba: rgba.collect(),
    }
}

/// Where an Editor started with `TOONFACE_EDITOR_WIDGETS=file` drew the
/// control `name`: its middle, in screen pixels. Waits (20 s at most) for
/// it to be drawn.
#[allow(dead_code)]
pub fn editor_control(file: &Path, name: &str) -> (i32, i32) {
    let t = std::time::Instant::now();
    loop {
        let text = std::fs::read_to_string(file).unwrap_or_default();
        let found = text.lines().find_map(|l| {
            let mut w = l.splitn(5, ' ');
            let mut n = || w.next().and_then(|v| v.parse::<f32>().ok());
            let (x, y, wd, ht) = (n()?, n()?, n()?, n()?);
            (w.next()? == name).then(|| ((x + wd / 2.0) as i32, (y + ht / 2.0) as i32))
        });
        if let Some(at) = found {
            return at;
        }
        assert!(
            t.elapsed() < std::time::Duration::from_secs(20),
            "no control {name:?} drawn: {text}"
        );
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
}

/// A token file holding `secret`, only its owner's (mode 600, as the
/// animator requires).
pub fn token_file(path: &Path, secret: &str) {
    use std::os::unix::fs::PermissionsExt as _;
    std::fs::write(path, format!("{secret}\n")).expect("token file");
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o600)).expect("chmod 600");
}
