//! Creatures: the cat and the dog in `faces/`, with a nose and ears that
//! move and parts that sway. Goldens on lavapipe (at rest, disgusted,
//! angry, mid-sway after a fast head turn) and the sway's dynamics,
//! measured on the pose through the engine's own loop.

use std::time::{Duration, Instant};

use crate::common::*;
use glam::Vec2;
use toonface::engine::{Engine, FaceInput};
use toonface::face::{Feature, Part, PolygonKind};
use toonface::protocol::{MotorRecord, Record};
use toonface::scheduler::Ease;
use toonface::speech::SpeechOptions;
use toonface::{Face, Motor, MotorState, Scene, View};

const W: u32 = 480;
const H: u32 = 480;

fn view() -> View {
    View {
        width: W,
        height: H,
        scale: 1.0,
    }
}

/// The face at rest with expression `name` at full intensity.
fn expressed(face: &Face, name: &str) -> MotorState {
    let facs = &face.design().facs;
    let (_, c) = facs.expression(name).expect("the expression");
    let mut m = face.rest();
    for (motor, v) in facs.offsets(c).expect("known units") {
        m.set(motor, m.get(motor) + v);
    }
    m
}

fn record(motor: Motor, position: f32, duration_ms: f64) -> Record {
    Record::Motor(MotorRecord {
        motor,
        position,
        duration_ms,
        ease: Ease::Linear,
    })
}

/// Runs `face` in an engine at `loop_us` from t = 0, turning the head to
/// 30° over 200 ms at the start, and returns the scene at each of `at_ms`
/// (the loop nearest it) and the same pose without sway.
fn turn(face: &Face, loop_us: u64, at_ms: &[f64]) -> Vec<(Scene, Scene)> {
    let t0 = Instant::now();
    let mut e = Engine::new(face, loop_us, SpeechOptions::default(), t0);
    let mut scene = Scene::default();
    let mut out = Vec::new();
    let mut inputs = vec![FaceInput::Records {
        at: t0,
        records: vec![record(Motor::Hh, 30.0, 200.0)],
    }];
    let end = at_ms.iter().copied().fold(0.0, f64::max);
    let mut wanted = at_ms.iter().copied().peekable();
    let mut k = 0u64;
    loop {
        let us = k * loop_us;
        let t = t0 + Duration::from_micros(us);
        e.tick(t, inputs.drain(..), view(), &mut scene);
        e.frame_done(t, None);
        while let Some(w) = wanted.peek().copied() {
            if (us as f64 / 1000.0 - w).abs() <= loop_us as f64 / 2000.0 {
                out.push((scene.clone(), face.pose(&e.motors(), view())));
                wanted.next();
            } else {
                break;
            }
        }
        if us as f64 / 1000.0 >= end {
            break;
        }
        k += 1;
    }
    assert_eq!(out.len(), at_ms.len(), "every instant was a loop's");
    out
}

/// The far tip of the right ear as drawn (its vertex farthest from the
/// base), in face units.
fn ear_tip(face: &Face, scene: &Scene) -> Vec2 {
    let d = face.design();
    let (i, p) = d
        .feature_attached
        .iter()
        .enumerate()
        .find(|(_, p)| p.feature == Feature::EarRight && p.polygon.sway.is_some())
        .expect("a swaying right ear");
    let base = d.point(toonface::face::ControlPoint::EarBase);
    let far = p
        .polygon
        .vertices
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.distance(base).total_cmp(&b.1.distance(base)))
        .map(|(k, _)| k)
        .expect("vertices");
    let drawn = scene
        .polygons
        .iter()
        .find(|s| s.kind == PolygonKind::FeatureAttached && s.index == i)
        .expect("drawn");
    scene.face(drawn)[far]
}

#[test]
fn the_cat_and_the_dog_have_noses_and_ears_and_look_as_drawn() {
    let mut r = renderer(BACKGROUND);
    let mut failures = Vec::new();
    for name in ["cat", "dog"] {
        let face = load(&format!("faces/{name}.tfo"));
        let d = face.design();
        assert!(d.has(Part::Nose) && d.has(Part::Ears), "{name}");
        let mut poses = vec![
            ("rest", face.pose(&face.rest(), view())),
            (
                "disgusted",
                face.pose(&expressed(&face, "disgusted"), view()),
            ),
            ("angry", face.pose(&expressed(&face, "angry"), view())),
        ];
        // 120 ms after a 200 ms turn of 30° ends: the ears still swing.
        let swing = turn(&face, 16_667, &[320.0]);
        poses.push(("sway", swing[0].0.clone()));
        for (pose, scene) in poses {
            let image = r.render(&scene).expect("renders");
            if let Err(e) = check_golden(&format!("creatures/{name}-{pose}"), &image) {
                failures.push(e);
            }
        }
    }
    assert_clean(&r);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Disgust wrinkles the nose (its tip and wings rise); anger lays the ears
/// back (a cat's pointed ears turn out and down; the dog's face file has
/// its floppy ones lift toward its head). On the pose, not the pixels.
#[test]
fn disgust_wrinkles_the_nose_and_anger_lays_the_ears_back() {
    use toonface::face::ControlPoint as P;
    for name in ["cat", "dog"] {
        let face = load(&format!("faces/{name}.tfo"));
        let rest = face.control_points(&face.rest());
        let disgusted = face.control_points(&expressed(&face, "disgusted"));
        for p in [P::Nt, P::Nr, P::Nl] {
            assert!(
                disgusted[p.index()].y > rest[p.index()].y + 1.0,
                "{name}: {p} rises"
            );
        }
        let angry = face.control_points(&expressed(&face, "angry"));
        let right = angry[P::Ear.index()] - rest[P::Ear.index()];
        let left = angry[P::Eal.index()] - rest[P::Eal.index()];
        assert!(right.length() > 5.0, "{name}: the ears move: {right}");
        assert!(
            (left - Vec2::new(-right.x, right.y)).length() < 1e-3,
            "{name}: both alike, mirrored: {right} {left}"
        );
        if name == "cat" {
            // The scheme's EAD 103: pointed ears turn out and down.
            assert!(right.x < -1.0 && right.y < -1.0, "{name}: back {right}");
        } else {
            // The dog's own: floppy ears lift toward the head.
            assert!(right.x > 1.0 && right.y > 1.0, "{name}: back {right}");
        }
    }
}

/// After a 0.2 s head turn of 30°, the ear's tip lags, overshoots and
/// settles as its spring says; two runs are identical; 16.7 ms and 50 ms
/// loops agree at the same instants within 1 % of the swing.
#[test]
fn an_ear_swings_after_a_turn_as_its_spring_says_at_any_loop_time() {
    let face = load("faces/dog.tfo");
    let sway = face
        .design()
        .feature_attached
        .iter()
        .find(|p| p.feature == Feature::EarRight)
        .and_then(|p| p.polygon.sway)
        .expect("the dog's ear sways");
    // Instants on both grids (16 2/3 ms loops land on every 50 ms).
    let at: Vec<f64> = (0..=60).map(|k| 50.0 * k as f64).collect();
    let lags = |runs: &[(Scene, Scene)]| -> Vec<Vec2> {
        runs.iter()
            .map(|(s, rigid)| ear_tip(&face, s) - ear_tip(&face, rigid))
            .collect()
    };
    let a = lags(&turn(&face, 16_667, &at));
    let b = lags(&turn(&face, 16_667, &at));
    assert_eq!(a, b, "two runs are identical");
    let slow = lags(&turn(&face, 50_000, &at));
    let swing = a.iter().map(|l| l.length()).fold(0.0, f32::max);
    assert!(swing > 5.0, "the ear swings visibly: {swing:.1} face units");
    assert!(
        swing <= sway.limit + 1e-3,
        "within its limit {}",
        sway.limit
    );
    let worst = a
        .iter()
        .zip(&slow)
        .map(|(p, q)| p.distance(*q))
        .fold(0.0, f32::max);
    eprintln!(
        "ear sway after a 0.2 s turn of 30°: swing {swing:.1} face units, \
         16.7 vs 50 ms loops differ by at most {worst:.3} ({:.2} %)",
        100.0 * worst / swing
    );
    assert!(
        worst <= 0.01 * swing,
        "loop times agree within 1 %: {worst} of {swing}"
    );
    // At 100 ms loops it is as stable: finite, within its limit, and at
    // the instants both grids share close to what 16.7 ms loops give.
    let tenth: Vec<f64> = (0..=30).map(|k| 100.0 * k as f64).collect();
    let coarse = lags(&turn(&face, 100_000, &tenth));
    let mut off = 0.0f32;
    for (k, l) in coarse.iter().enumerate() {
        assert!(l.is_finite() && l.length() <= sway.limit + 1e-3, "{k}: {l}");
        off = off.max(l.distance(a[2 * k]));
    }
    eprintln!(
        "100 ms loops: at most {off:.3} from 16.7 ms loops ({:.2} %)",
        100.0 * off / swing
    );
    assert!(off <= 0.05 * swing, "100 ms loops stay near: {off}");
    // The lag rings at the spring's own frequency and settles at its
    // damping: zero crossings of the horizontal lag after the turn are
    // half a damped period apart, and then it comes to rest. (With the
    // limit out of reach: the dog's ear is meant to reach its own, which
    // stops a swing short.)
    let face = {
        let mut d = face.design().clone();
        for p in &mut d.feature_attached {
            if let Some(s) = &mut p.polygon.sway {
                s.limit = 1e4;
            }
        }
        Face::new(d)
    };
    let w = sway.stiffness.sqrt();
    let zeta = sway.damping;
    let half_period_ms = std::f32::consts::PI / (w * (1.0 - zeta * zeta).sqrt()) * 1000.0;
    let ms: Vec<f64> = (0..=10_000).map(|k| k as f64).collect();
    let fine = turn(&face, 1_000, &ms);
    let x: Vec<f32> = lags(&fine).iter().map(|l| l.x).collect();
    let crossings: Vec<usize> = (201..x.len())
        .filter(|&i| x[i - 1].signum() != x[i].signum() && x[i - 1] != 0.0)
        .collect();
    assert!(
        crossings.len() >= 2,
        "it overshoots and swings back: {crossings:?}"
    );
    let gap = (crossings[1] - crossings[0]) as f32;
    assert!(
        (gap - half_period_ms).abs() < 0.1 * half_period_ms,
        "half a swing takes {gap} ms; the spring says {half_period_ms:.0} ms"
    );
    // Each swing after the first is smaller by e^(−ζω·T/2).
    let peak = |from: usize, to: usize| x[from..to].iter().fold(0.0f32, |m, v| m.max(v.abs()));
    let (p1, p2) = (
        peak(crossings[0], crossings[1]),
        peak(crossings[1], (crossings[1] + gap as usize).min(x.len())),
    );
    let expected = (-zeta * w * half_period_ms / 1000.0).exp();
    assert!(
        (p2 / p1 - expected).abs() < 0.1,
        "swings decay by {:.3}; the spring says {expected:.3}",
        p2 / p1
    );
    // e^(−ζω·t) of the first swing is under 0.05 face units 8 s on.
    assert!(x[8000].abs() < 0.05, "settled after 8 s: {}", x[8000]);
    // Settled and still, the ear is drawn exactly as the rig puts it.
    let (last, rigid) = &fine[10_000];
    assert_eq!(last.face_vertices, rigid.face_vertices);
}

/// A face with nothing that sways, and a swaying face at rest, pose
/// exactly as they always did: nothing is stepped, nothing moves.
#[test]
fn nothing_sways_at_rest() {
    for name in ["faces/default.tfo", "faces/cat.tfo"] {
        let face = load(name);
        let t0 = Instant::now();
        let mut e = Engine::new(&face, 16_667, SpeechOptions::default(), t0);
        let mut scene = Scene::default();
        let still = face.pose(&face.rest(), view());
        for k in 0..120 {
            let t = t0 + Duration::from_micros(16_667 * k);
            e.tick(t, [], view(), &mut scene);
            e.frame_done(t, None);
            assert_eq!(scene.face_vertices, still.face_vertices, "{name} loop {k}");
        }
        assert!(e.sway().settled());
    }
}

/// With idle life on, the cat breathes, blinks, glances and twitches its
/// ears, and its whiskers (which sway only after the head) hold still:
/// idle life's small motions set nothing swinging.
#[test]
fn idle_life_sets_nothing_swinging() {
    use toonface::engine::idle::IdleOptions;
    let face = load("faces/cat.tfo");
    let whiskers: Vec<usize> = face
        .design()
        .free
        .iter()
        .enumerate()
        .filter(|(_, p)| p.name.starts_with("whisker") && p.sway.is_some())
        .map(|(i, _)| i)
        .collect();
    assert_eq!(whiskers.len(), 6);
    let t0 = Instant::now();
    let mut e = Engine::new(&face, 16_667, SpeechOptions::default(), t0);
    e.set_idle(IdleOptions {
        on: true,
        ..IdleOptions::default()
    });
    let mut scene = Scene::default();
    let drawn = |scene: &Scene| -> Vec<Vec2> {
        scene
            .polygons
            .iter()
            .filter(|p| p.kind == PolygonKind::Free && whiskers.contains(&p.index))
            .flat_map(|p| scene.face(p).to_vec())
            .collect()
    };
    let rest = drawn(&face.pose(&face.rest(), view()));
    for k in 0..600u64 {
        let t = t0 + Duration::from_micros(16_667 * k);
        e.tick(t, [], view(), &mut scene);
        e.frame_done(t, None);
        assert_eq!(drawn(&scene), rest, "loop {k}: the whiskers hold still");
    }
    assert!(e.sway().settled());
    assert!(e.state().idle.blinks > 0, "idle life was on");
}
