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
//! The engine sees only [`Input`]s and answers through [`ClientOut`] (its
//! [`ReplySink`]); it never touches a socket.

use std::collections::{HashMap, VecDeque};
use std::io::{self, Read, Write};
use std::net::{Shutdown, SocketAddr, TcpListener, TcpStream};
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::mpsc::{Receiver, Sender, SyncSender, TryRecvError, channel, sync_channel};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crate::engine::{ClientId, Input, ReplySink};
use crate::protocol::{Line, LineReader, auth_secret, looks_like_http, parse_line};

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

/// A shared secret read from a file (`--token FILE`). It is never printed.
#[derive(Clone)]
pub struct Token(String);

impl std::fmt::Debug for Token {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Token(..)")
    }
}

impl Token {
    /// The file's first line, without surrounding white space.
    pub fn read(path: &Path) -> Result<Token, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read the token file {}: {e}", path.display()))?;
        let secret = text.lines().next().unwrap_or("").trim();
        if secret.is_empty() {
            return Err(format!("the token file {} is empty", path.display()));
        }
        if secret.len() > 1024 || secret.chars().any(char::is_control) {
            return Err(format!(
                "the token in {} must be one line of at most 1024 printable characters",
                path.display()
            ));
        }
        Ok(Token(secret.to_string()))
    }

    /// A token from a string (for tests and the console).
    pub fn new(secret: &str) -> Token {
        Token(secret.trim().to_string())
    }

    pub fn secret(&self) -> &str {
        &self.0
    }

    /// Compares in time that does not depend on where they differ.
    fn matches(&self, offered: &str) -> bool {
        let (a, b) = (self.0.as_bytes(), offered.as_bytes());
        let mut diff = a.len() ^ b.len();
        for (i, x) in a.iter().enumerate() {
            diff |= usize::from(x ^ b.get(i).copied().unwrap_or(0));
        }
        diff == 0
    }
}

/// Who may connect.
#[derive(Debug, Clone, Default)]
pub enum Auth {
    /// Anyone who can reach the port, which must then be a loopback one.
    #[default]
    LoopbackOnly,
    /// Anyone, on any address (`--no-auth`).
    Off,
    /// Clients whose first line is `! auth SECRET`.
    Token(Token),
}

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

impl ReplySink for ClientOut {
    /// Queues one line (CR LF is added). A line that does not fit in the
    /// client's [`OUTGOING_BYTES`] is dropped and counted: the client is
    /// not reading.
    fn send(&self, mut line: String) {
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

    fn dropped(&self) -> u64 {
        self.dropped.load(Ordering::Relaxed)
    }
}

/// The main loop's side of the clients: each one's queue of records, taken
/// within budgets.
#[derive(Debug)]
pub struct Inbox {
    joined: Receiver<Receiver<Input>>,
    queues: Vec<Receiver<Input>>,
    /// Whose turn it is to go first.
    next: usize,
}

impl Inbox {
    fn new(joined: Receiver<Receiver<Input>>) -> Inbox {
        Inbox {
            joined,
            queues: Vec::new(),
            next: 0,
        }
    }

    /// Appends this loop's share of what the clients sent to `out`: one
    /// input from each client in turn (starting one further each loop),
    /// until each has spent [`CLIENT_BUDGET`], all together
    /// [`LOOP_BUDGET`], or nothing is waiting.
    pub fn take(&mut self, out: &mut Vec<Input>) {
        while let Ok(q) = self.joined.try_recv() {
            self.queues.push(q);
        }
        let n = self.queues.len();
        if n == 0 {
            return;
        }
        let first = self.next % n;
        self.next = first + 1;
        let mut spent = vec![0u32; n];
        let mut open = vec![true; n];
        let mut gone = Vec::new();
        let mut total = 0u32;
        'rounds: while open.iter().any(|&o| o) {
            for k in 0..n {
                let i = (first + k) % n;
                if !open[i] {
                    continue;
                }
                match self.queues[i].try_recv() {
                    Ok(input) => {
                        let cost = cost(&input);
                        if matches!(input, Input::Disconnected { .. }) {
                            open[i] = false;
                            gone.push(i);
                        }
                        out.push(input);
                        spent[i] += cost;
                        total += cost;
                        open[i] &= spent[i] < CLIENT_BUDGET;
                        if total >= LOOP_BUDGET {
                            break 'rounds;
                        }
                    }
                    Err(TryRecvError::Empty) => open[i] = false,
                    Err(TryRecvError::Disconnected) => {
                        open[i] = false;
                        gone.push(i);
                    }
                }
            }
        }
        gone.sort_unstable();
        for i in gone.into_iter().rev() {
            self.queues.swap_remove(i);
        }
    }

    /// Clients whose queues the inbox holds.
    pub fn clients(&self) -> usize {
        self.queues.len()
    }
}

fn cost(input: &Input) -> u32 {
    match input {
        Input::Record { record: Ok(r), .. } => r.cost(),
        Input::Record { record: Err(_), .. } | Input::Line { .. } => 1,
        _ => 0,
    }
}

/// A running server; dropping it (or [`Server::shutdown`]) closes every
/// connection.
#[derive(Debug)]
pub struct Server {
    pub addr: SocketAddr,
    stop: Arc<AtomicBool>,
    shared: Arc<Shared>,
    acceptor: Option<JoinHandle<()>>,
}

/// What the acceptor and the client threads share.
#[derive(Debug, Default)]
struct Shared {
    streams: Mutex<HashMap<ClientId, TcpStream>>,
    /// Connections being served (the operator's included).
    clients: AtomicUsize,
    /// Whether the operator's slot is taken.
    operator: AtomicBool,
}

impl Server {
    /// Listens as `options` say; the main loop takes what clients send
    /// from the returned [`Inbox`].
    pub fn start(options: &ServerOptions) -> Result<(Server, Inbox), ServerError> {
        let addr = format!("{}:{}", options.bind, options.port);
        let listen = |error| ServerError::Listen {
            addr: addr.clone(),
            error,
        };
        let listener = TcpListener::bind((options.bind.as_str(), options.port)).map_err(listen)?;
        let local = listener.local_addr().map_err(listen)?;
        if matches!(options.auth, Auth::LoopbackOnly) && !local.ip().is_loopback() {
            return Err(ServerError::NeedsAuth { addr: local });
        }
        // Non-blocking so the acceptor notices shutdown.
        listener.set_nonblocking(true).map_err(listen)?;
        let stop = Arc::new(AtomicBool::new(false));
        let shared = Arc::new(Shared::default());
        let (joined_tx, joined) = channel();
        let acceptor = {
            let (stop, shared) = (stop.clone(), shared.clone());
            let token = match &options.auth {
                Auth::Token(t) => Some(Arc::new(t.clone())),
                _ => None,
            };
            let acceptor = Acceptor {
                listener,
                max_clients: options.max_clients,
                token,
                joined: joined_tx,
                stop,
                shared,
                refusing: VecDeque::new(),
                next_id: 1,
            };
            std::thread::Builder::new()
                .name("toonface-accept".into())
                .spawn(move || acceptor.run())
                .map_err(listen)?
        };
        let server = Server {
            addr: local,
            stop,
            shared,
            acceptor: Some(acceptor),
        };
        Ok((server, Inbox::new(joined)))
    }

    /// Connections being served.
    pub fn clients(&self) -> usize {
        self.shared.clients.load(Ordering::Relaxed)
    }

    /// Stops accepting and closes every connection.
    pub fn shutdown(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Ok(streams) = self.shared.streams.lock() {
            for s in streams.values() {
                let _ = s.shutdown(Shutdown::Both);
            }
        }
        if let Some(a) = self.acceptor.take() {
            let _ = a.join();
        }
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        self.shutdown();
    }
}

struct Acceptor {
    listener: TcpListener,
    max_clients: usize,
    token: Option<Arc<Token>>,
    joined: Sender<Receiver<Input>>,
    stop: Arc<AtomicBool>,
    shared: Arc<Shared>,
    /// Refused connections, told why, closing when their peer has read it.
    refusing: VecDeque<(TcpStream, Instant)>,
    next_id: ClientId,
}

impl Acceptor {
    fn run(mut self) {
        while !self.stop.load(Ordering::Relaxed) {
            match self.listener.accept() {
                Ok((stream, peer)) => self.admit(stream, peer),
                Err(e) if e.kind() == io::ErrorKind::WouldBlock => {
                    std::thread::sleep(Duration::from_millis(5));
                }
                Err(e) => {
                    log::warn!("accept failed: {e}");
                    std::thread::sleep(Duration::from_millis(50));
                }
            }
            self.linger();
        }
    }

    fn admit(&mut self, stream: TcpStream, peer: SocketAddr) {
        let _ = stream.set_nodelay(true);
        let keepalive = socket2::TcpKeepalive::new()
            .with_time(KEEPALIVE_IDLE)
            .with_interval(KEEPALIVE_INTERVAL)
            .with_retries(KEEPALIVE_PROBES);
        if let Err(e) = socket2::SockRef::from(&stream).set_tcp_keepalive(&keepalive) {
            log::warn!("client {peer}: no TCP keepalive: {e}");
        }
        let full = self.shared.clients.load(Ordering::Acquire) >= self.max_clients;
        // When every slot is taken, one more from this machine may still
        // come in if its first line claims the operator's console slot.
        let operator =
            full && peer.ip().is_loopback() && !self.shared.operator.swap(true, Ordering::AcqRel);
        if full && !operator {
            log::warn!(
                "refused {peer}: {} clients already connected",
                self.max_clients
            );
            self.refuse(stream, &refusal(self.max_clients));
            return;
        }
        let gate = Gate {
            token: self.token.clone(),
            operator: operator.then(|| refusal(self.max_clients)),
        };
        let id = self.next_id;
        self.next_id += 1;
        if let Err(e) = spawn_client(id, peer, stream, gate, &self.joined, &self.shared) {
            log::warn!("client {peer}: {e}");
            if operator {
                self.shared.operator.store(false, Ordering::Release);
            }
        }
    }

    /// Tells a connection why it is refused, then closes it once its peer
    /// has had the time to read that.
    fn refuse(&mut self, mut stream: TcpStream, why: &str) {
        // A new socket's send buffer is empty: a short line always fits.
        let _ = stream.set_nonblocking(true);
        let _ = stream.write_all(format!("{why}\r\n").as_bytes());
        let _ = stream.shutdown(Shutdown::Write);
        if self.refusing.len() >= REFUSING {
            self.refusing.pop_front();
        }
        self.refusing.push_back((stream, Instant::now()));
    }

    /// Reads (and drops) what refused peers still send, so closing does not
    /// reset the connection before they read the refusal; closes those that
    /// are done or have had [`REFUSAL_LINGER`].
    fn linger(&mut self) {
        let mut buf = [0u8; 1024];
        self.refusing.retain_mut(|(s, since)| {
            if since.elapsed() >= REFUSAL_LINGER {
                return false;
            }
            loop {
                match s.read(&mut buf) {
                    Ok(0) => return false,
                    Ok(_) => {}
                    Err(e) if e.kind() == io::ErrorKind::WouldBlock => return true,
                    Err(_) => return false,
                }
            }
        });
    }
}

fn refusal(max_clients: usize) -> String {
    format!("ERR too many clients: {max_clients} are connected, the limit; try again later")
}

/// What a connection must send before its lines run.
#[derive(Debug, Clone)]
struct Gate {
    /// `! auth SECRET` first, with this secret.
    token: Option<Arc<Token>>,
    /// In the operator's slot: `! console` next, or this refusal.
    operator: Option<String>,
}

fn spawn_client(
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
            if operator {
                writer_shared.operator.store(false, Ordering::Release);
            }
            log::info!("client {id} closed");
        })?;
    if let Ok(mut s) = shared.streams.lock() {
        s.insert(id, stream);
    }
    shared.clients.fetch_add(1, Ordering::AcqRel);
    let _ = joined.send(queue);
    log::info!("client {id} connected from {peer}");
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
                connected: false,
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
    /// Whether the engine has been told of this client.
    connected: bool,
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
                self.out.send(format!(
                    "ERR no `! auth SECRET` line within {} s; closing",
                    HANDSHAKE.as_secs()
                ));
                self.close();
                return;
            }
            if self.gate.token.is_none()
                && opened.elapsed() >= CONSOLE_CLAIM
                && let Some(refusal) = self.gate.operator.take()
            {
                self.out.send(refusal);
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
                .send("ERR this is not an HTTP server; closing".into());
            return Next::Close;
        }
        if let Some(secret) = text.and_then(auth_secret) {
            return self.auth(secret);
        }
        if self.gate.token.is_some() {
            log::warn!("client {}: no `! auth` line first, closed", self.id);
            self.out
                .send("ERR this animator needs `! auth SECRET` as the first line; closing".into());
            return Next::Close;
        }
        if let Some(refusal) = self.gate.operator.take() {
            let console = text.is_some_and(|t| t.split_whitespace().eq(["!", "console"]));
            if !console {
                self.out.send(refusal);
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
                self.out.send("OK auth".into());
                if self.gate.operator.is_none() && !self.connected {
                    self.connect();
                }
                Next::Go
            }
            Some(_) => {
                log::warn!("client {} ({}): wrong secret, closed", self.id, self.peer);
                self.out.send("ERR auth: wrong secret; closing".into());
                Next::Close
            }
            None => {
                self.out
                    .send("OK auth (no secret is needed, or it was given)".into());
                Next::Go
            }
        }
    }

    /// Parses the line and queues its records, waiting (and so no longer
    /// reading the socket) while the queue is full.
    fn forward(&mut self, line: Line, at: Instant) -> Next {
        let id = self.id;
        let records: Vec<Input> = match line {
            Line::Invalid(why) => vec![Input::Record {
                id,
                at,
                record: Err(why),
            }],
            Line::Text(t) => parse_line(&t)
                .into_iter()
                .map(|r| Input::Record {
                    id,
                    at,
                    record: r.map_err(|e| e.to_string()),
                })
                .collect(),
        };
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
    use crate::protocol::{Query, Record};

    fn record(id: ClientId, r: Record) -> Input {
        Input::Record {
            id,
            at: Instant::now(),
            record: Ok(r),
        }
    }

    fn inbox() -> (Sender<Receiver<Input>>, Inbox) {
        let (joined_tx, joined) = channel();
        (joined_tx, Inbox::new(joined))
    }

    fn id_of(i: &Input) -> ClientId {
        match i {
            Input::Record { id, .. } | Input::Disconnected { id } => *id,
            _ => 0,
        }
    }

    #[test]
    fn the_inbox_takes_a_fair_share_from_each_client() {
        let (joined_tx, mut inbox) = inbox();
        let (flood, q1) = sync_channel(INCOMING_RECORDS);
        let (calm, q2) = sync_channel(INCOMING_RECORDS);
        joined_tx.send(q1).unwrap();
        joined_tx.send(q2).unwrap();
        for _ in 0..INCOMING_RECORDS {
            flood.send(record(1, Record::Query(Query::Stats))).unwrap();
        }
        calm.send(record(2, Record::Query(Query::State))).unwrap();
        calm.send(Input::Disconnected { id: 2 }).unwrap();
        let mut out = Vec::new();
        inbox.take(&mut out);
        // The flood gets its budget (16 queries), the other client all it sent.
        let from = |id| out.iter().filter(|i| id_of(i) == id).count();
        assert_eq!(from(1) as u32, CLIENT_BUDGET / 16);
        assert_eq!(from(2), 2);
        // The client that left is gone from the inbox.
        assert_eq!(inbox.clients(), 1);
        let mut out = Vec::new();
        inbox.take(&mut out);
        assert_eq!(out.len() as u32, CLIENT_BUDGET / 16);
    }

    #[test]
    fn the_loop_budget_bounds_all_clients_together() {
        let (joined_tx, mut inbox) = inbox();
        let mut senders = Vec::new();
        for id in 0..40 {
            let (tx, q) = sync_channel(INCOMING_RECORDS);
            for _ in 0..100 {
                tx.send(record(id, Record::Query(Query::Stats))).unwrap();
            }
            senders.push(tx);
            joined_tx.send(q).unwrap();
        }
        let mut out = Vec::new();
        inbox.take(&mut out);
        assert_eq!(out.len() as u32, LOOP_BUDGET / 16);
        // Round robin: no client got more than one more than another.
        let counts: Vec<usize> = (0..40)
            .map(|id| out.iter().filter(|i| id_of(i) == id).count())
            .collect();
        let (lo, hi) = (counts.iter().min(), counts.iter().max());
        assert!(hi.unwrap() - lo.unwrap() <= 1, "{counts:?}");
    }

    #[test]
    fn replies_are_bounded_in_bytes() {
        let (out, rx) = ClientOut::new();
        let line = "x".repeat(1000);
        for _ in 0..2000 {
            out.send(line.clone());
        }
        let kept = rx.try_iter().count();
        assert_eq!(kept, OUTGOING_BYTES / 1002);
        assert_eq!(out.dropped(), 2000 - kept as u64);
    }

    #[test]
    fn tokens_compare_whole() {
        let t = Token::new("s3cret\n");
        assert!(t.matches("s3cret"));
        assert!(!t.matches("s3cre"));
        assert!(!t.matches("s3cretx"));
        assert!(!t.matches(""));
        assert_eq!(format!("{t:?}"), "Token(..)");
    }
}
