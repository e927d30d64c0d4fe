//! The realizer's loop: points fire when due, and what each sets going.

use super::motion::{self, Kind, Motion};
use super::sequence::{Asked, Op};
use super::{Act, At, Owner, Realizer, Running, World, face_key};
use crate::face::Motor;
use crate::protocol::bml::{Behaviour, Feedback, What};

/// What a firing point needs of its behaviour: the behaviour, its block's
/// serial and id, its times from the start it fired at, its offsets and
/// target.
struct Firing {
    behaviour: Behaviour,
    index: usize,
    serial: u64,
    block: String,
    times: Vec<f64>,
    offsets: Vec<(Motor, f32)>,
    target: motion::Direction,
}

impl Firing {
    /// Milliseconds from point `a` to point `z`.
    fn gap(&self, a: usize, z: usize) -> f64 {
        ((self.times[z] - self.times[a]) * 1000.0).max(0.0)
    }

    fn motion(&self, kind: Kind) -> Motion {
        Motion {
            block: self.serial,
            behaviour: self.index,
            kind,
            times: self.times.clone(),
            retune: None,
        }
    }
}

impl Realizer {
    /// One loop at `now` (seconds on the clock): fires the points that are
    /// due, ends the blocks that are done, starts waiting ones.
    pub fn tick(&mut self, now: f64, world: World) {
        self.now = self.now.max(now);
        loop {
            let mut fired = Vec::new();
            for k in 0..self.running.len() {
                self.fire(k, &mut fired);
            }
            fired.sort_by(|a: &(f64, Owner, Feedback), b| a.0.total_cmp(&b.0));
            for (_, owner, f) in fired {
                self.out.push((owner, f));
            }
            self.apply_ops(world);
            let (done, running): (Vec<Running>, Vec<Running>) = std::mem::take(&mut self.running)
                .into_iter()
                .partition(Running::done);
            self.running = running;
            let ended = !done.is_empty();
            for r in done {
                self.end(r);
            }
            // What waits starts in the loop its wait comes to hold.
            if !self.start_next(world) && !ended {
                break;
            }
        }
        let t = self.now;
        self.motions.retain(|m| !m.over(t));
    }

    /// Fires block `k`'s due points, in each behaviour's order.
    fn fire(&mut self, k: usize, fired: &mut Vec<(f64, Owner, Feedback)>) {
        for b in 0..self.running[k].plan.len() {
            loop {
                let r = &self.running[k];
                let Some(p) = r.fired[b].iter().position(Option::is_none) else {
                    break;
                };
                if let At::Mark { speech, point, .. } = r.plan[b].points[p].1
                    && r.cut.contains(&(speech, point))
                {
                    // Waiting on a mark a cut speech never reached: it
                    // passes unreported; what it would end, ends.
                    let now = self.now;
                    self.running[k].fired[b][p] = Some(now);
                    if p > 0 {
                        self.act(k, b, p);
                    }
                    continue;
                }
                let speech = matches!(
                    r.ready.block.behaviours[r.plan[b].index].what,
                    What::Speech { .. }
                );
                if p == 0 && speech && self.voice_busy() {
                    // The face has one voice: this speech starts when the
                    // one being said ends.
                    break;
                }
                let Some(at) = self.due(r, b, p) else { break };
                let r = &mut self.running[k];
                r.fired[b][p] = Some(at);
                if p == 0 && speech {
                    // Told when the voice is heard saying it, not when it
                    // is asked to.
                    r.unheard.insert(r.plan[b].index);
                    self.act(k, b, p);
                    continue;
                }
                let name = &r.plan[b].points[p].0;
                let id = format!(
                    "{}:{}:{}",
                    r.id(),
                    r.ready.block.behaviours[r.plan[b].index].id,
                    name
                );
                let f = Feedback::Sync {
                    id,
                    time: at - r.start,
                    global: at,
                    character: r.character(),
                };
                fired.push((at, r.ready.owner, f));
                self.act(k, b, p);
            }
        }
    }

    /// When point `p` of planned behaviour `b` happens, if it is due by
    /// now.
    fn due(&self, r: &Running, b: usize, p: usize) -> Option<f64> {
        let own = r.plan[b].index;
        match r.plan[b].points[p].1 {
            At::Block(t) => (self.now + self.half_loop >= r.start + t).then_some(self.now),
            At::Mark {
                speech,
                point,
                offset,
                estimate,
            } => match r.marks.get(&(speech, point)) {
                // The speech's own mark: when the synthesizer reached it.
                Some(&m) if speech == own && offset == 0.0 => Some(m),
                Some(&m) => (self.now + self.half_loop >= m + offset).then_some(self.now),
                None if offset < 0.0 => {
                    let t = r.start + estimate + offset;
                    (self.now + self.half_loop >= t).then_some(self.now)
                }
                None => None,
            },
        }
    }

    /// What point `p` of block `k`'s planned behaviour `b` sets going.
    fn act(&mut self, k: usize, b: usize, p: usize) {
        let r = &self.running[k];
        let s = &r.plan[b];
        let name = s.points[p].0.clone();
        // The behaviour's times, from the start it fired at.
        let t0 = r.fired[b][0].unwrap_or(self.now);
        let e0 = s.points[0].1.expected();
        let f = Firing {
            behaviour: r.ready.block.behaviours[s.index].clone(),
            index: s.index,
            serial: r.serial,
            block: r.id().to_string(),
            times: s
                .points
                .iter()
                .map(|(_, at)| t0 + at.expected() - e0)
                .collect(),
            offsets: r.ready.offsets.get(&s.index).cloned().unwrap_or_default(),
            target: r.ready.targets.get(&s.index).copied().unwrap_or_default(),
        };
        match (&f.behaviour.what, name.as_str()) {
            (What::Face { amount, .. }, "start") => self.acts.push(Act::Face {
                key: face_key(&f.block, &f.behaviour.id),
                offsets: f.offsets.clone(),
                from: None,
                target: *amount,
                ms: f.gap(0, 1),
            }),
            (What::Face { .. }, "relax") => self.acts.push(Act::Face {
                key: face_key(&f.block, &f.behaviour.id),
                offsets: f.offsets.clone(),
                from: None,
                target: 0.0,
                ms: f.gap(2, 3),
            }),
            (What::FaceShift { amount, .. }, "start") => self.face_shift(&f, *amount),
            (What::Speech { text, clip, .. }, "start") => self.acts.push(Act::Say {
                text: text.clone(),
                clip: clip.clone(),
                block: f.serial,
                behaviour: f.index,
            }),
            (
                What::Interrupt {
                    target,
                    include,
                    exclude,
                },
                "start",
            ) => self.ask(
                &f,
                r.ready.owner,
                Op::Interrupt {
                    target: target.clone(),
                    include: include.clone(),
                    exclude: exclude.clone(),
                },
            ),
            (What::Activate { target }, "start") => self.ask(
                &f,
                r.ready.owner,
                Op::Activate {
                    target: target.clone(),
                },
            ),
            (
                What::Change {
                    block,
                    behaviour,
                    to,
                },
                "start",
            ) => self.ask(
                &f,
                r.ready.owner,
                Op::Change {
                    block: block.clone(),
                    behaviour: behaviour.clone(),
                    to: to.clone(),
                    from_t: f.times[0],
                    to_t: f.times[f.times.len() - 1],
                },
            ),
            (_, "start") => self.start_motion(&f),
            _ => {}
        }
    }

    /// Behaviour `f` asks `op` of another block.
    fn ask(&mut self, f: &Firing, owner: Owner, op: Op) {
        let by = format!("{}:{}", f.block, f.behaviour.id);
        self.ops.push(Asked { by, owner, op });
    }

    /// A `faceShift` starts: the one before it lets go as it comes in.
    fn face_shift(&mut self, f: &Firing, amount: f32) {
        let key = format!("bml shift {}:{}", f.block, f.behaviour.id);
        if let Some((old, was)) = self.shift.replace((key.clone(), f.offsets.clone())) {
            self.acts.push(Act::Face {
                key: old,
                offsets: was,
                from: None,
                target: 0.0,
                ms: f.gap(0, 1),
            });
        }
        self.acts.push(Act::Face {
            key,
            offsets: f.offsets.clone(),
            from: None,
            target: amount,
            ms: f.gap(0, 1),
        });
    }

    /// A gaze or head behaviour starts: its motion goes on the BML layer
    /// (a lasting one from where the one before it was going).
    fn start_motion(&mut self, f: &Firing) {
        let kind = match f.behaviour.what {
            What::Gaze(ref g) => Kind::Gaze {
                to: f.target,
                with_head: g.with_head,
            },
            What::GazeShift(ref g) => Kind::GazeShift {
                from: self.lasting(|m, t| match m.kind {
                    Kind::GazeShift { to, with_head, .. } => Some((m.target(t, to), with_head)),
                    _ => None,
                }),
                to: f.target,
                with_head: g.with_head,
            },
            What::HeadDirectionShift { .. } => Kind::HeadShift {
                from: self.lasting(|m, t| match m.kind {
                    Kind::HeadShift { to, .. } => Some(m.target(t, to)),
                    _ => None,
                }),
                to: f.target,
            },
            What::Head {
                lexeme,
                repetition,
                amount,
            } => Kind::Head {
                lexeme,
                repetition,
                amount,
            },
            _ => return,
        };
        self.motions.push(f.motion(kind));
    }

    /// Takes the lasting motion `pick` recognizes off the layer, and says
    /// where it was going.
    fn lasting<T>(&mut self, pick: impl Fn(&Motion, f64) -> Option<T>) -> Option<T> {
        let t = self.now;
        let i = self.motions.iter().position(|m| pick(m, t).is_some())?;
        pick(&self.motions.remove(i), t)
    }

    /// The BML layer's offsets now, over `below` (see [`motion::offsets`]).
    pub fn offsets(&self, below: &[f32; Motor::COUNT]) -> [f32; Motor::COUNT] {
        motion::offsets(&self.motions, self.now, below)
    }

    /// The motors the BML layer moves now.
    pub fn moving(&self) -> impl Iterator<Item = Motor> + '_ {
        self.motions
            .iter()
            .flat_map(|m| motion::motors(&m.kind).iter().copied())
    }
}
