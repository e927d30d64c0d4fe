//! The wire format: the Animator's ASCII protocol (section 4.2), its
//! extensions, and every line the Animator sends back. This module is the
//! one place that says what a line looks like, both ways.
//!
//! | module | owns |
//! | --- | --- |
//! | `lines` | bytes to lines: CR LF, CR NUL, a lone CR or LF end a line; telnet IAC dropped; a line over 4 KiB or not UTF-8 is an error |
//! | `lex` | words with their columns, numbers, quoted text (shared by the parsers) |
//! | [`motor`] | `#` records: `# 3 1 100 500` (the paper's form) or `# Elu 0 500 [EASE]` |
//! | [`speech`] | `$` records: `$ "text"`, `$+ "text"` (queued), `$ 0 0 "text" 0` |
//! | [`audio`] | `&` records: a clip (`& hello.wav`), a stream (`&<`, `&=`, `&~`, `&.`) |
//! | [`expression`] | `@` records: `@ happy 80 400`, `@ 1+2+5 100 300` |
//! | [`query`] | `?` records: `? state`, `? motors`, `? stats`, `? expressions`, `? frame [WxH]` |
//! | [`setting`] | `!` records: `! ack`, `! watch`, `! notify`, `! idle`, `! viewer`, `! console`; `! auth` (the server's) |
//! | [`reply`] | the lines sent back: `OK`, `WARN`, `ERR col N:`, `SPEECH`, `FRAME`, JSON, as a typed [`Reply`] |
//! | [`bml`] | BML 1.0 documents (a line starting with `<`, to where its root closes), their blocks, and the feedback lines |
//! | [`json`] | the JSON answers (`? state`, `? motors`, `? stats`, `? expressions`) as serde structs |
//!
//! [`parse_line`] turns a line into its records; several may share a line
//! (`# 7 1 0 500 # 8 1 0 500`; a `#` inside quoted speech is text), `?`,
//! `!` and `&` records take a line each. A bad record is an error naming its
//! column; the good records on the same line still count. Each family
//! prints its records too ([`Record`]'s `Display`), so that what the
//! console, `record` and the tests send is what the parser reads.

pub mod audio;
pub mod bml;
pub mod expression;
pub mod json;
mod lex;
mod lines;
pub mod motor;
pub mod query;
pub mod reply;
pub mod setting;
pub mod speech;

use std::fmt;

pub use audio::AudioRecord;
pub use expression::{ExpressionRecord, ExpressionRef};
pub use lines::{Line, LineReader};
pub use motor::MotorRecord;
pub use query::{MAX_FRAME_SIDE, Query};
pub use reply::Reply;
pub use setting::{FeedbackScope, Setting, auth_secret};
pub use speech::SpeechRecord;

use crate::scheduler::Ease;

/// The longest EXEC-TIME accepted: an hour.
pub const MAX_EXEC_MS: f64 = 3_600_000.0;

/// Longest line accepted, in bytes (without its end-of-line).
pub const MAX_LINE: usize = 4096;

/// One thing a client asked for.
#[derive(Debug, Clone, PartialEq)]
pub enum Record {
    /// `# Brl 100 300`: move a motor.
    Motor(MotorRecord),
    /// `@ happy 80 400`: blend an expression in.
    Expression(ExpressionRecord),
    /// `$ "Hello"`: speak.
    Speech(SpeechRecord),
    /// `& hello.wav`, `&< 22050 1 s16`...: speak with audio from elsewhere.
    Audio(AudioRecord),
    Query(Query),
    Set(Setting),
    /// A BML document (read as far as it could be: its warnings go back
    /// as feedback).
    Bml(Box<bml::Document>),
}

impl fmt::Display for Record {
    /// The record as a client sends it: `parse_line` reads it back as the
    /// same record.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Record::Motor(m) => write!(f, "{m}"),
            Record::Expression(e) => write!(f, "{e}"),
            Record::Speech(s) => write!(f, "{s}"),
            Record::Audio(a) => write!(f, "{a}"),
            Record::Query(q) => write!(f, "? {q}"),
            Record::Set(s) => write!(f, "! {s}"),
            Record::Bml(d) => write!(f, "{d}"),
        }
    }
}

/// ` EASE` after an EXEC-TIME, or nothing for the default (linear).
fn ease_suffix(ease: Ease) -> String {
    match ease {
        Ease::Linear => String::new(),
        e => format!(" {}", e.name()),
    }
}

/// What `? help` answers: one line per record kind and setting.
pub fn help() -> impl Iterator<Item = &'static str> {
    [
        motor::HELP,
        speech::HELP,
        audio::HELP,
        expression::HELP,
        query::HELP,
        setting::HELP,
        bml::HELP,
    ]
    .into_iter()
    .flatten()
    .copied()
}

impl Record {
    /// What the record costs a client's budget of work per loop: a motor
    /// record or a setting 1, speech 4 (it is planned syllable by
    /// syllable), a query 16 (its reply is built and serialized).
    pub fn cost(&self) -> u32 {
        match self {
            Record::Motor(_) | Record::Expression(_) | Record::Set(_) => 1,
            Record::Speech(_) => 4,
            // A chunk is decoded and heard on the voice's thread.
            Record::Audio(_) => 1,
            // Scheduled as a whole (and its speech planned).
            Record::Bml(_) => 16,
            // A frame is rendered and encoded: a loop's whole budget.
            Record::Query(Query::Frame { .. }) => 256,
            Record::Query(_) => 16,
        }
    }
}

/// A record that could not be understood, and where.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RecordError {
    /// 1-based column (character) where the problem is.
    pub col: usize,
    pub message: String,
}

impl std::fmt::Display for RecordError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "col {}: {}", self.col, self.message)
    }
}

/// Whether a connection's first line is an HTTP request (a page in a
/// browser posting to the animator's port): such a connection is refused
/// and nothing on it runs.
pub fn looks_like_http(first_line: &str) -> bool {
    const METHODS: [&str; 9] = [
        "GET ", "POST ", "PUT ", "HEAD ", "DELETE ", "OPTIONS ", "PATCH ", "CONNECT ", "TRACE ",
    ];
    let l = first_line.trim_start();
    METHODS.iter().any(|m| l.starts_with(m)) || l.to_ascii_lowercase().starts_with("host:")
}

/// Parses one line into its records, good and bad, in order.
pub fn parse_line(line: &str) -> Vec<Result<Record, RecordError>> {
    parse_records(line).into_iter().map(|(_, r)| r).collect()
}

/// [`parse_line`], with the 1-based column each record starts at (where
/// the engine's own refusals of it point).
pub fn parse_records(line: &str) -> Vec<(usize, Result<Record, RecordError>)> {
    let chars: Vec<char> = line.chars().collect();
    let start = chars
        .iter()
        .position(|c| !c.is_whitespace())
        .unwrap_or(chars.len());
    match chars.get(start) {
        Some('?') => return vec![(start + 1, query::parse(&chars[start + 1..], start + 2))],
        Some('!') => return vec![(start + 1, setting::parse(&chars[start + 1..], start + 2))],
        Some('&') => return vec![(start + 1, audio::parse(&chars[start + 1..], start + 2))],
        _ => {}
    }
    let mut out = Vec::new();
    let mut i = start;
    while i < chars.len() {
        let c = chars[i];
        if c.is_whitespace() {
            i += 1;
            continue;
        }
        let (record, end) = match c {
            '#' => {
                let end = lex::next_record(&chars, i + 1);
                (motor::parse(&chars[i + 1..end], i + 2), end)
            }
            '$' => speech::parse(&chars, i + 1),
            '@' => {
                let end = lex::next_record(&chars, i + 1);
                (expression::parse(&chars[i + 1..end], i + 2), end)
            }
            _ => {
                let end = lex::next_record(&chars, i);
                let junk: String = chars[i..end].iter().collect();
                let message = format!("{:?} is not a record; {RECORD_KINDS}", junk.trim());
                (
                    Err(RecordError {
                        col: i + 1,
                        message,
                    }),
                    end,
                )
            }
        };
        out.push((i + 1, record));
        i = end;
    }
    out
}

/// What a record starts with, as errors say it.
pub const RECORD_KINDS: &str = "a record starts with # (motor), $ (speech), & (audio), @ (expression), ? (query) or ! (setting), and a line starting with < is a BML document";

#[cfg(test)]
mod tests;
