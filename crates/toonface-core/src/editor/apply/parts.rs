//! Parts beyond the paper's features (a nose, ears) added to a face or
//! taken away, and secondary motion set on a polygon.

use glam::Vec2;

use super::{Doc, FeaturePolygon, Follow, Polygon, Target, find, name_of, partners};
use crate::face::{Color, ControlPoint as P, Design, Feature, Motor, MotorLimits, Part, Sway};

/// Gives the face `part` or takes it away.
pub(super) fn set_part(doc: &mut Doc, part: Part, on: bool) -> Result<(), String> {
    if part == Part::Paper {
        return Err("the eyes, brows, pupils and mouth are always there".into());
    }
    let had = doc.design.parts;
    if doc.design.has(part) == on {
        let state = if on { "already has" } else { "has no" };
        return Err(format!("the face {state} {}", part.name()));
    }
    if on {
        match part {
            Part::Nose => add_nose(&mut doc.design),
            _ => add_ears(doc),
        }
    } else {
        remove(doc, part);
    }
    let d = &mut doc.design;
    d.parts.set(part, on);
    d.facs = d.facs.rebased(had, d.parts);
    Ok(())
}

/// A limit `lo..hi` for a percent motor, its point resting inside.
fn range(lo: f32, hi: f32) -> MotorLimits {
    MotorLimits {
        min: lo,
        max: hi,
        rest: 0.0,
    }
}

/// A skin colour a shade darker (or, on a dark face, lighter).
fn shade(c: Color, by: f32) -> Color {
    let f = |v: u8| (v as f32 * by).round().clamp(0.0, 255.0) as u8;
    Color::rgb(f(c.r), f(c.g), f(c.b))
}

/// A nose halfway between the eyes and the mouth: its tip at the bottom,
/// its wings a little above at either side, and a rounded, tip-down shape
/// that follows them.
fn add_nose(d: &mut Design) {
    let eyes = d.point(P::Erl).y.min(d.point(P::Ell).y);
    let mouth = d.point(P::Mt);
    let gap = (eyes - mouth.y).abs().max(1.0);
    let u = gap / 10.0;
    let apart = (d.point(P::Ell).x - d.point(P::Erl).x).abs().max(gap);
    let tip = Vec2::new(mouth.x, mouth.y + 0.42 * gap);
    let w = 0.17 * apart;
    d.points[P::Nt.index()] = tip;
    d.points[P::Nr.index()] = Vec2::new(tip.x - w, tip.y + 0.9 * u);
    d.points[P::Nl.index()] = Vec2::new(tip.x + w, tip.y + 0.9 * u);
    d.set_range_around(Motor::Nt, 1.0 * u, 2.0 * u);
    d.set_range_around(Motor::Nrh, 1.2 * u, 0.8 * u);
    d.set_range_around(Motor::Nrv, 0.6 * u, 1.6 * u);
    d.set_range_around(Motor::Nlh, 0.8 * u, 1.2 * u);
    d.set_range_around(Motor::Nlv, 0.6 * u, 1.6 * u);
    let top = tip.y + 2.0 * u;
    let half = w + 0.3 * u;
    // Round corners at the top, sides that curve in to a rounded tip.
    let mut vs = Vec::new();
    for k in 0..=6 {
        let a = std::f32::consts::FRAC_PI_2 * k as f32 / 6.0;
        let r = 0.6 * u;
        vs.push(Vec2::new(
            tip.x + half - r + r * a.sin(),
            top - r + r * a.cos(),
        ));
    }
    for k in 1..6 {
        let s = k as f32 / 6.0;
        let x = tip.x + half * (1.0 - s) * (1.0 - 0.35 * s);
        vs.push(Vec2::new(x, top - 0.6 * u - (top - 0.6 * u - tip.y) * s));
    }
    vs.push(tip);
    let right: Vec<Vec2> = vs
        .iter()
        .rev()
        .skip(1)
        .map(|v| Vec2::new(2.0 * tip.x - v.x, v.y))
        .collect();
    vs.extend(right);
    d.feature_attached.push(FeaturePolygon {
        polygon: Polygon {
            name: "nose".into(),
            color: shade(d.face.color, 0.62),
            vertices: vs,
            sway: None,
            curve: None,
        },
        feature: Feature::Nose,
        follow: Follow::Lines,
        clip: None,
        behind: false,
    });
}

/// Ears at the top of the face's outline, leaning out, behind the face,
/// with a lighter inside; mirror-linked.
fn add_ears(doc: &mut Doc) {
    let d = &mut doc.design;
    let (lo, hi) = d.face.vertices.iter().fold(
        (Vec2::splat(f32::MAX), Vec2::splat(f32::MIN)),
        |(lo, hi), v| (lo.min(*v), hi.max(*v)),
    );
    let (centre, half) = ((lo + hi) / 2.0, (hi - lo) / 2.0);
    let length = 0.5 * half.y;
    // The outline's point nearest 125° from the centre (up and to the
    // viewer's left: the right ear), a little inside it.
    let toward = Vec2::from_angle(125f32.to_radians());
    let edge = d
        .face
        .vertices
        .iter()
        .copied()
        .max_by(|a, b| {
            let da = (*a - centre).normalize_or_zero().dot(toward);
            let db = (*b - centre).normalize_or_zero().dot(toward);
            da.total_cmp(&db)
        })
        .unwrap_or(centre + toward * half);
    let lean = Vec2::from_angle(112f32.to_radians());
    let base = edge - lean * 0.2 * length;
    let tip = base + lean * length;
    let mirror = |v: Vec2| Vec2::new(2.0 * centre.x - v.x, v.y);
    d.points[P::EarBase.index()] = base;
    d.points[P::Ear.index()] = tip;
    d.points[P::EalBase.index()] = mirror(base);
    d.points[P::Eal.index()] = mirror(tip);
    d.set_range_around(Motor::Earh, 0.6 * length, 0.3 * length);
    d.set_range_around(Motor::Earv, 0.7 * length, 0.2 * length);
    d.set_range_around(Motor::Ealh, 0.3 * length, 0.6 * length);
    d.set_range_around(Motor::Ealv, 0.7 * length, 0.2 * length);
    // A pointed ear, and its lighter inside a little out along it.
    let outer = ear_outline(base, lean, 0.42 * length, length);
    let inner: Vec<Vec2> = ear_outline(base, lean, 0.24 * length, 0.8 * length)
        .into_iter()
        .map(|v| v + lean * 0.1 * length)
        .collect();
    let skin = d.face.color;
    let pink = Color::rgb(0xf2, 0xa0, 0xa8);
    for (name, color, vs) in [("ear", skin, outer), ("inner ear", pink, inner)] {
        // The left one mirrored, its outline run the same way round.
        let left: Vec<Vec2> = vs.iter().rev().map(|v| mirror(*v)).collect();
        for (side, feature, vertices) in [
            ("right", Feature::EarRight, vs),
            ("left", Feature::EarLeft, left),
        ] {
            doc.design.feature_attached.push(FeaturePolygon {
                polygon: Polygon {
                    name: format!("{name} {side}"),
                    color,
                    vertices,
                    sway: None,
                    curve: None,
                },
                feature,
                follow: Follow::Lines,
                clip: None,
                behind: true,
            });
        }
        link_mirrors(doc, format!("{name} right"), format!("{name} left"));
    }
}

/// An ear's outline from `base` along `lean`: `width` either side at the
/// base, narrowing to a rounded tip `reach` away.
fn ear_outline(base: Vec2, lean: Vec2, width: f32, reach: f32) -> Vec<Vec2> {
    let across = lean.perp();
    let at = |k: i32, side: f32| {
        let s = k as f32 / 8.0;
        base + lean * (reach * s) + across * (side * width * (1.0 - s).powf(0.8))
    };
    (0..=8)
        .map(|k| at(k, 1.0))
        .chain((0..8).rev().map(|k| at(k, -1.0)))
        .collect()
}

/// Links `a` and `b` as mirror images, where each name is one
/// feature-attached polygon's alone and neither is linked yet.
fn link_mirrors(doc: &mut Doc, a: String, b: String) {
    let unique = |n: &str| {
        doc.design
            .feature_attached
            .iter()
            .filter(|p| p.polygon.name == n)
            .count()
            == 1
            && find(doc, n).is_ok_and(|t| matches!(t, Target::Feature(_)))
    };
    if unique(&a) && unique(&b) && doc.mirror_of(&a).is_none() && doc.mirror_of(&b).is_none() {
        doc.mirrors.push((a, b));
    }
}

/// Takes the part away with the polygons that follow it.
fn remove(doc: &mut Doc, part: Part) {
    let d = &mut doc.design;
    let mut gone: Vec<String> = Vec::new();
    d.feature_attached.retain(|p| {
        let keep = p.feature.part() != part;
        if !keep {
            gone.push(p.polygon.name.clone());
        }
        keep
    });
    d.point_attached.retain(|p| {
        let keep = p.motor.part() != part;
        if !keep {
            gone.push(p.name.clone());
        }
        keep
    });
    for p in part.points() {
        d.points[p.index()] = Vec2::ZERO;
    }
    for m in part.motors() {
        d.motors[m.index()] = range(0.0, 1.0);
    }
    doc.mirrors
        .retain(|(a, b)| !gone.contains(a) && !gone.contains(b));
}

/// Sets (or clears) a polygon's sway, and its mirror partner's.
pub(super) fn set_sway(doc: &mut Doc, polygon: &str, sway: Option<Sway>) -> Result<(), String> {
    let t = find(doc, polygon)?;
    let mut targets = vec![t];
    targets.extend(partners(doc, t));
    for t in targets {
        let mirrored = t != targets_first(doc, polygon);
        let s = sway.map(|mut s| {
            if mirrored {
                s.anchor = s.anchor.map(|a| Vec2::new(-a.x, a.y));
            }
            s
        });
        let d = &mut doc.design;
        let slot = match t {
            Target::Free(i) => &mut d.free[i].sway,
            Target::Feature(i) => &mut d.feature_attached[i].polygon.sway,
            Target::Point(i, _) => &mut d.point_attached[i].sway,
            _ => {
                return Err(format!(
                    "{:?} cannot sway: only free, feature- and point-attached polygons do",
                    name_of(doc, t)
                ));
            }
        };
        *slot = s;
    }
    Ok(())
}

/// The polygon an action names (its partners are the others).
fn targets_first(doc: &Doc, polygon: &str) -> Target {
    find(doc, polygon).unwrap_or(Target::Face)
}
