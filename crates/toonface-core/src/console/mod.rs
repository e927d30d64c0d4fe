//! The console's state and what keys and protocol lines do to it. No
//! terminal and no socket here: [`App::handle_key`] returns the protocol
//! lines to send, [`App::on_line`] takes the lines received, and drawing
//! (`ui.rs`) is a pure function of `&App`.

mod fold;
mod keys;
mod log;

use std::collections::VecDeque;
use std::time::Instant;

use crate::face::Motor;
use crate::protocol::json::{Answer, MotorInfo, State};
use crate::protocol::{ExpressionRef, Query, Record, Reply};
use crate::scheduler::Ease;

pub use keys::{Key, KeyCode, LineEditor};
pub use log::{LogView, wrapped};

/// The motors in the order the console shows them, grouped by feature:
/// the paper's, then a nose's and ears' (shown for a face that has them).
pub const GROUPS: [(&str, &[Motor]); 8] = {
    use Motor::*;
    [
        ("Brow right", &[Brm, Brc, Brl]),
        ("Brow left", &[Blm, Blc, Bll]),
        ("Eyes", &[Eru, Erl, Elu, Ell]),
        ("Mouth", &[Mb, Mrh, Mrv, Mlh, Mlv]),
        ("Pupils", &[Prh, Prv, Plh, Plv]),
        ("Head", &[Hh, Hv]),
        ("Nose", &[Nt, Nrh, Nrv, Nlh, Nlv]),
        ("Ears", &[Earh, Earv, Ealh, Ealv]),
    ]
};

/// The paper's motors, in display order: what a face without a nose or
/// ears shows.
pub fn display_order() -> Vec<Motor> {
    groups_of(|m| m.part() == crate::face::Part::Paper)
        .into_iter()
        .flat_map(|(_, m)| m)
        .collect()
}

/// The groups, each with the motors `has` keeps; a group left empty goes.
fn groups_of(has: impl Fn(Motor) -> bool) -> Vec<(&'static str, Vec<Motor>)> {
    GROUPS
        .iter()
        .map(|(name, ms)| {
            (
                *name,
                ms.iter().copied().filter(|m| has(*m)).collect::<Vec<_>>(),
            )
        })
        .filter(|(_, ms)| !ms.is_empty())
        .collect()
}

/// A motor as the last `? state` line had it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MotorNow {
    pub value: f64,
    pub target: f64,
    pub pending: u64,
    /// Whether speech (a layer over the clients' base) moves it now.
    pub speech: bool,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Link {
    Connecting,
    Connected,
    Lost(String),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Focus {
    Motors,
    Command,
}

/// The log keeps this many lines.
pub const LOG_LINES: usize = 1000;

/// The width JSON answers are folded to in the log.
pub const FOLD_WIDTH: usize = 100;

/// A nudge adds to the newest target the console sent for a motor until
/// the animator's state shows it, or this many frames have passed since
/// (another client moved the motor meanwhile).
pub const SENT_FRAMES: u64 = 100;

/// What the lower pane shows where the terminal is too narrow for the
/// side column (`v` cycles).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pane {
    Log,
    Speech,
    Clients,
}

impl Pane {
    pub const ALL: [Pane; 3] = [Pane::Log, Pane::Speech, Pane::Clients];

    pub fn next(self) -> Pane {
        match self {
            Pane::Log => Pane::Speech,
            Pane::Speech => Pane::Clients,
            Pane::Clients => Pane::Log,
        }
    }

    pub fn title(self) -> &'static str {
        match self {
            Pane::Log => "Log",
            Pane::Speech => "Speech",
            Pane::Clients => "Clients",
        }
    }
}

#[derive(Debug, Clone)]
pub struct App {
    pub addr: String,
    pub link: Link,
    pub face: String,
    pub motors: Vec<MotorInfo>,
    /// Indexed like [`display_order`].
    pub now: [MotorNow; Motor::COUNT],
    pub frame: u64,
    pub loop_ms: f64,
    pub late: u64,
    pub clients: u64,
    /// Addresses of the connected clients, from `? stats`.
    pub peers: Vec<String>,
    pub fps: f64,
    pub speech_text: String,
    pub speech_word: String,
    /// The DECtalk as learned: start latency (ms) and syllables a second
    /// (shown as `unit: 153 ms, 4.11 syl/s`).
    pub unit: (Option<f64>, Option<f64>),
    pub speaking: bool,
    pub log: VecDeque<String>,
    pub input: LineEditor,
    pub focus: Focus,
    pub selected: usize,
    pub fast: bool,
    pub duration_ms: u32,
    pub quit: bool,
    /// The face's expressions (`? expressions`), for the keys 1 to 9.
    pub expressions: Vec<String>,
    /// The stage's faces (`? faces`) and which one the console addresses.
    pub faces: Vec<String>,
    pub addressed: usize,
    /// The expressions on the face and their target intensity.
    pub active: Vec<(String, f64)>,
    /// How many rows the log is scrolled back from its newest (0: it
    /// follows).
    pub log_scroll: usize,
    /// The log pane's size as last drawn (paging moves by its height).
    pub log_view: LogView,
    /// The log has the whole screen between the header and the
    /// expressions (`z`).
    pub log_zoom: bool,
    /// The lower pane of the narrow layout.
    pub pane: Pane,
    fps_mark: Option<(Instant, u64)>,
    /// Queries typed on the command line whose answers the log shows.
    asked: VecDeque<Query>,
    /// The newest target sent for each motor (display order) and the frame
    /// it was sent at.
    sent: [Option<(f64, u64)>; Motor::COUNT],
}

/// The most characters of a server's text kept for a log line or the
/// speech line.
const LOG_WIDTH: usize = 400;
/// The most kept of a name (the face's, a motor's, a unit).
const NAME_WIDTH: usize = 60;

/// `text` safe to put on a terminal: control characters (an escape
/// sequence from a hostile server, a DECtalk control byte) in caret
/// notation (`^[`), cut to `max` characters.
pub fn printable(text: &str, max: usize) -> String {
    let mut out = String::new();
    for (n, c) in text.chars().enumerate() {
        if n >= max {
            out.push('…');
            break;
        }
        match c {
            '\0'..='\u{1f}' => {
                out.push('^');
                out.push(char::from(b'@' + c as u8));
            }
            '\u{7f}' => out.push_str("^?"),
            c if c.is_control() => out.push('\u{fffd}'),
            c => out.push(c),
        }
    }
    out
}

impl App {
    /// The face's motor groups as the console shows them: the paper's, and
    /// a nose's and ears' when `? motors` says the face has them. The
    /// paper's come first, so a face's motors keep their places.
    pub fn groups(&self) -> Vec<(&'static str, Vec<Motor>)> {
        groups_of(|m| {
            m.part() == crate::face::Part::Paper || self.motors.iter().any(|i| i.code == m)
        })
    }

    /// The face's motors, in display order ([`App::groups`]).
    pub fn order(&self) -> Vec<Motor> {
        self.groups().into_iter().flat_map(|(_, m)| m).collect()
    }

    pub fn new(addr: &str) -> App {
        App {
            addr: addr.to_string(),
            link: Link::Connecting,
            face: String::new(),
            motors: Vec::new(),
            now: [MotorNow::default(); Motor::COUNT],
            frame: 0,
            loop_ms: 0.0,
            late: 0,
            clients: 0,
            peers: Vec::new(),
            fps: 0.0,
            speech_text: String::new(),
            speech_word: String::new(),
            unit: (None, None),
            speaking: false,
            expressions: Vec::new(),
            faces: Vec::new(),
            addressed: 0,
            active: Vec::new(),
            log: VecDeque::new(),
            input: LineEditor::default(),
            focus: Focus::Motors,
            selected: 0,
            fast: false,
            duration_ms: 200,
            quit: false,
            log_scroll: 0,
            log_view: LogView::default(),
            log_zoom: false,
            pane: Pane::Log,
            fps_mark: None,
            asked: VecDeque::new(),
            sent: [None; Motor::COUNT],
        }
    }

    pub fn info(&self, code: Motor) -> Option<&MotorInfo> {
        self.motors.iter().find(|m| m.code == code)
    }

    pub fn push_log(&mut self, line: impl Into<String>) {
        let line = printable(&line.into(), LOG_WIDTH);
        // Scrolled back, the view stays on what it shows.
        if self.log_scroll > 0 {
            self.log_scroll += wrapped(&line, self.log_view.width).len();
        }
        self.log.push_back(line);
        while self.log.len() > LOG_LINES {
            self.log.pop_front();
        }
        self.log_scroll = self.log_scroll.min(self.log_scroll_max());
    }

    /// The answer to a query typed on the command line, folded to fit.
    fn log_answer(&mut self, json: &str) {
        match serde_json::from_str::<serde_json::Value>(json) {
            Ok(v) => {
                for line in fold::fold(&v, FOLD_WIDTH) {
                    self.push_log(line);
                }
            }
            Err(_) => self.push_log(json),
        }
    }

    /// Whether the oldest typed query is answered by `answer`; if so it is
    /// no longer waited for.
    fn answers_typed(&mut self, answer: &Answer) -> bool {
        let kind = match answer {
            Answer::State(_) => Query::State,
            Answer::Motors(_) => Query::Motors,
            Answer::Stats(_) => Query::Stats,
            Answer::Expressions(_) => Query::Expressions,
            Answer::Faces(_) => Query::Faces,
        };
        if self.asked.front() == Some(&kind) {
            self.asked.pop_front();
            return true;
        }
        false
    }

    /// The lines to send after the console's claim on its slot, when the
    /// connection (re)opens.
    pub fn hello() -> Vec<String> {
        vec![
            "! watch on".into(),
            "? motors".into(),
            "? expressions".into(),
            "? stats".into(),
            "? faces".into(),
        ]
    }

    /// What addresses the next face of the stage (key `n`): state lines
    /// and the motors' ranges from it from now on. Nothing with one face.
    pub fn next_face(&mut self) -> Vec<String> {
        if self.faces.len() < 2 {
            return vec![];
        }
        let next = &self.faces[(self.addressed + 1) % self.faces.len()];
        self.sent = [None; Motor::COUNT];
        let lines = vec![
            "! watch off".to_string(),
            format!("! face {next}"),
            "! watch on".to_string(),
            "? motors".to_string(),
            "? expressions".to_string(),
            "? faces".to_string(),
        ];
        self.push_log(format!("> ! face {next}"));
        lines
    }

    /// One line from the animator, received at `at`.
    pub fn on_line(&mut self, line: &str, at: Instant) {
        let answer = match Reply::parse(line) {
            Ok(Reply::Json(answer)) => *answer,
            Ok(Reply::Frame {
                width,
                height,
                png_base64,
            }) => {
                if matches!(self.asked.front(), Some(Query::Frame { .. })) {
                    self.asked.pop_front();
                }
                let bytes = png_base64.len() / 4 * 3;
                return self.push_log(format!(
                    "FRAME {width}x{height}: a PNG of about {bytes} bytes (base64; `toonface` clients decode it)"
                ));
            }
            Ok(reply) => {
                if reply.is_err() && matches!(self.asked.front(), Some(Query::Frame { .. })) {
                    self.asked.pop_front();
                }
                let text = reply.to_string();
                let needs_token = reply.is_err() && text.contains("needs `! auth");
                self.push_log(text);
                if needs_token {
                    self.push_log(
                        "the animator needs its secret: start the console with --token FILE (the file the animator's --token names)",
                    );
                }
                return;
            }
            // JSON that is no answer of ours.
            Err(_) if line.starts_with(['{', '[']) => {
                return self.push_log(format!("(unreadable) {line}"));
            }
            // Not one of ours: shown as it came (made printable).
            Err(_) => return self.push_log(line),
        };
        if self.answers_typed(&answer) {
            self.log_answer(line);
        }
        match answer {
            Answer::Motors(m) => {
                self.face = printable(&m.face, NAME_WIDTH);
                self.motors = m.motors;
                for m in &mut self.motors {
                    m.name = printable(&m.name, NAME_WIDTH);
                    m.unit = printable(&m.unit, NAME_WIDTH);
                }
            }
            // `? stats`: who is connected.
            Answer::Stats(s) => self.peers = s.peers,
            Answer::Expressions(e) => {
                self.expressions = e
                    .expressions
                    .into_iter()
                    .map(|x| printable(&x.name, NAME_WIDTH))
                    .collect();
            }
            Answer::State(s) => self.on_state(s, at),
            Answer::Faces(f) => {
                self.addressed = f.iter().position(|x| x.addressed).unwrap_or(0);
                self.faces = f
                    .into_iter()
                    .map(|x| printable(&x.name, NAME_WIDTH))
                    .collect();
            }
        }
    }

    fn on_state(&mut self, s: State, at: Instant) {
        self.frame = s.frame;
        self.loop_ms = s.loop_ms;
        self.late = s.late;
        self.clients = s.clients as u64;
        let order = self.order();
        for m in s.motors {
            if let Some(i) = order.iter().position(|c| *c == m.code) {
                self.now[i] = MotorNow {
                    value: m.value,
                    target: m.target,
                    pending: m.pending,
                    speech: m.layers.contains_key("speech"),
                };
                if let Some((sent, at)) = self.sent[i]
                    && ((m.target - sent).abs() < 1e-3 || self.frame > at + SENT_FRAMES)
                {
                    self.sent[i] = None;
                }
            }
        }
        self.active = s
            .expressions
            .into_iter()
            .map(|e| (printable(&e.name, NAME_WIDTH), e.target))
            .collect();
        self.speaking = s.speech.speaking;
        self.speech_text = printable(&s.speech.text.unwrap_or_default(), LOG_WIDTH);
        self.speech_word = printable(&s.speech.word.unwrap_or_default(), NAME_WIDTH);
        self.unit = (s.speech.unit_latency_ms, s.speech.unit_syllables_per_second);
        // Frames per second over at least half a second.
        match self.fps_mark {
            Some((t, f)) if at.duration_since(t).as_secs_f64() >= 0.5 => {
                self.fps =
                    (self.frame.saturating_sub(f)) as f64 / at.duration_since(t).as_secs_f64();
                self.fps_mark = Some((at, self.frame));
            }
            None => self.fps_mark = Some((at, self.frame)),
            _ => {}
        }
    }

    /// How far one nudge moves the selected motor, in its units.
    pub fn step(&self, code: Motor) -> f64 {
        let base = match self.info(code) {
            Some(m) => (m.max - m.min) / 50.0,
            None => 2.0,
        };
        if self.fast { base * 5.0 } else { base }
    }
}

#[cfg(test)]
mod tests;
