//! Each record applied to the face: a method per kind of record, taking
//! the record's own value.

use std::time::Instant;

use super::input::refusal;
use super::{ClientId, Engine, FrameRequest, MAX_FRAME_REQUESTS};
use crate::protocol::json::Answer;
use crate::protocol::reply::{Done, Reply};
use crate::protocol::{
    AudioRecord, ExpressionRecord, ExpressionRef, MotorRecord, Query, Record, Setting, SpeechRecord,
};
use crate::speech::ToPort;
use crate::speech::audio::Source;

/// Where a record came from: its client (None: a script, no one to reply
/// to), when its line arrived, and the column it starts at (where a
/// refusal points).
#[derive(Debug, Clone, Copy)]
pub(super) struct Origin {
    pub id: Option<ClientId>,
    pub at: Instant,
    pub col: usize,
}

impl Engine<'_> {
    /// Applies one record.
    pub(super) fn apply(&mut self, from: Origin, record: Record) {
        self.records += 1;
        match record {
            Record::Motor(m) => self.motor(from, m),
            Record::Expression(e) => self.expression(from, e),
            Record::Speech(s) => self.say(from, s),
            Record::Audio(a) => self.audio(from, a),
            Record::Query(q) => self.query(from, q),
            Record::Set(s) => {
                self.take_setting(&s);
                self.tell(from.id, Reply::Ok(Done::Set(s)));
            }
            Record::Bml(doc) => self.bml(from.id, *doc),
        }
    }

    /// Refuses the record `from` names with `why`.
    fn refuse(&mut self, from: Origin, why: String) {
        self.errors += 1;
        self.tell(from.id, refusal(from.col, why));
    }

    /// A `#` record: the motor's slices, from the next one on.
    fn motor(&mut self, from: Origin, m: MotorRecord) {
        if let Err(why) = self.face.design().own_motor(m.motor) {
            return self.refuse(from, why);
        }
        let s = self
            .scheduler
            .command_eased(m.motor, m.position, m.duration_ms, m.ease);
        self.idle.commanded(m.motor, self.ms(self.now));
        self.waiting.push(from.at);
        if let Some(asked) = s.clamped_from {
            let (lo, hi) = self.face.design().command_range(m.motor);
            let warning = Reply::Warn(format!(
                "{}: {asked} is outside its range {lo} to {hi}; moving to {}",
                m.motor, s.target
            ));
            self.tell(from.id, warning);
        }
        let done = Done::Motor {
            motor: m.motor,
            target: s.target,
            slices: s.slices,
        };
        self.ack(from.id, done);
    }

    /// An `@` record: the expression's (or units') offsets, blended in.
    fn expression(&mut self, from: Origin, e: ExpressionRecord) {
        let facs = &self.face.design().facs;
        let found = match &e.what {
            ExpressionRef::Named(name) => match facs.expression(name) {
                Some((key, c)) => Ok((key.to_string(), c.clone())),
                None => {
                    let names: Vec<&str> = facs.expressions.keys().map(String::as_str).collect();
                    Err(format!(
                        "unknown expression {name:?}; this face has {}, or name action units as in @ 1+2+5 100 300",
                        names.join(", ")
                    ))
                }
            },
            ExpressionRef::Units(c) => Ok((c.to_string(), c.clone())),
        };
        let offsets = found.and_then(|(key, c)| match facs.offsets(&c) {
            Ok(o) => Ok((key, o)),
            Err(au) => Err(format!(
                "AU {au} is not in this face's FACS table; ? expressions lists its action units"
            )),
        });
        match offsets {
            Ok((key, offsets)) => {
                let n =
                    self.expressions
                        .set(&key, offsets, e.intensity / 100.0, e.duration_ms, e.ease);
                let done = Done::Expression {
                    name: key,
                    intensity: e.intensity,
                    slices: n,
                };
                self.ack(from.id, done);
            }
            Err(why) => self.refuse(from, why),
        }
    }

    /// A `$` record: to the speaker.
    fn say(&mut self, from: Origin, s: SpeechRecord) {
        match self.speaker.say(&s.text, s.queue, from.at) {
            Ok(()) => self.ack(from.id, Done::Speech),
            Err(e) => self.refuse(from, e.to_string()),
        }
    }

    /// An `&` record: a clip to play, or a stream's header, samples,
    /// marks and end (taken only from the client that opened it).
    fn audio(&mut self, from: Origin, a: AudioRecord) {
        let now = from.at;
        match a {
            AudioRecord::Play { clip, text, queue } => {
                if !self.speaker.clips() {
                    let why = "this animator has no clips folder; start it with --clips DIR to play clips (or stream the audio with &<)";
                    return self.refuse(from, why.into());
                }
                match self.speaker.play(Source::Clip(clip), text, queue, now) {
                    Ok(()) => {
                        self.audio_from = from.id;
                        self.ack(from.id, Done::Speech);
                    }
                    Err(e) => self.refuse(from, e.to_string()),
                }
            }
            AudioRecord::Open { format, text } => {
                if self.speaker.stream().is_some() && self.audio_from != from.id {
                    let why = "another client's stream is being said; wait for its end (! notify on tells it) or stop it with ! stop";
                    return self.refuse(from, why.into());
                }
                match self.speaker.play(Source::Stream(format), text, false, now) {
                    Ok(()) => {
                        self.audio_from = from.id;
                        self.ack(from.id, Done::Speech);
                    }
                    Err(e) => self.refuse(from, e.to_string()),
                }
            }
            AudioRecord::Chunk(_) | AudioRecord::Mark(_) | AudioRecord::End => {
                let Some(format) = self.speaker.stream().filter(|_| self.audio_from == from.id)
                else {
                    let why = "no stream is open from this connection; &< RATE CHANNELS s16|f32 opens one";
                    return self.refuse(from, why.into());
                };
                let message = match a {
                    AudioRecord::Chunk(bytes) => {
                        if !bytes.len().is_multiple_of(format.frame_bytes()) {
                            let why = format!(
                                "{} bytes are not whole frames of a {format} stream ({} bytes a frame); the chunk was dropped",
                                bytes.len(),
                                format.frame_bytes()
                            );
                            return self.refuse(from, why);
                        }
                        ToPort::Chunk(bytes)
                    }
                    AudioRecord::Mark(json) => {
                        if let Err(e) = crate::speech::marks::Marks::parse(&json) {
                            let why = format!(
                                "the mark is not one: {}",
                                e.split_once(": ").map_or(e.as_str(), |p| p.1)
                            );
                            return self.refuse(from, why);
                        }
                        ToPort::Mark(json)
                    }
                    _ => ToPort::StreamEnd,
                };
                self.speaker.send(message);
                self.ack(from.id, Done::Speech);
            }
        }
    }

    /// A `?` record: answered now, or (`? frame`) queued for the loop
    /// that renders.
    fn query(&mut self, from: Origin, q: Query) {
        let answer = match q {
            Query::Frame { size } => {
                let Some(client) = from.id else { return };
                if self.frames_wanted.len() < MAX_FRAME_REQUESTS {
                    self.frames_wanted.push_back(FrameRequest { client, size });
                } else {
                    let busy =
                        format!("busy: {MAX_FRAME_REQUESTS} frames wait to be rendered; ask again");
                    self.refuse(from, busy);
                }
                return;
            }
            // The stage's to answer.
            Query::Faces => return,
            Query::Help => {
                for line in crate::protocol::help() {
                    self.tell(from.id, Reply::Help(line.into()));
                }
                return;
            }
            Query::State => Answer::State(self.state()),
            Query::Motors => Answer::Motors(self.motors_reply()),
            Query::Stats => Answer::Stats(self.stats()),
            Query::Expressions => Answer::Expressions(self.expressions_reply()),
        };
        self.tell(from.id, Reply::Json(Box::new(answer)));
    }

    /// Applies a setting to this face. A client's own settings (`! ack`,
    /// `! watch`, `! notify`, `! feedback`) are the stage's: the face only
    /// answers them.
    fn take_setting(&mut self, s: &Setting) {
        match *s {
            Setting::Idle(on) => self.idle.set_on(on),
            Setting::Stop => self.speaker.stop(),
            Setting::Liveliness(l) => self.idle.set_liveliness(l),
            Setting::Viewer(v) => self.set_viewer(v),
            Setting::Target(ref name, at) => self.realizer.set_target(name, at),
            // A face's own attention (the stage picks whom).
            Setting::Attend(_) | Setting::Face(_) => {}
            Setting::Ack(_)
            | Setting::Watch(_)
            | Setting::WatchAll
            | Setting::Notify(_)
            | Setting::Feedback(_)
            | Setting::Console => {}
        }
    }
}
