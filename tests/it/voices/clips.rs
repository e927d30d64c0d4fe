//! Clips from the `--clips` folder over real sockets: played, refused,
//! timed by their own marks, named by BML, and the onset of the mouth
//! against the voice, live.

use super::*;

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
    // Every utterance is written, each to a numbered file of its own.
    let played = hound::WavReader::open(dir.join("played-1.wav")).expect("the voice was written");
    assert_eq!(played.duration() as usize, samples.len());
    c.send(b"& hello.wav\r\n");
    until(&mut c, "SPEECH end", &mut seen);
    let again = hound::WavReader::open(dir.join("played-2.wav")).expect("the second was written");
    assert_eq!(again.duration() as usize, samples.len());
    assert!(
        !out.exists(),
        "FILE.wav itself is not written: {}",
        out.display()
    );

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
    // s:start is told when the clip's first word is heard, its end when
    // the clip has played: they are the clip's length apart, less the
    // silence before its first word.
    let length = samples.len() as f64 / rate as f64;
    let late = at("b:s:end") - start - length;
    let reached = (mark - start - late) * 1000.0;
    eprintln!(
        "BML clip: s:w reached {reached:.0} ms into the clip (which started {:.0} ms after s:start); the clip says \"voice\" at {said:.0} ms",
        late * 1000.0
    );
    assert!((-0.3..0.05).contains(&late), "{late} s");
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
            audio_out: Some(toonface::app::synth::AudioOut::new(&dir.join("out.wav"))),
            frame_ms: 10.0,
            no_device: false,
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
