//! The face model (section 3.2): what a face is made of, as plain data.
//!
//! A [`Design`] is what a designer draws and what a `.tfo` file holds. A
//! [`Face`] is a design made ready to animate: its rig (how each animated
//! vertex follows the control points) is computed once, so posing is cheap.
//! This module owns no I/O beyond text; it must not import GPU, window,
//! terminal, socket or serial code.

pub mod curve;
pub mod facs;
pub mod rig;
pub mod scheme;
pub mod tfo;

use glam::Vec2;

pub use scheme::{ControlPoint, Direction, Feature, Motor, Part, Unit};

use rig::Rig;

/// An sRGB color with straight (not premultiplied) alpha.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Color {
    pub r: u8,
    pub g: u8,
    pub b: u8,
    pub a: u8,
}

impl Color {
    pub const fn rgb(r: u8, g: u8, b: u8) -> Color {
        Color { r, g, b, a: 255 }
    }

    /// Parses `#rrggbb` or `#rrggbbaa` (the `#` is optional).
    pub fn parse(text: &str) -> Option<Color> {
        let hex = text.strip_prefix('#').unwrap_or(text);
        if !(hex.len() == 6 || hex.len() == 8) || !hex.bytes().all(|b| b.is_ascii_hexdigit()) {
            return None;
        }
        let byte = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).ok();
        Some(Color {
            r: byte(0)?,
            g: byte(2)?,
            b: byte(4)?,
            a: if hex.len() == 8 { byte(6)? } else { 255 },
        })
    }

    /// `#rrggbb` when opaque, `#rrggbbaa` otherwise.
    pub fn to_hex(self) -> String {
        if self.a == 255 {
            format!("#{:02x}{:02x}{:02x}", self.r, self.g, self.b)
        } else {
            format!("#{:02x}{:02x}{:02x}{:02x}", self.r, self.g, self.b, self.a)
        }
    }
}

/// A filled polygon: any number (at least 3) of vertices, concave allowed,
/// in face units (origin at the canvas centre, x right, y up).
#[derive(Debug, Clone, PartialEq)]
pub struct Polygon {
    /// Optional, for people: shown by `pose` and in errors.
    pub name: String,
    pub color: Color,
    pub vertices: Vec<Vec2>,
    /// Secondary motion: free, feature- and point-attached polygons may
    /// lag behind the head and their feature and settle ([`Sway`]).
    pub sway: Option<Sway>,
    /// The outline as the Editor's designer drew it, with curves; the
    /// vertices are it flattened ([`Design::flatten_curves`]), and they are
    /// all a `.tfo` and the Animator see. `None`: the vertices are drawn.
    pub curve: Option<crate::face::curve::Curve>,
}

/// A part that sways: a damped spring between where the rig puts the
/// polygon and where it is drawn. The head's turn and nod and, for an
/// attached polygon, its feature's movement pull it along; it lags,
/// overshoots and settles. Its end nearest the head's centre
/// ([`Sway::anchor`]) stays put and its far end swings the most.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sway {
    /// The spring's stiffness per unit mass, in 1/s²: it swings
    /// `√stiffness / 2π` times a second (150: about twice).
    pub stiffness: f32,
    /// The damping ratio: 0 swings for ever, 1 settles without overshoot.
    pub damping: f32,
    /// How far, in face units, its far end may lag.
    pub limit: f32,
    /// Where it hangs from, in face units; `None`: its vertex nearest the
    /// head's centre (control point H).
    pub anchor: Option<Vec2>,
}

impl Sway {
    /// Stiffness beyond this swings faster than a loop can show.
    pub const MAX_STIFFNESS: f32 = 2000.0;
}

/// Which parts beyond the paper's seven features a face has.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Parts {
    pub nose: bool,
    pub ears: bool,
}

impl Parts {
    pub fn has(&self, p: Part) -> bool {
        match p {
            Part::Paper => true,
            Part::Nose => self.nose,
            Part::Ears => self.ears,
        }
    }

    pub fn set(&mut self, p: Part, on: bool) {
        match p {
            Part::Paper => {}
            Part::Nose => self.nose = on,
            Part::Ears => self.ears = on,
        }
    }
}

/// An inside of an eye or the mouth. Holes are drawn first and cut
/// themselves out of the face polygon. A hole bound to a feature reshapes
/// with it, so a closed eye leaves a hole of zero area.
#[derive(Debug, Clone, PartialEq)]
pub struct Hole {
    pub polygon: Polygon,
    pub feature: Option<Feature>,
    /// How its vertices follow the feature; [`Follow::Opening`] by default.
    pub follow: Follow,
}

/// How the vertices of a polygon bound to an eye or the mouth (which have
/// an upper and a lower line) follow them. Brows and pupils have one line or
/// point, so both rules are the same there.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, strum::IntoStaticStr, strum::EnumString)]
#[strum(serialize_all = "snake_case")]
pub enum Follow {
    /// The paper's rule: each vertex keeps its vertical distance to the
    /// nearer line; vertices between the lines keep their relative height
    /// between them, so nothing crosses a line. For lips, lids, lashes.
    Lines,
    /// Every vertex keeps its relative height between the upper and the lower
    /// line, even slightly outside them, so when the lines meet the polygon
    /// collapses to zero area. For the insides of eyes and mouths.
    Opening,
    /// Every vertex keeps its relative height within the polygon itself
    /// (between its own bottom and top edge where the vertex is), and moves
    /// by that blend of the two lines' movements: the top edge goes with
    /// the upper line, the bottom edge with the lower one. For drawn mouths
    /// (a curved stroke of a smile opens as a lens), where the lines can
    /// only roughly follow the shape.
    Span,
}

impl Follow {
    /// Its name in files, scripts and on the wire.
    pub fn name(self) -> &'static str {
        self.into()
    }

    pub fn from_name(name: &str) -> Option<Follow> {
        name.parse().ok()
    }
}

/// What a feature's control points are joined by.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Default, strum::IntoStaticStr, strum::EnumString,
)]
#[strum(serialize_all = "snake_case")]
pub enum Lines {
    /// The paper's: straight lines from point to point.
    #[default]
    Straight,
    /// A smooth curve through each chain of three points (a round mouth, an
    /// arched brow); the vertices follow it as they follow a line.
    Curve,
}

impl Lines {
    pub const ALL: [Lines; 2] = [Lines::Straight, Lines::Curve];

    /// Its name in files, scripts and on the wire.
    pub fn name(self) -> &'static str {
        self.into()
    }

    pub fn from_name(name: &str) -> Option<Lines> {
        name.parse().ok()
    }
}

/// How a feature is drawn beyond its polygons: its lines, and the line a
/// closed hole of it shows (a shut mouth, a shut eye's lid).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FeatureStyle {
    pub lines: Lines,
    /// The closed line's colour; `None`: the colour of the feature's first
    /// hole.
    pub line_color: Option<Color>,
    /// The closed line's width in face units; `None`: the feature's default
    /// (the mouth: [`Design::default_line_width`], others none). 0: none.
    pub line_width: Option<f32>,
}

/// Where a polygon drawn over the face may show.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, strum::IntoStaticStr, strum::EnumString)]
#[strum(serialize_all = "snake_case")]
pub enum Clip {
    /// Only inside the holes (teeth and a tongue in the mouth, a highlight
    /// in an eye).
    Hole,
    /// Anywhere on the face, never past its outline (a tongue sticking out).
    Face,
    /// Anywhere (lips, lashes, brows).
    None,
}

impl Clip {
    pub const ALL: [Clip; 3] = [Clip::Hole, Clip::Face, Clip::None];

    /// Its name in files, scripts and on the wire.
    pub fn name(self) -> &'static str {
        self.into()
    }

    pub fn from_name(name: &str) -> Option<Clip> {
        name.parse().ok()
    }
}

/// The shape of a pupil, at its rest position.
#[derive(Debug, Clone, PartialEq)]
pub enum PupilShape {
    /// A disc of this radius around the pupil's control point.
    Circle { radius: f32 },
    /// A polygon, in face units, that moves rigidly with the control point.
    Polygon(Vec<Vec2>),
}

/// A pupil. Its two motors turn it in degrees on an eyeball of radius
/// `eyeball`: looking θ to the side moves it `eyeball · sin θ`.
#[derive(Debug, Clone, PartialEq)]
pub struct Pupil {
    pub name: String,
    pub color: Color,
    pub shape: PupilShape,
    pub eyeball: f32,
}

/// A polygon reshaped by the lines between one feature's control points.
#[derive(Debug, Clone, PartialEq)]
pub struct FeaturePolygon {
    pub polygon: Polygon,
    pub feature: Feature,
    /// [`Follow::Lines`] by default.
    pub follow: Follow,
    /// Where it may show; `None` (the default): in the holes when it lies
    /// in one of its feature's holes at rest, else anywhere
    /// ([`Design::clip`]).
    pub clip: Option<Clip>,
    /// Drawn behind the face with the free polygons behind it (an ear),
    /// rather than last, over everything.
    pub behind: bool,
}

/// A polygon with two states, interpolated by one motor's position `P`:
/// `min` at `P = 0`, `max` at `P = 1` (same vertex count).
#[derive(Debug, Clone, PartialEq)]
pub struct PointPolygon {
    pub name: String,
    pub color: Color,
    pub motor: Motor,
    pub min: Vec<Vec2>,
    pub max: Vec<Vec2>,
    /// Secondary motion ([`Sway`]).
    pub sway: Option<Sway>,
    /// Where it may show; `None` (the default): in the holes when it moves
    /// with a mouth motor and lies in the mouth at rest (a tongue), else
    /// anywhere ([`Design::point_clip`]).
    pub clip: Option<Clip>,
}

/// How far a motor may move, and where it rests.
///
/// For percent motors `min` and `max` are positions on the motor's axis in
/// face units (`min < max`), and `rest` is in percent: where the control
/// point is drawn. For degree motors all three are in degrees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorLimits {
    pub min: f32,
    pub max: f32,
    pub rest: f32,
}

/// Everything a designer decides about a face.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    pub name: String,
    /// Width and height of the drawing area in face units, centred on the
    /// origin; `render` and `pose` fit it into the image.
    pub canvas: Vec2,
    /// How far the viewer is from the face plane, in face units; sets how
    /// strong the perspective of a head turn is.
    pub camera: f32,
    /// The parts beyond the paper's seven features it has: a nose, ears.
    /// The points and motors of a part it lacks are unused (zero).
    pub parts: Parts,
    /// Rest positions, indexed by [`ControlPoint::index`].
    pub points: [Vec2; ControlPoint::COUNT],
    /// Indexed by [`Motor::index`].
    pub motors: [MotorLimits; Motor::COUNT],
    pub face: Polygon,
    pub holes: Vec<Hole>,
    /// Right then left.
    pub pupils: [Pupil; 2],
    /// Free polygons in drawing order; the first [`Design::behind`] of them
    /// are drawn behind the face (before the holes, so the holes still cut
    /// through), the rest over it.
    pub free: Vec<Polygon>,
    /// How many of the free polygons, from the first, are behind the face.
    pub behind: usize,
    pub point_attached: Vec<PointPolygon>,
    pub feature_attached: Vec<FeaturePolygon>,
    /// Action units and expressions: the scheme's defaults with what the
    /// face file changes.
    pub facs: facs::Facs,
    /// Mouth shapes of speech the face file sets itself, by viseme letter
    /// (`A`-`H`, `X`): offsets from rest of the mouth motors, in percent.
    pub visemes: std::collections::BTreeMap<char, Vec<(Motor, f32)>>,
    /// Indexed by [`Feature::index`].
    pub styles: [FeatureStyle; Feature::COUNT],
}

impl Design {
    pub fn style(&self, f: Feature) -> FeatureStyle {
        self.styles[f.index()]
    }

    /// The closed line's default width for a mouth: 1/200 of the canvas
    /// height (4 units on an 800-unit canvas: 2 px at 400 px, 5 px at
    /// 1080p).
    pub fn default_line_width(&self) -> f32 {
        self.canvas.y.abs() / 200.0
    }

    /// The line feature `f`'s holes show as they close, when it has one:
    /// its colour and width in face units.
    pub fn closed_line(&self, f: Feature) -> Option<(Color, f32)> {
        let style = self.style(f);
        let width = style.line_width.unwrap_or(if f == Feature::Mouth {
            self.default_line_width()
        } else {
            0.0
        });
        if !(width > 0.0 && width.is_finite()) {
            return None;
        }
        let hole = self.holes.iter().find(|h| h.feature == Some(f))?;
        Some((style.line_color.unwrap_or(hole.polygon.color), width))
    }

    /// Where feature-attached polygon `i` may show: its own setting, or in
    /// the holes when it follows the mouth and lies in the mouth at rest
    /// (teeth, a tongue; not lips, which lie across its edge). Eyes are left
    /// alone: lids and lashes drawn over an eye must still show when it
    /// shuts.
    pub fn clip(&self, i: usize) -> Clip {
        let Some(p) = self.feature_attached.get(i) else {
            return Clip::None;
        };
        p.clip.unwrap_or_else(|| {
            let vs = p.polygon.vertices.iter().copied();
            self.in_the_mouth(p.feature == Feature::Mouth, vs)
        })
    }

    /// Where point-attached polygon `i` may show: its own setting, or in the
    /// holes when a mouth motor moves it and it lies in the mouth at rest.
    pub fn point_clip(&self, i: usize) -> Clip {
        let Some(p) = self.point_attached.get(i) else {
            return Clip::None;
        };
        let mouth = matches!(
            p.motor,
            Motor::Mb | Motor::Mrh | Motor::Mrv | Motor::Mlh | Motor::Mlv
        );
        let rest = self.limits(p.motor).rest / 100.0;
        let at_rest = p.min.iter().zip(&p.max).map(|(a, b)| a.lerp(*b, rest));
        p.clip.unwrap_or_else(|| self.in_the_mouth(mouth, at_rest))
    }

    /// [`Clip::Hole`] for a polygon of the mouth with nine in ten of its
    /// vertices in a mouth hole (between the hole's lowest and highest
    /// points above and below it).
    fn in_the_mouth(&self, of_the_mouth: bool, vs: impl Iterator<Item = Vec2>) -> Clip {
        if !of_the_mouth {
            return Clip::None;
        }
        let (mut n, mut inside) = (0usize, 0usize);
        for v in vs {
            n += 1;
            inside += self.holes.iter().any(|h| {
                h.feature == Some(Feature::Mouth)
                    && rig::vertical_span(&h.polygon.vertices, v.x)
                        .is_some_and(|(lo, hi)| (lo..=hi).contains(&v.y))
            }) as usize;
        }
        if n > 0 && inside * 10 >= n * 9 {
            Clip::Hole
        } else {
            Clip::None
        }
    }
    pub fn point(&self, p: ControlPoint) -> Vec2 {
        self.points[p.index()]
    }

    /// Whether the face has this part (the paper's features it always has).
    /// Every polygon drawn as a curve, flattened into its vertices at the
    /// face's tolerance ([`crate::face::curve::tolerance`]).
    pub fn flatten_curves(&mut self) {
        let tol = crate::face::curve::tolerance(self.canvas);
        let polygons = std::iter::once(&mut self.face)
            .chain(self.holes.iter_mut().map(|h| &mut h.polygon))
            .chain(self.free.iter_mut())
            .chain(self.feature_attached.iter_mut().map(|p| &mut p.polygon));
        for p in polygons {
            if let Some(c) = &p.curve {
                p.vertices = c.flatten(tol);
            }
        }
    }

    pub fn has(&self, p: Part) -> bool {
        self.parts.has(p)
    }

    /// Whether the face has the feature, point or motor.
    pub fn has_feature(&self, f: Feature) -> bool {
        self.has(f.part())
    }

    pub fn has_point(&self, p: ControlPoint) -> bool {
        self.has(p.part())
    }

    pub fn has_motor(&self, m: Motor) -> bool {
        self.has(m.part())
    }

    /// The motors this face has, in [`Motor::ALL`]'s order: the paper's 21,
    /// then its nose's and ears' if it has them.
    pub fn motor_list(&self) -> impl Iterator<Item = Motor> + '_ {
        Motor::ALL.into_iter().filter(|m| self.has_motor(*m))
    }

    /// Whether any of its polygons sways.
    pub fn sways(&self) -> bool {
        self.free.iter().any(|p| p.sway.is_some())
            || self.point_attached.iter().any(|p| p.sway.is_some())
            || self
                .feature_attached
                .iter()
                .any(|p| p.polygon.sway.is_some())
    }

    /// The features this face has.
    pub fn feature_list(&self) -> impl Iterator<Item = Feature> + '_ {
        Feature::ALL.into_iter().filter(|f| self.has_feature(*f))
    }

    /// The motor named by a record, or why this face cannot move it.
    pub fn own_motor(&self, m: Motor) -> Result<Motor, String> {
        if self.has_motor(m) {
            return Ok(m);
        }
        Err(format!(
            "motor {m} ({}) moves the {} and this face has none; its motors are {}",
            m.description(),
            m.part().name(),
            self.motor_list()
                .map(Motor::code)
                .collect::<Vec<_>>()
                .join(", ")
        ))
    }

    pub fn limits(&self, m: Motor) -> MotorLimits {
        self.motors[m.index()]
    }

    /// Where percent motor `m`'s control point rests on its axis.
    pub fn rest_on_axis(&self, m: Motor) -> f32 {
        let p = self.point(m.point());
        match m.direction() {
            Direction::Horizontal => p.x,
            Direction::Vertical => p.y,
        }
    }

    /// Sets percent motor `m`'s range from `below` under where its point
    /// rests to `above` over it; its rest in percent follows as the face
    /// file's reader works it out, so a saved face reads back the same.
    pub fn set_range_around(&mut self, m: Motor, below: f32, above: f32) {
        let at = self.rest_on_axis(m);
        let (min, max) = (at - below, at + above);
        let rest = (at - min) / (max - min) * 100.0;
        self.motors[m.index()] = MotorLimits { min, max, rest };
    }

    /// The range a motor is commanded in: `0..=100` for percent motors,
    /// the limits in degrees otherwise.
    pub fn command_range(&self, m: Motor) -> (f32, f32) {
        match m.unit() {
            Unit::Percent => (0.0, 100.0),
            Unit::Degrees => (self.limits(m).min, self.limits(m).max),
        }
    }

    pub fn pupil(&self, f: Feature) -> Option<&Pupil> {
        match f {
            Feature::PupilRight => Some(&self.pupils[0]),
            Feature::PupilLeft => Some(&self.pupils[1]),
            _ => None,
        }
    }

    /// Polygon counts by kind, face polygon included, pupils counted as two.
    pub fn counts(&self) -> [(PolygonKind, usize); 6] {
        use PolygonKind as K;
        [
            (K::Hole, self.holes.len()),
            (K::Pupil, 2),
            (K::Face, 1),
            (K::Free, self.free.len()),
            (K::PointAttached, self.point_attached.len()),
            (K::FeatureAttached, self.feature_attached.len()),
        ]
    }
}

/// The kinds of polygon, in the paper's drawing order (section 3.2).
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Hash,
    PartialOrd,
    Ord,
    strum::IntoStaticStr,
    strum::EnumString,
)]
#[strum(serialize_all = "snake_case")]
pub enum PolygonKind {
    Hole,
    Pupil,
    Face,
    /// Not designed but derived: the line a feature's hole shows as it
    /// closes (a shut mouth), drawn over the face right after it. Its index
    /// is the hole's.
    ClosedLine,
    Free,
    PointAttached,
    FeatureAttached,
}

impl PolygonKind {
    pub const ALL: [PolygonKind; 7] = [
        PolygonKind::Hole,
        PolygonKind::Pupil,
        PolygonKind::Face,
        PolygonKind::ClosedLine,
        PolygonKind::Free,
        PolygonKind::PointAttached,
        PolygonKind::FeatureAttached,
    ];

    /// Its name in files, scripts and on the wire.
    pub fn name(self) -> &'static str {
        self.into()
    }
}

/// The position of every motor, in the motor's own units (percent or
/// degrees), indexed by [`Motor::index`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MotorState {
    values: [f32; Motor::COUNT],
}

impl MotorState {
    pub fn get(&self, m: Motor) -> f32 {
        self.values[m.index()]
    }

    pub fn set(&mut self, m: Motor, value: f32) {
        self.values[m.index()] = value;
    }

    pub fn values(&self) -> &[f32; Motor::COUNT] {
        &self.values
    }
}

/// A design ready to animate. Build one with [`Face::new`] or load one with
/// [`tfo::load`].
#[derive(Debug, Clone)]
pub struct Face {
    design: Design,
    rig: Rig,
}

impl PartialEq for Face {
    fn eq(&self, other: &Face) -> bool {
        // The rig is derived from the design, so the design decides.
        self.design == other.design
    }
}

/// The embedded default face (`faces/default.tfo`), so the binary runs with
/// no file given.
pub const DEFAULT_TFO: &str = include_str!("../../../../faces/default.tfo");

impl Face {
    /// Prepares a design for animation. The design should have passed the
    /// `.tfo` validation; posing never panics even if it has not.
    pub fn new(design: Design) -> Face {
        let rig = Rig::new(&design);
        Face { design, rig }
    }

    /// The embedded default face.
    pub fn default_face() -> Face {
        // The embedded file is checked by the test suite; if it were ever
        // broken the program could not do anything useful.
        tfo::parse(DEFAULT_TFO, "faces/default.tfo")
            .unwrap_or_else(|e| panic!("the embedded default face is invalid:\n{e}"))
    }

    pub fn design(&self) -> &Design {
        &self.design
    }

    pub fn name(&self) -> &str {
        &self.design.name
    }

    /// The rig: where the drawing's control points sit and how features move.
    pub fn rig(&self) -> &Rig {
        &self.rig
    }

    /// Every motor at its rest value.
    pub fn rest(&self) -> MotorState {
        let mut m = MotorState::default();
        for motor in Motor::ALL {
            m.set(motor, self.design.limits(motor).rest);
        }
        m
    }

    /// The value a pose uses for `motor`: held within its range, NaN read
    /// as rest.
    pub fn value(&self, motor: Motor, motors: &MotorState) -> f32 {
        let v = motors.get(motor);
        if v.is_nan() {
            return self.design.limits(motor).rest;
        }
        let (lo, hi) = self.design.command_range(motor);
        v.clamp(lo, hi)
    }

    /// A motor's value as `P` in `[0, 1]` between its min and max.
    pub fn p(&self, motor: Motor, value: f32) -> f32 {
        let (lo, hi) = self.design.command_range(motor);
        let p = (value - lo) / (hi - lo);
        if p.is_finite() {
            p.clamp(0.0, 1.0)
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colors_parse_and_print() {
        assert_eq!(Color::parse("#ff8000"), Some(Color::rgb(255, 128, 0)));
        assert_eq!(
            Color::parse("ff800080"),
            Some(Color {
                r: 255,
                g: 128,
                b: 0,
                a: 128
            })
        );
        assert_eq!(Color::parse("#ff80"), None);
        assert_eq!(Color::parse("#gg8000"), None);
        assert_eq!(Color::parse("#ff800é"), None);
        assert_eq!(Color::rgb(1, 2, 3).to_hex(), "#010203");
    }
}
