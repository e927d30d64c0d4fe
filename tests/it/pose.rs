//! The interpolation of section 3.3 and the head projection, on
//! hand-computed cases and as properties over every sample face.

use crate::common::{face_polygons as polygons, load};
use glam::Vec2;
use toonface::face::PolygonKind;
use toonface::face::{ControlPoint, Design, Feature, FeaturePolygon, Follow, Polygon};
use toonface::geometry::Scene;
use toonface::{Face, Motor, MotorState, View};

fn all_faces() -> Vec<Face> {
    [
        "faces/default.tfo",
        "faces/professor.tfo",
        "faces/kit.tfo",
        "tests/tfo/minimal.tfo",
    ]
    .into_iter()
    .map(load)
    .collect()
}

use toonface::geometry::signed_area as area;

/// The index of the face's mouth hole.
fn mouth_hole(face: &Face) -> usize {
    let holes = &face.design().holes;
    holes
        .iter()
        .position(|h| h.feature == Some(Feature::Mouth))
        .expect("a mouth hole")
}

fn assert_close(got: Vec2, want: Vec2) {
    assert!((got - want).length() < 1e-3, "got {got}, want {want}");
}

/// The minimal face with its left brow flat (Blm, Blc, Bll at y = 150) and
/// one feature-attached polygon on it, for Figure 10's example.
fn figure_10_face(vertices: Vec<Vec2>) -> Face {
    let mut d: Design = load("tests/tfo/minimal.tfo").design().clone();
    d.points[ControlPoint::Blm.index()] = Vec2::new(50.0, 150.0);
    d.points[ControlPoint::Blc.index()] = Vec2::new(100.0, 150.0);
    d.points[ControlPoint::Bll.index()] = Vec2::new(150.0, 150.0);
    for m in [Motor::Blm, Motor::Blc, Motor::Bll] {
        // Range 100..200: at 150 the motor rests at 50 %.
        d.motors[m.index()].min = 100.0;
        d.motors[m.index()].max = 200.0;
        d.motors[m.index()].rest = 50.0;
    }
    d.feature_attached = vec![FeaturePolygon {
        polygon: Polygon {
            name: "P".into(),
            color: toonface::face::Color::rgb(0, 0, 0),
            vertices,
            sway: None,
            curve: None,
        },
        feature: Feature::BrowLeft,
        follow: Follow::Lines,
        clip: None,
        behind: false,
    }];
    Face::new(d)
}

#[test]
fn figure_10_blc_moved_down_vertices_keep_their_distance_to_the_lines() {
    let rest = vec![
        Vec2::new(75.0, 160.0),  // on L1 (Blm–Blc), vrl 0.5, d +10
        Vec2::new(125.0, 140.0), // on L2 (Blc–Bll), vrl 0.5, d −10
        Vec2::new(30.0, 150.0),  // beyond Blm: L1 extended, vrl −0.4, d 0
        Vec2::new(100.0, 165.0), // above Blc itself, d +15
    ];
    let face = figure_10_face(rest.clone());
    let mut m = face.rest();
    // Blc down from y 150 to 130: 30 % of 100..200.
    m.set(Motor::Blc, 30.0);
    let scene = face.pose(&m, View::default());
    let got = &polygons(&scene, PolygonKind::FeatureAttached)[0];
    // By hand, with the paper's formulas:
    // L1: S = (130 − 150) / (100 − 50) = −0.4, I = 150 − (−0.4 · 50) = 170.
    //   (75, 160): x = 50 + 0.5 · 50 = 75, y = 75 · −0.4 + 170 + 10 = 150.
    //   (30, 150): x = 50 − 0.4 · 50 = 30, y = 30 · −0.4 + 170 + 0 = 158.
    //   (100, 165): y = 100 · −0.4 + 170 + 15 = 145.
    // L2: S = (150 − 130) / (150 − 100) = 0.4, I = 130 − 0.4 · 100 = 90.
    //   (125, 140): x = 125, y = 125 · 0.4 + 90 − 10 = 130.
    assert_close(got[0], Vec2::new(75.0, 150.0));
    assert_close(got[1], Vec2::new(125.0, 130.0));
    assert_close(got[2], Vec2::new(30.0, 158.0));
    assert_close(got[3], Vec2::new(100.0, 145.0));
    // And at rest, exactly the designed polygon.
    let scene = face.pose(&face.rest(), View::default());
    assert_eq!(polygons(&scene, PolygonKind::FeatureAttached)[0], rest);
}

#[test]
fn mouth_corner_moving_sideways_recomputes_x_from_vrl() {
    // Minimal face: Mr (−40, −60), Mt (0, −60). A lip vertex halfway along
    // and 5 above: vrl 0.5, d +5.
    let mut d = load("tests/tfo/minimal.tfo").design().clone();
    d.feature_attached = vec![FeaturePolygon {
        polygon: Polygon {
            name: String::new(),
            color: toonface::face::Color::rgb(0, 0, 0),
            vertices: vec![
                Vec2::new(-20.0, -55.0),
                Vec2::new(-40.0, -50.0),
                Vec2::new(0.0, -50.0),
            ],
            sway: None,
            curve: None,
        },
        feature: Feature::Mouth,
        follow: Follow::Lines,
        clip: None,
        behind: false,
    }];
    let face = Face::new(d);
    let mut m = face.rest();
    // Mrh range −60..−20, rest −40 = 50 %; 0 % moves Mr to x = −60.
    m.set(Motor::Mrh, 0.0);
    let scene = face.pose(&m, View::default());
    let got = &polygons(&scene, PolygonKind::FeatureAttached)[0];
    // x = h0 + vrl · (h1 − h0) = −60 + 0.5 · 60 = −30; the line stays flat.
    assert_close(got[0], Vec2::new(-30.0, -55.0));
    assert_close(got[1], Vec2::new(-60.0, -50.0));
    assert_close(got[2], Vec2::new(0.0, -50.0));
}

/// Every coordinate's bits, compared so that a failure names the first
/// difference instead of printing thousands of numbers.
#[derive(PartialEq)]
struct Bits(Vec<(u32, u32)>);

impl std::fmt::Debug for Bits {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "{} vertices", self.0.len())
    }
}

fn bits(s: &Scene) -> Bits {
    Bits(
        s.face_vertices
            .iter()
            .chain(&s.image_vertices)
            .map(|v| (v.x.to_bits(), v.y.to_bits()))
            .collect(),
    )
}

fn first_difference(a: &Bits, b: &Bits) -> Option<usize> {
    if a.0.len() != b.0.len() {
        return Some(a.0.len().min(b.0.len()));
    }
    a.0.iter().zip(&b.0).position(|(x, y)| x != y)
}

#[test]
fn rest_pose_is_exactly_the_design() {
    for face in all_faces() {
        let d = face.design();
        let scene = face.pose(&face.rest(), View::default());
        assert_eq!(
            scene.points,
            d.points,
            "{}: control points at rest",
            face.name()
        );
        let holes = polygons(&scene, PolygonKind::Hole);
        for (got, h) in holes.iter().zip(&d.holes) {
            assert_eq!(
                *got,
                h.polygon.vertices,
                "{}: hole {:?}",
                face.name(),
                h.polygon.name
            );
        }
        for (got, p) in polygons(&scene, PolygonKind::FeatureAttached)
            .iter()
            .zip(&d.feature_attached)
        {
            assert_eq!(
                *got,
                p.polygon.vertices,
                "{}: {:?}",
                face.name(),
                p.polygon.name
            );
        }
        assert_eq!(polygons(&scene, PolygonKind::Face)[0], d.face.vertices);
    }
}

#[test]
fn any_motor_there_and_back_gives_the_rest_pose_bit_for_bit() {
    for face in all_faces() {
        let view = View::default();
        let rest = face.pose(&face.rest(), view);
        // One scene reused throughout, as the animator will.
        let mut scene = Scene::default();
        for motor in Motor::ALL {
            let (lo, hi) = face.design().command_range(motor);
            for there in [lo, hi, lo + (hi - lo) * 0.37] {
                let mut m = face.rest();
                m.set(motor, there);
                face.pose_into(&m, view, &mut scene);
                m.set(motor, face.rest().get(motor));
                face.pose_into(&m, view, &mut scene);
                let diff = first_difference(&bits(&scene), &bits(&rest));
                assert_eq!(
                    diff,
                    None,
                    "{} {motor} via {there}: first differing vertex",
                    face.name()
                );
                assert_eq!(scene.polygons, rest.polygons);
            }
        }
    }
}

#[test]
fn point_attached_states_are_exact_at_p_0_and_1() {
    for face in all_faces() {
        let d = face.design();
        for (i, p) in d.point_attached.iter().enumerate() {
            let (lo, hi) = d.command_range(p.motor);
            for (value, want) in [(lo, &p.min), (hi, &p.max)] {
                let mut m = face.rest();
                m.set(p.motor, value);
                let scene = face.pose(&m, View::default());
                let got = &polygons(&scene, PolygonKind::PointAttached)[i];
                assert_eq!(got, want, "{}: {:?} at {value}", face.name(), p.name);
            }
            // Halfway is halfway.
            let mut m = face.rest();
            m.set(p.motor, (lo + hi) / 2.0);
            let scene = face.pose(&m, View::default());
            let got = &polygons(&scene, PolygonKind::PointAttached)[i];
            for ((g, a), b) in got.iter().zip(&p.min).zip(&p.max) {
                assert_close(*g, (*a + *b) / 2.0);
            }
        }
    }
}

#[test]
fn closing_the_eyes_leaves_holes_of_zero_area() {
    for name in ["faces/default.tfo", "faces/professor.tfo", "faces/kit.tfo"] {
        let face = load(name);
        let open = face.pose(&face.rest(), View::default());
        let mut m = face.rest();
        m.set(Motor::Eru, 0.0);
        m.set(Motor::Elu, 0.0);
        let closed = face.pose(&m, View::default());
        let d = face.design();
        for (i, h) in d.holes.iter().enumerate() {
            let before = area(&polygons(&open, PolygonKind::Hole)[i]).abs();
            let after = area(&polygons(&closed, PolygonKind::Hole)[i]).abs();
            match h.feature {
                Some(Feature::EyeRight | Feature::EyeLeft) => {
                    assert!(before > 100.0, "{name}: an open eye has area ({before})");
                    assert!(
                        after < 1e-2,
                        "{name}: closed eye hole {:?} has area {after}",
                        h.polygon.name
                    );
                }
                _ => assert_eq!(before, after, "{name}: only the eyes change"),
            }
        }
    }
}

#[test]
fn closing_the_mouth_leaves_a_hole_of_zero_area() {
    for name in ["faces/default.tfo", "faces/professor.tfo", "faces/kit.tfo"] {
        let face = load(name);
        let mut m = face.rest();
        m.set(Motor::Mb, 100.0);
        let scene = face.pose(&m, View::default());
        let i = mouth_hole(&face);
        let a = area(&polygons(&scene, PolygonKind::Hole)[i]).abs();
        assert!(a < 1e-2, "{name}: closed mouth area {a}");
    }
}

#[test]
fn polygons_come_in_the_papers_drawing_order() {
    for face in all_faces() {
        let scene = face.pose(&face.rest(), View::default());
        let kinds: Vec<PolygonKind> = scene.polygons.iter().map(|p| p.kind).collect();
        let mut sorted = kinds.clone();
        sorted.sort();
        assert_eq!(kinds, sorted, "{}", face.name());
        assert_eq!(kinds.iter().filter(|k| **k == PolygonKind::Face).count(), 1);
        assert_eq!(
            kinds.iter().filter(|k| **k == PolygonKind::Pupil).count(),
            2
        );
        assert_eq!(kinds.first(), Some(&PolygonKind::Hole));
    }
}

#[test]
fn image_vertices_are_the_projection_of_face_vertices() {
    let face = load("faces/default.tfo");
    let mut m = face.rest();
    m.set(Motor::Hh, 30.0);
    m.set(Motor::Hv, -20.0);
    let view = View {
        width: 640,
        height: 480,
        scale: 1.5,
    };
    let scene = face.pose(&m, view);
    for (f, i) in scene.face_vertices.iter().zip(&scene.image_vertices) {
        assert_eq!(scene.projection.project(*f), *i);
    }
}

#[test]
fn pupils_turn_by_eyeball_sine_toward_the_viewers_left() {
    let face = load("faces/default.tfo");
    let d = face.design();
    let eyeball = d.pupils[0].eyeball;
    let mut m = face.rest();
    m.set(Motor::Prh, 30.0);
    m.set(Motor::Plv, -30.0);
    let points = face.control_points(&m);
    let right = points[ControlPoint::Pr.index()] - d.point(ControlPoint::Pr);
    let left = points[ControlPoint::Pl.index()] - d.point(ControlPoint::Pl);
    // sin 30° = 0.5: half the eyeball radius, to −x (viewer's left).
    assert_close(right, Vec2::new(-eyeball * 0.5, 0.0));
    assert_close(left, Vec2::new(0.0, -eyeball * 0.5));
}

#[test]
fn turning_the_head_narrows_the_face_by_about_cos_theta() {
    let face = load("faces/default.tfo");
    let width = |turn: f32| {
        let mut m = face.rest();
        m.set(Motor::Hh, turn);
        let scene = face.pose(&m, View::default());
        let p = scene
            .polygons
            .iter()
            .find(|p| p.kind == PolygonKind::Face)
            .expect("face");
        let xs: Vec<f32> = scene.image(p).iter().map(|v| v.x).collect();
        xs.iter().cloned().fold(f32::MIN, f32::max) - xs.iter().cloned().fold(f32::MAX, f32::min)
    };
    let w0 = width(0.0);
    for turn in [-30.0f32, 30.0] {
        let ratio = width(turn) / w0;
        let cos = turn.to_radians().cos();
        // Perspective adds a little; within 3 % of cos θ.
        assert!(
            (ratio - cos).abs() < 0.03 * cos,
            "turn {turn}: ratio {ratio}, cos {cos}"
        );
    }
}

#[test]
fn circle_pupils_get_more_vertices_in_bigger_images() {
    let face = load("faces/default.tfo");
    let count = |w, h| {
        let scene = face.pose(
            &face.rest(),
            View {
                width: w,
                height: h,
                scale: 1.0,
            },
        );
        scene
            .polygons
            .iter()
            .find(|p| p.kind == PolygonKind::Pupil)
            .expect("pupil")
            .len
    };
    let small = count(200, 200);
    let big = count(3840, 2160);
    assert!(small >= 12 && big > small, "{small} {big}");
}

#[test]
fn values_outside_the_limits_are_held_at_the_limit() {
    let face = load("faces/default.tfo");
    let mut over = face.rest();
    over.set(Motor::Brm, 250.0);
    over.set(Motor::Hh, 500.0);
    let mut max = face.rest();
    max.set(Motor::Brm, 100.0);
    max.set(Motor::Hh, face.design().limits(Motor::Hh).max);
    let v = View::default();
    assert_eq!(
        first_difference(&bits(&face.pose(&over, v)), &bits(&face.pose(&max, v))),
        None
    );
    let mut nan = MotorState::default();
    for m in Motor::ALL {
        nan.set(m, f32::NAN);
    }
    let diff = first_difference(
        &bits(&face.pose(&nan, v)),
        &bits(&face.pose(&face.rest(), v)),
    );
    assert_eq!(diff, None, "NaN means rest");
}

/// With the viewer close, a turn or a nod shows which way it goes: the
/// half of the face that turns toward the viewer is drawn larger.
#[test]
fn turn_and_nod_signs_with_a_near_camera() {
    let mut design = load("faces/default.tfo").design().clone();
    design.camera = design.canvas.length() * 1.2;
    let face = Face::new(design);
    let pivot = face.design().point(ControlPoint::H);
    let extents = |motor: Motor, value: f32| {
        let mut m = face.rest();
        m.set(motor, value);
        let scene = face.pose(&m, View::default());
        let c = scene.projection.project(pivot);
        let outline = &polygons(&scene, PolygonKind::Face)[0];
        let image: Vec<Vec2> = outline
            .iter()
            .map(|v| scene.projection.project(*v))
            .collect();
        let (min, max) = image.iter().fold((Vec2::MAX, Vec2::MIN), |(lo, hi), v| {
            (lo.min(*v), hi.max(*v))
        });
        // (left of the pivot, right of it, above it, below it), in pixels.
        (c.x - min.x, max.x - c.x, c.y - min.y, max.y - c.y)
    };
    let rest = extents(Motor::Hh, 0.0);
    // Positive Hh turns the face toward the viewer's left: its right-hand
    // half (on the viewer's right) comes nearer and is drawn wider.
    let (left, right, _, _) = extents(Motor::Hh, 30.0);
    assert!(
        right > left * 1.05,
        "Hh +30: left {left}, right {right} (rest {rest:?})"
    );
    let (left, right, _, _) = extents(Motor::Hh, -30.0);
    assert!(left > right * 1.05, "Hh -30: left {left}, right {right}");
    // Positive Hv nods the face up: its lower half comes nearer.
    let (_, _, above, below) = extents(Motor::Hv, 20.0);
    let (_, _, rest_above, rest_below) = (rest.0, rest.1, rest.2, rest.3);
    assert!(
        below / above > 1.05 * rest_below / rest_above,
        "Hv +20: above {above}, below {below}"
    );
    let (_, _, above, below) = extents(Motor::Hv, -20.0);
    assert!(
        above / below > 1.05 * rest_above / rest_below,
        "Hv -20: above {above}, below {below}"
    );
}

/// A lid never passes the other: with the upper lids at their lowest and
/// the lower lids at their highest (ranges that overlap), the eyes are
/// closed, not flipped open; the mouth's lower lip never rises above the
/// upper one.
#[test]
fn lids_and_lips_never_cross() {
    for name in ["faces/default.tfo", "faces/professor.tfo", "faces/kit.tfo"] {
        let face = load(name);
        let mut m = face.rest();
        for (motor, v) in [
            (Motor::Eru, 0.0),
            (Motor::Elu, 0.0),
            (Motor::Erl, 100.0),
            (Motor::Ell, 100.0),
        ] {
            m.set(motor, v);
        }
        let scene = face.pose(&m, View::default());
        for (i, h) in face.design().holes.iter().enumerate() {
            if matches!(h.feature, Some(Feature::EyeRight | Feature::EyeLeft)) {
                let a = area(&polygons(&scene, PolygonKind::Hole)[i]).abs();
                assert!(
                    a < 1e-2,
                    "{name}: crossed lids leave eye {:?} open, area {a}",
                    h.polygon.name
                );
            }
        }
    }
    // A mouth whose bottom may rise past its top: at the top of Mb's range
    // the mouth is shut, not turned inside out.
    let mut design = load("faces/default.tfo").design().clone();
    let mt = design.point(ControlPoint::Mt).y;
    design.motors[Motor::Mb.index()].max = mt + 30.0;
    let face = Face::new(design);
    let mut m = face.rest();
    m.set(Motor::Mb, 100.0);
    let scene = face.pose(&m, View::default());
    for (i, h) in face.design().holes.iter().enumerate() {
        if h.feature == Some(Feature::Mouth) {
            let a = area(&polygons(&scene, PolygonKind::Hole)[i]).abs();
            assert!(a < 1e-2, "the mouth is shut, area {a}");
        }
    }
}

/// Past an eye's corner the two lid lines, extended, cross; a lash tip
/// drawn above the corner follows the upper lid, not the lower one.
#[test]
fn lash_tips_past_the_corner_follow_the_upper_lid() {
    let base = load("faces/default.tfo");
    let mut design = base.design().clone();
    let corner = design.point(ControlPoint::ErOut);
    // A small lash polygon whose tip is past the outer corner, above it.
    let tip = corner + Vec2::new(-14.0, 10.0);
    design.feature_attached.push(FeaturePolygon {
        polygon: Polygon {
            name: "lash tip".into(),
            color: toonface::face::Color::rgb(0, 0, 0),
            vertices: vec![
                corner + Vec2::new(6.0, 4.0),
                corner + Vec2::new(6.0, 8.0),
                tip,
            ],
            sway: None,
            curve: None,
        },
        feature: Feature::EyeRight,
        follow: Follow::Lines,
        clip: None,
        behind: false,
    });
    let face = Face::new(design);
    let index = face.design().feature_attached.len() - 1;
    let tip_at = |set: &[(Motor, f32)]| {
        let mut m = face.rest();
        for (motor, v) in set {
            m.set(*motor, *v);
        }
        let scene = face.pose(&m, View::default());
        polygons(&scene, PolygonKind::FeatureAttached)[index][2]
    };
    let rest = tip_at(&[]);
    assert_close(rest, tip);
    let up = tip_at(&[(Motor::Eru, 100.0)]);
    let lower_down = tip_at(&[(Motor::Erl, 0.0)]);
    assert!(
        (up - rest).length() > 0.5,
        "the upper lid opening moves the tip: {rest} -> {up}"
    );
    assert_close(lower_down, rest);
}

/// A mouth drawn closed at rest (its top and bottom points together, the
/// hole a sliver along the line between them) opens with Mb.
#[test]
fn a_mouth_drawn_closed_opens() {
    let mut design = load("faces/default.tfo").design().clone();
    let (mr, mt, ml) = (
        design.point(ControlPoint::Mr),
        design.point(ControlPoint::Mt),
        design.point(ControlPoint::Ml),
    );
    design.points[ControlPoint::Mb.index()] = mt;
    let on = |x: f32| {
        let (a, b) = if x <= 0.0 { (mr, mt) } else { (mt, ml) };
        Vec2::new(x, a.y + (b.y - a.y) * (x - a.x) / (b.x - a.x))
    };
    let there: Vec<Vec2> = [-82.0, -41.0, 0.0, 41.0, 82.0].map(on).to_vec();
    let back: Vec<Vec2> = [41.0, 0.0, -41.0].map(on).to_vec();
    let hole = design
        .holes
        .iter_mut()
        .find(|h| h.feature == Some(Feature::Mouth))
        .expect("a mouth");
    hole.polygon.vertices = there.into_iter().chain(back).collect();
    let face = Face::new(design);
    let i = mouth_hole(&face);
    let area_at = |mb: f32| {
        let mut m = face.rest();
        m.set(Motor::Mb, mb);
        area(&polygons(&face.pose(&m, View::default()), PolygonKind::Hole)[i]).abs()
    };
    assert!(area_at(100.0) < 1e-2, "closed at rest");
    assert!(
        area_at(0.0) > 1000.0,
        "open with Mb at 0: area {}",
        area_at(0.0)
    );
}
