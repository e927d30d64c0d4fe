use super::*;
use crate::protocol::{MotorRecord, Record, SpeechRecord};
use crate::scheduler::Ease;

#[test]
fn a_loop_that_overruns_is_counted_late() {
    let face = Face::default_face();
    let t0 = Instant::now();
    let mut e = Engine::new(&face, 10_000, SpeechOptions::default(), t0);
    let mut scene = Scene::default();
    e.tick(t0, [], View::default(), &mut scene);
    e.frame_done(t0 + Duration::from_millis(15), None);
    assert_eq!(e.late(), 1);
    assert_eq!(e.state().late, 1);
}

#[test]
fn speech_moves_the_mouth_through_the_scheduler() {
    let face = Face::default_face();
    let t0 = Instant::now();
    let mut e = Engine::new(&face, 10_000, SpeechOptions::default(), t0);
    let mut scene = Scene::default();
    let say = FaceInput::Records {
        at: t0,
        records: vec![Record::Speech(SpeechRecord {
            text: "hello".into(),
            queue: false,
        })],
    };
    let mut opened = false;
    let mut inputs = vec![say];
    for k in 0..100 {
        let t = t0 + Duration::from_millis(10 * k);
        let tick = e.tick(t, inputs.drain(..), View::default(), &mut scene);
        // No synthesizer: nothing for a port.
        assert!(tick.said.is_empty());
        // Toward the face's open end of Mb (0 on this face), past rest.
        let mouth = crate::speech::plan::Mouth::of(&face);
        let toward_open =
            (e.motors().get(Motor::Mb) - mouth.rest) * (mouth.open - mouth.rest).signum();
        opened |= toward_open > 1.0;
        e.frame_done(t, None);
    }
    assert!(opened, "the mouth opened");
    assert!(!e.busy(), "and speech ended within a second");
}

fn say(at: Instant, text: &str) -> FaceInput {
    FaceInput::Records {
        at,
        records: vec![Record::Speech(SpeechRecord {
            text: text.into(),
            queue: false,
        })],
    }
}

fn motor(at: Instant, motor: Motor, position: f32) -> FaceInput {
    FaceInput::Records {
        at,
        records: vec![Record::Motor(MotorRecord {
            motor,
            position,
            duration_ms: 0.0,
            ease: Ease::Linear,
        })],
    }
}

#[test]
fn speech_rides_on_the_clients_mouth_and_gives_it_back() {
    let face = Face::default_face();
    let t0 = Instant::now();
    let mut e = Engine::new(&face, 10_000, SpeechOptions::default(), t0);
    let mut scene = Scene::default();
    // A smile the client set, then speech on top of it.
    let smile = [
        motor(t0, Motor::Mrv, 100.0),
        motor(t0, Motor::Mlv, 100.0),
        motor(t0, Motor::Mb, 30.0),
    ];
    e.tick(t0, smile, View::default(), &mut scene);
    e.frame_done(t0, None);
    let mut inputs = vec![say(t0, "hello world, oh no")];
    let (mut moved, mut smiled) = (false, true);
    for k in 1..400 {
        let t = t0 + Duration::from_millis(10 * k);
        if k == 40 {
            // The client moves the mouth during speech: the base changes
            // and speech goes on on top of it.
            inputs.push(motor(t, Motor::Mb, 50.0));
        }
        e.tick(t, inputs.drain(..), View::default(), &mut scene);
        e.frame_done(t, None);
        let m = e.motors();
        moved |= !e.layers(Motor::Mb).is_empty();
        smiled &= m.get(Motor::Mrv) == 100.0 && m.get(Motor::Mlv) == 100.0;
    }
    assert!(moved, "speech moved the mouth");
    assert!(smiled, "and the smile stayed");
    assert!(!e.busy(), "speech ended");
    let m = e.motors();
    // Exactly where the client last put it.
    assert_eq!(m.get(Motor::Mb), 50.0);
    assert_eq!(m.get(Motor::Mrh), face.rest().get(Motor::Mrh));
    assert!(e.layers(Motor::Mb).is_empty() && e.layers(Motor::Mrh).is_empty());
}

#[test]
fn an_opening_waits_for_no_close_in_the_same_loop() {
    let m = |offset, opens| Move {
        motor: Motor::Mb,
        offset,
        duration_ms: 50.0,
        opens,
    };
    let mut deferred = Vec::new();
    let mut due = vec![m(-20.0, true), m(-5.0, false)];
    assert_eq!(mouth_moves(&mut due, &mut deferred), vec![m(-20.0, true)]);
    assert_eq!(deferred, vec![m(-5.0, false)]);
    // Next loop the held close comes first; a newer opening replaces it.
    let mut due: Vec<Move> = deferred.drain(..).chain([m(-30.0, true)]).collect();
    assert_eq!(mouth_moves(&mut due, &mut deferred), vec![m(-30.0, true)]);
    assert!(deferred.is_empty());
    // Alone, a close is applied.
    let mut due = vec![m(-5.0, false)];
    assert_eq!(mouth_moves(&mut due, &mut deferred), vec![m(-5.0, false)]);
}

#[test]
fn every_syllable_shows_at_the_papers_loop_time_and_fast_speech() {
    let face = Face::default_face();
    let options = SpeechOptions {
        rate_wpm: 400,
        ..SpeechOptions::default()
    };
    let text = "hello, we do it today";
    let mouth = crate::speech::plan::Mouth::of(&face);
    let plan = crate::speech::plan::plan(text, 400, &mouth);
    // Each viseme's move, as the speaker plans them at this loop time:
    // when it falls due, and the offset it gives Mb.
    let moves = crate::speech::plan::visemes(&plan, &mouth, 100.0).moves;
    let openings: Vec<(f64, f32)> = moves
        .iter()
        .filter(|m| m.opens && m.motor == Motor::Mb)
        .map(|m| (m.at_ms, m.target - mouth.rest_of(Motor::Mb)))
        .collect();
    let t0 = Instant::now();
    let mut e = Engine::new(&face, 100_000, options, t0);
    let mut scene = Scene::default();
    let mut inputs = vec![say(t0, text)];
    let mut frames = Vec::new();
    for k in 0..100 {
        let t = t0 + Duration::from_millis(100 * k);
        e.tick(t, inputs.drain(..), View::default(), &mut scene);
        e.frame_done(t, None);
        frames.push(e.layers(Motor::Mb).first().map(|l| l.1).unwrap_or(0.0));
    }
    assert!(
        plan.syllables_per_second > 7.0,
        "fast: {}",
        plan.syllables_per_second
    );
    assert!(openings.len() >= 7, "{openings:?}");
    // Visemes last at least a loop (the speaker makes them so), so each
    // falls due in a loop of its own, and is drawn in that loop's frame.
    for (at_ms, offset) in &openings {
        let k = (at_ms / 100.0).ceil() as usize;
        assert_eq!(
            frames[k], *offset,
            "the viseme at {at_ms} ms shows in frame {k}: {frames:?}"
        );
    }
}

/// Random audio-voice traffic from three clients (clips, streams and
/// their samples, marks and ends, `! stop`, `$`) mixed with random
/// messages from the audio voice (cues, words, starts, ends, cuts, the
/// clock): the engine never panics, every refusal points into its record,
/// and once everything is stopped the face falls quiet.
#[test]
fn random_audio_traffic_never_panics_and_ends_quiet() {
    use crate::protocol::audio::{Format, Sample};
    use crate::protocol::{AudioRecord, Setting};
    use crate::speech::FromPort;
    use crate::speech::viseme::{Cue, Viseme};
    let face = Face::default_face();
    let t0 = Instant::now();
    let options = SpeechOptions {
        clips: true,
        ..SpeechOptions::default()
    };
    let mut e = Engine::new(&face, 10_000, options, t0);
    let mut scene = Scene::default();
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move |n: u64| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed % n.max(1)
    };
    let visemes = [
        Viseme::A,
        Viseme::B,
        Viseme::C,
        Viseme::D,
        Viseme::E,
        Viseme::F,
        Viseme::X,
    ];
    let format = Format {
        rate: 16_000,
        channels: 1,
        sample: Sample::S16,
    };
    let mut t = t0;
    for _ in 0..5_000 {
        t += Duration::from_millis(10);
        let record = |r: Record, k: u64| FaceInput::Record {
            from: Some(1 + k % 3),
            at: t,
            col: 1,
            record: Ok(r),
        };
        let k = next(3);
        let input = match next(12) {
            0 => record(
                Record::Audio(AudioRecord::Play {
                    clip: "a.wav".into(),
                    text: (next(2) == 0).then(|| "hello there".into()),
                    queue: next(2) == 0,
                }),
                k,
            ),
            1 => record(Record::Audio(AudioRecord::Open { format, text: None }), k),
            2 => {
                let bytes = (0..next(64)).map(|_| next(256) as u8).collect();
                record(Record::Audio(AudioRecord::Chunk(bytes)), k)
            }
            3 => {
                let mark = [
                    "{\"time\":5,\"type\":\"word\",\"value\":\"hi\"}",
                    "{\"time\":-1}",
                    "x",
                ];
                record(
                    Record::Audio(AudioRecord::Mark(mark[next(3) as usize].into())),
                    k,
                )
            }
            4 => record(Record::Audio(AudioRecord::End), k),
            5 => record(Record::Set(Setting::Stop), k),
            6 => record(
                Record::Speech(SpeechRecord {
                    text: "one two".into(),
                    queue: next(2) == 0,
                }),
                k,
            ),
            7 => {
                let at = next(3000) as f64;
                let cues = (0..next(4))
                    .map(|i| Cue {
                        at_ms: at + i as f64 * 30.0,
                        end_ms: at + i as f64 * 30.0 + 30.0,
                        viseme: visemes[next(visemes.len() as u64) as usize],
                    })
                    .collect();
                let words = (0..next(3))
                    .map(|i| (at + i as f64 * 100.0, "w".to_string()))
                    .collect();
                let start = (next(3) == 0).then_some(t);
                FaceInput::Port(FromPort::Heard { cues, words, start })
            }
            8 => FaceInput::Port(FromPort::AudioEnded {
                end_ms: next(4000) as f64,
                cut: (next(2) == 0).then(|| "it stopped".into()),
            }),
            9 => FaceInput::Port(FromPort::Played {
                ms: next(4000) as f64,
                at: t,
            }),
            10 => FaceInput::Port(FromPort::AudioWarn("over".into())),
            _ => FaceInput::Records {
                at: t,
                records: Vec::new(),
            },
        };
        let tick = e.tick(t, [input], View::default(), &mut scene);
        for r in &tick.replies {
            if let Reply::Err { col, .. } = &r.reply {
                assert_eq!(*col, Some(1), "{:?}", r.reply);
            }
        }
        e.frame_done(t, None);
    }
    // Everything stops; what is left ends within the audio voice's wait.
    let stop = FaceInput::Records {
        at: t,
        records: vec![Record::Set(Setting::Stop)],
    };
    e.tick(t, [stop], View::default(), &mut scene);
    for _ in 0..10 {
        t += Duration::from_millis(10);
        e.tick(t, [], View::default(), &mut scene);
        e.frame_done(t, None);
    }
    assert!(!e.speaking(), "quiet after ! stop");
}

/// The cat of `faces/`, with a nose and ears.
fn cat() -> Face {
    crate::face::tfo::parse(include_str!("../../../../faces/cat.tfo"), "faces/cat.tfo")
        .unwrap_or_else(|e| panic!("{e}"))
}

/// `n` loops of 16.667 ms after `t0`, with nothing sent.
fn loops(e: &mut Engine, t0: Instant, n: u64) {
    for k in 1..=n {
        replies_to(e, t0 + Duration::from_micros(16_667 * k), "");
    }
}

/// Each line's replies, as a client reads them.
fn replies_to(e: &mut Engine, t: Instant, line: &str) -> Vec<String> {
    let inputs: Vec<FaceInput> = crate::protocol::parse_line(line)
        .into_iter()
        .map(|r| FaceInput::Record {
            from: Some(1),
            at: t,
            col: 1,
            record: r.map_err(|e| Reply::Err {
                col: Some(e.col),
                message: e.message,
            }),
        })
        .collect();
    let mut scene = Scene::default();
    let tick = e.tick(t, inputs, View::default(), &mut scene);
    e.frame_done(t, None);
    tick.replies
        .into_iter()
        .filter(|a| a.to == To::Client(1))
        .map(|a| a.reply.to_string())
        .collect()
}

#[test]
fn the_nose_and_ears_are_motors_of_a_face_that_has_them_only() {
    let t0 = Instant::now();
    let plain = Face::default_face();
    let mut e = Engine::new(&plain, 16_667, SpeechOptions::default(), t0);
    let motors = replies_to(&mut e, t0, "? motors").join("\n");
    assert!(
        motors.contains("\"Hv\"") && !motors.contains("\"Nt\""),
        "{motors}"
    );
    let refused = replies_to(&mut e, t0, "# Nt 50 100").join("\n");
    assert!(
        refused.starts_with("ERR col 1: motor Nt (nose tip) moves the nose and this face has none"),
        "{refused}"
    );
    // The same by number: control point 18, vertical.
    let refused = replies_to(&mut e, t0, "#18 1 50 100").join("\n");
    assert!(refused.contains("this face has none"), "{refused}");
    let cat = cat();
    let mut e = Engine::new(&cat, 16_667, SpeechOptions::default(), t0);
    let motors = replies_to(&mut e, t0, "? motors").join("\n");
    for code in [
        "Nt", "Nrh", "Nrv", "Nlh", "Nlv", "Earh", "Earv", "Ealh", "Ealv",
    ] {
        assert!(
            motors.contains(&format!("\"{code}\"")),
            "{code} in {motors}"
        );
    }
    assert!(replies_to(&mut e, t0, "# Earv 0 100").is_empty(), "taken");
    loops(&mut e, t0, 12);
    assert_eq!(e.motors().get(Motor::Earv), 0.0);
}

#[test]
fn anger_lays_a_cats_ears_back_through_expressions_and_bml() {
    let cat = cat();
    let t0 = Instant::now();
    let rest = cat.rest();
    let mut e = Engine::new(&cat, 16_667, SpeechOptions::default(), t0);
    replies_to(&mut e, t0, "@ angry 100 100");
    loops(&mut e, t0, 18);
    assert!(e.motors().get(Motor::Earv) < rest.get(Motor::Earv) - 20.0);
    assert!(e.motors().get(Motor::Ealv) < rest.get(Motor::Ealv) - 20.0);
    // BML's lexeme for the nose, on a face with one.
    let mut e = Engine::new(&cat, 16_667, SpeechOptions::default(), t0);
    let bml = r#"<bml id="b1" xmlns="http://www.bml-initiative.org/bml/bml-1.0"><faceLexeme id="f" lexeme="WRINKLE_NOSE" amount="1" start="0" end="1"/></bml>"#;
    let doc = Record::Bml(Box::new(crate::protocol::bml::parse(bml)));
    let mut scene = Scene::default();
    let input = FaceInput::Records {
        at: t0,
        records: vec![doc],
    };
    e.tick(t0, [input], View::default(), &mut scene);
    e.frame_done(t0, None);
    let mut t = t0;
    let mut highest = rest.get(Motor::Nt);
    for _ in 0..40 {
        t += Duration::from_micros(16_667);
        replies_to(&mut e, t, "");
        highest = highest.max(e.motors().get(Motor::Nt));
    }
    assert!(
        highest > rest.get(Motor::Nt) + 20.0,
        "the nose wrinkled: {highest}"
    );
}

#[test]
fn idle_life_twitches_a_cats_ears_and_leaves_other_faces_alone() {
    let t0 = Instant::now();
    let run = |face: &Face, liveliness: f32| {
        let mut e = Engine::new(face, 16_667, SpeechOptions::default(), t0);
        e.set_idle(IdleOptions {
            on: true,
            liveliness,
            ..IdleOptions::default()
        });
        let mut scene = Scene::default();
        let mut moved = 0.0f32;
        for k in 0..3600u64 {
            let t = t0 + Duration::from_micros(16_667 * k);
            e.tick(t, [], View::default(), &mut scene);
            e.frame_done(t, None);
            let m = e.motors();
            moved = moved.max((m.get(Motor::Earh) - face.rest().get(Motor::Earh)).abs());
            moved = moved.max((m.get(Motor::Ealh) - face.rest().get(Motor::Ealh)).abs());
        }
        (e.idle.twitches(), moved)
    };
    let cat = cat();
    let (twitches, moved) = run(&cat, 50.0);
    // A minute at the mean of one in 7 s.
    assert!((4..=14).contains(&twitches), "{twitches} twitches a minute");
    assert!(moved > 10.0, "an ear flicked out {moved} %");
    assert_eq!(run(&cat, 0.0), (0, 0.0), "off at liveliness 0");
    assert_eq!(
        run(&Face::default_face(), 50.0).0,
        0,
        "no ears, no twitches"
    );
}
