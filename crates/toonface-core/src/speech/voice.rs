//! A face's own voice: the settings a scene file, the stage, `run` and
//! `record` give each face, where they differ from the run's.

/// What a face's voice sets, each setting None where the run's holds.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Voice {
    /// espeak-ng's voice (`en-us`).
    pub name: Option<String>,
    /// Words a minute, 80 to 450.
    pub rate_wpm: Option<u32>,
    /// espeak-ng's pitch, 0 to 100 (50: the voice's own).
    pub pitch: Option<u32>,
    /// Its own DECtalk's serial port, `PATH[@BAUD]`.
    pub dectalk: Option<String>,
}

/// The words a minute a rate may be.
pub const RATES: std::ops::RangeInclusive<u32> = 80..=450;

/// espeak-ng's own pitch: the voice as it is.
pub const PITCH: u32 = 50;

impl Voice {
    /// Its words a minute, or `run`'s.
    pub fn rate_or(&self, run: u32) -> u32 {
        self.rate_wpm.unwrap_or(run)
    }

    /// Its espeak-ng voice, or `run`'s.
    pub fn name_or<'a>(&'a self, run: &'a str) -> &'a str {
        self.name.as_deref().unwrap_or(run)
    }

    /// Its pitch, or the voice's own.
    pub fn pitch(&self) -> u32 {
        self.pitch.unwrap_or(PITCH)
    }

    /// What is wrong with its rate and pitch, if anything: each problem
    /// with which setting it is about.
    pub fn problems(&self) -> Vec<(&'static str, String)> {
        let mut out = Vec::new();
        if let Some(r) = self.rate_wpm
            && !RATES.contains(&r)
        {
            out.push((
                "rate",
                format!("rate {r} is not words a minute from 80 to 450"),
            ));
        }
        if let Some(p) = self.pitch
            && p > 100
        {
            out.push((
                "pitch",
                format!(
                    "pitch {p} is past 100; espeak-ng's pitch is 0 to 100 (50: the voice's own)"
                ),
            ));
        }
        out
    }
}
