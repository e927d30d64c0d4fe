//! A speech's schedule: its voice times its marks and end, a mark tied to
//! a time moves its start, and it never overlaps another speech.

use super::{Solver, gaps};
use crate::protocol::bml::{Constraint, TimeRef, WarningType, What};

impl Solver<'_> {
    /// A speech's points past its start are its voice's to time: one
    /// given (`end="3"`) is let go with a warning, and the speech runs.
    pub(super) fn speech_from_its_start(&mut self) {
        for i in 0..self.block.behaviours.len() {
            if !matches!(self.block.behaviours[i].what, What::Speech { .. }) {
                continue;
            }
            let (kept, voices): (Vec<_>, Vec<_>) = std::mem::take(&mut self.given[i])
                .into_iter()
                .partition(|(name, _)| name == "start");
            self.given[i] = kept;
            for (name, t) in voices {
                let text = format!(
                    "{name}=\"{t}\" is let go: a speech's {name} is its voice's to time; the speech runs from its start"
                );
                self.warn(Some(i), WarningType::ImpossibleToSchedule, text);
            }
        }
    }

    /// `<synchronize>` of a speech's mark with a time (seconds, or another
    /// block's point): the speech starts where the voice's estimate puts
    /// that mark at that time, or (with a warning) at the block's start
    /// when that would be before it.
    pub(super) fn speech_marks_at_times(&mut self) {
        for c in &self.block.constraints {
            let Constraint::Synchronize { id, points } = c else {
                continue;
            };
            let mark = points.iter().find_map(|t| match t {
                TimeRef::Sync {
                    block: None,
                    behaviour,
                    sync,
                    offset,
                } if sync != "start" => {
                    let i = self.index(behaviour)?;
                    let b = &self.block.behaviours[i];
                    let p = b.what.sync_names().iter().position(|n| n == sync)?;
                    matches!(b.what, What::Speech { .. }).then_some((i, p, *offset))
                }
                _ => None,
            });
            let time = points.iter().find_map(|t| match t {
                TimeRef::At(_) | TimeRef::Sync { block: Some(_), .. } => {
                    self.resolve(t).ok().flatten().map(|a| a.expected())
                }
                _ => None,
            });
            let (Some((i, p, offset)), Some(at)) = (mark, time) else {
                continue;
            };
            if self.given[i].iter().any(|(n, _)| n == "start") {
                continue;
            }
            let into: f64 = gaps(&self.block.behaviours[i].what, self.voice)[..p]
                .iter()
                .sum();
            let start = at - offset - into;
            if start < 0.0 {
                let text = format!(
                    "constraint {id}: the speech would have to start {:.3} s before its block for that point to be at {at:.3} s; it starts with the block",
                    -start
                );
                self.warn(Some(i), WarningType::ImpossibleToSchedule, text);
            }
            self.given[i].push(("start".to_string(), TimeRef::At(start.max(0.0))));
        }
    }

    /// The earliest start (seconds from the block's start) from `asked`
    /// at which a speech `len` long overlaps no other: the running blocks'
    /// and this block's speeches placed so far.
    pub(super) fn voice_free(&self, asked: f64, len: f64) -> f64 {
        let mut taken: Vec<(f64, f64)> = Vec::new();
        if let Some(until) = self.elsewhere.speaking_until() {
            taken.push((f64::NEG_INFINITY, until - self.start));
        }
        for (j, d) in self.done.iter().enumerate() {
            if let Some(d) = d
                && matches!(self.block.behaviours[j].what, What::Speech { .. })
            {
                let end = d.points[d.points.len() - 1].1.expected();
                taken.push((d.points[0].1.expected(), end));
            }
        }
        let mut start = asked;
        loop {
            let clash = taken
                .iter()
                .filter(|(a, b)| start < b - 1e-6 && start + len > a + 1e-6)
                .map(|(_, b)| *b)
                .reduce(f64::max);
            match clash {
                Some(end) if end > start => start = end,
                _ => return start,
            }
        }
    }
}
