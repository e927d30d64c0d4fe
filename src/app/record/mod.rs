//! `toonface record`: a script of timed records played through the same
//! scheduler on a virtual clock, rendered headless into an animated PNG.
//! Deterministic: the same script gives the same bytes.
//!
//! The script format, one instruction per line:
//!
//! ```text
//! // a comment
//! at 0s     # 3 1 100 500          (any protocol records, at a time)
//! at 0.5s   # Elu 0 200 # Eru 0 200
//! at 1200ms $ "Hello"
//! face kit                          (on a stage: the face later lines address)
//! end 3s                            (optional: the length of the animation)
//! ```
//!
//! Times are seconds (`s`) or milliseconds (`ms`). Without `end`, the
//! animation lasts until the last command has finished, plus half a second.

mod pipeline;
mod script;
mod track;
mod video;
mod yuv;

use track::Track;

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use crate::engine::ClientId;
use crate::engine::idle::IdleOptions;
use crate::geometry::{Scene, View};
use crate::protocol::bml::{self, Feedback};
use crate::protocol::{Record, Reply};
use crate::render::{Image, RenderError, RenderOptions, Renderer};
use crate::stage::{Input, Member, ReplySink, Stage};
pub use script::{Event, MAX_SECONDS, Script, parse_script};
pub use video::{Format, PRESETS, VideoOptions, ffmpeg_available, record_video};

#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    #[error("{0}")]
    Script(String),
    /// The engine refused a record of line `at` (`FILE:LINE`).
    #[error("{at}: {message}")]
    Refused { at: String, message: String },
    #[error(transparent)]
    Render(#[from] RenderError),
    #[error("writing the APNG: {0}")]
    Png(#[from] png::EncodingError),
    /// The encoding thread ended before the frames did (its own error,
    /// when it has one, is the one reported).
    #[error("the encoder stopped taking frames")]
    EncoderStopped,
}

/// Plays `script` on a virtual clock of `loop_us` and renders every loop
/// into an APNG. The script is played twice: once to count the frames (the
/// APNG header needs the count; no rendering), then to render and encode
/// each frame as it comes, so memory does not grow with the length.
/// How `record` plays and draws.
#[derive(Debug, Clone)]
pub struct RecordOptions {
    pub loop_us: u64,
    pub view: View,
    pub render: RenderOptions,
    pub idle: IdleOptions,
    /// Speak `$` records with espeak-ng in this voice, into the recording's
    /// sound track (None: the mouth follows the estimate, silently).
    pub voice: Option<String>,
    /// The folder `&` records play clips from, into the sound track.
    pub clips: Option<std::path::PathBuf>,
}

impl RecordOptions {
    /// The loop time in µs, 1 ms at least.
    pub fn loop_time_us(&self) -> u64 {
        self.loop_us.max(1000)
    }
}

/// A recording: the APNG, and the voice on the same timeline when the
/// script speaks and a voice was asked for.
#[derive(Debug, Clone)]
pub struct Recording {
    pub png: Vec<u8>,
    /// The engine's warnings, each `FILE:LINE: message` (the recording went
    /// on).
    pub warnings: Vec<String>,
    /// Sample rate and 16-bit mono samples.
    pub wav: Option<(u32, Vec<i16>)>,
}

/// Whether a record may speak.
fn speaks(r: &Record) -> bool {
    match r {
        Record::Speech(_) | Record::Audio(_) => true,
        Record::Bml(doc) => doc.block.as_ref().is_some_and(|b| {
            b.behaviours
                .iter()
                .any(|b| matches!(b.what, bml::What::Speech { .. }))
        }),
        _ => false,
    }
}

/// What the counting pass learned: how many frames the script makes, the
/// engine's warnings, and the sound track (sample rate and samples, as
/// long as the animation) when the script speaks with a voice.
#[derive(Debug, Clone)]
pub struct Prepared {
    pub frames: u64,
    pub warnings: Vec<String>,
    pub wav: Option<(u32, Vec<i16>)>,
}

/// The speech track for `cast`, when the script speaks and a voice is
/// asked for.
fn track(cast: &[Member], script: &Script, options: &RecordOptions) -> Option<Track> {
    let speaks = script
        .events
        .iter()
        .any(|e| e.records.iter().any(|(_, r)| speaks(r)));
    let audio = script
        .events
        .iter()
        .any(|e| e.records.iter().any(|(_, r)| matches!(r, Record::Audio(_))));
    (speaks && (options.voice.is_some() || options.clips.is_some() || audio))
        .then(|| Track::new(options.voice.as_deref(), options.clips.clone(), cast))
}

/// Plays the script without drawing (the first pass): its length, its
/// warnings and its voice. Deterministic, so the drawing pass matches it.
pub fn prepare(
    cast: &[Member],
    script: &Script,
    options: &RecordOptions,
) -> Result<Prepared, RecordingError> {
    let loop_us = options.loop_time_us();
    let mut track = track(cast, script, options);
    let (frames, warnings) = play(cast, script, options, track.as_mut(), Box::new(|_| Ok(())))?;
    if frames == 0 {
        return Err(RecordingError::Script(
            "the script produced no frames".into(),
        ));
    }
    // The sound track lasts as long as the animation.
    let wav = track.map(|t| {
        let len = (frames as u128 * loop_us as u128 * t.sample_rate as u128 / 1_000_000) as usize;
        (t.sample_rate, t.mix(len))
    });
    Ok(Prepared {
        frames,
        warnings,
        wav,
    })
}

/// Plays the script again, rendering each loop into a buffer from `make`
/// while `encode` takes them in order on a thread of its own (the second
/// pass; it speaks too, so the mouth is the same). `progress` hears, after
/// each of the `frames` is drawn, how many the encoder has taken, and
/// once more when all are.
pub fn render<F: pipeline::Frame>(
    cast: &[Member],
    script: &Script,
    options: &RecordOptions,
    (frames, progress): (u64, Progress),
    (make, mut encode): (
        impl FnMut() -> F,
        impl FnMut(&F) -> Result<(), RecordingError> + Send,
    ),
) -> Result<(), RecordingError> {
    use std::sync::atomic::{AtomicU64, Ordering};
    let mut renderer = Renderer::new(&options.render)?;
    let mut track = track(cast, script, options);
    let encoded = AtomicU64::new(0);
    let render = |hand: pipeline::Hand<F>| {
        let sink: FrameSink = Box::new(|scene| {
            renderer.draw_changes(scene, 0.0, true)?;
            let pixels = renderer.pixels()?;
            hand(&|frame: &mut F| frame.fill(&pixels))?;
            progress(encoded.load(Ordering::Relaxed), frames);
            Ok(())
        });
        play(cast, script, options, track.as_mut(), sink).map(|_| ())
    };
    let encode = |frame: &F| {
        encode(frame)?;
        encoded.fetch_add(1, Ordering::Relaxed);
        Ok(())
    };
    pipeline::run(make, render, encode)?;
    progress(encoded.load(Ordering::Relaxed), frames);
    Ok(())
}

/// Told after each frame is drawn: frames encoded, and of how many.
pub type Progress<'a> = &'a mut dyn FnMut(u64, u64);

/// Plays `script` on a virtual clock into an APNG (and its voice).
pub fn record(
    cast: &[Member],
    script: &Script,
    options: &RecordOptions,
    progress: Progress,
) -> Result<Recording, RecordingError> {
    let loop_us = options.loop_time_us();
    let view = options.view;
    let prepared = prepare(cast, script, options)?;
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, view.width.max(1), view.height.max(1));
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        // fdeflate's fast mode: flat cartoon colours compress well with it
        // (see the README for what it costs in bytes).
        enc.set_compression(png::Compression::Fast);
        enc.set_animated(u32::try_from(prepared.frames).unwrap_or(u32::MAX), 0)?;
        // Delays in units of 1/10000 s.
        let delay = (loop_us / 100).clamp(1, u16::MAX as u64) as u16;
        enc.set_frame_delay(delay, 10_000)?;
        let mut w = enc.write_header()?;
        render(
            cast,
            script,
            options,
            (prepared.frames, progress),
            (Image::default, |image: &Image| {
                Ok(w.write_image_data(&image.rgba)?)
            }),
        )?;
        w.finish()?;
    }
    Ok(Recording {
        png: out,
        warnings: prepared.warnings,
        wav: prepared.wav,
    })
}

/// A frame's destination.
type FrameSink<'a> = Box<dyn FnMut(&Scene) -> Result<(), RecordingError> + 'a>;

/// Replies to the script's lines: each line speaks to the engine as a
/// client of its own (connected for the loop its records run in), so what
/// the engine says is known to be about that line.
#[derive(Debug, Clone)]
struct LineReplies {
    line: usize,
    to: Arc<Mutex<Vec<(usize, Reply)>>>,
}

impl ReplySink for LineReplies {
    fn send(&self, reply: &Reply) {
        if let Ok(mut to) = self.to.lock() {
            to.push((self.line, reply.clone()));
        }
    }
}

/// The inputs of the script's `event`: its line connects, sends its
/// records and leaves, in one loop. A line that goes on with a stream
/// (`&=`, `&~`, `&.`) speaks as the line that opened it on its face (a
/// stream takes its samples from its own client), its replies still its
/// own.
fn event_inputs(
    e: &Event,
    now: Instant,
    replies: &Arc<Mutex<Vec<(usize, Reply)>>>,
    openers: &mut std::collections::HashMap<Option<String>, ClientId>,
) -> Vec<Input> {
    use crate::protocol::AudioRecord;
    let mut id = e.line as ClientId;
    let goes_on = |r: &Record| {
        matches!(
            r,
            Record::Audio(AudioRecord::Chunk(_) | AudioRecord::Mark(_) | AudioRecord::End)
        )
    };
    if e.records
        .iter()
        .any(|(_, r)| matches!(r, Record::Audio(AudioRecord::Open { .. })))
    {
        openers.insert(e.face.clone(), id);
    } else if !e.records.is_empty() && e.records.iter().all(|(_, r)| goes_on(r)) {
        id = openers.get(&e.face).copied().unwrap_or(id);
    }
    let mut inputs = vec![Input::Connected {
        id,
        peer: format!("script line {}", e.line),
        out: Box::new(LineReplies {
            line: e.line,
            to: Arc::clone(replies),
        }),
    }];
    if let Some(name) = &e.face {
        inputs.push(Input::Record {
            id,
            at: now,
            col: 1,
            record: Ok(Record::Set(crate::protocol::Setting::Face(name.clone()))),
        });
    }
    inputs.extend(e.records.iter().map(|(col, r)| Input::Record {
        id,
        at: now,
        col: *col,
        record: Ok(r.clone()),
    }));
    inputs.push(Input::Disconnected { id });
    inputs
}

/// What the engine said to the script's lines this loop: an `ERR` stops
/// the recording; `WARN`s are kept, each with its line.
fn check_replies(
    script: &Script,
    replies: &Arc<Mutex<Vec<(usize, Reply)>>>,
    warnings: &mut Vec<String>,
) -> Result<(), RecordingError> {
    let Ok(mut replies) = replies.lock() else {
        return Ok(());
    };
    for (line, reply) in replies.drain(..) {
        let at = format!("{}:{line}", script.file);
        match reply {
            Reply::Err { col, message } => {
                let at = col.map_or(at.clone(), |c| format!("{at}:{c}"));
                return Err(RecordingError::Refused { at, message });
            }
            Reply::Warn(message) => warnings.push(format!("{at}: warning: {message}")),
            Reply::Bml(Feedback::Warning(w)) => {
                let kind: &str = w.kind.into();
                warnings.push(format!("{at}: warning: BML {kind} {}: {}", w.id, w.text));
            }
            _ => {}
        }
    }
    Ok(())
}

/// What each face said to its synthesizer this loop (face `f`'s at
/// `said[f]`) goes into the sound track at `t` µs; each utterance's
/// timeline goes back to its face with the next loop's inputs.
fn speak(
    track: &mut Track,
    said: Vec<Vec<crate::speech::ToPort>>,
    (t, now): (u64, Instant),
    heard: &mut Vec<Input>,
) {
    for (face, said) in said.into_iter().enumerate() {
        for m in said {
            let messages = match m {
                crate::speech::ToPort::Say { text, .. } => {
                    track.say(face, &text, t, now).into_iter().collect()
                }
                crate::speech::ToPort::Play {
                    source: crate::speech::audio::Source::Clip(name),
                    text,
                    ..
                } => track.play(face, (&name, text.as_deref()), t, now),
                m @ (crate::speech::ToPort::Play { .. }
                | crate::speech::ToPort::Chunk(_)
                | crate::speech::ToPort::Mark(_)
                | crate::speech::ToPort::StreamEnd
                | crate::speech::ToPort::Stop) => track.stream(face, m, (t, now)),
                _ => Vec::new(),
            };
            heard.extend(
                messages
                    .into_iter()
                    .map(|message| Input::Port { face, message }),
            );
        }
    }
}

/// Runs the script through the engine on the virtual clock, handing each
/// loop's scene to `frame`; returns how many frames there were, and the
/// engine's warnings.
fn play(
    cast: &[Member],
    script: &Script,
    options: &RecordOptions,
    mut track: Option<&mut Track>,
    mut frame: FrameSink,
) -> Result<(u64, Vec<String>), RecordingError> {
    let (loop_us, view, idle) = (options.loop_time_us(), options.view, &options.idle);
    let replies = Arc::new(Mutex::new(Vec::new()));
    let mut warnings = Vec::new();
    let t0 = Instant::now();
    // Speech moves the mouth on the same virtual clock: by espeak-ng's
    // timeline when the voice is recorded, else by the estimate. Every
    // face speaks in the recording.
    let speech = crate::speech::SpeechOptions {
        synthesizer: track.as_ref().and_then(|t| t.voices.as_ref()).map(|v| {
            let names: Vec<&str> = v.iter().map(|v| v.name.as_str()).collect();
            format!("espeak-ng {}", names.join(", "))
        }),
        phonemes: track.as_ref().is_some_and(|t| t.voices.is_some()),
        clips: options.clips.is_some(),
        ..crate::speech::SpeechOptions::default()
    };
    let speech: Vec<_> = cast
        .iter()
        .map(|m| crate::speech::SpeechOptions {
            rate_wpm: m.voice.rate_or(speech.rate_wpm),
            ..speech.clone()
        })
        .collect();
    let mut stage = Stage::cast(cast, loop_us, &speech, idle, t0)
        .map_err(|e| RecordingError::Script(e.to_string()))?;
    let mut scene = Scene::default();
    let max_loops = (MAX_SECONDS * 1e6 / loop_us as f64) as u64;
    let last_event = script.events.last().map_or(0, |e| e.at_us);
    let (mut next, mut frames) = (0, 0);
    let mut idle_since: Option<u64> = None;
    let mut heard = Vec::new();
    let mut openers = std::collections::HashMap::new();
    for k in 0..max_loops {
        let t = k * loop_us;
        if script.end_us.is_some_and(|end| t >= end && k > 0) {
            break;
        }
        let now = t0 + Duration::from_micros(t);
        let due = script.events[next..]
            .iter()
            .take_while(|e| e.at_us <= t)
            .count();
        // What the synthesizer said back last loop comes first, as it
        // does in the live loop.
        let mut inputs = std::mem::take(&mut heard);
        let events = &script.events[next..next + due];
        for e in events {
            inputs.extend(event_inputs(e, now, &replies, &mut openers));
        }
        next += due;
        let said = stage.tick(now, inputs, view, &mut scene);
        check_replies(script, &replies, &mut warnings)?;
        if let Some(track) = track.as_deref_mut() {
            speak(track, said, (t, now), &mut heard);
        }
        frame(&scene)?;
        frames += 1;
        stage.frame_done(now, None);
        if script.end_us.is_none() && next == script.events.len() && t >= last_event {
            // Hold half a second after the last slice, then stop.
            if stage.busy() {
                idle_since = None;
            } else if idle_since.is_none() {
                idle_since = Some(t);
            }
            if idle_since.is_some_and(|s| t >= s + 500_000) {
                break;
            }
        }
    }
    Ok((frames, warnings))
}
