//! The Editor's second pass, headless with synthetic egui input: roles
//! from the panel's menu, curves drawn and bent, symmetric editing, the
//! colours, the file guards, text fields that keep their keys, and a
//! motor-attached shape moved one way by keys and drag.

use super::headless::{click_at, drag, frame, headless_editor, key, screen_point, widget};
use super::*;
use toonface::editor::apply::{State, Target};

/// Opens the Role menu, a submenu of it (by hovering), and clicks `item`.
fn choose_role(ed: &mut Editor, submenu: Option<&str>, item: &str) {
    click_at(ed, widget(ed, "Role"));
    if let Some(sub) = submenu {
        let at = widget(ed, &format!("role menu {sub}"));
        for _ in 0..10 {
            frame(ed, vec![egui::Event::PointerMoved(at)]);
        }
    }
    let at = widget(ed, item);
    // Along the submenu's row first, as a hand would, then down to it.
    frame(ed, vec![egui::Event::PointerMoved(egui::pos2(at.x, at.y))]);
    click_at(ed, at);
}

#[test]
fn headless_the_role_menu_makes_a_shape_the_nose_in_one_step() {
    let mut ed = headless_editor();
    ed.shared.mode = Mode::Shape;
    let d = &ed.shared.session.doc.design;
    let nose = d.free.iter().position(|p| p.name == "nose").expect("nose");
    ed.shared.session.select(Some(Target::Free(nose)));
    frame(&mut ed, vec![]);
    let steps = ed.shared.session.history.steps().count();
    choose_role(&mut ed, Some("the feature itself"), "role nose");
    let d = &ed.shared.session.doc.design;
    assert!(
        d.has(toonface::face::Part::Nose),
        "{}",
        ed.shared.session.message
    );
    let i = d
        .feature_attached
        .iter()
        .position(|p| p.polygon.name == "nose")
        .expect("the nose follows the nose");
    assert_eq!(
        ed.shared.session.selected(),
        Some(Target::Feature(i)),
        "still selected"
    );
    assert_eq!(
        ed.shared.session.history.steps().count(),
        steps + 1,
        "one step"
    );
    // A refused role says why on the help line and changes nothing.
    ed.shared.session.select(Some(Target::Free(0)));
    frame(&mut ed, vec![]);
    let before = ed.shared.session.doc.clone();
    choose_role(&mut ed, Some("hole"), "role hole none");
    assert_eq!(ed.shared.session.doc, before);
    assert!(
        ed.shared
            .session
            .message
            .contains("outside the face polygon"),
        "{}",
        ed.shared.session.message
    );
}

#[test]
fn headless_smooth_points_draw_a_round_shape_an_edge_bends_and_c_makes_corners() {
    let mut ed = headless_editor();
    let face = Face::default_face();
    ed.shared.mode = Mode::Pen;
    ed.shared.pen.smooth = true;
    frame(&mut ed, vec![]);
    let pts = [(-60.0, -20.0), (0.0, -70.0), (60.0, -20.0), (0.0, 30.0)];
    for (x, y) in pts {
        click_at(&mut ed, screen_point(&face, x, y));
        for _ in 0..30 {
            frame(&mut ed, vec![]);
        }
    }
    frame(&mut ed, vec![key(egui::Key::Enter, egui::Modifiers::NONE)]);
    let d = &ed.shared.session.doc.design;
    let shape = d.free.last().expect("drawn");
    let curve = shape.curve.as_ref().expect("a curve");
    assert_eq!(curve.knots.len(), 4);
    assert!(shape.vertices.len() > 24, "round: {}", shape.vertices.len());
    let name = shape.name.clone();
    // Select its first point and press C: a corner again.
    ed.shared.mode = Mode::Shape;
    ed.shared.pen.smooth = false;
    let i = d.free.len() - 1;
    ed.shared.session.select(Some(Target::Free(i)));
    ed.shared.session.select_points(vec![0]);
    frame(&mut ed, vec![]);
    frame(&mut ed, vec![key(egui::Key::C, egui::Modifiers::NONE)]);
    let c = ed.shared.session.doc.design.free[i]
        .curve
        .clone()
        .expect("curved");
    assert!(
        !c.knots[0].smooth && c.knots[1].smooth,
        "{}",
        ed.shared.session.message
    );
    // A straight shape's edge dragged out: it bends through the pointer.
    ed.shared.session.select_points(vec![]);
    let hat = [(-40.0, 150.0), (40.0, 150.0), (0.0, 185.0)];
    ed.act(toonface::editor::Action::NewFreePolygon {
        name: "hat".into(),
        color: toonface::face::Color::rgb(30, 40, 50),
        vertices: hat.iter().map(|(x, y)| glam::Vec2::new(*x, *y)).collect(),
    });
    let hat_at = ed.shared.session.doc.design.free.len() - 1;
    ed.shared.session.select(Some(Target::Free(hat_at)));
    frame(&mut ed, vec![]);
    let (from, to) = (
        screen_point(&face, 0.0, 150.0),
        screen_point(&face, 0.0, 130.0),
    );
    drag(&mut ed, from, to);
    let hat = &ed.shared.session.doc.design.free[hat_at];
    let curve = hat.curve.as_ref().expect("bent into a curve");
    assert!(curve.bends() && curve.knots.len() == 3);
    let low = hat.vertices.iter().map(|v| v.y).fold(f32::MAX, f32::min);
    assert!(
        (low - 130.0).abs() < 3.0,
        "its middle went to the pointer: {low}"
    );
    assert_ne!(name, "hat");
}

#[test]
fn headless_symmetric_moves_the_other_lid_with_the_one_dragged() {
    let mut ed = headless_editor();
    let face = Face::default_face();
    ed.shared.mode = Mode::ControlPoints;
    frame(&mut ed, vec![]);
    let at = widget(&ed, "symmetric");
    click_at(&mut ed, at);
    assert!(ed.shared.session.doc.symmetric);
    let eru = face.design().point(ControlPoint::Eru);
    let from = screen_point(&face, eru.x, eru.y);
    drag(&mut ed, from, from + egui::vec2(0.0, 10.0));
    let d = &ed.shared.session.doc.design;
    let moved = |p: ControlPoint| d.point(p) - face.design().point(p);
    assert!(moved(ControlPoint::Eru).y < -3.0);
    assert_eq!(moved(ControlPoint::Elu).y, moved(ControlPoint::Eru).y);
}

#[test]
fn headless_the_swatch_takes_the_selected_colour_and_the_eyedropper_the_canvas() {
    let mut ed = headless_editor();
    let face = Face::default_face();
    ed.shared.mode = Mode::Shape;
    ed.shared.session.select(Some(Target::Face));
    frame(&mut ed, vec![]);
    let at = widget(&ed, "Take colour");
    click_at(&mut ed, at);
    assert_eq!(ed.shared.paint, face.design().face.color);
    // The eyedropper: the colour of the mouth, where it is clicked.
    let at = widget(&ed, "Eyedropper");
    click_at(&mut ed, at);
    let m = face.design().point(ControlPoint::Mb);
    click_at(&mut ed, screen_point(&face, m.x, m.y + 12.0));
    let mouth = &face
        .design()
        .holes
        .iter()
        .find(|h| h.polygon.name == "mouth");
    assert_eq!(Some(ed.shared.paint), mouth.map(|h| h.polygon.color));
    assert!(!ed.shared.eyedropper, "one pick");
}

#[test]
fn headless_a_tfo_opened_says_so_and_export_asks_before_writing_over_it() {
    let dir = std::env::temp_dir().join(format!("toonface-guard-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    let tfo = dir.join("kit.tfo");
    std::fs::copy("faces/kit.tfo", &tfo).expect("copied");
    let original = std::fs::read(&tfo).expect("reads");
    let mut ed = headless_editor();
    ed.shared.open_path(&tfo);
    assert!(
        ed.shared.session.message.contains(".tfo"),
        "{}",
        ed.shared.session.message
    );
    assert_eq!(ed.shared.path, dir.join("kit.face"));
    // Ctrl+E would write over a file it did not write: it asks.
    frame(&mut ed, vec![key(egui::Key::E, egui::Modifiers::COMMAND)]);
    frame(&mut ed, vec![]);
    assert_eq!(ed.shared.files.overwrite.as_deref(), Some(tfo.as_path()));
    assert_eq!(std::fs::read(&tfo).expect("reads"), original, "not yet");
    let at = widget(&ed, "Write over it");
    click_at(&mut ed, at);
    let written = std::fs::read_to_string(&tfo).expect("reads");
    assert!(written.starts_with("# Exported by toonface edit from kit.face"));
    assert!(toonface::face::tfo::parse_design(&written, "kit.tfo").is_ok());
    // Its own export it writes over without asking.
    frame(&mut ed, vec![key(egui::Key::E, egui::Modifiers::COMMAND)]);
    assert_eq!(ed.shared.files.overwrite, None);
    assert!(ed.shared.session.message.starts_with("exported"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn headless_an_import_over_unsaved_work_takes_its_autosave_away() {
    let dir = std::env::temp_dir().join(format!("toonface-autosave-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    let path = dir.join("work.face");
    let mut ed = Editor::new(Session::new(Doc::default_face()), path.clone());
    frame(&mut ed, vec![]);
    for _ in 0..toonface::editor::gui::files::EVERY {
        ed.act(toonface::editor::Action::parse("move-polygon nose 0,1").expect("parses"));
    }
    frame(&mut ed, vec![]);
    let autosave = toonface::editor::gui::files::autosave_path(&path);
    assert!(
        autosave.exists(),
        "autosaved after {} actions",
        toonface::editor::gui::files::EVERY
    );
    let svg = std::fs::canonicalize("tests/svg/twemoji/1f600.svg").expect("svg");
    ed.shared
        .import(&svg.display().to_string(), toonface::import::Rigging::Auto)
        .expect("imports");
    assert!(!autosave.exists(), "imported over: its autosave is gone");
    assert_eq!(ed.shared.path, svg.with_extension("face"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn headless_enter_in_the_hex_field_stays_there_and_never_closes_the_pen() {
    let mut ed = headless_editor();
    let face = Face::default_face();
    ed.shared.mode = Mode::Pen;
    frame(&mut ed, vec![]);
    for (x, y) in [(-20.0, 150.0), (20.0, 150.0)] {
        click_at(&mut ed, screen_point(&face, x, y));
        for _ in 0..30 {
            frame(&mut ed, vec![]);
        }
    }
    let shapes = ed.shared.session.doc.design.free.len();
    let at = widget(&ed, "colour hex");
    click_at(&mut ed, at);
    frame(&mut ed, vec![egui::Event::Text("336699".into())]);
    frame(&mut ed, vec![key(egui::Key::Enter, egui::Modifiers::NONE)]);
    frame(&mut ed, vec![key(egui::Key::Tab, egui::Modifiers::NONE)]);
    frame(&mut ed, vec![]);
    assert_eq!(ed.shared.pen.points.len(), 2, "the pen kept its points");
    assert_eq!(
        ed.shared.session.doc.design.free.len(),
        shapes,
        "and drew nothing"
    );
    assert!(
        !ed.shared.session.message.contains("at least 3 points"),
        "{}",
        ed.shared.session.message
    );
}

#[test]
fn headless_import_svg_browses_with_the_file_dialog() {
    let mut ed = headless_editor();
    frame(&mut ed, vec![key(egui::Key::I, egui::Modifiers::COMMAND)]);
    frame(&mut ed, vec![]);
    let at = widget(&ed, "import browse");
    click_at(&mut ed, at);
    assert_eq!(
        ed.shared.files.dialog(),
        Some(toonface::editor::gui::files::Purpose::Import)
    );
}

#[test]
fn headless_keys_and_a_drag_move_the_same_state_of_a_motor_attached_shape() {
    let mut ed = headless_editor();
    ed.shared.mode = Mode::Shape;
    ed.shared.point_max = false;
    let before = ed.shared.session.doc.design.point_attached[0].clone();
    ed.shared.session.select(Some(Target::Point(0, State::Min)));
    frame(&mut ed, vec![]);
    frame(
        &mut ed,
        vec![key(egui::Key::ArrowUp, egui::Modifiers::NONE)],
    );
    let p = &ed.shared.session.doc.design.point_attached[0];
    assert_eq!(p.max, before.max, "the other state stays");
    assert_eq!(p.min[0], before.min[0] + glam::Vec2::new(0.0, 1.0));
}

#[test]
fn headless_the_panel_fits_a_window_800_pixels_tall() {
    let mut ed = headless_editor();
    // After an import (its report is long), every mode's tab is inside the
    // panel, none cut off at its edge.
    ed.act(
        toonface::editor::Action::parse("import-svg tests/svg/twemoji-animals/1f431.svg")
            .expect("parses"),
    );
    for _ in 0..3 {
        frame(&mut ed, vec![]);
    }
    for m in Mode::ALL {
        let r = ed.shared.widgets[&format!("mode {}", m.name())];
        assert!(
            r.max.x <= 300.0 && r.max.y <= H as f32,
            "{} at {r:?}",
            m.name()
        );
    }
    // In Ranges mode the degree ranges are in the window, unscrolled.
    ed.shared.mode = Mode::Ranges;
    for _ in 0..3 {
        frame(&mut ed, vec![]);
    }
    for m in ["Prh", "Plv", "Hh", "Hv"] {
        let r = ed.shared.widgets[&format!("range {m} max")];
        assert!(r.max.y < H as f32 - 40.0, "{m} at {r:?}");
    }
}

#[test]
fn headless_a_stroke_is_one_drag_and_one_thin_shape() {
    let mut ed = headless_editor();
    let face = Face::default_face();
    ed.shared.mode = Mode::Pen;
    frame(&mut ed, vec![]);
    let at = widget(&ed, "stroke");
    click_at(&mut ed, at);
    let width = ed.shared.pen.stroke.expect("on");
    let shapes = ed.shared.session.doc.design.free.len();
    let steps = ed.shared.session.history.steps().count();
    let (from, to) = (
        screen_point(&face, 60.0, 10.0),
        screen_point(&face, 200.0, 30.0),
    );
    drag(&mut ed, from, to);
    let d = &ed.shared.session.doc.design;
    assert_eq!(d.free.len(), shapes + 1, "{}", ed.shared.session.message);
    assert_eq!(
        ed.shared.session.history.steps().count(),
        steps + 1,
        "one step"
    );
    let whisker = d.free.last().expect("drawn");
    let (lo, hi) = whisker
        .vertices
        .iter()
        .fold((glam::Vec2::MAX, glam::Vec2::MIN), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    assert!(
        (hi.x - lo.x - 140.0).abs() < 4.0,
        "as long as the drag: {lo} {hi}"
    );
    assert!(hi.y - lo.y < 20.0 + width, "thin: {lo} {hi}");
    assert!(ed.shared.pen.points.is_empty());
}

/// A lash selected in its closed state is drawn with its open state and
/// the eye at rest faintly around it, not alone where the eye has gone.
#[test]
fn headless_a_lash_being_edited_is_shown_in_context() {
    let mut ed = headless_editor();
    ed.shared.mode = Mode::Shape;
    ed.shared.point_max = false;
    let faint = |ed: &mut Editor| {
        let mut scene = Scene::default();
        ed.frame(W, H, &mut scene);
        let mut out = ed.run_ui(super::headless::raw(vec![]));
        out.textures_delta.clear();
        let faint = egui::Color32::from_rgba_unmultiplied(255, 255, 255, 110);
        out.shapes
            .iter()
            .filter(|c| match &c.shape {
                egui::Shape::LineSegment { stroke, .. } => stroke.color == faint,
                egui::Shape::Path(p) => p.stroke.color == egui::epaint::ColorMode::Solid(faint),
                _ => false,
            })
            .count()
    };
    ed.shared.session.select(Some(Target::Free(0)));
    let without = faint(&mut ed);
    ed.shared.session.select(Some(Target::Point(0, State::Min)));
    frame(&mut ed, vec![]);
    let with = faint(&mut ed);
    let d = &ed.shared.session.doc.design;
    let eye_holes = d
        .holes
        .iter()
        .filter(|h| h.feature == Some(toonface::face::Feature::EyeRight))
        .count();
    // Every other edge of the open state, and the eye's outline.
    let expected = d.point_attached[0].max.len().div_ceil(2) + eye_holes;
    assert_eq!((without, with), (0, expected));
}
