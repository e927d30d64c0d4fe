//! Automatic rigging: which of a drawing's shapes are the face, the eyes,
//! pupils, the mouth and brows, and where their control points and motor
//! ranges go. Everything not recognized stays a free polygon.
//!
//! All of it works in face units (origin at the canvas centre, y up). The
//! rules, each from what cartoon faces share:
//! - the face: the largest shape that encloses at least half the shapes
//!   drawn after it;
//! - eyes: a pair of similar shapes mirrored across the face's vertical
//!   axis above its middle (cheeks sit on it or below), not inside another
//!   shape (that would make them pupils), and not an elongated pair above
//!   another pair (brows);
//! - a pupil: the largest shape drawn after an eye and wholly inside it;
//!   other shapes drawn after it with their centre in it are the eye's
//!   details and close with it;
//! - the mouth: the first large shape on the axis below the eyes (a tongue
//!   drawn over a mouth is larger than the mouth's opening); shapes drawn
//!   after it with their centre in its bounds (teeth, tongue) move with it;
//! - brows: elongated shapes above each eye, the nearest one a side;
//! - the nose: a small, compact shape on the axis below the eyes with
//!   another (the mouth) below it; what is drawn on it goes with it;
//! - ears: a pair of similar shapes mirrored across the axis above the
//!   eyes, each sticking out of the face's outline (ears drawn as part of
//!   the head's outline are the face's and cannot move);
//! - a shape drawn before an eye or the mouth it overlaps (a cheek) is a
//!   hole under it, so the drawing's order holds and a blink shows it.

mod place;
mod reach;

use glam::Vec2;

// Placing is the second half of rigging: its helpers are used here.
use place::{
    invisible_pupil, name_by_role, place, place_brow, rig_brow, rig_ear, rig_eye, rig_mouth,
    rig_nose, settle_rests, subdivide,
};

use super::contours::inside;
use super::shapes::{Drawing, bounds};
use super::{Recognized, Role};
use crate::face::rig::vertical_span;
use crate::face::{
    Clip, Color, ControlPoint as P, Design, Face, Feature, FeaturePolygon, Follow, Hole, Lines,
    Motor, MotorLimits, Polygon, Pupil, PupilShape, Unit,
};

/// One piece in face units.
#[derive(Debug, Clone)]
struct Shape {
    name: String,
    color: Color,
    /// The SVG element's id ("" when it has none).
    id: String,
    outline: Vec<Vec2>,
    /// The outer ring alone (what "inside" means) and the holes' rings.
    outer: Vec<Vec2>,
    holes: Vec<Vec<Vec2>>,
    area: f32,
    min: Vec2,
    max: Vec2,
}

impl Shape {
    fn centre(&self) -> Vec2 {
        (self.min + self.max) * 0.5
    }
    fn size(&self) -> Vec2 {
        self.max - self.min
    }
    /// Long over short side of the shape's principal axes.
    fn elongation(&self) -> f32 {
        let n = self.outline.len() as f32;
        let mean = self.outline.iter().copied().sum::<Vec2>() / n;
        let (mut xx, mut yy, mut xy) = (0.0, 0.0, 0.0);
        for v in &self.outline {
            let d = *v - mean;
            xx += d.x * d.x;
            yy += d.y * d.y;
            xy += d.x * d.y;
        }
        let (t, det) = ((xx + yy) / n, (xx * yy - xy * xy) / (n * n));
        let disc = (t * t / 4.0 - det).max(0.0).sqrt();
        let (big, small) = (t / 2.0 + disc, (t / 2.0 - disc).max(1e-12));
        (big / small).sqrt()
    }
    fn encloses(&self, other: &Shape) -> bool {
        let eps = 1e-3 * self.size().max_element();
        other.min.cmpge(self.min - eps).all()
            && other.max.cmple(self.max + eps).all()
            && inside(&self.outer, other.centre())
    }
    /// Every vertex of `other` inside this shape (a hole must be).
    fn holds(&self, other: &Shape) -> bool {
        other.outline.iter().all(|v| inside(&self.outline, *v))
    }
    /// Whether `p` is within the outer ring (holes count as inside).
    fn covers(&self, p: Vec2) -> bool {
        inside(&self.outer, p)
    }
}

fn leftmost(vs: &[Vec2]) -> Vec2 {
    let pick = |a: Vec2, v: Vec2| if v.x < a.x { v } else { a };
    vs.iter().copied().reduce(pick).unwrap_or_default()
}

fn rightmost(vs: &[Vec2]) -> Vec2 {
    let pick = |a: Vec2, v: Vec2| if v.x > a.x { v } else { a };
    vs.iter().copied().reduce(pick).unwrap_or_default()
}

/// The shapes, numbered in drawing order, converted to face units.
fn shapes(drawing: &Drawing) -> Vec<Shape> {
    let half = drawing.size * 0.5;
    let to_face = |v: Vec2| Vec2::new(v.x - half.x, half.y - v.y);
    let mut taken = std::collections::HashSet::new();
    drawing
        .pieces
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let outline: Vec<Vec2> = p.outline.iter().map(|v| to_face(*v)).collect();
            let outer: Vec<Vec2> = p.outer.iter().map(|v| to_face(*v)).collect();
            let holes = p
                .holes
                .iter()
                .map(|h| h.iter().map(|v| to_face(*v)).collect())
                .collect();
            let (min, max) = bounds(&outline);
            let base = if p.id.is_empty() {
                format!("shape {}", i + 1)
            } else {
                p.id.clone()
            };
            let mut name = base.clone();
            let mut k = 2;
            while !taken.insert(name.clone()) {
                name = format!("{base} {k}");
                k += 1;
            }
            Shape {
                name,
                id: p.id.clone(),
                color: p.color,
                outline,
                outer,
                holes,
                area: p.area,
                min,
                max,
            }
        })
        .collect()
}

/// The default face fitted to a box (its face polygon's bounds onto
/// `min..max`): control points, motor ranges and pupils for whatever the
/// drawing does not show.
fn fitted_default(min: Vec2, max: Vec2) -> Design {
    let mut d = Face::default_face().design().clone();
    let (dmin, dmax) = bounds(&d.face.vertices);
    let s = (max - min).min_element() / (dmax - dmin).max_element();
    let offset = (min + max) * 0.5 - (dmin + dmax) * 0.5 * s;
    let map = |v: Vec2| v * s + offset;
    for p in d.points.iter_mut() {
        *p = map(*p);
    }
    for m in Motor::ALL {
        if m.unit() == Unit::Percent {
            let l = &mut d.motors[m.index()];
            let axis = match m.direction() {
                crate::face::Direction::Horizontal => offset.x,
                crate::face::Direction::Vertical => offset.y,
            };
            l.min = l.min * s + axis;
            l.max = l.max * s + axis;
        }
    }
    for p in d.pupils.iter_mut() {
        p.eyeball *= s;
        p.shape = match &p.shape {
            PupilShape::Circle { radius } => PupilShape::Circle { radius: radius * s },
            PupilShape::Polygon(vs) => PupilShape::Polygon(vs.iter().map(|v| map(*v)).collect()),
        };
    }
    d.holes.clear();
    d.free.clear();
    d.behind = 0;
    d.point_attached.clear();
    d.feature_attached.clear();
    d.visemes.clear();
    d
}

/// Shapes only: every shape a free polygon, on an invisible face covering
/// the canvas, with the default face's motors fitted to the canvas.
pub fn none(drawing: &Drawing, name: &str) -> (Design, Recognized) {
    let half = drawing.size * 0.5;
    let mut d = fitted_default(-half, half);
    d.name = name.into();
    d.canvas = drawing.size;
    d.camera = 3.0 * drawing.size.max_element();
    d.face = Polygon {
        name: "canvas".into(),
        color: Color {
            r: 0,
            g: 0,
            b: 0,
            a: 0,
        },
        vertices: vec![
            Vec2::new(-half.x, -half.y),
            Vec2::new(half.x, -half.y),
            Vec2::new(half.x, half.y),
            Vec2::new(-half.x, half.y),
        ],
        sway: None,
        curve: None,
    };
    for p in d.pupils.iter_mut() {
        p.color.a = 0;
    }
    let mut rec = Recognized::default();
    for s in shapes(drawing) {
        rec.roles.push((Role::Free, s.name.clone()));
        d.free.push(Polygon {
            name: s.name,
            color: s.color,
            vertices: s.outline,
            sway: None,
            curve: None,
        });
    }
    rec.missing
        .push("no rigging asked for (--rig none): every shape is a free polygon".into());
    settle_rests(&mut d);
    (d, rec)
}

/// Automatic rigging. `Err` when no shape encloses the others.
pub fn auto(drawing: &Drawing, name: &str) -> Result<(Design, Recognized), String> {
    let mut r = Rigger::new(drawing, name)?;
    let eyes = r.eyes();
    r.nose(eyes);
    r.mouth(eyes);
    r.brows(eyes);
    r.ears(eyes);
    r.under_features();
    name_by_role(&mut r.all, &r.role, &mut r.d);
    r.refine();
    Ok(r.finish())
}

/// The rigging under way: the shapes, what each has become so far, and the
/// design being filled in.
struct Rigger {
    all: Vec<Shape>,
    role: Vec<Option<Role>>,
    face_at: usize,
    face: Shape,
    /// The shapes drawn after the face and enclosed by it.
    inner: Vec<usize>,
    f: Axes,
    d: Design,
    rec: Recognized,
}

impl Rigger {
    /// Finds the face; what lies wholly under it never showed.
    fn new(drawing: &Drawing, name: &str) -> Result<Rigger, String> {
        let all = shapes(drawing);
        let face_at = find_face(&all).ok_or_else(|| {
            "no shape encloses the others, so there is no face shape to rig \
             (--rig none imports the shapes as free polygons)"
                .to_string()
        })?;
        let face = all[face_at].clone();
        let mut d = fitted_default(face.min, face.max);
        d.name = name.into();
        d.canvas = drawing.size;
        d.camera = 3.0 * drawing.size.max_element();
        d.face = Polygon {
            name: face.name.clone(),
            color: face.color,
            vertices: face.outline.clone(),
            sway: None,
            curve: None,
        };
        let mut role: Vec<Option<Role>> = vec![None; all.len()];
        role[face_at] = Some(Role::Face);
        for (i, s) in all.iter().enumerate().take(face_at) {
            if face.holds(s) {
                role[i] = Some(Role::Hidden);
            }
        }
        let inner = (face_at + 1..all.len())
            .filter(|&i| face.encloses(&all[i]))
            .collect();
        let f = Axes {
            axis: face.centre().x,
            centre: face.centre(),
            size: face.size(),
        };
        Ok(Rigger {
            all,
            role,
            face_at,
            face,
            inner,
            f,
            d,
            rec: Recognized::default(),
        })
    }

    /// The eyes and their pupils: the right eye (viewer's left), the left.
    fn eyes(&mut self) -> Option<[usize; 2]> {
        let Some([r, l]) = find_eyes(&self.all, &self.inner, &self.f, &self.face) else {
            for p in self.d.pupils.iter_mut() {
                p.color.a = 0;
            }
            self.rec.missing.push(
                "eyes: no pair of similar shapes mirrored across the face's axis in its upper half"
                    .into(),
            );
            return None;
        };
        let eyes = [(r, Feature::EyeRight), (l, Feature::EyeLeft)];
        for (eye, feature) in eyes {
            self.role[eye] = Some(Role::Eye(feature));
        }
        for (k, (eye, feature)) in eyes.into_iter().enumerate() {
            rig_eye(&mut self.d, &self.all[eye], feature);
            self.pupil(eye, k, feature);
        }
        if !self.role.iter().any(|r| matches!(r, Some(Role::Pupil(_)))) {
            self.rec
                .missing
                .push("pupils: the eyes have no smaller shapes inside; gaze moves nothing".into());
        }
        Some([r, l])
    }

    /// The largest shape drawn after the eye wholly inside it is its pupil
    /// (an eye's outline stroke, larger than it, is not); the other shapes
    /// within it are its details.
    fn pupil(&mut self, eye: usize, k: usize, feature: Feature) {
        let all = &self.all;
        let e = &all[eye];
        let within: Vec<usize> = (eye + 1..all.len())
            .filter(|&j| {
                let c = all[j].centre();
                self.role[j].is_none()
                    && self.inner.contains(&j)
                    && c.cmpge(e.min).all()
                    && c.cmple(e.max).all()
                    && e.covers(c)
            })
            .collect();
        let pupil = within
            .iter()
            .copied()
            .filter(|&j| all[j].area < 0.9 * e.area && e.encloses(&all[j]))
            .max_by(|a, b| all[*a].area.total_cmp(&all[*b].area));
        let point = [P::Pr, P::Pl][k];
        match pupil {
            Some(p) => {
                self.role[p] = Some(Role::Pupil([Feature::PupilRight, Feature::PupilLeft][k]));
                let s = &all[p];
                self.d.points[point.index()] = s.centre();
                self.d.pupils[k] = Pupil {
                    name: s.name.clone(),
                    color: s.color,
                    shape: PupilShape::Polygon(s.outline.clone()),
                    eyeball: e.size().x * 0.5,
                };
            }
            None => {
                self.d.points[point.index()] = e.centre();
                self.d.pupils[k] = invisible_pupil(
                    ["pupil right", "pupil left"][k],
                    e.color,
                    e.size().min_element() * 0.25,
                    e.size().x * 0.5,
                );
            }
        }
        for j in within.into_iter().filter(|j| Some(*j) != pupil) {
            self.role[j] = Some(Role::EyeDetail(feature));
        }
    }

    /// A small, compact shape on the face's axis below the eyes with
    /// another shape on the axis below it (the mouth): the highest such.
    /// Shapes drawn after it with their centre on it (nostrils, a
    /// highlight) go with it.
    fn nose(&mut self, eyes: Option<[usize; 2]>) {
        let (all, f) = (&self.all, &self.f);
        let Some([r, l]) = eyes else {
            self.rec
                .missing
                .push("nose: not looked for without eyes".into());
            return;
        };
        let below = all[r].centre().y.min(all[l].centre().y);
        let face_area = self.face.area.max(1e-6);
        let on_axis = |i: usize| {
            let s = &all[i];
            self.role[i].is_none()
                && s.centre().y < below
                && (s.centre().x - f.axis).abs() <= 0.06 * f.size.x
                && self.face.holds(s)
        };
        let candidates: Vec<usize> = self.inner.iter().copied().filter(|&i| on_axis(i)).collect();
        // Anything on the axis may be the mouth below it, a tongue hanging
        // out of the face too.
        let axis_shapes: Vec<usize> = (0..all.len())
            .filter(|&j| j != self.face_at && (all[j].centre().x - f.axis).abs() <= 0.06 * f.size.x)
            .collect();
        let nose = candidates
            .iter()
            .copied()
            .filter(|&i| {
                let s = &all[i];
                s.area < 0.08 * face_area
                    && s.elongation() < 2.5
                    && axis_shapes.iter().any(|&j| {
                        // A mouth below, which may hang from it.
                        j != i
                            && all[j].max.y < s.max.y
                            && all[j].centre().y < s.min.y + 0.25 * s.size().y
                    })
            })
            .max_by(|a, b| all[*a].centre().y.total_cmp(&all[*b].centre().y));
        let Some(n) = nose else {
            self.rec.missing.push(
                "nose: no small shape on the face's axis between the eyes and a mouth below it"
                    .into(),
            );
            return;
        };
        self.role[n] = Some(Role::Nose);
        rig_nose(&mut self.d, &all[n]);
        let (lo, hi) = (all[n].min, all[n].max);
        for j in n + 1..all.len() {
            let c = all[j].centre();
            if self.role[j].is_none()
                && self.inner.contains(&j)
                && c.cmpge(lo).all()
                && c.cmple(hi).all()
                && all[j].area < all[n].area
            {
                self.role[j] = Some(Role::Nose);
            }
        }
    }

    /// A pair of similar shapes mirrored across the face's axis at its top,
    /// each sticking out of the face's outline, and what is drawn on them.
    fn ears(&mut self, eyes: Option<[usize; 2]>) {
        let (all, f) = (&self.all, &self.f);
        let top = eyes.map_or(f.centre.y, |[r, l]| {
            all[r].centre().y.max(all[l].centre().y)
        });
        let sticks_out = |s: &Shape| {
            let out = s.outline.iter().filter(|v| !self.face.covers(**v)).count();
            out * 10 >= s.outline.len() * 3
        };
        let free = |i: usize| {
            i != self.face_at
                && self.role[i].is_none()
                && all[i].centre().y > top
                && sticks_out(&all[i])
        };
        let similar = |a: f32, b: f32| a.min(b) >= 0.6 * a.max(b);
        let mut best: Option<([usize; 2], f32)> = None;
        for a in (0..all.len()).filter(|&i| free(i)) {
            for b in (0..all.len()).filter(|&i| free(i)) {
                let (sa, sb) = (&all[a], &all[b]);
                let (ca, cb) = (sa.centre(), sb.centre());
                // Well apart, one each side (a profile's two ears are not).
                let mirrored = ca.x < f.axis - 0.15 * f.size.x
                    && cb.x > f.axis + 0.15 * f.size.x
                    && ((f.axis - ca.x) - (cb.x - f.axis)).abs() <= 0.1 * f.size.x
                    && (ca.y - cb.y).abs() <= 0.08 * f.size.y;
                if mirrored && similar(sa.area, sb.area) {
                    let area = sa.area + sb.area;
                    if best.is_none_or(|(_, x)| area > x) {
                        best = Some(([a, b], area));
                    }
                }
            }
        }
        let Some(([r, l], _)) = best else {
            self.rec.missing.push(
                "ears: no pair of mirrored shapes sticking out at the top of the face (ears drawn \
                 as part of the head's outline cannot move; draw them as shapes of their own)"
                    .into(),
            );
            return;
        };
        for (e, feature) in [(r, Feature::EarRight), (l, Feature::EarLeft)] {
            self.role[e] = Some(Role::Ear(feature));
            rig_ear(&mut self.d, &all[e], feature, &self.face);
        }
        // Shapes drawn on an ear (its inside), after it, go with it.
        for j in 0..all.len() {
            if self.role[j].is_some() || j == self.face_at {
                continue;
            }
            let c = all[j].centre();
            for (e, feature) in [(r, Feature::EarRight), (l, Feature::EarLeft)] {
                if j > e && all[e].covers(c) && all[j].area < all[e].area {
                    self.role[j] = Some(Role::Ear(feature));
                }
            }
        }
    }

    /// The first large shape on the axis below the eyes (a tongue drawn over
    /// a mouth is bigger than the mouth's opening), and what is drawn after
    /// it within its bounds.
    fn mouth(&mut self, eyes: Option<[usize; 2]>) {
        let (all, f) = (&self.all, &self.f);
        let below = eyes.map_or(f.centre.y, |[r, l]| all[r].min.y.min(all[l].min.y));
        let candidates: Vec<usize> = self
            .inner
            .iter()
            .copied()
            .filter(|&i| {
                let s = &all[i];
                self.role[i].is_none()
                    && s.centre().y < below
                    && (s.centre().x - f.axis).abs() <= 0.12 * f.size.x
                    && s.size().x > 0.0
                    && self.face.holds(s)
            })
            .collect();
        let largest = candidates
            .iter()
            .map(|&i| all[i].area)
            .fold(0.0f32, f32::max);
        let Some(m) = candidates
            .into_iter()
            .find(|&i| all[i].area >= 0.5 * largest)
        else {
            self.rec
                .missing
                .push("mouth: no shape on the face's axis below the eyes".into());
            return;
        };
        self.role[m] = Some(Role::Mouth);
        rig_mouth(&mut self.d, &all[m], &self.face);
        let (lo, hi) = (all[m].min, all[m].max);
        for (j, s) in all.iter().enumerate().skip(m + 1) {
            let c = s.centre();
            if self.role[j].is_none()
                && c.cmpge(lo).all()
                && c.cmple(hi).all()
                && self.inner.contains(&j)
            {
                self.role[j] = Some(Role::MouthInside);
            }
        }
    }

    /// The nearest elongated shape above each eye; where there is none,
    /// brow points where brows would be, so the motors have something to
    /// move.
    fn brows(&mut self, eyes: Option<[usize; 2]>) {
        let Some([r, l]) = eyes else {
            self.rec
                .missing
                .push("brows: not looked for without eyes".into());
            return;
        };
        for (eye, feature) in [(r, Feature::BrowRight), (l, Feature::BrowLeft)] {
            let (all, e) = (&self.all, &self.all[eye]);
            let brow = self
                .inner
                .iter()
                .copied()
                .filter(|&i| {
                    let s = &all[i];
                    let c = s.centre();
                    self.role[i].is_none()
                        && s.elongation() >= 2.0
                        && s.min.y >= e.centre().y
                        && c.y > e.max.y - 0.25 * e.size().y
                        && c.y < e.max.y + 2.5 * e.size().y.max(e.size().x)
                        && c.x > e.min.x - 0.6 * e.size().x
                        && c.x < e.max.x + 0.6 * e.size().x
                })
                .min_by(|a, b| all[*a].centre().y.total_cmp(&all[*b].centre().y));
            if let Some(b) = brow {
                self.role[b] = Some(Role::Brow(feature));
                rig_brow(&mut self.d, &all[b], feature, self.f.axis, self.f.size.y);
                continue;
            }
            let h = e.size().y;
            let (near, far) = if feature == Feature::BrowRight {
                (e.max.x, e.min.x)
            } else {
                (e.min.x, e.max.x)
            };
            let top = e.max.y + 0.45 * h;
            let at = [(near, top), ((near + far) * 0.5, top + 0.1 * h), (far, top)];
            place_brow(
                &mut self.d,
                feature,
                at.map(|(x, y)| Vec2::new(x, y)),
                self.f.size.y,
            );
            self.rec.missing.push(format!(
                "{}: no elongated shape above the eye",
                feature.name().replace('_', " ")
            ));
        }
    }

    /// A free shape on the face drawn before an eye or the mouth it
    /// overlaps (a cheek under an eye) is drawn under it as a hole of its
    /// own, so the eye covers it as in the drawing, and shows it on a blink.
    fn under_features(&mut self) {
        let all = &self.all;
        let features: Vec<usize> = (0..all.len())
            .filter(|&j| matches!(self.role[j], Some(Role::Eye(_) | Role::Mouth)))
            .collect();
        for i in self.face_at + 1..all.len() {
            let s = &all[i];
            let overlaps =
                |j: usize| s.min.cmple(all[j].max).all() && s.max.cmpge(all[j].min).all();
            if self.role[i].is_none()
                && self.face.holds(s)
                && features.iter().any(|&j| j > i && overlaps(j))
            {
                self.role[i] = Some(Role::Under);
            }
        }
    }

    /// What bends with a feature needs points along its long straight edges
    /// (a capsule mouth has none between its caps). A hole must stay inside
    /// the face: where a new point would fall outside a concave face, the
    /// shape keeps its own.
    fn refine(&mut self) {
        for (i, s) in self.all.iter_mut().enumerate() {
            if matches!(self.role[i], Some(r) if r.bends()) {
                let step = s.size().x.max(s.size().y) / 16.0;
                let finer = Shape {
                    outline: subdivide(&s.outline, step),
                    outer: subdivide(&s.outer, step),
                    holes: s.holes.iter().map(|h| subdivide(h, step)).collect(),
                    ..s.clone()
                };
                if self.face.holds(&finer) {
                    *s = finer;
                }
            }
        }
    }

    /// Everything into the design, in drawing order within each kind.
    fn finish(mut self) -> (Design, Recognized) {
        for (i, s) in self.all.iter().enumerate() {
            let r = self.role[i].unwrap_or(Role::Free);
            place(&mut self.d, s, r, self.face.color);
            // An ear drawn before the face stays behind it.
            if matches!(r, Role::Ear(_))
                && i < self.face_at
                && let Some(p) = self.d.feature_attached.last_mut()
            {
                p.behind = true;
            }
            self.rec.roles.push((r, s.name.clone()));
            // Free shapes come in drawing order, so those drawn before the
            // face are the first free polygons: behind it, as drawn.
            if r == Role::Free && i < self.face_at {
                self.d.behind += 1;
            }
        }
        settle_rests(&mut self.d);
        reach::keep_mouth_on_face(&mut self.d, &mut self.rec.notes);
        (self.d, self.rec)
    }
}

/// The face's axis, centre and size.
struct Axes {
    axis: f32,
    centre: Vec2,
    size: Vec2,
}

fn find_face(all: &[Shape]) -> Option<usize> {
    let mut by_area: Vec<usize> = (0..all.len()).collect();
    by_area.sort_by(|a, b| all[*b].area.total_cmp(&all[*a].area));
    by_area.into_iter().find(|&i| {
        let after = all.len() - i - 1;
        if all.len() == 1 {
            return true;
        }
        let enclosed = all[i + 1..].iter().filter(|s| all[i].encloses(s)).count();
        after > 0 && enclosed * 2 >= after
    })
}

/// The right eye (viewer's left) and the left eye: a pair above the face's
/// middle, or, where there is none, at it (an animal's eyes often are);
/// of pairs clear of the outline and pairs hugging it (the insides of ears
/// drawn as part of the head), the clear ones first.
fn find_eyes(all: &[Shape], inner: &[usize], f: &Axes, face: &Shape) -> Option<[usize; 2]> {
    for low in [0.01, -0.1] {
        let pairs = eye_pairs(all, inner, f, face, low);
        let clear = |p: &[usize; 2]| {
            p.iter()
                .all(|&i| edge_distance(&face.outer, all[i].centre()) >= 0.1 * f.size.x)
        };
        let best = |pairs: Vec<[usize; 2]>| {
            pairs.into_iter().max_by(|p, q| {
                let area = |p: &[usize; 2]| all[p[0]].area + all[p[1]].area;
                area(p).total_cmp(&area(q))
            })
        };
        let (clear, hugging): (Vec<_>, Vec<_>) = pairs.into_iter().partition(|p| clear(p));
        if let Some(p) = best(clear).or_else(|| best(hugging)) {
            return Some(p);
        }
    }
    None
}

/// The pairs that could be eyes, their centres above `low` of the face's
/// height from its middle; not brows.
fn eye_pairs(all: &[Shape], inner: &[usize], f: &Axes, face: &Shape, low: f32) -> Vec<[usize; 2]> {
    let similar = |a: f32, b: f32| a.min(b) >= 0.7 * a.max(b);
    // Shapes inside another (non-face) shape drawn before them are pupils
    // or details, not eyes.
    let nested = |i: usize| {
        inner
            .iter()
            .any(|&j| j < i && all[j].area > all[i].area && all[j].encloses(&all[i]))
    };
    let mut pairs: Vec<[usize; 2]> = Vec::new();
    for &a in inner {
        for &b in inner {
            let (sa, sb) = (&all[a], &all[b]);
            let (ca, cb) = (sa.centre(), sb.centre());
            if !(ca.x < f.axis && cb.x > f.axis) {
                continue;
            }
            let mirrored = ((f.axis - ca.x) - (cb.x - f.axis)).abs() <= 0.06 * f.size.x
                && (ca.y - cb.y).abs() <= 0.05 * f.size.y
                && f.axis - ca.x > 0.04 * f.size.x;
            // Above the face's middle: cheeks sit on it or below.
            let upper = ca.y > f.centre.y + low * f.size.y;
            if mirrored
                && upper
                && similar(sa.area, sb.area)
                && similar(sa.size().x, sb.size().x)
                && similar(sa.size().y, sb.size().y)
                && !nested(a)
                && !nested(b)
                && face.holds(sa)
                && face.holds(sb)
            {
                pairs.push([a, b]);
            }
        }
    }
    // An elongated pair above another pair is the brows.
    let is_brows = |p: &[usize; 2]| {
        all[p[0]].elongation() >= 2.0
            && pairs.iter().any(|q| {
                q != p
                    && all[q[0]].max.y <= all[p[0]].centre().y
                    && (all[q[0]].centre().x - all[p[0]].centre().x).abs()
                        < all[p[0]].size().x.max(all[q[0]].size().x)
            })
    };
    pairs.iter().filter(|p| !is_brows(p)).copied().collect()
}

/// How far `p` is from the nearest edge of `outline`.
fn edge_distance(outline: &[Vec2], p: Vec2) -> f32 {
    let n = outline.len();
    (0..n)
        .map(|i| {
            let (a, b) = (outline[i], outline[(i + 1) % n]);
            let ab = b - a;
            let t = if ab.length_squared() > 0.0 {
                ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
            } else {
                0.0
            };
            p.distance(a + ab * t)
        })
        .fold(f32::MAX, f32::min)
}

/// Fits `feature`'s control points and motor ranges to `outline` as the
/// importer does for a shape it recognized: an eye's corners and lids, the
/// mouth's corners and lips, a brow's three points, the nose's tip and
/// wings, an ear's base and tip (and, on a face that had no ears, the other
/// ear mirrored across x = 0). The fitted motors rest where their points
/// are. The Editor's roles use it to make any polygon a feature.
pub fn fit(d: &mut Design, feature: Feature, outline: &[Vec2]) -> Result<(), String> {
    if outline.len() < 3 {
        return Err("a feature's shape needs at least 3 points".into());
    }
    let shape = |vs: &[Vec2]| {
        let (min, max) = bounds(vs);
        Shape {
            name: String::new(),
            color: Color::rgb(0, 0, 0),
            id: String::new(),
            outline: vs.to_vec(),
            outer: vs.to_vec(),
            holes: Vec::new(),
            area: 0.0,
            min,
            max,
        }
    };
    let s = shape(outline);
    let face = shape(&d.face.vertices);
    let had_ears = d.parts.ears;
    match feature {
        Feature::EyeRight | Feature::EyeLeft => rig_eye(d, &s, feature),
        Feature::Mouth => {
            rig_mouth(d, &s, &face);
            d.styles[Feature::Mouth.index()].lines = Lines::Curve;
        }
        Feature::BrowRight | Feature::BrowLeft => {
            rig_brow(d, &s, feature, face.centre().x, face.size().y)
        }
        Feature::Nose => rig_nose(d, &s),
        Feature::EarRight | Feature::EarLeft => {
            rig_ear(d, &s, feature, &face);
            if !had_ears {
                let other = if feature == Feature::EarRight {
                    Feature::EarLeft
                } else {
                    Feature::EarRight
                };
                let flipped: Vec<Vec2> = outline.iter().map(|v| Vec2::new(-v.x, v.y)).collect();
                rig_ear(d, &shape(&flipped), other, &face);
            }
        }
        Feature::PupilRight | Feature::PupilLeft => {
            let p = if feature == Feature::PupilRight {
                P::Pr
            } else {
                P::Pl
            };
            d.points[p.index()] = s.centre();
        }
    }
    let fitted: Vec<Motor> = Motor::ALL
        .into_iter()
        .filter(|m| m.unit() == Unit::Percent && d.has_motor(*m))
        .filter(|m| {
            let f = m.point().feature();
            f == Some(feature) || (!had_ears && f.is_some_and(|f| f.is_ear()) && feature.is_ear())
        })
        .collect();
    place::settle(d, &fitted);
    Ok(())
}
