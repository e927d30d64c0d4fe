//! A `toonface run --headless` process and a line client for it, for the
//! tests that speak the protocol over real sockets.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use serde_json::Value;

/// A running `toonface run --headless`.
pub struct Animator {
    pub child: Child,
    pub addr: String,
    /// The viewer's address (`--web`), as it printed it.
    pub web: Option<String>,
    stderr: Arc<Mutex<String>>,
}

impl Animator {
    pub fn start(extra: &[&str]) -> Animator {
        let mut child = super::bin::toonface()
            .args(["run", "--headless", "--size", "160x120"])
            // Port 0 (any free one) unless the test names one.
            .args(if extra.contains(&"--port") {
                &[][..]
            } else {
                &["--port", "0"][..]
            })
            // A still face unless the test is about idle behaviour: the
            // protocol's tests check exact motor values.
            .args(if extra.contains(&"--idle") {
                &[][..]
            } else {
                &["--idle", "off"][..]
            })
            .args(extra)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("toonface runs");
        let mut stdout = BufReader::new(child.stdout.take().expect("stdout"));
        let addr = super::harness::listening_address(&mut stdout).unwrap_or_else(|e| {
            let mut err = String::new();
            if let Some(mut log) = child.stderr.take() {
                let _ = log.read_to_string(&mut err);
            }
            panic!("toonface run printed no address ({e}):\n{err}");
        });
        let web = extra.contains(&"--web").then(|| {
            let mut line = String::new();
            let _ = stdout.read_line(&mut line);
            let addr = line.trim().strip_prefix("web viewer on http://");
            let addr = addr.and_then(|a| a.strip_suffix('/'));
            addr.unwrap_or_else(|| panic!("no viewer address: {line:?}"))
                .to_string()
        });
        // Keep draining stdout and stderr so the child never blocks on them.
        std::thread::spawn(move || for _ in stdout.lines() {});
        let stderr = Arc::new(Mutex::new(String::new()));
        let mut err = child.stderr.take().expect("stderr");
        let sink = stderr.clone();
        std::thread::spawn(move || {
            let mut buf = [0u8; 4096];
            while let Ok(n) = err.read(&mut buf) {
                if n == 0 {
                    break;
                }
                if let Ok(mut s) = sink.lock() {
                    s.push_str(&String::from_utf8_lossy(&buf[..n]));
                }
            }
        });
        Animator {
            child,
            addr,
            web,
            stderr,
        }
    }

    /// What the process has logged so far.
    pub fn log(&self) -> String {
        self.stderr.lock().map(|s| s.clone()).unwrap_or_default()
    }

    pub fn connect(&self) -> Client {
        Client::new(TcpStream::connect(&self.addr).expect("connects"))
    }

    pub fn terminate(self) -> (Option<i32>, String) {
        let (code, log, _) = self.signal("TERM");
        (code, log)
    }

    /// Sends `signal` (`TERM`, `INT`...) and waits for the exit: its
    /// status, the log, and how long the exit took.
    pub fn signal(mut self, signal: &str) -> (Option<i32>, String, Duration) {
        Command::new("kill")
            .args([&format!("-{signal}"), &self.child.id().to_string()])
            .status()
            .expect("kill");
        let t = Instant::now();
        loop {
            if let Ok(Some(status)) = self.child.try_wait() {
                let took = t.elapsed();
                // Give the stderr reader a moment to take the last lines.
                std::thread::sleep(Duration::from_millis(100));
                return (status.code(), self.log(), took);
            }
            assert!(
                t.elapsed() < Duration::from_secs(10),
                "no exit after SIG{signal}"
            );
            std::thread::sleep(Duration::from_millis(5));
        }
    }
}

impl Drop for Animator {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

pub struct Client {
    pub stream: TcpStream,
    reader: BufReader<TcpStream>,
}

impl Client {
    pub fn new(stream: TcpStream) -> Client {
        stream
            .set_read_timeout(Some(Duration::from_secs(5)))
            .expect("timeout");
        let reader = BufReader::new(stream.try_clone().expect("clone"));
        Client { stream, reader }
    }

    pub fn send(&mut self, bytes: &[u8]) {
        self.stream.write_all(bytes).expect("writes");
    }

    pub fn line(&mut self) -> String {
        let mut s = String::new();
        self.reader.read_line(&mut s).expect("a reply within 5 s");
        s.trim_end().to_string()
    }

    pub fn ask(&mut self, q: &str) -> Value {
        self.send(format!("{q}\r\n").as_bytes());
        loop {
            let l = self.line();
            if l.starts_with('{') {
                return serde_json::from_str(&l).expect("JSON");
            }
        }
    }

    pub fn motor(state: &Value, code: &str) -> Value {
        state["motors"]
            .as_array()
            .expect("motors")
            .iter()
            .find(|m| m["code"] == code)
            .expect("motor")
            .clone()
    }

    /// Polls `? state` until `code` has no pending slices.
    pub fn settle(&mut self, code: &str) -> Value {
        let t = Instant::now();
        loop {
            let s = self.ask("? state");
            if Client::motor(&s, code)["pending"] == 0 {
                return s;
            }
            assert!(
                t.elapsed() < Duration::from_secs(10),
                "{code} never settled"
            );
        }
    }
}
