//! The JSON replies of the protocol: `? state` (and the `! watch` stream),
//! `? motors` and `? stats`, as serde structs. The engine serializes them and
//! the console (and the tests) deserialize them, so the two cannot drift
//! apart. Fields are in alphabetical order, as the wire format has always
//! had them.

use serde::{Deserialize, Serialize};

use crate::face::Motor;

/// An f32 as the shortest decimal that reads back as it, for JSON (so 0.1
/// prints as 0.1, not 0.10000000149011612).
pub fn short(v: f32) -> f64 {
    format!("{v}").parse::<f64>().unwrap_or(f64::NAN)
}

/// One motor in `? state`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MotorNow {
    pub code: Motor,
    pub cp: u8,
    pub dir: u8,
    /// What each layer above the base adds now (`speech`: the mouth while
    /// speaking); only the layers that add something.
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub layers: std::collections::BTreeMap<String, f64>,
    /// The base layer's slices still queued.
    pub pending: u64,
    /// The base layer's target: what the clients asked for.
    pub target: f64,
    /// Where the motor is drawn: every layer added, within the range.
    pub value: f64,
}

/// What speech is doing, in `? state`. Fields a client does not find
/// read as their defaults.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct SpeechStatus {
    pub queued: usize,
    pub speaking: bool,
    /// Whether the synthesizer holds its input off (XOFF or CTS) for
    /// longer than the serial side waits; what waited for it was dropped.
    pub stalled: bool,
    pub synthesizer: String,
    /// What is being said, or what was said last ([`shown`]: at most
    /// [`SHOWN`] characters).
    pub text: Option<String>,
    /// `index marks`, `estimate` or `idle`.
    pub timing: String,
    pub word: Option<String>,
    /// The DECtalk's start latency (Ctrl-K to its first word), as learned
    /// on this connection (ms).
    #[serde(default)]
    pub unit_latency_ms: Option<f64>,
    /// Its speaking rate, as learned.
    #[serde(default)]
    pub unit_syllables_per_second: Option<f64>,
    /// The word (1-based) whose mouth motion the face is on.
    #[serde(default)]
    pub mouth_word: Option<u32>,
    /// The audio voice being heard (`clip hello.wav`, `stream 22050 1
    /// s16`), when one is.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub audio: Option<String>,
}

/// `? state`, and each line of `! watch on`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct State {
    pub clients: usize,
    /// The expressions on the face, with their intensities (percent).
    #[serde(default)]
    pub expressions: Vec<ExpressionNow>,
    /// The face's name (on a stage, what `! face NAME` takes).
    #[serde(default)]
    pub face: String,
    pub frame: u64,
    #[serde(default)]
    pub idle: IdleStatus,
    pub late: u64,
    pub loop_ms: f64,
    pub motors: Vec<MotorNow>,
    pub speech: SpeechStatus,
}

/// One expression in `? state`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExpressionNow {
    /// Percent, now.
    pub intensity: f64,
    pub name: String,
    /// Percent, where it is blending to.
    pub target: f64,
}

/// Idle behaviour in `? state`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct IdleStatus {
    /// Blinks so far.
    pub blinks: u64,
    pub liveliness: f64,
    pub on: bool,
    /// Where the viewer is (degrees), when a client said.
    pub viewer: Option<[f64; 2]>,
}

/// One action unit in `? expressions`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UnitInfo {
    pub au: u8,
    pub name: String,
    /// Motor code to offset at full intensity (percent points or degrees).
    pub offsets: std::collections::BTreeMap<String, f64>,
}

/// One expression in `? expressions`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExpressionInfo {
    pub name: String,
    /// Its action units, as `@` takes them (`6C+12`).
    pub units: String,
}

/// `? expressions`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Expressions {
    pub expressions: Vec<ExpressionInfo>,
    /// The face's name on the stage, as in `? state`.
    pub face: String,
    /// The name its file gives it.
    #[serde(default)]
    pub title: String,
    pub units: Vec<UnitInfo>,
}

/// One motor in `? motors`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MotorInfo {
    pub code: Motor,
    pub cp: u8,
    pub dir: u8,
    pub max: f64,
    pub min: f64,
    pub name: String,
    pub rest: f64,
    /// `percent` or `degrees`.
    pub unit: String,
}

/// `? motors`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Motors {
    /// The face's name on the stage, as in `? state`.
    pub face: String,
    pub motors: Vec<MotorInfo>,
    /// The name its file gives it.
    #[serde(default)]
    pub title: String,
}

/// Percentiles of the last samples of a quantity (ms), rounded to µs.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Percentiles {
    pub max: Option<f64>,
    pub p50: Option<f64>,
    pub p99: Option<f64>,
    /// Samples taken in all (more than are kept).
    pub samples: u64,
}

/// `? stats`. `records` and `peers` tell it from the other replies; the
/// rest read as their defaults when missing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Stats {
    /// How many clients are connected, as in `? state`.
    #[serde(default)]
    pub clients: usize,
    #[serde(default)]
    pub dropped_replies: u64,
    #[serde(default)]
    pub errors: u64,
    #[serde(default)]
    pub frame: u64,
    #[serde(default)]
    pub jitter_ms: Percentiles,
    #[serde(default)]
    pub late: u64,
    #[serde(default)]
    pub latency_ms: Percentiles,
    #[serde(default)]
    pub loop_ms: f64,
    /// The connected clients' addresses.
    pub peers: Vec<String>,
    pub records: u64,
    #[serde(default)]
    pub render_ms: Percentiles,
    #[serde(default)]
    pub uptime_s: f64,
}

/// Any JSON reply, as a client reads it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Answer {
    Expressions(Expressions),
    Motors(Motors),
    Stats(Stats),
    State(State),
    /// `? faces`.
    Faces(Vec<FaceInfo>),
}

impl Answer {
    /// Reads one reply line; None when it is not one of ours.
    pub fn parse(line: &str) -> Option<Answer> {
        serde_json::from_str(line).ok()
    }
}

/// Writes a reply as one line of JSON.
/// The most characters of a client's text a reply shows.
pub const SHOWN: usize = 200;

/// `text` as replies show it: its first [`SHOWN`] characters, and how many
/// more there were. (A speech record may be 4 KiB of control bytes, each
/// six bytes once escaped in JSON; watchers get one such line a loop.)
pub fn shown(text: &str) -> String {
    let n = text.chars().count();
    if n <= SHOWN {
        return text.to_string();
    }
    let head: String = text.chars().take(SHOWN).collect();
    format!("{head}… ({} more characters)", n - SHOWN)
}

pub fn to_line(reply: &impl Serialize) -> String {
    // Serializing plain structs of numbers and strings cannot fail.
    serde_json::to_string(reply).unwrap_or_else(|e| format!("ERR cannot write the reply: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_texts_are_shown_cut() {
        assert_eq!(shown("hello"), "hello");
        let long = "\u{1}".repeat(4000);
        let s = shown(&long);
        assert!(s.ends_with("… (3800 more characters)"), "{s}");
        let status = SpeechStatus {
            text: Some(s),
            ..SpeechStatus::default()
        };
        assert!(to_line(&status).len() < 1400, "{}", to_line(&status).len());
    }

    #[test]
    fn replies_read_back_as_the_right_kind() {
        let motors = Motors {
            face: "f".into(),
            motors: vec![MotorInfo {
                code: Motor::Brl,
                cp: 3,
                dir: 1,
                max: 100.0,
                min: 0.0,
                name: "brow".into(),
                rest: 40.0,
                unit: "percent".into(),
            }],
            title: "F".into(),
        };
        let line = to_line(&motors);
        assert!(
            line.starts_with(r#"{"face":"f","motors":[{"code":"Brl","cp":3"#),
            "{line}"
        );
        assert_eq!(Answer::parse(&line), Some(Answer::Motors(motors)));
        let state = State {
            clients: 1,
            expressions: vec![ExpressionNow {
                intensity: 40.0,
                name: "happy".into(),
                target: 80.0,
            }],
            face: "f".into(),
            frame: 2,
            idle: IdleStatus::default(),
            late: 0,
            loop_ms: 16.667,
            motors: vec![MotorNow {
                code: Motor::Mb,
                cp: 12,
                dir: 1,
                layers: [("speech".to_string(), -20.0)].into(),
                pending: 3,
                target: 0.1,
                value: short(0.1),
            }],
            speech: SpeechStatus::default(),
        };
        let line = to_line(&state);
        assert!(line.contains(r#""value":0.1}"#), "{line}");
        assert!(
            line.contains(r#""layers":{"speech":-20.0},"pending":3"#),
            "{line}"
        );
        assert_eq!(Answer::parse(&line), Some(Answer::State(state)));
        assert_eq!(Answer::parse("{not json"), None);
        assert_eq!(Answer::parse(r#"{"code":"Xx"}"#), None);
    }
}

/// One face of `? faces` (the answer is a list of them).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FaceInfo {
    /// The face's name on the stage (what `! face NAME` takes).
    pub name: String,
    /// The name its file gives it.
    pub title: String,
    /// Its cell: x, y, width, height as fractions of the frame.
    pub place: [f32; 4],
    pub speaking: bool,
    /// `auto`, `off` or a face's name.
    pub attend: String,
    /// The face it looks at now, if any.
    pub attending: Option<String>,
    /// Whether the asking client's records go to it.
    pub addressed: bool,
}
