//! Benchmark: the Animator's latency and loop jitter, headless on the
//! default Vulkan device (lavapipe here), calm and under a flood.
//!
//! `cargo bench --bench animator`. Starts `toonface run --headless` at the
//! default loop time (1000/60 ms), 1920×1080 (headless, frames are only
//! rendered for `? frame`).
//!
//! `-- stage` runs S alone, `-- kiosk` S and K, `-- windowed` the windowed
//! latency of 1 alone, `-- creatures` the cat and the dog (a nose, ears,
//! swaying parts) against the default face: idle CPU and the kiosk's
//! frames a second with the head turning. `TOONFACE_BENCH_BASELINE=PATH[:PATH]` names older
//! `toonface` builds to run S, K and the windowed latency with too, in two
//! rounds taken in turn.
//!
//! S. A stage of one, two and four faces: a whole frame's draw and
//!    present time (fullscreen on Xvfb, redrawing every loop), idle CPU
//!    with idle life on, and the latency of one face's records while
//!    another face speaks, each as a ratio to one face in the same run.
//! K. The 1920×1080 fullscreen kiosk on Xvfb, still, speaking and with
//!    the head moving, on the swapchain and the shared-memory paths:
//!    frames presented a second (target 60 with the head moving), late
//!    loops, draw and present times, CPU with the X server.
//! 0. CPU: the share of a core the animator uses over 10 s with nothing
//!    moving (idle off), with idle life on, and speaking continuously;
//!    headless, and where Xvfb is installed in a 1920×1080 fullscreen
//!    window on Xvfb, the X server's share counted too (target under 3 %
//!    with nothing moving).
//! 1. Calm: one client sends a motor record every 37 ms for 10 s, then
//!    reads `? stats`: latency from a record's arrival to the end of the
//!    frame that shows its first slice (target: p99 at most one loop time
//!    plus 5 ms), loop jitter (how late each loop wakes past its
//!    deadline) and late loops; then the same in a fullscreen window on
//!    Xvfb, with the time to draw and present.
//! 2. Floods, each for 3 s: one client sends `?stats` (then motor records,
//!    then `$` speech) as fast as its socket takes them, never reading,
//!    while another goes on as in the calm run and times its own `? state`.
//!    Printed: frames kept against the loops due (target: at least 95 %),
//!    the other client's record latency against the calm run's, its worst
//!    query (target: one loop plus 50 ms), and the animator's RSS growth.

use std::io::Write;
use std::net::TcpStream;
use std::time::{Duration, Instant};

use serde_json::Value;

#[path = "xvfb.rs"]
#[allow(dead_code)] // presented() and fps_of() serve the other benchmarks.
mod xvfb;

#[path = "live.rs"]
#[allow(dead_code)] // ask_line() serves the soak benchmark.
mod live;
use live::{Animator, Client, cpu_seconds};

/// Percent of one core used by `pids` over `secs`, while `during` runs
/// (it is called every 100 ms).
fn cpu_percent(pids: &[u32], secs: f64, mut during: impl FnMut()) -> f64 {
    let before: f64 = pids.iter().map(|p| cpu_seconds(*p)).sum();
    let t = Instant::now();
    while t.elapsed().as_secs_f64() < secs {
        during();
        std::thread::sleep(Duration::from_millis(100));
    }
    let used: f64 = pids.iter().map(|p| cpu_seconds(*p)).sum::<f64>() - before;
    100.0 * used / t.elapsed().as_secs_f64()
}

/// The animator's CPU in each state, headless and (with Xvfb) windowed.
fn cpu() {
    const SECS: f64 = 10.0;
    let sentence = "$+ \"Good morning everybody, my name is Toonface and I am very happy to be speaking with all of you today about animated faces.\"";
    let states: [(&str, &[&str], bool); 3] = [
        ("nothing moving (idle off)", &["--idle", "off"], false),
        ("idle life on", &[], false),
        ("speaking continuously (idle off)", &["--idle", "off"], true),
    ];
    let screen = xvfb::Screen::start(1920, 1080).ok();
    let xpid = screen.as_ref().map(|s| s.pid());
    for (name, args, speak) in states {
        let mut line = format!("  CPU, {name}:");
        let mut modes: Vec<(&str, Vec<&str>, Option<&str>)> =
            vec![("headless", vec!["--headless"], None)];
        if let Some(s) = &screen {
            modes.push((
                "fullscreen window on Xvfb",
                vec!["--fullscreen"],
                Some(s.display.as_str()),
            ));
        }
        for (mode, extra, display) in modes {
            let mut all: Vec<&str> = extra.clone();
            all.extend_from_slice(args);
            let a = Animator::with(&all, display);
            let mut c = Client::new(&a.addr);
            std::thread::sleep(Duration::from_secs(2));
            let mut pids = vec![a.child.id()];
            let mut talk = || {
                if speak && c.ask("? state")["speech"]["queued"].as_u64().unwrap_or(0) < 2 {
                    write!(c.w, "{sentence}\r\n").expect("writes");
                }
            };
            let mut stats = Client::new(&a.addr);
            let before = stats.ask("? stats");
            let own = cpu_percent(&pids, SECS, &mut talk);
            line += &format!(" {mode} {own:.1} %");
            if let (Some(x), Some(_)) = (xpid, display) {
                pids.push(x);
                let both = cpu_percent(&pids, SECS, &mut talk);
                line += &format!(" (with the X server {both:.1} %)");
            }
            let after = stats.ask("? stats");
            let delta = |k: &str| after[k].as_u64().unwrap_or(0) - before[k].as_u64().unwrap_or(0);
            line += &format!(", {} of {} loops late;", delta("late"), delta("frame"));
        }
        println!("{line}");
    }
}

/// This build, and those `TOONFACE_BENCH_BASELINE=PATH[:PATH]` names; and
/// how many rounds to take them in turn (one with no baseline, else 2).
fn builds() -> (Vec<String>, usize) {
    let mut bins = vec![env!("CARGO_BIN_EXE_toonface").to_string()];
    let baselines = std::env::var("TOONFACE_BENCH_BASELINE").unwrap_or_default();
    bins.extend(
        baselines
            .split(':')
            .filter(|p| !p.is_empty())
            .map(String::from),
    );
    let rounds = if bins.len() > 1 { 2 } else { 1 };
    (bins, rounds)
}

/// The calm run's latency in a fullscreen window on Xvfb, where each
/// loop's changes are drawn and presented, for each of the [`builds`].
fn windowed_latency() {
    let Ok(screen) = xvfb::Screen::start(1920, 1080) else {
        return println!("  windowed latency: not measured (no Xvfb)");
    };
    let (bins, rounds) = builds();
    for _ in 0..rounds {
        for bin in &bins {
            let a = Animator::of(
                bin,
                &["--fullscreen", "--idle", "off"],
                Some(&screen.display),
            );
            let mut c = Client::new(&a.addr);
            std::thread::sleep(Duration::from_secs(2));
            c.steady(10);
            let s = c.ask("? stats");
            let bound = s["loop_ms"].as_f64().unwrap_or(0.0) + 5.0;
            let p99 = s["latency_ms"]["p99"].as_f64().unwrap_or(f64::NAN);
            let who = if rounds > 1 {
                format!(" {bin}")
            } else {
                String::new()
            };
            println!(
                "  windowed (1920x1080 fullscreen on Xvfb){who}: latency p50 {} ms, p99 {p99} ms (target <= {bound:.2}: {}); draw + present p50 {} ms, p99 {} ms; frames {}, late {}",
                s["latency_ms"]["p50"],
                if p99 <= bound { "met" } else { "NOT met" },
                s["render_ms"]["p50"],
                s["render_ms"]["p99"],
                s["frame"],
                s["late"]
            );
        }
    }
}

/// The 1920x1080 fullscreen kiosk on Xvfb for 10 s in three states:
/// still (idle off), speaking, and with the whole head turning and nodding
/// every half second: frames presented a second (target 60 with the head
/// moving), late loops, draw + present time, and the CPU of the animator
/// and the X server. `bin` is the build, `args` picks the present path.
fn kiosk(bin: &str, path: &str, args: &[&str]) {
    const SECS: f64 = 10.0;
    let Ok(screen) = xvfb::Screen::start(1920, 1080) else {
        return println!("  kiosk: not measured (no Xvfb)");
    };
    let sentence = "$+ \"Good morning everybody, my name is Toonface and I am very happy to be speaking with all of you today about animated faces.\"";
    for state in ["still", "speaking", "head turning and nodding every 0.5 s"] {
        let mut all = vec!["--fullscreen", "--idle", "off"];
        all.extend_from_slice(args);
        let a = Animator::of(bin, &all, Some(&screen.display));
        let mut c = Client::new(&a.addr);
        std::thread::sleep(Duration::from_secs(2));
        let before = c.ask("? stats");
        let mut k = 0u32;
        let mut last = Instant::now() - Duration::from_secs(1);
        let cpu = cpu_percent(&[a.child.id(), screen.pid()], SECS, || {
            if state == "speaking" && c.ask("? state")["speech"]["queued"].as_u64() < Some(2) {
                write!(c.w, "{sentence}\r\n").expect("writes");
            }
            if state.starts_with("head") && last.elapsed() >= Duration::from_millis(500) {
                last = Instant::now();
                let (h, v) = [(20, 10), (-20, -10), (10, -12), (-10, 12)][k as usize % 4];
                // Each move lasts until the next starts: the head never rests.
                write!(c.w, "# Hh {h} 500 # Hv {v} 500\r\n").expect("writes");
                k += 1;
            }
        });
        let after = c.ask("? stats");
        let delta =
            |key: &str| after[key].as_u64().unwrap_or(0) - before[key].as_u64().unwrap_or(0);
        // Each frame that reached the screen is a render_ms sample.
        let samples = |s: &Value| s["render_ms"]["samples"].as_u64().unwrap_or(0);
        let presented = samples(&after) - samples(&before);
        let times = if presented > 0 {
            format!(
                "draw + present p50 {} ms p99 {} ms",
                after["render_ms"]["p50"], after["render_ms"]["p99"]
            )
        } else {
            "nothing to draw".into()
        };
        println!(
            "  kiosk ({path}), {state}: {:.1} frames presented a second, {} of {} loops late, {times}, CPU with the X server {cpu:.1} %",
            presented as f64 / SECS,
            delta("late"),
            delta("frame"),
        );
    }
}

/// The faces of an `n`-face stage, as `run` arguments.
fn cast(n: usize) -> Vec<String> {
    let files = [
        "faces/kit.tfo",
        "faces/professor.tfo",
        "default",
        "faces/robot.tfo",
    ];
    files[..n]
        .iter()
        .flat_map(|f| ["--face".to_string(), f.to_string()])
        .collect()
}

/// A stage of one, two and four faces at 1920x1080 on `bin`: the frame
/// time of a whole frame (fullscreen on Xvfb, redrawing every loop), idle
/// CPU with idle life on (headless), and the record latency of one face's
/// client while another face speaks, each against one face in the same
/// run.
fn stage(bin: &str) {
    const SECS: f64 = 5.0;
    let screen = xvfb::Screen::start(1920, 1080).ok();
    let mut reference: Option<(f64, f64, f64)> = None;
    let mut window_ref: Option<f64> = None;
    for n in [1, 2, 4] {
        let faces = cast(n);
        let mut args: Vec<&str> = faces.iter().map(String::as_str).collect();
        args.extend(["--headless"]);
        let a = Animator::of(bin, &args, None);
        std::thread::sleep(Duration::from_secs(2));
        let cpu = cpu_percent(&[a.child.id()], SECS, || {});
        drop(a);
        let mut args: Vec<&str> = faces.iter().map(String::as_str).collect();
        args.extend(["--headless", "--idle", "off"]);
        let a = Animator::of(bin, &args, None);
        let mut c = Client::new(&a.addr);
        let mut talker = Client::new(&a.addr);
        if n > 1 {
            write!(talker.w, "! face professor\r\n").expect("writes");
        }
        std::thread::sleep(Duration::from_secs(1));
        let sentence = "$+ \"Good morning everybody, my name is Toonface and I am very happy to be speaking with all of you today.\"";
        let talk = std::thread::spawn(move || {
            let t = Instant::now();
            while t.elapsed() < Duration::from_secs(6) {
                if talker.ask("? state")["speech"]["queued"]
                    .as_u64()
                    .unwrap_or(0)
                    < 2
                {
                    write!(talker.w, "{sentence}\r\n").expect("writes");
                }
                std::thread::sleep(Duration::from_millis(200));
            }
        });
        c.steady(5);
        let p99 = c.ask("? stats")["latency_ms"]["p99"]
            .as_f64()
            .unwrap_or(f64::NAN);
        let _ = talk.join();
        drop(a);
        let frame_ms = screen.as_ref().map_or(f64::NAN, |s| {
            let mut args: Vec<&str> = faces.iter().map(String::as_str).collect();
            args.extend(["--fullscreen", "--redraw", "always", "--idle", "on"]);
            let a = Animator::of(bin, &args, Some(s.display.as_str()));
            let mut c = Client::new(&a.addr);
            std::thread::sleep(Duration::from_secs(3));
            c.ask("? stats")["render_ms"]["p50"]
                .as_f64()
                .unwrap_or(f64::NAN)
        });
        // Idle in a window, drawing only what changes: the animator and
        // the X server.
        let windowed = screen.as_ref().map_or(f64::NAN, |s| {
            let mut args: Vec<&str> = faces.iter().map(String::as_str).collect();
            args.extend(["--fullscreen", "--idle", "on"]);
            let a = Animator::of(bin, &args, Some(s.display.as_str()));
            std::thread::sleep(Duration::from_secs(2));
            cpu_percent(&[a.child.id(), s.pid()], SECS, || {})
        });
        let (f1, c1, l1) = *reference.get_or_insert((frame_ms, cpu, p99));
        let w1 = *window_ref.get_or_insert(windowed);
        let speaking = if n > 1 {
            "another face speaking"
        } else {
            "the face speaking"
        };
        println!(
            "  stage of {n}: whole frame (draw + present, fullscreen on Xvfb) p50 {frame_ms:.2} ms ({:.2}x one face); idle CPU, idle life on: headless {cpu:.1} % ({:.2}x), fullscreen with the X server {windowed:.1} % ({:.2}x); record latency p99 with {speaking} {p99} ms ({:.2}x)",
            frame_ms / f1,
            cpu / c1,
            windowed / w1,
            p99 / l1
        );
    }
}

/// Faces with a nose, ears and swaying parts against the default face,
/// in the same run: idle CPU with idle life on (headless, and fullscreen
/// on Xvfb with the X server), and the fullscreen kiosk's frames a second
/// with the head turning every half second (what sways swings all the
/// time) on the swapchain path.
fn creatures() {
    const SECS: f64 = 10.0;
    let screen = xvfb::Screen::start(1920, 1080).ok();
    let mut first: Option<(f64, f64, f64)> = None;
    // The cat and the dog with nothing swaying: what the springs cost
    // apart from the faces' own polygons.
    let still = |name: &str| {
        let text = std::fs::read_to_string(format!("faces/{name}.tfo")).expect("a face");
        let text: String = text
            .lines()
            .filter(|l| !l.starts_with("sway = "))
            .map(|l| format!("{l}\n"))
            .collect();
        let path = std::env::temp_dir().join(format!("{name}-without-sway.tfo"));
        std::fs::write(&path, text).expect("writes");
        path.display().to_string()
    };
    let (cat_still, dog_still) = (still("cat"), still("dog"));
    let faces = [
        "default",
        "faces/cat.tfo",
        cat_still.as_str(),
        "faces/dog.tfo",
        dog_still.as_str(),
    ];
    for face in faces {
        let idle = |extra: &[&str], display: Option<&str>, with_x: Option<u32>| {
            let mut args = vec!["--face", face, "--idle", "on"];
            args.extend_from_slice(extra);
            let a = Animator::with(&args, display);
            std::thread::sleep(Duration::from_secs(2));
            let mut pids = vec![a.child.id()];
            pids.extend(with_x);
            cpu_percent(&pids, SECS, || {})
        };
        let headless = idle(&["--headless"], None, None);
        let (windowed, fps) = match &screen {
            Some(s) => {
                let w = idle(&["--fullscreen"], Some(&s.display), Some(s.pid()));
                let args = [
                    "--face",
                    face,
                    "--fullscreen",
                    "--idle",
                    "off",
                    "--present",
                    "swapchain",
                ];
                let a = Animator::with(&args, Some(&s.display));
                let mut c = Client::new(&a.addr);
                std::thread::sleep(Duration::from_secs(2));
                let before = c.ask("? stats");
                let (mut k, mut last) = (0usize, Instant::now() - Duration::from_secs(1));
                let t = Instant::now();
                while t.elapsed().as_secs_f64() < SECS {
                    if last.elapsed() >= Duration::from_millis(500) {
                        last = Instant::now();
                        let h = [20, -20][k % 2];
                        write!(c.w, "# Hh {h} 200\r\n").expect("writes");
                        k += 1;
                    }
                    std::thread::sleep(Duration::from_millis(20));
                }
                let after = c.ask("? stats");
                let samples = |s: &Value| s["render_ms"]["samples"].as_u64().unwrap_or(0);
                let fps = (samples(&after) - samples(&before)) as f64 / t.elapsed().as_secs_f64();
                let late =
                    after["late"].as_u64().unwrap_or(0) - before["late"].as_u64().unwrap_or(0);
                let loops =
                    after["frame"].as_u64().unwrap_or(0) - before["frame"].as_u64().unwrap_or(0);
                print!(
                    "  ({face}, head turning: {late} of {loops} loops late, draw + present p50 {} ms p99 {} ms)",
                    after["render_ms"]["p50"], after["render_ms"]["p99"]
                );
                (w, fps)
            }
            None => (f64::NAN, f64::NAN),
        };
        println!();
        let (h0, w0, f0) = *first.get_or_insert((headless, windowed, fps));
        println!(
            "  {face}: idle CPU, idle life on: headless {headless:.1} % ({:.2}x the default face), fullscreen with the X server {windowed:.1} % ({:.2}x); kiosk with the head turning every 0.5 s: {fps:.1} frames presented a second ({:.2}x)",
            headless / h0,
            windowed / w0,
            fps / f0
        );
    }
}

fn main() {
    // `cargo bench --bench animator -- windowed`: the windowed latency alone.
    if std::env::args().any(|a| a == "windowed") {
        return windowed_latency();
    }
    // `cargo bench --bench animator -- creatures`: the swaying faces alone.
    if std::env::args().any(|a| a == "creatures") {
        println!("creatures against the default face (1920x1080, 10 s each):");
        return creatures();
    }
    println!("stage (several faces on one clock), 1920x1080:");
    let (bins, rounds) = builds();
    for _ in 0..rounds {
        for bin in &bins {
            if bins.len() > 1 {
                println!(" {bin}:");
            }
            stage(bin);
        }
    }
    // `cargo bench --bench animator -- stage`: the stage alone.
    if std::env::args().any(|a| a == "stage") {
        return;
    }
    println!("kiosk (1920x1080 fullscreen on Xvfb, 10 s each):");
    let (bins, rounds) = builds();
    for _ in 0..rounds {
        for bin in &bins {
            if bins.len() > 1 {
                println!(" {bin}:");
            }
            kiosk(bin, "Vulkan swapchain", &["--present", "swapchain"]);
            kiosk(bin, "shared memory, softbuffer", &["--present", "software"]);
        }
    }
    // `cargo bench --bench animator -- kiosk`: the stage and the kiosk.
    if std::env::args().any(|a| a == "kiosk") {
        return;
    }
    cpu();
    let a = Animator::start();
    let mut c = Client::new(&a.addr);
    // Let the renderer warm up before measuring.
    std::thread::sleep(Duration::from_secs(1));
    let (sent, _) = c.steady(10);
    let s = c.ask("? stats");
    let loop_ms = s["loop_ms"].as_f64().unwrap_or(0.0);
    let lat99 = s["latency_ms"]["p99"].as_f64().unwrap_or(f64::NAN);
    println!(
        "animator benchmark: headless, 1920x1080 on the default device, loop {loop_ms:.3} ms, {sent} records in 10 s"
    );
    println!(
        "  latency record -> frame end: p50 {} ms, p99 {} ms, max {} ms ({} samples)",
        s["latency_ms"]["p50"],
        s["latency_ms"]["p99"],
        s["latency_ms"]["max"],
        s["latency_ms"]["samples"]
    );
    println!(
        "  loop jitter (wake-up past deadline): p50 {} ms, p99 {} ms, max {} ms",
        s["jitter_ms"]["p50"], s["jitter_ms"]["p99"], s["jitter_ms"]["max"]
    );
    println!("  frames {}, late {}", s["frame"], s["late"]);
    let bound = loop_ms + 5.0;
    println!(
        "  target p99 latency <= one loop + 5 ms ({bound:.2} ms): {}",
        if lat99 <= bound { "met" } else { "NOT met" }
    );
    drop(c);
    drop(a);
    windowed_latency();

    println!("floods, 3 s each (a fresh animator each; the calm run above is the reference):");
    for (name, chunk) in [
        ("?stats", "?stats\n".repeat(600)),
        ("motor records", "# Brl 50 0 # Blm 20 100\n".repeat(200)),
        ("$ speech", "$a$b$c$d$e$f$g$h\n".repeat(300)),
    ] {
        flood(name, &chunk, loop_ms, lat99);
    }
}

/// One client floods with `chunk` for 3 s while another goes on calmly.
fn flood(name: &str, chunk: &str, loop_ms: f64, calm_p99: f64) {
    let a = Animator::start();
    let mut c = Client::new(&a.addr);
    std::thread::sleep(Duration::from_secs(1));
    let before = c.ask("? stats");
    let (t0, rss0) = (Instant::now(), a.rss_mib());
    let flooder = {
        let mut s = TcpStream::connect(&a.addr).expect("connects");
        // Once the socket is full TCP holds the sender back; a write held
        // this long ends the flood.
        s.set_write_timeout(Some(Duration::from_millis(200)))
            .expect("timeout");
        let chunk = chunk.to_string();
        std::thread::spawn(move || {
            let mut bytes = 0usize;
            while t0.elapsed() < Duration::from_secs(3) && s.write_all(chunk.as_bytes()).is_ok() {
                bytes += chunk.len();
            }
            bytes
        })
    };
    let (_, worst) = c.steady(3);
    let after = c.ask("? stats");
    let wall_ms = t0.elapsed().as_secs_f64() * 1000.0;
    let rss1 = a.rss_mib();
    let bytes = flooder.join().unwrap_or(0);
    let frames = after["frame"].as_u64().unwrap_or(0) - before["frame"].as_u64().unwrap_or(0);
    let kept = 100.0 * frames as f64 / (wall_ms / loop_ms);
    let p99 = after["latency_ms"]["p99"].as_f64().unwrap_or(f64::NAN);
    let worst_ms = worst.as_secs_f64() * 1000.0;
    println!(
        "  {name}: {:.1} MB sent; frames kept {kept:.1} % (target >= 95 %); record latency (every client's) p99 {p99} ms ({:.2}x calm), max {} ms; its worst query {worst_ms:.1} ms (target <= {:.1}); RSS {rss0:.1} -> {rss1:.1} MiB (+{:.1})",
        bytes as f64 / 1e6,
        p99 / calm_p99,
        after["latency_ms"]["max"],
        loop_ms + 50.0,
        rss1 - rss0
    );
}
