//! Every change the Editor makes is an [`Action`]: a name and arguments,
//! one line of text. [`Action::parse`] reads a line and `Display` writes the
//! same line back, so the GUI, `--apply` scripts and the undo history speak
//! the same language. [`ACTIONS`] is the table the README and the help show.

use std::fmt;

use glam::Vec2;

use crate::face::{Color, ControlPoint, Feature, Motor};

/// The pupils' shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PupilKind {
    Circle,
    Polygon,
}

/// A pupil, by the face's own side.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    Right,
    Left,
}

impl Side {
    pub fn name(self) -> &'static str {
        match self {
            Side::Right => "right",
            Side::Left => "left",
        }
    }

    /// Its index in the design's pupils (right, then left).
    pub fn index(self) -> usize {
        self as usize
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
    NewHole {
        name: String,
        feature: Feature,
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
    MoveControlPoint {
        point: ControlPoint,
        by: Vec2,
    },
    SetRange {
        motor: Motor,
        min: f32,
        max: f32,
    },
    /// The pupils' shape: both, or one side when they are not mirrored.
    Pupils(PupilKind, Option<Side>),
    PupilSize(f32, Option<Side>),
    MirrorPupils(bool),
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
    Rename {
        name: String,
    },
    Undo,
    Redo,
}

/// Every action: its name, its arguments and what it does.
pub const ACTIONS: &[(&str, &str, &str)] = &[
    (
        "new-free-polygon",
        "NAME RRGGBB X,Y X,Y X,Y ...",
        "a free polygon in face units, drawn above the existing free polygons",
    ),
    (
        "new-hole",
        "NAME FEATURE RRGGBB X,Y X,Y X,Y ...",
        "a hole that follows eye_right, eye_left or mouth (or none)",
    ),
    (
        "new-feature-polygon",
        "NAME FEATURE RRGGBB X,Y X,Y X,Y ...",
        "a polygon reshaped by a feature's lines",
    ),
    (
        "new-point-polygon",
        "NAME MOTOR RRGGBB X,Y X,Y X,Y ...",
        "a polygon with two states (both these points to start) that MOTOR interpolates",
    ),
    (
        "delete-polygon",
        "POLYGON",
        "remove a free, hole, point- or feature-attached polygon",
    ),
    (
        "duplicate-polygon",
        "POLYGON NAME",
        "a copy of a free polygon, drawn above it",
    ),
    (
        "move-point",
        "POLYGON INDEX X,Y",
        "move one vertex of a polygon",
    ),
    (
        "insert-point",
        "POLYGON INDEX X,Y",
        "a new vertex before vertex INDEX (INDEX = count: at the end)",
    ),
    (
        "delete-point",
        "POLYGON INDEX",
        "remove one vertex (3 must remain)",
    ),
    (
        "move-polygon",
        "POLYGON DX,DY",
        "move every vertex of a polygon",
    ),
    (
        "set-color",
        "POLYGON RRGGBB[AA]",
        "recolour a polygon (AA: translucency)",
    ),
    (
        "swap-order",
        "A B",
        "swap two free polygons in the drawing order",
    ),
    (
        "move-control-point",
        "CODE DX,DY",
        "move a control point at rest, with its motors' ranges (CODE: a motor such as Brl or Mb, or a point such as Mt)",
    ),
    (
        "set-range",
        "MOTOR MIN MAX",
        "a motor's range in its own units: positions on its axis in face units for percent motors, degrees for pupils and head",
    ),
    (
        "pupils",
        "circle|polygon [right|left]",
        "the pupils' shape (both while mirrored; else the side named)",
    ),
    (
        "pupil-size",
        "FACTOR [right|left]",
        "scale the pupils (both while mirrored; else the side named)",
    ),
    (
        "mirror-pupils",
        "on|off",
        "link the pupils: what is done to one is done to the other",
    ),
    (
        "mirror",
        "A B",
        "link B to A as its mirror image across the vertical axis (B takes A's mirrored shape)",
    ),
    ("unmirror", "POLYGON", "end a mirror link"),
    (
        "sketch",
        "FILE",
        "a reference image under the face (PNG or JPEG; saved with the .face, never exported)",
    ),
    ("move-sketch", "DX,DY", "move the sketch"),
    ("scale-sketch", "FACTOR", "scale the sketch"),
    ("sketch-opacity", "ALPHA", "the sketch's opacity, 0 to 1"),
    ("remove-sketch", "", "no sketch"),
    ("rename", "NAME", "the face's name"),
    ("undo", "", "undo the last change"),
    ("redo", "", "redo what was undone"),
];

/// Splits a line into words; `"..."` quotes a word with spaces (`\"` and
/// `\\` inside).
fn words(line: &str) -> Result<Vec<String>, String> {
    let mut out = Vec::new();
    let mut chars = line.chars().peekable();
    while let Some(&c) = chars.peek() {
        if c.is_whitespace() {
            chars.next();
            continue;
        }
        let mut w = String::new();
        if c == '"' {
            chars.next();
            loop {
                match chars.next() {
                    None => return Err("a quote is not closed".into()),
                    Some('"') => break,
                    Some('\\') => w.push(chars.next().ok_or("a quote is not closed")?),
                    Some(c) => w.push(c),
                }
            }
        } else {
            while let Some(&c) = chars.peek() {
                if c.is_whitespace() {
                    break;
                }
                w.push(c);
                chars.next();
            }
        }
        out.push(w);
    }
    Ok(out)
}

/// A word as [`words`] reads it back.
fn quoted(w: &str) -> String {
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

fn number(w: &str, what: &str) -> Result<f32, String> {
    let v: f32 = w
        .parse()
        .map_err(|_| format!("{what} {w:?} is not a number"))?;
    if v.is_finite() && v.abs() <= 1.0e6 {
        Ok(v)
    } else {
        Err(format!(
            "{what} {w:?} must be a finite number of sensible size"
        ))
    }
}

fn xy(w: &str) -> Result<Vec2, String> {
    let (x, y) = w
        .split_once(',')
        .ok_or_else(|| format!("expected X,Y, found {w:?}"))?;
    Ok(Vec2::new(number(x, "x")?, number(y, "y")?))
}

fn color(w: &str) -> Result<Color, String> {
    Color::parse(w).ok_or_else(|| format!("expected a colour as RRGGBB or RRGGBBAA, found {w:?}"))
}

fn feature(w: &str) -> Result<Feature, String> {
    Feature::from_name(w).ok_or_else(|| {
        let names: Vec<&str> = Feature::ALL.iter().map(|f| f.name()).collect();
        format!(
            "unknown feature {w:?}; the features are {}",
            names.join(", ")
        )
    })
}

fn index(w: &str) -> Result<usize, String> {
    w.parse()
        .map_err(|_| format!("expected a vertex index (0, 1, ...), found {w:?}"))
}

fn on_off(w: &str) -> Result<bool, String> {
    match w {
        "on" => Ok(true),
        "off" => Ok(false),
        _ => Err(format!("expected on or off, found {w:?}")),
    }
}

fn side(w: &str) -> Result<Side, String> {
    match w {
        "right" => Ok(Side::Right),
        "left" => Ok(Side::Left),
        _ => Err(format!("expected right or left, found {w:?}")),
    }
}

/// A motor or a control point's code, as the control point.
fn control_point(w: &str) -> Result<ControlPoint, String> {
    if let Some(m) = Motor::from_code(w) {
        return Ok(m.point());
    }
    ControlPoint::from_code(w).ok_or_else(|| {
        let points: Vec<&str> = ControlPoint::ALL.iter().map(|p| p.code()).collect();
        format!(
            "{w:?} is neither a motor nor a control point; the control points are {}",
            points.join(", ")
        )
    })
}

impl Action {
    /// Reads one action line.
    pub fn parse(line: &str) -> Result<Action, String> {
        let w = words(line)?;
        let Some((name, args)) = w.split_first() else {
            return Err("an empty line is no action".into());
        };
        let Some(&(_, usage, _)) = ACTIONS.iter().find(|a| a.0 == name) else {
            return Err(format!(
                "unknown action {name:?}; the actions are listed in the README"
            ));
        };
        let fixed = usage
            .split_whitespace()
            .filter(|u| *u != "..." && !u.starts_with('['));
        let n_fixed = fixed.count();
        let n_optional = usage
            .split_whitespace()
            .filter(|u| u.starts_with('['))
            .count();
        let fits = if usage.ends_with("...") {
            args.len() >= n_fixed
        } else {
            (n_fixed..=n_fixed + n_optional).contains(&args.len())
        };
        if !fits {
            return Err(format!(
                "{name} takes {}: {name} {usage}",
                if usage.is_empty() {
                    "no arguments"
                } else {
                    "arguments"
                }
            ));
        }
        Action::from_words(name, args).map_err(|e| format!("{name}: {e}"))
    }

    fn from_words(name: &str, a: &[String]) -> Result<Action, String> {
        let points = |from: usize| {
            a[from..]
                .iter()
                .map(|w| xy(w))
                .collect::<Result<Vec<_>, _>>()
        };
        Ok(match name {
            "new-free-polygon" => Action::NewFreePolygon {
                name: a[0].clone(),
                color: color(&a[1])?,
                vertices: points(2)?,
            },
            "new-hole" => Action::NewHole {
                name: a[0].clone(),
                feature: feature(&a[1])?,
                color: color(&a[2])?,
                vertices: points(3)?,
            },
            "new-feature-polygon" => Action::NewFeaturePolygon {
                name: a[0].clone(),
                feature: feature(&a[1])?,
                color: color(&a[2])?,
                vertices: points(3)?,
            },
            "new-point-polygon" => Action::NewPointPolygon {
                name: a[0].clone(),
                motor: Motor::parse(&a[1]).map_err(|e| e.to_string())?,
                color: color(&a[2])?,
                vertices: points(3)?,
            },
            "delete-polygon" => Action::DeletePolygon {
                polygon: a[0].clone(),
            },
            "duplicate-polygon" => Action::DuplicatePolygon {
                polygon: a[0].clone(),
                name: a[1].clone(),
            },
            "move-point" => Action::MovePoint {
                polygon: a[0].clone(),
                index: index(&a[1])?,
                to: xy(&a[2])?,
            },
            "insert-point" => Action::InsertPoint {
                polygon: a[0].clone(),
                index: index(&a[1])?,
                at: xy(&a[2])?,
            },
            "delete-point" => Action::DeletePoint {
                polygon: a[0].clone(),
                index: index(&a[1])?,
            },
            "move-polygon" => Action::MovePolygon {
                polygon: a[0].clone(),
                by: xy(&a[1])?,
            },
            "set-color" => Action::SetColor {
                polygon: a[0].clone(),
                color: color(&a[1])?,
            },
            "swap-order" => Action::SwapOrder {
                a: a[0].clone(),
                b: a[1].clone(),
            },
            other => return Action::more_from_words(other, a),
        })
    }

    /// The actions on control points, ranges, pupils, mirrors, the sketch,
    /// the name and the history.
    fn more_from_words(name: &str, a: &[String]) -> Result<Action, String> {
        Ok(match name {
            "move-control-point" => Action::MoveControlPoint {
                point: control_point(&a[0])?,
                by: xy(&a[1])?,
            },
            "set-range" => Action::SetRange {
                motor: Motor::parse(&a[0]).map_err(|e| e.to_string())?,
                min: number(&a[1], "MIN")?,
                max: number(&a[2], "MAX")?,
            },
            "pupils" => {
                let kind = match a[0].as_str() {
                    "circle" => PupilKind::Circle,
                    "polygon" => PupilKind::Polygon,
                    other => return Err(format!("expected circle or polygon, found {other:?}")),
                };
                Action::Pupils(kind, a.get(1).map(|s| side(s)).transpose()?)
            }
            "pupil-size" => {
                let f = number(&a[0], "FACTOR")?;
                if f <= 0.0 {
                    return Err(format!("the factor must be above 0, not {f}"));
                }
                Action::PupilSize(f, a.get(1).map(|s| side(s)).transpose()?)
            }
            "mirror-pupils" => Action::MirrorPupils(on_off(&a[0])?),
            "mirror" => Action::Mirror {
                a: a[0].clone(),
                b: a[1].clone(),
            },
            "unmirror" => Action::Unmirror {
                polygon: a[0].clone(),
            },
            "sketch" => Action::Sketch { path: a[0].clone() },
            "move-sketch" => Action::MoveSketch { by: xy(&a[0])? },
            "scale-sketch" => {
                let f = number(&a[0], "FACTOR")?;
                if f <= 0.0 {
                    return Err(format!("the factor must be above 0, not {f}"));
                }
                Action::ScaleSketch { factor: f }
            }
            "sketch-opacity" => {
                let o = number(&a[0], "ALPHA")?;
                if !(0.0..=1.0).contains(&o) {
                    return Err(format!("the opacity must be 0 to 1, not {o}"));
                }
                Action::SketchOpacity { opacity: o }
            }
            "remove-sketch" => Action::RemoveSketch,
            "rename" => Action::Rename { name: a[0].clone() },
            "undo" => Action::Undo,
            "redo" => Action::Redo,
            other => return Err(format!("unknown action {other:?}")),
        })
    }

    /// The action's name, as in [`ACTIONS`].
    pub fn name(&self) -> &'static str {
        match self {
            Action::NewFreePolygon { .. } => "new-free-polygon",
            Action::NewHole { .. } => "new-hole",
            Action::NewFeaturePolygon { .. } => "new-feature-polygon",
            Action::NewPointPolygon { .. } => "new-point-polygon",
            Action::DeletePolygon { .. } => "delete-polygon",
            Action::DuplicatePolygon { .. } => "duplicate-polygon",
            Action::MovePoint { .. } => "move-point",
            Action::InsertPoint { .. } => "insert-point",
            Action::DeletePoint { .. } => "delete-point",
            Action::MovePolygon { .. } => "move-polygon",
            Action::SetColor { .. } => "set-color",
            Action::SwapOrder { .. } => "swap-order",
            Action::MoveControlPoint { .. } => "move-control-point",
            Action::SetRange { .. } => "set-range",
            Action::Pupils(..) => "pupils",
            Action::PupilSize(..) => "pupil-size",
            Action::MirrorPupils(_) => "mirror-pupils",
            Action::Mirror { .. } => "mirror",
            Action::Unmirror { .. } => "unmirror",
            Action::Sketch { .. } => "sketch",
            Action::MoveSketch { .. } => "move-sketch",
            Action::ScaleSketch { .. } => "scale-sketch",
            Action::SketchOpacity { .. } => "sketch-opacity",
            Action::RemoveSketch => "remove-sketch",
            Action::Rename { .. } => "rename",
            Action::Undo => "undo",
            Action::Redo => "redo",
        }
    }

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
            }
            | Action::NewFeaturePolygon {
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
            Action::MovePolygon { polygon, by } => vec![q(polygon), p(by)],
            Action::SetColor { polygon, color } => vec![q(polygon), c(color)],
            Action::SwapOrder { a, b } | Action::Mirror { a, b } => vec![q(a), q(b)],
            Action::MoveControlPoint { point, by } => vec![point.code().into(), p(by)],
            Action::SetRange { motor, min, max } => {
                vec![motor.code().into(), min.to_string(), max.to_string()]
            }
            Action::Pupils(kind, side) => {
                let kind = match kind {
                    PupilKind::Circle => "circle",
                    PupilKind::Polygon => "polygon",
                };
                std::iter::once(kind)
                    .chain(side.map(Side::name))
                    .map(String::from)
                    .collect()
            }
            Action::PupilSize(f, side) => std::iter::once(f.to_string())
                .chain(side.map(|s| s.name().to_string()))
                .collect(),
            Action::ScaleSketch { factor: f } => vec![f.to_string()],
            Action::MirrorPupils(on) => vec![if *on { "on" } else { "off" }.into()],
            Action::Sketch { path } => vec![q(path)],
            Action::MoveSketch { by } => vec![p(by)],
            Action::SketchOpacity { opacity } => vec![opacity.to_string()],
            Action::Rename { name } => vec![q(name)],
            Action::RemoveSketch | Action::Undo | Action::Redo => vec![],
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

#[cfg(test)]
mod tests {
    use super::*;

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
        "move-polygon hat 0,-10",
        "set-color hat ff000080",
        "swap-order hat \"hat copy\"",
        "move-control-point Brl 0,5",
        "set-range Hh -30 30",
        "pupils circle",
        "pupil-size 1.25 left",
        "mirror-pupils off",
        "mirror \"ear left\" \"ear right\"",
        "unmirror \"ear right\"",
        "sketch \"my sketch.png\"",
        "move-sketch 10,-5",
        "scale-sketch 0.5",
        "sketch-opacity 0.4",
        "remove-sketch",
        "rename Robot",
        "undo",
        "redo",
    ];

    #[test]
    fn every_action_in_the_table_parses_and_prints_back() {
        assert_eq!(EXAMPLES.len(), ACTIONS.len());
        for (line, (name, _, _)) in EXAMPLES.iter().zip(ACTIONS) {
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
