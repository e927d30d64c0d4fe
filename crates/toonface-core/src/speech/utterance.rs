//! One utterance being said: its plan, where the synthesizer is in it (by
//! index marks, phonemes or the estimate), and the mouth moves that are due.

use std::time::Instant;

use super::plan::{Mouth, MouthMove, Plan};
use super::{CLOSE_MS, HOLD_MS, Move, unit};

/// What the speaker knows of the utterance being said.
#[derive(Debug)]
pub(super) struct Utterance {
    pub(super) plan: Plan,
    pub(super) started: Instant,
    /// How far (ms) the unit is behind (+) or ahead (−) of the plan.
    pub(super) shift_ms: f64,
    pub(super) next_move: usize,
    pub(super) word: u32,
    pub(super) replied: bool,
    /// The last index mark the unit reported.
    pub(super) last_mark: u32,
    /// Waiting for the synthesizer's timeline (phoneme synthesizers).
    pub(super) waiting: bool,
    /// Timed by the synthesizer's phonemes.
    pub(super) phonemes: bool,
    /// Timed by a DECtalk's index marks and what was learned of the unit
    /// ([`unit::due_ms`]); otherwise by the estimate (shifted by marks).
    pub(super) by_marks: bool,
    pub(super) marks: unit::Marks,
    /// The mark after the last word (0: none).
    pub(super) ending_mark: u32,
    /// The unit reached the ending mark: the mouth closes now.
    pub(super) ended: bool,
    /// It cut another utterance off (so its start latency includes the
    /// unit's stopping, and is not learned).
    pub(super) interrupted: bool,
    /// The word of the latest mouth move issued.
    pub(super) mouth_word: u32,
    /// Its Ctrl-K is known to have reached the unit ([`FromPort::Sent`]).
    pub(super) sent: bool,
    /// An audio voice's utterance: where its sound comes from.
    pub(super) audio: Option<crate::protocol::audio::Source>,
    /// The words whose starts the voice's timings gave so far.
    pub(super) timed_words: u32,
    /// Why it stopped before its end, once it has.
    pub(super) cut: Option<String>,
}

impl Utterance {
    /// `plan`, started at `now`, timed by the estimate until told better.
    pub(super) fn new(plan: Plan, now: Instant, interrupted: bool) -> Utterance {
        Utterance {
            plan,
            started: now,
            shift_ms: 0.0,
            next_move: 0,
            word: 0,
            replied: false,
            last_mark: 0,
            waiting: false,
            phonemes: false,
            by_marks: false,
            marks: unit::Marks::default(),
            ending_mark: 0,
            ended: false,
            interrupted,
            mouth_word: 0,
            sent: false,
            audio: None,
            timed_words: 0,
            cut: None,
        }
    }

    /// The move `i` as [`unit::due_ms`] sees it.
    pub(super) fn planned(&self, i: usize) -> Option<unit::Planned> {
        let m = self.plan.mouth.get(i)?;
        let end = self.plan.words.last().map_or(0.0, |w| w.end_ms);
        let (mark, mark_ms) = match self.plan.words.get((m.word as usize).wrapping_sub(1)) {
            Some(w) => (m.word, w.start_ms),
            None if m.at_ms >= end && self.ending_mark != 0 => (self.ending_mark, end),
            None => (0, 0.0),
        };
        Some(unit::Planned {
            plan_ms: m.at_ms,
            mark,
            mark_ms,
        })
    }

    /// Issues the moves due by `since` (ms after Ctrl-K) by the marks and
    /// the unit; once the unit has ended, all that is left, quickly.
    pub(super) fn issue_by_marks(
        &mut self,
        since: f64,
        unit: &unit::Unit,
        lead_ms: f64,
        mouth: &Mouth,
        due: &mut Vec<Move>,
    ) {
        while let Some(p) = self.planned(self.next_move) {
            let m = self.plan.mouth[self.next_move];
            // A move whose mark never comes goes by the estimate, late.
            let ready = self.ended
                || unit::due_ms(p, &self.marks, unit, lead_ms).is_some_and(|d| d <= since)
                || since >= self.estimated_ms(p.plan_ms, unit) + HOLD_MS;
            if !ready {
                break;
            }
            let duration_ms = if self.ended {
                m.duration_ms.min(CLOSE_MS)
            } else {
                m.duration_ms
            };
            due.push(Move {
                motor: m.motor,
                offset: m.target - mouth.rest_of(m.motor),
                duration_ms,
                opens: m.opens,
            });
            self.mouth_word = self.mouth_word.max(m.word);
            self.next_move += 1;
        }
    }

    /// Whether an utterance timed by marks is over: every move issued, and
    /// the unit has ended (or was due to long ago).
    pub(super) fn done_by_marks(&self, since: f64, unit: &unit::Unit) -> bool {
        if self.next_move < self.plan.mouth.len() {
            return false;
        }
        self.ended
            || self.ending_mark == 0
            || since >= self.estimated_ms(self.plan.total_ms, unit) + HOLD_MS
    }

    /// When the unit is expected at plan time `plan_ms` (ms after Ctrl-K),
    /// from what is known of it alone.
    pub(super) fn estimated_ms(&self, plan_ms: f64, unit: &unit::Unit) -> f64 {
        let scale = unit::scale(&self.marks, unit).unwrap_or(1.0);
        unit.latency_ms.unwrap_or(0.0) + plan_ms * scale
    }

    /// Closed loop: once marks arrive, a word waits for its own mark
    /// (within [`HOLD_MS`]), so the mouth never runs ahead of the voice.
    pub(super) fn held(&self, word: u32, at_ms: f64, elapsed: f64) -> bool {
        self.replied && word > self.last_mark && elapsed < at_ms + HOLD_MS
    }

    pub(super) fn word_start(&self, word: u32) -> Option<f64> {
        self.plan
            .words
            .get((word as usize).wrapping_sub(1))
            .map(|w| w.start_ms)
    }

    /// Issues the moves due by `elapsed`; returns the word that holds the
    /// rest back, if one does.
    pub(super) fn issue_due(
        &mut self,
        elapsed: f64,
        mouth: &Mouth,
        due: &mut Vec<Move>,
    ) -> Option<u32> {
        while let Some(&MouthMove {
            at_ms,
            motor,
            target,
            duration_ms,
            word,
            opens,
        }) = self.plan.mouth.get(self.next_move)
        {
            if at_ms > elapsed {
                break;
            }
            if let Some(start) = self.word_start(word)
                && self.held(word, start, elapsed)
            {
                return Some(word);
            }
            due.push(Move {
                motor,
                offset: target - mouth.rest_of(motor),
                duration_ms,
                opens,
            });
            self.next_move += 1;
        }
        None
    }

    /// The word being spoken at `elapsed`, when it is a new one.
    pub(super) fn spoken_words(
        &mut self,
        elapsed: f64,
        hold_word: Option<u32>,
    ) -> Vec<(u32, String)> {
        let latest = self.plan.words.iter().rev().find(|w| {
            w.start_ms <= elapsed
                && hold_word.is_none_or(|h| w.index < h)
                && !self.held(w.index, w.start_ms, elapsed)
        });
        match latest {
            Some(w) => self.words_through(w.index),
            None => Vec::new(),
        }
    }

    /// The words after the last one told, through word `n`, in order (two
    /// words that start in one loop are both told); the last told is `n`.
    pub(super) fn words_through(&mut self, n: u32) -> Vec<(u32, String)> {
        let told = self.word;
        let words: Vec<(u32, String)> = self
            .plan
            .words
            .iter()
            .filter(|w| w.index > told && w.index <= n)
            .map(|w| (w.index, w.text.clone()))
            .collect();
        self.word = self.word.max(n);
        words
    }

    /// Every word not told yet (the utterance was said to its end).
    pub(super) fn remaining_words(&mut self) -> Vec<(u32, String)> {
        let last = self.plan.words.iter().map(|w| w.index).max().unwrap_or(0);
        self.words_through(last)
    }
}
