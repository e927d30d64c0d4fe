use super::*;
use crate::protocol::bml::parse;

/// Words 0.3 s apart, the last ending 0.3 s after it starts.
struct Even;

impl Voice for Even {
    fn estimate(&self, text: &str) -> (Vec<f64>, f64) {
        let n = text.split_whitespace().count();
        ((0..n).map(|i| i as f64 * 300.0).collect(), n as f64 * 300.0)
    }
}

const LOOP_S: f64 = 0.01;

struct Run {
    face: Face,
    r: Realizer,
    t: f64,
    lines: Vec<Feedback>,
    acts: Vec<(f64, Act)>,
}

impl Run {
    fn new() -> Run {
        Run {
            face: Face::default_face(),
            r: Realizer::new(10_000),
            t: 0.0,
            lines: Vec::new(),
            acts: Vec::new(),
        }
    }

    fn world(&self) -> World<'_> {
        World {
            face: &self.face,
            voice: &Even,
            viewer: (0.0, 0.0),
        }
    }

    fn send(&mut self, body: &str) {
        let doc = parse(body);
        let world = World {
            face: &self.face,
            voice: &Even,
            viewer: (0.0, 0.0),
        };
        self.r.submit(Some(1), doc, self.t, world);
        self.collect();
    }

    fn collect(&mut self) {
        self.lines
            .extend(self.r.take_feedback().into_iter().map(|(_, f)| f));
        let t = self.t;
        self.acts
            .extend(self.r.take_acts().into_iter().map(|a| (t, a)));
    }

    /// Runs loops until `until` seconds.
    fn run(&mut self, until: f64) {
        while self.t < until - 1e-9 {
            self.t += LOOP_S;
            let world = World {
                face: &self.face,
                voice: &Even,
                viewer: (0.0, 0.0),
            };
            self.r.tick(self.t, world);
            self.collect();
        }
    }

    /// The feedback `time` of sync point `id` (block:behaviour:sync).
    fn time(&self, id: &str) -> f64 {
        self.lines
            .iter()
            .find_map(|f| match f {
                Feedback::Sync { id: i, time, .. } if i == id => Some(*time),
                _ => None,
            })
            .unwrap_or_else(|| panic!("no feedback for {id}: {:?}", self.lines))
    }

    fn warnings(&self) -> Vec<(String, WarningType)> {
        self.lines
            .iter()
            .filter_map(|f| match f {
                Feedback::Warning(w) => Some((w.id.clone(), w.kind)),
                _ => None,
            })
            .collect()
    }

    /// The speeches asked of the voice so far, (block serial, behaviour),
    /// in order.
    fn says(&self) -> Vec<(u64, usize)> {
        self.acts
            .iter()
            .filter_map(|(_, a)| match a {
                Act::Say {
                    block, behaviour, ..
                } => Some((*block, *behaviour)),
                _ => None,
            })
            .collect()
    }

    fn ended(&self, block: &str) -> bool {
        let id = format!("{block}:end");
        self.lines
            .iter()
            .any(|f| matches!(f, Feedback::Block { id: i, .. } if *i == id))
    }
}

fn bml(id: &str, attrs: &str, body: &str) -> String {
    format!(
        "<bml xmlns=\"{}\" id=\"{id}\" {attrs}>{body}</bml>",
        crate::protocol::bml::NS
    )
}

#[test]
fn points_fire_in_the_loop_nearest_their_time_and_in_time_order() {
    let mut run = Run::new();
    run.t = 5.0;
    run.send(&bml(
        "b1",
        "",
        r#"<faceLexeme id="f" lexeme="RAISE_BROWS" start="0.204" attackPeak="0.5" end="1.333" amount="1"/>
           <head id="h" lexeme="NOD" stroke="0.8"/>"#,
    ));
    assert!(matches!(run.lines[0], Feedback::Prediction { .. }));
    run.run(8.0);
    for (id, asked) in [
        ("b1:f:start", 0.204),
        ("b1:f:attackPeak", 0.5),
        ("b1:f:end", 1.333),
        ("b1:h:stroke", 0.8),
    ] {
        let err = (run.time(id) - asked).abs();
        assert!(err <= LOOP_S / 2.0 + 1e-9, "{id}: {err}");
    }
    let times: Vec<f64> = run
        .lines
        .iter()
        .filter_map(|f| match f {
            Feedback::Sync { time, .. } => Some(*time),
            _ => None,
        })
        .collect();
    assert_eq!(times.len(), 4 + 7);
    assert!(times.windows(2).all(|w| w[0] <= w[1]), "{times:?}");
    assert!(run.ended("b1"));
    // The face attacks at start and lets go at relax.
    let faces: Vec<(f64, f32)> = run
        .acts
        .iter()
        .filter_map(|(t, a)| match a {
            Act::Face { target, .. } => Some((*t, *target)),
            _ => None,
        })
        .collect();
    assert_eq!(faces.len(), 2);
    assert_eq!(faces[0].1, 1.0);
    assert_eq!(faces[1].1, 0.0);
}

#[test]
fn a_nod_on_a_speech_mark_waits_for_the_mark() {
    let mut run = Run::new();
    run.send(&bml(
        "b1",
        "",
        r#"<speech id="s"><text>one two <sync id="m"/>three four</text></speech>
           <head id="h" lexeme="NOD" start="s:m"/>
           <faceLexeme id="f" lexeme="RAISE_BROWS" start="s:m-0.1" end="s:end"/>"#,
    ));
    run.run(0.05);
    let say = run.acts.iter().find_map(|(_, a)| match a {
        Act::Say {
            text,
            block,
            behaviour,
            ..
        } => Some((text.clone(), *block, *behaviour)),
        _ => None,
    });
    let (text, block, behaviour) = say.expect("the speech starts");
    assert_eq!(text, "one two three four");
    run.r.said(block, behaviour, 7);
    // The estimate has the mark at 0.6 s; the synthesizer is late.
    run.run(0.9);
    assert!(
        !run.lines
            .iter()
            .any(|f| matches!(f, Feedback::Sync { id, .. } if id == "b1:h:start"))
    );
    assert!((run.time("b1:f:start") - 0.5).abs() <= LOOP_S);
    run.run(0.91);
    run.r.heard(7, 0.913, &SpeechEvent::Word(3, "three".into()));
    run.run(0.92);
    assert!(
        (run.time("b1:s:m") - 0.913).abs() < 1e-9,
        "the mark's own time"
    );
    assert!(
        (run.time("b1:h:start") - 0.92).abs() < 1e-9,
        "the loop that heard it"
    );
    run.r
        .heard(7, 1.4, &SpeechEvent::Ended("one two three four".into()));
    run.run(3.0);
    assert!((run.time("b1:s:end") - 1.4).abs() < 1e-9);
    assert!((run.time("b1:f:end") - 1.4).abs() <= LOOP_S / 2.0 + 1e-9);
    assert!(run.ended("b1"));
}

#[test]
fn append_waits_and_replace_ends_what_runs() {
    let mut run = Run::new();
    run.send(&bml("a", "", r#"<wait id="w" end="1"/>"#));
    run.send(&bml(
        "b",
        "composition=\"APPEND\"",
        r#"<wait id="w" end="0.5"/>"#,
    ));
    run.run(0.5);
    assert_eq!(run.r.blocks(), vec!["a", "b"]);
    run.run(2.0);
    assert!((run.time("b:w:start") - 0.0).abs() < 1e-9);
    let start_b = run.lines.iter().find_map(|f| match f {
        Feedback::Block { id, global, .. } if id == "b:start" => Some(*global),
        _ => None,
    });
    assert!((start_b.expect("b started") - 1.0).abs() <= LOOP_S);
    run.send(&bml(
        "c",
        "",
        r#"<gaze id="g" target="viewer" end="5"/><speech id="s"><text>hi</text></speech>"#,
    ));
    run.run(2.5);
    run.send(&bml(
        "d",
        "composition=\"REPLACE\"",
        r#"<wait id="w" end="0.1"/>"#,
    ));
    assert!(run.ended("c"), "REPLACE ends c at once");
    let why = run.lines.iter().find_map(|f| match f {
        Feedback::Warning(w) if w.id == "c" => Some(w.text.clone()),
        _ => None,
    });
    assert_eq!(
        why.as_deref(),
        Some("replaced by d: the block ended early; not done: g, s")
    );
    assert!(run.acts.iter().any(|(_, a)| *a == Act::Hush));
    assert_eq!(run.r.moving().count(), 0, "c's gaze is let go");
    run.run(3.0);
    assert!(run.ended("d"));
}

#[test]
fn constraints_order_and_synchronize_or_refuse() {
    let mut run = Run::new();
    run.send(&bml(
        "b1",
        "",
        r#"<wait id="a" start="1" end="2"/><wait id="b"/><wait id="c"/><wait id="d" start="0.5" end="0.7"/>
           <constraint id="k">
             <synchronize><sync ref="a:end"/><sync ref="b:start"/></synchronize>
             <after ref="a:end"><sync ref="c:start"/></after>
             <before ref="a:start"><sync ref="d:end"/></before>
           </constraint>"#,
    ));
    run.run(4.0);
    assert_eq!(run.warnings(), vec![]);
    assert!((run.time("b1:b:start") - 2.0).abs() <= LOOP_S);
    assert!(run.time("b1:c:start") >= 2.0 - LOOP_S);
    let mut run = Run::new();
    run.send(&bml(
        "b2",
        "",
        r#"<wait id="a" start="2"/><wait id="d" start="3"/>
           <constraint id="k"><before ref="a:start"><sync ref="d:start"/></before></constraint>"#,
    ));
    assert_eq!(
        run.warnings(),
        vec![("b2:d".to_string(), WarningType::ImpossibleToSchedule)]
    );
    run.run(4.0);
    assert!(run.ended("b2"));
}

#[test]
fn what_cannot_be_scheduled_is_a_warning_and_required_takes_the_block() {
    let mut run = Run::new();
    run.send(&bml(
        "b1",
        "",
        r#"<wait id="x" start="y:end"/><wait id="y" start="x:end"/><wait id="z" start="nope:end"/>
           <wait id="q" start="z2:start"/><wait id="ok" end="0.3"/><gaze id="g" target="moon"/>
           <wait id="o" start="zzz:w:end"/>"#,
    ));
    let w = run.warnings();
    for id in ["b1:x", "b1:y", "b1:z", "b1:o"] {
        assert!(
            w.contains(&(id.to_string(), WarningType::ImpossibleToSchedule)),
            "{id}: {w:?}"
        );
    }
    assert!(
        w.contains(&("b1:g".to_string(), WarningType::NoSuchTarget)),
        "{w:?}"
    );
    run.run(1.0);
    assert!(run.ended("b1"), "the rest runs and ends");
    let mut run = Run::new();
    run.send(&bml(
        "b2",
        "",
        r#"<required><gaze id="g" target="moon"/></required><wait id="w"/>"#,
    ));
    assert!(
        run.warnings()
            .contains(&("b2".to_string(), WarningType::ImpossibleToSchedule))
    );
    run.run(2.0);
    assert!(
        run.lines
            .iter()
            .all(|f| !matches!(f, Feedback::Block { .. })),
        "it never starts"
    );
}

/// A behaviour tied to one left out of the block says so, not that the
/// block lacks it.
#[test]
fn a_reference_to_a_behaviour_left_out_says_it_was_left_out() {
    let mut run = Run::new();
    run.send(&bml(
        "b1",
        "",
        r#"<gaze id="g" target="moon"/><gesture id="beat" lexeme="BEAT"/>
           <head id="h" lexeme="NOD" start="g:end"/><head id="k" lexeme="NOD" start="beat:end"/>"#,
    ));
    let texts: Vec<(String, String)> = run
        .lines
        .iter()
        .filter_map(|f| match f {
            Feedback::Warning(w) => Some((w.id.clone(), w.text.clone())),
            _ => None,
        })
        .collect();
    for id in ["b1:h", "b1:k"] {
        let (_, text) = texts.iter().find(|(i, _)| i == id).expect(id);
        assert!(text.contains("was left out of the block"), "{id}: {text}");
    }
}

/// A speech given an `end` runs from its start; the `end` is let go
/// with a warning that says the voice times it.
#[test]
fn a_speech_given_an_end_runs_and_says_the_voice_times_it() {
    let mut run = Run::new();
    run.send(&bml(
        "b1",
        "",
        r#"<speech id="s" start="0.1" end="0.2"><text>one two three</text></speech>"#,
    ));
    let w: Vec<Warning> = run
        .lines
        .iter()
        .filter_map(|f| match f {
            Feedback::Warning(w) => Some(w.clone()),
            _ => None,
        })
        .collect();
    assert_eq!(w.len(), 1, "{w:?}");
    assert_eq!(w[0].id, "b1:s");
    assert!(w[0].text.contains("end=\"0.2\" is let go"), "{}", w[0].text);
    run.run(0.15);
    let said = run
        .acts
        .iter()
        .any(|(_, a)| matches!(a, Act::Say { text, .. } if text == "one two three"));
    assert!(said, "the speech runs");
}

#[test]
fn targets_and_references_across_blocks() {
    let mut run = Run::new();
    run.r.set_target("door", Some((30.0, 5.0)));
    run.send(&bml(
        "b1",
        "",
        r#"<gazeShift id="g" target="door" influence="NECK" end="2"/>"#,
    ));
    run.run(1.0);
    run.send(&bml(
        "b2",
        "",
        r#"<wait id="w" start="b1:g:end+0.2" end="2"/>"#,
    ));
    assert_eq!(run.warnings(), vec![]);
    run.run(2.5);
    let o = run.r.offsets(&[0.0; Motor::COUNT]);
    assert!((o[Motor::Hh.index()] - 18.0).abs() < 1e-3, "{o:?}");
    assert!((o[Motor::Prh.index()] - 12.0).abs() < 1e-3);
    assert!(run.ended("b1"));
    assert!((run.time("b2:w:start") - 1.2).abs() <= LOOP_S / 2.0 + 1e-9);
    // A point of an ended block that would fall before the new block's
    // start cannot be kept.
    run.send(&bml("b3", "", r#"<wait id="w" start="b1:g:end+0.2"/>"#));
    assert!(
        run.warnings()
            .contains(&("b3:w".to_string(), WarningType::ImpossibleToSchedule))
    );
    run.send(&bml("b4", "", r#"<wait id="w" start="b9:g:end"/>"#));
    assert!(
        run.warnings()
            .contains(&("b4:w".to_string(), WarningType::ImpossibleToSchedule))
    );
    let _ = run.world();
}

#[test]
fn face_parts_the_face_lacks_cannot_be_created() {
    let mut run = Run::new();
    run.send(&bml(
        "b1",
        "",
        r#"<faceFacs id="f" au="99"/><faceLexeme id="ok" lexeme="CLOSE_EYES"/>"#,
    ));
    assert_eq!(
        run.warnings(),
        vec![("b1:f".to_string(), WarningType::CannotCreateBehavior)]
    );
    run.run(3.0);
    assert!(run.ended("b1"));
}

/// Random documents from pieces of real ones (good and bad references,
/// times, constraints, compositions, marks heard or not): nothing
/// panics, and every block that starts also ends.
/// A random block body for block `n`, from pieces of real ones.
fn random_body(rng: &mut rand::rngs::SmallRng, n: usize) -> String {
    use rand::Rng;
    let ids = ["a", "b", "c", "s"];
    let syncs = [
        "start",
        "ready",
        "stroke",
        "relax",
        "end",
        "attackPeak",
        "m",
        "x",
    ];
    let elements = [
        r#"<faceLexeme id="ID" lexeme="RAISE_BROWS" ATTR/>"#,
        r#"<faceShift id="ID" lexeme="OPEN_LIPS" ATTR/>"#,
        r#"<gaze id="ID" target="viewer" influence="NECK" ATTR/>"#,
        r#"<gazeShift id="ID" target="door" ATTR/>"#,
        r#"<head id="ID" lexeme="SHAKE" repetition="3" ATTR/>"#,
        r#"<headDirectionShift id="ID" target="viewer" ATTR/>"#,
        r#"<speech id="ID" ATTR><text>one <sync id="m"/>two three</text></speech>"#,
        r#"<wait id="ID" ATTR/>"#,
        r#"<gesture id="ID" ATTR/>"#,
    ];
    let mut body = String::new();
    for id in &ids[..rng.random_range(1..=ids.len())] {
        let e = elements[rng.random_range(0..elements.len())];
        let mut attr = String::new();
        for _ in 0..rng.random_range(0..3) {
            let name = syncs[rng.random_range(0..5)];
            let value = match rng.random_range(0..4) {
                0 => format!("{:.2}", rng.random_range(0.0..2.0)),
                1 => format!(
                    "{}:{}",
                    ids[rng.random_range(0..4)],
                    syncs[rng.random_range(0..syncs.len())]
                ),
                2 => format!(
                    "{}:{}+{:.1}",
                    ids[rng.random_range(0..4)],
                    syncs[rng.random_range(0..5)],
                    rng.random_range(0.0..1.0)
                ),
                _ => format!("b{}:a:end-0.1", n.max(1) - 1),
            };
            attr.push_str(&format!(" {name}=\"{value}\""));
        }
        let e = e.replace("ID", id).replace("ATTR", &attr);
        if rng.random_bool(0.2) {
            body.push_str(&format!("<required>{e}</required>"));
        } else {
            body.push_str(&e);
        }
    }
    if rng.random_bool(0.3) {
        body.push_str(r#"<constraint id="k"><before ref="a:end"><sync ref="b:start"/></before><synchronize><sync ref="c:start"/><sync ref="s:m"/></synchronize></constraint>"#);
    }
    body
}

/// Says every speech the realizer started since the last call, as
/// utterances `first`, `first + 1`...: a word heard or not, then its end.
fn answer(run: &mut Run, rng: &mut rand::rngs::SmallRng, first: usize) {
    use rand::Rng;
    let says = run.says();
    run.acts.clear();
    for (k, (block, behaviour)) in says.into_iter().enumerate() {
        let u = (first + k) as u64;
        run.r.said(block, behaviour, u);
        let t = run.t;
        if rng.random_bool(0.7) {
            run.r.heard(u, t, &SpeechEvent::Word(2, "two".into()));
        }
        run.r
            .heard(u, t + 0.1, &SpeechEvent::Ended("one two three".into()));
    }
}

#[test]
fn random_blocks_never_panic_and_always_end() {
    use rand::rngs::SmallRng;
    use rand::{Rng, SeedableRng};
    let mut rng = SmallRng::seed_from_u64(27);
    let mut run = Run::new();
    run.r.set_target("door", Some((10.0, 0.0)));
    let mut started = Vec::new();
    for n in 0..300 {
        let body = random_body(&mut rng, n);
        let comp = ["MERGE", "APPEND", "REPLACE"][rng.random_range(0..3)];
        let id = format!("b{n}");
        run.send(&bml(&id, &format!("composition=\"{comp}\""), &body));
        started.push(id);
        // Speech, heard or not.
        answer(&mut run, &mut rng, n * 10);
        let t = run.t + rng.random_range(0.0..0.5);
        run.run(t);
        let _ = run.r.offsets(&[0.0; Motor::COUNT]);
    }
    // What starts speaking from here on is said (and ends) as well.
    for k in 0..600 {
        run.run(run.t + 0.1);
        answer(&mut run, &mut rng, 3000 + k * 10);
    }
    assert!(!run.r.busy(), "still running: {:?}", run.r.blocks());
    let starts = run
        .lines
        .iter()
        .filter(|f| matches!(f, Feedback::Block { id, .. } if id.ends_with(":start")))
        .count();
    let ends = run
        .lines
        .iter()
        .filter(|f| matches!(f, Feedback::Block { id, .. } if id.ends_with(":end")))
        .count();
    assert_eq!(starts, ends);
    assert!(starts > 100, "{starts} of {} blocks ran", started.len());
}

mod asap;
