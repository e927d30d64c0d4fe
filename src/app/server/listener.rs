//! The listening socket: the acceptor thread, the limit on clients, the
//! operator's slot, refusals.

use std::collections::{HashMap, VecDeque};
use std::io::{self, Read, Write};
use std::net::{Shutdown, SocketAddr, TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::{Receiver, Sender, channel};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::{
    Auth, Gate, Inbox, KEEPALIVE_IDLE, KEEPALIVE_INTERVAL, KEEPALIVE_PROBES, REFUSAL_LINGER,
    REFUSING, ServerError, ServerOptions, Token, spawn_client,
};
use crate::engine::ClientId;
use crate::protocol::reply::Reply;
use crate::stage::Input;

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
pub(super) struct Shared {
    pub(super) streams: Mutex<HashMap<ClientId, TcpStream>>,
    /// Connections being served (the operator's included).
    pub(super) clients: AtomicUsize,
    /// Whether the operator's slot is taken.
    pub(super) operator: AtomicBool,
}

impl Shared {
    /// Frees the operator's slot if `holds` (the connection's own flag)
    /// still says it is this connection's; a second call does nothing.
    pub(super) fn leave_operator(&self, holds: &AtomicBool) {
        if holds.swap(false, Ordering::AcqRel) {
            self.operator.store(false, Ordering::Release);
        }
    }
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

/// The line a connection past the limit is told.
pub(super) fn refusal(max_clients: usize) -> String {
    Reply::error(format!(
        "too many clients: {max_clients} are connected, the limit; try again later"
    ))
    .to_string()
}
