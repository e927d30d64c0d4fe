//! The web side of the Animator (`run --web ADDR:PORT`): the viewer page
//! over HTTP, and the protocol over WebSocket.
//!
//! | module | owns |
//! | --- | --- |
//! | `http` | one request's head: routing, the viewer's files, `Origin` and `Host` checks, the upgrade |
//! | `socket` | one WebSocket: its messages to and from a protocol connection of its own |
//! | `scene` | a posed scene as one message for the viewer page |
//!
//! A WebSocket is a client of the animator's own TCP port, on loopback:
//! each text message goes there as lines, each line that comes back is a
//! text message. So a WebSocket client counts in the same client limit, is
//! let in by the same `! auth` first line (a token never goes in the URL),
//! and gets the same bounds, fairness and `ERR col N:` answers as any
//! other. Connections to `/ws/view` also get the posed scene each frame it
//! changes (only the newest one waits for a slow tab). Only pages from
//! the viewer's own origin (or `--web-origin`) may open one.

mod http;
mod scene;
mod socket;

use std::io;
use std::net::{SocketAddr, TcpListener};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

use crate::face::Color;
use crate::geometry::Scene;

/// The longest WebSocket message taken (as a BML document on the wire).
pub const MAX_MESSAGE: usize = 64 * 1024;
/// The longest request head taken.
pub const MAX_HEAD: usize = 8 * 1024;
/// How long a connection has to send its request head.
pub const HEAD_WAIT: Duration = Duration::from_secs(5);
/// Web connections served at once (pages, sockets and requests together);
/// past this a new one is closed at once. The animator's own client limit
/// still bounds the sockets.
pub const MAX_CONNECTIONS: usize = 128;

/// Where and for whom the web side listens.
#[derive(Debug, Clone)]
pub struct WebOptions {
    pub bind: String,
    pub port: u16,
    /// Origins (`http://host:port`) besides the viewer's own whose pages
    /// may open a WebSocket.
    pub origins: Vec<String>,
}

/// Why the web side could not start.
#[derive(Debug, thiserror::Error)]
pub enum WebError {
    #[error("--web {addr}: {error}")]
    Listen { addr: String, error: io::Error },
}

/// The scene's newest message for the viewers, and who watches.
#[derive(Debug, Default)]
pub(crate) struct Viewers {
    watching: AtomicUsize,
    newest: Mutex<Option<Arc<str>>>,
    /// Bumped with each new scene; a viewer sends when it has not seen it.
    serial: AtomicUsize,
    wake: std::sync::Condvar,
}

impl Viewers {
    /// The newest scene after `seen` (its serial; 0 before the first),
    /// waiting at most `wait`.
    pub(crate) fn after(&self, seen: usize, wait: Duration) -> Option<(usize, Arc<str>)> {
        let guard = self.newest.lock().ok()?;
        let (guard, _) = self
            .wake
            .wait_timeout_while(guard, wait, |_| self.serial.load(Ordering::Acquire) == seen)
            .ok()?;
        let serial = self.serial.load(Ordering::Acquire);
        (serial != seen).then(|| guard.clone().map(|s| (serial, s)))?
    }
}

/// The running web side.
#[derive(Debug)]
pub struct Web {
    pub addr: SocketAddr,
    stop: Arc<AtomicBool>,
    viewers: Arc<Viewers>,
    acceptor: Option<JoinHandle<()>>,
    /// The scene last offered and its message: an unchanged pose is not
    /// written out again.
    last_scene: Scene,
    last: String,
    background: Color,
}

impl Web {
    /// Listens as `options` say; its WebSockets connect to the protocol
    /// port at `tcp`.
    pub fn start(
        options: &WebOptions,
        tcp: SocketAddr,
        background: Color,
    ) -> Result<Web, WebError> {
        let addr = format!("{}:{}", options.bind, options.port);
        let listen = |error| WebError::Listen {
            addr: addr.clone(),
            error,
        };
        let listener = TcpListener::bind((options.bind.as_str(), options.port)).map_err(listen)?;
        let local = listener.local_addr().map_err(listen)?;
        listener.set_nonblocking(true).map_err(listen)?;
        let stop = Arc::new(AtomicBool::new(false));
        let viewers = Arc::new(Viewers::default());
        let site = Arc::new(http::Site::new(local, &options.origins));
        let tcp = SocketAddr::new(std::net::Ipv4Addr::LOCALHOST.into(), tcp.port());
        let acceptor = {
            let (stop, viewers) = (stop.clone(), viewers.clone());
            std::thread::Builder::new()
                .name("toonface-web".into())
                .spawn(move || accept(listener, &stop, &site, tcp, &viewers))
                .map_err(listen)?
        };
        log::info!("web viewer on http://{local}/");
        Ok(Web {
            addr: local,
            stop,
            viewers,
            acceptor: Some(acceptor),
            last_scene: Scene::default(),
            last: String::new(),
            background,
        })
    }

    /// Offers the posed `scene` to the viewers (nothing when none watch,
    /// or when it is the same as the last).
    pub fn publish(&mut self, scene: &Scene) {
        if self.viewers.watching.load(Ordering::Acquire) == 0 || *scene == self.last_scene {
            return;
        }
        self.last_scene.clone_from(scene);
        let m = scene::message(scene, self.background);
        if m == self.last {
            return;
        }
        // When it was sent (ms since 1970), so a viewer can tell how far
        // behind it is.
        let sent = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0.0, |d| d.as_secs_f64() * 1000.0);
        let stamped = format!("{},\"t\":{sent:.3}}}", &m[..m.len() - 1]);
        if let Ok(mut newest) = self.viewers.newest.lock() {
            *newest = Some(Arc::from(stamped.as_str()));
            self.viewers.serial.fetch_add(1, Ordering::AcqRel);
        }
        self.viewers.wake.notify_all();
        self.last = m;
    }

    /// Stops accepting; open WebSockets end with the animator's TCP side.
    pub fn shutdown(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        self.viewers.wake.notify_all();
        if let Some(a) = self.acceptor.take() {
            let _ = a.join();
        }
    }
}

impl Drop for Web {
    fn drop(&mut self) {
        self.shutdown();
    }
}

fn accept(
    listener: TcpListener,
    stop: &Arc<AtomicBool>,
    site: &Arc<http::Site>,
    tcp: SocketAddr,
    viewers: &Arc<Viewers>,
) {
    let open = Arc::new(AtomicUsize::new(0));
    while !stop.load(Ordering::Relaxed) {
        match listener.accept() {
            Ok((stream, peer)) => {
                if open.load(Ordering::Acquire) >= MAX_CONNECTIONS {
                    log::warn!("web: {peer} refused: {MAX_CONNECTIONS} connections open");
                    continue;
                }
                let _ = stream.set_nonblocking(false);
                let _ = stream.set_nodelay(true);
                let (site, viewers, stop, open) =
                    (site.clone(), viewers.clone(), stop.clone(), open.clone());
                open.fetch_add(1, Ordering::AcqRel);
                let spawned = std::thread::Builder::new()
                    .name("toonface-web-conn".into())
                    .spawn(move || {
                        http::serve(stream, peer, &site, tcp, &viewers, &stop);
                        open.fetch_sub(1, Ordering::AcqRel);
                    });
                if let Err(e) = spawned {
                    log::warn!("web: {peer}: {e}");
                }
            }
            Err(e) if e.kind() == io::ErrorKind::WouldBlock => {
                std::thread::sleep(Duration::from_millis(5));
            }
            Err(e) => {
                log::warn!("web: accept failed: {e}");
                std::thread::sleep(Duration::from_millis(50));
            }
        }
    }
}
