//! What `toonface speech-plan` prints: one schema for every synthesizer.
//! The words with their times, the phonemes (from the dictionary for the
//! DECtalk's estimate, as espeak-ng said them otherwise), the visemes with
//! the motor targets each sets, and the mouth plan; times in ms, rounded
//! to 0.1 ms.

use std::collections::BTreeMap;

use serde::Serialize;

use super::mouth::{Mouth, MouthMove};
use super::plan::{Plan, visemes};
use super::viseme::{self, Cue, Phoneme, Viseme};

/// How a text will be spoken.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    pub text: String,
    /// `dectalk` (timed by the rate) or `espeak-ng VOICE` (by its audio).
    pub synthesizer: String,
    pub rate_wpm: u32,
    pub total_ms: f64,
    /// The audio's sample rate, where there is audio (espeak-ng).
    pub sample_rate: Option<u32>,
    pub words: Vec<Word>,
    pub phonemes: Vec<Phoneme>,
    pub visemes: Vec<Shown>,
    pub mouth: Vec<Move>,
}

/// One motor command of the mouth plan, `at_ms` after speech starts.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Move {
    pub at_ms: f64,
    pub motor: crate::face::Motor,
    /// Percent of the motor's range.
    pub target: f64,
    pub duration_ms: f64,
    /// The word it belongs to (0: pauses and the final close).
    pub word: u32,
    /// A syllable's opening (the rest are closings, pauses and the end).
    pub opens: bool,
}

/// One word: where it is said, and how it was split.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Word {
    /// 1-based, as `SPEECH word N` tells it.
    pub index: u32,
    pub text: String,
    pub start_ms: f64,
    pub end_ms: f64,
    pub syllables: usize,
    pub vowels: Vec<&'static str>,
    /// Where its syllables came from: dictionary, rules, number, letters.
    pub source: &'static str,
}

/// A viseme, its time, and the motor targets (percent) it sets.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Shown {
    pub at_ms: f64,
    pub end_ms: f64,
    pub viseme: Viseme,
    pub targets: BTreeMap<String, f64>,
}

/// `plan` with its words starting at `starts` (ms), each ending where
/// the next starts, the last at `duration_ms`.
fn words_at(plan: &Plan, starts: &[f64], duration_ms: f64) -> Plan {
    let mut plan = plan.clone();
    for (w, start) in plan.words.iter_mut().zip(starts) {
        w.start_ms = *start;
    }
    let n = plan.words.len();
    for i in 0..n {
        let end = plan.words.get(i + 1).map_or(duration_ms, |w| w.start_ms);
        plan.words[i].end_ms = end.max(plan.words[i].start_ms);
    }
    plan
}

/// `x` to 0.1 ms.
fn tenth(x: f64) -> f64 {
    (x * 10.0).round() / 10.0
}

impl Report {
    /// The DECtalk's plan: words timed by the rate, their phonemes from
    /// the dictionary spread over them, as the animator moves the mouth.
    pub fn estimate(plan: &Plan, mouth: &Mouth, frame_ms: f64) -> Report {
        let v = visemes(plan, mouth, frame_ms);
        Report::new(
            plan,
            "dectalk",
            plan.total_ms,
            v.phonemes,
            &v.visemes,
            v.moves,
            mouth,
        )
    }

    /// A phoneme synthesizer's: the words start where it said them
    /// (`word_starts`, ms), the mouth follows its phonemes.
    pub fn timed(
        plan: &Plan,
        synthesizer: &str,
        phonemes: Vec<Phoneme>,
        word_starts: &[f64],
        duration_ms: f64,
        mouth: &Mouth,
        frame_ms: f64,
    ) -> Report {
        let plan = words_at(plan, word_starts, duration_ms);
        let cues = viseme::cues(&phonemes, duration_ms, viseme::espeak, frame_ms);
        Report::cued(&plan, synthesizer, phonemes, &cues, duration_ms, mouth)
    }

    /// A voice's plan heard from its audio (`speech::listen`): the cues
    /// the listener gave over `duration_ms` and the mouth moves they
    /// make. `plan` (of a transcript; empty for none) gives the words,
    /// spread over the span from the first cue to the last that is not
    /// silence in proportion to their estimated times: an estimate, not
    /// an alignment to the audio.
    pub fn heard(
        plan: &Plan,
        synthesizer: &str,
        cues: &[Cue],
        duration_ms: f64,
        mouth: &Mouth,
    ) -> Report {
        let mut sounding = cues.iter().filter(|c| c.viseme != Viseme::X);
        let first = sounding.next().map(|c| c.at_ms);
        let span = first.zip(sounding.next_back().map(|c| c.end_ms));
        let mut plan = plan.clone();
        if let Some((from, to)) = span {
            let k = (to - from) / plan.total_ms.max(1e-6);
            for w in &mut plan.words {
                w.start_ms = from + w.start_ms * k;
                w.end_ms = from + w.end_ms * k;
            }
        }
        Report::cued(&plan, synthesizer, Vec::new(), cues, duration_ms, mouth)
    }

    /// A voice whose service gave its own timings (`speech::marks`): the
    /// cues it gave, and its words starting at `word_starts`.
    pub fn marked(
        plan: &Plan,
        synthesizer: &str,
        cues: &[Cue],
        word_starts: &[f64],
        duration_ms: f64,
        mouth: &Mouth,
    ) -> Report {
        let plan = words_at(plan, word_starts, duration_ms);
        Report::cued(&plan, synthesizer, Vec::new(), cues, duration_ms, mouth)
    }

    /// A recorded voice with its transcript: the transcript's phonemes as
    /// aligned to the audio (`listen::align`), its words starting at
    /// `word_starts`.
    pub fn aligned(
        plan: &Plan,
        synthesizer: &str,
        phonemes: Vec<Phoneme>,
        word_starts: &[f64],
        (duration_ms, frame_ms): (f64, f64),
        mouth: &Mouth,
    ) -> Report {
        let plan = words_at(plan, word_starts, duration_ms);
        let cues = viseme::cues(&phonemes, duration_ms, viseme::espeak, frame_ms);
        Report::cued(&plan, synthesizer, phonemes, &cues, duration_ms, mouth)
    }

    /// The report of `plan`'s words as timed, and the mouth moves `cues`
    /// make.
    fn cued(
        plan: &Plan,
        synthesizer: &str,
        phonemes: Vec<Phoneme>,
        cues: &[Cue],
        duration_ms: f64,
        mouth: &Mouth,
    ) -> Report {
        let words = plan.words.clone();
        let word_of = |at: f64| {
            words
                .iter()
                .rev()
                .find(|w| w.start_ms <= at && at < w.end_ms)
                .map_or(0, |w| w.index)
        };
        let moves = viseme::mouth_moves(cues, mouth, word_of);
        Report::new(plan, synthesizer, duration_ms, phonemes, cues, moves, mouth)
    }

    fn new(
        plan: &Plan,
        synthesizer: &str,
        total_ms: f64,
        phonemes: Vec<Phoneme>,
        cues: &[Cue],
        moves: Vec<MouthMove>,
        mouth: &Mouth,
    ) -> Report {
        let words = plan
            .words
            .iter()
            .map(|w| Word {
                index: w.index,
                text: w.text.clone(),
                start_ms: tenth(w.start_ms),
                end_ms: tenth(w.end_ms),
                syllables: w.syllables,
                vowels: w.vowels.clone(),
                source: w.source,
            })
            .collect();
        let visemes = cues
            .iter()
            .map(|c| Shown {
                at_ms: tenth(c.at_ms),
                end_ms: tenth(c.end_ms),
                viseme: c.viseme,
                targets: c
                    .viseme
                    .targets(mouth)
                    .into_iter()
                    .map(|(m, v)| (m.code().to_string(), tenth(f64::from(v))))
                    .collect(),
            })
            .collect();
        Report {
            text: plan.text.clone(),
            synthesizer: synthesizer.to_string(),
            rate_wpm: plan.rate_wpm,
            total_ms: tenth(total_ms),
            sample_rate: None,
            words,
            phonemes: phonemes
                .into_iter()
                .map(|p| Phoneme {
                    at_ms: tenth(p.at_ms),
                    ..p
                })
                .collect(),
            visemes,
            mouth: moves
                .into_iter()
                .map(|m: MouthMove| Move {
                    at_ms: tenth(m.at_ms),
                    motor: m.motor,
                    target: tenth(f64::from(m.target)),
                    duration_ms: tenth(m.duration_ms),
                    word: m.word,
                    opens: m.opens,
                })
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::face::Face;
    use crate::speech::plan::plan;

    /// Both synthesizers give the same fields, and every time is a whole
    /// tenth of a millisecond.
    #[test]
    fn one_schema_rounded_to_a_tenth() {
        let mouth = Mouth::of(&Face::default_face());
        let p = plan("Hello there, world.", 180, &mouth);
        let estimate = Report::estimate(&p, &mouth, 1000.0 / 60.0);
        let phonemes = ["h", "@", "l", "oU", "D", "e@", "w", "3:", "l", "d"]
            .iter()
            .enumerate()
            .map(|(i, n)| Phoneme {
                at_ms: i as f64 * 97.3333,
                name: n.to_string(),
            })
            .collect();
        let timed = Report::timed(
            &p,
            "espeak-ng en",
            phonemes,
            &[0.0, 400.0, 700.0],
            1100.0,
            &mouth,
            1000.0 / 60.0,
        );
        for r in [&estimate, &timed] {
            let json = serde_json::to_value(r).unwrap();
            let keys: Vec<&str> = json
                .as_object()
                .unwrap()
                .keys()
                .map(String::as_str)
                .collect();
            assert_eq!(
                keys,
                [
                    "mouth",
                    "phonemes",
                    "rate_wpm",
                    "sample_rate",
                    "synthesizer",
                    "text",
                    "total_ms",
                    "visemes",
                    "words"
                ]
            );
            assert_eq!(json["words"].as_array().unwrap().len(), 3);
            assert!(!json["mouth"].as_array().unwrap().is_empty());
            let text = json.to_string();
            for number in text.split(|c: char| !(c.is_ascii_digit() || c == '.')) {
                if let Some((_, frac)) = number.split_once('.') {
                    assert!(frac.len() <= 1, "{number} in {text}");
                }
            }
        }
        assert_eq!(timed.words[1].start_ms, 400.0);
        assert_eq!(timed.words[2].end_ms, 1100.0);
    }
}
