//! BML 1.0 on the wire: documents (a line whose first non-blank character
//! is `<` starts one; it may span lines and ends where its root element
//! closes), what they ask for as typed blocks, and the feedback sent back.
//!
//! | module | owns |
//! | --- | --- |
//! | `collect` | lines to documents: where one ends, the 64 KiB limit, the 2 s it may take |
//! | `tree` | a document's elements, namespaces resolved (quick-xml) |
//! | `parse` | elements to a [`Block`]: behaviours, sync references, constraints, and the warnings of what a face cannot do |
//! | [`feedback`] | `blockProgress`, `syncPointProgress`, `warningFeedback`, `predictionFeedback`: printed and read back |
//!
//! Scheduling and running blocks is the `bml` module's (the realizer);
//! this one only says what a document means.

mod collect;
pub mod feedback;
mod parse;
mod tree;

use std::fmt;

pub use collect::{Collector, DOCUMENT_WAIT, Piece};
pub use feedback::{Feedback, Warning, WarningType};
pub use parse::parse;

use crate::face::facs::Side;

/// The BML 1.0 namespace.
pub const NS: &str = "http://www.bml-initiative.org/bml/bml-1.0";
/// The core extensions' namespace (`faceFacs`).
/// The namespace of AsapRealizer's BML extensions (BMLT), whose
/// `audiofile` attribute on `<speech>` names a clip.
pub const BMLT: &str = "http://hmi.ewi.utwente.nl/bmlt";
/// The namespace of AsapRealizer's scheduling extensions (BMLA): the
/// block attributes of [`Sequencing`] and the `interrupt`, `activate` and
/// `parametervaluechange` behaviours.
pub const BMLA: &str = "http://www.asap-project.org/bmla";
pub const CORE_EXTENSIONS: &str = "http://www.bml-initiative.org/bml/coreextensions-1.0";
/// The longest document taken, in bytes.
pub const MAX_DOCUMENT: usize = 64 * 1024;
/// The latest a sync point may be, in seconds from its block's start.
pub const MAX_SECONDS: f64 = 3600.0;

/// What `? help` says of BML.
pub const HELP: &[&str] = &[
    "<bml id=\"b1\" ...>...</bml>: a BML 1.0 block (a line starting with <, to where its root closes; at most 64 KiB); feedback comes back as BML XML lines",
    "! feedback own|all|off: BML feedback for your blocks (the default), everyone's, or none; ! target NAME X Y|off: a gaze target, in degrees",
];

/// A document as received: its text, the block it asks for (None: it
/// could not be read, or has no id) and what was wrong with it.
#[derive(Debug, Clone, PartialEq)]
pub struct Document {
    pub source: String,
    pub block: Option<Block>,
    pub warnings: Vec<Warning>,
}

impl fmt::Display for Document {
    /// The document on one line (its line ends as blanks), as a client
    /// may send it.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let one_line: String = self
            .source
            .trim()
            .chars()
            .map(|c| if c == '\n' || c == '\r' { ' ' } else { c })
            .collect();
        f.write_str(&one_line)
    }
}

/// One `<bml>` block.
#[derive(Debug, Clone, PartialEq)]
pub struct Block {
    pub id: String,
    pub character: Option<String>,
    pub composition: Composition,
    pub behaviours: Vec<Behaviour>,
    pub constraints: Vec<Constraint>,
    pub sequencing: Sequencing,
}

/// When a block starts relative to other blocks, by AsapRealizer's BMLA
/// attributes on `<bml>` (each a list of block ids).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Sequencing {
    /// Starts once these have ended (`bmla:appendAfter`, or the
    /// composition `APPEND-AFTER(a,b)`).
    pub append_after: Vec<String>,
    /// Starts once these are ending: every behaviour past its relax
    /// (`bmla:chunkAfter`).
    pub chunk_after: Vec<String>,
    /// These (still waiting) start only once this one has ended
    /// (`bmla:prependBefore`).
    pub prepend_before: Vec<String>,
    /// These (still waiting) start once this one is ending
    /// (`bmla:chunkBefore`).
    pub chunk_before: Vec<String>,
    /// Preplanned blocks this one activates as it starts (`bmla:onStart`).
    pub on_start: Vec<String>,
    /// Blocks this one interrupts as it starts (`bmla:interrupt`).
    pub interrupt: Vec<String>,
    /// Planned now, started only when activated (`bmla:preplan="true"`).
    pub preplan: bool,
}

impl Sequencing {
    /// Whether the block waits on other blocks before it starts.
    pub fn waits(&self) -> bool {
        self.preplan || !self.append_after.is_empty() || !self.chunk_after.is_empty()
    }
}

/// How a block joins the blocks already there.
#[derive(Debug, Clone, Copy, PartialEq, Eq, strum::EnumString, strum::IntoStaticStr)]
#[strum(ascii_case_insensitive)]
pub enum Composition {
    /// Alongside what runs (the default).
    #[strum(serialize = "MERGE")]
    Merge,
    /// When every earlier block has ended.
    #[strum(serialize = "APPEND")]
    Append,
    /// Everything running ends; then this block starts.
    #[strum(serialize = "REPLACE")]
    Replace,
}

/// One behaviour of a block.
#[derive(Debug, Clone, PartialEq)]
pub struct Behaviour {
    pub id: String,
    pub what: What,
    /// The sync attributes given, in the document's order.
    pub syncs: Vec<(String, TimeRef)>,
    /// Inside `<required>`: the block fails without it.
    pub required: bool,
}

/// What a behaviour does.
#[derive(Debug, Clone, PartialEq)]
pub enum What {
    /// `faceLexeme`, `face`, `faceFacs`: an expression that attacks,
    /// holds and releases; `amount` 0..=1.
    Face { parts: Vec<FacePart>, amount: f32 },
    /// `faceShift`: the face's rest changes, lastingly.
    FaceShift { parts: Vec<FacePart>, amount: f32 },
    /// `gaze`: look at a target, then back.
    Gaze(Gaze),
    /// `gazeShift`: look at a target from now on.
    GazeShift(Gaze),
    /// `head`: a nod, shake or tilt.
    Head {
        lexeme: HeadLexeme,
        repetition: u32,
        amount: f32,
    },
    /// `headDirectionShift`: turn the head toward a target, lastingly.
    HeadDirectionShift { target: String },
    /// `speech`: the text, with its `<sync id>` points as the number of
    /// words before each; `clip` when the voice is a clip of the clips
    /// folder (`bmlt:audiofile="NAME"`), whose transcript the text is.
    Speech {
        text: String,
        marks: Vec<(String, String)>,
        clip: Option<String>,
    },
    /// `wait`: a pause.
    Wait,
    /// `bmla:interrupt`: block `target` ends at this one's start (only
    /// the behaviours in `include`, or all but those in `exclude`).
    Interrupt {
        target: String,
        include: Vec<String>,
        exclude: Vec<String>,
    },
    /// `bmla:activate`: the preplanned block `target` starts.
    Activate { target: String },
    /// `bmla:parametervaluechange`: behaviour `behaviour` of block
    /// `block` changes as `to` says, from this one's start to its end.
    Change {
        block: String,
        behaviour: String,
        to: Change,
    },
}

/// What a `parametervaluechange` changes of a running behaviour.
#[derive(Debug, Clone, PartialEq)]
pub enum Change {
    /// A face or head behaviour's `amount`: from `initial` (None: where it
    /// is) to `value`, linearly.
    Amount { initial: Option<f32>, value: f32 },
    /// A gaze's, gazeShift's or headDirectionShift's `target`: it turns to
    /// this one.
    Target(String),
}

impl What {
    /// The sync points of this behaviour, in time order (a speech's own
    /// marks come between its start and end).
    pub fn sync_names(&self) -> Vec<String> {
        let fixed: &[&str] = match self {
            What::Face { .. } => &["start", "attackPeak", "relax", "end"],
            What::Gaze(_) => &["start", "ready", "relax", "end"],
            What::Head { .. } => &[
                "start",
                "ready",
                "strokeStart",
                "stroke",
                "strokeEnd",
                "relax",
                "end",
            ],
            What::FaceShift { .. }
            | What::GazeShift(_)
            | What::HeadDirectionShift { .. }
            | What::Wait
            | What::Interrupt { .. }
            | What::Activate { .. }
            | What::Change { .. } => &["start", "end"],
            What::Speech { marks, .. } => {
                let mut names = vec!["start".to_string()];
                names.extend(marks.iter().map(|(id, _)| id.clone()));
                names.push("end".to_string());
                return names;
            }
        };
        fixed.iter().map(|s| s.to_string()).collect()
    }

    /// The element's name, as feedback and warnings spell it.
    pub fn element(&self) -> &'static str {
        match self {
            What::Face { .. } => "face",
            What::FaceShift { .. } => "faceShift",
            What::Gaze(_) => "gaze",
            What::GazeShift(_) => "gazeShift",
            What::Head { .. } => "head",
            What::HeadDirectionShift { .. } => "headDirectionShift",
            What::Speech { .. } => "speech",
            What::Wait => "wait",
            What::Interrupt { .. } => "interrupt",
            What::Activate { .. } => "activate",
            What::Change { .. } => "parametervaluechange",
        }
    }
}

/// One part of a face behaviour.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FacePart {
    Lexeme(Lexeme),
    /// An action unit of the face's FACS table, on a side.
    Facs {
        unit: u8,
        side: Side,
    },
}

/// The 17 face lexemes of BML 1.0, then toonface's own for a nose and
/// ears (a face without them shows AU 9's fallback for `WRINKLE_NOSE` and
/// warns for the others).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, strum::EnumString, strum::IntoStaticStr, strum::VariantArray,
)]
#[strum(serialize_all = "SCREAMING_SNAKE_CASE")]
pub enum Lexeme {
    ObliqueBrows,
    RaiseBrows,
    RaiseLeftBrow,
    RaiseRightBrow,
    LowerBrows,
    LowerLeftBrow,
    LowerRightBrow,
    LowerMouthCorners,
    LowerLeftMouthCorner,
    LowerRightMouthCorner,
    RaiseMouthCorners,
    RaiseRightMouthCorner,
    RaiseLeftMouthCorner,
    OpenMouth,
    OpenLips,
    WidenEyes,
    CloseEyes,
    WrinkleNose,
    FlareNostrils,
    PrickEars,
    EarsBack,
    DroopEars,
}

impl Lexeme {
    /// The action units that show it (side: the character's own left or
    /// right, as BML and FACS both mean it).
    pub fn units(self) -> Vec<(u8, Side)> {
        use Lexeme as L;
        use Side::{Both, Left, Right};
        match self {
            L::ObliqueBrows => vec![(1, Both), (4, Both)],
            L::RaiseBrows => vec![(1, Both), (2, Both)],
            L::RaiseLeftBrow => vec![(1, Left), (2, Left)],
            L::RaiseRightBrow => vec![(1, Right), (2, Right)],
            L::LowerBrows => vec![(4, Both)],
            L::LowerLeftBrow => vec![(4, Left)],
            L::LowerRightBrow => vec![(4, Right)],
            L::LowerMouthCorners => vec![(15, Both)],
            L::LowerLeftMouthCorner => vec![(15, Left)],
            L::LowerRightMouthCorner => vec![(15, Right)],
            L::RaiseMouthCorners => vec![(12, Both)],
            L::RaiseRightMouthCorner => vec![(12, Right)],
            L::RaiseLeftMouthCorner => vec![(12, Left)],
            L::OpenMouth => vec![(26, Both), (27, Both)],
            L::OpenLips => vec![(25, Both)],
            L::WidenEyes => vec![(5, Both)],
            L::CloseEyes => vec![(43, Both)],
            L::WrinkleNose => vec![(9, Both)],
            L::FlareNostrils => vec![(38, Both)],
            L::PrickEars => vec![(101, Both)],
            L::EarsBack => vec![(103, Both)],
            L::DroopEars => vec![(105, Both)],
        }
    }
}

/// `head`'s lexemes a face can show.
#[derive(Debug, Clone, Copy, PartialEq, Eq, strum::EnumString, strum::IntoStaticStr)]
#[strum(serialize_all = "SCREAMING_SNAKE_CASE")]
pub enum HeadLexeme {
    Nod,
    Shake,
    Tilt,
}

/// Where a gaze goes and what moves.
#[derive(Debug, Clone, PartialEq)]
pub struct Gaze {
    pub target: String,
    /// EYES moves the pupils; anything above adds the head.
    pub with_head: bool,
    /// `offsetAngle` (degrees) toward `offsetDirection`, as (x, y) degrees.
    pub offset: (f32, f32),
}

/// A sync attribute's value.
#[derive(Debug, Clone, PartialEq)]
pub enum TimeRef {
    /// Seconds from the block's start.
    At(f64),
    /// Another sync point, plus `offset` seconds.
    Sync {
        block: Option<String>,
        behaviour: String,
        sync: String,
        offset: f64,
    },
}

impl fmt::Display for TimeRef {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TimeRef::At(t) => write!(f, "{t}"),
            TimeRef::Sync {
                block,
                behaviour,
                sync,
                offset,
            } => {
                if let Some(b) = block {
                    write!(f, "{b}:")?;
                }
                write!(f, "{behaviour}:{sync}")?;
                if *offset > 0.0 {
                    write!(f, "+{offset}")?;
                } else if *offset < 0.0 {
                    write!(f, "{offset}")?;
                }
                Ok(())
            }
        }
    }
}

/// A `<constraint>`'s parts.
#[derive(Debug, Clone, PartialEq)]
pub enum Constraint {
    /// These sync points at one time.
    Synchronize { id: String, points: Vec<TimeRef> },
    /// `points` no later than `reference`.
    Before {
        id: String,
        reference: TimeRef,
        points: Vec<TimeRef>,
    },
    /// `points` no earlier than `reference`.
    After {
        id: String,
        reference: TimeRef,
        points: Vec<TimeRef>,
    },
}
