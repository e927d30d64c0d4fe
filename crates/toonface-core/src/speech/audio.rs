//! Audio voices: speech whose sound toonface did not make. A clip (a file
//! from the operator's clips folder, named by a client) or a stream (a
//! client's PCM, sent as it comes from its TTS); the mouth is heard from
//! the audio by [`super::listen`], or given by the voice's own timings
//! ([`super::marks`]). Here: how the speaker starts, hears and ends an
//! audio utterance, and how far a stream may run ahead or stall; the
//! sources, the stream's formats and the clip names that may be asked
//! for are the protocol's.

use std::time::Instant;

pub use crate::protocol::audio::{Format, MAX_CHANNELS, RATES, Sample, Source, clip_name};

use super::utterance::Utterance;
use super::{QUEUE, QueueFull, Said, Speaker, SpeechEvent, ToPort, dectalk, plan, viseme};

/// How far a stream may run ahead of its sound (ms): audio sent faster
/// than real time waits, up to this much; more is refused.
pub const MAX_AHEAD_MS: f64 = 30_000.0;
/// A stream whose audio stops (no chunk, nothing left to play) while the
/// voice is sounding ends here; in silence it waits up to
/// [`IDLE_STREAM_MS`] for more.
pub const IDLE_STREAM_MS: f64 = 5_000.0;

/// The speaker's audio utterances: started, heard, ended.
impl Speaker {
    /// Speaks with audio from `source` (a clip, or a stream), whose words
    /// are `text` when it is known: at once, interrupting, or after what
    /// is being said when `queue` is set.
    pub fn play(
        &mut self,
        source: Source,
        text: Option<String>,
        queue: bool,
        now: Instant,
    ) -> Result<(), QueueFull> {
        if queue && self.current.is_some() {
            if self.queue.len() >= QUEUE {
                return Err(QueueFull);
            }
            self.queue.push_back(Said::Audio(source, text));
            return Ok(());
        }
        let speaking = self.current.is_some();
        self.now = Some(now);
        if let Some(old) = self.current.take() {
            self.tell(now, SpeechEvent::Stopped("another speech cut in".into()));
            self.tell(now, SpeechEvent::Ended(old.plan.text));
        }
        self.queue.clear();
        self.start_audio(source, text, now, speaking);
        Ok(())
    }

    /// Whether clips may be played (a clips folder was named).
    pub fn clips(&self) -> bool {
        self.options.clips
    }

    /// Sends a message of the utterance being said to its voice (a
    /// stream's samples).
    pub fn send(&mut self, m: ToPort) {
        self.to_port.push(m);
    }

    /// The format of the stream being said, if one is.
    pub fn stream(&self) -> Option<Format> {
        match self.current.as_ref()?.audio.as_ref()? {
            Source::Stream(f) => Some(*f),
            Source::Clip(_) => None,
        }
    }

    pub(super) fn start_said(&mut self, said: Said, now: Instant, interrupt: bool) {
        match said {
            Said::Text(t) => self.start(&t, now, interrupt),
            Said::Audio(source, text) => self.start_audio(source, text, now, interrupt),
        }
    }

    pub(super) fn start_audio(
        &mut self,
        source: Source,
        text: Option<String>,
        now: Instant,
        interrupt: bool,
    ) {
        let shown = text.clone().unwrap_or_else(|| source.to_string());
        let mut plan = match &text {
            Some(t) => plan::plan(
                &dectalk::sanitize(t, false),
                self.options.rate_wpm,
                &self.mouth,
            ),
            None => plan::plan("", self.options.rate_wpm, &self.mouth),
        };
        plan.text = shown.clone();
        plan.mouth.clear();
        // Words are told where the voice's timings put them, else at its
        // end: nothing says when they were reached.
        for w in &mut plan.words {
            w.start_ms = f64::INFINITY;
        }
        plan.total_ms = f64::INFINITY;
        self.to_port.push(ToPort::Play {
            source: source.clone(),
            text,
            interrupt,
        });
        // Its start is told when its sound starts (or when it cannot).
        self.utterances += 1;
        self.last_text = Some(shown);
        // Nothing moves before the voice says its audio plays.
        self.current = Some(Utterance {
            audio: Some(source),
            waiting: true,
            phonemes: true,
            ..Utterance::new(plan, now, interrupt)
        });
    }

    /// An audio voice's mouth, as far as heard (see [`FromPort::Heard`]).
    pub(super) fn heard(
        &mut self,
        cues: &[viseme::Cue],
        words: Vec<(f64, String)>,
        start: Option<Instant>,
    ) {
        let Some(u) = self.current.as_mut().filter(|u| u.audio.is_some()) else {
            return;
        };
        let mut started = None;
        if let Some(at) = start
            && u.waiting
        {
            u.started = at;
            u.shift_ms = 0.0;
            u.waiting = false;
            started = Some((at, u.plan.text.clone()));
        }
        for c in cues {
            u.plan.mouth.extend(viseme::cue_moves(c, &self.mouth, 0));
        }
        for (i, (at_ms, text)) in words.into_iter().enumerate() {
            let index = u.timed_words + i as u32 + 1;
            match u.plan.words.get_mut(index as usize - 1) {
                Some(w) => w.start_ms = at_ms,
                None => u
                    .plan
                    .words
                    .push(plan::PlannedWord::heard(index, text, at_ms)),
            }
        }
        u.timed_words = u
            .plan
            .words
            .iter()
            .filter(|w| w.start_ms.is_finite())
            .count() as u32;
        if let Some((at, text)) = started {
            self.tell(at, SpeechEvent::Started(text));
        }
    }

    /// The audio voice's utterance ends `end_ms` into its audio.
    pub(super) fn audio_ended(&mut self, end_ms: f64, cut: Option<String>) {
        let Some(u) = self.current.as_mut().filter(|u| u.audio.is_some()) else {
            return;
        };
        let never_played = u.waiting;
        let text = u.plan.text.clone();
        let close = viseme::Cue {
            at_ms: end_ms,
            end_ms: end_ms + viseme::TRANSITION_MS,
            viseme: viseme::Viseme::X,
        };
        u.plan
            .mouth
            .extend(viseme::cue_moves(&close, &self.mouth, 0));
        u.plan.total_ms = end_ms;
        if u.waiting && cut.is_some() {
            // It never played: it ends now.
            u.waiting = false;
            u.shift_ms = self.now.map_or(0.0, |n| {
                n.saturating_duration_since(u.started).as_secs_f64() * 1000.0
            }) - end_ms;
        }
        if never_played
            && cut.is_some()
            && let Some(now) = self.now
        {
            self.tell(now, SpeechEvent::Started(text));
        }
        let Some(u) = self.current.as_mut() else {
            return;
        };
        u.cut = cut.map(|why| {
            if never_played {
                format!("not said: {why}")
            } else {
                format!("cut short: {why}")
            }
        });
    }
}
