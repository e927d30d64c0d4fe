//! Polygon actions: new, duplicate, delete, rename, reorder, layer, mirror
//! links and outline edits.

use glam::Vec2;

use super::{Color, Doc, Polygon, Target, find, mirrored, name_mut, name_of, outlines_mut};
pub(super) use crate::editor::target::polygon_mut;

/// A copy of a polygon, drawn just over it, in its kind (and layer).
pub(super) fn duplicate(doc: &mut Doc, polygon: &str, name: &str) -> Result<(), String> {
    let t = find(doc, polygon)?;
    unique_name(doc, name)?;
    let d = &mut doc.design;
    match t {
        Target::Free(i) => {
            let mut copy = d.free[i].clone();
            copy.name = name.to_string();
            d.free.insert(i + 1, copy);
            // The copy is in its original's layer.
            if i < d.behind {
                d.behind += 1;
            }
        }
        Target::Hole(i) => {
            let mut copy = d.holes[i].clone();
            copy.polygon.name = name.to_string();
            d.holes.insert(i + 1, copy);
        }
        Target::Feature(i) => {
            let mut copy = d.feature_attached[i].clone();
            copy.polygon.name = name.to_string();
            d.feature_attached.insert(i + 1, copy);
        }
        Target::Point(i, _) => {
            let mut copy = d.point_attached[i].clone();
            copy.name = name.to_string();
            d.point_attached.insert(i + 1, copy);
        }
        Target::Face | Target::Pupil(_) => {
            return Err(format!(
                "{polygon:?} is the face's own ({}); it cannot be copied",
                if t == Target::Face {
                    "its outline"
                } else {
                    "a pupil"
                }
            ));
        }
    }
    Ok(())
}

/// Swaps two free polygons of one layer in the drawing order.
pub(super) fn swap_order(doc: &mut Doc, a: &str, b: &str) -> Result<(), String> {
    let (i, j) = match (find(doc, a)?, find(doc, b)?) {
        (Target::Free(i), Target::Free(j)) => (i, j),
        (Target::Hole(i), Target::Hole(j)) => {
            doc.design.holes.swap(i, j);
            return Ok(());
        }
        (Target::Feature(i), Target::Feature(j)) => {
            doc.design.feature_attached.swap(i, j);
            return Ok(());
        }
        _ => {
            return Err(
                "swap-order swaps two free polygons, two holes or two feature-attached polygons"
                    .into(),
            );
        }
    };
    let behind = doc.design.behind;
    if (i < behind) != (j < behind) {
        return Err(format!(
            "{a:?} and {b:?} are in different layers (behind the face and over it); \
             set-layer moves a polygon between them"
        ));
    }
    doc.design.free.swap(i, j);
    Ok(())
}

pub(super) fn new_polygon(
    doc: &mut Doc,
    name: &str,
    color: Color,
    vertices: &[Vec2],
) -> Result<Polygon, String> {
    unique_name(doc, name)?;
    doc.last_color = Some(color);
    Ok(Polygon {
        name: name.to_string(),
        color,
        vertices: vertices.to_vec(),
        sway: None,
        curve: None,
    })
}

pub(super) fn delete(doc: &mut Doc, polygon: &str) -> Result<(), String> {
    let target = find(doc, polygon)?;
    let name = name_of(doc, target).to_string();
    let d = &mut doc.design;
    match target {
        Target::Face => return Err("the face polygon cannot be deleted".into()),
        Target::Pupil(_) => return Err("the pupils cannot be deleted (make them smaller)".into()),
        Target::Hole(i) => drop(d.holes.remove(i)),
        Target::Free(i) => {
            d.free.remove(i);
            if i < d.behind {
                d.behind -= 1;
            }
        }
        Target::Point(i, _) => drop(d.point_attached.remove(i)),
        Target::Feature(i) => drop(d.feature_attached.remove(i)),
    }
    doc.mirrors.retain(|(a, b)| *a != name && *b != name);
    Ok(())
}

/// The polygons linked to `t`: its mirror partner, or the other pupil.
pub(super) fn partners(doc: &Doc, t: Target) -> Vec<Target> {
    if let Target::Pupil(i) = t {
        return if doc.mirror_pupils {
            vec![Target::Pupil(1 - i)]
        } else {
            vec![]
        };
    }
    let name = name_of(doc, t);
    // In symmetric editing a shape named for its side has the one named for
    // the other side as its partner (of its kind), linked or not.
    let by_name = || {
        let other = crate::editor::target::other_side_name(name)?;
        let b = find(doc, &other).ok()?;
        let kind = |t: Target| std::mem::discriminant(&t);
        (doc.symmetric && kind(b) == kind(t) && b != t).then_some(b)
    };
    doc.mirror_of(name)
        .and_then(|b| find(doc, b).ok())
        .or_else(by_name)
        .map(|b| match (t, b) {
            (Target::Point(_, s), Target::Point(j, _)) => Target::Point(j, s),
            _ => b,
        })
        .into_iter()
        .collect()
}

/// Edits the outline(s) of `polygon` with `f`, then makes its partners
/// their mirror images. A curved polygon's points are its knots: `f` edits
/// them, their handles go with them (through `handles` as well, for a scale
/// or a turn), and the outline is flattened again.
pub(super) fn edit_outline(
    doc: &mut Doc,
    polygon: &str,
    f: impl Fn(&mut Vec<Vec2>) -> Result<(), String>,
) -> Result<(), String> {
    edit_outline_with(doc, polygon, f, |v| v)
}

/// [`edit_outline`], with what the edit does to a direction (a curve's
/// handles).
pub(super) fn edit_outline_with(
    doc: &mut Doc,
    polygon: &str,
    f: impl Fn(&mut Vec<Vec2>) -> Result<(), String>,
    handles: impl Fn(Vec2) -> Vec2,
) -> Result<(), String> {
    let t = find(doc, polygon)?;
    let tol = crate::face::curve::tolerance(doc.design.canvas);
    if let Some(p) = polygon_mut(doc, t)
        && let Some(curve) = &mut p.curve
    {
        super::curves::edit_knots(curve, &f, &handles)?;
        p.vertices = curve.flatten(tol);
    } else {
        let outlines = outlines_mut(doc, t);
        if outlines.is_empty() {
            return Err(format!(
                "{polygon:?} is a circle: it has no points (make the pupils polygons first)"
            ));
        }
        for vs in outlines {
            f(vs)?;
        }
    }
    for other in partners(doc, t) {
        copy_mirrored(doc, t, other);
    }
    Ok(())
}

/// Makes `to`'s outlines (and curve) the mirror images of `from`'s.
pub(super) fn copy_mirrored(doc: &mut Doc, from: Target, to: Target) {
    let source: Vec<Vec<Vec2>> = outlines_mut(doc, from)
        .into_iter()
        .map(|v| v.clone())
        .collect();
    for (dst, src) in outlines_mut(doc, to).into_iter().zip(source) {
        *dst = mirrored(&src);
    }
    let curve = polygon_mut(doc, from).and_then(|p| p.curve.clone());
    if let Some(p) = polygon_mut(doc, to) {
        p.curve = curve.map(|mut c| {
            let flip = |v: Vec2| Vec2::new(-v.x, v.y);
            c.map(flip, flip);
            c
        });
    }
}

pub(super) fn mirror(doc: &mut Doc, a: &str, b: &str) -> Result<(), String> {
    let (ta, tb) = (find(doc, a)?, find(doc, b)?);
    if ta == tb {
        return Err("a polygon cannot mirror itself".into());
    }
    if matches!(ta, Target::Pupil(_)) || matches!(tb, Target::Pupil(_)) {
        return Err("the pupils are mirrored with mirror-pupils".into());
    }
    if matches!(ta, Target::Face) || matches!(tb, Target::Face) {
        return Err("the face polygon cannot be mirrored with another".into());
    }
    if matches!(ta, Target::Point(..)) != matches!(tb, Target::Point(..)) {
        return Err("a point-attached polygon mirrors only another point-attached one".into());
    }
    for t in [ta, tb] {
        let name = name_of(doc, t);
        if count_named(doc, name) != 1 {
            return Err(format!(
                "{name:?} names {} polygons; mirror links need unique names",
                count_named(doc, name)
            ));
        }
        if doc.mirror_of(name).is_some() {
            return Err(format!("{name:?} is already mirrored; unmirror it first"));
        }
    }
    let (na, nb) = (name_of(doc, ta).to_string(), name_of(doc, tb).to_string());
    doc.mirrors.push((na, nb));
    copy_mirrored(doc, ta, tb);
    Ok(())
}

/// How many polygons are called `name`.
pub(super) fn count_named(doc: &Doc, name: &str) -> usize {
    let d = &doc.design;
    let names = std::iter::once(d.face.name.as_str())
        .chain(d.holes.iter().map(|h| h.polygon.name.as_str()))
        .chain(d.pupils.iter().map(|p| p.name.as_str()))
        .chain(d.free.iter().map(|p| p.name.as_str()))
        .chain(d.point_attached.iter().map(|p| p.name.as_str()))
        .chain(d.feature_attached.iter().map(|p| p.polygon.name.as_str()));
    names.filter(|n| *n == name).count()
}

/// Renames a polygon; its mirror link follows the new name.
pub(super) fn rename_polygon(doc: &mut Doc, polygon: &str, name: &str) -> Result<(), String> {
    let t = find(doc, polygon)?;
    let name = name.trim();
    let old = name_of(doc, t).to_string();
    if name == old {
        return Ok(());
    }
    if name.is_empty() {
        return Err("a polygon needs a name".into());
    }
    if name == "face" || name.contains(':') || name.contains('@') {
        return Err(format!(
            "{name:?} would read as a reference (face, kind:index, @min): choose another name"
        ));
    }
    if find(doc, name).is_ok() {
        return Err(format!("a polygon is already called {name:?}"));
    }
    let slot = name_mut(doc, t);
    *slot = name.to_string();
    for (a, b) in &mut doc.mirrors {
        for n in [a, b] {
            if *n == old {
                *n = name.to_string();
            }
        }
    }
    Ok(())
}

/// Moves a free polygon to the top of the layer behind the face, or to the
/// bottom of the layer over it: next to where it was in the drawing order.
pub(super) fn set_layer(doc: &mut Doc, polygon: &str, behind: bool) -> Result<(), String> {
    let i = match find(doc, polygon)? {
        Target::Free(i) => i,
        Target::Feature(i) => {
            doc.design.feature_attached[i].behind = behind;
            return Ok(());
        }
        _ => {
            return Err(format!(
                "only free and feature-attached polygons have a layer; {polygon:?} is drawn where its kind is"
            ));
        }
    };
    let d = &mut doc.design;
    if (i < d.behind) == behind {
        return Ok(());
    }
    let p = d.free.remove(i);
    if behind {
        d.free.insert(d.behind, p);
        d.behind += 1;
    } else {
        d.behind -= 1;
        d.free.insert(d.behind, p);
    }
    Ok(())
}

pub(super) fn unique_name(doc: &Doc, name: &str) -> Result<(), String> {
    if name.trim().is_empty() {
        return Err("a new polygon needs a name".into());
    }
    if find(doc, name).is_ok() {
        return Err(format!("a polygon is already called {name:?}"));
    }
    Ok(())
}

pub(super) fn no_vertex(index: usize, len: usize) -> String {
    format!(
        "there is no vertex {index}; the polygon has {len} (0 to {})",
        len.saturating_sub(1)
    )
}
