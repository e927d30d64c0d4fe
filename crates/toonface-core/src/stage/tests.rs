use std::sync::{Arc, Mutex};
use std::time::Duration;

use super::*;
use crate::engine::idle::IdleOptions;
use crate::face::{Face, Motor};
use crate::protocol::Line;
use crate::protocol::bml::Collector;
use crate::speech::SpeechOptions;

fn stage<'f>(faces: &'f [Face], t0: Instant) -> Stage<'f> {
    let places = side_by_side(faces.len());
    let actors = faces
        .iter()
        .zip(places)
        .enumerate()
        .map(|(k, (f, place))| {
            let mut engine = Engine::new(f, 10_000, SpeechOptions::default(), t0);
            engine.set_idle(IdleOptions {
                on: true,
                seed: 7 + k as u64,
                ..IdleOptions::default()
            });
            Actor {
                name: format!("f{k}"),
                place,
                engine,
                attend: Attend::Auto,
            }
        })
        .collect();
    Stage::new(actors).expect("a stage")
}

/// Collects replies, as lines.
#[derive(Debug, Clone, Default)]
struct Outbox(Arc<Mutex<Vec<String>>>);

impl ReplySink for Outbox {
    fn send(&self, reply: &Reply) {
        self.0.lock().expect("not poisoned").push(reply.to_string());
    }
}

impl Outbox {
    fn take(&self) -> Vec<String> {
        std::mem::take(&mut *self.0.lock().expect("not poisoned"))
    }
}

/// A stage of one face, with client `id` connected to `out`.
fn one_face<'f>(engine: Engine<'f>, id: ClientId, peer: &str, out: &Outbox) -> Stage<'f> {
    let mut s = Stage::single("face", engine);
    let hello = Input::Connected {
        id,
        peer: peer.into(),
        out: Box::new(out.clone()),
    };
    s.take(hello);
    s
}

fn line_of(id: ClientId, at: Instant, text: &str) -> Vec<Input> {
    Input::from_line(&mut Collector::new(), id, at, Line::Text(text.into()))
}

fn line(text: &str, t: Instant) -> Vec<Input> {
    Input::from_line(&mut Collector::new(), 1, t, Line::Text(text.into()))
}

#[test]
fn records_go_to_the_face_addressed_and_faces_are_listed() {
    let faces = [Face::default_face(), Face::default_face()];
    let t0 = Instant::now();
    let mut s = stage(&faces, t0);
    let out = Outbox::default();
    let view = View::default();
    let mut scene = Scene::default();
    let hello = Input::Connected {
        id: 1,
        peer: "test".into(),
        out: Box::new(out.clone()),
    };
    let mut inputs = vec![hello];
    for l in ["# Brl 100 0", "! face f1", "# Brl 30 0", "! face nobody"] {
        inputs.extend(line(l, t0));
    }
    s.tick(t0, inputs, view, &mut scene);
    let motor = |s: &Stage, k: usize| s.actors()[k].engine.motors().get(Motor::Brl);
    // What follows the switch goes to the other face in the same loop.
    assert_eq!((motor(&s, 0), motor(&s, 1)), (100.0, 30.0));
    let replies = out.take();
    assert_eq!(replies[0], "OK face f1");
    assert!(
        replies[1].starts_with("ERR col ") && replies[1].contains("the faces are f0, f1"),
        "{replies:?}"
    );
    let t1 = t0 + Duration::from_millis(10);
    s.tick(t1, line("? faces", t1), view, &mut scene);
    let replies = out.take();
    let faces: Vec<FaceInfo> = serde_json::from_str(&replies[0]).expect("JSON");
    assert_eq!(faces.len(), 2);
    assert!(faces[1].addressed && !faces[0].addressed);
    assert_eq!(faces[1].place, [0.5, 0.0, 0.5, 1.0]);
    // One scene of both, each in its half.
    assert_eq!(scene.faces().len(), 2);
    let xs = |r: std::ops::Range<usize>| {
        let ps = &scene.polygons[r];
        ps.iter()
            .flat_map(|p| scene.image(p).iter().map(|v| v.x))
            .fold((f32::MAX, f32::MIN), |(a, b), x| (a.min(x), b.max(x)))
    };
    let (left, right) = (xs(scene.faces()[0].clone()), xs(scene.faces()[1].clone()));
    assert!(left.1 <= 960.0 && right.0 >= 960.0, "{left:?} {right:?}");
}

#[test]
fn a_listener_turns_to_the_speaker_and_back() {
    let faces = [Face::default_face(), Face::default_face()];
    let t0 = Instant::now();
    let mut s = stage(&faces, t0);
    let (view, mut scene) = (View::default(), Scene::default());
    let out = Outbox::default();
    let mut inputs = vec![Input::Connected {
        id: 1,
        peer: "test".into(),
        out: Box::new(out.clone()),
    }];
    inputs.extend(line("! face f1", t0));
    inputs.extend(line("$ \"I have a few things to say to you all\"", t0));
    s.tick(t0, inputs, view, &mut scene);
    let mut turned = None;
    for k in 1..100 {
        let t = t0 + Duration::from_millis(10 * k);
        s.tick(t, [], view, &mut scene);
        let head = s.actors()[0].engine.motors().get(Motor::Hh);
        let eyes = s.actors()[0].engine.motors().get(Motor::Prh);
        if head < -5.0 && eyes < -5.0 && turned.is_none() {
            turned = Some(k * 10);
        }
    }
    let ms = turned.expect("the listener turned to its right");
    assert!(ms <= 500, "{ms} ms");
    assert!(
        s.actors()[1].engine.motors().get(Motor::Hh).abs() < 3.0,
        "the speaker does not turn"
    );
    eprintln!("the listener turned toward the speaker {ms} ms after speech started");
    // It keeps attending while the speaker speaks; `! attend off` is its own.
    s.tick(
        t0 + Duration::from_millis(1000),
        line("! attend off", t0),
        view,
        &mut scene,
    );
    let faces: Vec<FaceInfo> = {
        s.tick(
            t0 + Duration::from_millis(1010),
            line("? faces", t0),
            view,
            &mut scene,
        );
        let last = out.take().pop().expect("an answer");
        serde_json::from_str(&last).expect("JSON")
    };
    assert_eq!(faces[0].attending.as_deref(), Some("f1"));
    assert_eq!(faces[1].attend, "off");
}

#[test]
fn a_bml_block_goes_to_its_character_and_gaze_can_name_a_face() {
    let faces = [Face::default_face(), Face::default_face()];
    let t0 = Instant::now();
    let mut s = stage(&faces, t0);
    let (view, mut scene) = (View::default(), Scene::default());
    let out = Outbox::default();
    let mut inputs = vec![Input::Connected {
        id: 1,
        peer: "test".into(),
        out: Box::new(out.clone()),
    }];
    let ns = crate::protocol::bml::NS;
    inputs.extend(line(
        &format!("<bml xmlns=\"{ns}\" id=\"b\" characterId=\"f1\"><gaze id=\"g\" target=\"f0\" ready=\"0.1\" relax=\"2\"/></bml>"),
        t0,
    ));
    inputs.extend(line(
        &format!("<bml xmlns=\"{ns}\" id=\"c\" characterId=\"zed\"><wait id=\"w\"/></bml>"),
        t0,
    ));
    s.tick(t0, inputs, view, &mut scene);
    for k in 1..30 {
        s.tick(t0 + Duration::from_millis(10 * k), [], view, &mut scene);
    }
    let replies = out.take();
    assert!(
        replies
            .iter()
            .any(|l| l.contains("characterId &quot;zed&quot; is no face")),
        "{replies:?}"
    );
    assert!(
        replies.iter().all(|l| !l.contains("NO_SUCH_TARGET")),
        "{replies:?}"
    );
    // f1 (on the right) looks left, toward f0.
    assert!(s.actors()[1].engine.motors().get(Motor::Prh) > 10.0);
    assert!(s.actors()[0].engine.motors().get(Motor::Prh).abs() < 6.0);
}

/// A `characterId` no face has is a warning on one face too, and the
/// block runs on the face addressed.
#[test]
fn an_unknown_character_warns_on_a_stage_of_one() {
    let faces = [Face::default_face()];
    let t0 = Instant::now();
    let mut s = stage(&faces, t0);
    let (view, mut scene) = (View::default(), Scene::default());
    let out = Outbox::default();
    let mut inputs = vec![Input::Connected {
        id: 1,
        peer: "test".into(),
        out: Box::new(out.clone()),
    }];
    let ns = crate::protocol::bml::NS;
    inputs.extend(line(
        &format!("<bml xmlns=\"{ns}\" id=\"c\" characterId=\"Armandia\"><wait id=\"w\" end=\"0.05\"/></bml>"),
        t0,
    ));
    s.tick(t0, inputs, view, &mut scene);
    for k in 1..20 {
        s.tick(t0 + Duration::from_millis(10 * k), [], view, &mut scene);
    }
    let replies = out.take();
    assert!(
        replies
            .iter()
            .any(|l| l.contains("characterId &quot;Armandia&quot; is no face")),
        "{replies:?}"
    );
    assert!(
        replies.iter().any(|l| l.contains("id=\"c:end\"")),
        "it runs: {replies:?}"
    );
}

#[test]
fn a_stage_refuses_twins_and_overlaps() {
    let faces = [Face::default_face(), Face::default_face()];
    let t0 = Instant::now();
    let actor = |name: &str, place| Actor {
        name: name.into(),
        place,
        engine: Engine::new(&faces[0], 10_000, SpeechOptions::default(), t0),
        attend: Attend::Auto,
    };
    let p = side_by_side(2);
    let e = Stage::new(vec![actor("a", p[0]), actor("a", p[1])]).expect_err("twins");
    assert_eq!(e, StageError::Duplicate("a".into()));
    let e = Stage::new(vec![actor("a", p[0]), actor("b", Place::WHOLE)]).expect_err("overlap");
    assert_eq!(e, StageError::Overlap("a".into(), "b".into()));
}

/// A client's replies come in the order of its records, whichever face
/// or the stage itself answers them.
#[test]
fn replies_keep_the_order_of_the_records_across_faces() {
    let faces = [Face::default_face(), Face::default_face()];
    let t0 = Instant::now();
    let mut s = stage(&faces, t0);
    let out = Outbox::default();
    let (view, mut scene) = (View::default(), Scene::default());
    let mut inputs = vec![Input::Connected {
        id: 1,
        peer: "test".into(),
        out: Box::new(out.clone()),
    }];
    for l in [
        "! ack on",
        "? faces",
        "# Brl 50 0",
        "! face f1",
        "# Brl 20 0",
        "! face f0",
        "? motors",
    ] {
        inputs.extend(line(l, t0));
    }
    let mut replies = Vec::new();
    for k in 0..4 {
        let t = t0 + Duration::from_millis(10 * k);
        s.tick(t, std::mem::take(&mut inputs), view, &mut scene);
        replies.extend(out.take());
    }
    let kinds: Vec<&str> = replies
        .iter()
        .map(|r| {
            if r.starts_with('[') {
                "JSON"
            } else {
                r.as_str()
            }
        })
        .collect();
    // `! ack on` holds for the connection on every face: face f1 acks too.
    assert_eq!(
        kinds[..6],
        [
            "OK ack on",
            "JSON",
            "OK Brl 50 in 1 slice",
            "OK face f1",
            "OK Brl 20 in 1 slice",
            "OK face f0"
        ],
        "{replies:?}"
    );
    assert_eq!(replies.len(), 7, "{replies:?}");
    assert!(replies[6].starts_with("{\"face\"") && replies[6].contains("Brl"));
    // A client that leaves leaves nothing behind (its sink held, the
    // server would keep its slot).
    let t = t0 + Duration::from_millis(50);
    s.tick(t, [Input::Disconnected { id: 1 }], view, &mut scene);
    assert_eq!(s.clients(), 0);
}

#[test]
fn a_tick_applies_records_steps_and_poses() {
    let face = Face::default_face();
    let t0 = Instant::now();
    let loop_ = Duration::from_millis(10);
    let out = Outbox::default();
    let engine = Engine::new(&face, 10_000, SpeechOptions::default(), t0);
    let mut e = one_face(engine, 1, "127.0.0.1:9", &out);
    let mut scene = Scene::default();
    let view = View::default();
    let hello =
        line_of(1, t0, "! ack on")
            .into_iter()
            .chain(line_of(1, t0, "# Brl 100 30 # 99 1 0 0"));
    e.tick(t0, hello, view, &mut scene);
    assert_eq!(
        out.take(),
        [
            "OK ack on",
            "OK Brl 100 in 3 slices",
            "ERR col 16: unknown control point 99; control points are 1 to 17, and 18 to 22 on a face with a nose (18 to 20) or ears (21, 22)"
        ]
    );
    assert!(!scene.polygons.is_empty());
    e.frame_done(t0 + Duration::from_millis(4), Some(4.0));
    for k in 1..3 {
        let t = t0 + loop_ * k;
        assert_eq!(e.deadline(), t);
        e.tick(t, [], view, &mut scene);
        e.frame_done(t, None);
    }
    assert_eq!(e.lead().motors().get(Motor::Brl), 100.0);
    assert!(!e.busy());
    e.tick(t0 + loop_ * 3, line_of(1, t0, "? stats"), view, &mut scene);
    let Some(Answer::Stats(s)) = Answer::parse(&out.take()[0]) else {
        panic!("a stats line");
    };
    assert_eq!((s.frame, s.records, s.errors, s.late), (3, 3, 1, 0));
    assert_eq!(s.latency_ms.p50, Some(4.0));
    assert_eq!((s.clients, s.peers), (1, vec!["127.0.0.1:9".to_string()]));
}

#[test]
fn the_speech_queue_holds_sixteen() {
    let face = Face::default_face();
    let t0 = Instant::now();
    let out = Outbox::default();
    let engine = Engine::new(&face, 10_000, SpeechOptions::default(), t0);
    let mut e = one_face(engine, 1, "x", &out);
    let mut scene = Scene::default();
    let mut inputs = line_of(1, t0, "$ a long first sentence to say");
    for k in 0..17 {
        inputs.extend(line_of(1, t0, &format!("$+ and then {k}")));
    }
    e.tick(t0, inputs, View::default(), &mut scene);
    let replies = out.take();
    assert_eq!(replies.len(), 1, "only the 17th is refused: {replies:?}");
    assert!(
        replies[0].starts_with("ERR col 1: speech queue full"),
        "{replies:?}"
    );
    assert_eq!(e.lead().state().speech.queued, crate::speech::QUEUE);
}

/// Random records from several clients over several faces: each client's
/// replies come in the order of its records, each from the face it
/// addressed when it sent the record.
#[test]
fn every_clients_replies_keep_its_order_over_random_records() {
    use rand::rngs::SmallRng;
    use rand::{Rng, SeedableRng};
    let faces = [
        Face::default_face(),
        Face::default_face(),
        Face::default_face(),
    ];
    for seed in 0..20 {
        let mut rng = SmallRng::seed_from_u64(seed);
        let t0 = Instant::now();
        let mut s = stage(&faces, t0);
        let (view, mut scene) = (View::default(), Scene::default());
        let outs: Vec<Outbox> = (0..4).map(|_| Outbox::default()).collect();
        // What each client should be told, in order, and the face it
        // addresses as it sends.
        let mut expected: Vec<Vec<String>> = vec![vec!["OK ack on".into()]; outs.len()];
        let mut addressed = vec![0usize; outs.len()];
        let mut inputs: Vec<Input> = Vec::new();
        for (id, out) in outs.iter().enumerate() {
            inputs.push(Input::Connected {
                id: id as ClientId,
                peer: format!("client {id}"),
                out: Box::new(out.clone()),
            });
            inputs.extend(line_of(id as ClientId, t0, "! ack on"));
        }
        for k in 0..40u64 {
            let t = t0 + Duration::from_millis(10 * k);
            for _ in 0..rng.random_range(0..10) {
                let c = rng.random_range(0..outs.len());
                let (text, reply) = match rng.random_range(0..5) {
                    0 => {
                        let v = rng.random_range(0..=100);
                        (format!("# Brl {v} 0"), format!("OK Brl {v} in 1 slice"))
                    }
                    1 => {
                        let f = rng.random_range(0..faces.len());
                        addressed[c] = f;
                        (format!("! face f{f}"), format!("OK face f{f}"))
                    }
                    2 => ("! face nobody".into(), "ERR col 1: no face".into()),
                    3 => ("? faces".into(), format!("addressed f{}", addressed[c])),
                    _ => ("@ happy 50 0".into(), "OK @ happy 50 in 1 slice".into()),
                };
                inputs.extend(line_of(c as ClientId, t, &text));
                expected[c].push(reply);
            }
            s.tick(t, std::mem::take(&mut inputs), view, &mut scene);
            s.frame_done(t, None);
        }
        for (c, out) in outs.iter().enumerate() {
            let got: Vec<String> = out
                .take()
                .into_iter()
                .map(|r| match Answer::parse(&r) {
                    Some(Answer::Faces(f)) => {
                        let k = f.iter().position(|x| x.addressed).unwrap_or(9);
                        format!("addressed f{k}")
                    }
                    _ if r.starts_with("ERR col 1: no face") => "ERR col 1: no face".into(),
                    _ => r,
                })
                .collect();
            assert_eq!(got, expected[c], "seed {seed}, client {c}");
        }
    }
}
