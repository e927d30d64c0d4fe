//! Speech with the real espeak-ng (tools/test installs it): a sentence to a
//! WAV, and the visemes its phoneme events time checked against the audio.

use crate::common;

use serde_json::Value;

/// `speech-plan --speech espeak` on `text`, with the WAV it writes.
fn plan(text: &str, wav: &std::path::Path) -> Value {
    let out = common::bin::run(&[
        "speech-plan",
        "--speech",
        "espeak",
        "--frame-ms",
        "10",
        "--audio-out",
        wav.to_str().expect("utf8"),
        text,
    ]);
    assert!(out.status.success(), "{}", common::bin::text(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("JSON")
}

/// RMS of each 10 ms window of the WAV.
fn energy(wav: &std::path::Path) -> (u32, Vec<f64>) {
    let mut r = hound::WavReader::open(wav).expect("a WAV");
    let rate = r.spec().sample_rate;
    let samples: Vec<f64> = r
        .samples::<i16>()
        .map(|s| s.expect("sample") as f64)
        .collect();
    // Window k holds the samples of [10k, 10k + 10) ms.
    let at = |k: usize| (k as u64 * rate as u64 / 100) as usize;
    let windows = (samples.len() as u64 * 100).div_ceil(rate as u64) as usize;
    let rms = (0..windows)
        .map(|k| {
            let w = &samples[at(k)..at(k + 1).min(samples.len())];
            (w.iter().map(|s| s * s).sum::<f64>() / w.len().max(1) as f64).sqrt()
        })
        .collect();
    (rate, rms)
}

fn viseme_at(plan: &Value, t: f64) -> String {
    plan["visemes"]
        .as_array()
        .expect("visemes")
        .iter()
        .find(|c| c["at_ms"].as_f64().unwrap() <= t && t < c["end_ms"].as_f64().unwrap())
        .map_or("X".to_string(), |c| {
            c["viseme"].as_str().unwrap_or("X").to_string()
        })
}

#[test]
fn the_mouth_is_open_when_the_voice_sounds_and_shut_on_p_b_m() {
    let dir = std::env::temp_dir().join(format!("toonface-espeak-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let wav = dir.join("sentence.wav");
    let p = plan(
        "Good morning everybody, my name is Toonface and I am very happy to be speaking with all of you.",
        &wav,
    );
    let (rate, rms) = energy(&wav);
    assert_eq!(p["sample_rate"].as_u64(), Some(rate as u64));
    let duration = p["total_ms"].as_f64().expect("duration");
    assert!((rms.len() as f64 * 10.0 - duration).abs() <= 10.0);
    // Voiced: energy over a tenth of the loud windows' level.
    let mut sorted = rms.clone();
    sorted.sort_by(f64::total_cmp);
    let loud = sorted[sorted.len() * 95 / 100];
    // Where the mouth is open (not closed, not the lower lip on the teeth
    // of f and v, not at rest) the voice sounds; and the other way round,
    // for the record.
    let (mut open, mut open_voiced, mut agree) = (0, 0, 0);
    for (k, e) in rms.iter().enumerate() {
        let v = viseme_at(&p, k as f64 * 10.0 + 5.0);
        let is_open = !matches!(v.as_str(), "A" | "G" | "X");
        let voiced = *e > loud * 0.1;
        open += usize::from(is_open);
        open_voiced += usize::from(is_open && voiced);
        agree += usize::from(is_open == voiced);
    }
    let share = open_voiced as f64 / open as f64;
    eprintln!(
        "mouth open and voice sounding: {open_voiced} of {open} open 10 ms windows ({:.1} %); open = voiced in {agree} of {} windows ({:.1} %)",
        share * 100.0,
        rms.len(),
        agree as f64 * 100.0 / rms.len() as f64
    );
    assert!(share >= 0.85, "{:.1} %", share * 100.0);
    // Every p, b and m shows the lips closed at its middle.
    let phonemes = p["phonemes"].as_array().expect("phonemes");
    let mut closings = 0;
    for (i, ph) in phonemes.iter().enumerate() {
        let name = ph["name"].as_str().unwrap_or("");
        if !matches!(name, "p" | "b" | "m") {
            continue;
        }
        let at = ph["at_ms"].as_f64().unwrap();
        let end = phonemes
            .get(i + 1)
            .and_then(|n| n["at_ms"].as_f64())
            .unwrap_or(duration);
        assert_eq!(viseme_at(&p, (at + end) / 2.0), "A", "{name} at {at} ms");
        closings += 1;
    }
    assert!(closings >= 5, "the sentence has its p, b and m: {closings}");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_missing_voice_is_a_clear_error() {
    let out = common::bin::run(&["speech-plan", "--speech", "espeak:no-such-voice", "hello"]);
    assert!(!out.status.success());
    let err = common::bin::text(&out.stderr);
    assert!(err.contains("no voice \"no-such-voice\""), "{err}");
}

/// `record` with a script that speaks writes the voice beside the APNG, on
/// the same timeline, the same every time; `--speech none` writes none.
/// `run` with a voice espeak-ng does not have stops at start, saying how
/// to list the voices, rather than animating silence.
#[test]
fn run_with_a_voice_that_does_not_exist_stops_at_start() {
    let t = std::time::Instant::now();
    let out = common::bin::run(&[
        "run",
        "--headless",
        "--port",
        "0",
        "--speech",
        "espeak:zzqq",
        "--loops",
        "400",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    assert!(
        err.contains("espeak:zzqq") && err.contains("espeak-ng --voices"),
        "{err}"
    );
    assert!(t.elapsed() < std::time::Duration::from_secs(15), "at start");
}

#[test]
fn record_writes_the_voice_beside_the_animation() {
    let dir = std::env::temp_dir().join(format!("toonface-espeak-rec-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let script = dir.join("say.script");
    std::fs::write(
        &script,
        "at 0.1s $ \"Hello, my name is Toonface.\"\nat 0.1s @ happy 60 300\n",
    )
    .expect("script");
    let record = |name: &str, extra: &[&str]| {
        let out = dir.join(name);
        let mut args = vec![
            "record",
            "--script",
            script.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--loop-ms",
            "40",
            "--size",
            "64x64",
        ];
        args.extend_from_slice(extra);
        let o = common::bin::run(&args);
        assert!(o.status.success(), "{}", common::bin::text(&o.stderr));
        out
    };
    let a = record("a.png", &[]);
    let b = record("b.png", &[]);
    let (wa, wb) = (a.with_extension("wav"), b.with_extension("wav"));
    assert_eq!(
        std::fs::read(&wa).expect("a.wav"),
        std::fs::read(&wb).expect("b.wav"),
        "the same every time"
    );
    let png = std::fs::read(&a).expect("a.png");
    let at = png.windows(4).position(|w| w == b"acTL").expect("an APNG");
    let frames = u32::from_be_bytes(png[at + 4..at + 8].try_into().unwrap());
    let r = hound::WavReader::open(&wa).expect("a WAV");
    let secs = r.duration() as f64 / r.spec().sample_rate as f64;
    assert!(
        (secs - frames as f64 * 0.04).abs() < 0.001,
        "{secs} s of voice for {frames} frames of 40 ms"
    );
    assert!(secs > 1.5, "the sentence fits: {secs} s");
    let silent = record("c.png", &["--speech", "none"]);
    assert!(!silent.with_extension("wav").exists());
    let _ = std::fs::remove_dir_all(dir);
}

/// The engine's mouth against espeak's own phoneme events, at a 10 ms
/// loop: each viseme's motion starts within one loop of its phoneme's time,
/// however late in a loop the timeline arrives.
#[test]
fn the_mouth_follows_espeaks_phonemes_within_a_loop() {
    use std::time::{Duration, Instant};
    use toonface::engine::{Engine, FaceInput};
    use toonface::protocol::{Record, SpeechRecord};
    use toonface::speech::{FromPort, SpeechOptions, plan::Mouth, viseme};
    let face = toonface::Face::default_face();
    let text = "Good morning everybody, my name is Toonface and I am very happy to be speaking with all of you.";
    let en = toonface::app::synth::espeak::EspeakVoice::new("en", 180);
    let s = toonface::app::synth::espeak::synthesize(text, &en).expect("espeak-ng speaks");
    let loop_ms = 10.0;
    let options = SpeechOptions {
        synthesizer: Some("espeak-ng en".into()),
        phonemes: true,
        ..SpeechOptions::default()
    };
    let t0 = Instant::now();
    let mut e = Engine::new(&face, 10_000, options, t0);
    let mut scene = toonface::Scene::default();
    let view = toonface::View::default();
    let say = FaceInput::Records {
        at: t0,
        records: vec![Record::Speech(SpeechRecord {
            text: text.into(),
            queue: false,
        })],
    };
    // The voice is ready (and starts) 37 ms after the record, mid-loop.
    let voice = t0 + Duration::from_millis(37);
    let mut inputs = vec![say];
    let mut frames: Vec<(f64, f32)> = Vec::new();
    let rest = face.rest().get(toonface::Motor::Mb);
    for k in 0..((s.duration_ms() + 500.0) / loop_ms) as u64 {
        let t = t0 + Duration::from_millis(k * 10);
        if k == 4 {
            inputs.push(FaceInput::Port(FromPort::Timeline {
                phonemes: s.phonemes.clone(),
                words: s.words.iter().map(|w| w.0).collect(),
                duration_ms: s.duration_ms(),
                at: voice,
            }));
        }
        e.tick(t, inputs.drain(..), view, &mut scene);
        e.frame_done(t, None);
        let ms = t.saturating_duration_since(voice).as_secs_f64() * 1000.0;
        frames.push((ms, e.motors().get(toonface::Motor::Mb)));
    }
    assert_eq!(e.state().speech.timing, "idle", "speech ended");
    assert!(
        (frames.last().unwrap().1 - rest).abs() < 1e-3,
        "back at rest"
    );
    let mouth = Mouth::of(&face);
    // Against espeak's own phoneme times: the cues before any blending into
    // frames (only the early closing before p, b and m, by design), each at
    // least a loop long (shorter ones cannot show).
    let cues = viseme::cues(&s.phonemes, s.duration_ms(), viseme::espeak, 0.0);
    let mut errors = Vec::new();
    let mut prev_target = rest;
    for c in &cues {
        let target = c.viseme.targets(&mouth)[0].1;
        if (target - prev_target).abs() > 1.0 && c.at_ms >= 40.0 && c.end_ms - c.at_ms >= loop_ms {
            // The first frame, from a loop before the cue on, whose Mb moved
            // toward its target (from the frame before).
            let first = frames
                .iter()
                .position(|f| f.0 >= c.at_ms - loop_ms)
                .expect("a frame");
            let moved = frames[first - 1..].windows(2).position(|w| {
                let (a, b) = (w[0].1, w[1].1);
                (b - a).abs() > 1e-4 && (b - a).signum() == (target - a).signum()
            });
            if let Some(j) = moved {
                errors.push(frames[first + j].0 - c.at_ms);
            }
        }
        prev_target = target;
    }
    let worst = errors.iter().map(|e| e.abs()).fold(0.0, f64::max);
    let mean = errors.iter().map(|e| e.abs()).sum::<f64>() / errors.len() as f64;
    eprintln!(
        "mouth onset against espeak's phoneme times, {} visemes at a {loop_ms} ms loop: mean |error| {mean:.1} ms, worst {worst:.1} ms",
        errors.len()
    );
    assert!(errors.len() > 40, "{} visemes measured", errors.len());
    assert!(worst <= loop_ms + 1e-6, "{errors:?}");
}

/// `--voice` names an espeak-ng voice as well as a DECtalk one; one espeak
/// does not have is refused at the start with a reason.
#[test]
fn the_voice_option_picks_an_espeak_voice() {
    let a = common::net::Animator::start(&[
        "--no-render",
        "--speech",
        "espeak",
        "--voice",
        "en-us",
        "--audio-device",
        "nosuch",
    ]);
    let mut c = a.connect();
    let t = std::time::Instant::now();
    // The espeak thread says it is ready as the loop runs.
    while c.ask("? state")["speech"]["synthesizer"] != "espeak-ng en-us (connected)" {
        assert!(
            t.elapsed() < std::time::Duration::from_secs(3),
            "{}",
            a.log()
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let out = common::bin::run(&["speech-plan", "--speech", "espeak:xx-nope", "hi"]);
    assert!(common::bin::text(&out.stderr).contains("no voice"));
}

/// `run --speech espeak`: on a device that cannot be opened it says so and
/// the mouth follows the timeline; on ALSA's null device (which takes
/// samples as fast as they come) the audio clock ends speech as soon as
/// the voice has gone out.
#[test]
fn run_speaks_with_espeak_with_and_without_a_sound_device() {
    use common::net::Animator;
    use std::time::{Duration, Instant};
    for device in ["nosuch", "null"] {
        let a = Animator::start(&[
            "--no-render",
            "--loop-ms",
            "10",
            "--speech",
            "espeak",
            "--audio-device",
            device,
        ]);
        let mut c = a.connect();
        c.send(b"! notify on\r\n$ \"Hello there, how are you?\"\r\n");
        assert_eq!(c.line(), "OK notify on");
        let t = Instant::now();
        let mut lines = Vec::new();
        while !lines.iter().any(|l: &String| l.starts_with("SPEECH end")) {
            lines.push(c.line());
            assert!(t.elapsed() < Duration::from_secs(5), "{device}: {lines:?}");
        }
        let took = t.elapsed();
        let s = c.ask("? state");
        assert_eq!(
            s["speech"]["synthesizer"], "espeak-ng en (connected)",
            "{device}"
        );
        // Every word is told once, in order, the last one too.
        let words: Vec<&str> = lines
            .iter()
            .filter_map(|l| l.strip_prefix("SPEECH word "))
            .collect();
        assert_eq!(
            words,
            [
                "1 \"Hello\"",
                "2 \"there\"",
                "3 \"how\"",
                "4 \"are\"",
                "5 \"you\""
            ],
            "{device}: {lines:?}"
        );
        // ALSA's own error lines are silenced behind toonface's warning.
        assert!(!a.log().contains("ALSA lib"), "{device}: {}", a.log());
        if device == "nosuch" {
            assert!(
                a.log().contains("no sound device \"nosuch\""),
                "{}",
                a.log()
            );
            // The timeline's own length: about 1.5 s of voice.
            assert!(took > Duration::from_millis(1000), "{took:?}");
        } else {
            assert!(took < Duration::from_millis(1000), "{took:?}");
        }
    }
}

/// A scene file's `pitch` reaches espeak-ng: the same words at pitch 80
/// have a higher fundamental than at pitch 20 (the median over voiced
/// 40 ms frames, by autocorrelation between 60 and 400 Hz).
#[test]
fn a_higher_pitch_sounds_higher() {
    let f0 = |pitch| {
        let voice = toonface::app::synth::espeak::EspeakVoice {
            pitch,
            ..toonface::app::synth::espeak::EspeakVoice::new("en", 180)
        };
        let s = toonface::app::synth::espeak::synthesize("Hello there, how are you today?", &voice)
            .expect("espeak-ng speaks");
        let rate = s.sample_rate as usize;
        let x: Vec<f64> = s.samples.iter().map(|&v| v as f64).collect();
        let n = rate / 25;
        let mut f0s: Vec<f64> = x
            .chunks_exact(n)
            .filter(|w| (w.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt() > 1000.0)
            .filter_map(|w| {
                let corr = |lag: usize| {
                    let (a, b) = (&w[..n - lag], &w[lag..]);
                    let dot: f64 = a.iter().zip(b).map(|(p, q)| p * q).sum();
                    let norm = (a.iter().map(|v| v * v).sum::<f64>()
                        * b.iter().map(|v| v * v).sum::<f64>())
                    .sqrt();
                    dot / norm.max(1.0)
                };
                let (lag, c) = (rate / 400..rate / 60)
                    .map(|l| (l, corr(l)))
                    .max_by(|a, b| a.1.total_cmp(&b.1))?;
                (c > 0.5).then(|| rate as f64 / lag as f64)
            })
            .collect();
        f0s.sort_by(f64::total_cmp);
        f0s[f0s.len() / 2]
    };
    let (low, high) = (f0(20), f0(80));
    eprintln!("median fundamental: pitch 20 {low:.0} Hz, pitch 80 {high:.0} Hz");
    assert!(
        high > low * 1.2,
        "pitch 20: {low:.0} Hz, pitch 80: {high:.0} Hz"
    );
}

/// A sound device that does not open is said at start, once for the
/// whole stage (not once per face, nor at the first utterance), with what
/// to do; the faces still speak to the voice's timeline.
#[test]
fn a_missing_sound_device_is_said_once_at_start_for_the_stage() {
    use std::time::{Duration, Instant};
    let a = common::net::Animator::start(&[
        "--no-render",
        "--face",
        "kit=faces/kit.tfo",
        "--face",
        "prof=faces/professor.tfo",
        "--speech",
        "espeak",
        "--audio-device",
        "nosuch",
    ]);
    // Nothing has been said yet: the warning is there already.
    let warned = |log: &str| {
        log.matches("no sound (`aplay -L` lists ALSA's devices")
            .count()
    };
    let t = Instant::now();
    while warned(&a.log()) == 0 {
        assert!(
            t.elapsed() < Duration::from_secs(5),
            "no warning at start:\n{}",
            a.log()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let mut c = a.connect();
    c.send(b"! notify on\r\n$ \"Hello.\"\r\n! face prof\r\n! notify on\r\n$ \"Hi.\"\r\n");
    let mut ends = 0;
    while ends < 2 {
        if c.line().starts_with("SPEECH end") {
            ends += 1;
        }
        assert!(t.elapsed() < Duration::from_secs(10), "{}", a.log());
    }
    let log = a.log();
    assert_eq!(warned(&log), 1, "{log}");
    assert!(log.contains("--audio-device NAME"), "{log}");
    assert!(
        !log.contains("without sound (--audio-out"),
        "a face warned again:\n{log}"
    );
}
