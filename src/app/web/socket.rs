//! One WebSocket (framed by `tungstenite`), bridged to a protocol
//! connection of its own on the animator's TCP port: each text message
//! goes there as lines (a binary one as a stream's `&=` chunk), each line
//! back is a text message; a viewer also gets the newest scene.
//!
//! One thread owns the socket's framing and writes; others only read (the
//! socket's bytes, the protocol's lines) or wait for scenes, and hand
//! over through one bounded queue, so writes never interleave and a slow
//! tab holds back only its own connection.

use std::collections::VecDeque;
use std::io::{self, BufRead, BufReader, Read, Write};
use std::net::{Shutdown, SocketAddr, TcpStream};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{SyncSender, sync_channel};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use base64::Engine as _;
use tungstenite::protocol::frame::CloseFrame;
use tungstenite::protocol::frame::coding::CloseCode;
use tungstenite::protocol::{Role, WebSocketConfig};
use tungstenite::{Error, Message, WebSocket};

use super::{MAX_MESSAGE, Viewers};

/// What the owning thread is told.
enum Event {
    /// Bytes from the browser.
    Bytes(Vec<u8>),
    /// The browser's side closed.
    Closed,
    /// A line from the animator.
    Line(String),
    /// The animator closed the connection.
    Gone,
    /// A newer scene waits in the slot.
    Scene,
}

/// The socket as tungstenite sees it: what the reader thread handed over,
/// and the stream to write to.
struct Duplex {
    inbox: VecDeque<u8>,
    out: TcpStream,
}

impl Read for Duplex {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        if self.inbox.is_empty() {
            return Err(io::ErrorKind::WouldBlock.into());
        }
        let n = self.inbox.read(buf)?;
        Ok(n)
    }
}

impl Write for Duplex {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.out.write(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.out.flush()
    }
}

fn spawn(name: &str, f: impl FnOnce() + Send + 'static) -> bool {
    std::thread::Builder::new()
        .name(name.into())
        .spawn(f)
        .is_ok()
}

/// Copies the browser's bytes to the owner until the socket closes.
fn read_socket(mut s: TcpStream, tx: SyncSender<Event>) {
    let mut buf = vec![0u8; 16 * 1024];
    loop {
        match s.read(&mut buf) {
            Ok(0) | Err(_) => {
                let _ = tx.send(Event::Closed);
                return;
            }
            Ok(n) => {
                if tx.send(Event::Bytes(buf[..n].to_vec())).is_err() {
                    return;
                }
            }
        }
    }
}

/// Copies the animator's lines to the owner until it closes.
fn read_animator(s: TcpStream, tx: SyncSender<Event>) {
    let mut lines = BufReader::new(s);
    let mut line = String::new();
    loop {
        line.clear();
        match lines.read_line(&mut line) {
            Ok(0) | Err(_) => {
                let _ = tx.send(Event::Gone);
                return;
            }
            Ok(_) => {
                let l = line.trim_end_matches(['\r', '\n']).to_string();
                if tx.send(Event::Line(l)).is_err() {
                    return;
                }
            }
        }
    }
}

/// Puts each newer scene in `slot`, telling the owner when the slot was
/// empty, until `done`.
fn pump(
    viewers: Arc<Viewers>,
    slot: Arc<Mutex<Option<Arc<str>>>>,
    tx: SyncSender<Event>,
    done: Arc<AtomicBool>,
) {
    viewers.watching.fetch_add(1, Ordering::AcqRel);
    // 0: none yet (a scene published before this viewer came is its first).
    let mut seen = 0;
    while !done.load(Ordering::Acquire) {
        let Some((serial, scene)) = viewers.after(seen, Duration::from_millis(250)) else {
            continue;
        };
        seen = serial;
        let was = slot.lock().ok().and_then(|mut s| s.replace(scene));
        if was.is_none() && tx.send(Event::Scene).is_err() {
            break;
        }
    }
    viewers.watching.fetch_sub(1, Ordering::AcqRel);
}

/// Runs the WebSocket on `stream` (its upgrade answered) to its end.
pub(super) fn run(
    stream: TcpStream,
    peer: SocketAddr,
    tcp: SocketAddr,
    viewers: Option<&Arc<Viewers>>,
    stop: &Arc<AtomicBool>,
) {
    let _ = stream.set_read_timeout(None);
    let config = WebSocketConfig::default()
        .max_message_size(Some(MAX_MESSAGE))
        .max_frame_size(Some(MAX_MESSAGE));
    let (Ok(reader), Ok(writer)) = (stream.try_clone(), stream.try_clone()) else {
        return;
    };
    let duplex = Duplex {
        inbox: VecDeque::new(),
        out: writer,
    };
    let mut ws = WebSocket::from_raw_socket(duplex, Role::Server, Some(config));
    let animator = match TcpStream::connect(tcp) {
        Ok(a) => a,
        Err(e) => {
            log::warn!("web: {peer}: the protocol port {tcp}: {e}");
            close(
                &mut ws,
                CloseCode::Again,
                "the animator is not taking clients",
            );
            return;
        }
    };
    let _ = animator.set_nodelay(true);
    let Ok(from_animator) = animator.try_clone() else {
        return;
    };
    let (tx, rx) = sync_channel(64);
    let done = Arc::new(AtomicBool::new(false));
    let slot: Arc<Mutex<Option<Arc<str>>>> = Arc::default();
    let tx1 = tx.clone();
    let mut ok = spawn("toonface-ws-read", move || read_socket(reader, tx1));
    let tx2 = tx.clone();
    ok &= spawn("toonface-ws-lines", move || {
        read_animator(from_animator, tx2)
    });
    if let Some(v) = viewers {
        let (v, slot, tx, done) = (v.clone(), slot.clone(), tx.clone(), done.clone());
        ok &= spawn("toonface-ws-scene", move || pump(v, slot, tx, done));
    }
    drop(tx);
    log::info!(
        "web: {peer}: a WebSocket{}",
        if viewers.is_some() { " watching" } else { "" }
    );
    let mut to_animator = animator;
    while ok && !stop.load(Ordering::Relaxed) {
        let Ok(event) = rx.recv() else { break };
        let go = match event {
            Event::Bytes(b) => {
                ws.get_mut().inbox.extend(b);
                messages(&mut ws, &mut to_animator)
            }
            Event::Closed | Event::Gone => false,
            Event::Line(l) => ws.send(Message::text(l)).is_ok(),
            Event::Scene => {
                let scene = slot.lock().ok().and_then(|mut s| s.take());
                scene.is_none_or(|s| ws.send(Message::text(s.to_string())).is_ok())
            }
        };
        if !go {
            break;
        }
    }
    done.store(true, Ordering::Release);
    close(&mut ws, CloseCode::Normal, "");
    let _ = to_animator.shutdown(Shutdown::Both);
    let _ = ws.get_ref().out.shutdown(Shutdown::Both);
    log::info!("web: {peer}: closed");
}

/// Takes the whole messages the browser's bytes make, forwarding each;
/// false when the connection is over.
fn messages(ws: &mut WebSocket<Duplex>, to: &mut TcpStream) -> bool {
    loop {
        match ws.read() {
            Ok(Message::Text(t)) => {
                let t = t.as_str();
                let end = if t.ends_with('\n') { "" } else { "\r\n" };
                if to.write_all(format!("{t}{end}").as_bytes()).is_err() {
                    return false;
                }
            }
            Ok(Message::Binary(b)) => {
                // A stream's audio: the protocol's chunk record.
                let chunk = base64::engine::general_purpose::STANDARD.encode(&b);
                if to.write_all(format!("&= {chunk}\r\n").as_bytes()).is_err() {
                    return false;
                }
            }
            Ok(Message::Close(_)) => return false,
            Ok(_) => {}
            Err(Error::Io(e)) if e.kind() == io::ErrorKind::WouldBlock => return true,
            Err(Error::Capacity(e)) => {
                let why = format!("{e}: a message is at most 64 KiB");
                close(ws, CloseCode::Size, &why);
                return false;
            }
            Err(_) => return false,
        }
    }
}

fn close(ws: &mut WebSocket<Duplex>, code: CloseCode, why: &str) {
    let frame = CloseFrame {
        code,
        reason: why.to_string().into(),
    };
    let _ = ws.close(Some(frame));
    let _ = ws.flush();
}
