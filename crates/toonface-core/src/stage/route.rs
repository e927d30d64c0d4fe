//! Where each input goes: a client's coming and going to the clients'
//! table, its records to the face it addresses, with the stage's own
//! records (`! face`, `! attend`, `! watch all`, `? faces`) answered here.
//!
//! Inputs are taken one by one, in the order they came, and each face's
//! replies to a record go out before the next record is taken, so a
//! client's replies keep the order of its records whichever faces they
//! went to.

use std::time::Instant;

use super::Stage;
use super::input::Input;
use crate::engine::{ClientId, FaceInput};
use crate::protocol::bml::{Feedback, Warning, WarningType};
use crate::protocol::json::Answer;
use crate::protocol::reply::{Done, Reply};
use crate::protocol::setting::Attend;
use crate::protocol::{Query, Record, Setting};

/// What the stage made of a record.
enum Taken {
    /// A record of the stage's, answered.
    Answered(Reply),
    /// A record of the stage's, refused (the face addressed counts it).
    Refused(Reply),
    /// A face's record.
    Face(Record),
}

impl Stage<'_> {
    /// Takes one input, in the loop [`Stage::tick`] started.
    pub(super) fn take(&mut self, input: Input) {
        match input {
            Input::Connected { id, peer, out } => {
                self.clients.connect(id, peer, out, self.actors.len())
            }
            Input::Disconnected { id } => self.clients.disconnect(id),
            Input::Port { face, message } => {
                if let Some(a) = self.actors.get_mut(face) {
                    a.engine.take(FaceInput::Port(message));
                }
            }
            Input::Record {
                id,
                at,
                col,
                record,
            } => {
                let taken = match record {
                    Ok(r) => self.own(id, col, r),
                    Err(refusal) => Taken::Refused(refusal),
                };
                match taken {
                    Taken::Answered(reply) => self.clients.send(id, &reply),
                    Taken::Refused(refusal) => {
                        let k = self.clients.face(id);
                        self.hand(k, id, (at, col), Err(refusal));
                    }
                    Taken::Face(r) => {
                        let (k, warning) = self.addressed(id, &r);
                        if let Some(w) = warning {
                            self.clients.send(id, &Reply::Bml(Feedback::Warning(w)));
                        }
                        self.hand(k, id, (at, col), Ok(r));
                    }
                }
            }
        }
    }

    /// Hands a record of client `id`'s to face `k`, and sends its replies.
    fn hand(
        &mut self,
        k: usize,
        id: ClientId,
        (at, col): (Instant, usize),
        record: Result<Record, Reply>,
    ) {
        let engine = &mut self.actors[k].engine;
        engine.take(FaceInput::Record {
            from: Some(id),
            at,
            col,
            record,
        });
        for reply in engine.replies() {
            self.clients.deliver(reply);
        }
    }

    /// The face a client's record goes to: the one a BML block's
    /// `characterId` names, or else the one the client addresses; with the
    /// warning for a `characterId` that is no face on the stage.
    fn addressed(&self, id: ClientId, record: &Record) -> (usize, Option<Warning>) {
        let to = self.clients.face(id);
        let Record::Bml(doc) = record else {
            return (to, None);
        };
        let Some(block) = doc.block.as_ref() else {
            return (to, None);
        };
        let Some(character) = block.character.as_deref() else {
            return (to, None);
        };
        match self.index(character) {
            Some(k) => (k, None),
            None => (
                to,
                Some(Warning::new(
                    &block.id,
                    WarningType::ImpossibleToSchedule,
                    format!(
                        "characterId {character:?} is no face on this stage; the faces are {}. The block goes to the face you address",
                        self.names()
                    ),
                )),
            ),
        }
    }

    /// The stage's own records, answered here; the rest are the faces'.
    /// A client's own settings and where the viewer is are taken note of
    /// on the way (they hold for every face), and the face addressed
    /// answers them.
    fn own(&mut self, id: ClientId, col: usize, r: Record) -> Taken {
        let selected = self.clients.face(id);
        let refuse = |message: String| {
            Taken::Refused(Reply::Err {
                col: Some(col),
                message,
            })
        };
        let ok = |s: Setting| Taken::Answered(Reply::Ok(Done::Set(s)));
        match r {
            Record::Set(Setting::Face(name)) => match self.index(&name) {
                Some(k) => {
                    self.clients.address(id, k);
                    ok(Setting::Face(name))
                }
                None => refuse(format!("no face {name:?}; the faces are {}", self.names())),
            },
            Record::Set(Setting::Attend(a)) => match &a {
                Attend::Face(name) if self.index(name).is_none() => {
                    refuse(format!("no face {name:?}; the faces are {}", self.names()))
                }
                _ => {
                    self.actors[selected].attend = a.clone();
                    ok(Setting::Attend(a))
                }
            },
            Record::Set(Setting::WatchAll) => {
                self.clients.set(id, &Setting::WatchAll);
                ok(Setting::WatchAll)
            }
            Record::Query(Query::Faces) => {
                let faces = Answer::Faces(self.faces(selected));
                Taken::Answered(Reply::Json(Box::new(faces)))
            }
            Record::Set(
                ref s @ (Setting::Ack(_)
                | Setting::Notify(_)
                | Setting::Feedback(_)
                | Setting::Watch(_)),
            ) => {
                self.clients.set(id, s);
                Taken::Face(r)
            }
            Record::Set(Setting::Viewer(v)) => {
                for a in &mut self.actors {
                    a.engine.set_viewer(v);
                }
                Taken::Face(r)
            }
            r => Taken::Face(r),
        }
    }
}
