//! The face's voices: each kind a module of its own behind one link, a
//! thread that takes what the speaker says ([`ToPort`]) and answers with
//! what the voice did ([`FromPort`]), so no voice ever blocks the loop.
//!
//! | module | voice |
//! | --- | --- |
//! | [`clip`] | a recorded voice decoded from a WAV file, its mouth heard by `speech::listen` (`speech-plan --audio`; not yet played live) |
//! | [`dectalk`] | a DECtalk on a serial port: index marks say where it is |
//! | [`espeak`] | espeak-ng, loaded at run time: its phoneme times, played on ALSA (`app::audio`) |

pub mod clip;
pub mod dectalk;
pub mod espeak;

use std::sync::mpsc::{Receiver, Sender, TryRecvError, channel};
use std::thread::JoinHandle;

use crate::speech::{FromPort, ToPort, from_newest_interrupt};

/// A synthesizer's thread (the serial port's, or espeak-ng's): commands
/// in, its messages out. Dropping it closes the command channel, which
/// ends the thread within one of its waits, and joins it.
#[derive(Debug)]
pub struct SynthLink {
    tx: Option<Sender<ToPort>>,
    pub rx: Receiver<FromPort>,
    thread: Option<JoinHandle<()>>,
}

impl SynthLink {
    /// Starts `worker` on a thread called `name`.
    pub fn spawn(
        name: &str,
        worker: impl FnOnce(Receiver<ToPort>, Sender<FromPort>) + Send + 'static,
    ) -> SynthLink {
        let (tx, worker_rx) = channel();
        let (worker_tx, rx) = channel();
        let thread = std::thread::Builder::new()
            .name(name.into())
            .spawn(move || worker(worker_rx, worker_tx))
            .ok();
        SynthLink {
            tx: Some(tx),
            rx,
            thread,
        }
    }

    pub fn send(&self, m: ToPort) {
        if let Some(tx) = &self.tx {
            let _ = tx.send(m);
        }
    }
}

impl Drop for SynthLink {
    fn drop(&mut self) {
        self.tx = None;
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// The commands waiting on `rx` (waiting for one first when `wait`), from
/// the newest that interrupts on ([`from_newest_interrupt`]); None when
/// the engine has gone.
pub(super) fn waiting(rx: &Receiver<ToPort>, wait: bool) -> Option<Vec<ToPort>> {
    let mut cmds = Vec::new();
    if wait {
        cmds.push(rx.recv().ok()?);
    }
    loop {
        match rx.try_recv() {
            Ok(cmd) => cmds.push(cmd),
            Err(TryRecvError::Empty) => break,
            Err(TryRecvError::Disconnected) => return None,
        }
    }
    Some(from_newest_interrupt(cmds))
}
