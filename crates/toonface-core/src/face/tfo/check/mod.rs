//! Validation: every raw value is checked and converted into a [`Design`],
//! collecting all the problems found, each with its byte offset and words
//! a face designer understands.

use std::ops::Range;

mod motors;

use glam::Vec2;
use toml::Spanned;

use super::raw::{
    RawFeaturePolygon, RawFile, RawHole, RawMotor, RawPointPolygon, RawPupil, RawSway, RawVertices,
    RawXy, S,
};
use super::{FORMAT, MAX_COORD, MAX_DEGREES};
use crate::face::facs::{ActionUnit, Combination, Facs};
use crate::face::{
    Clip, Color, ControlPoint, Design, Direction, Feature, FeaturePolygon, FeatureStyle, Follow,
    Hole, Lines, Motor, MotorLimits, Part, Parts, PointPolygon, Polygon, Pupil, PupilShape, Sway,
    Unit,
};

/// Collects problems as (byte offset, message) while converting.
pub(super) struct Check {
    pub(super) problems: Vec<(usize, String)>,
}

fn span<T>(s: &S<T>) -> Range<usize> {
    s.span()
}

impl Check {
    fn problem(&mut self, at: Range<usize>, message: impl Into<String>) {
        self.problems.push((at.start, message.into()));
    }

    /// A finite number of sane size, as f32 (−0 becomes 0).
    fn number(&mut self, v: &S<f64>, what: &str) -> f32 {
        let x = *v.get_ref();
        if !x.is_finite() {
            self.problem(span(v), format!("{what} must be a finite number, not {x}"));
            0.0
        } else if x.abs() > MAX_COORD {
            self.problem(
                span(v),
                format!("{what} is {x}, beyond the ±{MAX_COORD} face units a face can use"),
            );
            0.0
        } else {
            x as f32 + 0.0
        }
    }

    fn xy(&mut self, v: &S<RawXy>, what: &str) -> Vec2 {
        let RawXy(x, y) = *v.get_ref();
        let check = |c: &mut Self, n: f64, axis: &str| {
            c.number(&Spanned::new(span(v), n), &format!("{what} {axis}"))
        };
        Vec2::new(check(self, x, "x"), check(self, y, "y"))
    }

    fn vertices(&mut self, v: &RawVertices, what: &str) -> Vec<Vec2> {
        let out: Vec<Vec2> = v
            .get_ref()
            .iter()
            .enumerate()
            .map(|(i, p)| self.xy(p, &format!("vertex {} of {what}", i + 1)))
            .collect();
        if out.len() < 3 {
            self.problem(
                span(v),
                format!(
                    "{what} has {} vertices; a polygon needs at least 3",
                    out.len()
                ),
            );
        }
        out
    }

    fn color(&mut self, s: &S<String>) -> Color {
        Color::parse(s.get_ref()).unwrap_or_else(|| {
            self.problem(
                span(s),
                format!(
                    "color {:?} is not a hex color like \"#e8b88a\" or \"#e8b88a80\" (with alpha)",
                    s.get_ref()
                ),
            );
            Color::rgb(0, 0, 0)
        })
    }

    fn polygon(
        &mut self,
        name: &str,
        color: &S<String>,
        vertices: &RawVertices,
        what: &str,
    ) -> Polygon {
        let what = described(what, name);
        Polygon {
            name: name.to_string(),
            color: self.color(color),
            vertices: self.vertices(vertices, &what),
            sway: None,
            curve: None,
        }
    }

    /// A polygon's `sway` table.
    fn sway(&mut self, raw: &Option<S<RawSway>>, what: &str) -> Option<Sway> {
        let r = raw.as_ref()?.get_ref();
        let stiffness = self.number(&r.stiffness, &format!("{what}'s sway stiffness"));
        if !(stiffness > 0.0 && stiffness <= Sway::MAX_STIFFNESS) {
            self.problem(
                span(&r.stiffness),
                format!(
                    "{what}: sway stiffness must be more than 0 and at most {} (1/s²; 150 swings about twice a second), not {stiffness}",
                    Sway::MAX_STIFFNESS
                ),
            );
        }
        let damping = self.number(&r.damping, &format!("{what}'s sway damping"));
        if !(0.0..=2.0).contains(&damping) {
            self.problem(
                span(&r.damping),
                format!(
                    "{what}: sway damping is a ratio from 0 (swings for ever) through 1 (no overshoot) to 2, not {damping}"
                ),
            );
        }
        let limit = self.number(&r.limit, &format!("{what}'s sway limit"));
        if limit <= 0.0 {
            self.problem(
                span(&r.limit),
                format!("{what}: sway limit (how far it may lag, face units) must be positive, not {limit}"),
            );
        }
        let anchor = r
            .anchor
            .as_ref()
            .map(|a| self.xy(a, &format!("{what}'s sway anchor")));
        Some(Sway {
            stiffness,
            damping,
            limit,
            anchor,
        })
    }

    /// A polygon may follow only a feature the face has.
    fn owned(&mut self, parts: Option<Parts>, part: Part, at: Range<usize>, what: &str) {
        if parts.is_some_and(|p| !p.has(part)) {
            let points: Vec<&str> = part.points().map(ControlPoint::code).collect();
            self.problem(
                at,
                format!(
                    "{what} follows the {}, but this face has none: give its points {} in [points] and its motors in [motors]",
                    part.name(),
                    points.join(", ")
                ),
            );
        }
    }

    fn feature(&mut self, s: &S<String>) -> Option<Feature> {
        let f = Feature::from_name(s.get_ref());
        if f.is_none() {
            let known: Vec<&str> = Feature::ALL.iter().map(|f| f.name()).collect();
            self.problem(
                span(s),
                format!(
                    "unknown feature {:?}; the features are {}",
                    s.get_ref(),
                    known.join(", ")
                ),
            );
        }
        f
    }

    /// Whether a free polygon's `layer` puts it behind the face.
    fn behind(&mut self, s: &Option<S<String>>) -> bool {
        match s.as_ref().map(|s| (s, s.get_ref().as_str())) {
            None | Some((_, "front")) => false,
            Some((_, "behind")) => true,
            Some((s, other)) => {
                self.problem(
                    span(s),
                    format!(
                        "layer must be \"behind\" (drawn before the face polygon) or \"front\" \
                         (over it, the default), not {other:?}"
                    ),
                );
                false
            }
        }
    }

    /// A polygon's `clip`, when it gives one.
    fn clip(&mut self, s: &Option<S<String>>) -> Option<Clip> {
        let s = s.as_ref()?;
        let clip = Clip::from_name(s.get_ref());
        if clip.is_none() {
            self.problem(
                span(s),
                format!(
                    "clip must be \"hole\" (shown only inside the holes), \"face\" (anywhere \
                     on the face) or \"none\" (anywhere), not {:?}",
                    s.get_ref()
                ),
            );
        }
        clip
    }

    fn follow(&mut self, s: &Option<S<String>>, default: Follow) -> Follow {
        let Some(s) = s else { return default };
        Follow::from_name(s.get_ref()).unwrap_or_else(|| {
            self.problem(
                span(s),
                format!(
                    "follow must be \"lines\" (keep the distance to the nearer line), \
                     \"opening\" (keep the relative height between the lines) or \"span\" \
                     (keep the relative height within the polygon), not {:?}",
                    s.get_ref()
                ),
            );
            default
        })
    }

    pub(super) fn design(&mut self, raw: &RawFile) -> Option<Design> {
        let (name, canvas, camera) = self.header(raw);
        let points = self.points(&raw.points);
        let parts = points.as_ref().map(|p| p.1);
        let motors = self.motors(&raw.motors, &raw.points, &points);
        if let Some(motors) = &motors {
            self.chain_order(&points, motors, &raw.points, &raw.motors);
        }
        let face = raw.face.get_ref();
        let face = self.polygon(&face.name, &face.color, &face.vertices, "the face polygon");
        let holes = raw.hole.iter().enumerate();
        let holes = holes.map(|(i, h)| self.hole(h.get_ref(), i)).collect();
        let pupils = [
            self.pupil(&raw.pupils.get_ref().right, "the right pupil"),
            self.pupil(&raw.pupils.get_ref().left, "the left pupil"),
        ];
        // Behind the face first, each layer in the file's order.
        let (mut behind, mut front) = (Vec::new(), Vec::new());
        for (i, p) in raw.free.iter().enumerate() {
            let p = p.get_ref();
            let what = format!("free polygon {}", i + 1);
            let mut polygon = self.polygon(&p.name, &p.color, &p.vertices, &what);
            polygon.sway = self.sway(&p.sway, &described(&what, &p.name));
            if self.behind(&p.layer) {
                behind.push(polygon);
            } else {
                front.push(polygon);
            }
        }
        let n_behind = behind.len();
        let free = behind.into_iter().chain(front).collect();
        let point_attached = raw.point_attached.iter().enumerate();
        let point_attached: Vec<_> = point_attached
            .map(|(i, p)| self.point_polygon(p.get_ref(), i, parts))
            .collect();
        let feature_attached = raw.feature_attached.iter().enumerate();
        let feature_attached: Vec<_> = feature_attached
            .map(|(i, p)| self.feature_polygon(p.get_ref(), i, parts))
            .collect();
        Some(Design {
            name,
            canvas,
            camera,
            parts: points?.1,
            points: points?.0,
            motors: motors?,
            face,
            holes,
            pupils,
            free,
            behind: n_behind,
            point_attached: point_attached.into_iter().collect::<Option<Vec<_>>>()?,
            feature_attached: feature_attached.into_iter().collect::<Option<Vec<_>>>()?,
            facs: self.facs(raw, parts.unwrap_or_default()),
            visemes: self.visemes(raw),
            styles: self.styles(raw),
        })
    }

    /// The `[mouth]`, `[eye_right]`... tables.
    fn styles(&mut self, raw: &RawFile) -> [FeatureStyle; Feature::COUNT] {
        let mut out = [FeatureStyle::default(); Feature::COUNT];
        let tables = [
            (Feature::Mouth, &raw.mouth),
            (Feature::EyeRight, &raw.eye_right),
            (Feature::EyeLeft, &raw.eye_left),
            (Feature::BrowRight, &raw.brow_right),
            (Feature::BrowLeft, &raw.brow_left),
            (Feature::Nose, &raw.nose),
        ];
        for (f, table) in tables {
            let Some(t) = table else { continue };
            let t = t.get_ref();
            let style = &mut out[f.index()];
            if let Some(l) = &t.lines {
                match Lines::from_name(l.get_ref()) {
                    Some(lines) => style.lines = lines,
                    None => self.problem(
                        span(l),
                        format!(
                            "lines must be \"straight\" (the paper's straight lines between \
                             the points, the default) or \"curve\" (a smooth curve through them), \
                             not {:?}",
                            l.get_ref()
                        ),
                    ),
                }
            }
            style.line_color = t.line_color.as_ref().map(|c| self.color(c));
            if let Some(w) = &t.line_width {
                let width = self.number(w, "line_width");
                if width < 0.0 {
                    self.problem(span(w), "line_width must be 0 (no line) or more");
                }
                style.line_width = Some(width.max(0.0));
            }
        }
        out
    }

    /// The format, the name, the canvas and the camera distance.
    fn header(&mut self, raw: &RawFile) -> (String, Vec2, f32) {
        if *raw.format.get_ref() != FORMAT {
            self.problem(
                span(&raw.format),
                format!(
                    "this file is format {}, but this toonface reads format {FORMAT}",
                    raw.format.get_ref()
                ),
            );
        }
        let name = raw.name.get_ref().trim().to_string();
        if name.is_empty() {
            self.problem(span(&raw.name), "the face needs a name");
        }
        let canvas = self.xy(&raw.canvas, "canvas");
        let RawXy(cw, ch) = *raw.canvas.get_ref();
        if cw.is_finite() && ch.is_finite() && !(canvas.x > 0.0 && canvas.y > 0.0) {
            self.problem(
                span(&raw.canvas),
                "canvas width and height must both be positive",
            );
        }
        let Some(c) = &raw.camera else {
            return (name, canvas, default_camera(canvas));
        };
        let camera = self.number(c, "camera");
        if camera <= canvas.length() {
            self.problem(
                span(c),
                format!(
                    "camera distance {camera} must be greater than the canvas diagonal ({}), \
                     or a turned head would pass the viewer",
                    canvas.length()
                ),
            );
        }
        (name, canvas, camera)
    }

    fn hole(&mut self, h: &RawHole, i: usize) -> Hole {
        let feature = h.feature.as_ref().and_then(|f| {
            let feature = self.feature(f)?;
            if !matches!(
                feature,
                Feature::EyeRight | Feature::EyeLeft | Feature::Mouth
            ) {
                self.problem(
                    span(f),
                    format!("a hole can follow an eye or the mouth, not {feature}"),
                );
            }
            Some(feature)
        });
        let what = format!("hole {}", i + 1);
        Hole {
            polygon: self.polygon(&h.name, &h.color, &h.vertices, &what),
            feature,
            follow: self.follow(&h.follow, Follow::Opening),
        }
    }

    fn feature_polygon(
        &mut self,
        p: &RawFeaturePolygon,
        i: usize,
        parts: Option<Parts>,
    ) -> Option<FeaturePolygon> {
        let feature = self.feature(&p.feature);
        let what = format!("feature-attached polygon {}", i + 1);
        if let Some(f) = feature {
            self.owned(
                parts,
                f.part(),
                span(&p.feature),
                &described(&what, &p.name),
            );
        }
        let mut polygon = self.polygon(&p.name, &p.color, &p.vertices, &what);
        polygon.sway = self.sway(&p.sway, &described(&what, &p.name));
        let follow = self.follow(&p.follow, Follow::Lines);
        let clip = self.clip(&p.clip);
        let behind = self.behind(&p.layer);
        feature.map(|feature| FeaturePolygon {
            polygon,
            feature,
            follow,
            clip,
            behind,
        })
    }

    fn pupil(&mut self, raw: &S<RawPupil>, what: &str) -> Pupil {
        let p = raw.get_ref();
        let eyeball = self.number(&p.eyeball, &format!("{what}'s eyeball"));
        if eyeball <= 0.0 {
            self.problem(
                span(&p.eyeball),
                format!("{what}'s eyeball radius must be positive"),
            );
        }
        let shape = match (&p.radius, &p.vertices) {
            (Some(r), None) => {
                let radius = self.number(r, &format!("{what}'s radius"));
                if radius <= 0.0 {
                    self.problem(span(r), format!("{what}'s radius must be positive"));
                }
                PupilShape::Circle { radius }
            }
            (None, Some(v)) => PupilShape::Polygon(self.vertices(v, what)),
            _ => {
                self.problem(
                    span(raw),
                    format!("{what} needs either radius (a circle) or vertices (a polygon), not both or neither"),
                );
                PupilShape::Circle { radius: 1.0 }
            }
        };
        Pupil {
            name: p.name.clone(),
            color: self.color(&p.color),
            shape,
            eyeball,
        }
    }

    fn point_polygon(
        &mut self,
        p: &RawPointPolygon,
        i: usize,
        parts: Option<Parts>,
    ) -> Option<PointPolygon> {
        let what = described(&format!("point-attached polygon {}", i + 1), &p.name);
        let motor = Motor::parse_exact(p.motor.get_ref());
        if let Ok(m) = motor {
            self.owned(parts, m.part(), span(&p.motor), &what);
        }
        match motor {
            Err(ref e) => self.problem(span(&p.motor), format!("{what}: {e}")),
            Ok(m @ (Motor::Hh | Motor::Hv)) => {
                self.problem(
                    span(&p.motor),
                    format!("{what}: {m} turns the whole head, so nothing can be attached to it"),
                );
            }
            Ok(_) => {}
        }
        let min = self.vertices(&p.min, &format!("the min state of {what}"));
        let max = self.vertices(&p.max, &format!("the max state of {what}"));
        if min.len() != max.len() {
            self.problem(
                span(&p.max),
                format!(
                    "{what}: the max state has {} vertices but the min state has {}; \
                     both states need the same vertices",
                    max.len(),
                    min.len()
                ),
            );
        }
        let clip = self.clip(&p.clip);
        let sway = self.sway(&p.sway, &what);
        Some(PointPolygon {
            name: p.name.clone(),
            color: self.color(&p.color),
            motor: motor.ok()?,
            min,
            max,
            sway,
            clip,
        })
    }
}

fn described(what: &str, name: &str) -> String {
    if name.is_empty() {
        what.to_string()
    } else {
        format!("{what} ({name:?})")
    }
}

/// Three canvas heights away: a mild, friendly perspective.
fn default_camera(canvas: Vec2) -> f32 {
    3.0 * canvas.max_element().max(1.0)
}
