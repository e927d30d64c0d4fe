//! The engine's side of BML: documents to the realizer, its acts onto the
//! layers and the speaker, its feedback to the clients that want it.

use std::time::Instant;

use super::{ClientId, Engine, To};
use crate::bml::{Act, Voice, World};
use crate::face::Motor;
use crate::protocol::bml::Document;
use crate::protocol::reply::Reply;
use crate::scheduler::Ease;
use crate::speech::{Speaker, Told};

/// The speaker's estimate, as the scheduler asks for it.
struct Estimate<'a>(&'a Speaker);

impl Voice for Estimate<'_> {
    fn estimate(&self, text: &str) -> (Vec<f64>, f64) {
        self.0.preview(text)
    }
}

impl Engine<'_> {
    /// Seconds from the engine's start to `t`: the realizer's clock.
    fn secs(&self, t: Instant) -> f64 {
        self.ms(t) / 1000.0
    }

    /// A BML document from client `id` (None: a script).
    pub(super) fn bml(&mut self, id: Option<ClientId>, doc: Document) {
        let now = self.secs(self.now);
        let voice = Estimate(&self.speaker);
        let world = World {
            face: self.face,
            voice: &voice,
            viewer: self.idle.viewer().unwrap_or((0.0, 0.0)),
        };
        self.realizer.submit(id, doc, now, world);
        self.send_feedback();
    }

    /// A BML speech: the text said by the face's voice, or its clip (the
    /// text its transcript).
    fn bml_say(&mut self, text: String, clip: Option<String>) -> Result<(), String> {
        let Some(clip) = clip else {
            return self
                .speaker
                .say(&text, false, self.now)
                .map_err(|e| e.to_string());
        };
        if !self.speaker.clips() {
            return Err(format!(
                "clip {clip:?}: this animator has no clips folder (start it with --clips DIR)"
            ));
        }
        let source = crate::speech::audio::Source::Clip(clip);
        self.speaker
            .play(source, Some(text), false, self.now)
            .map_err(|e| e.to_string())
    }

    /// Once per loop, after speech: tells the realizer what the
    /// synthesizer reached, fires what is due and applies it.
    pub(super) fn bml_step(&mut self, told: &[Told]) {
        for t in told {
            let at = self.secs(t.at);
            self.realizer.heard(t.utterance, at, &t.event);
        }
        let now = self.secs(self.now);
        let voice = Estimate(&self.speaker);
        let world = World {
            face: self.face,
            voice: &voice,
            viewer: self.idle.viewer().unwrap_or((0.0, 0.0)),
        };
        self.realizer.tick(now, world);
        for act in self.realizer.take_acts() {
            match act {
                Act::Face {
                    key,
                    offsets,
                    from: None,
                    target,
                    ms,
                } => {
                    self.expressions.set(&key, offsets, target, ms, Ease::InOut);
                }
                Act::Face {
                    key,
                    offsets,
                    from: Some(from),
                    target,
                    ms,
                } => {
                    // A parameter change: from its initial value, linearly.
                    self.expressions.jump(&key, offsets.clone(), from);
                    self.expressions
                        .set(&key, offsets, target, ms, Ease::Linear);
                }
                Act::Say {
                    text,
                    clip,
                    block,
                    behaviour,
                } => match self.bml_say(text, clip) {
                    Ok(()) => {
                        let u = self.speaker.utterance();
                        self.realizer.said(block, behaviour, u);
                    }
                    Err(e) => self.realizer.unsaid(block, behaviour, e),
                },
                Act::Hush => self.speaker.stop(),
            }
        }
        let ms = self.ms(self.now);
        let moving: Vec<Motor> = self.realizer.moving().collect();
        for m in moving {
            self.idle.commanded(m, ms);
        }
        self.send_feedback();
    }

    /// The BML layer's offsets for this loop, from the layers beneath as
    /// they are after this loop's slices.
    pub(super) fn bml_layer(&mut self) {
        let (base, speech) = (self.scheduler.state(), self.speech_layer.state());
        let expression = self.expressions.offsets();
        let mut below = [0.0; Motor::COUNT];
        for m in Motor::ALL {
            let i = m.index();
            below[i] = base.get(m) + expression[i] + speech.get(m);
        }
        self.bml_offsets = self.realizer.offsets(&below);
    }

    /// The realizer's feedback, for the block's owner and whoever asked
    /// for all of it.
    fn send_feedback(&mut self) {
        for (owner, f) in self.realizer.take_feedback() {
            self.reply(Some(To::Feedback(owner)), Reply::Bml(f));
        }
    }
}
