//! Visemes: the mouth shapes of speech, Preston Blair's set as Rhubarb Lip
//! Sync names it (A-H, and X for rest), mapped from phonemes (espeak-ng's
//! English names and ARPAbet), with Rhubarb's co-articulation rules: the
//! lips close early before p, b and m; diphthongs split into two shapes;
//! a phoneme too short to see blends into its neighbour, and every viseme
//! that stays gets at least one frame. Pure.
//!
//! | viseme | shape | phonemes |
//! | --- | --- | --- |
//! | A | lips closed | p b m |
//! | B | slightly open, teeth together | most consonants (k s t d n...), ee |
//! | C | open | eh ae ah, h |
//! | D | wide open | aa, the first half of ai and au |
//! | E | slightly rounded | ao er, r |
//! | F | puckered | uw ow w, oo |
//! | G | lower lip on the teeth | f v |
//! | H | tongue up | a long l |
//! | X | rest | pauses |

use serde::Serialize;

use super::mouth::{Mouth, MouthMove};
use crate::face::Motor;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub enum Viseme {
    A,
    B,
    C,
    D,
    E,
    F,
    G,
    H,
    X,
}

/// A viseme's shape on any face: how open the mouth is (0 closed, 1 wide
/// open), how far the corners are drawn in toward the end of their range
/// (rounding) or out toward the other end (spread). Each 0 to 1. The
/// corners' heights are left to the client (a smile stays while speaking).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shape {
    pub open: f32,
    pub round: f32,
    pub spread: f32,
}

impl Viseme {
    pub const ALL: [Viseme; 9] = [
        Viseme::A,
        Viseme::B,
        Viseme::C,
        Viseme::D,
        Viseme::E,
        Viseme::F,
        Viseme::G,
        Viseme::H,
        Viseme::X,
    ];

    /// Its default shape; X is the face's own rest.
    pub fn shape(self) -> Option<Shape> {
        let s = |open, round, spread| {
            Some(Shape {
                open,
                round,
                spread,
            })
        };
        match self {
            // Shut: the mouth shows as its closed line.
            Viseme::A => s(0.0, 0.0, 0.0),
            // "ee": a wide slit.
            Viseme::B => s(0.25, 0.0, 0.55),
            Viseme::C => s(0.45, 0.0, 0.25),
            // Wide open, a little narrower: round and tall.
            Viseme::D => s(0.95, 0.15, 0.0),
            Viseme::E => s(0.4, 0.4, 0.0),
            // "oo": small and round.
            Viseme::F => s(0.75, 1.0, 0.0),
            // "f": the lower lip up under the teeth, a flat slit.
            Viseme::G => s(0.07, 0.1, 0.2),
            Viseme::H => s(0.4, 0.0, 0.1),
            Viseme::X => None,
        }
    }

    /// Whether the lips are shut.
    pub fn closed(self) -> bool {
        self == Viseme::A
    }

    pub fn letter(self) -> char {
        match self {
            Viseme::A => 'A',
            Viseme::B => 'B',
            Viseme::C => 'C',
            Viseme::D => 'D',
            Viseme::E => 'E',
            Viseme::F => 'F',
            Viseme::G => 'G',
            Viseme::H => 'H',
            Viseme::X => 'X',
        }
    }

    /// The viseme named by `letter` (`A`-`H`, `X`, either case).
    pub fn from_letter(letter: char) -> Option<Viseme> {
        let up = letter.to_ascii_uppercase();
        Viseme::ALL.into_iter().find(|v| v.letter() == up)
    }

    /// `face` at rest with its mouth in this shape: what `pose --viseme`,
    /// `render --viseme` and the Editor's viseme buttons show.
    pub fn pose(self, face: &crate::face::Face) -> crate::face::MotorState {
        let mut m = face.rest();
        for (motor, target) in self.targets(&Mouth::of(face)) {
            m.set(motor, target);
        }
        m
    }

    /// The mouth motors' targets (percent) for this viseme on `mouth`: the
    /// face's own shape when its file gives one (offsets from rest), else
    /// the default shape fitted to its mouth.
    pub fn targets(self, mouth: &Mouth) -> Vec<(Motor, f32)> {
        if let Some(offsets) = mouth.visemes.get(&self.letter()) {
            let set = |m: Motor| offsets.iter().find(|o| o.0 == m).map_or(0.0, |o| o.1);
            // Those it gives, and the opening and the corners' width always.
            return [Motor::Mb, Motor::Mrh, Motor::Mrv, Motor::Mlh, Motor::Mlv]
                .into_iter()
                .filter(|m| {
                    offsets.iter().any(|o| o.0 == *m)
                        || matches!(m, Motor::Mb | Motor::Mrh | Motor::Mlh)
                })
                .map(|m| (m, (mouth.rest_of(m) + set(m)).clamp(0.0, 100.0)))
                .collect();
        }
        let Some(s) = self.shape() else {
            return vec![
                (Motor::Mb, mouth.rest),
                (Motor::Mrh, mouth.right_rest),
                (Motor::Mlh, mouth.left_rest),
            ];
        };
        let mb = mouth.closed + (mouth.open - mouth.closed) * s.open;
        // In is toward the end of the range nearer the centre, out the other.
        let corner = |rest: f32, inward: f32| {
            let outward = 100.0 - inward;
            (rest + (inward - rest) * s.round + (outward - rest) * s.spread).clamp(0.0, 100.0)
        };
        vec![
            (Motor::Mb, mb),
            (Motor::Mrh, corner(mouth.right_rest, mouth.right_limit_in)),
            (Motor::Mlh, corner(mouth.left_rest, mouth.left_limit_in)),
        ]
    }
}

/// A phoneme as a synthesizer said it: its name and when it starts.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Phoneme {
    pub at_ms: f64,
    pub name: String,
}

/// A viseme from `at_ms` to `end_ms`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Cue {
    pub at_ms: f64,
    pub end_ms: f64,
    pub viseme: Viseme,
}

use Viseme::{A, B, C, D, E, F, G, H, X};

/// ARPAbet (stress digits ignored) to visemes; a diphthong gives two.
pub fn arpabet(phoneme: &str) -> &'static [Viseme] {
    let p = phoneme.trim_end_matches(|c: char| c.is_ascii_digit());
    match p.to_ascii_uppercase().as_str() {
        "P" | "B" | "M" => &[A],
        "F" | "V" => &[G],
        "W" | "UW" | "UH" => &[F],
        "OW" => &[E, F],
        "AO" | "ER" | "R" => &[E],
        "AA" => &[D],
        "AW" => &[D, F],
        "AY" => &[D, B],
        "OY" => &[E, B],
        "EY" => &[C, B],
        "AE" | "EH" | "AH" | "HH" => &[C],
        "L" => &[H],
        "IY" | "IH" | "Y" => &[B],
        "" => &[X],
        _ => &[B],
    }
}

/// espeak-ng's English phoneme names to visemes (pauses are X).
pub fn espeak(phoneme: &str) -> &'static [Viseme] {
    // Stress and length marks are not phonemes of their own.
    let p = phoneme.trim_matches(|c| c == '\'' || c == ',');
    match p {
        "" | "_" | "_:" | "_!" | "_|" | "_^_" | "||" | "|" => &[X],
        "p" | "b" | "m" => &[A],
        "f" | "v" => &[G],
        "w" | "u:" | "U" | "U@" | "u" => &[F],
        "oU" | "o@" | "O@" => &[E, F],
        "O" | "O:" | "3:" | "3" | "r" | "r-" | "@r" | "A@" => &[E],
        "A:" | "a#" | "A" => &[D],
        "aU" => &[D, F],
        "aI" | "aI@" | "aI3" => &[D, B],
        "OI" => &[E, B],
        "eI" => &[C, B],
        "a" | "E" | "e" | "e@" | "V" | "@" | "@2" | "@5" | "h" => &[C],
        "l" | "@L" => &[H],
        "i" | "i:" | "I" | "I2" | "i@" | "j" => &[B],
        p if p.starts_with('_') => &[X],
        _ => &[B],
    }
}

/// How much earlier the lips close before p, b and m.
pub const CLOSE_EARLY_MS: f64 = 40.0;

/// The visemes of `phonemes` (each starting at its time, ending at the
/// next's, the last at `end_ms`), with the co-articulation rules of the
/// module docs; `frame_ms` is the shortest a viseme may show.
pub fn cues(
    phonemes: &[Phoneme],
    end_ms: f64,
    map: fn(&str) -> &'static [Viseme],
    frame_ms: f64,
) -> Vec<Cue> {
    let mut raw: Vec<Cue> = Vec::new();
    for (i, p) in phonemes.iter().enumerate() {
        let end = phonemes.get(i + 1).map_or(end_ms, |n| n.at_ms).max(p.at_ms);
        let visemes = map(&p.name);
        // Diphthongs split: each part an equal share.
        let part = (end - p.at_ms) / visemes.len() as f64;
        for (k, v) in visemes.iter().enumerate() {
            let at = p.at_ms + part * k as f64;
            raw.push(Cue {
                at_ms: at,
                end_ms: at + part,
                viseme: *v,
            });
        }
    }
    // One cue per run of the same viseme.
    let mut merged: Vec<Cue> = Vec::new();
    for c in raw {
        match merged.last_mut() {
            Some(last) if last.viseme == c.viseme => last.end_ms = c.end_ms,
            _ => merged.push(c),
        }
    }
    close_early(&mut merged);
    blend_short(merged, frame_ms)
}

/// Lips close early before p, b and m: the closed cue starts up to
/// [`CLOSE_EARLY_MS`] sooner, taking it from the cue before (which keeps
/// at least half its length).
fn close_early(cues: &mut [Cue]) {
    for i in 1..cues.len() {
        if cues[i].viseme.closed() && !cues[i - 1].viseme.closed() {
            let prev = cues[i - 1];
            let shift = CLOSE_EARLY_MS.min((prev.end_ms - prev.at_ms) / 2.0);
            cues[i - 1].end_ms -= shift;
            cues[i].at_ms -= shift;
        }
    }
}

/// When some cue is shorter than a frame, the cues become frames: each
/// frame-long slot shows the viseme that fills most of it, except that a
/// closing (p, b, m) always takes the slot at its middle, so the lips shut
/// however short it is. Cues a frame long or more are left as they are.
fn blend_short(cues: Vec<Cue>, frame_ms: f64) -> Vec<Cue> {
    if cues.iter().all(|c| c.end_ms - c.at_ms >= frame_ms - 1e-9) || cues.is_empty() {
        return cues;
    }
    let start = cues[0].at_ms;
    let end = cues[cues.len() - 1].end_ms;
    let n = ((end - start) / frame_ms).ceil().max(1.0) as usize;
    let mut slots: Vec<Viseme> = (0..n)
        .map(|k| {
            let (a, b) = (
                start + k as f64 * frame_ms,
                start + (k + 1) as f64 * frame_ms,
            );
            let mut share = [0.0f64; 9];
            for c in &cues {
                let overlap = c.end_ms.min(b) - c.at_ms.max(a);
                if overlap > 0.0 {
                    share[c.viseme as usize] += overlap;
                }
            }
            let best = (0..9)
                .max_by(|x, y| share[*x].total_cmp(&share[*y]))
                .unwrap_or(8);
            Viseme::ALL[best]
        })
        .collect();
    for c in cues.iter().filter(|c| c.viseme.closed()) {
        let k = (((c.at_ms + c.end_ms) / 2.0 - start) / frame_ms).floor() as usize;
        if let Some(s) = slots.get_mut(k) {
            *s = c.viseme;
        }
    }
    let mut out: Vec<Cue> = Vec::new();
    for (k, v) in slots.drain(..).enumerate() {
        let at = start + k as f64 * frame_ms;
        match out.last_mut() {
            Some(last) if last.viseme == v => last.end_ms = at + frame_ms,
            _ => out.push(Cue {
                at_ms: at,
                end_ms: at + frame_ms,
                viseme: v,
            }),
        }
    }
    out
}

/// How long the mouth takes to move into a viseme, at most.
pub const TRANSITION_MS: f64 = 50.0;

/// The mouth moves that show `cues` on `mouth`, ending at rest: each cue's
/// shape is reached from the one before within [`TRANSITION_MS`] (or half
/// the cue, when shorter). Every move counts as an opening, so each viseme
/// shows for at least a frame.
pub fn mouth_moves(cues: &[Cue], mouth: &Mouth, word_of: impl Fn(f64) -> u32) -> Vec<MouthMove> {
    let mut out = Vec::new();
    let end = cues.last().map_or(0.0, |c| c.end_ms);
    let last = Cue {
        at_ms: end,
        end_ms: end + TRANSITION_MS,
        viseme: Viseme::X,
    };
    for c in cues.iter().chain(std::iter::once(&last)) {
        out.extend(cue_moves(c, mouth, word_of(c.at_ms)));
    }
    out
}

/// The mouth moves of one cue (of word `word`): toward its shape, in at
/// most [`TRANSITION_MS`] and half the cue.
pub fn cue_moves(c: &Cue, mouth: &Mouth, word: u32) -> impl Iterator<Item = MouthMove> {
    let duration_ms = TRANSITION_MS.min((c.end_ms - c.at_ms) / 2.0).max(0.0);
    let at_ms = c.at_ms;
    c.viseme
        .targets(mouth)
        .into_iter()
        .map(move |(motor, target)| MouthMove {
            at_ms,
            motor,
            target,
            duration_ms,
            word,
            opens: true,
        })
}

/// The viseme on show at `t_ms` (X outside the cues).
pub fn at(cues: &[Cue], t_ms: f64) -> Viseme {
    cues.iter()
        .find(|c| c.at_ms <= t_ms && t_ms < c.end_ms)
        .map_or(X, |c| c.viseme)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ph(list: &[(f64, &str)]) -> Vec<Phoneme> {
        list.iter()
            .map(|(t, n)| Phoneme {
                at_ms: *t,
                name: n.to_string(),
            })
            .collect()
    }

    #[test]
    fn phonemes_map_to_the_published_shapes() {
        assert_eq!(arpabet("M"), [A]);
        assert_eq!(arpabet("AA1"), [D]);
        assert_eq!(arpabet("AY2"), [D, B], "a diphthong splits");
        assert_eq!(arpabet("F"), [G]);
        assert_eq!(arpabet("UW0"), [F]);
        assert_eq!(espeak("b"), [A]);
        assert_eq!(espeak("aI"), [D, B]);
        assert_eq!(espeak("'oU"), [E, F]);
        assert_eq!(espeak("_:"), [X]);
        assert_eq!(espeak("l"), [H]);
        for v in Viseme::ALL {
            if let Some(s) = v.shape() {
                assert!((0.0..=1.0).contains(&s.open), "{v:?}");
            }
        }
    }

    #[test]
    fn hello_mama_with_early_closing_and_split_diphthongs() {
        // "my": m aI, then a pause.
        let p = ph(&[(0.0, "_:"), (100.0, "m"), (180.0, "aI"), (380.0, "_:")]);
        let c = cues(&p, 500.0, espeak, 10.0);
        let vs: Vec<Viseme> = c.iter().map(|c| c.viseme).collect();
        assert_eq!(vs, [X, A, D, B, X]);
        // The lips close 40 ms early.
        assert_eq!(c[1].at_ms, 60.0);
        // The diphthong's halves.
        assert_eq!((c[2].at_ms, c[2].end_ms), (180.0, 280.0));
        assert_eq!(at(&c, 70.0), A);
        assert_eq!(at(&c, 300.0), B);
        assert_eq!(at(&c, 600.0), X);
    }

    #[test]
    fn short_phonemes_blend_and_a_closing_always_shows_a_frame() {
        // A 5 ms "t" between vowels blends away at 16 ms frames; a 6 ms "p"
        // still shows for a frame.
        let p = ph(&[
            (0.0, "a"),
            (100.0, "t"),
            (105.0, "a"),
            (200.0, "p"),
            (206.0, "i:"),
        ]);
        let c = cues(&p, 300.0, espeak, 16.0);
        let vs: Vec<Viseme> = c.iter().map(|c| c.viseme).collect();
        assert_eq!(vs, [C, A, B], "{c:?}");
        let closed = c.iter().find(|c| c.viseme == A).unwrap();
        assert!(closed.end_ms - closed.at_ms >= 16.0 - 1e-9, "{closed:?}");
        // Every cue lasts at least a frame and they do not overlap.
        for w in c.windows(2) {
            assert!(w[0].end_ms <= w[1].at_ms + 1e-9, "{c:?}");
        }
        assert!(c.iter().all(|c| c.end_ms - c.at_ms >= 16.0 - 1e-9), "{c:?}");
    }

    #[test]
    fn closed_is_closed_and_wide_is_wide_on_the_default_face() {
        let face = crate::face::Face::default_face();
        let mouth = Mouth::of(&face);
        let mb = |v: Viseme| v.targets(&mouth)[0].1;
        assert!((mb(A) - mouth.closed).abs() <= 5.0, "nearly shut");
        assert_eq!(mb(X), mouth.rest);
        let openness = |v| (mb(v) - mouth.closed).abs();
        assert!(openness(D) > openness(C) && openness(C) > openness(B));
        // A face's own shape replaces the default.
        let mut own = mouth.clone();
        own.visemes
            .insert('D', vec![(Motor::Mb, -50.0), (Motor::Mrv, 4.0)]);
        let d = D.targets(&own);
        assert!(d.contains(&(Motor::Mb, mouth.rest - 50.0)), "{d:?}");
        assert!(
            d.contains(&(Motor::Mrv, mouth.rest_of(Motor::Mrv) + 4.0)),
            "{d:?}"
        );
        assert!(d.contains(&(Motor::Mrh, mouth.right_rest)), "{d:?}");
        // Rounded: the corners come in.
        let right = |v: Viseme| v.targets(&mouth)[1].1;
        assert!((right(F) - mouth.right_in).abs() < (right(X) - mouth.right_in).abs());
    }
}
