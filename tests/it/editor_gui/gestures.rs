//! The headless Editor's gestures: point selection by shift-click and
//! box, save-as and open, and the other gestures the help lines name.

use super::headless::*;
use super::*;

/// Shape mode's points: Shift-click adds a point to the selection, a box
/// selects those inside it, a drag moves them together; right-click
/// removes one. Control points: Alt-drag moves the point alone.
#[test]
pub(super) fn headless_points_are_selected_by_shift_click_and_box_and_move_together() {
    use toonface::editor::apply::Target;
    let mut ed = headless_editor();
    ed.act(
        toonface::editor::Action::parse(
            "new-free-polygon kite 224488 -150,-150 -50,-150 -50,-50 -150,-50 -100,-100",
        )
        .expect("parses"),
    );
    let i = ed.shared.session.doc.design.free.len() - 1;
    ed.shared.session.select(Some(Target::Free(i)));
    frame(&mut ed, vec![]);
    let face = Face::default_face();
    let at = |x: f32, y: f32| screen_point(&face, x, y);
    let press = |pos, pressed, modifiers| egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Primary,
        pressed,
        modifiers,
    };
    let shift = egui::Modifiers::SHIFT;
    let shift_click = |ed: &mut Editor, pos| {
        frame_with(ed, vec![egui::Event::PointerMoved(pos)], shift);
        frame_with(ed, vec![press(pos, true, shift)], shift);
        frame_with(ed, vec![press(pos, false, shift)], shift);
        for _ in 0..30 {
            frame(ed, vec![]); // past the double-click time
        }
    };
    shift_click(&mut ed, at(-150.0, -150.0));
    shift_click(&mut ed, at(-50.0, -150.0));
    assert_eq!(
        ed.shared.session.selected_points(),
        [0, 1],
        "Shift-click adds"
    );
    // A box around the two upper points, from outside the kite.
    drag(&mut ed, at(-170.0, -30.0), at(-30.0, -70.0));
    assert_eq!(
        ed.shared.session.selected_points(),
        [2, 3],
        "the box selects"
    );
    // Dragging one of them moves both, as one step.
    let steps = ed.shared.session.history.steps().count();
    drag(
        &mut ed,
        at(-50.0, -50.0),
        at(-50.0, -50.0) + egui::vec2(0.0, -20.0),
    );
    let vs = ed.shared.session.doc.design.free[i].vertices.clone();
    let per_px = 1.0
        / face
            .pose(
                &face.rest(),
                View {
                    width: W,
                    height: H,
                    scale: SCALE,
                },
            )
            .projection
            .pixels_per_unit;
    for k in [2, 3] {
        assert!(
            (vs[k].y - (-50.0 + 20.0 * per_px)).abs() < 2.0 * per_px,
            "{k}: {}",
            vs[k]
        );
    }
    assert_eq!(vs[0], glam::Vec2::new(-150.0, -150.0), "the others stay");
    assert_eq!(
        ed.shared.session.history.steps().count(),
        steps + 1,
        "one step"
    );
    // Right-click on a point removes it.
    let right = |pressed| egui::Event::PointerButton {
        pos: at(-100.0, -100.0),
        button: egui::PointerButton::Secondary,
        pressed,
        modifiers: egui::Modifiers::NONE,
    };
    frame(&mut ed, vec![egui::Event::PointerMoved(at(-100.0, -100.0))]);
    frame(&mut ed, vec![right(true)]);
    frame(&mut ed, vec![right(false)]);
    assert_eq!(
        ed.shared.session.doc.design.free[i].vertices.len(),
        4,
        "right-click removes"
    );
    // Control points: Alt-drag moves Brc alone; a plain drag takes the brow.
    ed.shared.mode = Mode::ControlPoints;
    frame(&mut ed, vec![]);
    let brow = |ed: &Editor| {
        ed.shared
            .session
            .doc
            .design
            .feature_attached
            .iter()
            .find(|p| p.polygon.name == "brow right")
            .expect("brow")
            .polygon
            .vertices
            .clone()
    };
    let before = brow(&ed);
    let brc = ed.shared.session.doc.design.point(ControlPoint::Brc);
    let from = at(brc.x, brc.y);
    let alt = egui::Modifiers::ALT;
    frame_with(&mut ed, vec![egui::Event::PointerMoved(from)], alt);
    frame_with(&mut ed, vec![press(from, true, alt)], alt);
    for k in 1..=5 {
        let p = from + egui::vec2(0.0, -3.0 * k as f32);
        frame_with(&mut ed, vec![egui::Event::PointerMoved(p)], alt);
    }
    let up = from + egui::vec2(0.0, -15.0);
    frame_with(&mut ed, vec![press(up, false, alt)], alt);
    assert!(
        ed.shared.session.doc.design.point(ControlPoint::Brc).y > brc.y,
        "Brc moved"
    );
    assert_eq!(brow(&ed), before, "Alt: the point alone");
}

/// File: Save As through the file dialog (a name typed, Enter), New with
/// unsaved changes asks first, and Open shows a broken file's errors and
/// keeps the face.
#[test]
pub(super) fn headless_save_as_new_and_open() {
    let dir = std::env::temp_dir().join(format!("toonface-files-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    let mut ed = Editor::new(Session::new(Doc::default_face()), dir.join("first.face"));
    frame(&mut ed, vec![]);
    ed.act(toonface::editor::Action::parse("rename Changed").expect("parses"));
    let shift = egui::Modifiers::COMMAND | egui::Modifiers::SHIFT;
    frame(&mut ed, vec![key(egui::Key::S, shift)]);
    assert_eq!(
        ed.shared.files.dialog(),
        Some(toonface::editor::gui::files::Purpose::SaveAs),
        "Ctrl+Shift+S opens the dialog"
    );
    for _ in 0..5 {
        frame(&mut ed, vec![]);
    }
    // The dialog's name field holds "first.face" with "first" selected,
    // as a designer would see it: type the new name over it.
    frame(&mut ed, vec![egui::Event::Text("second".into())]);
    frame(&mut ed, vec![key(egui::Key::Enter, egui::Modifiers::NONE)]);
    for _ in 0..5 {
        frame(&mut ed, vec![]);
    }
    let second = dir.join("second.face");
    assert!(
        second.exists(),
        "saved as {}: {}",
        second.display(),
        ed.shared.session.message
    );
    assert!(ed.shared.path.ends_with("second.face"));
    assert!(!ed.shared.session.dirty());
    // New with unsaved changes asks; "Don't save" gives the default face.
    ed.act(toonface::editor::Action::parse("rename Again").expect("parses"));
    frame(&mut ed, vec![key(egui::Key::N, egui::Modifiers::COMMAND)]);
    assert!(ed.shared.files.pending.is_some(), "it asks first");
    assert_eq!(
        ed.shared.session.doc.design.name, "Again",
        "nothing lost yet"
    );
    ed.shared.answer_pending(Some(false));
    assert_eq!(ed.shared.session.doc, Doc::default_face());
    assert!(
        ed.shared.path.ends_with("untitled.face"),
        "{}",
        ed.shared.path.display()
    );
    // Open a broken file: its errors shown, the face kept.
    let broken = dir.join("broken.face");
    std::fs::write(&broken, "format = 1\n").expect("writes");
    ed.act(toonface::editor::Action::parse("rename Kept").expect("parses"));
    ed.shared.open_path(&broken);
    assert!(
        ed.shared
            .load_errors
            .as_deref()
            .is_some_and(|e| e.contains("broken.face")),
        "{:?}",
        ed.shared.load_errors
    );
    assert_eq!(ed.shared.session.doc.design.name, "Kept");
    ed.shared.open_path(&second);
    assert_eq!(ed.shared.session.doc.design.name, "Changed");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The rest of what the help lines promise: Shape drags a polygon whole
/// and Delete removes its selected points, Esc clears them; the pen's
/// Backspace takes a point back; Ranges drags a range's end; Colours
/// paints what is clicked.
#[test]
pub(super) fn headless_the_other_gestures_the_help_lines_name() {
    use toonface::editor::apply::Target;
    use toonface::face::Motor;
    let mut ed = headless_editor();
    let face = Face::default_face();
    let at = |x: f32, y: f32| screen_point(&face, x, y);
    let line = "new-free-polygon box 224488 -150,-150 -50,-150 -50,-50 -150,-50";
    ed.act(toonface::editor::Action::parse(line).expect("parses"));
    let i = ed.shared.session.doc.design.free.len() - 1;
    ed.shared.session.select(Some(Target::Free(i)));
    frame(&mut ed, vec![]);
    let before = ed.shared.session.doc.design.free[i].vertices.clone();
    drag(
        &mut ed,
        at(-100.0, -100.0),
        at(-100.0, -100.0) + egui::vec2(30.0, 0.0),
    );
    let after = ed.shared.session.doc.design.free[i].vertices.clone();
    assert!(
        after
            .iter()
            .zip(&before)
            .all(|(a, b)| a.x > b.x && a.y == b.y),
        "dragged whole: {before:?} -> {after:?}"
    );
    ed.shared.session.select_points(vec![0]);
    frame(&mut ed, vec![key(egui::Key::Escape, egui::Modifiers::NONE)]);
    assert!(
        ed.shared.session.selected_points().is_empty(),
        "Esc clears the points"
    );
    ed.shared.session.select_points(vec![1]);
    frame(&mut ed, vec![key(egui::Key::Delete, egui::Modifiers::NONE)]);
    assert_eq!(
        ed.shared.session.doc.design.free[i].vertices.len(),
        3,
        "Delete removes"
    );
    // The pen's Backspace.
    ed.shared.mode = Mode::Pen;
    for p in [(600.0, 150.0), (700.0, 150.0)] {
        click_at(&mut ed, egui::pos2(p.0, p.1));
    }
    frame(
        &mut ed,
        vec![key(egui::Key::Backspace, egui::Modifiers::NONE)],
    );
    assert_eq!(
        ed.shared.pen.points.len(),
        1,
        "Backspace takes the last point back"
    );
    frame(&mut ed, vec![key(egui::Key::Escape, egui::Modifiers::NONE)]);
    // Ranges: Brl's top end dragged up 10 px.
    ed.shared.mode = Mode::Ranges;
    frame(&mut ed, vec![]);
    let d = ed.shared.session.doc.design.clone();
    let l = d.limits(Motor::Brl);
    let p = d.point(Motor::Brl.point());
    let end = at(p.x, l.max);
    drag(&mut ed, end, end + egui::vec2(0.0, -10.0));
    assert!(
        ed.shared.session.doc.design.limits(Motor::Brl).max > l.max,
        "the range's end is dragged: {} -> {}",
        l.max,
        ed.shared.session.doc.design.limits(Motor::Brl).max
    );
    // Colours: a click paints.
    ed.shared.mode = Mode::Colours;
    ed.shared.paint = toonface::face::Color::rgb(1, 2, 3);
    let box_middle = ed.shared.session.doc.design.free[i]
        .vertices
        .iter()
        .copied()
        .sum::<glam::Vec2>()
        / 3.0;
    click_at(&mut ed, at(box_middle.x, box_middle.y));
    assert_eq!(
        ed.shared.session.doc.design.free[i].color,
        toonface::face::Color::rgb(1, 2, 3)
    );
}
