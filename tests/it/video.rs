//! `record` to video through ffmpeg (tools/test installs it): MP4 and
//! WebM read back with ffprobe (codecs, size, duration), the voice in
//! them starting where the script's speech does, the mouth moving with
//! it; a missing ffmpeg and an unknown extension each an error.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

use crate::common;

const SCRIPT: &str = "at 0.5s $ \"Hello there, this is a video with a voice in it.\"\nend 3s\n";

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("toonface-video-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).expect("dir");
    d
}

fn record(dir: &Path, out: &str, extra: &[&str]) -> std::process::Output {
    let script = dir.join("s.txt");
    std::fs::write(&script, SCRIPT).expect("write");
    let out = dir.join(out);
    let mut args = vec![
        "record",
        "--script",
        script.to_str().expect("utf8"),
        "--out",
        out.to_str().expect("utf8"),
        "--size",
        "320x240",
        "--loop-ms",
        "40",
        "--idle",
        "off",
    ];
    args.extend_from_slice(extra);
    common::bin::run(&args)
}

fn probe(file: &Path) -> Value {
    let out = Command::new("ffprobe")
        .args([
            "-v",
            "error",
            "-show_streams",
            "-show_format",
            "-of",
            "json",
        ])
        .arg(file)
        .output()
        .expect("ffprobe runs (apt-get install ffmpeg)");
    serde_json::from_slice(&out.stdout).expect("ffprobe's JSON")
}

/// Seconds from the start to the first of 5 ms windows louder than
/// -40 dBFS, in the audio ffmpeg decodes from `file`.
fn onset(file: &Path) -> f64 {
    let out = Command::new("ffmpeg")
        .args(["-v", "error", "-i"])
        .arg(file)
        .args(["-vn", "-ac", "1", "-ar", "24000", "-f", "s16le", "-"])
        .output()
        .expect("ffmpeg runs");
    let s: Vec<i16> = out
        .stdout
        .chunks_exact(2)
        .map(|b| i16::from_le_bytes([b[0], b[1]]))
        .collect();
    let w = 120;
    let k = s
        .chunks(w)
        .position(|c| {
            (c.iter().map(|&v| (v as f64).powi(2)).sum::<f64>() / c.len() as f64).sqrt() > 327.0
        })
        .expect("a voice");
    (k * w) as f64 / 24000.0
}

/// Seconds to the first video frame that differs from the first one (the
/// mouth opening: the face is still otherwise).
fn first_motion(file: &Path) -> f64 {
    let out = Command::new("ffmpeg")
        .args(["-v", "error", "-i"])
        .arg(file)
        .args(["-an", "-f", "rawvideo", "-pix_fmt", "gray", "-"])
        .output()
        .expect("ffmpeg runs");
    let size = 320 * 240;
    let frames: Vec<&[u8]> = out.stdout.chunks_exact(size).collect();
    let fps = 25.0;
    let k = frames
        .iter()
        .position(|f| {
            f.iter()
                .zip(frames[0])
                .filter(|(a, b)| a.abs_diff(**b) > 40)
                .count()
                > 20
        })
        .expect("the mouth moves");
    k as f64 / fps
}

/// The first frame of `file` as RGB, decoded by ffmpeg (which reads the
/// colour tags).
fn first_frame(file: &Path) -> Vec<u8> {
    let out = Command::new("ffmpeg")
        .args(["-v", "error", "-i"])
        .arg(file)
        .args(["-frames:v", "1", "-f", "rawvideo", "-pix_fmt", "rgb24", "-"])
        .output()
        .expect("ffmpeg runs");
    out.stdout
}

/// The APNG's first frame as RGB.
fn first_apng_frame(file: &Path) -> Vec<u8> {
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(file).expect("the APNG"),
    ));
    let mut reader = decoder.read_info().expect("a PNG");
    let mut rgba = vec![0; reader.output_buffer_size().expect("a size")];
    reader.next_frame(&mut rgba).expect("a frame");
    rgba.chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect()
}

/// The video shows the colours the APNG has: the frames converted to
/// BT.709 YUV, and tagged so, decode to within a few levels of them.
fn assert_colours_match(file: &str, video: &[u8], apng: &[u8]) {
    assert_eq!(video.len(), apng.len(), "{file}: frame size");
    let diff: Vec<u32> = video
        .iter()
        .zip(apng)
        .map(|(a, b)| a.abs_diff(*b) as u32)
        .collect();
    let mean = diff.iter().sum::<u32>() as f64 / diff.len() as f64;
    let within = diff.iter().filter(|&&d| d <= 6).count() as f64 / diff.len() as f64;
    eprintln!(
        "{file}: colours {mean:.2} levels from the APNG's on average, {:.1} % within 6",
        within * 100.0
    );
    assert!(
        mean <= 2.0 && within >= 0.97,
        "{file}: mean {mean:.2}, within 6: {within:.3}"
    );
    // The background, a flat colour, exactly as drawn give or take two.
    let bg = |f: &[u8]| [f[0], f[1], f[2]];
    assert!(
        bg(video)
            .iter()
            .zip(bg(apng))
            .all(|(a, b)| a.abs_diff(b) <= 2),
        "{file}: background {:?}, drawn {:?}",
        bg(video),
        bg(apng)
    );
}

#[test]
fn mp4_and_webm_carry_the_picture_and_the_voice_in_sync() {
    let d = dir("ok");
    let apng = record(&d, "ref.png", &[]);
    assert!(apng.status.success(), "{}", common::bin::text(&apng.stderr));
    let reference = onset(&d.join("ref.wav"));
    let drawn = first_apng_frame(&d.join("ref.png"));
    for (file, video, audio) in [("talk.mp4", "h264", "aac"), ("talk.webm", "vp9", "opus")] {
        let out = record(&d, file, &[]);
        assert!(
            out.status.success(),
            "{file}: {}",
            common::bin::text(&out.stderr)
        );
        let p = probe(&d.join(file));
        let streams = p["streams"].as_array().expect("streams");
        let v = streams
            .iter()
            .find(|s| s["codec_type"] == "video")
            .expect("a video stream");
        let a = streams
            .iter()
            .find(|s| s["codec_type"] == "audio")
            .expect("an audio stream");
        assert_eq!(
            (v["codec_name"].as_str(), a["codec_name"].as_str()),
            (Some(video), Some(audio)),
            "{file}"
        );
        assert_eq!(
            (v["width"].as_u64(), v["height"].as_u64()),
            (Some(320), Some(240))
        );
        assert_eq!(v["pix_fmt"], "yuv420p");
        assert_eq!(
            (v["color_space"].as_str(), v["color_range"].as_str()),
            (Some("bt709"), Some("tv")),
            "{file}: colour tags"
        );
        assert_colours_match(file, &first_frame(&d.join(file)), &drawn);
        let duration: f64 = p["format"]["duration"]
            .as_str()
            .expect("a duration")
            .parse()
            .expect("seconds");
        assert!(
            (duration - 3.0).abs() <= 0.04 + 1e-6,
            "{file}: {duration} s"
        );
        let sound = onset(&d.join(file));
        let mouth = first_motion(&d.join(file));
        eprintln!(
            "{file}: voice starts at {sound:.3} s (the WAV's at {reference:.3} s), the mouth first moves at {mouth:.3} s"
        );
        assert!(
            (sound - reference).abs() <= 0.040,
            "{file}: voice at {sound:.3} s, the script's at {reference:.3} s"
        );
        assert!(
            (mouth - sound).abs() <= 0.080,
            "{file}: the mouth at {mouth:.3} s, the voice at {sound:.3} s"
        );
    }
    // A frame rate of its own, resampled: 30 fps for 3 s.
    let out = record(&d, "fast.mp4", &["--fps", "30"]);
    assert!(out.status.success(), "{}", common::bin::text(&out.stderr));
    let p = probe(&d.join("fast.mp4"));
    let v = &p["streams"][0];
    assert_eq!(v["r_frame_rate"], "30/1");
    assert_eq!(v["nb_frames"], "90");
    // Its progress counts the video's frames, not the loops (75).
    let err = common::bin::text(&out.stderr);
    assert!(err.contains("record: 90/90 frames (100 %)"), "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn an_unknown_extension_and_a_missing_ffmpeg_are_errors_and_write_nothing() {
    let d = dir("bad");
    let out = record(&d, "talk.avi", &[]);
    assert_eq!(out.status.code(), Some(1));
    let err = common::bin::text(&out.stderr);
    assert!(
        err.contains(".avi is not a format record writes") && err.contains(".webm"),
        "{err}"
    );
    assert!(!d.join("talk.avi").exists());
    // No ffmpeg on PATH.
    let script = d.join("s.txt");
    let out = common::bin::toonface()
        .args([
            "record",
            "--script",
            script.to_str().expect("utf8"),
            "--out",
        ])
        .arg(d.join("talk.mp4"))
        .env("PATH", &d)
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(1));
    let err = common::bin::text(&out.stderr);
    assert!(
        err.contains("needs ffmpeg on PATH") && err.contains("apt-get install ffmpeg"),
        "{err}"
    );
    assert!(!d.join("talk.mp4").exists());
    assert_eq!(
        std::fs::read_dir(&d).expect("dir").count(),
        1,
        "only the script is there"
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// Progress: a bar on a terminal (tmux), plain lines otherwise, nothing
/// with --quiet.
#[test]
fn record_shows_its_progress() {
    let d = dir("progress");
    let out = record(&d, "p.png", &[]);
    let err = common::bin::text(&out.stderr);
    assert!(err.contains("record: 75/75 frames (100 %)"), "{err}");
    // --quiet: no progress and no INFO lines, only warnings and errors.
    let script = d.join("s.txt");
    let quiet = common::bin::toonface()
        .args(["record", "--quiet", "--script"])
        .arg(&script)
        .arg("--out")
        .arg(d.join("q.png"))
        .args(["--size", "320x240", "--loop-ms", "40"])
        .env_remove("RUST_LOG")
        .output()
        .expect("runs");
    assert!(quiet.status.success());
    let err = common::bin::text(&quiet.stderr);
    assert!(!err.contains("record:") && !err.contains("INFO"), "{err}");
    let loud = common::bin::toonface()
        .args(["record", "--script"])
        .arg(&script)
        .arg("--out")
        .arg(d.join("l.png"))
        .args(["--size", "320x240", "--loop-ms", "40"])
        .env_remove("RUST_LOG")
        .output()
        .expect("runs");
    assert!(
        common::bin::text(&loud.stderr).contains("INFO"),
        "without --quiet INFO lines are logged"
    );
    // On a terminal: indicatif's bar, left at its end.
    let cmd = format!(
        "{} record --script {} --out {} --size 320x240 --loop-ms 40; sleep 10",
        common::bin::PATH,
        script.display(),
        d.join("t.mp4").display()
    );
    let session = common::tmux::Tmux::start("toonface-progress", (100, 10), &[&cmd]);
    let t = std::time::Instant::now();
    let screen = loop {
        let s = session.screen();
        if s.contains("75/75 frames") || t.elapsed() > std::time::Duration::from_secs(20) {
            break s;
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    };
    drop(session);
    assert!(
        screen.contains("75/75 frames") && screen.contains("ETA"),
        "{screen}"
    );
    assert!(screen.contains('█'), "a bar: {screen}");
    let _ = std::fs::remove_dir_all(&d);
}

/// What `record` tells its progress: after each frame drawn, how many
/// the encoder has taken (never more than are drawn, never going back),
/// and at the end all of them.
#[test]
fn progress_counts_the_frames_encoded() {
    use toonface::app::record::{RecordOptions, parse_script, record};
    use toonface::stage::Member;
    let cast = Member::side_by_side(vec![("Default".into(), toonface::Face::default_face())]);
    let script = parse_script("at 0.2s # 3 1 100 300\nend 1s\n", "p.txt").expect("script");
    let options = RecordOptions {
        loop_us: 40_000,
        view: toonface::View {
            width: 320,
            height: 240,
            scale: 1.0,
        },
        render: common::options(common::BACKGROUND),
        idle: Default::default(),
        voice: None,
        clips: None,
    };
    let mut told = Vec::new();
    record(&cast, &script, &options, &mut |done, total| {
        told.push((done, total))
    })
    .expect("records");
    let frames = 25;
    assert_eq!(told.len(), frames + 1, "once a frame, and once at the end");
    assert_eq!(told.last(), Some(&(frames as u64, frames as u64)));
    for (drawn, w) in told.iter().enumerate().take(frames) {
        assert_eq!(w.1, frames as u64);
        assert!(w.0 <= drawn as u64 + 1, "{drawn}: {w:?}");
    }
    assert!(told.windows(2).all(|w| w[0].0 <= w[1].0), "{told:?}");
}
