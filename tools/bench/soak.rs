//! Benchmark: the kiosk's weeks, compressed. Does anything grow?
//!
//! `cargo bench --bench soak [-- SECONDS] [PART...]` (default 300 s, every
//! part). Starts `toonface
//! run --fullscreen` on a 640×480 Xvfb with a 2 ms loop (so frames go by
//! about eight times as fast as at 60 fps), idle life at its liveliest, and
//! keeps it busy: speech queued all the time, expressions on and off, the
//! head turning, a BML block every 2 s, a `? frame` every second, and a
//! second client that connects, asks and leaves every second. The parts,
//! to run some alone: `speech`, `expressions`, `head`, `bml`, `frame`,
//! `clients`, `none` (idle life only); `swapchain` presents through the
//! Vulkan swapchain instead of the default path.
//!
//! Every 5 s it samples the animator's resident memory (and of it the
//! anonymous part: the heap, malloc's arenas, buffers in host memory),
//! open files and threads against the frames done. At the end of the
//! warm-up and at the end it reads every mapping's resident size
//! (`/proc/PID/smaps`) and prints those that grew most, so a growth is
//! told apart: anonymous memory that goes on growing is a leak, file
//! pages are a library's code and data touched for the first time (which
//! ends when every path has run). Printed: frames and their 60 fps
//! equivalent in hours, memory at the end of the warm-up and at the end,
//! the growth per million frames from a least-squares line over the samples
//! after the warm-up and over their second half (what three weeks at 60 fps
//! would add at that rate), and open files and threads at the start and at
//! the end.

use std::io::Write;
use std::time::{Duration, Instant};

#[path = "xvfb.rs"]
#[allow(dead_code)] // presented() and fps_of() serve the other benchmarks.
mod xvfb;

#[path = "live.rs"]
#[allow(dead_code)] // The animator benchmark's helpers.
mod live;
use live::{Animator, Client};

const SENTENCE: &str = "$+ \"Good morning everybody, my name is Toonface and I am very happy to be speaking with all of you today.\"";
const EXPRESSIONS: [&str; 4] = ["happy", "surprised", "sad", "angry"];
const WARM_UP: Duration = Duration::from_secs(30);

/// A sample: frames done, resident MiB, open files, threads, anonymous
/// resident MiB.
type Sample = (f64, f64, usize, usize, f64);

fn sample(a: &Animator, c: &mut Client) -> Sample {
    let pid = a.child.id();
    let count =
        |dir: &str| std::fs::read_dir(format!("/proc/{pid}/{dir}")).map_or(0, Iterator::count);
    let frame = c.ask("? stats")["frame"].as_f64().unwrap_or(f64::NAN);
    let rollup = std::fs::read_to_string(format!("/proc/{pid}/smaps_rollup")).unwrap_or_default();
    let anon = kib(&rollup, "Anonymous:").map_or(f64::NAN, |k| k / 1024.0);
    (frame, a.rss_mib(), count("fd"), count("task"), anon)
}

/// The first `field` line's kB in `text`.
fn kib(text: &str, field: &str) -> Option<f64> {
    text.lines()
        .find_map(|l| l.strip_prefix(field))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
}

/// Resident MiB of each mapping of `pid`, by what it maps (a file's
/// path, `[heap]`, `[anon]` for all anonymous ones together).
fn mappings(pid: u32) -> std::collections::BTreeMap<String, f64> {
    let text = std::fs::read_to_string(format!("/proc/{pid}/smaps")).unwrap_or_default();
    let mut out = std::collections::BTreeMap::new();
    let mut current = String::new();
    for line in text.lines() {
        let mut words = line.split_whitespace();
        let first = words.next().unwrap_or("");
        if first.contains('-') && !first.ends_with(':') {
            // A mapping's header: address perms offset dev inode [path].
            current = words.nth(4).unwrap_or("[anon]").to_string();
        } else if first == "Rss:" {
            let kb: f64 = words.next().and_then(|k| k.parse().ok()).unwrap_or(0.0);
            *out.entry(current.clone()).or_insert(0.0) += kb / 1024.0;
        }
    }
    out
}

/// Least-squares slope of y over x.
fn slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (mx, my) = points
        .iter()
        .fold((0.0, 0.0), |(x, y), p| (x + p.0 / n, y + p.1 / n));
    let (num, den) = points.iter().fold((0.0, 0.0), |(num, den), p| {
        (num + (p.0 - mx) * (p.1 - my), den + (p.0 - mx).powi(2))
    });
    num / den
}

/// The parts of the workload.
const PARTS: [&str; 6] = ["speech", "expressions", "head", "bml", "frame", "clients"];

/// One second of the workload's `parts`; `k` counts the seconds.
fn busy_second(a: &Animator, c: &mut Client, parts: &[&str], k: u64) {
    let has = |p: &str| parts.contains(&p);
    if has("speech") && c.ask("? state")["speech"]["queued"].as_u64().unwrap_or(0) < 2 {
        write!(c.w, "{SENTENCE}\r\n").expect("writes");
    }
    if has("expressions") {
        let name = EXPRESSIONS[(k / 2) as usize % EXPRESSIONS.len()];
        let on = if k.is_multiple_of(2) { 80 } else { 0 };
        write!(c.w, "@ {name} {on} 300\r\n").expect("writes");
    }
    if has("head") {
        let (h, v) = [(20, 8), (-20, -8), (10, -10), (-10, 10)][k as usize % 4];
        write!(c.w, "# Hh {h} 900 # Hv {v} 900\r\n").expect("writes");
    }
    if has("bml") && k.is_multiple_of(2) {
        write!(
            c.w,
            "<bml xmlns=\"http://www.bml-initiative.org/bml/bml-1.0\" id=\"soak{k}\"><head id=\"nod\" lexeme=\"NOD\" start=\"0.2\"/><gaze id=\"g\" target=\"viewer\" influence=\"EYES\" start=\"0\" end=\"1\"/></bml>\r\n"
        )
        .expect("writes");
    }
    if has("frame") {
        let frame = c.ask_line("? frame 64x64");
        assert!(frame.starts_with("FRAME 64x64 "), "{frame}");
    }
    if has("clients") {
        // A client that comes and goes.
        let mut other = Client::new(&a.addr);
        other.ask("? motors");
        drop(other);
    }
    std::thread::sleep(Duration::from_millis(1000));
}

fn main() {
    let words: Vec<String> = std::env::args().skip(1).collect();
    let secs: u64 = words.iter().find_map(|a| a.parse().ok()).unwrap_or(300);
    let named: Vec<&str> = PARTS
        .into_iter()
        .filter(|p| words.iter().any(|w| w == p))
        .collect();
    let none = words.iter().any(|w| w == "none");
    let parts = if named.is_empty() && !none {
        PARTS.to_vec()
    } else {
        named
    };
    let Ok(screen) = xvfb::Screen::start(640, 480) else {
        return println!("soak: not measured (no Xvfb)");
    };
    let mut args = vec!["--fullscreen", "--loop-ms", "2", "--idle", "on"];
    if words.iter().any(|w| w == "swapchain") {
        args.extend(["--present", "swapchain"]);
    }
    let a = Animator::with(&args, Some(&screen.display));
    let mut c = Client::new(&a.addr);
    write!(c.w, "! idle 100\r\n! feedback off\r\n").expect("writes");
    let start = Instant::now();
    let first = sample(&a, &mut c);
    let mut after_warm_up: Vec<Sample> = Vec::new();
    let mut warm_maps = None;
    let mut k = 0;
    while start.elapsed() < Duration::from_secs(secs) {
        for _ in 0..5 {
            busy_second(&a, &mut c, &parts, k);
            k += 1;
        }
        if start.elapsed() >= WARM_UP {
            after_warm_up.push(sample(&a, &mut c));
            warm_maps.get_or_insert_with(|| mappings(a.child.id()));
        }
    }
    let last = sample(&a, &mut c);
    let end_maps = mappings(a.child.id());
    println!(
        "soak: parts {}",
        if parts.is_empty() {
            "none".to_string()
        } else {
            parts.join(" ")
        }
    );
    report(secs, first, &after_warm_up, last);
    if let Some(warm) = warm_maps {
        grown(&warm, &end_maps);
    }
}

/// The mappings that grew most from the warm-up to the end.
fn grown(
    warm: &std::collections::BTreeMap<String, f64>,
    end: &std::collections::BTreeMap<String, f64>,
) {
    let mut growth: Vec<(f64, &String)> = end
        .iter()
        .map(|(k, v)| (v - warm.get(k).copied().unwrap_or(0.0), k))
        .filter(|(g, _)| g.abs() >= 0.05)
        .collect();
    growth.sort_by(|a, b| b.0.total_cmp(&a.0));
    let shown: Vec<String> = growth
        .iter()
        .take(8)
        .map(|(g, k)| format!("{k} {g:+.2}"))
        .collect();
    println!(
        "  resident MiB grown per mapping from the warm-up to the end: {}",
        if shown.is_empty() {
            "none by 0.05 MiB or more".to_string()
        } else {
            shown.join(", ")
        }
    );
}

fn report(secs: u64, first: Sample, samples: &[Sample], last: Sample) {
    let hours = last.0 / 60.0 / 3600.0;
    println!(
        "soak: {secs} s, {:.0} frames ({:.0} fps; {hours:.1} h at 60 fps), 640x480 fullscreen on Xvfb, busy all the time",
        last.0,
        last.0 / secs as f64
    );
    let Some(warm) = samples.first() else {
        return println!("  too short to measure growth (the warm-up is {WARM_UP:?})");
    };
    let points: Vec<(f64, f64)> = samples.iter().map(|s| (s.0 / 1e6, s.1)).collect();
    let per_million = slope(&points);
    // The allocator takes memory in steps and then holds it: the second
    // half shows whether the growth goes on.
    let late = slope(&points[points.len() / 2..]);
    // Three weeks at 60 fps.
    let weeks = 3.0 * 7.0 * 24.0 * 3600.0 * 60.0 / 1e6;
    println!(
        "  resident memory: {:.1} MiB at the start, {:.1} MiB after the warm-up, {:.1} MiB at the end; growth {:.3} MiB per million frames over {} samples ({:.1} MiB in three weeks at 60 fps at that rate)",
        first.1,
        warm.1,
        last.1,
        per_million,
        samples.len(),
        per_million * weeks
    );
    let series: Vec<String> = samples.iter().map(|s| format!("{:.1}", s.1)).collect();
    println!(
        "  resident MiB every 5 s after the warm-up: {}",
        series.join(" ")
    );
    println!(
        "  growth over the second half of the samples: {late:.3} MiB per million frames ({:.1} MiB in three weeks at 60 fps)",
        late * weeks
    );
    let anon: Vec<(f64, f64)> = samples.iter().map(|s| (s.0 / 1e6, s.4)).collect();
    println!(
        "  of it anonymous: {:.1} MiB after the warm-up, {:.1} MiB at the end; over the second half {:.3} MiB per million frames",
        warm.4,
        last.4,
        slope(&anon[anon.len() / 2..])
    );
    println!(
        "  open files: {} at the start, {} after the warm-up, {} at the end; threads: {}, {}, {}",
        first.2, warm.2, last.2, first.3, warm.3, last.3
    );
}
