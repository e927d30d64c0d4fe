//! A clip: a recorded voice in a sound file, decoded to mono samples for
//! the listener (`speech::listen`) and the sound device. WAV: PCM of 8,
//! 16, 24 or 32 bits, or 32-bit float, at any rate, any number of
//! channels (mixed to one). hound reads the format; nothing here parses
//! bytes.

use std::path::Path;

/// A decoded clip.
#[derive(Debug, Clone, PartialEq)]
pub struct Clip {
    /// Samples a second.
    pub rate: u32,
    /// Mono, -1 to 1.
    pub samples: Vec<f32>,
}

impl Clip {
    /// Its length in milliseconds.
    pub fn duration_ms(&self) -> f64 {
        self.samples.len() as f64 * 1000.0 / self.rate.max(1) as f64
    }
}

/// Why a clip cannot be played, in words for the operator or the client.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct ClipError(pub String);

/// Reads the WAV file at `path`.
pub fn load(path: &Path) -> Result<Clip, ClipError> {
    let name = path.display();
    let mut reader = hound::WavReader::open(path).map_err(|e| match e {
        hound::Error::IoError(e) => ClipError(format!("{name}: cannot be read ({e})")),
        e => ClipError(format!(
            "{name}: not a WAV file this can read ({e}); WAV with PCM of 8, 16, 24 or 32 bits or 32-bit float is"
        )),
    })?;
    let spec = reader.spec();
    if spec.sample_rate == 0 || spec.channels == 0 {
        return Err(ClipError(format!(
            "{name}: a rate of {} Hz with {} channels is no sound",
            spec.sample_rate, spec.channels
        )));
    }
    let raw: Result<Vec<f32>, hound::Error> = match spec.sample_format {
        hound::SampleFormat::Float => reader.samples::<f32>().collect(),
        hound::SampleFormat::Int => {
            let full = (1i64 << (spec.bits_per_sample.clamp(1, 32) - 1)) as f32;
            reader
                .samples::<i32>()
                .map(|s| s.map(|v| v as f32 / full))
                .collect()
        }
    };
    let raw = raw.map_err(|e| ClipError(format!("{name}: the samples stop short ({e})")))?;
    let channels = spec.channels as usize;
    let samples = raw
        .chunks(channels)
        .map(|frame| frame.iter().sum::<f32>() / channels as f32)
        .collect();
    Ok(Clip {
        rate: spec.sample_rate,
        samples,
    })
}

/// A clip's mouth: its cues and its words' starts, and a warning when
/// what should have timed it could not.
#[derive(Debug, Clone, PartialEq)]
pub struct Mouth {
    pub cues: Vec<crate::speech::viseme::Cue>,
    pub words: Vec<(f64, String)>,
    pub warning: Option<String>,
}

/// The speech marks beside a clip (`hello.marks` for `hello.wav`), if it
/// has them.
pub fn read_marks(clip: &Path) -> Option<Result<crate::speech::marks::Marks, String>> {
    let text = std::fs::read_to_string(clip.with_extension("marks")).ok()?;
    Some(crate::speech::marks::Marks::parse(&text))
}

/// The mouth of `clip` (read from `path`): by its speech marks when it has
/// them, else by its transcript `text` aligned to it when one is given
/// (and espeak-ng is there to say it), else heard from the audio; cues at
/// least `frame_ms` long.
pub fn mouth(path: &Path, clip: &Clip, text: Option<&str>, frame_ms: f64) -> Mouth {
    use crate::speech::{listen, viseme};
    let end_ms = clip.duration_ms();
    let heard = |warning: Option<String>| {
        let mut l = listen::Listener::new(clip.rate);
        let mut frames = l.push(&clip.samples);
        frames.extend(l.finish());
        Mouth {
            cues: listen::cues(&frames, end_ms, frame_ms),
            words: Vec::new(),
            warning,
        }
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    match (read_marks(path), text) {
        (Some(Ok(m)), _) => Mouth {
            cues: m.cues(end_ms, frame_ms),
            words: m.words,
            warning: None,
        },
        (Some(Err(e)), _) => heard(Some(format!(
            "the marks of clip {name:?}: {e}; its mouth is heard from the audio"
        ))),
        (None, Some(text)) => match align(clip, text) {
            Ok(a) => Mouth {
                cues: viseme::cues(&a.phonemes, end_ms, viseme::espeak, frame_ms),
                words: a.words,
                warning: None,
            },
            Err(e) => heard(Some(format!(
                "{e}; the transcript of {name:?} is not aligned, its mouth is heard from the audio"
            ))),
        },
        (None, None) => heard(None),
    }
}

/// A transcript placed on a clip: its phonemes and words where the clip
/// says them.
#[derive(Debug, Clone, PartialEq)]
pub struct Aligned {
    pub phonemes: Vec<crate::speech::viseme::Phoneme>,
    /// Each word's start (ms) and the word.
    pub words: Vec<(f64, String)>,
}

/// The whitespace-separated words of `text`, each with the character it
/// starts at.
fn transcript_words(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    let mut word: Option<(usize, String)> = None;
    for (i, c) in text.chars().enumerate() {
        match (&mut word, c.is_whitespace()) {
            (Some(_), true) => out.extend(word.take()),
            (Some((_, w)), false) => w.push(c),
            (None, false) => word = Some((i, c.to_string())),
            (None, true) => {}
        }
    }
    out.extend(word);
    out
}

/// `text`, the transcript of `clip`, spoken by espeak-ng (the reference
/// voice, `en` at 175 wpm) and aligned to the clip by
/// `speech::listen::align`.
pub fn align(clip: &Clip, text: &str) -> Result<Aligned, super::espeak::EspeakError> {
    use super::espeak::{EspeakVoice, synthesize};
    let r = synthesize(text, &EspeakVoice::new("en", 175))?;
    let reference: Vec<f32> = r.samples.iter().map(|&v| v as f32 / 32_768.0).collect();
    let warp = crate::speech::listen::align::Warp::new(
        (&clip.samples, clip.rate),
        (&reference, r.sample_rate),
    );
    // Each of the transcript's words at espeak-ng's word event for it; one
    // espeak-ng joins to the word before ("I am") falls between the events
    // around it, by its place in the text.
    // (Only events that go forward in the text: espeak-ng may end with one
    // at its start.)
    let mut events: Vec<(usize, f64)> = Vec::new();
    for &(ms, at) in &r.words {
        if events.last().is_none_or(|e| at > e.0) {
            events.push((at, warp.at(ms)));
        }
    }
    let words = transcript_words(text)
        .into_iter()
        .map(|(at, word)| {
            let before = events.iter().rev().find(|e| e.0 <= at);
            let after = events.iter().find(|e| e.0 >= at);
            let ms = match (before, after) {
                (Some(b), Some(a)) if a.0 > b.0 => {
                    b.1 + (a.1 - b.1) * (at - b.0) as f64 / (a.0 - b.0) as f64
                }
                (Some(b), _) => b.1,
                (None, Some(a)) => a.1,
                (None, None) => 0.0,
            };
            (ms, word)
        })
        .collect();
    Ok(Aligned {
        phonemes: warp.phonemes(&r.phonemes),
        words,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(path: &Path, spec: hound::WavSpec, samples: &[f32]) {
        let mut w = hound::WavWriter::create(path, spec).expect("creates");
        for &s in samples {
            match spec.sample_format {
                hound::SampleFormat::Float => w.write_sample(s).expect("writes"),
                hound::SampleFormat::Int => {
                    let full = (1i64 << (spec.bits_per_sample - 1)) as f32 - 1.0;
                    w.write_sample((s * full) as i32).expect("writes")
                }
            }
        }
        w.finalize().expect("finishes");
    }

    #[test]
    fn every_format_reads_as_the_same_mono_samples() {
        let dir = std::env::temp_dir().join(format!("toonface-clip-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("a folder");
        let tone: Vec<f32> = (0..480).map(|i| 0.5 * (i as f32 / 20.0).sin()).collect();
        for (bits, format) in [
            (8, hound::SampleFormat::Int),
            (16, hound::SampleFormat::Int),
            (24, hound::SampleFormat::Int),
            (32, hound::SampleFormat::Float),
        ] {
            let path = dir.join(format!("tone-{bits}.wav"));
            let stereo: Vec<f32> = tone.iter().flat_map(|&s| [s, s]).collect();
            let spec = hound::WavSpec {
                channels: 2,
                sample_rate: 48_000,
                bits_per_sample: bits,
                sample_format: format,
            };
            write(&path, spec, &stereo);
            let clip = load(&path).expect("reads");
            assert_eq!((clip.rate, clip.samples.len()), (48_000, 480));
            let worst = clip
                .samples
                .iter()
                .zip(&tone)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0f32, f32::max);
            assert!(worst < 0.02, "{bits} bits: off by {worst}");
            assert!((clip.duration_ms() - 10.0).abs() < 1e-9);
        }
        let text = dir.join("not.wav");
        std::fs::write(&text, "hello").expect("writes");
        let e = load(&text).expect_err("refused");
        assert!(e.0.contains("not a WAV file"), "{e}");
        let cut = dir.join("cut.wav");
        let whole = std::fs::read(dir.join("tone-16.wav")).expect("reads");
        std::fs::write(&cut, &whole[..whole.len() - 101]).expect("writes");
        let e = load(&cut).expect_err("refused");
        assert!(e.0.contains("stop short"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
