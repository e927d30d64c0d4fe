//! `&` records: the face speaks with audio toonface did not make. A line
//! each.
//!
//! | record | does |
//! | --- | --- |
//! | `& NAME ["TRANSCRIPT"]` | play the clip NAME from the `--clips` folder now, interrupting (`&+`: after what is being said) |
//! | `&< RATE CHANNELS s16\|f32 ["TRANSCRIPT"]` | open a stream: PCM in this format follows, interrupting what is being said |
//! | `&= BASE64` | the stream's next samples (whole frames, little-endian, interleaved) |
//! | `&~ MARK` | one of the stream's timings (an Amazon Polly speech mark, JSON, ms from the stream's start) |
//! | `&.` | the stream is over: what was sent is said to its end |
//!
//! A `&=` line holds at most 3,069 bytes of audio (a line is at most
//! 4,096 bytes): 20 ms at 48 kHz mono s16 is 1,920.

use std::fmt;

use base64::Engine as _;

use super::lex::{err, quoted, words};
use super::{Record, RecordError};

/// What `? help` says of `&` records.
pub const HELP: &[&str] = &[
    "& NAME [\"TRANSCRIPT\"]: say the clip NAME (from the --clips folder) now; &+ NAME: after what is being said",
    "&< RATE CHANNELS s16|f32 [\"TRANSCRIPT\"]: open a stream; &= BASE64: its samples; &~ MARK: a Polly speech mark; &.: it is over",
];

/// The forms of an audio record, as errors say them.
const FORMS: &str = "an audio record is & NAME [\"TRANSCRIPT\"], &+ NAME, &< RATE CHANNELS s16|f32 [\"TRANSCRIPT\"], &= BASE64, &~ MARK or &.";

/// An `&` record.
#[derive(Debug, Clone, PartialEq)]
pub enum AudioRecord {
    /// `& NAME`: play a clip (after what is being said when `queue`).
    Play {
        clip: String,
        text: Option<String>,
        queue: bool,
    },
    /// `&<`: a stream in `format` starts.
    Open {
        format: Format,
        text: Option<String>,
    },
    /// `&=`: the stream's next bytes.
    Chunk(Vec<u8>),
    /// `&~`: a speech mark for the stream, as JSON.
    Mark(String),
    /// `&.`: the stream is over.
    End,
}

/// Parses the record after its `&` (`rest`, whose first character is at
/// column `col0`).
pub(super) fn parse(rest: &[char], col0: usize) -> Result<Record, RecordError> {
    let tail = |from: usize| -> &[char] { rest.get(from..).unwrap_or(&[]) };
    let record = match rest.first() {
        Some('<') => open(tail(1), col0 + 1)?,
        Some('=') => chunk(tail(1), col0 + 1)?,
        Some('~') => {
            let mark: String = tail(1).iter().collect::<String>().trim().to_string();
            if mark.is_empty() {
                return Err(err(col0, format!("&~ needs a speech mark; {FORMS}")));
            }
            AudioRecord::Mark(mark)
        }
        Some('.') => {
            if let Some(junk) = tail(1).iter().position(|c| !c.is_whitespace()) {
                return Err(err(
                    col0 + 1 + junk,
                    format!("&. takes nothing after it; {FORMS}"),
                ));
            }
            AudioRecord::End
        }
        Some('+') => play(tail(1), col0 + 1, true)?,
        _ => play(rest, col0, false)?,
    };
    Ok(Record::Audio(record))
}

/// `NAME ["TRANSCRIPT"]` (NAME quoted when it has spaces).
fn play(rest: &[char], col0: usize, queue: bool) -> Result<AudioRecord, RecordError> {
    let start = rest
        .iter()
        .position(|c| !c.is_whitespace())
        .ok_or_else(|| {
            err(
                col0.saturating_sub(1).max(1),
                format!("& needs the name of a clip; {FORMS}"),
            )
        })?;
    let (clip, after) = if rest[start] == '"' {
        quoted(rest, start).ok_or_else(|| err(col0 + start, "the clip's name has no closing \""))?
    } else {
        let end = (start..rest.len())
            .find(|&i| rest[i].is_whitespace())
            .unwrap_or(rest.len());
        (rest[start..end].iter().collect(), end)
    };
    clip_name(&clip).map_err(|why| err(col0 + start, why))?;
    let text = transcript(&rest[after..], col0 + after)?;
    Ok(AudioRecord::Play { clip, text, queue })
}

/// An optional quoted transcript, and nothing else.
fn transcript(rest: &[char], col0: usize) -> Result<Option<String>, RecordError> {
    let Some(start) = rest.iter().position(|c| !c.is_whitespace()) else {
        return Ok(None);
    };
    if rest[start] != '"' {
        return Err(err(
            col0 + start,
            format!("a transcript is quoted text, \"LIKE THIS\"; {FORMS}"),
        ));
    }
    let (text, end) =
        quoted(rest, start).ok_or_else(|| err(col0 + start, "the transcript has no closing \""))?;
    if let Some(junk) = rest[end..].iter().position(|c| !c.is_whitespace()) {
        return Err(err(
            col0 + end + junk,
            format!("nothing may follow the transcript; {FORMS}"),
        ));
    }
    Ok((!text.trim().is_empty()).then_some(text))
}

/// `RATE CHANNELS SAMPLE ["TRANSCRIPT"]`.
fn open(rest: &[char], col0: usize) -> Result<AudioRecord, RecordError> {
    let quote = rest.iter().position(|&c| c == '"').unwrap_or(rest.len());
    let w = words(&rest[..quote], col0);
    let [rate, channels, sample] = w.as_slice() else {
        let col = w.get(3).map_or(col0, |w| w.0);
        return Err(err(
            col,
            format!(
                "&< takes RATE CHANNELS s16|f32 (then a quoted transcript if you have one), as in &< 22050 1 s16; it has {} words",
                w.len()
            ),
        ));
    };
    let rate_v = rate
        .1
        .parse::<u32>()
        .ok()
        .filter(|r| RATES.contains(r))
        .ok_or_else(|| {
            err(
                rate.0,
                format!(
                    "rate {:?} is not one taken; the rate is Hz from {} to {}",
                    rate.1,
                    RATES.start(),
                    RATES.end()
                ),
            )
        })?;
    let channels_v = channels
        .1
        .parse::<u16>()
        .ok()
        .filter(|c| (1..=MAX_CHANNELS).contains(c))
        .ok_or_else(|| {
            err(
                channels.0,
                format!(
                    "{:?} channels is not a number taken; a stream has 1 to {MAX_CHANNELS}",
                    channels.1
                ),
            )
        })?;
    let sample_v = sample.1.parse::<Sample>().map_err(|_| {
        err(
            sample.0,
            format!(
                "sample format {:?} is unknown; it is s16 (signed 16-bit) or f32 (float), little-endian",
                sample.1
            ),
        )
    })?;
    let text = transcript(&rest[quote..], col0 + quote)?;
    Ok(AudioRecord::Open {
        format: Format {
            rate: rate_v,
            channels: channels_v,
            sample: sample_v,
        },
        text,
    })
}

/// `BASE64`.
fn chunk(rest: &[char], col0: usize) -> Result<AudioRecord, RecordError> {
    let text: String = rest.iter().collect();
    let start = rest.iter().position(|c| !c.is_whitespace()).unwrap_or(0);
    let b64 = text.trim();
    if b64.is_empty() {
        return Err(err(col0 - 1, format!("&= needs base64 samples; {FORMS}")));
    }
    base64::engine::general_purpose::STANDARD
        .decode(b64)
        .map(AudioRecord::Chunk)
        .map_err(|e| {
            let at = match e {
                base64::DecodeError::InvalidByte(i, _) => i,
                base64::DecodeError::InvalidLastSymbol(i, _) => i,
                _ => 0,
            };
            // The error counts bytes; a column counts characters.
            let chars = b64.get(..at).map_or(0, |p| p.chars().count());
            err(
                col0 + start + chars,
                format!(
                    "the samples are not base64 ({e}); &= BASE64 holds standard base64 with padding"
                ),
            )
        })
}

impl fmt::Display for AudioRecord {
    /// The record as a client sends it.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let quote = |s: &str| format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""));
        let text = |t: &Option<String>| t.as_deref().map(|t| format!(" {}", quote(t)));
        match self {
            AudioRecord::Play {
                clip,
                text: t,
                queue,
            } => {
                let plus = if *queue { "+" } else { "" };
                let name = if clip.contains(' ') {
                    quote(clip)
                } else {
                    clip.clone()
                };
                write!(f, "&{plus} {name}{}", text(t).unwrap_or_default())
            }
            AudioRecord::Open { format, text: t } => {
                write!(f, "&< {format}{}", text(t).unwrap_or_default())
            }
            AudioRecord::Chunk(bytes) => write!(
                f,
                "&= {}",
                base64::engine::general_purpose::STANDARD.encode(bytes)
            ),
            AudioRecord::Mark(m) => write!(f, "&~ {m}"),
            AudioRecord::End => f.write_str("&."),
        }
    }
}

/// Where an audio utterance's sound comes from (what `&` and `&<` name).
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

/// A stream's samples: rate, channels (interleaved) and their encoding.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Format {
    pub rate: u32,
    pub channels: u16,
    pub sample: Sample,
}

/// How one sample is written (little-endian).
#[derive(Debug, Clone, Copy, PartialEq, Eq, strum::EnumString, strum::IntoStaticStr)]
#[strum(serialize_all = "lowercase")]
pub enum Sample {
    /// Signed 16-bit.
    S16,
    /// 32-bit float, -1 to 1.
    F32,
}

/// The stream rates taken, in Hz.
pub const RATES: std::ops::RangeInclusive<u32> = 8_000..=96_000;
/// The most channels a stream may have.
pub const MAX_CHANNELS: u16 = 8;
impl fmt::Display for Format {
    /// `RATE CHANNELS SAMPLE`, as the `&<` record writes it.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let sample: &str = self.sample.into();
        write!(f, "{} {} {sample}", self.rate, self.channels)
    }
}

impl Format {
    /// Bytes in one sample of every channel.
    pub fn frame_bytes(&self) -> usize {
        self.channels as usize
            * match self.sample {
                Sample::S16 => 2,
                Sample::F32 => 4,
            }
    }

    /// `bytes` (whole frames) as mono samples from -1 to 1, the channels
    /// mixed; None when they are not a whole number of frames.
    pub fn decode(&self, bytes: &[u8]) -> Option<Vec<f32>> {
        let frame = self.frame_bytes();
        if frame == 0 || !bytes.len().is_multiple_of(frame) {
            return None;
        }
        let channels = self.channels as usize;
        let sample = |b: &[u8]| match self.sample {
            Sample::S16 => i16::from_le_bytes([b[0], b[1]]) as f32 / 32_768.0,
            Sample::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]).clamp(-1.0, 1.0),
        };
        let width = frame / channels;
        Some(
            bytes
                .chunks_exact(frame)
                .map(|f| f.chunks_exact(width).map(sample).sum::<f32>() / channels as f32)
                .collect(),
        )
    }

    /// The length of `bytes` of this format, in ms.
    pub fn ms(&self, bytes: usize) -> f64 {
        let frames = bytes / self.frame_bytes().max(1);
        frames as f64 * 1000.0 / self.rate.max(1) as f64
    }
}

/// Whether `name` may name a clip: a file name in the clips folder, never
/// a path (no `/`, `\`, `..`, nothing hidden, no control characters).
pub fn clip_name(name: &str) -> Result<(), String> {
    let why = if name.is_empty() {
        "an empty name"
    } else if name.contains(['/', '\\']) {
        "a path (clips are named by their file name in the clips folder)"
    } else if name.contains("..") {
        "a name with .. in it"
    } else if name.starts_with('.') {
        "a hidden file"
    } else if name.chars().any(|c| c.is_control() || c == '"') {
        "a name with a control character or a quote"
    } else {
        return Ok(());
    };
    Err(format!(
        "clip {name:?} is {why}; a clip is the name of a file in the animator's --clips folder"
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::parse_line;

    fn one(line: &str) -> Result<Record, RecordError> {
        let mut v = parse_line(line);
        assert_eq!(v.len(), 1, "{line}");
        v.remove(0)
    }

    #[test]
    fn audio_records_read_back_as_they_print() {
        for line in [
            "& hello.wav",
            "&+ hello.wav \"Hello there\"",
            "& \"line 12.wav\" \"He said \\\"no\\\"\"",
            "&< 22050 1 s16",
            "&< 48000 2 f32 \"Good morning\"",
            "&= AAEC/w==",
            "&~ {\"time\":6,\"type\":\"viseme\",\"value\":\"p\"}",
            "&.",
        ] {
            let r = one(line).unwrap_or_else(|e| panic!("{line}: {e}"));
            assert_eq!(r.to_string(), line);
        }
        assert_eq!(
            one("&= AAEC/w=="),
            Ok(Record::Audio(AudioRecord::Chunk(vec![0, 1, 2, 255])))
        );
    }

    #[test]
    fn bad_audio_records_say_where_and_what_is_allowed() {
        for (line, col, says) in [
            ("& ../etc/passwd", 3, "--clips folder"),
            ("& a/b.wav", 3, "a path"),
            ("&", 1, "needs the name"),
            ("&< 0 1 s16", 4, "rate \"0\""),
            ("&< 22050 9 s16", 10, "1 to 8"),
            ("&< 22050 1 s24", 12, "s16 (signed 16-bit) or f32"),
            ("&< 22050 1", 3, "it has 2 words"),
            ("&= AA*A", 6, "not base64"),
            ("&=", 2, "needs base64"),
            ("&. now", 4, "nothing after"),
            ("& a.wav hello", 9, "quoted text"),
            ("& a.wav \"hi\" x", 14, "nothing may follow"),
        ] {
            let e = one(line).expect_err(line);
            assert_eq!(e.col, col, "{line}: {e}");
            assert!(e.message.contains(says), "{line}: {e}");
        }
    }

    #[test]
    fn clip_names_stay_in_the_folder() {
        for ok in ["hello.wav", "line 12.wav", "Grüße.ogg", "a-b_c.wav"] {
            assert_eq!(clip_name(ok), Ok(()), "{ok}");
        }
        for bad in [
            "",
            "../secret.wav",
            "a/b.wav",
            "/etc/passwd",
            "..",
            "x..wav",
            ".hidden.wav",
            "c:\\x.wav",
            "a\u{7}.wav",
        ] {
            let e = clip_name(bad).expect_err(bad);
            assert!(e.contains("--clips folder"), "{e}");
        }
    }

    #[test]
    fn formats_decode_to_mono() {
        let s16 = Format {
            rate: 16_000,
            channels: 2,
            sample: Sample::S16,
        };
        let bytes: Vec<u8> = [16_384i16, -16_384, 32_767, 32_767]
            .iter()
            .flat_map(|s| s.to_le_bytes())
            .collect();
        let mono = s16.decode(&bytes).expect("two frames");
        assert_eq!(mono.len(), 2);
        assert!(mono[0].abs() < 1e-6 && (mono[1] - 1.0).abs() < 1e-3);
        assert_eq!(s16.decode(&bytes[..6]), None, "a frame and a half");
        assert!((s16.ms(64_000) - 1000.0).abs() < 1e-9);
        let f32 = Format {
            rate: 48_000,
            channels: 1,
            sample: Sample::F32,
        };
        let bytes: Vec<u8> = [0.25f32, -2.0]
            .iter()
            .flat_map(|s| s.to_le_bytes())
            .collect();
        assert_eq!(f32.decode(&bytes), Some(vec![0.25, -1.0]));
        assert_eq!(f32.to_string(), "48000 1 f32");
    }
}
