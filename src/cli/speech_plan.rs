//! `toonface speech-plan`: how a text will be spoken, as JSON.

use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::Args;

use super::args::load_face;
use crate::speech::report::Report;

/// Print, as JSON, how a text will be spoken (one schema for every
/// synthesizer): each word with its times, syllables and where they came
/// from, the phonemes, the visemes with the motor targets each sets, and
/// the mouth plan; times in ms to 0.1 ms.
#[derive(Debug, Args)]
pub struct SpeechPlan {
    /// Speaking rate in words per minute (75 to 650).
    #[arg(long, value_name = "WPM", default_value_t = 180, value_parser = clap::value_parser!(u32).range(75..=650))]
    rate: u32,
    /// The face whose mouth moves (the embedded default when left out).
    #[arg(long, value_name = "FACE")]
    face: Option<String>,
    /// `dectalk` (the default: syllables timed by the rate) or
    /// `espeak[:VOICE]`: speak with espeak-ng and print its phonemes and
    /// the visemes timed by them.
    #[arg(long, value_name = "SPEC", default_value = "dectalk")]
    speech: String,
    /// With espeak: write the speech to this WAV file too.
    #[arg(long, value_name = "FILE.wav")]
    audio_out: Option<std::path::PathBuf>,
    /// The frame (loop) time visemes must last at least.
    #[arg(long, value_name = "MS", default_value_t = 1000.0 / 60.0)]
    frame_ms: f64,
    /// A recorded voice (WAV): the visemes and the mouth heard from its
    /// audio; TEXT (optional) is its transcript, whose phonemes (from
    /// espeak-ng, when it is installed) are aligned to the audio and give
    /// the shapes and the words' times.
    #[arg(long, value_name = "FILE.wav", conflicts_with_all = ["speech", "audio_out"])]
    audio: Option<std::path::PathBuf>,
    /// With --audio: the voice's own timings, Amazon Polly's speech marks
    /// (JSON lines of visemes and words), which give the shapes and the
    /// words' times in place of what is heard.
    #[arg(long, value_name = "MARKS.json", requires = "audio")]
    timings: Option<std::path::PathBuf>,
    /// With --audio: the recorded voice's transcript (the same as giving
    /// it as TEXT).
    #[arg(
        long = "text",
        value_name = "TRANSCRIPT",
        requires = "audio",
        conflicts_with = "text"
    )]
    transcript: Option<String>,
    /// The text (what a recorded voice says, with --audio).
    #[arg(required_unless_present = "audio", value_name = "TEXT")]
    text: Vec<String>,
}

impl SpeechPlan {
    pub fn run(self) -> Result<ExitCode> {
        let face = load_face(self.face.as_deref())?;
        let mouth = crate::speech::plan::Mouth::of(&face);
        let text = self
            .transcript
            .clone()
            .unwrap_or_else(|| self.text.join(" "));
        let plan = crate::speech::plan::plan(&text, self.rate, &mouth);
        if let Some(path) = &self.audio {
            return self.heard(path, &plan, &mouth);
        }
        let report = match self.espeak_voice()? {
            None => Report::estimate(&plan, &mouth, self.frame_ms),
            Some(voice) => {
                let spoken = crate::app::synth::espeak::EspeakVoice::new(&voice, self.rate);
                let s = crate::app::synth::espeak::synthesize(&text, &spoken)?;
                if let Some(path) = &self.audio_out {
                    crate::app::synth::espeak::write_wav(path, s.sample_rate, &s.samples)
                        .with_context(|| format!("writing {}", path.display()))?;
                }
                let starts: Vec<f64> = s.words.iter().map(|w| w.0).collect();
                let duration = s.duration_ms();
                let synthesizer = format!("espeak-ng {voice}");
                let rate = s.sample_rate;
                let mut r = Report::timed(
                    &plan,
                    &synthesizer,
                    s.phonemes,
                    &starts,
                    duration,
                    &mouth,
                    self.frame_ms,
                );
                r.sample_rate = Some(rate);
                r
            }
        };
        let json = serde_json::to_string_pretty(&report).context("writing JSON")?;
        super::print_line(format_args!("{json}"));
        Ok(ExitCode::SUCCESS)
    }

    /// A recorded voice's plan, heard from its audio.
    fn heard(
        &self,
        path: &std::path::Path,
        plan: &crate::speech::plan::Plan,
        mouth: &crate::speech::plan::Mouth,
    ) -> Result<ExitCode> {
        use crate::speech::listen::{self, Listener};
        let clip = crate::app::synth::clip::load(path)?;
        let duration = clip.duration_ms();
        let synthesizer = format!("audio {}", path.display());
        let text = self
            .transcript
            .clone()
            .unwrap_or_else(|| self.text.join(" "));
        let aligned = match (&self.timings, text.trim().is_empty()) {
            (None, false) => match crate::app::synth::clip::align(&clip, &text) {
                Ok(a) => Some(a),
                Err(e) => {
                    log::warn!("{e}: the transcript is not aligned; the shapes are heard");
                    None
                }
            },
            _ => None,
        };
        let mut report = match (&self.timings, aligned) {
            (None, Some(a)) => {
                let starts: Vec<f64> = a.words.iter().map(|w| w.0).collect();
                let synthesizer = format!("{synthesizer} aligned to its transcript");
                Report::aligned(
                    plan,
                    &synthesizer,
                    a.phonemes,
                    &starts,
                    (duration, self.frame_ms),
                    mouth,
                )
            }
            (None, None) => {
                let mut listener = Listener::new(clip.rate);
                let mut heard = listener.push(&clip.samples);
                heard.extend(listener.finish());
                let cues = listen::cues(&heard, duration, self.frame_ms);
                Report::heard(plan, &synthesizer, &cues, duration, mouth)
            }
            (Some(file), _) => {
                let text = std::fs::read_to_string(file)
                    .with_context(|| format!("reading {}", file.display()))?;
                let marks = crate::speech::marks::Marks::parse(&text)
                    .map_err(|e| anyhow::anyhow!("{}:{e}", file.display()))?;
                // The words are the marks' own where they give them.
                let words: Vec<&str> = marks.words.iter().map(|w| w.1.as_str()).collect();
                let plan = match words.is_empty() {
                    true => plan.clone(),
                    false => crate::speech::plan::plan(&words.join(" "), self.rate, mouth),
                };
                let starts: Vec<f64> = marks.words.iter().map(|w| w.0).collect();
                let cues = marks.cues(duration, self.frame_ms);
                let synthesizer = format!("{synthesizer} with {}", file.display());
                Report::marked(&plan, &synthesizer, &cues, &starts, duration, mouth)
            }
        };
        report.sample_rate = Some(clip.rate);
        let json = serde_json::to_string_pretty(&report).context("writing JSON")?;
        super::print_line(format_args!("{json}"));
        Ok(ExitCode::SUCCESS)
    }

    /// The espeak voice asked for, if any.
    fn espeak_voice(&self) -> Result<Option<String>> {
        match self.speech.split_once(':') {
            _ if self.speech == "dectalk" => Ok(None),
            None if self.speech == "espeak" => Ok(Some("en".into())),
            Some(("espeak", v)) if !v.is_empty() => Ok(Some(v.to_string())),
            _ => anyhow::bail!(
                "--speech {:?}: expected dectalk or espeak[:VOICE]",
                self.speech
            ),
        }
    }
}
