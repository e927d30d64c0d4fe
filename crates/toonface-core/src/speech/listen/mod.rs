//! The mouth from the audio itself: a live analysis of any voice's samples
//! into the mouth chart's shape classes, ten milliseconds at a time.
//!
//! The samples are brought to 16 kHz (linear interpolation), cut into
//! 25 ms frames every 10 ms (Hann window, 512-point FFT), and each frame
//! becomes [`BANDS`] log energies on a mel scale, its loudness against
//! the loudest frame heard lately, and its zero-crossing rate. A frame is
//! classified with the frames around it ([`CONTEXT`] on each side, so the
//! decision for a frame comes `CONTEXT` frames late: the audio it goes
//! with is to be delayed as much) by a linear classifier (softmax
//! regression) trained on espeak-ng's speech, whose phoneme times label
//! every frame (`tools/listen-train.rs` makes `weights.rs`).
//!
//! What it can tell: silence and closed lips (low energy, or the short
//! silence before a burst), open and wide vowels (energy and the first
//! formant's place in the low bands), rounded vowels (energy gathered in
//! the lowest bands, the second formant low), and teeth (the noise of s,
//! f, sh and t high in the spectrum). What it cannot: a closure the voice
//! does not pause for (an m inside a word sounds like a nasal vowel), and
//! shapes that sound the same; voices far from espeak-ng's (children,
//! whispering) fit it less well. Pure: no audio device, no thread.

pub mod align;
mod weights;

use super::viseme::{Cue, Viseme};

/// The rate the analysis runs at.
pub const RATE: u32 = 16_000;
/// Samples between frames: 10 ms.
pub const HOP: usize = 160;
/// Samples in a frame: 25 ms.
const WINDOW: usize = 400;
const FFT: usize = 512;
/// Mel bands, from 100 Hz to 7.6 kHz.
pub const BANDS: usize = 20;
const LOW_HZ: f32 = 100.0;
const HIGH_HZ: f32 = 7600.0;
/// Features of one frame: the bands, loudness, zero crossings.
pub const PER_FRAME: usize = BANDS + 2;
/// Frames on each side a frame is classified with.
pub const CONTEXT: usize = 4;
/// Features a frame is classified by.
pub const DIM: usize = PER_FRAME * (2 * CONTEXT + 1);
/// Frames below this loudness (dB under the loudest lately) are silence.
const SILENCE_DB: f32 = -38.0;
/// The least the loudest lately may be (a frame's energy in dB, samples
/// from -1 to 1; a voice at a tenth of full scale is about 17 dB).
const FLOOR_DB: f32 = 0.0;

/// The mouth chart's shapes, by what the audio can tell apart.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Class {
    /// Lips shut, or at rest: A and X.
    Closed,
    /// Open: C and H.
    Open,
    /// Wide open: D.
    Wide,
    /// Rounded: E and F.
    Round,
    /// Teeth together or lip on teeth: B and G.
    Teeth,
}

impl Class {
    pub const ALL: [Class; 5] = [
        Class::Closed,
        Class::Open,
        Class::Wide,
        Class::Round,
        Class::Teeth,
    ];

    /// The class a viseme belongs to.
    pub fn of(v: Viseme) -> Class {
        match v {
            Viseme::A | Viseme::X => Class::Closed,
            Viseme::C | Viseme::H => Class::Open,
            Viseme::D => Class::Wide,
            Viseme::E | Viseme::F => Class::Round,
            Viseme::B | Viseme::G => Class::Teeth,
        }
    }

    /// The viseme the mouth shows for it.
    pub fn viseme(self) -> Viseme {
        match self {
            Class::Closed => Viseme::A,
            Class::Open => Viseme::C,
            Class::Wide => Viseme::D,
            Class::Round => Viseme::F,
            Class::Teeth => Viseme::B,
        }
    }

    pub fn index(self) -> usize {
        self as usize
    }
}

/// One frame's decision: its start (ms from the first sample) and the
/// shape, with X for silence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Heard {
    pub at_ms: f64,
    pub viseme: Viseme,
}

/// The analysis of one voice, fed as its samples come.
#[derive(Debug, Clone)]
pub struct Listener {
    /// Input samples per analysis sample.
    step: f64,
    /// Where the next analysis sample falls in the input, from `held[0]`.
    pos: f64,
    /// The input samples not yet passed.
    held: Vec<f32>,
    /// Analysis samples not yet framed.
    samples: Vec<f32>,
    /// Frames' features not yet classified (the context around them).
    frames: Vec<[f32; PER_FRAME]>,
    /// The loudest frame lately (dB), decaying slowly.
    peak_db: f32,
    /// Frames made so far.
    made: u64,
    /// Frames decided so far.
    decided: u64,
    bank: Bank,
}

impl Listener {
    /// A listener for samples at `rate` Hz (mono).
    pub fn new(rate: u32) -> Listener {
        Listener {
            step: rate.max(1) as f64 / RATE as f64,
            pos: 0.0,
            held: Vec::new(),
            samples: Vec::new(),
            frames: Vec::new(),
            peak_db: FLOOR_DB,
            made: 0,
            decided: 0,
            bank: Bank::new(),
        }
    }

    /// Takes `input` (samples from -1 to 1); returns the frames decided
    /// since, oldest first. A frame is decided [`CONTEXT`] frames after it
    /// was heard.
    pub fn push(&mut self, input: &[f32]) -> Vec<Heard> {
        self.resample(input);
        let mut out = Vec::new();
        while self.samples.len() >= WINDOW {
            let f = self
                .bank
                .features(&self.samples[..WINDOW], &mut self.peak_db);
            self.samples.drain(..HOP);
            self.frames.push(f);
            self.made += 1;
            if self.frames.len() == 1 {
                // The first frame stands in for the context before it.
                for _ in 0..CONTEXT {
                    self.frames.push(f);
                }
            }
            if self.frames.len() > 2 * CONTEXT {
                out.push(self.decide());
            }
        }
        out
    }

    /// The frames left at the end of the voice, decided with what was
    /// heard (the context after them is the last frame).
    pub fn finish(&mut self) -> Vec<Heard> {
        let mut out = Vec::new();
        while self.decided < self.made {
            let last = *self.frames.last().unwrap_or(&[0.0; PER_FRAME]);
            self.frames.push(last);
            if self.frames.len() > 2 * CONTEXT {
                out.push(self.decide());
            }
        }
        out
    }

    /// Classifies the middle of the first `2 * CONTEXT + 1` frames, and
    /// lets the oldest go.
    fn decide(&mut self) -> Heard {
        let mut x = [0.0f32; DIM];
        for (k, f) in self.frames[..=2 * CONTEXT].iter().enumerate() {
            x[k * PER_FRAME..(k + 1) * PER_FRAME].copy_from_slice(f);
        }
        let viseme = viseme_of(&x);
        self.frames.remove(0);
        let at_ms = self.decided as f64 * HOP as f64 * 1000.0 / RATE as f64;
        self.decided += 1;
        Heard { at_ms, viseme }
    }

    /// Linear interpolation of `input` to [`RATE`].
    fn resample(&mut self, input: &[f32]) {
        self.held.extend_from_slice(input);
        while self.pos + 1.0 < self.held.len() as f64 {
            let i = self.pos as usize;
            let t = (self.pos - i as f64) as f32;
            self.samples
                .push(self.held[i] * (1.0 - t) + self.held[i + 1] * t);
            self.pos += self.step;
        }
        let used = (self.pos as usize).min(self.held.len());
        self.held.drain(..used);
        self.pos -= used as f64;
    }
}

/// The frames heard as the mouth's cues: runs of one viseme, each run
/// shorter than `min_ms` (a frame of the loop, and at least two of the
/// listener's) taken into the one before it, the last ending at `end_ms`.
pub fn cues(heard: &[Heard], end_ms: f64, min_ms: f64) -> Vec<Cue> {
    let min_ms = min_ms.max(2.0 * HOP as f64 * 1000.0 / RATE as f64);
    let mut runs: Vec<Cue> = Vec::new();
    for h in heard {
        match runs.last_mut() {
            Some(last) if last.viseme == h.viseme => last.end_ms = h.at_ms + 10.0,
            _ => runs.push(Cue {
                at_ms: h.at_ms,
                end_ms: h.at_ms + 10.0,
                viseme: h.viseme,
            }),
        }
    }
    let mut out: Vec<Cue> = Vec::new();
    for c in runs {
        match out.last_mut() {
            Some(last) if c.end_ms - c.at_ms < min_ms || last.viseme == c.viseme => {
                last.end_ms = c.end_ms;
            }
            _ => out.push(c),
        }
    }
    if let Some(last) = out.last_mut() {
        last.end_ms = last.end_ms.max(end_ms);
    }
    out
}

/// Cues from frames as a live voice is heard: a run of one viseme
/// becomes a cue once it has lasted `min_ms` (a run shorter than that
/// never shows: the cue before it goes on), so a cue is known `min_ms`
/// after it starts, with the listener's look-ahead before that.
#[derive(Debug, Clone)]
pub struct LiveCues {
    min_ms: f64,
    /// The run being heard: its start, its viseme, its end so far.
    run: Option<(f64, Viseme, f64)>,
    /// The viseme of the last cue given.
    shown: Option<Viseme>,
}

impl LiveCues {
    pub fn new(min_ms: f64) -> LiveCues {
        LiveCues {
            min_ms: min_ms.max(2.0 * HOP as f64 * 1000.0 / RATE as f64),
            run: None,
            shown: None,
        }
    }

    /// Takes the next frame; returns the cue it completes, if any (its end
    /// is a guess: the next cue's start replaces it).
    pub fn push(&mut self, h: Heard) -> Option<Cue> {
        let frame_ms = HOP as f64 * 1000.0 / RATE as f64;
        let run = match self.run {
            Some((at, v, _)) if v == h.viseme => (at, v, h.at_ms + frame_ms),
            _ => (h.at_ms, h.viseme, h.at_ms + frame_ms),
        };
        self.run = Some(run);
        let (at, viseme, end) = run;
        if end - at + 1e-9 < self.min_ms || self.shown == Some(viseme) {
            return None;
        }
        self.shown = Some(viseme);
        Some(Cue {
            at_ms: at,
            end_ms: at + 2.0 * super::viseme::TRANSITION_MS,
            viseme,
        })
    }

    /// The viseme of the last cue given (X before any).
    pub fn showing(&self) -> Viseme {
        self.shown.unwrap_or(Viseme::X)
    }
}

/// Every frame of a whole recording's features, with [`CONTEXT`] as the
/// live listener has it: for training and for tests.
pub fn features(samples: &[f32], rate: u32) -> Vec<[f32; DIM]> {
    let mut l = Listener::new(rate);
    let mut frames: Vec<[f32; PER_FRAME]> = Vec::new();
    l.resample(samples);
    while l.samples.len() >= WINDOW {
        frames.push(l.bank.features(&l.samples[..WINDOW], &mut l.peak_db));
        l.samples.drain(..HOP);
    }
    let n = frames.len();
    (0..n)
        .map(|i| {
            let mut x = [0.0f32; DIM];
            for k in 0..=2 * CONTEXT {
                let j = (i + k).saturating_sub(CONTEXT).min(n - 1);
                x[k * PER_FRAME..(k + 1) * PER_FRAME].copy_from_slice(&frames[j]);
            }
            x
        })
        .collect()
}

/// Whether a frame's features (its middle frame) are silence.
pub fn silent(x: &[f32; DIM]) -> bool {
    x[CONTEXT * PER_FRAME + BANDS] < SILENCE_DB
}

/// The viseme the mouth shows for a frame's features: its class's, with
/// X for a closed mouth in silence.
pub fn viseme_of(x: &[f32; DIM]) -> Viseme {
    match classify(x) {
        Class::Closed if silent(x) => Viseme::X,
        c => c.viseme(),
    }
}

/// The class the trained weights give `x`.
pub fn classify(x: &[f32; DIM]) -> Class {
    let scores = scores(x, &weights::MEAN, &weights::SCALE, &weights::W, &weights::B);
    let best = (0..Class::ALL.len())
        .max_by(|&a, &b| scores[a].total_cmp(&scores[b]))
        .unwrap_or(0);
    Class::ALL[best]
}

/// A linear classifier's scores for `x`, normalized by `mean` and `scale`.
pub fn scores(
    x: &[f32; DIM],
    mean: &[f32; DIM],
    scale: &[f32; DIM],
    w: &[[f32; DIM]; 5],
    b: &[f32; 5],
) -> [f32; 5] {
    let mut out = *b;
    for (c, row) in w.iter().enumerate() {
        let mut s = 0.0;
        for i in 0..DIM {
            s += row[i] * (x[i] - mean[i]) * scale[i];
        }
        out[c] += s;
    }
    out
}

/// The mel filter bank and the FFT's tables.
#[derive(Debug, Clone)]
struct Bank {
    window: Vec<f32>,
    /// Each band's (first bin, weights).
    bands: Vec<(usize, Vec<f32>)>,
    re: Vec<f32>,
    im: Vec<f32>,
}

fn mel(hz: f32) -> f32 {
    2595.0 * (1.0 + hz / 700.0).log10()
}

fn hz(mel: f32) -> f32 {
    700.0 * (10f32.powf(mel / 2595.0) - 1.0)
}

impl Bank {
    fn new() -> Bank {
        let window = (0..WINDOW)
            .map(|i| {
                let a = std::f32::consts::TAU * i as f32 / (WINDOW - 1) as f32;
                0.5 - 0.5 * a.cos()
            })
            .collect();
        let bin = |f: f32| f * FFT as f32 / RATE as f32;
        let (lo, hi) = (mel(LOW_HZ), mel(HIGH_HZ));
        let edges: Vec<f32> = (0..BANDS + 2)
            .map(|k| bin(hz(lo + (hi - lo) * k as f32 / (BANDS + 1) as f32)))
            .collect();
        let bands = (0..BANDS)
            .map(|k| {
                let (a, m, c) = (edges[k], edges[k + 1], edges[k + 2]);
                let first = a.floor() as usize;
                let weights = (first..=c.ceil() as usize)
                    .map(|j| {
                        let j = j as f32;
                        if j <= m {
                            ((j - a) / (m - a).max(1e-6)).max(0.0)
                        } else {
                            ((c - j) / (c - m).max(1e-6)).max(0.0)
                        }
                    })
                    .collect();
                (first, weights)
            })
            .collect();
        Bank {
            window,
            bands,
            re: vec![0.0; FFT],
            im: vec![0.0; FFT],
        }
    }

    /// One frame's features: the bands (dB under its loudness), its
    /// loudness under `peak_db` (which it raises, or lets decay), its
    /// zero-crossing rate.
    fn features(&mut self, frame: &[f32], peak_db: &mut f32) -> [f32; PER_FRAME] {
        let mut out = [0.0f32; PER_FRAME];
        let crossings = frame
            .windows(2)
            .filter(|w| (w[0] >= 0.0) != (w[1] >= 0.0))
            .count();
        // Pre-emphasis, so the upper bands are not lost under the first
        // formant.
        let mut last = 0.0;
        for i in 0..FFT {
            let s = frame.get(i).copied().unwrap_or(0.0);
            let v = if i < WINDOW {
                (s - 0.97 * last) * self.window[i]
            } else {
                0.0
            };
            last = s;
            self.re[i] = v;
            self.im[i] = 0.0;
        }
        fft(&mut self.re, &mut self.im);
        let mut total = 0.0f32;
        let mut bands = [0.0f32; BANDS];
        for (k, (first, ws)) in self.bands.iter().enumerate() {
            let mut e = 1e-10;
            for (j, w) in ws.iter().enumerate() {
                let b = first + j;
                if b <= FFT / 2 {
                    e += w * (self.re[b] * self.re[b] + self.im[b] * self.im[b]);
                }
            }
            total += e;
            bands[k] = 10.0 * e.log10();
        }
        let level = 10.0 * total.log10();
        *peak_db = if level > *peak_db {
            level
        } else {
            // About 10 dB in 2 s, so a quieter talker is heard again soon,
            // but never under the floor: silence stays silence.
            (*peak_db - 0.05).max(FLOOR_DB)
        };
        for k in 0..BANDS {
            out[k] = bands[k] - level;
        }
        out[BANDS] = (level - *peak_db).max(-80.0);
        out[BANDS + 1] = crossings as f32 / frame.len() as f32;
        out
    }
}

/// An in-place radix-2 FFT (the length a power of two).
fn fft(re: &mut [f32], im: &mut [f32]) {
    let n = re.len();
    let mut j = 0;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    let mut len = 2;
    while len <= n {
        let a = -std::f32::consts::TAU / len as f32;
        let (wr, wi) = (a.cos(), a.sin());
        for start in (0..n).step_by(len) {
            let (mut cr, mut ci) = (1.0f32, 0.0f32);
            for k in 0..len / 2 {
                let (p, q) = (start + k, start + k + len / 2);
                let tr = re[q] * cr - im[q] * ci;
                let ti = re[q] * ci + im[q] * cr;
                re[q] = re[p] - tr;
                im[q] = im[p] - ti;
                re[p] += tr;
                im[p] += ti;
                let next = cr * wr - ci * wi;
                ci = cr * wi + ci * wr;
                cr = next;
            }
        }
        len <<= 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fft_finds_a_tone_in_its_bin() {
        let mut re: Vec<f32> = (0..FFT)
            .map(|i| (std::f32::consts::TAU * 32.0 * i as f32 / FFT as f32).sin())
            .collect();
        let mut im = vec![0.0; FFT];
        fft(&mut re, &mut im);
        let power: Vec<f32> = (0..=FFT / 2)
            .map(|k| re[k] * re[k] + im[k] * im[k])
            .collect();
        let peak = (0..power.len())
            .max_by(|&a, &b| power[a].total_cmp(&power[b]))
            .unwrap_or(0);
        assert_eq!(peak, 32);
    }

    #[test]
    fn silence_is_x_and_every_frame_is_decided_once() {
        let mut l = Listener::new(22_050);
        let mut heard = Vec::new();
        // 0.5 s of silence then 0.5 s of a loud vowel-like buzz, in odd
        // chunks.
        let samples: Vec<f32> = (0..22_050)
            .map(|i| {
                if i < 11_025 {
                    0.0
                } else {
                    let t = i as f32 / 22_050.0;
                    0.5 * (std::f32::consts::TAU * 120.0 * t).sin()
                        + 0.3 * (std::f32::consts::TAU * 700.0 * t).sin()
                }
            })
            .collect();
        for chunk in samples.chunks(333) {
            heard.extend(l.push(chunk));
        }
        heard.extend(l.finish());
        // One frame a hop from the first window's end on.
        let expected = (16_000 - WINDOW) / HOP + 1;
        assert!(
            heard.len().abs_diff(expected) <= 1,
            "{} frames",
            heard.len()
        );
        for (k, h) in heard.iter().enumerate() {
            assert!((h.at_ms - k as f64 * 10.0).abs() < 1e-6);
        }
        assert!(heard[..40].iter().all(|h| h.viseme == Viseme::X));
        assert!(heard[60..90].iter().all(|h| h.viseme != Viseme::X));
    }

    #[test]
    fn short_runs_join_the_cue_before() {
        let h = |k: usize, viseme| Heard {
            at_ms: k as f64 * 10.0,
            viseme,
        };
        let heard = [
            h(0, Viseme::X),
            h(1, Viseme::X),
            h(2, Viseme::C),
            h(3, Viseme::C),
            h(4, Viseme::C),
            h(5, Viseme::B),
            h(6, Viseme::C),
            h(7, Viseme::A),
            h(8, Viseme::A),
        ];
        let cues = cues(&heard, 100.0, 16.7);
        let shown: Vec<(f64, f64, Viseme)> =
            cues.iter().map(|c| (c.at_ms, c.end_ms, c.viseme)).collect();
        assert_eq!(
            shown,
            [
                (0.0, 20.0, Viseme::X),
                (20.0, 70.0, Viseme::C),
                (70.0, 100.0, Viseme::A)
            ]
        );
    }

    #[test]
    fn live_cues_show_the_runs_the_whole_recording_shows() {
        let h = |k: usize, viseme| Heard {
            at_ms: k as f64 * 10.0,
            viseme,
        };
        let heard = [
            h(0, Viseme::X),
            h(1, Viseme::X),
            h(2, Viseme::C),
            h(3, Viseme::C),
            h(4, Viseme::C),
            h(5, Viseme::B),
            h(6, Viseme::C),
            h(7, Viseme::A),
            h(8, Viseme::A),
        ];
        let mut live = LiveCues::new(16.7);
        let got: Vec<(f64, Viseme)> = heard
            .iter()
            .filter_map(|&f| live.push(f))
            .map(|c| (c.at_ms, c.viseme))
            .collect();
        let whole: Vec<(f64, Viseme)> = cues(&heard, 100.0, 16.7)
            .iter()
            .map(|c| (c.at_ms, c.viseme))
            .collect();
        assert_eq!(got, whole);
        assert_eq!(live.showing(), Viseme::A);
    }

    #[test]
    fn the_live_listener_and_the_whole_recording_agree() {
        let samples: Vec<f32> = (0..16_000)
            .map(|i| ((i * 7919) % 1000) as f32 / 1000.0 - 0.5)
            .collect();
        let whole: Vec<Viseme> = features(&samples, 16_000).iter().map(viseme_of).collect();
        let mut l = Listener::new(16_000);
        let mut live = Vec::new();
        for chunk in samples.chunks(320) {
            live.extend(l.push(chunk));
        }
        live.extend(l.finish());
        let live: Vec<Viseme> = live.iter().map(|h| h.viseme).collect();
        assert_eq!(live, whole);
    }
}
