//! Benchmark: the audio listener's cost (`speech::listen`), as the share
//! of one core it takes to follow a voice live.
//!
//! `cargo bench --bench listen`. espeak-ng speaks a paragraph; the
//! listener takes it in 20 ms chunks at the rate it was made (22.05 kHz)
//! and brought to 16 kHz and 48 kHz, and the time it takes is set against
//! the audio's length. The reference, measured in the same run, is only
//! copying the chunks (what any consumer of the audio does). Target: under
//! 5 % of a core.
//!
//! Then a stream's latency, live: the audio voice's thread
//! (`app::synth::sound`, to its clock: no sound device needed) takes the
//! sentence in 20 ms chunks sent in real time, five times; the figures are
//! from the first chunk sent to the voice starting to play, and to the
//! first open mouth shape falling due on its audio clock, with the time
//! the sentence's first sound has in the audio alone as the reference.
//! Target: both within 150 ms.

use std::time::Instant;

use toonface::app::synth::espeak::{EspeakVoice, synthesize};
use toonface::speech::listen::Listener;

const TEXT: &str = "Good morning everybody. My name is Toonface, and I am very happy to be speaking with all of you today. The weather is fine, the coffee is hot, and the day has only just begun.";

/// `samples` at `from` Hz brought to `to` Hz by linear interpolation.
fn resampled(samples: &[f32], from: u32, to: u32) -> Vec<f32> {
    let n = (samples.len() as u64 * to as u64 / from as u64) as usize;
    (0..n)
        .map(|i| {
            let p = i as f64 * from as f64 / to as f64;
            let (k, t) = (p as usize, (p - p.floor()) as f32);
            let a = samples[k.min(samples.len() - 1)];
            let b = samples[(k + 1).min(samples.len() - 1)];
            a * (1.0 - t) + b * t
        })
        .collect()
}

/// One stream, live: ms from the first chunk to the sound starting, and
/// to the first open shape falling due (on the voice's audio clock).
fn stream_latency(samples: &[i16], rate: u32) -> Option<(f64, f64)> {
    use toonface::app::synth::sound::{SoundConfig, link};
    use toonface::speech::audio::{Format, Sample, Source};
    use toonface::speech::viseme::Viseme;
    use toonface::speech::{FromPort, ToPort};
    let dir = std::env::temp_dir().join(format!("toonface-bench-listen-{}", std::process::id()));
    let voice = link(SoundConfig {
        clips: None,
        device: "default".into(),
        audio_out: Some(toonface::app::synth::AudioOut::new(
            &dir.with_extension("wav"),
        )),
        frame_ms: 1000.0 / 60.0,
        no_device: false,
    });
    voice.send(ToPort::Play {
        source: Source::Stream(Format {
            rate,
            channels: 1,
            sample: Sample::S16,
        }),
        text: None,
        interrupt: false,
    });
    let first = Instant::now();
    let (mut start, mut open) = (None, None);
    for (k, piece) in samples.chunks(rate as usize / 50).enumerate() {
        let due = first + std::time::Duration::from_millis(20 * k as u64);
        std::thread::sleep(due.saturating_duration_since(Instant::now()));
        voice.send(ToPort::Chunk(
            piece.iter().flat_map(|s| s.to_le_bytes()).collect(),
        ));
        for m in voice.rx.try_iter() {
            match m {
                FromPort::Heard { start: Some(s), .. } => start = Some(s),
                FromPort::Heard { cues, .. } => {
                    if let Some(c) = cues
                        .iter()
                        .find(|c| !matches!(c.viseme, Viseme::X | Viseme::A))
                    {
                        open = open.or(Some(c.at_ms));
                    }
                }
                _ => {}
            }
        }
        if start.is_some() && open.is_some() {
            break;
        }
    }
    voice.send(ToPort::Stop);
    let _ = std::fs::remove_file(dir.with_file_name(format!(
        "{}-1.wav",
        dir.file_name().map(|n| n.to_string_lossy()).unwrap_or_default()
    )));
    let start = start?;
    let sound = start.saturating_duration_since(first).as_secs_f64() * 1000.0;
    Some((sound, sound + open?))
}

fn main() {
    let s = match synthesize(TEXT, &EspeakVoice::new("en", 175)) {
        Ok(s) => s,
        Err(e) => return println!("listen benchmark: not measured ({e})"),
    };
    let voice: Vec<f32> = s.samples.iter().map(|&v| v as f32 / 32768.0).collect();
    // Ten times over, for a steady figure.
    let long: Vec<f32> = voice
        .iter()
        .copied()
        .cycle()
        .take(voice.len() * 10)
        .collect();
    println!(
        "listen benchmark: {:.1} s of espeak-ng speech a run",
        long.len() as f64 / s.sample_rate as f64
    );
    for rate in [16_000, s.sample_rate, 48_000] {
        let audio = resampled(&long, s.sample_rate, rate);
        let secs = audio.len() as f64 / rate as f64;
        let chunk = rate as usize / 50;
        let t = Instant::now();
        let mut copy = Vec::with_capacity(chunk);
        for c in audio.chunks(chunk) {
            copy.clear();
            copy.extend_from_slice(c);
            std::hint::black_box(&copy);
        }
        let reference = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let mut l = Listener::new(rate);
        let mut frames = 0;
        for c in audio.chunks(chunk) {
            frames += std::hint::black_box(l.push(c)).len();
        }
        frames += l.finish().len();
        let took = t.elapsed().as_secs_f64();
        println!(
            "  {rate} Hz: {frames} frames in {:.1} ms, {:.2} % of a core ({:.0}x faster than real time; copying the chunks alone {:.3} %, {:.0}x less); target under 5 %: {}",
            took * 1000.0,
            100.0 * took / secs,
            secs / took,
            100.0 * reference / secs,
            took / reference.max(1e-9),
            if took / secs < 0.05 { "met" } else { "not met" }
        );
    }
    let peak = s
        .samples
        .iter()
        .map(|v| v.unsigned_abs())
        .max()
        .unwrap_or(1);
    let first_sound = s
        .samples
        .iter()
        .position(|v| v.unsigned_abs() > peak / 10)
        .unwrap_or(0) as f64
        * 1000.0
        / s.sample_rate as f64;
    let runs: Vec<(f64, f64)> = (0..5)
        .filter_map(|_| stream_latency(&s.samples, s.sample_rate))
        .collect();
    if runs.is_empty() {
        return println!("stream latency: not measured (no audio voice)");
    }
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let sound = median(runs.iter().map(|r| r.0).collect());
    let mouth = median(runs.iter().map(|r| r.1).collect());
    println!(
        "stream latency, {} runs (median): first chunk to sound {sound:.0} ms, to the mouth's first open shape falling due {mouth:.0} ms (the shape {:.0} ms into the audio, whose first sound is {first_sound:.0} ms in); target within 150 ms: {}",
        runs.len(),
        mouth - sound,
        if sound <= 150.0 && mouth - first_sound <= 150.0 {
            "met"
        } else {
            "not met"
        }
    );
}
