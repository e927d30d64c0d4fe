//! Audio voices: speech whose sound toonface did not make. A clip (a file
//! from the operator's clips folder, named by a client) or a stream (a
//! client's PCM, sent as it comes from its TTS); the mouth is heard from
//! the audio by [`super::listen`], or given by the voice's own timings
//! ([`super::marks`]). What is pure of it lives here: the sources, and
//! how far a stream may run ahead or stall; the stream's formats and the
//! clip names that may be asked for are the protocol's.

use std::fmt;

pub use crate::protocol::audio::{Format, MAX_CHANNELS, RATES, Sample, clip_name};

/// Where an audio utterance's sound comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum Source {
    /// A file in the clips folder, by its name there.
    Clip(String),
    /// A client's stream, in this format.
    Stream(Format),
}

impl fmt::Display for Source {
    /// What `? state` and the notices call it.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Source::Clip(name) => write!(f, "clip {name}"),
            Source::Stream(format) => write!(f, "stream {format}"),
        }
    }
}

/// How far a stream may run ahead of its sound (ms): audio sent faster
/// than real time waits, up to this much; more is refused.
pub const MAX_AHEAD_MS: f64 = 30_000.0;
/// A stream whose audio stops (no chunk, nothing left to play) while the
/// voice is sounding ends here; in silence it waits up to
/// [`IDLE_STREAM_MS`] for more.
pub const IDLE_STREAM_MS: f64 = 5_000.0;
