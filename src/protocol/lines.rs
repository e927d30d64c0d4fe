//! Bytes to lines: CR LF, CR NUL, a lone CR or LF end a line; telnet IAC
//! sequences are dropped; a line over [`MAX_LINE`] bytes or one that is not
//! UTF-8 is an error, and the next line is read as usual.

use super::MAX_LINE;

/// What [`LineReader`] produces.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Line {
    Text(String),
    /// The line was dropped, for this reason.
    Invalid(String),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
enum Telnet {
    #[default]
    Data,
    Iac,
    /// After WILL, WONT, DO or DONT: one option byte follows.
    Option,
    /// Inside a subnegotiation, until IAC SE.
    Sub,
    SubIac,
}

const IAC: u8 = 255;
const SB: u8 = 250;
const SE: u8 = 240;

/// Splits a byte stream into lines.
#[derive(Debug, Default)]
pub struct LineReader {
    buf: Vec<u8>,
    too_long: bool,
    after_cr: bool,
    telnet: Telnet,
}

impl LineReader {
    pub fn new() -> LineReader {
        LineReader::default()
    }

    /// Feeds bytes; complete lines are appended to `out`.
    pub fn feed(&mut self, bytes: &[u8], out: &mut Vec<Line>) {
        for &b in bytes {
            // Telnet negotiation first: it can appear anywhere.
            match self.telnet {
                Telnet::Iac => {
                    self.telnet = match b {
                        IAC => {
                            self.push(IAC);
                            Telnet::Data
                        }
                        251..=254 => Telnet::Option,
                        SB => Telnet::Sub,
                        _ => Telnet::Data,
                    };
                    continue;
                }
                Telnet::Option => {
                    self.telnet = Telnet::Data;
                    continue;
                }
                Telnet::Sub => {
                    if b == IAC {
                        self.telnet = Telnet::SubIac;
                    }
                    continue;
                }
                Telnet::SubIac => {
                    self.telnet = if b == SE { Telnet::Data } else { Telnet::Sub };
                    continue;
                }
                Telnet::Data if b == IAC => {
                    self.telnet = Telnet::Iac;
                    continue;
                }
                Telnet::Data => {}
            }
            let after_cr = std::mem::replace(&mut self.after_cr, false);
            match b {
                b'\r' => {
                    self.end_line(out);
                    self.after_cr = true;
                }
                // CR LF and CR NUL are one end of line.
                b'\n' | 0 if after_cr => {}
                b'\n' => self.end_line(out),
                _ => self.push(b),
            }
        }
    }

    fn push(&mut self, b: u8) {
        if self.buf.len() < MAX_LINE {
            self.buf.push(b);
        } else {
            self.too_long = true;
        }
    }

    fn end_line(&mut self, out: &mut Vec<Line>) {
        let bytes = std::mem::take(&mut self.buf);
        if std::mem::replace(&mut self.too_long, false) {
            out.push(Line::Invalid(format!(
                "line longer than {MAX_LINE} bytes, dropped"
            )));
            return;
        }
        match String::from_utf8(bytes) {
            Ok(s) if s.trim().is_empty() => {}
            Ok(s) => out.push(Line::Text(s)),
            Err(e) => out.push(Line::Invalid(format!(
                "byte {} of the line is not ASCII or UTF-8 text, line dropped",
                e.utf8_error().valid_up_to() + 1
            ))),
        }
    }

    /// Bytes of an unfinished line held so far.
    pub fn pending(&self) -> usize {
        self.buf.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lines(bytes: &[u8]) -> Vec<Line> {
        let mut r = LineReader::new();
        let mut out = Vec::new();
        r.feed(bytes, &mut out);
        out
    }

    fn text(s: &str) -> Line {
        Line::Text(s.into())
    }

    #[test]
    fn every_end_of_line_works() {
        assert_eq!(
            lines(b"a\r\nb\r\0c\rd\ne\n"),
            vec![text("a"), text("b"), text("c"), text("d"), text("e")]
        );
        assert_eq!(lines(b"\r\n\n\r\r\n"), vec![], "empty lines are nothing");
        assert_eq!(lines(b"no end yet"), vec![]);
    }

    #[test]
    fn bytes_may_arrive_one_at_a_time() {
        let mut r = LineReader::new();
        let mut out = Vec::new();
        for b in b"# 3 1 100 500\r\n" {
            r.feed(&[*b], &mut out);
        }
        assert_eq!(out, vec![text("# 3 1 100 500")]);
    }

    #[test]
    fn telnet_negotiation_is_dropped() {
        // IAC DO ECHO, IAC WILL SGA, IAC SB TTYPE ... IAC SE, IAC NOP.
        let mut b = vec![
            255, 253, 1, 255, 251, 3, 255, 250, 24, 0, b'x', 255, 240, 255, 241,
        ];
        b.extend_from_slice(b"# 3 1 100 500\r\n");
        assert_eq!(lines(&b), vec![text("# 3 1 100 500")]);
    }

    #[test]
    fn long_and_non_utf8_lines_are_errors_and_the_next_line_works() {
        let mut b = vec![b'#'; MAX_LINE + 10];
        b.extend_from_slice(b"\n# 3 1 100 500\n");
        let out = lines(&b);
        assert!(
            matches!(&out[0], Line::Invalid(m) if m.contains("longer than 4096")),
            "{out:?}"
        );
        assert_eq!(out[1], text("# 3 1 100 500"));
        let out = lines(b"# 3 1 \xc3\x28 500\nok\n");
        assert!(
            matches!(&out[0], Line::Invalid(m) if m.contains("byte 7")),
            "{out:?}"
        );
        assert_eq!(out[1], text("ok"));
    }
}
