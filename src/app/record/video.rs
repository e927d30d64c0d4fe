//! `record --out FILE.mp4|.mov|.mkv|.webm`: the frames piped raw to
//! `ffmpeg` (a program, through `std::process`), the voice muxed in. H.264
//! (yuv420p, `+faststart`) with AAC in MP4, MOV and MKV; VP9 with Opus in
//! WebM. Written to a temporary file beside the output, then renamed: a
//! failure leaves nothing.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use super::yuv::I420;
use super::{Prepared, Progress, RecordOptions, RecordingError, Script, prepare, render};
use crate::stage::Member;

/// What `record` writes, by the output's extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// `.png`, `.apng`: an animated PNG (and a WAV beside it).
    Apng,
    /// `.mp4`, `.mov`, `.mkv`: H.264 with AAC.
    H264,
    /// `.webm`: VP9 with Opus.
    Vp9,
}

impl Format {
    /// The format of `path`, or why it has none.
    pub fn of(path: &Path) -> Result<Format, String> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        match ext.as_str() {
            "png" | "apng" => Ok(Format::Apng),
            "mp4" | "mov" | "mkv" => Ok(Format::H264),
            "webm" => Ok(Format::Vp9),
            "" => Err(format!(
                "{}: no extension; record writes .png (an animated PNG), .mp4, .mov or .mkv (H.264 with AAC) or .webm (VP9 with Opus)",
                path.display()
            )),
            e => Err(format!(
                "{}: .{e} is not a format record writes; it writes .png (an animated PNG), .mp4, .mov or .mkv (H.264 with AAC) or .webm (VP9 with Opus)",
                path.display()
            )),
        }
    }
}

/// How the video is encoded.
#[derive(Debug, Clone, PartialEq)]
pub struct VideoOptions {
    /// Frames a second of the video (None: the loop rate).
    pub fps: Option<f64>,
    /// Quality: lower is better. None: 18 for H.264 and 24 for VP9, where
    /// flat cartoon colours show no banding and edges stay sharp.
    pub crf: Option<u32>,
    /// x264's preset (ultrafast … veryslow); VP9 maps it to its speed.
    pub preset: String,
}

/// The x264 presets, fastest first.
pub const PRESETS: [&str; 9] = [
    "ultrafast",
    "superfast",
    "veryfast",
    "faster",
    "fast",
    "medium",
    "slow",
    "slower",
    "veryslow",
];

/// Whether `ffmpeg` runs, or what to install.
pub fn ffmpeg_available() -> Result<(), String> {
    match Command::new("ffmpeg")
        .arg("-version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
    {
        Ok(s) if s.success() => Ok(()),
        _ => Err("writing video needs ffmpeg on PATH (on Debian: apt-get install ffmpeg); nothing was written".into()),
    }
}

/// ffmpeg's arguments after its inputs, for `format`.
fn codec_args(format: Format, v: &VideoOptions, audio: bool) -> Vec<String> {
    let speed = PRESETS.iter().position(|p| *p == v.preset).unwrap_or(5);
    let mut a: Vec<String> = match format {
        Format::H264 | Format::Apng => vec![
            "-c:v",
            "libx264",
            "-pix_fmt",
            "yuv420p",
            "-tune",
            "animation",
            "-preset",
            &v.preset,
            "-crf",
            &v.crf.unwrap_or(18).to_string(),
            "-movflags",
            "+faststart",
        ]
        .into_iter()
        .map(str::to_string)
        .collect(),
        // VP9's -cpu-used: 8 (fastest) to 0; `medium` is 4.
        Format::Vp9 => vec![
            "-c:v".into(),
            "libvpx-vp9".into(),
            "-pix_fmt".into(),
            "yuv420p".into(),
            "-b:v".into(),
            "0".into(),
            "-crf".into(),
            v.crf.unwrap_or(24).to_string(),
            "-deadline".into(),
            "good".into(),
            "-cpu-used".into(),
            (8 - speed.min(8)).min(8).to_string(),
            "-row-mt".into(),
            "1".into(),
        ],
    };
    if audio {
        let (codec, rate) = match format {
            Format::Vp9 => ("libopus", "96k"),
            _ => ("aac", "128k"),
        };
        a.extend(["-c:a", codec, "-b:a", rate].map(str::to_string));
    }
    a
}

/// Writes `script` as a video at `out`; returns the engine's warnings.
pub fn record_video(
    cast: &[Member],
    script: &Script,
    options: &RecordOptions,
    out: &Path,
    video: &VideoOptions,
    progress: Progress,
) -> Result<Vec<String>, RecordingError> {
    let fail = |m: String| RecordingError::Script(m);
    let format = Format::of(out).map_err(fail)?;
    ffmpeg_available().map_err(fail)?;
    if !PRESETS.contains(&video.preset.as_str()) {
        return Err(fail(format!(
            "--preset {:?}: one of {}",
            video.preset,
            PRESETS.join(", ")
        )));
    }
    let view = options.view;
    if !view.width.is_multiple_of(2) || !view.height.is_multiple_of(2) {
        return Err(fail(format!(
            "{}x{}: video in yuv420p needs an even width and height",
            view.width, view.height
        )));
    }
    let Prepared {
        frames,
        warnings,
        wav,
    } = prepare(cast, script, options)?;
    let loop_s = options.loop_time_us() as f64 / 1e6;
    let fps = video.fps.unwrap_or(1.0 / loop_s);
    let tmp = temp_beside(out);
    let wav_path = tmp.with_extension("wav");
    if let Some((rate, samples)) = &wav {
        crate::app::synth::espeak::write_wav(&wav_path, *rate, samples)
            .map_err(|e| fail(format!("writing the voice for ffmpeg: {e}")))?;
    }
    let result = encode(
        progress,
        cast,
        script,
        options,
        (format, video, fps),
        (&tmp, wav.as_ref().map(|_| wav_path.as_path())),
        (frames, loop_s),
    );
    let _ = std::fs::remove_file(&wav_path);
    match result {
        Ok(()) => {
            std::fs::rename(&tmp, out).map_err(|e| fail(format!("{}: {e}", out.display())))?
        }
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            return Err(e);
        }
    }
    Ok(warnings)
}

/// `out`'s temporary twin in the same folder (same extension, so ffmpeg
/// picks the container).
fn temp_beside(out: &Path) -> PathBuf {
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    out.with_file_name(format!(
        ".{name}.{}.part.{}",
        std::process::id(),
        out.extension()
            .map(|e| e.to_string_lossy().into_owned())
            .unwrap_or_default()
    ))
}

/// Runs ffmpeg on `tmp`, feeding it every frame, resampled to `fps`: each
/// video frame shows the loop under way at its time.
fn encode(
    progress: Progress,
    cast: &[Member],
    script: &Script,
    options: &RecordOptions,
    (format, video, fps): (Format, &VideoOptions, f64),
    (tmp, wav): (&Path, Option<&Path>),
    (frames, loop_s): (u64, f64),
) -> Result<(), RecordingError> {
    let fail = |m: String| RecordingError::Script(m);
    let view = options.view;
    let mut cmd = Command::new("ffmpeg");
    cmd.args(["-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo"])
        .args(super::yuv::FFMPEG_INPUT)
        .args([
            "-s",
            &format!("{}x{}", view.width, view.height),
            "-framerate",
            &format!("{fps}"),
            "-i",
            "-",
        ]);
    if let Some(w) = wav {
        cmd.arg("-i").arg(w);
    }
    let duration = frames as f64 * loop_s;
    cmd.args(codec_args(format, video, wav.is_some()))
        .args(super::yuv::FFMPEG_TAGS)
        .args(["-t", &format!("{duration:.6}")])
        .arg(tmp)
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    let mut child = cmd
        .spawn()
        .map_err(|e| fail(format!("starting ffmpeg: {e}")))?;
    let mut stdin = child
        .stdin
        .take()
        .ok_or_else(|| fail("ffmpeg has no input".into()))?;
    // A pipe of the largest size allowed (1 MiB by default, not 64 KiB):
    // a frame goes over in a few writes, not dozens of context switches.
    // Only a speed-up, so a refusal is fine.
    let _ = nix::fcntl::fcntl(&stdin, nix::fcntl::FcntlArg::F_SETPIPE_SZ(1 << 20));
    let total = (duration * fps).round().max(1.0) as u64;
    let (mut loop_k, mut written) = (0u64, 0u64);
    let make = || I420::new(view.width, view.height);
    // The progress counts video frames (the loops done, at the video's
    // rate), not loops.
    let mut video_progress = |loops_done: u64, _loops: u64| {
        let shown = (loops_done as f64 * loop_s * fps).round() as u64;
        progress(shown.min(total), total)
    };
    let fed = render(
        cast,
        script,
        options,
        (frames, &mut video_progress),
        (make, |yuv: &I420| {
            // Video frames whose time falls in this loop show it.
            let end = (loop_k + 1) as f64 * loop_s;
            while written < total && (written as f64) / fps < end - 1e-9 {
                yuv.write_to(&mut stdin)
                    .map_err(|e| fail(format!("ffmpeg stopped taking frames: {e}")))?;
                written += 1;
            }
            loop_k += 1;
            Ok(())
        }),
    );
    drop(stdin);
    let output = child
        .wait_with_output()
        .map_err(|e| fail(format!("ffmpeg: {e}")))?;
    fed?;
    if !output.status.success() {
        let why = String::from_utf8_lossy(&output.stderr);
        return Err(fail(format!(
            "ffmpeg failed ({}): {}",
            output.status,
            why.trim()
        )));
    }
    Ok(())
}
