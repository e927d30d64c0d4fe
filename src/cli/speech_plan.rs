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
    /// The text.
    #[arg(required = true, value_name = "TEXT")]
    text: Vec<String>,
}

impl SpeechPlan {
    pub fn run(self) -> Result<ExitCode> {
        let face = load_face(self.face.as_deref())?;
        let mouth = crate::speech::plan::Mouth::of(&face);
        let plan = crate::speech::plan::plan(&self.text.join(" "), self.rate, &mouth);
        let json = serde_json::to_string_pretty(&plan).context("writing JSON")?;
        super::print_line(format_args!("{json}"));
        Ok(ExitCode::SUCCESS)
    }
}
