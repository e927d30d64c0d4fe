//! A face that is alive, over real sockets: expressions move the motors
//! their action units name, idle behaviour blinks and breathes but yields to
//! a client's command, `--idle off` is still, and eased slices follow their
//! curve.

use std::time::{Duration, Instant};

use crate::common::net::{Animator, Client};
use serde_json::Value;

fn value(state: &Value, code: &str) -> f64 {
    Client::motor(state, code)["value"].as_f64().expect("value")
}

/// The state lines of `! watch on` for `secs`.
fn watch(c: &mut Client, secs: f64) -> Vec<Value> {
    c.send(b"! watch on\r\n");
    let t = Instant::now();
    let mut out = Vec::new();
    while t.elapsed().as_secs_f64() < secs {
        let l = c.line();
        if l.starts_with('{') {
            out.push(serde_json::from_str(&l).expect("JSON"));
        }
    }
    c.send(b"! watch off\r\n");
    out
}

#[test]
fn an_expression_moves_what_its_action_units_name_and_leaves() {
    let a = Animator::start(&["--no-render", "--loop-ms", "10"]);
    let mut c = a.connect();
    let rest = c.ask("? state");
    c.send(b"! ack on\r\n@ happy 100 100\r\n");
    assert_eq!(c.line(), "OK ack on");
    assert_eq!(c.line(), "OK @ happy 100 in 10 slices");
    std::thread::sleep(Duration::from_millis(300));
    let s = c.ask("? state");
    // Happiness is 6C + 12: the lower lids up by 0.6 × 25, the corners up
    // by 40 (held at 100) and out by 20.
    let d = |code| value(&s, code) - value(&rest, code);
    assert!((d("Erl") - 15.0).abs() < 1e-3, "Erl {}", d("Erl"));
    assert!(
        (value(&s, "Mrv") - 97.778).abs() < 1e-2,
        "Mrv {}",
        value(&s, "Mrv")
    );
    assert!((d("Mrh") + 20.0).abs() < 1e-3 && (d("Mlh") - 20.0).abs() < 1e-3);
    assert_eq!(d("Brm"), 0.0, "AU 12 does not touch the brows");
    assert_eq!(
        Client::motor(&s, "Mrv")["target"].as_f64(),
        Client::motor(&rest, "Mrv")["target"].as_f64(),
        "the client's target is the base layer's, untouched"
    );
    assert!(Client::motor(&s, "Mrv")["layers"]["expression"].is_number());
    assert_eq!(s["expressions"][0]["name"], "happy");
    assert_eq!(s["expressions"][0]["intensity"], 100.0);
    // Two at once add; a combination of units works as a name does.
    c.send(b"@ 1+2 50 0\r\n");
    assert_eq!(c.line(), "OK @ 1+2 50 in 1 slice");
    std::thread::sleep(Duration::from_millis(50));
    let both = c.ask("? state");
    assert!((value(&both, "Brl") - value(&rest, "Brl") - 22.5).abs() < 1e-3);
    assert_eq!(both["expressions"].as_array().map(Vec::len), Some(2));
    // 0 removes them, and the face is where the client left it.
    c.send(b"@ happy 0 50 # Brl 80 0\r\n@ 1+2 0 0\r\n");
    for _ in 0..3 {
        assert!(c.line().starts_with("OK "));
    }
    std::thread::sleep(Duration::from_millis(200));
    let after = c.ask("? state");
    assert_eq!(after["expressions"], serde_json::json!([]));
    assert_eq!(value(&after, "Brl"), 80.0);
    assert!((value(&after, "Mrv") - value(&rest, "Mrv")).abs() < 1e-3);
}

#[test]
fn idle_blinks_and_breathes_but_a_client_command_holds_for_the_yield_time() {
    let a = Animator::start(&[
        "--no-render",
        "--loop-ms",
        "20",
        "--idle",
        "on",
        "--idle-yield",
        "2000",
        "--liveliness",
        "100",
    ]);
    let mut c = a.connect();
    c.send(b"# Hv 5 0 # Prh 10 0\r\n");
    let t0 = Instant::now();
    let states = watch(&mut c, 5.0);
    let held: Vec<(f64, f64)> = states
        .iter()
        .map(|s| (value(s, "Hv"), value(s, "Prh")))
        .collect();
    // Lines that left the animator within the yield time (a loop of slack
    // for the first, which may predate the command).
    let within = (1.8 / 0.02) as usize;
    for (i, (hv, prh)) in held.iter().enumerate().skip(2).take(within) {
        assert_eq!((*hv, *prh), (5.0, 10.0), "line {i}: idle left them alone");
    }
    let moved = held[within + 60..]
        .iter()
        .any(|(hv, _)| (hv - 5.0).abs() > 0.01);
    assert!(
        moved,
        "breathing came back after the yield time: {:?}",
        &held[within..]
    );
    let blinks = states.last().expect("a state")["idle"]["blinks"]
        .as_u64()
        .unwrap_or(0);
    assert!(blinks >= 1, "blinks in {:?}", t0.elapsed());
    // A blink shows: the right upper lid dips below where it rests, and
    // Brm breathes.
    let eru_min = states
        .iter()
        .map(|s| value(s, "Eru"))
        .fold(f64::MAX, f64::min);
    assert!(eru_min < 40.0, "the lid closed to {eru_min}");
    let brm: Vec<f64> = states.iter().map(|s| value(s, "Brm")).collect();
    assert!(
        brm.iter().any(|v| (v - brm[0]).abs() > 0.5),
        "the brows lift"
    );
    // `! idle off` stops it.
    c.send(b"! idle off\r\n");
    std::thread::sleep(Duration::from_millis(100));
    let still = watch(&mut c, 0.5);
    let first = &still[1]["motors"];
    assert!(still[1..].iter().all(|s| &s["motors"] == first));
}

#[test]
fn with_idle_off_every_motor_stays_still_for_ten_seconds() {
    let a = Animator::start(&["--no-render", "--loop-ms", "50", "--idle", "off"]);
    let mut c = a.connect();
    let states = watch(&mut c, 10.0);
    assert!(states.len() > 150, "{} lines", states.len());
    let first = &states[0]["motors"];
    for (i, s) in states.iter().enumerate() {
        assert_eq!(&s["motors"], first, "line {i} moved");
        assert_eq!(s["idle"]["on"], false);
    }
}

#[test]
fn eased_slices_follow_their_curve_and_land_on_the_target() {
    let a = Animator::start(&["--no-render", "--loop-ms", "20"]);
    let mut c = a.connect();
    let rest = value(&c.ask("? state"), "Brl");
    c.send(b"! watch on\r\n# Brl 100 400 in\r\n");
    let mut seen = Vec::new();
    let t = Instant::now();
    while t.elapsed() < Duration::from_secs(3) {
        let l = c.line();
        if !l.starts_with('{') {
            continue;
        }
        let s: Value = serde_json::from_str(&l).expect("JSON");
        seen.push(value(&s, "Brl"));
        if Client::motor(&s, "Brl")["pending"] == 0 && seen.len() > 3 {
            break;
        }
    }
    let moving: Vec<f64> = seen.iter().copied().filter(|v| *v > rest).collect();
    assert_eq!(moving.len(), 20, "{seen:?}");
    assert_eq!(*moving.last().unwrap(), 100.0);
    // Ease-in: the first half covers well under half the way.
    assert!(moving[9] < rest + 0.35 * (100.0 - rest), "{moving:?}");
}

#[test]
fn the_eyes_find_the_viewer_and_keep_contact_while_the_head_turns() {
    let a = Animator::start(&["--no-render", "--loop-ms", "10", "--idle", "off"]);
    let mut c = a.connect();
    c.send(b"! ack on\r\n! viewer 10 -5\r\n");
    assert_eq!(c.line(), "OK ack on");
    assert_eq!(c.line(), "OK viewer 10 -5");
    std::thread::sleep(Duration::from_millis(100));
    let s = c.ask("? state");
    assert_eq!((value(&s, "Prh"), value(&s, "Plv")), (10.0, -5.0));
    assert_eq!(s["idle"]["viewer"], serde_json::json!([10.0, -5.0]));
    // The head turns 20° toward the viewer's left: the eyes turn back.
    c.send(b"# Hh 20 0\r\n");
    assert!(c.line().starts_with("OK Hh 20"));
    std::thread::sleep(Duration::from_millis(100));
    let s = c.ask("? state");
    assert_eq!((value(&s, "Prh"), value(&s, "Plh")), (-10.0, -10.0));
    // A client that moves the pupils itself wins.
    c.send(b"# Prh 3 0\r\n");
    assert!(c.line().starts_with("OK Prh 3"));
    std::thread::sleep(Duration::from_millis(100));
    assert_eq!(value(&c.ask("? state"), "Prh"), 3.0);
    c.send(b"! viewer off\r\n");
    assert_eq!(c.line(), "OK viewer off");
}

/// `! viewer X Y Z`: a place in the room in metres, turned into the
/// directions the face looks at it with; a place behind the screen is an
/// error that says what a position is, and the face carries on.
#[test]
fn a_viewer_placed_in_metres_is_looked_at_in_degrees() {
    let a = Animator::start(&["--no-render"]);
    let mut c = a.connect();
    c.send(b"! ack on\r\n! viewer 1 0 1\r\n");
    assert_eq!(c.line(), "OK ack on");
    assert_eq!(c.line(), "OK viewer 45 0");
    assert_eq!(
        c.ask("? state")["idle"]["viewer"],
        serde_json::json!([45.0, 0.0])
    );
    c.send(b"! viewer 0 0 -1\r\n");
    let e = c.line();
    assert!(e.starts_with("ERR col 14: viewer Z -1 is not in front of the screen; a viewer position is X Y Z in metres"), "{e}");
    assert_eq!(
        c.ask("? state")["idle"]["viewer"],
        serde_json::json!([45.0, 0.0]),
        "kept"
    );
}
