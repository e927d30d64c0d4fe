//! The TCP side of the Animator: accepts clients (up to a limit), turns
//! their bytes into lines on one thread each, and writes replies from a
//! bounded queue on another, so a client that never reads, trickles bytes
//! or vanishes mid-line never stalls the main loop or anyone else.
//!
//! The engine sees only [`Input`]s on a channel and answers through
//! [`ClientOut`] (its [`ReplySink`]); it never touches a socket.

use std::collections::HashMap;
use std::io::{self, Read, Write};
use std::net::{Shutdown, SocketAddr, TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::mpsc::{Receiver, Sender, SyncSender, TrySendError, channel, sync_channel};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crate::engine::{Input, ReplySink};
use crate::protocol::{Line, LineReader, looks_like_http};

/// Replies queued per client before new ones are dropped.
pub const OUTGOING_LINES: usize = 512;

/// Where replies to one client go: a bounded queue drained by its writer.
#[derive(Debug, Clone)]
pub struct ClientOut {
    tx: SyncSender<String>,
    dropped: Arc<AtomicU64>,
}

impl ReplySink for ClientOut {
    /// Queues one line (CR LF is added). A full queue drops the line and
    /// counts it: the client is not reading.
    fn send(&self, mut line: String) {
        line.push_str("\r\n");
        match self.tx.try_send(line) {
            Ok(()) => {}
            Err(TrySendError::Full(_)) | Err(TrySendError::Disconnected(_)) => {
                self.dropped.fetch_add(1, Ordering::Relaxed);
            }
        }
    }

    fn dropped(&self) -> u64 {
        self.dropped.load(Ordering::Relaxed)
    }
}

/// A running server; dropping it (or [`Server::shutdown`]) closes every
/// connection.
#[derive(Debug)]
pub struct Server {
    pub addr: SocketAddr,
    stop: Arc<AtomicBool>,
    streams: Arc<Mutex<HashMap<u64, TcpStream>>>,
    acceptor: Option<JoinHandle<()>>,
    clients: Arc<AtomicUsize>,
}

impl Server {
    /// Listens on `bind:port` (port 0 picks a free one) and sends events to
    /// `events`.
    pub fn start(
        bind: &str,
        port: u16,
        max_clients: usize,
        events: Sender<Input>,
    ) -> io::Result<Server> {
        let listener = TcpListener::bind((bind, port))?;
        let addr = listener.local_addr()?;
        // Non-blocking so the acceptor notices shutdown.
        listener.set_nonblocking(true)?;
        let stop = Arc::new(AtomicBool::new(false));
        let streams: Arc<Mutex<HashMap<u64, TcpStream>>> = Arc::default();
        let clients = Arc::new(AtomicUsize::new(0));
        let acceptor = {
            let (stop, streams, clients) = (stop.clone(), streams.clone(), clients.clone());
            std::thread::Builder::new()
                .name("toonface-accept".into())
                .spawn(move || accept_loop(listener, max_clients, events, stop, streams, clients))?
        };
        Ok(Server {
            addr,
            stop,
            streams,
            acceptor: Some(acceptor),
            clients,
        })
    }

    pub fn clients(&self) -> usize {
        self.clients.load(Ordering::Relaxed)
    }

    /// Stops accepting and closes every connection.
    pub fn shutdown(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Ok(streams) = self.streams.lock() {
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

fn accept_loop(
    listener: TcpListener,
    max_clients: usize,
    events: Sender<Input>,
    stop: Arc<AtomicBool>,
    streams: Arc<Mutex<HashMap<u64, TcpStream>>>,
    clients: Arc<AtomicUsize>,
) {
    let mut next_id = 1u64;
    while !stop.load(Ordering::Relaxed) {
        let (stream, peer) = match listener.accept() {
            Ok(c) => c,
            Err(e) if e.kind() == io::ErrorKind::WouldBlock => {
                std::thread::sleep(Duration::from_millis(5));
                continue;
            }
            Err(e) => {
                log::warn!("accept failed: {e}");
                std::thread::sleep(Duration::from_millis(50));
                continue;
            }
        };
        let _ = stream.set_nonblocking(false);
        let _ = stream.set_nodelay(true);
        if clients.load(Ordering::Relaxed) >= max_clients {
            log::warn!("refused {peer}: {max_clients} clients already connected");
            let mut s = stream;
            let _ = s.set_write_timeout(Some(Duration::from_millis(200)));
            let _ = s.write_all(
                format!("ERR too many clients: {max_clients} are connected, the limit; try again later\r\n").as_bytes(),
            );
            let _ = s.shutdown(Shutdown::Both);
            continue;
        }
        let id = next_id;
        next_id += 1;
        if let Err(e) = spawn_client(id, peer, stream, &events, &stop, &streams, &clients) {
            log::warn!("client {peer}: {e}");
        }
    }
}

fn spawn_client(
    id: u64,
    peer: SocketAddr,
    stream: TcpStream,
    events: &Sender<Input>,
    stop: &Arc<AtomicBool>,
    streams: &Arc<Mutex<HashMap<u64, TcpStream>>>,
    clients: &Arc<AtomicUsize>,
) -> io::Result<()> {
    let reader = stream.try_clone()?;
    let mut writer = stream.try_clone()?;
    if let Ok(mut s) = streams.lock() {
        s.insert(id, stream);
    }
    clients.fetch_add(1, Ordering::Relaxed);
    let (tx, rx): (SyncSender<String>, Receiver<String>) = sync_channel(OUTGOING_LINES);
    let out = ClientOut {
        tx,
        dropped: Arc::default(),
    };
    let refusals = out.clone();
    let _ = events.send(Input::Connected {
        id,
        peer: peer.to_string(),
        out: Box::new(out),
    });
    log::info!("client {id} connected from {peer}");

    // The writer blocks only itself when the client does not read. It ends
    // when the main loop drops the client's ClientOut (after the reader
    // reported the disconnect, so replies to the last lines still go out)
    // or when writing fails; then the connection is closed.
    let (streams_w, clients_w) = (streams.clone(), clients.clone());
    std::thread::Builder::new()
        .name(format!("toonface-write-{id}"))
        .spawn(move || {
            for line in rx {
                if writer.write_all(line.as_bytes()).is_err() {
                    break;
                }
            }
            if let Ok(mut s) = streams_w.lock()
                && let Some(stream) = s.remove(&id)
            {
                let _ = stream.shutdown(Shutdown::Both);
            }
            clients_w.fetch_sub(1, Ordering::Relaxed);
            log::info!("client {id} closed");
        })?;

    let (events, stop) = (events.clone(), stop.clone());
    std::thread::Builder::new()
        .name(format!("toonface-read-{id}"))
        .spawn(move || {
            read_loop(id, reader, &refusals, &events, &stop);
            drop(refusals);
            let _ = events.send(Input::Disconnected { id });
            log::info!("client {id} disconnected");
        })?;
    Ok(())
}

fn read_loop(
    id: u64,
    mut stream: TcpStream,
    out: &ClientOut,
    events: &Sender<Input>,
    stop: &AtomicBool,
) {
    let mut reader = LineReader::new();
    let mut first = true;
    let mut buf = [0u8; 4096];
    let mut lines = Vec::new();
    let _ = stream.set_read_timeout(Some(Duration::from_millis(250)));
    while !stop.load(Ordering::Relaxed) {
        match stream.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => {
                let at = Instant::now();
                reader.feed(&buf[..n], &mut lines);
                for line in lines.drain(..) {
                    if std::mem::take(&mut first)
                        && let Line::Text(t) = &line
                        && looks_like_http(t)
                    {
                        // Nothing on an HTTP connection runs (a web page
                        // cannot drive the face); the writer sends this and
                        // closes it.
                        log::warn!("client {id}: an HTTP request, refused");
                        out.send("ERR this is not an HTTP server; closing".into());
                        let _ = stream.shutdown(Shutdown::Read);
                        return;
                    }
                    if events.send(Input::Line { id, at, line }).is_err() {
                        return;
                    }
                }
            }
            Err(e)
                if matches!(
                    e.kind(),
                    io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut
                ) => {}
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(_) => break,
        }
    }
}

/// A channel for the engine's inputs, for the main loop to own.
pub fn events() -> (Sender<Input>, Receiver<Input>) {
    channel()
}
