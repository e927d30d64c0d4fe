//! `!` records: `! ack on|off`, `! watch on|off`, `! notify on|off`,
//! `! idle on|off|0..100`, `! viewer X Y|off`, `! console`; and
//! `! auth SECRET`, which the server answers itself. Parsed and printed.

use std::fmt;

use super::lex::{err, number, words};
use super::{Record, RecordError};

/// What `? help` says of `!` records.
pub const HELP: &[&str] = &[
    "! ack on|off: answer every record with OK (off at first); ! watch on|off: a line of state every loop; ! notify on|off: SPEECH lines",
    "! idle on|off|0..100: idle life (blinks, breathing, glances) and how lively; ! viewer X Y|X Y Z|off: where the viewer is, in degrees, or in metres from the screen's centre",
    "! face NAME: address that face of the stage (the first at first); ! watch all: state lines for every face; ! attend auto|off|NAME: whom the face looks at while idle",
    "! stop: stop what the face says (text, a clip or a stream) and what waits to be said",
    "! auth SECRET: the first line where the animator has a token; ! console: the operator's console",
];

#[derive(Debug, Clone, PartialEq)]
pub enum Setting {
    Ack(bool),
    Watch(bool),
    /// `SPEECH start|word|end` lines as speech progresses.
    Notify(bool),
    /// `! console`: this client is the operator's console (the line that
    /// takes the slot kept for it when every other slot is in use).
    Console,
    /// `! idle on|off`.
    Idle(bool),
    /// `! idle 0..100`: how lively idle behaviour is.
    Liveliness(f32),
    /// `! viewer X Y` (degrees from the screen's centre), `! viewer off`.
    Viewer(Option<(f32, f32)>),
    /// `! feedback own|all|off`: which BML blocks' feedback this client
    /// gets.
    Feedback(FeedbackScope),
    /// `! target NAME X Y` (degrees, as `! viewer`), `! target NAME off`:
    /// a point BML gaze can name.
    Target(String, Option<(f32, f32)>),
    /// `! face NAME`: the stage's face this client's records address.
    Face(String),
    /// `! watch all`: a line of state every loop for every face.
    WatchAll,
    /// `! attend auto|off|NAME`: whom the addressed face looks at while
    /// idle (auto: whoever speaks).
    Attend(Attend),
    /// `! stop`: the addressed face stops what it is saying (any voice:
    /// a synthesizer's, a clip, a stream) and its queue.
    Stop,
}

/// What a face on a stage attends to.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Attend {
    /// The face that speaks, else the viewer.
    Auto,
    Off,
    /// This face, always.
    Face(String),
}

/// Whose BML feedback a client gets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, strum::EnumString, strum::IntoStaticStr)]
#[strum(serialize_all = "lowercase")]
pub enum FeedbackScope {
    /// Its own blocks' (the default).
    Own,
    /// Every block's.
    All,
    Off,
}

/// The secret of an `! auth SECRET` line, if the line is one. The server
/// answers these lines itself, so a secret never reaches the engine or
/// its logs.
pub fn auth_secret(line: &str) -> Option<&str> {
    let rest = line.trim().strip_prefix('!')?.trim_start();
    let secret = rest.strip_prefix("auth")?;
    if !secret.is_empty() && !secret.starts_with(char::is_whitespace) {
        return None;
    }
    Some(secret.trim())
}

pub(super) fn parse(rest: &[char], col0: usize) -> Result<Record, RecordError> {
    let w = words(rest, col0);
    let words: Vec<&str> = w.iter().map(|(_, s)| s.as_str()).collect();
    let on = |v: &str| match v {
        "on" => Some(true),
        "off" => Some(false),
        _ => None,
    };
    let setting = match words.as_slice() {
        ["ack", v] if on(v).is_some() => Setting::Ack(on(v) == Some(true)),
        ["watch", v] if on(v).is_some() => Setting::Watch(on(v) == Some(true)),
        ["watch", "all"] => Setting::WatchAll,
        ["face", name] if target_name(name) => Setting::Face(name.to_string()),
        ["attend", "auto"] => Setting::Attend(Attend::Auto),
        ["attend", "off"] => Setting::Attend(Attend::Off),
        ["attend", name] if target_name(name) => Setting::Attend(Attend::Face(name.to_string())),
        ["notify", v] if on(v).is_some() => Setting::Notify(on(v) == Some(true)),
        ["console"] => Setting::Console,
        ["stop"] => Setting::Stop,
        ["idle", v] if on(v).is_some() => Setting::Idle(on(v) == Some(true)),
        ["idle", v] => match v.parse::<f32>() {
            Ok(x) if (0.0..=100.0).contains(&x) => Setting::Liveliness(x),
            _ => {
                return Err(err(
                    w[1].0,
                    format!(
                        "! idle {v:?} is not a value; ! idle takes on, off or a liveliness from 0 to 100"
                    ),
                ));
            }
        },
        ["feedback", v] if v.parse::<FeedbackScope>().is_ok() => {
            Setting::Feedback(v.parse().unwrap_or(FeedbackScope::Own))
        }
        ["target", name, "off"] if target_name(name) => Setting::Target(name.to_string(), None),
        ["target", name, _, _] if target_name(name) => Setting::Target(
            name.to_string(),
            Some((angle(&w, 2, "target")?, angle(&w, 3, "target")?)),
        ),
        ["target", name, _, _, _] if target_name(name) => {
            Setting::Target(name.to_string(), Some(position(&w, 2, "target")?))
        }
        ["viewer", "off"] => Setting::Viewer(None),
        ["viewer", _, _] => {
            Setting::Viewer(Some((angle(&w, 1, "viewer")?, angle(&w, 2, "viewer")?)))
        }
        ["viewer", _, _, _] => Setting::Viewer(Some(position(&w, 1, "viewer")?)),
        [] => return Err(err(col0 - 1, format!("empty setting; {SETTINGS}"))),
        [name, rest @ ..] => return Err(wrong_value(&w, name, rest.len())),
    };
    Ok(Record::Set(setting))
}

/// A gaze target's name: a word that is not one BML gives a meaning.
fn target_name(name: &str) -> bool {
    name.chars()
        .all(|c| c.is_alphanumeric() || c == '_' || c == '-')
        && !["viewer", "camera"].contains(&name)
}

/// Word `i`, a `what` angle in degrees (-90 to 90).
fn angle(w: &[(usize, String)], i: usize, what: &str) -> Result<f32, RecordError> {
    let allowed = format!("{what} angles are degrees, -90 to 90");
    let v = number(&w[i], &format!("{what} angle"), &allowed)?;
    if v.abs() > 90.0 {
        return Err(err(
            w[i].0,
            format!("{what} angle {} is past 90; {allowed}", w[i].1),
        ));
    }
    Ok(v as f32)
}

/// Words `i` to `i + 2`, a `what` position in the room in metres from
/// the screen's centre, in the degrees' sense (X toward the left of one
/// who faces the screen, Y up, Z out of the screen, in front of it), as
/// the directions to it in degrees, to a hundredth.
fn position(w: &[(usize, String)], i: usize, what: &str) -> Result<(f32, f32), RecordError> {
    let allowed = format!(
        "a {what} position is X Y Z in metres from the screen's centre (X left, Y up, Z in front, more than 0)"
    );
    let mut v = [0.0f64; 3];
    for (k, axis) in ["X", "Y", "Z"].iter().enumerate() {
        v[k] = number(&w[i + k], &format!("{what} {axis}"), &allowed)?;
        if v[k].abs() > 100.0 {
            return Err(err(
                w[i + k].0,
                format!(
                    "{what} {axis} {} is more than 100 m away; {allowed}",
                    w[i + k].1
                ),
            ));
        }
    }
    let [x, y, z] = v;
    if z <= 0.0 {
        return Err(err(
            w[i + 2].0,
            format!(
                "{what} Z {} is not in front of the screen; {allowed}",
                w[i + 2].1
            ),
        ));
    }
    let degrees = |a: f64| ((a.to_degrees() * 100.0).round() / 100.0) as f32;
    Ok((degrees(x.atan2(z)), degrees(y.atan2(x.hypot(z)))))
}

/// The settings, as errors list them.
const SETTINGS: &str = "the settings are ! ack on|off, ! watch on|off|all, ! notify on|off, ! idle on|off|0..100, ! viewer X Y|X Y Z|off, ! feedback own|all|off, ! target NAME X Y|X Y Z|off, ! face NAME, ! attend auto|off|NAME, ! stop, ! console and ! auth SECRET";

/// Why a setting's words are not one: a known name with the wrong value
/// (naming the value and what the setting takes), or an unknown name.
fn wrong_value(w: &[(usize, String)], name: &str, values: usize) -> RecordError {
    let takes = match name {
        "ack" | "notify" => "on or off",
        "watch" => "on, off or all",
        "idle" => "on, off or a liveliness from 0 to 100",
        "viewer" => "X Y (degrees, -90 to 90), X Y Z (metres from the screen's centre) or off",
        "feedback" => "own, all or off",
        "face" => "the NAME of a face on the stage (? faces lists them)",
        "attend" => "auto, off or the NAME of a face",
        "target" => {
            "a NAME (not viewer or camera) and X Y (degrees, -90 to 90), X Y Z (metres from the screen's centre) or off"
        }
        "console" | "stop" => "nothing",
        _ => return err(w[0].0, format!("unknown setting {name:?}; {SETTINGS}")),
    };
    match w.get(1) {
        Some((col, v))
            if (values == 1 && name != "viewer") || name == "console" || name == "stop" =>
        {
            err(
                *col,
                format!("! {name} {v:?} is not a value; ! {name} takes {takes}"),
            )
        }
        Some((col, _)) => {
            let n = if values == 1 {
                "1 value"
            } else {
                "more values"
            };
            err(*col, format!("! {name} has {n}; ! {name} takes {takes}"))
        }
        None => err(
            w[0].0,
            format!("! {name} needs a value; ! {name} takes {takes}"),
        ),
    }
}

impl fmt::Display for Setting {
    /// The setting after its `! `.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let on = |b: bool| if b { "on" } else { "off" };
        match self {
            Setting::Ack(b) => write!(f, "ack {}", on(*b)),
            Setting::Watch(b) => write!(f, "watch {}", on(*b)),
            Setting::Notify(b) => write!(f, "notify {}", on(*b)),
            Setting::Console => f.write_str("console"),
            Setting::Stop => f.write_str("stop"),
            Setting::Idle(b) => write!(f, "idle {}", on(*b)),
            Setting::Liveliness(l) => write!(f, "idle {l}"),
            Setting::Viewer(Some((x, y))) => write!(f, "viewer {x} {y}"),
            Setting::Viewer(None) => f.write_str("viewer off"),
            Setting::Feedback(s) => write!(f, "feedback {}", <&str>::from(s)),
            Setting::Target(n, Some((x, y))) => write!(f, "target {n} {x} {y}"),
            Setting::Target(n, None) => write!(f, "target {n} off"),
            Setting::Face(n) => write!(f, "face {n}"),
            Setting::WatchAll => f.write_str("watch all"),
            Setting::Attend(Attend::Auto) => f.write_str("attend auto"),
            Setting::Attend(Attend::Off) => f.write_str("attend off"),
            Setting::Attend(Attend::Face(n)) => write!(f, "attend {n}"),
        }
    }
}
