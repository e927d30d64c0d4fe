//! The engine: one face's step of the Animator's main loop (section 3.4),
//! and the face's state between steps: the scheduler, the layers, speech,
//! BML, the loop clock and the statistics.
//!
//! [`Engine::tick`] (or its parts, as a stage calls them) is the only
//! place where records are applied, slices executed, speech advanced and
//! the scene posed; the time is passed in. It knows no clients: it returns
//! typed replies, each [`Addressed`] to a client or to whoever asked for
//! that kind, and what goes to the synthesizer. Pure: no sockets, threads,
//! terminal, window or GPU. The data flow is drawn in
//! `docs/ARCHITECTURE.md`.

mod apply;
mod bml;
pub mod clock;
pub mod expression;
pub mod idle;
mod input;
mod replies;
pub mod stats;

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use crate::bml::Realizer;
use crate::face::{Face, Motor, MotorState};
use crate::geometry::sway::Swaying;
use crate::geometry::{Scene, View};

use crate::protocol::reply::{Done, Notice, Reply};
use crate::scheduler::Scheduler;
use crate::speech::{Move, Speaker, SpeechEvent, SpeechOptions, ToPort};
use apply::Origin;
use clock::LoopClock;
use expression::Expressions;
use idle::{Idle, IdleOptions};
pub use input::FaceInput;
use stats::Samples;

/// A client, as the server numbers them.
pub type ClientId = u64;

/// A `? frame` waiting to be rendered by the loop that drives the engine
/// (the engine itself draws nothing).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameRequest {
    pub client: ClientId,
    /// None: the size the face is shown at.
    pub size: Option<(u32, u32)>,
}

/// How many `? frame` requests may wait at once; more get `ERR`.
pub const MAX_FRAME_REQUESTS: usize = 16;

/// Whom a reply of the engine's is for. The engine knows no clients: the
/// stage's table of them delivers each reply by its client's settings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum To {
    /// The client whose record it answers.
    Client(ClientId),
    /// The client whose record it answers, if it asked for
    /// acknowledgements (`! ack on`).
    Ack(ClientId),
    /// Every client that asked for speech notices (`! notify on`).
    Notified,
    /// BML feedback on a block of `owner`'s (None: a script's): for the
    /// owner, unless it turned feedback off, and for every client that
    /// asked for all of it.
    Feedback(Option<ClientId>),
}

/// A reply and whom it is for.
#[derive(Debug, Clone, PartialEq)]
pub struct Addressed {
    pub to: To,
    pub reply: Reply,
}

/// What one [`Engine::tick`] produced.
#[derive(Debug, Default)]
pub struct Tick {
    /// Replies, in the order they were made.
    pub replies: Vec<Addressed>,
    /// What goes to the face's synthesizer.
    pub said: Vec<ToPort>,
}

/// The Animator's state between loops; see the module docs.
#[derive(Debug)]
pub struct Engine<'f> {
    face: &'f Face,
    /// The face's name in answers (its own, or its name on a stage).
    name: String,
    /// The base layer: what clients commanded (the paper's slices).
    scheduler: Scheduler,
    /// The expression layer: `@` records, as offsets from the base.
    expressions: Expressions,
    /// The idle layer: blinks, breathing, gaze.
    idle: Idle,
    /// The speech layer: the mouth's motion, as offsets from the base.
    speech_layer: Scheduler,
    /// The BML realizer, and its layer: gaze and head behaviours, as
    /// offsets over the layers beneath.
    realizer: Realizer,
    bml_offsets: [f32; Motor::COUNT],
    /// Mouth moves held for the next loop, so a syllable's opening shows.
    deferred: Vec<Move>,
    speaker: Speaker,
    /// Who sent the audio being said (a clip's or a stream's client): its
    /// stream's records are taken from it alone, and its warnings go to it.
    audio_from: Option<ClientId>,
    /// Replies made and not yet taken (see [`Engine::replies`]).
    outbox: Vec<Addressed>,
    clock: LoopClock,
    started: Instant,
    /// The `now` of the latest tick.
    now: Instant,
    frame: u64,
    records: u64,
    errors: u64,
    /// Arrival times of motor records not yet shown in a frame.
    waiting: Vec<Instant>,
    /// Arrival times of records whose first slice runs in this loop.
    in_frame: Vec<Instant>,
    latency_ms: Samples,
    render_ms: Samples,
    /// Mouth moves speech issued this tick (kept to reuse its memory).
    due: Vec<Move>,
    /// `? frame` requests, oldest first.
    frames_wanted: VecDeque<FrameRequest>,
    /// The springs of the face's swaying parts.
    sway: Swaying,
}

/// Idle life for `face`: with ear twitches if it has ears.
fn idle_for(face: &Face, options: IdleOptions) -> Idle {
    let idle = Idle::new(options);
    if face.design().has(crate::face::Part::Ears) {
        idle.with_ears()
    } else {
        idle
    }
}

impl<'f> Engine<'f> {
    /// An engine whose first loop is due at `start`.
    pub fn new(face: &'f Face, loop_us: u64, speech: SpeechOptions, start: Instant) -> Engine<'f> {
        Engine {
            face,
            name: face.name().to_string(),
            scheduler: Scheduler::new(face, loop_us),
            expressions: Expressions::new(loop_us),
            idle: idle_for(face, IdleOptions::default()),
            speech_layer: Scheduler::offsets(loop_us),
            realizer: Realizer::new(loop_us),
            bml_offsets: [0.0; Motor::COUNT],
            deferred: Vec::new(),
            audio_from: None,
            speaker: Speaker::new(
                face,
                SpeechOptions {
                    frame_ms: loop_us as f64 / 1000.0,
                    ..speech
                },
            ),
            outbox: Vec::new(),
            clock: LoopClock::new(Duration::from_micros(loop_us), start),
            started: start,
            now: start,
            frame: 0,
            records: 0,
            errors: 0,
            waiting: Vec::new(),
            in_frame: Vec::new(),
            latency_ms: Samples::default(),
            render_ms: Samples::default(),
            due: Vec::new(),
            frames_wanted: VecDeque::new(),
            sway: Swaying::new(face),
        }
    }

    /// Puts a motor at `value` (its own units) from the first loop on.
    pub fn preset(&mut self, motor: Motor, value: f32) {
        self.scheduler.command(motor, value, 0.0);
    }

    pub fn face(&self) -> &'f Face {
        self.face
    }

    /// Names the face in answers (a stage's name for it).
    pub fn set_name(&mut self, name: &str) {
        self.name = name.to_string();
    }

    /// Sets idle behaviour up (off in a new engine).
    pub fn set_idle(&mut self, options: IdleOptions) {
        let last = self.ms(self.now);
        self.idle = idle_for(self.face, options);
        self.idle.tick(last, false, (0.0, 0.0));
    }

    /// Milliseconds from the engine's start to `t`.
    fn ms(&self, t: Instant) -> f64 {
        t.saturating_duration_since(self.started).as_secs_f64() * 1000.0
    }

    /// Starts the loop schedule at `start` (the first loop is due then):
    /// for a driver whose set-up (a renderer, a window) took time after
    /// the engine was made.
    pub fn start_loops(&mut self, start: Instant) {
        self.clock.restart(start);
    }

    /// When the next loop is due.
    pub fn deadline(&self) -> Instant {
        self.clock.deadline()
    }

    /// Loops run so far.
    pub fn frame(&self) -> u64 {
        self.frame
    }

    /// Loops that overran their deadline.
    pub fn late(&self) -> u64 {
        self.clock.late()
    }

    /// The motors as drawn: the layers added (base, expression, idle,
    /// speech) and held within each motor's range, then blinks on the lids.
    pub fn motors(&self) -> MotorState {
        let drawn = self.drawn(true);
        let mut m = MotorState::default();
        for motor in Motor::ALL {
            m.set(motor, drawn[motor.index()]);
        }
        m
    }

    /// Every motor with the layers added, up to idle (blinks included) when
    /// `idle` is set, within range.
    fn drawn(&self, idle: bool) -> [f32; Motor::COUNT] {
        let (base, speech) = (self.scheduler.state(), self.speech_layer.state());
        let expression = self.expressions.offsets();
        let offsets = self.idle.offsets();
        let mut out = [0.0; Motor::COUNT];
        for motor in Motor::ALL {
            let i = motor.index();
            let (lo, hi) = self.face.design().command_range(motor);
            let idle_part = if idle { offsets[i] } else { 0.0 };
            let v = base.get(motor)
                + expression[i]
                + idle_part
                + speech.get(motor)
                + self.bml_offsets[i];
            out[i] = v.clamp(lo, hi);
        }
        if idle {
            self.idle.blink_lids(self.face.design(), &mut out);
        }
        out
    }

    /// What each layer above the base adds to `motor` now (only those that
    /// add something). Idle's share is what it changes in the drawn value
    /// (a blink included).
    pub fn layers(&self, motor: Motor) -> Vec<(&'static str, f32)> {
        let i = motor.index();
        let expression = self.expressions.offsets()[i];
        let speech = self.speech_layer.state().get(motor);
        let idle = self.drawn(true)[i] - self.drawn(false)[i];
        [
            ("expression", expression),
            ("idle", idle),
            ("speech", speech),
            ("bml", self.bml_offsets[i]),
        ]
        .into_iter()
        .filter(|(_, v)| *v != 0.0)
        .collect()
    }

    /// Whether anything commanded is still moving or being said (idle
    /// motion does not count).
    pub fn busy(&self) -> bool {
        self.scheduler.busy()
            || self.speaker.speaking()
            || self.speech_layer.busy()
            || self.expressions.busy()
            || self.realizer.busy()
    }

    /// The bytes that set the synthesizer up, each time its port opens.
    pub fn port_init(&self) -> Vec<u8> {
        self.speaker.port_init()
    }

    /// One loop at `now`: takes `inputs`, lets speech issue the mouth moves
    /// that are due, executes one slice per motor (the paper's
    /// EXECUTE-ONE-SLICE) and poses the face for `view` into `scene`.
    /// Returns the replies it made and what to send to the synthesizer.
    /// The same as [`Engine::begin`], [`Engine::take`] for each input,
    /// [`Engine::step`] and [`Engine::replies`], which a stage calls one
    /// by one so that a client's replies across faces keep its order.
    pub fn tick(
        &mut self,
        now: Instant,
        inputs: impl IntoIterator<Item = FaceInput>,
        view: View,
        scene: &mut Scene,
    ) -> Tick {
        self.begin(now);
        for input in inputs {
            self.take(input);
        }
        let said = self.step(view, scene);
        Tick {
            replies: self.outbox.drain(..).collect(),
            said,
        }
    }

    /// Starts the loop at `now`: records taken from here on are applied
    /// at `now`.
    pub fn begin(&mut self, now: Instant) {
        self.now = now;
        self.clock.begin(now);
    }

    /// Takes one input in the loop [`Engine::begin`] started.
    pub fn take(&mut self, input: FaceInput) {
        match input {
            FaceInput::Record {
                from,
                at,
                col,
                record,
            } => match record {
                Ok(r) => self.apply(Origin { id: from, at, col }, r),
                Err(refusal) => {
                    self.errors += 1;
                    self.reply(from.map(To::Client), refusal);
                }
            },
            FaceInput::Records { at, records } => {
                for r in records {
                    self.apply(
                        Origin {
                            id: None,
                            at,
                            col: 1,
                        },
                        r,
                    );
                }
            }
            FaceInput::Port(crate::speech::FromPort::AudioWarn(why)) => {
                self.tell(self.audio_from, Reply::Warn(why));
            }
            FaceInput::Port(m) => self.speaker.from_port(m),
        }
    }

    /// The rest of the loop: speech, BML, one slice per motor, idle life
    /// and the pose for `view` into `scene`. Returns what to send to the
    /// synthesizer.
    pub fn step(&mut self, view: View, scene: &mut Scene) -> Vec<ToPort> {
        let now = self.now;
        let us = now.saturating_duration_since(self.started).as_micros() as u64;
        if self.sway.unstarted() {
            let before = self.swaying_motors(self.motors());
            self.sway.start(self.face, &before, us);
        }
        let told = self.speech(now);
        self.bml_step(&told);
        self.scheduler.step();
        self.speech_layer.step();
        self.expressions.step();
        self.bml_layer();
        let below = self.drawn(false);
        let head = (below[Motor::Hh.index()], below[Motor::Hv.index()]);
        self.idle.tick(self.ms(now), self.speaker.speaking(), head);
        self.frame += 1;
        // Every record received so far has its first slice in this frame.
        self.in_frame.append(&mut self.waiting);
        let motors = self.motors();
        if self.sway.any() {
            let driving = self.swaying_motors(motors);
            self.sway
                .advance(self.face, &driving, us, self.scheduler.loop_us());
        }
        self.face
            .pose_swayed(&motors, Some(&self.sway), view, scene);
        self.speaker.take_port_messages()
    }

    /// The replies made since they were last taken, oldest first.
    pub fn replies(&mut self) -> std::vec::Drain<'_, Addressed> {
        self.outbox.drain(..)
    }

    /// The oldest `? frame` request not yet answered (the loop renders
    /// it and answers through the stage's `answer`).
    pub fn take_frame_request(&mut self) -> Option<FrameRequest> {
        self.frames_wanted.pop_front()
    }

    /// Poses the face as it is now for `view` into `scene`, without a tick
    /// (for a frame at another size than the loop's).
    pub fn pose(&self, view: View, scene: &mut Scene) {
        self.face
            .pose_swayed(&self.motors(), Some(&self.sway), view, scene);
    }

    /// What swaying parts follow: `motors` without idle life's breathing
    /// and ear twitches (see `Idle::breathing`).
    fn swaying_motors(&self, motors: MotorState) -> MotorState {
        let mut out = motors;
        for m in Motor::ALL {
            out.set(m, motors.get(m) - self.idle.breathing()[m.index()]);
        }
        out
    }

    /// The swaying parts' springs as the latest tick left them.
    pub fn sway(&self) -> &Swaying {
        &self.sway
    }

    /// The frame of the latest tick was finished (drawn, presented or
    /// skipped) at `now`, after `render_ms` of drawing. Ends the loop.
    pub fn frame_done(&mut self, now: Instant, render_ms: Option<f64>) {
        for arrived in self.in_frame.drain(..) {
            self.latency_ms
                .push(now.saturating_duration_since(arrived).as_secs_f64() * 1000.0);
        }
        if let Some(ms) = render_ms {
            self.render_ms.push(ms);
        }
        self.clock.end(now);
    }

    /// Where the viewer is, for idle life's gaze (`! viewer`).
    pub fn set_viewer(&mut self, at: Option<(f32, f32)>) {
        self.idle.set_viewer(at);
    }

    /// Whether this face is speaking.
    pub fn speaking(&self) -> bool {
        self.speaker.speaking()
    }

    /// Where idle life has the face look (None: at the viewer), and a
    /// BML gaze target `name` at `at`: a stage's other faces.
    pub fn attend(&mut self, at: Option<(f32, f32)>) {
        self.idle.set_attention(at);
    }

    /// Names a BML gaze target (another face of a stage).
    pub fn set_target(&mut self, name: &str, at: Option<(f32, f32)>) {
        self.realizer.set_target(name, at);
    }

    /// Replies to a record of client `id`'s (None: a script's: no one).
    fn tell(&mut self, id: Option<ClientId>, reply: Reply) {
        self.reply(id.map(To::Client), reply);
    }

    /// Acknowledges a record of client `id`'s, for a client that asked.
    fn ack(&mut self, id: Option<ClientId>, done: Done) {
        self.reply(id.map(To::Ack), Reply::Ok(done));
    }

    fn reply(&mut self, to: Option<To>, reply: Reply) {
        if let Some(to) = to {
            self.outbox.push(Addressed { to, reply });
        }
    }

    /// Advances speech to `now`: schedules its due mouth moves and tells
    /// the clients that asked what is being said; returns what was said.
    fn speech(&mut self, now: Instant) -> Vec<crate::speech::Told> {
        self.due.append(&mut self.deferred);
        self.speaker.tick(now, &mut self.due);
        for m in mouth_moves(&mut self.due, &mut self.deferred) {
            self.speech_layer.command(m.motor, m.offset, m.duration_ms);
        }
        let told = self.speaker.take_events();
        for e in &told {
            if let SpeechEvent::Cut(why) = &e.event {
                // To whoever sent the audio (a script: whoever listens).
                let to = self.audio_from.map_or(To::Notified, To::Client);
                self.reply(Some(to), Reply::Warn(format!("speech {why}")));
                continue;
            }
            let notice = Reply::Speech(match e.event.clone() {
                SpeechEvent::Cut(_) | SpeechEvent::Stopped(_) | SpeechEvent::Timed { .. } => {
                    continue;
                }
                SpeechEvent::Started(t) => Notice::Start(t),
                SpeechEvent::Word(n, w) => Notice::Word(n, w),
                SpeechEvent::Ended(t) => Notice::End(t),
            });
            self.reply(Some(To::Notified), notice);
        }
        told
    }
}

/// The mouth moves to apply this loop, one per motor, from `due` (in the
/// order they fell due); `due` is emptied. When a syllable's opening and a
/// later move of the same motor fall in one loop, the opening is applied
/// and the last later move waits in `deferred` for the next loop (where a
/// newer opening replaces it), so every syllable shows for at least a frame
/// and the mouth never falls behind.
fn mouth_moves(due: &mut Vec<Move>, deferred: &mut Vec<Move>) -> Vec<Move> {
    let mut out: Vec<Move> = Vec::new();
    for motor in Motor::ALL {
        let moves: Vec<Move> = due.iter().filter(|m| m.motor == motor).copied().collect();
        let Some(last) = moves.last().copied() else {
            continue;
        };
        match moves.iter().rposition(|m| m.opens) {
            Some(i) if i + 1 < moves.len() => {
                out.push(moves[i]);
                deferred.push(last);
            }
            _ => out.push(last),
        }
    }
    due.clear();
    out
}

#[cfg(test)]
pub(crate) mod tests;
