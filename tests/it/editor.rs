//! The Editor's document, actions and history, driven as the GUI and
//! `--apply` scripts drive them, and `toonface edit` from the command line.

use crate::common;

use toonface::editor::action::Action;
use toonface::editor::table::ACTIONS;
use toonface::editor::{Doc, Refused, Session, file, script};
use toonface::face::{Color, Motor, PupilShape, tfo};

fn run(s: &mut Session, line: &str) -> Result<(), String> {
    refusal(s, line).map_err(|e| e.to_string())
}

/// Runs one action line, with the session's typed refusal.
fn refusal(s: &mut Session, line: &str) -> Result<(), Refused> {
    s.run(&Action::parse(line).unwrap_or_else(|e| panic!("{line}: {e}")))
}

/// One line per action in the table, each valid on the default face after
/// the lines before it.
const SCRIPT: &[&str] = &[
    "new-free-polygon hat 334455 -60,150 60,150 0,185",
    "new-hole \"third eye\" mouth 000000 -5,-90 5,-90 0,-85",
    "new-feature-polygon lash eye_right 111111 -120,112 -80,112 -100,118",
    "new-point-polygon tongue Mb cc3344 -10,-95 10,-95 0,-100",
    "delete-polygon \"third eye\"",
    "duplicate-polygon hat \"hat copy\"",
    "move-point hat 2 0,190.5",
    "insert-point hat 3 30,160",
    "delete-point hat 3",
    "delete-points nose 0 2",
    "move-polygon \"hat copy\" 0,-4",
    "set-color hat ff000080",
    "swap-order hat \"hat copy\"",
    "move-points \"hat copy\" 0,-2 0 1",
    "scale-polygon \"hat copy\" 1.2,0.9",
    "rotate-polygon \"hat copy\" 10",
    "rename-polygon \"hat copy\" brim",
    "set-layer brim behind",
    "set-role lash motor Eru",
    "set-knot hat all smooth",
    "set-handle hat 0 after 20,5",
    "bend brim 1 40,150",
    "set-lines brow_left curve",
    "move-control-point Brl 0,5",
    "set-viseme D Mb=-55 Mrv=5",
    "set-unit 9 Brm=-30 Blm=-30",
    "set-range Hh -30 30",
    "part ears on",
    "sway hat 150 0.3 20",
    "pupils polygon",
    "pupil-size 1.25",
    "mirror-pupils off",
    "symmetry on",
    "mirror hat brim",
    "unmirror brim",
    "sketch reference.png",
    "move-sketch 10,-5",
    "scale-sketch 0.5",
    "sketch-opacity 0.4",
    "sketch-under on",
    "remove-sketch",
    "rename Robot",
    "import-svg tests/svg/twemoji/1f600.svg",
    "undo",
    "redo",
];

#[test]
fn every_action_applies_and_undoes_to_exactly_what_was_there() {
    assert_eq!(SCRIPT.len(), ACTIONS.len());
    let mut s = Session::new(Doc::default_face());
    let mut states = vec![s.doc.clone()];
    for (line, name) in SCRIPT.iter().zip(ACTIONS.iter().map(|a| &a.name)) {
        assert!(line.starts_with(name), "{line} is the example of {name}");
        run(&mut s, line).unwrap_or_else(|e| panic!("{line}: {e}"));
        assert_eq!(s.doc.validate(), Ok(()), "after {line}");
        if !matches!(*name, "undo" | "redo") {
            assert_ne!(Some(&s.doc), states.last(), "{line} changed something");
            states.push(s.doc.clone());
        }
    }
    // Undo walks back through every state, and redo forward again.
    for want in states.iter().rev().skip(1) {
        run(&mut s, "undo").expect("undo");
        assert_eq!(&s.doc, want);
    }
    assert_eq!(refusal(&mut s, "undo"), Err(Refused::NothingToUndo));
    for want in states.iter().skip(1) {
        run(&mut s, "redo").expect("redo");
        assert_eq!(&s.doc, want);
    }
}

#[test]
fn what_the_actions_did() {
    let mut s = Session::new(Doc::default_face());
    // All but the import (which replaces the face) and the history.
    for line in &SCRIPT[..SCRIPT.len() - 3] {
        run(&mut s, line).unwrap_or_else(|e| panic!("{line}: {e}"));
    }
    let d = &s.doc.design;
    let names: Vec<&str> = d.free.iter().map(|p| p.name.as_str()).collect();
    // The copy was made above the hat, the two swapped, then the copy
    // renamed and put behind the face: the first free polygon, the only
    // one behind.
    assert_eq!(names.last(), Some(&"hat"));
    assert_eq!((names[0], d.behind), ("brim", 1));
    // The hat and brim unmirrored; the ears that part ears on added are
    // mirror images, their swaying partners too.
    let pair = |a: &str, b: &str| (a.to_string(), b.to_string());
    assert_eq!(
        s.doc.mirrors,
        [
            pair("ear right", "ear left"),
            pair("inner ear right", "inner ear left")
        ],
        "unmirrored after the rename"
    );
    assert!(d.has(toonface::face::Part::Ears));
    let hat_sway = d.free.iter().find(|p| p.name == "hat").and_then(|p| p.sway);
    assert_eq!(
        hat_sway.map(|s| (s.stiffness, s.damping, s.limit)),
        Some((150.0, 0.3, 20.0))
    );
    assert_eq!(
        d.facs.units[&9].offsets,
        [(Motor::Brm, -30.0), (Motor::Blm, -30.0)]
    );
    let hat = d.free.iter().find(|p| p.name == "hat").expect("hat");
    // Its three points smooth: a curve through them, flattened.
    let knots = &hat.curve.as_ref().expect("the hat is curved").knots;
    assert_eq!(knots.len(), 3);
    assert_eq!(knots[2].at, glam::Vec2::new(0.0, 190.5));
    assert!(knots.iter().all(|k| k.smooth) && knots[0].after == glam::Vec2::new(20.0, 5.0));
    assert!(hat.vertices.len() > 12 && hat.vertices.contains(&knots[2].at));
    // The brim was bent, then mirrored the hat: it took the hat's curve,
    // mirrored, and stays it after the unmirror.
    let brim = d.free.iter().find(|p| p.name == "brim").expect("brim");
    let flip = |v: &glam::Vec2| glam::Vec2::new(-v.x, v.y);
    assert!(
        brim.curve
            .as_ref()
            .is_some_and(|c| c.knots.iter().all(|k| k.smooth))
    );
    assert_eq!(
        brim.vertices,
        hat.vertices.iter().map(flip).collect::<Vec<_>>()
    );
    assert_eq!(
        hat.color,
        Color {
            r: 255,
            g: 0,
            b: 0,
            a: 128
        }
    );
    assert_eq!(s.doc.last_color, Some(hat.color));
    assert!(d.holes.iter().all(|h| h.polygon.name != "third eye"));
    let tongue = d
        .point_attached
        .iter()
        .find(|p| p.name == "tongue")
        .expect("tongue");
    assert_eq!((tongue.motor, &tongue.min), (Motor::Mb, &tongue.max));
    // The lash moves with the upper lid now: up and down as far as Eru
    // moves its point, and drawn at rest where it was.
    let lash = d
        .point_attached
        .iter()
        .find(|p| p.name == "lash")
        .expect("the lash moves with a motor");
    let eru = d.limits(Motor::Eru);
    let at = eru.min + eru.rest / 100.0 * (eru.max - eru.min);
    assert_eq!(lash.motor, Motor::Eru);
    assert!((lash.max[0].y - lash.min[0].y - (eru.max - eru.min)).abs() < 1e-3);
    assert!((lash.min[0].y - (112.0 + eru.min - at)).abs() < 1e-3);
    assert!(d.feature_attached.iter().all(|p| p.polygon.name != "lash"));
    let hh = d.limits(Motor::Hh);
    assert_eq!((hh.min, hh.max), (-30.0, 30.0));
    let rest = Doc::default_face().design;
    // The brow point moved up 5 with its range, so it rests at the same percent.
    assert_eq!(
        d.point(Motor::Brl.point()).y,
        rest.point(Motor::Brl.point()).y + 5.0
    );
    assert_eq!(d.limits(Motor::Brl).rest, rest.limits(Motor::Brl).rest);
    assert!(
        d.pupils
            .iter()
            .all(|p| matches!(p.shape, PupilShape::Polygon(_)))
    );
    assert_eq!(d.visemes[&'D'], [(Motor::Mb, -55.0), (Motor::Mrv, 5.0)]);
    assert_eq!(d.name, "Robot");
    assert!(s.doc.sketch.is_none() && !s.doc.mirror_pupils && s.doc.mirrors.len() == 2);
    // The import replaces the design with the drawing's, rigged, and says so.
    let line = SCRIPT[SCRIPT.len() - 3];
    run(&mut s, line).unwrap_or_else(|e| panic!("{line}: {e}"));
    let d = &s.doc.design;
    assert_eq!(
        (d.name.as_str(), d.canvas),
        ("1f600", glam::Vec2::new(36.0, 36.0))
    );
    let features: Vec<_> = d.holes.iter().filter_map(|h| h.feature).collect();
    assert_eq!(features.len(), 3, "two eyes and a mouth");
    assert!(
        s.message.contains("eyes 2") && s.message.contains("mouth 1"),
        "{}",
        s.message
    );
    let err = run(&mut s, "import-svg tests/svg/nowhere.svg").expect_err("no such file");
    assert!(err.contains("tests/svg/nowhere.svg"), "{err}");
}

#[test]
fn a_drag_of_thirty_moves_is_one_undo_step() {
    let mut s = Session::new(Doc::default_face());
    let original = s.doc.clone();
    s.begin("drag ear point 0");
    for k in 1..=30 {
        run(&mut s, &format!("move-point ear 0 {},{}", -200 + k, 40)).expect("moves");
    }
    s.commit();
    assert_ne!(s.doc, original);
    assert!(s.dirty());
    run(&mut s, "undo").expect("one step");
    assert_eq!(s.doc, original);
    assert!(run(&mut s, "undo").is_err(), "and only one");
    // Esc during a drag puts everything back, and leaves no step.
    s.begin("drag");
    run(&mut s, "move-point ear 0 -150,40").expect("moves");
    assert_eq!(refusal(&mut s, "undo"), Err(Refused::MidGesture));
    assert_eq!(refusal(&mut s, "redo"), Err(Refused::MidGesture));
    s.abort();
    assert_eq!(s.doc, original);
    assert!(!s.history.can_undo() || s.history.steps().count() == 0);
}

#[test]
fn nudges_of_one_point_merge_into_one_step() {
    let mut s = Session::new(Doc::default_face());
    let original = s.doc.clone();
    for _ in 0..5 {
        let a = Action::parse("move-control-point Mb 0,1").expect("parses");
        s.run_keyed(&a, Some("nudge Mb")).expect("nudges");
    }
    assert_eq!(s.history.steps().count(), 1);
    run(&mut s, "undo").expect("undo");
    assert_eq!(s.doc, original);
}

#[test]
fn mirror_links_carry_every_edit_to_the_partner() {
    let mut s = Session::new(Doc::default_face());
    run(
        &mut s,
        "new-free-polygon \"ear left\" 884422 100,50 140,60 120,90",
    )
    .expect("left");
    run(
        &mut s,
        "new-free-polygon \"ear right\" 884422 -1,-1 -2,-1 -2,-2",
    )
    .expect("right");
    run(&mut s, "mirror \"ear left\" \"ear right\"").expect("links");
    let right = |s: &Session| {
        s.doc
            .design
            .free
            .iter()
            .find(|p| p.name == "ear right")
            .expect("right")
            .clone()
    };
    assert_eq!(
        right(&s).vertices[0],
        glam::Vec2::new(-100.0, 50.0),
        "takes the mirrored shape"
    );
    run(&mut s, "move-point \"ear left\" 1 150,70").expect("moves");
    assert_eq!(right(&s).vertices[1], glam::Vec2::new(-150.0, 70.0));
    run(&mut s, "set-color \"ear right\" 112233").expect("recolours");
    let left = s
        .doc
        .design
        .free
        .iter()
        .find(|p| p.name == "ear left")
        .expect("left");
    assert_eq!(left.color, Color::rgb(0x11, 0x22, 0x33));
    // Pupils are linked by default: sizing one sizes both.
    run(&mut s, "pupil-size 2").expect("sizes");
    let radii: Vec<f32> = s
        .doc
        .design
        .pupils
        .iter()
        .map(|p| match p.shape {
            PupilShape::Circle { radius } => radius,
            PupilShape::Polygon(_) => 0.0,
        })
        .collect();
    assert_eq!(radii[0], radii[1]);
    run(&mut s, "mirror-pupils off").expect("unlinks");
    assert!(
        run(&mut s, "pupil-size 2")
            .expect_err("which one?")
            .contains("right or left")
    );
    // Names must be unique to link: the default face has two "ear"s.
    assert!(
        run(&mut s, "mirror ear \"ear left\"")
            .expect_err("ambiguous")
            .contains("unique")
    );
}

#[test]
fn invalid_edits_are_refused_with_a_reason_and_change_nothing() {
    let mut s = Session::new(Doc::default_face());
    run(&mut s, "new-free-polygon tri 000000 0,0 10,0 0,10").expect("a triangle");
    let original = s.doc.clone();
    let steps = s.history.steps().count();
    let refused = [
        ("set-range Brl 10 10", "empty"),
        ("set-range Eru -1000 1000", "lids could pass"),
        (
            "new-hole gap mouth 000000 -900,0 -890,0 -895,10",
            "outside the face polygon",
        ),
        ("delete-point tri 0", "at least 3 points"),
        ("delete-polygon head", "cannot be deleted"),
        ("move-point nose 99 0,0", "no vertex 99"),
        ("set-color nobody 000000", "no polygon is called"),
        ("new-free-polygon nose 000000 0,0 1,0 0,1", "already called"),
        ("swap-order nose head", "swaps two free polygons"),
        ("part nose off", "has no nose"),
        ("set-range Nt 0 10", "this face has none"),
        ("move-control-point Ear 0,5", "does not have"),
        ("sway head 100 0.2 10", "cannot sway"),
        ("sway nose 0 0.2 10", "stiffness must be more than 0"),
        ("set-unit 9 Earh=10", "this face has none"),
        ("move-sketch 1,1", "no sketch"),
        ("set-viseme D Brm=10", "not a mouth motor"),
        ("set-viseme D Mb=500", "within ±100"),
    ];
    for (line, why) in refused {
        let e = run(&mut s, line).expect_err(line);
        assert!(e.contains(why), "{line}: {e}");
        assert_eq!(s.doc, original, "{line} changed nothing");
        assert_eq!(s.message, e, "the help line says why");
    }
    assert_eq!(s.history.steps().count(), steps, "no step was taken");
}

#[test]
fn a_script_stops_at_the_first_failure_naming_file_and_line() {
    let mut s = Session::new(Doc::default_face());
    let text = "# a comment\nrename Kit\n\nset-color nose 00ff00\nfly away\nrename Never\n";
    let e = script::run(&mut s, text, "act.txt").expect_err("line 5 fails");
    assert!(e.starts_with("act.txt:5: unknown action \"fly\""), "{e}");
    assert_eq!(s.doc.design.name, "Kit");
}

#[test]
fn edit_applies_saves_and_exports_from_the_command_line() {
    let dir = std::env::temp_dir().join(format!("toonface-edit-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("tmp");
    let actions = dir.join("robot.txt");
    std::fs::write(
        &actions,
        "rename Robot\nnew-free-polygon antenna 999999 -5,150 5,150 0,200\nmirror-pupils off\n",
    )
    .expect("writes");
    let (face, tfo_out) = (dir.join("robot.face"), dir.join("robot.tfo"));
    let path = |p: &std::path::Path| p.to_str().expect("utf8").to_string();
    let out = common::bin::run(&[
        "edit",
        "--apply",
        &path(&actions),
        "--save",
        &path(&face),
        "--export",
        &path(&tfo_out),
    ]);
    assert!(out.status.success(), "{}", common::bin::text(&out.stderr));
    let doc = file::load(&face).expect("the .face opens");
    assert_eq!(doc.design.name, "Robot");
    assert!(!doc.mirror_pupils, "editor settings are kept in the .face");
    let exported = tfo::load(&tfo_out).expect("the Animator reads the export");
    assert_eq!(exported.design(), &doc.design);
    // A failing script saves nothing and says where it failed.
    std::fs::write(&actions, "rename Robot2\nset-color nobody 000000\n").expect("writes");
    let out = common::bin::run(&[
        "edit",
        &path(&face),
        "--apply",
        &path(&actions),
        "--save",
        &path(&face),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = common::bin::text(&out.stderr);
    assert!(
        err.contains("robot.txt:2: no polygon is called \"nobody\""),
        "{err}"
    );
    assert_eq!(file::load(&face).expect("unchanged").design.name, "Robot");
    // A face file with errors lists them all, with their places.
    let bad = dir.join("bad.face");
    std::fs::write(&bad, "format = 1\nname = \"x\"\n").expect("writes");
    let out = common::bin::run(&["edit", &path(&bad), "--export", &path(&tfo_out)]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        common::bin::text(&out.stderr).contains("bad.face:"),
        "{}",
        common::bin::text(&out.stderr)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_sample_faces_are_their_face_files_exported() {
    for name in ["default", "professor", "kit", "robot"] {
        let doc = file::load(&common::root().join(format!("faces/{name}.face"))).expect("opens");
        let tfo_text = std::fs::read_to_string(common::root().join(format!("faces/{name}.tfo")))
            .expect("reads");
        assert_eq!(
            file::export_tfo(&doc),
            tfo_text,
            "faces/{name}.tfo is the export of faces/{name}.face"
        );
    }
}

#[test]
fn the_robot_cat_and_dog_are_their_actions_applied_to_the_default_face() {
    for name in ["robot", "cat", "dog"] {
        let mut s = Session::new(Doc::default_face());
        let path = format!("faces/{name}.actions");
        let actions = std::fs::read_to_string(common::root().join(&path)).expect("reads");
        script::run(&mut s, &actions, &path).expect("applies");
        let saved = file::load(&common::root().join(format!("faces/{name}.face"))).expect("opens");
        assert_eq!(s.doc, saved, "{name}");
    }
}

#[test]
fn the_readme_documents_every_action() {
    let readme = std::fs::read_to_string(common::root().join("README.md")).expect("README");
    for &toonface::editor::table::Spec { name, args, .. } in ACTIONS {
        let row = format!(
            "| `{name}{}{args}` |",
            if args.is_empty() { "" } else { " " }
        );
        assert!(readme.contains(&row), "README lacks {row}");
    }
}

/// The vertex of the brow nearest above or below its middle point (Brc).
fn brow_middle(d: &toonface::face::Design) -> glam::Vec2 {
    let brc = d.point(toonface::face::ControlPoint::Brc);
    let brow = d
        .feature_attached
        .iter()
        .find(|p| p.polygon.name == "brow right")
        .expect("the brow");
    *brow
        .polygon
        .vertices
        .iter()
        .min_by(|a, b| (a.x - brc.x).abs().total_cmp(&(b.x - brc.x).abs()))
        .expect("vertices")
}

#[test]
fn moving_brc_moves_the_brow_with_it_and_rig_alone_moves_only_the_point() {
    let rest = Doc::default_face().design;
    let mut s = Session::new(Doc::default_face());
    run(&mut s, "move-control-point Brc 0,10").expect("moves");
    let moved = brow_middle(&s.doc.design) - brow_middle(&rest);
    // The vertex nearest Brc sits a hair off it, so it moves a hair less.
    assert!(
        (moved.y - 10.0).abs() < 0.05 && moved.x.abs() < 1e-3,
        "the brow's middle moves the 10 units: {moved}"
    );
    // The brow's ends follow less (the paper's blend along its lines).
    let left = Doc::default_face().design;
    assert_eq!(
        s.doc.design.feature_attached[1], left.feature_attached[1],
        "the other brow stays"
    );
    run(&mut s, "undo").expect("undo");
    run(&mut s, "move-control-point Brc 0,10 rig").expect("moves");
    assert_eq!(
        brow_middle(&s.doc.design),
        brow_middle(&rest),
        "rig: the drawing stays"
    );
    assert_eq!(
        s.doc.design.point(toonface::face::ControlPoint::Brc),
        rest.point(toonface::face::ControlPoint::Brc) + glam::Vec2::new(0.0, 10.0)
    );
    // Pulling the mouth corner out stretches the mouth's hole with it.
    let mut s = Session::new(Doc::default_face());
    run(&mut s, "move-control-point Mrh -15,0").expect("moves");
    let span = |d: &toonface::face::Design| {
        let mouth = d
            .holes
            .iter()
            .find(|h| h.feature == Some(toonface::face::Feature::Mouth))
            .expect("mouth");
        let xs = mouth.polygon.vertices.iter().map(|v| v.x);
        xs.clone().fold(f32::MAX, f32::min)
    };
    assert!(
        (span(&s.doc.design) - (span(&rest) - 15.0)).abs() < 1e-3,
        "the mouth's corner goes out 15: {} from {}",
        span(&s.doc.design),
        span(&rest)
    );
}

#[test]
fn layers_names_and_transforms() {
    let mut s = Session::new(Doc::default_face());
    run(
        &mut s,
        "new-free-polygon \"ear left\" 884422 100,200 200,300 220,180",
    )
    .expect("ear");
    run(&mut s, "set-layer \"ear left\" behind").expect("behind");
    run(&mut s, "new-free-polygon snout 442211 -10,0 10,0 0,-15").expect("nose");
    assert_eq!(s.doc.design.behind, 1);
    assert_eq!(s.doc.design.free[0].name, "ear left");
    // Swapping across the layers is refused; set-layer is the way.
    let e = run(&mut s, "swap-order \"ear left\" snout").expect_err("refused");
    assert!(e.contains("different layers"), "{e}");
    // The .tfo says so, and reads back; pose draws the ear before the holes.
    let text = file::export_tfo(&s.doc);
    assert!(text.contains("layer = \"behind\""), "{text}");
    let back = tfo::parse_design(&text, "cat.tfo").expect("reads back");
    assert_eq!(back, s.doc.design);
    let face = toonface::face::Face::new(back);
    let scene = face.pose(
        &face.rest(),
        toonface::geometry::View {
            width: 400,
            height: 400,
            scale: 1.0,
        },
    );
    let kinds: Vec<_> = scene.polygons.iter().map(|p| (p.kind, p.index)).collect();
    use toonface::face::PolygonKind as K;
    assert_eq!(kinds[0], (K::Free, 0), "the ear first: {kinds:?}");
    let face_at = kinds.iter().position(|k| k.0 == K::Face).expect("face");
    let nose_at = kinds.iter().position(|k| *k == (K::Free, 1)).expect("nose");
    assert!(face_at < nose_at, "the nose over the face");
    // A mirror link follows a rename.
    run(&mut s, "duplicate-polygon \"ear left\" \"ear right\"").expect("copy");
    run(&mut s, "mirror \"ear left\" \"ear right\"").expect("mirror");
    run(&mut s, "rename-polygon \"ear left\" \"left ear\"").expect("rename");
    assert_eq!(s.doc.mirror_of("left ear"), Some("ear right"));
    let e = run(&mut s, "rename-polygon snout \"left ear\"").expect_err("taken");
    assert!(e.contains("already called"), "{e}");
    // Scale and turn about the middle of the vertices.
    let snout = |s: &Session| {
        let d = &s.doc.design;
        d.free
            .iter()
            .find(|p| p.name == "snout")
            .expect("snout")
            .vertices
            .clone()
    };
    let before = snout(&s);
    run(&mut s, "scale-polygon snout 2").expect("scale");
    run(&mut s, "rotate-polygon snout 90").expect("turn");
    let mid = |vs: &[glam::Vec2]| vs.iter().copied().sum::<glam::Vec2>() / vs.len() as f32;
    let after = snout(&s);
    assert!(
        mid(&after).distance(mid(&before)) < 1e-3,
        "the middle stays"
    );
    let (b0, a0) = (before[0] - mid(&before), after[0] - mid(&after));
    assert!(
        (a0 - glam::Vec2::new(-b0.y, b0.x) * 2.0).length() < 1e-3,
        "twice as far, a quarter turn on: {b0} -> {a0}"
    );
    // move-points moves just those.
    run(&mut s, "move-points snout 0,5 0 2").expect("points");
    let moved = snout(&s);
    assert_eq!(moved[1], after[1]);
    assert_eq!(moved[0], after[0] + glam::Vec2::new(0.0, 5.0));
}

#[test]
fn unknown_actions_suggest_the_nearest_and_colour_is_an_alias() {
    let e = Action::parse("set-colur face ffffff").expect_err("unknown");
    assert!(e.contains("did you mean set-color?"), "{e}");
    assert!(e.contains("toonface edit --help"), "{e}");
    assert_eq!(
        Action::parse("set-colour face ffffff"),
        Action::parse("set-color face ffffff")
    );
    let e = Action::parse("xyzzy").expect_err("unknown");
    assert!(!e.contains("did you mean"), "nothing near: {e}");
}

#[test]
fn a_refused_range_is_told_in_the_motors_own_units() {
    let mut s = Session::new(Doc::default_face());
    let e = run(&mut s, "set-range Brc 150 140").expect_err("empty");
    assert!(e.contains("0 % end") && !e.contains("150"), "{e}");
    let l = s.doc.design.limits(Motor::Erl);
    let e = run(
        &mut s,
        &format!("set-range Erl {} {}", l.min, l.max + 500.0),
    )
    .expect_err("lids");
    assert!(e.contains("100 %") && e.contains("Eru"), "{e}");
}

#[test]
fn edit_help_lists_every_action_and_a_new_file_starts_from_the_template() {
    let out = common::bin::toonface()
        .args(["edit", "--help"])
        .output()
        .expect("runs");
    let help = String::from_utf8_lossy(&out.stdout);
    for &toonface::editor::table::Spec { name, args, .. } in ACTIONS {
        assert!(help.contains(&format!("{name} {args}")), "{name} in {help}");
    }
    let dir = std::env::temp_dir().join(format!("toonface-new-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let export = dir.join("out.tfo");
    let exported = |args: &[&str]| {
        let out = common::bin::toonface()
            .arg("edit")
            .args(args)
            .arg("--export")
            .arg(&export)
            .output()
            .expect("runs");
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = std::fs::read_to_string(&export).expect("exported");
        tfo::parse_design(&text, "out.tfo").expect("valid")
    };
    let new = dir.join("cat.face");
    let d = exported(&[new.to_str().expect("utf8"), "--template", "blank"]);
    assert!(d.free.is_empty() && d.feature_attached.is_empty() && d.holes.len() >= 3);
    assert!(!new.exists(), "--export writes only the export");
    // `edit default` is the embedded face, as `pose default` is.
    assert_eq!(exported(&["default"]), Doc::default_face().design);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The import-fix walk: the mouth made the nose, a shape made the mouth;
/// each a single step that fits the rig and keeps the face valid.
#[test]
fn roles_make_any_shape_a_feature_and_fix_a_wrong_guess() {
    use toonface::face::{ControlPoint as P, Feature, Part};
    let mut s = Session::new(Doc::default_face());
    // As an import that guessed wrong would leave it: the nose is the
    // mouth's hole, and the real mouth a free shape.
    run(&mut s, "set-role mouth free").expect("the mouth freed");
    run(&mut s, "set-role nose mouth").expect("the nose made the mouth");
    let d = &s.doc.design;
    let mouth_hole = |d: &toonface::face::Design| {
        d.holes
            .iter()
            .filter(|h| h.feature == Some(Feature::Mouth))
            .map(|h| h.polygon.name.clone())
            .collect::<Vec<_>>()
    };
    assert_eq!(mouth_hole(d), ["nose"]);
    // Its corners at the nose's extremes, its lips at the middle.
    assert_eq!(d.point(P::Mr), glam::Vec2::new(-24.0, -22.0));
    assert_eq!(d.point(P::Ml), glam::Vec2::new(24.0, -22.0));
    assert!((d.point(P::Mt).y - 18.0).abs() < 0.5 && (d.point(P::Mb).y + 44.0).abs() < 0.5);
    // The fix: two steps.
    run(&mut s, "set-role nose nose").expect("the nose made the nose");
    run(&mut s, "set-role mouth mouth").expect("the mouth made the mouth");
    let d = &s.doc.design;
    assert_eq!(mouth_hole(d), ["mouth"]);
    assert!(d.has(Part::Nose), "being the nose gives the face one");
    let nose = d
        .feature_attached
        .iter()
        .find(|p| p.polygon.name == "nose")
        .expect("the nose follows its points");
    assert_eq!(nose.feature, Feature::Nose);
    let tip = d.point(P::Nt);
    assert!(
        tip.x.abs() < 1e-3 && tip.y < -30.0 && tip.y > -44.0,
        "{tip}"
    );
    assert_eq!(d.point(P::Mr), glam::Vec2::new(-82.0, -118.0));
    assert!(d.facs.units.contains_key(&9), "the nose's AU 9 is there");
    // Moving the nose's tip now moves the nose.
    let face = toonface::face::Face::new(d.clone());
    let mut motors = face.rest();
    motors.set(Motor::Nt, 100.0);
    let view = toonface::geometry::View {
        width: 400,
        height: 400,
        scale: 1.0,
    };
    let at = |m: &toonface::face::MotorState| {
        let scene = face.pose(m, view);
        let nose_at = face
            .design()
            .feature_attached
            .iter()
            .position(|p| p.polygon.name == "nose");
        scene
            .polygons
            .iter()
            .find(|p| {
                p.kind == toonface::face::PolygonKind::FeatureAttached && Some(p.index) == nose_at
            })
            .map(|p| scene.face(p).to_vec())
            .expect("the nose is drawn")
    };
    assert_ne!(at(&motors), at(&face.rest()), "Nt moves the nose");
    // Holes reorder; a hole may follow nothing.
    run(&mut s, "set-role cheek hole none").expect("a cheek as a hole");
    run(&mut s, "swap-order cheek \"eye right\"").expect("holes reorder");
    assert_eq!(s.doc.design.holes[0].polygon.name, "cheek");
    // What cannot be is refused, with the reason, and nothing changes.
    let before = s.doc.clone();
    for (line, says) in [
        ("set-role head free", "face polygon"),
        ("set-role \"pupil right\" free", "pupil"),
        ("set-role cheek hole brow_right", "eye or the mouth"),
        ("set-role cheek follows ear_left", "part ears on"),
        ("set-role cheek motor Hh", "head"),
        ("set-role \"cheek 2\" free", "no polygon"),
        ("set-role cheek hole none", "already"),
    ] {
        let err = run(&mut s, line).expect_err(line);
        assert!(err.contains(says), "{line}: {err}");
        assert_eq!(s.doc, before, "{line} changed nothing");
    }
    // An ear on a face without ears: both ears get points, mirrored.
    run(&mut s, "set-role ear ear_right").expect("an ear");
    let d = &s.doc.design;
    assert!(d.has(Part::Ears));
    let (r, l) = (d.point(P::Ear), d.point(P::Eal));
    assert!(
        (r.x + l.x).abs() < 1e-3 && (r.y - l.y).abs() < 1e-3,
        "{r} {l}"
    );
    let ear = d.feature_attached.iter().find(|p| p.polygon.name == "ear");
    assert!(ear.is_some_and(|e| e.behind && e.feature == Feature::EarRight));
    // A shape made the pupil: the pupil takes its outline and colour.
    run(&mut s, "set-role \"inner ear\" pupil_left").expect("a pupil");
    let d = &s.doc.design;
    assert!(matches!(d.pupils[1].shape, PupilShape::Polygon(_)));
    let inner =
        |d: &toonface::face::Design| d.free.iter().filter(|p| p.name == "inner ear").count();
    assert_eq!(inner(d), inner(&Doc::default_face().design) - 1);
    // Each was one step: undo walks back to the default face.
    for _ in 0..8 {
        run(&mut s, "undo").expect("undo");
    }
    assert_eq!(s.doc, Doc::default_face());
}

/// Symmetric editing: a control point, a lid and a range on one side
/// move and change on the other, mirrored; a mirrored copy of a lash moves
/// with the other side's lid and is named for its side.
#[test]
fn symmetric_editing_mirrors_points_and_ranges_on_the_other_side() {
    use toonface::face::ControlPoint as P;
    let mut s = Session::new(Doc::default_face());
    let start = s.doc.design.clone();
    run(&mut s, "symmetry on").expect("on");
    run(&mut s, "move-control-point Brl 4,6").expect("a brow point");
    run(&mut s, "move-control-point Eru 0,3").expect("a lid");
    run(&mut s, "set-range Mrh -100 -70").expect("a mouth corner's range");
    let d = &s.doc.design;
    let moved = |p: P| d.point(p) - start.point(p);
    assert_eq!(moved(P::Brl), glam::Vec2::new(4.0, 6.0));
    assert_eq!(
        moved(P::Bll),
        glam::Vec2::new(-4.0, 6.0),
        "the other brow, mirrored"
    );
    assert_eq!(moved(P::Elu), glam::Vec2::new(0.0, 3.0), "the other lid");
    let (r, l) = (d.limits(Motor::Mrh), d.limits(Motor::Mlh));
    assert_eq!((l.min, l.max), (70.0, 100.0), "mirrored across the axis");
    assert!(
        (r.rest - (100.0 - l.rest)).abs() < 1e-3,
        "{} {}",
        r.rest,
        l.rest
    );
    // The point on the axis moves alone.
    run(&mut s, "move-control-point Mt 0,2").expect("the upper lip");
    assert_eq!(
        s.doc.design.point(P::Mt) - start.point(P::Mt),
        glam::Vec2::new(0.0, 2.0)
    );
    // Off: one side only.
    run(&mut s, "symmetry off").expect("off");
    run(&mut s, "move-control-point Brl 1,0").expect("one brow");
    assert_eq!(
        s.doc.design.point(P::Bll),
        start.point(P::Bll) + glam::Vec2::new(-4.0, 6.0)
    );
    // It is kept in the .face.
    run(&mut s, "symmetry on").expect("on");
    // A shape named for its side edits the one named for the other side
    // with it, mirrored, linked or not: here the lashes, in both states.
    let was = s.doc.design.point_attached[0].min[0].y;
    run(&mut s, "move-polygon \"lash right\" 0,2").expect("a lash");
    let d = &s.doc.design;
    let lash = |n: &str| d.point_attached.iter().find(|p| p.name == n).expect(n);
    let flip = |v: &glam::Vec2| glam::Vec2::new(-v.x, v.y);
    let (r, l) = (lash("lash right"), lash("lash left"));
    assert_eq!(l.min, r.min.iter().map(flip).collect::<Vec<_>>());
    assert_eq!(l.max, r.max.iter().map(flip).collect::<Vec<_>>());
    assert_eq!(r.min[0].y, was + 2.0);
    let text = file::save_face(&s.doc);
    assert!(file::parse(&text, "s.face").expect("reads").symmetric);
    // Any shape can be copied; a lash copied to the other side follows
    // the other lid, mirrored, in both states.
    run(&mut s, "duplicate-polygon \"lash right\" \"lash spare\"").expect("a copy");
    assert_eq!(
        toonface::editor::target::mirrored_name(&s.doc, "lash right"),
        "lash left 2",
        "left is taken"
    );
    assert_eq!(
        toonface::editor::target::mirrored_name(&s.doc, "Right cheek"),
        "Left cheek"
    );
    assert_eq!(
        toonface::editor::target::mirrored_name(&s.doc, "tuft"),
        "tuft mirrored"
    );
    run(&mut s, "set-role \"lash spare\" motor Elu").expect("the other lid");
    run(&mut s, "mirror \"lash right\" \"lash spare\"").expect("linked");
    let d = &s.doc.design;
    let (a, b) = (
        d.point_attached
            .iter()
            .find(|p| p.name == "lash right")
            .expect("right"),
        d.point_attached
            .iter()
            .find(|p| p.name == "lash spare")
            .expect("spare"),
    );
    let flip = |v: &glam::Vec2| glam::Vec2::new(-v.x, v.y);
    assert_eq!(b.motor, Motor::Elu);
    assert_eq!(b.min, a.min.iter().map(flip).collect::<Vec<_>>());
    assert_eq!(b.max, a.max.iter().map(flip).collect::<Vec<_>>());
}
