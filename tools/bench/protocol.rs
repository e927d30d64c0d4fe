//! Benchmark: records parsed and scheduled per second.
//!
//! `cargo bench --bench protocol`. Feeds a stream of protocol lines (the
//! paper's records, the motor-code form, several per line, speech) through
//! the line reader, the record parser and the scheduler, exactly as the
//! Animator does for each client, and prints records per second. The
//! reference, measured in the same run, is splitting the same bytes into
//! lines with no parsing at all. The paper expected 5–10 records a second;
//! the target is at least 100,000.

use std::hint::black_box;
use std::time::Instant;

use toonface::Face;
use toonface::protocol::{Line, LineReader, MotorRecord, Record, parse_line};
use toonface::scheduler::Scheduler;

fn main() {
    let face = Face::default_face();
    let samples = [
        "# 3 1 100 500\r\n",
        "# 7 1 0 500 # 8 1 0 500\r\n",
        "# Elu 35.5 250\r\n",
        "# 17 0 -30 1000\r\n",
        "# 13 0 20 120 # 13 1 80 120 # 14 0 80 120 # 14 1 80 120\r\n",
        "$ \"Hello world\"\r\n",
    ];
    let mut bytes = Vec::new();
    let mut records_in_stream = 0usize;
    for i in 0..200_000 {
        let s = samples[i % samples.len()];
        records_in_stream += s.matches(['#', '$']).count();
        bytes.extend_from_slice(s.as_bytes());
    }

    // Reference: only finding the line ends.
    let t = Instant::now();
    let mut reader = LineReader::new();
    let mut lines = Vec::new();
    for chunk in bytes.chunks(1460) {
        reader.feed(chunk, &mut lines);
    }
    let split = t.elapsed().as_secs_f64();
    black_box(&lines);

    // The real path: lines, records, slices.
    let mut sched = Scheduler::new(&face, 16_667);
    let t = Instant::now();
    let mut reader = LineReader::new();
    let mut lines = Vec::new();
    let mut records = 0usize;
    for chunk in bytes.chunks(1460) {
        reader.feed(chunk, &mut lines);
        for line in lines.drain(..) {
            if let Line::Text(text) = line {
                for r in parse_line(&text) {
                    if let Ok(Record::Motor(MotorRecord {
                        motor,
                        position,
                        duration_ms,
                        ease,
                    })) = r
                    {
                        black_box(sched.command_eased(motor, position, duration_ms, ease));
                    }
                    records += 1;
                }
            }
        }
    }
    let full = t.elapsed().as_secs_f64();
    assert_eq!(records, records_in_stream);
    let per_s = records as f64 / full;
    println!(
        "protocol benchmark: {} records in {} lines, {:.1} MB",
        records,
        200_000,
        bytes.len() as f64 / 1e6
    );
    println!(
        "  line splitting only (reference): {:10.0} lines/s",
        200_000.0 / split
    );
    println!(
        "  parsed and scheduled:            {:10.0} records/s ({:.2} µs each)",
        per_s,
        1e6 / per_s
    );
    println!(
        "  ratio to line splitting:         {:10.1}x slower",
        full / split
    );
    println!(
        "  vs the paper's 10 records/s:     {:10.0}x; target 100,000/s: {}",
        per_s / 10.0,
        if per_s >= 100_000.0 { "met" } else { "NOT met" }
    );
}
