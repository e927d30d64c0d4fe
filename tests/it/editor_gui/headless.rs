//! The Editor's panel and viewport headless, with synthetic egui input:
//! the helpers, and undo, import, selection and help-line tests.

use super::*;

/// Where face point (x, y) is on the screen at rest, as egui sees it.
pub(super) fn screen_point(face: &Face, x: f32, y: f32) -> egui::Pos2 {
    let (x, y) = on_screen(face, glam::Vec2::new(x, y));
    egui::pos2(x as f32, y as f32)
}

/// The Editor on the default face, with no window, one frame drawn.
pub(super) fn headless_editor() -> Editor {
    let mut ed = Editor::new(
        Session::new(Doc::default_face()),
        std::env::temp_dir().join("never-saved.face"),
    );
    frame(&mut ed, vec![]);
    ed
}

pub(super) fn raw(events: Vec<egui::Event>) -> egui::RawInput {
    egui::RawInput {
        screen_rect: Some(egui::Rect::from_min_size(
            egui::Pos2::ZERO,
            egui::vec2(W as f32, H as f32),
        )),
        events,
        ..Default::default()
    }
}

pub(super) fn frame(ed: &mut Editor, events: Vec<egui::Event>) {
    frame_with(ed, events, egui::Modifiers::NONE);
}

/// A frame with these keys held (as the window reports them).
pub(super) fn frame_with(ed: &mut Editor, events: Vec<egui::Event>, modifiers: egui::Modifiers) {
    let mut scene = Scene::default();
    ed.frame(W, H, &mut scene);
    let mut held = vec![egui::Event::ModifiersChanged(modifiers)];
    held.extend(events);
    let mut out = ed.run_ui(raw(held));
    out.textures_delta.clear();
}

/// Where the panel drew a named control, as the window would click it.
pub(super) fn widget(ed: &Editor, name: &str) -> egui::Pos2 {
    ed.shared
        .widgets
        .get(name)
        .unwrap_or_else(|| panic!("no {name:?} in {:?}", ed.shared.widgets.keys()))
        .center()
}

pub(super) fn click_at(ed: &mut Editor, at: egui::Pos2) {
    let button = |pressed| egui::Event::PointerButton {
        pos: at,
        button: egui::PointerButton::Primary,
        pressed,
        modifiers: egui::Modifiers::default(),
    };
    frame(ed, vec![egui::Event::PointerMoved(at)]);
    frame(ed, vec![button(true)]);
    frame(ed, vec![button(false)]);
    frame(ed, vec![]);
}

/// A primary-button drag from `from` to `to` in six moves, then frames
/// past egui's double-click time.
pub(super) fn drag(ed: &mut Editor, from: egui::Pos2, to: egui::Pos2) {
    let press = |pos, pressed| egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Primary,
        pressed,
        modifiers: egui::Modifiers::NONE,
    };
    frame(ed, vec![egui::Event::PointerMoved(from)]);
    frame(ed, vec![press(from, true)]);
    for k in 1..=6 {
        let p = from + (to - from) * (k as f32 / 6.0);
        frame(ed, vec![egui::Event::PointerMoved(p)]);
    }
    frame(ed, vec![press(to, false)]);
    for _ in 0..30 {
        frame(ed, vec![]);
    }
}

pub(super) fn key(key: egui::Key, modifiers: egui::Modifiers) -> egui::Event {
    egui::Event::Key {
        key,
        physical_key: None,
        pressed: true,
        repeat: false,
        modifiers,
    }
}

#[test]
pub(super) fn headless_a_drag_is_one_step_and_ctrl_z_undoes_it() {
    let mut ed = headless_editor();
    ed.shared.mode = Mode::ControlPoints;
    let face = Face::default_face();
    let at = |p: glam::Vec2| {
        let (x, y) = on_screen(&face, p);
        egui::pos2(x as f32, y as f32)
    };
    let start = at(face.design().point(ControlPoint::Brc));
    let button = |pos, pressed| egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Primary,
        pressed,
        modifiers: egui::Modifiers::default(),
    };
    frame(&mut ed, vec![egui::Event::PointerMoved(start)]);
    frame(&mut ed, vec![button(start, true)]);
    for k in 1..=10 {
        frame(
            &mut ed,
            vec![egui::Event::PointerMoved(
                start + egui::vec2(0.0, -2.0 * k as f32),
            )],
        );
    }
    frame(&mut ed, vec![button(start + egui::vec2(0.0, -20.0), false)]);
    let moved = ed.shared.session.doc.design.point(ControlPoint::Brc);
    assert!(
        moved.y > face.design().point(ControlPoint::Brc).y,
        "Brc moved up: {moved}"
    );
    assert_eq!(
        ed.shared.session.history.steps().count(),
        1,
        "one drag, one step"
    );
    let ctrl_z = egui::Event::Key {
        key: egui::Key::Z,
        physical_key: None,
        pressed: true,
        repeat: false,
        modifiers: egui::Modifiers::COMMAND,
    };
    frame(&mut ed, vec![ctrl_z]);
    assert_eq!(
        &ed.shared.session.doc.design,
        face.design(),
        "Ctrl+Z gives back the face"
    );
}

#[test]
pub(super) fn headless_ctrl_i_imports_a_drawing_rigged_and_ctrl_z_gives_the_face_back() {
    let mut ed = headless_editor();
    let key = |key, modifiers| egui::Event::Key {
        key,
        physical_key: None,
        pressed: true,
        repeat: false,
        modifiers,
    };
    frame(&mut ed, vec![key(egui::Key::I, egui::Modifiers::COMMAND)]);
    assert!(ed.panel.import_dialog.is_some(), "Ctrl+I opens the dialog");
    // The path field has the focus: type into it, then Enter.
    frame(&mut ed, vec![]);
    let svg = common::root().join("tests/svg/twemoji/1f600.svg");
    let svg = svg.to_str().expect("utf8").to_string();
    frame(&mut ed, vec![egui::Event::Text("nowhere.svg".into())]);
    frame(&mut ed, vec![key(egui::Key::Enter, egui::Modifiers::NONE)]);
    let dialog = ed
        .panel
        .import_dialog
        .clone()
        .expect("a failed import keeps the dialog open");
    assert!(
        dialog
            .error
            .as_deref()
            .is_some_and(|e| e.contains("nowhere.svg")),
        "{dialog:?}"
    );
    assert_eq!(
        ed.shared.session.doc,
        Doc::default_face(),
        "nothing changed"
    );
    // Clear the field and type the real path.
    frame(&mut ed, vec![]);
    ed.panel.import_dialog.as_mut().expect("open").path.clear();
    frame(&mut ed, vec![]);
    frame(&mut ed, vec![egui::Event::Text(svg.clone())]);
    frame(&mut ed, vec![key(egui::Key::Enter, egui::Modifiers::NONE)]);
    assert!(
        ed.panel.import_dialog.is_none(),
        "the dialog closes: {:?}",
        ed.panel.import_dialog
    );
    let import = ed.shared.session.doc.import.clone().expect("imported");
    assert!(
        import.report.recognized.has_eyes_and_mouth(),
        "{}",
        import.report
    );
    assert_eq!(
        ed.shared.session.doc.design.canvas,
        glam::Vec2::new(36.0, 36.0)
    );
    assert!(
        ed.shared.session.message.contains("eyes 2"),
        "{}",
        ed.shared.session.message
    );
    assert!(
        ed.shared.path.ends_with("tests/svg/twemoji/1f600.face"),
        "Ctrl+S saves beside the drawing: {}",
        ed.shared.path.display()
    );
    // The report panel is drawn from the document (a frame runs with it).
    frame(&mut ed, vec![]);
    frame(&mut ed, vec![key(egui::Key::Z, egui::Modifiers::COMMAND)]);
    assert_eq!(
        ed.shared.session.doc,
        Doc::default_face(),
        "Ctrl+Z gives the face back"
    );
}

/// A new polygon is selected and Ctrl+Z takes it away: the panel must not
/// index the list with a selection the document no longer has.
#[test]
pub(super) fn headless_undo_of_a_new_selected_polygon_deselects_it_and_nothing_panics() {
    let mut ed = headless_editor();
    let n = ed.shared.session.doc.design.free.len();
    let new = widget(&ed, "New shape");
    click_at(&mut ed, new);
    assert_eq!(
        ed.shared.session.doc.design.free.len(),
        n + 1,
        "a new shape"
    );
    assert!(
        matches!(ed.shared.session.selected(), Some(toonface::editor::apply::Target::Free(i)) if i == n),
        "and it is selected: {:?}",
        ed.shared.session.selected()
    );
    frame(&mut ed, vec![key(egui::Key::Z, egui::Modifiers::COMMAND)]);
    frame(&mut ed, vec![]);
    assert_eq!(ed.shared.session.doc.design.free.len(), n);
    assert_eq!(
        ed.shared.session.selected(),
        None,
        "the selection went with it"
    );
    // Redo brings it back; the list's last row selects it; undo again.
    frame(&mut ed, vec![key(egui::Key::Y, egui::Modifiers::COMMAND)]);
    frame(&mut ed, vec![]);
    // Select it on the canvas (it is at the middle of the face): its row
    // is brought into view, and a click on the row selects it too.
    click_at(&mut ed, egui::pos2(W as f32 / 2.0 + 150.0, H as f32 / 2.0));
    click_at(&mut ed, egui::pos2(1100.0, 80.0));
    let row = ed
        .shared
        .widgets
        .keys()
        .find(|k| k.starts_with("row free: shape"))
        .cloned();
    let face = Face::default_face();
    let (cx, cy) = on_screen(&face, glam::Vec2::ZERO);
    click_at(&mut ed, egui::pos2(cx as f32, cy as f32));
    assert!(
        matches!(ed.shared.session.selected(), Some(toonface::editor::apply::Target::Free(i)) if i == n),
        "a click on the canvas selects it: {:?}",
        ed.shared.session.selected()
    );
    frame(&mut ed, vec![]);
    frame(&mut ed, vec![]);
    let row = row
        .or_else(|| {
            ed.shared
                .widgets
                .keys()
                .find(|k| k.starts_with("row free: shape"))
                .cloned()
        })
        .unwrap_or_else(|| {
            panic!(
                "its row, in view: {:?} selected {:?}",
                ed.shared
                    .widgets
                    .iter()
                    .filter(|k| k.0.starts_with("row"))
                    .collect::<Vec<_>>(),
                ed.shared.session.selected()
            )
        });
    click_at(&mut ed, egui::pos2(1100.0, 80.0));
    let at = widget(&ed, &row);
    click_at(&mut ed, at);
    assert!(ed.shared.session.selected().is_some(), "the row selects it");
    frame(&mut ed, vec![key(egui::Key::Z, egui::Modifiers::COMMAND)]);
    frame(&mut ed, vec![]);
    assert_eq!(ed.shared.session.selected(), None);
}

/// The rows under the list hold still whatever is selected: the panel's
/// controls are where they were with nothing selected, a free polygon, a
/// point-attached one, or a sketch.
#[test]
pub(super) fn headless_the_curved_lines_buttons_set_both_sides_in_one_step() {
    use toonface::face::{Feature, Lines};
    let mut ed = headless_editor();
    let lines = |ed: &Editor, f: Feature| ed.shared.session.doc.design.style(f).lines;
    // The default face's mouth is curved, its brows straight.
    assert_eq!(lines(&ed, Feature::Mouth), Lines::Curve);
    let brows = widget(&ed, "curve brows");
    click_at(&mut ed, brows);
    assert_eq!(lines(&ed, Feature::BrowRight), Lines::Curve);
    assert_eq!(lines(&ed, Feature::BrowLeft), Lines::Curve);
    let mouth = widget(&ed, "curve mouth");
    click_at(&mut ed, mouth);
    assert_eq!(lines(&ed, Feature::Mouth), Lines::Straight);
    // One undo a click: the mouth back, then both brows at once.
    frame(&mut ed, vec![key(egui::Key::Z, egui::Modifiers::COMMAND)]);
    assert_eq!(lines(&ed, Feature::Mouth), Lines::Curve);
    assert_eq!(lines(&ed, Feature::BrowLeft), Lines::Curve);
    frame(&mut ed, vec![key(egui::Key::Z, egui::Modifiers::COMMAND)]);
    assert_eq!(lines(&ed, Feature::BrowRight), Lines::Straight);
    assert_eq!(lines(&ed, Feature::BrowLeft), Lines::Straight);
}

#[test]
pub(super) fn headless_the_panel_holds_still_whatever_is_selected() {
    use toonface::editor::apply::{State, Target};
    let mut ed = headless_editor();
    let names = [
        "New shape",
        "Delete",
        "Forward",
        "Back",
        "layer",
        "Mirror onto",
    ];
    let at =
        |ed: &Editor| -> Vec<egui::Rect> { names.iter().map(|n| ed.shared.widgets[*n]).collect() };
    let first = at(&ed);
    let d = &ed.shared.session.doc.design;
    let targets = [
        Some(Target::Free(0)),
        Some(Target::Face),
        Some(Target::Pupil(1)),
        (!d.point_attached.is_empty()).then_some(Target::Point(0, State::Min)),
        Some(Target::Hole(0)),
        None,
    ];
    for t in targets {
        ed.shared.session.select(t);
        frame(&mut ed, vec![]);
        frame(&mut ed, vec![]);
        assert_eq!(at(&ed), first, "with {t:?} selected");
    }
}

/// Every help line says what its mode does: the gestures it names are the
/// ones the viewport handles in that mode.
#[test]
pub(super) fn headless_each_help_line_matches_its_mode() {
    let says = |m: Mode, what: &str| m.help().contains(what);
    // Shape: a click selects, double-click adds, right-click removes.
    assert!(says(Mode::Shape, "double-click an edge adds a point"));
    assert!(!says(Mode::Shape, "click an edge to add"));
    assert!(says(Mode::Pen, "Enter") && says(Mode::Pen, "Esc cancels"));
    assert!(says(Mode::ControlPoints, "Esc cancels a drag"));
    let mut ed = headless_editor();
    let face = Face::default_face();
    let at = |p: glam::Vec2| {
        let (x, y) = on_screen(&face, p);
        egui::pos2(x as f32, y as f32)
    };
    // Shape: a click selects a polygon; a double-click on its edge adds a
    // point there.
    ed.act(
        toonface::editor::Action::parse("new-free-polygon sail 224488 -150,-150 150,-150 0,150")
            .expect("parses"),
    );
    let sail = ed.shared.session.doc.design.free.len() - 1;
    frame(&mut ed, vec![]);
    let vs = ed.shared.session.doc.design.free[sail].vertices.clone();
    let mid = vs.iter().copied().sum::<glam::Vec2>() / vs.len() as f32;
    click_at(&mut ed, at(mid));
    assert_eq!(
        ed.shared.session.selected(),
        Some(toonface::editor::apply::Target::Free(sail)),
        "a click selects"
    );
    // On the bottom edge, two pixels inside (the screen rounds).
    let edge = at((vs[0] + vs[1]) / 2.0) + egui::vec2(20.0, -2.0);
    let b = |pressed| egui::Event::PointerButton {
        pos: edge,
        button: egui::PointerButton::Primary,
        pressed,
        modifiers: egui::Modifiers::default(),
    };
    frame(&mut ed, vec![egui::Event::PointerMoved(edge)]);
    frame(&mut ed, vec![b(true)]);
    frame(&mut ed, vec![b(false)]);
    frame(&mut ed, vec![b(true)]);
    frame(&mut ed, vec![b(false)]);
    frame(&mut ed, vec![]);
    assert_eq!(
        ed.shared.session.doc.design.free[sail].vertices.len(),
        4,
        "a double-click on an edge adds a point: {}",
        ed.shared.session.message
    );
    // Pen: three clicks, Enter: a polygon; three clicks, Esc: none.
    let pen = widget(&ed, "mode Pen");
    click_at(&mut ed, pen);
    let n = ed.shared.session.doc.design.free.len();
    for p in [(600.0, 150.0), (700.0, 150.0), (650.0, 100.0)] {
        click_at(&mut ed, egui::pos2(p.0, p.1));
    }
    frame(&mut ed, vec![key(egui::Key::Enter, egui::Modifiers::NONE)]);
    assert_eq!(
        ed.shared.session.doc.design.free.len(),
        n + 1,
        "Enter closes"
    );
    for p in [(600.0, 650.0), (700.0, 650.0), (650.0, 600.0)] {
        click_at(&mut ed, egui::pos2(p.0, p.1));
    }
    frame(&mut ed, vec![key(egui::Key::Escape, egui::Modifiers::NONE)]);
    frame(&mut ed, vec![key(egui::Key::Enter, egui::Modifiers::NONE)]);
    assert_eq!(
        ed.shared.session.doc.design.free.len(),
        n + 1,
        "Esc cancels"
    );
    // Control points: Esc during a drag puts the point back.
    let cp = widget(&ed, "mode Control points");
    click_at(&mut ed, cp);
    let brc = face.design().point(ControlPoint::Brc);
    let start = at(brc);
    let press = |pos, pressed| egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Primary,
        pressed,
        modifiers: egui::Modifiers::default(),
    };
    frame(&mut ed, vec![egui::Event::PointerMoved(start)]);
    frame(&mut ed, vec![press(start, true)]);
    for k in 1..=5 {
        frame(
            &mut ed,
            vec![egui::Event::PointerMoved(
                start + egui::vec2(0.0, -4.0 * k as f32),
            )],
        );
    }
    assert_ne!(
        ed.shared.session.doc.design.point(ControlPoint::Brc),
        brc,
        "dragging"
    );
    frame(&mut ed, vec![key(egui::Key::Escape, egui::Modifiers::NONE)]);
    frame(&mut ed, vec![press(start + egui::vec2(0.0, -20.0), false)]);
    assert_eq!(
        ed.shared.session.doc.design.point(ControlPoint::Brc),
        brc,
        "Esc cancels"
    );
}

/// A designer gives the default face a nose and ears from the panel, makes
/// an ear sway, and sees in the preview the ears lie back, the nose
/// wrinkle, an expression at an intensity, and the ear swing after a turn
/// of the head, all before saving. Each click is one undo step.
#[test]
pub(super) fn headless_a_nose_and_ears_added_from_the_panel_move_in_the_preview() {
    use toonface::editor::apply::Target;
    use toonface::face::{Feature, Part, PolygonKind};
    let mut ed = headless_editor();
    let steps = |ed: &Editor| ed.shared.session.history.steps().count();
    for part in ["nose", "ears"] {
        let at = widget(&ed, &format!("part {part}"));
        click_at(&mut ed, at);
    }
    let d = ed.shared.session.doc.design.clone();
    assert!(d.has(Part::Nose) && d.has(Part::Ears));
    assert_eq!(steps(&ed), 2, "a click, a step");
    // The right ear sways: select it, tick Sways.
    let ear = d
        .feature_attached
        .iter()
        .position(|p| p.feature == Feature::EarRight)
        .expect("a right ear");
    ed.shared.session.select(Some(Target::Feature(ear)));
    frame(&mut ed, vec![]);
    let at = widget(&ed, "sway");
    click_at(&mut ed, at);
    let d = ed.shared.session.doc.design.clone();
    assert!(d.feature_attached[ear].polygon.sway.is_some(), "it sways");
    assert!(
        d.feature_attached
            .iter()
            .filter(|p| p.feature == Feature::EarLeft)
            .any(|p| p.polygon.sway.is_some()),
        "and so does its mirror image"
    );
    // The preview: what the ears and nose do, against the rest.
    ed.shared.mode = Mode::Preview;
    frame(&mut ed, vec![]);
    let drawn = |ed: &mut Editor, kind: PolygonKind, i: usize| -> Vec<glam::Vec2> {
        let mut scene = Scene::default();
        ed.frame(W, H, &mut scene);
        let p = scene
            .polygons
            .iter()
            .find(|p| p.kind == kind && p.index == i)
            .copied()
            .expect("drawn");
        scene.face(&p).to_vec()
    };
    let nose = d
        .feature_attached
        .iter()
        .position(|p| p.feature == Feature::Nose)
        .expect("a nose");
    let rest_ear = drawn(&mut ed, PolygonKind::FeatureAttached, ear);
    let rest_nose = drawn(&mut ed, PolygonKind::FeatureAttached, nose);
    let moved = |a: &[glam::Vec2], b: &[glam::Vec2]| {
        a.iter()
            .zip(b)
            .map(|(p, q)| p.distance(*q))
            .fold(0.0, f32::max)
    };
    for (button, kind_index, rest) in [
        ("Ears back", ear, &rest_ear),
        ("Wrinkle nose", nose, &rest_nose),
    ] {
        let at = widget(&ed, button);
        click_at(&mut ed, at);
        // Halfway through its 2.4 s cycle the motion is at its height (a
        // frame of the panel first: it reads the clock).
        std::thread::sleep(Duration::from_millis(1200));
        frame(&mut ed, vec![]);
        let now = drawn(&mut ed, PolygonKind::FeatureAttached, kind_index);
        assert!(
            moved(&now, rest) > 5.0,
            "{button} moves it: {}",
            moved(&now, rest)
        );
        let at = widget(&ed, "Rest");
        click_at(&mut ed, at);
    }
    // An expression at an intensity: angry at 100 % lays the ears back.
    ed.preview.facs = Some(toonface::editor::gui::Shown::Expression("angry".into()));
    ed.preview.intensity = 100.0;
    frame(&mut ed, vec![]);
    assert!(widget(&ed, "preview intensity").x > 0.0);
    let angry = drawn(&mut ed, PolygonKind::FeatureAttached, ear);
    assert!(moved(&angry, &rest_ear) > 5.0, "angry lays the ears back");
    // At 0 % the motors are at rest (the ear, which sways, swings back).
    ed.preview.intensity = 0.0;
    let rest = ed.shared.current_face().rest();
    assert_eq!(ed.motors().values(), rest.values());
    ed.preview.facs = None;
    // Turn and sway: the head turns in 0.15 s; a while after, the ear is
    // off where the rig alone would put it, and it settles.
    let at = widget(&ed, "Turn and sway");
    click_at(&mut ed, at);
    let mut swung = 0.0f32;
    let started = Instant::now();
    while started.elapsed() < Duration::from_millis(1000) {
        frame(&mut ed, vec![]);
        let mut scene = Scene::default();
        ed.frame(W, H, &mut scene);
        let motors = ed.motors();
        let rigid = ed.shared.current_face().pose(&motors, scene_view(&scene));
        let p = |s: &Scene| {
            let p = s
                .polygons
                .iter()
                .find(|p| p.kind == PolygonKind::FeatureAttached && p.index == ear)
                .copied()
                .expect("drawn");
            s.face(&p).to_vec()
        };
        swung = swung.max(moved(&p(&scene), &p(&rigid)));
        std::thread::sleep(Duration::from_millis(16));
    }
    assert!(swung > 3.0, "the ear swung after the turn: {swung}");
    assert_eq!(steps(&ed), 3, "the preview changed nothing");
}

fn scene_view(scene: &Scene) -> View {
    View {
        width: scene.projection.width,
        height: scene.projection.height,
        scale: SCALE,
    }
}

/// Delete and Backspace delete the selected shape when no point of it is
/// selected, as in every drawing tool; one undo brings it back. The face
/// polygon is not deleted, and the help line says why.
#[test]
pub(super) fn headless_delete_and_backspace_delete_the_selected_shape() {
    use toonface::editor::apply::Target;
    for k in [egui::Key::Delete, egui::Key::Backspace] {
        let mut ed = headless_editor();
        ed.shared.mode = Mode::Shape;
        let before = ed.shared.session.doc.design.free.len();
        let name = ed.shared.session.doc.design.free[0].name.clone();
        ed.shared.session.select(Some(Target::Free(0)));
        frame(&mut ed, vec![]);
        frame(&mut ed, vec![key(k, egui::Modifiers::NONE)]);
        let d = &ed.shared.session.doc.design;
        assert_eq!(d.free.len(), before - 1, "{k:?} deleted {name:?}");
        assert_eq!(ed.shared.session.selected(), None);
        frame(&mut ed, vec![key(egui::Key::Z, egui::Modifiers::COMMAND)]);
        assert_eq!(ed.shared.session.doc.design.free.len(), before, "undone");
        // The face polygon stays, with the reason.
        ed.shared.session.select(Some(Target::Face));
        frame(&mut ed, vec![]);
        frame(&mut ed, vec![key(k, egui::Modifiers::NONE)]);
        assert_eq!(ed.shared.session.doc.design.free.len(), before);
        assert!(
            ed.shared.session.message.contains("cannot be deleted"),
            "{}",
            ed.shared.session.message
        );
    }
}

/// The preview's sliders read the face as it is: on entering Preview, and
/// after the face changes (here a range edit and an import), not the values
/// left from before.
#[test]
pub(super) fn headless_the_preview_reads_the_face_it_shows() {
    use toonface::Motor;
    let mut ed = headless_editor();
    ed.shared.mode = Mode::Preview;
    frame(&mut ed, vec![]);
    // A slider moved, Preview left and entered again: back at rest.
    ed.preview.motors.set(Motor::Mb, 0.0);
    ed.shared.mode = Mode::Shape;
    frame(&mut ed, vec![]);
    ed.shared.mode = Mode::Preview;
    frame(&mut ed, vec![]);
    let rest = ed.shared.current_face().rest();
    assert_eq!(
        ed.preview.motors.get(Motor::Mb),
        rest.get(Motor::Mb),
        "exactly"
    );
    // A range edit moves the rest in percent: the sliders follow it.
    ed.act(toonface::editor::Action::parse("set-range Mb -250 -130").expect("parses"));
    frame(&mut ed, vec![]);
    let rest = ed.shared.current_face().rest();
    assert_eq!(
        ed.preview.motors.get(Motor::Mb),
        rest.get(Motor::Mb),
        "exactly"
    );
    // An import: the new face's rest.
    ed.act(
        toonface::editor::Action::parse("import-svg tests/svg/twemoji/1f600.svg").expect("parses"),
    );
    frame(&mut ed, vec![]);
    let rest = ed.shared.current_face().rest();
    for m in ed.shared.current_face().design().motor_list() {
        assert_eq!(ed.preview.motors.get(m), rest.get(m), "{m}");
    }
}
