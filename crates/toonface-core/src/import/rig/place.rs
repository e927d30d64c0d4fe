//! Placing what was recognized in the design: polygons with their roles,
//! eyes with their closed lines, control points and motor ranges of the
//! eyes, mouth and brows, and the rests they start at.

use glam::Vec2;

use super::{
    Clip, Color, Design, Feature, FeaturePolygon, Follow, Hole, Lines, Motor, MotorLimits, P,
    Polygon, Pupil, PupilShape, Role, Shape, Unit, inside, leftmost, rightmost, vertical_span,
};

/// Puts shape `s` into the design as what it became.
pub(super) fn place(d: &mut Design, s: &Shape, r: Role, face_color: Color) {
    let poly = || Polygon {
        name: s.name.clone(),
        color: s.color,
        vertices: s.outline.clone(),
        sway: None,
        curve: None,
    };
    let hole = |polygon, feature, follow| Hole {
        polygon,
        feature,
        follow,
    };
    let attached = |feature, follow, clip| FeaturePolygon {
        polygon: poly(),
        feature,
        follow,
        clip: Some(clip),
        behind: false,
    };
    match r {
        // The face is the design's own; a pupil went in with its eye.
        Role::Face | Role::Pupil(_) | Role::Hidden => {}
        Role::Eye(feature) => place_eye(d, s, feature, face_color),
        // Span, not Opening: a curved mouth has vertices above its upper
        // line, which Opening would move up as the lower lip drops; with
        // span its top edge stays with the upper lip and its bottom edge
        // goes with the lower one.
        // Its lines a curve: an open mouth is round, not a V.
        Role::Mouth => {
            d.styles[Feature::Mouth.index()].lines = Lines::Curve;
            d.holes
                .push(hole(poly(), Some(Feature::Mouth), Follow::Span))
        }
        // A highlight goes with the gaze, and shows only in the eye.
        Role::EyeDetail(feature) => {
            let pupil = if feature == Feature::EyeRight {
                Feature::PupilRight
            } else {
                Feature::PupilLeft
            };
            d.feature_attached
                .push(attached(pupil, Follow::Lines, Clip::Hole));
        }
        // Teeth stay with the upper lip, a tongue with the lower; a tongue
        // that sticks out of the mouth may, but never past the face.
        Role::MouthInside => {
            let clip = if inside_mouth(d, s) {
                Clip::Hole
            } else {
                Clip::Face
            };
            d.feature_attached
                .push(attached(Feature::Mouth, Follow::Lines, clip));
        }
        Role::Brow(feature) | Role::Ear(feature) => {
            d.feature_attached
                .push(attached(feature, Follow::Lines, Clip::None))
        }
        Role::Nose => d
            .feature_attached
            .push(attached(Feature::Nose, Follow::Lines, Clip::None)),
        Role::Under => d.holes.push(hole(poly(), None, Follow::Opening)),
        Role::Free => d.free.push(poly()),
    }
}

/// An eye: a hole that closes to a lid line. A ring-shaped eye (an
/// outlined one) is its outer ring in its colour with the face showing
/// through its middle: a hole of face colour over it, so a pupil in the
/// middle is in a hole.
pub(super) fn place_eye(d: &mut Design, s: &Shape, feature: Feature, face_color: Color) {
    // Shut, it shows a lid line: in its outline's colour when it has one (a
    // ring), else a darker skin (the eye itself is gone).
    let lid = if s.holes.is_empty() {
        shade(face_color, 0.55)
    } else {
        s.color
    };
    let style = &mut d.styles[feature.index()];
    style.line_color = Some(lid);
    style.line_width = Some(d.canvas.y.abs() / 100.0);
    let hole = |name: String, color, vertices: &[Vec2]| Hole {
        polygon: Polygon {
            name,
            color,
            vertices: vertices.to_vec(),
            sway: None,
            curve: None,
        },
        feature: Some(feature),
        follow: Follow::Opening,
    };
    d.holes.push(hole(s.name.clone(), s.color, &s.outer));
    for (k, ring) in s.holes.iter().enumerate() {
        let name = format!("{} inside {}", s.name, k + 1);
        d.holes.push(hole(name, face_color, ring));
    }
}

/// `c` darkened to `k` of its brightness.
pub(super) fn shade(c: Color, k: f32) -> Color {
    let f = |v: u8| (v as f32 * k).round() as u8;
    Color {
        r: f(c.r),
        g: f(c.g),
        b: f(c.b),
        a: c.a,
    }
}

/// Whether `s` lies within the mouth as drawn (teeth), not out of it (a
/// tongue sticking out): most of its vertices inside the mouth's hole.
pub(super) fn inside_mouth(d: &Design, s: &Shape) -> bool {
    let Some(mouth) = d.holes.iter().find(|h| h.feature == Some(Feature::Mouth)) else {
        return false;
    };
    let vs = &mouth.polygon.vertices;
    let n = s.outline.iter().filter(|v| inside(vs, **v)).count();
    n * 10 >= s.outline.len() * 9
}

/// Each percent motor rests where its control point is drawn.
pub(super) fn settle_rests(d: &mut Design) {
    let motors: Vec<Motor> = d.motor_list().collect();
    settle(d, &motors);
}

/// Each of `motors` that is a percent motor rests where its control point
/// is drawn.
pub(super) fn settle(d: &mut Design, motors: &[Motor]) {
    for &m in motors.iter().filter(|m| m.unit() == Unit::Percent) {
        let p = d.points[m.point().index()];
        let at = match m.direction() {
            crate::face::Direction::Horizontal => p.x,
            crate::face::Direction::Vertical => p.y,
        };
        let l = &mut d.motors[m.index()];
        l.rest = ((at - l.min) / (l.max - l.min) * 100.0).clamp(0.0, 100.0);
    }
}

/// Names for people: the drawing's own ids where it has them, else what
/// each shape became ("eye right", "mouth", ...); unrecognized shapes keep
/// "shape N", their place in the drawing.
pub(super) fn name_by_role(all: &mut [Shape], role: &[Option<Role>], d: &mut Design) {
    let side = |f: Feature| match f {
        Feature::EyeRight | Feature::PupilRight | Feature::BrowRight => "right",
        _ => "left",
    };
    let mut taken = std::collections::HashSet::new();
    for (i, s) in all.iter_mut().enumerate() {
        let base = match role[i] {
            _ if !s.id.is_empty() => s.id.clone(),
            Some(Role::Face) => "face".into(),
            Some(Role::Eye(f)) => format!("eye {}", side(f)),
            Some(Role::Pupil(f)) => format!("pupil {}", side(f)),
            Some(Role::EyeDetail(f)) => format!("eye {} detail", side(f)),
            Some(Role::Mouth) => "mouth".into(),
            Some(Role::MouthInside) => "in the mouth".into(),
            Some(Role::Brow(f)) => format!("brow {}", side(f)),
            _ => format!("shape {}", i + 1),
        };
        let mut name = base.clone();
        let mut k = 2;
        while !taken.insert(name.clone()) {
            name = format!("{base} {k}");
            k += 1;
        }
        if let Some(Role::Pupil(f)) = role[i] {
            d.pupils[if f == Feature::PupilRight { 0 } else { 1 }].name = name.clone();
        }
        if role[i] == Some(Role::Face) {
            d.face.name = name.clone();
        }
        s.name = name;
    }
}

/// `vs` with points added so no edge is longer than `step`.
pub(super) fn subdivide(vs: &[Vec2], step: f32) -> Vec<Vec2> {
    if step.is_nan() || step <= 0.0 {
        return vs.to_vec();
    }
    let n = vs.len();
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let (a, b) = (vs[i], vs[(i + 1) % n]);
        let parts = ((a.distance(b) / step).ceil() as usize).clamp(1, 64);
        out.extend((0..parts).map(|k| a.lerp(b, k as f32 / parts as f32)));
    }
    out
}

/// The lower lid a straight line along the eye's bottom, its corners just
/// beyond the eye's sides, the upper lid's point at the top of its middle:
/// the upper lid then squashes the drawn eye down onto the bottom line
/// (a blink as a cartoonist draws one), and at its lowest the eye is gone.
pub(super) fn rig_eye(d: &mut Design, e: &Shape, feature: Feature) {
    let w = e.size().x;
    let lo = e.min.y;
    let left = Vec2::new(e.min.x - 0.01 * w, lo);
    let right = Vec2::new(e.max.x + 0.01 * w, lo);
    let cx = (left.x + right.x) * 0.5;
    let hi = vertical_span(&e.outline, cx).map_or(e.max.y, |s| s.1);
    let h = (hi - lo).max(1e-3);
    let (inner, outer, upper, lower) = match feature {
        Feature::EyeRight => (P::ErIn, P::ErOut, Motor::Eru, Motor::Erl),
        _ => (P::ElIn, P::ElOut, Motor::Elu, Motor::Ell),
    };
    // The right eye is on the viewer's left: its inner corner is its right.
    let (inner_at, outer_at) = if feature == Feature::EyeRight {
        (right, left)
    } else {
        (left, right)
    };
    d.points[inner.index()] = inner_at;
    d.points[outer.index()] = outer_at;
    d.points[upper.point().index()] = Vec2::new(cx, hi);
    d.points[lower.point().index()] = Vec2::new(cx, lo);
    d.motors[upper.index()] = limits(lo, hi + 0.2 * h);
    d.motors[lower.index()] = limits(lo - 0.2 * h, lo + 0.5 * h);
}

/// Corners at the mouth's left and right extremes, top and bottom where its
/// middle is; `Mb` opens it by up to half its width, short of the chin;
/// the corners move 12 % of the width out and up or down, and 20 % in (an
/// "oo" is narrow).
pub(super) fn rig_mouth(d: &mut Design, m: &Shape, face: &Shape) {
    let (left, right) = (leftmost(&m.outline), rightmost(&m.outline));
    let w = right.x - left.x;
    let cx = (left.x + right.x) * 0.5;
    let (lo, hi) = vertical_span(&m.outline, cx).unwrap_or((m.min.y, m.max.y));
    d.points[P::Mr.index()] = left;
    d.points[P::Ml.index()] = right;
    d.points[P::Mt.index()] = Vec2::new(cx, hi);
    d.points[P::Mb.index()] = Vec2::new(cx, lo);
    let chin = vertical_span(&face.outline, cx).map_or(face.min.y, |s| s.0);
    // Never past the chin: the face is not drawn under an open mouth.
    let open = (lo - 0.5 * w).max(chin + 0.1 * (lo - chin));
    d.motors[Motor::Mb.index()] = limits(open.min(lo - 1e-3 * w), hi.max(lo + 1e-3 * w));
    d.motors[Motor::Mrh.index()] = limits(left.x - 0.12 * w, left.x + 0.2 * w);
    d.motors[Motor::Mlh.index()] = limits(right.x - 0.2 * w, right.x + 0.12 * w);
    d.motors[Motor::Mrv.index()] = limits(left.y - 0.12 * w, left.y + 0.12 * w);
    d.motors[Motor::Mlv.index()] = limits(right.y - 0.12 * w, right.y + 0.12 * w);
}

/// Medial, central and lateral points along the brow's middle line.
/// The ends at the brow's tips (so no vertex lies beyond its lines and
/// swings with their slope), the middle point halfway along.
pub(super) fn rig_brow(d: &mut Design, b: &Shape, feature: Feature, axis: f32, face_h: f32) {
    let (left, right) = (leftmost(&b.outline), rightmost(&b.outline));
    let (near, far) = if (left.x - axis).abs() < (right.x - axis).abs() {
        (left, right)
    } else {
        (right, left)
    };
    let x = (near.x + far.x) * 0.5;
    let y = vertical_span(&b.outline, x).map_or(b.centre().y, |(lo, hi)| (lo + hi) * 0.5);
    place_brow(d, feature, [near, Vec2::new(x, y), far], face_h);
}

/// A brow's medial, central and lateral points, each free to move down by
/// 6 % and up by 8 % of the face's height (the default face's proportions).
pub(super) fn place_brow(d: &mut Design, feature: Feature, at: [Vec2; 3], face_h: f32) {
    let points = match feature {
        Feature::BrowRight => [P::Brm, P::Brc, P::Brl],
        _ => [P::Blm, P::Blc, P::Bll],
    };
    for (p, v) in points.into_iter().zip(at) {
        d.points[p.index()] = v;
        if let Some(m) = p.motor(crate::face::Direction::Vertical) {
            d.motors[m.index()] = limits(v.y - 0.06 * face_h, v.y + 0.08 * face_h);
        }
    }
}

pub(super) fn limits(min: f32, max: f32) -> MotorLimits {
    MotorLimits {
        min,
        max,
        rest: 0.0,
    }
}

/// A pupil that shows nothing: the drawing's eye has none.
pub(super) fn invisible_pupil(name: &str, eye_color: Color, radius: f32, eyeball: f32) -> Pupil {
    Pupil {
        name: name.into(),
        color: Color { a: 0, ..eye_color },
        shape: PupilShape::Circle { radius },
        eyeball,
    }
}

/// The nose's points: its tip at the bottom middle, its wings at its
/// sides a third of the way up; ranges a fraction of its size.
pub(super) fn rig_nose(d: &mut Design, n: &Shape) {
    let (c, size) = (n.centre(), n.size());
    let (w, h) = (size.x.max(1e-3), size.y.max(1e-3));
    let tip = Vec2::new(c.x, n.min.y + 0.1 * h);
    let wing = n.min.y + 0.4 * h;
    d.points[P::Nt.index()] = tip;
    d.points[P::Nr.index()] = Vec2::new(n.min.x + 0.15 * w, wing);
    d.points[P::Nl.index()] = Vec2::new(n.max.x - 0.15 * w, wing);
    d.set_range_around(Motor::Nt, 0.2 * h, 0.4 * h);
    d.set_range_around(Motor::Nrh, 0.2 * w, 0.1 * w);
    d.set_range_around(Motor::Nrv, 0.1 * h, 0.4 * h);
    d.set_range_around(Motor::Nlh, 0.1 * w, 0.2 * w);
    d.set_range_around(Motor::Nlv, 0.1 * h, 0.4 * h);
    d.parts.nose = true;
}

/// An ear's points: its base where it meets the head (the middle of its
/// vertices inside the face, else its vertex nearest the face's centre)
/// and its tip (its vertex farthest from the base); its tip's ranges a
/// fraction of its length, out and down more than in and up.
pub(super) fn rig_ear(d: &mut Design, e: &Shape, feature: Feature, face: &Shape) {
    let within: Vec<Vec2> = e
        .outline
        .iter()
        .copied()
        .filter(|v| inside(&face.outer, *v))
        .collect();
    let centre = face.centre();
    let base = if within.is_empty() {
        e.outline
            .iter()
            .copied()
            .min_by(|a, b| a.distance(centre).total_cmp(&b.distance(centre)))
            .unwrap_or(centre)
    } else {
        within.iter().copied().sum::<Vec2>() / within.len() as f32
    };
    let tip = e
        .outline
        .iter()
        .copied()
        .max_by(|a, b| a.distance(base).total_cmp(&b.distance(base)))
        .unwrap_or(base);
    let length = tip.distance(base).max(1e-3);
    let (tip_at, base_at, h, v) = if feature == Feature::EarRight {
        (P::Ear, P::EarBase, Motor::Earh, Motor::Earv)
    } else {
        (P::Eal, P::EalBase, Motor::Ealh, Motor::Ealv)
    };
    d.points[tip_at.index()] = tip;
    d.points[base_at.index()] = base;
    // Out is toward −x for the right ear: down its range.
    let (out, inward) = (0.6 * length, 0.3 * length);
    if feature == Feature::EarRight {
        d.set_range_around(h, out, inward);
    } else {
        d.set_range_around(h, inward, out);
    }
    d.set_range_around(v, 0.7 * length, 0.2 * length);
    d.parts.ears = true;
}
