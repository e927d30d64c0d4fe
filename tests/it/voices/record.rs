//! `record` with audio voices: clips, a script's stream and a clip's marks,
//! on a stage, into the video's sound, each mouth with its voice.

use base64::Engine as _;

use super::*;

/// A recording of kit (left) and the professor (right) playing `script`
/// with the clips of `dir`, 320×160 at 25 fps: its sound and its frames.
struct Recorded {
    /// Mono at 16 kHz.
    sound: Vec<f64>,
    frames: Vec<Vec<u8>>,
}

impl Recorded {
    fn of(dir: &std::path::Path, script: &std::path::Path, name: &str) -> Recorded {
        let video = dir.join(name);
        let out = common::bin::run(&[
            "record",
            "--face",
            "kit=faces/kit.tfo",
            "--face",
            "prof=faces/professor.tfo",
            "--clips",
            dir.to_str().unwrap(),
            "--speech",
            "none",
            "--script",
            script.to_str().unwrap(),
            "--out",
            video.to_str().unwrap(),
            "--size",
            "320x160",
            "--loop-ms",
            "40",
            "--idle",
            "off",
        ]);
        assert!(out.status.success(), "{}", common::bin::text(&out.stderr));
        let pcm = std::process::Command::new("ffmpeg")
            .args(["-v", "error", "-i"])
            .arg(&video)
            .args(["-vn", "-ac", "1", "-ar", "16000", "-f", "s16le", "-"])
            .output()
            .expect("ffmpeg runs")
            .stdout;
        Recorded {
            sound: pcm
                .chunks_exact(2)
                .map(|b| i16::from_le_bytes([b[0], b[1]]) as f64)
                .collect(),
            frames: gray_frames(&video, (320, 160)),
        }
    }

    /// The sound's mean power from `a` s to `b` s.
    fn energy(&self, a: f64, b: f64) -> f64 {
        let s = &self.sound;
        let part = &s[(a * 16_000.0) as usize..((b * 16_000.0) as usize).min(s.len())];
        part.iter().map(|v| v * v).sum::<f64>() / part.len().max(1) as f64
    }

    /// Whether a frame from `from` s to `to` s differs from the first in
    /// the left (kit's) or right (the professor's) half.
    fn moved_during(&self, from: f64, to: f64, left: bool) -> bool {
        let x0 = if left { 0 } else { 160 };
        let first = &self.frames[0];
        ((from / 0.04) as usize..(to / 0.04) as usize).any(|k| {
            (0..160)
                .flat_map(|y| (x0..x0 + 160).map(move |x| y * 320 + x))
                .filter(|&i| first[i].abs_diff(self.frames[k][i]) > 40)
                .count()
                > 20
        })
    }
}

/// A stage in `record`: two faces play clips that overlap; the video's
/// sound carries both, and each face's mouth moves while its own clip
/// sounds, the other's while its own does.
#[test]
fn record_plays_each_faces_clip_on_a_stage_into_the_mix() {
    let (dir, rate, samples) = clips("stage");
    let length = samples.len() as f64 / rate as f64;
    let script = dir.join("two.txt");
    let second = 1.0 + length - 0.8;
    std::fs::write(
        &script,
        format!(
            "face kit\nat 1.0s & hello.wav\nface prof\nat {second:.2}s & hello.wav\nend {:.2}s\n",
            second + length + 0.5
        ),
    )
    .expect("writes");
    let v = Recorded::of(&dir, &script, "two.mp4");
    let energy = |a, b| v.energy(a, b);
    // The sound: each voice where its face speaks, both where they overlap.
    let quiet = energy(0.1, 0.9);
    let first = energy(1.1, second - 0.05);
    let last = energy(1.0 + length + 0.05, second + length - 0.1);
    eprintln!("mix: silence {quiet:.0}, kit's clip {first:.0}, the professor's {last:.0}");
    assert!(first > 100.0 * quiet.max(1.0) && last > 100.0 * quiet.max(1.0));
    // The mouths: kit is the left half, the professor the right.
    let during = |a, b, left| v.moved_during(a, b, left);
    assert!(during(1.0, second, true), "kit's mouth moves with its clip");
    assert!(!during(0.0, 0.95, true) && !during(0.0, second - 0.05, false));
    assert!(
        during(1.0 + length, second + length, false),
        "the professor's mouth moves with its clip"
    );
    let _ = std::fs::remove_dir_all(dir);
}

/// `record` on a stage with the other two audio voices: kit streams a
/// voice (a script's `&<`, `&=` lines every 20 ms, `&.`), the professor
/// plays a clip with its own speech marks; both are in the sound, each
/// mouth moves while its own voice sounds.
#[test]
fn record_plays_a_stream_and_a_clip_with_marks_on_a_stage() {
    let (dir, rate, samples) = clips("rec-stream");
    let length = samples.len() as f64 / rate as f64;
    // The professor's marks: a few shapes over the clip's length.
    let marks: String = (0..(length * 10.0) as usize)
        .map(|k| {
            let v = ["a", "p", "o", "E", "s"][k % 5];
            format!(
                "{{\"time\":{},\"type\":\"viseme\",\"value\":\"{v}\"}}\n",
                k * 100
            )
        })
        .collect();
    std::fs::write(dir.join("hello.marks"), marks).expect("writes");
    let mut script = format!("face kit\nat 0.30s &< {rate} 1 s16\n");
    let chunk = rate as usize / 50;
    for (k, piece) in samples.chunks(chunk).enumerate() {
        let bytes: Vec<u8> = piece.iter().flat_map(|s| s.to_le_bytes()).collect();
        let b64 = base64::engine::general_purpose::STANDARD.encode(bytes);
        script.push_str(&format!("at {:.2}s &= {b64}\n", 0.30 + 0.02 * k as f64));
    }
    let stream_end = 0.30 + 0.02 * samples.chunks(chunk).count() as f64;
    script.push_str(&format!("at {stream_end:.2}s &.\n"));
    let second = 0.3 + length + 0.5;
    script.push_str(&format!(
        "face prof\nat {second:.2}s & hello.wav\nend {:.2}s\n",
        second + length + 0.4
    ));
    let path = dir.join("both.txt");
    std::fs::write(&path, script).expect("writes");
    let v = Recorded::of(&dir, &path, "both.mp4");
    let energy = |a, b| v.energy(a, b);
    let (quiet, kit, prof) = (
        energy(0.0, 0.25),
        energy(0.4, 0.3 + length - 0.1),
        energy(second + 0.1, second + length - 0.1),
    );
    eprintln!("record: silence {quiet:.0}, kit's stream {kit:.0}, the professor's clip {prof:.0}");
    assert!(kit > 100.0 * quiet.max(1.0) && prof > 100.0 * quiet.max(1.0));
    assert!(
        energy(0.3 + length + 0.1, second - 0.05) < kit / 100.0,
        "silence between"
    );
    let during = |a, b, left| v.moved_during(a, b, left);
    assert!(!during(0.0, 0.28, true), "kit is still before its stream");
    assert!(
        during(0.3, 0.3 + length, true),
        "kit's mouth moves with its stream"
    );
    assert!(!during(0.0, second - 0.05, false), "the professor waits");
    assert!(
        during(second, second + length, false),
        "the professor's mouth moves by its marks"
    );
    let _ = std::fs::remove_dir_all(dir);
}
