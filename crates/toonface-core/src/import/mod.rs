//! SVG drawings to face designs: shapes become polygons, and the shapes a
//! face is made of become its rig.
//!
//! [`svg`] reads a drawing ([`shapes`]: usvg, lyon's flattening, stroke
//! outlines; [`contours`]: fill rules and holes), then either rigs it
//! ([`rig::auto`]) or keeps every shape free ([`rig::none`]), and checks the
//! result as the Animator would load it. The design's canvas is the
//! drawing's viewBox, with face units equal to SVG user units, so a render
//! lines up with an SVG renderer's. What was recognized, what was not and
//! what was approximated comes back in a [`Report`].
//!
//! Pure: text in, a design out.

pub mod contours;
pub mod rig;
pub mod shapes;

use std::fmt;

use glam::Vec2;

use crate::face::{Design, Feature, tfo};

/// The most polygons an import may make: beyond it a drawing is not a
/// face (or needs simplifying first), and posing and drawing would slow.
pub const MAX_POLYGONS: usize = 2000;

/// Curves are flattened to within this fraction of the canvas's larger
/// side: 1/4000 is a quarter of a pixel on a face drawn 1000 pixels tall.
pub const TOLERANCE: f32 = 1.0 / 4000.0;

/// Whether to rig the drawing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, strum::IntoStaticStr, strum::EnumString)]
#[strum(serialize_all = "snake_case")]
pub enum Rigging {
    /// Recognize the face, eyes, pupils, mouth and brows.
    #[default]
    Auto,
    /// Every shape a free polygon, on an invisible face the canvas's size.
    None,
}

impl Rigging {
    /// Its name in files, scripts and on the wire.
    pub fn name(self) -> &'static str {
        self.into()
    }
}

/// What a shape became.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    Face,
    /// An eye hole (eye_right or eye_left).
    Eye(Feature),
    /// A pupil (pupil_right or pupil_left).
    Pupil(Feature),
    /// Inside an eye, closing with it (a highlight, a lash).
    EyeDetail(Feature),
    /// The mouth hole.
    Mouth,
    /// Inside the mouth (teeth, tongue), opening with it.
    MouthInside,
    /// A brow (brow_right or brow_left).
    Brow(Feature),
    /// The nose, or a detail drawn on it (a highlight, nostrils).
    Nose,
    /// An ear (ear_right or ear_left), or a detail drawn on it.
    Ear(Feature),
    /// A free polygon.
    Free,
    /// Drawn before an eye or the mouth it overlaps: a hole that follows
    /// nothing, drawn under them.
    Under,
    /// Wholly under the face in the drawing, so never seen: left out.
    Hidden,
}

impl Role {
    /// Whether a shape in this role changes shape as its feature moves.
    pub fn bends(self) -> bool {
        matches!(
            self,
            Role::Eye(_)
                | Role::EyeDetail(_)
                | Role::Mouth
                | Role::MouthInside
                | Role::Brow(_)
                | Role::Nose
                | Role::Ear(_)
        )
    }
}

/// What the rigging found, by polygon name in drawing order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Recognized {
    pub roles: Vec<(Role, String)>,
    /// Each feature that was looked for and not found, and why.
    pub missing: Vec<String>,
    /// Where the rigged face draws differently from the drawing.
    pub notes: Vec<String>,
}

impl Recognized {
    /// The names with a role matching `pick`.
    pub fn named(&self, pick: impl Fn(Role) -> bool) -> Vec<&str> {
        self.roles
            .iter()
            .filter(|(r, _)| pick(*r))
            .map(|(_, n)| n.as_str())
            .collect()
    }

    /// Whether both eyes and the mouth were found.
    pub fn has_eyes_and_mouth(&self) -> bool {
        self.named(|r| matches!(r, Role::Eye(_))).len() == 2
            && self.named(|r| r == Role::Mouth).len() == 1
    }
}

/// What an import did.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    pub canvas: Vec2,
    /// Filled pieces read from the drawing.
    pub shapes: usize,
    pub rigging: Rigging,
    pub recognized: Recognized,
    /// What the reading approximated or left out.
    pub notes: Vec<String>,
}

/// Picks the roles one line of a report lists.
pub type Pick = fn(Role) -> bool;

/// The lines of a report (and of the Editor's list), in order: a label and
/// the roles it lists.
pub const REPORT_ROWS: [(&str, Pick); 12] = [
    ("face", |x| x == Role::Face),
    ("eyes (holes)", |x| matches!(x, Role::Eye(_))),
    ("pupils", |x| matches!(x, Role::Pupil(_))),
    ("eye details", |x| matches!(x, Role::EyeDetail(_))),
    ("mouth (hole)", |x| x == Role::Mouth),
    ("inside the mouth", |x| x == Role::MouthInside),
    ("brows", |x| matches!(x, Role::Brow(_))),
    ("nose", |x| x == Role::Nose),
    ("ears", |x| matches!(x, Role::Ear(_))),
    ("under the features (holes)", |x| x == Role::Under),
    ("left out (under the face)", |x| x == Role::Hidden),
    ("free shapes", |x| x == Role::Free),
];

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let r = &self.recognized;
        writeln!(
            f,
            "canvas {} x {} (the viewBox), {} shape(s), rigging {}",
            self.canvas.x,
            self.canvas.y,
            self.shapes,
            self.rigging.name()
        )?;
        let list = |names: Vec<&str>| -> String {
            if names.is_empty() {
                "none".into()
            } else {
                names
                    .iter()
                    .map(|n| format!("{n:?}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            }
        };
        for (label, pick) in REPORT_ROWS {
            if self.rigging == Rigging::Auto || label == "free shapes" {
                writeln!(f, "{label}: {}", list(r.named(pick)))?;
            }
        }
        for m in &r.missing {
            writeln!(f, "not found: {m}")?;
        }
        for n in r.notes.iter().chain(&self.notes) {
            writeln!(f, "note: {n}")?;
        }
        Ok(())
    }
}

/// A drawing made into a design.
#[derive(Debug, Clone)]
pub struct Imported {
    pub design: Design,
    pub report: Report,
}

/// Why a drawing could not be imported.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ImportError {
    #[error("not an SVG drawing: {0}")]
    NotSvg(String),
    #[error("the drawing has no filled shape (nothing with a visible fill or stroke)")]
    NoShape,
    #[error("{0}")]
    NoFace(String),
    #[error(
        "the drawing would need more than {limit} polygons; simplify it (merge or remove shapes) first"
    )]
    TooManyPolygons { limit: usize },
    #[error("the imported face does not pass the face file checks: {0}")]
    Invalid(String),
}

/// Imports an SVG drawing as a face called `name`.
pub fn svg(data: &[u8], name: &str, rigging: Rigging) -> Result<Imported, ImportError> {
    let drawing = shapes::read(data, TOLERANCE, MAX_POLYGONS).map_err(ImportError::NotSvg)?;
    if drawing.pieces.len() > MAX_POLYGONS {
        return Err(ImportError::TooManyPolygons {
            limit: MAX_POLYGONS,
        });
    }
    if drawing.pieces.is_empty() {
        return Err(ImportError::NoShape);
    }
    if !(drawing.size.x > 0.0 && drawing.size.y > 0.0) {
        return Err(ImportError::NotSvg("the drawing has no size".into()));
    }
    let (design, recognized) = match rigging {
        Rigging::Auto => rig::auto(&drawing, name).map_err(ImportError::NoFace)?,
        Rigging::None => rig::none(&drawing, name),
    };
    // The same checks the Animator makes when it loads the export.
    tfo::parse_design(&tfo::save(&design), name)
        .map_err(|e| ImportError::Invalid(e.to_string()))?;
    Ok(Imported {
        design,
        report: Report {
            canvas: drawing.size,
            shapes: drawing.pieces.len(),
            rigging,
            recognized,
            notes: drawing.notes,
        },
    })
}
