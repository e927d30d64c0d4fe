//! What a polygon is in the rig: `set-role` takes a polygon out of its kind
//! and puts it into the one its new role needs, fitting a feature's control
//! points and ranges to it when it is to be that feature (as the importer
//! does), so an import's wrong guess is fixed in one step.

use glam::Vec2;

use super::{Doc, FeaturePolygon, Follow, Hole, PointPolygon, Polygon, Target, find};
use crate::editor::action::Role;
use crate::editor::doc::{contains, mirrored};
use crate::face::{Color, Design, Direction, Feature, PupilShape, Unit};

/// Gives `polygon` the role `role`.
pub(super) fn set_role(doc: &mut Doc, polygon: &str, role: Role) -> Result<(), String> {
    let t = find(doc, polygon)?;
    match t {
        Target::Face => {
            return Err(
                "the face polygon is the face; draw a shape and give it a role instead".into(),
            );
        }
        Target::Pupil(_) => {
            return Err(format!(
                "{polygon:?} is a pupil and stays one; make another shape the pupil \
                 (set-role SHAPE pupil_right) to replace it"
            ));
        }
        _ => {}
    }
    allowed(&doc.design, role)?;
    if same(doc, t, role) {
        return Err(format!("{polygon:?} already is {}", describe(role)));
    }
    let (p, behind) = take(doc, t);
    let name = p.name.clone();
    let had = doc.design.parts;
    put(doc, p, behind, role)?;
    let d = &mut doc.design;
    if d.parts != had {
        d.facs = d.facs.rebased(had, d.parts);
    }
    // A pupil mirrors only the other pupil, a point-attached polygon only
    // another point-attached one: a link the new kind cannot keep goes.
    let keeps = |doc: &Doc, other: &str| match (find(doc, &name), find(doc, other)) {
        (Ok(a), Ok(b)) => {
            !matches!(a, Target::Pupil(_))
                && matches!(a, Target::Point(..)) == matches!(b, Target::Point(..))
        }
        _ => false,
    };
    if let Some(other) = doc.mirror_of(&name).map(str::to_string)
        && !keeps(doc, &other)
    {
        doc.mirrors.retain(|(a, b)| *a != name && *b != name);
    }
    Ok(())
}

/// What the role needs of the face, refused with the reason.
fn allowed(d: &Design, role: Role) -> Result<(), String> {
    let part = |f: Feature| {
        if d.has_feature(f) {
            Ok(())
        } else {
            let part = f.part();
            Err(format!(
                "the face has no {}: part {} on adds it, or make a shape the {f} itself",
                part.noun(),
                part.name()
            ))
        }
    };
    match role {
        Role::Hole(Some(f))
            if !matches!(f, Feature::EyeRight | Feature::EyeLeft | Feature::Mouth) =>
        {
            Err(format!(
                "a hole can follow an eye or the mouth, not {f}; follows {f} reshapes a shape by its lines"
            ))
        }
        Role::Follows(f) => part(f),
        Role::Motor(m) => d.own_motor(m).map(|_| ()),
        _ => Ok(()),
    }
}

/// Whether `t` has `role` already (setting it again would change nothing;
/// being a feature fits the rig again, so it never is).
fn same(doc: &Doc, t: Target, role: Role) -> bool {
    let d = &doc.design;
    match (t, role) {
        (Target::Free(_), Role::Free) => true,
        (Target::Hole(i), Role::Hole(f)) => d.holes[i].feature == f,
        (Target::Feature(i), Role::Follows(f)) => d.feature_attached[i].feature == f,
        (Target::Point(i, _), Role::Motor(m)) => d.point_attached[i].motor == m,
        _ => false,
    }
}

fn describe(role: Role) -> String {
    match role {
        Role::Free => "a free shape".into(),
        Role::Hole(None) => "a hole that follows nothing".into(),
        Role::Hole(Some(f)) => format!("a hole that follows the {f}"),
        Role::Follows(f) => format!("a shape that follows the {f}"),
        Role::Is(f) => format!("the {f}"),
        Role::Motor(m) => format!("a shape that moves with {m}"),
    }
}

/// Takes the polygon out of the design: its outline at rest, and whether
/// it was drawn behind the face.
fn take(doc: &mut Doc, t: Target) -> (Polygon, bool) {
    let d = &mut doc.design;
    match t {
        Target::Hole(i) => (d.holes.remove(i).polygon, false),
        Target::Free(i) => {
            let behind = i < d.behind;
            if behind {
                d.behind -= 1;
            }
            (d.free.remove(i), behind)
        }
        Target::Feature(i) => {
            let p = d.feature_attached.remove(i);
            (p.polygon, p.behind)
        }
        Target::Point(i, _) => {
            let at = rest_fraction(d, d.point_attached[i].motor);
            let p = d.point_attached.remove(i);
            let vertices = p
                .min
                .iter()
                .zip(&p.max)
                .map(|(a, b)| a.lerp(*b, at))
                .collect();
            let polygon = Polygon {
                name: p.name,
                color: p.color,
                vertices,
                sway: p.sway,
                curve: None,
            };
            (polygon, false)
        }
        Target::Face | Target::Pupil(_) => unreachable!("refused by set_role"),
    }
}

/// Where a motor rests, 0 at its minimum and 1 at its maximum.
fn rest_fraction(d: &Design, m: crate::face::Motor) -> f32 {
    let l = d.limits(m);
    let at = match m.unit() {
        Unit::Percent => l.rest / 100.0,
        Unit::Degrees if l.max > l.min => (l.rest - l.min) / (l.max - l.min),
        Unit::Degrees => 0.0,
    };
    at.clamp(0.0, 1.0)
}

/// Puts the polygon back with its new role.
fn put(doc: &mut Doc, p: Polygon, behind: bool, role: Role) -> Result<(), String> {
    let d = &mut doc.design;
    let attached = |polygon: Polygon, feature: Feature, behind: bool| FeaturePolygon {
        polygon,
        feature,
        follow: Follow::Lines,
        clip: None,
        behind,
    };
    match role {
        Role::Free => free(d, p, behind),
        Role::Hole(feature) => d.holes.push(Hole {
            polygon: Polygon { sway: None, ..p },
            feature,
            follow: Follow::Opening,
        }),
        Role::Follows(f) => d
            .feature_attached
            .push(attached(p, f, behind || f.is_ear())),
        Role::Motor(m) => {
            let l = d.limits(m);
            let axis = |by: f32| match m.direction() {
                Direction::Horizontal => Vec2::new(by, 0.0),
                Direction::Vertical => Vec2::new(0.0, by),
            };
            // The shape is drawn at rest; at either end it has moved as far
            // as the motor moves its point.
            let (lo, hi) = match m.unit() {
                Unit::Percent => {
                    let at = l.min + l.rest / 100.0 * (l.max - l.min);
                    (axis(l.min - at), axis(l.max - at))
                }
                Unit::Degrees => (Vec2::ZERO, Vec2::ZERO),
            };
            d.point_attached.push(PointPolygon {
                name: p.name,
                color: p.color,
                motor: m,
                min: p.vertices.iter().map(|v| *v + lo).collect(),
                max: p.vertices.iter().map(|v| *v + hi).collect(),
                sway: p.sway,
                clip: None,
            });
        }
        Role::Is(f) => be(doc, p, behind, f)?,
    }
    Ok(())
}

/// A free polygon in its layer: on top of the ones behind the face, or of
/// all.
fn free(d: &mut Design, p: Polygon, behind: bool) {
    if behind {
        d.free.insert(d.behind.min(d.free.len()), p);
        d.behind += 1;
    } else {
        d.free.push(p);
    }
}

/// Makes the polygon feature `f` itself. What followed `f` before and lies
/// outside the new shape (a nose the importer took for the mouth) no longer
/// can: it becomes a free shape where it is drawn.
fn be(doc: &mut Doc, p: Polygon, behind: bool, f: Feature) -> Result<(), String> {
    let d = &mut doc.design;
    crate::import::rig::fit(d, f, &p.vertices)?;
    let outside = |vs: &[Vec2]| !contains(&p.vertices, super::middle(vs));
    let (holes, kept): (Vec<Hole>, Vec<Hole>) = std::mem::take(&mut d.holes)
        .into_iter()
        .partition(|h| h.feature == Some(f) && outside(&h.polygon.vertices));
    d.holes = kept;
    for h in holes {
        free(d, h.polygon, false);
    }
    let (loose, kept): (Vec<FeaturePolygon>, Vec<FeaturePolygon>) =
        std::mem::take(&mut d.feature_attached)
            .into_iter()
            .partition(|a| a.feature == f && outside(&a.polygon.vertices));
    d.feature_attached = kept;
    for a in loose {
        free(d, a.polygon, a.behind);
    }
    match f {
        Feature::EyeRight | Feature::EyeLeft | Feature::Mouth => {
            // Span for a drawn mouth, as the importer rigs one: its top edge
            // stays with the upper lip and its bottom goes with the lower.
            let follow = if f == Feature::Mouth {
                Follow::Span
            } else {
                Follow::Opening
            };
            if f != Feature::Mouth {
                let face = d.face.color;
                let style = &mut d.styles[f.index()];
                style.line_color.get_or_insert(shade(face, 0.55));
                style.line_width.get_or_insert(d.canvas.y.abs() / 100.0);
            }
            d.holes.push(Hole {
                polygon: Polygon { sway: None, ..p },
                feature: Some(f),
                follow,
            });
        }
        Feature::PupilRight | Feature::PupilLeft => {
            let i = usize::from(f == Feature::PupilLeft);
            let shape = |vs: Vec<Vec2>| PupilShape::Polygon(vs);
            let pupil = &mut d.pupils[i];
            pupil.name = p.name.clone();
            pupil.color = p.color;
            pupil.shape = shape(p.vertices.clone());
            if doc.mirror_pupils {
                let point = d.points[pupil_point(f).index()];
                let other = &mut d.pupils[1 - i];
                other.color = p.color;
                other.shape = shape(mirrored(&p.vertices));
                let twin = if i == 0 {
                    Feature::PupilLeft
                } else {
                    Feature::PupilRight
                };
                d.points[pupil_point(twin).index()] = Vec2::new(-point.x, point.y);
            }
        }
        Feature::BrowRight | Feature::BrowLeft | Feature::Nose => {
            d.feature_attached.push(FeaturePolygon {
                polygon: p,
                feature: f,
                follow: Follow::Lines,
                clip: None,
                behind,
            })
        }
        Feature::EarRight | Feature::EarLeft => d.feature_attached.push(FeaturePolygon {
            polygon: p,
            feature: f,
            follow: Follow::Lines,
            clip: None,
            behind: true,
        }),
    }
    Ok(())
}

fn pupil_point(f: Feature) -> crate::face::ControlPoint {
    use crate::face::ControlPoint as P;
    if f == Feature::PupilRight {
        P::Pr
    } else {
        P::Pl
    }
}

/// `c` darkened to `k` of its brightness (a lid line on skin).
fn shade(c: Color, k: f32) -> Color {
    let f = |v: u8| (v as f32 * k).round() as u8;
    Color::rgb(f(c.r), f(c.g), f(c.b))
}
