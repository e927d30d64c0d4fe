//! The Animator's state between loops: the scheduler, the clients and what
//! they asked for, and the statistics. It turns network events into
//! scheduler commands and replies; [`super::run`] calls it on a clock.

use std::collections::HashMap;
use std::net::SocketAddr;
use std::time::Instant;

use serde_json::json;

use super::protocol::{Line, Query, Record, Setting, parse_line};
use super::scheduler::Scheduler;
use super::server::{ClientOut, Event};
use crate::face::{Face, Motor};
use crate::geometry::MotorState;
use crate::speech::{SpeechEngine, SpeechEvent, SpeechOptions};

/// An f32 as the shortest decimal that reads back as it, for JSON (so 0.1
/// prints as 0.1, not 0.10000000149011612).
fn num(v: f32) -> serde_json::Value {
    format!("{v}")
        .parse::<f64>()
        .ok()
        .and_then(serde_json::Number::from_f64)
        .map(serde_json::Value::Number)
        .unwrap_or(serde_json::Value::Null)
}

/// The last `CAP` samples of a quantity, for percentiles.
#[derive(Debug, Clone, Default)]
pub struct Samples {
    values: Vec<f64>,
    next: usize,
    count: u64,
}

impl Samples {
    const CAP: usize = 8192;

    pub fn push(&mut self, v: f64) {
        if self.values.len() < Self::CAP {
            self.values.push(v);
        } else {
            self.values[self.next] = v;
            self.next = (self.next + 1) % Self::CAP;
        }
        self.count += 1;
    }

    fn sorted(&self) -> Vec<f64> {
        let mut v = self.values.clone();
        v.sort_by(f64::total_cmp);
        v
    }

    fn pick(sorted: &[f64], q: f64) -> Option<f64> {
        let last = sorted.len().checked_sub(1)?;
        Some(sorted[(last as f64 * q.clamp(0.0, 1.0)).round() as usize])
    }

    /// The `q` quantile (0..=1) of the kept samples.
    pub fn quantile(&self, q: f64) -> Option<f64> {
        Samples::pick(&self.sorted(), q)
    }

    pub fn json(&self) -> serde_json::Value {
        // One sort for all three figures.
        let v = self.sorted();
        let r = |q: f64| Samples::pick(&v, q).map(|x| (x * 1000.0).round() / 1000.0);
        json!({
            "samples": self.count,
            "p50": r(0.5),
            "p99": r(0.99),
            "max": r(1.0),
        })
    }
}

#[derive(Debug)]
struct Client {
    peer: SocketAddr,
    out: ClientOut,
    ack: bool,
    watch: bool,
    notify: bool,
}

#[derive(Debug)]
pub struct Animator<'f> {
    face: &'f Face,
    pub scheduler: Scheduler,
    clients: HashMap<u64, Client>,
    pub frame: u64,
    pub late: u64,
    records: u64,
    errors: u64,
    /// Arrival times of motor records not yet shown in a frame.
    waiting: Vec<Instant>,
    /// Arrival times of records whose first slice runs in this loop.
    in_frame: Vec<Instant>,
    pub latency_ms: Samples,
    pub jitter_ms: Samples,
    pub render_ms: Samples,
    pub speech: SpeechEngine,
    started: Instant,
}

impl<'f> Animator<'f> {
    pub fn new(face: &'f Face, loop_us: u64, speech: SpeechOptions) -> Animator<'f> {
        Animator {
            face,
            scheduler: Scheduler::new(face, loop_us),
            clients: HashMap::new(),
            frame: 0,
            late: 0,
            records: 0,
            errors: 0,
            waiting: Vec::new(),
            in_frame: Vec::new(),
            latency_ms: Samples::default(),
            jitter_ms: Samples::default(),
            render_ms: Samples::default(),
            speech: SpeechEngine::new(face, speech),
            started: Instant::now(),
        }
    }

    pub fn face(&self) -> &Face {
        self.face
    }

    pub fn clients(&self) -> usize {
        self.clients.len()
    }

    pub fn motors(&self) -> MotorState {
        self.scheduler.state()
    }

    /// Handles one network event.
    pub fn handle(&mut self, event: Event) {
        match event {
            Event::Connected { id, peer, out } => {
                self.clients.insert(
                    id,
                    Client {
                        peer,
                        out,
                        ack: false,
                        watch: false,
                        notify: false,
                    },
                );
            }
            Event::Disconnected { id } => {
                self.clients.remove(&id);
            }
            Event::Line { id, at, line } => match line {
                Line::Invalid(why) => {
                    self.errors += 1;
                    self.reply(id, format!("ERR {why}"));
                }
                Line::Text(text) => {
                    for record in parse_line(&text) {
                        match record {
                            Ok(r) => self.apply(id, at, r),
                            Err(e) => {
                                self.errors += 1;
                                self.reply(id, format!("ERR {e}"));
                            }
                        }
                    }
                }
            },
        }
    }

    /// Applies one record from client `id` (or from a script, with id 0).
    pub fn apply(&mut self, id: u64, at: Instant, record: Record) {
        self.records += 1;
        let ack = self.clients.get(&id).is_some_and(|c| c.ack);
        match record {
            Record::Motor {
                motor,
                position,
                duration_ms,
            } => {
                let s = self.scheduler.command(motor, position, duration_ms);
                self.waiting.push(at);
                if let Some(asked) = s.clamped_from {
                    let (lo, hi) = self.face.design().command_range(motor);
                    self.reply(
                        id,
                        format!(
                            "WARN {motor}: {asked} is outside its range {lo} to {hi}; moving to {}",
                            s.target
                        ),
                    );
                }
                if ack {
                    self.reply(
                        id,
                        format!(
                            "OK {motor} {} in {} slice{}",
                            s.target,
                            s.slices,
                            if s.slices == 1 { "" } else { "s" }
                        ),
                    );
                }
            }
            Record::Speech { text, queue } => {
                self.speech.say(&text, queue, at);
                if ack {
                    self.reply(id, "OK speech");
                }
            }
            Record::Query(q) => {
                let answer = match q {
                    Query::State => self.state_json(),
                    Query::Motors => self.motors_json(),
                    Query::Stats => self.stats_json(),
                };
                self.reply(id, answer);
            }
            Record::Set(s) => {
                if let Some(c) = self.clients.get_mut(&id) {
                    match s {
                        Setting::Ack(on) => c.ack = on,
                        Setting::Watch(on) => c.watch = on,
                        Setting::Notify(on) => c.notify = on,
                    }
                }
                let (what, on) = match s {
                    Setting::Ack(on) => ("ack", on),
                    Setting::Watch(on) => ("watch", on),
                    Setting::Notify(on) => ("notify", on),
                };
                self.reply(id, format!("OK {what} {}", if on { "on" } else { "off" }));
            }
        }
    }

    fn reply(&self, id: u64, line: impl Into<String>) {
        if let Some(c) = self.clients.get(&id) {
            c.out.send(line);
        }
    }

    /// Executes one slice per motor (the paper's EXECUTE-ONE-SLICE), after
    /// letting speech issue the mouth moves that are due by `now`.
    pub fn step(&mut self, now: Instant) {
        self.speech.tick(now, &mut self.scheduler);
        for e in self.speech.take_events() {
            let line = match e {
                SpeechEvent::Started(t) => format!("SPEECH start {}", serde_json::Value::String(t)),
                SpeechEvent::Word(n, w) => {
                    format!("SPEECH word {n} {}", serde_json::Value::String(w))
                }
                SpeechEvent::Ended(t) => format!("SPEECH end {}", serde_json::Value::String(t)),
            };
            for c in self.clients.values().filter(|c| c.notify) {
                c.out.send(line.clone());
            }
        }
        self.scheduler.step();
        self.frame += 1;
        // Every record received so far has its first slice in this frame.
        self.in_frame.append(&mut self.waiting);
    }

    /// The frame showing this loop's slices is finished at `at`.
    pub fn frame_done(&mut self, at: Instant, render_ms: Option<f64>) {
        for arrived in self.in_frame.drain(..) {
            self.latency_ms
                .push(at.saturating_duration_since(arrived).as_secs_f64() * 1000.0);
        }
        if let Some(ms) = render_ms {
            self.render_ms.push(ms);
        }
        if self.clients.values().any(|c| c.watch) {
            let state = self.state_json();
            for c in self.clients.values().filter(|c| c.watch) {
                c.out.send(state.clone());
            }
        }
    }

    pub fn state_json(&self) -> String {
        let motors: Vec<_> = Motor::ALL
            .iter()
            .map(|m| {
                let r = self.scheduler.report(*m);
                json!({
                    "code": m.code(),
                    "cp": m.point_number(),
                    "dir": m.direction().number(),
                    "value": num(r.value),
                    "target": num(r.target),
                    "pending": r.pending,
                })
            })
            .collect();
        json!({
            "frame": self.frame,
            "loop_ms": self.scheduler.loop_us() as f64 / 1000.0,
            "late": self.late,
            "clients": self.clients.len(),
            "speech": self.speech.status(),
            "motors": motors,
        })
        .to_string()
    }

    pub fn motors_json(&self) -> String {
        let d = self.face.design();
        let motors: Vec<_> = Motor::ALL
            .iter()
            .map(|m| {
                let (lo, hi) = d.command_range(*m);
                let l = d.limits(*m);
                json!({
                    "code": m.code(),
                    "cp": m.point_number(),
                    "dir": m.direction().number(),
                    "name": m.description(),
                    "unit": m.unit().name(),
                    "min": num(lo),
                    "max": num(hi),
                    "rest": num(l.rest),
                })
            })
            .collect();
        json!({ "face": self.face.name(), "motors": motors }).to_string()
    }

    pub fn stats_json(&self) -> String {
        let peers: Vec<String> = self.clients.values().map(|c| c.peer.to_string()).collect();
        let dropped: u64 = self.clients.values().map(|c| c.out.dropped()).sum();
        json!({
            "frame": self.frame,
            "loop_ms": self.scheduler.loop_us() as f64 / 1000.0,
            "late": self.late,
            "uptime_s": (self.started.elapsed().as_secs_f64() * 10.0).round() / 10.0,
            "records": self.records,
            "errors": self.errors,
            "clients": peers,
            "dropped_replies": dropped,
            "latency_ms": self.latency_ms.json(),
            "jitter_ms": self.jitter_ms.json(),
            "render_ms": self.render_ms.json(),
        })
        .to_string()
    }
}
