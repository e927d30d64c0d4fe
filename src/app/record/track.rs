//! `record`'s sound track: each face's voice (espeak-ng's, a clip's, a
//! script's stream) placed at the virtual time it starts, and what the
//! voice would tell the engine, as a live voice would.

use std::time::Instant;

use crate::app::synth;
use crate::speech::SpeechOptions;
use crate::stage::Member;
use synth::espeak::EspeakVoice;

/// The sound track being made: each face's utterances at the virtual
/// time each starts (cutting off that face's one before), mixed into one
/// track at the end.
#[derive(Debug, Clone)]
pub(super) struct Track {
    /// Each face's espeak-ng voice (None: `$` records are not voiced).
    pub(super) voices: Option<Vec<EspeakVoice>>,
    /// Where clips come from.
    clips: Option<std::path::PathBuf>,
    pub(super) sample_rate: u32,
    /// One per face.
    faces: Vec<Vec<i16>>,
    /// Each face's stream being received, if one is.
    streams: Vec<Option<Stream>>,
}

/// A stream in a script: its samples as they come, heard as a live one is.
#[derive(Debug, Clone)]
struct Stream {
    format: crate::speech::audio::Format,
    /// Where it starts in the track (µs) and on the clock.
    start: (u64, Instant),
    samples: Vec<f32>,
    listener: crate::speech::listen::Listener,
    cues: crate::speech::listen::LiveCues,
    /// Its own speech marks, once one comes (they drive the mouth then).
    marks: Option<crate::speech::marks::Marks>,
}

impl Track {
    /// A track for `cast`, each face in its own voice over `voice`, and
    /// clips from `clips`.
    pub(super) fn new(
        voice: Option<&str>,
        clips: Option<std::path::PathBuf>,
        cast: &[Member],
    ) -> Track {
        let voices = voice.map(|voice| {
            let run = EspeakVoice::new(voice, SpeechOptions::default().rate_wpm);
            cast.iter().map(|m| run.for_face(&m.voice)).collect()
        });
        Track {
            voices,
            clips,
            sample_rate: 22_050,
            faces: vec![Vec::new(); cast.len().max(1)],
            streams: vec![None; cast.len().max(1)],
        }
    }

    /// Face `k` says `text` from `t_us` on; returns its timeline for the
    /// engine.
    pub(super) fn say(
        &mut self,
        k: usize,
        text: &str,
        t_us: u64,
        at: Instant,
    ) -> Option<crate::speech::FromPort> {
        let voice = self.voices.as_ref()?.get(k)?;
        let s = match synth::espeak::synthesize(text, voice) {
            Ok(s) => s,
            Err(e) => {
                log::warn!("record: {e}");
                return None;
            }
        };
        self.sample_rate = s.sample_rate;
        let start = (t_us as u128 * s.sample_rate as u128 / 1_000_000) as usize;
        let samples = self.faces.get_mut(k)?;
        samples.resize(start, 0);
        samples.extend_from_slice(&s.samples);
        Some(crate::speech::FromPort::Timeline {
            duration_ms: s.duration_ms(),
            words: s.words.iter().map(|w| w.0).collect(),
            phonemes: s.phonemes,
            at,
        })
    }

    /// Face `k` plays clip `name` from `t_us` on (brought to the track's
    /// rate); returns what the audio voice would tell the engine: the cues
    /// heard (or its speech marks') and where it ends.
    pub(super) fn play(
        &mut self,
        k: usize,
        (name, text): (&str, Option<&str>),
        t_us: u64,
        at: Instant,
    ) -> Vec<crate::speech::FromPort> {
        use crate::speech::FromPort;
        let not_said = |why: String| {
            vec![FromPort::AudioEnded {
                end_ms: 0.0,
                cut: Some(why),
            }]
        };
        let Some(dir) = &self.clips else {
            return not_said("no clips folder (record --clips DIR names one)".into());
        };
        let path = dir.join(name);
        let clip = match synth::clip::load(&path) {
            Ok(c) => c,
            Err(e) => return not_said(e.0.replace(&dir.display().to_string(), "clips")),
        };
        let end_ms = clip.duration_ms();
        let synth::clip::Mouth { cues, words, .. } =
            synth::clip::mouth(&path, &clip, text, 1000.0 / 60.0);
        self.place(k, &clip, t_us);
        vec![
            FromPort::Heard {
                cues,
                words,
                start: Some(at),
            },
            FromPort::AudioEnded { end_ms, cut: None },
        ]
    }

    /// Face `k`'s stream: opened, its samples and marks, its end; returns
    /// what the audio voice would tell the engine.
    pub(super) fn stream(
        &mut self,
        k: usize,
        m: crate::speech::ToPort,
        (t_us, at): (u64, Instant),
    ) -> Vec<crate::speech::FromPort> {
        use crate::speech::audio::Source;
        use crate::speech::{FromPort, ToPort};
        let frame_ms = 1000.0 / 60.0;
        let Some(slot) = self.streams.get_mut(k) else {
            return Vec::new();
        };
        match m {
            ToPort::Play {
                source: Source::Stream(format),
                ..
            } => {
                *slot = Some(Stream {
                    format,
                    start: (t_us, at),
                    samples: Vec::new(),
                    listener: crate::speech::listen::Listener::new(format.rate),
                    cues: crate::speech::listen::LiveCues::new(frame_ms),
                    marks: None,
                });
                Vec::new()
            }
            ToPort::Chunk(bytes) => slot.as_mut().map_or(Vec::new(), |s| s.chunk(&bytes)),
            ToPort::Mark(json) => {
                let Some(s) = slot.as_mut() else {
                    return Vec::new();
                };
                let Ok(m) = crate::speech::marks::Marks::parse(&json) else {
                    return Vec::new();
                };
                let cues = m.cues(m.visemes.last().map_or(0.0, |v| v.0) + 100.0, frame_ms);
                s.marks.get_or_insert_with(Default::default);
                vec![FromPort::Heard {
                    cues,
                    words: m.words,
                    start: None,
                }]
            }
            ToPort::StreamEnd => {
                let Some(s) = slot.take() else {
                    return Vec::new();
                };
                let start_us = s.start.0;
                let (clip, told) = s.end();
                self.place(k, &clip, start_us);
                told
            }
            ToPort::Stop => {
                *slot = None;
                Vec::new()
            }
            _ => Vec::new(),
        }
    }

    /// `clip`, brought to the track's rate, into face `k`'s track from
    /// `t_us` on (cutting off what the face said before).
    fn place(&mut self, k: usize, clip: &synth::clip::Clip, t_us: u64) {
        let rate = self.sample_rate;
        let step = clip.rate as f64 / rate as f64;
        let n = (clip.samples.len() as f64 / step) as usize;
        let resampled = (0..n).map(|i| {
            let x = i as f64 * step;
            let j = x as usize;
            let t = (x - j as f64) as f32;
            let a = clip.samples[j];
            let b = *clip.samples.get(j + 1).unwrap_or(&a);
            ((a * (1.0 - t) + b * t).clamp(-1.0, 1.0) * 32_767.0) as i16
        });
        let start = (t_us as u128 * rate as u128 / 1_000_000) as usize;
        if let Some(samples) = self.faces.get_mut(k) {
            samples.resize(start, 0);
            samples.extend(resampled);
        }
    }

    /// Every face's sound added up, `len` samples long.
    pub(super) fn mix(self, len: usize) -> Vec<i16> {
        let mut out = vec![0i32; len];
        for face in &self.faces {
            for (o, &v) in out.iter_mut().zip(face) {
                *o += v as i32;
            }
        }
        out.into_iter()
            .map(|v| v.clamp(i16::MIN as i32, i16::MAX as i32) as i16)
            .collect()
    }
}

impl Stream {
    /// The stream's next bytes: heard, and what that tells the engine.
    fn chunk(&mut self, bytes: &[u8]) -> Vec<crate::speech::FromPort> {
        let Some(samples) = self.format.decode(bytes) else {
            return Vec::new();
        };
        let first = self.samples.is_empty();
        self.samples.extend_from_slice(&samples);
        let heard = self.listener.push(&samples);
        let cues = match self.marks {
            Some(_) => Vec::new(),
            None => heard
                .into_iter()
                .filter_map(|h| self.cues.push(h))
                .collect(),
        };
        vec![crate::speech::FromPort::Heard {
            cues,
            words: Vec::new(),
            start: first.then_some(self.start.1),
        }]
    }

    /// The stream is over: its audio, and the last it tells the engine.
    fn end(mut self) -> (synth::clip::Clip, Vec<crate::speech::FromPort>) {
        use crate::speech::FromPort;
        let heard = self.listener.finish();
        let cues: Vec<_> = match self.marks {
            Some(_) => Vec::new(),
            None => heard
                .into_iter()
                .filter_map(|h| self.cues.push(h))
                .collect(),
        };
        let clip = synth::clip::Clip {
            rate: self.format.rate,
            samples: self.samples,
        };
        let end_ms = clip.duration_ms();
        let told = vec![
            FromPort::Heard {
                cues,
                words: Vec::new(),
                start: None,
            },
            FromPort::AudioEnded { end_ms, cut: None },
        ];
        (clip, told)
    }
}
