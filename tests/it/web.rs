//! The web side on real sockets: the viewer's files over HTTP, the
//! protocol over WebSocket (a `tungstenite` client), what a browser must
//! not be able to do, and the page itself in Debian's chromium.

use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

use tungstenite::client::IntoClientRequest;
use tungstenite::protocol::frame::coding::CloseCode;
use tungstenite::{Message, WebSocket};

use crate::common::net::Animator;

type Socket = WebSocket<TcpStream>;

/// A raw HTTP request's answer: its status line and body.
fn http(addr: &str, request: &str) -> (String, String) {
    let mut s = TcpStream::connect(addr).expect("connects");
    s.write_all(request.as_bytes()).expect("sent");
    let mut out = String::new();
    let _ = s.read_to_string(&mut out);
    let status = out.lines().next().unwrap_or("").to_string();
    let body = out.split("\r\n\r\n").nth(1).unwrap_or("").to_string();
    (status, body)
}

fn get(addr: &str, path: &str, host: &str) -> (String, String) {
    http(
        addr,
        &format!("GET {path} HTTP/1.1\r\nHost: {host}\r\n\r\n"),
    )
}

/// Opens a WebSocket at `path` with this `Origin` (None: sends none).
fn open(addr: &str, path: &str, origin: Option<&str>) -> Result<Socket, String> {
    let mut req = format!("ws://{addr}{path}")
        .into_client_request()
        .expect("a request");
    if let Some(o) = origin {
        req.headers_mut()
            .insert("Origin", o.parse().expect("a header"));
    }
    let stream = TcpStream::connect(addr).expect("connects");
    stream
        .set_read_timeout(Some(Duration::from_secs(5)))
        .expect("timeout");
    match tungstenite::client(req, stream) {
        Ok((ws, _)) => Ok(ws),
        Err(tungstenite::HandshakeError::Failure(tungstenite::Error::Http(r))) => {
            Err(r.status().to_string())
        }
        Err(e) => Err(e.to_string()),
    }
}

/// The next text message that is not a scene.
fn text(ws: &mut Socket) -> String {
    loop {
        match ws.read().expect("a message") {
            Message::Text(t) if !t.starts_with("SCENE ") => return t.to_string(),
            Message::Close(c) => return format!("closed: {c:?}"),
            _ => {}
        }
    }
}

fn own(web: &str) -> String {
    format!("http://{web}")
}

#[test]
fn what_a_browser_must_not_do_is_refused_and_the_face_carries_on() {
    let dir = tempdir();
    let token = dir.join("secret");
    crate::common::token_file(&token, "hunter22");
    let a = Animator::start(&[
        "--no-render",
        "--loop-ms",
        "10",
        "--web",
        "127.0.0.1:0",
        "--token",
        token.to_str().expect("a path"),
    ]);
    let web = a.web.clone().expect("the viewer's address");
    // Only the viewer's own files, and only for its own name.
    let (status, body) = get(&web, "/", &web);
    assert!(status.contains("200"), "{status}");
    assert!(body.contains("viewer.js"), "{body}");
    assert!(get(&web, "/viewer.js", &web).0.contains("200"));
    for path in [
        "/../../etc/passwd",
        "/etc/passwd",
        "/page/",
        "/src/app/web/http.rs",
    ] {
        let (status, _) = get(&web, path, &web);
        assert!(status.contains("404"), "{path}: {status}");
    }
    let (status, body) = get(&web, "/", "evil.example:80");
    assert!(
        status.contains("403") && body.contains("own address"),
        "{status} {body}"
    );
    // A page from another origin cannot open a socket.
    let refused = open(&web, "/ws", Some("http://evil.example")).err();
    assert_eq!(refused.as_deref(), Some("403 Forbidden"));
    // No token, or a wrong one: refused, and closed.
    let mut ws = open(&web, "/ws", Some(&own(&web))).expect("opens");
    ws.send(Message::text("# Mb 80 300")).expect("sent");
    let no = text(&mut ws);
    assert!(
        no.contains("needs `! auth SECRET` as the first line"),
        "{no}"
    );
    let mut ws = open(&web, "/ws", None).expect("opens");
    ws.send(Message::text("! auth nope")).expect("sent");
    assert_eq!(text(&mut ws), "ERR auth: wrong secret; closing");
    // The right one: records run, answered as on TCP.
    let mut ws = open(&web, "/ws", Some(&own(&web))).expect("opens");
    ws.send(Message::text("! auth hunter22\n! ack on\n# Mb 80 300"))
        .expect("sent");
    assert_eq!(text(&mut ws), "OK auth");
    assert_eq!(text(&mut ws), "OK ack on");
    assert!(text(&mut ws).starts_with("OK Mb 80"));
    ws.send(Message::text("# Zz 1")).expect("sent");
    let err = text(&mut ws);
    assert!(err.starts_with("ERR col 3:"), "{err}");
    // An oversized message closes that socket (1009), and no other.
    let mut big = open(&web, "/ws", Some(&own(&web))).expect("opens");
    big.send(Message::text("! auth hunter22")).expect("sent");
    assert_eq!(text(&mut big), "OK auth");
    let _ = big.send(Message::text(format!("$ \"{}\"", "a".repeat(70 * 1024))));
    let closed = text(&mut big);
    assert!(
        closed.contains(&format!("{:?}", CloseCode::Size)) && closed.contains("64 KiB"),
        "{closed}"
    );
    ws.send(Message::text("? stats")).expect("sent");
    assert!(
        text(&mut ws).starts_with('{'),
        "the other socket carries on"
    );
    // The face still moves for everyone.
    let mut c = a.connect();
    c.send(b"! auth hunter22\r\n# Eru 40 100\r\n");
    assert_eq!(c.line(), "OK auth");
    let s = c.settle("Eru");
    let eru = crate::common::net::Client::motor(&s, "Eru")["value"].as_f64();
    assert_eq!(eru, Some(40.0), "{s}");
    let _ = a.terminate();
}

fn tempdir() -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("toonface-web-{}", std::process::id()));
    std::fs::create_dir_all(&d).expect("a folder");
    d
}

#[test]
fn viewers_get_scenes_and_count_as_clients() {
    let a = Animator::start(&[
        "--no-render",
        "--loop-ms",
        "10",
        "--web",
        "127.0.0.1:0",
        "--max-clients",
        "3",
    ]);
    let web = a.web.clone().expect("the viewer's address");
    let mut tcp = a.connect();
    let mut view = open(&web, "/ws/view", Some(&own(&web))).expect("opens");
    // A scene comes, and a new one when the face moves.
    let scene = |ws: &mut Socket| loop {
        if let Message::Text(t) = ws.read().expect("a message")
            && let Some(json) = t.strip_prefix("SCENE ")
        {
            return serde_json::from_str::<serde_json::Value>(json).expect("JSON");
        }
    };
    let first = scene(&mut view);
    assert_eq!(first["w"], 160);
    assert!(first["faces"][0].as_array().expect("polygons").len() > 5);
    tcp.send(b"# Mb 90 100\r\n");
    let t = Instant::now();
    let moved = loop {
        let s = scene(&mut view);
        if s != first {
            break s;
        }
        assert!(t.elapsed() < Duration::from_secs(2));
    };
    assert_ne!(moved["faces"], first["faces"]);
    // Three clients: the TCP one, the viewer and one more; the next is
    // told why it is refused, as on TCP.
    let _third = open(&web, "/ws", None).expect("opens");
    let mut fourth = open(&web, "/ws", None).expect("opens");
    let refused = text(&mut fourth);
    assert!(refused.starts_with("ERR too many clients"), "{refused}");
    // Closing the viewer frees its slot.
    drop(view);
    let t = Instant::now();
    loop {
        let mut ws = open(&web, "/ws", None).expect("opens");
        ws.send(Message::text("? stats")).expect("sent");
        let answer = text(&mut ws);
        if answer.starts_with('{') {
            break;
        }
        assert!(t.elapsed() < Duration::from_secs(3), "the slot never freed");
        std::thread::sleep(Duration::from_millis(50));
    }
    let _ = a.terminate();
}

/// A WebDriver session on Debian's chromedriver, spoken to in plain
/// HTTP/1.1 with JSON (the W3C protocol is that small).
struct Browser {
    driver: std::process::Child,
    port: u16,
    session: String,
}

impl Browser {
    fn start() -> Browser {
        let port = {
            let l = std::net::TcpListener::bind("127.0.0.1:0").expect("a port");
            l.local_addr().expect("an address").port()
        };
        let driver = std::process::Command::new("chromedriver")
            .arg(format!("--port={port}"))
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .expect("chromedriver runs (tools/test installs chromium-driver)");
        let t = Instant::now();
        while TcpStream::connect(("127.0.0.1", port)).is_err() {
            assert!(
                t.elapsed() < Duration::from_secs(10),
                "chromedriver never listened"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
        let mut b = Browser {
            driver,
            port,
            session: String::new(),
        };
        let profile =
            std::env::temp_dir().join(format!("toonface-chromium-{}-{port}", std::process::id()));
        let args = serde_json::json!([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
            "--window-size=640,480",
            "--force-device-scale-factor=1",
            format!("--user-data-dir={}", profile.display())
        ]);
        let caps = serde_json::json!({"capabilities": {"alwaysMatch": {
            "browserName": "chrome",
            "goog:chromeOptions": {"binary": "/usr/bin/chromium", "args": args}
        }}});
        let r = b.call("POST", "/session", &caps);
        b.session = r["value"]["sessionId"]
            .as_str()
            .expect("a session")
            .to_string();
        // The page's viewport at 640×480 (the window around it is larger).
        let path = format!("/session/{}/window/rect", b.session);
        for _ in 0..3 {
            let inner = b.run("return [window.innerWidth, window.innerHeight]");
            let (w, h) = (
                inner[0].as_i64().unwrap_or(0),
                inner[1].as_i64().unwrap_or(0),
            );
            if (w, h) == (640, 480) {
                break;
            }
            let rect = b.call("GET", &path, &serde_json::json!({}))["value"].clone();
            let (ow, oh) = (
                rect["width"].as_i64().unwrap_or(640),
                rect["height"].as_i64().unwrap_or(480),
            );
            let want = serde_json::json!({"width": ow + 640 - w, "height": oh + 480 - h});
            b.call("POST", &path, &want);
        }
        b
    }

    fn call(&self, method: &str, path: &str, body: &serde_json::Value) -> serde_json::Value {
        let body = body.to_string();
        let mut s = TcpStream::connect(("127.0.0.1", self.port)).expect("connects");
        let req = format!(
            "{method} {path} HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
            body.len()
        );
        s.write_all(req.as_bytes()).expect("sent");
        s.set_read_timeout(Some(Duration::from_secs(30)))
            .expect("a timeout");
        // The answer's head, then exactly its Content-Length (the driver
        // may keep the connection open).
        let mut r = std::io::BufReader::new(s);
        let mut length = 0;
        loop {
            let mut line = String::new();
            std::io::BufRead::read_line(&mut r, &mut line).expect("a header");
            let l = line.trim();
            if l.is_empty() {
                break;
            }
            if let Some((k, v)) = l.split_once(':')
                && k.eq_ignore_ascii_case("content-length")
            {
                length = v.trim().parse().expect("a length");
            }
        }
        let mut body = vec![0; length];
        r.read_exact(&mut body).expect("the body");
        serde_json::from_slice(&body)
            .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&body)))
    }

    fn go(&self, url: &str) {
        let path = format!("/session/{}/url", self.session);
        self.call("POST", &path, &serde_json::json!({ "url": url }));
    }

    fn run(&self, script: &str) -> serde_json::Value {
        let path = format!("/session/{}/execute/sync", self.session);
        let r = self.call(
            "POST",
            &path,
            &serde_json::json!({"script": script, "args": []}),
        );
        r["value"].clone()
    }

    /// Waits until `script` returns true.
    fn until(&self, script: &str, what: &str) {
        let t = Instant::now();
        while self.run(script) != serde_json::Value::Bool(true) {
            assert!(
                t.elapsed() < Duration::from_secs(10),
                "{what} never happened"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    /// The page as the browser shows it (also written to `save`).
    fn screenshot(&self, save: &std::path::Path) -> toonface::render::Image {
        let path = format!("/session/{}/screenshot", self.session);
        let r = self.call("GET", &path, &serde_json::json!({}));
        use base64::Engine as _;
        let png = base64::engine::general_purpose::STANDARD
            .decode(r["value"].as_str().expect("a PNG"))
            .expect("base64");
        let _ = std::fs::write(save, &png);
        decode_png(&png)
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        let path = format!("/session/{}", self.session);
        let _ = std::panic::catch_unwind(|| self.call("DELETE", &path, &serde_json::json!({})));
        let _ = self.driver.kill();
        let _ = self.driver.wait();
    }
}

fn decode_png(bytes: &[u8]) -> toonface::render::Image {
    let mut dec = png::Decoder::new(std::io::Cursor::new(bytes.to_vec()));
    dec.set_transformations(png::Transformations::EXPAND | png::Transformations::ALPHA);
    let mut reader = dec.read_info().expect("a PNG");
    let mut buf = vec![0; reader.output_buffer_size().expect("a size")];
    let info = reader.next_frame(&mut buf).expect("a frame");
    buf.truncate(info.buffer_size());
    let rgba = match info.color_type {
        png::ColorType::Rgba => buf,
        png::ColorType::Rgb => buf
            .chunks(3)
            .flat_map(|p| [p[0], p[1], p[2], 255])
            .collect(),
        other => panic!("{other:?}"),
    };
    toonface::render::Image {
        width: info.width,
        height: info.height,
        rgba,
    }
}

/// The page in chromium: it connects, a record sent from the page's own
/// JavaScript moves the face, its picture agrees with `toonface render`
/// of the same pose, a second tab sees the same, and closing them frees
/// their slots.
#[test]
fn the_viewer_page_in_chromium_shows_the_face_as_render_does() {
    let a = Animator::start(&["--no-render", "--loop-ms", "10", "--web", "127.0.0.1:0"]);
    let web = a.web.clone().expect("the viewer's address");
    let url = format!("http://{web}/?bare");
    let tab = Browser::start();
    tab.go(&url);
    tab.until(
        "return window.toonface && window.toonface.frames() > 0",
        "a first frame",
    );
    // From the page: the mouth opens, the brows go up, the eyes turn.
    tab.run("toonface.send('# Mb 90 1\\n# Brl 100 1\\n# Blm 100 1\\n# Prh 30 1\\n# Plh 30 1'); return true");
    let mut c = a.connect();
    c.settle("Mb");
    std::thread::sleep(Duration::from_millis(300));
    let second = Browser::start();
    second.go(&url);
    second.until(
        "return window.toonface.frames() > 0",
        "the second tab's frame",
    );
    let out = std::env::temp_dir().join(format!("toonface-web-ref-{}.png", std::process::id()));
    let status = crate::common::bin::toonface()
        .args(["render", "--size", "640x480", "--out"])
        .arg(&out)
        .args([
            "--set", "Mb=90", "--set", "Brl=100", "--set", "Blm=100", "--set", "Prh=30", "--set",
            "Plh=30",
        ])
        .status()
        .expect("render runs");
    assert!(status.success());
    let reference = decode_png(&std::fs::read(&out).expect("the reference"));
    for (name, b) in [("first tab", &tab), ("second tab", &second)] {
        let save =
            std::env::temp_dir().join(format!("toonface-web-{}.png", name.replace(' ', "-")));
        let shot = b.screenshot(&save);
        let d = crate::common::diff(&shot, &reference);
        let share = d.bad_pixels as f64 / d.pixels as f64;
        eprintln!(
            "{name}: mean channel difference {:.3} from toonface render, {:.2} % of pixels off by > 24",
            d.mean,
            share * 100.0
        );
        assert!(
            d.mean < 1.5 && share < 0.02,
            "{name}: mean {:.3}, {:.3} %",
            d.mean,
            share * 100.0
        );
    }
    // Both tabs are clients; closing them frees their slots.
    let clients = |c: &mut crate::common::net::Client| {
        c.ask("? stats")["peers"].as_array().map_or(0, Vec::len)
    };
    assert_eq!(clients(&mut c), 3);
    drop(tab);
    drop(second);
    let t = Instant::now();
    while clients(&mut c) != 1 {
        assert!(
            t.elapsed() < Duration::from_secs(5),
            "the tabs' slots never freed"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let _ = std::fs::remove_file(&out);
    let _ = a.terminate();
}

/// The README's Python client (python3-websockets) says a line.
#[test]
fn the_readme_python_client_speaks_over_websocket() {
    let a = Animator::start(&["--no-render", "--loop-ms", "10", "--web", "127.0.0.1:0"]);
    let web = a.web.clone().expect("the viewer's address");
    let script = crate::common::root().join("tools/clients/ws_say.py");
    // Debian's Python, where apt puts python3-websockets.
    let out = std::process::Command::new("/usr/bin/python3")
        .arg(script)
        .arg(format!("ws://{web}/ws"))
        .arg("Hello from Python.")
        .output()
        .expect("python3 runs");
    let printed = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{printed}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        printed.contains("SPEECH start \"Hello from Python.\""),
        "{printed}"
    );
    assert!(
        printed
            .trim_end()
            .ends_with("SPEECH end \"Hello from Python.\""),
        "{printed}"
    );
    let _ = a.terminate();
}

/// A binary message is a chunk of the connection's audio stream; a tab
/// that never reads holds back only itself.
#[test]
fn binary_messages_are_audio_and_a_tab_that_never_reads_slows_no_one() {
    let a = Animator::start(&["--no-render", "--loop-ms", "10", "--web", "127.0.0.1:0"]);
    let web = a.web.clone().expect("the viewer's address");
    let mut ws = open(&web, "/ws", None).expect("opens");
    ws.send(Message::binary(vec![0u8; 640])).expect("sent");
    let no = text(&mut ws);
    assert!(
        no.contains("no stream is open from this connection"),
        "{no}"
    );
    ws.send(Message::text("&< 16000 1 s16")).expect("sent");
    ws.send(Message::binary(vec![0u8; 640])).expect("sent");
    ws.send(Message::text("&.\n? stats")).expect("sent");
    let next = text(&mut ws);
    assert!(next.starts_with('{'), "the chunk was taken: {next}");
    // A viewer that never reads, while the face moves for 3 s.
    let _stuck = open(&web, "/ws/view", None).expect("opens");
    let mut c = a.connect();
    let before = c.ask("? stats");
    let t = Instant::now();
    let mut k = 0;
    while t.elapsed() < Duration::from_secs(3) {
        k += 1;
        c.send(format!("# Mb {} 20\r\n# Hh {} 20\r\n", 20 + k % 60, k % 30).as_bytes());
        std::thread::sleep(Duration::from_millis(20));
    }
    let after = c.ask("? stats");
    let late = after["late"].as_u64().unwrap_or(0) - before["late"].as_u64().unwrap_or(0);
    let loops = after["frame"].as_u64().unwrap_or(0) - before["frame"].as_u64().unwrap_or(0);
    // The loop never waits for the stuck tab: it went on making frames
    // (lateness is a figure for the benchmark, where nothing else runs).
    eprintln!("a stuck viewer: {late} late of {loops} loops");
    assert!(loops >= 150, "the loop ran {loops} loops in 3 s");
    let mut other = open(&web, "/ws", None).expect("opens");
    other.send(Message::text("? stats")).expect("sent");
    assert!(text(&mut other).starts_with('{'), "others are answered");
    let _ = a.terminate();
}

/// A tiny web server for one page on `port`, as a developer's own site
/// would be; its address.
fn serve_page(port: u16, html: String) -> String {
    let l = std::net::TcpListener::bind(("127.0.0.1", port)).expect("the site's port");
    let addr = l.local_addr().expect("an address").to_string();
    std::thread::spawn(move || {
        for s in l.incoming() {
            let Ok(mut s) = s else { continue };
            let mut buf = [0u8; 4096];
            let _ = s.read(&mut buf);
            let head = format!(
                "HTTP/1.1 200 OK\r\nContent-Type: text/html\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
                html.len()
            );
            let _ = s.write_all(head.as_bytes());
            let _ = s.write_all(html.as_bytes());
        }
    });
    addr
}

/// The README's snippet on a page of another site: refused until the
/// animator names that site with --web-origin, then it drives the face.
#[test]
fn a_page_from_another_site_drives_the_face_only_when_named() {
    let readme = std::fs::read_to_string(crate::common::root().join("README.md")).expect("README");
    let snippet = readme
        .split("```html\n")
        .nth(1)
        .and_then(|s| s.split("```").next())
        .expect("the README's browser snippet");
    let page = |web: &str| {
        let s = snippet
            .replace("ws://127.0.0.1:8080/ws", &format!("ws://{web}/ws"))
            .replace(
                "console.log(e.data);",
                "{ (window.got = window.got || []).push(e.data); }",
            );
        format!("<!doctype html><title>my app</title>{s}<script>window.onerror = null;</script>")
    };
    for named in [false, true] {
        // The site's address first, so the animator can be told it.
        let l = std::net::TcpListener::bind("127.0.0.1:0").expect("a port");
        let site_port = l.local_addr().expect("an address").port();
        drop(l);
        let origin = format!("http://127.0.0.1:{site_port}");
        let mut args = vec!["--no-render", "--loop-ms", "10", "--web", "127.0.0.1:0"];
        if named {
            args.extend(["--web-origin", origin.as_str()]);
        }
        let a = Animator::start(&args);
        let web = a.web.clone().expect("the viewer's address");
        let html = page(&web);
        let site = serve_page(site_port, html);
        let tab = Browser::start();
        tab.go(&format!("http://{site}/"));
        std::thread::sleep(Duration::from_millis(1500));
        let got = tab.run("return window.got || []");
        let mut c = a.connect();
        let brl = crate::common::net::Client::motor(&c.settle("Brl"), "Brl")["value"].as_f64();
        eprintln!("named {named}: the page got {got}, Brl {brl:?}");
        if named {
            assert!(got.to_string().contains("SPEECH start"), "{got}");
            assert_eq!(brl, Some(100.0));
        } else {
            assert_eq!(
                got,
                serde_json::json!([]),
                "a page of another site got nothing"
            );
            assert_ne!(brl, Some(100.0), "and moved nothing");
        }
        let _ = a.terminate();
    }
}

/// Random bytes at the web port, before and after an upgrade, and random
/// messages on open sockets: nothing panics, and the face answers.
#[test]
fn random_input_at_the_web_port_breaks_nothing() {
    use rand::rngs::SmallRng;
    use rand::{Rng, SeedableRng};
    let a = Animator::start(&["--no-render", "--loop-ms", "10", "--web", "127.0.0.1:0"]);
    let web = a.web.clone().expect("the viewer's address");
    let mut rng = SmallRng::seed_from_u64(36);
    let pieces: [&[u8]; 8] = [
        b"GET ",
        b"/ws ",
        b"HTTP/1.1\r\n",
        b"Host: 127.0.0.1\r\n",
        b"Upgrade: websocket\r\nConnection: Upgrade\r\n",
        b"Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n",
        b"\r\n",
        b"\x81\xfe\xff\xff",
    ];
    for _ in 0..150 {
        let Ok(mut s) = TcpStream::connect(&web) else {
            continue;
        };
        let _ = s.set_read_timeout(Some(Duration::from_millis(200)));
        for _ in 0..rng.random_range(1..12) {
            let bytes: Vec<u8> = if rng.random_bool(0.6) {
                pieces[rng.random_range(0..pieces.len())].to_vec()
            } else {
                (0..rng.random_range(1..300))
                    .map(|_| rng.random())
                    .collect()
            };
            if s.write_all(&bytes).is_err() {
                break;
            }
        }
        let mut sink = [0u8; 512];
        let _ = s.read(&mut sink);
    }
    for _ in 0..30 {
        let Ok(mut ws) = open(&web, "/ws/view", None) else {
            continue;
        };
        for _ in 0..rng.random_range(1..20) {
            let m = match rng.random_range(0..4) {
                0 => Message::binary(
                    (0..rng.random_range(0..2000))
                        .map(|_| rng.random::<u8>())
                        .collect::<Vec<u8>>(),
                ),
                1 => Message::text(
                    (0..rng.random_range(0..200))
                        .map(|_| char::from(rng.random_range(32u8..127)))
                        .collect::<String>(),
                ),
                2 => Message::text("<bml id=\"x\"><speech id=\"s\"><text>hi"),
                _ => Message::Ping(vec![1, 2, 3].into()),
            };
            if ws.send(m).is_err() {
                break;
            }
        }
    }
    let mut c = a.connect();
    let state = c.ask("? state");
    assert!(state["frame"].as_u64().is_some(), "{state}");
    let mut ws = open(&web, "/ws", None).expect("still opens");
    ws.send(Message::text("? stats")).expect("sent");
    assert!(text(&mut ws).starts_with('{'));
    let (code, log) = a.terminate();
    assert!(!log.contains("panicked"), "{log}");
    let _ = code;
}
