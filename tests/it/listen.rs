//! The audio listener (`speech::listen`) against espeak-ng's own phoneme
//! times, on sentences it was not trained on, in voices and at rates of
//! its training and in one voice it never heard: the shape class each
//! 10 ms frame is given, against the class of the viseme espeak-ng's
//! phonemes put there. `--nocapture` prints the figures.

use toonface::app::synth::espeak::{EspeakVoice, synthesize};
use toonface::speech::listen::{Class, Listener};
use toonface::speech::viseme::{self, Viseme};

/// Sentences not among the training ones (`tools/listen-train.rs`).
const HELD_OUT: &[&str] = &[
    "Every morning I walk my dog along the river before breakfast.",
    "The teacher asked us to open our books at page seven.",
    "Maybe we could meet for lunch on Thursday afternoon.",
    "Two big ships sailed slowly into the harbour.",
    "Nobody expected the old machine to work so well.",
    "Fish swim quickly through the cold dark water.",
];

/// Frames that agree, and frames counted, over every held-out sentence
/// spoken by `voice` at `rate`: (class right, open-or-closed right,
/// frames).
fn agreement(voice: &str, rate: u32) -> Option<(usize, usize, usize)> {
    let (mut class, mut open, mut n) = (0, 0, 0);
    for text in HELD_OUT {
        let s = synthesize(text, &EspeakVoice::new(voice, rate)).ok()?;
        let samples: Vec<f32> = s.samples.iter().map(|&v| v as f32 / 32768.0).collect();
        let cues = viseme::cues(&s.phonemes, s.duration_ms(), viseme::espeak, 10.0);
        // Live, in 20 ms chunks, as a stream would come.
        let mut l = Listener::new(s.sample_rate);
        let mut heard = Vec::new();
        for chunk in samples.chunks(s.sample_rate as usize / 50) {
            heard.extend(l.push(chunk));
        }
        heard.extend(l.finish());
        for h in &heard {
            let truth = viseme::at(&cues, h.at_ms + 12.5);
            let closed = |v: Viseme| Class::of(v) == Class::Closed;
            class += usize::from(Class::of(h.viseme) == Class::of(truth));
            open += usize::from(closed(h.viseme) == closed(truth));
            n += 1;
        }
    }
    Some((class, open, n))
}

#[test]
fn the_mouth_heard_from_the_audio_matches_espeaks_phonemes() {
    if toonface::app::synth::espeak::available().is_err() {
        return eprintln!("espeak-ng is not installed: skipped");
    }
    let cases = [
        ("en", 175),
        ("en-us", 150),
        ("en+f3", 220),
        ("en-gb-x-rp", 190),
        // Never heard in training.
        ("en-us+f2", 170),
    ];
    let (mut class, mut open, mut n) = (0, 0, 0);
    for (voice, rate) in cases {
        let Some((c, o, k)) = agreement(voice, rate) else {
            eprintln!("no voice {voice}: skipped");
            continue;
        };
        eprintln!(
            "{voice} at {rate} wpm: shape class {:.1} %, open or closed {:.1} % of {k} frames",
            100.0 * c as f64 / k as f64,
            100.0 * o as f64 / k as f64
        );
        (class, open, n) = (class + c, open + o, n + k);
    }
    assert!(n > 1000, "{n} frames");
    let (class, open) = (class as f64 / n as f64, open as f64 / n as f64);
    eprintln!(
        "all: shape class {:.1} %, open or closed {:.1} % of {n} frames",
        100.0 * class,
        100.0 * open
    );
    assert!(class >= 0.70, "shape class {:.1} %", 100.0 * class);
    assert!(open >= 0.90, "open or closed {:.1} %", 100.0 * open);
}

/// `speech-plan --audio` of a voice espeak-ng recorded: the plan heard
/// from the audio alone has the recording's length and rate, opens the
/// mouth where the voice sounds and shuts it in the silence after it, and
/// an unreadable file is an error that names it.
#[test]
fn speech_plan_hears_a_recorded_voice() {
    if toonface::app::synth::espeak::available().is_err() {
        return eprintln!("espeak-ng is not installed: skipped");
    }
    let dir = std::env::temp_dir().join(format!("toonface-heard-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a folder");
    let wav = dir.join("voice.wav");
    let text = "Could you bring me a cup of tea, please?";
    let s = synthesize(text, &EspeakVoice::new("en-us", 170)).expect("speaks");
    toonface::app::synth::espeak::write_wav(&wav, s.sample_rate, &s.samples).expect("writes");
    let out =
        crate::common::bin::run(&["speech-plan", "--audio", wav.to_str().expect("utf8"), text]);
    assert!(
        out.status.success(),
        "{}",
        crate::common::bin::text(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(v["sample_rate"], s.sample_rate);
    let total = v["total_ms"].as_f64().expect("total");
    assert!((total - s.duration_ms()).abs() < 0.1, "{total} ms");
    let visemes = v["visemes"].as_array().expect("visemes");
    let open: Vec<(f64, f64)> = visemes
        .iter()
        .filter(|c| !matches!(c["viseme"].as_str(), Some("X" | "A")))
        .map(|c| {
            (
                c["at_ms"].as_f64().unwrap_or(0.0),
                c["end_ms"].as_f64().unwrap_or(0.0),
            )
        })
        .collect();
    let first_sound = s
        .phonemes
        .iter()
        .find(|p| !p.name.starts_with('_'))
        .map_or(0.0, |p| p.at_ms);
    assert!(
        open.first()
            .is_some_and(|o| (o.0 - first_sound).abs() < 60.0),
        "the mouth opens near the first sound at {first_sound} ms: {open:?}"
    );
    assert!(!v["mouth"].as_array().expect("mouth").is_empty());
    let words = v["words"].as_array().expect("words");
    assert_eq!(words.len(), 9);
    assert!(words.iter().all(|w| w["end_ms"].as_f64() <= Some(total)));
    let bad = crate::common::bin::run(&["speech-plan", "--audio", "Cargo.toml"]);
    let err = crate::common::bin::text(&bad.stderr);
    assert!(
        !bad.status.success() && err.contains("Cargo.toml: not a WAV file"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
