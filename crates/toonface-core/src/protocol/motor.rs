//! `#` records: the paper's `# CONTROLPOINT DIRECTION ABS-POS EXEC-TIME`
//! (`# 3 1 100 500`) or `# CODE ABS-POS EXEC-TIME [EASE]` (`# Elu 0 500`),
//! parsed and printed.

use std::fmt;

use super::lex::{err, number, words};
use super::{MAX_EXEC_MS, Record, RecordError};
use crate::face::{ControlPoint, Direction, Motor};
use crate::scheduler::Ease;

/// What `? help` says of `#` records.
pub const HELP: &[&str] = &[
    "# CONTROLPOINT DIRECTION ABS-POS EXEC-TIME [EASE]: move a motor, as in the paper: # 3 1 100 500 (control points 1 to 17, and 18 to 22 for a nose and ears; direction 0 horizontal or 1 vertical)",
    "# CODE ABS-POS EXEC-TIME [EASE]: the same by the motor's code: # Elu 0 500 (? motors lists the codes and ranges; EASE: linear, ease, in, out, in-out, spring)",
];

/// What a control point may be, as errors say it.
const CONTROL_POINTS: &str =
    "control points are 1 to 17, and 18 to 22 on a face with a nose (18 to 20) or ears (21, 22)";
/// What a direction may be.
const DIRECTIONS: &str = "directions are 0 (horizontal) and 1 (vertical)";
/// The two forms of a motor record.
const FORMS: &str = "a motor record is # CONTROLPOINT DIRECTION ABS-POS EXEC-TIME [EASE] or # CODE ABS-POS EXEC-TIME [EASE]";
/// What an EXEC-TIME may be.
pub(super) const EXEC_TIME: &str = "EXEC-TIME is milliseconds, 0 to 3600000 (an hour)";

/// The motor of the paper's `CONTROLPOINT DIRECTION` pair.
fn point_motor(cp_word: &(usize, String), dir: &(usize, String)) -> Result<Motor, RecordError> {
    let cp = number(cp_word, "control point", CONTROL_POINTS)?;
    if cp.fract() != 0.0 || !(1.0..=22.0).contains(&cp) {
        return Err(err(
            cp_word.0,
            format!("unknown control point {}; {CONTROL_POINTS}", cp_word.1),
        ));
    }
    let point = ControlPoint::from_number(cp as u8).ok_or_else(|| {
        err(
            cp_word.0,
            format!("unknown control point; {CONTROL_POINTS}"),
        )
    })?;
    let direction = match number(dir, "direction", DIRECTIONS)? {
        0.0 => Direction::Horizontal,
        1.0 => Direction::Vertical,
        _ => {
            return Err(err(
                dir.0,
                format!("unknown direction {}; {DIRECTIONS}", dir.1),
            ));
        }
    };
    point.motor(direction).ok_or_else(|| {
        let has: Vec<String> = [Direction::Horizontal, Direction::Vertical]
            .into_iter()
            .filter_map(|d| point.motor(d).map(|m| format!("{} ({m})", d.number())))
            .collect();
        if has.is_empty() {
            return err(
                cp_word.0,
                format!(
                    "control point {} ({point}) does not move; ? motors lists the points that do",
                    cp_word.1
                ),
            );
        }
        let named = match direction {
            Direction::Horizontal => "horizontal",
            Direction::Vertical => "vertical",
        };
        err(
            dir.0,
            format!(
                "control point {} ({point}) has no {named} motor; its direction is {}",
                cp_word.1,
                has.join(" or ")
            ),
        )
    })
}

/// A `#` record: move `motor` to `position` (its own units) in
/// `duration_ms`.
#[derive(Debug, Clone, PartialEq)]
pub struct MotorRecord {
    pub motor: Motor,
    pub position: f32,
    pub duration_ms: f64,
    /// The curve of its slices (an optional last field).
    pub ease: Ease,
}

/// The body of a `#` record (after the `#`), starting at column `col0`.
pub(super) fn parse(body: &[char], col0: usize) -> Result<Record, RecordError> {
    MotorRecord::parse(body, col0).map(Record::Motor)
}

impl MotorRecord {
    /// The body of a `#` record (after the `#`), starting at column `col0`.
    pub fn parse(body: &[char], col0: usize) -> Result<MotorRecord, RecordError> {
        let w = words(body, col0);
        let hash = col0 - 1;
        let Some(first) = w.first() else {
            return Err(err(hash, format!("empty motor record; {FORMS}")));
        };
        let by_code = first
            .1
            .chars()
            .next()
            .is_some_and(|c| c.is_ascii_alphabetic());
        let (motor, rest) = if by_code {
            let motor = Motor::parse(&first.1).map_err(|e| err(first.0, e.to_string()))?;
            (motor, &w[1..])
        } else {
            let Some(dir) = w.get(1) else {
                return Err(err(
                    hash,
                    format!(
                        "missing DIRECTION, ABS-POS and EXEC-TIME after the control point; {FORMS}"
                    ),
                ));
            };
            (point_motor(first, dir)?, &w[2..])
        };
        match rest {
            [pos, time, tail @ ..] => {
                let position = number(
                    pos,
                    "ABS-POS",
                    "ABS-POS is the motor's position in its own units (? motors lists each range)",
                )?;
                let duration_ms = exec_time(time)?;
                // The easing first: `# Brl 50 100 extra junk` is about "extra".
                let ease = ease_word(tail.first())?;
                if let [_, extra, ..] = tail {
                    return Err(err(
                        extra.0,
                        format!(
                            "unexpected {:?} after the easing; a motor record ends with its easing",
                            extra.1
                        ),
                    ));
                }
                Ok(MotorRecord {
                    motor,
                    position: position as f32,
                    duration_ms,
                    ease,
                })
            }
            [] => Err(err(
                hash,
                format!("# {motor}: missing ABS-POS and EXEC-TIME; {FORMS}"),
            )),
            [_] => Err(err(
                hash,
                format!("# {motor}: missing EXEC-TIME; {EXEC_TIME}"),
            )),
        }
    }
}

/// An EXEC-TIME: milliseconds, 0 to an hour.
pub(super) fn exec_time(time: &(usize, String)) -> Result<f64, RecordError> {
    let duration_ms = number(time, "EXEC-TIME", EXEC_TIME)?;
    if duration_ms < 0.0 {
        return Err(err(
            time.0,
            format!("EXEC-TIME {} is negative; {EXEC_TIME}", time.1),
        ));
    }
    if duration_ms > MAX_EXEC_MS {
        return Err(err(
            time.0,
            format!("EXEC-TIME {} ms is more than an hour; {EXEC_TIME}", time.1),
        ));
    }
    Ok(duration_ms)
}

/// The optional easing word after EXEC-TIME.
pub(super) fn ease_word(word: Option<&(usize, String)>) -> Result<Ease, RecordError> {
    let Some(w) = word else {
        return Ok(Ease::Linear);
    };
    Ease::parse(&w.1).ok_or_else(|| {
        let names: Vec<&str> = Ease::ALL.iter().map(|e| e.name()).collect();
        let what = if w.1.parse::<f64>().is_ok() {
            format!("unexpected {:?} after EXEC-TIME", w.1)
        } else {
            format!("unknown easing {:?}", w.1)
        };
        err(
            w.0,
            format!(
                "{what}; the field after EXEC-TIME is an easing: {} (or CSS's ease-in, ease-out, ease-in-out)",
                names.join(", ")
            ),
        )
    })
}

impl fmt::Display for MotorRecord {
    /// `# CODE ABS-POS EXEC-TIME [EASE]` (the code form: it names the
    /// motor outright, where the paper's pair needs the table).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let MotorRecord {
            motor,
            position,
            duration_ms,
            ease,
        } = self;
        write!(
            f,
            "# {motor} {position} {duration_ms}{}",
            super::ease_suffix(*ease)
        )
    }
}
