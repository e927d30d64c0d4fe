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

/// With the transcript: espeak-ng says it in its own `en` voice (the
/// reference), and its phonemes are moved onto the voice by
/// `listen::align`; the shape class of each frame against the voice's own
/// phoneme times, in voices and at rates other than the reference's.
#[test]
fn the_mouth_with_a_transcript_matches_espeaks_phonemes() {
    use toonface::speech::listen::align::align;
    if toonface::app::synth::espeak::available().is_err() {
        return eprintln!("espeak-ng is not installed: skipped");
    }
    let cases = [
        ("en-us", 150),
        ("en+f3", 220),
        ("en-gb-x-rp", 190),
        ("en-us+f2", 170),
        ("en+m3", 130),
    ];
    let (mut class, mut open, mut n) = (0, 0, 0);
    for (voice, rate) in cases {
        let (mut c, mut o, mut k) = (0, 0, 0);
        for text in HELD_OUT {
            let Ok(s) = synthesize(text, &EspeakVoice::new(voice, rate)) else {
                continue;
            };
            let r = synthesize(text, &EspeakVoice::new("en", 175)).expect("the reference");
            let f = |v: &[i16]| v.iter().map(|&x| x as f32 / 32768.0).collect::<Vec<f32>>();
            let (samples, reference) = (f(&s.samples), f(&r.samples));
            let moved = align(
                (&samples, s.sample_rate),
                (&reference, r.sample_rate),
                &r.phonemes,
            );
            let truth = viseme::cues(&s.phonemes, s.duration_ms(), viseme::espeak, 10.0);
            let got = viseme::cues(&moved, s.duration_ms(), viseme::espeak, 10.0);
            let mut t = 0.0;
            while t < s.duration_ms() {
                let (a, b) = (viseme::at(&got, t), viseme::at(&truth, t));
                let closed = |v: Viseme| Class::of(v) == Class::Closed;
                c += usize::from(Class::of(a) == Class::of(b));
                o += usize::from(closed(a) == closed(b));
                k += 1;
                t += 10.0;
            }
        }
        eprintln!(
            "{voice} at {rate} wpm, with the transcript: shape class {:.1} %, open or closed {:.1} % of {k} frames",
            100.0 * c as f64 / k.max(1) as f64,
            100.0 * o as f64 / k.max(1) as f64
        );
        (class, open, n) = (class + c, open + o, n + k);
    }
    assert!(n > 1000, "{n} frames");
    let (class, open) = (class as f64 / n as f64, open as f64 / n as f64);
    eprintln!(
        "all, with the transcript: shape class {:.1} %, open or closed {:.1} % of {n} frames",
        100.0 * class,
        100.0 * open
    );
    assert!(class >= 0.85, "shape class {:.1} %", 100.0 * class);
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
    // The transcript aligned to the audio: each word starts where the
    // voice says it.
    assert!(
        v["synthesizer"]
            .as_str()
            .is_some_and(|s| s.ends_with("aligned to its transcript"))
    );
    for (w, (ms, _)) in words.iter().zip(&s.words) {
        let start = w["start_ms"].as_f64().expect("a start");
        assert!((start - ms).abs() < 60.0, "{w} against {ms} ms");
    }
    let bad = crate::common::bin::run(&["speech-plan", "--audio", "Cargo.toml"]);
    let err = crate::common::bin::text(&bad.stderr);
    assert!(
        !bad.status.success() && err.contains("Cargo.toml: not a WAV file"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `speech-plan --audio --timings`: a voice with its service's own speech
/// marks (Amazon Polly's format) moves the mouth by them, not by what is
/// heard, and its words start at the marks; a broken marks file is an
/// error that names the file and the line.
#[test]
fn speech_plan_takes_a_voices_own_timings() {
    let dir = std::env::temp_dir().join(format!("toonface-marks-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a folder");
    let wav = dir.join("voice.wav");
    // Half a second of a quiet tone: what is heard does not matter here.
    let samples: Vec<i16> = (0..11_025)
        .map(|i| ((i as f32 / 10.0).sin() * 3000.0) as i16)
        .collect();
    toonface::app::synth::espeak::write_wav(&wav, 22_050, &samples).expect("writes");
    let marks = dir.join("marks.json");
    std::fs::write(
        &marks,
        concat!(
            "{\"time\":20,\"type\":\"word\",\"start\":0,\"end\":5,\"value\":\"Hello\"}\n",
            "{\"time\":20,\"type\":\"viseme\",\"value\":\"k\"}\n",
            "{\"time\":90,\"type\":\"viseme\",\"value\":\"E\"}\n",
            "{\"time\":180,\"type\":\"viseme\",\"value\":\"o\"}\n",
            "{\"time\":260,\"type\":\"word\",\"start\":6,\"end\":11,\"value\":\"world\"}\n",
            "{\"time\":260,\"type\":\"viseme\",\"value\":\"u\"}\n",
            "{\"time\":400,\"type\":\"viseme\",\"value\":\"sil\"}\n",
        ),
    )
    .expect("writes");
    let (wav_s, marks_s) = (wav.to_str().expect("utf8"), marks.to_str().expect("utf8"));
    let out = crate::common::bin::run(&["speech-plan", "--audio", wav_s, "--timings", marks_s]);
    assert!(
        out.status.success(),
        "{}",
        crate::common::bin::text(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let shown: Vec<(f64, String)> = v["visemes"]
        .as_array()
        .expect("visemes")
        .iter()
        .map(|c| {
            (
                c["at_ms"].as_f64().unwrap_or(-1.0),
                c["viseme"].as_str().unwrap_or("").to_string(),
            )
        })
        .collect();
    let expected: Vec<(f64, String)> = [
        (20.0, "B"),
        (90.0, "C"),
        (180.0, "E"),
        (260.0, "F"),
        (400.0, "X"),
    ]
    .iter()
    .map(|(t, s)| (*t, s.to_string()))
    .collect();
    assert_eq!(shown, expected);
    let words: Vec<(String, f64)> = v["words"]
        .as_array()
        .expect("words")
        .iter()
        .map(|w| {
            (
                w["text"].as_str().unwrap_or("").to_string(),
                w["start_ms"].as_f64().unwrap_or(-1.0),
            )
        })
        .collect();
    assert_eq!(
        words,
        [("Hello".to_string(), 20.0), ("world".to_string(), 260.0)]
    );
    std::fs::write(
        &marks,
        "{\"time\":0,\"type\":\"viseme\",\"value\":\"p\"}\n{\"time\":\n",
    )
    .expect("writes");
    let bad = crate::common::bin::run(&["speech-plan", "--audio", wav_s, "--timings", marks_s]);
    let err = crate::common::bin::text(&bad.stderr);
    assert!(
        !bad.status.success() && err.contains("marks.json:2:"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Real human speech: five lines of a LibriVox reading of Sense and
/// Sensibility (public domain) with their transcripts, from Debian's
/// pocketsphinx-testdata (tools/test installs it). No hand-made phoneme
/// times come with them, so the figure is how far the two ways agree:
/// what the listener hears from the audio alone, against the transcript
/// aligned to the audio; and the aligned words must start where the voice
/// sounds.
#[test]
fn human_speech_heard_and_aligned_agree() {
    let dir = std::path::Path::new("/usr/share/pocketsphinx/test/data/librivox");
    let Ok(transcription) = std::fs::read_to_string(dir.join("transcription")) else {
        return eprintln!("pocketsphinx-testdata is not installed: skipped");
    };
    if toonface::app::synth::espeak::available().is_err() {
        return eprintln!("espeak-ng is not installed: skipped");
    }
    let (mut class, mut open, mut n) = (0, 0, 0);
    for line in transcription.lines() {
        let (text, id) = line.rsplit_once(" (").expect("TEXT (ID)");
        let text = text
            .trim_start_matches("<s>")
            .trim_end_matches("</s>")
            .trim();
        let id = id.trim_end_matches(')');
        let clip = toonface::app::synth::clip::load(&dir.join(format!("{id}.wav"))).expect("a WAV");
        let mut l = Listener::new(clip.rate);
        let mut heard = l.push(&clip.samples);
        heard.extend(l.finish());
        let aligned = toonface::app::synth::clip::align(&clip, text).expect("aligned");
        let cues = viseme::cues(&aligned.phonemes, clip.duration_ms(), viseme::espeak, 10.0);
        let (mut c, mut o) = (0, 0);
        for h in &heard {
            let a = viseme::at(&cues, h.at_ms + 12.5);
            let closed = |v: Viseme| Class::of(v) == Class::Closed;
            c += usize::from(Class::of(h.viseme) == Class::of(a));
            o += usize::from(closed(h.viseme) == closed(a));
        }
        // The first word where the voice first sounds.
        let first_sound = heard
            .iter()
            .find(|h| !matches!(h.viseme, Viseme::X))
            .map_or(0.0, |h| h.at_ms);
        let first_word = aligned.words.first().map_or(f64::NAN, |w| w.0);
        eprintln!(
            "{id}: {} words, the first at {first_word:.0} ms (the voice first sounds at {first_sound:.0} ms); heard and aligned agree on the shape class of {:.1} %, open or closed {:.1} % of {} frames",
            aligned.words.len(),
            100.0 * c as f64 / heard.len() as f64,
            100.0 * o as f64 / heard.len() as f64,
            heard.len()
        );
        assert_eq!(
            aligned.words.len(),
            text.split_whitespace().count(),
            "{text}"
        );
        assert!((first_word - first_sound).abs() < 150.0);
        assert!(aligned.words.windows(2).all(|w| w[0].0 <= w[1].0));
        assert!(aligned.words.iter().all(|w| w.0 < clip.duration_ms()));
        (class, open, n) = (class + c, open + o, n + heard.len());
    }
    eprintln!(
        "LibriVox, 5 lines: heard and aligned agree on the shape class of {:.1} %, open or closed {:.1} % of {n} frames",
        100.0 * class as f64 / n as f64,
        100.0 * open as f64 / n as f64
    );
}
