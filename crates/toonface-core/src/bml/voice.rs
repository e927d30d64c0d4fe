//! The face's one voice: a speech that would overlap another waits for
//! it, and one cut short tells what it did not say.

use super::{At, Owner, Realizer, Running};
use crate::protocol::bml::{Warning, WarningType, What};

impl Running {
    /// Its speeches not yet over: (planned index, start, end) on the clock,
    /// as they are expected now.
    pub(super) fn speeches(&self) -> impl Iterator<Item = (usize, f64, f64)> + '_ {
        self.plan.iter().enumerate().filter_map(|(k, s)| {
            let b = &self.ready.block.behaviours[s.index];
            let last = s.points.len() - 1;
            let over = self.fired[k][last].is_some() || self.marks.contains_key(&(s.index, last));
            (matches!(b.what, What::Speech { .. }) && !over)
                .then(|| (k, self.when(k, 0), self.when(k, last)))
        })
    }

    /// Whether one of its speeches is being said (started, its end not
    /// heard).
    fn saying(&self) -> bool {
        self.speeches().any(|(k, _, _)| self.fired[k][0].is_some())
    }
}

/// Until when (clock seconds) the speeches of the `running` blocks, said
/// or still to say, are expected to take the voice.
pub(super) fn speaking_until(running: &[Running]) -> Option<f64> {
    running
        .iter()
        .flat_map(|r| r.speeches().map(|(_, _, end)| end))
        .reduce(f64::max)
}

impl Realizer {
    /// Whether a speech is being said: another one waits for it to end.
    pub(super) fn voice_busy(&self) -> bool {
        self.running.iter().any(Running::saying)
    }
}

/// The voice rendered block `r`'s speech (planned behaviour `k`), whose
/// sound starts at `at` (clock seconds): its marks and end are expected
/// where the voice put them, in every point that waits on them. Whether
/// anything moved.
pub(super) fn retime(r: &mut Running, k: usize, at: f64, words_ms: &[f64], total_ms: f64) -> bool {
    let speech = r.plan[k].index;
    let from_start = at - r.start;
    let last = r.plan[k].points.len() - 1;
    let new: Vec<f64> = (1..=last)
        .map(|p| {
            let ms = match r.plan[k].mark_words.get(p - 1) {
                Some(&w) if p < last => words_ms.get(w as usize - 1).copied().unwrap_or(total_ms),
                _ => total_ms,
            };
            from_start + ms / 1000.0
        })
        .collect();
    let mut moved = false;
    for s in &mut r.plan {
        for (_, t) in &mut s.points {
            if let At::Mark {
                speech: sp,
                point,
                estimate,
                ..
            } = t
                && *sp == speech
                && *point >= 1
            {
                let e = new[*point - 1];
                moved |= (*estimate - e).abs() > 1e-4;
                *estimate = e;
            }
        }
    }
    moved
}

/// The warnings for block `r`'s speech (planned behaviour `k`) cut
/// short before its marks `unreached`: one naming the speech, one for
/// each behaviour that waited on one of them and had not started.
pub(super) fn cut_warnings(
    r: &Running,
    k: usize,
    unreached: &[usize],
    why: &str,
) -> Vec<(Owner, Warning)> {
    let block = r.id();
    let speech = r.plan[k].index;
    let names = |p: &usize| r.plan[k].points[*p].0.clone();
    let behaviour = |b: usize| &r.ready.block.behaviours[r.plan[b].index].id;
    let not_reached: Vec<String> = unreached.iter().map(names).collect();
    let mut text = format!("speech {} was cut short ({why})", behaviour(k));
    if !not_reached.is_empty() {
        text.push_str(&format!("; not reached: {}", not_reached.join(", ")));
    }
    let mut out = vec![(
        r.ready.owner,
        Warning::new(
            format!("{block}:{}", behaviour(k)),
            WarningType::ImpossibleToSchedule,
            text,
        ),
    )];
    for (b, s) in r.plan.iter().enumerate() {
        if b == k || r.fired[b][0].is_some() {
            continue;
        }
        let waited = s.points.iter().find_map(|(_, at)| match at {
            At::Mark {
                speech: sp, point, ..
            } if *sp == speech && unreached.contains(point) => Some(names(point)),
            _ => None,
        });
        if let Some(mark) = waited {
            let text = format!(
                "dropped: it waited on {}:{mark}, which the cut speech never reached",
                behaviour(k)
            );
            out.push((
                r.ready.owner,
                Warning::new(
                    format!("{block}:{}", behaviour(b)),
                    WarningType::ImpossibleToSchedule,
                    text,
                ),
            ));
        }
    }
    out
}
