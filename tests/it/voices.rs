//! Audio voices, live: clips from the `--clips` folder and clients'
//! streams over real sockets, the audio voice's own thread (with its
//! clock where this machine has no sound device) against the engine on
//! the wall clock, and what bad audio input gets. `--nocapture` prints
//! the figures.

use std::io::Write;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use base64::Engine as _;

use super::common;
use toonface::app::synth::espeak::{EspeakVoice, synthesize, write_wav};

const LINE: &str = "Hello there, I am a recorded voice, speaking from a clip.";

/// A clips folder: `hello.wav` (espeak-ng saying [`LINE`]), a WAV cut
/// short, a text file called `.wav`; returns it and hello's samples.
fn clips(name: &str) -> (PathBuf, u32, Vec<i16>) {
    let dir = std::env::temp_dir().join(format!("toonface-voices-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a folder");
    let s = synthesize(LINE, &EspeakVoice::new("en-us", 170)).expect("espeak-ng speaks");
    write_wav(&dir.join("hello.wav"), s.sample_rate, &s.samples).expect("writes");
    let whole = std::fs::read(dir.join("hello.wav")).expect("reads");
    std::fs::write(dir.join("cut.wav"), &whole[..whole.len() / 2 + 1]).expect("writes");
    std::fs::write(dir.join("notes.wav"), "not a sound").expect("writes");
    (dir, s.sample_rate, s.samples)
}

/// Reads lines until one starts with `prefix` (within 10 s), keeping
/// every line read.
fn until(c: &mut common::net::Client, prefix: &str, seen: &mut Vec<String>) -> String {
    let t = Instant::now();
    loop {
        let l = c.line();
        seen.push(l.clone());
        if l.starts_with(prefix) {
            return l;
        }
        assert!(
            t.elapsed() < Duration::from_secs(10),
            "no {prefix}: {seen:?}"
        );
    }
}

#[test]
fn a_clip_plays_from_the_clips_folder_and_nothing_else_does() {
    let (dir, rate, samples) = clips("clip");
    let out = dir.join("played.wav");
    let a = common::net::Animator::start(&[
        "--no-render",
        "--clips",
        dir.to_str().unwrap(),
        "--audio-out",
        out.to_str().unwrap(),
    ]);
    let mut c = a.connect();
    let mut seen = Vec::new();
    c.send(format!("! notify on\r\n& hello.wav \"{LINE}\"\r\n").as_bytes());
    let start = until(&mut c, "SPEECH start", &mut seen);
    let t0 = Instant::now();
    assert_eq!(start, format!("SPEECH start \"{LINE}\""));
    c.send(b"? state\r\n");
    let state: serde_json::Value =
        serde_json::from_str(&until(&mut c, "{", &mut seen)).expect("JSON");
    assert_eq!(state["speech"]["audio"], "clip hello.wav", "{state}");
    assert_eq!(state["speech"]["timing"], "audio");
    // Another client goes on meanwhile.
    let mut other = a.connect();
    assert_eq!(other.ask("? state")["speech"]["speaking"], true);
    // The transcript, aligned to the clip: each word told as it is said.
    let mut words: Vec<f64> = seen
        .iter()
        .filter(|l| l.starts_with("SPEECH word"))
        .map(|_| 0.0)
        .collect();
    loop {
        let l = until(&mut c, "SPEECH", &mut seen);
        if l.starts_with("SPEECH end") {
            break;
        }
        words.push(t0.elapsed().as_secs_f64() * 1000.0);
    }
    let took = t0.elapsed().as_secs_f64() * 1000.0;
    let length = samples.len() as f64 * 1000.0 / rate as f64;
    eprintln!("clip of {length:.0} ms said in {took:.0} ms");
    assert!(
        (took - length).abs() < 400.0,
        "{took} ms for {length} ms of audio"
    );
    assert_eq!(words.len(), LINE.split_whitespace().count(), "{seen:?}");
    eprintln!("words told at {words:.0?} ms");
    // Spread over the clip (the last may wait for the end: espeak-ng may
    // count the words differently from the transcript's plan).
    let n = words.len();
    assert!(
        words[0] < length / 4.0 && words[n / 2] > length / 4.0 && words[n - 2] < took - 100.0,
        "{words:?}"
    );
    assert!(words.windows(2).all(|w| w[0] <= w[1]));
    let played = hound::WavReader::open(&out).expect("the voice was written");
    assert_eq!(played.duration() as usize, samples.len());

    // Bad input: each gets its answer, and the connection carries on.
    for (line, answer) in [
        (
            "& ../hello.wav",
            "ERR col 3: clip \"../hello.wav\" is a path",
        ),
        (
            "& ..hello.wav",
            "ERR col 3: clip \"..hello.wav\" is a name with ..",
        ),
        ("& /etc/passwd", "ERR col 3: clip \"/etc/passwd\" is a path"),
        (
            "& nosuch.wav",
            "WARN speech not said: no clip \"nosuch.wav\" in the clips folder (it holds cut.wav, hello.wav, notes.wav",
        ),
        (
            "& notes.wav",
            "WARN speech not said: clips/notes.wav: not a WAV file",
        ),
        (
            "& cut.wav",
            "WARN speech not said: clips/cut.wav: the samples stop short",
        ),
        ("&< 0 1 s16", "ERR col 4: rate \"0\" is not one taken"),
        (
            "&= AAAA",
            "ERR col 1: no stream is open from this connection",
        ),
    ] {
        c.send(format!("{line}\r\n").as_bytes());
        let got = until(&mut c, &answer[..4], &mut seen);
        assert!(got.starts_with(answer), "{line}: {got}");
    }
    assert_eq!(c.ask("? state")["speech"]["speaking"], false);
    let (code, log) = a.terminate();
    assert_eq!(code, Some(0), "{log}");
    assert!(!log.contains("panicked"), "{log}");
    let _ = std::fs::remove_dir_all(dir);
}

/// The value of `code` in a state line.
fn motor(state: &serde_json::Value, code: &str) -> f64 {
    common::net::Client::motor(state, code)["value"]
        .as_f64()
        .unwrap_or(f64::NAN)
}

#[test]
fn a_stream_is_heard_as_it_comes_and_one_that_stops_closes_the_mouth() {
    let (dir, rate, samples) = clips("stream");
    let a = common::net::Animator::start(&["--no-render", "--loop-ms", "10"]);
    let mut c = a.connect();
    let rest = motor(&c.ask("? state"), "Mb");
    let mut seen = Vec::new();
    c.send(format!("! notify on\r\n! watch on\r\n&< {rate} 1 s16\r\n").as_bytes());
    until(&mut c, "OK notify", &mut seen);
    // The first 60 % of the sentence, in 20 ms chunks as a TTS would send
    // them, then nothing: the audio stops mid-word.
    let chunk = rate as usize / 50;
    let sent = samples.len() * 6 / 10;
    let lines: Vec<String> = samples[..sent]
        .chunks(chunk)
        .map(|piece| {
            let bytes: Vec<u8> = piece.iter().flat_map(|s| s.to_le_bytes()).collect();
            format!(
                "&= {}\r\n",
                base64::engine::general_purpose::STANDARD.encode(bytes)
            )
        })
        .collect();
    let mut writer = c.stream.try_clone().expect("a second handle");
    let first = Instant::now();
    let sender = std::thread::spawn(move || {
        for (k, l) in lines.iter().enumerate() {
            let due = first + Duration::from_millis(20 * k as u64);
            std::thread::sleep(due.saturating_duration_since(Instant::now()));
            writer.write_all(l.as_bytes()).expect("sends");
        }
    });
    // The first sound in the audio (ms).
    let peak = samples.iter().map(|s| s.unsigned_abs()).max().unwrap_or(1);
    let sound_ms = samples
        .iter()
        .position(|s| s.unsigned_abs() > peak / 10)
        .unwrap_or(0) as f64
        * 1000.0
        / rate as f64;
    let mut moved = None;
    let t = Instant::now();
    let end = loop {
        let l = c.line();
        if l.starts_with('{') {
            let state: serde_json::Value = serde_json::from_str(&l).expect("JSON");
            if moved.is_none() && (motor(&state, "Mb") - rest).abs() > 1.0 {
                moved = Some(first.elapsed().as_secs_f64() * 1000.0);
            }
        } else {
            seen.push(l.clone());
            if l.starts_with("SPEECH end") {
                break l;
            }
        }
        assert!(t.elapsed() < Duration::from_secs(15), "{seen:?}");
    };
    sender.join().expect("the sender");
    let moved = moved.expect("the mouth moved while the stream played");
    eprintln!(
        "stream: first chunk to the mouth moving {moved:.0} ms ({:.0} ms after the voice's first sound in the audio)",
        moved - sound_ms
    );
    assert!(moved - sound_ms < 400.0, "{moved} ms");
    assert!(
        seen.iter()
            .any(|l| l.starts_with("WARN speech cut short: the stream stopped mid-word")),
        "{seen:?}"
    );
    assert_eq!(end, "SPEECH end \"stream 22050 1 s16\"");
    c.send(b"! watch off\r\n");
    // The mouth closes (within its transition), and no word was claimed.
    let t = Instant::now();
    while (motor(&c.ask("? state"), "Mb") - rest).abs() > 0.01 {
        assert!(
            t.elapsed() < Duration::from_millis(500),
            "the mouth stays open"
        );
    }
    assert!(!seen.iter().any(|l| l.starts_with("SPEECH word")));

    // A stream sent far faster than it plays: the part past the buffer is
    // refused, the rest plays; another client's stream cannot cut in.
    // (Its start is told once its sound starts: the acknowledgement says
    // it is open.)
    c.send(format!("! ack on\r\n&< {rate} 1 s16\r\n").as_bytes());
    until(&mut c, "OK speech", &mut seen);
    c.send(b"! ack off\r\n");
    let mut other = a.connect();
    other.send(format!("&< {rate} 1 s16\r\n").as_bytes());
    assert!(
        other
            .line()
            .starts_with("ERR col 1: another client's stream is being said"),
    );
    let second: Vec<u8> = samples[..chunk]
        .iter()
        .flat_map(|s| s.to_le_bytes())
        .collect();
    let b64 = base64::engine::general_purpose::STANDARD.encode(&second);
    let mut flood = String::new();
    // 40 s of audio at once.
    for _ in 0..2_000 {
        flood.push_str(&format!("&= {b64}\r\n"));
    }
    c.send(flood.as_bytes());
    let warn = until(&mut c, "WARN", &mut seen);
    assert!(warn.contains("ahead of its sound"), "{warn}");
    c.send(b"&= AAAA\r\n");
    let odd = until(&mut c, "ERR", &mut seen);
    assert!(odd.contains("not whole frames"), "{odd}");
    c.send(b"! stop\r\n");
    until(&mut c, "SPEECH end", &mut seen);
    assert_eq!(c.ask("? state")["speech"]["speaking"], false);
    let (code, log) = a.terminate();
    assert_eq!(code, Some(0), "{log}");
    let _ = std::fs::remove_dir_all(dir);
}

/// The mouth's first opening against the voice's first sound, live: the
/// audio voice's own thread plays a clip (to its clock: this machine has
/// no sound device) while the engine runs on the wall clock at a 10 ms
/// loop; ITU-R BT.1359 allows the picture 125 ms early to 45 ms late.
#[test]
fn the_mouth_opens_with_the_voice_of_a_clip_and_of_a_stream() {
    use toonface::app::synth::sound::{SoundConfig, link};
    use toonface::engine::{Engine, FaceInput};
    use toonface::protocol::{AudioRecord, Record};
    use toonface::speech::{FromPort, SpeechOptions};
    let (dir, rate, samples) = clips("onset");
    let face = toonface::Face::default_face();
    let rest = face.rest().get(toonface::Motor::Mb);
    let peak = samples.iter().map(|s| s.unsigned_abs()).max().unwrap_or(1);
    let sound_ms = samples
        .iter()
        .position(|s| s.unsigned_abs() > peak / 10)
        .unwrap_or(0) as f64
        * 1000.0
        / rate as f64;
    let mut errors = Vec::new();
    for stream in [false, true] {
        let voice = link(SoundConfig {
            clips: Some(dir.clone()),
            device: "default".into(),
            audio_out: Some(dir.join("out.wav")),
            frame_ms: 10.0,
        });
        let options = SpeechOptions {
            clips: true,
            ..SpeechOptions::default()
        };
        let t0 = Instant::now();
        let mut e = Engine::new(&face, 10_000, options, t0);
        let (mut scene, view) = (toonface::Scene::default(), toonface::View::default());
        let record = if stream {
            AudioRecord::Open {
                format: toonface::speech::audio::Format {
                    rate,
                    channels: 1,
                    sample: toonface::speech::audio::Sample::S16,
                },
                text: None,
            }
        } else {
            AudioRecord::Play {
                clip: "hello.wav".into(),
                text: None,
                queue: false,
            }
        };
        let mut inputs = vec![FaceInput::Records {
            at: t0,
            records: vec![Record::Audio(record)],
        }];
        let mut start = None;
        let mut opened = None;
        let chunk = rate as usize / 50;
        let mut next_chunk = 0;
        let mut k = 0u64;
        while opened.is_none() && k < 300 {
            let now = t0 + Duration::from_millis(k * 10);
            std::thread::sleep(now.saturating_duration_since(Instant::now()));
            let tick = e.tick(Instant::now(), inputs.drain(..), view, &mut scene);
            e.frame_done(Instant::now(), None);
            for m in tick.said {
                voice.send(m);
            }
            if stream && k.is_multiple_of(2) && next_chunk < samples.len() {
                let end = (next_chunk + chunk).min(samples.len());
                let bytes: Vec<u8> = samples[next_chunk..end]
                    .iter()
                    .flat_map(|s| s.to_le_bytes())
                    .collect();
                inputs.push(FaceInput::Records {
                    at: Instant::now(),
                    records: vec![Record::Audio(AudioRecord::Chunk(bytes))],
                });
                next_chunk = end;
            }
            for m in voice.rx.try_iter() {
                if let FromPort::Heard { start: Some(s), .. } = &m {
                    start = Some(*s);
                }
                inputs.push(FaceInput::Port(m));
            }
            if let Some(s) = start
                && (e.motors().get(toonface::Motor::Mb) - rest).abs() > 1.0
            {
                let ms = Instant::now().saturating_duration_since(s).as_secs_f64() * 1000.0;
                opened = Some(ms - sound_ms);
            }
            k += 1;
        }
        let error = opened.expect("the mouth opened");
        eprintln!(
            "{}: the mouth opened {error:+.1} ms from the voice's first sound",
            if stream { "stream" } else { "clip" }
        );
        errors.push(error);
    }
    for error in errors {
        assert!((-125.0..=45.0).contains(&error), "{error} ms");
    }
    let _ = std::fs::remove_dir_all(dir);
}

/// A clip's own speech marks (`hello.marks` beside `hello.wav`) drive
/// the mouth, and its words are told when the marks put them.
#[test]
fn a_clips_speech_marks_tell_its_words_as_they_are_said() {
    let (dir, _, _) = clips("marks");
    let marks = r#"{"time":0,"type":"word","value":"Hello"}
{"time":0,"type":"viseme","value":"k"}
{"time":120,"type":"viseme","value":"E"}
{"time":400,"type":"word","value":"there"}
{"time":400,"type":"viseme","value":"T"}
{"time":500,"type":"viseme","value":"e"}
{"time":1500,"type":"word","value":"voice"}
{"time":1500,"type":"viseme","value":"f"}
{"time":1600,"type":"viseme","value":"O"}
"#;
    std::fs::write(dir.join("hello.marks"), marks).expect("writes");
    let a = common::net::Animator::start(&[
        "--no-render",
        "--clips",
        dir.to_str().unwrap(),
        "--audio-out",
        dir.join("out.wav").to_str().unwrap(),
    ]);
    let mut c = a.connect();
    let mut seen = Vec::new();
    c.send(b"! notify on\r\n& hello.wav\r\n");
    until(&mut c, "SPEECH start", &mut seen);
    let t0 = Instant::now();
    let mut at = Vec::new();
    loop {
        let l = until(&mut c, "SPEECH", &mut seen);
        if l.starts_with("SPEECH end") {
            break;
        }
        at.push((l, t0.elapsed().as_secs_f64() * 1000.0));
    }
    let words: Vec<&str> = at.iter().map(|(l, _)| l.as_str()).collect();
    assert_eq!(
        words,
        [
            "SPEECH word 1 \"Hello\"",
            "SPEECH word 2 \"there\"",
            "SPEECH word 3 \"voice\""
        ]
    );
    // Each near its mark (the voice starts within a loop or two of the
    // start notice).
    for ((_, ms), mark) in at.iter().zip([0.0, 400.0, 1500.0]) {
        assert!((ms - mark).abs() < 150.0, "{at:?}");
    }
    drop(c);
    let _ = a.terminate();
    let _ = std::fs::remove_dir_all(dir);
}

/// The README's Python client (`tools/clients/stream_wav.py`, 20 lines)
/// streams a WAV in 20 ms chunks in real time; the face says all of it.
#[test]
fn the_python_stream_client_makes_the_face_talk() {
    let (dir, rate, samples) = clips("python");
    let a = common::net::Animator::start(&["--no-render"]);
    let port = a.addr.rsplit(':').next().expect("a port").to_string();
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tools/clients/stream_wav.py");
    let t = Instant::now();
    let out = std::process::Command::new("python3")
        .args([
            script,
            "127.0.0.1",
            &port,
            dir.join("hello.wav").to_str().unwrap(),
        ])
        .output()
        .expect("python3 runs");
    let took = t.elapsed().as_secs_f64() * 1000.0;
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(
        lines,
        [
            "OK notify on",
            &format!("SPEECH start \"stream {rate} 1 s16\""),
            &format!("SPEECH end \"stream {rate} 1 s16\""),
        ],
        "{}",
        a.log()
    );
    let length = samples.len() as f64 * 1000.0 / rate as f64;
    assert!(
        took > length,
        "sent in real time: {took} ms for {length} ms"
    );
    let _ = std::fs::remove_dir_all(dir);
}

/// Gray frames of a video, decoded by ffmpeg.
fn gray_frames(file: &std::path::Path, (w, h): (usize, usize)) -> Vec<Vec<u8>> {
    let out = std::process::Command::new("ffmpeg")
        .args(["-v", "error", "-i"])
        .arg(file)
        .args(["-an", "-f", "rawvideo", "-pix_fmt", "gray", "-"])
        .output()
        .expect("ffmpeg runs");
    out.stdout.chunks_exact(w * h).map(<[u8]>::to_vec).collect()
}

/// A stage in `record`: two faces play clips that overlap; the video's
/// sound carries both, and each face's mouth moves while its own clip
/// sounds, the other's while its own does.
#[test]
fn record_plays_each_faces_clip_on_a_stage_into_the_mix() {
    let (dir, rate, samples) = clips("stage");
    let length = samples.len() as f64 / rate as f64;
    let script = dir.join("two.txt");
    let second = 1.0 + length - 0.8;
    std::fs::write(
        &script,
        format!(
            "face kit\nat 1.0s & hello.wav\nface prof\nat {second:.2}s & hello.wav\nend {:.2}s\n",
            second + length + 0.5
        ),
    )
    .expect("writes");
    let video = dir.join("two.mp4");
    let out = common::bin::run(&[
        "record",
        "--face",
        "kit=faces/kit.tfo",
        "--face",
        "prof=faces/professor.tfo",
        "--clips",
        dir.to_str().unwrap(),
        "--speech",
        "none",
        "--script",
        script.to_str().unwrap(),
        "--out",
        video.to_str().unwrap(),
        "--size",
        "320x160",
        "--loop-ms",
        "40",
        "--idle",
        "off",
    ]);
    assert!(out.status.success(), "{}", common::bin::text(&out.stderr));
    // The sound: each voice where its face speaks, both where they overlap.
    let pcm = std::process::Command::new("ffmpeg")
        .args(["-v", "error", "-i"])
        .arg(&video)
        .args(["-vn", "-ac", "1", "-ar", "16000", "-f", "s16le", "-"])
        .output()
        .expect("ffmpeg runs")
        .stdout;
    let s: Vec<f64> = pcm
        .chunks_exact(2)
        .map(|b| i16::from_le_bytes([b[0], b[1]]) as f64)
        .collect();
    let energy = |a: f64, b: f64| {
        let part = &s[(a * 16_000.0) as usize..((b * 16_000.0) as usize).min(s.len())];
        part.iter().map(|v| v * v).sum::<f64>() / part.len().max(1) as f64
    };
    let quiet = energy(0.1, 0.9);
    let first = energy(1.1, second - 0.05);
    let last = energy(1.0 + length + 0.05, second + length - 0.1);
    eprintln!("mix: silence {quiet:.0}, kit's clip {first:.0}, the professor's {last:.0}");
    assert!(first > 100.0 * quiet.max(1.0) && last > 100.0 * quiet.max(1.0));
    // The mouths: kit is the left half, the professor the right.
    let frames = gray_frames(&video, (320, 160));
    let moved = |k: usize, left: bool| {
        let (a, b) = (&frames[0], &frames[k]);
        (0..160)
            .flat_map(|y| {
                let x0 = if left { 0 } else { 160 };
                (x0..x0 + 160).map(move |x| y * 320 + x)
            })
            .filter(|&i| a[i].abs_diff(b[i]) > 40)
            .count()
            > 20
    };
    let during = |from: f64, to: f64, left: bool| {
        ((from / 0.04) as usize..(to / 0.04) as usize).any(|k| moved(k, left))
    };
    assert!(during(1.0, second, true), "kit's mouth moves with its clip");
    assert!(!during(0.0, 0.95, true) && !during(0.0, second - 0.05, false));
    assert!(
        during(1.0 + length, second + length, false),
        "the professor's mouth moves with its clip"
    );
    let _ = std::fs::remove_dir_all(dir);
}

/// Live, on a stage, each face plays its own clip at once.
#[test]
fn each_face_of_a_stage_speaks_its_own_audio_at_once() {
    let (dir, _, _) = clips("live-stage");
    let a = common::net::Animator::start(&[
        "--no-render",
        "--face",
        "host=default",
        "--face",
        "kit=faces/kit.tfo",
        "--clips",
        dir.to_str().unwrap(),
        "--audio-out",
        dir.join("out.wav").to_str().unwrap(),
    ]);
    let mut host = a.connect();
    let mut kit = a.connect();
    kit.send(b"! face kit\r\n");
    assert_eq!(kit.line(), "OK face kit");
    let mut seen = Vec::new();
    host.send(b"! notify on\r\n& hello.wav\r\n");
    kit.send(b"! notify on\r\n& hello.wav\r\n");
    until(&mut host, "SPEECH start", &mut seen);
    until(&mut kit, "SPEECH start", &mut seen);
    host.send(b"? faces\r\n");
    let faces: serde_json::Value =
        serde_json::from_str(&until(&mut host, "[", &mut seen)).expect("JSON");
    let speaking: Vec<bool> = faces
        .as_array()
        .expect("faces")
        .iter()
        .map(|f| f["speaking"].as_bool().unwrap_or(false))
        .collect();
    assert_eq!(speaking, [true, true], "{faces}");
    until(&mut host, "SPEECH end", &mut seen);
    until(&mut kit, "SPEECH end", &mut seen);
    assert!(dir.join("out.wav").exists() && dir.join("out-kit.wav").exists());
    let _ = a.terminate();
    let _ = std::fs::remove_dir_all(dir);
}

/// BML `<speech bmlt:audiofile="NAME">`: the clip says the speech, its
/// text the transcript; a sync point in it is reached where the clip says
/// the word after it (the transcript aligned to the audio), a nod on it
/// follows; a clip name that is a path cannot be a behaviour.
#[test]
fn a_bml_speech_can_be_a_clip_with_its_sync_points_from_the_transcript() {
    use toonface::protocol::bml::{BMLT, Feedback, NS, WarningType};
    let (dir, rate, samples) = clips("bml");
    let a = common::net::Animator::start(&[
        "--no-render",
        "--loop-ms",
        "10",
        "--clips",
        dir.to_str().unwrap(),
        "--audio-out",
        dir.join("out.wav").to_str().unwrap(),
    ]);
    let mut c = a.connect();
    let doc = format!(
        "<bml xmlns=\"{NS}\" xmlns:bmlt=\"{BMLT}\" id=\"b\">\n<speech id=\"s\" bmlt:audiofile=\"hello.wav\"><text>Hello there, I am a recorded <sync id=\"w\"/>voice, speaking from a clip.</text></speech>\n<head id=\"nod\" lexeme=\"NOD\" start=\"s:w\"/>\n</bml>\r\n"
    );
    c.send(doc.as_bytes());
    let t = Instant::now();
    let mut feedback = Vec::new();
    loop {
        let l = c.line();
        if let Some(f) = Feedback::parse(&l) {
            let end = matches!(&f, Feedback::Block { id, .. } if id == "b:end");
            feedback.push(f);
            if end {
                break;
            }
        }
        assert!(t.elapsed() < Duration::from_secs(15), "{feedback:?}");
    }
    let at = |id: &str| {
        feedback
            .iter()
            .find_map(|f| match f {
                Feedback::Sync { id: i, global, .. } if i == id => Some(*global),
                _ => None,
            })
            .unwrap_or_else(|| panic!("no {id}: {feedback:?}"))
    };
    let (start, mark, nod) = (at("b:s:start"), at("b:s:w"), at("b:nod:start"));
    // Where espeak-ng's own voice said "voice" (the clip is its voice).
    let s = synthesize(LINE, &EspeakVoice::new("en-us", 170)).expect("speaks");
    let word = LINE.find("voice").expect("the word");
    let said = s
        .words
        .iter()
        .find(|w| w.1 == word)
        .map(|w| w.0)
        .expect("espeak-ng's word");
    // s:start is told when the speech is started, its end when the clip
    // has played: the clip started later by what the two are apart less
    // its length (the transcript is aligned first).
    let length = samples.len() as f64 / rate as f64;
    let late = at("b:s:end") - start - length;
    let reached = (mark - start - late) * 1000.0;
    eprintln!(
        "BML clip: s:w reached {reached:.0} ms into the clip (which started {:.0} ms after s:start); the clip says \"voice\" at {said:.0} ms",
        late * 1000.0
    );
    assert!((0.0..0.5).contains(&late), "{late} s");
    assert!((reached - said).abs() < 60.0);
    assert!(nod >= mark && nod - mark < 0.03, "nod {nod}, mark {mark}");
    // A clip that is a path.
    let bad = format!(
        "<bml xmlns=\"{NS}\" xmlns:bmlt=\"{BMLT}\" id=\"x\"><speech id=\"s\" bmlt:audiofile=\"../hello.wav\"><text>Hi.</text></speech></bml>\r\n"
    );
    c.send(bad.as_bytes());
    let t = Instant::now();
    loop {
        let l = c.line();
        if let Some(Feedback::Warning(w)) = Feedback::parse(&l) {
            assert_eq!(w.kind, WarningType::CannotCreateBehavior, "{l}");
            assert!(w.text.contains("a path"), "{l}");
            break;
        }
        assert!(t.elapsed() < Duration::from_secs(5));
    }
    let _ = a.terminate();
    let _ = std::fs::remove_dir_all(dir);
}

/// A stream with its TTS's own speech marks (`&~`): its words are told
/// where the marks put them, and a mark that is not one is refused.
#[test]
fn a_streams_own_marks_tell_its_words() {
    let (dir, rate, samples) = clips("stream-marks");
    let a = common::net::Animator::start(&["--no-render"]);
    let mut c = a.connect();
    let mut seen = Vec::new();
    c.send(format!("! notify on\r\n&< {rate} 1 s16\r\n").as_bytes());
    until(&mut c, "OK notify", &mut seen);
    c.send(b"&~ {\"time\":0,\"type\":\"word\",\"value\":\"Hello\"}\r\n&~ {\"time\":0,\"type\":\"viseme\",\"value\":\"k\"}\r\n&~ {\"time\":800,\"type\":\"word\",\"value\":\"there\"}\r\n&~ {\"time\":800,\"type\":\"viseme\",\"value\":\"E\"}\r\n");
    c.send(b"&~ {\"time\":900,\"type\":\"viseme\",\"value\":\"zz\"}\r\n");
    let bad = until(&mut c, "ERR", &mut seen);
    assert!(bad.contains("unknown viseme \"zz\""), "{bad}");
    // 1.5 s of the voice, in real time, then its end.
    let chunk = rate as usize / 50;
    let voice: Vec<i16> = samples[..rate as usize * 3 / 2].to_vec();
    let mut writer = c.stream.try_clone().expect("a second handle");
    let t0 = Instant::now();
    let sender = std::thread::spawn(move || {
        for (k, piece) in voice.chunks(chunk).enumerate() {
            let due = t0 + Duration::from_millis(20 * k as u64);
            std::thread::sleep(due.saturating_duration_since(Instant::now()));
            let bytes: Vec<u8> = piece.iter().flat_map(|s| s.to_le_bytes()).collect();
            let line = format!(
                "&= {}\r\n",
                base64::engine::general_purpose::STANDARD.encode(bytes)
            );
            writer.write_all(line.as_bytes()).expect("sends");
        }
        writer.write_all(b"&.\r\n").expect("sends");
    });
    let mut told = Vec::new();
    let mut start = None;
    loop {
        let l = until(&mut c, "SPEECH", &mut seen);
        let ms = t0.elapsed().as_secs_f64() * 1000.0;
        if l.starts_with("SPEECH start") {
            start = Some(ms);
        } else if l.starts_with("SPEECH word") {
            told.push((l, ms - start.expect("the start first")));
        } else if l.starts_with("SPEECH end") {
            break;
        }
    }
    sender.join().expect("the sender");
    eprintln!("stream marks: words told {told:?}");
    assert_eq!(told.len(), 2, "{seen:?}");
    assert_eq!(told[0].0, "SPEECH word 1 \"Hello\"");
    assert_eq!(told[1].0, "SPEECH word 2 \"there\"");
    assert!((told[1].1 - 800.0).abs() < 100.0, "{told:?}");
    let _ = a.terminate();
    let _ = std::fs::remove_dir_all(dir);
}

/// `record` on a stage with the other two audio voices: kit streams a
/// voice (a script's `&<`, `&=` lines every 20 ms, `&.`), the professor
/// plays a clip with its own speech marks; both are in the sound, each
/// mouth moves while its own voice sounds.
#[test]
fn record_plays_a_stream_and_a_clip_with_marks_on_a_stage() {
    let (dir, rate, samples) = clips("rec-stream");
    let length = samples.len() as f64 / rate as f64;
    // The professor's marks: a few shapes over the clip's length.
    let marks: String = (0..(length * 10.0) as usize)
        .map(|k| {
            let v = ["a", "p", "o", "E", "s"][k % 5];
            format!(
                "{{\"time\":{},\"type\":\"viseme\",\"value\":\"{v}\"}}\n",
                k * 100
            )
        })
        .collect();
    std::fs::write(dir.join("hello.marks"), marks).expect("writes");
    let mut script = format!("face kit\nat 0.30s &< {rate} 1 s16\n");
    let chunk = rate as usize / 50;
    for (k, piece) in samples.chunks(chunk).enumerate() {
        let bytes: Vec<u8> = piece.iter().flat_map(|s| s.to_le_bytes()).collect();
        let b64 = base64::engine::general_purpose::STANDARD.encode(bytes);
        script.push_str(&format!("at {:.2}s &= {b64}\n", 0.30 + 0.02 * k as f64));
    }
    let stream_end = 0.30 + 0.02 * samples.chunks(chunk).count() as f64;
    script.push_str(&format!("at {stream_end:.2}s &.\n"));
    let second = 0.3 + length + 0.5;
    script.push_str(&format!(
        "face prof\nat {second:.2}s & hello.wav\nend {:.2}s\n",
        second + length + 0.4
    ));
    let path = dir.join("both.txt");
    std::fs::write(&path, script).expect("writes");
    let video = dir.join("both.mp4");
    let out = common::bin::run(&[
        "record",
        "--face",
        "kit=faces/kit.tfo",
        "--face",
        "prof=faces/professor.tfo",
        "--clips",
        dir.to_str().unwrap(),
        "--speech",
        "none",
        "--script",
        path.to_str().unwrap(),
        "--out",
        video.to_str().unwrap(),
        "--size",
        "320x160",
        "--loop-ms",
        "40",
        "--idle",
        "off",
    ]);
    assert!(out.status.success(), "{}", common::bin::text(&out.stderr));
    let pcm = std::process::Command::new("ffmpeg")
        .args(["-v", "error", "-i"])
        .arg(&video)
        .args(["-vn", "-ac", "1", "-ar", "16000", "-f", "s16le", "-"])
        .output()
        .expect("ffmpeg runs")
        .stdout;
    let s: Vec<f64> = pcm
        .chunks_exact(2)
        .map(|b| i16::from_le_bytes([b[0], b[1]]) as f64)
        .collect();
    let energy = |a: f64, b: f64| {
        let part = &s[(a * 16_000.0) as usize..((b * 16_000.0) as usize).min(s.len())];
        part.iter().map(|v| v * v).sum::<f64>() / part.len().max(1) as f64
    };
    let (quiet, kit, prof) = (
        energy(0.0, 0.25),
        energy(0.4, 0.3 + length - 0.1),
        energy(second + 0.1, second + length - 0.1),
    );
    eprintln!("record: silence {quiet:.0}, kit's stream {kit:.0}, the professor's clip {prof:.0}");
    assert!(kit > 100.0 * quiet.max(1.0) && prof > 100.0 * quiet.max(1.0));
    assert!(
        energy(0.3 + length + 0.1, second - 0.05) < kit / 100.0,
        "silence between"
    );
    let frames = gray_frames(&video, (320, 160));
    let moved = |k: usize, left: bool| {
        let (a, b) = (&frames[0], &frames[k]);
        let x0 = if left { 0 } else { 160 };
        (0..160)
            .flat_map(|y| (x0..x0 + 160).map(move |x| y * 320 + x))
            .filter(|&i| a[i].abs_diff(b[i]) > 40)
            .count()
            > 20
    };
    let during = |from: f64, to: f64, left: bool| {
        ((from / 0.04) as usize..(to / 0.04) as usize).any(|k| moved(k, left))
    };
    assert!(!during(0.0, 0.28, true), "kit is still before its stream");
    assert!(
        during(0.3, 0.3 + length, true),
        "kit's mouth moves with its stream"
    );
    assert!(!during(0.0, second - 0.05, false), "the professor waits");
    assert!(
        during(second, second + length, false),
        "the professor's mouth moves by its marks"
    );
    let _ = std::fs::remove_dir_all(dir);
}
