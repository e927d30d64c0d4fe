//! The mouth stays on the face: each mouth motor's range is shortened
//! where, at its end, the posed mouth (its hole, and what is drawn over
//! it unclipped or clipped to the face) would reach past the face's
//! outline; the face polygon is not drawn under an open mouth, so the
//! hole would show over the background.

use glam::Vec2;

use super::place::settle_rests;
use crate::face::{Clip, Design, Face, Feature, Motor, PolygonKind};
use crate::geometry::View;
use crate::import::contours::inside;

/// The mouth's motors.
const MOUTH: [Motor; 5] = [Motor::Mb, Motor::Mrh, Motor::Mlh, Motor::Mrv, Motor::Mlv];
/// How far past the outline counts as on it: a fifth of a percent of
/// the canvas (0.8 pixel at 400×400).
const SLACK: f32 = 0.002;
/// Halvings of a range's end to find how far it may go.
const STEPS: u32 = 14;

/// How far (face units) the mouth reaches past the face's outline with
/// `motor` at `percent` and the rest at rest.
fn reach(face: &Face, motor: Motor, percent: f32) -> f32 {
    let d = face.design();
    let mut m = face.rest();
    m.set(motor, percent);
    let view = View {
        width: d.canvas.x.max(1.0) as u32,
        height: d.canvas.y.max(1.0) as u32,
        scale: 1.0,
    };
    let scene = face.pose(&m, view);
    let outline = &d.face.vertices;
    let mut worst = 0.0f32;
    for p in &scene.polygons {
        let mouth = match p.kind {
            PolygonKind::Hole => d.holes[p.index].feature == Some(Feature::Mouth),
            PolygonKind::FeatureAttached => {
                d.feature_attached[p.index].feature == Feature::Mouth && p.clip != Clip::Hole
            }
            _ => false,
        };
        if mouth {
            for v in scene.face(p) {
                if !inside(outline, *v) {
                    worst = worst.max(distance(*v, outline));
                }
            }
        }
    }
    worst
}

/// The distance from `p` to the nearest edge of `ring`.
fn distance(p: Vec2, ring: &[Vec2]) -> f32 {
    let n = ring.len();
    (0..n)
        .map(|i| {
            let (a, b) = (ring[i], ring[(i + 1) % n]);
            let ab = b - a;
            let t = ((p - a).dot(ab) / ab.length_squared().max(1e-12)).clamp(0.0, 1.0);
            (a + ab * t - p).length()
        })
        .fold(f32::INFINITY, f32::min)
}

/// Shortens the mouth motors' ranges so the mouth stays on the face at
/// both ends; each range shortened is a line of `notes`.
pub(super) fn keep_mouth_on_face(d: &mut Design, notes: &mut Vec<String>) {
    if !d.holes.iter().any(|h| h.feature == Some(Feature::Mouth)) {
        return;
    }
    let slack = SLACK * d.canvas.max_element();
    for motor in MOUTH {
        for end in [0.0f32, 100.0] {
            let face = Face::new(d.clone());
            let rest = d.motors[motor.index()].rest;
            if reach(&face, motor, end) <= slack || reach(&face, motor, rest) > slack {
                continue;
            }
            let (mut ok, mut bad) = (rest, end);
            for _ in 0..STEPS {
                let mid = (ok + bad) * 0.5;
                if reach(&face, motor, mid) <= slack {
                    ok = mid;
                } else {
                    bad = mid;
                }
            }
            let l = &mut d.motors[motor.index()];
            let at = l.min + (l.max - l.min) * ok / 100.0;
            let kept = (ok - rest).abs() / (end - rest).abs().max(1e-6) * 100.0;
            if end == 0.0 {
                l.min = at;
            } else {
                l.max = at;
            }
            settle_rests(d);
            let side = if end == 0.0 { "low" } else { "high" };
            notes.push(format!(
                "{}: its {side} end was brought in to {kept:.0} % of the way from rest, so the mouth stays on the face",
                motor.code()
            ));
        }
    }
}
