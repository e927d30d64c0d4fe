//! AsapRealizer's BMLA sequencing over a real socket, at a 16.7 and a
//! 10 ms loop: chunks, appendAfter and prependBefore start within a loop
//! of what they follow, an interrupt ends its target within a loop and
//! reports none of its later points, a preplanned block starts within a
//! loop of its activation. And espeak-ng's own timing: the revised
//! prediction, and a speech mark synchronized to a time.

use std::time::Duration;

use toonface::protocol::bml::{Feedback, NS};

use crate::bml::{espeak, until_all_end};
use crate::common::net::{Animator, Client};

const BMLA: &str = "http://www.asap-project.org/bmla";

fn bml(id: &str, attrs: &str, body: &str) -> String {
    format!("<bml xmlns=\"{NS}\" xmlns:bmla=\"{BMLA}\" id=\"{id}\" {attrs}>\n{body}\n</bml>\r\n")
}

/// The clock time of a block's start or end, or of a sync point.
fn at(f: &[Feedback], id: &str) -> f64 {
    f.iter()
        .find_map(|x| match x {
            Feedback::Block { id: i, global, .. } | Feedback::Sync { id: i, global, .. }
                if i == id =>
            {
                Some(*global)
            }
            _ => None,
        })
        .unwrap_or_else(|| panic!("no {id} in {f:?}"))
}

fn reported(f: &[Feedback], prefix: &str) -> Vec<String> {
    f.iter()
        .filter_map(|x| match x {
            Feedback::Sync { id, .. } if id.starts_with(prefix) => Some(id.clone()),
            _ => None,
        })
        .collect()
}

const LONG: &str = r#"<speech id="sp"><text>This sentence goes on for a good while before it reaches <sync id="s1"/>the place of the nod.</text></speech>
<head id="nod" lexeme="NOD" start="sp:s1"/>"#;

#[test]
fn asap_sequencing_starts_within_a_loop_of_what_it_follows() {
    for loop_ms in [16.7, 10.0] {
        let a = Animator::start(&["--no-render", "--loop-ms", &loop_ms.to_string()]);
        let mut c = a.connect();
        let send = |c: &mut Client, id: &str, attrs: &str, body: &str| {
            c.send(bml(id, attrs, body).as_bytes())
        };
        let face = r#"<faceLexeme id="f" lexeme="RAISE_BROWS" start="0" relax="0.5" end="0.9"/>"#;
        send(&mut c, "A", "", face);
        send(
            &mut c,
            "B",
            r#"bmla:chunkAfter="A""#,
            r#"<wait id="w" end="0.3"/>"#,
        );
        send(
            &mut c,
            "C",
            r#"composition="APPEND-AFTER(A)""#,
            r#"<wait id="w" end="0.2"/>"#,
        );
        send(
            &mut c,
            "X",
            r#"bmla:appendAfter="A""#,
            r#"<wait id="w" end="0.1"/>"#,
        );
        send(
            &mut c,
            "Y",
            r#"bmla:prependBefore="X""#,
            r#"<wait id="w" end="1.4"/>"#,
        );
        send(
            &mut c,
            "P",
            r#"bmla:preplan="true""#,
            r#"<wait id="w" end="0.3"/>"#,
        );
        send(
            &mut c,
            "Q",
            "",
            r#"<bmla:activate id="go" target="P" start="1.0"/>"#,
        );
        send(
            &mut c,
            "R",
            r#"bmla:preplan="true""#,
            r#"<wait id="w" end="0.2"/>"#,
        );
        send(
            &mut c,
            "S",
            r#"bmla:onStart="R""#,
            r#"<wait id="w" end="0.2"/>"#,
        );
        let f = until_all_end(&mut c, &["A", "B", "C", "X", "Y", "P", "Q", "R", "S"]);
        let warnings: Vec<&Feedback> = f
            .iter()
            .filter(|x| matches!(x, Feedback::Warning(_)))
            .collect();
        assert!(warnings.is_empty(), "{warnings:?}");
        let cases = [
            (
                "chunkAfter: B at A's relax",
                at(&f, "B:start"),
                at(&f, "A:f:relax"),
            ),
            (
                "APPEND-AFTER: C at A's end",
                at(&f, "C:start"),
                at(&f, "A:end"),
            ),
            (
                "prependBefore: X after Y",
                at(&f, "X:start"),
                at(&f, "Y:end"),
            ),
            (
                "activate: P at Q's go",
                at(&f, "P:start"),
                at(&f, "Q:go:start"),
            ),
            ("onStart: R with S", at(&f, "R:start"), at(&f, "S:start")),
        ];
        for (what, got, follows) in cases {
            let err = (got - follows) * 1000.0;
            eprintln!("loop {loop_ms} ms: {what}: {err:+.1} ms");
            assert!(
                (0.0..=loop_ms + 0.5).contains(&err),
                "{what}: {err:.1} ms after"
            );
        }
        // X waited for Y, which ended after A.
        assert!(at(&f, "Y:end") > at(&f, "A:end"));
        // An interrupt ends its target within a loop; what the target had
        // not reached is never reported.
        send(&mut c, "I", "", LONG);
        send(
            &mut c,
            "J",
            "",
            r#"<bmla:interrupt id="stop" target="I" start="0.6"/>"#,
        );
        let f = until_all_end(&mut c, &["I", "J"]);
        let err = (at(&f, "I:end") - at(&f, "J:stop:start")) * 1000.0;
        eprintln!("loop {loop_ms} ms: interrupt: I ends {err:+.1} ms after J's stop");
        assert!((0.0..=loop_ms + 0.5).contains(&err), "{err:.1} ms");
        assert_eq!(reported(&f, "I:"), vec!["I:sp:start"], "{f:?}");
        let told = f.iter().any(
            |x| matches!(x, Feedback::Warning(w) if w.id == "I" && w.text.contains("interrupted by J:stop")),
        );
        assert!(told, "{f:?}");
        // Nothing is left speaking, and the mouth goes back to rest.
        std::thread::sleep(Duration::from_millis(500));
        let state = c.ask("? state");
        assert_eq!(state["speech"]["speaking"], false, "{state}");
        let mouth = state["motors"]
            .as_array()
            .unwrap()
            .iter()
            .any(|m| !m["layers"]["speech"].is_null());
        assert!(!mouth, "{state}");
        let _ = a.terminate();
    }
}

/// With espeak-ng the first prediction is the estimate; once the voice
/// has rendered the speech (before its first sample plays) a second one
/// gives the voice's own times, and the block ends where it says.
#[test]
fn espeaks_own_timing_revises_the_prediction() {
    let (a, mut c) = espeak();
    let body = r#"<speech id="s"><text>Good morning, and welcome to the <sync id="m"/>exhibition on cartoon faces.</text></speech>"#;
    c.send(bml("E", "", body).as_bytes());
    let f = until_all_end(&mut c, &["E"]);
    let predictions: Vec<(f64, f64)> = f
        .iter()
        .filter_map(|x| match x {
            Feedback::Prediction {
                end, behaviours, ..
            } => Some((*end, behaviours[0].syncs[1].1)),
            _ => None,
        })
        .collect();
    assert!(predictions.len() >= 2, "a revision: {f:?}");
    let (end, m) = (at(&f, "E:end"), at(&f, "E:s:m"));
    let (first, last) = (predictions[0], predictions[predictions.len() - 1]);
    eprintln!(
        "espeak-ng: end predicted {:+.0} ms off first, {:+.0} ms revised; mark {:+.0} ms, {:+.0} ms",
        (first.0 - end) * 1000.0,
        (last.0 - end) * 1000.0,
        (first.1 - m) * 1000.0,
        (last.1 - m) * 1000.0
    );
    assert!(
        (last.0 - end).abs() <= 0.020 + 1e-3,
        "revised end {} vs {end}",
        last.0
    );
    assert!(
        (last.1 - m).abs() <= 0.020 + 1e-3,
        "revised mark {} vs {m}",
        last.1
    );
    // The next speech's first prediction is at the pace the voice showed.
    let body = r#"<speech id="s"><text>Please come closer, and have a look at the faces on the wall.</text></speech>"#;
    c.send(bml("F", "", body).as_bytes());
    let f = until_all_end(&mut c, &["F"]);
    let first = f.iter().find_map(|x| match x {
        Feedback::Prediction { end, .. } => Some(*end),
        _ => None,
    });
    let err = (first.expect("F's prediction") - at(&f, "F:end")) * 1000.0;
    let before = (predictions[0].0 - end) * 1000.0;
    eprintln!(
        "espeak-ng: the next block's first prediction {err:+.0} ms off (the first's {before:+.0} ms)"
    );
    assert!(
        err.abs() < before.abs() / 2.0,
        "{err:.0} ms vs {before:.0} ms"
    );
    let _ = a.terminate();
}

/// A `<synchronize>` of a speech mark with a time: the speech starts early
/// enough, by the estimate, for the mark to land there, with the nod on
/// its start; the mark is reported when the voice reached it.
#[test]
fn a_speech_mark_synchronized_to_a_time_moves_the_speech() {
    for voice in ["estimate", "espeak"] {
        let (a, mut c) = match voice {
            "espeak" => espeak(),
            _ => {
                let a = Animator::start(&["--no-render", "--loop-ms", "10"]);
                let c = a.connect();
                (a, c)
            }
        };
        let body = r#"<speech id="speech1"><text>Now look over <sync id="s1"/>there, please.</text></speech>
<head id="nod" lexeme="NOD" start="speech1:start"/>
<constraint id="c"><synchronize><sync ref="speech1:s1"/><sync ref="3"/></synchronize></constraint>"#;
        c.send(bml("T", "", body).as_bytes());
        let f = until_all_end(&mut c, &["T"]);
        let t0 = at(&f, "T:start");
        let (start, s1, nod) = (
            at(&f, "T:speech1:start") - t0,
            at(&f, "T:speech1:s1") - t0,
            at(&f, "T:nod:start") - t0,
        );
        eprintln!("{voice}: speech starts at {start:.3} s, s1 at {s1:.3} s (asked 3 s)");
        assert!(start > 2.0, "the speech starts later: {start}");
        assert!((nod - start).abs() <= 0.011, "the nod on its start");
        let bound = if voice == "espeak" { 0.4 } else { 0.011 };
        assert!((s1 - 3.0).abs() <= bound, "{voice}: s1 at {s1}");
        let _ = a.terminate();
    }
}

/// The layer offset `layer` of motor `code` in a `? state` answer.
fn layer(state: &serde_json::Value, code: &str, layer: &str) -> f64 {
    let m = Client::motor(state, code);
    m["layers"][layer].as_f64().unwrap_or(0.0)
}

/// The rest of the BMLA set on a real socket: chunkBefore, the block
/// attribute interrupt, an interrupt that excludes a behaviour, and
/// parameter changes of a head's amount and a gazeShift's target.
#[test]
fn chunk_before_interrupts_and_parameter_changes_on_a_real_socket() {
    let a = Animator::start(&["--no-render", "--loop-ms", "10"]);
    let mut c = a.connect();
    let send =
        |c: &mut Client, id: &str, attrs: &str, body: &str| c.send(bml(id, attrs, body).as_bytes());
    send(&mut c, "L", "", r#"<wait id="w" end="0.3"/>"#);
    send(
        &mut c,
        "W",
        r#"bmla:appendAfter="L""#,
        r#"<wait id="w" end="0.1"/>"#,
    );
    let face = r#"<faceLexeme id="f" lexeme="RAISE_BROWS" start="0" relax="0.8" end="1.2"/>"#;
    send(&mut c, "K", r#"bmla:chunkBefore="W""#, face);
    send(&mut c, "E", "", r#"<wait id="w" start="0" end="5"/>"#);
    send(
        &mut c,
        "F",
        r#"bmla:interrupt="E""#,
        r#"<wait id="w" end="0.1"/>"#,
    );
    let f = until_all_end(&mut c, &["L", "W", "K", "E", "F"]);
    let err = (at(&f, "W:start") - at(&f, "K:f:relax")) * 1000.0;
    eprintln!("chunkBefore: W starts {err:+.1} ms after K's relax");
    assert!((0.0..=10.5).contains(&err), "{err:.1} ms");
    assert!(at(&f, "W:start") > at(&f, "L:end"));
    let err = (at(&f, "E:end") - at(&f, "F:start")) * 1000.0;
    assert!(
        (0.0..=10.5).contains(&err),
        "E ends {err:.1} ms after F starts"
    );
    assert_eq!(reported(&f, "E:"), vec!["E:w:start"], "{f:?}");

    // An interrupt of all but the face: the gaze ends, the face runs on.
    let body = r#"<gaze id="g" target="viewer" start="0" ready="0.2" relax="1.8" end="2"/>
<faceLexeme id="f" lexeme="RAISE_BROWS" start="0" end="2"/>"#;
    send(&mut c, "G", "", body);
    send(
        &mut c,
        "H",
        "",
        r#"<bmla:interrupt id="i" target="G" exclude="f" start="0.5"/>"#,
    );
    let f = until_all_end(&mut c, &["G", "H"]);
    let gaze = reported(&f, "G:g:");
    assert_eq!(gaze, vec!["G:g:start", "G:g:ready"], "{f:?}");
    let err = (at(&f, "G:f:end") - at(&f, "G:start") - 2.0) * 1000.0;
    assert!(
        err.abs() <= 10.5,
        "the face ends where it asked: {err:.1} ms"
    );

    // A head shake's amount goes to 0 while it still shakes.
    let shake = r#"<head id="h" lexeme="SHAKE" repetition="12" amount="1" start="0" end="4"/>"#;
    send(&mut c, "M", "", shake);
    let change = r#"<bmla:parametervaluechange id="p" target="M:h" paramId="amount" start="0.3" end="0.6">
<bmla:trajectory type="linear" targetValue="0"/></bmla:parametervaluechange>"#;
    send(&mut c, "N", "", change);
    let _ = until_all_end(&mut c, &["N"]);
    let mut moved = 0.0f64;
    for _ in 0..10 {
        let state = c.ask("? state");
        moved = moved.max(layer(&state, "Hh", "bml").abs());
        std::thread::sleep(Duration::from_millis(30));
    }
    assert!(moved < 0.01, "the shake is still: {moved}");
    c.send(bml("stop", r#"bmla:interrupt="M""#, r#"<wait id="w" end="0"/>"#).as_bytes());
    let _ = until_all_end(&mut c, &["M", "stop"]);

    // A gazeShift turned to another target while it runs.
    c.send(b"! target left 25 0\r\n");
    let shift = r#"<gazeShift id="g" target="viewer" start="0" end="0.6"/>"#;
    send(&mut c, "O", "", shift);
    let change = r#"<bmla:parametervaluechange id="p" target="O:g" paramId="target" start="0.1" end="0.4">
<bmla:trajectory type="linear" targetValue="left"/></bmla:parametervaluechange>"#;
    send(&mut c, "P", "", change);
    let f = until_all_end(&mut c, &["O", "P"]);
    let warned: Vec<&Feedback> = f
        .iter()
        .filter(|x| matches!(x, Feedback::Warning(_)))
        .collect();
    assert!(warned.is_empty(), "{warned:?}");
    let state = c.ask("? state");
    let eyes = layer(&state, "Prh", "bml");
    assert!(eyes > 5.0, "the eyes went left: {eyes} ({state})");
    let _ = a.terminate();
}
