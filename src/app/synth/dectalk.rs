//! The serial side of speech: one thread owns the port, so serial work
//! never blocks the main loop. It opens the port (retrying every two
//! seconds while it is missing), sets the unit up, writes utterances,
//! stops speech with Ctrl-C (holding what follows until Ctrl-A, for a
//! bounded time), and reports the unit's replies with the time they
//! arrived. Nothing in it waits without a bound: writes time out after
//! 20 ms, the port is never drained, and a unit that holds its input off
//! for [`STALL`] has what waits for it dropped and reported.

use std::io::ErrorKind;
use std::sync::mpsc::{Receiver, Sender};
use std::time::{Duration, Instant};

use serialport::{DataBits, FlowControl, Parity, SerialPort, StopBits};

use super::{SynthLink, waiting};
use crate::speech::dectalk::{CTRL_C, CTRL_K, Reply, ReplyReader};
use crate::speech::{FromPort, ToPort};

/// How to open the port.
#[derive(Debug, Clone, PartialEq)]
pub struct SerialConfig {
    pub path: String,
    pub baud: u32,
    pub flow: FlowControl,
    pub data_bits: DataBits,
    pub parity: Parity,
    pub stop_bits: StopBits,
}

impl SerialConfig {
    /// `PATH[@BAUD]`, 8N1 and XON/XOFF by default.
    pub fn parse(spec: &str) -> Result<SerialConfig, String> {
        let (path, baud) = match spec.rsplit_once('@') {
            Some((p, b)) => (
                p,
                b.parse::<u32>()
                    .map_err(|_| format!("{b:?} is not a baud rate"))?,
            ),
            None => (spec, 9600),
        };
        if path.is_empty() {
            return Err("no serial device named".into());
        }
        Ok(SerialConfig {
            path: path.to_string(),
            baud,
            flow: FlowControl::Software,
            data_bits: DataBits::Eight,
            parity: Parity::None,
            stop_bits: StopBits::One,
        })
    }

    /// `8N1`-style data bits, parity and stop bits.
    pub fn set_format(&mut self, format: &str) -> Result<(), String> {
        let c: Vec<char> = format.chars().collect();
        let bad = || {
            format!(
                "{format:?}: expected a format like 8N1 (data bits 5-8, parity N/E/O, stop bits 1/2)"
            )
        };
        if c.len() != 3 {
            return Err(bad());
        }
        self.data_bits = match c[0] {
            '5' => DataBits::Five,
            '6' => DataBits::Six,
            '7' => DataBits::Seven,
            '8' => DataBits::Eight,
            _ => return Err(bad()),
        };
        self.parity = match c[1].to_ascii_uppercase() {
            'N' => Parity::None,
            'E' => Parity::Even,
            'O' => Parity::Odd,
            _ => return Err(bad()),
        };
        self.stop_bits = match c[2] {
            '1' => StopBits::One,
            '2' => StopBits::Two,
            _ => return Err(bad()),
        };
        Ok(())
    }

    pub fn set_flow(&mut self, flow: &str) -> Result<(), String> {
        self.flow = match flow {
            "xonxoff" | "software" => FlowControl::Software,
            "rtscts" | "hardware" => FlowControl::Hardware,
            "none" => FlowControl::None,
            _ => return Err(format!("{flow:?}: expected xonxoff, rtscts or none")),
        };
        Ok(())
    }
}

/// How long to wait for the unit's Ctrl-A after a Ctrl-C.
pub const STOP_WAIT: Duration = Duration::from_millis(500);
/// How often to try a missing port again.
pub const RETRY: Duration = Duration::from_secs(2);

/// The serial port's thread, speaking to a DECtalk on `config`'s port;
/// `init` is sent each time the port opens.
pub fn link(config: SerialConfig, init: Vec<u8>) -> SynthLink {
    SynthLink::spawn("toonface-serial", move |rx, tx| {
        worker(config, init, rx, tx)
    })
}

fn open(c: &SerialConfig) -> Result<Box<dyn SerialPort>, serialport::Error> {
    let mut port = serialport::new(&c.path, c.baud)
        .data_bits(c.data_bits)
        .parity(c.parity)
        .stop_bits(c.stop_bits)
        .flow_control(c.flow)
        .timeout(Duration::from_millis(20))
        .open()?;
    // DTR on, as the unit expects; a pty cannot, which is fine.
    let _ = port.write_data_terminal_ready(true);
    Ok(port)
}

fn worker(config: SerialConfig, init: Vec<u8>, rx: Receiver<ToPort>, tx: Sender<FromPort>) {
    let mut port: Option<Box<dyn SerialPort>> = None;
    let mut last_try: Option<Instant> = None;
    let mut last_error = String::new();
    let mut reader = ReplyReader::default();
    let mut output = Output::default();
    loop {
        if port.is_none() && last_try.is_none_or(|t| t.elapsed() >= RETRY) {
            last_try = Some(Instant::now());
            port = try_open(&config, &mut last_error, &tx);
            if port.is_some() {
                // Whatever was waiting for the old port is stale.
                output = Output {
                    baud: config.baud,
                    ..Output::default()
                };
                output.pending.extend_from_slice(&init);
            }
        }
        // Replies (the read times out after 20 ms, which paces this loop).
        let mut lost = match port.as_mut() {
            Some(p) => read_replies(p.as_mut(), &mut reader, &mut output, &tx),
            None => {
                std::thread::sleep(Duration::from_millis(20));
                None
            }
        };
        // Commands: only what is still to be said goes out.
        let Some(cmds) = waiting(&rx, false) else {
            return;
        };
        if let Some(p) = port.as_mut() {
            for cmd in cmds {
                output.command(p.as_mut(), cmd);
            }
            if let Err(e) = output.write(p.as_mut(), &tx) {
                lost = Some(e.to_string());
            }
        }
        if let Some(why) = lost {
            log::warn!(
                "speech: lost {}: {why}; the mouth still moves, retrying every {} s",
                config.path,
                RETRY.as_secs()
            );
            last_error = why.clone();
            let _ = tx.send(FromPort::Lost(why));
            port = None;
        }
    }
}

/// How long the unit may hold our output (XOFF, or CTS low with RTS/CTS)
/// before what is waiting for it is dropped and the hold is reported.
pub const STALL: Duration = Duration::from_secs(5);

/// What waits to go out to the unit. Written a piece at a time with the
/// port's 20 ms timeout, never drained with an unbounded wait, so a unit
/// that stops taking bytes cannot hang the thread (or shutdown).
#[derive(Debug, Default)]
struct Output {
    pending: Vec<u8>,
    /// After a Ctrl-C: what to send once the unit answers Ctrl-A (or
    /// [`STOP_WAIT`] after the Ctrl-C went out, when that is known).
    after_stop: Option<(Option<Instant>, Vec<u8>)>,
    /// Since when bytes have waited with none going out.
    stuck_since: Option<Instant>,
    /// Bytes waiting in the kernel at the last look.
    kernel: u32,
    /// Whether the hold has been reported.
    stalled: bool,
    /// The port's speed, to tell when a byte left the kernel reaches the
    /// unit.
    baud: u32,
}

impl Output {
    fn command(&mut self, p: &mut dyn SerialPort, cmd: ToPort) {
        let (bytes, interrupt) = match cmd {
            ToPort::Stop => (Vec::new(), true),
            ToPort::Speak { bytes, interrupt } => (bytes, interrupt),
            // Plain text (for a phoneme synthesizer): the unit says it.
            ToPort::Say { text, interrupt } => (text.into_bytes(), interrupt),
            // The audio voice's (the run sends a stop here when one cuts in).
            ToPort::Play { .. } | ToPort::Chunk(_) | ToPort::Mark(_) | ToPort::StreamEnd => return,
        };
        if interrupt {
            // What has not gone out yet would be cut off at once.
            self.pending.clear();
            let _ = p.clear(serialport::ClearBuffer::Output);
            self.pending.push(CTRL_C);
            self.after_stop = Some((None, bytes));
        } else if let Some((_, after)) = self.after_stop.as_mut() {
            after.extend_from_slice(&bytes);
        } else {
            self.pending.extend_from_slice(&bytes);
        }
    }

    /// When what was just written reaches the unit: after the kernel's
    /// queue has gone out at the port's speed (10 bits a byte).
    fn arrives(&self, p: &mut dyn SerialPort) -> Instant {
        let queued = p.bytes_to_write().unwrap_or(0) as f64;
        let per_byte = 10.0 / self.baud.max(1) as f64;
        Instant::now() + Duration::from_secs_f64(queued * per_byte)
    }

    /// The unit answered Ctrl-C: what waited for that goes out.
    fn stopped(&mut self) {
        if let Some((_, after)) = self.after_stop.take() {
            self.pending.extend_from_slice(&after);
        }
    }

    /// Writes what the port takes within its timeout; watches for a unit
    /// that takes nothing.
    fn write(&mut self, p: &mut dyn SerialPort, tx: &Sender<FromPort>) -> std::io::Result<()> {
        let now = Instant::now();
        let mut moved = false;
        if !self.pending.is_empty() {
            match p.write(&self.pending) {
                Ok(n) => {
                    let sent_ctrl_k = self.pending[..n].contains(&CTRL_K);
                    self.pending.drain(..n);
                    moved = n > 0;
                    if sent_ctrl_k {
                        let _ = tx.send(FromPort::Sent(self.arrives(p)));
                    }
                }
                Err(e) if matches!(e.kind(), ErrorKind::TimedOut | ErrorKind::WouldBlock) => {}
                Err(e) if e.kind() == ErrorKind::Interrupted => {}
                Err(e) => return Err(e),
            }
        }
        if let Some((sent, _)) = self.after_stop.as_mut() {
            if self.pending.is_empty() && sent.is_none() {
                *sent = Some(now);
            }
            if sent.is_some_and(|t| now.duration_since(t) >= STOP_WAIT) {
                log::warn!(
                    "speech: the unit did not answer Ctrl-C within {} ms; going on",
                    STOP_WAIT.as_millis()
                );
                self.stopped();
            }
        }
        let kernel = p.bytes_to_write().unwrap_or(0);
        moved |= kernel < self.kernel;
        self.kernel = kernel;
        let waiting = self.pending.len() + kernel as usize;
        if moved || waiting == 0 {
            self.stuck_since = None;
            if moved && std::mem::take(&mut self.stalled) {
                log::info!("speech: the unit takes output again");
                let _ = tx.send(FromPort::Flowing);
            }
            return Ok(());
        }
        let since = *self.stuck_since.get_or_insert(now);
        if now.duration_since(since) >= STALL {
            let held = waiting + self.after_stop.as_ref().map_or(0, |a| a.1.len());
            log::warn!(
                "speech: the unit has taken no output for {} s (XOFF or CTS held); dropping {held} bytes waiting for it",
                STALL.as_secs()
            );
            self.pending.clear();
            self.after_stop = None;
            self.stuck_since = None;
            let _ = p.clear(serialport::ClearBuffer::Output);
            self.kernel = 0;
            if !std::mem::replace(&mut self.stalled, true) {
                let _ = tx.send(FromPort::Stalled);
            }
        }
        Ok(())
    }
}

/// What to do about a port that does not open, as the warning says it.
fn open_fix(e: &serialport::Error) -> &'static str {
    use serialport::ErrorKind;
    match e.kind() {
        ErrorKind::NoDevice | ErrorKind::Io(std::io::ErrorKind::NotFound) => {
            " (no such port: `ls /dev/serial/by-id/` lists the serial ports plugged in)"
        }
        ErrorKind::Io(std::io::ErrorKind::PermissionDenied) => {
            " (the port belongs to the dialout group: `sudo usermod -aG dialout $USER`, then log in again)"
        }
        _ => "",
    }
}

/// Opens the port and sets the unit up; logs a failure once per kind.
fn try_open(
    config: &SerialConfig,
    last_error: &mut String,
    tx: &Sender<FromPort>,
) -> Option<Box<dyn SerialPort>> {
    match open(config) {
        Ok(p) => {
            log::info!("speech: DECtalk on {} at {} baud", config.path, config.baud);
            last_error.clear();
            let _ = tx.send(FromPort::Connected);
            Some(p)
        }
        Err(e) => {
            let msg = e.to_string();
            // One clear line per kind of failure, not one per retry.
            if msg != *last_error {
                log::warn!(
                    "speech: cannot use {}: {msg}{}; the mouth still moves, retrying every {} s",
                    config.path,
                    open_fix(&e),
                    RETRY.as_secs()
                );
                *last_error = msg.clone();
                let _ = tx.send(FromPort::Lost(msg));
            }
            None
        }
    }
}

/// Reads what the unit sent and passes on its replies; returns why the
/// port is lost, if it is.
fn read_replies(
    p: &mut dyn SerialPort,
    reader: &mut ReplyReader,
    output: &mut Output,
    tx: &Sender<FromPort>,
) -> Option<String> {
    let mut buf = [0u8; 256];
    let mut replies = Vec::new();
    match p.read(&mut buf) {
        Ok(0) => Some("the port closed".to_string()),
        Ok(n) => {
            let at = Instant::now();
            reader.feed(&buf[..n], &mut replies);
            for r in replies.drain(..) {
                if r == Reply::Stopped {
                    output.stopped();
                }
                let _ = tx.send(FromPort::Reply(r, at));
            }
            None
        }
        Err(e) if e.kind() == std::io::ErrorKind::TimedOut => None,
        Err(e) if e.kind() == std::io::ErrorKind::Interrupted => None,
        Err(e) => Some(e.to_string()),
    }
}
