//! `toonface record` and the frames it writes: the same APNG every time,
//! the README's animation, a frame on demand.

use super::*;

pub(super) fn actl_frames(png: &[u8]) -> u32 {
    let i = png
        .windows(4)
        .position(|w| w == b"acTL")
        .expect("an animated PNG");
    u32::from_be_bytes([png[i + 4], png[i + 5], png[i + 6], png[i + 7]])
}

/// `toonface record --script SCRIPT --out OUT`, to add arguments to.
fn record(script: &std::path::Path, out: &std::path::Path) -> std::process::Command {
    let mut c = common::bin::toonface();
    c.arg("record")
        .arg("--script")
        .arg(script)
        .arg("--out")
        .arg(out);
    c
}

#[test]
pub(super) fn record_writes_the_same_animated_png_every_time() {
    let dir = std::env::temp_dir().join(format!("toonface-record-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let script = dir.join("blink.txt");
    std::fs::write(
        &script,
        "// blink, raise a brow, smile\nat 0s # 3 1 100 200\nat 100ms # Eru 0 100 # Elu 0 100\nat 300ms # Eru 100 100 # Elu 100 100\nat 500ms @ happy 100 300\nend 1s\n",
    )
    .expect("script");
    let mut outputs = Vec::new();
    // Idle behaviour is on, with the same seed each time unless told.
    let runs: [(&str, &[&str]); 4] = [
        ("a.png", &[]),
        ("b.png", &[]),
        ("c.png", &["--seed", "7"]),
        ("d.png", &["--idle", "off"]),
    ];
    for (name, extra) in runs {
        let out = dir.join(name);
        let o = record(&script, &out)
            .args(["--loop-ms", "50", "--size", "160x120"])
            .args(extra)
            .output()
            .expect("runs");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        outputs.push(std::fs::read(&out).expect("written"));
    }
    assert_eq!(outputs[0], outputs[1], "deterministic");
    assert_ne!(outputs[0], outputs[2], "another seed, other idle motion");
    // With idle off, only the @ record moves anything after 0.4 s.
    let still = apng_frames(&outputs[3]);
    assert_eq!(still[8], still[9], "nothing moves before the @ record");
    assert_ne!(still[9], still[19], "the smile of the @ record shows");
    assert_eq!(actl_frames(&outputs[0]), 20, "1 s at 50 ms per frame");
    // A bad script names file:line:col.
    std::fs::write(&script, "at 0s # 3 1 100 200\nat later # 3 1 0 0\n").expect("script");
    let o = common::bin::toonface()
        .args([
            "record",
            "--script",
            script.to_str().expect("utf8"),
            "--out",
            dir.join("bad.png").to_str().expect("utf8"),
        ])
        .output()
        .expect("runs");
    assert_eq!(o.status.code(), Some(1));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("blink.txt:2:4: expected a time"), "{e}");
    assert!(!dir.join("bad.png").exists(), "nothing written");
    // A time past the longest recording says the limit.
    std::fs::write(&script, "at 0s # 3 1 100 200\nat 700s # 3 1 0 0\n").expect("script");
    let o = common::bin::toonface()
        .args([
            "record",
            "--script",
            script.to_str().expect("utf8"),
            "--out",
        ])
        .arg(dir.join("bad.png"))
        .output()
        .expect("runs");
    assert_eq!(o.status.code(), Some(1));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("blink.txt:2:4: expected a time like 0.5s or 500ms, from 0 to 600 s (the longest record makes), found \"700s\""),
        "{e}"
    );
}

/// Every frame of an APNG, as RGBA.
pub(super) fn apng_frames(bytes: &[u8]) -> Vec<Vec<u8>> {
    let mut dec = png::Decoder::new(std::io::Cursor::new(bytes));
    dec.set_transformations(png::Transformations::EXPAND);
    let mut reader = dec.read_info().expect("PNG");
    let n = reader
        .info()
        .animation_control()
        .map(|a| a.num_frames)
        .unwrap_or(1);
    let mut frames = Vec::new();
    for _ in 0..n {
        let mut buf = vec![0; reader.output_buffer_size().expect("size")];
        let info = reader.next_frame(&mut buf).expect("frame");
        buf.truncate(info.buffer_size());
        frames.push(buf);
    }
    frames
}

/// The README's animation is a golden test of `record`: its frames match
/// `tests/images/demo.png` within the golden tolerance (mean channel
/// difference < 0.5, at most 0.1 % of pixels off by more than 24).
/// Re-bless with TOONFACE_BLESS=1.
#[test]
pub(super) fn the_readme_animation_is_what_record_makes() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let reference = root.join("tests/images/demo.png");
    let out = std::env::temp_dir().join(format!("toonface-demo-{}.png", std::process::id()));
    let o = common::bin::toonface()
        .args([
            "record",
            "--script",
            "tools/demo.script",
            "--out",
            out.to_str().expect("utf8"),
            "--loop-ms",
            "80",
            "--size",
            "200x200",
        ])
        .current_dir(root)
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let actual = std::fs::read(&out).expect("written");
    if std::env::var("TOONFACE_BLESS").is_ok_and(|v| v == "1") {
        std::fs::write(&reference, &actual).expect("bless");
        return;
    }
    let want = apng_frames(&std::fs::read(&reference).expect("tests/images/demo.png"));
    let got = apng_frames(&actual);
    assert_eq!(want.len(), got.len(), "frame count");
    assert_eq!(got.len(), 45, "3.6 s at 80 ms");
    for (i, (a, b)) in want.iter().zip(&got).enumerate() {
        let (mut sum, mut bad) = (0u64, 0usize);
        for (p, q) in a.chunks_exact(4).zip(b.chunks_exact(4)) {
            let worst = (0..3).map(|c| p[c].abs_diff(q[c])).max().unwrap_or(0);
            sum += (0..3).map(|c| p[c].abs_diff(q[c]) as u64).sum::<u64>();
            bad += (worst > 24) as usize;
        }
        let pixels = a.len() / 4;
        let mean = sum as f64 / (pixels * 3) as f64;
        if mean >= 0.5 || bad > pixels / 1000 {
            std::fs::write(root.join("tests/images/demo-actual.png"), &actual)
                .expect("write actual");
            panic!("frame {i}: mean {mean:.3}, {bad} bad pixels; see tests/images/demo-actual.png");
        }
    }
}

/// `? frame` renders the face as it is now, on demand, into one line.
#[test]
pub(super) fn a_frame_is_rendered_on_demand_as_one_line() {
    use base64::Engine as _;
    use toonface::render::Image;
    let a = Animator::start(&["--loop-ms", "20"]);
    let mut c = a.connect();
    let frame = |c: &mut Client, q: &str| -> Image {
        c.send(format!("{q}\r\n").as_bytes());
        let line = c.line();
        let mut words = line.splitn(3, ' ');
        assert_eq!(
            words.next(),
            Some("FRAME"),
            "{}",
            &line[..line.len().min(80)]
        );
        let size = words.next().expect("a size").to_string();
        let png = base64::engine::general_purpose::STANDARD
            .decode(words.next().expect("base64").trim_end())
            .expect("base64");
        let image = Image::from_png(&png).expect("a PNG");
        assert_eq!(size, format!("{}x{}", image.width, image.height));
        image
    };
    let rest = frame(&mut c, "? frame");
    assert_eq!((rest.width, rest.height), (160, 120));
    // The same pixels as the renderer draws for the rest pose.
    let face = common::load("faces/default.tfo");
    let mut r = common::renderer(toonface::render::RenderOptions::default().background);
    let expected = r
        .render(&common::pose(&face, &[], 160, 120))
        .expect("renders");
    let d = common::diff(&expected, &rest);
    assert!(d.mean < 0.5 && d.bad_pixels <= d.pixels / 1000, "{d:?}");
    // At another size, and after a move.
    c.send(b"# Mb 100 0\r\n");
    c.settle("Mb");
    let open = frame(&mut c, "? frame 320x240");
    assert_eq!((open.width, open.height), (320, 240));
    let small = frame(&mut c, "? frame");
    assert!(
        common::diff(&rest, &small).bad_pixels > 50,
        "the mouth opened"
    );
    // A bad size is an error, and the connection carries on.
    c.send(b"? frame 0x10\r\n");
    assert!(c.line().starts_with("ERR"), "a bad size");
    assert_eq!(c.ask("? state")["loop_ms"], 20.0);
}

/// What the engine refuses in a script stops `record` with the script's
/// line (exit 1, nothing written); what it warns of is printed with its
/// line, and the recording goes on.
#[test]
pub(super) fn record_reports_the_engines_refusals_and_warnings_by_line() {
    let dir = std::env::temp_dir().join(format!("toonface-record-errors-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let run = |name: &str, text: &str| {
        let script = dir.join(name);
        std::fs::write(&script, text).expect("script");
        let out = dir.join(format!("{name}.png"));
        let _ = std::fs::remove_file(&out);
        let o = record(&script, &out)
            .args(["--size", "64x64", "--idle", "off"])
            .output()
            .expect("runs");
        (o.status.code(), common::bin::text(&o.stderr), out.exists())
    };
    let (code, err, written) = run(
        "typo.txt",
        "at 0s # Elu 0 100\nat 0.1s @ smug 100 100\nend 0.5s\n",
    );
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("typo.txt:2:9: unknown expression \"smug\""),
        "{err}"
    );
    assert!(!written, "nothing is written");
    let (code, err, written) = run("range.txt", "at 0s # Brl 150 100\nend 0.3s\n");
    assert_eq!(code, Some(0), "{err}");
    assert!(
        err.contains("range.txt:1: warning: Brl: 150 is outside its range"),
        "{err}"
    );
    assert!(written);
    let _ = std::fs::remove_dir_all(&dir);
}
