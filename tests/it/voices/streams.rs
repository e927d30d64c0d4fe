//! Clients' streams over real sockets: heard as they come, bounded, cut
//! short, timed by their own marks, sent by the README's Python client;
//! each face of a stage with its own audio.

use base64::Engine as _;
use std::io::Write;

use super::*;

/// Sends `samples` (at `rate`) on `c`'s connection as `&=` lines of 20 ms,
/// each when it is due from now, then `last`, from a thread of its own.
fn stream_in_real_time(
    c: &common::net::Client,
    samples: Vec<i16>,
    rate: u32,
    last: &'static [u8],
) -> std::thread::JoinHandle<()> {
    let mut writer = c.stream.try_clone().expect("a second handle");
    let t0 = Instant::now();
    std::thread::spawn(move || {
        for (k, piece) in samples.chunks(rate as usize / 50).enumerate() {
            let due = t0 + Duration::from_millis(20 * k as u64);
            std::thread::sleep(due.saturating_duration_since(Instant::now()));
            let bytes: Vec<u8> = piece.iter().flat_map(|s| s.to_le_bytes()).collect();
            let line = format!(
                "&= {}\r\n",
                base64::engine::general_purpose::STANDARD.encode(bytes)
            );
            writer.write_all(line.as_bytes()).expect("sends");
        }
        writer.write_all(last).expect("sends");
    })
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
    let sent = samples.len() * 6 / 10;
    let first = Instant::now();
    let sender = stream_in_real_time(&c, samples[..sent].to_vec(), rate, b"");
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
    let second: Vec<u8> = samples[..rate as usize / 50]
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
    let t0 = Instant::now();
    let sender = stream_in_real_time(
        &c,
        samples[..rate as usize * 3 / 2].to_vec(),
        rate,
        b"&.\r\n",
    );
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
    // On a stage every face's files have its name.
    assert!(dir.join("out-host-1.wav").exists() && dir.join("out-kit-1.wav").exists());
    let _ = a.terminate();
    let _ = std::fs::remove_dir_all(dir);
}
