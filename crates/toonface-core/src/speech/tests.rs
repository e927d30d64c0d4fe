use std::time::Duration;

use super::*;
use viseme::Phoneme;

/// The words told, in order, from ticks `step_ms` apart until the
/// speaker is done.
fn words_told(sp: &mut Speaker, t0: Instant, step_ms: u64) -> Vec<(u32, String)> {
    let mut told = Vec::new();
    let mut due = Vec::new();
    for k in 1..=20_000 / step_ms {
        sp.tick(t0 + Duration::from_millis(step_ms * k), &mut due);
        for e in sp.take_events() {
            if let SpeechEvent::Word(n, w) = e.event {
                told.push((n, w));
            }
        }
        if !sp.status().speaking {
            break;
        }
    }
    told
}

/// Every word is told once, in order, the last one too, however
/// coarse the loop: at 1 s a loop, several words start in each.
#[test]
fn every_word_is_told_once_in_order_the_last_too() {
    let face = Face::default_face();
    let sentence = "one two three four five six seven eight nine ten";
    let want: Vec<(u32, String)> = sentence
        .split(' ')
        .enumerate()
        .map(|(i, w)| (i as u32 + 1, w.to_string()))
        .collect();
    for step_ms in [10, 250, 1000] {
        let mut sp = Speaker::new(&face, SpeechOptions::default());
        let t0 = Instant::now();
        sp.say(sentence, false, t0).expect("said");
        assert_eq!(
            words_told(&mut sp, t0, step_ms),
            want,
            "at {step_ms} ms a loop"
        );
    }
}

/// A device that plays at 76 % of real time: the mouth keeps to what
/// was heard, not to the wall clock.
#[test]
fn the_mouth_follows_the_audio_clock_not_the_wall() {
    let face = Face::default_face();
    let options = SpeechOptions {
        synthesizer: Some("espeak-ng en".into()),
        phonemes: true,
        frame_ms: 10.0,
        ..SpeechOptions::default()
    };
    let mut sp = Speaker::new(&face, options);
    let t0 = Instant::now();
    sp.say("hello", false, t0).expect("said");
    assert_eq!(sp.take_port_messages().len(), 1, "the text went out");
    let phonemes: Vec<Phoneme> = [
        (0.0, "h"),
        (100.0, "@"),
        (200.0, "l"),
        (300.0, "oU"),
        (500.0, "_:"),
    ]
    .iter()
    .map(|(t, n)| Phoneme {
        at_ms: *t,
        name: n.to_string(),
    })
    .collect();
    let mut due = Vec::new();
    // Until the timeline comes, the mouth waits.
    sp.tick(t0 + Duration::from_millis(50), &mut due);
    assert!(due.is_empty());
    sp.from_port(FromPort::Timeline {
        phonemes: phonemes.clone(),
        words: vec![0.0],
        duration_ms: 600.0,
        at: t0,
    });
    let wall = t0 + Duration::from_millis(500);
    sp.from_port(FromPort::Played {
        ms: 380.0,
        at: wall,
    });
    sp.tick(wall, &mut due);
    let cues = viseme::cues(&phonemes, 600.0, viseme::espeak, 10.0);
    let moves = viseme::mouth_moves(&cues, &Mouth::of(&face), |_| 0);
    let by = |ms: f64| moves.iter().filter(|m| m.at_ms <= ms).count();
    assert_eq!(due.len(), by(380.0), "moves up to what was heard");
    assert!(
        by(500.0) > by(380.0),
        "the wall clock would have gone further"
    );
    assert_eq!(sp.status().timing, "phonemes");
}

/// An audio voice's utterance: its start is told when its sound starts,
/// its words where its timings put them; cut short, the words it did not
/// reach are never told; a `$` that cuts in stops the audio voice.
#[test]
fn an_audio_voice_tells_only_what_it_said() {
    use audio::Source;
    let face = Face::default_face();
    let mut sp = Speaker::new(&face, SpeechOptions::default());
    let t0 = Instant::now();
    let clip = Source::Clip("a.wav".into());
    sp.play(clip.clone(), Some("one two three".into()), false, t0)
        .expect("played");
    assert!(matches!(sp.take_port_messages()[..], [ToPort::Play { .. }]));
    let mut due = Vec::new();
    sp.tick(t0 + Duration::from_millis(100), &mut due);
    assert!(sp.take_events().is_empty(), "nothing before the sound");
    let start = t0 + Duration::from_millis(150);
    sp.from_port(FromPort::Heard {
        cues: Vec::new(),
        words: vec![
            (0.0, "one".into()),
            (400.0, "two".into()),
            (800.0, "three".into()),
        ],
        start: Some(start),
    });
    sp.tick(start + Duration::from_millis(500), &mut due);
    let told: Vec<SpeechEvent> = sp.take_events().into_iter().map(|e| e.event).collect();
    assert_eq!(
        told,
        [
            SpeechEvent::Started("one two three".into()),
            SpeechEvent::Word(1, "one".into()),
            SpeechEvent::Word(2, "two".into()),
        ]
    );
    // The stream behind it stops at 600 ms: "three" was never said.
    sp.from_port(FromPort::AudioEnded {
        end_ms: 600.0,
        cut: Some("it stopped".into()),
    });
    sp.tick(start + Duration::from_millis(700), &mut due);
    let told: Vec<SpeechEvent> = sp.take_events().into_iter().map(|e| e.event).collect();
    assert_eq!(
        told,
        [
            SpeechEvent::Cut("cut short: it stopped".into()),
            SpeechEvent::Ended("one two three".into()),
        ]
    );
    // A `$` cutting into a clip stops the audio voice (the text goes to
    // the synthesizer, or to none).
    sp.play(clip, None, false, t0).expect("played");
    sp.take_port_messages();
    sp.say("hello", false, t0).expect("said");
    assert!(sp.take_port_messages().contains(&ToPort::Stop));
}

/// A stop mid-word takes the mouth back to rest: every mouth motor's
/// offset goes to 0 in the next tick.
#[test]
fn a_stop_mid_word_closes_the_mouth() {
    let face = Face::default_face();
    let mut sp = Speaker::new(&face, SpeechOptions::default());
    let t0 = Instant::now();
    sp.say("wonderful wide open vowels all along", false, t0)
        .expect("said");
    let mut due = Vec::new();
    for k in 1..=40 {
        sp.tick(t0 + Duration::from_millis(10 * k), &mut due);
    }
    assert!(due.iter().any(|m| m.offset != 0.0), "the mouth moved");
    due.clear();
    sp.stop();
    sp.tick(t0 + Duration::from_millis(410), &mut due);
    for motor in [Motor::Mb, Motor::Mrh, Motor::Mlh, Motor::Mrv, Motor::Mlv] {
        let last = due.iter().rev().find(|m| m.motor == motor);
        assert_eq!(last.map(|m| m.offset), Some(0.0), "{motor:?}: {due:?}");
    }
    due.clear();
    sp.tick(t0 + Duration::from_millis(420), &mut due);
    assert!(due.is_empty(), "closed once: {due:?}");
}
