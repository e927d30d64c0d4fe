//! `?` records: `? state`, `? motors`, `? stats`, `? expressions`,
//! `? frame [WxH]`. Parsed and printed; the answers are in [`super::json`]
//! (and a frame's in [`super::reply::Reply::Frame`]).

use std::fmt;

use super::lex::{err, words};
use super::{Record, RecordError};

/// What `? help` says of `?` records.
pub const HELP: &[&str] = &[
    "? state | ? motors | ? stats | ? expressions: answered in one line of JSON",
    "? frame [WxH]: the face as a PNG, one line: FRAME WxH BASE64",
    "? faces: the stage's faces as JSON: name, place, whether it speaks, what it attends to, which one you address",
    "? help: these lines",
];

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Query {
    State,
    Motors,
    Stats,
    /// The face's expressions and action units.
    Expressions,
    /// The current frame as a PNG, rendered on demand: at the shown size,
    /// or at `width × height`.
    Frame {
        size: Option<(u32, u32)>,
    },
    /// One line per record kind and setting.
    Help,
    /// The stage's faces.
    Faces,
}

/// The largest `? frame WxH` side, in pixels.
pub const MAX_FRAME_SIDE: u32 = 4096;

pub(super) fn parse(rest: &[char], col0: usize) -> Result<Record, RecordError> {
    let w = words(rest, col0);
    let names: Vec<&str> = w.iter().map(|(_, s)| s.as_str()).collect();
    let query = match names.as_slice() {
        ["state"] => Query::State,
        ["motors"] => Query::Motors,
        ["stats"] => Query::Stats,
        ["expressions"] => Query::Expressions,
        ["help"] => Query::Help,
        ["faces"] => Query::Faces,
        ["frame"] => Query::Frame { size: None },
        ["frame", size] => match parse_size(size) {
            Some(size) => Query::Frame { size: Some(size) },
            None => {
                return Err(err(
                    w[1].0,
                    format!(
                        "frame size {size:?} is not one; a frame size is WIDTHxHEIGHT, each 1 to {MAX_FRAME_SIDE}"
                    ),
                ));
            }
        },
        [] => return Err(err(col0 - 1, format!("empty query; {QUERIES}"))),
        [name, ..] if KNOWN.contains(name) => {
            return Err(err(
                w[1].0,
                format!("unexpected {:?} after ? {name}; {QUERIES}", w[1].1),
            ));
        }
        [name, ..] => {
            let near = near_queries(name);
            return Err(err(
                w[0].0,
                format!("unknown query {name:?}{near}; {QUERIES}"),
            ));
        }
    };
    Ok(Record::Query(query))
}

/// The queries, as errors list them.
const QUERIES: &str =
    "the queries are ? state, ? motors, ? stats, ? expressions, ? faces, ? frame [WxH] and ? help";
/// The queries that take nothing after them.
const KNOWN: [&str; 6] = ["state", "motors", "stats", "expressions", "faces", "help"];

/// `; did you mean ? stats` for a query cut short or run on (`stat`,
/// `statess`), naming each that fits; nothing when none does.
fn near_queries(typed: &str) -> String {
    if typed.chars().count() < 2 {
        return String::new();
    }
    let near: Vec<String> = KNOWN
        .iter()
        .chain(&["frame"])
        .filter(|q| q.starts_with(typed) || typed.starts_with(**q))
        .map(|q| format!("? {q}"))
        .collect();
    match near.as_slice() {
        [] => String::new(),
        [one] => format!("; did you mean {one}"),
        [first @ .., last] => format!("; did you mean {} or {last}", first.join(", ")),
    }
}

/// `640x480`, each side 1 to [`MAX_FRAME_SIDE`].
fn parse_size(s: &str) -> Option<(u32, u32)> {
    let (w, h) = s.split_once(['x', 'X'])?;
    let side = |t: &str| {
        t.parse::<u32>()
            .ok()
            .filter(|v| (1..=MAX_FRAME_SIDE).contains(v))
    };
    Some((side(w)?, side(h)?))
}

impl fmt::Display for Query {
    /// The query after its `? `.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Query::State => f.write_str("state"),
            Query::Motors => f.write_str("motors"),
            Query::Stats => f.write_str("stats"),
            Query::Expressions => f.write_str("expressions"),
            Query::Help => f.write_str("help"),
            Query::Faces => f.write_str("faces"),
            Query::Frame { size: None } => f.write_str("frame"),
            Query::Frame { size: Some((w, h)) } => write!(f, "frame {w}x{h}"),
        }
    }
}
