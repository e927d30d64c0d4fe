//! A face on a 3D head, on lavapipe with the validation layer on: the
//! face's image drawn by the face renderer, textured on an ellipsoid and on
//! the sample head, at rest, turned and nodding; goldens, and what must
//! hold whatever the goldens say.

use glam::Vec3;
use toonface::head::camera::{Lens, Pose};
use toonface::head::gaze::head_rotation;
use toonface::head::shape::{HEAD_RADII, Mesh, Shape};
use toonface::render::{HeadRenderer, HeadView, Image};
use toonface::{Face, Motor};

use crate::common;

/// The face's image for a head: drawn facing front (the head turns, not
/// the plane), on the face polygon's own colour, so the rest of the head
/// is the face's skin.
fn face_image(face: &Face, size: u32) -> Image {
    let scene = common::pose(face, &[(Motor::Hh, 0.0), (Motor::Hv, 0.0)], size, size);
    let mut r = common::renderer(face.design().face.color);
    let image = r.render(&scene).unwrap_or_else(|e| panic!("{e}"));
    common::assert_clean(&r);
    image
}

fn view(hh: f32, hv: f32, size: u32) -> HeadView {
    HeadView {
        pose: Pose {
            eye: Vec3::new(0.0, 0.0, 0.55),
            target: Vec3::ZERO,
            up: Vec3::Y,
        },
        lens: Lens::with_fov(size, size, 30.0),
        turn: head_rotation(hh, hv),
        shading: true,
        background: common::options(common::BACKGROUND).clear_color(),
    }
}

fn head_renderer(mesh: &Mesh) -> HeadRenderer {
    let mut r =
        HeadRenderer::new(&common::options(common::BACKGROUND)).unwrap_or_else(|e| panic!("{e}"));
    r.set_mesh(mesh).unwrap_or_else(|e| panic!("{e}"));
    r
}

fn assert_head_clean(r: &HeadRenderer) {
    let messages = r.validation_messages();
    assert!(
        messages.is_empty(),
        "validation layer messages:\n{}",
        messages.join("\n")
    );
}

/// The horizontal centre of the pixels unlike the background.
fn centre_x(image: &Image) -> f32 {
    let bg = common::options(common::BACKGROUND).background;
    let (mut sum, mut n) = (0.0f32, 0.0f32);
    for y in 0..image.height {
        for x in 0..image.width {
            let i = ((y * image.width + x) * 4) as usize;
            let px = &image.rgba[i..i + 3];
            if px != [bg.r, bg.g, bg.b] {
                sum += x as f32;
                n += 1.0;
            }
        }
    }
    sum / n.max(1.0)
}

#[test]
fn the_default_face_and_kit_on_an_ellipsoid_and_the_sample_head() {
    let ellipsoid = Shape::Ellipsoid(HEAD_RADII).mesh(64);
    let head = Mesh::from_obj(
        &std::fs::read_to_string(common::root().join("faces/heads/head.obj"))
            .expect("the sample head"),
        "head.obj",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let mut failures = Vec::new();
    for (face_name, file) in [("default", "faces/default.tfo"), ("kit", "faces/kit.tfo")] {
        let face = common::load(file);
        let texture = face_image(&face, 512);
        for (mesh_name, mesh) in [("ellipsoid", &ellipsoid), ("head", &head)] {
            let mut r = head_renderer(mesh);
            let rest = r
                .render(&texture, &view(0.0, 0.0, 320))
                .unwrap_or_else(|e| panic!("{e}"));
            let turned = r
                .render(&texture, &view(30.0, 0.0, 320))
                .unwrap_or_else(|e| panic!("{e}"));
            let nod = r
                .render(&texture, &view(0.0, -15.0, 320))
                .unwrap_or_else(|e| panic!("{e}"));
            assert_head_clean(&r);
            // The head is in the middle at rest; the same silhouette
            // turned (an ellipsoid about its axis) but not the same image.
            let c = centre_x(&rest);
            assert!(
                (c - 160.0).abs() < 4.0,
                "{face_name} on {mesh_name}: centre {c}"
            );
            assert!(
                common::diff(&rest, &turned).bad_pixels > 500,
                "{face_name} on {mesh_name}: turning changed nothing"
            );
            assert!(
                common::diff(&rest, &nod).bad_pixels > 500,
                "{face_name} on {mesh_name}: nodding changed nothing"
            );
            for (pose, image) in [("rest", &rest), ("turned-30", &turned), ("nod", &nod)] {
                let case = format!("head/{face_name}-{mesh_name}-{pose}");
                if let Err(e) = common::check_golden(&case, image) {
                    failures.push(e);
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// `toonface render --head`: the head turned by `--set Hh=` (the face
/// moves toward the viewer's left for a positive turn, as the motor
/// says); `--shading off` shows the face's own colours; a shape that is
/// none, a mesh file missing or broken, each a clear error that writes
/// nothing.
#[test]
fn render_draws_the_face_on_a_head_and_tells_a_bad_head() {
    let dir = std::env::temp_dir().join(format!("toonface-head-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let render = |args: &[&str], out: &str| {
        let path = dir.join(out);
        let o = common::bin::toonface()
            .args(["render", "--size", "320x240", "--out"])
            .arg(&path)
            .args(args)
            .output()
            .expect("runs");
        (o.status.success(), common::bin::text(&o.stderr), path)
    };
    let read =
        |p: &std::path::Path| Image::from_png(&std::fs::read(p).expect("written")).expect("a PNG");
    let (ok, err, rest) = render(&["--head", "ellipsoid"], "rest.png");
    assert!(ok, "{err}");
    let (ok, err, left) = render(&["--head", "ellipsoid", "--set", "Hh=30"], "left.png");
    assert!(ok, "{err}");
    let (rest, left) = (read(&rest), read(&left));
    assert_eq!((rest.width, rest.height), (320, 240));
    // The face's dark features (pupils, brows, mouth: darker than the
    // background, which is dark too) move left with the turn.
    let features_x = |i: &Image| {
        let (mut sum, mut n) = (0.0f32, 0.0f32);
        for y in 0..i.height {
            for x in 0..i.width {
                let k = ((y * i.width + x) * 4) as usize;
                if i.rgba[k..k + 3].iter().map(|&c| u32::from(c)).sum::<u32>() < 150 {
                    sum += x as f32;
                    n += 1.0;
                }
            }
        }
        sum / n.max(1.0)
    };
    assert!(
        features_x(&left) < features_x(&rest) - 10.0,
        "{} {}",
        features_x(&left),
        features_x(&rest)
    );
    let (ok, err, flat) = render(
        &[
            "faces/kit.tfo",
            "--head",
            "faces/heads/head.obj",
            "--shading",
            "off",
        ],
        "flat.png",
    );
    assert!(ok, "{err}");
    // Unlit, the head's skin is the face polygon's own colour.
    let flat = read(&flat);
    let k = ((60 * flat.width + 160) * 4) as usize;
    let skin = common::load("faces/kit.tfo").design().face.color;
    assert_eq!(
        &flat.rgba[k..k + 3],
        [skin.r, skin.g, skin.b],
        "the forehead, unlit"
    );
    std::fs::write(dir.join("bad.obj"), "v 1 2\n").expect("bad mesh");
    let bad = dir.join("bad.obj");
    for (args, wanted) in [
        (
            vec!["--head", "cube"],
            "--head \"cube\": expected ellipsoid, cylinder or a mesh file (FILE.obj)",
        ),
        (
            vec!["--head", "/nonexistent/head.obj"],
            "--head /nonexistent/head.obj: cannot read it",
        ),
        (
            vec!["--head", bad.to_str().expect("utf8")],
            "bad.obj: not a Wavefront OBJ mesh",
        ),
    ] {
        let (ok, err, out) = render(&args, "never.png");
        assert!(!ok && err.contains(wanted), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} wrote a file");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
