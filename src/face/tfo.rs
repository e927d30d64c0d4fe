//! The `.tfo` face file: TOML with a fixed schema, documented in
//! `faces/README.md`.
//!
//! Loading happens in two steps. TOML is parsed into raw structs that keep
//! the byte span of every value (so syntax, type and unknown-field errors
//! come from the `toml` crate with a position), then every value is checked
//! and converted into a [`Design`], collecting all the problems found, each
//! with `file:line:col` and words a face designer understands.
//! Saving writes the same schema back; `parse(save(d))` gives `d` again.

use std::collections::BTreeMap;
use std::fmt::{self, Write as _};
use std::ops::Range;
use std::path::Path;

use glam::Vec2;
use serde::Deserialize;
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use toml::Spanned;

use super::{
    Color, ControlPoint, Design, Direction, Face, Feature, FeaturePolygon, Follow, Hole, Motor,
    MotorLimits, PointPolygon, Polygon, Pupil, PupilShape, Unit,
};

/// The format version this build reads and writes.
pub const FORMAT: i64 = 1;

/// Coordinates beyond this many face units are surely a typo.
const MAX_COORD: f64 = 1.0e6;

/// Degree motors are limited to this, so the face plane never turns edge-on.
const MAX_DEGREES: f32 = 80.0;

/// One problem in a face file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Diagnostic {
    /// 1-based line.
    pub line: usize,
    /// 1-based column, in characters.
    pub col: usize,
    pub message: String,
}

/// Why a face file could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum TfoError {
    #[error("{file}: cannot read the face file: {error}")]
    Io { file: String, error: std::io::Error },
    #[error("{}", render_diagnostics(file, diagnostics))]
    Invalid {
        file: String,
        diagnostics: Vec<Diagnostic>,
    },
}

fn render_diagnostics(file: &str, diagnostics: &[Diagnostic]) -> String {
    let mut out = String::new();
    for (i, d) in diagnostics.iter().enumerate() {
        if i > 0 {
            out.push('\n');
        }
        let _ = write!(out, "{file}:{}:{}: {}", d.line, d.col, d.message);
    }
    out
}

/// Loads and validates a face file.
pub fn load(path: &Path) -> Result<Face, TfoError> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|error| TfoError::Io {
        file: file.clone(),
        error,
    })?;
    match String::from_utf8(bytes) {
        Ok(text) => parse(&text, &file),
        Err(e) => {
            let offset = e.utf8_error().valid_up_to();
            let text = String::from_utf8_lossy(&e.as_bytes()[..offset]).into_owned();
            let (line, col) = line_col(&text, offset);
            Err(TfoError::Invalid {
                file,
                diagnostics: vec![Diagnostic {
                    line,
                    col,
                    message: "the file is not UTF-8 text".into(),
                }],
            })
        }
    }
}

/// Parses and validates face file text; `file` names it in errors.
pub fn parse(text: &str, file: &str) -> Result<Face, TfoError> {
    parse_design(text, file).map(Face::new)
}

/// Like [`parse`], stopping before the rig is built.
pub fn parse_design(text: &str, file: &str) -> Result<Design, TfoError> {
    let invalid = |diagnostics| TfoError::Invalid {
        file: file.to_string(),
        diagnostics,
    };
    let raw: RawFile = toml::from_str(text).map_err(|e| {
        let at = e.span().map(|s| s.start).unwrap_or(0);
        let (line, col) = line_col(text, at);
        invalid(vec![Diagnostic {
            line,
            col,
            message: friendly_toml_message(e.message()),
        }])
    })?;
    let mut check = Check {
        problems: Vec::new(),
    };
    let design = check.design(&raw);
    if check.problems.is_empty() {
        // `design` is only None when a problem was recorded.
        if let Some(d) = design {
            return Ok(d);
        }
    }
    check.problems.sort_by_key(|(at, _)| *at);
    check.problems.dedup();
    Err(invalid(
        check
            .problems
            .into_iter()
            .map(|(at, message)| {
                let (line, col) = line_col(text, at);
                Diagnostic { line, col, message }
            })
            .collect(),
    ))
}

/// 1-based line and character column of byte `offset`.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map(|i| i + 1).unwrap_or(0);
    (line, before[line_start..].chars().count() + 1)
}

/// The toml crate's messages are good; a few serde phrasings are reworded.
fn friendly_toml_message(m: &str) -> String {
    let m = m.trim();
    if let Some(rest) = m.strip_prefix("missing field ") {
        return format!("missing {rest}: every face file needs it (see faces/README.md)");
    }
    m.to_string()
}

// ---------------------------------------------------------------------------
// Raw file structure.

type S<T> = Spanned<T>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    format: S<i64>,
    name: S<String>,
    canvas: S<RawXy>,
    camera: Option<S<f64>>,
    points: S<BTreeMap<S<String>, S<RawXy>>>,
    motors: S<BTreeMap<S<String>, S<RawMotor>>>,
    face: S<RawPolygon>,
    #[serde(default)]
    hole: Vec<S<RawHole>>,
    pupils: S<RawPupils>,
    #[serde(default)]
    free: Vec<S<RawPolygon>>,
    #[serde(default)]
    point_attached: Vec<S<RawPointPolygon>>,
    #[serde(default)]
    feature_attached: Vec<S<RawFeaturePolygon>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMotor {
    min: S<f64>,
    max: S<f64>,
    rest: Option<S<f64>>,
}

type RawVertices = S<Vec<S<RawXy>>>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPolygon {
    #[serde(default)]
    name: String,
    color: S<String>,
    vertices: RawVertices,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawHole {
    #[serde(default)]
    name: String,
    color: S<String>,
    feature: Option<S<String>>,
    follow: Option<S<String>>,
    vertices: RawVertices,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPupils {
    right: S<RawPupil>,
    left: S<RawPupil>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPupil {
    #[serde(default)]
    name: String,
    color: S<String>,
    eyeball: S<f64>,
    radius: Option<S<f64>>,
    vertices: Option<RawVertices>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPointPolygon {
    #[serde(default)]
    name: String,
    color: S<String>,
    motor: S<String>,
    min: RawVertices,
    max: RawVertices,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFeaturePolygon {
    #[serde(default)]
    name: String,
    color: S<String>,
    feature: S<String>,
    follow: Option<S<String>>,
    vertices: RawVertices,
}

/// `[x, y]`: exactly two numbers.
struct RawXy(f64, f64);

impl<'de> Deserialize<'de> for RawXy {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<RawXy, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawXy;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a pair of numbers [x, y]")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<RawXy, A::Error> {
                let msg = "expected a pair of numbers [x, y]";
                let x = seq
                    .next_element::<f64>()?
                    .ok_or_else(|| de::Error::custom(msg))?;
                let y = seq
                    .next_element::<f64>()?
                    .ok_or_else(|| de::Error::custom(msg))?;
                if seq.next_element::<de::IgnoredAny>()?.is_some() {
                    return Err(de::Error::custom(
                        "expected a pair of numbers [x, y], found more than two",
                    ));
                }
                Ok(RawXy(x, y))
            }
        }
        d.deserialize_seq(V)
    }
}

// ---------------------------------------------------------------------------
// Validation.

/// Collects problems as (byte offset, message) while converting.
struct Check {
    problems: Vec<(usize, String)>,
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

    fn follow(&mut self, s: &Option<S<String>>, default: Follow) -> Follow {
        let Some(s) = s else { return default };
        Follow::from_name(s.get_ref()).unwrap_or_else(|| {
            self.problem(
                span(s),
                format!(
                    "follow must be \"lines\" (keep the distance to the nearer line) or \
                     \"opening\" (keep the relative height between the lines), not {:?}",
                    s.get_ref()
                ),
            );
            default
        })
    }

    fn design(&mut self, raw: &RawFile) -> Option<Design> {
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
        let camera = match &raw.camera {
            Some(c) => {
                let v = self.number(c, "camera");
                if v <= canvas.length() {
                    self.problem(
                        span(c),
                        format!(
                            "camera distance {v} must be greater than the canvas diagonal ({}), \
                             or a turned head would pass the viewer",
                            canvas.length()
                        ),
                    );
                }
                v
            }
            None => default_camera(canvas),
        };

        let points = self.points(&raw.points);
        let motors = self.motors(&raw.motors, &raw.points, &points);
        if let Some(motors) = &motors {
            self.chain_order(&points, motors, &raw.points, &raw.motors);
        }

        let face = self.polygon(
            &raw.face.get_ref().name,
            &raw.face.get_ref().color,
            &raw.face.get_ref().vertices,
            "the face polygon",
        );
        let holes = raw
            .hole
            .iter()
            .enumerate()
            .map(|(i, h)| {
                let h = h.get_ref();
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
                Hole {
                    polygon: self.polygon(
                        &h.name,
                        &h.color,
                        &h.vertices,
                        &format!("hole {}", i + 1),
                    ),
                    feature,
                    follow: self.follow(&h.follow, Follow::Opening),
                }
            })
            .collect();
        let pupils = [
            self.pupil(&raw.pupils.get_ref().right, "the right pupil"),
            self.pupil(&raw.pupils.get_ref().left, "the left pupil"),
        ];
        let free = raw
            .free
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let p = p.get_ref();
                self.polygon(
                    &p.name,
                    &p.color,
                    &p.vertices,
                    &format!("free polygon {}", i + 1),
                )
            })
            .collect();
        let point_attached = raw
            .point_attached
            .iter()
            .enumerate()
            .map(|(i, p)| self.point_polygon(p.get_ref(), i))
            .collect::<Vec<_>>();
        let feature_attached = raw
            .feature_attached
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let p = p.get_ref();
                let feature = self.feature(&p.feature);
                let polygon = self.polygon(
                    &p.name,
                    &p.color,
                    &p.vertices,
                    &format!("feature-attached polygon {}", i + 1),
                );
                let follow = self.follow(&p.follow, Follow::Lines);
                feature.map(|feature| FeaturePolygon {
                    polygon,
                    feature,
                    follow,
                })
            })
            .collect::<Vec<_>>();

        Some(Design {
            name,
            canvas,
            camera,
            points: points?,
            motors: motors?,
            face,
            holes,
            pupils,
            free,
            point_attached: point_attached.into_iter().collect::<Option<Vec<_>>>()?,
            feature_attached: feature_attached.into_iter().collect::<Option<Vec<_>>>()?,
        })
    }

    fn points(
        &mut self,
        raw: &S<BTreeMap<S<String>, S<RawXy>>>,
    ) -> Option<[Vec2; ControlPoint::COUNT]> {
        let mut points = [None; ControlPoint::COUNT];
        for (key, value) in raw.get_ref() {
            match ControlPoint::from_code(key.get_ref()) {
                Some(p) => points[p.index()] = Some(self.xy(value, &format!("control point {p}"))),
                None => {
                    let known: Vec<&str> = ControlPoint::ALL.iter().map(|p| p.code()).collect();
                    self.problem(
                        span(key),
                        format!(
                            "unknown control point {:?}; the control points are {}",
                            key.get_ref(),
                            known.join(", ")
                        ),
                    );
                }
            }
        }
        let missing: Vec<&str> = ControlPoint::ALL
            .iter()
            .filter(|p| points[p.index()].is_none())
            .map(|p| p.code())
            .collect();
        if !missing.is_empty() {
            self.problem(
                span(raw),
                format!(
                    "[points] is missing control point(s) {}",
                    missing.join(", ")
                ),
            );
            return None;
        }
        Some(points.map(|p| p.unwrap_or_default()))
    }

    fn motors(
        &mut self,
        raw: &S<BTreeMap<S<String>, S<RawMotor>>>,
        raw_points: &S<BTreeMap<S<String>, S<RawXy>>>,
        points: &Option<[Vec2; ControlPoint::COUNT]>,
    ) -> Option<[MotorLimits; Motor::COUNT]> {
        let mut motors = [None; Motor::COUNT];
        for (key, value) in raw.get_ref() {
            // Exact codes only in files, so a file reads the same everywhere.
            let m = match Motor::parse_exact(key.get_ref()) {
                Ok(m) => m,
                Err(e) => {
                    self.problem(span(key), e.to_string());
                    continue;
                }
            };
            let v = value.get_ref();
            let min = self.number(&v.min, &format!("{m} min"));
            let max = self.number(&v.max, &format!("{m} max"));
            if min >= max {
                self.problem(
                    span(&v.min),
                    format!("motor {m}: min ({min}) must be less than max ({max})"),
                );
                continue;
            }
            let rest = match m.unit() {
                Unit::Percent => {
                    if let Some(r) = &v.rest {
                        self.problem(
                            span(r),
                            format!(
                                "motor {m} rests where control point {} is drawn; \
                                 give no rest here, move the point instead",
                                m.point()
                            ),
                        );
                    }
                    let Some(points) = points else { continue };
                    let p = points[m.point().index()];
                    let (at, axis) = match m.direction() {
                        Direction::Horizontal => (p.x, "x"),
                        Direction::Vertical => (p.y, "y"),
                    };
                    if at < min || at > max {
                        let point_span = raw_points
                            .get_ref()
                            .get(m.point().code())
                            .map(span)
                            .unwrap_or_else(|| span(value));
                        self.problem(
                            point_span,
                            format!(
                                "control point {} rests at {axis} = {at}, outside motor {m}'s range \
                                 {min} to {max}; move the point or widen the range",
                                m.point()
                            ),
                        );
                        continue;
                    }
                    (at - min) / (max - min) * 100.0
                }
                Unit::Degrees => {
                    if min < -MAX_DEGREES || max > MAX_DEGREES {
                        self.problem(
                            span(value),
                            format!(
                                "motor {m} may turn at most {MAX_DEGREES} degrees either way, \
                                 not {min} to {max}"
                            ),
                        );
                        continue;
                    }
                    let rest = match &v.rest {
                        Some(r) => self.number(r, &format!("{m} rest")),
                        None => 0.0,
                    };
                    if rest < min || rest > max {
                        let at = v.rest.as_ref().map(span).unwrap_or_else(|| span(value));
                        self.problem(
                            at,
                            format!("motor {m}: rest ({rest}) is outside its range {min} to {max}"),
                        );
                        continue;
                    }
                    rest
                }
            };
            motors[m.index()] = Some(MotorLimits { min, max, rest });
        }
        let missing: Vec<&str> = Motor::ALL
            .iter()
            .filter(|m| motors[m.index()].is_none() && !raw.get_ref().contains_key(m.code()))
            .map(|m| m.code())
            .collect();
        if !missing.is_empty() {
            self.problem(
                span(raw),
                format!("[motors] is missing motor(s) {}", missing.join(", ")),
            );
        }
        if motors.iter().any(|m| m.is_none()) {
            return None;
        }
        Some(motors.map(|m| {
            m.unwrap_or(MotorLimits {
                min: 0.0,
                max: 1.0,
                rest: 0.0,
            })
        }))
    }

    /// A feature's lines are drawn between its points left to right; a
    /// point that could pass its neighbour would fold them.
    fn chain_order(
        &mut self,
        points: &Option<[Vec2; ControlPoint::COUNT]>,
        motors: &[MotorLimits; Motor::COUNT],
        raw_points: &S<BTreeMap<S<String>, S<RawXy>>>,
        raw_motors: &S<BTreeMap<S<String>, S<RawMotor>>>,
    ) {
        let Some(points) = points else { return };
        let reach = |p: ControlPoint| match p.motor(Direction::Horizontal) {
            Some(m) if m.unit() == Unit::Percent => (motors[m.index()].min, motors[m.index()].max),
            _ => (points[p.index()].x, points[p.index()].x),
        };
        for f in Feature::ALL {
            for chain in f.chains() {
                let mut sorted = chain.to_vec();
                sorted.sort_by(|a, b| points[a.index()].x.total_cmp(&points[b.index()].x));
                for pair in sorted.windows(2) {
                    let (a, b) = (pair[0], pair[1]);
                    let (_, a_right) = reach(a);
                    let (b_left, _) = reach(b);
                    if a_right < b_left {
                        continue;
                    }
                    // Point at whichever of the two moves sideways, else at b.
                    let moving = [a, b]
                        .into_iter()
                        .find_map(|p| p.motor(Direction::Horizontal));
                    let at = match moving {
                        Some(m) => raw_motors.get_ref().get(m.code()).map(span),
                        None => raw_points.get_ref().get(b.code()).map(span),
                    }
                    .unwrap_or_else(|| span(raw_points));
                    self.problem(
                        at,
                        format!(
                            "{f}: control points {a} and {b} must stay apart left to right \
                             (the lines between them would fold), but {a} can reach x = {a_right} \
                             and {b} x = {b_left}"
                        ),
                    );
                }
            }
        }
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

    fn point_polygon(&mut self, p: &RawPointPolygon, i: usize) -> Option<PointPolygon> {
        let what = described(&format!("point-attached polygon {}", i + 1), &p.name);
        let motor = Motor::parse_exact(p.motor.get_ref());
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
        Some(PointPolygon {
            name: p.name.clone(),
            color: self.color(&p.color),
            motor: motor.ok()?,
            min,
            max,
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

// ---------------------------------------------------------------------------
// Saving.

/// The design as `.tfo` text.
pub fn save(d: &Design) -> String {
    let mut out = String::new();
    let o = &mut out;
    let _ = writeln!(
        o,
        "# ToonFace Object (.tfo), format {FORMAT}; see faces/README.md."
    );
    let _ = writeln!(o, "format = {FORMAT}");
    let _ = writeln!(o, "name = {}", quote(&d.name));
    let _ = writeln!(o, "canvas = {}", xy(d.canvas));
    let _ = writeln!(o, "camera = {}", num(d.camera));

    let _ = writeln!(
        o,
        "\n# Rest positions, face units: origin at the canvas centre, x right, y up."
    );
    let _ = writeln!(o, "[points]");
    for p in ControlPoint::ALL {
        let _ = writeln!(o, "{} = {}", p.code(), xy(d.point(p)));
    }

    let _ = writeln!(
        o,
        "\n# Percent motors: min and max are positions on the motor's axis."
    );
    let _ = writeln!(
        o,
        "# Degree motors (pupils, head): min, max and rest in degrees."
    );
    let _ = writeln!(o, "[motors]");
    for m in Motor::ALL {
        let l = d.limits(m);
        match m.unit() {
            Unit::Percent => {
                let _ = writeln!(
                    o,
                    "{} = {{ min = {}, max = {} }}",
                    m.code(),
                    num(l.min),
                    num(l.max)
                );
            }
            Unit::Degrees => {
                let _ = writeln!(
                    o,
                    "{} = {{ min = {}, max = {}, rest = {} }}",
                    m.code(),
                    num(l.min),
                    num(l.max),
                    num(l.rest)
                );
            }
        }
    }

    let _ = writeln!(o, "\n[face]");
    polygon_fields(o, &d.face.name, d.face.color);
    vertices(o, "vertices", &d.face.vertices);

    for h in &d.holes {
        let _ = writeln!(o, "\n[[hole]]");
        polygon_fields(o, &h.polygon.name, h.polygon.color);
        if let Some(f) = h.feature {
            let _ = writeln!(o, "feature = {}", quote(f.name()));
        }
        if h.follow != Follow::Opening {
            let _ = writeln!(o, "follow = {}", quote(h.follow.name()));
        }
        vertices(o, "vertices", &h.polygon.vertices);
    }

    for (side, p) in ["right", "left"].into_iter().zip(&d.pupils) {
        let _ = writeln!(o, "\n[pupils.{side}]");
        polygon_fields(o, &p.name, p.color);
        let _ = writeln!(o, "eyeball = {}", num(p.eyeball));
        match &p.shape {
            PupilShape::Circle { radius } => {
                let _ = writeln!(o, "radius = {}", num(*radius));
            }
            PupilShape::Polygon(vs) => vertices(o, "vertices", vs),
        }
    }

    for p in &d.free {
        let _ = writeln!(o, "\n[[free]]");
        polygon_fields(o, &p.name, p.color);
        vertices(o, "vertices", &p.vertices);
    }
    for p in &d.point_attached {
        let _ = writeln!(o, "\n[[point_attached]]");
        polygon_fields(o, &p.name, p.color);
        let _ = writeln!(o, "motor = {}", quote(p.motor.code()));
        vertices(o, "min", &p.min);
        vertices(o, "max", &p.max);
    }
    for p in &d.feature_attached {
        let _ = writeln!(o, "\n[[feature_attached]]");
        polygon_fields(o, &p.polygon.name, p.polygon.color);
        let _ = writeln!(o, "feature = {}", quote(p.feature.name()));
        if p.follow != Follow::Lines {
            let _ = writeln!(o, "follow = {}", quote(p.follow.name()));
        }
        vertices(o, "vertices", &p.polygon.vertices);
    }
    out
}

fn polygon_fields(o: &mut String, name: &str, color: Color) {
    if !name.is_empty() {
        let _ = writeln!(o, "name = {}", quote(name));
    }
    let _ = writeln!(o, "color = {}", quote(&color.to_hex()));
}

fn vertices(o: &mut String, key: &str, vs: &[Vec2]) {
    let _ = writeln!(o, "{key} = [");
    for row in vs.chunks(4) {
        let cells: Vec<String> = row.iter().map(|v| xy(*v)).collect();
        let _ = writeln!(o, "  {},", cells.join(", "));
    }
    let _ = writeln!(o, "]");
}

/// Rust's shortest round-trip form; integers print without a point, which
/// TOML reads back as the same number.
fn num(v: f32) -> String {
    format!("{v}")
}

fn xy(v: Vec2) -> String {
    format!("[{}, {}]", num(v.x), num(v.y))
}

/// A TOML basic string.
fn quote(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            c if c.is_control() => {
                let _ = write!(out, "\\u{:04X}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_col_counts_characters() {
        let t = "ab\ncdé\nf";
        assert_eq!(line_col(t, 0), (1, 1));
        assert_eq!(line_col(t, 3), (2, 1));
        assert_eq!(line_col(t, 8), (3, 1));
        assert_eq!(line_col(t, 7), (2, 4)); // inside é: snaps back
        assert_eq!(line_col(t, 999), (3, 2));
    }

    #[test]
    fn quoting_round_trips_through_toml() {
        for s in [
            "plain",
            "with \"quotes\"",
            "back\\slash",
            "tab\tnew\nline",
            "bell\u{7}",
            "é",
        ] {
            let doc = format!("v = {}", quote(s));
            let t: toml::Table = toml::from_str(&doc).expect("valid toml");
            assert_eq!(t["v"].as_str(), Some(s));
        }
    }

    #[test]
    fn numbers_round_trip_exactly() {
        // Shortest f32 text read back through f64 gives the same f32.
        let mut x: u32 = 0x1234_5678;
        for _ in 0..20_000 {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            let v = f32::from_bits(x);
            if !v.is_finite() {
                continue;
            }
            let back: f64 = num(v).parse().expect("number");
            assert_eq!((back as f32).to_bits(), v.to_bits(), "{v}");
        }
    }
}
