//! Every line the Animator sends back, typed: [`Reply`]. The engine and
//! the server build replies, `Display` writes them (the only place an
//! `OK`, `WARN` or `ERR` line is spelled), and [`Reply::parse`] reads them
//! back for the console and the tests.
//!
//! | line | when |
//! | --- | --- |
//! | `OK Brl 100 in 30 slices` | a motor record, with `! ack on` |
//! | `OK @ happy 80 in 40 slices` | an expression record, with `! ack on` |
//! | `OK speech` | a speech record, with `! ack on` |
//! | `OK ack on`, `OK idle liveliness 50`, `OK viewer 10 -5`, … | a setting |
//! | `OK auth` | the right `! auth SECRET` |
//! | `WARN …` | a record that was taken, changed (a motor past its range) |
//! | `ERR col N: …` | a record that was refused; N is its 1-based column |
//! | `ERR …` | a line, or a connection, that was refused |
//! | `SPEECH start "…"`, `SPEECH word N "…"`, `SPEECH end "…"` | speech, with `! notify on` |
//! | `FRAME WxH BASE64` | `? frame`: a PNG |
//! | `{…}` | a JSON answer ([`super::json`]) or a `! watch` state |
//! | `HELP …` | `? help`: a line per record kind and setting |

use std::fmt;

use super::setting::Setting;
use super::{RecordError, parse_line};
use crate::face::Motor;

/// One line the Animator sends.
#[derive(Debug, Clone, PartialEq)]
pub enum Reply {
    /// A record was taken.
    Ok(Done),
    /// A record was taken, but not as asked.
    Warn(String),
    /// A record (at column `col`), a line or a connection was refused.
    Err { col: Option<usize>, message: String },
    /// Speech progress.
    Speech(Notice),
    /// A rendered frame, a PNG in base64.
    Frame {
        width: u32,
        height: u32,
        png_base64: String,
    },
    /// A JSON answer or a `! watch` state.
    Json(Box<super::json::Answer>),
    /// A line of `? help`.
    Help(String),
    /// BML feedback: a line of XML.
    Bml(super::bml::Feedback),
}

/// What an `OK` says was done.
#[derive(Debug, Clone, PartialEq)]
pub enum Done {
    /// A motor moves to `target` in `slices` loops.
    Motor {
        motor: Motor,
        target: f32,
        slices: u32,
    },
    /// An expression (or a set of action units) blends to `intensity`
    /// percent in `slices` loops.
    Expression {
        name: String,
        intensity: f32,
        slices: u32,
    },
    /// A speech record was planned.
    Speech,
    /// A setting took effect.
    Set(Setting),
    /// `! auth`: `needed` is false when the animator asks for no secret.
    Auth { needed: bool },
}

/// Where speech is: `SPEECH start|word|end`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Notice {
    /// An utterance starts (its text).
    Start(String),
    /// Word `n` (from 1) is being said.
    Word(u32, String),
    /// An utterance ended (its text).
    End(String),
}

impl Reply {
    /// `ERR col N: message` for a record that was refused.
    pub fn refused(e: &RecordError) -> Reply {
        Reply::Err {
            col: Some(e.col),
            message: e.message.clone(),
        }
    }

    /// `ERR message` for a line or a connection that was refused.
    pub fn error(message: impl Into<String>) -> Reply {
        Reply::Err {
            col: None,
            message: message.into(),
        }
    }

    /// Whether this is an `ERR` line.
    pub fn is_err(&self) -> bool {
        matches!(self, Reply::Err { .. })
    }

    /// Reads one line the Animator sent; an error says why it is none.
    pub fn parse(line: &str) -> Result<Reply, String> {
        let line = line.trim_end_matches(['\r', '\n']);
        let (head, rest) = line.split_once(' ').unwrap_or((line, ""));
        let bad = || format!("not a reply line: {line:?}");
        match head {
            _ if line.starts_with('{') || line.starts_with('[') => super::json::Answer::parse(line)
                .map(|a| Reply::Json(Box::new(a)))
                .ok_or_else(bad),
            _ if line.starts_with('<') => super::bml::Feedback::parse(line)
                .map(Reply::Bml)
                .ok_or_else(bad),
            "OK" => parse_done(rest).map(Reply::Ok).ok_or_else(bad),
            "WARN" => Ok(Reply::Warn(rest.to_string())),
            "HELP" => Ok(Reply::Help(rest.to_string())),
            "ERR" => Ok(parse_err(rest)),
            "SPEECH" => parse_notice(rest).map(Reply::Speech).ok_or_else(bad),
            "FRAME" => {
                let (size, data) = rest.split_once(' ').ok_or_else(bad)?;
                let (w, h) = size.split_once('x').ok_or_else(bad)?;
                Ok(Reply::Frame {
                    width: w.parse().map_err(|_| bad())?,
                    height: h.parse().map_err(|_| bad())?,
                    png_base64: data.to_string(),
                })
            }
            _ => Err(bad()),
        }
    }
}

fn parse_err(rest: &str) -> Reply {
    let col = rest
        .strip_prefix("col ")
        .and_then(|r| r.split_once(": "))
        .and_then(|(n, m)| Some((n.parse().ok()?, m)));
    match col {
        Some((col, message)) => Reply::Err {
            col: Some(col),
            message: message.to_string(),
        },
        None => Reply::error(rest),
    }
}

/// `N slice` or `N slices`.
fn slices(words: &[&str]) -> Option<u32> {
    match words {
        ["in", n, "slice" | "slices"] => n.parse().ok(),
        _ => None,
    }
}

fn parse_done(rest: &str) -> Option<Done> {
    let words: Vec<&str> = rest.split(' ').collect();
    match words.as_slice() {
        ["speech"] => Some(Done::Speech),
        ["auth"] => Some(Done::Auth { needed: true }),
        ["auth", ..] => Some(Done::Auth { needed: false }),
        ["@", name, intensity, tail @ ..] => Some(Done::Expression {
            name: name.to_string(),
            intensity: intensity.parse().ok()?,
            slices: slices(tail)?,
        }),
        ["idle", "liveliness", l] => Some(Done::Set(Setting::Liveliness(l.parse().ok()?))),
        [code, target, tail @ ..] if slices(tail).is_some() => Some(Done::Motor {
            motor: Motor::parse(code).ok()?,
            target: target.parse().ok()?,
            slices: slices(tail)?,
        }),
        _ => match parse_line(&format!("! {rest}")).as_slice() {
            [Ok(super::Record::Set(s))] => Some(Done::Set(s.clone())),
            _ => None,
        },
    }
}

fn parse_notice(rest: &str) -> Option<Notice> {
    let text = |t: &str| serde_json::from_str::<String>(t).ok();
    let (kind, tail) = rest.split_once(' ')?;
    match kind {
        "start" => Some(Notice::Start(text(tail)?)),
        "end" => Some(Notice::End(text(tail)?)),
        "word" => {
            let (n, word) = tail.split_once(' ')?;
            Some(Notice::Word(n.parse().ok()?, text(word)?))
        }
        _ => None,
    }
}

impl fmt::Display for Reply {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Reply::Ok(done) => write!(f, "OK {done}"),
            Reply::Warn(message) => write!(f, "WARN {message}"),
            Reply::Err {
                col: Some(col),
                message,
            } => write!(f, "ERR col {col}: {message}"),
            Reply::Err { col: None, message } => write!(f, "ERR {message}"),
            Reply::Speech(notice) => write!(f, "SPEECH {notice}"),
            Reply::Frame {
                width,
                height,
                png_base64,
            } => write!(f, "FRAME {width}x{height} {png_base64}"),
            Reply::Json(answer) => f.write_str(&super::json::to_line(answer)),
            Reply::Help(text) => write!(f, "HELP {text}"),
            Reply::Bml(feedback) => write!(f, "{feedback}"),
        }
    }
}

impl fmt::Display for Done {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let plural = |n: u32| if n == 1 { "" } else { "s" };
        match self {
            Done::Motor {
                motor,
                target,
                slices,
            } => write!(f, "{motor} {target} in {slices} slice{}", plural(*slices)),
            Done::Expression {
                name,
                intensity,
                slices,
            } => write!(
                f,
                "@ {name} {intensity} in {slices} slice{}",
                plural(*slices)
            ),
            Done::Speech => f.write_str("speech"),
            Done::Set(Setting::Liveliness(l)) => write!(f, "idle liveliness {l}"),
            Done::Set(s) => write!(f, "{s}"),
            Done::Auth { needed: true } => f.write_str("auth"),
            Done::Auth { needed: false } => {
                f.write_str("auth (no secret is needed, or it was given)")
            }
        }
    }
}

impl fmt::Display for Notice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // The text as a JSON string, shortened as replies show it.
        let text = |t: &str| serde_json::Value::String(super::json::shown(t)).to_string();
        match self {
            Notice::Start(t) => write!(f, "start {}", text(t)),
            Notice::Word(n, w) => write!(f, "word {n} {}", text(w)),
            Notice::End(t) => write!(f, "end {}", text(t)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kind_of_line_reads_back_as_it_was_written() {
        let replies = [
            Reply::Ok(Done::Motor {
                motor: Motor::Brl,
                target: 48.5,
                slices: 1,
            }),
            Reply::Ok(Done::Expression {
                name: "1+2".into(),
                intensity: 80.0,
                slices: 40,
            }),
            Reply::Ok(Done::Speech),
            Reply::Ok(Done::Set(Setting::Ack(true))),
            Reply::Ok(Done::Set(Setting::Liveliness(12.5))),
            Reply::Ok(Done::Set(Setting::Viewer(Some((10.0, -5.0))))),
            Reply::Ok(Done::Set(Setting::Viewer(None))),
            Reply::Ok(Done::Set(Setting::Console)),
            Reply::Ok(Done::Auth { needed: true }),
            Reply::Ok(Done::Auth { needed: false }),
            Reply::Warn("Brl: 150 is outside its range -100 to 100; moving to 100".into()),
            Reply::Err {
                col: Some(7),
                message: "ABS-POS \"abc\" is not a number".into(),
            },
            Reply::error("this is not an HTTP server; closing"),
            Reply::Speech(Notice::Start("Hi \"you\"".into())),
            Reply::Speech(Notice::Word(2, "you".into())),
            Reply::Speech(Notice::End("Hi".into())),
            Reply::Frame {
                width: 4,
                height: 3,
                png_base64: "iVBORw0K".into(),
            },
            Reply::Json(Box::new(crate::protocol::json::Answer::Faces(vec![
                crate::protocol::json::FaceInfo {
                    name: "kit".into(),
                    title: "Kit".into(),
                    place: [0.0, 0.0, 0.5, 1.0],
                    speaking: false,
                    attend: "auto".into(),
                    attending: None,
                    addressed: true,
                },
            ]))),
            Reply::Help("? help: these lines".into()),
        ];
        for r in replies {
            let line = r.to_string();
            assert_eq!(Reply::parse(&line), Ok(r.clone()), "{line}");
        }
        assert_eq!(
            Reply::Ok(Done::Motor {
                motor: Motor::Brl,
                target: 100.0,
                slices: 3
            })
            .to_string(),
            "OK Brl 100 in 3 slices"
        );
    }

    #[test]
    fn what_is_no_reply_is_told() {
        for line in [
            "",
            "HELLO",
            "OK",
            "OK Brl 100 in x slices",
            "SPEECH word x \"a\"",
            "FRAME 3 x",
        ] {
            assert!(Reply::parse(line).is_err(), "{line:?}");
        }
        assert_eq!(Reply::parse("ERR col x: y"), Ok(Reply::error("col x: y")));
    }
}
