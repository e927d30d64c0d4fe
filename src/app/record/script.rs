//! `record`'s scripts: timed lines of records (BML documents across
//! lines too), read into [`Script`]s; every problem is `FILE:LINE:COL`.

use crate::protocol::bml::{self, Collector, Piece, WarningType};
use crate::protocol::{Record, parse_records};

use super::RecordingError;

/// The longest animation `record` makes, in seconds: ten minutes (video
/// streams to ffmpeg, so only an APNG's own bytes grow with the length).
pub const MAX_SECONDS: f64 = 600.0;

#[derive(Debug, Clone, PartialEq)]
pub struct Script {
    /// The script's name, for messages (`FILE:LINE: ...`).
    pub file: String,
    /// What is played, in time order.
    pub events: Vec<Event>,
    pub end_us: Option<u64>,
}

/// One `at` line: its time, its line in the script, its records (each
/// with the column it starts at).
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    pub at_us: u64,
    pub line: usize,
    /// The face its records address (a `face NAME` line before it).
    pub face: Option<String>,
    pub records: Vec<(usize, Record)>,
}

/// An `at` line's records (each with its column), from the text after
/// its time (at column `col`) and, for a BML document, the lines it
/// spans; what cannot be read goes to `problems` as `FILE:LINE:COL`.
fn at_records<'a>(
    rest: &str,
    lines: &mut impl Iterator<Item = (usize, &'a str)>,
    (file, line_no, col): (&str, usize, usize),
    problems: &mut Vec<String>,
) -> Vec<(usize, Record)> {
    let mut records = Vec::new();
    let here = |c: usize| format!("{file}:{line_no}:{c}");
    for piece in documents(rest, lines, (file, line_no, col), problems) {
        let text = match piece {
            Piece::Records(text) => text,
            Piece::Document(doc) => {
                let doc = bml::parse(&doc);
                let unreadable = doc
                    .warnings
                    .iter()
                    .find(|w| doc.block.is_none() || w.kind == WarningType::ParsingFailure);
                match unreadable {
                    Some(w) => problems.push(format!("{}: BML: {}", here(col + 1), w.text)),
                    None => records.push((col + 1, Record::Bml(Box::new(doc)))),
                }
                continue;
            }
            Piece::TooLong(n) => {
                problems.push(format!(
                    "{}: the BML document is {n} bytes or more, past the limit of {} bytes",
                    here(col + 1),
                    bml::MAX_DOCUMENT
                ));
                continue;
            }
            // (A script's lines come at once: a document waits for none.)
            Piece::Unclosed(_) => {
                problems.push(format!(
                    "{}: the BML document does not close",
                    here(col + 1)
                ));
                continue;
            }
        };
        for (c, r) in parse_records(&text) {
            match r {
                Ok(r) => records.push((col + c, r)),
                Err(e) => problems.push(format!("{}: {}", here(col + e.col), e.message)),
            }
        }
    }
    records
}

/// An `at` line's records as pieces: a BML document that starts on it
/// takes the script's following lines up to where its root closes.
fn documents<'a>(
    rest: &str,
    lines: &mut impl Iterator<Item = (usize, &'a str)>,
    (file, line_no, col): (&str, usize, usize),
    problems: &mut Vec<String>,
) -> Vec<Piece> {
    // A script's lines all come at once: a document waits for nothing.
    let now = std::time::Instant::now();
    let mut c = Collector::new();
    let mut pieces = c.feed(rest, now);
    while c.in_document() {
        match lines.next() {
            Some((_, more)) => pieces.extend(c.feed(more, now)),
            None => {
                problems.push(format!(
                    "{file}:{line_no}:{}: the BML document that starts here does not end: its root element never closes",
                    col + 1
                ));
                break;
            }
        }
    }
    pieces
}

fn parse_time(word: &str) -> Option<u64> {
    let (num, scale) = if let Some(n) = word.strip_suffix("ms") {
        (n, 1_000.0)
    } else if let Some(n) = word.strip_suffix('s') {
        (n, 1_000_000.0)
    } else {
        return None;
    };
    let v: f64 = num.parse().ok()?;
    let us = v * scale;
    (us.is_finite() && (0.0..=MAX_SECONDS * 1e6).contains(&us)).then(|| us.round() as u64)
}

/// Parses a script; errors name `file:line:col`.
pub fn parse_script(text: &str, file: &str) -> Result<Script, RecordingError> {
    let mut events = Vec::new();
    let mut end_us = None;
    let mut problems = Vec::new();
    let mut lines = text.lines().enumerate();
    let mut face = None;
    while let Some((n, raw)) = lines.next() {
        let line_no = n + 1;
        let line = raw.trim_start();
        let indent = raw.len() - line.len();
        if line.is_empty() || line.starts_with("//") {
            continue;
        }
        // Words may be apart by any run of blanks (`at  1s` is `at 1s`).
        let (keyword, after) = line.split_once(char::is_whitespace).unwrap_or((line, ""));
        let after = after.trim_start();
        if keyword == "face" {
            match after.split_whitespace().collect::<Vec<_>>().as_slice() {
                [name] => face = Some(name.to_string()),
                _ => problems.push(format!(
                    "{file}:{line_no}:{}: expected `face NAME` (one of the stage's faces)",
                    raw.len() - after.len() + 1
                )),
            }
            continue;
        }
        let (time_word, rest) = after.split_once(char::is_whitespace).unwrap_or((after, ""));
        let time_col = raw.len() - after.len() + 1;
        let Some(time) = parse_time(time_word) else {
            problems.push(format!(
                "{file}:{line_no}:{time_col}: expected a time like 0.5s or 500ms, from 0 to {MAX_SECONDS} s (the longest record makes), found {time_word:?}"
            ));
            continue;
        };
        match keyword {
            "at" => {
                let rest_col = raw.len() - rest.len();
                let at = (file, line_no, rest_col);
                let records = at_records(rest, &mut lines, at, &mut problems);
                if records.is_empty() && problems.is_empty() {
                    problems.push(format!(
                        "{file}:{line_no}:{}: no record after the time",
                        rest_col + 1
                    ));
                }
                events.push(Event {
                    at_us: time,
                    line: line_no,
                    face: face.clone(),
                    records,
                });
            }
            "end" => end_us = Some(time),
            other => problems.push(format!(
                "{file}:{line_no}:{}: expected `at TIME RECORDS` or `end TIME`, found {other:?}",
                indent + 1
            )),
        }
    }
    if !problems.is_empty() {
        return Err(RecordingError::Script(problems.join("\n")));
    }
    events.sort_by_key(|e| e.at_us);
    Ok(Script {
        file: file.to_string(),
        events,
        end_us,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scripts_parse_and_errors_name_the_place() {
        let s = parse_script(
            "// hi\nat 0s # 3 1 100 500\n  at 250ms # Elu 0 100 $ \"hey\"\nend 2s\n",
            "s.txt",
        )
        .expect("parses");
        assert_eq!(s.events.len(), 2);
        assert_eq!(s.events[1].at_us, 250_000);
        assert_eq!(parse_time("600000ms"), Some(600_000_000));
        assert_eq!(parse_time("601s"), None);
        assert_eq!(parse_time("-1s"), None);
        assert_eq!(s.events[1].records.len(), 2);
        assert_eq!(s.end_us, Some(2_000_000));
        let e = parse_script(
            "at 1s # 3 1 100 500\nat soon # 3 1 0 0\nat 2s # 99 1 0 0\nwhen 3s\n",
            "s.txt",
        )
        .expect_err("bad")
        .to_string();
        assert!(e.contains("s.txt:2:4: expected a time"), "{e}");
        assert!(e.contains("s.txt:3:9: unknown control point 99"), "{e}");
        assert!(e.contains("s.txt:4:1: expected `at TIME RECORDS`"), "{e}");
    }

    #[test]
    fn blanks_between_the_words_are_any_number() {
        let s = parse_script(
            "at  0.5s   # Elu 0 100
	end 	 1s
",
            "s.txt",
        )
        .expect("parses");
        assert_eq!(s.events.len(), 1);
        assert_eq!(s.events[0].at_us, 500_000);
        assert_eq!(s.end_us, Some(1_000_000));
        let e = parse_script(
            "at   soon # 3 1 0 0
at  1s   # 99 1 0 0
",
            "s.txt",
        )
        .expect_err("bad")
        .to_string();
        assert!(e.contains("s.txt:1:6: expected a time like 0.5s"), "{e}");
        assert!(e.contains("s.txt:2:12: unknown control point 99"), "{e}");
    }
}
