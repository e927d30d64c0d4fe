//! What a stage takes in: [`Input`], and the one way a client's line
//! becomes records.

use std::time::Instant;

use super::clients::ReplySink;
use crate::engine::ClientId;
use crate::protocol::bml as protocol_bml;
use crate::protocol::reply::Reply;
use crate::protocol::{Line, Record, parse_records};
use crate::speech::FromPort;

/// What a stage's loop takes in: from the clients, and from each face's
/// synthesizer.
#[derive(Debug)]
pub enum Input {
    Connected {
        id: ClientId,
        peer: String,
        out: Box<dyn ReplySink>,
    },
    /// One record of a client's line (or why it is not one), and when the
    /// line arrived: what the server sends, having parsed the line on the
    /// client's own thread so it can hand records over within a budget.
    Record {
        id: ClientId,
        at: Instant,
        /// The 1-based column the record starts at on its line (where the
        /// engine's own refusals point).
        col: usize,
        /// The record, or the `ERR` reply that refuses it.
        record: Result<Record, Reply>,
    },
    Disconnected {
        id: ClientId,
    },
    /// A message from face `face`'s synthesizer.
    Port {
        face: usize,
        message: FromPort,
    },
}

impl Input {
    /// The inputs of one line client `id` sent (arriving `at`): a record
    /// each, good or refused, in order; the line goes through the
    /// client's `documents` first, so a BML document that spans lines
    /// becomes one record where it ends. The one way a line becomes
    /// records.
    pub fn from_line(
        documents: &mut protocol_bml::Collector,
        id: ClientId,
        at: Instant,
        line: Line,
    ) -> Vec<Input> {
        let record = |col, record| Input::Record {
            id,
            at,
            col,
            record,
        };
        let text = match line {
            Line::Invalid(why) => {
                let dropped = documents.abandon();
                let why = match dropped {
                    true => format!("{why}; the BML document it was in is dropped"),
                    false => why,
                };
                return vec![record(1, Err(Reply::error(why)))];
            }
            Line::Text(text) => text,
        };
        let mut out = Vec::new();
        for piece in documents.feed(&text, at) {
            match piece {
                protocol_bml::Piece::Records(text) => out.extend(
                    parse_records(&text)
                        .into_iter()
                        .map(|(col, r)| record(col, r.map_err(|e| Reply::refused(&e)))),
                ),
                protocol_bml::Piece::Document(doc) => {
                    let doc = Record::Bml(Box::new(protocol_bml::parse(&doc)));
                    out.push(record(1, Ok(doc)));
                }
                protocol_bml::Piece::TooLong(n) => {
                    let why = format!(
                        "BML document of {n} bytes or more is past the limit of {} bytes; dropped with the rest of it (to a line with </bml>, or {} s from its start)",
                        protocol_bml::MAX_DOCUMENT,
                        protocol_bml::DOCUMENT_WAIT.as_secs()
                    );
                    out.push(record(1, Err(Reply::error(why))));
                }
                protocol_bml::Piece::Unclosed(n) => {
                    let why = format!(
                        "BML document ({n} bytes) did not close within {} s of its first line; dropped, reading this line afresh",
                        protocol_bml::DOCUMENT_WAIT.as_secs()
                    );
                    out.push(record(1, Err(Reply::error(why))));
                }
            }
        }
        out
    }
}
