//! `$` records: `$ "text"` or `$ text` speaks at once, interrupting;
//! `$+ "text"` waits for what is being said; the paper's generic form
//! `$ 0 0 "text" 0` speaks the text. Parsed and printed.

use std::fmt;

use super::lex::{closing, err, quoted};
use super::{Record, RecordError};

/// The forms of a speech record, as errors say them.
const SPEECH: &str =
    "a speech record is $ \"TEXT\", $ TEXT, or $+ \"TEXT\" to wait for what is being said";

/// What `? help` says of `$` records.
pub const HELP: &[&str] = &[
    "$ \"TEXT\" or $ TEXT: say it now, interrupting; $+ \"TEXT\": say it after what is being said (! notify on tells each word)",
];

/// A `$` record starting after the `$` at index `from`; returns the record
/// and where the next one may start. Quoted text may hold `\"` and `\\`;
/// unquoted text runs to the end of the line, or to a record code that
/// stands alone between spaces (` # `, ` $ `), so `$ I owe you $5` is one
/// utterance. The paper's generic form, `$ 0 0 "Hello" 0`, speaks the text.
pub(super) fn parse(chars: &[char], from: usize) -> (Result<Record, RecordError>, usize) {
    let queue = chars.get(from) == Some(&'+');
    let from = if queue { from + 1 } else { from };
    let mut i = from;
    while i < chars.len() && chars[i].is_whitespace() {
        i += 1;
    }
    if let Some((text, end)) = generic_form(chars, i) {
        return (Ok(Record::Speech(SpeechRecord { text, queue })), end);
    }
    if chars.get(i) == Some(&'"') {
        return match quoted(chars, i) {
            Some((text, _)) if text.trim().is_empty() => {
                let end = closing(chars, i);
                (Err(err(i + 1, format!("empty speech text; {SPEECH}"))), end)
            }
            Some((text, end)) => (Ok(Record::Speech(SpeechRecord { text, queue })), end),
            None => (
                Err(err(
                    i + 1,
                    "quoted speech text has no closing \"; end it with \" (and write \\\" for a quote inside it)",
                )),
                chars.len(),
            ),
        };
    }
    let end = standalone_record(chars, i);
    let text: String = chars[i..end].iter().collect::<String>().trim().to_string();
    if text.is_empty() {
        return (
            Err(err(from, format!("empty speech text after $; {SPEECH}"))),
            end,
        );
    }
    (Ok(Record::Speech(SpeechRecord { text, queue })), end)
}

/// Index of the next record code standing alone (`#`, `$` or `$+` with
/// whitespace before and after), or the end of the line.
fn standalone_record(chars: &[char], from: usize) -> usize {
    let alone = |p: usize, len: usize| {
        p > from
            && chars[p - 1].is_whitespace()
            && chars.get(p + len).is_none_or(|c| c.is_whitespace())
    };
    (from..chars.len())
        .find(|&p| match chars[p] {
            '#' => alone(p, 1),
            '$' if chars.get(p + 1) == Some(&'+') => alone(p, 2),
            '$' => alone(p, 1),
            _ => false,
        })
        .unwrap_or(chars.len())
}

/// The paper's generic record form for speech, `0 0 "text" 0` (control
/// point, direction, the text as ABS-POS, EXEC-TIME), from `i`.
fn generic_form(chars: &[char], i: usize) -> Option<(String, usize)> {
    let rest: String = chars[i..].iter().collect();
    let mut parts = rest.splitn(3, char::is_whitespace);
    let (a, b) = (parts.next()?, parts.next()?);
    a.parse::<f64>().ok()?;
    b.parse::<f64>().ok()?;
    let open = i + a.chars().count() + 1 + b.chars().count();
    let open = (open..chars.len()).find(|&p| !chars[p].is_whitespace())?;
    if chars[open] != '"' {
        return None;
    }
    let (text, after) = quoted(chars, open)?;
    // The EXEC-TIME after the text, then the record's end.
    let tail: String = chars[after..standalone_record(chars, after)]
        .iter()
        .collect();
    tail.trim().parse::<f64>().ok()?;
    Some((text, standalone_record(chars, after)))
}

/// A `$` record: speak `text`, at once, interrupting (`$`), or after
/// what is being said (`$+`, `queue`).
#[derive(Debug, Clone, PartialEq)]
pub struct SpeechRecord {
    pub text: String,
    pub queue: bool,
}

impl fmt::Display for SpeechRecord {
    /// `$ "text"` or `$+ "text"`, with `"` and `\` escaped.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let escaped = self.text.replace('\\', "\\\\").replace('"', "\\\"");
        write!(f, "${} \"{escaped}\"", if self.queue { "+" } else { "" })
    }
}
