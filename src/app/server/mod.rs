//! The TCP side of the Animator: accepts clients (up to a limit, plus one
//! slot kept for the operator's console), turns their bytes into records on
//! one thread each, and writes replies from a queue on another, so a client
//! that floods, never reads, trickles bytes or vanishes mid-line never
//! stalls the main loop or anyone else.
//!
//! Every queue here is bounded, and each belongs to one client:
//!
//! - a client's records wait in its own queue of [`INCOMING_RECORDS`];
//!   when that is full its reader stops reading, and TCP flow control
//!   pushes back on the sender;
//! - the main loop takes at most [`CLIENT_BUDGET`] units of work from each
//!   client per loop ([`crate::protocol::Record::cost`]) and
//!   [`LOOP_BUDGET`] in all, round robin ([`Inbox::take`]);
//! - a client's replies wait in a queue of at most [`OUTGOING_BYTES`];
//!   what does not fit is dropped and counted (`? stats`);
//! - refused connections are told why and closed by the acceptor, at most
//!   [`REFUSING`] at a time.
//!
//! The stage sees only [`Input`](crate::stage::Input)s and answers through [`ClientOut`] (its
//! [`ReplySink`](crate::stage::ReplySink)); it never touches a socket.

mod auth;
mod client;
mod inbox;
mod listener;

pub use auth::{Auth, Token};
pub use client::ClientOut;
pub use inbox::Inbox;
pub use listener::Server;

use auth::Gate;
use client::spawn_client;
use listener::Shared;

use std::io;
use std::net::SocketAddr;
use std::time::Duration;

/// Records (or parse errors) one client may have waiting for the main loop.
pub const INCOMING_RECORDS: usize = 256;
/// Units of work ([`crate::protocol::Record::cost`]) taken from one client
/// per loop: 256 motor records, or 16 queries.
pub const CLIENT_BUDGET: u32 = 256;
/// Units of work taken from all clients together per loop.
pub const LOOP_BUDGET: u32 = 2048;
/// Bytes of replies queued per client before new ones are dropped.
pub const OUTGOING_BYTES: usize = 1 << 20;
/// Refused connections being told why and closed at once; beyond this the
/// oldest is closed at once.
pub const REFUSING: usize = 64;
/// How long a refused connection is kept open so its refusal arrives
/// (its bytes are read and dropped meanwhile).
pub const REFUSAL_LINGER: Duration = Duration::from_secs(1);
/// How long a client that must authenticate has for its first line.
pub const HANDSHAKE: Duration = Duration::from_secs(5);
/// How long a connection in the operator's slot has to send `! console`
/// (the console sends it as it connects) before it is refused as the
/// connection over the limit that it is.
pub const CONSOLE_CLAIM: Duration = Duration::from_secs(1);
/// TCP keepalive: first probe after this much silence, then every
/// [`KEEPALIVE_INTERVAL`], given up after [`KEEPALIVE_PROBES`], so a peer
/// that vanished (pulled cable, suspended laptop) frees its slot in about a
/// minute.
pub const KEEPALIVE_IDLE: Duration = Duration::from_secs(30);
pub const KEEPALIVE_INTERVAL: Duration = Duration::from_secs(10);
pub const KEEPALIVE_PROBES: u32 = 3;

/// What the server listens on and whom it lets in.
#[derive(Debug, Clone)]
pub struct ServerOptions {
    pub bind: String,
    /// 0 picks a free port.
    pub port: u16,
    pub max_clients: usize,
    pub auth: Auth,
}

#[derive(Debug, thiserror::Error)]
pub enum ServerError {
    #[error("cannot listen on {addr}: {error}")]
    Listen { addr: String, error: io::Error },
    #[error(
        "{addr} accepts other machines: give --token FILE (clients then send `! auth SECRET` first) or --no-auth to let anyone who can reach it drive the face"
    )]
    NeedsAuth { addr: SocketAddr },
}
