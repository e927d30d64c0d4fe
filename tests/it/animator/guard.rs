//! What guards the port: HTTP refused, a closed stdout, query floods that
//! cost the others nothing, tokens and LAN binds.

use super::*;

/// A web page posting to the port gets an error, and its body never runs.
#[test]
pub(super) fn an_http_request_is_refused_and_runs_nothing() {
    let a = Animator::start(&["--loop-ms", "20"]);
    let mut web = a.connect();
    web.send(b"POST / HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n# 3 1 100 0 # 4 1 100 0\r\n");
    assert_eq!(web.line(), "ERR this is not an HTTP server; closing");
    let mut c = a.connect();
    let s = c.settle("Brl");
    let rest = toonface::Face::default_face().rest();
    let value = |code: &str| Client::motor(&s, code)["value"].as_f64().map(|v| v as f32);
    assert_eq!(
        value("Brl"),
        Some(rest.get(toonface::Motor::Brl)),
        "the body did not run"
    );
    assert_eq!(value("Blm"), Some(rest.get(toonface::Motor::Blm)));
}

/// `toonface run | head -1`: the reader goes away; stopping later must not
/// panic on the closed stdout.
#[test]
pub(super) fn a_closed_stdout_is_no_panic() {
    use std::io::BufRead as _;
    let mut child = common::bin::toonface()
        .args(["run", "--headless", "--no-render", "--port", "0"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("runs");
    let mut first = String::new();
    std::io::BufReader::new(child.stdout.take().expect("stdout"))
        .read_line(&mut first)
        .expect("a line");
    assert!(first.starts_with("listening on"), "{first}");
    // The BufReader (and with it the pipe) is gone now.
    std::thread::sleep(Duration::from_millis(200));
    Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .expect("kill");
    let out = child.wait_with_output().expect("exits");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success() && !stderr.contains("panicked"),
        "{stderr}"
    );
}

/// Resident memory of process `pid`, in MiB.
pub(super) fn rss_mib(pid: u32) -> f64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).expect("/proc status");
    let kb: f64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmRSS");
    kb / 1024.0
}

/// A flood: one client sends `?stats` as fast as the socket takes
/// it, for 3 s, and never reads. The engine's own counters show the loop
/// kept its frames, another client's records reached their frames within
/// a loop plus 50 ms, and its queries were answered as fast.
#[test]
pub(super) fn a_query_flood_from_one_client_costs_the_others_nothing() {
    use std::io::Write as _;
    let loop_ms = 20.0;
    let a = Animator::start(&["--loop-ms", "20"]);
    let mut b = a.connect();
    b.send(b"! ack on\r\n");
    assert_eq!(b.line(), "OK ack on");
    let before = b.ask("? stats");
    let (t0, rss0) = (Instant::now(), rss_mib(a.child.id()));
    let flood = {
        let mut s = std::net::TcpStream::connect(&a.addr).expect("connects");
        // Once the socket is full, TCP holds the sender back: a write that
        // waits this long ends the flood.
        s.set_write_timeout(Some(Duration::from_millis(200)))
            .expect("timeout");
        std::thread::spawn(move || {
            let chunk = "?stats\n".repeat(600);
            let mut sent = 0usize;
            while t0.elapsed() < Duration::from_secs(3) {
                if s.write_all(chunk.as_bytes()).is_err() {
                    break;
                }
                sent += 600;
            }
            sent
        })
    };
    let (mut worst, mut k) = (Duration::ZERO, 0);
    while t0.elapsed() < Duration::from_secs(3) {
        b.send(format!("# Brl {} 0\r\n", k % 100).as_bytes());
        assert_eq!(b.line(), format!("OK Brl {} in 1 slice", k % 100));
        let t = Instant::now();
        let s = b.ask("? state");
        worst = worst.max(t.elapsed());
        assert!(s["frame"].as_u64().is_some());
        k += 1;
        std::thread::sleep(Duration::from_millis(30));
    }
    let after = b.ask("? stats");
    let wall_ms = t0.elapsed().as_secs_f64() * 1000.0;
    let rss1 = rss_mib(a.child.id());
    let sent = flood.join().expect("flood thread");
    let frames = after["frame"].as_u64().unwrap() - before["frame"].as_u64().unwrap();
    let expected = wall_ms / loop_ms;
    let latency_max = after["latency_ms"]["max"].as_f64().unwrap();
    eprintln!(
        "flood of {sent} queries: {frames} frames of {expected:.0} ({:.1} %), record latency max {latency_max} ms, worst query {worst:?}, RSS {rss0:.1} -> {rss1:.1} MiB",
        100.0 * frames as f64 / expected
    );
    assert!(sent > 10_000, "the flood flooded: {sent}");
    assert!(
        frames as f64 >= 0.95 * expected,
        "{frames} frames in {wall_ms:.0} ms"
    );
    assert!(
        latency_max <= loop_ms + 50.0,
        "record to frame: {latency_max} ms"
    );
    assert!(
        worst <= Duration::from_millis(70),
        "another client's query: {worst:?}"
    );
    assert!(rss1 - rss0 < 64.0, "RSS {rss0:.1} -> {rss1:.1} MiB");
}

pub(super) fn token_file(secret: &str) -> std::path::PathBuf {
    let p = std::env::temp_dir().join(format!(
        "toonface-token-{}-{}",
        std::process::id(),
        secret.len()
    ));
    common::token_file(&p, secret);
    p
}

/// Off loopback the animator needs a token (or an explicit --no-auth);
/// with one, a client's first line must be `! auth SECRET`.
#[test]
pub(super) fn a_token_guards_the_port_and_a_lan_bind_needs_one() {
    let out = common::bin::run(&[
        "run",
        "--headless",
        "--no-render",
        "--bind",
        "0.0.0.0",
        "--port",
        "0",
    ]);
    assert!(!out.status.success());
    let err = common::bin::text(&out.stderr);
    assert!(
        err.contains("accepts other machines: give --token FILE"),
        "{err}"
    );

    let open = Animator::start(&["--no-render", "--bind", "0.0.0.0", "--no-auth"]);
    let port = open.addr.rsplit(':').next().expect("port").to_string();
    let mut c = Client::new(
        std::net::TcpStream::connect(("127.0.0.1", port.parse::<u16>().unwrap()))
            .expect("connects"),
    );
    assert!(
        c.ask("? state")["frame"].as_u64().is_some(),
        "--no-auth serves"
    );
    drop(open);

    let token = token_file("open sesame");
    let a = Animator::start(&["--no-render", "--token", token.to_str().unwrap()]);
    let rest = toonface::Face::default_face()
        .rest()
        .get(toonface::Motor::Brl) as f64;
    // No auth line: closed, and the record did not run.
    let mut bare = a.connect();
    bare.send(b"# Brl 100 0\r\n");
    assert_eq!(
        bare.line(),
        "ERR this animator needs `! auth SECRET` as the first line; closing"
    );
    assert_eq!(bare.line(), "", "closed");
    // A wrong secret: the same.
    let mut wrong = a.connect();
    wrong.send(b"! auth open sesam\r\n# Brl 100 0\r\n");
    assert_eq!(wrong.line(), "ERR auth: wrong secret; closing");
    assert_eq!(wrong.line(), "", "closed");
    // The secret: in, and everything works.
    let mut good = a.connect();
    good.send(b"! auth open sesame\r\n! ack on\r\n");
    assert_eq!(good.line(), "OK auth");
    assert_eq!(good.line(), "OK ack on");
    let s = good.settle("Brl");
    let brl = Client::motor(&s, "Brl")["value"].as_f64().unwrap();
    assert!((brl - rest).abs() < 1e-3, "nothing ran before: {brl}");
    good.send(b"# Brl 100 0\r\n");
    assert_eq!(good.line(), "OK Brl 100 in 1 slice");
    let log = a.log();
    assert!(
        !log.contains("open sesame"),
        "the secret is never logged: {log}"
    );
    let _ = std::fs::remove_file(token);
}

/// A token file others may read is refused at start with the `chmod`,
/// by the animator and its clients alike; `bml` without the token names
/// the option.
#[test]
fn a_token_file_others_may_read_is_refused_and_bml_names_the_option() {
    use std::os::unix::fs::PermissionsExt as _;
    let open = std::env::temp_dir().join(format!("toonface-token-open-{}", std::process::id()));
    std::fs::write(&open, "hunter22\n").expect("written");
    std::fs::set_permissions(&open, std::fs::Permissions::from_mode(0o644)).expect("chmod");
    let path = open.to_str().expect("utf8");
    let out = common::bin::run(&["run", "--headless", "--port", "0", "--token", path]);
    assert_eq!(out.status.code(), Some(1));
    let err = common::bin::text(&out.stderr);
    assert!(
        err.contains(&format!("(mode 644): `chmod 600 {path}`")),
        "{err}"
    );
    let _ = std::fs::remove_file(&open);

    let token = token_file("hunter22");
    let a = Animator::start(&["--no-render", "--token", token.to_str().expect("utf8")]);
    let bml = std::env::temp_dir().join(format!("toonface-token-bml-{}.xml", std::process::id()));
    std::fs::write(
        &bml,
        "<bml xmlns=\"http://www.bml-initiative.org/bml/bml-1.0\" id=\"b1\"><head id=\"h\" lexeme=\"NOD\"/></bml>\n",
    )
    .expect("bml");
    let out = common::bin::run(&["bml", "--addr", &a.addr, bml.to_str().expect("utf8")]);
    assert_eq!(out.status.code(), Some(1));
    let err = common::bin::text(&out.stderr);
    assert!(err.contains("give --token FILE"), "{err}");
    let out = common::bin::run(&[
        "bml",
        "--addr",
        &a.addr,
        "--token",
        token.to_str().expect("utf8"),
        bml.to_str().expect("utf8"),
    ]);
    assert!(out.status.success(), "{}", common::bin::text(&out.stderr));
    let _ = std::fs::remove_file(&bml);
    let _ = std::fs::remove_file(&token);
}
