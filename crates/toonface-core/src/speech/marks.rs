//! Timings a TTS service gives with its audio, read into the mouth's cues
//! and the words' times, for a voice whose exact shapes are known.
//!
//! The format read is Amazon Polly's speech marks: one JSON object a line,
//! `{"time": MS, "type": "viseme", "value": CODE}` and
//! `{"time": MS, "type": "word", "value": WORD, ...}` (other types, such as
//! `sentence` and `ssml`, are skipped). Polly's viseme codes map to the
//! chart:
//!
//! | Polly | sounds | viseme |
//! | --- | --- | --- |
//! | `p` | p b m | A |
//! | `f` | f v | G |
//! | `t` `T` `S` `s` `k` `i` | t d n, th, sh ch, s z, k g ng, ee | B |
//! | `@` `e` `E` | schwa, ay, eh | C |
//! | `a` | aa | D |
//! | `r` `o` `O` | r, oh, aw | E |
//! | `u` | oo, w | F |
//! | `sil` | silence | X |

use serde::Deserialize;

use super::viseme::{Cue, Viseme};

/// The cues and the words a set of marks gives.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Marks {
    /// Each viseme from its mark to the next (the last to the end given
    /// to [`Marks::cues`]).
    pub visemes: Vec<(f64, Viseme)>,
    /// Each word and when it starts (ms).
    pub words: Vec<(f64, String)>,
}

#[derive(Debug, Deserialize)]
struct Raw {
    time: f64,
    #[serde(rename = "type")]
    kind: String,
    value: String,
}

/// A Polly viseme code's viseme.
pub fn polly(code: &str) -> Option<Viseme> {
    Some(match code {
        "p" => Viseme::A,
        "f" => Viseme::G,
        "t" | "T" | "S" | "s" | "k" | "i" => Viseme::B,
        "@" | "e" | "E" => Viseme::C,
        "a" => Viseme::D,
        "r" | "o" | "O" => Viseme::E,
        "u" => Viseme::F,
        "sil" => Viseme::X,
        _ => return None,
    })
}

/// The codes [`polly`] knows, as errors list them.
const CODES: &str = "p f t T S s k i @ e E a r o O u sil";

impl Marks {
    /// Reads speech marks; an error says `LINE:COL: what is wrong`.
    pub fn parse(text: &str) -> Result<Marks, String> {
        let mut out = Marks::default();
        for (n, line) in text.lines().enumerate() {
            let line_no = n + 1;
            if line.trim().is_empty() {
                continue;
            }
            let raw: Raw = serde_json::from_str(line).map_err(|e| {
                format!(
                    "{line_no}:{}: {e}; a speech mark is {{\"time\": MS, \"type\": \"viseme\" or \"word\", \"value\": ...}}",
                    e.column()
                )
            })?;
            if !raw.time.is_finite() || raw.time < 0.0 {
                return Err(format!(
                    "{line_no}:1: time {} is not a time in ms from the start",
                    raw.time
                ));
            }
            let last = out.visemes.last().map_or(0.0, |v| v.0);
            match raw.kind.as_str() {
                "viseme" => {
                    let v = polly(&raw.value).ok_or_else(|| {
                        format!(
                            "{line_no}:1: unknown viseme {:?}; Polly's are {CODES}",
                            raw.value
                        )
                    })?;
                    if raw.time < last {
                        return Err(format!(
                            "{line_no}:1: viseme at {} ms comes before the one at {last} ms; marks are in time order",
                            raw.time
                        ));
                    }
                    out.visemes.push((raw.time, v));
                }
                "word" => out.words.push((raw.time, raw.value)),
                _ => {}
            }
        }
        Ok(out)
    }

    /// The visemes as cues, the last ending at `end_ms`; a mark shorter
    /// than `min_ms` joins the cue before it.
    pub fn cues(&self, end_ms: f64, min_ms: f64) -> Vec<Cue> {
        let mut out: Vec<Cue> = Vec::new();
        for (k, &(at, viseme)) in self.visemes.iter().enumerate() {
            let end = self.visemes.get(k + 1).map_or(end_ms, |n| n.0).max(at);
            match out.last_mut() {
                Some(last) if end - at < min_ms || last.viseme == viseme => last.end_ms = end,
                _ => out.push(Cue {
                    at_ms: at,
                    end_ms: end,
                    viseme,
                }),
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MARKS: &str = r#"{"time":0,"type":"sentence","start":0,"end":11,"value":"Hello world"}
{"time":6,"type":"word","start":0,"end":5,"value":"Hello"}
{"time":6,"type":"viseme","value":"k"}
{"time":70,"type":"viseme","value":"E"}
{"time":150,"type":"viseme","value":"t"}
{"time":160,"type":"viseme","value":"o"}
{"time":300,"type":"word","start":6,"end":11,"value":"world"}
{"time":300,"type":"viseme","value":"u"}
{"time":420,"type":"viseme","value":"sil"}
"#;

    #[test]
    fn polly_marks_give_the_cues_and_the_words() {
        let m = Marks::parse(MARKS).expect("reads");
        assert_eq!(
            m.words,
            [(6.0, "Hello".to_string()), (300.0, "world".to_string())]
        );
        let cues: Vec<(f64, f64, Viseme)> = m
            .cues(500.0, 16.0)
            .iter()
            .map(|c| (c.at_ms, c.end_ms, c.viseme))
            .collect();
        // The 10 ms t joins the C before it.
        assert_eq!(
            cues,
            [
                (6.0, 70.0, Viseme::B),
                (70.0, 160.0, Viseme::C),
                (160.0, 300.0, Viseme::E),
                (300.0, 420.0, Viseme::F),
                (420.0, 500.0, Viseme::X)
            ]
        );
    }

    #[test]
    fn bad_marks_say_where_and_what_is_allowed() {
        let e = Marks::parse("{\"time\":0,\"type\":\"viseme\",\"value\":\"p\"}\n{\"time\":5,")
            .unwrap_err();
        assert!(e.starts_with("2:"), "{e}");
        let e = Marks::parse(r#"{"time":0,"type":"viseme","value":"zz"}"#).unwrap_err();
        assert!(
            e.contains("unknown viseme \"zz\"") && e.contains("sil"),
            "{e}"
        );
        let e = Marks::parse("{\"time\":50,\"type\":\"viseme\",\"value\":\"p\"}\n{\"time\":10,\"type\":\"viseme\",\"value\":\"a\"}").unwrap_err();
        assert!(e.starts_with("2:1:") && e.contains("time order"), "{e}");
        let e = Marks::parse(r#"{"time":-3,"type":"word","value":"x"}"#).unwrap_err();
        assert!(e.contains("not a time"), "{e}");
        for code in CODES.split(' ') {
            assert!(polly(code).is_some(), "{code}");
        }
    }
}
