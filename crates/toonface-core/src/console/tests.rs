use super::*;

#[test]
fn expression_keys_toggle_and_record_characters_open_the_command_line() {
    let mut a = App::new("x");
    a.on_line(
        r#"{"expressions":[{"name":"happy","units":"6C+12"},{"name":"sad","units":"1+4B+15"}],"face":"default","title":"Default","units":[]}"#,
        Instant::now(),
    );
    assert_eq!(a.expressions, ["happy", "sad"]);
    assert_eq!(a.handle_key(key(KeyCode::Char('2'))), ["@ sad 100 200"]);
    a.active = vec![("sad".into(), 100.0)];
    assert_eq!(a.handle_key(key(KeyCode::Char('2'))), ["@ sad 0 200"]);
    assert_eq!(a.handle_key(key(KeyCode::Char('0'))), ["@ sad 0 200"]);
    assert!(a.handle_key(key(KeyCode::Char('9'))).is_empty());
    for c in ['#', '$', '@', '?', '!'] {
        let mut a = App::new("x");
        assert!(a.handle_key(key(KeyCode::Char(c))).is_empty());
        assert_eq!(a.focus, Focus::Command);
        for k in "3 1 0 0".chars() {
            a.handle_key(key(KeyCode::Char(k)));
        }
        let sent = a.handle_key(key(KeyCode::Enter));
        assert_eq!(sent, [format!("{c}3 1 0 0")]);
    }
}

#[test]
fn server_text_is_made_printable() {
    assert_eq!(printable("ok", 10), "ok");
    assert_eq!(
        printable("\x1b[2Jx\u{1}\u{7f}\u{9b}", 10),
        "^[[2Jx^A^?\u{fffd}"
    );
    assert_eq!(printable("abcdef", 3), "abc…");
}

fn key(c: KeyCode) -> Key {
    Key::new(c)
}

fn app() -> App {
    let mut a = App::new("x");
    let motors = r#"{"face":"default","title":"Default","motors":[{"code":"Brm","cp":1,"dir":1,"name":"brow right medial","unit":"percent","min":0,"max":100,"rest":40},{"code":"Hh","cp":17,"dir":0,"name":"head turn","unit":"degrees","min":-40,"max":40,"rest":0}]}"#;
    a.on_line(motors, Instant::now());
    a.on_line(r#"{"frame":5,"loop_ms":16.667,"late":0,"clients":1,"speech":{"speaking":false,"text":null,"word":null},"motors":[{"code":"Brm","cp":1,"dir":1,"value":40,"target":40,"pending":0},{"code":"Hh","cp":17,"dir":0,"value":0,"target":0,"pending":0}]}"#, Instant::now());
    a
}

#[test]
fn nudging_moves_the_target_by_a_fiftieth_and_fast_by_five_times_that() {
    let mut a = app();
    assert_eq!(a.handle_key(key(KeyCode::Right)), vec!["# Brm 42 200"]);
    // From the newest target sent, not the one the animator last showed.
    assert_eq!(a.handle_key(key(KeyCode::Left)), vec!["# Brm 40 200"]);
    a.handle_key(key(KeyCode::Char('f')));
    assert_eq!(a.handle_key(key(KeyCode::Right)), vec!["# Brm 50 200"]);
    assert_eq!(a.handle_key(key(KeyCode::Char(']'))), vec!["# Brm 100 200"]);
    assert_eq!(a.handle_key(key(KeyCode::Char('['))), vec!["# Brm 0 200"]);
    assert_eq!(a.handle_key(key(KeyCode::Char('r'))), vec!["# Brm 40 200"]);
}

#[test]
fn selection_wraps_and_reaches_the_head() {
    let mut a = app();
    a.handle_key(key(KeyCode::Up));
    assert_eq!(display_order()[a.selected], Motor::Hv);
    a.handle_key(key(KeyCode::Up));
    assert_eq!(display_order()[a.selected], Motor::Hh);
    a.handle_key(key(KeyCode::Char('+')));
    a.handle_key(key(KeyCode::Char('+')));
    // Degrees: a fiftieth of 80° is 1.6°; clamped to the limits.
    assert_eq!(a.handle_key(key(KeyCode::Right)), vec!["# Hh 1.6 400"]);
    a.handle_key(key(KeyCode::Char('-')));
    // Another client moved it, and frames have passed: from where it is.
    a.on_line(r#"{"frame":500,"loop_ms":16.667,"late":0,"clients":1,"speech":{"speaking":false,"text":null,"word":null},"motors":[{"code":"Hh","cp":17,"dir":0,"value":39.5,"target":39.5,"pending":0}]}"#, Instant::now());
    assert_eq!(a.handle_key(key(KeyCode::Right)), vec!["# Hh 40 300"]);
}

/// Five quick presses are five steps, though no state came between them;
/// once the animator's state shows the target, nudges go on from it.
#[test]
fn quick_nudges_add_up() {
    let mut a = app();
    let sent: Vec<String> = (0..5)
        .flat_map(|_| a.handle_key(key(KeyCode::Right)))
        .collect();
    assert_eq!(
        sent,
        [
            "# Brm 42 200",
            "# Brm 44 200",
            "# Brm 46 200",
            "# Brm 48 200",
            "# Brm 50 200"
        ]
    );
    let state = |target: f64, frame: u64| {
        format!(
            r#"{{"frame":{frame},"loop_ms":10,"late":0,"clients":1,"speech":{{"speaking":false,"text":null,"word":null}},"motors":[{{"code":"Brm","cp":1,"dir":1,"value":{target},"target":{target},"pending":0}}]}}"#
        )
    };
    // A state from before the records arrived leaves the sent target.
    a.on_line(&state(40.0, 6), Instant::now());
    assert_eq!(a.handle_key(key(KeyCode::Right)), ["# Brm 52 200"]);
    // The animator has it: nudges go on from what it shows.
    a.on_line(&state(52.0, 8), Instant::now());
    a.on_line(&state(30.0, 9), Instant::now());
    assert_eq!(a.handle_key(key(KeyCode::Right)), ["# Brm 32 200"]);
}

/// A query typed on the command line has its answer in the log, folded
/// to fit; the console's own queries do not.
#[test]
fn a_typed_query_shows_its_answer() {
    let mut a = app();
    let before = a.log.len();
    a.on_line(
        r#"{"clients":1,"peers":["127.0.0.1:5"],"records":3}"#,
        Instant::now(),
    );
    assert_eq!(a.log.len(), before, "an answer nobody typed for");
    a.handle_key(key(KeyCode::Char('?')));
    for c in " stats".chars() {
        a.handle_key(key(KeyCode::Char(c)));
    }
    assert_eq!(a.handle_key(key(KeyCode::Enter)), ["? stats"]);
    a.on_line(
        r#"{"clients":1,"peers":["127.0.0.1:5"],"records":3}"#,
        Instant::now(),
    );
    let shown: Vec<&String> = a.log.iter().skip(before).collect();
    assert_eq!(shown[0], "> ? stats");
    assert!(
        shown[1].starts_with("{\"clients\":1,\"peers\":[\"127.0.0.1:5\"]"),
        "{shown:?}"
    );
    a.on_line("FRAME 4x3 iVBORw0KGgo=", Instant::now());
    assert!(
        a.log
            .back()
            .unwrap()
            .starts_with("FRAME 4x3: a PNG of about"),
        "{:?}",
        a.log.back()
    );
}

/// PgUp and PgDn page by the pane's height (less a row kept in view);
/// new lines keep a scrolled view where it is.
#[test]
fn the_log_pages_by_the_panes_height() {
    let mut a = app();
    a.log_drawn(LogView { width: 78, rows: 4 });
    for n in 0..50 {
        a.push_log(format!("line {n}"));
    }
    a.handle_key(key(KeyCode::PageUp));
    assert_eq!(a.log_scroll, 3);
    a.push_log("new");
    assert_eq!(a.log_scroll, 4, "the view stays on what it shows");
    a.push_log("x".repeat(100));
    assert_eq!(a.log_scroll, 6, "a line of two rows moves the view by two");
    for _ in 0..3 {
        a.handle_key(key(KeyCode::PageDown));
    }
    assert_eq!(a.log_scroll, 0);
    for _ in 0..100 {
        a.handle_key(key(KeyCode::PageUp));
    }
    assert_eq!(
        a.log_scroll,
        a.log_rows() - 4,
        "no further than the oldest row at the top"
    );
    a.handle_key(key(KeyCode::Char('v')));
    assert_eq!(a.pane, Pane::Speech);
    a.handle_key(key(KeyCode::Char('z')));
    assert!(a.log_zoom);
    a.handle_key(key(KeyCode::Char('z')));
    assert!(!a.log_zoom);
}

/// Paging from the newest row to the oldest shows every row of every
/// line, long ones wrapped, in a pane of any height.
#[test]
fn every_row_of_the_log_can_be_read() {
    for rows in [1, 2, 4, 7, 20] {
        let mut a = App::new("x");
        let width = 30;
        a.log_drawn(LogView { width, rows });
        for n in 0..40 {
            // Every fifth line is long: three or four rows.
            let tail = if n % 5 == 0 {
                " and more words".repeat(6)
            } else {
                String::new()
            };
            a.push_log(format!("line {n}{tail}"));
        }
        let all: Vec<String> = a.log.iter().flat_map(|l| wrapped(l, width)).collect();
        let mut seen = vec![false; all.len()];
        let mut pages = 0;
        loop {
            let shown = a.log_shown(a.log_view);
            assert!(shown.len() <= rows);
            // The shown rows are consecutive rows of the log, ending
            // `log_scroll` rows before its newest.
            let end = all.len() - a.log_scroll;
            for (k, (piece, _)) in shown.iter().enumerate() {
                let at = end - shown.len() + k;
                assert_eq!(piece, &all[at], "rows {rows}, scroll {}", a.log_scroll);
                seen[at] = true;
            }
            let before = a.log_scroll;
            a.handle_key(key(KeyCode::PageUp));
            if a.log_scroll == before {
                break;
            }
            pages += 1;
            assert!(pages < 1000);
        }
        let unseen: Vec<usize> = (0..all.len()).filter(|&k| !seen[k]).collect();
        assert!(
            unseen.is_empty(),
            "rows {rows}: rows never shown {unseen:?}"
        );
    }
}

#[test]
fn the_command_line_edits_and_remembers() {
    let mut a = app();
    a.handle_key(key(KeyCode::Tab));
    assert_eq!(a.focus, Focus::Command);
    for c in "# 3 1 10 500".chars() {
        a.handle_key(key(KeyCode::Char(c)));
    }
    a.handle_key(key(KeyCode::Left));
    a.handle_key(key(KeyCode::Backspace));
    a.handle_key(key(KeyCode::Char('9')));
    assert_eq!(a.input.text, "# 3 1 10 590");
    assert_eq!(a.handle_key(key(KeyCode::Enter)), vec!["# 3 1 10 590"]);
    assert_eq!(a.input.text, "");
    // Enter gives the keys back to the motors.
    assert_eq!(a.focus, Focus::Motors);
    assert_eq!(a.handle_key(key(KeyCode::Right)), vec!["# Brm 42 200"]);
    a.handle_key(key(KeyCode::Tab));
    a.handle_key(key(KeyCode::Up));
    assert_eq!(a.input.text, "# 3 1 10 590");
    a.handle_key(key(KeyCode::Down));
    assert_eq!(a.input.text, "");
    // Esc clears what was typed and leaves.
    for c in "# 3 1".chars() {
        a.handle_key(key(KeyCode::Char(c)));
    }
    a.handle_key(key(KeyCode::Esc));
    assert_eq!(a.focus, Focus::Motors);
    assert_eq!(a.input.text, "");
    a.handle_key(key(KeyCode::Tab));
    assert_eq!(a.input.text, "", "Esc cleared the line");
}

#[test]
fn lines_update_the_state_and_the_log() {
    let mut a = app();
    assert_eq!(a.face, "default");
    assert_eq!(a.frame, 5);
    a.on_line("ERR col 3: unknown control point 18", Instant::now());
    assert_eq!(
        a.log.back().map(String::as_str),
        Some("ERR col 3: unknown control point 18")
    );
    a.on_line(
        r#"{"records":3,"clients":2,"peers":["127.0.0.1:5000","127.0.0.1:5001"]}"#,
        Instant::now(),
    );
    assert_eq!(a.peers, vec!["127.0.0.1:5000", "127.0.0.1:5001"]);
    a.on_line("{not json", Instant::now());
    assert!(a.log.back().is_some_and(|l| l.starts_with("(unreadable)")));
}

#[test]
fn a_server_with_min_above_max_does_not_panic_the_console() {
    let mut a = App::new("x");
    let motors = r#"{"face":"Odd","motors":[{"code":"Brm","cp":1,"dir":1,"name":"brow","unit":"percent","min":100,"max":0,"rest":40}]}"#;
    a.on_line(motors, Instant::now());
    let lines = a.handle_key(key(KeyCode::Right));
    assert_eq!(lines.len(), 1, "{lines:?}");
}

/// A face with a nose and ears shows their motors after the paper's, and
/// the keys reach and move them; a face without shows the paper's alone.
#[test]
fn a_face_with_a_nose_and_ears_shows_their_motors_last() {
    let plain = app();
    assert_eq!(plain.order(), display_order());
    let mut a = App::new("x");
    let motors = r#"{"face":"Cat","motors":[{"code":"Brm","cp":1,"dir":1,"name":"brow right medial","unit":"percent","min":0,"max":100,"rest":40},{"code":"Nt","cp":18,"dir":1,"name":"nose tip","unit":"percent","min":0,"max":100,"rest":33},{"code":"Ealv","cp":22,"dir":1,"name":"ear left tip, vertical","unit":"percent","min":0,"max":100,"rest":77}]}"#;
    a.on_line(motors, Instant::now());
    let order = a.order();
    assert_eq!(order.len(), Motor::PAPER + 2);
    assert_eq!(&order[..Motor::PAPER], display_order().as_slice());
    assert_eq!(&order[Motor::PAPER..], [Motor::Nt, Motor::Ealv]);
    let names: Vec<&str> = a.groups().iter().map(|g| g.0).collect();
    assert_eq!(names.last(), Some(&"Ears"));
    // Up from the first motor wraps to the last: the left ear.
    a.handle_key(key(KeyCode::Up));
    assert_eq!(order[a.selected], Motor::Ealv);
    assert_eq!(
        a.handle_key(key(KeyCode::Char(']'))),
        vec!["# Ealv 100 200"]
    );
}
