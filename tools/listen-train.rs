//! Trains the audio listener's classifier (`speech::listen`) on espeak-ng's
//! speech and writes its weights to
//! `crates/toonface-core/src/speech/listen/weights.rs`.
//!
//! `cargo run --release --example listen-train`. Each training sentence
//! is spoken by espeak-ng in several voices and at several rates; each
//! 10 ms frame of it is labelled with the shape class of the viseme that
//! espeak-ng's own phoneme times put at the frame's middle (the same cues
//! the espeak voice moves the mouth by). Frames the listener calls silence
//! are left out (silence is decided by loudness alone). The classifier is
//! softmax regression on the features normalized to zero mean and unit
//! spread, fitted by full-batch gradient descent with a little L2. The
//! sentences the tests measure with (`tests/it/listen.rs`) are not among
//! these.

use toonface::app::synth::espeak::{EspeakVoice, synthesize};
use toonface::speech::listen::{self, Class, DIM};
use toonface::speech::viseme;

/// Sentences to learn from: every English vowel and most consonants, in
/// several places in the word.
const SENTENCES: &[&str] = &[
    "The quick brown fox jumps over the lazy dog.",
    "She sells sea shells by the sea shore.",
    "Peter Piper picked a peck of pickled peppers.",
    "How now brown cow, the rain in Spain stays mainly in the plain.",
    "Would you like a cup of hot coffee or a glass of cool water?",
    "My father bought a big blue boat for the summer.",
    "Five women were waiting at the very end of the road.",
    "Please open the window, it is far too warm in here.",
    "Who knows what tomorrow will bring to our old town?",
    "Thank you very much for all the lovely flowers.",
    "I saw the moon rise above the mountains at midnight.",
    "Bob and Mary met at the market on a bright Monday morning.",
    "A yellow bird sang softly in the oak tree.",
    "Good food and fresh fruit make the children happy.",
    "We should move the heavy boxes before the movers arrive.",
    "Although it was late, the shop was still open.",
    "Could you show me the way to the nearest station?",
    "Our team won the final match by one point.",
    "The music was loud, but nobody seemed to mind.",
    "Look at those boots, they are really rather cool.",
    "I think the thief ran through the thick forest.",
    "Measure twice and cut once, as my mother always said.",
    "Each autumn the leaves turn orange, red and gold.",
    "Zebras and giraffes roam across the wide open plains.",
    "The judge gave a fair and wise verdict.",
    "Can you hear the ocean waves crashing on the rocks?",
    "Fresh bread smells wonderful early in the morning.",
    "Put the book back on the shelf beside the lamp.",
];

const VOICES: &[&str] = &[
    "en",
    "en-us",
    "en+f3",
    "en+m3",
    "en-gb-x-rp",
    "en+f1",
    "en-us+f4",
];
const RATES: &[u32] = &[140, 175, 220];

fn main() {
    let (xs, ys) = data();
    let counts: Vec<usize> = Class::ALL
        .iter()
        .map(|c| ys.iter().filter(|y| **y == c.index()).count())
        .collect();
    println!("{} frames, by class {counts:?}", xs.len());
    let (mean, scale) = normalization(&xs);
    let norm: Vec<[f32; DIM]> = xs
        .iter()
        .map(|x| {
            let mut n = [0.0; DIM];
            for i in 0..DIM {
                n[i] = (x[i] - mean[i]) * scale[i];
            }
            n
        })
        .collect();
    let (w, b) = train(&norm, &ys);
    let right = xs
        .iter()
        .zip(&ys)
        .filter(|(x, y)| {
            let s = listen::scores(x, &mean, &scale, &w, &b);
            let best = (0..5).max_by(|&a, &c| s[a].total_cmp(&s[c])).unwrap_or(0);
            best == **y
        })
        .count();
    println!(
        "training frames right: {:.1} %",
        100.0 * right as f64 / xs.len() as f64
    );
    write(&mean, &scale, &w, &b);
}

/// Every sounding frame of every sentence, voice and rate, with its class.
fn data() -> (Vec<[f32; DIM]>, Vec<usize>) {
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    for voice in VOICES {
        for &rate in RATES {
            for text in SENTENCES {
                let v = EspeakVoice::new(voice, rate);
                let Ok(s) = synthesize(text, &v) else {
                    eprintln!("no voice {voice}: skipped");
                    break;
                };
                let samples: Vec<f32> = s.samples.iter().map(|&v| v as f32 / 32768.0).collect();
                let cues = viseme::cues(&s.phonemes, s.duration_ms(), viseme::espeak, 10.0);
                for (k, x) in listen::features(&samples, s.sample_rate).iter().enumerate() {
                    let middle = k as f64 * 10.0 + 12.5;
                    xs.push(*x);
                    ys.push(Class::of(viseme::at(&cues, middle)).index());
                }
            }
        }
    }
    (xs, ys)
}

fn normalization(xs: &[[f32; DIM]]) -> ([f32; DIM], [f32; DIM]) {
    let n = xs.len().max(1) as f64;
    let mut mean = [0.0f32; DIM];
    let mut scale = [1.0f32; DIM];
    for i in 0..DIM {
        let m = xs.iter().map(|x| x[i] as f64).sum::<f64>() / n;
        let var = xs.iter().map(|x| (x[i] as f64 - m).powi(2)).sum::<f64>() / n;
        mean[i] = m as f32;
        scale[i] = (1.0 / var.sqrt().max(1e-6)) as f32;
    }
    (mean, scale)
}

/// Softmax regression by full-batch gradient descent (Adam), with L2.
fn train(xs: &[[f32; DIM]], ys: &[usize]) -> ([[f32; DIM]; 5], [f32; 5]) {
    let mut w = [[0.0f32; DIM]; 5];
    let mut b = [0.0f32; 5];
    let (mut mw, mut vw) = ([[0.0f32; DIM]; 5], [[0.0f32; DIM]; 5]);
    let (mut mb, mut vb) = ([0.0f32; 5], [0.0f32; 5]);
    let (lr, beta1, beta2, l2) = (0.05f32, 0.9f32, 0.999f32, 1e-4f32);
    let n = xs.len() as f32;
    for step in 1..=400i32 {
        let mut gw = [[0.0f32; DIM]; 5];
        let mut gb = [0.0f32; 5];
        let mut loss = 0.0f64;
        for (x, &y) in xs.iter().zip(ys) {
            let mut s = b;
            for c in 0..5 {
                s[c] += (0..DIM).map(|i| w[c][i] * x[i]).sum::<f32>();
            }
            let top = s.iter().cloned().fold(f32::MIN, f32::max);
            let e: Vec<f32> = s.iter().map(|v| (v - top).exp()).collect();
            let z: f32 = e.iter().sum();
            loss -= ((e[y] / z).max(1e-12) as f64).ln();
            for c in 0..5 {
                let g = e[c] / z - if c == y { 1.0 } else { 0.0 };
                gb[c] += g;
                for i in 0..DIM {
                    gw[c][i] += g * x[i];
                }
            }
        }
        let t = step;
        for c in 0..5 {
            for i in 0..DIM {
                let g = gw[c][i] / n + l2 * w[c][i];
                mw[c][i] = beta1 * mw[c][i] + (1.0 - beta1) * g;
                vw[c][i] = beta2 * vw[c][i] + (1.0 - beta2) * g * g;
                let (mh, vh) = (
                    mw[c][i] / (1.0 - beta1.powi(t)),
                    vw[c][i] / (1.0 - beta2.powi(t)),
                );
                w[c][i] -= lr * mh / (vh.sqrt() + 1e-8);
            }
            let g = gb[c] / n;
            mb[c] = beta1 * mb[c] + (1.0 - beta1) * g;
            vb[c] = beta2 * vb[c] + (1.0 - beta2) * g * g;
            let (mh, vh) = (mb[c] / (1.0 - beta1.powi(t)), vb[c] / (1.0 - beta2.powi(t)));
            b[c] -= lr * mh / (vh.sqrt() + 1e-8);
        }
        if step % 50 == 0 {
            println!("step {step}: loss {:.4}", loss / n as f64);
        }
    }
    (w, b)
}

fn write(mean: &[f32; DIM], scale: &[f32; DIM], w: &[[f32; DIM]; 5], b: &[f32; 5]) {
    let row = |v: &[f32]| {
        let items: Vec<String> = v.iter().map(|x| format!("{x:e}")).collect();
        format!("[{}]", items.join(", "))
    };
    let rows: Vec<String> = w.iter().map(|r| format!("    {},\n", row(r))).collect();
    let text = format!(
        "//! The classifier's weights, as `tools/listen-train.rs` writes them\n//! (`cargo run --release --example listen-train`); not edited by hand.\n\nuse super::DIM;\n\n#[rustfmt::skip]\npub const MEAN: [f32; DIM] = {};\n#[rustfmt::skip]\npub const SCALE: [f32; DIM] = {};\n#[rustfmt::skip]\npub const W: [[f32; DIM]; 5] = [\n{}];\n#[rustfmt::skip]\npub const B: [f32; 5] = {};\n",
        row(mean),
        row(scale),
        rows.concat(),
        row(b)
    );
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/crates/toonface-core/src/speech/listen/weights.rs"
    );
    std::fs::write(path, text).expect("writes the weights");
    println!("wrote {path}");
}
