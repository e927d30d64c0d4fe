//! `toonface speech-plan`: how a text will be spoken, as JSON.

use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::Args;

use super::args::load_face;

/// Print, as JSON, how a text will be spoken: each word with its
/// syllables and where they came from, and the planned mouth motion with
/// timings.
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
    /// The text.
    #[arg(required = true, value_name = "TEXT")]
    text: Vec<String>,
}

impl SpeechPlan {
    pub fn run(self) -> Result<ExitCode> {
        let face = load_face(self.face.as_deref())?;
        let mouth = crate::speech::plan::Mouth::of(&face);
        if let Some(voice) = self.espeak_voice()? {
            return self.espeak(&voice, &mouth);
        }
        let mut plan = crate::speech::plan::plan(&self.text.join(" "), self.rate, &mouth);
        // The mouth as the animator moves it: the words' phonemes as
        // visemes, timed by the rate.
        let v = crate::speech::plan::visemes(&plan, &mouth, self.frame_ms);
        plan.mouth = v.moves.clone();
        let mut json = serde_json::to_value(&plan).context("writing JSON")?;
        json["phonemes"] = serde_json::to_value(&v.phonemes).context("writing JSON")?;
        json["visemes"] = serde_json::to_value(&v.visemes).context("writing JSON")?;
        let json = serde_json::to_string_pretty(&json).context("writing JSON")?;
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

    fn espeak(&self, voice: &str, mouth: &crate::speech::plan::Mouth) -> Result<ExitCode> {
        use crate::speech::viseme;
        let text = self.text.join(" ");
        let s = crate::app::espeak::synthesize(&text, voice, self.rate)?;
        if let Some(path) = &self.audio_out {
            crate::app::espeak::write_wav(path, s.sample_rate, &s.samples)
                .with_context(|| format!("writing {}", path.display()))?;
        }
        let cues = viseme::cues(&s.phonemes, s.duration_ms(), viseme::espeak, self.frame_ms);
        let shown: Vec<serde_json::Value> = cues
            .iter()
            .map(|c| {
                let targets: serde_json::Map<String, serde_json::Value> = c
                    .viseme
                    .targets(mouth)
                    .iter()
                    .map(|(m, v)| (m.code().to_string(), serde_json::json!(v)))
                    .collect();
                serde_json::json!({
                    "at_ms": c.at_ms, "end_ms": c.end_ms, "viseme": c.viseme, "targets": targets
                })
            })
            .collect();
        let json = serde_json::json!({
            "text": text,
            "synthesizer": format!("espeak-ng {voice}"),
            "rate_wpm": self.rate,
            "sample_rate": s.sample_rate,
            "duration_ms": s.duration_ms(),
            "phonemes": s.phonemes,
            "visemes": shown,
        });
        let json = serde_json::to_string_pretty(&json).context("writing JSON")?;
        super::print_line(format_args!("{json}"));
        Ok(ExitCode::SUCCESS)
    }
}
