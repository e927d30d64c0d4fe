//! Every change the Editor makes is an [`Action`]: a name and arguments,
//! one line of text. [`Action::parse`] reads a line and `Display` writes the
//! same line back, so the GUI, `--apply` scripts and the undo history speak
//! the same language. [`ACTIONS`](super::table::ACTIONS), declared once in
//! `table`, names each, with its arguments, its help and its reader.

use std::fmt;

use glam::Vec2;

use crate::face::{Color, ControlPoint, Feature, Lines, Motor, Part, Sway};
use crate::import::Rigging;

/// The pupils' shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq, strum::IntoStaticStr, strum::EnumString)]
#[strum(serialize_all = "snake_case")]
pub enum PupilKind {
    Circle,
    Polygon,
}

impl PupilKind {
    /// The word for it in actions.
    /// Its name in files, scripts and on the wire.
    pub fn name(self) -> &'static str {
        self.into()
    }
}

/// A pupil, by the face's own side.
#[derive(Debug, Clone, Copy, PartialEq, Eq, strum::IntoStaticStr, strum::EnumString)]
#[strum(serialize_all = "snake_case")]
pub enum Side {
    Right,
    Left,
}

impl Side {
    /// Its name in files, scripts and on the wire.
    pub fn name(self) -> &'static str {
        self.into()
    }

    /// Its index in the design's pupils (right, then left).
    pub fn index(self) -> usize {
        self as usize
    }
}

/// What a polygon is in the rig; `set-role` makes any polygon (but the
/// face's own and the pupils) any of these.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Role {
    /// Drawn as it is; it moves with the head alone.
    Free,
    /// Cut out of the face: it follows an eye or the mouth, or nothing.
    Hole(Option<Feature>),
    /// Reshaped by a feature's lines (lips, teeth, a highlight on a pupil).
    Follows(Feature),
    /// The feature itself: the feature's control points and ranges fitted
    /// to this shape. An eye or the mouth is its hole; a brow, the nose or
    /// an ear follows its lines; a pupil becomes the pupil's shape.
    Is(Feature),
    /// Two states, interpolated by one motor (a lid, a lash): both start as
    /// the shape moved as far as the motor moves its point.
    Motor(Motor),
}

impl Role {
    /// Its words in an action line.
    pub fn words(self) -> Vec<String> {
        match self {
            Role::Free => vec!["free".into()],
            Role::Hole(f) => vec!["hole".into(), f.map_or("none", |f| f.name()).into()],
            Role::Follows(f) => vec!["follows".into(), f.name().into()],
            Role::Is(f) => vec![f.name().into()],
            Role::Motor(m) => vec!["motor".into(), m.code().into()],
        }
    }

    /// Reads the words after the polygon.
    pub fn parse(w: &[String]) -> Result<Role, String> {
        let feature = |w: &str| {
            Feature::from_name(w).ok_or_else(|| {
                format!(
                    "expected a feature (mouth, eye_right, eye_left, pupil_right, pupil_left, \
                     brow_right, brow_left, nose, ear_right, ear_left), found {w:?}"
                )
            })
        };
        let word = |i: usize| w.get(i).map(String::as_str);
        let role = match (word(0), word(1)) {
            (Some("free"), None) => Role::Free,
            (Some("hole"), None | Some("none")) => Role::Hole(None),
            (Some("hole"), Some(f)) => Role::Hole(Some(feature(f)?)),
            (Some("follows"), Some(f)) => Role::Follows(feature(f)?),
            (Some("motor"), Some(m)) => Role::Motor(Motor::parse(m).map_err(|e| e.to_string())?),
            (Some(f), None) if Feature::from_name(f).is_some() => Role::Is(feature(f)?),
            _ => {
                return Err(format!(
                    "expected a role: free, hole [FEATURE|none], follows FEATURE, motor MOTOR, \
                     or a feature to be (mouth, eye_right, pupil_left, brow_right, nose, ear_left, ...), found {:?}",
                    w.join(" ")
                ));
            }
        };
        let fits = w.len() == role.words().len() || (role == Role::Hole(None) && w.len() == 1);
        if !fits {
            return Err(format!("too many words for a role: {:?}", w.join(" ")));
        }
        Ok(role)
    }
}

/// One change to the document (or a step through its history).
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    NewFreePolygon {
        name: String,
        color: Color,
        vertices: Vec<Vec2>,
    },
    /// A hole that follows an eye or the mouth, or none.
    NewHole {
        name: String,
        feature: Option<Feature>,
        color: Color,
        vertices: Vec<Vec2>,
    },
    NewFeaturePolygon {
        name: String,
        feature: Feature,
        color: Color,
        vertices: Vec<Vec2>,
    },
    NewPointPolygon {
        name: String,
        motor: Motor,
        color: Color,
        vertices: Vec<Vec2>,
    },
    DeletePolygon {
        polygon: String,
    },
    DuplicatePolygon {
        polygon: String,
        name: String,
    },
    MovePoint {
        polygon: String,
        index: usize,
        to: Vec2,
    },
    InsertPoint {
        polygon: String,
        index: usize,
        at: Vec2,
    },
    DeletePoint {
        polygon: String,
        index: usize,
    },
    /// Removes several vertices of one polygon at once.
    DeletePoints {
        polygon: String,
        indices: Vec<usize>,
    },
    MovePolygon {
        polygon: String,
        by: Vec2,
    },
    SetColor {
        polygon: String,
        color: Color,
    },
    SwapOrder {
        a: String,
        b: String,
    },
    /// Moves a control point at rest and, unless `rig_only`, the drawing it
    /// governs (its feature's polygons, as the interpolation moves them).
    MoveControlPoint {
        point: ControlPoint,
        by: Vec2,
        rig_only: bool,
    },
    /// Moves some vertices of one polygon together.
    MovePoints {
        polygon: String,
        by: Vec2,
        indices: Vec<usize>,
    },
    /// Scales a polygon about the mean of its vertices.
    ScalePolygon {
        polygon: String,
        factor: Vec2,
    },
    /// Turns a polygon about the mean of its vertices (counter-clockwise).
    RotatePolygon {
        polygon: String,
        degrees: f32,
    },
    RenamePolygon {
        polygon: String,
        name: String,
    },
    /// A free polygon behind the face or over it.
    SetLayer {
        polygon: String,
        behind: bool,
    },
    /// What the polygon is in the rig ([`Role`]).
    SetRole {
        polygon: String,
        role: Role,
    },
    /// Makes a point of a polygon's outline (or all) smooth, with handles
    /// along its neighbours, or a corner: the outline becomes a curve.
    SetKnot {
        polygon: String,
        index: Option<usize>,
        smooth: bool,
    },
    /// One handle of a curve's point, relative to the point (`after`:
    /// toward the next point).
    SetHandle {
        polygon: String,
        index: usize,
        after: bool,
        to: Vec2,
    },
    /// Bends the edge from point `edge` to the next so that its middle
    /// passes through `through`.
    Bend {
        polygon: String,
        edge: usize,
        through: Vec2,
    },
    /// What joins a feature's control points: straight lines or a curve.
    SetLines {
        feature: Feature,
        lines: Lines,
    },
    /// The face's own mouth shape for a viseme (letter `A`-`H` or `X`):
    /// offsets from rest of mouth motors; none: back to the default shape.
    SetViseme {
        viseme: char,
        offsets: Vec<(Motor, f32)>,
    },
    /// The face's own offsets for an action unit (at full intensity, in
    /// each motor's units); none: back to the scheme's.
    SetUnit {
        unit: u8,
        offsets: Vec<(Motor, f32)>,
    },
    SetRange {
        motor: Motor,
        min: f32,
        max: f32,
    },
    /// Gives the face a nose or ears (their points placed by its eyes,
    /// mouth and outline, ranges to match, and a shape to start from), or
    /// takes them away.
    SetPart {
        part: Part,
        on: bool,
    },
    /// A polygon's secondary motion; `None`: it no longer sways.
    SetSway {
        polygon: String,
        sway: Option<Sway>,
    },
    /// The pupils' shape: both, or one side when they are not mirrored.
    Pupils(PupilKind, Option<Side>),
    PupilSize(f32, Option<Side>),
    MirrorPupils(bool),
    /// Symmetric editing: control points and ranges edited on one side are
    /// edited, mirrored, on the other.
    Symmetric(bool),
    Mirror {
        a: String,
        b: String,
    },
    Unmirror {
        polygon: String,
    },
    Sketch {
        path: String,
    },
    MoveSketch {
        by: Vec2,
    },
    ScaleSketch {
        factor: f32,
    },
    SketchOpacity {
        opacity: f32,
    },
    RemoveSketch,
    /// The sketch under the face (else over it, at its opacity).
    SketchUnder(bool),
    Rename {
        name: String,
    },
    /// A face from an SVG drawing, replacing the design.
    ImportSvg {
        path: String,
        rigging: Rigging,
    },
    Undo,
    Redo,
}

impl Action {
    fn args(&self) -> Vec<String> {
        let p = |v: &Vec2| format!("{},{}", v.x, v.y);
        let c = |c: &Color| c.to_hex().trim_start_matches('#').to_string();
        let q = |s: &str| quoted(s);
        let with_points = |mut head: Vec<String>, vs: &[Vec2]| {
            head.extend(vs.iter().map(p));
            head
        };
        match self {
            Action::NewFreePolygon {
                name,
                color,
                vertices,
            } => with_points(vec![q(name), c(color)], vertices),
            Action::NewHole {
                name,
                feature,
                color,
                vertices,
            } => with_points(
                vec![
                    q(name),
                    feature.map_or("none", |f| f.name()).into(),
                    c(color),
                ],
                vertices,
            ),
            Action::NewFeaturePolygon {
                name,
                feature,
                color,
                vertices,
            } => with_points(vec![q(name), feature.name().into(), c(color)], vertices),
            Action::NewPointPolygon {
                name,
                motor,
                color,
                vertices,
            } => with_points(vec![q(name), motor.code().into(), c(color)], vertices),
            Action::DeletePolygon { polygon } | Action::Unmirror { polygon } => vec![q(polygon)],
            Action::DuplicatePolygon { polygon, name } => vec![q(polygon), q(name)],
            Action::MovePoint {
                polygon,
                index,
                to: v,
            }
            | Action::InsertPoint {
                polygon,
                index,
                at: v,
            } => {
                vec![q(polygon), index.to_string(), p(v)]
            }
            Action::DeletePoint { polygon, index } => vec![q(polygon), index.to_string()],
            Action::DeletePoints { polygon, indices } => std::iter::once(q(polygon))
                .chain(indices.iter().map(|i| i.to_string()))
                .collect(),
            Action::MovePolygon { polygon, by } => vec![q(polygon), p(by)],
            Action::SetColor { polygon, color } => vec![q(polygon), c(color)],
            Action::SwapOrder { a, b } | Action::Mirror { a, b } => vec![q(a), q(b)],
            other => other.more_args(),
        }
    }

    /// The arguments of the actions on control points, transforms, ranges,
    /// pupils, the sketch and the name.
    fn more_args(&self) -> Vec<String> {
        let p = |v: &Vec2| format!("{},{}", v.x, v.y);
        let q = |s: &str| quoted(s);
        match self {
            Action::MoveControlPoint {
                point,
                by,
                rig_only,
            } => std::iter::once(point.code().to_string())
                .chain([p(by)])
                .chain(rig_only.then(|| "rig".to_string()))
                .collect(),
            Action::MovePoints {
                polygon,
                by,
                indices,
            } => std::iter::once(q(polygon))
                .chain([p(by)])
                .chain(indices.iter().map(|i| i.to_string()))
                .collect(),
            Action::ScalePolygon { polygon, factor } => {
                let f = if factor.x == factor.y {
                    factor.x.to_string()
                } else {
                    p(factor)
                };
                vec![q(polygon), f]
            }
            Action::RotatePolygon { polygon, degrees } => vec![q(polygon), degrees.to_string()],
            Action::RenamePolygon { polygon, name } => vec![q(polygon), q(name)],
            Action::SetLayer { polygon, behind } => {
                vec![q(polygon), if *behind { "behind" } else { "front" }.into()]
            }
            Action::SetRole { polygon, role } => {
                std::iter::once(q(polygon)).chain(role.words()).collect()
            }
            Action::SetKnot {
                polygon,
                index,
                smooth,
            } => vec![
                q(polygon),
                index.map_or("all".into(), |i| i.to_string()),
                if *smooth { "smooth" } else { "corner" }.into(),
            ],
            Action::SetHandle {
                polygon,
                index,
                after,
                to,
            } => vec![
                q(polygon),
                index.to_string(),
                if *after { "after" } else { "before" }.into(),
                p(to),
            ],
            Action::Bend {
                polygon,
                edge,
                through,
            } => vec![q(polygon), edge.to_string(), p(through)],
            Action::SetLines { feature, lines } => {
                vec![feature.name().into(), lines.name().into()]
            }
            Action::SketchUnder(on) => vec![if *on { "on" } else { "off" }.into()],
            Action::SetRange { motor, min, max } => {
                vec![motor.code().into(), min.to_string(), max.to_string()]
            }
            Action::SetPart { part, on } => {
                vec![part.name().into(), if *on { "on" } else { "off" }.into()]
            }
            Action::SetSway { polygon, sway } => match sway {
                None => vec![q(polygon), "off".into()],
                Some(s) => {
                    let mut v = vec![
                        q(polygon),
                        s.stiffness.to_string(),
                        s.damping.to_string(),
                        s.limit.to_string(),
                    ];
                    v.extend(s.anchor.as_ref().map(p));
                    v
                }
            },
            Action::SetViseme { viseme, offsets } => std::iter::once(viseme.to_string())
                .chain(offsets.iter().map(|(m, v)| format!("{m}={v}")))
                .collect(),
            Action::SetUnit { unit, offsets } => std::iter::once(unit.to_string())
                .chain(offsets.iter().map(|(m, v)| format!("{m}={v}")))
                .collect(),
            Action::Pupils(kind, side) => std::iter::once(kind.name())
                .chain(side.map(Side::name))
                .map(String::from)
                .collect(),
            Action::PupilSize(f, side) => std::iter::once(f.to_string())
                .chain(side.map(|s| s.name().to_string()))
                .collect(),
            Action::ScaleSketch { factor: f } => vec![f.to_string()],
            Action::MirrorPupils(on) | Action::Symmetric(on) => {
                vec![if *on { "on" } else { "off" }.into()]
            }
            Action::Sketch { path } => vec![q(path)],
            Action::MoveSketch { by } => vec![p(by)],
            Action::SketchOpacity { opacity } => vec![opacity.to_string()],
            Action::Rename { name } => vec![q(name)],
            // `auto` is the default, so it is left out.
            Action::ImportSvg { path, rigging } => std::iter::once(q(path))
                .chain((*rigging == Rigging::None).then(|| rigging.name().into()))
                .collect(),
            _ => vec![],
        }
    }
}

impl fmt::Display for Action {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())?;
        for a in self.args() {
            write!(f, " {a}")?;
        }
        Ok(())
    }
}

/// A word as the action reader (`words`) reads it back: bare, or quoted
/// with `"` and `\\` escaped.
pub(super) fn quoted(w: &str) -> String {
    if !w.is_empty()
        && !w
            .chars()
            .any(|c| c.is_whitespace() || c == '"' || c == '\\')
    {
        return w.to_string();
    }
    let escaped = w.replace('\\', "\\\\").replace('"', "\\\"");
    format!("\"{escaped}\"")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::editor::table::ACTIONS;

    /// One example line per action in the table.
    pub const EXAMPLES: &[&str] = &[
        "new-free-polygon hat 334455 -50,100 50,100 0,160",
        "new-hole \"third eye\" mouth 000000 -5,0 5,0 0,5",
        "new-feature-polygon lash eye_right 111111 -120,110 -80,110 -100,120",
        "new-point-polygon tongue Mb cc3344 -10,-60 10,-60 0,-70",
        "delete-polygon hat",
        "duplicate-polygon hat \"hat copy\"",
        "move-point hat 2 0,170.5",
        "insert-point hat 3 10,150",
        "delete-point hat 0",
        "delete-points hat 0 2",
        "move-polygon hat 0,-10",
        "set-color hat ff000080",
        "swap-order hat \"hat copy\"",
        "move-points hat 0,-2.5 0 2",
        "scale-polygon hat 1.5",
        "rotate-polygon hat -15",
        "rename-polygon hat cap",
        "set-layer cap behind",
        "set-role cap follows brow_left",
        "set-knot cap all smooth",
        "set-handle cap 1 after 10,-2.5",
        "bend cap 0 5,120",
        "set-lines mouth curve",
        "move-control-point Brl 0,5 rig",
        "set-viseme D Mb=-55 Mrv=5.5",
        "set-unit 103 Earh=40 Ealh=-40",
        "set-range Hh -30 30",
        "part ears on",
        "sway \"ear right\" 150 0.3 20 -140,220",
        "pupils circle",
        "pupil-size 1.25 left",
        "mirror-pupils off",
        "symmetry on",
        "mirror \"ear left\" \"ear right\"",
        "unmirror \"ear right\"",
        "sketch \"my sketch.png\"",
        "move-sketch 10,-5",
        "scale-sketch 0.5",
        "sketch-opacity 0.4",
        "sketch-under on",
        "remove-sketch",
        "rename Robot",
        "import-svg \"my face.svg\" none",
        "undo",
        "redo",
    ];

    #[test]
    fn every_action_in_the_table_parses_and_prints_back() {
        assert_eq!(EXAMPLES.len(), ACTIONS.len());
        for (line, name) in EXAMPLES.iter().zip(ACTIONS.iter().map(|a| &a.name)) {
            let a = Action::parse(line).unwrap_or_else(|e| panic!("{line}: {e}"));
            assert_eq!(a.name(), *name);
            let printed = a.to_string();
            assert_eq!(&printed, line, "prints back");
            assert_eq!(Action::parse(&printed), Ok(a));
        }
    }

    #[test]
    fn bad_lines_say_what_is_wrong() {
        let err = |l: &str| Action::parse(l).expect_err(l);
        assert!(err("fly away").contains("unknown action \"fly\""));
        assert!(err("move-point hat 2").contains("move-point POLYGON INDEX X,Y"));
        assert!(err("move-point hat two 1,2").contains("vertex index"));
        assert!(err("set-color hat red").contains("RRGGBB"));
        assert!(err("set-range Xx 0 1").contains("unknown motor \"Xx\""));
        assert!(err("new-free-polygon a 000000 1,2 3 4,5").contains("expected X,Y"));
        assert!(err("new-free-polygon a 000000 1,2 3,4").contains("X,Y X,Y X,Y ..."));
        assert!(err("new-free-polygon a 000000 1,nan 3,4 5,6").contains("finite"));
        assert!(err("rename \"open").contains("not closed"));
        assert!(err("pupil-size 0").contains("above 0"));
    }
}
