//! The face's one voice and AsapRealizer's sequencing, against a voice
//! that says each word 0.3 s after the last (as [`Even`] estimates) and
//! cuts what it is saying when told to say something else.

use super::*;

/// The simulated voice: what it is saying and what it has said.
#[derive(Default)]
struct Fake {
    next: u64,
    /// Utterance, its start, its words, how many told.
    current: Option<(u64, f64, Vec<String>, usize)>,
    /// For each utterance: its block id and speech id, and the words
    /// reached (1-based count).
    said: HashMap<u64, (String, String, usize)>,
    /// Seconds between words (the estimate's 0.3 unless changed).
    word_s: Option<f64>,
}

impl Fake {
    fn gap(&self) -> f64 {
        self.word_s.unwrap_or(0.3)
    }

    /// Tells the realizer what the voice reached by `t`.
    fn hear(&mut self, r: &mut Realizer, t: f64) {
        let gap = self.gap();
        let Some((u, t0, words, told)) = self.current.as_mut() else {
            return;
        };
        while *told < words.len() && *t0 + gap * *told as f64 <= t + 1e-9 {
            let at = *t0 + gap * *told as f64;
            *told += 1;
            r.heard(
                *u,
                at,
                &SpeechEvent::Word(*told as u32, words[*told - 1].clone()),
            );
            if let Some(s) = self.said.get_mut(u) {
                s.2 = *told;
            }
        }
        let end = *t0 + gap * words.len() as f64;
        if t + 1e-9 >= end {
            r.heard(*u, end, &SpeechEvent::Ended(words.join(" ")));
            self.current = None;
        }
    }

    /// Stops what is being said at `t`, as a stop or a newer speech does.
    fn cut(&mut self, r: &mut Realizer, t: f64, why: &str) {
        if let Some((u, _, words, _)) = self.current.take() {
            r.heard(u, t, &SpeechEvent::Stopped(why.into()));
            r.heard(u, t, &SpeechEvent::Ended(words.join(" ")));
        }
    }

    /// Does what the realizer asked this loop.
    fn obey(&mut self, run: &mut Run) {
        let t = run.t;
        for (_, act) in std::mem::take(&mut run.acts) {
            match act {
                Act::Say {
                    text,
                    block,
                    behaviour,
                    ..
                } => {
                    self.cut(&mut run.r, t, "another speech cut in");
                    self.next += 1;
                    let u = self.next;
                    run.r.said(block, behaviour, u);
                    let words: Vec<String> = text.split_whitespace().map(str::to_string).collect();
                    let r = run.r.running.iter().find(|r| r.serial == block);
                    let (b, s) = r.map_or((String::new(), String::new()), |r| {
                        let s = &r.ready.block.behaviours[behaviour].id;
                        (r.id().to_string(), s.clone())
                    });
                    self.said.insert(u, (b, s, 0));
                    self.current = Some((u, t, words, 0));
                }
                Act::Hush => self.cut(&mut run.r, t, "stopped"),
                Act::Face { .. } => {}
            }
        }
    }
}

impl Run {
    /// Loops to `until`, the fake voice saying what it is told.
    fn speak(&mut self, v: &mut Fake, until: f64) {
        while self.t < until - 1e-9 {
            self.t += LOOP_S;
            v.hear(&mut self.r, self.t);
            let world = World {
                face: &self.face,
                voice: &Even,
                viewer: (0.0, 0.0),
            };
            self.r.tick(self.t, world);
            self.collect();
            v.obey(self);
        }
    }

    /// When block `id` started or ended (`which`: "start" or "end"), on
    /// the clock.
    fn block_at(&self, id: &str, which: &str) -> Option<f64> {
        let want = format!("{id}:{which}");
        self.lines.iter().find_map(|f| match f {
            Feedback::Block { id, global, .. } if *id == want => Some(*global),
            _ => None,
        })
    }

    fn global(&self, id: &str) -> Option<f64> {
        self.lines.iter().find_map(|f| match f {
            Feedback::Sync { id: i, global, .. } if i == id => Some(*global),
            _ => None,
        })
    }

    fn reported(&self, prefix: &str) -> Vec<String> {
        self.lines
            .iter()
            .filter_map(|f| match f {
                Feedback::Sync { id, .. } if id.starts_with(prefix) => Some(id.clone()),
                _ => None,
            })
            .collect()
    }

    fn warned(&self, id: &str) -> Vec<String> {
        self.lines
            .iter()
            .filter_map(|f| match f {
                Feedback::Warning(w) if w.id == id => Some(w.text.clone()),
                _ => None,
            })
            .collect()
    }

    /// The predicted global time of `behaviour:sync` in block `block`'s
    /// latest prediction.
    fn predicted(&self, block: &str, behaviour: &str, sync: &str) -> f64 {
        self.lines
            .iter()
            .rev()
            .find_map(|f| match f {
                Feedback::Prediction {
                    block: b,
                    behaviours,
                    ..
                } if b == block => behaviours
                    .iter()
                    .find(|p| p.id == behaviour)?
                    .syncs
                    .iter()
                    .find(|(n, _)| n == sync)
                    .map(|x| x.1),
                _ => None,
            })
            .unwrap_or_else(|| panic!("no prediction of {block}:{behaviour}:{sync}"))
    }
}

const BMLA: &str = r#"xmlns:bmla="http://www.asap-project.org/bmla""#;

fn within_a_loop(got: f64, want: f64, what: &str) {
    assert!(
        (got - want).abs() <= LOOP_S + 1e-9,
        "{what}: {got:.3} s, not {want:.3} s"
    );
}

#[test]
fn a_merged_speech_waits_for_the_one_being_said_and_its_prediction_says_so() {
    let (mut run, mut v) = (Run::new(), Fake::default());
    run.send(&bml(
        "A",
        "",
        r#"<speech id="s"><text>one two three four <sync id="s1"/>five six</text></speech>
           <head id="n" lexeme="NOD" start="s:s1"/>"#,
    ));
    run.speak(&mut v, 1.0);
    run.send(&bml(
        "B",
        "",
        r#"<speech id="s"><text>hi there</text></speech>"#,
    ));
    // B's speech is predicted after A's (A ends 1.8 s after it started).
    let a0 = run.global("A:s:start").unwrap();
    within_a_loop(
        run.predicted("B", "s", "start"),
        a0 + 1.8,
        "B's predicted start",
    );
    run.speak(&mut v, 5.0);
    within_a_loop(
        run.global("A:s:s1").unwrap(),
        a0 + 1.2,
        "A's s1 where it was said",
    );
    within_a_loop(run.global("A:n:start").unwrap(), a0 + 1.2, "the nod on s1");
    within_a_loop(run.global("A:s:end").unwrap(), a0 + 1.8, "A said whole");
    let b0 = run.global("B:s:start").unwrap();
    within_a_loop(b0, a0 + 1.8, "B's speech after A's");
    // A ends when its nod (from s1) does.
    let nod_end = run.global("A:n:end").unwrap();
    within_a_loop(run.block_at("A", "end").unwrap(), nod_end, "A's end");
    assert!(run.warnings().is_empty(), "{:?}", run.warnings());
}

#[test]
fn a_required_speech_that_would_overlap_where_it_is_given_is_refused() {
    let (mut run, mut v) = (Run::new(), Fake::default());
    run.send(&bml(
        "A",
        "",
        r#"<speech id="s"><text>one two three four</text></speech>"#,
    ));
    run.speak(&mut v, 0.2);
    run.send(&bml(
        "B",
        "",
        r#"<required><speech id="s" start="0.1"><text>hi</text></speech></required>"#,
    ));
    let why = run.warned("B:s").join(" ");
    assert!(why.contains("one voice"), "{why}");
    assert!(run.block_at("B", "start").is_none());
    // Not required: it runs after A's, and says it was moved.
    run.send(&bml(
        "C",
        "",
        r#"<speech id="s" start="0.1"><text>hi</text></speech>"#,
    ));
    assert!(
        run.warned("C:s")
            .join(" ")
            .contains("starts after that one")
    );
    run.speak(&mut v, 3.0);
    let a_end = run.global("A:s:end").unwrap();
    within_a_loop(run.global("C:s:start").unwrap(), a_end, "C after A");
}

#[test]
fn two_speeches_in_one_block_do_not_overlap() {
    let (mut run, mut v) = (Run::new(), Fake::default());
    run.send(&bml(
        "A",
        "",
        r#"<speech id="s1"><text>one two three</text></speech>
           <speech id="s2"><text>four five</text></speech>"#,
    ));
    within_a_loop(
        run.predicted("A", "s2", "start"),
        0.9,
        "s2 predicted after s1",
    );
    run.speak(&mut v, 3.0);
    within_a_loop(run.global("A:s2:start").unwrap(), 0.9, "s2 after s1");
    within_a_loop(run.global("A:s2:end").unwrap(), 1.5, "s2 whole");
    within_a_loop(run.block_at("A", "end").unwrap(), 1.5, "the block's end");
}

#[test]
fn append_after_chunk_after_and_prepend_before_keep_their_order() {
    let (mut run, mut v) = (Run::new(), Fake::default());
    run.send(&bml("A", "", r#"<wait id="w" end="1"/>"#));
    run.send(&bml(
        "B",
        "composition=\"APPEND-AFTER(A)\"",
        r#"<wait id="w" end="0.5"/>"#,
    ));
    run.send(&bml(
        "C",
        BMLA,
        r#"<faceLexeme id="f" lexeme="RAISE_BROWS" start="0" relax="0.8" end="1.4"/>"#,
    ));
    run.send(&bml(
        "D",
        &format!(r#"{BMLA} bmla:chunkAfter="C""#),
        r#"<wait id="w" end="0.2"/>"#,
    ));
    run.send(&bml(
        "X",
        &format!(r#"{BMLA} bmla:appendAfter="A""#),
        r#"<wait id="w" end="0.1"/>"#,
    ));
    run.send(&bml(
        "Y",
        &format!(r#"{BMLA} bmla:prependBefore="X""#),
        r#"<wait id="w" end="1.5"/>"#,
    ));
    run.speak(&mut v, 4.0);
    within_a_loop(run.block_at("B", "start").unwrap(), 1.0, "B after A");
    within_a_loop(run.block_at("D", "start").unwrap(), 0.8, "D at C's relax");
    within_a_loop(run.block_at("Y", "start").unwrap(), 0.0, "Y at once");
    within_a_loop(run.block_at("X", "start").unwrap(), 1.5, "X after A and Y");
    assert!(run.warnings().is_empty(), "{:?}", run.warnings());
}

#[test]
fn preplanned_blocks_start_when_activated() {
    let (mut run, mut v) = (Run::new(), Fake::default());
    run.send(&bml(
        "P",
        &format!(r#"{BMLA} bmla:preplan="true""#),
        r#"<wait id="w" end="0.5"/>"#,
    ));
    run.send(&bml(
        "R",
        &format!(r#"{BMLA} bmla:preplan="true""#),
        r#"<wait id="w" end="0.5"/>"#,
    ));
    run.speak(&mut v, 2.0);
    assert!(run.block_at("P", "start").is_none(), "preplanned waits");
    assert_eq!(run.r.blocks(), vec!["P", "R"]);
    run.send(&bml(
        "Q",
        BMLA,
        r#"<bmla:activate id="a" target="P" start="0.3"/>"#,
    ));
    run.send(&bml(
        "S",
        &format!(r#"{BMLA} bmla:onStart="R""#),
        r#"<wait id="w" end="0.1"/>"#,
    ));
    run.speak(&mut v, 4.0);
    within_a_loop(
        run.block_at("P", "start").unwrap(),
        2.3,
        "P at its activation",
    );
    within_a_loop(run.block_at("R", "start").unwrap(), 2.0, "R with S");
    within_a_loop(run.block_at("P", "end").unwrap(), 2.8, "P runs whole");
    // Activating what is not waiting says so.
    run.send(&bml(
        "T",
        BMLA,
        r#"<bmla:activate id="a" target="nobody"/>"#,
    ));
    run.speak(&mut v, 4.1);
    assert!(run.warned("T:a").join(" ").contains("no preplanned block"));
}

#[test]
fn an_interrupt_ends_its_target_and_never_reports_what_it_did_not_reach() {
    let (mut run, mut v) = (Run::new(), Fake::default());
    run.send(&bml(
        "A",
        "",
        r#"<speech id="s"><text>one two three four five <sync id="s1"/>six</text></speech>
           <head id="n" lexeme="NOD" start="s:s1"/>"#,
    ));
    run.send(&bml(
        "B",
        BMLA,
        r#"<bmla:interrupt id="i" target="A" start="0.5"/>"#,
    ));
    run.speak(&mut v, 3.0);
    within_a_loop(
        run.block_at("A", "end").unwrap(),
        0.5,
        "A ends at the interrupt",
    );
    assert_eq!(
        run.reported("A:"),
        vec!["A:s:start"],
        "nothing after the cut"
    );
    assert!(run.acts.is_empty());
    let why = run.warned("A").join(" ");
    assert!(
        why.contains("interrupted by B:i") && why.contains("n"),
        "{why}"
    );
    // Only some behaviours: the gaze stops, the face runs on.
    run.send(&bml(
        "C",
        "",
        r#"<gaze id="g" target="viewer" end="2"/><faceLexeme id="f" lexeme="RAISE_BROWS" end="2"/>"#,
    ));
    let c0 = run.t;
    run.send(&bml(
        "D",
        BMLA,
        r#"<bmla:interrupt id="i" target="C" include="g" start="0.5"/>"#,
    ));
    run.speak(&mut v, c0 + 3.0);
    let gaze = run.reported("C:g:");
    assert!(!gaze.contains(&"C:g:end".to_string()), "{gaze:?}");
    within_a_loop(
        run.global("C:f:end").unwrap(),
        c0 + 2.0,
        "the face runs whole",
    );
    // The block attribute interrupts as its block starts.
    run.send(&bml("E", "", r#"<wait id="w" end="5"/>"#));
    let e0 = run.t;
    run.send(&bml(
        "F",
        &format!(r#"{BMLA} bmla:interrupt="E""#),
        r#"<wait id="w" end="0.1"/>"#,
    ));
    run.speak(&mut v, e0 + 0.5);
    within_a_loop(run.block_at("E", "end").unwrap(), e0, "E ends as F starts");
    assert!(!run.reported("E:").contains(&"E:w:end".to_string()));
}

#[test]
fn a_parameter_change_retunes_a_running_head_and_face() {
    let (mut run, mut v) = (Run::new(), Fake::default());
    run.send(&bml(
        "A",
        "",
        r#"<head id="h" lexeme="SHAKE" repetition="8" amount="1"/>
           <faceLexeme id="f" lexeme="RAISE_BROWS" amount="1" start="0" end="3"/>"#,
    ));
    run.send(&bml(
        "B",
        BMLA,
        r#"<bmla:parametervaluechange id="p" target="A:h" paramId="amount" start="0.5" end="1">
             <bmla:trajectory type="linear" initialValue="1" targetValue="0"/></bmla:parametervaluechange>
           <bmla:parametervaluechange id="q" target="A:f" paramId="amount" start="0.5" end="1">
             <bmla:trajectory type="linear" targetValue="0.2"/></bmla:parametervaluechange>
           <bmla:parametervaluechange id="r" target="A:h" paramId="volume" start="0.5">
             <bmla:trajectory type="linear" targetValue="0.2"/></bmla:parametervaluechange>"#,
    ));
    run.speak(&mut v, 0.75);
    let m = run
        .r
        .motions
        .iter()
        .find(|m| matches!(m.kind, motion::Kind::Head { .. }));
    let amount = m.unwrap().amount(run.t);
    assert!((amount - 0.5).abs() < 0.05, "half way: {amount}");
    run.speak(&mut v, 1.2);
    let m = run
        .r
        .motions
        .iter()
        .find(|m| matches!(m.kind, motion::Kind::Head { .. }));
    assert_eq!(m.unwrap().amount(run.t), 0.0);
    assert!(
        run.warned("B:r").join(" ").contains("volume"),
        "{:?}",
        run.warnings()
    );
}

#[test]
fn a_face_parameter_change_blends_linearly_from_where_it_is() {
    let mut run = Run::new();
    run.send(&bml(
        "A",
        "",
        r#"<faceLexeme id="f" lexeme="RAISE_BROWS" amount="1" start="0" end="3"/>"#,
    ));
    run.send(&bml(
        "B",
        BMLA,
        r#"<bmla:parametervaluechange id="q" target="A:f" paramId="amount" start="0.5" end="1">
             <bmla:trajectory type="linear" targetValue="0.2"/></bmla:parametervaluechange>"#,
    ));
    run.run(0.6);
    let change = run.acts.iter().find_map(|(t, a)| match a {
        Act::Face {
            key, target, ms, ..
        } if *target == 0.2 => Some((*t, key.clone(), *ms)),
        _ => None,
    });
    let (t, key, ms) = change.unwrap_or_else(|| panic!("not retuned: {:?}", run.lines));
    within_a_loop(t, 0.5, "at the change's start");
    assert_eq!(key, "bml A:f");
    assert!((ms - 500.0).abs() < 1e-6, "{ms}");
}

#[test]
fn a_speech_mark_synchronized_to_a_time_moves_the_speech() {
    let (mut run, mut v) = (Run::new(), Fake::default());
    run.send(&bml(
        "A",
        "",
        r#"<speech id="speech1"><text>one two three <sync id="s1"/>four</text></speech>
           <head id="n" lexeme="NOD" start="speech1:start"/>
           <constraint id="c"><synchronize><sync ref="speech1:s1"/><sync ref="10"/></synchronize></constraint>"#,
    ));
    within_a_loop(run.predicted("A", "speech1", "s1"), 10.0, "predicted s1");
    run.speak(&mut v, 12.0);
    within_a_loop(
        run.global("A:speech1:start").unwrap(),
        9.1,
        "the speech starts early enough",
    );
    within_a_loop(run.global("A:speech1:s1").unwrap(), 10.0, "s1 at 10 s");
    within_a_loop(
        run.global("A:n:start").unwrap(),
        9.1,
        "the nod on its start",
    );
    assert!(run.warnings().is_empty(), "{:?}", run.warnings());
    // One that cannot be met says so.
    run.send(&bml(
        "B",
        "",
        r#"<speech id="s"><text>one two three <sync id="s1"/>four</text></speech>
           <constraint id="c"><synchronize><sync ref="s:s1"/><sync ref="0.2"/></synchronize></constraint>"#,
    ));
    assert!(run.warned("B:s").join(" ").contains("before its block"));
}

#[test]
fn the_voice_s_own_timing_revises_the_prediction() {
    let mut run = Run::new();
    run.send(&bml(
        "A",
        "",
        r#"<speech id="s"><text>one two <sync id="m"/>three</text></speech>"#,
    ));
    run.run(0.02);
    let (block, behaviour) = run.says()[0];
    run.r.said(block, behaviour, 1);
    within_a_loop(run.predicted("A", "s", "end"), 0.9, "the estimate");
    let timed = SpeechEvent::Timed {
        words_ms: vec![0.0, 400.0, 800.0],
        total_ms: 1300.0,
    };
    run.r.heard(1, 0.05, &timed);
    run.collect();
    within_a_loop(run.predicted("A", "s", "m"), 0.85, "the voice's mark");
    within_a_loop(run.predicted("A", "s", "end"), 1.35, "the voice's end");
}

/// A random block body and attributes for block `n` (ids `b0`, `b1`...).
fn random_block(rng: &mut rand::rngs::SmallRng, n: usize) -> String {
    use rand::Rng;
    let earlier = |rng: &mut rand::rngs::SmallRng| format!("b{}", rng.random_range(0..n.max(1)));
    let mut attrs = BMLA.to_string();
    let comp = match rng.random_range(0..12) {
        0 => "REPLACE",
        1..=3 => "APPEND",
        _ => "MERGE",
    };
    attrs.push_str(&format!(r#" composition="{comp}""#));
    for name in [
        "appendAfter",
        "chunkAfter",
        "prependBefore",
        "onStart",
        "interrupt",
    ] {
        let p = if name == "interrupt" { 0.03 } else { 0.08 };
        if rng.random_bool(p) {
            attrs.push_str(&format!(r#" bmla:{name}="{}""#, earlier(rng)));
        }
    }
    if rng.random_bool(0.1) {
        attrs.push_str(r#" bmla:preplan="true""#);
    }
    let mut body = String::new();
    let speech = rng.random_bool(0.6);
    if speech {
        let start = match rng.random_range(0..3) {
            0 => format!(r#" start="{:.2}""#, rng.random_range(0.0..1.0)),
            _ => String::new(),
        };
        body.push_str(&format!(
            r#"<speech id="s"{start}><text>one two <sync id="m"/>three four</text></speech>"#
        ));
        if rng.random_bool(0.7) {
            body.push_str(r#"<head id="n" lexeme="NOD" start="s:m"/>"#);
        }
    }
    if rng.random_bool(0.5) {
        body.push_str(&format!(
            r#"<faceLexeme id="f" lexeme="RAISE_BROWS" start="0" end="{:.2}"/>"#,
            rng.random_range(0.5..2.0)
        ));
    }
    if rng.random_bool(0.4) || body.is_empty() {
        body.push_str(&format!(
            r#"<wait id="w" end="{:.2}"/>"#,
            rng.random_range(0.1..2.0)
        ));
    }
    if rng.random_bool(0.04) {
        body.push_str(&format!(
            r#"<bmla:interrupt id="i" target="{}" start="{:.2}"/>"#,
            earlier(rng),
            rng.random_range(0.0..1.0)
        ));
    }
    if rng.random_bool(0.1) {
        body.push_str(&format!(
            r#"<bmla:activate id="a" target="{}"/>"#,
            earlier(rng)
        ));
    }
    bml(&format!("b{n}"), &attrs, &body)
}

/// Random blocks from three clients, with `$` records and `! stop`
/// cutting the voice now and then: no speech mark is reported that its
/// word was not said, every block that starts ends (the preplanned ones
/// once activated), and every prediction of a block nothing disturbed
/// ends within 2 loops of its real end.
#[test]
fn random_sequences_never_claim_what_was_not_said() {
    use rand::rngs::SmallRng;
    use rand::{Rng, SeedableRng};
    for seed in 0..6 {
        let mut rng = SmallRng::seed_from_u64(seed);
        let (mut run, mut v) = (Run::new(), Fake::default());
        // When the voice was cut, or blocks interrupted or replaced.
        let mut disturbed: Vec<f64> = Vec::new();
        for n in 0..120 {
            let doc = parse(&random_block(&mut rng, n));
            if doc.source.contains("REPLACE") {
                disturbed.push(run.t);
            }
            let world = World {
                face: &run.face,
                voice: &Even,
                viewer: (0.0, 0.0),
            };
            let owner = Some(rng.random_range(1..=3));
            run.r.submit(owner, doc, run.t, world);
            run.collect();
            v.obey(&mut run);
            let until = run.t + rng.random_range(0.0..1.0);
            run.speak(&mut v, until);
            if rng.random_bool(0.04) {
                // A `$` from a client, or `! stop`.
                disturbed.push(run.t);
                v.cut(&mut run.r, run.t, "another speech cut in");
            }
        }
        // Whatever waits on an activation gets it.
        let lurking: Vec<String> = run.r.queued.iter().map(|q| q.block.id.clone()).collect();
        for id in lurking {
            let body = format!(r#"<bmla:activate id="a" target="{id}"/>"#);
            run.send(&bml(&format!("go-{id}"), BMLA, &body));
            v.obey(&mut run);
        }
        let t = run.t;
        run.speak(&mut v, t + 120.0);
        assert!(
            !run.r.busy(),
            "seed {seed}: still busy: {:?}",
            run.r.blocks()
        );
        // Feedback comes in time order: a warning is as late as the
        // latest time told before it.
        let mut latest = 0.0f64;
        for f in &run.lines {
            match f {
                Feedback::Block { global, .. } | Feedback::Sync { global, .. } => {
                    latest = latest.max(*global)
                }
                Feedback::Warning(w)
                    if w.text.contains("interrupted") || w.text.contains("cut short") =>
                {
                    disturbed.push(latest);
                }
                _ => {}
            }
        }
        // Marks only for words said.
        for f in &run.lines {
            let Feedback::Sync { id, .. } = f else {
                continue;
            };
            let parts: Vec<&str> = id.split(':').collect();
            if parts[1] != "s" || parts[2] != "m" {
                continue;
            }
            let reached = v
                .said
                .values()
                .filter(|(b, s, _)| b == parts[0] && s == "s")
                .map(|x| x.2)
                .max()
                .unwrap_or(0);
            assert!(
                reached >= 3,
                "seed {seed}: {id} reported, {reached} words said"
            );
        }
        // Every block started ends.
        let starts: Vec<&String> = run
            .lines
            .iter()
            .filter_map(|f| match f {
                Feedback::Block { id, .. } => id.strip_suffix(":start").map(|_| id),
                _ => None,
            })
            .collect();
        for s in &starts {
            let b = s.trim_end_matches(":start");
            assert!(run.ended(b), "seed {seed}: {b} never ended");
        }
        assert!(starts.len() > 60, "seed {seed}: {} ran", starts.len());
        // Predictions of undisturbed blocks.
        let warned: Vec<String> = run
            .lines
            .iter()
            .filter_map(|f| match f {
                Feedback::Warning(w) => Some(w.id.split(':').next().unwrap_or("").to_string()),
                _ => None,
            })
            .collect();
        let mut checked = 0;
        for f in &run.lines {
            let Feedback::Prediction { block, end, .. } = f else {
                continue;
            };
            let (Some(a), Some(z)) = (run.block_at(block, "start"), run.block_at(block, "end"))
            else {
                continue;
            };
            let quiet = !disturbed.iter().any(|&d| d >= a - 1e-9 && d <= z + 1e-9);
            if !quiet || warned.contains(block) {
                continue;
            }
            checked += 1;
            assert!(
                (end - z).abs() <= 2.0 * LOOP_S + 1e-9,
                "seed {seed}: {block} predicted to end at {end:.3}, ended at {z:.3}"
            );
        }
        eprintln!("seed {seed}: {checked} predictions checked");
        assert!(
            checked > 20,
            "seed {seed}: only {checked} predictions checked"
        );
    }
}

#[test]
fn a_speech_starts_when_its_first_word_is_heard() {
    let mut run = Run::new();
    run.send(&bml(
        "A",
        "",
        r#"<speech id="s"><text>one two three</text></speech>"#,
    ));
    run.run(0.02);
    let (block, behaviour) = run.says()[0];
    run.r.said(block, behaviour, 1);
    run.run(0.2);
    assert!(run.global("A:s:start").is_none(), "not before the voice");
    run.r.heard(1, 0.213, &SpeechEvent::Word(1, "one".into()));
    run.collect();
    assert_eq!(run.global("A:s:start"), Some(0.213));
    // One cut before a word was heard never started, nor ended.
    run.send(&bml(
        "B",
        "",
        r#"<speech id="s"><text>four five</text></speech>"#,
    ));
    run.r.heard(
        1,
        0.3,
        &SpeechEvent::Stopped("another speech cut in".into()),
    );
    // B keeps to its plan: after where A was to end.
    run.run(0.95);
    let (block, behaviour) = *run.says().last().expect("said");
    run.r.said(block, behaviour, 2);
    run.r
        .heard(2, 0.96, &SpeechEvent::Stopped("stopped".into()));
    run.run(1.0);
    assert!(run.ended("B"), "{:#?} {:?}", run.lines, run.acts);
    assert_eq!(run.reported("B:"), Vec::<String>::new());
}

#[test]
fn what_is_tied_to_a_speech_s_start_waits_for_its_voice() {
    let mut run = Run::new();
    run.send(&bml(
        "A",
        "",
        r#"<speech id="s"><text>one two</text></speech><head id="n" lexeme="NOD" start="s:start"/>"#,
    ));
    run.run(0.02);
    let (block, behaviour) = run.says()[0];
    run.r.said(block, behaviour, 1);
    run.run(0.2);
    assert!(
        run.global("A:n:start").is_none(),
        "the nod waits for the voice"
    );
    run.r.heard(1, 0.205, &SpeechEvent::Word(1, "one".into()));
    run.run(0.21);
    assert_eq!(run.global("A:s:start"), Some(0.205));
    within_a_loop(
        run.global("A:n:start").unwrap(),
        0.21,
        "the nod in the loop that heard it",
    );
}

#[test]
fn interrupting_a_speech_alone_lets_what_waited_on_it_go() {
    let (mut run, mut v) = (Run::new(), Fake::default());
    run.send(&bml(
        "A",
        "",
        r#"<speech id="s"><text>one two three four five <sync id="m"/>six</text></speech>
           <head id="n" lexeme="NOD" start="s:m"/><wait id="w" start="0" end="1"/>"#,
    ));
    run.send(&bml(
        "B",
        BMLA,
        r#"<bmla:interrupt id="i" target="A" include="s" start="0.4"/>"#,
    ));
    run.speak(&mut v, 3.0);
    assert!(run.ended("A"), "A ends: {:?}", run.lines);
    assert!(
        !run.reported("A:")
            .iter()
            .any(|id| id == "A:s:m" || id.starts_with("A:n:"))
    );
    within_a_loop(run.global("A:w:end").unwrap(), 1.0, "the wait runs whole");
}
