//! `toonface record`: a script played on a virtual clock into an APNG.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::Args;

use super::args::{CastArgs, FaceArg, IdleArgs, PoseArgs, RenderArgs, parse_loop_ms};

/// Play a script of timed records through the scheduler on a virtual
/// clock, headless, and write an animated PNG (deterministic).
#[derive(Debug, Args)]
pub struct Record {
    #[command(flatten)]
    face: FaceArg,
    #[command(flatten)]
    cast: CastArgs,
    /// The script: lines like `at 0.5s # 3 1 100 500` (see the README).
    #[arg(long, value_name = "FILE")]
    script: PathBuf,
    /// What to write: FILE.png (an animated PNG, the voice in FILE.wav
    /// beside it), or a video with the voice in it through ffmpeg:
    /// FILE.mp4, .mov, .mkv (H.264 + AAC) or .webm (VP9 + Opus).
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// Video: frames a second (default: the loop rate, 1000 / --loop-ms).
    #[arg(long, value_name = "FPS", value_parser = parse_fps)]
    fps: Option<f64>,
    /// Video: quality, lower is better (default 18 for H.264, 24 for VP9:
    /// flat colours without banding, sharp edges).
    #[arg(long, value_name = "0..51", value_parser = clap::value_parser!(u32).range(0..=63))]
    crf: Option<u32>,
    /// Video: x264's speed preset (VP9 maps it to its own speed).
    #[arg(long, value_name = "PRESET", default_value = "superfast")]
    preset: String,
    /// No progress (a bar on a terminal, otherwise a line every 2 s and
    /// one at the end, on stderr) and no INFO lines: only warnings and
    /// errors (RUST_LOG, when set, says otherwise).
    #[arg(long)]
    quiet: bool,
    /// Loop time (frame length) in milliseconds.
    #[arg(long, value_name = "MS", default_value_t = 50.0, value_parser = parse_loop_ms)]
    loop_ms: f64,
    #[command(flatten)]
    pose: PoseArgs,
    #[command(flatten)]
    render: RenderArgs,
    /// (In `record` the seed is fixed unless given, so output repeats.)
    #[command(flatten)]
    idle: IdleArgs,
    /// `espeak[:VOICE]`: a script that speaks gets its voice, from
    /// espeak-ng, in a WAV beside the APNG (same name, `.wav`), and the
    /// mouth follows it; `none`: the mouth follows the estimate, silently.
    #[arg(long, value_name = "SPEC", default_value = "espeak")]
    speech: String,
    /// The folder the script's `& NAME` records play clips from, into the
    /// sound track (the mouth heard from them, or from their speech marks).
    #[arg(long, value_name = "DIR")]
    clips: Option<std::path::PathBuf>,
}

impl Record {
    /// `--quiet`: no progress, and only warnings and errors logged.
    pub fn quiet(&self) -> bool {
        self.quiet
    }
}

/// How far `record` is, on stderr: an indicatif bar (frames, fps, ETA)
/// on a terminal, otherwise a plain line every 2 s and one at the end;
/// nothing with --quiet.
struct Reporter {
    quiet: bool,
    bar: Option<indicatif::ProgressBar>,
    /// When the first frame was drawn.
    started: Option<std::time::Instant>,
    last_line: std::time::Instant,
    done: (u64, u64),
}

impl Reporter {
    fn new(quiet: bool) -> Reporter {
        let now = std::time::Instant::now();
        Reporter {
            quiet,
            bar: None,
            started: None,
            last_line: now,
            done: (0, 0),
        }
    }

    fn frame(&mut self, done: u64, total: u64) {
        use std::io::IsTerminal as _;
        if self.quiet {
            return;
        }
        if self.started.is_none() {
            self.started = Some(std::time::Instant::now());
            self.last_line = std::time::Instant::now();
            if std::io::stderr().is_terminal() {
                let style = indicatif::ProgressStyle::with_template(
                    "{bar:40} {pos}/{len} frames  {per_sec}  ETA {eta}",
                )
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
                self.bar = Some(indicatif::ProgressBar::new(total).with_style(style));
            }
        }
        self.done = (done, total);
        match &self.bar {
            Some(bar) => bar.set_position(done),
            None if self.last_line.elapsed() >= std::time::Duration::from_secs(2) => {
                self.last_line = std::time::Instant::now();
                eprintln!("{}", self.line());
            }
            None => {}
        }
    }

    /// `record: 120/250 frames (48 %), 35.2 fps, ETA 3.7 s`.
    fn line(&self) -> String {
        let (done, total) = self.done;
        let secs = self
            .started
            .map_or(0.0, |t| t.elapsed().as_secs_f64())
            .max(1e-3);
        let fps = done as f64 / secs;
        let eta = (total - done.min(total)) as f64 / fps.max(1e-3);
        format!(
            "record: {done}/{total} frames ({:.0} %), {fps:.1} fps, ETA {eta:.1} s",
            100.0 * done as f64 / total.max(1) as f64
        )
    }

    fn finish(&self) {
        match &self.bar {
            Some(bar) => bar.finish(),
            None if !self.quiet && self.done.0 > 0 => eprintln!("{}", self.line()),
            None => {}
        }
    }
}

/// A frame rate: a positive number of frames a second, at most 240.
fn parse_fps(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(f) if f > 0.0 && f <= 240.0 => Ok(f),
        _ => Err(format!("{s:?} is not frames a second from 0 to 240")),
    }
}

impl Record {
    /// The espeak voice, when espeak-ng is asked for and loads.
    fn voice(&self) -> Result<Option<String>> {
        let voice = match self.speech.split_once(':') {
            _ if self.speech == "none" => return Ok(None),
            None if self.speech == "espeak" => "en",
            Some(("espeak", v)) if !v.is_empty() => v,
            _ => anyhow::bail!(
                "--speech {:?}: expected espeak[:VOICE] or none",
                self.speech
            ),
        };
        match crate::app::synth::espeak::available() {
            Ok(()) => Ok(Some(voice.to_string())),
            Err(e) => {
                log::warn!("record: {e}; no sound track, the mouth follows the estimate");
                Ok(None)
            }
        }
    }

    pub fn run(self) -> Result<ExitCode> {
        // An unknown extension is refused before anything runs.
        let format = crate::app::record::Format::of(&self.out).map_err(anyhow::Error::msg)?;
        if format != crate::app::record::Format::Apng {
            crate::app::record::ffmpeg_available().map_err(anyhow::Error::msg)?;
        }
        let cast = self.cast.members(&self.face)?;
        let name = self.script.display().to_string();
        let text =
            std::fs::read_to_string(&self.script).with_context(|| format!("reading {name}"))?;
        let script = crate::app::record::parse_script(&text, &name)?;
        let loop_us = (self.loop_ms * 1000.0).round() as u64;
        let view = self.pose.view();
        let options = crate::app::record::RecordOptions {
            loop_us,
            view,
            render: self.render.options(),
            idle: self.idle.options(),
            voice: self.voice()?,
            clips: self.clips.clone(),
        };
        if format != crate::app::record::Format::Apng {
            let video = crate::app::record::VideoOptions {
                fps: self.fps,
                crf: self.crf,
                preset: self.preset.clone(),
            };
            let mut progress = Reporter::new(self.quiet);
            let warnings = crate::app::record::record_video(
                &cast,
                &script,
                &options,
                &self.out,
                &video,
                &mut |done, total| progress.frame(done, total),
            )?;
            progress.finish();
            for w in &warnings {
                eprintln!("{w}");
            }
            log::info!("wrote {}", self.out.display());
            return Ok(ExitCode::SUCCESS);
        }
        let mut progress = Reporter::new(self.quiet);
        let recording =
            crate::app::record::record(&cast, &script, &options, &mut |done, total| {
                progress.frame(done, total)
            })?;
        progress.finish();
        // The engine's warnings, each with its line; the recording went on.
        for w in &recording.warnings {
            eprintln!("{w}");
        }
        let out = &self.out;
        crate::files::write_atomic(out, &recording.png)?;
        log::info!("wrote {}", out.display());
        if let Some((rate, samples)) = &recording.wav {
            let wav = out.with_extension("wav");
            crate::app::synth::espeak::write_wav(&wav, *rate, samples)
                .with_context(|| format!("writing {}", wav.display()))?;
            log::info!("wrote {}", wav.display());
        }
        Ok(ExitCode::SUCCESS)
    }
}
