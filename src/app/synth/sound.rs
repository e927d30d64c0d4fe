//! The audio voice: a clip from the operator's clips folder or a client's
//! stream, played on ALSA (`app::audio`) as espeak-ng's voice is, the
//! mouth heard from the samples by `speech::listen` (or given by the
//! voice's own speech marks), the device's audio clock reported as it
//! plays. Its own thread, never the loop's.
//!
//! A clip is heard whole before it plays (the analysis of a minute of
//! audio takes tens of milliseconds). A stream is heard as its chunks
//! come: playing starts once [`PRIME_MS`] of it is in hand, which covers
//! the listener's look-ahead, so each cue reaches the engine before its
//! sound is played. With no sound device (or with `--audio-out`), a clock
//! plays the audio at its own pace instead, so the mouth, the buffer and a
//! stream that stops behave as they would with one.

use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, RecvTimeoutError, Sender};
use std::time::{Duration, Instant};

use crate::app::audio::Pcm;
use crate::speech::audio::{Format, IDLE_STREAM_MS, MAX_AHEAD_MS, Source};
use crate::speech::listen::{Heard, Listener, LiveCues};
use crate::speech::marks::Marks;
use crate::speech::viseme::{Cue, Viseme};
use crate::speech::{FromPort, ToPort};

/// How much of a stream is held before it plays (ms): the listener's
/// look-ahead (its context and its window) and some jitter.
pub const PRIME_MS: f64 = 100.0;
/// How much is written to the device at a time (ms), so the audio clock
/// is reported as often.
const CHUNK_MS: u32 = 20;
/// How much the clock without a device holds (ms), like a device's
/// buffer.
const CLOCK_BUFFER_MS: u32 = 100;

/// How the audio voice plays.
#[derive(Debug, Clone, PartialEq)]
pub struct SoundConfig {
    /// The folder clips are played from (None: no clips).
    pub clips: Option<PathBuf>,
    /// The ALSA device (`default`).
    pub device: String,
    /// Where each utterance's audio is written, a numbered file each,
    /// instead of the sound device.
    pub audio_out: Option<super::AudioOut>,
    /// The shortest a cue shows (a loop), ms.
    pub frame_ms: f64,
    /// The device did not open at start (said then): play to the clock.
    pub no_device: bool,
}

/// The audio voice's thread.
pub fn link(config: SoundConfig) -> super::SynthLink {
    super::SynthLink::spawn("toonface-sound", move |rx, tx| {
        Voice::new(config, tx).run(rx)
    })
}

/// Where the samples go: the sound device, or a clock at their pace.
enum Out {
    Device(Pcm),
    Clock {
        rate: u32,
        start: Instant,
        written: usize,
    },
}

impl Out {
    fn rate(&self) -> u32 {
        match self {
            Out::Device(p) => p.rate(),
            Out::Clock { rate, .. } => *rate,
        }
    }

    /// Writes what fits (waiting for room on a device).
    fn write(&mut self, samples: &[i16]) -> Result<usize, String> {
        match self {
            Out::Device(p) => p.write(samples).map_err(|e| e.to_string()),
            Out::Clock { .. } => {
                let room = (self.rate() * CLOCK_BUFFER_MS / 1000) as usize;
                let n = samples.len().min(room.saturating_sub(self.queued()));
                if let Out::Clock { written, .. } = self {
                    *written += n;
                }
                Ok(n)
            }
        }
    }

    /// Samples written and not yet played.
    fn queued(&self) -> usize {
        match self {
            Out::Device(p) => p.queued(),
            Out::Clock {
                rate,
                start,
                written,
            } => {
                let played = (start.elapsed().as_secs_f64() * *rate as f64) as usize;
                written.saturating_sub(played)
            }
        }
    }
}

/// The utterance being said.
struct Utterance {
    rate: u32,
    /// A stream's format (None: a clip, whole from the start).
    format: Option<Format>,
    /// Samples not yet written to the device.
    pending: VecDeque<i16>,
    /// Every sample, for `--audio-out`.
    all: Vec<i16>,
    /// Its `--audio-out` file.
    file: Option<PathBuf>,
    listener: Listener,
    cues: LiveCues,
    /// The stream's own speech marks (once one comes, they drive the
    /// mouth, not the listener).
    marks: Option<Vec<(f64, Viseme)>>,
    /// Samples received so far.
    received: usize,
    /// All of it has come (a clip, or a stream's `&.`).
    complete: bool,
    out: Option<Out>,
    /// Samples written to the device.
    written: usize,
    /// When the last chunk came.
    last_chunk: Instant,
    /// The first sample has been told to the engine as playing.
    told_start: bool,
    /// The engine has been told where it ends.
    told_end: bool,
}

impl Utterance {
    fn ms(&self, samples: usize) -> f64 {
        samples as f64 * 1000.0 / self.rate.max(1) as f64
    }
}

struct Voice {
    config: SoundConfig,
    tx: Sender<FromPort>,
    current: Option<Utterance>,
    /// The device is not there: said once, then the clock plays.
    no_device: bool,
}

impl Voice {
    fn new(config: SoundConfig, tx: Sender<FromPort>) -> Voice {
        Voice {
            tx,
            current: None,
            no_device: config.no_device,
            config,
        }
    }

    fn send(&self, m: FromPort) {
        let _ = self.tx.send(m);
    }

    fn run(mut self, rx: Receiver<ToPort>) {
        loop {
            let first = if self.current.is_some() {
                match rx.recv_timeout(Duration::from_millis(5)) {
                    Ok(m) => Some(m),
                    Err(RecvTimeoutError::Timeout) => None,
                    Err(RecvTimeoutError::Disconnected) => return,
                }
            } else {
                match rx.recv() {
                    Ok(m) => Some(m),
                    Err(_) => return,
                }
            };
            for m in first.into_iter().chain(rx.try_iter()) {
                self.command(m);
            }
            self.pump();
        }
    }

    fn command(&mut self, m: ToPort) {
        match m {
            ToPort::Play { source, text, .. } => {
                self.cut();
                match source {
                    Source::Clip(name) => self.clip(&name, text.as_deref()),
                    Source::Stream(format) => self.open(format),
                }
            }
            ToPort::Chunk(bytes) => self.chunk(&bytes),
            ToPort::Mark(json) => self.mark(&json),
            ToPort::StreamEnd => self.stream_end(),
            ToPort::Stop => self.cut(),
            ToPort::Say { .. } | ToPort::Speak { .. } => {}
        }
    }

    /// Drops what is being said.
    fn cut(&mut self) {
        if let Some(mut u) = self.current.take() {
            if let Some(Out::Device(p)) = u.out.as_mut() {
                p.cut();
            }
            self.write_out(&u);
        }
    }

    /// Tells the engine the utterance is over, with a reason when it is
    /// cut short.
    fn end(&mut self, end_ms: f64, cut: Option<String>) {
        if let Some(u) = self.current.as_mut() {
            u.told_end = true;
        }
        self.send(FromPort::AudioEnded { end_ms, cut });
    }

    fn utterance(&self, rate: u32, format: Option<Format>) -> Utterance {
        Utterance {
            rate,
            format,
            pending: VecDeque::new(),
            all: Vec::new(),
            file: self.config.audio_out.as_ref().map(|o| o.next_file()),
            listener: Listener::new(rate),
            cues: LiveCues::new(self.config.frame_ms),
            marks: None,
            received: 0,
            complete: false,
            out: None,
            written: 0,
            last_chunk: Instant::now(),
            told_start: false,
            told_end: false,
        }
    }

    /// Loads clip `name` and hears it whole: by its speech marks when it
    /// has them, else by its transcript `text` aligned to it when one is
    /// given (and espeak-ng is there to say it), else from the audio.
    fn clip(&mut self, name: &str, text: Option<&str>) {
        let Some(dir) = self.config.clips.clone() else {
            return self.send(FromPort::AudioEnded {
                end_ms: 0.0,
                cut: Some("no clips folder".into()),
            });
        };
        let path = dir.join(name);
        if !path.is_file() {
            let why = format!(
                "no clip {name:?} in the clips folder ({})",
                known_clips(&dir)
            );
            return self.send(FromPort::AudioEnded {
                end_ms: 0.0,
                cut: Some(why),
            });
        }
        let clip = match super::clip::load(&path) {
            Ok(c) => c,
            Err(e) => {
                let why = e.0.replace(&dir.display().to_string(), "clips");
                return self.send(FromPort::AudioEnded {
                    end_ms: 0.0,
                    cut: Some(why),
                });
            }
        };
        let mut u = self.utterance(clip.rate, None);
        let end_ms = clip.duration_ms();
        let super::clip::Mouth {
            cues,
            words,
            warning,
        } = super::clip::mouth(&path, &clip, text, self.config.frame_ms);
        if let Some(w) = warning {
            self.send(FromPort::AudioWarn(w));
        }
        u.pending = clip.samples.iter().map(|&s| to_i16(s)).collect();
        u.received = u.pending.len();
        u.complete = true;
        // Written at once, as espeak-ng's voice is.
        u.all = u.pending.iter().copied().collect();
        self.write_out(&u);
        self.current = Some(u);
        self.start_playing();
        self.send(FromPort::Heard {
            cues,
            words,
            start: None,
        });
        self.end(end_ms, None);
    }

    fn open(&mut self, format: Format) {
        self.current = Some(self.utterance(format.rate, Some(format)));
    }

    fn chunk(&mut self, bytes: &[u8]) {
        let Some(u) = self.current.as_mut() else {
            return;
        };
        let Some(format) = u.format.filter(|_| !u.complete) else {
            return;
        };
        let Some(samples) = format.decode(bytes) else {
            return;
        };
        let ahead_ms = u.ms(u.pending.len());
        if ahead_ms + format.ms(bytes.len()) > MAX_AHEAD_MS {
            let why = format!(
                "the stream is {ahead_ms:.0} ms ahead of its sound, more than the {MAX_AHEAD_MS:.0} ms it may be; that chunk was dropped (send the audio no faster than it plays)"
            );
            return self.send(FromPort::AudioWarn(why));
        }
        u.last_chunk = Instant::now();
        u.received += samples.len();
        u.pending.extend(samples.iter().map(|&s| to_i16(s)));
        let primed = u.ms(u.pending.len()) >= PRIME_MS;
        let heard = u.listener.push(&samples);
        self.heard(heard);
        if primed {
            self.start_playing();
        }
    }

    /// Frames the listener decided: the cues they complete go to the
    /// engine (unless the stream's own marks drive the mouth).
    fn heard(&mut self, heard: Vec<Heard>) {
        let Some(u) = self.current.as_mut() else {
            return;
        };
        if u.marks.is_some() {
            return;
        }
        let cues: Vec<Cue> = heard.into_iter().filter_map(|h| u.cues.push(h)).collect();
        if !cues.is_empty() {
            self.send(FromPort::Heard {
                cues,
                words: Vec::new(),
                start: None,
            });
        }
    }

    /// One of the stream's speech marks.
    fn mark(&mut self, json: &str) {
        let Some(u) = self.current.as_mut().filter(|u| u.format.is_some()) else {
            return;
        };
        let Ok(m) = Marks::parse(json) else {
            return;
        };
        let marks = u.marks.get_or_insert_with(Vec::new);
        let mut cues = Vec::new();
        for (at, v) in m.visemes {
            if marks.last().is_none_or(|l| l.1 != v) {
                cues.push(Cue {
                    at_ms: at,
                    end_ms: at + 2.0 * crate::speech::viseme::TRANSITION_MS,
                    viseme: v,
                });
            }
            marks.push((at, v));
        }
        self.send(FromPort::Heard {
            cues,
            words: m.words,
            start: None,
        });
    }

    fn stream_end(&mut self) {
        let Some(u) = self
            .current
            .as_mut()
            .filter(|u| u.format.is_some() && !u.complete)
        else {
            return;
        };
        u.complete = true;
        let heard = u.listener.finish();
        let end_ms = u.ms(u.received);
        self.heard(heard);
        self.start_playing();
        self.end(end_ms, None);
    }

    /// Opens the device (or the clock) at the utterance's rate.
    fn start_playing(&mut self) {
        let rate = match self.current.as_ref() {
            Some(u) if u.out.is_none() => u.rate,
            _ => return,
        };
        let out = if self.config.audio_out.is_some() || self.no_device {
            None
        } else {
            match Pcm::open(&self.config.device, rate) {
                Ok(p) => Some(Out::Device(p)),
                Err(e) => {
                    log::warn!(
                        "speech: {e}; the audio voice plays to a clock without sound (--audio-out FILE.wav writes it)"
                    );
                    self.no_device = true;
                    None
                }
            }
        };
        let out = out.unwrap_or(Out::Clock {
            rate,
            start: Instant::now(),
            written: 0,
        });
        if let Some(u) = self.current.as_mut() {
            u.out = Some(out);
        }
    }

    /// Plays the next piece, reports the audio clock, and ends what has
    /// played to its end or stopped.
    fn pump(&mut self) {
        let Some(u) = self.current.as_mut() else {
            return;
        };
        let Some(out) = u.out.as_mut() else {
            // A stream not yet primed: one that never comes ends.
            if !u.complete && u.last_chunk.elapsed().as_secs_f64() * 1000.0 > IDLE_STREAM_MS {
                let end = u.ms(u.received);
                self.end(
                    end,
                    Some(format!(
                        "the stream sent no audio for {IDLE_STREAM_MS:.0} ms"
                    )),
                );
                self.current = None;
            }
            return;
        };
        let chunk = (out.rate() * CHUNK_MS / 1000).max(1) as usize;
        let n = chunk.min(u.pending.len());
        if n > 0 {
            let piece: Vec<i16> = u.pending.iter().take(n).copied().collect();
            match out.write(&piece) {
                Ok(w) => {
                    u.pending.drain(..w);
                    if u.format.is_some() {
                        u.all.extend_from_slice(&piece[..w]);
                    }
                    u.written += w;
                }
                Err(e) => {
                    log::warn!("speech: {e}; the audio voice plays to a clock from here");
                    self.no_device = true;
                    u.out = Some(Out::Clock {
                        rate: u.rate,
                        start: Instant::now(),
                        written: 0,
                    });
                    return;
                }
            }
        }
        let queued = u.out.as_ref().map_or(0, |o| o.queued());
        let played = u.written.saturating_sub(queued);
        let now = Instant::now();
        let ms = u.ms(played);
        if !u.told_start && (u.written > 0 || (u.complete && u.pending.is_empty())) {
            u.told_start = true;
            let start = now - Duration::from_secs_f64(ms / 1000.0);
            self.send(FromPort::Heard {
                cues: Vec::new(),
                words: Vec::new(),
                start: Some(start),
            });
        }
        let Some(u) = self.current.as_mut() else {
            return;
        };
        if u.written > 0 {
            let _ = self.tx.send(FromPort::Played { ms, at: now });
        }
        if u.pending.is_empty() && queued == 0 {
            self.drained(ms);
        }
    }

    /// All that came has played (`ms` of it): a clip is over; a stream
    /// that stopped mid-word, or sent nothing for a while, ends.
    fn drained(&mut self, ms: f64) {
        let Some(u) = self.current.as_ref() else {
            return;
        };
        let why = if u.complete {
            None
        } else if u.cues.showing() != Viseme::X {
            Some(format!(
                "the stream stopped mid-word ({ms:.0} ms of audio, then nothing to play)"
            ))
        } else if u.last_chunk.elapsed().as_secs_f64() * 1000.0 > IDLE_STREAM_MS {
            Some(format!(
                "the stream sent no audio for {IDLE_STREAM_MS:.0} ms"
            ))
        } else {
            // In silence: more may come.
            return;
        };
        if why.is_some() {
            self.end(ms, why);
        }
        if let Some(u) = self.current.take() {
            self.write_out(&u);
        }
    }

    /// Writes what was played of a stream (a clip: all of it, when it
    /// starts) to `--audio-out`, when asked.
    fn write_out(&self, u: &Utterance) {
        if u.format.is_none() && u.written > 0 {
            return;
        }
        if let Some(path) = &u.file
            && let Err(e) = super::espeak::write_wav(path, u.rate, &u.all)
        {
            log::warn!("speech: cannot write {}: {e}", path.display());
        }
    }
}

/// A few of the clips in `dir`, for an error.
fn known_clips(dir: &Path) -> String {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|r| {
            r.filter_map(|e| e.ok())
                .filter(|e| e.path().extension().is_some_and(|x| x == "wav"))
                .filter_map(|e| e.file_name().into_string().ok())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    match names.len() {
        0 => "it holds no .wav files".to_string(),
        n if n <= 8 => format!("it holds {}", names.join(", ")),
        n => format!("it holds {} and {} more", names[..8].join(", "), n - 8),
    }
}

fn to_i16(s: f32) -> i16 {
    (s.clamp(-1.0, 1.0) * 32_767.0).round() as i16
}
