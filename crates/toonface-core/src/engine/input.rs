//! What one face takes in: [`FaceInput`].

use std::time::Instant;

use super::ClientId;
use crate::protocol::Record;
use crate::protocol::reply::Reply;
use crate::speech::FromPort;

/// What a face's engine takes in a loop.
#[derive(Debug)]
pub enum FaceInput {
    /// One record of a client's line (or why it is not one), and when the
    /// line arrived.
    Record {
        /// The client it comes from (None: no one to reply to).
        from: Option<ClientId>,
        at: Instant,
        /// The 1-based column the record starts at on its line (where the
        /// engine's own refusals point).
        col: usize,
        /// The record, or the `ERR` reply that refuses it.
        record: Result<Record, Reply>,
    },
    /// Records from a script: no one to reply to.
    Records { at: Instant, records: Vec<Record> },
    /// A message from the face's synthesizer.
    Port(FromPort),
}

/// `ERR col N: message`: the engine refuses the record at column `col`.
pub(super) fn refusal(col: usize, message: String) -> Reply {
    Reply::Err {
        col: Some(col),
        message,
    }
}
