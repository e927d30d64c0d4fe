//! Random input into the headless Editor (a monkey test): nothing panics
//! and the document stays valid.

use super::headless::*;
use super::*;

/// Random input against the real panel and viewport: clicks (on the
/// panel's controls and anywhere), drags, double-clicks, right-clicks,
/// keys with undo, redo, delete and escape among them, and typing. No
/// panic, and the document always validates.
pub(super) fn monkey(seed: u64, events: usize) {
    use rand::{Rng, SeedableRng};
    let mut rng = rand::rngs::SmallRng::seed_from_u64(seed);
    let dir = std::env::temp_dir().join(format!("toonface-monkey-{}-{seed}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let mut ed = Editor::new(Session::new(Doc::default_face()), dir.join("monkey.face"));
    frame(&mut ed, vec![]);
    let mut pos = egui::pos2(640.0, 400.0);
    let mut log: Vec<String> = Vec::new();
    let keys = [
        (egui::Key::Z, egui::Modifiers::COMMAND),
        (egui::Key::Z, egui::Modifiers::COMMAND),
        (egui::Key::Y, egui::Modifiers::COMMAND),
        (
            egui::Key::Z,
            egui::Modifiers::COMMAND | egui::Modifiers::SHIFT,
        ),
        (egui::Key::Delete, egui::Modifiers::NONE),
        (egui::Key::Backspace, egui::Modifiers::NONE),
        (egui::Key::Escape, egui::Modifiers::NONE),
        (egui::Key::Enter, egui::Modifiers::NONE),
        (egui::Key::Tab, egui::Modifiers::NONE),
        (egui::Key::ArrowUp, egui::Modifiers::NONE),
        (egui::Key::ArrowLeft, egui::Modifiers::SHIFT),
        (egui::Key::OpenBracket, egui::Modifiers::NONE),
        (egui::Key::Plus, egui::Modifiers::NONE),
        (egui::Key::Minus, egui::Modifiers::NONE),
        (egui::Key::N, egui::Modifiers::COMMAND),
        (egui::Key::O, egui::Modifiers::COMMAND),
        (egui::Key::S, egui::Modifiers::COMMAND),
        (egui::Key::E, egui::Modifiers::COMMAND),
        (egui::Key::I, egui::Modifiers::COMMAND),
    ];
    for k in 0..events {
        let mut events = Vec::new();
        let modifiers = if rng.random_bool(0.15) {
            egui::Modifiers::SHIFT
        } else if rng.random_bool(0.1) {
            egui::Modifiers::ALT
        } else {
            egui::Modifiers::NONE
        };
        match rng.random_range(0..10) {
            // Somewhere on a control the panel drew, or anywhere.
            0..=2 => {
                let names: Vec<&egui::Rect> = ed.shared.widgets.values().collect();
                pos = if !names.is_empty() && rng.random_bool(0.6) {
                    names[rng.random_range(0..names.len())].center()
                } else {
                    egui::pos2(
                        rng.random_range(0.0..W as f32),
                        rng.random_range(0.0..H as f32),
                    )
                };
                events.push(egui::Event::PointerMoved(pos));
            }
            // A small move (drags).
            3 => {
                pos += egui::vec2(rng.random_range(-30.0..30.0), rng.random_range(-30.0..30.0));
                events.push(egui::Event::PointerMoved(pos));
            }
            4..=6 => {
                let button = if rng.random_bool(0.85) {
                    egui::PointerButton::Primary
                } else {
                    egui::PointerButton::Secondary
                };
                events.push(egui::Event::PointerButton {
                    pos,
                    button,
                    pressed: rng.random_bool(0.5),
                    modifiers,
                });
            }
            7..=8 => {
                let (key, m) = keys[rng.random_range(0..keys.len())];
                events.push(egui::Event::Key {
                    key,
                    physical_key: None,
                    pressed: true,
                    repeat: false,
                    modifiers: m,
                });
            }
            _ => {
                let words = ["ear", "a b", "x", "\"q\"", "face", "hole:0", "7"];
                events.push(egui::Event::Text(
                    words[rng.random_range(0..words.len())].into(),
                ));
            }
        }
        log.push(format!(
            "{k}: {events:?} {modifiers:?} mode {:?}",
            ed.shared.mode
        ));
        let run = std::panic::AssertUnwindSafe(|| frame_with(&mut ed, events, modifiers));
        if std::panic::catch_unwind(run).is_err() {
            let tail = log[log.len().saturating_sub(12)..].join("\n");
            panic!("seed {seed}: a panic at event {k}; the last events:\n{tail}");
        }
        if let Err(e) = ed.shared.session.doc.validate() {
            panic!("seed {seed}: after event {k} the document does not validate: {e}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
pub(super) fn headless_monkey_seed_1() {
    monkey(1, 1_500);
}

#[test]
pub(super) fn headless_monkey_seed_2() {
    monkey(2, 1_500);
}

#[test]
pub(super) fn headless_monkey_seed_3() {
    monkey(3, 1_500);
}

#[test]
pub(super) fn headless_monkey_seed_4() {
    monkey(4, 1_500);
}

#[test]
pub(super) fn headless_monkey_seed_5() {
    monkey(5, 1_500);
}
