//! A block's sync points to times: every point is seconds from the
//! block's start, or a speech mark (known only when the synthesizer
//! reaches it) plus an offset. References, constraints, defaults for the
//! points left unsaid; what cannot be scheduled is a warning, and a
//! required behaviour that cannot be takes its block with it.

use std::collections::HashMap;

mod speech;

use crate::protocol::bml::{Behaviour, Block, Constraint, TimeRef, Warning, WarningType, What};

/// When a sync point is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum At {
    /// Seconds from the block's start.
    Block(f64),
    /// Speech behaviour `speech`'s point `point` (a mark or its end), plus
    /// `offset` seconds; `estimate` is where the mark is expected, in
    /// seconds from the block's start.
    Mark {
        speech: usize,
        point: usize,
        offset: f64,
        estimate: f64,
    },
}

impl At {
    /// Seconds from the block's start, as expected now.
    pub fn expected(self) -> f64 {
        match self {
            At::Block(t) => t,
            At::Mark {
                offset, estimate, ..
            } => estimate + offset,
        }
    }

    fn plus(self, dt: f64) -> At {
        match self {
            At::Block(t) => At::Block(t + dt),
            At::Mark {
                speech,
                point,
                offset,
                estimate,
            } => At::Mark {
                speech,
                point,
                offset: offset + dt,
                estimate,
            },
        }
    }
}

/// The speech estimate a schedule needs: the start (ms) of each word of a
/// text and its length.
pub trait Voice {
    fn estimate(&self, text: &str) -> (Vec<f64>, f64);
}

/// Where another block's sync point is, on the realizer's clock.
pub trait Elsewhere {
    fn global(&self, block: &str, behaviour: &str, sync: &str) -> Option<f64>;
    /// Until when (the realizer's clock) other blocks' speeches are
    /// expected to take the voice.
    fn speaking_until(&self) -> Option<f64> {
        None
    }
}

/// A behaviour with its points in time order.
#[derive(Debug, Clone, PartialEq)]
pub struct Scheduled {
    /// Its index in the block.
    pub index: usize,
    pub points: Vec<(String, At)>,
    /// For a speech: the word (1-based) each mark is before (past the
    /// last word: the end).
    pub mark_words: Vec<u32>,
}

/// The default length (s) of each gap between a behaviour's points.
fn gaps(what: &What, voice: &dyn Voice) -> Vec<f64> {
    match what {
        What::Face { .. } => vec![0.3, 1.0, 0.3],
        What::Gaze(_) => vec![0.2, 1.0, 0.2],
        What::Head { repetition, .. } => {
            let strokes = 0.3 * (*repetition as f64 - 1.0) + 0.1;
            vec![0.1, 0.05, 0.15, strokes, 0.05, 0.2]
        }
        What::FaceShift { .. } | What::GazeShift(_) | What::HeadDirectionShift { .. } => {
            vec![0.4]
        }
        What::Wait => vec![1.0],
        What::Interrupt { .. } | What::Activate { .. } => vec![0.0],
        What::Change { .. } => vec![0.5],
        What::Speech { text, marks, .. } => {
            let (words, total) = voice.estimate(text);
            let mut at = Vec::new();
            for (_, before) in marks {
                let n = voice.estimate(before).0.len();
                at.push(words.get(n).copied().unwrap_or(total) / 1000.0);
            }
            at.push(total / 1000.0);
            let mut last = 0.0;
            at.into_iter()
                .map(|t: f64| {
                    let g = (t - last).max(0.0);
                    last = t.max(last);
                    g
                })
                .collect()
        }
    }
}

/// What scheduling made of a block.
#[derive(Debug, Default)]
pub struct Schedule {
    pub behaviours: Vec<Scheduled>,
    pub warnings: Vec<Warning>,
    /// The block cannot run (a required part failed, or the whole).
    pub failed: bool,
}

struct Solver<'a> {
    block: &'a Block,
    /// Behaviours left out of the block before it was scheduled.
    left_out: &'a [String],
    voice: &'a dyn Voice,
    elsewhere: &'a dyn Elsewhere,
    /// The block's start on the realizer's clock (its expected start).
    start: f64,
    given: Vec<Vec<(String, TimeRef)>>,
    done: Vec<Option<Scheduled>>,
    dropped: Vec<bool>,
    out: Schedule,
}

/// Schedules `block`, to start at `start` (seconds, the realizer's clock).
pub fn schedule(
    block: &Block,
    left_out: &[String],
    start: f64,
    voice: &dyn Voice,
    elsewhere: &dyn Elsewhere,
) -> Schedule {
    let n = block.behaviours.len();
    let mut s = Solver {
        block,
        left_out,
        voice,
        elsewhere,
        start,
        given: block.behaviours.iter().map(|b| b.syncs.clone()).collect(),
        done: vec![None; n],
        dropped: vec![false; n],
        out: Schedule::default(),
    };
    s.speech_from_its_start();
    s.speech_marks_at_times();
    s.synchronize();
    s.solve();
    s.order_constraints();
    let mut out = s.out;
    out.behaviours = s.done.into_iter().flatten().collect();
    out
}

impl Solver<'_> {
    fn index(&self, id: &str) -> Option<usize> {
        self.block.behaviours.iter().position(|b| b.id == id)
    }

    fn warn(&mut self, b: Option<usize>, kind: WarningType, text: String) {
        let id = match b {
            Some(i) => format!("{}:{}", self.block.id, self.block.behaviours[i].id),
            None => self.block.id.clone(),
        };
        self.out.warnings.push(Warning::new(id, kind, text));
    }

    /// Behaviour `i` will not run; a required one takes the block.
    fn drop_behaviour(&mut self, i: usize, text: String) {
        if self.dropped[i] {
            return;
        }
        self.dropped[i] = true;
        self.done[i] = None;
        self.warn(Some(i), WarningType::ImpossibleToSchedule, text);
        if self.block.behaviours[i].required && !self.out.failed {
            self.out.failed = true;
            let text = format!(
                "block {} does not run: its required behaviour {:?} cannot be scheduled",
                self.block.id, self.block.behaviours[i].id
            );
            self.warn(None, WarningType::ImpossibleToSchedule, text);
        }
    }

    /// `<synchronize>`: every point after the first is given as the
    /// first (a speech mark or a point already given leads).
    fn synchronize(&mut self) {
        for c in &self.block.constraints {
            let Constraint::Synchronize { points, .. } = c else {
                continue;
            };
            let leads = |t: &TimeRef| match t {
                TimeRef::At(_) => true,
                TimeRef::Sync { block: Some(_), .. } => true,
                TimeRef::Sync {
                    behaviour, sync, ..
                } => self.index(behaviour).is_some_and(|i| {
                    matches!(self.block.behaviours[i].what, What::Speech { .. }) && sync != "start"
                        || self.given[i].iter().any(|(n, _)| n == sync)
                }),
            };
            let lead = points.iter().position(leads).unwrap_or(0);
            let Some(first) = points.get(lead).cloned() else {
                continue;
            };
            for (k, p) in points.iter().enumerate() {
                if k == lead {
                    continue;
                }
                let TimeRef::Sync {
                    block: None,
                    behaviour,
                    sync,
                    offset,
                } = p
                else {
                    continue;
                };
                let Some(i) = self.index(behaviour) else {
                    continue;
                };
                let speech = matches!(self.block.behaviours[i].what, What::Speech { .. });
                if self.given[i].iter().any(|(n, _)| n == sync) || speech && sync != "start" {
                    // Both given, or a speech's own mark (the voice's to
                    // time): checked once everything has a time.
                    continue;
                }
                let t = match &first {
                    TimeRef::At(t) => TimeRef::At(t - offset),
                    TimeRef::Sync {
                        block,
                        behaviour,
                        sync,
                        offset: o,
                    } => TimeRef::Sync {
                        block: block.clone(),
                        behaviour: behaviour.clone(),
                        sync: sync.clone(),
                        offset: o - offset,
                    },
                };
                self.given[i].push((sync.clone(), t));
            }
        }
    }

    /// Where a reference points, once its behaviour has times: Ok(None)
    /// while it has not.
    fn resolve(&self, t: &TimeRef) -> Result<Option<At>, String> {
        match t {
            TimeRef::At(t) => Ok(Some(At::Block(*t))),
            TimeRef::Sync {
                block: Some(other),
                behaviour,
                sync,
                offset,
            } if *other != self.block.id => match self.elsewhere.global(other, behaviour, sync) {
                Some(g) => Ok(Some(At::Block(g - self.start + offset))),
                None => Err(format!(
                    "{other}:{behaviour}:{sync} is not a sync point of a block running or recently ended"
                )),
            },
            TimeRef::Sync {
                behaviour,
                sync,
                offset,
                ..
            } => {
                let Some(i) = self.index(behaviour) else {
                    if self.left_out.contains(behaviour) {
                        return Err(format!(
                            "{behaviour}:{sync}: {behaviour} was left out of the block (its own warning says why), so this cannot be met"
                        ));
                    }
                    return Err(format!(
                        "{behaviour}:{sync}: this block has no behaviour {behaviour:?}"
                    ));
                };
                let names = self.block.behaviours[i].what.sync_names();
                let Some(p) = names.iter().position(|n| n == sync) else {
                    return Err(format!(
                        "{behaviour}:{sync}: {behaviour} has no sync point {sync:?}; it has {}",
                        names.join(", ")
                    ));
                };
                if self.dropped[i] {
                    return Err(format!("{behaviour}:{sync}: {behaviour} does not run"));
                }
                let speech = matches!(self.block.behaviours[i].what, What::Speech { .. });
                Ok(self.done[i].as_ref().map(|s| match s.points[p].1 {
                    // A speech starts when its voice is heard: what is
                    // tied to its start waits for that, as for its marks.
                    At::Block(t) if speech && p == 0 => At::Mark {
                        speech: i,
                        point: 0,
                        offset: *offset,
                        estimate: t,
                    },
                    at => at.plus(*offset),
                }))
            }
        }
    }

    /// Gives every behaviour its times, as their references allow.
    fn solve(&mut self) {
        loop {
            let mut progress = false;
            for i in 0..self.block.behaviours.len() {
                if self.done[i].is_some() || self.dropped[i] {
                    continue;
                }
                let mut known = Vec::new();
                let mut waiting = false;
                for (name, t) in self.given[i].clone() {
                    match self.resolve(&t) {
                        Ok(Some(at)) => known.push((name, at)),
                        Ok(None) => waiting = true,
                        Err(why) => {
                            self.drop_behaviour(i, format!("{name}=\"{t}\": {why}"));
                            progress = true;
                            break;
                        }
                    }
                }
                if waiting || self.dropped[i] {
                    continue;
                }
                progress = true;
                match self.place(i, &known) {
                    Ok((s, note)) => {
                        self.done[i] = Some(s);
                        if let Some(text) = note {
                            self.warn(Some(i), WarningType::ImpossibleToSchedule, text);
                        }
                    }
                    Err(why) => self.drop_behaviour(i, why),
                }
            }
            if !progress {
                break;
            }
        }
        let stuck: Vec<usize> = (0..self.block.behaviours.len())
            .filter(|&i| self.done[i].is_none() && !self.dropped[i])
            .collect();
        let names: Vec<&str> = stuck
            .iter()
            .map(|&i| self.block.behaviours[i].id.as_str())
            .collect();
        let text = format!(
            "its sync points refer to each other in a cycle ({}); nothing fixes their times",
            names.join(" → ")
        );
        for i in stuck {
            self.drop_behaviour(i, text.clone());
        }
    }

    /// Behaviour `i`'s points from the `known` ones and its default gaps,
    /// and what it had to give up (a speech moved after another).
    fn place(
        &self,
        i: usize,
        known: &[(String, At)],
    ) -> Result<(Scheduled, Option<String>), String> {
        let b: &Behaviour = &self.block.behaviours[i];
        let names = b.what.sync_names();
        let gaps = gaps(&b.what, self.voice);
        let cum: Vec<f64> = std::iter::once(0.0)
            .chain(gaps.iter().scan(0.0, |s, g| {
                *s += g;
                Some(*s)
            }))
            .collect();
        let mut at: Vec<Option<At>> = vec![None; names.len()];
        let speech = matches!(b.what, What::Speech { .. });
        for (name, t) in known {
            let p = names.iter().position(|n| n == name).unwrap_or(0);
            if speech && p > 0 {
                return Err(format!(
                    "{name} is the synthesizer's to time; a speech takes only start"
                ));
            }
            if let Some(prev) = at[p]
                && (prev.expected() - t.expected()).abs() > 1e-3
            {
                return Err(format!(
                    "{name} is asked at {:.3} s and at {:.3} s",
                    prev.expected(),
                    t.expected()
                ));
            }
            at[p] = Some(*t);
        }
        if at.iter().all(Option::is_none) {
            at[0] = Some(At::Block(0.0));
        }
        let mut points = fill(&names, &at, &cum);
        let mut note = None;
        if speech {
            let len = cum[cum.len() - 1];
            let asked = points[0].1.expected();
            let start = self.voice_free(asked, len);
            if start > asked + 1e-6 {
                let given = !self.given[i].is_empty();
                let text = format!(
                    "it would overlap another speech (the face has one voice) from {asked:.3} s to {start:.3} s"
                );
                if given && b.required {
                    return Err(format!(
                        "{text}; a required speech must start where it is given"
                    ));
                }
                if given {
                    note = Some(format!("{text}; it starts after that one"));
                }
                points[0].1 = points[0].1.plus(start - asked);
            }
            // The marks and the end are the synthesizer's.
            let start = points[0].1;
            for (p, point) in points.iter_mut().enumerate().skip(1) {
                point.1 = At::Mark {
                    speech: i,
                    point: p,
                    offset: 0.0,
                    estimate: start.plus(cum[p]).expected(),
                };
            }
        }
        check(&mut points, &at)?;
        let mark_words = match &b.what {
            What::Speech { marks, .. } => marks
                .iter()
                .map(|(_, before)| self.voice.estimate(before).0.len() as u32 + 1)
                .collect(),
            _ => Vec::new(),
        };
        let s = Scheduled {
            index: i,
            points,
            mark_words,
        };
        Ok((s, note))
    }

    /// The time of a reference within the block, once scheduled.
    fn time_of(&self, t: &TimeRef) -> Option<(Option<usize>, f64)> {
        match t {
            TimeRef::Sync {
                block: None,
                behaviour,
                ..
            } => {
                let i = self.index(behaviour)?;
                Some((Some(i), self.resolve(t).ok()??.expected()))
            }
            _ => Some((None, self.resolve(t).ok()??.expected())),
        }
    }

    /// `<before>`, `<after>` and the synchronizations left to check: a
    /// behaviour whose own points were all left unsaid moves to keep
    /// them; otherwise it cannot be scheduled.
    fn order_constraints(&mut self) {
        for c in &self.block.constraints {
            let (id, reference, points, sign) = match c {
                Constraint::Before {
                    id,
                    reference,
                    points,
                } => (id, Some(reference), points, -1.0),
                Constraint::After {
                    id,
                    reference,
                    points,
                } => (id, Some(reference), points, 1.0),
                Constraint::Synchronize { id, points } => (id, points.first(), points, 0.0),
            };
            let Some(reference) = reference else { continue };
            let Some((_, r)) = self.time_of(reference) else {
                let text =
                    format!("constraint {id}: {reference} has no time; the constraint is left out");
                let id = format!("{}:{id}", self.block.id);
                self.out
                    .warnings
                    .push(Warning::new(id, WarningType::ImpossibleToSchedule, text));
                continue;
            };
            let points: Vec<&TimeRef> = points.iter().filter(|p| *p != reference).collect();
            for p in points {
                let Some((Some(i), t)) = self.time_of(p) else {
                    continue;
                };
                let miss = if sign < 0.0 {
                    t - r
                } else if sign > 0.0 {
                    r - t
                } else {
                    (t - r).abs()
                };
                if miss <= 1e-3 {
                    continue;
                }
                let free = self.given[i].is_empty()
                    && !matches!(self.block.behaviours[i].what, What::Speech { .. });
                if free && sign != 0.0 {
                    let shift = -sign * -miss;
                    if let Some(s) = self.done[i].as_mut() {
                        for point in &mut s.points {
                            point.1 = point.1.plus(shift);
                        }
                    }
                    continue;
                }
                let rel = match sign {
                    s if s < 0.0 => "before",
                    s if s > 0.0 => "after",
                    _ => "at",
                };
                self.drop_behaviour(
                    i,
                    format!(
                        "constraint {id}: {p} ({t:.3} s) cannot be {rel} {reference} ({r:.3} s)"
                    ),
                );
            }
        }
    }
}

/// Every point's time: those given, and the rest from the default gaps
/// (`cum`: each point's distance from the first at the defaults) before,
/// between (in proportion) and after them.
fn fill(names: &[String], at: &[Option<At>], cum: &[f64]) -> Vec<(String, At)> {
    let given: Vec<usize> = (0..names.len()).filter(|&p| at[p].is_some()).collect();
    let (first, last) = (given[0], given[given.len() - 1]);
    let mut points = Vec::new();
    for p in 0..names.len() {
        let t = match at[p] {
            Some(t) => t,
            None if p < first => {
                // Back from the first point given, squeezed in
                // proportion when the block's start comes first.
                let a = at[first].unwrap_or(At::Block(0.0));
                let back = cum[first] - cum[p];
                let room = a.expected();
                if back > room && cum[first] > 0.0 {
                    a.plus(-(room * back / cum[first]).max(0.0))
                } else {
                    a.plus(-back)
                }
            }
            None if p > last => at[last].unwrap_or(At::Block(0.0)).plus(cum[p] - cum[last]),
            None => {
                let lo = *given.iter().rev().find(|&&g| g < p).unwrap_or(&first);
                let hi = *given.iter().find(|&&g| g > p).unwrap_or(&last);
                let (a, z) = (
                    at[lo].unwrap_or(At::Block(0.0)),
                    at[hi].unwrap_or(At::Block(0.0)),
                );
                let span = cum[hi] - cum[lo];
                let f = if span > 0.0 {
                    (cum[p] - cum[lo]) / span
                } else {
                    0.0
                };
                a.plus((z.expected() - a.expected()) * f)
            }
        };
        points.push((names[p].clone(), t));
    }
    points
}

/// Points left unsaid before the block's start move to it; a given one
/// there, one past the longest a block may run, or points out of order
/// cannot be scheduled.
fn check(points: &mut [(String, At)], at: &[Option<At>]) -> Result<(), String> {
    for (p, (name, t)) in points.iter_mut().enumerate() {
        let e = t.expected();
        if e < -1e-9 && at[p].is_none() {
            // A point left unsaid before the block's start: there.
            *t = t.plus(-e);
        } else if e < -1e-9 {
            return Err(format!(
                "{name} would be at {e:.3} s, before its block starts"
            ));
        }
        if e > crate::protocol::bml::MAX_SECONDS {
            return Err(format!(
                "{name} would be at {e:.0} s, past the longest a block may run"
            ));
        }
    }
    for w in points.windows(2) {
        if w[1].1.expected() < w[0].1.expected() - 1e-6 {
            return Err(format!(
                "{} ({:.3} s) would come before {} ({:.3} s)",
                w[1].0,
                w[1].1.expected(),
                w[0].0,
                w[0].1.expected()
            ));
        }
    }
    Ok(())
}

/// Times of a block's behaviours by id, for references from elsewhere.
pub fn by_id(block: &Block, s: &Schedule) -> HashMap<(String, String), f64> {
    let mut out = HashMap::new();
    for b in &s.behaviours {
        for (name, at) in &b.points {
            out.insert(
                (block.behaviours[b.index].id.clone(), name.clone()),
                at.expected(),
            );
        }
    }
    out
}
