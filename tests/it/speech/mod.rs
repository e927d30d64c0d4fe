//! Speech through a DECtalk emulator on a real pty: what the Animator sends
//! (set-up, text with index marks, Ctrl-K, Ctrl-C), how the mouth follows
//! the unit's index replies, interrupting and queueing, an unplugged port,
//! a missing port, and hostile text.

mod lip_sync;

use crate::common;

use std::time::{Duration, Instant};

use crate::common::dectalk::{Emulator, Replies};
use crate::common::net::{Animator, Client};

fn animator(device: &str, extra: &[&str]) -> Animator {
    let spec = format!("dectalk:{device}");
    let mut args = vec!["--no-render", "--loop-ms", "10", "--speech", spec.as_str()];
    args.extend_from_slice(extra);
    Animator::start(&args)
}

/// An Express unit (100 ms a word), an animator that has set it up, and a
/// client.
fn express_unit() -> (Emulator, Animator, Client) {
    let unit = Emulator::start(Replies::Express, 100);
    let a = animator(unit.path.to_str().expect("utf8"), &[]);
    assert!(unit.wait_for(b"[:tsr off]", Duration::from_secs(5)));
    let c = a.connect();
    (unit, a, c)
}

/// Reads lines until one starts with `prefix`; returns it and when.
fn until(c: &mut Client, prefix: &str) -> (String, Instant) {
    let t = Instant::now();
    loop {
        let l = c.line();
        if l.starts_with(prefix) {
            return (l, Instant::now());
        }
        assert!(t.elapsed() < Duration::from_secs(10), "no {prefix:?}");
    }
}

/// Times of SPEECH events for one utterance, relative to its start.
fn speak_and_time(c: &mut Client, text: &str) -> Vec<(String, f64)> {
    c.send(format!("$ \"{text}\"\r\n").as_bytes());
    let (_, start) = until(c, "SPEECH start");
    let mut out = Vec::new();
    loop {
        let (l, at) = until(c, "SPEECH");
        out.push((l.clone(), at.duration_since(start).as_secs_f64() * 1000.0));
        if l.starts_with("SPEECH end") {
            return out;
        }
    }
}

/// The `SPEECH word` notices of one utterance, in the order they came.
fn words_told(events: &[(String, f64)]) -> Vec<&str> {
    events
        .iter()
        .filter_map(|(l, _)| l.strip_prefix("SPEECH word "))
        .collect()
}

fn word_time(events: &[(String, f64)], n: u32) -> f64 {
    events
        .iter()
        .find(|(l, _)| l.starts_with(&format!("SPEECH word {n} ")))
        .unwrap_or_else(|| panic!("no word {n} in {events:?}"))
        .1
}

#[test]
fn set_up_then_text_with_index_marks_and_the_mouth_follows_the_marks() {
    // A slow unit: 700 ms per word, well behind the 180 wpm estimate.
    let unit = Emulator::start(Replies::Express, 700);
    let a = animator(unit.path.to_str().expect("utf8"), &[]);
    assert!(
        unit.wait_for(b"[:tsr off][:np :rate 180]", Duration::from_secs(5)),
        "set-up: {:?}",
        String::from_utf8_lossy(&unit.received())
    );
    let mut c = a.connect();
    c.send(b"! notify on\r\n");
    let rest = Client::motor(&c.ask("? state"), "Mb")["value"]
        .as_f64()
        .expect("Mb");
    c.send(b"$ \"Hello world\"\r\n");
    let (_, start) = until(&mut c, "SPEECH start");
    // The mouth moves while it speaks, and the timing comes from the marks.
    let mut moved = false;
    let mut timing = String::new();
    while start.elapsed() < Duration::from_millis(600) {
        let s = c.ask("? state");
        moved |= Client::motor(&s, "Mb")["value"].as_f64() != Some(rest);
        if s["speech"]["speaking"] == true {
            timing = s["speech"]["timing"].as_str().unwrap_or("").to_string();
        }
    }
    assert!(moved, "Mb moves while speaking");
    assert_eq!(timing, "index marks");
    assert!(
        unit.wait_for(
            b"[:i r 1]Hello [:i r 2]world[:i r 3]\x0b",
            Duration::from_secs(2)
        ),
        "{:?}",
        String::from_utf8_lossy(&unit.received())
    );
    let (_, word2) = until(&mut c, "SPEECH word 2");
    let w2 = word2.duration_since(start).as_secs_f64() * 1000.0;
    // Estimated start of "world": 2 syllables at 4.1/s = 488 ms. The unit
    // reaches mark 2 at 100 + 700 = 800 ms, and the mouth waits for it.
    assert!(
        w2 > 750.0,
        "word 2 at {w2:.0} ms: it should follow the mark (800 ms), not the estimate (488 ms)"
    );
    let (_, end) = until(&mut c, "SPEECH end");
    assert!(end > word2);
    // The third mark, after the last word, ended the utterance.
    let marks = unit.sent_marks.lock().expect("marks").clone();
    assert_eq!(marks.iter().map(|m| m.1).collect::<Vec<_>>(), vec![1, 2, 3]);
    let ending = marks[2].0;
    assert!(end >= ending, "the mouth waited for the ending mark");
}

#[test]
fn a_unit_that_never_answers_leaves_the_estimate_and_one_log_line() {
    let unit = Emulator::start(Replies::Silent, 700);
    let a = animator(unit.path.to_str().expect("utf8"), &[]);
    assert!(unit.wait_for(b"[:tsr off]", Duration::from_secs(5)));
    let mut c = a.connect();
    c.send(b"! notify on\r\n");
    // The first utterance waits for a first mark that never comes, then
    // follows the estimate; once the unit is known not to answer, the
    // estimate from the start.
    let events = speak_and_time(&mut c, "Hello world");
    let w2 = word_time(&events, 2);
    assert!(w2 < 1300.0, "word 2 at {w2:.0} ms; {events:?}");
    let events = speak_and_time(&mut c, "Hello world");
    assert_eq!(words_told(&events), ["1 \"Hello\"", "2 \"world\""]);
    let w2 = word_time(&events, 2);
    assert!(
        (400.0..700.0).contains(&w2),
        "word 2 at {w2:.0} ms: the estimate is 488 ms; {events:?}"
    );
    std::thread::sleep(Duration::from_millis(200));
    let log = a.log();
    assert_eq!(log.matches("sent no index replies").count(), 1, "{log}");
}

#[test]
fn dtc01_and_text_index_replies_are_understood() {
    for form in [Replies::Dtc01, Replies::Text] {
        let unit = Emulator::start(form, 600);
        let a = animator(unit.path.to_str().expect("utf8"), &[]);
        assert!(unit.wait_for(b"[:tsr off]", Duration::from_secs(5)));
        let mut c = a.connect();
        c.send(b"! notify on\r\n");
        let events = speak_and_time(&mut c, "Hello there world");
        // Marks at 100, 700 and 1300 ms; the estimate says 488 and 732.
        let (w2, w3) = (word_time(&events, 2), word_time(&events, 3));
        assert!(w2 > 650.0 && w3 > 1250.0, "{form:?}: {events:?}");
        // Every word once, in order, the last one too.
        assert_eq!(
            words_told(&events),
            ["1 \"Hello\"", "2 \"there\"", "3 \"world\""],
            "{form:?}"
        );
    }
}

#[test]
fn a_new_utterance_interrupts_with_ctrl_c_and_a_queued_one_waits() {
    let unit = Emulator::start(Replies::Express, 300);
    let a = animator(unit.path.to_str().expect("utf8"), &[]);
    assert!(unit.wait_for(b"[:tsr off]", Duration::from_secs(5)));
    let mut c = a.connect();
    c.send(b"! notify on\r\n$ \"one two three four five six seven\"\r\n");
    until(&mut c, "SPEECH word 2");
    c.send(b"$ \"stop now\"\r\n");
    until(&mut c, "SPEECH start \"stop now\"");
    assert!(unit.wait_for(
        b"[:i r 1]stop [:i r 2]now[:i r 3]\x0b",
        Duration::from_secs(3)
    ));
    let got = unit.received();
    let first = got
        .windows(5)
        .position(|w| w == b"seven")
        .expect("first text");
    let ctrl_c = got
        .iter()
        .position(|b| *b == 0x03)
        .expect("a Ctrl-C was sent");
    let second = got
        .windows(4)
        .position(|w| w == b"stop")
        .expect("second text");
    assert!(
        first < ctrl_c && ctrl_c < second,
        "Ctrl-C between the two texts"
    );
    until(&mut c, "SPEECH end \"stop now\"");

    // Queued: no Ctrl-C, and the second starts when the first ends.
    let before = unit.received().iter().filter(|b| **b == 0x03).count();
    c.send(b"$ \"alpha beta\" $+ \"gamma\"\r\n");
    until(&mut c, "SPEECH end \"alpha beta\"");
    let (l, _) = until(&mut c, "SPEECH start");
    assert_eq!(l, "SPEECH start \"gamma\"");
    assert!(unit.wait_for(b"[:i r 1]gamma[:i r 2]\x0b", Duration::from_secs(3)));
    assert_eq!(
        unit.received().iter().filter(|b| **b == 0x03).count(),
        before,
        "queueing sends no Ctrl-C"
    );
}

#[test]
fn hostile_text_is_sanitised_unless_the_operator_allows_commands() {
    let (unit, a, mut c) = express_unit();
    // A bell, an escape, an in-line rate command and a phoneme bracket.
    c.send(b"$ \"hi\x07\x1b [:rate 600][hx ax l ow] there\"\r\n");
    assert!(
        unit.wait_for(b"there[:i r 9]\x0b", Duration::from_secs(3)),
        "{:?}",
        String::from_utf8_lossy(&unit.received())
    );
    let got = String::from_utf8_lossy(&unit.received()).into_owned();
    let text = &got[got.find("hi").expect("the text")..];
    // Only our own index marks open a bracket; the client's are neutralised.
    let mut without_marks = text.to_string();
    for n in 1..20 {
        without_marks = without_marks.replace(&format!("[:i r {n}]"), "");
    }
    assert!(
        !without_marks.contains('[') && !without_marks.contains(']'),
        "{text:?}"
    );
    assert!(
        without_marks.contains("(:rate 600)(hx ax l ow)"),
        "{without_marks:?}"
    );
    assert!(!text.bytes().any(|b| b == 0x07 || b == 0x1b), "{text:?}");
    drop(a);

    let unit = Emulator::start(Replies::Express, 100);
    let a = animator(
        unit.path.to_str().expect("utf8"),
        &["--allow-inline-commands"],
    );
    assert!(unit.wait_for(b"[:tsr off]", Duration::from_secs(5)));
    let mut c = a.connect();
    c.send(b"$ \"[:rate 300]fast\"\r\n");
    assert!(unit.wait_for(b"[:rate 300]", Duration::from_secs(3)));
}

#[test]
fn an_unplugged_port_is_survived_and_retried() {
    let dir = std::env::temp_dir().join(format!("toonface-dectalk-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let link = dir.join("dectalk");
    let _ = std::fs::remove_file(&link);
    let unit = Emulator::start(Replies::Express, 400);
    std::os::unix::fs::symlink(&unit.path, &link).expect("symlink");
    let a = animator(link.to_str().expect("utf8"), &[]);
    assert!(unit.wait_for(b"[:tsr off]", Duration::from_secs(5)));
    let mut c = a.connect();
    c.send(b"! notify on\r\n$ \"this sentence will be cut off in the middle\"\r\n");
    until(&mut c, "SPEECH word 2");
    unit.unplug();
    // The loop and the mouth carry on.
    let t = Instant::now();
    while !a.log().contains("speech: lost") {
        assert!(t.elapsed() < Duration::from_secs(5), "{}", a.log());
        std::thread::sleep(Duration::from_millis(20));
    }
    let rest = Client::motor(&c.ask("? state"), "Mb")["value"].clone();
    c.send(b"$ \"still talking\"\r\n");
    let mut moved = false;
    let t = Instant::now();
    while t.elapsed() < Duration::from_millis(800) {
        moved |= Client::motor(&c.ask("? state"), "Mb")["value"] != rest;
    }
    assert!(moved, "the mouth moves without the unit");
    // Plug a new unit in where the old one was: it is found and set up.
    let unit2 = Emulator::start(Replies::Express, 100);
    std::fs::remove_file(&link).expect("unlink");
    std::os::unix::fs::symlink(&unit2.path, &link).expect("symlink");
    assert!(
        unit2.wait_for(b"[:tsr off][:np :rate 180]", Duration::from_secs(6)),
        "retried: {}",
        a.log()
    );
    let (code, log) = a.terminate();
    assert_eq!(code, Some(0), "{log}");
}

#[test]
fn a_missing_port_is_one_log_line_and_the_mouth_still_moves() {
    let a = animator("/nonexistent/ttyDECtalk", &[]);
    // Said at start, before anything is spoken, with what to do.
    let t = Instant::now();
    while !a.log().contains("cannot use /nonexistent/ttyDECtalk") {
        assert!(
            t.elapsed() < Duration::from_secs(5),
            "not said at start:\n{}",
            a.log()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(
        a.log()
            .contains("`ls /dev/serial/by-id/` lists the serial ports"),
        "{}",
        a.log()
    );
    let mut c = a.connect();
    let rest = Client::motor(&c.ask("? state"), "Mb")["value"].clone();
    c.send(b"$ \"Hello world\"\r\n");
    let mut moved = false;
    let t = Instant::now();
    while t.elapsed() < Duration::from_millis(800) {
        moved |= Client::motor(&c.ask("? state"), "Mb")["value"] != rest;
    }
    assert!(moved);
    let s = c.ask("? state");
    assert_eq!(
        s["speech"]["synthesizer"],
        "dectalk /nonexistent/ttyDECtalk (not connected)"
    );
    // Retries every 2 s do not repeat the message.
    std::thread::sleep(Duration::from_millis(4500));
    let log = a.log();
    assert_eq!(
        log.matches("cannot use /nonexistent/ttyDECtalk").count(),
        1,
        "{log}"
    );
}

#[test]
fn speech_plan_prints_words_syllables_phonemes_visemes_and_mouth_motion() {
    let out = common::bin::toonface()
        .args([
            "speech-plan",
            "--rate",
            "250",
            "Hello",
            "toonface,",
            "1996!",
        ])
        .output()
        .expect("runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(v["rate_wpm"], 250);
    let words = v["words"].as_array().expect("words");
    let summary: Vec<(String, u64, String)> = words
        .iter()
        .map(|w| {
            (
                w["text"].as_str().unwrap_or("").to_string(),
                w["syllables"].as_u64().unwrap_or(0),
                w["source"].as_str().unwrap_or("").to_string(),
            )
        })
        .collect();
    assert_eq!(
        summary,
        vec![
            ("Hello".into(), 2, "dictionary".into()),
            ("toonface".into(), 2, "rules".into()),
            ("1996".into(), 5, "number".into())
        ]
    );
    let mouth = v["mouth"].as_array().expect("mouth");
    assert!(mouth.iter().any(|m| m["motor"] == "Mb"));
    assert!(v["total_ms"].as_f64().expect("total") > 1000.0);
    // "Hello" from the dictionary: HH AH L OW; the visemes with times.
    let phonemes: Vec<&str> = v["phonemes"]
        .as_array()
        .expect("phonemes")
        .iter()
        .filter_map(|p| p["name"].as_str())
        .take(4)
        .collect();
    assert_eq!(phonemes, ["HH", "AH", "L", "OW"]);
    let visemes = v["visemes"].as_array().expect("visemes");
    assert!(
        visemes.iter().any(|c| c["viseme"] == "H"),
        "the l: {visemes:?}"
    );
    assert!(
        visemes
            .iter()
            .all(|c| c["at_ms"].as_f64() < c["end_ms"].as_f64())
    );
}

/// A flood of `$` in one go: the unit is sent only the newest utterance,
/// not a queue of interrupted ones to work through.
#[test]
fn a_flood_of_speech_sends_only_the_newest() {
    let (unit, _a, mut c) = express_unit();
    let flood: String = (0..50).map(|k| format!("$ \"w{k:02}\" ")).collect();
    c.send(format!("{flood}\r\n").as_bytes());
    assert!(
        unit.wait_for(b"w49", Duration::from_secs(5)),
        "the newest is said"
    );
    std::thread::sleep(Duration::from_millis(300));
    let got = String::from_utf8_lossy(&unit.received()).into_owned();
    let said = (0..49)
        .filter(|k| got.contains(&format!("w{k:02}")))
        .count();
    assert_eq!(
        said, 0,
        "none of the 49 cut-off utterances was sent: {got:?}"
    );
}

/// `$+` holds 16; a line full of them gets `ERR speech queue full` for the
/// rest, and the unit hears only what is said.
#[test]
fn a_flood_of_queued_speech_is_refused_past_sixteen() {
    let (unit, _a, mut c) = express_unit();
    // About 4 KiB: the first speaks, 16 wait, the rest are refused.
    let line: String = std::iter::once("$ \"first words\" ".to_string())
        .chain((0..400).map(|k| format!("$+\"q{k:03}\"")))
        .collect();
    assert!(line.len() < 4096);
    c.send(format!("{line}\r\n").as_bytes());
    for k in 0..(400 - 16) {
        let l = c.line();
        // Each refusal points at its own `$+`.
        let Ok(toonface::protocol::Reply::Err {
            col: Some(col),
            message,
        }) = toonface::protocol::Reply::parse(&l)
        else {
            panic!("refusal {k}: {l}");
        };
        assert!(message.starts_with("speech queue full"), "refusal {k}: {l}");
        assert!(
            line[col - 1..].starts_with(&format!("$+\"q{:03}\"", k + 16)),
            "refusal {k}: {l}"
        );
    }
    let s = c.ask("? state");
    assert_eq!(s["speech"]["queued"], 16, "{s}");
    assert!(unit.wait_for(b"words", Duration::from_secs(5)));
    let got = String::from_utf8_lossy(&unit.received()).into_owned();
    assert!(
        !got.contains("q016"),
        "a refused one never reaches the unit"
    );
}

/// A unit that holds XOFF (and stops reading) while long sentences pile
/// up: after 5 s the hold is reported in `? state` and the log and what
/// waited is dropped; XON lets speech through again; SIGTERM during a hold
/// stops the animator within a second.
#[test]
fn a_unit_holding_xoff_is_reported_and_cannot_hang_shutdown() {
    let (unit, a, mut c) = express_unit();
    unit.hold(true);
    std::thread::sleep(Duration::from_millis(100));
    let sentence =
        "this is a long sentence that the unit will not take while it holds XOFF ".repeat(20);
    for k in 0..20 {
        c.send(format!("$+ \"{k} {sentence}\"\r\n").as_bytes());
    }
    let t = Instant::now();
    let state = loop {
        let s = c.ask("? state");
        if s["speech"]["stalled"] == true {
            break s;
        }
        assert!(
            t.elapsed() < Duration::from_secs(10),
            "no hold reported: {s}"
        );
        std::thread::sleep(Duration::from_millis(200));
    };
    let held = t.elapsed();
    assert!(held >= Duration::from_secs(4), "reported after {held:?}");
    let synthesizer = state["speech"]["synthesizer"].as_str().unwrap_or("");
    assert!(synthesizer.contains("XOFF"), "{synthesizer}");
    assert_eq!(state["speech"]["queued"], 0, "the queue was dropped");
    assert!(a.log().contains("taken no output for 5 s"), "{}", a.log());
    // XON: the next utterance goes out, and the hold is over.
    unit.hold(false);
    c.send(b"$ \"afterwards\"\r\n");
    assert!(
        unit.wait_for(b"afterwards", Duration::from_secs(3)),
        "{}\n{:?}",
        a.log(),
        String::from_utf8_lossy(&unit.received())
            .chars()
            .rev()
            .take(300)
            .collect::<String>()
    );
    let t = Instant::now();
    while c.ask("? state")["speech"]["stalled"] == true {
        assert!(t.elapsed() < Duration::from_secs(3), "still reported held");
    }
    // Held again, with text waiting: SIGTERM still stops it at once.
    unit.hold(true);
    std::thread::sleep(Duration::from_millis(100));
    c.send(format!("$ \"{sentence}\"\r\n").as_bytes());
    std::thread::sleep(Duration::from_millis(500));
    let t = Instant::now();
    let (code, _) = a.terminate();
    assert_eq!(code, Some(0));
    assert!(
        t.elapsed() < Duration::from_secs(1),
        "stopped in {:?}",
        t.elapsed()
    );
}
