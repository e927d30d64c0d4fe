//! Rig actions: control points (and what follows them), pupils, motor
//! ranges, visemes.

use glam::Vec2;

use super::{Action, ControlPoint, Direction, Doc, PupilKind, PupilShape, Side, Unit};

/// Moves a control point at rest; its percent motors' ranges move with it
/// (so it rests at the same percent), and a polygon pupil moves with its
/// point (the other one too, mirrored, while the pupils are linked).
pub(super) fn move_control_point(doc: &mut Doc, point: ControlPoint, by: Vec2, rig_only: bool) {
    let rest_points = doc.design.points;
    // Bound to the lines as they were drawn, before the move.
    let rig = (!rig_only).then(|| crate::face::rig::Rig::new(&doc.design));
    let mut moves = vec![(point, by)];
    let pupil = matches!(point, ControlPoint::Pr | ControlPoint::Pl);
    if (doc.symmetric || (pupil && doc.mirror_pupils))
        && let Some(other) = point.mirror()
    {
        moves.push((other, Vec2::new(-by.x, by.y)));
    }
    for &(p, by) in &moves {
        let d = &mut doc.design;
        d.points[p.index()] += by;
        for dir in [Direction::Horizontal, Direction::Vertical] {
            if let Some(m) = p.motor(dir).filter(|m| m.unit() == Unit::Percent) {
                let l = &mut d.motors[m.index()];
                l.min += axis(by, dir);
                l.max += axis(by, dir);
            }
        }
        if let Some(i) = [ControlPoint::Pr, ControlPoint::Pl]
            .iter()
            .position(|c| *c == p)
            && let PupilShape::Polygon(vs) = &mut d.pupils[i].shape
        {
            vs.iter_mut().for_each(|v| *v += by);
        }
    }
    if let Some(rig) = rig {
        follow_points(doc, &rig, &rest_points, &moves);
    }
}

/// Moves the drawing the moved control points govern, from where it was
/// drawn around `rest_points` to the points as they are now: each vertex
/// of a hole or feature-attached polygon as the paper's interpolation
/// moves it when the points move by that much, and a point-attached
/// polygon whose motor moves a moved point along with it.
pub(super) fn follow_points(
    doc: &mut Doc,
    rig: &crate::face::rig::Rig,
    rest_points: &[Vec2; ControlPoint::COUNT],
    moves: &[(ControlPoint, Vec2)],
) {
    let now = doc.design.points;
    let lines = rig.lines(&now);
    // A curved polygon's knots are among its vertices: where they were.
    let tol = crate::face::curve::tolerance(doc.design.canvas);
    let knots_at = |p: &crate::face::Polygon| {
        p.curve
            .as_ref()
            .map(|c| c.flatten_with_knots(tol).1)
            .unwrap_or_default()
    };
    let hole_knots: Vec<Vec<usize>> = doc
        .design
        .holes
        .iter()
        .map(|h| knots_at(&h.polygon))
        .collect();
    let attached_knots: Vec<Vec<usize>> = doc
        .design
        .feature_attached
        .iter()
        .map(|p| knots_at(&p.polygon))
        .collect();
    let moved =
        |f: crate::face::Feature, vs: &mut Vec<Vec2>, binds: &[crate::face::rig::Binding]| {
            for (v, b) in vs.iter_mut().zip(binds) {
                *v = rig.apply(b, *v, &lines, f, &now, rest_points);
            }
        };
    let d = &mut doc.design;
    for (h, binds) in d.holes.iter_mut().zip(&rig.holes) {
        if let Some(f) = h.feature {
            moved(f, &mut h.polygon.vertices, binds);
        }
    }
    for (p, binds) in d.feature_attached.iter_mut().zip(&rig.feature_attached) {
        moved(p.feature, &mut p.polygon.vertices, binds);
    }
    // Each knot goes where its vertex went; the curve is flattened again.
    let polygons = d
        .holes
        .iter_mut()
        .map(|h| &mut h.polygon)
        .zip(&hole_knots)
        .chain(
            d.feature_attached
                .iter_mut()
                .map(|p| &mut p.polygon)
                .zip(&attached_knots),
        );
    for (p, at) in polygons {
        if let Some(c) = &mut p.curve {
            for (k, i) in c.knots.iter_mut().zip(at) {
                if let Some(v) = p.vertices.get(*i) {
                    k.at = *v;
                }
            }
            p.vertices = c.flatten(tol);
        }
    }
    for p in &mut d.point_attached {
        if let Some((_, by)) = moves.iter().find(|(cp, _)| *cp == p.motor.point()) {
            p.min
                .iter_mut()
                .chain(p.max.iter_mut())
                .for_each(|v| *v += *by);
        }
    }
}

/// A position's coordinate along a motor's direction.
pub(super) fn axis(p: Vec2, d: Direction) -> f32 {
    match d {
        Direction::Horizontal => p.x,
        Direction::Vertical => p.y,
    }
}

pub(super) fn pupil_point(i: usize) -> ControlPoint {
    [ControlPoint::Pr, ControlPoint::Pl][i]
}

/// The pupils an action on `side` changes.
pub(super) fn pupil_sides(doc: &Doc, side: Option<Side>) -> Result<Vec<usize>, String> {
    match (doc.mirror_pupils, side) {
        (true, _) => Ok(vec![0, 1]),
        (false, Some(s)) => Ok(vec![s.index()]),
        (false, None) => Err("the pupils are not mirrored: say which, right or left".into()),
    }
}

/// The pupils' shape and size.
pub(super) fn pupils(doc: &mut Doc, action: &Action) -> Result<(), String> {
    match action {
        Action::Pupils(kind, side) => {
            for i in pupil_sides(doc, *side)? {
                let centre = doc.design.point(pupil_point(i));
                let p = &mut doc.design.pupils[i];
                p.shape = match (kind, &p.shape) {
                    (PupilKind::Circle, PupilShape::Polygon(vs)) => {
                        let r = vs.iter().map(|v| v.distance(centre)).sum::<f32>()
                            / vs.len().max(1) as f32;
                        PupilShape::Circle { radius: r.max(0.5) }
                    }
                    (PupilKind::Polygon, PupilShape::Circle { radius }) => PupilShape::Polygon(
                        (0..8)
                            .map(|k| {
                                let a = std::f32::consts::TAU * k as f32 / 8.0;
                                centre + Vec2::new(a.cos(), a.sin()) * *radius
                            })
                            .collect(),
                    ),
                    (_, same) => same.clone(),
                };
            }
        }
        Action::PupilSize(factor, side) => {
            for i in pupil_sides(doc, *side)? {
                let centre = doc.design.point(pupil_point(i));
                match &mut doc.design.pupils[i].shape {
                    PupilShape::Circle { radius } => *radius *= factor,
                    PupilShape::Polygon(vs) => vs
                        .iter_mut()
                        .for_each(|v| *v = centre + (*v - centre) * *factor),
                }
            }
        }
        other => return Err(format!("{} is not a pupil action", other.name())),
    }
    Ok(())
}

/// A motor's range; in symmetric editing its mirror's too, mirrored (a
/// horizontal range across the axis).
pub(super) fn set_range(doc: &mut Doc, motor: crate::face::Motor, min: f32, max: f32) {
    set_one_range(doc, motor, min, max);
    if doc.symmetric
        && let Some(other) = motor.mirror()
    {
        let (lo, hi) = match (other.unit(), other.direction()) {
            (Unit::Percent, Direction::Horizontal) => (-max, -min),
            (Unit::Degrees, Direction::Horizontal) => (-max, -min),
            _ => (min, max),
        };
        set_one_range(doc, other, lo, hi);
    }
}

fn set_one_range(doc: &mut Doc, motor: crate::face::Motor, min: f32, max: f32) {
    let d = &mut doc.design;
    let rest_at = match motor.unit() {
        Unit::Percent => Some(d.rest_on_axis(motor)),
        Unit::Degrees => None,
    };
    let l = &mut d.motors[motor.index()];
    l.min = min;
    l.max = max;
    if let Some(at) = rest_at {
        l.rest = (at - min) / (max - min) * 100.0;
    }
}

/// A motor's range; a percent motor's rest (in percent) follows from where
/// its point is drawn.
/// A viseme's own shape (mouth motors, within ±100), or the default again.
pub(super) fn set_viseme(
    doc: &mut Doc,
    viseme: char,
    offsets: &[(crate::face::Motor, f32)],
) -> Result<(), String> {
    use crate::face::Motor as M;
    for (m, v) in offsets {
        if !matches!(m, M::Mb | M::Mrh | M::Mrv | M::Mlh | M::Mlv) {
            return Err(format!("{m} is not a mouth motor (Mb, Mrh, Mrv, Mlh, Mlv)"));
        }
        if !v.is_finite() || v.abs() > 100.0 {
            return Err(format!("the offset of {m} must be within ±100, not {v}"));
        }
    }
    if offsets.is_empty() {
        doc.design.visemes.remove(&viseme);
    } else {
        doc.design.visemes.insert(viseme, last_of_each(offsets));
    }
    Ok(())
}

/// The mean of a polygon's vertices: what it scales and turns about.
pub fn middle(vs: &[Vec2]) -> Vec2 {
    vs.iter().copied().sum::<Vec2>() / vs.len().max(1) as f32
}

/// Offsets in motor order, a motor given twice counting the last time
/// (the sort is stable).
fn last_of_each(offsets: &[(crate::face::Motor, f32)]) -> Vec<(crate::face::Motor, f32)> {
    let mut list: Vec<_> = offsets.iter().rev().copied().collect();
    list.sort_by_key(|(m, _)| m.index());
    list.dedup_by_key(|(m, _)| *m);
    list
}

/// An action unit's own offsets, or the scheme's again.
pub(super) fn set_unit(
    doc: &mut Doc,
    unit: u8,
    offsets: &[(crate::face::Motor, f32)],
) -> Result<(), String> {
    let d = &mut doc.design;
    for (m, v) in offsets {
        d.own_motor(*m)?;
        if !v.is_finite() || v.abs() > 360.0 {
            return Err(format!("the offset of {m} must be within ±360, not {v}"));
        }
    }
    let scheme = crate::face::facs::Facs::scheme_for(d.parts);
    if offsets.is_empty() {
        match scheme.units.get(&unit) {
            Some(u) => d.facs.units.insert(unit, u.clone()),
            None => d.facs.units.remove(&unit),
        };
        return Ok(());
    }
    let list = last_of_each(offsets);
    let name = scheme
        .units
        .get(&unit)
        .map_or_else(|| format!("action unit {unit}"), |u| u.name.clone());
    d.facs.units.insert(
        unit,
        crate::face::facs::ActionUnit {
            number: unit,
            name,
            offsets: list,
        },
    );
    Ok(())
}
