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
    std::fs::write(&token, "hunter22\n").expect("written");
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
