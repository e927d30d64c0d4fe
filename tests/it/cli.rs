//! The `toonface` binary as a user runs it: exit codes, stdout, stderr.

use crate::common;
use crate::common::bin::{run as toonface, text};

#[test]
fn check_prints_a_summary_line_per_face() {
    let out = toonface(&["check", "faces/default.tfo", "faces/kit.tfo", "default"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 3, "{stdout}");
    assert!(
        lines[0].starts_with("faces/default.tfo: ok \"Default\": 3 hole, 2 pupil, 1 face"),
        "{}",
        lines[0]
    );
    assert!(lines[1].contains("(pupils: polygons)"), "{}", lines[1]);
    assert!(lines[0].contains("Hh -40..40°"), "{}", lines[0]);
}

#[test]
fn check_fails_with_the_errors_and_exit_1() {
    let out = toonface(&[
        "check",
        "faces/default.tfo",
        "tests/tfo/bad/min-not-below-max.tfo",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("tests/tfo/bad/min-not-below-max.tfo:31:15: motor Brm: min (100) must be less than max (70)"),
        "{stderr}"
    );
    assert!(stderr.contains("1 of 2 face file(s) failed"), "{stderr}");
    // The good face is still summarised.
    assert!(text(&out.stdout).contains("faces/default.tfo: ok"));
}

#[test]
fn check_reports_a_missing_file_without_panicking() {
    let out = toonface(&["check", "nope.tfo"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("nope.tfo: cannot read the face file"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn pose_prints_motors_and_polygons_as_json() {
    let out = toonface(&[
        "pose", "--set", "Brl=100", "--set", "Hh=-30", "--size", "640x480",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(v["face"], "Default");
    assert_eq!(v["size"], serde_json::json!([640, 480]));
    let motors = v["motors"].as_array().expect("motors");
    assert_eq!(motors.len(), 21);
    let brl = motors.iter().find(|m| m["code"] == "Brl").expect("Brl");
    assert_eq!(brl["cp"], 3);
    assert_eq!(brl["dir"], 1);
    assert_eq!(brl["value"], 100.0);
    assert_eq!(brl["P"], 1.0);
    let hh = motors.iter().find(|m| m["code"] == "Hh").expect("Hh");
    assert_eq!(hh["unit"], "degrees");
    assert_eq!(hh["value"], -30.0);
    let polygons = v["polygons"].as_array().expect("polygons");
    let kinds: Vec<&str> = polygons
        .iter()
        .map(|p| p["kind"].as_str().expect("kind"))
        .collect();
    let order = [
        "hole",
        "pupil",
        "face",
        "closed_line",
        "free",
        "point_attached",
        "feature_attached",
    ];
    let ranks: Vec<usize> = kinds
        .iter()
        .map(|k| order.iter().position(|o| o == k).expect("known kind"))
        .collect();
    assert!(ranks.windows(2).all(|w| w[0] <= w[1]), "{kinds:?}");
    for p in polygons {
        let face = p["face"].as_array().expect("face vertices");
        let image = p["image"].as_array().expect("image vertices");
        assert_eq!(face.len(), image.len());
        assert!(face.len() >= 3);
        for xy in image {
            let x = xy[0].as_f64().expect("x");
            let y = xy[1].as_f64().expect("y");
            assert!(x.is_finite() && y.is_finite());
        }
    }
    let pupil = polygons
        .iter()
        .find(|p| p["kind"] == "pupil")
        .expect("pupil");
    assert_eq!(pupil["feature"], "pupil_right");
}

#[test]
fn pose_projects_into_the_requested_size_and_scale() {
    let run = |args: &[&str]| -> serde_json::Value {
        let out = toonface(args);
        assert!(out.status.success(), "{}", text(&out.stderr));
        serde_json::from_slice(&out.stdout).expect("JSON")
    };
    let a = run(&["pose", "faces/default.tfo", "--size", "800x800"]);
    let b = run(&[
        "pose",
        "faces/default.tfo",
        "--size",
        "800x800",
        "--scale",
        "0.5",
    ]);
    let k = |v: &serde_json::Value| v["pixels_per_unit"].as_f64().expect("number");
    assert_eq!(k(&a), 1.0, "an 800-unit canvas in 800 pixels");
    assert_eq!(k(&b), 0.5);
    // The face polygon's centre lands in the image centre.
    let face = a["polygons"]
        .as_array()
        .expect("polygons")
        .iter()
        .find(|p| p["kind"] == "face")
        .expect("face");
    let xs: Vec<f64> = face["image"]
        .as_array()
        .expect("image")
        .iter()
        .map(|p| p[0].as_f64().expect("x"))
        .collect();
    let mid = (xs.iter().cloned().fold(f64::MIN, f64::max)
        + xs.iter().cloned().fold(f64::MAX, f64::min))
        / 2.0;
    assert!((mid - 400.0).abs() < 1.0, "{mid}");
}

#[test]
fn bad_pose_arguments_are_clear_errors() {
    for (args, wanted) in [
        (vec!["pose", "--set", "Bxx=1"], "unknown motor \"Bxx\""),
        (vec!["pose", "--set", "Brl"], "expected CODE=VALUE"),
        (
            vec!["pose", "--set", "Brl=high"],
            "\"high\" is not a number",
        ),
        (vec!["pose", "--size", "12"], "expected WIDTHxHEIGHT"),
        (vec!["pose", "--scale", "0"], "the scale must be above 0"),
        (
            vec!["pose", "tests/tfo/bad/nan-vertex.tfo"],
            "nan-vertex.tfo:86:21:",
        ),
    ] {
        let out = toonface(&args);
        assert!(!out.status.success(), "{args:?} succeeded");
        let stderr = text(&out.stderr);
        assert!(
            stderr.contains(wanted),
            "{args:?}: wanted {wanted:?} in\n{stderr}"
        );
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
}

/// Out of range, `--set` clamps and warns, as the protocol does.
#[test]
fn pose_values_outside_a_range_are_clamped_with_a_warning() {
    for (set, warning, code, value) in [
        (
            "Brl=150",
            "Brl: 150 is outside its range 0 to 100; moving to 100",
            "Brl",
            100.0,
        ),
        (
            "Hh=-60",
            "Hh: -60 is outside its range -40 to 40; moving to -40",
            "Hh",
            -40.0,
        ),
    ] {
        let out = toonface(&["pose", "--set", set]);
        assert!(out.status.success(), "{}", text(&out.stderr));
        assert!(text(&out.stderr).contains(warning), "{}", text(&out.stderr));
        let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
        let m = json["motors"]
            .as_array()
            .expect("motors")
            .iter()
            .find(|m| m["code"] == code)
            .cloned();
        assert_eq!(m.map(|m| m["value"].as_f64()), Some(Some(value)));
    }
}

#[test]
fn every_command_has_help() {
    for args in [
        vec!["--help"],
        vec!["check", "--help"],
        vec!["pose", "--help"],
    ] {
        let out = toonface(&args);
        assert!(out.status.success(), "{args:?}");
        assert!(text(&out.stdout).contains("Usage:"), "{args:?}");
    }
}

/// `check` gives each motor's range in the units records use, with the
/// unit (and a percent motor's range on the face too).
#[test]
fn check_gives_ranges_in_the_motors_own_units() {
    let out = toonface(&["check", "default"]);
    let line = text(&out.stdout);
    assert!(line.contains("Brm 0..100 % (face "), "{line}");
    assert!(line.contains("Hh -40..40°"), "{line}");
}

/// `--voice` has a default per synthesizer, and its help says both.
#[test]
fn the_voice_default_is_per_synthesizer() {
    let help = text(&toonface(&["run", "--help"]).stdout);
    assert!(!help.contains("[default: paul]"), "{help}");
    assert!(
        help.contains("paul (its default)") && help.contains("`en`, its default"),
        "{help}"
    );
}

/// `show` without a display says what to set or install, and names no
/// file of the build's.
#[test]
fn show_without_a_display_says_what_to_do() {
    let out = common::bin::toonface()
        .arg("show")
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("runs");
    assert!(!out.status.success());
    let err = text(&out.stderr);
    assert!(
        err.contains("neither DISPLAY nor WAYLAND_DISPLAY is set"),
        "{err}"
    );
    assert!(
        err.contains("apt-get install xvfb") && err.contains("toonface render"),
        "{err}"
    );
    assert!(
        !err.contains(".cargo") && !err.contains("run headless"),
        "{err}"
    );
}

/// A mistyped command names the one meant; a word like none names none.
#[test]
fn a_mistyped_command_says_which_was_meant() {
    for (typed, meant) in [
        ("rnu", "run"),
        ("rn", "run"),
        ("recrod", "record"),
        ("sevrice", "service"),
    ] {
        let out = common::bin::run(&[typed]);
        assert!(!out.status.success());
        let err = common::bin::text(&out.stderr);
        assert!(
            err.contains(&format!("tip: a similar subcommand exists: '{meant}'")),
            "{typed}: {err}"
        );
    }
    let err = common::bin::text(&common::bin::run(&["xyzzy"]).stderr);
    assert!(
        err.contains("unrecognized subcommand 'xyzzy'") && !err.contains("tip:"),
        "{err}"
    );
}
