//! Lines to documents: one connection's (or script's) lines go through a
//! [`Collector`], which hands back plain lines as they are and gathers a
//! BML document from the line whose first non-blank character is `<` to
//! the line where its root element closes.
//!
//! A document is given [`DOCUMENT_WAIT`] to close: a line that comes
//! later than that after its first is read afresh, and the document is
//! dropped with one error. One that grows past [`MAX_DOCUMENT`] is dropped
//! with one error too, and the rest of it (to a line holding `</bml>`, or
//! for [`DOCUMENT_WAIT`] from its start) is passed over without a word.

use std::time::{Duration, Instant};

use super::MAX_DOCUMENT;
use super::tree::{End, end_of_root};

/// How long a document may take to close, from its first line.
pub const DOCUMENT_WAIT: Duration = Duration::from_secs(2);

/// What a line (or the end of one) turns out to be.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Piece {
    /// Text to read as records (`#`, `$`, `@`, `?`, `!`).
    Records(String),
    /// A whole document.
    Document(String),
    /// A document grew past [`MAX_DOCUMENT`]: it is dropped, and so is
    /// the rest of it.
    TooLong(usize),
    /// A document did not close within [`DOCUMENT_WAIT`] (this many
    /// bytes of it had come): it is dropped, and the line read afresh.
    Unclosed(usize),
}

/// One connection's documents in the making.
#[derive(Debug, Default)]
pub struct Collector {
    /// The document so far and when its first line came (None: not in
    /// one).
    open: Option<(String, Instant)>,
    /// Passing over the rest of a document too long to keep, begun then.
    skipping: Option<Instant>,
}

impl Collector {
    pub fn new() -> Collector {
        Collector::default()
    }

    /// Whether a document has begun and not ended.
    pub fn in_document(&self) -> bool {
        self.open.is_some()
    }

    /// Drops the document in the making (a line of it could not be read);
    /// whether there was one.
    pub fn abandon(&mut self) -> bool {
        self.skipping = None;
        self.open.take().is_some()
    }

    /// One line (without its end), arriving `at`: what it holds, in
    /// order. A line in the middle of a document yields nothing.
    pub fn feed(&mut self, line: &str, at: Instant) -> Vec<Piece> {
        let mut out = Vec::new();
        let mut rest = line;
        if let Some(since) = self.skipping {
            if at.saturating_duration_since(since) > DOCUMENT_WAIT {
                self.skipping = None;
            } else if let Some(end) = rest.find("</bml>") {
                self.skipping = None;
                rest = &rest[end + "</bml>".len()..];
                if rest.trim().is_empty() {
                    return out;
                }
            } else {
                return out;
            }
        }
        if let Some((doc, since)) = &self.open
            && at.saturating_duration_since(*since) > DOCUMENT_WAIT
        {
            out.push(Piece::Unclosed(doc.len()));
            self.open = None;
        }
        loop {
            let (mut doc, since) = match self.open.take() {
                Some((mut doc, since)) => {
                    doc.push('\n');
                    (doc, since)
                }
                None if rest.trim_start().starts_with('<') => (String::new(), at),
                None => {
                    if !rest.trim().is_empty() || out.is_empty() {
                        out.push(Piece::Records(rest.to_string()));
                    }
                    return out;
                }
            };
            let before = doc.len();
            doc.push_str(if before == 0 { rest.trim_start() } else { rest });
            if doc.len() > MAX_DOCUMENT {
                out.push(Piece::TooLong(doc.len()));
                self.skipping = Some(since);
                return out;
            }
            match end_of_root(&doc) {
                End::Open => {
                    self.open = Some((doc, since));
                    return out;
                }
                End::At(end) => {
                    let after = doc.split_off(end);
                    out.push(Piece::Document(doc));
                    // What follows the root on its line.
                    let used = rest.len() - after.len();
                    rest = &rest[used..];
                    if rest.trim().is_empty() {
                        return out;
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn documents_span_lines_and_records_pass() {
        let t0 = Instant::now();
        let mut c = Collector::new();
        assert_eq!(
            c.feed("# 3 1 0 0", t0),
            vec![Piece::Records("# 3 1 0 0".into())]
        );
        assert_eq!(c.feed("  <bml id=\"a\">", t0), vec![]);
        assert!(c.in_document());
        assert_eq!(c.feed("# not a record here", t0), vec![]);
        let out = c.feed("</bml> <bml id=\"b\"/> ? state", t0);
        assert_eq!(
            out,
            vec![
                Piece::Document("<bml id=\"a\">\n# not a record here\n</bml>".into()),
                Piece::Document("<bml id=\"b\"/>".into()),
                Piece::Records(" ? state".into()),
            ]
        );
        assert!(!c.in_document());
    }

    #[test]
    fn a_document_past_64_kib_is_dropped_with_the_rest_of_it() {
        let t0 = Instant::now();
        let mut c = Collector::new();
        assert_eq!(c.feed("<bml id=\"big\">", t0), vec![]);
        let filler = format!("<!-- {} -->", "x".repeat(4000));
        let mut lines = 0;
        let got = loop {
            lines += 1;
            let got = c.feed(&filler, t0);
            if !got.is_empty() {
                break got;
            }
        };
        assert_eq!(lines, MAX_DOCUMENT / filler.len() + 1);
        assert!(matches!(got[..], [Piece::TooLong(n)] if n > MAX_DOCUMENT));
        assert!(!c.in_document());
        // The rest of it passes without a word, to its end.
        assert_eq!(c.feed(&filler, t0), vec![]);
        assert_eq!(c.feed("# 3 1 0 0 inside it", t0), vec![]);
        assert_eq!(
            c.feed("</bml> ? state", t0),
            vec![Piece::Records(" ? state".into())]
        );
        assert_eq!(
            c.feed("? state", t0),
            vec![Piece::Records("? state".into())]
        );
        // Or until it has had its time.
        for _ in 0..=MAX_DOCUMENT / filler.len() {
            c.feed(&filler, t0);
        }
        assert_eq!(c.feed("# 1 1 0 0", t0), vec![]);
        let later = t0 + DOCUMENT_WAIT + Duration::from_millis(1);
        assert_eq!(
            c.feed("# 1 1 0 0", later),
            vec![Piece::Records("# 1 1 0 0".into())]
        );
    }

    #[test]
    fn a_document_that_never_closes_is_dropped_once_and_the_line_read_afresh() {
        let t0 = Instant::now();
        let mut c = Collector::new();
        assert_eq!(c.feed("<bml id=\"x\">", t0), vec![]);
        assert_eq!(
            c.feed("<wait id=\"w\"/>", t0 + Duration::from_secs(1)),
            vec![]
        );
        let late = t0 + DOCUMENT_WAIT + Duration::from_millis(1);
        assert_eq!(
            c.feed("? state", late),
            vec![Piece::Unclosed(27), Piece::Records("? state".into())]
        );
        assert!(!c.in_document());
        assert_eq!(
            c.feed("? state", late),
            vec![Piece::Records("? state".into())]
        );
        // A new document on the late line starts afresh.
        c.feed("<bml id=\"y\">", t0);
        let got = c.feed("<bml id=\"z\"/>", late);
        assert_eq!(
            got,
            vec![
                Piece::Unclosed(12),
                Piece::Document("<bml id=\"z\"/>".into())
            ]
        );
    }
}
