//! How blocks follow one another: BML's APPEND and AsapRealizer's BMLA
//! sequencing (`appendAfter`, `chunkAfter`, `prependBefore`,
//! `chunkBefore`, `preplan` with `onStart` and `activate`, `interrupt`),
//! and the `parametervaluechange` that retunes a running behaviour.
//!
//! A block that must wait is kept with its [`Wait`]; each loop the first
//! waiting block whose wait holds starts, in the loop that makes it hold.

use std::collections::HashSet;

use super::motion::{Retune, Retuned};
use super::{Act, Owner, RELEASE_MS, Ready, Realizer, Running, World, face_key};
use crate::protocol::bml::{Change, Composition, Sequencing, Warning, WarningType, What};

/// What a waiting block waits for.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub(super) struct Wait {
    /// These blocks to have ended.
    pub ended: Vec<String>,
    /// These blocks to be ending (every behaviour past its relax) or ended.
    pub ending: Vec<String>,
    /// Preplanned and not yet activated.
    pub lurking: bool,
}

impl Wait {
    fn none(&self) -> bool {
        self.ended.is_empty() && self.ending.is_empty() && !self.lurking
    }
}

/// What a behaviour's start (or a block's, by its attributes) asks of
/// other blocks: who asked (`block` or `block:behaviour`, for warnings),
/// whose feedback it is, and what. Applied after the loop's points have
/// fired, in the same loop.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Asked {
    pub by: String,
    pub owner: Owner,
    pub op: Op,
}

#[derive(Debug, Clone, PartialEq)]
pub(super) enum Op {
    Interrupt {
        target: String,
        include: Vec<String>,
        exclude: Vec<String>,
    },
    Activate {
        target: String,
    },
    Change {
        block: String,
        behaviour: String,
        to: Change,
        /// The change's start and end, on the clock.
        from_t: f64,
        to_t: f64,
    },
}

impl Running {
    /// The warning for this block's planned behaviours `chosen` ended
    /// early (`why`: "interrupted by B"), naming those it had not
    /// finished; None when all had.
    pub(super) fn ended_early(&self, chosen: &[usize], why: &str) -> Option<(Owner, Warning)> {
        let unfinished: Vec<&str> = chosen
            .iter()
            .filter(|&&k| self.fired[k].iter().any(Option::is_none))
            .map(|&k| self.ready.block.behaviours[self.plan[k].index].id.as_str())
            .collect();
        if unfinished.is_empty() {
            return None;
        }
        let what = if chosen.len() == self.plan.len() {
            "the block"
        } else {
            "behaviours"
        };
        let text = format!(
            "{why}: {what} ended early; not done: {}",
            unfinished.join(", ")
        );
        let w = Warning::new(self.id(), WarningType::ImpossibleToSchedule, text);
        Some((self.ready.owner, w))
    }

    /// Every behaviour is past its relax (or its end, where it has none):
    /// what chunks after this block may start.
    fn ending(&self) -> bool {
        self.plan.iter().enumerate().all(|(k, s)| {
            let relax = s.points.iter().position(|(n, _)| n == "relax");
            let p = relax.unwrap_or(s.points.len() - 1);
            self.fired[k][p].is_some()
        })
    }
}

impl Realizer {
    fn running_id(&self, id: &str) -> Option<usize> {
        self.running.iter().position(|r| r.id() == id)
    }

    fn waiting_id(&self, id: &str) -> Option<usize> {
        self.queued.iter().position(|q| q.block.id == id)
    }

    fn known(&self, id: &str) -> bool {
        self.running_id(id).is_some()
            || self.waiting_id(id).is_some()
            || self.history.iter().any(|(h, _)| h == id)
    }

    /// Where `ready` goes: started now, or kept waiting with what it waits
    /// for (warnings for what cannot be waited on).
    pub(super) fn arrive(&mut self, mut ready: Ready, world: World) {
        let owner = ready.owner;
        let id = ready.block.id.clone();
        let seq: Sequencing = ready.block.sequencing.clone();
        if ready.block.composition == Composition::Replace {
            self.replace(&id);
        }
        let mut wait = Wait {
            lurking: seq.preplan,
            ..Wait::default()
        };
        if ready.block.composition == Composition::Append {
            // Every block before it that will run: those running, and
            // those waiting that are not preplanned.
            wait.ended
                .extend(self.running.iter().map(|r| r.id().to_string()));
            let waiting = self.queued.iter().filter(|q| !q.wait.lurking);
            wait.ended.extend(waiting.map(|q| q.block.id.clone()));
        }
        for (list, into, how) in [
            (&seq.append_after, &mut wait.ended, "appendAfter"),
            (&seq.chunk_after, &mut wait.ending, "chunkAfter"),
        ] {
            for other in list {
                if other == &id {
                    continue;
                }
                if !self.known(other) {
                    let text = format!(
                        "bmla:{how}: no block {other:?} is running, waiting or recently ended; not waited for"
                    );
                    self.warn(
                        owner,
                        Warning::new(&id, WarningType::ImpossibleToSchedule, text),
                    );
                } else if !into.contains(other) {
                    into.push(other.clone());
                }
            }
        }
        self.before(&id, owner, &seq.prepend_before, false);
        self.before(&id, owner, &seq.chunk_before, true);
        self.break_cycles(&id, owner, &mut wait);
        if wait.none() {
            return self.start(ready, world);
        }
        if self.queued.len() >= super::MAX_QUEUED {
            let text = format!(
                "{} blocks wait already; send it when some have ended",
                super::MAX_QUEUED
            );
            self.warn(
                owner,
                Warning::new(id, WarningType::ImpossibleToSchedule, text),
            );
            return;
        }
        ready.wait = wait;
        self.queued.push_back(ready);
    }

    /// `prependBefore` (or with `chunk`, `chunkBefore`): the waiting blocks
    /// in `targets` wait for block `id` too.
    fn before(&mut self, id: &str, owner: Owner, targets: &[String], chunk: bool) {
        let how = if chunk {
            "chunkBefore"
        } else {
            "prependBefore"
        };
        for t in targets {
            let why = if let Some(q) = self.queued.iter_mut().find(|q| &q.block.id == t) {
                let list = if chunk {
                    &mut q.wait.ending
                } else {
                    &mut q.wait.ended
                };
                if !list.iter().any(|x| x == id) {
                    list.push(id.to_string());
                }
                continue;
            } else if self.running_id(t).is_some() {
                format!(
                    "bmla:{how}: block {t:?} has started already; this block cannot come before it"
                )
            } else {
                format!("bmla:{how}: no block {t:?} is waiting; nothing to come before")
            };
            self.warn(
                owner,
                Warning::new(id, WarningType::ImpossibleToSchedule, why),
            );
        }
    }

    /// A wait on a block that (through others) waits on this one would
    /// never end: that part of it is let go, with a warning.
    fn break_cycles(&mut self, id: &str, owner: Owner, wait: &mut Wait) {
        let waits_on_me = |start: &str| {
            let mut seen = HashSet::new();
            let mut todo = vec![start.to_string()];
            while let Some(b) = todo.pop() {
                if b == id {
                    return true;
                }
                if !seen.insert(b.clone()) {
                    continue;
                }
                if let Some(q) = self.queued.iter().find(|q| q.block.id == b) {
                    todo.extend(q.wait.ended.iter().cloned());
                    todo.extend(q.wait.ending.iter().cloned());
                }
            }
            false
        };
        let mut cycle = Vec::new();
        for list in [&mut wait.ended, &mut wait.ending] {
            list.retain(|other| {
                let keep = !waits_on_me(other);
                if !keep {
                    cycle.push(other.clone());
                }
                keep
            });
        }
        for other in cycle {
            let text = format!(
                "block {other:?} waits (through its own waits) on this one: this one does not wait for it"
            );
            self.warn(
                owner,
                Warning::new(id, WarningType::ImpossibleToSchedule, text),
            );
        }
    }

    /// Whether a waiting block may start now.
    fn may_start(&self, w: &Wait) -> bool {
        if w.lurking {
            return false;
        }
        let gone = |id: &String| self.running_id(id).is_none() && self.waiting_id(id).is_none();
        w.ended.iter().all(gone)
            && w.ending.iter().all(|id| match self.running_id(id) {
                Some(i) => self.running[i].ending(),
                None => self.waiting_id(id).is_none(),
            })
    }

    /// Starts the first waiting block that may; false when none may.
    pub(super) fn start_next(&mut self, world: World) -> bool {
        let Some(i) = self.queued.iter().position(|q| self.may_start(&q.wait)) else {
            return false;
        };
        if let Some(next) = self.queued.remove(i) {
            self.start(next, world);
        }
        true
    }

    /// What a block's BMLA attributes do as it starts: interrupt some
    /// blocks, activate others.
    pub(super) fn on_start(&mut self, r: &Running) {
        let seq = &r.ready.block.sequencing;
        let interrupts = seq.interrupt.iter().map(|target| Op::Interrupt {
            target: target.clone(),
            include: Vec::new(),
            exclude: Vec::new(),
        });
        let activations = (seq.on_start.iter()).map(|target| Op::Activate {
            target: target.clone(),
        });
        for op in interrupts.chain(activations) {
            self.ops.push(Asked {
                by: r.id().to_string(),
                owner: r.ready.owner,
                op,
            });
        }
    }

    /// Applies what this loop's behaviours asked of other blocks.
    pub(super) fn apply_ops(&mut self, world: World) {
        for Asked { by, owner, op } in std::mem::take(&mut self.ops) {
            match op {
                Op::Interrupt {
                    target,
                    include,
                    exclude,
                } => self.interrupt_block(&by, owner, &target, &include, &exclude),
                Op::Activate { target } => self.activate(&by, owner, &target),
                Op::Change {
                    block,
                    behaviour,
                    to,
                    from_t,
                    to_t,
                } => {
                    let span = (from_t, to_t);
                    if let Err(text) = self.change(&block, &behaviour, &to, span, world) {
                        self.warn(
                            owner,
                            Warning::new(by, WarningType::CannotCreateBehavior, text),
                        );
                    }
                }
            }
        }
    }

    fn activate(&mut self, by: &str, owner: Owner, target: &str) {
        let running = self.running_id(target).is_some();
        let text = match self.queued.iter_mut().find(|q| q.block.id == target) {
            Some(q) if q.wait.lurking => {
                q.wait.lurking = false;
                return;
            }
            Some(_) => format!("block {target:?} is not preplanned; activating it does nothing"),
            None if running => {
                format!("block {target:?} has started already")
            }
            None => format!("no preplanned block {target:?} is waiting to be activated"),
        };
        self.warn(
            owner,
            Warning::new(by, WarningType::ImpossibleToSchedule, text),
        );
    }

    /// Ends block `target` now (only the behaviours `include` names, or
    /// all but `exclude`); a waiting one is dropped. What it had not
    /// reached is never reported.
    fn interrupt_block(
        &mut self,
        by: &str,
        owner: Owner,
        target: &str,
        include: &[String],
        exclude: &[String],
    ) {
        if let Some(i) = self.waiting_id(target) {
            if let Some(q) = self.queued.remove(i) {
                let text = format!("interrupted by {by} before it started; it does not run");
                let w = Warning::new(&q.block.id, WarningType::ImpossibleToSchedule, text);
                self.warn(q.owner, w);
            }
            return;
        }
        let Some(i) = self.running_id(target) else {
            let text = format!("no block {target:?} is running or waiting to interrupt");
            return self.warn(
                owner,
                Warning::new(by, WarningType::ImpossibleToSchedule, text),
            );
        };
        let r = &self.running[i];
        let chosen: Vec<usize> = (0..r.plan.len())
            .filter(|&k| {
                let id = &r.ready.block.behaviours[r.plan[k].index].id;
                (include.is_empty() || include.contains(id)) && !exclude.contains(id)
            })
            .collect();
        let ended = r.ended_early(&chosen, &format!("interrupted by {by}"));
        self.release(i, &chosen);
        let now = self.now;
        let r = &mut self.running[i];
        for &k in &chosen {
            for f in r.fired[k].iter_mut().filter(|f| f.is_none()) {
                *f = Some(now);
            }
            // What waits on an interrupted speech's points passes with it.
            let index = r.plan[k].index;
            if matches!(r.ready.block.behaviours[index].what, What::Speech { .. }) {
                let heard: Vec<usize> = (0..r.plan[k].points.len())
                    .filter(|p| !r.marks.contains_key(&(index, *p)))
                    .collect();
                r.cut.extend(heard.into_iter().map(|p| (index, p)));
            }
        }
        if let Some((owner, w)) = ended {
            self.warn(owner, w);
        }
    }

    /// Lets go of what block `i`'s planned behaviours `chosen` had started
    /// (expressions blend out, motions stop, a speech is hushed).
    pub(super) fn release(&mut self, i: usize, chosen: &[usize]) {
        let r = &self.running[i];
        let serial = r.serial;
        let indices: Vec<usize> = chosen.iter().map(|&k| r.plan[k].index).collect();
        self.motions.retain(|m| {
            m.block != serial
                || !indices.contains(&m.behaviour)
                || matches!(
                    m.kind,
                    super::motion::Kind::GazeShift { .. } | super::motion::Kind::HeadShift { .. }
                )
        });
        let mut acts = Vec::new();
        let mut hushed = Vec::new();
        for &k in chosen {
            let s = &r.plan[k];
            let b = &r.ready.block.behaviours[s.index];
            let started = r.fired[k][0].is_some();
            let finished = r.fired[k].iter().all(Option::is_some);
            if !started || finished {
                continue;
            }
            match b.what {
                What::Face { .. } => acts.push(Act::Face {
                    key: face_key(r.id(), &b.id),
                    offsets: r.ready.offsets.get(&s.index).cloned().unwrap_or_default(),
                    from: None,
                    target: 0.0,
                    ms: RELEASE_MS,
                }),
                What::Speech { .. } => {
                    acts.push(Act::Hush);
                    hushed.push(s.index);
                }
                _ => {}
            }
        }
        self.acts.extend(acts);
        let r = &mut self.running[i];
        r.utterances.retain(|_, b| !hushed.contains(b));
    }

    /// A `parametervaluechange`: block `block`'s behaviour `behaviour`
    /// retuned over `span` (clock seconds).
    fn change(
        &mut self,
        block: &str,
        behaviour: &str,
        to: &Change,
        span: (f64, f64),
        world: World,
    ) -> Result<(), String> {
        let i = self
            .running_id(block)
            .ok_or_else(|| format!("no block {block:?} is running"))?;
        let r = &self.running[i];
        let k = r
            .plan
            .iter()
            .position(|s| r.ready.block.behaviours[s.index].id == behaviour)
            .ok_or_else(|| format!("block {block} has no behaviour {behaviour:?} that runs"))?;
        let index = r.plan[k].index;
        if r.fired[k][0].is_none() || r.fired[k].iter().all(Option::is_some) {
            return Err(format!(
                "{block}:{behaviour} is not under way; only a running behaviour changes"
            ));
        }
        let b = &r.ready.block.behaviours[index];
        let serial = r.serial;
        let element = b.what.element();
        match (&b.what, to) {
            (What::Face { .. }, Change::Amount { initial, value }) => {
                let act = Act::Face {
                    key: face_key(block, behaviour),
                    offsets: r.ready.offsets.get(&index).cloned().unwrap_or_default(),
                    from: *initial,
                    target: *value,
                    ms: ((span.1 - span.0) * 1000.0).max(0.0),
                };
                self.acts.push(act);
                Ok(())
            }
            (What::Head { .. }, Change::Amount { initial, value }) => {
                let now = self.now;
                let m = self.motion_of(serial, index)?;
                let from = initial.unwrap_or_else(|| m.amount(now));
                m.retune = Some(Retune {
                    from_t: span.0,
                    to_t: span.1,
                    to: Retuned::Amount(from, *value),
                });
                Ok(())
            }
            (
                What::Gaze(_) | What::GazeShift(_) | What::HeadDirectionShift { .. },
                Change::Target(name),
            ) => {
                let d = self.target(name, world).map_err(|(_, why)| why)?;
                let now = self.now;
                let m = self.motion_of(serial, index)?;
                let here = match m.kind {
                    super::motion::Kind::Gaze { to, .. }
                    | super::motion::Kind::GazeShift { to, .. }
                    | super::motion::Kind::HeadShift { to, .. } => m.target(now, to),
                    super::motion::Kind::Head { .. } => (0.0, 0.0),
                };
                m.retune = Some(Retune {
                    from_t: span.0,
                    to_t: span.1,
                    to: Retuned::Target(here, d),
                });
                Ok(())
            }
            (_, Change::Amount { .. }) => Err(format!(
                "a {element} has no amount that changes; face and head behaviours do"
            )),
            (_, Change::Target(_)) => Err(format!(
                "a {element} has no target that changes; gaze, gazeShift and headDirectionShift do"
            )),
        }
    }

    fn motion_of(&mut self, serial: u64, index: usize) -> Result<&mut super::Motion, String> {
        self.motions
            .iter_mut()
            .find(|m| m.block == serial && m.behaviour == index)
            .ok_or_else(|| "its motion is over".to_string())
    }
}
