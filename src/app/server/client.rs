//! One connection: its reader thread (bytes to lines to records, the
//! handshake) and its writer (replies from a queue bounded in bytes).

use std::io::{self, Read, Write};
use std::net::{Shutdown, SocketAddr, TcpStream};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::mpsc::{Receiver, Sender, SyncSender, channel, sync_channel};
use std::time::{Duration, Instant};

use super::{CONSOLE_CLAIM, Gate, HANDSHAKE, INCOMING_RECORDS, OUTGOING_BYTES, Shared};
use crate::engine::ClientId;
use crate::protocol::bml::Collector;
use crate::protocol::reply::{Done, Reply};
use crate::protocol::{Line, LineReader, auth_secret, looks_like_http};
use crate::stage::{Input, ReplySink};

/// Where replies to one client go: a queue bounded in bytes, drained by its
/// writer.
#[derive(Debug, Clone)]
pub struct ClientOut {
    tx: Sender<String>,
    queued: Arc<AtomicUsize>,
    dropped: Arc<AtomicU64>,
}

impl ClientOut {
    fn new() -> (ClientOut, Receiver<String>) {
        let (tx, rx) = channel();
        let out = ClientOut {
            tx,
            queued: Arc::default(),
            dropped: Arc::default(),
        };
        (out, rx)
    }
}

impl ClientOut {
    /// Queues one line (CR LF is added). A line that does not fit in the
    /// client's [`OUTGOING_BYTES`] is dropped and counted: the client is
    /// not reading.
    fn send_line(&self, mut line: String) {
        line.push_str("\r\n");
        let n = line.len();
        let fits = self
            .queued
            .fetch_update(Ordering::AcqRel, Ordering::Acquire, |q| {
                (q + n <= OUTGOING_BYTES).then_some(q + n)
            })
            .is_ok();
        if !fits || self.tx.send(line).is_err() {
            if fits {
                self.queued.fetch_sub(n, Ordering::AcqRel);
            }
            self.dropped.fetch_add(1, Ordering::Relaxed);
        }
    }
}

impl ReplySink for ClientOut {
    /// Queues the reply's line: where a typed reply becomes bytes.
    fn send(&self, reply: &Reply) {
        self.send_line(reply.to_string());
    }

    fn dropped(&self) -> u64 {
        self.dropped.load(Ordering::Relaxed)
    }
}

/// Starts client `id`'s reader and writer threads.
pub(super) fn spawn_client(
    id: ClientId,
    peer: SocketAddr,
    stream: TcpStream,
    gate: Gate,
    joined: &Sender<Receiver<Input>>,
    shared: &Arc<Shared>,
) -> io::Result<()> {
    let reader = stream.try_clone()?;
    let mut writer = stream.try_clone()?;
    let (out, replies) = ClientOut::new();
    let (records, queue) = sync_channel(INCOMING_RECORDS);
    let operator = gate.operator.is_some();
    // Whether this connection still holds the operator's slot: let go once,
    // by the reader as it refuses (before the refusal goes out, so the one
    // who reads it may take the slot) or by the writer as it closes.
    let holds = Arc::new(AtomicBool::new(operator));
    let writer_holds = holds.clone();
    // The writer blocks only itself when the client does not read. It ends
    // when every ClientOut is gone (the reader's when it stops, the
    // engine's after it saw the disconnect, so replies to the last lines
    // still go out) or when writing fails; then the connection is closed.
    let writer_shared = shared.clone();
    let queued = out.queued.clone();
    std::thread::Builder::new()
        .name(format!("toonface-write-{id}"))
        .spawn(move || {
            for line in replies {
                let failed = writer.write_all(line.as_bytes()).is_err();
                queued.fetch_sub(line.len(), Ordering::AcqRel);
                if failed {
                    break;
                }
            }
            if let Ok(mut s) = writer_shared.streams.lock()
                && let Some(stream) = s.remove(&id)
            {
                let _ = stream.shutdown(Shutdown::Both);
            }
            writer_shared.clients.fetch_sub(1, Ordering::AcqRel);
            writer_shared.leave_operator(&writer_holds);
            log::info!("client {id} closed");
        })?;
    if let Ok(mut s) = shared.streams.lock() {
        s.insert(id, stream);
    }
    shared.clients.fetch_add(1, Ordering::AcqRel);
    let _ = joined.send(queue);
    log::info!("client {id} connected from {peer}");
    let shared = shared.clone();
    std::thread::Builder::new()
        .name(format!("toonface-read-{id}"))
        .spawn(move || {
            let mut client = Reader {
                id,
                peer,
                stream: reader,
                out,
                records,
                gate,
                operator,
                holds,
                shared,
                connected: false,
                documents: Collector::new(),
            };
            client.run();
            if client.connected {
                let _ = client.records.send(Input::Disconnected { id });
            }
            log::info!("client {id} disconnected");
        })?;
    Ok(())
}

/// One client's reading side.
struct Reader {
    id: ClientId,
    peer: SocketAddr,
    stream: TcpStream,
    out: ClientOut,
    records: SyncSender<Input>,
    gate: Gate,
    /// In the operator's slot.
    operator: bool,
    /// Whether it still holds that slot (see [`Shared::leave_operator`]).
    holds: Arc<AtomicBool>,
    shared: Arc<Shared>,
    /// Whether the engine has been told of this client.
    connected: bool,
    /// The BML document being read, across lines.
    documents: Collector,
}

/// What to do with the connection after a line.
enum Next {
    Go,
    Close,
}

impl Reader {
    fn run(&mut self) {
        let mut reader = LineReader::new();
        let mut buf = [0u8; 4096];
        let mut lines = Vec::new();
        let opened = Instant::now();
        // Until it is let in, the reader wakes to check the time it has
        // left; then (in connect) it just waits for bytes.
        let _ = self
            .stream
            .set_read_timeout(Some(Duration::from_millis(100)));
        let gated = self.gate.token.is_some() || self.gate.operator.is_some();
        if !gated {
            self.connect();
        }
        let mut first = true;
        loop {
            match self.stream.read(&mut buf) {
                Ok(0) => return,
                Ok(n) => {
                    let at = Instant::now();
                    reader.feed(&buf[..n], &mut lines);
                    for line in std::mem::take(&mut lines) {
                        if let Next::Close = self.line(line, at, std::mem::take(&mut first)) {
                            self.close();
                            return;
                        }
                    }
                }
                Err(e)
                    if matches!(
                        e.kind(),
                        io::ErrorKind::WouldBlock
                            | io::ErrorKind::TimedOut
                            | io::ErrorKind::Interrupted
                    ) => {}
                Err(_) => return,
            }
            if !self.connected && opened.elapsed() >= HANDSHAKE {
                let late = format!(
                    "no `! auth SECRET` line within {} s; closing",
                    HANDSHAKE.as_secs()
                );
                self.out.send(&Reply::error(late));
                self.close();
                return;
            }
            if self.gate.token.is_none()
                && opened.elapsed() >= CONSOLE_CLAIM
                && let Some(refusal) = self.gate.operator.take()
            {
                self.shared.leave_operator(&self.holds);
                self.out.send_line(refusal);
                self.close();
                return;
            }
        }
    }

    /// Tells the engine of this client.
    fn connect(&mut self) {
        let peer = match self.operator {
            true => format!("{} (operator)", self.peer),
            false => self.peer.to_string(),
        };
        let out = Box::new(self.out.clone());
        let connected = Input::Connected {
            id: self.id,
            peer,
            out,
        };
        self.connected = self.records.send(connected).is_ok();
        // From here on the reader waits for bytes however long they take
        // (shutdown closes the socket under it): no wake-ups while idle.
        let _ = self.stream.set_read_timeout(None);
    }

    /// Stops reading; the writer sends what is queued, then closes.
    fn close(&mut self) {
        let _ = self.stream.shutdown(Shutdown::Read);
    }

    fn line(&mut self, line: Line, at: Instant, first: bool) -> Next {
        let text = match &line {
            Line::Text(t) => Some(t.as_str()),
            Line::Invalid(_) => None,
        };
        if first && text.is_some_and(looks_like_http) {
            // Nothing on an HTTP connection runs (a web page cannot drive
            // the face).
            log::warn!("client {}: an HTTP request, refused", self.id);
            self.out
                .send(&Reply::error("this is not an HTTP server; closing"));
            return Next::Close;
        }
        if let Some(secret) = text.and_then(auth_secret) {
            return self.auth(secret);
        }
        if self.gate.token.is_some() {
            log::warn!("client {}: no `! auth` line first, closed", self.id);
            let needed = "this animator needs `! auth SECRET` as the first line; closing";
            self.out.send(&Reply::error(needed));
            return Next::Close;
        }
        if let Some(refusal) = self.gate.operator.take() {
            let console = text.is_some_and(|t| t.split_whitespace().eq(["!", "console"]));
            if !console {
                self.shared.leave_operator(&self.holds);
                self.out.send_line(refusal);
                return Next::Close;
            }
            log::info!("client {}: the operator's console", self.id);
        }
        if !self.connected {
            self.connect();
        }
        self.forward(line, at)
    }

    fn auth(&mut self, secret: &str) -> Next {
        match self.gate.token.take() {
            Some(token) if token.matches(secret) => {
                self.out.send(&Reply::Ok(Done::Auth { needed: true }));
                if self.gate.operator.is_none() && !self.connected {
                    self.connect();
                }
                Next::Go
            }
            Some(_) => {
                log::warn!("client {} ({}): wrong secret, closed", self.id, self.peer);
                self.out.send(&Reply::error("auth: wrong secret; closing"));
                Next::Close
            }
            None => {
                self.out.send(&Reply::Ok(Done::Auth { needed: false }));
                Next::Go
            }
        }
    }

    /// Parses the line and queues its records, waiting (and so no longer
    /// reading the socket) while the queue is full.
    fn forward(&mut self, line: Line, at: Instant) -> Next {
        let id = self.id;
        let records = Input::from_line(&mut self.documents, id, at, line);
        for r in records {
            if self.records.send(r).is_err() {
                // The main loop has gone.
                return Next::Close;
            }
        }
        Next::Go
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replies_are_bounded_in_bytes() {
        let (out, rx) = ClientOut::new();
        let line = "x".repeat(1000);
        for _ in 0..2000 {
            out.send_line(line.clone());
        }
        let kept = rx.try_iter().count();
        assert_eq!(kept, OUTGOING_BYTES / 1002);
        assert_eq!(out.dropped(), 2000 - kept as u64);
    }
}
