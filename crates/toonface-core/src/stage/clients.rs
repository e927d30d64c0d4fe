//! The stage's clients: each one's sink, its own settings and the face it
//! addresses. The one place a reply meets the client it goes to.

use std::collections::BTreeMap;

use crate::engine::{Addressed, ClientId, To};
use crate::protocol::json::Answer;
use crate::protocol::reply::Reply;
use crate::protocol::{FeedbackScope, Setting};

/// Where replies to one client go. The server's implementation writes the
/// line (the reply's `Display`) to the client's socket queue; `record`
/// and the tests keep the replies.
pub trait ReplySink: std::fmt::Debug + Send {
    /// Sends one reply.
    fn send(&self, reply: &Reply);
    /// Replies dropped because the client did not read them.
    fn dropped(&self) -> u64 {
        0
    }
}

/// One client.
#[derive(Debug)]
struct Client {
    peer: String,
    out: Box<dyn ReplySink>,
    /// The face its records go to.
    face: usize,
    ack: bool,
    notify: bool,
    feedback: FeedbackScope,
    /// The faces whose state it gets each loop (`! watch`).
    watching: Vec<bool>,
}

/// Every client of a stage, by id.
#[derive(Debug, Default)]
pub(super) struct Clients {
    all: BTreeMap<ClientId, Client>,
}

impl Clients {
    /// A client that addresses the first of `faces` faces.
    pub(super) fn connect(
        &mut self,
        id: ClientId,
        peer: String,
        out: Box<dyn ReplySink>,
        faces: usize,
    ) {
        let client = Client {
            peer,
            out,
            face: 0,
            ack: false,
            notify: false,
            feedback: FeedbackScope::Own,
            watching: vec![false; faces],
        };
        self.all.insert(id, client);
    }

    pub(super) fn disconnect(&mut self, id: ClientId) {
        self.all.remove(&id);
    }

    pub(super) fn len(&self) -> usize {
        self.all.len()
    }

    /// The face client `id` addresses (the first for one not connected).
    pub(super) fn face(&self, id: ClientId) -> usize {
        self.all.get(&id).map_or(0, |c| c.face)
    }

    pub(super) fn address(&mut self, id: ClientId, face: usize) {
        if let Some(c) = self.all.get_mut(&id) {
            c.face = face;
        }
    }

    /// Takes what of `setting` is client `id`'s own (`! ack`, `! notify`,
    /// `! feedback`, `! watch`); `face` is the face it addresses.
    pub(super) fn set(&mut self, id: ClientId, setting: &Setting) {
        let Some(c) = self.all.get_mut(&id) else {
            return;
        };
        match *setting {
            Setting::Ack(on) => c.ack = on,
            Setting::Notify(on) => c.notify = on,
            Setting::Feedback(scope) => c.feedback = scope,
            Setting::Watch(true) => {
                if let Some(w) = c.watching.get_mut(c.face) {
                    *w = true;
                }
            }
            Setting::Watch(false) => c.watching.fill(false),
            Setting::WatchAll => c.watching.fill(true),
            _ => {}
        }
    }

    /// Whether any client watches face `k`.
    pub(super) fn watched(&self, k: usize) -> bool {
        self.all.values().any(|c| c.watching.get(k) == Some(&true))
    }

    /// Sends face `k`'s state to every client that watches it.
    pub(super) fn send_watched(&self, k: usize, state: &Reply) {
        for c in self.all.values() {
            if c.watching.get(k) == Some(&true) {
                c.out.send(state);
            }
        }
    }

    /// Sends `reply` to client `id`, if it is connected.
    pub(super) fn send(&self, id: ClientId, reply: &Reply) {
        if let Some(c) = self.all.get(&id) {
            c.out.send(reply);
        }
    }

    /// Delivers one of an engine's replies to whoever it is for, with the
    /// parts of its answers that the clients make (how many there are,
    /// who, what they dropped).
    pub(super) fn deliver(&self, mut a: Addressed) {
        if let Reply::Json(answer) = &mut a.reply {
            self.complete(answer);
        }
        match a.to {
            To::Client(id) => self.send(id, &a.reply),
            To::Ack(id) => {
                if self.all.get(&id).is_some_and(|c| c.ack) {
                    self.send(id, &a.reply);
                }
            }
            To::Notified => {
                for c in self.all.values().filter(|c| c.notify) {
                    c.out.send(&a.reply);
                }
            }
            To::Feedback(owner) => {
                for (id, c) in &self.all {
                    let wants = match c.feedback {
                        FeedbackScope::All => true,
                        FeedbackScope::Own => owner == Some(*id),
                        FeedbackScope::Off => false,
                    };
                    if wants {
                        c.out.send(&a.reply);
                    }
                }
            }
        }
    }

    /// Fills in what an engine's answer leaves to the clients' table.
    pub(super) fn complete(&self, answer: &mut Answer) {
        match answer {
            Answer::State(s) => s.clients = self.all.len(),
            Answer::Stats(s) => {
                s.clients = self.all.len();
                s.peers = self.all.values().map(|c| c.peer.clone()).collect();
                s.dropped_replies = self.all.values().map(|c| c.out.dropped()).sum();
            }
            Answer::Expressions(_) | Answer::Motors(_) | Answer::Faces(_) => {}
        }
    }
}
