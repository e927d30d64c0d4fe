//! Text to timed mouth motion: each syllable opens the mouth (more for open
//! vowels like AA, less for IY) and closes it again; rounded vowels (OW, UW)
//! also draw the corners in; punctuation pauses with the mouth at rest.
//! Timing comes from the speaking rate. Pure.

use serde::Serialize;

pub use super::mouth::{Mouth, MouthMove};
use super::syllables::{Pause, Token, Vowel, tokens};
use crate::face::Motor;

/// Syllables per second at `wpm` words per minute. Fitted to DECtalk
/// measurements (4.1 syllables/s on running text at its default 180 wpm,
/// 5.3 at 250): 4.1 · (wpm/180)^0.8.
pub fn syllables_per_second(wpm: u32) -> f64 {
    4.1 * (wpm.clamp(75, 650) as f64 / 180.0).powf(0.8)
}

/// How open and how round each vowel makes the mouth.
fn shape(v: Vowel) -> (f32, bool) {
    match v {
        Vowel::AA | Vowel::AE | Vowel::AY | Vowel::AW => (0.85, false),
        Vowel::AH => (0.7, false),
        Vowel::EH | Vowel::EY | Vowel::ER => (0.5, false),
        Vowel::IH | Vowel::IY => (0.35, false),
        Vowel::AO | Vowel::OW | Vowel::OY => (0.6, true),
        Vowel::UH | Vowel::UW => (0.4, true),
    }
}

/// One word of a plan.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlannedWord {
    /// 1-based: the DECtalk index mark placed before it.
    pub index: u32,
    pub text: String,
    /// Byte offset in the text.
    #[serde(skip)]
    pub at: usize,
    pub syllables: usize,
    pub vowels: Vec<&'static str>,
    pub source: &'static str,
    pub start_ms: f64,
    pub end_ms: f64,
}

impl PlannedWord {
    /// Word `index`, as a voice's own timings name it, starting at
    /// `start_ms`.
    pub fn heard(index: u32, text: String, start_ms: f64) -> PlannedWord {
        PlannedWord {
            index,
            text,
            at: 0,
            syllables: 1,
            vowels: Vec::new(),
            source: "timings",
            start_ms,
            end_ms: start_ms,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Plan {
    pub text: String,
    pub rate_wpm: u32,
    pub syllables_per_second: f64,
    pub words: Vec<PlannedWord>,
    pub mouth: Vec<MouthMove>,
    pub total_ms: f64,
}

/// Pause lengths at 180 wpm; they scale with the rate like syllables.
const SHORT_PAUSE_MS: f64 = 220.0;
const LONG_PAUSE_MS: f64 = 420.0;

pub fn plan(text: &str, wpm: u32, mouth: &Mouth) -> Plan {
    let sps = syllables_per_second(wpm);
    let syllable_ms = 1000.0 / sps;
    let scale = syllables_per_second(180) / sps;
    let mut t = 0.0;
    let mut words = Vec::new();
    let mut moves = Vec::new();
    let push = |moves: &mut Vec<MouthMove>, at_ms, motor, target, duration_ms, word| {
        moves.push(MouthMove {
            at_ms,
            motor,
            target,
            duration_ms,
            word,
            opens: false,
        });
    };
    for token in tokens(text) {
        match token {
            Token::Pause(p) => {
                let ms = scale
                    * match p {
                        Pause::Short => SHORT_PAUSE_MS,
                        Pause::Long => LONG_PAUSE_MS,
                    };
                push(&mut moves, t, Motor::Mb, mouth.rest, ms.min(150.0), 0);
                t += ms;
            }
            Token::Word(w) => {
                let index = words.len() as u32 + 1;
                let start = t;
                let n = w.vowels.len();
                for (k, v) in w.vowels.iter().enumerate() {
                    let last = k + 1 == n;
                    syllable(&mut moves, mouth, *v, last, (t, syllable_ms), index);
                    t += syllable_ms;
                }
                words.push(PlannedWord {
                    index,
                    text: w.text.clone(),
                    at: w.at,
                    syllables: n,
                    vowels: w.vowels.iter().map(|v| v.name()).collect(),
                    source: w.source.name(),
                    start_ms: round_ms(start),
                    end_ms: round_ms(t),
                });
            }
        }
    }
    push(&mut moves, t, Motor::Mb, mouth.rest, 150.0, 0);
    for m in &mut moves {
        m.at_ms = round_ms(m.at_ms);
        m.duration_ms = round_ms(m.duration_ms);
    }
    Plan {
        text: text.to_string(),
        rate_wpm: wpm,
        syllables_per_second: (sps * 1000.0).round() / 1000.0,
        words,
        mouth: moves,
        total_ms: round_ms(t + 150.0),
    }
}

/// The plan's words as phonemes and visemes, for a synthesizer that does
/// not say which phonemes it speaks (a DECtalk, or none).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VisemePlan {
    pub phonemes: Vec<super::viseme::Phoneme>,
    pub visemes: Vec<super::viseme::Cue>,
    #[serde(skip)]
    pub moves: Vec<MouthMove>,
}

/// Each word's phonemes (ARPAbet, from the dictionary; a word it lacks
/// has its syllables' vowels), spread over the word's planned time (a vowel
/// twice as long as a consonant), with rest between words that pause, as
/// visemes at least `frame_ms` long; their mouth moves belong to their
/// words, so the unit's index marks still re-time them.
pub fn visemes(plan: &Plan, mouth: &Mouth, frame_ms: f64) -> VisemePlan {
    use super::viseme::{self, Phoneme};
    let mut phonemes: Vec<Phoneme> = Vec::new();
    let mut last_end = 0.0;
    for w in &plan.words {
        if w.start_ms > last_end + 1.0 {
            phonemes.push(Phoneme {
                at_ms: last_end,
                name: String::new(),
            });
        }
        let key: String = w.text.to_lowercase();
        let names: Vec<&str> = super::syllables::phonemes(&key).unwrap_or_else(|| w.vowels.clone());
        let weight = |p: &str| {
            if p.starts_with(['A', 'E', 'I', 'O', 'U']) {
                2.0
            } else {
                1.0
            }
        };
        let total: f64 = names.iter().map(|p| weight(p)).sum::<f64>().max(1.0);
        let mut t = w.start_ms;
        for p in names {
            phonemes.push(Phoneme {
                at_ms: round_ms(t),
                name: p.to_string(),
            });
            t += (w.end_ms - w.start_ms) * weight(p) / total;
        }
        last_end = w.end_ms;
    }
    phonemes.push(Phoneme {
        at_ms: last_end,
        name: String::new(),
    });
    let end = plan.total_ms.max(last_end);
    let cues = viseme::cues(&phonemes, end, viseme::arpabet, frame_ms);
    // A shape held across a word's start is split there for the moves, so
    // each word's motion starts with a move of its own (which the unit's
    // mark for it times), not inside the word before.
    let split = split_at_words(&cues, plan.words.iter().map(|w| w.start_ms), frame_ms);
    let word_of = |ms: f64| {
        plan.words
            .iter()
            .find(|w| w.start_ms <= ms && ms < w.end_ms)
            .map_or(0, |w| w.index)
    };
    let moves = viseme::mouth_moves(&split, mouth, word_of);
    VisemePlan {
        phonemes,
        visemes: cues,
        moves,
    }
}

/// `cues` with any cue that spans one of `starts` cut in two there, when
/// both parts last a frame.
fn split_at_words(
    cues: &[super::viseme::Cue],
    starts: impl Iterator<Item = f64>,
    frame_ms: f64,
) -> Vec<super::viseme::Cue> {
    let starts: Vec<f64> = starts.collect();
    let mut out = Vec::with_capacity(cues.len() + starts.len());
    for &c in cues {
        let mut c = c;
        for &s in &starts {
            if c.at_ms + frame_ms <= s + 1e-6 && s + frame_ms <= c.end_ms + 1e-6 {
                out.push(super::viseme::Cue { end_ms: s, ..c });
                c.at_ms = s;
            }
        }
        out.push(c);
    }
    out
}

/// The moves of one syllable of word `word` over `(start, length)` ms:
/// the mouth opens by how open the vowel is (rounded vowels draw the
/// corners in), then closes, nearly within a word and fully at its end.
fn syllable(
    moves: &mut Vec<MouthMove>,
    mouth: &Mouth,
    v: Vowel,
    last: bool,
    (start, length): (f64, f64),
    word: u32,
) {
    let (open, round) = shape(v);
    let opening = length * 0.45;
    let closing = mouth.mb(if last { 0.0 } else { 0.15 });
    let mut targets = vec![(Motor::Mb, mouth.mb(open), closing)];
    if round {
        targets.push((Motor::Mrh, mouth.right_in, mouth.right_rest));
        targets.push((Motor::Mlh, mouth.left_in, mouth.left_rest));
    }
    for &(motor, target, _) in &targets {
        moves.push(MouthMove {
            at_ms: start,
            motor,
            target,
            duration_ms: opening,
            word,
            opens: true,
        });
    }
    for &(motor, _, back) in &targets {
        moves.push(MouthMove {
            at_ms: start + opening,
            motor,
            target: back,
            duration_ms: length - opening,
            word,
            opens: false,
        });
    }
}

fn round_ms(v: f64) -> f64 {
    (v * 10.0).round() / 10.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::face::Face;

    #[test]
    fn a_dectalk_gets_visemes_from_the_dictionary_timed_by_the_rate() {
        use crate::speech::viseme::Viseme;
        let face = crate::face::Face::default_face();
        let mouth = Mouth::of(&face);
        let p = plan("my mom, zork", 180, &mouth);
        let v = visemes(&p, &mouth, 10.0);
        let names: Vec<&str> = v.phonemes.iter().map(|p| p.name.as_str()).collect();
        // From the dictionary, then a pause, then a word it lacks (its
        // syllables' vowels).
        assert_eq!(
            names,
            ["M", "AY", "M", "AA", "M", "", "AH", ""],
            "{names:?}"
        );
        let shown: Vec<Viseme> = v.visemes.iter().map(|c| c.viseme).collect();
        assert_eq!(
            shown.iter().filter(|v| **v == Viseme::A).count(),
            3,
            "{shown:?}"
        );
        assert!(shown.contains(&Viseme::D));
        // Inside its word's planned time, and its moves belong to it.
        let mom = &p.words[1];
        let a = v
            .visemes
            .iter()
            .filter(|c| c.viseme == Viseme::A)
            .nth(1)
            .unwrap();
        assert!(
            a.at_ms >= mom.start_ms - 41.0 && a.at_ms < mom.end_ms,
            "{a:?} {mom:?}"
        );
        assert!(v.moves.iter().any(|m| m.word == 2));
        assert!(v.moves.iter().all(|m| m.word <= 3));
    }

    #[test]
    fn the_rate_sets_the_syllable_speed() {
        assert!((syllables_per_second(180) - 4.1).abs() < 1e-9);
        assert!((syllables_per_second(250) - 5.3).abs() < 0.1);
        assert!(syllables_per_second(650) > syllables_per_second(400));
    }

    #[test]
    fn the_default_faces_mouth_closes_at_mb_100() {
        let m = Mouth::of(&Face::default_face());
        assert_eq!((m.closed, m.open), (100.0, 0.0));
        assert!(
            m.right_in > m.right_rest,
            "the right corner moves right, toward Mt"
        );
        assert!(m.left_in < m.left_rest);
    }

    #[test]
    fn hello_world_plans_three_syllables_in_two_words() {
        let face = Face::default_face();
        let p = plan("Hello world", 180, &Mouth::of(&face));
        assert_eq!(p.words.len(), 2);
        assert_eq!((p.words[0].syllables, p.words[1].syllables), (2, 1));
        let syl = 1000.0 / 4.1;
        assert!((p.words[1].start_ms - 2.0 * syl).abs() < 0.2);
        assert!((p.total_ms - (3.0 * syl + 150.0)).abs() < 0.3);
        // Opens and closes per syllable: 3 opens, 3 closes, 1 final rest.
        assert_eq!(p.mouth.iter().filter(|m| m.motor == Motor::Mb).count(), 7);
        // Rounded OW in "hello" draws the corners in.
        assert!(p.mouth.iter().any(|m| m.motor == Motor::Mrh && m.word == 1));
        // Moves are in time order.
        assert!(p.mouth.windows(2).all(|w| w[0].at_ms <= w[1].at_ms));
    }

    #[test]
    fn punctuation_pauses() {
        let face = Face::default_face();
        let m = Mouth::of(&face);
        let a = plan("one two", 180, &m).total_ms;
        let b = plan("one, two", 180, &m).total_ms;
        let c = plan("one. two", 180, &m).total_ms;
        assert!(b > a && c > b, "{a} {b} {c}");
    }
}
