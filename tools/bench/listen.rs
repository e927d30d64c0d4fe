//! Benchmark: the audio listener's cost (`speech::listen`), as the share
//! of one core it takes to follow a voice live.
//!
//! `cargo bench --bench listen`. espeak-ng speaks a paragraph; the
//! listener takes it in 20 ms chunks at the rate it was made (22.05 kHz)
//! and brought to 16 kHz and 48 kHz, and the time it takes is set against
//! the audio's length. The reference, measured in the same run, is only
//! copying the chunks (what any consumer of the audio does). Target: under
//! 5 % of a core.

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
}
