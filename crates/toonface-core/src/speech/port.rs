//! What goes between the speaker and its voices: [`ToPort`] (text, bytes,
//! audio to play, a stop) to a voice's thread, [`FromPort`] (where the
//! voice is, what it heard, its clock) back.

use std::time::Instant;

use super::dectalk::Reply;
use super::viseme;
use crate::protocol::audio::Source;

/// To the synthesizer.
#[derive(Debug, Clone, PartialEq)]
pub enum ToPort {
    /// Speak these bytes; first stop what is being said if `interrupt`.
    Speak { bytes: Vec<u8>, interrupt: bool },
    /// Stop speaking.
    Stop,
    /// Say this text (a synthesizer that reports its phonemes).
    Say { text: String, interrupt: bool },
    /// An audio voice: play this clip or open this stream (the audio
    /// voice's thread answers with [`FromPort::Heard`]).
    Play {
        source: Source,
        text: Option<String>,
        interrupt: bool,
    },
    /// The open stream's next bytes (whole frames of its format).
    Chunk(Vec<u8>),
    /// One of the open stream's speech marks (JSON).
    Mark(String),
    /// The open stream is over.
    StreamEnd,
}

impl ToPort {
    /// Whether it cuts off what is being said.
    pub fn interrupts(&self) -> bool {
        matches!(
            self,
            ToPort::Stop
                | ToPort::Speak {
                    interrupt: true,
                    ..
                }
                | ToPort::Say {
                    interrupt: true,
                    ..
                }
                | ToPort::Play {
                    interrupt: true,
                    ..
                }
        )
    }

    /// Whether it is for the audio voice's thread (else the synthesizer's;
    /// a stop is for both).
    pub fn is_audio(&self) -> bool {
        matches!(
            self,
            ToPort::Play { .. } | ToPort::Chunk(_) | ToPort::Mark(_) | ToPort::StreamEnd
        )
    }
}

/// `cmds` from the newest that interrupts on: whatever came before it would
/// be cut off at once, so it is never sent, and a flood of `$` cannot pile
/// up ahead of the synthesizer.
pub fn from_newest_interrupt(mut cmds: Vec<ToPort>) -> Vec<ToPort> {
    let newest = cmds.iter().rposition(ToPort::interrupts).unwrap_or(0);
    cmds.split_off(newest)
}

/// From the synthesizer.
#[derive(Debug, Clone, PartialEq)]
pub enum FromPort {
    Connected,
    /// The port is missing or was lost; retrying.
    Lost(String),
    /// The unit has taken no output for a while (XOFF or CTS held); what
    /// waited for it was dropped.
    Stalled,
    /// It takes output again.
    Flowing,
    /// The voice of the latest `Say` starts at `at`: its phonemes and
    /// words (ms into the audio) and its length.
    Timeline {
        phonemes: Vec<viseme::Phoneme>,
        words: Vec<f64>,
        duration_ms: f64,
        at: Instant,
    },
    /// The sound device had played `ms` of the voice at `at`: the audio
    /// clock, which the mouth follows so it cannot drift.
    Played {
        ms: f64,
        at: Instant,
    },
    Reply(Reply, Instant),
    /// An audio voice's mouth as far as it is known: cues (ms into its
    /// audio), and words with their starts where its timings name them;
    /// `start` (in the first message of an utterance) is when its first
    /// sample plays.
    Heard {
        cues: Vec<viseme::Cue>,
        words: Vec<(f64, String)>,
        start: Option<Instant>,
    },
    /// The audio voice's utterance ends `end_ms` into its audio; `cut`
    /// says why when that is before the end of what was to be said (a
    /// stream that stopped mid-word, a clip that cannot be read).
    AudioEnded {
        end_ms: f64,
        cut: Option<String>,
    },
    /// A warning for whoever sent the audio (a stream over its buffer).
    AudioWarn(String),
    /// An utterance's Ctrl-K reached the unit at this time (a DECtalk's
    /// start latency counts from here).
    Sent(Instant),
}
