//! `@` records: `@ EXPRESSION INTENSITY EXEC-TIME [EASE]`, as in
//! `@ happy 80 400` or `@ 1+2+5 100 300` (FACS action units), parsed and
//! printed.

use std::fmt;

use super::lex::{err, number, words};
use super::motor::{ease_word, exec_time};
use super::{Record, RecordError};
use crate::face::facs::Combination;
use crate::scheduler::Ease;

/// What `? help` says of `@` records.
pub const HELP: &[&str] = &[
    "@ EXPRESSION INTENSITY EXEC-TIME [EASE]: blend an expression in (0 takes it off): @ happy 80 400, or action units: @ 1+2+5 100 300 (? expressions lists them)",
];

/// What an `@` record names.
#[derive(Debug, Clone, PartialEq)]
pub enum ExpressionRef {
    /// One of the face's expressions (checked by the engine).
    Named(String),
    Units(Combination),
}

/// The body of an `@` record: `NAME|UNITS INTENSITY EXEC-TIME [EASE]`.
/// An `@` record: `@ happy 80 400` or `@ 1+2+5 100 300` blends the
/// expression (or the action units) to `intensity` percent over
/// `duration_ms`; 0 removes it.
#[derive(Debug, Clone, PartialEq)]
pub struct ExpressionRecord {
    pub what: ExpressionRef,
    pub intensity: f32,
    pub duration_ms: f64,
    pub ease: Ease,
}

pub(super) fn parse(body: &[char], col0: usize) -> Result<Record, RecordError> {
    ExpressionRecord::parse(body, col0).map(Record::Expression)
}

impl ExpressionRecord {
    /// The body of an `@` record (after the `@`), starting at column
    /// `col0`.
    pub fn parse(body: &[char], col0: usize) -> Result<ExpressionRecord, RecordError> {
        let w = words(body, col0);
        let at = col0 - 1;
        let usage = "an expression record is @ EXPRESSION INTENSITY EXEC-TIME [EASE], as in @ happy 80 400 or @ 1+2+5 100 300";
        let [what, intensity, time, ease @ ..] = w.as_slice() else {
            let missing = ["EXPRESSION", "INTENSITY", "EXEC-TIME"][w.len().min(2)..].join(", ");
            return Err(err(at, format!("missing {missing}; {usage}")));
        };
        // The easing first, then what follows it.
        let easing = ease_word(ease.first())?;
        if ease.len() > 1 {
            return Err(err(
                ease[1].0,
                format!("unexpected {:?} after the easing; {usage}", ease[1].1),
            ));
        }
        let units = what
            .1
            .trim_start_matches(['R', 'L', 'r', 'l'])
            .starts_with(|c: char| c.is_ascii_digit());
        let what_ref = if units {
            let c = Combination::parse(&what.1).map_err(|e| err(what.0, e.0))?;
            ExpressionRef::Units(c)
        } else {
            ExpressionRef::Named(what.1.to_ascii_lowercase())
        };
        let percent = "INTENSITY is a percentage, 0 to 100";
        let pct = number(intensity, "INTENSITY", percent)?;
        if !(0.0..=100.0).contains(&pct) {
            return Err(err(
                intensity.0,
                format!("INTENSITY {} is outside 0 to 100; {percent}", intensity.1),
            ));
        }
        Ok(ExpressionRecord {
            what: what_ref,
            intensity: pct as f32,
            duration_ms: exec_time(time)?,
            ease: easing,
        })
    }
}

impl fmt::Display for ExpressionRef {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ExpressionRef::Named(name) => f.write_str(name),
            ExpressionRef::Units(units) => write!(f, "{units}"),
        }
    }
}

/// `@ WHAT INTENSITY EXEC-TIME [EASE]`.
impl fmt::Display for ExpressionRecord {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let ExpressionRecord {
            what,
            intensity,
            duration_ms,
            ease,
        } = self;
        write!(
            f,
            "@ {what} {intensity} {duration_ms}{}",
            super::ease_suffix(*ease)
        )
    }
}
