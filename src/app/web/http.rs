//! One HTTP request (parsed with `httparse`): the viewer's two files, a
//! WebSocket upgrade on `/ws` or `/ws/view` from an allowed origin, and
//! a plain refusal for anything else. No path from a request reaches the
//! file system: the files are built into the binary.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use super::{HEAD_WAIT, MAX_HEAD, Viewers, socket};

const INDEX: &str = include_str!("page/index.html");
const SCRIPT: &str = include_str!("page/viewer.js");

/// Who may use the site: the hosts it answers to and the origins whose
/// pages may open a WebSocket.
#[derive(Debug)]
pub(super) struct Site {
    hosts: Vec<String>,
    origins: Vec<String>,
}

impl Site {
    pub(super) fn new(local: SocketAddr, extra: &[String]) -> Site {
        let port = local.port();
        let mut hosts = vec![
            format!("127.0.0.1:{port}"),
            format!("localhost:{port}"),
            format!("[::1]:{port}"),
        ];
        if !local.ip().is_unspecified() && !local.ip().is_loopback() {
            hosts.push(local.to_string());
        }
        let mut origins: Vec<String> = hosts.iter().map(|h| format!("http://{h}")).collect();
        for o in extra {
            let o = o.trim_end_matches('/').to_string();
            if let Some(h) = o.split_once("://").map(|(_, h)| h.to_string()) {
                hosts.push(h);
            }
            origins.push(o);
        }
        Site { hosts, origins }
    }

    /// Whether a request naming `host` (its `Host` header) is for this
    /// site: a page on another name that resolves here (DNS rebinding) is
    /// not.
    fn serves(&self, host: Option<&str>) -> bool {
        host.is_some_and(|h| self.hosts.iter().any(|x| x.eq_ignore_ascii_case(h)))
    }

    /// Whether a page from `origin` may open a WebSocket; a client that is
    /// not a browser sends none, and is let in by the token as on TCP.
    fn allows(&self, origin: Option<&str>) -> bool {
        origin.is_none_or(|o| self.origins.iter().any(|x| x.eq_ignore_ascii_case(o)))
    }
}

/// A request's head, read and parsed.
struct Head {
    method: String,
    path: String,
    headers: Vec<(String, String)>,
}

impl Head {
    fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(name))
            .map(|(_, v)| v.as_str())
    }

    fn upgrade(&self) -> bool {
        self.header("upgrade")
            .is_some_and(|u| u.eq_ignore_ascii_case("websocket"))
    }
}

/// Reads one request head; Err says what to answer.
fn read_head(stream: &mut TcpStream) -> Result<Head, (u16, &'static str)> {
    let started = Instant::now();
    let mut buf = Vec::with_capacity(1024);
    let mut chunk = [0u8; 1024];
    let _ = stream.set_read_timeout(Some(HEAD_WAIT));
    loop {
        let mut headers = [httparse::EMPTY_HEADER; 32];
        let mut req = httparse::Request::new(&mut headers);
        match req.parse(&buf) {
            Ok(httparse::Status::Complete(_)) => {
                return Ok(Head {
                    method: req.method.unwrap_or("").to_string(),
                    path: req.path.unwrap_or("").to_string(),
                    headers: req
                        .headers
                        .iter()
                        .map(|h| {
                            let v = String::from_utf8_lossy(h.value).into_owned();
                            (h.name.to_string(), v)
                        })
                        .collect(),
                });
            }
            Ok(httparse::Status::Partial) => {}
            Err(_) => return Err((400, "not an HTTP request")),
        }
        if buf.len() >= MAX_HEAD {
            return Err((431, "the request's head is over 8 KiB"));
        }
        if started.elapsed() >= HEAD_WAIT {
            return Err((408, "no whole request head within 5 s"));
        }
        match stream.read(&mut chunk) {
            Ok(0) | Err(_) => return Err((408, "the request's head did not come")),
            Ok(n) => buf.extend_from_slice(&chunk[..n]),
        }
    }
}

/// Answers with `body` (only its length, to a HEAD request).
fn respond(stream: &mut TcpStream, status: u16, kind: &str, body: &str) {
    respond_to(stream, "GET", status, kind, body);
}

fn respond_to(stream: &mut TcpStream, method: &str, status: u16, kind: &str, body: &str) {
    let reason = match status {
        200 => "OK",
        400 => "Bad Request",
        403 => "Forbidden",
        404 => "Not Found",
        405 => "Method Not Allowed",
        408 => "Request Timeout",
        426 => "Upgrade Required",
        431 => "Request Header Fields Too Large",
        _ => "Error",
    };
    let head = format!(
        "HTTP/1.1 {status} {reason}\r\nContent-Type: {kind}\r\nContent-Length: {}\r\nCache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\nContent-Security-Policy: default-src 'self'; connect-src 'self'; style-src 'self' 'unsafe-inline'\r\nConnection: close\r\n\r\n",
        body.len()
    );
    let _ = stream.write_all(head.as_bytes());
    if method != "HEAD" {
        let _ = stream.write_all(body.as_bytes());
    }
}

/// Serves one connection: a file, a refusal, or a WebSocket to its end.
pub(super) fn serve(
    mut stream: TcpStream,
    peer: SocketAddr,
    site: &Site,
    tcp: SocketAddr,
    viewers: &Arc<Viewers>,
    stop: &Arc<AtomicBool>,
) {
    let head = match read_head(&mut stream) {
        Ok(h) => h,
        Err((status, why)) => return respond(&mut stream, status, "text/plain", why),
    };
    if !site.serves(head.header("host")) {
        log::warn!("web: {peer}: Host {:?} refused", head.header("host"));
        let why =
            "this viewer answers to its own address only (127.0.0.1, localhost, or a --web-origin)";
        return respond(&mut stream, 403, "text/plain", why);
    }
    let path = head.path.split('?').next().unwrap_or("");
    match (head.method.as_str(), path, head.upgrade()) {
        ("GET", "/ws" | "/ws/view", true) => {
            let origin = head.header("origin");
            if !site.allows(origin) {
                log::warn!("web: {peer}: a page from {origin:?} refused");
                let why = "a page from this origin may not drive the face (see --web-origin)";
                return respond(&mut stream, 403, "text/plain", why);
            }
            let Some(key) = head.header("sec-websocket-key") else {
                return respond(&mut stream, 400, "text/plain", "no Sec-WebSocket-Key");
            };
            let accept = tungstenite::handshake::derive_accept_key(key.trim().as_bytes());
            let upgrade = format!(
                "HTTP/1.1 101 Switching Protocols\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Accept: {accept}\r\n\r\n"
            );
            if stream.write_all(upgrade.as_bytes()).is_err() {
                return;
            }
            let watch = path == "/ws/view";
            socket::run(stream, peer, tcp, watch.then_some(viewers), stop);
        }
        ("GET", "/ws" | "/ws/view", false) => {
            respond(&mut stream, 426, "text/plain", "a WebSocket lives here")
        }
        (m @ ("GET" | "HEAD"), "/" | "/index.html", _) => {
            respond_to(&mut stream, m, 200, "text/html; charset=utf-8", INDEX)
        }
        (m @ ("GET" | "HEAD"), "/viewer.js", _) => respond_to(
            &mut stream,
            m,
            200,
            "text/javascript; charset=utf-8",
            SCRIPT,
        ),
        ("GET" | "HEAD", _, _) => respond(&mut stream, 404, "text/plain", "not found"),
        _ => respond(&mut stream, 405, "text/plain", "only GET"),
    }
}
