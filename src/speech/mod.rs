//! Speech (section 4.2): `$` records are spoken by a DECtalk on a serial
//! port while the mouth moves in step.
//!
//! | module | owns |
//! | --- | --- |
//! | [`syllables`] | words, numbers, abbreviations, syllables (CMU dictionary + rules) (pure) |
//! | [`plan`] | text to timed mouth motion from the speaking rate (pure) |
//! | [`dectalk`] | the unit's bytes: set-up, text with index marks, replies (pure) |
//! | [`serial`] | the port, on its own thread |
//!
//! [`SpeechEngine`] runs in the main loop: it turns each utterance into a
//! plan, feeds the plan's mouth moves to the scheduler when they fall due,
//! and, when the unit reports reaching the index mark before a word, shifts
//! the rest of the plan to where the unit really is. With no replies (or no
//! unit: `--speech none`) the estimate stands.

pub mod dectalk;
pub mod plan;
pub mod serial;
pub mod syllables;

use std::collections::VecDeque;
use std::time::Instant;

use serde_json::json;

use crate::animator::scheduler::Scheduler;
use crate::face::{Face, Motor};
use dectalk::Reply;
use plan::{Mouth, Plan};
use serial::{FromPort, SerialConfig, SerialLink, ToPort};

/// How speech is produced.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeechOptions {
    /// None: no synthesizer (the mouth still moves).
    pub serial: Option<SerialConfig>,
    pub voice: char,
    pub rate_wpm: u32,
    /// Let client text carry DECtalk `[:` in-line commands.
    pub allow_inline: bool,
}

impl Default for SpeechOptions {
    fn default() -> SpeechOptions {
        SpeechOptions {
            serial: None,
            voice: 'p',
            rate_wpm: 180,
            allow_inline: false,
        }
    }
}

/// Something clients may want to hear about.
#[derive(Debug, Clone, PartialEq)]
pub enum SpeechEvent {
    Started(String),
    Word(u32, String),
    Ended(String),
}

#[derive(Debug)]
struct Utterance {
    plan: Plan,
    started: Instant,
    /// How far (ms) the unit is behind (+) or ahead (−) of the plan.
    shift_ms: f64,
    next_move: usize,
    word: u32,
    replied: bool,
    /// The last index mark the unit reported.
    last_mark: u32,
}

/// Once the unit has answered a mark, a word's mouth motion waits for its
/// own mark, but no longer than this past its estimated start.
pub const HOLD_MS: f64 = 1000.0;

#[derive(Debug)]
pub struct SpeechEngine {
    options: SpeechOptions,
    mouth: Mouth,
    link: Option<SerialLink>,
    connected: bool,
    current: Option<Utterance>,
    queue: VecDeque<String>,
    events: Vec<SpeechEvent>,
    warned_no_replies: bool,
    last_text: Option<String>,
}

impl SpeechEngine {
    pub fn new(face: &Face, options: SpeechOptions) -> SpeechEngine {
        syllables::warm_up();
        let link = options
            .serial
            .clone()
            .map(|c| SerialLink::spawn(c, dectalk::init(options.voice, options.rate_wpm)));
        SpeechEngine {
            mouth: Mouth::of(face),
            options,
            link,
            connected: false,
            current: None,
            queue: VecDeque::new(),
            events: Vec::new(),
            warned_no_replies: false,
            last_text: None,
        }
    }

    /// Speaks `text`: at once, interrupting what is being said, or after it
    /// when `queue` is set.
    pub fn say(&mut self, text: &str, queue: bool, now: Instant) {
        if queue && self.current.is_some() {
            self.queue.push_back(text.to_string());
            return;
        }
        // Ctrl-C only when something is being said: a fresh utterance goes
        // straight out.
        let speaking = self.current.is_some();
        if let Some(old) = self.current.take() {
            self.events.push(SpeechEvent::Ended(old.plan.text));
        }
        self.queue.clear();
        self.start(text, now, speaking);
    }

    fn start(&mut self, text: &str, now: Instant, interrupt: bool) {
        let clean = dectalk::sanitize(text, self.options.allow_inline);
        let plan = plan::plan(&clean, self.options.rate_wpm, &self.mouth);
        if let Some(link) = &self.link {
            let offsets: Vec<usize> = plan.words.iter().map(|w| w.at).collect();
            link.send(ToPort::Speak {
                bytes: dectalk::utterance(&clean, &offsets),
                interrupt,
            });
        } else {
            log::info!("speech (no synthesizer): {text:?}");
        }
        self.events.push(SpeechEvent::Started(text.to_string()));
        self.last_text = Some(text.to_string());
        self.current = Some(Utterance {
            plan,
            started: now,
            shift_ms: 0.0,
            next_move: 0,
            word: 0,
            replied: false,
            last_mark: 0,
        });
    }

    /// Stops speaking (and the mouth returns to rest with the next move).
    pub fn stop(&mut self) {
        if let Some(link) = &self.link {
            link.send(ToPort::Stop);
        }
        if let Some(u) = self.current.take() {
            self.events.push(SpeechEvent::Ended(u.plan.text));
        }
        self.queue.clear();
    }

    /// Once per loop: reads the unit's replies, issues due mouth moves to
    /// the scheduler, finishes utterances and starts queued ones.
    pub fn tick(&mut self, now: Instant, scheduler: &mut Scheduler) {
        let mut replies = Vec::new();
        if let Some(link) = &self.link {
            while let Ok(m) = link.rx.try_recv() {
                match m {
                    FromPort::Connected => self.connected = true,
                    FromPort::Lost(_) => self.connected = false,
                    FromPort::Reply(r, at) => replies.push((r, at)),
                }
            }
        }
        for (r, at) in replies {
            if let (Reply::Index(n), Some(u)) = (r, self.current.as_mut())
                && let Some(w) = u.plan.words.get((n as usize).wrapping_sub(1))
            {
                // The unit is starting word n now: shift the rest of the plan.
                let elapsed = at.saturating_duration_since(u.started).as_secs_f64() * 1000.0;
                u.shift_ms = elapsed - w.start_ms;
                u.replied = true;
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
        }
        let Some(u) = self.current.as_mut() else {
            return;
        };
        let elapsed = now.saturating_duration_since(u.started).as_secs_f64() * 1000.0 - u.shift_ms;
        // Closed loop: once marks arrive, a word waits for its own mark
        // (within HOLD_MS), so the mouth never runs ahead of the voice.
        let held = |word: u32, at: f64| u.replied && word > u.last_mark && elapsed < at + HOLD_MS;
        let mut hold_word = None;
        while let Some(m) = u.plan.mouth.get(u.next_move) {
            if m.at_ms > elapsed {
                break;
            }
            let start = u
                .plan
                .words
                .get((m.word as usize).wrapping_sub(1))
                .map(|w| w.start_ms);
            if let Some(start) = start
                && held(m.word, start)
            {
                hold_word = Some(m.word);
                break;
            }
            if let Some(motor) = Motor::from_code(m.motor) {
                scheduler.command(motor, m.target, m.duration_ms);
            }
            u.next_move += 1;
        }
        let spoken = u.plan.words.iter().rev().find(|w| {
            w.start_ms <= elapsed
                && hold_word.is_none_or(|h| w.index < h)
                && !held(w.index, w.start_ms)
        });
        if let Some(w) = spoken
            && w.index != u.word
        {
            u.word = w.index;
            self.events.push(SpeechEvent::Word(w.index, w.text.clone()));
        }
        if hold_word.is_none() && u.next_move >= u.plan.mouth.len() && elapsed >= u.plan.total_ms {
            if self.link.is_some()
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
            let done = self.current.take().map(|u| u.plan.text).unwrap_or_default();
            self.events.push(SpeechEvent::Ended(done));
            if let Some(next) = self.queue.pop_front() {
                self.start(&next, now, false);
            }
        }
    }

    pub fn take_events(&mut self) -> Vec<SpeechEvent> {
        std::mem::take(&mut self.events)
    }

    pub fn speaking(&self) -> bool {
        self.current.is_some()
    }

    /// For `? state`.
    pub fn status(&self) -> serde_json::Value {
        let synthesizer = match (&self.options.serial, self.connected) {
            (None, _) => "none".to_string(),
            (Some(c), true) => format!("dectalk {} (connected)", c.path),
            (Some(c), false) => format!("dectalk {} (not connected)", c.path),
        };
        let word = self.current.as_ref().and_then(|u| {
            u.plan
                .words
                .iter()
                .find(|w| w.index == u.word)
                .map(|w| w.text.clone())
        });
        json!({
            "speaking": self.current.is_some(),
            "text": self.current.as_ref().map(|u| u.plan.text.clone()).or(self.last_text.clone()),
            "word": word,
            "queued": self.queue.len(),
            "synthesizer": synthesizer,
            "timing": match &self.current {
                Some(u) if u.replied => "index marks",
                Some(_) => "estimate",
                None => "idle",
            },
        })
    }
}
