//! A stage of several faces over a real socket: `run --face`, addressing
//! (`! face`, `? faces`, `! watch all`, a BML block's characterId), a
//! listener turning to the speaker, one frame of every face (lavapipe),
//! `record` with `face NAME` lines and every voice in its WAV, scene files
//! and their errors.

use std::time::{Duration, Instant};

use base64::Engine as _;
use serde_json::Value;
use toonface::protocol::bml::{Feedback, NS};
use toonface::render::Image;

use crate::common;
use crate::common::net::{Animator, Client};
use crate::common::tmux::Tmux;

fn two() -> Animator {
    Animator::start(&[
        "--loop-ms",
        "10",
        "--face",
        "kit=faces/kit.tfo",
        "--face",
        "prof=faces/professor.tfo",
    ])
}

/// Reads until a JSON line (skipping others).
fn json(c: &mut Client) -> Value {
    loop {
        let l = c.line();
        if l.starts_with('{') || l.starts_with('[') {
            return serde_json::from_str(&l).expect("JSON");
        }
    }
}

#[test]
fn records_go_to_the_face_addressed() {
    let a = two();
    let mut c = a.connect();
    c.send(b"? faces\r\n");
    let faces = json(&mut c);
    let names: Vec<&str> = faces
        .as_array()
        .expect("a list")
        .iter()
        .map(|f| f["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["kit", "prof"]);
    assert_eq!(faces[0]["addressed"], true);
    assert_eq!(faces[1]["place"], serde_json::json!([0.5, 0.0, 0.5, 1.0]));
    c.send(b"! face prof\r\n");
    assert_eq!(c.line(), "OK face prof");
    c.send(b"# Brl 100 0\r\n");
    let s = c.settle("Brl");
    assert_eq!(s["face"], "prof");
    assert_eq!(Client::motor(&s, "Brl")["value"], 100.0);
    c.send(b"! face kit\r\n");
    assert_eq!(c.line(), "OK face kit");
    let s = c.ask("? state");
    assert_eq!(s["face"], "kit");
    assert_ne!(
        Client::motor(&s, "Brl")["value"],
        100.0,
        "kit's brow did not move"
    );
    c.send(b"! face nobody\r\n");
    let err = c.line();
    assert!(
        err.starts_with("ERR col 1:") && err.contains("the faces are kit, prof"),
        "{err}"
    );
    // Another client starts on the first face.
    let mut d = a.connect();
    assert_eq!(d.ask("? state")["face"], "kit");
    // Every face's state lines.
    d.send(b"! watch all\r\n");
    let mut seen = std::collections::BTreeSet::new();
    let t = Instant::now();
    while seen.len() < 2 && t.elapsed() < Duration::from_secs(3) {
        let l = d.line();
        if let Ok(v) = serde_json::from_str::<Value>(&l) {
            seen.insert(v["face"].as_str().unwrap_or("").to_string());
        }
    }
    assert_eq!(seen.into_iter().collect::<Vec<_>>(), ["kit", "prof"]);
}

/// With idle life on, the face that listens turns to the one that speaks
/// (eyes first, then head) within 500 ms, and back when it has finished.
#[test]
fn the_listener_looks_at_the_speaker() {
    let a = Animator::start(&[
        "--loop-ms",
        "10",
        "--idle",
        "on",
        "--face",
        "kit=faces/kit.tfo",
        "--face",
        "prof=faces/professor.tfo",
    ]);
    let mut c = a.connect();
    let mut talker = a.connect();
    c.send(b"! face kit\r\n");
    assert_eq!(c.line(), "OK face kit");
    talker.send(b"! face prof\r\n");
    assert_eq!(talker.line(), "OK face prof");
    let value = |s: &Value, m: &str| Client::motor(s, m)["value"].as_f64().unwrap();
    let calm = c.ask("? state");
    talker.send(b"$ \"Let me tell you about the history of animated faces on computers\"\r\n");
    let said = Instant::now();
    let (mut eyes, mut head) = (None, None);
    while said.elapsed() < Duration::from_secs(2) && head.is_none() {
        let s = c.ask("? state");
        if eyes.is_none() && value(&s, "Prh") < -10.0 {
            eyes = Some(said.elapsed());
        }
        if value(&s, "Hh") < -10.0 {
            head = Some(said.elapsed());
        }
    }
    let (eyes, head) = (
        eyes.expect("the eyes turned"),
        head.expect("the head turned"),
    );
    eprintln!(
        "listener turned toward the speaker: eyes after {eyes:?}, head past 10 degrees after {head:?}"
    );
    assert!(
        eyes <= Duration::from_millis(500) && eyes <= head,
        "eyes {eyes:?}, head {head:?}"
    );
    assert!(value(&calm, "Hh").abs() < 5.0);
    c.send(b"? faces\r\n");
    let faces = json(&mut c);
    assert_eq!(faces[0]["attending"], "prof");
    assert_eq!(faces[1]["speaking"], true);
}

#[test]
fn bml_goes_to_its_character_and_can_look_at_another_face() {
    let a = two();
    let mut c = a.connect();
    c.send(format!("<bml xmlns=\"{NS}\" id=\"b\" characterId=\"prof\"><gaze id=\"g\" target=\"kit\" ready=\"0.2\" relax=\"1\"/></bml>\r\n").as_bytes());
    let t = Instant::now();
    let mut ended = false;
    let mut character = None;
    while !ended {
        if let Some(f) = Feedback::parse(&c.line()) {
            if let Feedback::Block {
                id, character: ch, ..
            } = &f
            {
                ended = id == "b:end";
                character = ch.clone();
            }
            assert!(!matches!(f, Feedback::Warning(_)), "{f:?}");
        }
        assert!(t.elapsed() < Duration::from_secs(5));
        if t.elapsed() > Duration::from_millis(500) && t.elapsed() < Duration::from_millis(520) {
            c.send(b"! face prof\r\n");
        }
    }
    assert_eq!(character.as_deref(), Some("prof"));
    c.send(format!("<bml xmlns=\"{NS}\" id=\"x\" characterId=\"zed\"><wait id=\"w\" end=\"0.1\"/></bml>\r\n").as_bytes());
    let w = loop {
        if let Some(Feedback::Warning(w)) = Feedback::parse(&c.line()) {
            break w;
        }
    };
    assert!(w.text.contains("the faces are kit, prof"), "{}", w.text);
}

/// One frame of both faces, each in its half (lavapipe).
#[test]
fn one_frame_shows_every_face_in_its_place() {
    let a = two();
    let mut c = a.connect();
    c.send(b"? frame 320x120\r\n");
    let line = c.line();
    let png = base64::engine::general_purpose::STANDARD
        .decode(line.splitn(3, ' ').nth(2).expect("base64"))
        .expect("base64");
    let img = Image::from_png(&png).expect("a PNG");
    assert_eq!((img.width, img.height), (320, 120));
    let bg = [img.rgba[0], img.rgba[1], img.rgba[2]];
    let drawn = |x0: u32, x1: u32| {
        (0..img.height)
            .flat_map(|y| (x0..x1).map(move |x| (x, y)))
            .filter(|&(x, y)| {
                let i = ((y * img.width + x) * 4) as usize;
                img.rgba[i..i + 3] != bg
            })
            .count()
    };
    let (left, right) = (drawn(0, 160), drawn(160, 320));
    assert!(
        left > 3000 && right > 3000,
        "kit {left} px, professor {right} px"
    );
    // The professor's skin is in the right half only.
    let kit = common::load("faces/kit.tfo");
    let fur = kit.design().face.color;
    let fur_in = |x0: u32, x1: u32| {
        (0..img.height)
            .flat_map(|y| (x0..x1).map(move |x| (x, y)))
            .filter(|&(x, y)| {
                let i = ((y * img.width + x) * 4) as usize;
                img.rgba[i..i + 3] == [fur.r, fur.g, fur.b]
            })
            .count()
    };
    assert!(fur_in(0, 160) > 2000, "kit's fur on the left");
    assert_eq!(fur_in(160, 320), 0, "and only there");
}

#[test]
fn twins_and_bad_scenes_are_refused_at_start() {
    let out = common::bin::run(&[
        "run",
        "--headless",
        "--port",
        "0",
        "--face",
        "a=default",
        "--face",
        "a=faces/kit.tfo",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(common::bin::text(&out.stderr).contains("two faces are named \"a\""));
    let dir = std::env::temp_dir().join(format!("toonface-stage-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, "[[face]]\nfile = \"default\"\nplace = [0.0, 0.0, 0.6, 1.0]\n\n[[face]]\nfile = \"default\"\nplace = [0.5, 0.0, 0.5, 1.0]\n").expect("write");
    let out = common::bin::run(&[
        "run",
        "--headless",
        "--port",
        "0",
        "--stage",
        scene.to_str().expect("utf8"),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = common::bin::text(&out.stderr);
    assert!(
        err.contains("scene.toml:7:9: this face's place overlaps face 1's"),
        "{err}"
    );
    // A face file that is not there: where the scene names it, and its
    // path once.
    std::fs::write(&scene, "[[face]]\nname = \"kit\"\nfile = \"nokit.tfo\"\n").expect("write");
    let out = common::bin::run(&[
        "run",
        "--headless",
        "--port",
        "0",
        "--stage",
        scene.to_str().expect("utf8"),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = common::bin::text(&out.stderr);
    assert!(
        err.contains(&format!(
            "scene.toml:3:8: {}: cannot read the face file",
            dir.join("nokit.tfo").display()
        )),
        "{err}"
    );
    assert_eq!(err.matches("nokit.tfo").count(), 1, "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `record` on a stage: `face NAME` lines address a face, and both voices
/// are in the WAV, each where its face speaks.
#[test]
fn record_plays_a_stage_with_every_voice() {
    let dir = std::env::temp_dir().join(format!("toonface-stage-rec-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let script = dir.join("two.txt");
    std::fs::write(
        &script,
        "face kit\nat 0.1s $ \"Hello.\"\nface prof\nat 1.5s $ \"Good day.\"\nend 3s\n",
    )
    .expect("write");
    let png = dir.join("two.png");
    let out = common::bin::run(&[
        "record",
        "--face",
        "kit=faces/kit.tfo",
        "--face",
        "prof=faces/professor.tfo",
        "--script",
        script.to_str().expect("utf8"),
        "--out",
        png.to_str().expect("utf8"),
        "--size",
        "160x80",
        "--loop-ms",
        "50",
    ]);
    assert!(out.status.success(), "{}", common::bin::text(&out.stderr));
    let mut r = hound::WavReader::open(dir.join("two.wav")).expect("a WAV");
    let rate = r.spec().sample_rate as usize;
    let s: Vec<i16> = r.samples::<i16>().map(|s| s.expect("sample")).collect();
    let loud = |a: f64, b: f64| {
        s[(a * rate as f64) as usize..(b * rate as f64) as usize]
            .iter()
            .any(|v| v.abs() > 2000)
    };
    assert!(loud(0.1, 1.0), "kit's hello");
    assert!(loud(1.5, 2.5), "the professor's good day");
    assert!(!loud(1.2, 1.45), "silence between");
    std::fs::write(&script, "face nobody\nat 0s # 3 1 0 0\n").expect("write");
    let out = common::bin::run(&[
        "record",
        "--face",
        "kit=faces/kit.tfo",
        "--face",
        "prof=faces/professor.tfo",
        "--script",
        script.to_str().expect("utf8"),
        "--out",
        png.to_str().expect("utf8"),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = common::bin::text(&out.stderr);
    assert!(
        err.contains("two.txt:2:1: no face \"nobody\"; the faces are kit, prof"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Live, with espeak-ng, each face of a scene speaks in its own voice on
/// its own synthesizer; one speaking does not stop the other.
#[test]
fn each_face_speaks_in_its_own_voice_live() {
    let dir = std::env::temp_dir().join(format!("toonface-stage-live-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let scene = dir.join("scene.toml");
    let kit = common::root().join("faces/kit.tfo");
    std::fs::write(
        &scene,
        format!("[[face]]\nname = \"host\"\nfile = \"default\"\nvoice = \"en-us\"\n\n[[face]]\nname = \"kit\"\nfile = {:?}\nvoice = \"en\"\nattend = \"host\"\n", kit.display().to_string()),
    )
    .expect("write");
    let out = dir.join("voice.wav");
    let a = Animator::start(&[
        "--loop-ms",
        "10",
        "--stage",
        scene.to_str().expect("utf8"),
        "--speech",
        "espeak",
        "--audio-out",
        out.to_str().expect("utf8"),
    ]);
    let mut host = a.connect();
    let mut kit = a.connect();
    kit.send(b"! face kit\r\n");
    assert_eq!(kit.line(), "OK face kit");
    let t = Instant::now();
    for c in [&mut host, &mut kit] {
        loop {
            let s = c.ask("? state");
            if s["speech"]["synthesizer"]
                .as_str()
                .unwrap_or("")
                .ends_with("(connected)")
            {
                break;
            }
            assert!(t.elapsed() < Duration::from_secs(5), "{}", a.log());
            std::thread::sleep(Duration::from_millis(20));
        }
    }
    assert_eq!(
        host.ask("? state")["speech"]["synthesizer"],
        "espeak-ng en-us (connected)"
    );
    assert_eq!(
        kit.ask("? state")["speech"]["synthesizer"],
        "espeak-ng en (connected)"
    );
    host.send(b"$ \"I am the host of this show.\"\r\n");
    kit.send(b"$ \"And I am the cat.\"\r\n");
    std::thread::sleep(Duration::from_millis(300));
    assert_eq!(
        host.ask("? state")["speech"]["speaking"],
        true,
        "the cat did not stop the host"
    );
    let t = Instant::now();
    while !(dir.join("voice-host-1.wav").exists() && dir.join("voice-kit-1.wav").exists()) {
        assert!(t.elapsed() < Duration::from_secs(10), "no voices written");
        std::thread::sleep(Duration::from_millis(50));
    }
    host.send(b"? faces\r\n");
    let faces = json(&mut host);
    assert_eq!(faces[1]["attend"], "host");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The console on a stage: `n` picks the next face, the header names it,
/// and the keys move that face's motors.
#[test]
fn the_console_picks_a_face() {
    let a = two();
    let cmd = format!("{} console {}", common::bin::PATH, a.addr);
    let session = Tmux::start("toonface-stage-console", (80, 24), &[&cmd]);
    session.wait_text("face kit 1/2");
    session.keys(&["n"]);
    session.wait_text("face prof 2/2");
    // Brl (two down) to its max: on the professor.
    session.keys(&["Down", "Down", "]"]);
    let mut c = a.connect();
    c.send(b"! face prof\r\n");
    assert_eq!(c.line(), "OK face prof");
    let t = Instant::now();
    while Client::motor(&c.ask("? state"), "Brl")["target"] != 100.0 {
        assert!(t.elapsed() < Duration::from_secs(5), "{}", session.screen());
    }
    c.send(b"! face kit\r\n");
    assert_eq!(c.line(), "OK face kit");
    assert_ne!(Client::motor(&c.ask("? state"), "Brl")["target"], 100.0);
    session.keys(&["n"]);
    session.wait_text("face kit 1/2");
}

/// A face with a DECtalk of its own speaks on it; the run's DECtalk speaks
/// for the first face (two emulators on real ptys).
#[test]
fn a_face_speaks_on_its_own_dectalk() {
    use crate::common::dectalk::{Emulator, Replies};
    let (one, two) = (
        Emulator::start(Replies::Express, 100),
        Emulator::start(Replies::Express, 100),
    );
    let dir = std::env::temp_dir().join(format!("toonface-stage-dt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let scene = dir.join("scene.toml");
    std::fs::write(
        &scene,
        format!(
            "[[face]]\nname = \"host\"\nfile = \"default\"\n\n[[face]]\nname = \"guest\"\nfile = \"default\"\ndectalk = {:?}\nrate = 250\n",
            two.path.display().to_string()
        ),
    )
    .expect("write");
    let spec = format!("dectalk:{}", one.path.display());
    let a = Animator::start(&[
        "--no-render",
        "--loop-ms",
        "10",
        "--stage",
        scene.to_str().expect("utf8"),
        "--speech",
        &spec,
    ]);
    assert!(one.wait_for(b"[:tsr off]", Duration::from_secs(5)));
    assert!(
        two.wait_for(b":rate 250]", Duration::from_secs(5)),
        "{:?}",
        String::from_utf8_lossy(&two.received())
    );
    let mut c = a.connect();
    c.send(b"$ \"first\"\r\n! face guest\r\n$ \"second\"\r\n");
    assert!(one.wait_for(b"first", Duration::from_secs(5)));
    assert!(two.wait_for(b"second", Duration::from_secs(5)));
    assert!(!String::from_utf8_lossy(&one.received()).contains("second"));
    assert!(!String::from_utf8_lossy(&two.received()).contains("first"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// One meaning per name in every reply: `face` is the face's name on the
/// stage (what `! face NAME` takes), `title` the name its file gives it,
/// `clients` a count and `peers` the addresses.
#[test]
fn the_replies_mean_one_thing_by_each_name() {
    let a = Animator::start(&["--face", "kit=faces/kit.tfo", "--face", "default"]);
    let mut c = a.connect();
    let mut other = a.connect();
    let state = c.ask("? state");
    let motors = c.ask("? motors");
    let expressions = c.ask("? expressions");
    assert_eq!(
        (&state["face"], &motors["face"], &expressions["face"]),
        (&"kit".into(), &"kit".into(), &"kit".into())
    );
    let title = motors["title"].as_str().expect("a title").to_string();
    assert_eq!(expressions["title"], title.as_str());
    assert_ne!(title, "kit", "the file's own name, not the stage's");
    c.send(b"? faces\r\n");
    let faces: serde_json::Value = loop {
        let l = c.line();
        if l.starts_with('[') {
            break serde_json::from_str(&l).expect("JSON");
        }
    };
    assert_eq!(faces[0]["name"], "kit");
    assert_eq!(faces[0]["title"], title.as_str());
    assert_eq!(faces[1]["name"], "default");
    assert_eq!(faces[1]["title"], "Default");
    let stats = other.ask("? stats");
    assert_eq!(stats["clients"], 2);
    assert_eq!(state["clients"], 2);
    assert_eq!(stats["peers"].as_array().map(Vec::len), Some(2), "{stats}");
}
