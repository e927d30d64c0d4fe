//! Curves: a polygon's outline drawn with Bézier segments between knots.
//! The knots are the polygon's points while it is curved; every edit of
//! them flattens the outline again, and a curve left with no bend is the
//! plain polygon of its knots once more.

use glam::Vec2;

use super::polygons::{copy_mirrored, partners, polygon_mut};
use super::{Doc, Target, find};
use crate::face::curve::{Curve, Knot};

/// Runs `f` (an edit of a list of points) on the curve's knots: knots keep
/// their handles when moved (`handles` maps them for a scale or a turn); a
/// point added is a corner, a point removed takes its knot with it.
pub(super) fn edit_knots(
    curve: &mut Curve,
    f: &impl Fn(&mut Vec<Vec2>) -> Result<(), String>,
    handles: &impl Fn(Vec2) -> Vec2,
) -> Result<(), String> {
    let before: Vec<Vec2> = curve.knots.iter().map(|k| k.at).collect();
    let mut after = before.clone();
    f(&mut after)?;
    let old = std::mem::take(&mut curve.knots);
    if after.len() == before.len() {
        curve.knots = old
            .into_iter()
            .zip(&after)
            .map(|(k, at)| Knot {
                at: *at,
                before: handles(k.before),
                after: handles(k.after),
                smooth: k.smooth,
            })
            .collect();
    } else if after.len() > before.len() {
        // Points only go in: each one not matched in order is new.
        let mut old = old.into_iter().peekable();
        for at in after {
            match old.peek() {
                Some(k) if k.at == at => curve.knots.extend(old.next()),
                _ => curve.knots.push(Knot::corner(at)),
            }
        }
    } else {
        // Points only go out: each old knot still there, in order, stays.
        let mut left = after.into_iter().peekable();
        for k in old {
            if left.peek() == Some(&k.at) {
                left.next();
                curve.knots.push(k);
            }
        }
    }
    Ok(())
}

/// What a curve edit is.
pub(super) enum Edit {
    /// Knot INDEX (or all) smooth or a corner.
    Knot(Option<usize>, bool),
    /// One handle of a knot, relative to it.
    Handle(usize, bool, Vec2),
    /// A segment bent through a point.
    Bend(usize, Vec2),
}

/// Edits the curve of `polygon` (made from its points first if it has
/// none); its mirror partner follows.
pub(super) fn edit_curve(doc: &mut Doc, polygon: &str, edit: Edit) -> Result<(), String> {
    let t = find(doc, polygon)?;
    let tol = crate::face::curve::tolerance(doc.design.canvas);
    let Some(p) = polygon_mut(doc, t) else {
        return Err(format!(
            "{polygon:?} cannot be curved: pupils and point-attached polygons keep straight edges"
        ));
    };
    let mut curve = p
        .curve
        .clone()
        .unwrap_or_else(|| Curve::of_polygon(&p.vertices));
    let n = curve.knots.len();
    let check = |i: usize, what: &str| {
        if i < n {
            Ok(())
        } else {
            Err(format!(
                "there is no {what} {i}; the polygon has {n} (0 to {})",
                n.saturating_sub(1)
            ))
        }
    };
    match edit {
        Edit::Knot(None, smooth) => (0..n).for_each(|i| curve.set_smooth(i, smooth)),
        Edit::Knot(Some(i), smooth) => {
            check(i, "point")?;
            curve.set_smooth(i, smooth);
        }
        Edit::Handle(i, after, to) => {
            check(i, "point")?;
            if !to.is_finite() {
                return Err("a handle needs finite numbers".into());
            }
            curve.set_handle(i, after, to);
        }
        Edit::Bend(i, through) => {
            check(i, "edge")?;
            curve.bend(i, through);
        }
    }
    if curve.bends() {
        p.vertices = curve.flatten(tol);
        p.curve = Some(curve);
    } else {
        p.vertices = curve.knots.iter().map(|k| k.at).collect();
        p.curve = None;
    }
    for other in partners(doc, t) {
        copy_mirrored(doc, t, other);
    }
    Ok(())
}

/// The knots of `t`, when it is curved.
pub fn knots(doc: &Doc, t: Target) -> Option<&[Knot]> {
    let d = &doc.design;
    let p = match t {
        Target::Face => &d.face,
        Target::Hole(i) => &d.holes.get(i)?.polygon,
        Target::Free(i) => d.free.get(i)?,
        Target::Feature(i) => &d.feature_attached.get(i)?.polygon,
        Target::Pupil(_) | Target::Point(..) => return None,
    };
    p.curve.as_ref().map(|c| c.knots.as_slice())
}
