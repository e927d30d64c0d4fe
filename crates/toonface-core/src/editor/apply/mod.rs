//! What each action does to a document. [`apply`] changes the document
//! or refuses with a reason and leaves it as it was: every result is
//! checked by [`Doc::validate`], so the Editor never makes a face the
//! Animator would reject. Mirror links are kept here.

mod curves;
mod parts;
mod polygons;
mod rig;
mod roles;

use glam::Vec2;

// The actions' helpers, by what they change.
use polygons::{
    delete, duplicate, edit_outline, edit_outline_with, mirror, new_polygon, no_vertex, partners,
    rename_polygon, set_layer, swap_order,
};
use rig::{move_control_point, pupils, set_range, set_unit, set_viseme};

pub use curves::knots;
pub use rig::middle;

use super::action::{Action, PupilKind, Side};
use super::doc::{Doc, Sketch, mirrored};
pub use super::target::{State, Target, find, name_of};
use super::target::{color_mut, name_mut, outlines_mut};
use crate::face::{
    Color, ControlPoint, Direction, FeaturePolygon, Follow, Hole, PointPolygon, Polygon,
    PupilShape, Unit,
};

/// Applies `action`; on failure the document is unchanged.
pub fn apply(doc: &mut Doc, action: &Action) -> Result<(), String> {
    let before = doc.clone();
    let result = change(doc, action).and_then(|()| doc.validate());
    if result.is_err() {
        *doc = before;
    }
    result
}

fn change(doc: &mut Doc, action: &Action) -> Result<(), String> {
    match action {
        Action::NewFreePolygon { .. }
        | Action::NewHole { .. }
        | Action::NewFeaturePolygon { .. }
        | Action::NewPointPolygon { .. } => new_item(doc, action)?,
        Action::DeletePolygon { polygon } => delete(doc, polygon)?,
        Action::DuplicatePolygon { polygon, name } => duplicate(doc, polygon, name)?,
        Action::MovePoint { .. }
        | Action::InsertPoint { .. }
        | Action::DeletePoint { .. }
        | Action::DeletePoints { .. }
        | Action::MovePoints { .. }
        | Action::ScalePolygon { .. }
        | Action::RotatePolygon { .. }
        | Action::MovePolygon { .. } => points(doc, action)?,
        Action::SetColor { polygon, color } => {
            let t = find(doc, polygon)?;
            *color_mut(doc, t) = *color;
            for other in partners(doc, t) {
                *color_mut(doc, other) = *color;
            }
            doc.last_color = Some(*color);
        }
        Action::SwapOrder { a, b } => swap_order(doc, a, b)?,
        Action::MoveControlPoint {
            point,
            by,
            rig_only,
        } => {
            if !doc.design.has_point(*point) {
                return Err(format!(
                    "{point} is a point of the {}, which the face does not have; part {} on adds it",
                    point.part().name(),
                    point.part().name()
                ));
            }
            move_control_point(doc, *point, *by, *rig_only)
        }
        Action::RenamePolygon { polygon, name } => rename_polygon(doc, polygon, name)?,
        Action::SetLayer { polygon, behind } => set_layer(doc, polygon, *behind)?,
        Action::SetRole { polygon, role } => roles::set_role(doc, polygon, *role)?,
        Action::SetKnot {
            polygon,
            index,
            smooth,
        } => curves::edit_curve(doc, polygon, curves::Edit::Knot(*index, *smooth))?,
        Action::SetHandle {
            polygon,
            index,
            after,
            to,
        } => curves::edit_curve(doc, polygon, curves::Edit::Handle(*index, *after, *to))?,
        Action::Bend {
            polygon,
            edge,
            through,
        } => curves::edit_curve(doc, polygon, curves::Edit::Bend(*edge, *through))?,
        Action::SetLines { feature, lines } => {
            if matches!(
                feature,
                crate::face::Feature::PupilRight | crate::face::Feature::PupilLeft
            ) {
                return Err(format!(
                    "a pupil has one point and no lines; set-lines takes a brow, an eye or the mouth, not {feature}"
                ));
            }
            doc.design.styles[feature.index()].lines = *lines;
        }
        Action::SetRange { motor, min, max } => {
            doc.design.own_motor(*motor)?;
            set_range(doc, *motor, *min, *max)
        }
        Action::SetPart { part, on } => parts::set_part(doc, *part, *on)?,
        Action::SetSway { polygon, sway } => parts::set_sway(doc, polygon, *sway)?,
        Action::SetViseme { viseme, offsets } => set_viseme(doc, *viseme, offsets)?,
        Action::SetUnit { unit, offsets } => set_unit(doc, *unit, offsets)?,
        Action::Pupils(..) | Action::PupilSize(..) => pupils(doc, action)?,
        Action::MirrorPupils(on) => doc.mirror_pupils = *on,
        Action::Symmetric(on) => doc.symmetric = *on,
        Action::Mirror { a, b } => mirror(doc, a, b)?,
        Action::Unmirror { polygon } => {
            let before = doc.mirrors.len();
            doc.mirrors.retain(|(a, b)| a != polygon && b != polygon);
            if doc.mirrors.len() == before {
                return Err(format!("{polygon:?} is not mirrored"));
            }
        }
        Action::Sketch { .. }
        | Action::SketchUnder(_)
        | Action::MoveSketch { .. }
        | Action::ScaleSketch { .. }
        | Action::SketchOpacity { .. }
        | Action::RemoveSketch => sketch_action(doc, action)?,
        Action::Rename { name } => {
            if name.trim().is_empty() {
                return Err("the face needs a name".into());
            }
            doc.design.name = name.trim().to_string();
        }
        Action::ImportSvg { path, rigging } => import_svg(doc, path, *rigging)?,
        Action::Undo | Action::Redo => {
            return Err("undo and redo are the history's, not a change".into());
        }
    }
    Ok(())
}

/// Replaces the design with the drawing at `path` (read from the current
/// directory when relative). The sketch stays; mirror links go with the
/// polygons they named.
fn import_svg(doc: &mut Doc, path: &str, rigging: crate::import::Rigging) -> Result<(), String> {
    let data = std::fs::read(path).map_err(|e| format!("{path}: {e}"))?;
    let name = std::path::Path::new(path)
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .filter(|s| !s.trim().is_empty())
        .unwrap_or_else(|| "Imported".into());
    let imported = crate::import::svg(&data, &name, rigging).map_err(|e| format!("{path}: {e}"))?;
    doc.design = imported.design;
    doc.mirrors.clear();
    doc.import = Some(super::doc::Imported {
        path: path.to_string(),
        report: imported.report,
    });
    Ok(())
}

/// The actions on a polygon's points.
fn points(doc: &mut Doc, action: &Action) -> Result<(), String> {
    match action {
        Action::MovePoint { polygon, index, to } => edit_outline(doc, polygon, |vs| {
            let len = vs.len();
            let v = vs.get_mut(*index).ok_or_else(|| no_vertex(*index, len))?;
            *v = *to;
            Ok(())
        })?,
        Action::InsertPoint { polygon, index, at } => edit_outline(doc, polygon, |vs| {
            if *index > vs.len() {
                return Err(no_vertex(*index, vs.len()));
            }
            vs.insert(*index, *at);
            Ok(())
        })?,
        Action::DeletePoint { polygon, index } => edit_outline(doc, polygon, |vs| {
            if *index >= vs.len() {
                return Err(no_vertex(*index, vs.len()));
            }
            if vs.len() <= 3 {
                return Err("a polygon keeps at least 3 points".into());
            }
            vs.remove(*index);
            Ok(())
        })?,
        Action::DeletePoints { polygon, indices } => edit_outline(doc, polygon, |vs| {
            let len = vs.len();
            if let Some(i) = indices.iter().find(|i| **i >= len) {
                return Err(no_vertex(*i, len));
            }
            let mut gone = vec![false; len];
            indices.iter().for_each(|i| gone[*i] = true);
            let left = gone.iter().filter(|g| !**g).count();
            if left < 3 {
                return Err(format!(
                    "a polygon keeps at least 3 points; this would leave {left}"
                ));
            }
            let mut k = 0;
            vs.retain(|_| {
                k += 1;
                !gone[k - 1]
            });
            Ok(())
        })?,
        Action::MovePolygon { polygon, by } => edit_outline(doc, polygon, |vs| {
            vs.iter_mut().for_each(|v| *v += *by);
            Ok(())
        })?,
        other => transform(doc, other)?,
    }
    Ok(())
}

/// The actions that move several points, scale or turn a polygon.
fn transform(doc: &mut Doc, action: &Action) -> Result<(), String> {
    match action {
        Action::MovePoints {
            polygon,
            by,
            indices,
        } => edit_outline(doc, polygon, |vs| {
            let len = vs.len();
            if let Some(i) = indices.iter().find(|i| **i >= len) {
                return Err(no_vertex(*i, len));
            }
            let mut done = vec![false; len];
            for &i in indices {
                // A vertex named twice moves once.
                if !std::mem::replace(&mut done[i], true) {
                    vs[i] += *by;
                }
            }
            Ok(())
        })?,
        Action::ScalePolygon { polygon, factor } => edit_outline_with(
            doc,
            polygon,
            |vs| {
                let c = middle(vs);
                vs.iter_mut().for_each(|v| *v = c + (*v - c) * *factor);
                Ok(())
            },
            |h| h * *factor,
        )?,
        Action::RotatePolygon { polygon, degrees } => {
            let turn = Vec2::from_angle(degrees.to_radians());
            edit_outline_with(
                doc,
                polygon,
                |vs| {
                    let c = middle(vs);
                    vs.iter_mut().for_each(|v| *v = c + turn.rotate(*v - c));
                    Ok(())
                },
                |h| turn.rotate(h),
            )?
        }
        other => return Err(format!("{} does not edit points", other.name())),
    }
    Ok(())
}

/// The new-polygon actions.
fn new_item(doc: &mut Doc, action: &Action) -> Result<(), String> {
    match action {
        Action::NewFreePolygon {
            name,
            color,
            vertices,
        } => {
            let polygon = new_polygon(doc, name, *color, vertices)?;
            doc.design.free.push(polygon);
        }
        Action::NewHole {
            name,
            feature,
            color,
            vertices,
        } => {
            let polygon = new_polygon(doc, name, *color, vertices)?;
            let hole = Hole {
                polygon,
                feature: *feature,
                follow: Follow::Opening,
            };
            doc.design.holes.push(hole);
        }
        Action::NewFeaturePolygon {
            name,
            feature,
            color,
            vertices,
        } => {
            let polygon = new_polygon(doc, name, *color, vertices)?;
            let p = FeaturePolygon {
                polygon,
                feature: *feature,
                follow: Follow::Lines,
                clip: None,
                behind: false,
            };
            doc.design.feature_attached.push(p);
        }
        Action::NewPointPolygon {
            name,
            motor,
            color,
            vertices,
        } => {
            let p = new_polygon(doc, name, *color, vertices)?;
            let p = PointPolygon {
                name: p.name,
                color: p.color,
                motor: *motor,
                min: p.vertices.clone(),
                max: p.vertices,
                sway: None,
                clip: None,
            };
            doc.design.point_attached.push(p);
        }
        other => return Err(format!("{} makes no new polygon", other.name())),
    }
    Ok(())
}

/// The actions on the sketch.
fn sketch_action(doc: &mut Doc, action: &Action) -> Result<(), String> {
    match action {
        Action::Sketch { path } => {
            doc.sketch = Some(Sketch {
                path: path.clone(),
                offset: Vec2::ZERO,
                scale: 1.0,
                opacity: 0.5,
                under: false,
            });
        }
        Action::SketchUnder(on) => sketch(doc)?.under = *on,
        Action::MoveSketch { by } => sketch(doc)?.offset += *by,
        Action::ScaleSketch { factor } => sketch(doc)?.scale *= factor,
        Action::SketchOpacity { opacity } => sketch(doc)?.opacity = *opacity,
        Action::RemoveSketch => {
            doc.sketch.take().ok_or("there is no sketch")?;
        }
        other => return Err(format!("{} is not a sketch action", other.name())),
    }
    Ok(())
}

fn sketch(doc: &mut Doc) -> Result<&mut Sketch, String> {
    doc.sketch
        .as_mut()
        .ok_or_else(|| "there is no sketch; add one with sketch FILE".to_string())
}
