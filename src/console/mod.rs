//! The terminal console (crossterm + ratatui): watch and drive the motors
//! of a running Animator over its own TCP protocol, as an operator would on
//! a kiosk over ssh.
//!
//! [`app`] (in the core crate) holds the state and turns keys into protocol
//! lines (pure),
//! [`ui`] draws it with ratatui, and this module owns the terminal and the
//! connection: a thread reads lines from the animator (reconnecting when
//! the connection is lost) while the main loop draws and reads keys. The
//! terminal is restored on every exit, panics included.

pub use toonface_core::console as app;
pub mod ui;

use std::io::{self, BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, Sender, channel};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use crossterm::event::{self, Event, KeyEvent, KeyEventKind, KeyModifiers};
use crossterm::execute;
use crossterm::terminal::{
    EnterAlternateScreen, LeaveAlternateScreen, disable_raw_mode, enable_raw_mode,
};
use ratatui::Terminal;
use ratatui::backend::CrosstermBackend;

use app::{App, Link};

enum NetEvent {
    Connected,
    Line(String),
    Lost(String),
}

/// Log lines for an in-process console (`run --console`), written by the
/// logger instead of stderr, which the console's screen covers.
static LOG: Mutex<Vec<String>> = Mutex::new(Vec::new());

/// What the logger has written of a line not ended yet: env_logger writes
/// a record in pieces (its time, level and target, then the message).
static PARTIAL: Mutex<String> = Mutex::new(String::new());

/// A `Write` for env_logger that queues lines for the console's log pane.
#[derive(Debug, Default)]
pub struct LogPane;

impl Write for LogPane {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let (Ok(mut partial), Ok(mut log)) = (PARTIAL.lock(), LOG.lock()) else {
            return Ok(buf.len());
        };
        partial.push_str(&String::from_utf8_lossy(buf));
        while let Some(end) = partial.find('\n') {
            let line: String = partial.drain(..=end).collect();
            let line = line.trim_end();
            if !line.trim().is_empty() {
                log.push(line.to_string());
            }
        }
        Ok(buf.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

fn restore_terminal() {
    let _ = disable_raw_mode();
    let _ = execute!(io::stdout(), LeaveAlternateScreen, crossterm::cursor::Show);
}

/// The longest line the console reads from the animator.
const MAX_REPLY: usize = 1 << 20;

/// Connects within a second (trying each address `addr` names), so quitting
/// never waits on a connection attempt.
fn connect(addr: &str) -> io::Result<TcpStream> {
    use std::net::ToSocketAddrs as _;
    let mut last = io::Error::new(io::ErrorKind::NotFound, format!("{addr} names no address"));
    for a in addr.to_socket_addrs()? {
        match TcpStream::connect_timeout(&a, Duration::from_secs(1)) {
            Ok(s) => return Ok(s),
            Err(e) => last = e,
        }
    }
    Err(last)
}

/// Connects (and reconnects) to the animator, forwarding lines; the writer
/// half goes in `writer` for the UI to send on.
fn network(
    addr: String,
    secret: Option<String>,
    tx: Sender<NetEvent>,
    writer: Arc<Mutex<Option<TcpStream>>>,
    stop: Arc<AtomicBool>,
) {
    while !stop.load(Ordering::Relaxed) {
        match connect(&addr) {
            Ok(mut stream) => {
                let _ = stream.set_nodelay(true);
                // First the secret, if the animator wants one, then the
                // claim on the operator's slot, so a full house never locks
                // the console out.
                let mut hello = String::new();
                if let Some(s) = &secret {
                    hello.push_str(&format!("! auth {s}\r\n"));
                }
                hello.push_str("! console\r\n");
                let _ = stream.write_all(hello.as_bytes());
                let _ = stream.set_read_timeout(Some(Duration::from_millis(250)));
                if let (Ok(mut w), Ok(clone)) = (writer.lock(), stream.try_clone()) {
                    *w = Some(clone);
                }
                let _ = tx.send(NetEvent::Connected);
                let mut reader = BufReader::new(stream);
                // read_until keeps the bytes of a line cut short by the read
                // timeout, so the next call finishes it.
                let mut line = Vec::new();
                // The animator's refusal, when it gave one before closing.
                let mut refused: Option<String> = None;
                let why = loop {
                    if stop.load(Ordering::Relaxed) {
                        return;
                    }
                    // Never more than the protocol's longest reply, read
                    // in one go or across timeouts: past it, a server that
                    // never ends its line is dropped.
                    let room = (MAX_REPLY + 1).saturating_sub(line.len()) as u64;
                    let read = reader.by_ref().take(room).read_until(b'\n', &mut line);
                    if line.len() > MAX_REPLY {
                        break format!("a reply longer than {MAX_REPLY} bytes");
                    }
                    match read {
                        Ok(0) => {
                            break refused.take().unwrap_or_else(|| {
                                "the animator closed the connection".to_string()
                            });
                        }
                        Ok(_) if line.ends_with(b"\n") => {
                            let text = String::from_utf8_lossy(&line).trim_end().to_string();
                            line.clear();
                            if text.contains("needs `! auth") {
                                refused = Some(if secret.is_some() {
                                    "the animator refused the secret: is --token the file the animator's --token names?".into()
                                } else {
                                    "the animator needs its secret: give the console --token FILE"
                                        .into()
                                });
                            }
                            if tx.send(NetEvent::Line(text)).is_err() {
                                return;
                            }
                        }
                        Ok(_) => {}
                        Err(e)
                            if matches!(
                                e.kind(),
                                io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut
                            ) => {}
                        Err(e) => break e.to_string(),
                    }
                };
                if let Ok(mut w) = writer.lock() {
                    *w = None;
                }
                let _ = tx.send(NetEvent::Lost(why));
            }
            Err(e) => {
                let why = match e.kind() {
                    io::ErrorKind::ConnectionRefused => {
                        format!(
                            "nothing is listening on {addr}: is the animator running (toonface run)?"
                        )
                    }
                    _ => e.to_string(),
                };
                let _ = tx.send(NetEvent::Lost(why));
            }
        }
        // Retry once a second.
        for _ in 0..10 {
            if stop.load(Ordering::Relaxed) {
                return;
            }
            std::thread::sleep(Duration::from_millis(100));
        }
    }
}

fn send(writer: &Arc<Mutex<Option<TcpStream>>>, lines: &[String]) {
    if let Ok(mut w) = writer.lock()
        && let Some(s) = w.as_mut()
    {
        for l in lines {
            let _ = s.write_all(format!("{l}\r\n").as_bytes());
        }
    }
}

fn drain(app: &mut App, rx: &Receiver<NetEvent>, writer: &Arc<Mutex<Option<TcpStream>>>) {
    let now = Instant::now();
    while let Ok(e) = rx.try_recv() {
        match e {
            NetEvent::Connected => {
                app.link = Link::Connected;
                app.push_log(format!("connected to {}", app.addr));
                send(writer, &App::hello());
            }
            NetEvent::Line(l) => app.on_line(&l, now),
            NetEvent::Lost(why) => {
                if app.link != Link::Lost(why.clone()) {
                    app.push_log(format!("connection lost: {why}; retrying every second"));
                }
                app.link = Link::Lost(why);
            }
        }
    }
    if let Ok(mut l) = LOG.lock() {
        for line in l.drain(..) {
            app.push_log(line);
        }
    }
}

/// Runs the console on this terminal until the operator quits or `stop`
/// is set.
/// `secret` is the animator's token, when it has one.
pub fn run(addr: &str, secret: Option<&str>, stop: Arc<AtomicBool>) -> io::Result<()> {
    // Restore the terminal before any panic message is printed.
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        restore_terminal();
        previous(info);
    }));
    enable_raw_mode()?;
    let mut stdout = io::stdout();
    if let Err(e) = execute!(stdout, EnterAlternateScreen) {
        restore_terminal();
        return Err(e);
    }
    let result = (|| {
        let mut terminal = Terminal::new(CrosstermBackend::new(io::stdout()))?;
        let (tx, rx) = channel();
        let writer: Arc<Mutex<Option<TcpStream>>> = Arc::default();
        let net_stop = Arc::new(AtomicBool::new(false));
        let net = {
            let (addr, writer, net_stop) = (addr.to_string(), writer.clone(), net_stop.clone());
            let secret = secret.map(str::to_string);
            std::thread::spawn(move || network(addr, secret, tx, writer, net_stop))
        };
        let mut app = App::new(addr);
        let mut asked = Instant::now();
        while !app.quit && !stop.load(Ordering::Relaxed) {
            drain(&mut app, &rx, &writer);
            // Who is connected changes rarely: ask every two seconds.
            if asked.elapsed() >= Duration::from_secs(2) {
                send(&writer, &["? stats".to_string(), "? faces".to_string()]);
                asked = Instant::now();
            }
            let mut view = None;
            terminal.draw(|f| view = ui::draw(f, &app))?;
            if let Some(view) = view {
                app.log_drawn(view);
            }
            // Up to ~30 redraws a second; keys are handled as they come.
            if event::poll(Duration::from_millis(33))? {
                match event::read()? {
                    Event::Key(k) if k.kind != KeyEventKind::Release => {
                        if let Some(key) = key(k) {
                            let lines = app.handle_key(key);
                            send(&writer, &lines);
                        }
                    }
                    Event::Resize(_, _) => terminal.autoresize()?,
                    _ => {}
                }
            }
        }
        net_stop.store(true, Ordering::Relaxed);
        let _ = net.join();
        Ok(())
    })();
    restore_terminal();
    result
}

/// The terminal's key as the console's state knows it; None for keys it
/// has no use for.
fn key(k: KeyEvent) -> Option<app::Key> {
    use app::KeyCode as K;
    use crossterm::event::KeyCode as T;
    let code = match k.code {
        T::Char(c) => K::Char(c),
        T::Up => K::Up,
        T::Down => K::Down,
        T::Left => K::Left,
        T::Right => K::Right,
        T::Home => K::Home,
        T::End => K::End,
        T::Enter => K::Enter,
        T::Esc => K::Esc,
        T::Tab => K::Tab,
        T::Backspace => K::Backspace,
        T::Delete => K::Delete,
        T::PageUp => K::PageUp,
        T::PageDown => K::PageDown,
        _ => return None,
    };
    Some(app::Key {
        code,
        ctrl: k.modifiers.contains(KeyModifiers::CONTROL),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// env_logger writes a record in pieces; the log pane gets it whole.
    #[test]
    fn the_logger_s_pieces_make_one_line() {
        let mut pane = LogPane;
        for piece in [
            "[2026-12-19T06:00:00Z ",
            "INFO ",
            "toonface::app] ",
            "listening on 1\n",
        ] {
            pane.write_all(piece.as_bytes()).expect("writes");
        }
        pane.write_all(b"two\nlines\n").expect("writes");
        let lines = std::mem::take(&mut *LOG.lock().expect("log"));
        assert_eq!(
            lines,
            [
                "[2026-12-19T06:00:00Z INFO toonface::app] listening on 1",
                "two",
                "lines"
            ]
        );
    }
}
