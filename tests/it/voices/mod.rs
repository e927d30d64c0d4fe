//! Audio voices, live: clips from the `--clips` folder and clients'
//! streams over real sockets, the audio voice's own thread (with its
//! clock where this machine has no sound device) against the engine on
//! the wall clock, `record` with them, and what bad audio input gets.
//! `--nocapture` prints the figures.

mod clips;
mod record;
mod streams;

use std::path::PathBuf;
use std::time::{Duration, Instant};

use super::common;
use toonface::app::synth::espeak::{EspeakVoice, synthesize, write_wav};

const LINE: &str = "Hello there, I am a recorded voice, speaking from a clip.";

/// A clips folder: `hello.wav` (espeak-ng saying [`LINE`]), a WAV cut
/// short, a text file called `.wav`; returns it and hello's samples.
fn clips(name: &str) -> (PathBuf, u32, Vec<i16>) {
    let dir = std::env::temp_dir().join(format!("toonface-voices-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a folder");
    let s = synthesize(LINE, &EspeakVoice::new("en-us", 170)).expect("espeak-ng speaks");
    write_wav(&dir.join("hello.wav"), s.sample_rate, &s.samples).expect("writes");
    let whole = std::fs::read(dir.join("hello.wav")).expect("reads");
    std::fs::write(dir.join("cut.wav"), &whole[..whole.len() / 2 + 1]).expect("writes");
    std::fs::write(dir.join("notes.wav"), "not a sound").expect("writes");
    (dir, s.sample_rate, s.samples)
}

/// Reads lines until one starts with `prefix` (within 10 s), keeping
/// every line read.
fn until(c: &mut common::net::Client, prefix: &str, seen: &mut Vec<String>) -> String {
    let t = Instant::now();
    loop {
        let l = c.line();
        seen.push(l.clone());
        if l.starts_with(prefix) {
            return l;
        }
        assert!(
            t.elapsed() < Duration::from_secs(10),
            "no {prefix}: {seen:?}"
        );
    }
}

/// The value of `code` in a state line.
fn motor(state: &serde_json::Value, code: &str) -> f64 {
    common::net::Client::motor(state, code)["value"]
        .as_f64()
        .unwrap_or(f64::NAN)
}

/// Gray frames of a video, decoded by ffmpeg.
fn gray_frames(file: &std::path::Path, (w, h): (usize, usize)) -> Vec<Vec<u8>> {
    let out = std::process::Command::new("ffmpeg")
        .args(["-v", "error", "-i"])
        .arg(file)
        .args(["-an", "-f", "rawvideo", "-pix_fmt", "gray", "-"])
        .output()
        .expect("ffmpeg runs");
    out.stdout.chunks_exact(w * h).map(<[u8]>::to_vec).collect()
}
