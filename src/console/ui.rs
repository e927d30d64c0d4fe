//! Drawing the console: a pure function of the [`App`] into any ratatui
//! backend, so tests render it into a `TestBackend` and compare text.

use ratatui::Frame;
use ratatui::layout::{Constraint, Direction, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{
    Block, Borders, Paragraph, Scrollbar, ScrollbarOrientation, ScrollbarState, Wrap,
};

use super::app::{App, Focus, Link, LogView, Pane};
use crate::protocol::Reply;

/// The key help shown at the bottom: every key, on one row where it fits,
/// else on two (`KEYS_TWO` from 80 columns, `KEYS_NARROW` below).
pub const KEYS: &str = "Tab cmd  ↑↓ pick  ←→ nudge  f fast  [ ] min/max  r rest  -/+ time  1-9 expression  0 none  #$@?! type  PgUp/PgDn log  z log only  v pane  n next face  q quit";
pub const KEYS_TWO: [&str; 2] = [
    "↑↓ pick  ←→ nudge  f fast  [ ] min/max  r rest  -/+ time  1-9 expression  0 none",
    "Tab cmd  #$@?! type  PgUp/PgDn log  z log only  v pane  n next face  q quit",
];
pub const KEYS_NARROW: [&str; 2] = [
    "↑↓ pick ←→ nudge f fast [ ] r min/max/rest -+ ms 1-9 0 expr",
    "Tab cmd #$@?! type PgUp/Dn log z zoom v pane n face q quit",
];

/// Below this size the console says so instead of drawing.
pub const MIN_WIDTH: u16 = 60;
pub const MIN_HEIGHT: u16 = 16;

/// From this width the speech, clients and log panes sit beside the motors;
/// below it they share one pane under them (`v` picks which).
pub const WIDE: u16 = 110;

const QUEUE: usize = 12;

/// Column widths of the motor list: wide, and for narrow terminals.
#[derive(Debug, Clone, Copy)]
struct Columns {
    name: usize,
    bar: usize,
}

impl Columns {
    fn for_width(width: u16) -> Columns {
        if width >= 100 {
            Columns { name: 22, bar: 12 }
        } else if width >= 80 {
            Columns { name: 16, bar: 10 }
        } else {
            Columns { name: 12, bar: 8 }
        }
    }

    /// The motor list's width with these columns (borders included).
    fn width(self) -> u16 {
        (self.name + self.bar + 52) as u16
    }
}

fn bar(value: f64, min: f64, max: f64, width: usize) -> String {
    let p = if max > min {
        ((value - min) / (max - min)).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let n = (p * width as f64).round() as usize;
    format!("{}{}", "█".repeat(n), "░".repeat(width - n))
}

fn queue(pending: u64) -> String {
    if pending == 0 {
        return String::new();
    }
    let shown = (pending as usize).min(QUEUE);
    format!(
        "{}{} {pending}",
        "▮".repeat(shown),
        if pending as usize > QUEUE { "…" } else { "" }
    )
}

/// The key help's rows at `width` (each variant fits the narrowest width
/// it is used at: the tests check).
fn key_rows(width: u16) -> Vec<&'static str> {
    let fits = |s: &str| s.chars().count() <= usize::from(width);
    if fits(KEYS) {
        vec![KEYS]
    } else if KEYS_TWO.iter().all(|k| fits(k)) {
        KEYS_TWO.to_vec()
    } else {
        KEYS_NARROW.to_vec()
    }
}

/// Draws the console; the log pane's size when it was drawn (the console
/// pages it by its height).
pub fn draw(f: &mut Frame, app: &App) -> Option<LogView> {
    let area = f.area();
    if area.width < MIN_WIDTH || area.height < MIN_HEIGHT {
        let text = format!(
            "The console needs at least {MIN_WIDTH}×{MIN_HEIGHT}; this terminal is {}×{}. Make it larger (q quits).",
            area.width, area.height
        );
        f.render_widget(Paragraph::new(text).wrap(Wrap { trim: true }), area);
        return None;
    }
    let keys = key_rows(area.width);
    let rows = Layout::default()
        .direction(Direction::Vertical)
        .constraints([
            Constraint::Length(1),
            Constraint::Min(8),
            Constraint::Length(1),
            Constraint::Length(3),
            Constraint::Length(keys.len() as u16),
        ])
        .split(area);
    header(f, app, rows[0]);
    let columns = Columns::for_width(area.width);
    let view = if app.log_zoom {
        let title = format!("{}· z gives the motors back ", log_title(app));
        log(
            f,
            app,
            rows[1],
            Block::default().borders(Borders::ALL).title(title),
        )
    } else if area.width >= WIDE {
        let middle = Layout::default()
            .direction(Direction::Horizontal)
            .constraints([Constraint::Length(columns.width()), Constraint::Min(30)])
            .split(rows[1]);
        motors(f, app, middle[0], columns);
        side(f, app, middle[1])
    } else {
        // The motors get what they need up to two thirds; the pane below
        // the rest.
        let wanted = (motor_lines(app) + 2) as u16;
        let motors_h = wanted.min(rows[1].height * 2 / 3).max(5);
        let middle = Layout::default()
            .direction(Direction::Vertical)
            .constraints([Constraint::Length(motors_h), Constraint::Min(3)])
            .split(rows[1]);
        motors(f, app, middle[0], columns);
        pane(f, app, middle[1])
    };
    expressions(f, app, rows[2]);
    command(f, app, rows[3]);
    let keys: Vec<Line> = keys.into_iter().map(Line::from).collect();
    f.render_widget(
        Paragraph::new(keys).style(Style::default().fg(Color::DarkGray)),
        rows[4],
    );
    view
}

/// The side column of a wide terminal: speech, clients (as many rows as
/// there are clients, up to six), and the log with the rest.
fn side(f: &mut Frame, app: &App, area: Rect) -> Option<LogView> {
    let clients_h = (app.peers.len().clamp(1, 6) + 2) as u16;
    let parts = Layout::default()
        .direction(Direction::Vertical)
        .constraints([
            Constraint::Length(5),
            Constraint::Length(clients_h),
            Constraint::Min(3),
        ])
        .split(area);
    speech(
        f,
        app,
        parts[0],
        Block::default().borders(Borders::ALL).title(" Speech "),
    );
    clients(
        f,
        app,
        parts[1],
        Block::default()
            .borders(Borders::ALL)
            .title(clients_title(app)),
    );
    log(
        f,
        app,
        parts[2],
        Block::default().borders(Borders::ALL).title(log_title(app)),
    )
}

/// The one pane under the motors of a narrow terminal, with tabs.
fn pane(f: &mut Frame, app: &App, area: Rect) -> Option<LogView> {
    let mut tabs = vec![Span::raw(" ")];
    for (k, p) in Pane::ALL.into_iter().enumerate() {
        if k > 0 {
            tabs.push(Span::raw("│ "));
        }
        let style = if p == app.pane {
            Style::default().add_modifier(Modifier::REVERSED)
        } else {
            Style::default().fg(Color::DarkGray)
        };
        let title = match p {
            Pane::Log => log_title(app),
            Pane::Clients => clients_title(app),
            Pane::Speech => " Speech ".to_string(),
        };
        tabs.push(Span::styled(title.trim().to_string(), style));
        tabs.push(Span::raw(" "));
    }
    tabs.push(Span::styled(
        "· v switches ",
        Style::default().fg(Color::DarkGray),
    ));
    let block = Block::default()
        .borders(Borders::ALL)
        .title(Line::from(tabs));
    match app.pane {
        Pane::Log => log(f, app, area, block),
        Pane::Speech => {
            speech(f, app, area, block);
            None
        }
        Pane::Clients => {
            clients(f, app, area, block);
            None
        }
    }
}

fn clients_title(app: &App) -> String {
    format!(" Clients ({}) ", app.clients)
}

fn log_title(app: &App) -> String {
    if app.log_scroll > 0 {
        format!(" Log (back {}; PgDn) ", app.log_scroll)
    } else {
        " Log ".to_string()
    }
}

/// The row of expression keys: `1 happy  2 sad ...`, those on the face
/// highlighted with their intensity.
fn expressions(f: &mut Frame, app: &App, area: Rect) {
    let mut spans = vec![Span::styled(
        " Expressions ",
        Style::default().add_modifier(Modifier::BOLD),
    )];
    if app.expressions.is_empty() {
        spans.push(Span::raw("(none yet)"));
    }
    let mut keys = Vec::new();
    for (i, name) in app.expressions.iter().take(9).enumerate() {
        let on = app.active.iter().find(|(a, t)| a == name && *t > 0.0);
        keys.push(match on {
            Some((_, t)) => Span::styled(
                format!(" {} {name} {t:.0}% ", i + 1),
                Style::default().fg(Color::Black).bg(Color::Yellow),
            ),
            None => Span::raw(format!(" {} {name} ", i + 1)),
        });
    }
    keys.push(Span::styled(
        " 0 none",
        Style::default().fg(Color::DarkGray),
    ));
    // Whole keys only: those that do not fit give way to an ellipsis.
    let width = usize::from(area.width);
    let mut used = Line::from(spans.clone()).width();
    let total: usize = keys.iter().map(Span::width).sum();
    let room = if used + total <= width {
        width
    } else {
        width.saturating_sub(2)
    };
    for key in keys {
        if used + key.width() > room {
            spans.push(Span::raw(" …"));
            break;
        }
        used += key.width();
        spans.push(key);
    }
    f.render_widget(Paragraph::new(Line::from(spans)), area);
}

fn header(f: &mut Frame, app: &App, area: Rect) {
    let (status, color) = match &app.link {
        Link::Connecting => ("connecting…".to_string(), Color::Yellow),
        Link::Connected => ("connected".to_string(), Color::Green),
        Link::Lost(why) => (format!("connection lost ({why}); retrying"), Color::Red),
    };
    let mut spans = Vec::new();
    // A narrow terminal drops the title (and the clients' count, which
    // the Clients tab has).
    let wide = area.width >= WIDE;
    if wide {
        spans.push(Span::styled(
            " toonface console ",
            Style::default().add_modifier(Modifier::REVERSED),
        ));
    }
    spans.push(Span::raw(format!(" {} ", app.addr)));
    spans.push(Span::styled(
        status,
        Style::default().fg(color).add_modifier(Modifier::BOLD),
    ));
    // The most of the figures that fits after the status.
    let room = usize::from(area.width).saturating_sub(Line::from(spans.clone()).width());
    let tails = header_tails(app, wide);
    let fits = tails.iter().find(|t| Line::raw(t.as_str()).width() <= room);
    let tail = fits.or(tails.last()).cloned().unwrap_or_default();
    spans.push(Span::raw(tail));
    f.render_widget(Paragraph::new(Line::from(spans)), area);
}

/// The header's figures after the link's status, from the fullest to the
/// shortest: counts of a million and more in short (a kiosk that has run
/// for weeks is past a hundred million frames), then fewer figures, the
/// loop time first and the fps last.
fn header_tails(app: &App, wide: bool) -> Vec<String> {
    // On a stage: which face of how many (n picks the next).
    let face = match app.faces.get(app.addressed) {
        Some(name) if app.faces.len() > 1 => {
            format!("{name} {}/{}", app.addressed + 1, app.faces.len())
        }
        _ => format!("{:?}", app.face),
    };
    // Narrow: the loop time to a tenth of a ms, so that every figure fits
    // 80 columns on the usual address.
    let (looped, digits) = if wide { ("loop ", 2) } else { ("", 1) };
    let all = |frame: &str, late: &str| {
        format!(
            "  face {face}  frame {frame}  {looped}{:.digits$} ms  late {late}  fps {:.1}",
            app.loop_ms, app.fps
        )
    };
    let (frame, late) = (app.frame.to_string(), app.late.to_string());
    let (short_frame, short_late) = (short_count(app.frame), short_count(app.late));
    let mut tails = Vec::new();
    if wide {
        tails.push(format!("{}  clients {}", all(&frame, &late), app.clients));
    }
    tails.extend([
        all(&frame, &late),
        all(&short_frame, &short_late),
        // The fps stays longest: it is what an operator watches.
        format!(
            "  face {face}  frame {short_frame}  late {short_late}  fps {:.1}",
            app.fps
        ),
        format!(
            "  frame {short_frame}  late {short_late}  fps {:.1}",
            app.fps
        ),
        format!("  frame {short_frame}  fps {:.1}", app.fps),
    ]);
    tails
}

/// A count as is below a million, else in millions (`108.0M`) or
/// thousands of millions (`2.3G`).
fn short_count(n: u64) -> String {
    match n {
        0..1_000_000 => n.to_string(),
        // Cut, not rounded: 999 999 999 is 999.9M.
        1_000_000..1_000_000_000 => format!("{}.{}M", n / 1_000_000, n / 100_000 % 10),
        _ => format!("{}.{}G", n / 1_000_000_000, n / 100_000_000 % 10),
    }
}

/// The motor list's lines: a header per feature and a line per motor.
fn motor_lines(app: &App) -> usize {
    let groups = app.groups();
    groups.len() + groups.iter().map(|g| g.1.len()).sum::<usize>()
}

/// The line of the motor list (0: the first group's header) that shows
/// motor `selected` (display order).
fn line_of(app: &App, selected: usize) -> usize {
    let mut line = 0;
    let mut i = 0;
    for (_, codes) in app.groups() {
        line += 1;
        if selected < i + codes.len() {
            return line + selected - i;
        }
        line += codes.len();
        i += codes.len();
    }
    line
}

fn motor_line(app: &App, i: usize, code: crate::face::Motor, c: Columns) -> Line<'static> {
    let now = app.now[i];
    let (name, cp, dir, min, max) = match app.info(code) {
        Some(m) => (m.name.as_str(), m.cp, m.dir, m.min, m.max),
        None => ("", 0, 0, 0.0, 100.0),
    };
    let marker = if i == app.selected { "▶" } else { " " };
    let width = c.name;
    let name: String = if name.chars().count() > width {
        name.chars().take(width - 1).chain(['…']).collect()
    } else {
        name.to_string()
    };
    // Which layer moves it besides the clients' slices.
    let layer = if now.speech { " +say" } else { "" };
    let text = format!(
        " {marker} {:<4} {name:<width$} {cp:>2} {dir:>1}  {} {:>6.1} {:>6.1}  {}{layer}",
        code.code(),
        bar(now.value, min, max, c.bar),
        now.value,
        now.target,
        queue(now.pending)
    );
    let style = if i == app.selected && app.focus == Focus::Motors {
        Style::default().add_modifier(Modifier::REVERSED)
    } else {
        Style::default()
    };
    Line::from(Span::styled(text, style))
}

/// The motors, scrolled so the selected one is always in view, with where
/// it is in the title and a scroll bar when they do not all fit.
fn motors(f: &mut Frame, app: &App, area: Rect, c: Columns) {
    let order = app.order();
    let width = c.name;
    let head = Line::from(Span::styled(
        format!(
            "   {:<4} {:<width$} {:>2} {:>1}  {:<bar$} {:>6} {:>6}  queue",
            "code",
            "motor",
            "cp",
            "d",
            "value",
            "",
            "target",
            bar = c.bar
        ),
        Style::default().add_modifier(Modifier::BOLD),
    ));
    let mut lines = Vec::new();
    let mut i = 0;
    for (group, codes) in app.groups() {
        lines.push(Line::from(Span::styled(
            group,
            Style::default().fg(Color::Cyan),
        )));
        for code in codes {
            lines.push(motor_line(app, i, code, c));
            i += 1;
        }
    }
    debug_assert_eq!(i, order.len());
    // The rows for the list under its header line.
    let room = area.height.saturating_sub(3) as usize;
    let at = line_of(app, app.selected.min(order.len() - 1));
    // Keep the selection in view, with its group's header when it fits.
    let top = if at < room {
        0
    } else {
        (at + 1 - room).min(lines.len() - room)
    };
    let shown: Vec<Line> = std::iter::once(head)
        .chain(lines.iter().skip(top).take(room).cloned())
        .collect();
    let code = order[app.selected.min(order.len() - 1)];
    let title = format!(
        " Motors {}/{} {} — {}step {} ms ",
        app.selected + 1,
        order.len(),
        code.code(),
        if app.fast { "fast " } else { "" },
        app.duration_ms
    );
    f.render_widget(
        Paragraph::new(shown).block(Block::default().borders(Borders::ALL).title(title)),
        area,
    );
    if lines.len() > room && room > 0 {
        let mut state = ScrollbarState::new(lines.len() - room + 1).position(top);
        let bar_area = Rect {
            y: area.y + 2,
            height: area.height.saturating_sub(3),
            ..area
        };
        f.render_stateful_widget(
            Scrollbar::new(ScrollbarOrientation::VerticalRight),
            bar_area,
            &mut state,
        );
    }
}

fn speech(f: &mut Frame, app: &App, area: Rect, block: Block) {
    let text = if app.speech_text.is_empty() {
        "(nothing said yet)".to_string()
    } else {
        app.speech_text.clone()
    };
    let word = if app.speech_word.is_empty() {
        "-"
    } else {
        &app.speech_word
    };
    let mut lines = vec![
        Line::from(format!("word: {word}")),
        Line::from(format!(
            "{} {text}",
            if app.speaking { "speaking:" } else { "last:" }
        )),
    ];
    if let (Some(latency), rate) = app.unit {
        let rate = rate.map_or("-".to_string(), |r| format!("{r:.2} syl/s"));
        lines.insert(1, Line::from(format!("unit: {latency:.0} ms, {rate}")));
    }
    f.render_widget(
        Paragraph::new(lines).wrap(Wrap { trim: true }).block(block),
        area,
    );
}

fn clients(f: &mut Frame, app: &App, area: Rect, block: Block) {
    let room = area.height.saturating_sub(2) as usize;
    let mut lines: Vec<Line> = app
        .peers
        .iter()
        .take(room)
        .map(|p| Line::from(p.clone()))
        .collect();
    if app.peers.len() > room && room > 0 {
        lines.pop();
        lines.push(Line::from(format!(
            "… and {} more",
            app.peers.len() - room + 1
        )));
    }
    if app.peers.is_empty() {
        lines.push(Line::from(Span::styled(
            "(? stats lists them)",
            Style::default().fg(Color::DarkGray),
        )));
    }
    f.render_widget(Paragraph::new(lines).block(block), area);
}

/// The log: whole lines, wrapped to the pane, newest at the bottom, or
/// scrolled back `app.log_scroll` rows (PgUp, PgDn); the pane's size.
fn log(f: &mut Frame, app: &App, area: Rect, block: Block) -> Option<LogView> {
    let view = LogView {
        rows: area.height.saturating_sub(2) as usize,
        width: area.width.saturating_sub(2) as usize,
    };
    let rows: Vec<Line> = app
        .log_shown(view)
        .into_iter()
        .map(|(piece, line)| {
            let color = match Reply::parse(line) {
                Ok(Reply::Err { .. }) => Color::Red,
                Ok(Reply::Warn(_)) => Color::Yellow,
                _ if line.starts_with('>') => Color::Cyan,
                _ => Color::Reset,
            };
            Line::from(Span::styled(piece, Style::default().fg(color)))
        })
        .collect();
    f.render_widget(Paragraph::new(rows).block(block), area);
    Some(view)
}

fn command(f: &mut Frame, app: &App, area: Rect) {
    let focused = app.focus == Focus::Command;
    let title = if focused {
        " Command (Enter sends, ↑↓ history, Esc back) "
    } else {
        " Command (Tab or : to type a record, e.g. # 3 1 100 500) "
    };
    let style = if focused {
        Style::default().fg(Color::Yellow)
    } else {
        Style::default()
    };
    f.render_widget(
        Paragraph::new(format!("> {}", app.input.text)).block(
            Block::default()
                .borders(Borders::ALL)
                .title(title)
                .border_style(style),
        ),
        area,
    );
    if focused {
        let x = area.x + 3 + app.input.cursor as u16;
        f.set_cursor_position((x.min(area.x + area.width.saturating_sub(2)), area.y + 1));
    }
}
