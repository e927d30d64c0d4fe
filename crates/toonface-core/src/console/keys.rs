//! What keys do: the motor list's keys, the expression keys, the
//! command line (a one-line editor with history), and the log's paging.

use super::{App, Ease, ExpressionRef, Focus, Motor, Query, Record};
use crate::protocol::{ExpressionRecord, MotorRecord, parse_line};

/// A key, as the console's state sees it (the terminal's own key events
/// are translated in `console::run`, so this module needs no terminal).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KeyCode {
    Char(char),
    Up,
    Down,
    Left,
    Right,
    Home,
    End,
    Enter,
    Esc,
    Tab,
    Backspace,
    Delete,
    PageUp,
    PageDown,
}

/// A key press: the key, and whether Ctrl was held.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Key {
    pub code: KeyCode,
    pub ctrl: bool,
}

impl Key {
    pub fn new(code: KeyCode) -> Key {
        Key { code, ctrl: false }
    }

    pub fn ctrl(c: char) -> Key {
        Key {
            code: KeyCode::Char(c),
            ctrl: true,
        }
    }
}

/// A one-line editor with history.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LineEditor {
    pub text: String,
    /// Cursor position in characters.
    pub cursor: usize,
    pub history: Vec<String>,
    /// Position while browsing history (None: editing a new line).
    browsing: Option<usize>,
}

impl LineEditor {
    /// Empties the line (history is kept).
    pub fn clear(&mut self) {
        self.text.clear();
        self.cursor = 0;
        self.browsing = None;
    }

    fn byte(&self, char_pos: usize) -> usize {
        self.text
            .char_indices()
            .nth(char_pos)
            .map(|(i, _)| i)
            .unwrap_or(self.text.len())
    }

    fn len(&self) -> usize {
        self.text.chars().count()
    }

    /// Edits; returns a finished line on Enter.
    pub fn key(&mut self, key: Key) -> Option<String> {
        match key.code {
            KeyCode::Char(c) if !key.ctrl => {
                let at = self.byte(self.cursor);
                self.text.insert(at, c);
                self.cursor += 1;
            }
            KeyCode::Char('a') => self.cursor = 0,
            KeyCode::Char('e') => self.cursor = self.len(),
            KeyCode::Char('u') => {
                let at = self.byte(self.cursor);
                self.text.drain(..at);
                self.cursor = 0;
            }
            KeyCode::Backspace if self.cursor > 0 => {
                self.cursor -= 1;
                let at = self.byte(self.cursor);
                self.text.remove(at);
            }
            KeyCode::Delete if self.cursor < self.len() => {
                let at = self.byte(self.cursor);
                self.text.remove(at);
            }
            KeyCode::Left => self.cursor = self.cursor.saturating_sub(1),
            KeyCode::Right => self.cursor = (self.cursor + 1).min(self.len()),
            KeyCode::Home => self.cursor = 0,
            KeyCode::End => self.cursor = self.len(),
            KeyCode::Up if !self.history.is_empty() => {
                let i = match self.browsing {
                    None => self.history.len() - 1,
                    Some(i) => i.saturating_sub(1),
                };
                self.browsing = Some(i);
                self.text = self.history[i].clone();
                self.cursor = self.len();
            }
            KeyCode::Down => {
                if let Some(i) = self.browsing {
                    if i + 1 < self.history.len() {
                        self.browsing = Some(i + 1);
                        self.text = self.history[i + 1].clone();
                    } else {
                        self.browsing = None;
                        self.text.clear();
                    }
                    self.cursor = self.len();
                }
            }
            KeyCode::Enter => {
                let line = std::mem::take(&mut self.text);
                self.cursor = 0;
                self.browsing = None;
                if line.trim().is_empty() {
                    return None;
                }
                if self.history.last() != Some(&line) {
                    self.history.push(line.clone());
                }
                return Some(line);
            }
            _ => {}
        }
        None
    }
}

impl App {
    /// `target` within the motor's range, to two decimals.
    fn clamped(&self, code: Motor, target: f64) -> f64 {
        let target = match self.info(code) {
            // A server's min above its max must not panic the console.
            Some(m) => target.clamp(m.min.min(m.max), m.max.max(m.min)),
            None => target,
        };
        (target * 100.0).round() / 100.0
    }

    fn target_line(&self, code: Motor, target: f64) -> String {
        Record::Motor(MotorRecord {
            motor: code,
            position: target as f32,
            duration_ms: f64::from(self.duration_ms),
            ease: Ease::Linear,
        })
        .to_string()
    }

    /// `@ NAME INTENSITY DURATION`.
    fn expression_line(&self, name: String, intensity: f32) -> String {
        Record::Expression(ExpressionRecord {
            what: ExpressionRef::Named(name),
            intensity,
            duration_ms: f64::from(self.duration_ms),
            ease: Ease::Linear,
        })
        .to_string()
    }

    /// A key press; returns the protocol lines to send.
    pub fn handle_key(&mut self, key: Key) -> Vec<String> {
        if key == Key::ctrl('c') {
            self.quit = true;
            return vec![];
        }
        match key.code {
            KeyCode::PageUp => {
                self.log_scroll = (self.log_scroll + self.log_page()).min(self.log_scroll_max());
                return vec![];
            }
            KeyCode::PageDown => {
                self.log_scroll = self.log_scroll.saturating_sub(self.log_page());
                return vec![];
            }
            _ => {}
        }
        if key.code == KeyCode::Tab {
            self.focus = match self.focus {
                Focus::Motors => Focus::Command,
                Focus::Command => Focus::Motors,
            };
            return vec![];
        }
        match self.focus {
            Focus::Command => {
                // Esc clears the line and leaves it.
                if key.code == KeyCode::Esc {
                    self.input.clear();
                    self.focus = Focus::Motors;
                    return vec![];
                }
                let enter = key.code == KeyCode::Enter;
                let sent = self.input.key(key);
                // Enter (a line sent or an empty one) gives the keys back
                // to the motors; a record's first character opens it again.
                if enter {
                    self.focus = Focus::Motors;
                }
                match sent {
                    Some(line) => {
                        self.push_log(format!("> {line}"));
                        // A query's answer is shown in the log.
                        if let [Ok(Record::Query(q))] = parse_line(&line).as_slice()
                            && *q != Query::Help
                        {
                            self.asked.push_back(*q);
                        }
                        vec![line]
                    }
                    None => vec![],
                }
            }
            Focus::Motors => self.motor_key(key),
        }
    }

    /// The keys that do not concern the selected motor: a record's first
    /// character, and the expression keys.
    fn typed(&mut self, c: char) -> Option<Vec<String>> {
        match c {
            // A record's first character opens the command line with it.
            '#' | '$' | '@' | '?' | '!' => {
                self.focus = Focus::Command;
                self.input.text = c.to_string();
                self.input.cursor = 1;
                Some(vec![])
            }
            '1'..='9' => {
                let n = c as usize - '1' as usize;
                let Some(name) = self.expressions.get(n).cloned() else {
                    return Some(vec![]);
                };
                // On at full intensity, or off again.
                let on = self.active.iter().any(|(a, t)| *a == name && *t > 0.0);
                let line = self.expression_line(name, if on { 0.0 } else { 100.0 });
                self.push_log(format!("> {line}"));
                Some(vec![line])
            }
            '0' => {
                let lines: Vec<String> = self
                    .active
                    .iter()
                    .filter(|(_, t)| *t > 0.0)
                    .map(|(name, _)| self.expression_line(name.clone(), 0.0))
                    .collect();
                for l in &lines {
                    self.push_log(format!("> {l}"));
                }
                Some(lines)
            }
            _ => None,
        }
    }

    fn motor_key(&mut self, key: Key) -> Vec<String> {
        if let KeyCode::Char(c) = key.code
            && !key.ctrl
            && let Some(lines) = self.typed(c)
        {
            return lines;
        }
        let order = self.order();
        let selected = self.selected.min(order.len() - 1);
        let code = order[selected];
        // Nudges add to the newest target sent, so quick presses add up.
        let base = self.sent[selected].map_or(self.now[selected].target, |(t, _)| t);
        let send = |app: &mut App, target: f64| {
            let target = app.clamped(code, target);
            app.sent[selected] = Some((target, app.frame));
            let line = app.target_line(code, target);
            app.push_log(format!("> {line}"));
            vec![line]
        };
        match key.code {
            KeyCode::Up | KeyCode::Char('k') => {
                self.selected = (self.selected + order.len() - 1) % order.len();
                vec![]
            }
            KeyCode::Down | KeyCode::Char('j') => {
                self.selected = (self.selected + 1) % order.len();
                vec![]
            }
            KeyCode::Right | KeyCode::Char('l') => {
                let s = self.step(code);
                send(self, base + s)
            }
            KeyCode::Left | KeyCode::Char('h') => {
                let s = self.step(code);
                send(self, base - s)
            }
            KeyCode::Char('[') | KeyCode::Home => match self.info(code) {
                Some(m) => {
                    let v = m.min;
                    send(self, v)
                }
                None => vec![],
            },
            KeyCode::Char(']') | KeyCode::End => match self.info(code) {
                Some(m) => {
                    let v = m.max;
                    send(self, v)
                }
                None => vec![],
            },
            KeyCode::Char('r') => match self.info(code) {
                Some(m) => {
                    let v = m.rest;
                    send(self, v)
                }
                None => vec![],
            },
            KeyCode::Char('f') => {
                self.fast = !self.fast;
                vec![]
            }
            KeyCode::Char('v') => {
                self.pane = self.pane.next();
                vec![]
            }
            KeyCode::Char('z') => {
                self.log_zoom = !self.log_zoom;
                vec![]
            }
            KeyCode::Char('n') => self.next_face(),
            KeyCode::Char('+') | KeyCode::Char('=') => {
                self.duration_ms = (self.duration_ms + 100).min(10_000);
                vec![]
            }
            KeyCode::Char('-') => {
                self.duration_ms = self.duration_ms.saturating_sub(100);
                vec![]
            }
            KeyCode::Char(':') | KeyCode::Char('/') | KeyCode::Enter => {
                self.focus = Focus::Command;
                vec![]
            }
            KeyCode::Char('q') => {
                self.quit = true;
                vec![]
            }
            _ => vec![],
        }
    }
}
