//! The action table, declared once: each action's name, its arguments,
//! what it does and how its words are read, in one entry of `actions!`.
//! The table gives [`ACTIONS`] (the help, the README and the checks of the
//! usage), [`Action::name`] and [`Action::parse`].

use glam::Vec2;

use super::action::{Action, PupilKind};
use super::words::{
    color, control_point, factor, feature, index, number, on_off, rigging, side, words, xy,
};
use crate::face::{Lines, Motor, Part, Sway};
use crate::import::Rigging;

/// One action of the table.
#[derive(Debug, Clone, Copy)]
pub struct Spec {
    /// As the action line starts (`new-free-polygon`).
    pub name: &'static str,
    /// Its arguments (`...`: more of the last; `[X]`: optional).
    pub args: &'static str,
    /// What it does.
    pub help: &'static str,
    /// Reads its arguments (as many as `args` says: the caller checks).
    pub parse: fn(&[String]) -> Result<Action, String>,
}

/// The table: `Variant => "name", "ARGS", "help", reader;` an entry each,
/// which gives [`ACTIONS`] and [`Action::name`].
macro_rules! actions {
    ($( $variant:ident => $name:literal, $args:literal, $help:literal, $parse:expr; )*) => {
        /// Every action: its name, its arguments, what it does and its
        /// reader.
        pub const ACTIONS: &[Spec] = &[
            $( Spec { name: $name, args: $args, help: $help, parse: $parse }, )*
        ];

        impl Action {
            /// The action's name, as in [`ACTIONS`].
            pub fn name(&self) -> &'static str {
                match self {
                    $( Action::$variant { .. } => $name, )*
                }
            }
        }
    };
}

/// `MOTOR=OFFSET` words.
fn offsets(words: &[String]) -> Result<Vec<(Motor, f32)>, String> {
    words
        .iter()
        .map(|w| {
            let (m, v) = w
                .split_once('=')
                .ok_or_else(|| format!("expected MOTOR=OFFSET, found {w:?}"))?;
            let m = Motor::parse(m).map_err(|e| e.to_string())?;
            Ok((m, number(v, "OFFSET")?))
        })
        .collect()
}

/// The points of `a` from `from` on.
fn points(a: &[String], from: usize) -> Result<Vec<Vec2>, String> {
    a[from..].iter().map(|w| xy(w)).collect()
}

actions! {
    NewFreePolygon => "new-free-polygon", "NAME RRGGBB X,Y X,Y X,Y ...",
        "a free polygon in face units, drawn above the existing free polygons",
        |a| Ok(Action::NewFreePolygon {
                name: a[0].clone(),
                color: color(&a[1])?,
                vertices: points(a, 2)?,
            });
    NewHole => "new-hole", "NAME FEATURE RRGGBB X,Y X,Y X,Y ...",
        "a hole that follows eye_right, eye_left or mouth (or none)",
        |a| Ok(Action::NewHole {
                name: a[0].clone(),
                feature: match a[1].as_str() {
                    "none" => None,
                    f => Some(feature(f)?),
                },
                color: color(&a[2])?,
                vertices: points(a, 3)?,
            });
    NewFeaturePolygon => "new-feature-polygon", "NAME FEATURE RRGGBB X,Y X,Y X,Y ...",
        "a polygon reshaped by a feature's lines",
        |a| Ok(Action::NewFeaturePolygon {
                name: a[0].clone(),
                feature: feature(&a[1])?,
                color: color(&a[2])?,
                vertices: points(a, 3)?,
            });
    NewPointPolygon => "new-point-polygon", "NAME MOTOR RRGGBB X,Y X,Y X,Y ...",
        "a polygon with two states (both these points to start) that MOTOR interpolates",
        |a| Ok(Action::NewPointPolygon {
                name: a[0].clone(),
                motor: Motor::parse(&a[1]).map_err(|e| e.to_string())?,
                color: color(&a[2])?,
                vertices: points(a, 3)?,
            });
    DeletePolygon => "delete-polygon", "POLYGON",
        "remove a free, hole, point- or feature-attached polygon",
        |a| Ok(Action::DeletePolygon {
                polygon: a[0].clone(),
            });
    DuplicatePolygon => "duplicate-polygon", "POLYGON NAME",
        "a copy of a polygon (not the face's own or a pupil), drawn above it in its kind",
        |a| Ok(Action::DuplicatePolygon {
                polygon: a[0].clone(),
                name: a[1].clone(),
            });
    MovePoint => "move-point", "POLYGON INDEX X,Y",
        "move one vertex of a polygon",
        |a| Ok(Action::MovePoint {
                polygon: a[0].clone(),
                index: index(&a[1])?,
                to: xy(&a[2])?,
            });
    InsertPoint => "insert-point", "POLYGON INDEX X,Y",
        "a new vertex before vertex INDEX (INDEX = count: at the end)",
        |a| Ok(Action::InsertPoint {
                polygon: a[0].clone(),
                index: index(&a[1])?,
                at: xy(&a[2])?,
            });
    DeletePoint => "delete-point", "POLYGON INDEX",
        "remove one vertex (3 must remain)",
        |a| Ok(Action::DeletePoint {
                polygon: a[0].clone(),
                index: index(&a[1])?,
            });
    DeletePoints => "delete-points", "POLYGON INDEX ...",
        "remove several vertices at once (3 must remain)",
        |a| Ok(Action::DeletePoints {
                polygon: a[0].clone(),
                indices: a[1..].iter().map(|w| index(w)).collect::<Result<_, _>>()?,
            });
    MovePolygon => "move-polygon", "POLYGON DX,DY",
        "move every vertex of a polygon",
        |a| Ok(Action::MovePolygon {
                polygon: a[0].clone(),
                by: xy(&a[1])?,
            });
    SetColor => "set-color", "POLYGON RRGGBB[AA]",
        "recolour a polygon (AA: translucency)",
        |a| Ok(Action::SetColor {
                polygon: a[0].clone(),
                color: color(&a[1])?,
            });
    SwapOrder => "swap-order", "A B",
        "swap two polygons of one kind (free, holes, feature-attached) in the drawing order",
        |a| Ok(Action::SwapOrder {
                a: a[0].clone(),
                b: a[1].clone(),
            });
    MovePoints => "move-points", "POLYGON DX,DY INDEX ...",
        "move some vertices of a polygon together",
        |a| Ok(Action::MovePoints {
                polygon: a[0].clone(),
                by: xy(&a[1])?,
                indices: a[2..].iter().map(|w| index(w)).collect::<Result<_, _>>()?,
            });
    ScalePolygon => "scale-polygon", "POLYGON FACTOR[,FACTOR_Y]",
        "scale a polygon about its middle (the mean of its vertices)",
        |a| Ok(Action::ScalePolygon {
                polygon: a[0].clone(),
                factor: factor(&a[1])?,
            });
    RotatePolygon => "rotate-polygon", "POLYGON DEGREES",
        "turn a polygon about its middle, counter-clockwise",
        |a| Ok(Action::RotatePolygon {
                polygon: a[0].clone(),
                degrees: number(&a[1], "DEGREES")?,
            });
    RenamePolygon => "rename-polygon", "POLYGON NAME",
        "give a polygon a new name (mirror links follow)",
        |a| Ok(Action::RenamePolygon {
                polygon: a[0].clone(),
                name: a[1].clone(),
            });
    SetLayer => "set-layer", "POLYGON behind|front",
        "draw a free or feature-attached polygon behind the face (ears, hair) or over it",
        |a| Ok(Action::SetLayer {
                polygon: a[0].clone(),
                behind: match a[1].as_str() {
                    "behind" => true,
                    "front" => false,
                    other => return Err(format!("expected behind or front, found {other:?}")),
                },
            });
    SetRole => "set-role", "POLYGON ROLE [FEATURE|MOTOR]",
        "say what a shape is: free; hole [FEATURE|none] (cut out, following an eye or the mouth or nothing); follows FEATURE (reshaped by its lines: lips, teeth); motor MOTOR (two states, a lid or a lash); or a FEATURE itself (mouth, eye_right, pupil_left, brow_right, nose, ear_left, ...: its control points and ranges fitted to the shape)",
        |a| Ok(Action::SetRole {
                polygon: a[0].clone(),
                role: crate::editor::action::Role::parse(&a[1..])?,
            });
    SetKnot => "set-knot", "POLYGON INDEX|all smooth|corner",
        "make a point of a polygon's outline (or all of them) smooth, with handles along its neighbours (four smooth points make a round shape), or a corner; the outline is then a curve, flattened for the .tfo",
        |a| Ok(Action::SetKnot {
                polygon: a[0].clone(),
                index: match a[1].as_str() {
                    "all" => None,
                    w => Some(index(w)?),
                },
                smooth: match a[2].as_str() {
                    "smooth" => true,
                    "corner" => false,
                    other => return Err(format!("expected smooth or corner, found {other:?}")),
                },
            });
    SetHandle => "set-handle", "POLYGON INDEX before|after DX,DY",
        "one handle of a curve's point, relative to the point (after: toward the next point); a smooth point turns its other handle to match",
        |a| Ok(Action::SetHandle {
                polygon: a[0].clone(),
                index: index(&a[1])?,
                after: match a[2].as_str() {
                    "after" => true,
                    "before" => false,
                    other => return Err(format!("expected before or after, found {other:?}")),
                },
                to: xy(&a[3])?,
            });
    Bend => "bend", "POLYGON EDGE X,Y",
        "bend the edge from point EDGE to the next so that its middle passes through X,Y",
        |a| Ok(Action::Bend {
                polygon: a[0].clone(),
                edge: index(&a[1])?,
                through: xy(&a[2])?,
            });
    SetLines => "set-lines", "FEATURE straight|curve",
        "join a feature's control points by the paper's straight lines or a smooth curve through them (a round open mouth, an arched brow); FEATURE: mouth, eye_right, eye_left, brow_right, brow_left",
        |a| Ok(Action::SetLines {
                feature: feature(&a[0])?,
                lines: Lines::from_name(&a[1])
                    .ok_or_else(|| format!("expected straight or curve, found {:?}", a[1]))?,
            });
    MoveControlPoint => "move-control-point", "CODE DX,DY [rig]",
        "move a control point at rest with its motors' ranges, and the drawing it governs as the interpolation moves it (rig: the point alone); CODE: a motor such as Brl or Mb, or a point such as Mt",
        |a| Ok(Action::MoveControlPoint {
                point: control_point(&a[0])?,
                by: xy(&a[1])?,
                rig_only: match a.get(2).map(String::as_str) {
                    None => false,
                    Some("rig") => true,
                    Some(other) => {
                        return Err(format!(
                            "expected rig (the point alone) or nothing, found {other:?}"
                        ));
                    }
                },
            });
    SetViseme => "set-viseme", "VISEME [MOTOR=OFFSET] ...",
        "the face's own mouth shape for a viseme of speech (A-H, X): offsets from rest of Mb, Mrh, Mrv, Mlh, Mlv in percent; none: back to the default",
        |a| Ok({
                let offsets = offsets(&a[1..])?;
                let mut letters = a[0].chars();
                match (letters.next(), letters.next()) {
                    (Some(v @ ('A'..='H' | 'X')), None) => Action::SetViseme { viseme: v, offsets },
                    _ => return Err(format!("the visemes are A to H and X, not {:?}", a[0])),
                }
            });
    SetUnit => "set-unit", "AU [MOTOR=OFFSET] ...",
        "the face's own offsets for an action unit at full intensity (percent, or degrees for pupils and head), as [facs] in a face file; none: back to the scheme's",
        |a| Ok(Action::SetUnit {
                unit: a[0]
                    .parse::<u8>()
                    .ok()
                    .filter(|n| (1..=199).contains(n))
                    .ok_or_else(|| format!("action units are numbered 1 to 199, not {:?}", a[0]))?,
                offsets: offsets(&a[1..])?,
            });
    SetRange => "set-range", "MOTOR MIN MAX",
        "a motor's range in its own units: positions on its axis in face units for percent motors, degrees for pupils and head",
        |a| Ok(Action::SetRange {
                motor: Motor::parse(&a[0]).map_err(|e| e.to_string())?,
                min: number(&a[1], "MIN")?,
                max: number(&a[2], "MAX")?,
            });
    SetPart => "part", "nose|ears on|off",
        "give the face a nose (tip Nt, wings Nr and Nl) or ears (tips Ear and Eal turning about Ear_base and Eal_base), placed by its eyes, mouth and outline with ranges and a shape to start from; off: take them away with the shapes that follow them",
        |a| Ok(Action::SetPart {
                part: Part::from_name(&a[0])
                    .ok_or_else(|| format!("expected nose or ears, found {:?}", a[0]))?,
                on: on_off(&a[1])?,
            });
    SetSway => "sway", "POLYGON off|STIFFNESS [DAMPING] [LIMIT] [X,Y]",
        "let a free, feature- or point-attached polygon sway after the head and its feature: a spring of STIFFNESS (1/s²; 150 swings about twice a second), DAMPING (0 rings, 1 settles at once) and LIMIT (face units), hanging from X,Y (default: its point nearest the head's centre); off: it no longer sways",
        |a| Ok(Action::SetSway {
                polygon: a[0].clone(),
                sway: match a.len() {
                    2 if a[1] == "off" => None,
                    4 | 5 => Some(Sway {
                        stiffness: number(&a[1], "STIFFNESS")?,
                        damping: number(&a[2], "DAMPING")?,
                        limit: number(&a[3], "LIMIT")?,
                        anchor: a.get(4).map(|w| xy(w)).transpose()?,
                    }),
                    _ => return Err("expected STIFFNESS DAMPING LIMIT [X,Y], or off".into()),
                },
            });
    Pupils => "pupils", "circle|polygon [right|left]",
        "the pupils' shape (both while mirrored; else the side named)",
        |a| Ok({
                let kind = match a[0].as_str() {
                    "circle" => PupilKind::Circle,
                    "polygon" => PupilKind::Polygon,
                    other => return Err(format!("expected circle or polygon, found {other:?}")),
                };
                Action::Pupils(kind, a.get(1).map(|s| side(s)).transpose()?)
            });
    PupilSize => "pupil-size", "FACTOR [right|left]",
        "scale the pupils (both while mirrored; else the side named)",
        |a| Ok({
                let f = number(&a[0], "FACTOR")?;
                if f <= 0.0 {
                    return Err(format!("the factor must be above 0, not {f}"));
                }
                Action::PupilSize(f, a.get(1).map(|s| side(s)).transpose()?)
            });
    MirrorPupils => "mirror-pupils", "on|off",
        "link the pupils: what is done to one is done to the other",
        |a| Ok(Action::MirrorPupils(on_off(&a[0])?));
    Symmetric => "symmetry", "on|off",
        "symmetric editing: a control point moved or a motor's range set on one side is moved or set, mirrored, on the other (the lids, brows, mouth corners, ears); shapes follow their mirror links",
        |a| Ok(Action::Symmetric(on_off(&a[0])?));
    Mirror => "mirror", "A B",
        "link B to A as its mirror image across the vertical axis (B takes A's mirrored shape)",
        |a| Ok(Action::Mirror {
                a: a[0].clone(),
                b: a[1].clone(),
            });
    Unmirror => "unmirror", "POLYGON",
        "end a mirror link",
        |a| Ok(Action::Unmirror {
                polygon: a[0].clone(),
            });
    Sketch => "sketch", "FILE",
        "a reference image over the face at half opacity, for tracing (PNG or JPEG; saved with the .face, never exported)",
        |a| Ok(Action::Sketch { path: a[0].clone() });
    MoveSketch => "move-sketch", "DX,DY",
        "move the sketch",
        |a| Ok(Action::MoveSketch { by: xy(&a[0])? });
    ScaleSketch => "scale-sketch", "FACTOR",
        "scale the sketch",
        |a| Ok({
                let f = number(&a[0], "FACTOR")?;
                if f <= 0.0 {
                    return Err(format!("the factor must be above 0, not {f}"));
                }
                Action::ScaleSketch { factor: f }
            });
    SketchOpacity => "sketch-opacity", "ALPHA",
        "the sketch's opacity, 0 to 1",
        |a| Ok({
                let o = number(&a[0], "ALPHA")?;
                if !(0.0..=1.0).contains(&o) {
                    return Err(format!("the opacity must be 0 to 1, not {o}"));
                }
                Action::SketchOpacity { opacity: o }
            });
    SketchUnder => "sketch-under", "on|off",
        "draw the sketch under the face (off: over it, at its opacity)",
        |a| Ok(Action::SketchUnder(on_off(&a[0])?));
    RemoveSketch => "remove-sketch", "",
        "no sketch",
        |_| Ok(Action::RemoveSketch);
    Rename => "rename", "NAME",
        "the face's name",
        |a| Ok(Action::Rename { name: a[0].clone() });
    ImportSvg => "import-svg", "FILE [auto|none]",
        "replace the face with an SVG drawing, rigged automatically (none: every shape a free polygon); what was recognized is shown",
        |a| Ok(Action::ImportSvg {
                path: a[0].clone(),
                rigging: a.get(1).map_or(Ok(Rigging::Auto), |w| rigging(w))?,
            });
    Undo => "undo", "",
        "undo the last change",
        |_| Ok(Action::Undo);
    Redo => "redo", "",
        "redo what was undone",
        |_| Ok(Action::Redo);
}

impl Action {
    /// Reads one action line.
    pub fn parse(line: &str) -> Result<Action, String> {
        let w = words(line)?;
        let Some((name, args)) = w.split_first() else {
            return Err("an empty line is no action".into());
        };
        // British spellings are the same actions (set-colour, ...).
        let spelled = name.replace("colour", "color");
        let name = &spelled;
        let Some(spec) = ACTIONS.iter().find(|a| a.name == name) else {
            let hint = nearest(name)
                .map(|n| format!("did you mean {n}? "))
                .unwrap_or_default();
            return Err(format!(
                "unknown action {name:?}; {hint}toonface edit --help lists them all"
            ));
        };
        let usage = spec.args;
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
        (spec.parse)(args).map_err(|e| format!("{name}: {e}"))
    }
}

/// The action name nearest to `name` by edit distance, if any is close
/// (at most a third of its letters differ).
fn nearest(name: &str) -> Option<&'static str> {
    let (best, d) = ACTIONS
        .iter()
        .map(|a| (a.name, edit_distance(a.name, name)))
        .min_by_key(|(_, d)| *d)?;
    (d <= name.chars().count().max(3) / 3 + 1).then_some(best)
}

/// Levenshtein distance: insertions, deletions and substitutions.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diag = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let next = (diag + usize::from(ca != *cb))
                .min(row[j] + 1)
                .min(row[j + 1] + 1);
            diag = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}
