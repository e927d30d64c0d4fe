//! The log pane's rows: its lines wrapped to the pane's width, and paging
//! by the pane's height, so every row of a long answer can be read in a
//! pane of any size.

use super::App;

/// The log pane as it was last drawn: its inner width and height.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LogView {
    pub width: usize,
    pub rows: usize,
}

impl Default for LogView {
    /// Before the first draw: a pane of ten rows at the fold width.
    fn default() -> LogView {
        LogView {
            width: super::FOLD_WIDTH,
            rows: 10,
        }
    }
}

/// `text` cut into pieces of at most `width` characters, at a space where
/// there is one in the piece's second half.
pub fn wrapped(text: &str, width: usize) -> Vec<String> {
    let chars: Vec<char> = text.chars().collect();
    if width == 0 || chars.len() <= width {
        return vec![text.to_string()];
    }
    let mut out = Vec::new();
    let mut from = 0;
    while from < chars.len() {
        let mut to = (from + width).min(chars.len());
        if to < chars.len()
            && let Some(space) = (from + width / 2..to).rev().find(|&k| chars[k] == ' ')
        {
            to = space + 1;
        }
        out.push(chars[from..to].iter().collect());
        from = to;
    }
    out
}

impl App {
    /// How many rows the whole log makes at the pane's width.
    pub fn log_rows(&self) -> usize {
        let width = self.log_view.width;
        self.log.iter().map(|l| wrapped(l, width).len()).sum()
    }

    /// The furthest back the log scrolls: its oldest row at the pane's top.
    pub fn log_scroll_max(&self) -> usize {
        self.log_rows().saturating_sub(self.log_view.rows)
    }

    /// How far PgUp and PgDn move: the pane's height less one row, which
    /// stays in view to read on from.
    pub fn log_page(&self) -> usize {
        self.log_view.rows.saturating_sub(1).max(1)
    }

    /// The pane was drawn at this size: the scroll stays within the log.
    pub fn log_drawn(&mut self, view: LogView) {
        self.log_view = view;
        self.log_scroll = self.log_scroll.min(self.log_scroll_max());
    }

    /// The rows a pane of `view`'s size shows, from its top:
    /// `log_scroll` rows back from the newest (no further back than the
    /// oldest row at the top), each with the line it is part of.
    pub fn log_shown(&self, view: LogView) -> Vec<(String, &str)> {
        let LogView { width, rows } = view;
        let total: usize = self.log.iter().map(|l| wrapped(l, width).len()).sum();
        let mut shown = Vec::new();
        let mut skip = self.log_scroll.min(total.saturating_sub(rows));
        for line in self.log.iter().rev() {
            for piece in wrapped(line, width).into_iter().rev() {
                if skip > 0 {
                    skip -= 1;
                    continue;
                }
                shown.push((piece, line.as_str()));
                if shown.len() == rows {
                    shown.reverse();
                    return shown;
                }
            }
        }
        shown.reverse();
        shown
    }
}
