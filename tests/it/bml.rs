//! BML 1.0 over a real socket: documents sent to `toonface run`, feedback
//! read back, motors watched. Timing is measured against what each block
//! asked for (its prediction) and against the synthesizer's own marks
//! (the DECtalk emulator's index replies, espeak-ng's timeline).

use std::time::{Duration, Instant};

use toonface::protocol::bml::{Feedback, NS, WarningType};

use crate::common::dectalk::{Emulator, Replies};
use crate::common::net::{Animator, Client};

fn bml(id: &str, attrs: &str, body: &str) -> String {
    format!("<bml xmlns=\"{NS}\" id=\"{id}\" {attrs}>\n{body}\n</bml>\r\n")
}

/// Reads feedback until `block` ends (or cannot run); other lines are
/// kept too, as (line, when it came).
fn until_end(c: &mut Client, block: &str) -> Vec<Feedback> {
    let t = Instant::now();
    let mut out = Vec::new();
    loop {
        let l = c.line();
        if let Some(f) = Feedback::parse(&l) {
            let done = match &f {
                Feedback::Block { id, .. } => *id == format!("{block}:end"),
                Feedback::Warning(w) => {
                    w.id == block && w.kind == WarningType::ImpossibleToSchedule
                }
                _ => false,
            };
            out.push(f);
            if done {
                return out;
            }
        }
        assert!(
            t.elapsed() < Duration::from_secs(20),
            "{block} never ended: {out:?}"
        );
    }
}

fn sync(f: &[Feedback], id: &str) -> (f64, f64) {
    f.iter()
        .find_map(|f| match f {
            Feedback::Sync {
                id: i,
                time,
                global,
                ..
            } if i == id => Some((*time, *global)),
            _ => None,
        })
        .unwrap_or_else(|| panic!("no {id} in {f:?}"))
}

fn warnings(f: &[Feedback]) -> Vec<(String, WarningType)> {
    f.iter()
        .filter_map(|f| match f {
            Feedback::Warning(w) => Some((w.id.clone(), w.kind)),
            _ => None,
        })
        .collect()
}

/// |feedback time - planned time| for every sync point of the block, in
/// ms: the plan is the prediction, whose given points are those asked.
fn errors(f: &[Feedback], block: &str) -> Vec<f64> {
    let Some(Feedback::Prediction {
        start, behaviours, ..
    }) = f.iter().find(|f| matches!(f, Feedback::Prediction { .. }))
    else {
        panic!("no prediction: {f:?}");
    };
    let mut out = Vec::new();
    for b in behaviours {
        for (name, at) in &b.syncs {
            let (time, _) = sync(f, &format!("{block}:{}:{name}", b.id));
            out.push((time - (at - start)).abs() * 1000.0);
        }
    }
    out
}

fn percentile(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p).round() as usize]
}

const TIMED: &str = r#"<faceLexeme id="brows" lexeme="RAISE_BROWS" start="0.137" attackPeak="0.4" relax="1.013" end="1.3" amount="1"/>
<face id="smile" lexeme="RAISE_MOUTH_CORNERS" start="brows:relax-0.25" end="brows:end+0.411"/>
<head id="nod" lexeme="NOD" repetition="2" stroke="0.777"/>
<head id="shake" lexeme="SHAKE" start="nod:end+0.05" amount="0.3"/>
<head id="tilt" lexeme="TILT" start="0.05" end="0.6"/>
<gaze id="look" target="viewer" influence="NECK" start="0.333" ready="0.5" relax="0.9" end="1.111"/>
<required><wait id="pause" end="1.9"/></required>
<faceFacs xmlns="http://www.bml-initiative.org/bml/coreextensions-1.0" id="wink" au="12" side="LEFT" start="1.4" end="1.7"/>
<faceShift id="rest" lexeme="RAISE_LEFT_BROW" amount="0.3" start="2.0" end="2.3"/>
<constraint id="order">
  <synchronize><sync ref="look:end"/><sync ref="pause:start"/></synchronize>
  <after ref="nod:end"><sync ref="shake:start"/></after>
  <before ref="away:start"><sync ref="tilt:end"/></before>
</constraint>
<gazeShift id="away" target="corner" start="pause:end" end="2.2"/>
<headDirectionShift id="turn" target="viewer" start="away:end"/>"#;

/// Every point's time against the plan, at a 20 and a 10 ms loop: the
/// figures the README and the note quote.
#[test]
fn sync_points_come_within_a_loop_of_their_time_at_20_and_10_ms() {
    for loop_ms in [20.0, 10.0] {
        let a = Animator::start(&["--no-render", "--loop-ms", &loop_ms.to_string()]);
        let mut c = a.connect();
        let mut all = Vec::new();
        for k in 0..3 {
            c.send(b"! target corner -20 10\r\n");
            let id = format!("t{k}");
            c.send(bml(&id, "", TIMED).as_bytes());
            let f = until_end(&mut c, &id);
            assert_eq!(warnings(&f), vec![], "{f:?}");
            // What was asked is what was planned.
            let Some(Feedback::Prediction {
                start, behaviours, ..
            }) = f.first()
            else {
                panic!("the prediction first: {f:?}")
            };
            let planned = |b: &str, s: &str| {
                let b = behaviours.iter().find(|p| p.id == b).expect("planned");
                b.syncs.iter().find(|x| x.0 == s).expect("point").1 - start
            };
            assert!((planned("brows", "start") - 0.137).abs() < 1e-3);
            assert!((planned("smile", "start") - 0.763).abs() < 1e-3);
            assert!((planned("smile", "end") - 1.711).abs() < 1e-3);
            assert!(
                (planned("pause", "start") - 1.111).abs() < 1e-3,
                "synchronized"
            );
            all.extend(errors(&f, &id));
            // In time order.
            let times: Vec<f64> = f
                .iter()
                .filter_map(|f| match f {
                    Feedback::Sync { time, .. } => Some(*time),
                    _ => None,
                })
                .collect();
            assert!(times.windows(2).all(|w| w[0] <= w[1]), "{times:?}");
        }
        // How late the loop itself woke (a loop that wakes late shows
        // everything in it late).
        let stats = c.ask("? stats");
        let jitter = stats["jitter_ms"]["max"].as_f64().unwrap_or(0.0);
        let n = all.len();
        let (median, p95, worst) = (
            percentile(&mut all, 0.5),
            percentile(&mut all, 0.95),
            percentile(&mut all, 1.0),
        );
        eprintln!(
            "BML sync error at --loop-ms {loop_ms}: {n} points, median {median:.1} ms, p95 {p95:.1} ms, worst {worst:.1} ms (the loop's own worst wake-up: {jitter:.1} ms late)"
        );
        assert!(
            worst <= loop_ms + jitter + 1.0,
            "worst {worst} ms at a {loop_ms} ms loop, whose worst wake-up was {jitter} ms late"
        );
        assert!(median <= loop_ms / 2.0 + 1.0, "median {median} ms");
    }
}

/// The motors do what the feedback says: the nod's head is down at its
/// stroke, the brows up on the expression layer, the gaze turns the
/// pupils and (NECK) the head.
#[test]
fn behaviours_move_the_motors_they_name() {
    let a = Animator::start(&["--no-render", "--loop-ms", "10"]);
    let mut c = a.connect();
    c.send(b"! target left 25 0\r\n");
    c.send(
        bml(
            "m",
            "",
            r#"<head id="nod" lexeme="NOD" amount="1" stroke="0.3" strokeEnd="1.3"/>
<faceLexeme id="up" lexeme="RAISE_BROWS" amount="1" attackPeak="0.2" relax="2"/>
<gaze id="g" target="left" influence="NECK" start="1.5" ready="1.6" relax="2.5"/>"#,
        )
        .as_bytes(),
    );
    let layer = |s: &serde_json::Value, m: &str, l: &str| {
        Client::motor(s, m)["layers"][l].as_f64().unwrap_or(0.0)
    };
    let mut seen = (false, false, false);
    let t = Instant::now();
    let mut f = Vec::new();
    let mut ask = |c: &mut Client| {
        c.send(b"? state\r\n");
        loop {
            let l = c.line();
            if l.starts_with('{') {
                return serde_json::from_str::<serde_json::Value>(&l).expect("JSON");
            }
            f.extend(Feedback::parse(&l));
        }
    };
    while t.elapsed() < Duration::from_secs(3) {
        let s = ask(&mut c);
        seen.0 |= layer(&s, "Hv", "bml") < -15.0;
        seen.1 |= layer(&s, "Brm", "expression") > 10.0;
        seen.2 |= layer(&s, "Hh", "bml") > 10.0 && layer(&s, "Prh", "bml") > 7.0;
        std::thread::sleep(Duration::from_millis(30));
    }
    assert_eq!(seen, (true, true, true));
    let ended = |f: &[Feedback]| {
        f.iter()
            .any(|x| matches!(x, Feedback::Block { id, .. } if id == "m:end"))
    };
    if !ended(&f) {
        f.extend(until_end(&mut c, "m"));
    }
    assert_eq!(warnings(&f), vec![]);
    let s = c.ask("? state");
    assert_eq!(layer(&s, "Hv", "bml"), 0.0, "the nod is over");
    assert!(s["expressions"].as_array().expect("list").is_empty(), "{s}");
}

/// A nod on a word: against the DECtalk emulator, the speech's marks are
/// the unit's index replies, and the nod starts within one loop of its
/// word's mark.
#[test]
fn a_nod_on_a_word_follows_the_dectalks_index_mark() {
    let unit = Emulator::start(Replies::Express, 250);
    let path = unit.path.to_str().expect("utf8").to_string();
    let a = Animator::start(&[
        "--no-render",
        "--loop-ms",
        "10",
        "--speech",
        &format!("dectalk:{path}"),
    ]);
    assert!(unit.wait_for(b"[:tsr off]", Duration::from_secs(5)));
    let mut c = a.connect();
    c.send(
        bml(
            "say",
            "",
            r#"<speech id="s"><text>I think <sync id="a"/>this is <sync id="b"/>very good</text></speech>
<head id="nod" lexeme="NOD" start="s:b"/>
<faceLexeme id="brows" lexeme="RAISE_BROWS" start="s:a" end="s:b"/>"#,
        )
        .as_bytes(),
    );
    let f = until_end(&mut c, "say");
    assert_eq!(warnings(&f), vec![]);
    let (_, mark_a) = sync(&f, "say:s:a");
    let (_, mark_b) = sync(&f, "say:s:b");
    let (_, nod) = sync(&f, "say:nod:start");
    let (_, brows) = sync(&f, "say:brows:start");
    assert!(
        nod >= mark_b && nod - mark_b <= 0.010 + 1e-3,
        "nod {nod}, mark {mark_b}"
    );
    assert!(brows >= mark_a && brows - mark_a <= 0.010 + 1e-3);
    // The marks are the unit's: words 3 and 5 of its index replies.
    let sent = unit.sent_marks.lock().expect("marks").clone();
    let at = |n: u32| sent.iter().find(|m| m.1 == n).expect("mark sent").0;
    let unit_gap = at(5).duration_since(at(3)).as_secs_f64();
    assert!(
        ((mark_b - mark_a) - unit_gap).abs() < 0.005,
        "feedback {:.3} s apart, the unit's marks {unit_gap:.3} s",
        mark_b - mark_a
    );
}

/// The same with espeak-ng: its timeline times the words.
/// Waits until the espeak-ng voice is up.
pub(crate) fn espeak() -> (Animator, Client) {
    let a = Animator::start(&[
        "--no-render",
        "--loop-ms",
        "10",
        "--speech",
        "espeak",
        "--audio-device",
        "nosuch",
    ]);
    let mut c = a.connect();
    let t = Instant::now();
    while !c.ask("? state")["speech"]["synthesizer"]
        .as_str()
        .unwrap_or("")
        .contains("connected")
    {
        assert!(t.elapsed() < Duration::from_secs(5), "{}", a.log());
        std::thread::sleep(Duration::from_millis(20));
    }
    (a, c)
}

#[test]
fn a_nod_on_a_word_follows_espeaks_timeline() {
    let (_a, mut c) = espeak();
    c.send(b"! notify on\r\n");
    c.send(
        bml(
            "e",
            "",
            r#"<speech id="s"><text>Look at <sync id="w"/>that over there</text></speech>
<head id="nod" lexeme="NOD" start="s:w"/>"#,
        )
        .as_bytes(),
    );
    let f = until_end(&mut c, "e");
    assert_eq!(warnings(&f), vec![]);
    let (_, mark) = sync(&f, "e:s:w");
    let (_, nod) = sync(&f, "e:nod:start");
    let (_, start) = sync(&f, "e:s:start");
    assert!(
        nod >= mark && nod - mark <= 0.010 + 1e-3,
        "nod {nod}, mark {mark}"
    );
    assert!(
        mark - start > 0.2,
        "the mark is after two words: {}",
        mark - start
    );
}

#[test]
fn append_waits_for_what_runs_and_replace_ends_it() {
    let a = Animator::start(&["--no-render", "--loop-ms", "10"]);
    let mut c = a.connect();
    c.send(bml("a", "", r#"<wait id="w" end="0.6"/>"#).as_bytes());
    c.send(
        bml(
            "b",
            "composition=\"APPEND\"",
            r#"<head id="h" lexeme="NOD"/>"#,
        )
        .as_bytes(),
    );
    let mut f = until_end(&mut c, "a");
    f.extend(until_end(&mut c, "b"));
    let block = |f: &[Feedback], id: &str| {
        f.iter()
            .find_map(|x| match x {
                Feedback::Block { id: i, global, .. } if i == id => Some(*global),
                _ => None,
            })
            .unwrap_or_else(|| panic!("no {id}"))
    };
    assert!(block(&f, "b:start") >= block(&f, "a:end"));
    c.send(bml("long", "", r#"<gaze id="g" target="viewer" end="30"/>"#).as_bytes());
    std::thread::sleep(Duration::from_millis(300));
    let sent = Instant::now();
    c.send(
        bml(
            "now",
            "composition=\"REPLACE\"",
            r#"<wait id="w" end="0.1"/>"#,
        )
        .as_bytes(),
    );
    let f = until_end(&mut c, "long");
    assert!(
        sent.elapsed() < Duration::from_secs(2),
        "REPLACE ended it at once"
    );
    assert!(
        f.iter()
            .all(|x| !matches!(x, Feedback::Sync { id, .. } if id == "long:g:end"))
    );
    until_end(&mut c, "now");
}

/// Each kind of warning, over the socket; the connection, the face and
/// other clients carry on.
#[test]
fn every_warning_type_and_the_connection_carries_on() {
    let a = Animator::start(&["--no-render", "--loop-ms", "10"]);
    let mut c = a.connect();
    let mut other = a.connect();
    let cases: [(&str, &str, WarningType); 7] = [
        (
            "<bml id=\"p\"><wait id=\"w\"></bml>\r\n",
            "",
            WarningType::ParsingFailure,
        ),
        (
            &bml("n", "", r#"<gaze id="g" target="moon"/>"#),
            "n:g",
            WarningType::NoSuchTarget,
        ),
        (
            &bml(
                "i",
                "",
                r#"<wait id="x" start="y:end"/><wait id="y" start="x:end"/>"#,
            ),
            "i:x",
            WarningType::ImpossibleToSchedule,
        ),
        (
            &bml("g", "", r#"<gesture id="beat" lexeme="BEAT"/>"#),
            "g:beat",
            WarningType::BehaviorTypeNotSupported,
        ),
        (
            &bml("c", "xmlns:x=\"urn:x\"", r#"<x:dance id="d"/>"#),
            "c:d",
            WarningType::CustomBehaviourNotSupported,
        ),
        (
            &bml("t", "", r#"<wait id="w" end="0.1" style="slow"/>"#),
            "t:w",
            WarningType::CustomAttributeNotSupported,
        ),
        (
            &bml("k", "", r#"<faceLexeme id="f" lexeme="SMIRK"/>"#),
            "k:f",
            WarningType::CannotCreateBehavior,
        ),
    ];
    for (doc, id, kind) in cases {
        c.send(doc.as_bytes());
        let t = Instant::now();
        let w = loop {
            if let Some(Feedback::Warning(w)) = Feedback::parse(&c.line()) {
                break w;
            }
            assert!(t.elapsed() < Duration::from_secs(5));
        };
        assert_eq!((w.id.as_str(), w.kind), (id, kind), "{}", w.text);
        assert!(!w.text.is_empty());
        assert!(c.ask("? state")["frame"].as_u64().is_some());
    }
    // Past 64 KiB: one ERR; the rest of the document passes over to its
    // end, and the line after it is read afresh.
    c.send(b"<bml id=\"big\">\r\n");
    let filler = format!("<!-- {} -->\r\n", "x".repeat(3000));
    // Just enough to pass the limit (one more would start a document).
    for _ in 0..(65536 / (filler.len() - 1) + 1) {
        c.send(filler.as_bytes());
    }
    let err = loop {
        let l = c.line();
        if l.starts_with("ERR") {
            break l;
        }
    };
    assert!(err.contains("65536"), "{err}");
    c.send(b"</bml>\r\n");
    assert!(c.ask("? state")["frame"].as_u64().is_some());
    assert!(other.ask("? state")["clients"].as_u64() == Some(2));
    let (code, log) = a.terminate();
    assert!(!log.contains("panicked"), "{log}");
    assert_eq!(code, Some(0), "{log}");
}

/// Feedback goes to the block's owner; `! feedback all` gets everyone's,
/// `! feedback off` none.
#[test]
fn feedback_goes_to_the_owner_and_to_whoever_asks_for_all() {
    let a = Animator::start(&["--no-render", "--loop-ms", "10"]);
    let mut owner = a.connect();
    let mut all = a.connect();
    let mut bystander = a.connect();
    all.send(b"! feedback all\r\n");
    assert_eq!(all.line(), "OK feedback all");
    owner.send(bml("x", "", r#"<wait id="w" end="0.2"/>"#).as_bytes());
    until_end(&mut owner, "x");
    until_end(&mut all, "x");
    bystander.send(b"? stats\r\n");
    assert!(bystander.line().starts_with('{'), "nothing else came first");
    owner.send(b"! feedback off\r\n");
    assert_eq!(owner.line(), "OK feedback off");
    owner.send(bml("y", "", r#"<wait id="w" end="0.1"/>"#).as_bytes());
    until_end(&mut all, "y");
    owner.send(b"? stats\r\n");
    assert!(owner.line().starts_with('{'));
}

/// `toonface bml` sends files, prints the feedback and exits when every
/// block has ended; `--strict` exits 1 on a warning.
#[test]
fn the_bml_command_prints_feedback_and_exits_when_blocks_end() {
    let a = Animator::start(&["--no-render", "--loop-ms", "10"]);
    let dir = std::env::temp_dir().join(format!("toonface-bml-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let good = dir.join("good.xml");
    let two = format!(
        "<?xml version=\"1.0\"?>\n{}{}",
        bml("one", "", r#"<head id="h" lexeme="NOD"/>"#),
        bml(
            "two",
            "composition=\"APPEND\"",
            r#"<wait id="w" end="0.2"/>"#
        )
    );
    std::fs::write(&good, two).expect("write");
    let bad = dir.join("bad.xml");
    std::fs::write(
        &bad,
        bml("three", "", r#"<gesture id="g"/><wait id="w" end="0.1"/>"#),
    )
    .expect("write");
    let run = |f: &std::path::Path, strict: bool| {
        let mut args = vec!["bml", "--addr", &a.addr, f.to_str().expect("utf8")];
        if strict {
            args.push("--strict");
        }
        crate::common::bin::run(&args)
    };
    let out = run(&good, false);
    let text = crate::common::bin::text(&out.stdout);
    assert!(out.status.success(), "{text}");
    assert!(
        text.contains("id=\"one:end\"") && text.contains("id=\"two:end\""),
        "{text}"
    );
    assert!(text.lines().all(|l| Feedback::parse(l).is_some()), "{text}");
    assert!(run(&bad, false).status.success());
    let out = run(&bad, true);
    assert_eq!(out.status.code(), Some(1));
    assert!(crate::common::bin::text(&out.stdout).contains("BEHAVIOR_TYPE_NOT_SUPPORTED"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// The README's three examples run as they are, with no warning, and do
/// what they say.
#[test]
fn the_readme_examples_run() {
    let readme = std::fs::read_to_string(crate::common::root().join("README.md")).expect("README");
    let examples: Vec<&str> = readme
        .split("```xml\n")
        .skip(1)
        .map(|s| s.split("```").next().expect("closed"))
        .collect();
    assert_eq!(examples.len(), 3);
    let a = Animator::start(&["--no-render", "--loop-ms", "10"]);
    let mut c = a.connect();
    for (doc, id, (from, to)) in examples
        .iter()
        .zip(["nod1", "brows1", "look1"])
        .zip([
            ("nod1:s:w", "nod1:nod:stroke"),
            ("brows1:s:b", "brows1:up:relax"),
            ("look1:s:end", "look1:g:ready"),
        ])
        .map(|((d, i), p)| (d, i, p))
    {
        c.send(doc.replace('\n', "\r\n").as_bytes());
        let f = until_end(&mut c, id);
        assert_eq!(warnings(&f), vec![], "{id}");
        let (a, b) = (sync(&f, from).1, sync(&f, to).1);
        assert!(
            b >= a - 1e-9 && b - a <= 0.011,
            "{id}: {from} {a}, {to} {b}"
        );
    }
}

/// `record` plays BML on its virtual clock; a document that cannot be
/// read is an error at its place.
#[test]
fn record_scripts_take_bml() {
    let dir = std::env::temp_dir().join(format!("toonface-bml-rec-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let script = dir.join("scene.txt");
    std::fs::write(
        &script,
        format!(
            "at 0.2s <bml xmlns=\"{NS}\" id=\"s\">\n  <speech id=\"sp\"><text>Hello <sync id=\"w\"/>there</text></speech>\n  <head id=\"n\" lexeme=\"NOD\" stroke=\"sp:w\"/>\n  <gesture id=\"g\"/>\n</bml>\nat 0.5s # 3 1 100 300\n"
        ),
    )
    .expect("write");
    let out_png = dir.join("scene.png");
    let out = crate::common::bin::run(&[
        "record",
        "--script",
        script.to_str().expect("utf8"),
        "--out",
        out_png.to_str().expect("utf8"),
        "--size",
        "160x120",
        "--speech",
        "none",
    ]);
    let err = crate::common::bin::text(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("scene.txt:1: warning: BML BEHAVIOR_TYPE_NOT_SUPPORTED s:g"),
        "{err}"
    );
    assert!(std::fs::metadata(&out_png).expect("written").len() > 1000);
    std::fs::write(
        &script,
        "at 0s # 3 1 100 300\nat 1s <bml id=\"x\">\n<wait id=\"w\">\n</bml>\n",
    )
    .expect("write");
    let out = crate::common::bin::run(&[
        "record",
        "--script",
        script.to_str().expect("utf8"),
        "--out",
        out_png.to_str().expect("utf8"),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = crate::common::bin::text(&out.stderr);
    assert!(err.contains("scene.txt:2:7: BML: not well-formed"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A document that never closes holds the connection's lines for at most
/// two seconds: the next line after that is read as records, with one
/// error for the document. One past 64 KiB gets one error, and the rest
/// of it is passed over to its `</bml>`.
#[test]
fn an_unclosed_or_oversized_document_answers_once_and_lets_the_connection_go_on() {
    let a = Animator::start(&["--no-render"]);
    let mut c = a.connect();
    c.send(format!("<bml xmlns=\"{NS}\" id=\"open\">\r\n<wait id=\"w\"/>\r\n").as_bytes());
    c.send(b"? state\r\n");
    std::thread::sleep(Duration::from_millis(2_100));
    c.send(b"? state\r\n");
    let err = c.line();
    assert!(
        err.starts_with("ERR BML document (") && err.contains("did not close within 2 s"),
        "{err}"
    );
    assert!(
        c.line().starts_with('{'),
        "the late line is read as a record"
    );
    // 70 KiB of a document: one error, the rest silent, then records.
    let mut big = format!("<bml xmlns=\"{NS}\" id=\"big\">\r\n");
    let filler = format!("<!-- {} -->\r\n", "x".repeat(3000));
    for _ in 0..24 {
        big.push_str(&filler);
    }
    big.push_str("# 3 1 100 300\r\n</bml>\r\n? state\r\n");
    c.send(big.as_bytes());
    let err = c.line();
    assert!(err.contains("past the limit of 65536 bytes"), "{err}");
    let next = c.line();
    assert!(next.starts_with('{'), "nothing else came first: {next}");
    let _ = a.terminate();
}

/// One speech cut by another: the cut one's unreached sync point is
/// never reported, a warning names the speech and what it did not reach,
/// the nod that waited on it is dropped with a warning, the block ends,
/// and the speech that cut in runs.
/// Reads feedback until every block in `blocks` has ended.
pub(crate) fn until_all_end(c: &mut Client, blocks: &[&str]) -> Vec<Feedback> {
    let t = Instant::now();
    let mut f = Vec::new();
    let mut left: Vec<String> = blocks.iter().map(|b| format!("{b}:end")).collect();
    while !left.is_empty() {
        if let Some(x) = Feedback::parse(&c.line()) {
            if let Feedback::Block { id, .. } = &x {
                left.retain(|l| l != id);
            }
            f.push(x);
        }
        assert!(t.elapsed() < Duration::from_secs(20), "{f:?}");
    }
    f
}

fn synced(f: &[Feedback], id: &str) -> bool {
    f.iter()
        .any(|x| matches!(x, Feedback::Sync { id: i, .. } if i == id))
}

fn warned(f: &[Feedback], id: &str, says: &str) -> bool {
    f.iter()
        .any(|x| matches!(x, Feedback::Warning(w) if w.id == id && w.text.contains(says)))
}

const LONG: &str = r#"<speech id="sp"><text>This is a rather long sentence that goes on for quite a while before it reaches <sync id="s1"/>the place where the nod is.</text></speech>
<head id="nod" lexeme="NOD" start="sp:s1"/>"#;

/// The issue's case: a second block's speech, sent a second into a long
/// one, is said after it (its prediction says so); the first is said
/// whole, its nod on s1.
#[test]
fn a_merged_speech_waits_for_the_one_being_said() {
    let a = Animator::start(&["--no-render", "--loop-ms", "10"]);
    let mut c = a.connect();
    c.send(bml("A", "", LONG).as_bytes());
    std::thread::sleep(Duration::from_millis(1000));
    let hi = r#"<speech id="hi"><text>Hi there.</text></speech>"#;
    c.send(bml("B", "", hi).as_bytes());
    let f = until_all_end(&mut c, &["A", "B"]);
    assert_eq!(warnings(&f), vec![], "{f:?}");
    let (_, s1) = sync(&f, "A:sp:s1");
    let (_, nod) = sync(&f, "A:nod:start");
    assert!(nod >= s1 && nod - s1 <= 0.011, "nod {nod} on s1 {s1}");
    let (_, a_end) = sync(&f, "A:sp:end");
    let (_, b_start) = sync(&f, "B:hi:start");
    assert!(
        b_start >= a_end && b_start - a_end <= 0.011,
        "B's speech {b_start} after A's {a_end}"
    );
    let predicted = f.iter().find_map(|x| match x {
        Feedback::Prediction {
            block, behaviours, ..
        } if block == "B" => Some(behaviours[0].syncs[0].1),
        _ => None,
    });
    let predicted = predicted.expect("B's prediction");
    assert!(
        (predicted - b_start).abs() <= 0.021,
        "B predicted at {predicted}, started at {b_start}"
    );
    let _ = a.terminate();
}

/// A `$` record from another client cuts a BML speech: its unreached s1
/// is never reported, the nod waiting on it is dropped with a warning,
/// and the block still ends.
#[test]
fn a_speech_cut_by_a_record_never_claims_what_it_did_not_say() {
    let a = Animator::start(&["--no-render", "--loop-ms", "10"]);
    let mut c = a.connect();
    let mut other = a.connect();
    c.send(bml("A", "", LONG).as_bytes());
    std::thread::sleep(Duration::from_millis(1000));
    other.send(b"$ \"Hi there.\"\r\n");
    let f = until_all_end(&mut c, &["A"]);
    assert!(!synced(&f, "A:sp:s1"), "s1 was never reached: {f:?}");
    assert!(!synced(&f, "A:nod:start"), "{f:?}");
    assert!(synced(&f, "A:sp:end"));
    assert!(
        warned(
            &f,
            "A:sp",
            "cut short (another speech cut in); not reached: s1"
        ),
        "{f:?}"
    );
    assert!(warned(&f, "A:nod", "waited on sp:s1"), "{f:?}");
    let _ = a.terminate();
}
