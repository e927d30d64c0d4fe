//! Which polygon an action means: a [`Target`], found by name or by kind
//! and index, and the outlines and colour it has.

use glam::Vec2;

use super::doc::Doc;
use crate::face::{Color, PupilShape};

/// Which state of a point-attached polygon an edit is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    Min,
    Max,
    Both,
}

/// A polygon of the design.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    Face,
    Hole(usize),
    Pupil(usize),
    Free(usize),
    Point(usize, State),
    Feature(usize),
}

impl Target {
    /// How actions refer to this polygon by kind and index, as [`find`]
    /// reads it (`hole:0`, `pupil:right`, `point:0@max`).
    pub fn reference(self) -> String {
        match self {
            Target::Face => "face".into(),
            Target::Hole(i) => format!("hole:{i}"),
            Target::Pupil(0) => "pupil:right".into(),
            Target::Pupil(_) => "pupil:left".into(),
            Target::Free(i) => format!("free:{i}"),
            Target::Point(i, State::Max) => format!("point:{i}@max"),
            Target::Point(i, _) => format!("point:{i}@min"),
            Target::Feature(i) => format!("feature:{i}"),
        }
    }

    /// The reference for the whole polygon: both states of a
    /// point-attached one.
    pub fn polygon_reference(self) -> String {
        match self {
            Target::Point(i, _) => format!("point:{i}"),
            other => other.reference(),
        }
    }
}

/// A polygon name the document does not use yet: `base`, `base 2`, ...
pub fn fresh_name(doc: &Doc, base: &str) -> String {
    let taken = |n: &str| find(doc, n).is_ok();
    if !taken(base) {
        return base.to_string();
    }
    (2..)
        .map(|k| format!("{base} {k}"))
        .find(|n| !taken(n))
        .unwrap_or_default()
}

/// A name with right and left (as words) swapped (`lash right` →
/// `lash left`); None when it names no side.
pub fn other_side_name(name: &str) -> Option<String> {
    let swap = |w: &str| match w {
        "right" => Some("left"),
        "left" => Some("right"),
        "Right" => Some("Left"),
        "Left" => Some("Right"),
        _ => None,
    };
    let words: Vec<&str> = name.split(' ').collect();
    words.iter().any(|w| swap(w).is_some()).then(|| {
        words
            .iter()
            .map(|w| swap(w).unwrap_or(w))
            .collect::<Vec<_>>()
            .join(" ")
    })
}

/// The name of a polygon's mirror image: [`other_side_name`], else
/// `NAME mirrored`; a name the document does not use yet.
pub fn mirrored_name(doc: &Doc, name: &str) -> String {
    fresh_name(
        doc,
        &other_side_name(name).unwrap_or_else(|| format!("{name} mirrored")),
    )
}

/// Every polygon in drawing order, with what a list shows for it (kind,
/// then name).
pub fn drawing_order(doc: &Doc) -> Vec<(Target, String)> {
    let d = &doc.design;
    let row = |t: Target| {
        let name = name_of(doc, t);
        let name = if name.is_empty() { "(unnamed)" } else { name };
        (t, format!("{}: {name}", kind_of(doc, t)))
    };
    let mut rows: Vec<(Target, String)> = Vec::new();
    rows.extend((0..d.behind.min(d.free.len())).map(|i| row(Target::Free(i))));
    rows.extend((0..d.holes.len()).map(|i| row(Target::Hole(i))));
    rows.extend((0..d.pupils.len()).map(|i| row(Target::Pupil(i))));
    rows.push(row(Target::Face));
    rows.extend((d.behind.min(d.free.len())..d.free.len()).map(|i| row(Target::Free(i))));
    rows.extend((0..d.point_attached.len()).map(|i| row(Target::Point(i, State::Min))));
    rows.extend((0..d.feature_attached.len()).map(|i| row(Target::Feature(i))));
    rows
}

/// Finds a polygon: by name (`ear`, or `tongue@min` for one state of a
/// point-attached polygon), or by kind and index as `pose` numbers them
/// (`face`, `hole:0`, `pupil:right`, `free:2`, `point:0@max`, `feature:1`).
pub fn find(doc: &Doc, reference: &str) -> Result<Target, String> {
    let (base, state) = match reference.rsplit_once('@') {
        Some((b, "min")) => (b, State::Min),
        Some((b, "max")) => (b, State::Max),
        Some((_, other)) => {
            return Err(format!(
                "{reference:?}: expected @min or @max, not @{other}"
            ));
        }
        None => (reference, State::Both),
    };
    let d = &doc.design;
    let by_kind = base.split_once(':').and_then(|(kind, i)| {
        let side = match i {
            "right" => Some(0),
            "left" => Some(1),
            _ => None,
        };
        let i = i.parse::<usize>().ok().or(side)?;
        let (n, t) = match kind {
            "hole" => (d.holes.len(), Target::Hole(i)),
            "pupil" => (2, Target::Pupil(i)),
            "free" => (d.free.len(), Target::Free(i)),
            "point" => (d.point_attached.len(), Target::Point(i, state)),
            "feature" => (d.feature_attached.len(), Target::Feature(i)),
            _ => return None,
        };
        (i < n).then_some(t)
    });
    let by_name = || {
        let named = |n: &str| !n.is_empty() && n == base;
        if base == "face" || named(&d.face.name) {
            return Some(Target::Face);
        }
        let pos = |names: Vec<&str>| names.into_iter().position(&named);
        let holes = d.holes.iter().map(|h| h.polygon.name.as_str());
        let pupils = d.pupils.iter().map(|p| p.name.as_str());
        let free = d.free.iter().map(|p| p.name.as_str());
        let point = d.point_attached.iter().map(|p| p.name.as_str());
        let feature = d.feature_attached.iter().map(|p| p.polygon.name.as_str());
        None.or_else(|| pos(holes.collect()).map(Target::Hole))
            .or_else(|| pos(pupils.collect()).map(Target::Pupil))
            .or_else(|| pos(free.collect()).map(Target::Free))
            .or_else(|| pos(point.collect()).map(|i| Target::Point(i, state)))
            .or_else(|| pos(feature.collect()).map(Target::Feature))
    };
    let target = by_kind
        .or_else(by_name)
        .ok_or_else(|| format!("no polygon is called {base:?}"))?;
    if state != State::Both && !matches!(target, Target::Point(..)) {
        return Err(format!(
            "{reference:?}: only point-attached polygons have @min and @max states"
        ));
    }
    Ok(target)
}

/// Whether `t` names a polygon of `doc` (its index is in range).
pub fn exists(doc: &Doc, t: Target) -> bool {
    let d = &doc.design;
    match t {
        Target::Face => true,
        Target::Hole(i) => i < d.holes.len(),
        Target::Pupil(i) => i < d.pupils.len(),
        Target::Free(i) => i < d.free.len(),
        Target::Point(i, _) => i < d.point_attached.len(),
        Target::Feature(i) => i < d.feature_attached.len(),
    }
}

/// The name of a polygon ("" for a target `doc` does not have).
pub fn name_of(doc: &Doc, t: Target) -> &str {
    let d = &doc.design;
    let name = match t {
        Target::Face => Some(&d.face.name),
        Target::Hole(i) => d.holes.get(i).map(|h| &h.polygon.name),
        Target::Pupil(i) => d.pupils.get(i).map(|p| &p.name),
        Target::Free(i) => d.free.get(i).map(|p| &p.name),
        Target::Point(i, _) => d.point_attached.get(i).map(|p| &p.name),
        Target::Feature(i) => d.feature_attached.get(i).map(|p| &p.polygon.name),
    };
    name.map_or("", |n| n.as_str())
}

/// What kind of polygon `t` is, as the list shows it.
pub fn kind_of(doc: &Doc, t: Target) -> &'static str {
    match t {
        Target::Face => "face",
        Target::Hole(_) => "hole",
        Target::Pupil(_) => "pupil",
        Target::Free(i) if i < doc.design.behind => "behind",
        Target::Free(_) => "free",
        Target::Point(..) => "point",
        Target::Feature(_) => "feature",
    }
}

/// The outline of `t` as drawn at rest (the min state of a point-attached
/// polygon unless `@max` is named); none for a circle pupil or a target
/// `doc` does not have.
pub fn outline(doc: &Doc, t: Target) -> Option<&[Vec2]> {
    let d = &doc.design;
    Some(match t {
        Target::Face => &d.face.vertices,
        Target::Hole(i) => &d.holes.get(i)?.polygon.vertices,
        Target::Pupil(i) => match &d.pupils.get(i)?.shape {
            PupilShape::Polygon(vs) => vs,
            PupilShape::Circle { .. } => return None,
        },
        Target::Free(i) => &d.free.get(i)?.vertices,
        Target::Point(i, State::Max) => &d.point_attached.get(i)?.max,
        Target::Point(i, _) => &d.point_attached.get(i)?.min,
        Target::Feature(i) => &d.feature_attached.get(i)?.polygon.vertices,
    })
}

/// The outlines an edit of `t` changes (both states of a point-attached
/// polygon unless one is named); none for a circle pupil.
pub(super) fn outlines_mut(doc: &mut Doc, t: Target) -> Vec<&mut Vec<Vec2>> {
    let d = &mut doc.design;
    match t {
        Target::Face => vec![&mut d.face.vertices],
        Target::Hole(i) => vec![&mut d.holes[i].polygon.vertices],
        Target::Pupil(i) => match &mut d.pupils[i].shape {
            PupilShape::Polygon(vs) => vec![vs],
            PupilShape::Circle { .. } => vec![],
        },
        Target::Free(i) => vec![&mut d.free[i].vertices],
        Target::Point(i, State::Min) => vec![&mut d.point_attached[i].min],
        Target::Point(i, State::Max) => vec![&mut d.point_attached[i].max],
        Target::Point(i, State::Both) => {
            let p = &mut d.point_attached[i];
            vec![&mut p.min, &mut p.max]
        }
        Target::Feature(i) => vec![&mut d.feature_attached[i].polygon.vertices],
    }
}

/// The colour of `t` (a target `find` gave).
pub fn color_of(doc: &Doc, t: Target) -> &Color {
    let d = &doc.design;
    match t {
        Target::Face => &d.face.color,
        Target::Hole(i) => &d.holes[i].polygon.color,
        Target::Pupil(i) => &d.pupils[i].color,
        Target::Free(i) => &d.free[i].color,
        Target::Point(i, _) => &d.point_attached[i].color,
        Target::Feature(i) => &d.feature_attached[i].polygon.color,
    }
}

pub(super) fn color_mut(doc: &mut Doc, t: Target) -> &mut Color {
    let d = &mut doc.design;
    match t {
        Target::Face => &mut d.face.color,
        Target::Hole(i) => &mut d.holes[i].polygon.color,
        Target::Pupil(i) => &mut d.pupils[i].color,
        Target::Free(i) => &mut d.free[i].color,
        Target::Point(i, _) => &mut d.point_attached[i].color,
        Target::Feature(i) => &mut d.feature_attached[i].polygon.color,
    }
}

/// The name of `t`, to change (a target `find` gave).
pub(super) fn name_mut(doc: &mut Doc, t: Target) -> &mut String {
    let d = &mut doc.design;
    match t {
        Target::Face => &mut d.face.name,
        Target::Hole(i) => &mut d.holes[i].polygon.name,
        Target::Pupil(i) => &mut d.pupils[i].name,
        Target::Free(i) => &mut d.free[i].name,
        Target::Point(i, _) => &mut d.point_attached[i].name,
        Target::Feature(i) => &mut d.feature_attached[i].polygon.name,
    }
}

/// The polygon of `t` when it is one that may be curved (not a pupil, not
/// point-attached).
pub(crate) fn polygon_mut(doc: &mut Doc, t: Target) -> Option<&mut crate::face::Polygon> {
    let d = &mut doc.design;
    match t {
        Target::Face => Some(&mut d.face),
        Target::Hole(i) => d.holes.get_mut(i).map(|h| &mut h.polygon),
        Target::Free(i) => d.free.get_mut(i),
        Target::Feature(i) => d.feature_attached.get_mut(i).map(|p| &mut p.polygon),
        Target::Pupil(_) | Target::Point(..) => None,
    }
}
