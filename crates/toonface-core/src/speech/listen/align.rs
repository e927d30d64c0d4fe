//! A transcript's phonemes placed on a recorded voice: the transcript is
//! spoken by a reference voice whose phoneme times are known (espeak-ng,
//! by the caller: this module is pure), both voices become the listener's
//! frames, and dynamic time warping finds the path through them that
//! matches each frame of the reference with the frame of the voice that
//! sounds most like it; each phoneme moves with its frame.
//!
//! The frames are the listener's mel bands, loudness and zero crossings,
//! each band's mean and spread taken out over the whole utterance, so a
//! voice higher, lower or louder than the reference still lines up with
//! it. The path may not run more than a quarter of the longer voice (and
//! at least half a second) away from the straight line between the two
//! ends. What it cannot do: words the voice says that the transcript lacks
//! (or the other way round) pull their neighbours with them; a voice much
//! slower or faster in one place than the reference is (a long pause)
//! still aligns, within the band.

use super::{BANDS, CONTEXT, DIM, PER_FRAME, features};
use crate::speech::viseme::Phoneme;

/// Each frame's own features, less each band's mean, over its spread.
fn normalized(frames: &[[f32; DIM]]) -> Vec<[f32; PER_FRAME]> {
    let mid = |x: &[f32; DIM]| {
        let mut f = [0.0f32; PER_FRAME];
        f.copy_from_slice(&x[CONTEXT * PER_FRAME..(CONTEXT + 1) * PER_FRAME]);
        f
    };
    let own: Vec<[f32; PER_FRAME]> = frames.iter().map(mid).collect();
    let n = own.len().max(1) as f32;
    let mut mean = [0.0f32; PER_FRAME];
    for f in &own {
        for (m, v) in mean.iter_mut().zip(f) {
            *m += v / n;
        }
    }
    let mut spread = [0.0f32; PER_FRAME];
    for f in &own {
        for k in 0..PER_FRAME {
            spread[k] += (f[k] - mean[k]).powi(2) / n;
        }
    }
    // Loudness counts twice: it is where pauses and closures show.
    own.iter()
        .map(|f| {
            let mut g = [0.0f32; PER_FRAME];
            for k in 0..PER_FRAME {
                g[k] = (f[k] - mean[k]) / spread[k].sqrt().max(1e-3);
            }
            g[BANDS] *= 2.0;
            g
        })
        .collect()
}

/// The path's voice frame for each reference frame.
fn warp(voice: &[[f32; PER_FRAME]], reference: &[[f32; PER_FRAME]]) -> Vec<usize> {
    let (n, m) = (voice.len(), reference.len());
    if n == 0 || m == 0 {
        return vec![0; m];
    }
    let band = (n.max(m) / 4).max(50);
    let line = |j: usize| j as f64 * (n - 1) as f64 / (m - 1).max(1) as f64;
    let cost = |i: usize, j: usize| -> f32 {
        voice[i]
            .iter()
            .zip(&reference[j])
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f32>()
            .sqrt()
    };
    // Cumulative cost and the step taken, over the band of each column.
    let lo = |j: usize| (line(j) as usize).saturating_sub(band);
    let hi = |j: usize| ((line(j) as usize) + band).min(n - 1);
    let mut acc: Vec<Vec<f32>> = Vec::with_capacity(m);
    let mut step: Vec<Vec<u8>> = Vec::with_capacity(m);
    for j in 0..m {
        let (a, b) = (lo(j), hi(j));
        let mut col = vec![f32::INFINITY; b - a + 1];
        let mut from = vec![0u8; b - a + 1];
        for i in a..=b {
            let prev = |ii: usize, jj: usize| -> f32 {
                if jj >= m || ii < lo(jj) || ii > hi(jj) {
                    return f32::INFINITY;
                }
                acc[jj][ii - lo(jj)]
            };
            let c = cost(i, j);
            let (best, how) = if i == 0 && j == 0 {
                (0.0, 0)
            } else {
                let diag = if i > 0 && j > 0 {
                    prev(i - 1, j - 1)
                } else {
                    f32::INFINITY
                };
                let left = if j > 0 { prev(i, j - 1) } else { f32::INFINITY };
                let down = if i > a { col[i - 1 - a] } else { f32::INFINITY };
                let options = [(diag + c, 0u8), (left + c, 1), (down + c, 2)];
                options
                    .into_iter()
                    .min_by(|x, y| x.0.total_cmp(&y.0))
                    .unwrap_or((f32::INFINITY, 0))
            };
            col[i - a] = best + if i == 0 && j == 0 { c } else { 0.0 };
            from[i - a] = how;
        }
        acc.push(col);
        step.push(from);
    }
    // Back from the end, keeping the lowest voice frame each reference
    // frame meets.
    let mut at = vec![usize::MAX; m];
    let (mut i, mut j) = (n - 1, m - 1);
    if i < lo(j) || i > hi(j) {
        i = hi(j);
    }
    loop {
        at[j] = at[j].min(i);
        if i == 0 && j == 0 {
            break;
        }
        match step[j][i - lo(j)] {
            0 if i > 0 && j > 0 => {
                i -= 1;
                j -= 1;
            }
            1 if j > 0 => j -= 1,
            2 if i > 0 => i -= 1,
            _ if j > 0 => j -= 1,
            _ => i -= 1,
        }
    }
    at
}

/// Where a reference's times fall in the voice it was aligned to.
#[derive(Debug, Clone, PartialEq)]
pub struct Warp {
    /// The voice's frame for each of the reference's (10 ms frames).
    path: Vec<usize>,
}

impl Warp {
    /// The reference's (`reference_rate` samples) alignment to `voice`'s.
    pub fn new(voice: (&[f32], u32), reference: (&[f32], u32)) -> Warp {
        let v = normalized(&features(voice.0, voice.1));
        let r = normalized(&features(reference.0, reference.1));
        Warp { path: warp(&v, &r) }
    }

    /// Reference time `ms`, in the voice.
    pub fn at(&self, ms: f64) -> f64 {
        const FRAME_MS: f64 = 10.0;
        let Some(last) = self.path.len().checked_sub(1) else {
            return ms;
        };
        let x = (ms / FRAME_MS).max(0.0);
        let j = (x as usize).min(last);
        let k = (j + 1).min(last);
        let t = (x - j as f64).min(1.0);
        (self.path[j] as f64 * (1.0 - t) + self.path[k] as f64 * t) * FRAME_MS
    }

    /// `phonemes` of the reference, where the voice says them (in time
    /// order, as the cues want them).
    pub fn phonemes(&self, phonemes: &[Phoneme]) -> Vec<Phoneme> {
        let mut out: Vec<Phoneme> = phonemes
            .iter()
            .map(|p| Phoneme {
                at_ms: self.at(p.at_ms),
                name: p.name.clone(),
            })
            .collect();
        for k in 1..out.len() {
            if out[k].at_ms < out[k - 1].at_ms {
                out[k].at_ms = out[k - 1].at_ms;
            }
        }
        out
    }
}

/// `phonemes`, timed on `reference` (samples at its rate), moved to where
/// `voice` says them.
pub fn align(voice: (&[f32], u32), reference: (&[f32], u32), phonemes: &[Phoneme]) -> Vec<Phoneme> {
    Warp::new(voice, reference).phonemes(phonemes)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A buzz whose pitch and loudness follow `shape` (Hz, amplitude) over
    /// `ms`, at 16 kHz.
    fn buzz(parts: &[(f64, f32, f32)]) -> Vec<f32> {
        let mut out = Vec::new();
        let mut phase = 0.0f32;
        for &(ms, hz, amp) in parts {
            for _ in 0..(ms * 16.0) as usize {
                phase += std::f32::consts::TAU * hz / 16_000.0;
                out.push(amp * (phase.sin() + 0.5 * (3.0 * phase).sin()));
            }
        }
        out
    }

    #[test]
    fn a_slower_voice_gets_the_phonemes_where_it_says_them() {
        // Silence, a low part, a high part, silence; the voice takes twice
        // as long over the low part.
        let reference = buzz(&[
            (200.0, 0.0, 0.0),
            (300.0, 150.0, 0.5),
            (300.0, 2500.0, 0.3),
            (200.0, 0.0, 0.0),
        ]);
        let voice = buzz(&[
            (200.0, 0.0, 0.0),
            (600.0, 150.0, 0.5),
            (300.0, 2500.0, 0.3),
            (200.0, 0.0, 0.0),
        ]);
        let ph = |at_ms: f64, name: &str| Phoneme {
            at_ms,
            name: name.into(),
        };
        let moved = align(
            (&voice, 16_000),
            (&reference, 16_000),
            &[ph(200.0, "a"), ph(500.0, "s"), ph(800.0, "_")],
        );
        let at: Vec<f64> = moved.iter().map(|p| p.at_ms).collect();
        for (got, want) in at.iter().zip([200.0, 800.0, 1100.0]) {
            assert!((got - want).abs() <= 40.0, "{at:?}");
        }
    }
}
