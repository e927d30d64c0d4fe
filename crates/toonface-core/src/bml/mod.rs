//! The BML realizer: blocks from [`crate::protocol::bml`] scheduled
//! ([`mod@schedule`]), run against the engine's clock and reported back as
//! feedback.
//!
//! | module | owns |
//! | --- | --- |
//! | [`mod@schedule`] | sync points to times: references, constraints, defaults, speech marks |
//! | [`motion`] | gaze and head behaviours as offsets over time (the BML layer) |
//!
//! The realizer draws nothing and says nothing itself: each loop the
//! engine hands it the time and what the synthesizer reached, and takes
//! back [`Act`]s (expressions to blend, text to say), the BML layer's
//! offsets and the feedback lines with whom they are for. A point due at
//! a time fires in the loop nearest it; a point on a speech mark fires in
//! the loop that hears the mark (its feedback has the mark's own time).

mod fire;
pub mod motion;
pub mod schedule;
mod sequence;
mod voice;

use std::collections::{HashMap, VecDeque};

use crate::face::facs::{Combination, Term};
use crate::face::{Face, Motor};
use crate::protocol::bml::feedback::Predicted;
use crate::protocol::bml::{Block, Document, FacePart, Feedback, Warning, WarningType, What};
use crate::speech::SpeechEvent;
use motion::{Direction, Motion};
pub use schedule::{At, Elsewhere, Schedule, Scheduled, Voice, schedule};

/// Who sent a block: a client's number, or None for a script.
pub type Owner = Option<u64>;

/// How many ended blocks are kept for references from later ones.
pub const HISTORY: usize = 64;
/// How many blocks may wait (APPEND) at once.
pub const MAX_QUEUED: usize = 64;
/// How long a block's expressions take to let go when REPLACE ends it.
const RELEASE_MS: f64 = 300.0;

/// What the realizer asks of the engine.
#[derive(Debug, Clone, PartialEq)]
pub enum Act {
    /// Blend expression-layer entry `key` to `target` (0..=1) in `ms`
    /// (from `from` where given, else from where it is).
    Face {
        key: String,
        offsets: Vec<(Motor, f32)>,
        from: Option<f32>,
        target: f32,
        ms: f64,
    },
    /// Say `text` (a speech behaviour's start); the engine answers with
    /// [`Realizer::said`] or [`Realizer::unsaid`].
    Say {
        text: String,
        /// The clip that says it (the text is its transcript).
        clip: Option<String>,
        block: u64,
        behaviour: usize,
    },
    /// Stop speaking: REPLACE ended the block whose speech is being said.
    Hush,
}

/// What the realizer needs of the world when a block arrives or starts.
#[derive(Clone, Copy)]
pub struct World<'a> {
    pub face: &'a Face,
    pub voice: &'a dyn Voice,
    /// Where the viewer is (degrees), for `viewer` and `camera`.
    pub viewer: Direction,
}

impl std::fmt::Debug for World<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("World")
            .field("face", &self.face.design().name)
            .field("viewer", &self.viewer)
            .finish_non_exhaustive()
    }
}

/// A block with what it needs resolved: face parts to offsets, gaze
/// targets to directions.
#[derive(Debug, Clone)]
struct Ready {
    owner: Owner,
    block: Block,
    /// The behaviours left out of it (each with its warning), so a
    /// reference to one says why it cannot be met.
    left_out: Vec<String>,
    offsets: HashMap<usize, Vec<(Motor, f32)>>,
    targets: HashMap<usize, Direction>,
    /// What it waits for before it starts.
    wait: sequence::Wait,
}

/// A block that runs.
#[derive(Debug, Clone)]
struct Running {
    serial: u64,
    ready: Ready,
    /// Its start, seconds on the realizer's clock.
    start: f64,
    plan: Vec<Scheduled>,
    /// When each point of each planned behaviour fired.
    fired: Vec<Vec<Option<f64>>>,
    /// Speech behaviours said: utterance number to behaviour index.
    utterances: HashMap<u64, usize>,
    /// Marks heard: (behaviour index, point) to when.
    marks: HashMap<(usize, usize), f64>,
    /// Marks a cut speech never reached (behaviour index, point): they,
    /// and the points waiting on them, pass without being reported.
    cut: std::collections::HashSet<(usize, usize)>,
    /// Speeches asked of the voice whose `start` is told when its first
    /// word is heard (behaviour indices).
    unheard: std::collections::HashSet<usize>,
}

impl Running {
    fn id(&self) -> &str {
        &self.ready.block.id
    }

    fn character(&self) -> Option<String> {
        self.ready.block.character.clone()
    }

    fn done(&self) -> bool {
        self.fired.iter().flatten().all(Option::is_some)
    }

    /// Where point `p` of planned behaviour `k` is, on the clock: when it
    /// fired, or where it is expected.
    fn when(&self, k: usize, p: usize) -> f64 {
        self.fired[k][p].unwrap_or_else(|| self.start + self.plan[k].points[p].1.expected())
    }

    fn point(&self, behaviour: &str, sync: &str) -> Option<f64> {
        let i = self
            .ready
            .block
            .behaviours
            .iter()
            .position(|b| b.id == behaviour)?;
        let k = self.plan.iter().position(|s| s.index == i)?;
        let p = self.plan[k].points.iter().position(|(n, _)| n == sync)?;
        Some(self.when(k, p))
    }
}

/// An ended block: its id, and when each (behaviour, sync) point was.
type Ended = (String, HashMap<(String, String), f64>);

/// The blocks' sync points other blocks may refer to.
struct Known<'a> {
    running: &'a [Running],
    history: &'a VecDeque<Ended>,
}

impl Elsewhere for Known<'_> {
    fn speaking_until(&self) -> Option<f64> {
        voice::speaking_until(self.running)
    }

    fn global(&self, block: &str, behaviour: &str, sync: &str) -> Option<f64> {
        if let Some(r) = self.running.iter().find(|r| r.id() == block) {
            return r.point(behaviour, sync);
        }
        let (_, points) = self.history.iter().rev().find(|(id, _)| id == block)?;
        points
            .get(&(behaviour.to_string(), sync.to_string()))
            .copied()
    }
}

/// The realizer's state; see the module docs.
#[derive(Debug)]
pub struct Realizer {
    /// Half a loop, in seconds: a point fires in the loop nearest it.
    half_loop: f64,
    serial: u64,
    now: f64,
    running: Vec<Running>,
    queued: VecDeque<Ready>,
    history: VecDeque<Ended>,
    targets: HashMap<String, Direction>,
    motions: Vec<Motion>,
    /// The expression-layer key and offsets of the lasting faceShift.
    shift: Option<(String, Vec<(Motor, f32)>)>,
    acts: Vec<Act>,
    /// What this loop's behaviours ask of other blocks.
    ops: Vec<sequence::Asked>,
    out: Vec<(Owner, Feedback)>,
}

impl Realizer {
    pub fn new(loop_us: u64) -> Realizer {
        Realizer {
            half_loop: loop_us as f64 / 2e6,
            serial: 0,
            now: 0.0,
            running: Vec::new(),
            queued: VecDeque::new(),
            history: VecDeque::new(),
            targets: HashMap::new(),
            motions: Vec::new(),
            shift: None,
            acts: Vec::new(),
            ops: Vec::new(),
            out: Vec::new(),
        }
    }

    /// Names a gaze target (`! target NAME X Y`), or forgets it.
    pub fn set_target(&mut self, name: &str, at: Option<Direction>) {
        match at {
            Some(d) => self.targets.insert(name.to_string(), d),
            None => self.targets.remove(name),
        };
    }

    /// Blocks running or waiting.
    pub fn busy(&self) -> bool {
        !self.running.is_empty() || !self.queued.is_empty()
    }

    /// The ids of the blocks running, then of those waiting.
    pub fn blocks(&self) -> Vec<String> {
        let running = self.running.iter().map(|r| r.id().to_string());
        running
            .chain(self.queued.iter().map(|q| q.block.id.clone()))
            .collect()
    }

    pub fn take_acts(&mut self) -> Vec<Act> {
        std::mem::take(&mut self.acts)
    }

    /// Feedback lines, each with the owner of the block it is about.
    pub fn take_feedback(&mut self) -> Vec<(Owner, Feedback)> {
        std::mem::take(&mut self.out)
    }

    fn warn(&mut self, owner: Owner, w: Warning) {
        self.out.push((owner, Feedback::Warning(w)));
    }

    /// A document from `owner`, arriving at `now` (seconds on the clock).
    pub fn submit(&mut self, owner: Owner, doc: Document, now: f64, world: World) {
        self.now = self.now.max(now);
        let prefix = doc.block.as_ref().map(|b| format!("{}:", b.id));
        let mut left_out: Vec<String> = doc
            .warnings
            .iter()
            .filter_map(|w| Some(w.id.strip_prefix(prefix.as_deref()?)?.to_string()))
            .collect();
        for w in doc.warnings {
            self.warn(owner, w);
        }
        let Some(block) = doc.block else { return };
        let taken = self.running.iter().any(|r| r.id() == block.id)
            || self.queued.iter().any(|q| q.block.id == block.id);
        if taken {
            let text = format!(
                "a block with id {:?} is running or waiting; ids name one block at a time",
                block.id
            );
            self.warn(
                owner,
                Warning::new(block.id, WarningType::ImpossibleToSchedule, text),
            );
            return;
        }
        let Some(mut ready) = self.prepare(owner, block, world) else {
            return;
        };
        ready.left_out.append(&mut left_out);
        self.arrive(ready, world);
    }

    /// Resolves what each behaviour needs from the face and the targets;
    /// one that cannot have it is left out with a warning (and a required
    /// one takes the block: None).
    fn prepare(&mut self, owner: Owner, mut block: Block, world: World) -> Option<Ready> {
        let mut offsets = HashMap::new();
        let mut targets = HashMap::new();
        let mut keep = Vec::new();
        let mut left_out = Vec::new();
        let mut failed = None;
        for (i, b) in block.behaviours.iter().enumerate() {
            let got = match &b.what {
                What::Face { parts, .. } | What::FaceShift { parts, .. } => {
                    face_offsets(world.face, parts).map(|o| {
                        offsets.insert(keep.len(), o);
                    })
                }
                What::Gaze(g) | What::GazeShift(g) => self.target(&g.target, world).map(|d| {
                    targets.insert(keep.len(), (d.0 + g.offset.0, d.1 + g.offset.1));
                }),
                What::HeadDirectionShift { target } => self.target(target, world).map(|d| {
                    targets.insert(keep.len(), d);
                }),
                _ => Ok(()),
            };
            match got {
                Ok(()) => keep.push(i),
                Err(w) => {
                    let id = format!("{}:{}", block.id, b.id);
                    left_out.push(b.id.clone());
                    self.warn(owner, Warning::new(id, w.0, w.1));
                    if b.required {
                        failed.get_or_insert(b.id.clone());
                    }
                }
            }
        }
        if let Some(b) = failed {
            let text = format!(
                "block {} does not run: its required behaviour {b:?} cannot be",
                block.id
            );
            self.warn(
                owner,
                Warning::new(block.id, WarningType::ImpossibleToSchedule, text),
            );
            return None;
        }
        let all = std::mem::take(&mut block.behaviours);
        block.behaviours = keep.iter().map(|&i| all[i].clone()).collect();
        Some(Ready {
            owner,
            block,
            left_out,
            offsets,
            targets,
            wait: Default::default(),
        })
    }

    fn target(&self, name: &str, world: World) -> Result<Direction, (WarningType, String)> {
        match name {
            "viewer" | "camera" => Ok(world.viewer),
            _ => self.targets.get(name).copied().ok_or_else(|| {
                let mut names: Vec<&str> = self.targets.keys().map(String::as_str).collect();
                names.sort_unstable();
                names.insert(0, "viewer, camera");
                let text = format!(
                    "no target {name:?}; the targets are {} (! target NAME X Y defines one)",
                    names.join(", ")
                );
                (WarningType::NoSuchTarget, text)
            }),
        }
    }

    /// Schedules `ready` to start now and runs it (or warns why not).
    fn start(&mut self, ready: Ready, world: World) {
        let known = Known {
            running: &self.running,
            history: &self.history,
        };
        let s = schedule(&ready.block, &ready.left_out, self.now, world.voice, &known);
        let owner = ready.owner;
        for w in s.warnings {
            self.warn(owner, w);
        }
        if s.failed {
            return;
        }
        self.serial += 1;
        let r = Running {
            serial: self.serial,
            fired: s
                .behaviours
                .iter()
                .map(|b| vec![None; b.points.len()])
                .collect(),
            plan: s.behaviours,
            start: self.now,
            utterances: HashMap::new(),
            marks: HashMap::new(),
            cut: Default::default(),
            unheard: Default::default(),
            ready,
        };
        self.out.push((owner, prediction(&r)));
        let start = Feedback::Block {
            id: format!("{}:start", r.id()),
            global: self.now,
            character: r.character(),
        };
        self.out.push((owner, start));
        self.on_start(&r);
        self.running.push(r);
    }

    /// REPLACE: every block running ends now, and every waiting one is
    /// dropped.
    fn replace(&mut self, by: &str) {
        while !self.running.is_empty() {
            let r = &self.running[0];
            let all: Vec<usize> = (0..r.plan.len()).collect();
            if let Some((owner, w)) = r.ended_early(&all, &format!("replaced by {by}")) {
                self.warn(owner, w);
            }
            self.release(0, &all);
            let r = self.running.remove(0);
            self.end(r);
        }
        for q in std::mem::take(&mut self.queued) {
            let text = format!("block {} replaced everything before it started", by);
            self.warn(
                q.owner,
                Warning::new(q.block.id, WarningType::ImpossibleToSchedule, text),
            );
        }
    }

    /// A block's end: its feedback, and its times kept for later blocks.
    fn end(&mut self, r: Running) {
        let end = Feedback::Block {
            id: format!("{}:end", r.id()),
            global: self.now,
            character: r.character(),
        };
        self.out.push((r.ready.owner, end));
        let mut points = HashMap::new();
        for (k, s) in r.plan.iter().enumerate() {
            let b = &r.ready.block.behaviours[s.index];
            for (p, (name, _)) in s.points.iter().enumerate() {
                points.insert((b.id.clone(), name.clone()), r.when(k, p));
            }
        }
        self.history.push_back((r.id().to_string(), points));
        if self.history.len() > HISTORY {
            self.history.pop_front();
        }
    }

    /// The engine said block `block`'s speech `behaviour` as utterance
    /// `utterance`.
    pub fn said(&mut self, block: u64, behaviour: usize, utterance: u64) {
        if let Some(r) = self.running.iter_mut().find(|r| r.serial == block) {
            r.utterances.insert(utterance, behaviour);
        }
    }

    /// The synthesizer refused block `block`'s speech `behaviour`: its
    /// points pass at once, with a warning.
    pub fn unsaid(&mut self, block: u64, behaviour: usize, why: String) {
        let now = self.now;
        let Some(r) = self.running.iter_mut().find(|r| r.serial == block) else {
            return;
        };
        let b = &r.ready.block.behaviours[behaviour];
        let w = Warning::new(
            format!("{}:{}", r.ready.block.id, b.id),
            WarningType::CannotCreateBehavior,
            why,
        );
        let owner = r.ready.owner;
        r.unheard.remove(&behaviour);
        for p in 0..b.what.sync_names().len() {
            r.marks.insert((behaviour, p), now);
        }
        self.warn(owner, w);
    }

    /// The synthesizer reached `event` of utterance `utterance` at `at`
    /// (seconds on the clock).
    pub fn heard(&mut self, utterance: u64, at: f64, event: &SpeechEvent) {
        let mut warnings = Vec::new();
        let mut revised = Vec::new();
        let mut started = Vec::new();
        for r in &mut self.running {
            let Some(&i) = r.utterances.get(&utterance) else {
                continue;
            };
            let Some(k) = r.plan.iter().position(|s| s.index == i) else {
                continue;
            };
            let last = r.plan[k].points.len() - 1;
            let heard = matches!(event, SpeechEvent::Word(..) | SpeechEvent::Ended(_));
            if heard && r.unheard.remove(&i) {
                // The voice is heard: the speech starts here.
                r.fired[k][0] = Some(at);
                r.marks.insert((i, 0), at);
                let f = Feedback::Sync {
                    id: format!("{}:{}:start", r.id(), r.ready.block.behaviours[i].id),
                    time: at - r.start,
                    global: at,
                    character: r.character(),
                };
                started.push((r.ready.owner, f));
            }
            if matches!(event, SpeechEvent::Cut(_) | SpeechEvent::Stopped(_))
                && r.unheard.remove(&i)
            {
                // Cut before a word was heard: it never started, nor ends.
                r.cut.insert((i, 0));
                r.cut.insert((i, last));
            }
            let s = &r.plan[k];
            match event {
                SpeechEvent::Word(n, _) => {
                    for (m, &w) in s.mark_words.iter().enumerate() {
                        if w == *n {
                            r.marks.entry((i, m + 1)).or_insert(at);
                        }
                    }
                }
                // A speech cut short reached only the points it told, and
                // its end now; what waited on the others is dropped.
                SpeechEvent::Cut(why) | SpeechEvent::Stopped(why) => {
                    let unreached: Vec<usize> = (1..last)
                        .filter(|p| !r.marks.contains_key(&(i, *p)))
                        .collect();
                    r.cut.extend(unreached.iter().map(|&p| (i, p)));
                    r.marks.entry((i, last)).or_insert(at);
                    r.utterances.remove(&utterance);
                    warnings.extend(voice::cut_warnings(r, k, &unreached, why));
                }
                SpeechEvent::Ended(_) => {
                    for p in 1..=last {
                        r.marks.entry((i, p)).or_insert(at);
                    }
                }
                SpeechEvent::Timed { words_ms, total_ms } => {
                    if voice::retime(r, k, at, words_ms, *total_ms) {
                        revised.push((r.ready.owner, prediction(r)));
                    }
                }
                SpeechEvent::Started(_) => {}
            }
        }
        self.out.extend(started);
        for (owner, w) in warnings {
            self.warn(owner, w);
        }
        self.out.extend(revised);
    }
}

/// The expression-layer key of a face behaviour.
fn face_key(block: &str, behaviour: &str) -> String {
    format!("bml {block}:{behaviour}")
}

/// A face behaviour's offsets at full amount, through the face's FACS
/// table (lexemes are units too).
fn face_offsets(
    face: &Face,
    parts: &[FacePart],
) -> Result<Vec<(Motor, f32)>, (WarningType, String)> {
    let mut terms = Vec::new();
    for p in parts {
        match *p {
            FacePart::Lexeme(l) => terms.extend(l.units().into_iter().map(|(unit, side)| Term {
                unit,
                side,
                intensity: 1.0,
            })),
            FacePart::Facs { unit, side } => terms.push(Term {
                unit,
                side,
                intensity: 1.0,
            }),
        }
    }
    face.design()
        .facs
        .offsets(&Combination(terms))
        .map_err(|au| {
            let text = format!(
                "AU {au} is not in this face's FACS table; ? expressions lists its action units"
            );
            (WarningType::CannotCreateBehavior, text)
        })
}

/// A block's `predictionFeedback`: every planned point on the clock.
fn prediction(r: &Running) -> Feedback {
    let mut end = r.start;
    let behaviours = r
        .plan
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let b = &r.ready.block.behaviours[s.index];
            let syncs: Vec<(String, f64)> = (0..s.points.len())
                .map(|p| (s.points[p].0.clone(), r.when(k, p)))
                .collect();
            end = syncs.iter().map(|x| x.1).fold(end, f64::max);
            Predicted {
                element: b.what.element().to_string(),
                id: b.id.clone(),
                syncs,
            }
        })
        .collect();
    Feedback::Prediction {
        block: r.id().to_string(),
        start: r.start,
        end,
        behaviours,
    }
}

#[cfg(test)]
mod tests;
