//! A document's elements to a [`Block`], with a warning for everything it
//! asks that a face cannot do or that is wrong. Elements in no namespace
//! are read as BML (clients often leave `xmlns` out).

use std::collections::HashSet;

use super::tree::{Element, Node, read};
use super::{
    BMLA, BMLT, Behaviour, Block, CORE_EXTENSIONS, Composition, Constraint, Document, FacePart,
    Gaze, HeadLexeme, Lexeme, MAX_SECONDS, NS, Sequencing, TimeRef, Warning, WarningType as W,
    What,
};
use crate::face::facs::Side;
use asap::{BMLA_BLOCK, append_after, asap, sequencing};

/// The body's behaviours, which a face cannot do.
const BODY: [&str; 6] = [
    "gesture",
    "pointing",
    "posture",
    "postureShift",
    "locomotion",
    "gazeShiftBody",
];

/// Reads a document (see the module docs). Never fails: what cannot be
/// read is a warning, and a document without a block has `block: None`.
pub fn parse(source: &str) -> Document {
    let mut warnings = Vec::new();
    let block = match read(source) {
        Ok(root) => block(&root, &mut warnings),
        Err(e) => {
            warnings.push(Warning::new(
                "",
                W::ParsingFailure,
                format!("not well-formed XML: {e}"),
            ));
            None
        }
    };
    Document {
        source: source.to_string(),
        block,
        warnings,
    }
}

fn is_bml(e: &Element) -> bool {
    e.ns.as_deref().is_none_or(|ns| ns == NS)
}

fn block(root: &Element, warnings: &mut Vec<Warning>) -> Option<Block> {
    if root.name != "bml" || !is_bml(root) {
        let ns = root.ns.as_deref().unwrap_or("no namespace");
        warnings.push(Warning::new(
            "",
            W::ParsingFailure,
            format!(
                "the root element is <{}> in {ns}; a BML document's root is <bml xmlns=\"{NS}\">",
                root.name
            ),
        ));
        return None;
    }
    let Some(id) = root.attr("id").filter(|s| !s.trim().is_empty()) else {
        warnings.push(Warning::new(
            "",
            W::ParsingFailure,
            "a <bml> block needs an id (<bml id=\"bml1\">); it was dropped",
        ));
        return None;
    };
    let mut sequencing = sequencing(root);
    let composition = composition(root, id, &mut sequencing, warnings);
    let mut p = Parser {
        block: id.to_string(),
        warnings,
        behaviours: Vec::new(),
        constraints: Vec::new(),
        ids: HashSet::new(),
        failed: false,
    };
    for child in root.elements() {
        p.child(child, false);
    }
    for (ns, name, _) in &root.attrs {
        let core = ns.is_none() && ["id", "characterId", "composition"].contains(&name.as_str());
        let bmla = ns.as_deref() == Some(BMLA) && BMLA_BLOCK.contains(&name.as_str());
        if !core && !bmla {
            p.warn(
                id.to_string(),
                W::CustomAttributeNotSupported,
                format!("<bml {name}> is not taken; ignored"),
            );
        }
    }
    if p.failed {
        return None;
    }
    Some(Block {
        id: id.to_string(),
        character: root.attr("characterId").map(str::to_string),
        composition,
        behaviours: p.behaviours,
        constraints: p.constraints,
        sequencing,
    })
}

/// The block's `composition`: MERGE, APPEND, REPLACE, or AsapRealizer's
/// `APPEND-AFTER(ids)` (its ids go to `sequencing`); what cannot be read
/// is a warning, and MERGE.
fn composition(
    root: &Element,
    id: &str,
    sequencing: &mut Sequencing,
    warnings: &mut Vec<Warning>,
) -> Composition {
    match root.attr("composition").map(str::trim) {
        None => Composition::Merge,
        Some(c) => match append_after(c) {
            Some(Ok(ids)) => {
                sequencing.append_after.extend(ids);
                Composition::Merge
            }
            Some(Err(())) => {
                warnings.push(Warning::new(
                    id,
                    W::ParsingFailure,
                    format!(
                        "composition {c:?}: APPEND-AFTER lists block ids, as APPEND-AFTER(bml1,bml2); MERGE is used"
                    ),
                ));
                Composition::Merge
            }
            None => c.parse().unwrap_or_else(|_| {
                warnings.push(Warning::new(
                    id,
                    W::ParsingFailure,
                    format!(
                        "composition {c:?} is not one of MERGE, APPEND, REPLACE, APPEND-AFTER(ids); MERGE is used"
                    ),
                ));
                Composition::Merge
            }),
        },
    }
}

struct Parser<'w> {
    block: String,
    warnings: &'w mut Vec<Warning>,
    behaviours: Vec<Behaviour>,
    constraints: Vec<Constraint>,
    ids: HashSet<String>,
    /// A required behaviour could not be made: the block does not run.
    failed: bool,
}

impl Parser<'_> {
    fn warn(&mut self, id: String, kind: W, text: String) {
        self.warnings.push(Warning::new(id, kind, text));
    }

    /// A behaviour that will not run; a required one takes its block down.
    fn drop_behaviour(&mut self, id: &str, required: bool, kind: W, text: String) {
        let full = format!("{}:{id}", self.block);
        self.warn(full, kind, text);
        if required && !self.failed {
            self.failed = true;
            let block = self.block.clone();
            let why =
                format!("block {block} does not run: its required behaviour {id:?} cannot be done");
            self.warn(block, W::ImpossibleToSchedule, why);
        }
    }

    fn child(&mut self, e: &Element, required: bool) {
        let id = e.attr("id").unwrap_or("").to_string();
        let bml = is_bml(e);
        match e.name.as_str() {
            "required" if bml => {
                for c in e.elements() {
                    self.child(c, true);
                }
            }
            "constraint" if bml => self.constraint(e),
            name if bml && BODY.contains(&name) => {
                let text = format!("a face has no body: <{name}> is not done; the rest runs");
                self.drop_behaviour(&id, required, W::BehaviorTypeNotSupported, text);
            }
            "faceFacs" if bml || e.ns.as_deref() == Some(CORE_EXTENSIONS) => {
                self.behaviour(e, required)
            }
            "interrupt" | "activate" | "parametervaluechange" if e.ns.as_deref() == Some(BMLA) => {
                self.behaviour(e, required)
            }
            _ if bml => self.behaviour(e, required),
            name => {
                let ns = e.ns.clone().unwrap_or_default();
                let text = format!(
                    "<{name}> in {ns} is not a behaviour this realizer knows; the rest runs"
                );
                self.drop_behaviour(&id, required, W::CustomBehaviourNotSupported, text);
            }
        }
    }

    fn behaviour(&mut self, e: &Element, required: bool) {
        let id = match e.attr("id").filter(|s| !s.trim().is_empty()) {
            Some(id) => id.to_string(),
            None => {
                let text = format!("<{}> has no id; every behaviour needs one", e.name);
                return self.drop_behaviour("", required, W::ParsingFailure, text);
            }
        };
        if !self.ids.insert(id.clone()) {
            let text = format!("a second behaviour with id {id:?}: ids are unique in a block");
            return self.drop_behaviour(&id, required, W::ParsingFailure, text);
        }
        let what = match what(e) {
            Ok(w) => w,
            Err((kind, text)) => return self.drop_behaviour(&id, required, kind, text),
        };
        let names = what.sync_names();
        let mut syncs = Vec::new();
        for (ns, name, value) in &e.attrs {
            let clip = e.name == "speech" && ns.as_deref() == Some(BMLT) && name == "audiofile";
            if clip {
                continue;
            }
            if ns.is_some() {
                let text = format!(
                    "<{} {name}> (in {}) is not taken; ignored",
                    e.name,
                    ns.as_deref().unwrap_or("")
                );
                self.warn(
                    format!("{}:{id}", self.block),
                    W::CustomAttributeNotSupported,
                    text,
                );
                continue;
            }
            if names.contains(name) {
                match time_ref(value) {
                    Ok(t) => syncs.push((name.clone(), t)),
                    Err(why) => {
                        let text = format!("{name}=\"{value}\": {why}");
                        return self.drop_behaviour(&id, required, W::ParsingFailure, text);
                    }
                }
            } else if !known_attribute(&e.name, name) {
                let text = format!(
                    "<{} {name}> is not an attribute of {}; its sync points are {}",
                    e.name,
                    e.name,
                    names.join(", ")
                );
                self.warn(
                    format!("{}:{id}", self.block),
                    W::CustomAttributeNotSupported,
                    text,
                );
            }
        }
        self.behaviours.push(Behaviour {
            id,
            what,
            syncs,
            required,
        });
    }

    fn constraint(&mut self, e: &Element) {
        let cid = e.attr("id").unwrap_or("constraint").to_string();
        for part in e.elements() {
            let mut points = Vec::new();
            let reference = part.attr("ref").map(time_ref);
            let mut bad = None;
            for s in part.elements().filter(|s| s.name == "sync") {
                match s.attr("ref").map(time_ref) {
                    Some(Ok(t)) => points.push(t),
                    Some(Err(why)) => bad = Some(why),
                    None => bad = Some("a <sync> without ref".to_string()),
                }
            }
            let reference = match reference {
                Some(Ok(t)) => Some(t),
                Some(Err(why)) => {
                    bad = Some(why);
                    None
                }
                None => None,
            };
            if let Some(why) = bad {
                let id = format!("{}:{cid}", self.block);
                self.warn(
                    id,
                    W::ParsingFailure,
                    format!("<{}>: {why}; the constraint is left out", part.name),
                );
                continue;
            }
            let id = cid.clone();
            let c = match (part.name.as_str(), reference) {
                ("synchronize", r) => Constraint::Synchronize {
                    id,
                    points: r.into_iter().chain(points).collect(),
                },
                ("before", Some(reference)) => Constraint::Before {
                    id,
                    reference,
                    points,
                },
                ("after", Some(reference)) => Constraint::After {
                    id,
                    reference,
                    points,
                },
                (name, _) => {
                    let text = format!(
                        "<{name}> in a constraint: a constraint holds <synchronize>, <before ref> and <after ref>"
                    );
                    self.warn(format!("{}:{cid}", self.block), W::ParsingFailure, text);
                    continue;
                }
            };
            self.constraints.push(c);
        }
    }
}

/// Attributes that are not sync points but belong to the element.
fn known_attribute(element: &str, name: &str) -> bool {
    let known: &[&str] = match element {
        "faceLexeme" => &["lexeme", "amount"],
        "faceFacs" => &["au", "side", "amount"],
        "face" => &["lexeme", "amount", "type", "au", "side"],
        "faceShift" => &["lexeme", "amount", "au", "side"],
        "gaze" | "gazeShift" => &["target", "influence", "offsetAngle", "offsetDirection"],
        "head" => &["lexeme", "repetition", "amount"],
        "headDirectionShift" => &["target"],
        "interrupt" => &["target", "include", "exclude"],
        "activate" => &["target"],
        "parametervaluechange" => &["target", "paramId"],
        _ => &[],
    };
    name == "id" || known.contains(&name)
}

type Refusal = (W, String);

fn cannot(text: String) -> Refusal {
    (W::CannotCreateBehavior, text)
}

/// What an element asks for.
fn what(e: &Element) -> Result<What, Refusal> {
    let amount = || amount(e);
    Ok(match e.name.as_str() {
        "faceLexeme" => What::Face {
            parts: vec![lexeme(e)?],
            amount: amount()?,
        },
        "faceFacs" => What::Face {
            parts: vec![facs(e)?],
            amount: amount()?,
        },
        "face" => What::Face {
            parts: face_parts(e)?,
            amount: amount()?,
        },
        "faceShift" => What::FaceShift {
            parts: face_parts(e)?,
            amount: amount()?,
        },
        "gaze" => What::Gaze(gaze(e)?),
        "gazeShift" => What::GazeShift(gaze(e)?),
        "head" => head(e)?,
        "headDirectionShift" => What::HeadDirectionShift {
            target: e
                .attr("target")
                .ok_or_else(|| cannot("<headDirectionShift> needs a target".into()))?
                .to_string(),
        },
        "speech" => speech(e)?,
        "wait" => What::Wait,
        "interrupt" | "activate" | "parametervaluechange" => asap(e)?,
        name => {
            return Err((
                W::BehaviorTypeNotSupported,
                format!("<{name}> is not a BML 1.0 behaviour; the rest runs"),
            ));
        }
    })
}

fn amount(e: &Element) -> Result<f32, Refusal> {
    match e.attr("amount") {
        None => Ok(0.5),
        Some(a) => match a.trim().parse::<f32>() {
            Ok(v) if (0.0..=1.0).contains(&v) => Ok(v),
            _ => Err(cannot(format!("amount {a:?} is not a number from 0 to 1"))),
        },
    }
}

fn lexeme(e: &Element) -> Result<FacePart, Refusal> {
    let Some(l) = e.attr("lexeme") else {
        return Err(cannot(format!("<{}> needs a lexeme", e.name)));
    };
    l.trim()
        .parse::<Lexeme>()
        .map(FacePart::Lexeme)
        .map_err(|_| {
            let all: Vec<&str> = <Lexeme as strum::VariantArray>::VARIANTS
                .iter()
                .map(|l| l.into())
                .collect();
            cannot(format!(
                "lexeme {l:?} is not a face lexeme; the lexemes are BML 1.0's and toonface's: {}",
                all.join(", ")
            ))
        })
}

fn facs(e: &Element) -> Result<FacePart, Refusal> {
    let au = e.attr("au").unwrap_or("");
    let unit = au.trim().parse::<u8>().map_err(|_| {
        cannot(format!(
            "au {au:?} is not an action unit number, such as 12"
        ))
    })?;
    let side = match e.attr("side").map(str::trim) {
        None | Some("BOTH") => Side::Both,
        Some("LEFT") => Side::Left,
        Some("RIGHT") => Side::Right,
        Some(s) => return Err(cannot(format!("side {s:?} is not LEFT, RIGHT or BOTH"))),
    };
    Ok(FacePart::Facs { unit, side })
}

/// `face` and `faceShift`: a lexeme, an action unit, or parts inside.
fn face_parts(e: &Element) -> Result<Vec<FacePart>, Refusal> {
    let mut parts = Vec::new();
    if e.attr("lexeme").is_some() {
        parts.push(lexeme(e)?);
    }
    if e.attr("au").is_some() {
        parts.push(facs(e)?);
    }
    for c in e.elements() {
        match c.name.as_str() {
            "lexeme" | "faceLexeme" => parts.push(lexeme(c)?),
            "facs" | "faceFacs" => parts.push(facs(c)?),
            _ => {}
        }
    }
    if parts.is_empty() {
        return Err(cannot(format!(
            "<{}> names no lexeme or action unit (lexeme=\"RAISE_BROWS\", au=\"12\", or <lexeme>/<facs> inside)",
            e.name
        )));
    }
    Ok(parts)
}

fn gaze(e: &Element) -> Result<Gaze, Refusal> {
    let target = e
        .attr("target")
        .ok_or_else(|| cannot(format!("<{}> needs a target", e.name)))?
        .to_string();
    let with_head = match e.attr("influence").map(str::trim) {
        None | Some("EYES") => false,
        Some("NECK" | "HEAD" | "SHOULDER" | "WAIST" | "WHOLE") => true,
        Some(i) => {
            return Err(cannot(format!(
                "influence {i:?} is not EYES, NECK, SHOULDER, WAIST or WHOLE"
            )));
        }
    };
    let angle = match e.attr("offsetAngle") {
        None => 0.0,
        Some(a) => a
            .trim()
            .parse::<f32>()
            .ok()
            .filter(|a| a.abs() <= 90.0)
            .ok_or_else(|| cannot(format!("offsetAngle {a:?} is not degrees from -90 to 90")))?,
    };
    let (x, y) = match e.attr("offsetDirection").map(str::trim) {
        None | Some("RIGHT") => (1.0, 0.0),
        Some("LEFT") => (-1.0, 0.0),
        Some("UP") => (0.0, 1.0),
        Some("DOWN") => (0.0, -1.0),
        Some("UPRIGHT") => (0.707, 0.707),
        Some("UPLEFT") => (-0.707, 0.707),
        Some("DOWNRIGHT") => (0.707, -0.707),
        Some("DOWNLEFT") => (-0.707, -0.707),
        Some(d) => {
            return Err(cannot(format!(
                "offsetDirection {d:?} is not RIGHT, LEFT, UP, DOWN, UPRIGHT, UPLEFT, DOWNRIGHT or DOWNLEFT"
            )));
        }
    };
    // RIGHT is the character's right: the motors' negative side.
    Ok(Gaze {
        target,
        with_head,
        offset: (-x * angle, y * angle),
    })
}

fn head(e: &Element) -> Result<What, Refusal> {
    let l = e.attr("lexeme").unwrap_or("");
    let lexeme = l.trim().parse::<HeadLexeme>().map_err(|_| {
        cannot(format!(
            "head lexeme {l:?} is not one a face can show: NOD, SHAKE or TILT"
        ))
    })?;
    let repetition = match e.attr("repetition") {
        None => 1,
        Some(r) => r
            .trim()
            .parse::<u32>()
            .ok()
            .filter(|r| (1..=20).contains(r))
            .ok_or_else(|| cannot(format!("repetition {r:?} is not a count from 1 to 20")))?,
    };
    Ok(What::Head {
        lexeme,
        repetition,
        amount: amount(e)?,
    })
}

fn speech(e: &Element) -> Result<What, Refusal> {
    let Some(t) = e.elements().find(|c| c.name == "text") else {
        return Err(cannot("<speech> needs a <text>".into()));
    };
    let mut text = String::new();
    let mut marks = Vec::new();
    for n in &t.children {
        match n {
            Node::Text(s) => text.push_str(s),
            Node::Element(s) if s.name == "sync" => match s.attr("id") {
                Some(id) if !["start", "end"].contains(&id) => {
                    if marks.iter().any(|(m, _)| m == id) {
                        return Err((
                            W::ParsingFailure,
                            format!("two <sync id=\"{id}\"> in one speech"),
                        ));
                    }
                    marks.push((id.to_string(), text.clone()));
                }
                _ => {
                    return Err((
                        W::ParsingFailure,
                        "a <sync> in speech needs an id other than start and end".into(),
                    ));
                }
            },
            Node::Element(_) => {}
        }
    }
    let text: String = text.split_whitespace().collect::<Vec<_>>().join(" ");
    if text.is_empty() {
        return Err(cannot("<speech> has no text to say".into()));
    }
    let marks = marks
        .into_iter()
        .map(|(id, before)| (id, before.split_whitespace().collect::<Vec<_>>().join(" ")))
        .collect();
    let clip = match e.attr_in(super::BMLT, "audiofile") {
        Some(name) => {
            crate::protocol::audio::clip_name(name).map_err(cannot)?;
            Some(name.to_string())
        }
        None => None,
    };
    Ok(What::Speech { text, marks, clip })
}

/// A sync attribute: seconds, or `[block:]behaviour:sync[+|-seconds]`.
pub(super) fn time_ref(s: &str) -> Result<TimeRef, String> {
    let s = s.trim();
    let seconds = |v: &str| -> Result<f64, String> {
        match v.trim().parse::<f64>() {
            Ok(t) if t.is_finite() && t.abs() <= MAX_SECONDS => Ok(t),
            Ok(_) => Err(format!(
                "{v} is past the longest a block may run ({MAX_SECONDS} s)"
            )),
            Err(_) => Err(format!("{v:?} is not seconds")),
        }
    };
    if !s.contains(':') {
        let t = seconds(s)?;
        if t < 0.0 {
            return Err(format!(
                "{s} is before the block's start; times are seconds from 0"
            ));
        }
        return Ok(TimeRef::At(t));
    }
    let parts: Vec<&str> = s.split(':').collect();
    let (block, behaviour, last) = match parts.as_slice() {
        [b, s] => (None, *b, *s),
        [k, b, s] => (Some(k.to_string()), *b, *s),
        _ => {
            return Err(format!(
                "{s:?} is not a time or a reference such as beh:stroke+0.5"
            ));
        }
    };
    let (sync, offset) = match last.find(['+', '-']) {
        Some(i) => (&last[..i], seconds(&last[i..])?),
        None => (last, 0.0),
    };
    if behaviour.is_empty() || sync.is_empty() {
        return Err(format!("{s:?} is not a reference such as beh:stroke+0.5"));
    }
    Ok(TimeRef::Sync {
        block,
        behaviour: behaviour.trim().to_string(),
        sync: sync.trim().to_string(),
        offset,
    })
}

mod asap;
#[cfg(test)]
mod tests;
