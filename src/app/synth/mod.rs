//! The face's voices: each kind a module of its own behind one link, a
//! thread that takes what the speaker says ([`ToPort`]) and answers with
//! what the voice did ([`FromPort`]), so no voice ever blocks the loop.
//!
//! | module | voice |
//! | --- | --- |
//! | [`clip`] | a recorded voice decoded from a WAV file |
//! | [`sound`] | the audio voice: clips and clients' streams played on ALSA, the mouth heard by `speech::listen` or given by speech marks |
//! | [`dectalk`] | a DECtalk on a serial port: index marks say where it is |
//! | [`espeak`] | espeak-ng, loaded at run time: its phoneme times, played on ALSA (`app::audio`) |

pub mod clip;
pub mod dectalk;
pub mod espeak;
pub mod sound;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::mpsc::{Receiver, Sender, TryRecvError, channel};
use std::thread::JoinHandle;

use crate::speech::{FromPort, ToPort, from_newest_interrupt};

/// Where `run --audio-out FILE.wav` writes a face's voice: every
/// utterance to a file of its own, numbered in the order they start
/// (`FILE-1.wav`, `FILE-2.wav`...). A face's voices (espeak-ng, clips and
/// streams) share the count; on a stage each face has its own files,
/// `FILE-NAME-1.wav`.
#[derive(Debug, Clone)]
pub struct AudioOut {
    path: PathBuf,
    spoken: Arc<AtomicU32>,
}

impl PartialEq for AudioOut {
    fn eq(&self, other: &AudioOut) -> bool {
        self.path == other.path
    }
}

impl AudioOut {
    pub fn new(path: &Path) -> AudioOut {
        AudioOut {
            path: path.to_path_buf(),
            spoken: Arc::new(AtomicU32::new(0)),
        }
    }

    /// The files of face `name` on a stage: `FILE-NAME-N.wav`.
    pub fn for_face(&self, name: &str) -> AudioOut {
        AudioOut::new(&self.with_suffix(name))
    }

    /// The next utterance's file.
    pub fn next_file(&self) -> PathBuf {
        let n = self.spoken.fetch_add(1, Ordering::Relaxed) + 1;
        self.with_suffix(&n.to_string())
    }

    fn with_suffix(&self, suffix: &str) -> PathBuf {
        let stem = self
            .path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned());
        let ext = self
            .path
            .extension()
            .map_or("wav".into(), |e| e.to_string_lossy().into_owned());
        self.path
            .with_file_name(format!("{}-{suffix}.{ext}", stem.unwrap_or_default()))
    }
}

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

/// A face's voices: its synthesizer (a DECtalk or espeak-ng), if it has
/// one, and its audio voice (clips and streams), each on its own thread.
#[derive(Debug, Default)]
pub struct Voices {
    pub synth: Option<SynthLink>,
    pub sound: Option<SynthLink>,
}

impl Voices {
    /// Sends `m` to the voice it is for. One voice cutting in stops the
    /// other (a stop is the synthesizer's, so it reaches both): the face
    /// has one voice at a time.
    pub fn send(&self, m: ToPort) {
        let (to, other) = if m.is_audio() {
            (&self.sound, &self.synth)
        } else {
            (&self.synth, &self.sound)
        };
        if m.interrupts()
            && let Some(other) = other
        {
            other.send(ToPort::Stop);
        }
        if let Some(to) = to {
            to.send(m);
        }
    }

    /// What the voices said back since the last look.
    pub fn heard(&self) -> impl Iterator<Item = FromPort> + '_ {
        let synth = self.synth.iter().flat_map(|l| l.rx.try_iter());
        let sound = self.sound.iter().flat_map(|l| l.rx.try_iter());
        synth.chain(sound)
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

#[cfg(test)]
mod tests {
    use super::AudioOut;
    use std::path::Path;

    #[test]
    fn each_utterance_has_a_file_of_its_own() {
        let out = AudioOut::new(Path::new("/srv/out.wav"));
        let shared = out.clone();
        assert_eq!(out.next_file(), Path::new("/srv/out-1.wav"));
        assert_eq!(
            shared.next_file(),
            Path::new("/srv/out-2.wav"),
            "a face's voices share the count"
        );
        let prof = out.for_face("prof");
        assert_eq!(prof.next_file(), Path::new("/srv/out-prof-1.wav"));
    }
}
