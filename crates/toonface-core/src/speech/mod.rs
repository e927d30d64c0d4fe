//! Speech (section 4.2): `$` records are spoken by a synthesizer (a
//! DECtalk on a serial port, or espeak-ng) while the mouth moves in step.
//!
//! | module | owns |
//! | --- | --- |
//! | [`syllables`] | words, numbers, abbreviations, syllables (CMU dictionary + rules) |
//! | [`mouth`] | the face's mouth as speech sees it (which end of each motor is open, round), a mouth move |
//! | [`viseme`] | phonemes to visemes (A to H) and their mouth shapes, for phoneme synthesizers (espeak-ng) |
//! | [`plan`] | text to timed mouth motion from the speaking rate, or from phonemes |
//! | [`dectalk`] | the unit's bytes: set-up, text with index marks, replies |
//! | [`unit`](mod@unit) | the unit's latency and rate, learned; when each mouth move is due |
//! | `utterance` | one utterance being said: where the synthesizer is in it, what is due |
//! | [`audio`] | audio voices: a clip's or a stream's utterance, heard or timed by its marks |
//! | [`listen`] | the mouth heard from any voice's audio, live; a transcript aligned to a recording (`listen::align`) |
//! | [`marks`] | a TTS service's own timings (Amazon Polly's speech marks) |
//! | `port` | what goes to a voice's thread ([`ToPort`]) and comes back ([`FromPort`]) |
//!
//! All of it is pure: no port, no thread. [`Speaker`] runs in the engine's
//! step: it turns each utterance into a plan, hands back the mouth moves
//! that fall due (typed as [`Motor`]s, for the engine to schedule) and the
//! messages for the unit ([`ToPort`]); the unit's answers come back as
//! [`FromPort`]. When the unit reports reaching the index mark before a
//! word, the rest of the plan shifts to where the unit really is. With no
//! replies (or no unit: `--speech none`) the estimate stands. The port
//! itself is `app::synth::dectalk`.

pub mod audio;
pub mod dectalk;
pub mod listen;
pub mod marks;
pub mod mouth;
pub mod plan;
mod port;
pub mod report;
pub mod syllables;
pub mod unit;
mod utterance;
pub mod viseme;
pub mod voice;

use std::collections::VecDeque;
use std::time::Instant;

use crate::face::{Face, Motor};
use crate::protocol::json::{self, SpeechStatus};
use dectalk::Reply;
use plan::Mouth;
pub use port::{FromPort, ToPort, from_newest_interrupt};
use utterance::Utterance;
pub use voice::Voice;

/// How speech is produced.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeechOptions {
    /// The synthesizer, as `? state` names it (`dectalk /dev/ttyUSB0`);
    /// None: no synthesizer (the mouth still moves).
    pub synthesizer: Option<String>,
    pub voice: char,
    pub rate_wpm: u32,
    /// Let client text carry DECtalk `[:` in-line commands.
    pub allow_inline: bool,
    /// The synthesizer takes text and answers with the phonemes it says
    /// ([`ToPort::Say`], [`FromPort::Timeline`]): espeak-ng. Otherwise it
    /// takes DECtalk bytes.
    pub phonemes: bool,
    /// The loop time: the shortest a viseme shows.
    pub frame_ms: f64,
    /// How long before a DECtalk's voice is predicted to reach a word the
    /// mouth starts shaping it (ms).
    pub lead_ms: f64,
    /// The operator named a clips folder: `&` records may play clips.
    pub clips: bool,
}

impl Default for SpeechOptions {
    fn default() -> SpeechOptions {
        SpeechOptions {
            synthesizer: None,
            voice: 'p',
            rate_wpm: 180,
            allow_inline: false,
            phonemes: false,
            frame_ms: 1000.0 / 60.0,
            lead_ms: 40.0,
            clips: false,
        }
    }
}

/// A mouth motor command that has fallen due, for the speech layer: an
/// offset from wherever the client has put the motor (0: no change).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Move {
    pub motor: Motor,
    pub offset: f32,
    pub duration_ms: f64,
    /// A syllable's opening, which must show for at least one frame.
    pub opens: bool,
}

/// Something clients may want to hear about.
#[derive(Debug, Clone, PartialEq)]
pub enum SpeechEvent {
    Started(String),
    Word(u32, String),
    Ended(String),
    /// The utterance stopped before its end, for this reason (its words
    /// not reached are never told).
    Cut(String),
    /// The utterance was stopped before its end by a newer one or a stop
    /// (told only to what follows its words, such as BML: the line
    /// protocol's `SPEECH end` follows).
    Stopped(String),
    /// The voice has rendered the utterance: its words start these ms
    /// into its sound, which lasts `total_ms` from the time told (told
    /// only to what plans on it, such as BML).
    Timed {
        words_ms: Vec<f64>,
        total_ms: f64,
    },
}

/// What an utterance says: text for the synthesizer, or audio.
#[derive(Debug, Clone, PartialEq)]
enum Said {
    Text(String),
    Audio(audio::Source, Option<String>),
}

/// A [`SpeechEvent`], which utterance it belongs to (see
/// [`Speaker::utterance`]) and when it happened: for a word, when the
/// synthesizer reached it (its index reply's arrival, or where its
/// timeline or the estimate puts it), which may be a little before the
/// loop that tells it.
#[derive(Debug, Clone, PartialEq)]
pub struct Told {
    pub utterance: u64,
    pub at: Instant,
    pub event: SpeechEvent,
}

/// How long the mouth waits for a phoneme synthesizer's timeline before
/// it follows the estimate.
pub const TIMELINE_WAIT_MS: f64 = 1000.0;

/// How many `$+` utterances may wait behind the one being said.
pub const QUEUE: usize = 16;

/// `$+` with [`QUEUE`] utterances already waiting.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("speech queue full: {QUEUE} utterances are waiting; try again when one has been said")]
pub struct QueueFull;

/// Once the unit has answered a mark, a word's mouth motion waits for its
/// own mark, but no longer than this past its estimated start.
pub const HOLD_MS: f64 = 1000.0;

/// With no index reply this long after Ctrl-K reached the unit (or after
/// it was sent, when that is not reported), an utterance follows the
/// estimate: longer than any DECtalk takes to start.
pub const FIRST_MARK_WAIT_MS: f64 = 600.0;

/// How fast the mouth closes when the unit reaches the ending mark (ms).
pub const CLOSE_MS: f64 = 50.0;

/// The speech timeline of the engine (see the module docs).
#[derive(Debug)]
pub struct Speaker {
    options: SpeechOptions,
    mouth: Mouth,
    connected: bool,
    /// The unit holds its input off (see [`FromPort::Stalled`]).
    stalled: bool,
    current: Option<Utterance>,
    queue: VecDeque<Said>,
    events: Vec<Told>,
    /// Utterances started so far (the current one's number).
    utterances: u64,
    /// The latest time the speaker was given.
    now: Option<Instant>,
    to_port: Vec<ToPort>,
    warned_no_replies: bool,
    last_text: Option<String>,
    /// The unit on the port, as learned on this connection.
    unit: unit::Unit,
    /// How much longer a voice that renders its own timeline (espeak-ng)
    /// takes than the estimate, learned from what it rendered (a running
    /// mean of their ratio); 1 until it has rendered anything.
    pace: f64,
    /// A stop cut the mouth's moves short: it closes to rest next tick.
    close: bool,
}

impl Speaker {
    pub fn new(face: &Face, options: SpeechOptions) -> Speaker {
        syllables::warm_up();
        Speaker {
            mouth: Mouth::of(face),
            options,
            connected: false,
            stalled: false,
            current: None,
            queue: VecDeque::new(),
            events: Vec::new(),
            utterances: 0,
            now: None,
            to_port: Vec::new(),
            warned_no_replies: false,
            last_text: None,
            unit: unit::Unit::default(),
            pace: 1.0,
            close: false,
        }
    }

    /// Speaks `text`: at once, interrupting what is being said, or after it
    /// when `queue` is set.
    /// Refuses a queued utterance when [`QUEUE`] are already waiting.
    pub fn say(&mut self, text: &str, queue: bool, now: Instant) -> Result<(), QueueFull> {
        if queue && self.current.is_some() {
            if self.queue.len() >= QUEUE {
                return Err(QueueFull);
            }
            self.queue.push_back(Said::Text(text.to_string()));
            return Ok(());
        }
        // Ctrl-C only when something is being said: a fresh utterance goes
        // straight out.
        let speaking = self.current.is_some();
        self.now = Some(now);
        if let Some(old) = self.current.take() {
            if old.audio.is_some() {
                // The audio voice is not the one that will say the text.
                self.to_port.push(ToPort::Stop);
            }
            self.tell(now, SpeechEvent::Stopped("another speech cut in".into()));
            self.tell(now, SpeechEvent::Ended(old.plan.text));
        }
        self.queue.clear();
        self.start(text, now, speaking);
        Ok(())
    }

    fn start(&mut self, text: &str, now: Instant, interrupt: bool) {
        let clean = dectalk::sanitize(text, self.options.allow_inline);
        let mut plan = plan::plan(&clean, self.options.rate_wpm, &self.mouth);
        if !self.options.phonemes {
            // Timed by the rate (and the unit's index marks): the words'
            // phonemes, from the dictionary, as visemes.
            plan.mouth = plan::visemes(&plan, &self.mouth, self.options.frame_ms).moves;
        }
        if self.options.phonemes {
            self.to_port.push(ToPort::Say {
                text: text.to_string(),
                interrupt,
            });
        } else if self.options.synthesizer.is_some() {
            // A mark before each word, and one after the last: the unit
            // says when the voice has finished.
            let mut offsets: Vec<usize> = plan.words.iter().map(|w| w.at).collect();
            // Right after the last word, before its full stop's pause.
            if let Some(w) = plan.words.last() {
                offsets.push((w.at + w.text.len()).min(clean.len()));
            }
            self.to_port.push(ToPort::Speak {
                bytes: dectalk::utterance(&clean, &offsets),
                interrupt,
            });
        } else {
            log::info!("speech (no synthesizer): {text:?}");
        }
        self.utterances += 1;
        self.tell(now, SpeechEvent::Started(text.to_string()));
        self.last_text = Some(text.to_string());
        let dectalk = self.options.synthesizer.is_some() && !self.options.phonemes;
        let by_marks =
            dectalk && self.connected && self.unit.answers != Some(false) && !plan.words.is_empty();
        let ending_mark = if dectalk && !plan.words.is_empty() {
            plan.words.len() as u32 + 1
        } else {
            0
        };
        self.current = Some(Utterance {
            by_marks,
            ending_mark,
            waiting: self.options.phonemes,
            phonemes: false,
            ..Utterance::new(plan, now, interrupt)
        });
    }

    /// The synthesizer's timeline for the utterance being said: the mouth
    /// follows its visemes from the voice's start.
    fn timeline(
        &mut self,
        phonemes: &[viseme::Phoneme],
        words: &[f64],
        duration_ms: f64,
        at: Instant,
    ) {
        let Some(u) = self.current.as_mut().filter(|u| u.waiting) else {
            return;
        };
        let frame_ms = self.options.frame_ms.max(1.0);
        if u.plan.total_ms > 0.0 && duration_ms > 0.0 {
            let ratio = (duration_ms / u.plan.total_ms).clamp(0.25, 4.0);
            self.pace += (ratio - self.pace) * 0.5;
        }
        let cues = viseme::cues(phonemes, duration_ms, viseme::espeak, frame_ms);
        u.plan.mouth = viseme::mouth_moves(&cues, &self.mouth, |_| 0);
        for (w, start) in u.plan.words.iter_mut().zip(words) {
            w.start_ms = *start;
        }
        u.plan.total_ms = duration_ms;
        u.started = at;
        u.shift_ms = 0.0;
        u.next_move = 0;
        u.waiting = false;
        u.phonemes = true;
        let timed = SpeechEvent::Timed {
            words_ms: words.to_vec(),
            total_ms: duration_ms,
        };
        self.tell(at, timed);
    }

    /// Stops speaking (and the mouth returns to rest with the next move).
    pub fn stop(&mut self) {
        let audio = self.current.as_ref().is_some_and(|u| u.audio.is_some());
        if self.options.synthesizer.is_some() || audio {
            self.to_port.push(ToPort::Stop);
        }
        if let Some(u) = self.current.take()
            && let Some(now) = self.now
        {
            self.close = true;
            self.tell(now, SpeechEvent::Stopped("stopped".into()));
            self.tell(now, SpeechEvent::Ended(u.plan.text));
        }
        self.queue.clear();
    }

    /// Records an event of the current utterance.
    fn tell(&mut self, at: Instant, event: SpeechEvent) {
        self.events.push(Told {
            utterance: self.utterances,
            at,
            event,
        });
    }

    /// Tells `words` reached at `at`.
    fn tell_words(&mut self, at: Instant, words: Vec<(u32, String)>) {
        for (n, w) in words {
            self.tell(at, SpeechEvent::Word(n, w));
        }
    }

    /// The number of the utterance being said (or the last one): each
    /// [`Speaker::say`] that starts speaking makes a new one.
    pub fn utterance(&self) -> u64 {
        self.utterances
    }

    /// The words of `text` (as they would be said now: start times from
    /// the estimate, in ms, at the pace a voice that times itself has
    /// shown) and its estimated length.
    pub fn preview(&self, text: &str) -> (Vec<f64>, f64) {
        let clean = dectalk::sanitize(text, self.options.allow_inline);
        let plan = plan::plan(&clean, self.options.rate_wpm, &self.mouth);
        // A voice that times itself: at the pace it has shown.
        let pace = if self.options.phonemes {
            self.pace
        } else {
            1.0
        };
        (
            plan.words.iter().map(|w| w.start_ms * pace).collect(),
            plan.total_ms * pace,
        )
    }

    /// The set-up bytes to send each time the port opens.
    pub fn port_init(&self) -> Vec<u8> {
        dectalk::init(self.options.voice, self.options.rate_wpm)
    }

    /// One message from the synthesizer.
    pub fn from_port(&mut self, m: FromPort) {
        match m {
            FromPort::Connected => {
                // Maybe another unit: learn it afresh.
                self.connected = true;
                self.unit = unit::Unit::default();
            }
            FromPort::Lost(_) => {
                self.connected = false;
                self.stalled = false;
            }
            FromPort::Stalled => {
                // The port dropped what was waiting: the queue would be
                // said by no one.
                self.stalled = true;
                self.queue.clear();
            }
            FromPort::Flowing => self.stalled = false,
            FromPort::Timeline {
                phonemes,
                words,
                duration_ms,
                at,
            } => self.timeline(&phonemes, &words, duration_ms, at),
            FromPort::Heard { cues, words, start } => self.heard(&cues, words, start),
            FromPort::AudioEnded { end_ms, cut } => self.audio_ended(end_ms, cut),
            FromPort::AudioWarn(_) => {}
            FromPort::Played { ms, at } => {
                if let Some(u) = self.current.as_mut().filter(|u| u.phonemes) {
                    let since = at.saturating_duration_since(u.started).as_secs_f64() * 1000.0;
                    u.shift_ms = since - ms;
                }
            }
            FromPort::Reply(Reply::Index(n), at) => self.index_reached(n, at),
            FromPort::Sent(at) => {
                if let Some(u) = self.current.as_mut().filter(|u| !u.sent && !u.replied) {
                    // Time from when the unit got it, not when it was asked.
                    u.started = at;
                    u.sent = true;
                }
            }
            FromPort::Reply(..) => {}
        }
    }

    /// The unit is starting word `n` (or has ended: the ending mark) at
    /// `at`: the rest of the plan follows it.
    fn index_reached(&mut self, n: u32, at: Instant) {
        let Some(u) = self.current.as_mut() else {
            return;
        };
        let elapsed = at.saturating_duration_since(u.started).as_secs_f64() * 1000.0;
        let plan_ms = match u.plan.words.get((n as usize).wrapping_sub(1)) {
            Some(w) => w.start_ms,
            None if n == u.ending_mark => u.plan.words.last().map_or(0.0, |w| w.end_ms),
            None => return,
        };
        u.replied = true;
        if u.by_marks {
            if u.marks.newest() + 1 == n
                && let Some(predicted) = unit::predicted_ms(plan_ms, &u.marks, &self.unit)
            {
                self.unit.learn_miss(elapsed - predicted);
            }
            u.marks.reached(n, plan_ms, elapsed);
            if n == 1 && !u.interrupted {
                self.unit.learn_latency(elapsed);
            }
            let told = if n == u.ending_mark {
                u.ended = true;
                u.remaining_words()
            } else {
                u.words_through(n)
            };
            self.tell_words(at, told);
            return;
        }
        if n == u.ending_mark {
            return;
        }
        u.shift_ms = elapsed - plan_ms;
        u.last_mark = u.last_mark.max(n);
        // Skip moves of words already passed.
        while u
            .plan
            .mouth
            .get(u.next_move)
            .is_some_and(|m| m.word != 0 && m.word < n)
        {
            u.next_move += 1;
        }
    }

    /// Once per loop: appends to `due` the mouth moves that fall due by
    /// `now`, finishes utterances and starts queued ones.
    pub fn tick(&mut self, now: Instant, due: &mut Vec<Move>) {
        self.now = Some(now);
        if std::mem::take(&mut self.close) && self.current.is_none() {
            // Stopped mid-word: the mouth goes back to rest, as an
            // utterance's last move would have taken it.
            for motor in [Motor::Mb, Motor::Mrh, Motor::Mlh, Motor::Mrv, Motor::Mlv] {
                due.push(Move {
                    motor,
                    offset: 0.0,
                    duration_ms: CLOSE_MS,
                    opens: false,
                });
            }
        }
        let Some(u) = self.current.as_mut() else {
            return;
        };
        let since = now.saturating_duration_since(u.started).as_secs_f64() * 1000.0;
        if u.by_marks && !u.replied && since >= FIRST_MARK_WAIT_MS {
            // No reply in time: the estimate, from where the unit was
            // expected to start.
            u.by_marks = false;
            u.shift_ms = self.unit.latency_ms.unwrap_or(since).min(since);
        }
        if u.by_marks && !u.sent && !u.replied {
            // Nothing is timed before the unit has the text.
            return;
        }
        if u.by_marks {
            let lead = self.options.lead_ms;
            u.issue_by_marks(since, &self.unit, lead, &self.mouth, due);
            if u.done_by_marks(since, &self.unit) {
                self.finish(now);
            }
            return;
        }
        if u.waiting && u.audio.is_some() {
            if since < audio::IDLE_STREAM_MS + TIMELINE_WAIT_MS {
                return;
            }
            // The audio voice never answered (there is none): over.
            u.waiting = false;
            u.shift_ms = since;
            u.plan.total_ms = 0.0;
            u.cut = Some("not said: no audio voice answered".into());
        }
        if u.waiting {
            if since < TIMELINE_WAIT_MS {
                return;
            }
            // No timeline came: the estimate, from now.
            u.waiting = false;
            u.shift_ms = since;
        }
        let elapsed = since - u.shift_ms;
        let hold_word = u.issue_due(elapsed, &self.mouth, due);
        let told: Vec<(Instant, u32, String)> = u
            .spoken_words(elapsed, hold_word)
            .into_iter()
            .map(|(n, w)| {
                // Where the timeline (or the estimate) has the word.
                let ms = u.word_start(n).unwrap_or(elapsed) + u.shift_ms;
                let at = u.started + std::time::Duration::from_secs_f64(ms.max(0.0) / 1000.0);
                (at.min(now), n, w)
            })
            .collect();
        let finished =
            hold_word.is_none() && u.next_move >= u.plan.mouth.len() && elapsed >= u.plan.total_ms;
        for (at, n, w) in told {
            self.tell(at, SpeechEvent::Word(n, w));
        }
        if finished {
            self.finish(now);
        }
    }

    /// The current utterance is over: say so, and start the next one.
    fn finish(&mut self, now: Instant) {
        let Some(mut u) = self.current.take() else {
            return;
        };
        if let Some(why) = u.cut.take() {
            // Cut short: the words it did not reach were never said.
            self.tell(now, SpeechEvent::Cut(why));
        } else {
            // Said to its end: every word is told, the last one too.
            let told = u.remaining_words();
            self.tell_words(now, told);
        }
        if u.by_marks
            && let Some(scale) = u.marks.scale()
        {
            self.unit.learn_scale(scale);
        }
        if self.options.synthesizer.is_some() && !self.options.phonemes && !u.plan.words.is_empty()
        {
            self.unit.answers = Some(u.replied || self.unit.answers == Some(true));
        }
        if self.options.synthesizer.is_some()
            && !self.options.phonemes
            && self.connected
            && !u.replied
            && !u.plan.words.is_empty()
            && !self.warned_no_replies
        {
            log::warn!(
                "speech: the synthesizer sent no index replies; the mouth follows the estimated timing"
            );
            self.warned_no_replies = true;
        }
        self.tell(now, SpeechEvent::Ended(u.plan.text));
        if let Some(next) = self.queue.pop_front() {
            self.start_said(next, now, false);
        }
    }

    /// What to send to the synthesizer since the last call.
    pub fn take_port_messages(&mut self) -> Vec<ToPort> {
        std::mem::take(&mut self.to_port)
    }

    pub fn take_events(&mut self) -> Vec<Told> {
        std::mem::take(&mut self.events)
    }

    pub fn speaking(&self) -> bool {
        self.current.is_some()
    }

    /// For `? state`.
    pub fn status(&self) -> SpeechStatus {
        let synthesizer = match (&self.options.synthesizer, self.connected) {
            (None, _) => "none".to_string(),
            (Some(name), true) if self.stalled => {
                format!("{name} (holding its input off: XOFF or CTS; text dropped)")
            }
            (Some(name), true) => format!("{name} (connected)"),
            (Some(name), false) => format!("{name} (not connected)"),
        };
        let word = self.current.as_ref().and_then(|u| {
            u.plan
                .words
                .iter()
                .find(|w| w.index == u.word)
                .map(|w| w.text.clone())
        });
        SpeechStatus {
            speaking: self.current.is_some(),
            stalled: self.stalled,
            text: self
                .current
                .as_ref()
                .map(|u| u.plan.text.as_str())
                .or(self.last_text.as_deref())
                .map(json::shown),
            word: word.as_deref().map(json::shown),
            queued: self.queue.len(),
            synthesizer,
            unit_latency_ms: self.unit.latency_ms.map(|v| (v * 10.0).round() / 10.0),
            unit_syllables_per_second: self
                .unit
                .syllables_per_second(plan::syllables_per_second(self.options.rate_wpm))
                .map(|v| (v * 100.0).round() / 100.0),
            mouth_word: self.current.as_ref().map(|u| u.mouth_word),
            audio: self
                .current
                .as_ref()
                .and_then(|u| u.audio.as_ref())
                .map(|a| a.to_string()),
            timing: match &self.current {
                Some(u) if u.audio.is_some() => "audio",
                Some(u) if u.phonemes => "phonemes",
                Some(u) if u.replied => "index marks",
                Some(_) => "estimate",
                None => "idle",
            }
            .to_string(),
        }
    }
}

#[cfg(test)]
mod tests;
