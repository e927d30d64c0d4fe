//! Geometry: from motor state to the polygons to draw (section 3.3).
//!
//! [`Face::pose`] is the one pure function every consumer uses: the Vulkan
//! renderer, the CPU reference renderer in the tests, the `pose` command.
//! It allocates nothing once its [`Scene`] is warm ([`Face::pose_into`]).
//! This module must not import GPU, window, terminal, socket or serial code.

pub mod damage;
pub mod projection;
pub mod sway;

use std::f32::consts::TAU;

use glam::Vec2;

pub use projection::{Projection, View};

use crate::face::rig::vertical_span;
use crate::face::{
    Clip, Color, ControlPoint, Direction, Face, Feature, Motor, MotorState, PolygonKind,
    PupilShape, Unit,
};

/// One polygon of a posed face; its vertices are `start..start + len` in
/// the scene's vertex arrays.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScenePolygon {
    pub kind: PolygonKind,
    /// Index within its kind in the design (pupils: 0 right, 1 left).
    pub index: usize,
    pub color: Color,
    /// Where it may show (only feature-attached polygons are clipped).
    pub clip: Clip,
    pub start: usize,
    pub len: usize,
}

/// A posed face: every polygon in drawing order, in face units and in
/// image pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    pub polygons: Vec<ScenePolygon>,
    pub face_vertices: Vec<Vec2>,
    pub image_vertices: Vec<Vec2>,
    /// The control points where this pose puts them, in face units.
    pub points: [Vec2; ControlPoint::COUNT],
    pub projection: Projection,
    /// Where each face's polygons start, when the scene holds several (a
    /// stage, [`Scene::append_placed`]); empty for one face.
    pub segments: Vec<usize>,
    /// Reused between poses: a hole's outline while its closed line is made.
    scratch: Vec<Vec2>,
}

impl Default for Scene {
    fn default() -> Scene {
        Scene {
            polygons: Vec::new(),
            face_vertices: Vec::new(),
            image_vertices: Vec::new(),
            points: [Vec2::ZERO; ControlPoint::COUNT],
            projection: Projection::new(Vec2::ONE, 1.0, Vec2::ZERO, View::default(), 0.0, 0.0),
            segments: Vec::new(),
            scratch: Vec::new(),
        }
    }
}

impl Scene {
    pub fn face(&self, p: &ScenePolygon) -> &[Vec2] {
        &self.face_vertices[p.start..p.start + p.len]
    }

    pub fn image(&self, p: &ScenePolygon) -> &[Vec2] {
        &self.image_vertices[p.start..p.start + p.len]
    }

    /// Empties the scene (keeping its memory), for [`Scene::append_placed`].
    pub fn clear(&mut self) {
        self.polygons.clear();
        self.face_vertices.clear();
        self.image_vertices.clear();
        self.segments.clear();
    }

    /// Each face's polygons, as ranges of [`Scene::polygons`].
    pub fn faces(&self) -> Vec<std::ops::Range<usize>> {
        if self.segments.is_empty() {
            return std::iter::once(0..self.polygons.len()).collect();
        }
        let ends = self
            .segments
            .iter()
            .skip(1)
            .copied()
            .chain([self.polygons.len()]);
        self.segments
            .iter()
            .copied()
            .zip(ends)
            .map(|(a, z)| a..z)
            .collect()
    }

    /// Appends `other` (one posed face) with its image moved by `offset`
    /// pixels: a stage's faces, each posed in its own place, drawn as one
    /// frame. The first face's points and projection stay the scene's (the
    /// caller sets the projection's size to the whole frame's).
    pub fn append_placed(&mut self, other: &Scene, offset: Vec2) {
        if self.polygons.is_empty() {
            self.points = other.points;
            self.projection = other.projection;
        }
        let base = self.face_vertices.len();
        self.segments.push(self.polygons.len());
        self.polygons
            .extend(other.polygons.iter().map(|p| ScenePolygon {
                start: p.start + base,
                ..*p
            }));
        self.face_vertices.extend_from_slice(&other.face_vertices);
        self.image_vertices
            .extend(other.image_vertices.iter().map(|v| *v + offset));
    }

    fn begin(&mut self, kind: PolygonKind, index: usize, color: Color) {
        let start = self.face_vertices.len();
        self.polygons.push(ScenePolygon {
            kind,
            index,
            color,
            clip: Clip::None,
            start,
            len: 0,
        });
    }

    fn end(&mut self) {
        if let Some(p) = self.polygons.last_mut() {
            p.len = self.face_vertices.len() - p.start;
        }
    }
}

/// The signed area of a closed outline (the shoelace formula): positive
/// when it runs clockwise on screen (y down), counter-clockwise in face
/// units (y up).
pub fn signed_area(outline: &[Vec2]) -> f32 {
    let n = outline.len();
    (0..n)
        .map(|i| outline[i].perp_dot(outline[(i + 1) % n]))
        .sum::<f32>()
        / 2.0
}

/// The nonzero winding number of a closed outline around `p`: not 0 where
/// the outline fills (as the mesh fills it), either orientation.
pub fn winding(outline: &[Vec2], p: Vec2) -> i32 {
    let n = outline.len();
    let mut w = 0;
    for i in 0..n {
        let (a, b) = (outline[i], outline[(i + 1) % n]);
        let side = (b - a).perp_dot(p - a);
        if a.y <= p.y && b.y > p.y && side > 0.0 {
            w += 1;
        } else if a.y > p.y && b.y <= p.y && side < 0.0 {
            w -= 1;
        }
    }
    w
}

/// Columns a closed line samples its hole at.
const BAND_COLUMNS: usize = 40;

/// How many vertices [`band`] pushes for round ends of `caps` steps: always
/// the same, so a scene keeps its shape (and damage its area) as a mouth
/// opens and shuts.
pub fn band_len(caps: usize) -> usize {
    2 * (BAND_COLUMNS + 1) + 2 * caps.saturating_sub(1)
}

/// A band along the middle of `outline` (the mean of its lowest and highest
/// points on each vertical), with round ends of `caps` steps, pushed onto
/// `out` ([`band_len`] vertices). It is `width` thick while the outline is
/// at most that tall (the median over its width), and thins to nothing (a
/// band of no area, which draws nothing) as it opens to four times that: an
/// open mouth needs no line at its corners.
pub fn band(outline: &[Vec2], width: f32, caps: usize, out: &mut Vec<Vec2>) {
    let (x0, x1) = outline
        .iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v.x), hi.max(v.x))
        });
    // The middle of the outline and its height on each column, on the
    // stack: posing allocates nothing. Columns over a gap (or an outline
    // with no extent) take their neighbour's.
    let mut mids = [None; BAND_COLUMNS + 1];
    if (x1 - x0).is_finite() && x1 > x0 {
        let inset = (x1 - x0) * 1e-4;
        for (k, slot) in mids.iter_mut().enumerate() {
            let t = k as f32 / BAND_COLUMNS as f32;
            let x = (x0 + inset) + (x1 - x0 - 2.0 * inset) * t;
            *slot =
                vertical_span(outline, x).map(|(lo, hi)| (Vec2::new(x, (lo + hi) * 0.5), hi - lo));
        }
    }
    let fallback = (outline.first().copied().unwrap_or_default(), 0.0);
    let mut last = mids.iter().flatten().next().copied().unwrap_or(fallback);
    let mut heights = [0.0f32; BAND_COLUMNS + 1];
    let mut n = 0;
    for slot in mids.iter_mut() {
        match slot {
            Some(m) => {
                last = *m;
                heights[n] = m.1;
                n += 1;
            }
            None => *slot = Some(last),
        }
    }
    // How open it is: the median height over its columns, so thick ends on
    // a shut line (a drawn mouth squashed flat) do not hide the line.
    heights[..n].sort_unstable_by(f32::total_cmp);
    let open = if n > 0 { heights[n / 2] } else { f32::INFINITY };
    let fade = ((4.0 * width - open) / (3.0 * width)).clamp(0.0, 1.0);
    let half = if width.is_finite() && width > 0.0 {
        width * 0.5 * fade
    } else {
        0.0
    };
    let mid = |k: usize| mids[k].map_or(fallback.0, |m| m.0);
    let up = Vec2::new(0.0, half);
    out.extend((0..=BAND_COLUMNS).map(|k| mid(k) + up));
    // Round ends: from the top round to the bottom on the right, back up on
    // the left.
    let arc = |centre: Vec2, from: f32, k: usize| {
        let a = from - std::f32::consts::PI * k as f32 / caps as f32;
        centre + half * Vec2::new(a.cos(), a.sin())
    };
    let quarter = std::f32::consts::FRAC_PI_2;
    out.extend((1..caps).map(|k| arc(mid(BAND_COLUMNS), quarter, k)));
    out.extend((0..=BAND_COLUMNS).rev().map(|k| mid(k) - up));
    out.extend((1..caps).map(|k| arc(mid(0), -quarter, k)));
}

/// An axis-aligned square from `(x, y)` with side `s`, for tests.
#[cfg(test)]
pub(crate) fn square(x: f32, y: f32, s: f32) -> Vec<Vec2> {
    vec![
        Vec2::new(x, y),
        Vec2::new(x + s, y),
        Vec2::new(x + s, y + s),
        Vec2::new(x, y + s),
    ]
}

/// Vertices for a circle of `radius_px` pixels: enough that the chord
/// deviates from the arc by at most a tenth of a pixel.
pub fn circle_segments(radius_px: f32) -> usize {
    const TOLERANCE_PX: f32 = 0.1;
    if !(radius_px.is_finite() && radius_px > TOLERANCE_PX) {
        return 12;
    }
    let step = 2.0 * (1.0 - TOLERANCE_PX / radius_px).acos();
    ((TAU / step).ceil() as usize).clamp(12, 512)
}

impl Face {
    /// The posed face, in drawing order. Allocates a new scene; use
    /// [`Face::pose_into`] in a loop.
    pub fn pose(&self, motors: &MotorState, view: View) -> Scene {
        let mut scene = Scene::default();
        self.pose_into(motors, view, &mut scene);
        scene
    }

    /// Where each control point is for these motor values, in face units.
    /// Values outside a motor's limits are held at the limit; NaN means rest.
    pub fn control_points(&self, motors: &MotorState) -> [Vec2; ControlPoint::COUNT] {
        let d = self.design();
        let mut points = d.points;
        for m in Motor::ALL {
            let limits = d.limits(m);
            let value = self.value(m, motors);
            let axis = match m.direction() {
                Direction::Horizontal => Vec2::X,
                Direction::Vertical => Vec2::Y,
            };
            let offset = match m.unit() {
                // Relative to rest, so rest lands exactly on the drawn point.
                Unit::Percent => {
                    (self.p(m, value) - self.p(m, limits.rest)) * (limits.max - limits.min)
                }
                Unit::Degrees => {
                    let Some(eyeball) = pupil_eyeball(self, m) else {
                        continue; // The head turns the plane, not a point.
                    };
                    let sin = |d: f32| d.to_radians().sin();
                    let along = eyeball * (sin(value) - sin(limits.rest));
                    // Positive degrees look toward the viewer's left (−x).
                    if m.direction() == Direction::Horizontal {
                        -along
                    } else {
                        along
                    }
                }
            };
            points[m.point().index()] += axis * offset;
        }
        points
    }

    /// Poses the face into `scene`, reusing its buffers.
    pub fn pose_into(&self, motors: &MotorState, view: View, scene: &mut Scene) {
        self.pose_swayed(motors, None, view, scene);
    }

    /// Poses the face into `scene` with its swaying parts where their
    /// springs have them ([`sway::Swaying`]).
    pub fn pose_swayed(
        &self,
        motors: &MotorState,
        sway: Option<&sway::Swaying>,
        view: View,
        scene: &mut Scene,
    ) {
        let d = self.design();
        let rig = self.rig();
        scene.clear();
        let points = self.control_points(motors);
        scene.points = points;
        scene.projection = Projection::new(
            d.canvas,
            d.camera,
            d.point(ControlPoint::H),
            view,
            self.value(Motor::Hh, motors),
            self.value(Motor::Hv, motors),
        );
        let lines = rig.lines(&points);
        let follow = |scene: &mut Scene,
                      f: Feature,
                      vertices: &[Vec2],
                      binds: &[crate::face::rig::Binding]| {
            for (v, b) in vertices.iter().zip(binds) {
                let p = rig.apply(b, *v, &lines, f, &points, &d.points);
                scene.face_vertices.push(p);
            }
        };

        // 0. Free polygons behind the face (ears, hair), then the
        // feature-attached ones behind it (a moving ear): before the holes,
        // which are then drawn over them and cut through them too.
        self.free_into(scene, 0..d.behind, sway);
        self.feature_attached_into(scene, true, sway, &follow);
        // 1. Holes.
        for (i, (hole, binds)) in d.holes.iter().zip(&rig.holes).enumerate() {
            scene.begin(PolygonKind::Hole, i, hole.polygon.color);
            match hole.feature {
                Some(f) => follow(scene, f, &hole.polygon.vertices, binds),
                None => scene
                    .face_vertices
                    .extend_from_slice(&hole.polygon.vertices),
            }
            scene.end();
        }
        // 2. Pupils.
        self.pupils_into(&points, scene);
        // 3. The face polygon (the renderer cuts the holes out of it).
        scene.begin(PolygonKind::Face, 0, d.face.color);
        scene.face_vertices.extend_from_slice(&d.face.vertices);
        scene.end();
        // 3b. The lines closed holes show (a shut mouth), over the face.
        self.closed_lines_into(scene);
        // 4. Free polygons over the face.
        self.free_into(scene, d.behind..d.free.len(), sway);
        // 5. Point-attached.
        self.point_attached_into(motors, scene, sway);
        // 6. Feature-attached.
        self.feature_attached_into(scene, false, sway, &follow);

        let projection = scene.projection;
        let Scene {
            face_vertices,
            image_vertices,
            ..
        } = scene;
        image_vertices.reserve(face_vertices.capacity());
        image_vertices.extend(face_vertices.iter().map(|v| projection.project(*v)));
    }

    /// The feature-attached polygons behind the face, or the others.
    fn feature_attached_into(
        &self,
        scene: &mut Scene,
        behind: bool,
        sway: Option<&sway::Swaying>,
        follow: &impl Fn(&mut Scene, Feature, &[Vec2], &[crate::face::rig::Binding]),
    ) {
        let (d, rig) = (self.design(), self.rig());
        for (i, (p, binds)) in d
            .feature_attached
            .iter()
            .zip(&rig.feature_attached)
            .enumerate()
            .filter(|(_, (p, _))| p.behind == behind)
        {
            scene.begin(PolygonKind::FeatureAttached, i, p.polygon.color);
            if let Some(last) = scene.polygons.last_mut() {
                last.clip = rig.feature_clips.get(i).copied().unwrap_or(Clip::None);
            }
            follow(scene, p.feature, &p.polygon.vertices, binds);
            swayed(scene, sway, PolygonKind::FeatureAttached, i);
            scene.end();
        }
    }

    /// The free polygons `range` (indices into the design's list), as drawn.
    fn free_into(
        &self,
        scene: &mut Scene,
        range: std::ops::Range<usize>,
        sway: Option<&sway::Swaying>,
    ) {
        let free = &self.design().free;
        for i in range.filter(|i| *i < free.len()) {
            scene.begin(PolygonKind::Free, i, free[i].color);
            scene.face_vertices.extend_from_slice(&free[i].vertices);
            swayed(scene, sway, PolygonKind::Free, i);
            scene.end();
        }
    }

    /// For each feature with a closed line, a band `width` thick along the
    /// middle of its first hole as posed: where the hole is open wider than
    /// that, the band lies inside it and (drawn outside the holes) does not
    /// show; where it is thinner (its corners, or all of it when shut) the
    /// band shows as a line with round ends.
    fn closed_lines_into(&self, scene: &mut Scene) {
        let d = self.design();
        for f in [Feature::Mouth, Feature::EyeRight, Feature::EyeLeft] {
            let Some((color, width)) = d.closed_line(f) else {
                continue;
            };
            let Some(hole) = scene
                .polygons
                .iter()
                .find(|p| p.kind == PolygonKind::Hole && d.holes[p.index].feature == Some(f))
                .copied()
            else {
                continue;
            };
            let px = width * scene.projection.pixels_per_unit;
            let caps = circle_segments(px * 0.5) / 2;
            let mut outline = std::mem::take(&mut scene.scratch);
            outline.clear();
            outline.extend_from_slice(scene.face(&hole));
            scene.begin(PolygonKind::ClosedLine, hole.index, color);
            // Room for the longest band, open or shut, so a warm scene never
            // grows when the mouth shuts.
            let caps = caps.max(4);
            scene.face_vertices.reserve(band_len(caps));
            band(&outline, width, caps, &mut scene.face_vertices);
            scene.scratch = outline;
            scene.end();
        }
    }

    fn pupils_into(&self, points: &[Vec2; ControlPoint::COUNT], scene: &mut Scene) {
        let d = self.design();
        for (i, (pupil, cp)) in d
            .pupils
            .iter()
            .zip([ControlPoint::Pr, ControlPoint::Pl])
            .enumerate()
        {
            scene.begin(PolygonKind::Pupil, i, pupil.color);
            let centre = points[cp.index()];
            match &pupil.shape {
                PupilShape::Circle { radius } => {
                    let n = circle_segments(radius * scene.projection.pixels_per_unit);
                    for k in 0..n {
                        let a = TAU * k as f32 / n as f32;
                        scene
                            .face_vertices
                            .push(centre + Vec2::new(a.cos(), a.sin()) * *radius);
                    }
                }
                PupilShape::Polygon(vs) => {
                    let delta = centre - d.point(cp);
                    scene.face_vertices.extend(vs.iter().map(|v| *v + delta));
                }
            }
            scene.end();
        }
    }

    /// v = v_min + P·(v_max − v_min), written as a two-sided blend so P = 0
    /// and P = 1 give the two states exactly.
    fn point_attached_into(
        &self,
        motors: &MotorState,
        scene: &mut Scene,
        sway: Option<&sway::Swaying>,
    ) {
        for (i, p) in self.design().point_attached.iter().enumerate() {
            scene.begin(PolygonKind::PointAttached, i, p.color);
            if let Some(last) = scene.polygons.last_mut() {
                last.clip = self.rig().point_clips.get(i).copied().unwrap_or(Clip::None);
            }
            let t = self.p(p.motor, self.value(p.motor, motors));
            for (a, b) in p.min.iter().zip(&p.max) {
                scene.face_vertices.push(*a * (1.0 - t) + *b * t);
            }
            swayed(scene, sway, PolygonKind::PointAttached, i);
            scene.end();
        }
    }
}

/// Displaces the vertices of the polygon being posed (the last `n` pushed
/// since its `begin`) by its part's lag, each by its share.
fn swayed(scene: &mut Scene, sway: Option<&sway::Swaying>, kind: PolygonKind, index: usize) {
    let Some((lag, weights)) = sway.and_then(|s| s.lag(kind, index)) else {
        return;
    };
    let start = scene.polygons.last().map_or(0, |p| p.start);
    for (v, w) in scene.face_vertices[start..].iter_mut().zip(weights) {
        *v += lag * *w;
    }
}

/// The eyeball radius for a pupil motor; `None` for the head.
fn pupil_eyeball(face: &Face, m: Motor) -> Option<f32> {
    match m.point() {
        ControlPoint::Pr => Some(face.design().pupils[0].eyeball),
        ControlPoint::Pl => Some(face.design().pupils[1].eyeball),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_band_is_its_width_when_shut_nothing_when_open_and_always_as_long() {
        let w = 4.0;
        // A lens 100 wide, `tall` at its middle.
        let lens = |tall: f32| -> Vec<Vec2> {
            let top = (0..=20).map(|k| {
                let x = -50.0 + 5.0 * k as f32;
                Vec2::new(x, tall * 0.5 * (1.0 - (x / 50.0).powi(2)))
            });
            let bottom: Vec<Vec2> = top.clone().map(|v| Vec2::new(v.x, -v.y)).collect();
            top.chain(bottom.into_iter().rev().skip(1).take(19))
                .collect()
        };
        let band_of = |outline: &[Vec2]| {
            let mut out = Vec::new();
            band(outline, w, 8, &mut out);
            out
        };
        let shut = band_of(&lens(0.0));
        let wide = band_of(&lens(60.0));
        let none = band_of(&[]);
        assert_eq!(shut.len(), band_len(8));
        assert_eq!(wide.len(), band_len(8));
        assert_eq!(none.len(), band_len(8));
        // Shut: a line w thick along the middle, round ends past the corners.
        let (lo, hi) = vertical_span(&shut, 0.0).expect("spans the middle");
        assert!((hi - lo - w).abs() < 1e-3, "{lo} {hi}");
        let right = shut.iter().map(|v| v.x).fold(f32::MIN, f32::max);
        assert!((right - (50.0 + w / 2.0)).abs() < 0.1, "{right}");
        // Wide open: no area, so nothing is drawn.
        assert!(signed_area(&wide).abs() < 1e-3);
        assert!(signed_area(&none).abs() < 1e-3);
    }

    #[test]
    fn circles_get_more_segments_when_bigger() {
        assert_eq!(circle_segments(0.0), 12);
        assert_eq!(circle_segments(f32::NAN), 12);
        let small = circle_segments(5.0);
        let big = circle_segments(100.0);
        assert!(small >= 12 && big > small && big <= 512, "{small} {big}");
        // Sagitta of one segment stays within the tolerance.
        let n = circle_segments(100.0) as f32;
        let sagitta = 100.0 * (1.0 - (std::f32::consts::PI / n).cos());
        assert!(sagitta <= 0.1 + 1e-4, "{sagitta}");
    }

    /// The rig's `span` rule, as a pose shows it.
    #[test]
    fn span_moves_the_top_edge_with_the_upper_line_and_the_bottom_with_the_lower() {
        use crate::face::{ControlPoint, Face, Feature, Follow, Motor, PolygonKind};
        let mut d = Face::default_face().design().clone();
        let at = d
            .holes
            .iter()
            .position(|h| h.feature == Some(Feature::Mouth))
            .expect("a mouth");
        d.holes[at].follow = Follow::Span;
        let rest = d.holes[at].polygon.vertices.clone();
        let drop = d.point(ControlPoint::Mb).y - d.limits(Motor::Mb).min;
        let face = Face::new(d);
        let mut m = face.rest();
        m.set(Motor::Mb, 0.0);
        let scene = face.pose(&m, View::default());
        let p = scene
            .polygons
            .iter()
            .find(|p| p.kind == PolygonKind::Hole && p.index == at)
            .expect("the mouth in the scene");
        let now = scene.face(p);
        let (top, bottom) = (8, 24);
        assert_eq!(
            (rest[top].x, rest[bottom].x),
            (0.0, 0.0),
            "both on the axis"
        );
        assert!((now[top] - rest[top]).length() < 1e-3, "the top edge stays");
        assert!(
            (now[bottom].y - (rest[bottom].y - drop)).abs() < 1e-3,
            "the bottom edge drops with Mb: {} -> {}",
            rest[bottom].y,
            now[bottom].y
        );
        // A corner vertex (as high as it is low) goes halfway.
        assert!(
            (now[0] - rest[0]).length() < 1e-3,
            "corners stay (Mr, Ml do)"
        );
    }
}
