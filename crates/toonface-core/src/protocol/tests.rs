use super::*;
use crate::face::Motor;
use crate::face::facs::Combination;

/// Random bytes from the protocol's alphabet and beyond (records,
/// quotes, escapes, telnet IAC, control bytes, invalid UTF-8, long
/// runs) through the line reader and the parser: no panic, and every
/// error names a column inside its line.
#[test]
fn random_input_never_panics() {
    const ALPHABET: &[u8] = b"#$?!+&<=~/\"\\ 0123456789.-eE abcdefghijklmnopqrstuvwxyzBEMHPrlumchv\r\n\t\x00\x01\x03\x1b\xff\xfe\xc3\xa9\xf0";
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    let mut reader = LineReader::new();
    let mut lines = Vec::new();
    let mut records = 0;
    for _ in 0..20_000 {
        let n = (next() % 120) as usize;
        let chunk: Vec<u8> = (0..n)
            .map(|_| ALPHABET[(next() % ALPHABET.len() as u64) as usize])
            .collect();
        reader.feed(&chunk, &mut lines);
        for line in lines.drain(..) {
            let Line::Text(t) = line else { continue };
            let len = t.chars().count();
            for r in parse_line(&t) {
                match r {
                    Ok(_) => records += 1,
                    Err(e) => assert!(e.col >= 1 && e.col <= len + 2, "{e} in {t:?}"),
                }
            }
            let _ = auth_secret(&t);
            let _ = looks_like_http(&t);
        }
    }
    assert!(records > 100, "some of it parsed: {records}");
}

fn motor(m: Motor, p: f32, t: f64) -> Result<Record, RecordError> {
    Ok(Record::Motor(MotorRecord {
        motor: m,
        position: p,
        duration_ms: t,
        ease: Ease::Linear,
    }))
}

#[test]
fn auth_lines_and_the_console() {
    assert_eq!(auth_secret("! auth s3cret "), Some("s3cret"));
    assert_eq!(auth_secret("  !auth   a b"), Some("a b"));
    assert_eq!(auth_secret("! auth"), Some(""));
    assert_eq!(auth_secret("! authx"), None);
    assert_eq!(auth_secret("! ack on"), None);
    assert_eq!(auth_secret("# 3 1 0 0"), None);
    assert_eq!(
        parse_line("! console"),
        vec![Ok(Record::Set(Setting::Console))]
    );
    let costs: Vec<u32> = ["# 3 1 0 0", "$ hi", "? stats", "! ack on"]
        .iter()
        .map(|l| parse_line(l)[0].as_ref().map(Record::cost).unwrap_or(0))
        .collect();
    assert_eq!(costs, [1, 4, 16, 1]);
}

#[test]
fn the_papers_records() {
    assert_eq!(
        parse_line("# 3 1 100 500"),
        vec![motor(Motor::Brl, 100.0, 500.0)]
    );
    assert_eq!(
        parse_line("$ \"Hello world\""),
        vec![Ok(Record::Speech(SpeechRecord {
            text: "Hello world".into(),
            queue: false
        }))]
    );
    assert_eq!(
        parse_line("$ Hello world"),
        vec![Ok(Record::Speech(SpeechRecord {
            text: "Hello world".into(),
            queue: false
        }))]
    );
    assert_eq!(
        parse_line("# 7 1 0 500 # 8 1 0 500"),
        vec![motor(Motor::Eru, 0.0, 500.0), motor(Motor::Elu, 0.0, 500.0)]
    );
    assert_eq!(
        parse_line("# Elu 0 500"),
        vec![motor(Motor::Elu, 0.0, 500.0)]
    );
    assert_eq!(
        parse_line("#17 0 -30.5 250"),
        vec![motor(Motor::Hh, -30.5, 250.0)]
    );
    assert_eq!(
        parse_line("$ \"call #3 now\" # 12 1 40 100"),
        vec![
            Ok(Record::Speech(SpeechRecord {
                text: "call #3 now".into(),
                queue: false
            })),
            motor(Motor::Mb, 40.0, 100.0)
        ]
    );
}

#[test]
fn extensions() {
    assert_eq!(parse_line("? state"), vec![Ok(Record::Query(Query::State))]);
    assert_eq!(
        parse_line("  ? motors "),
        vec![Ok(Record::Query(Query::Motors))]
    );
    assert_eq!(parse_line("?stats"), vec![Ok(Record::Query(Query::Stats))]);
    assert_eq!(
        parse_line("! ack on"),
        vec![Ok(Record::Set(Setting::Ack(true)))]
    );
    assert_eq!(
        parse_line("! watch off"),
        vec![Ok(Record::Set(Setting::Watch(false)))]
    );
    assert!(parse_line("? everything")[0].is_err());
    assert!(parse_line("! ack maybe")[0].is_err());
    assert_eq!(
        parse_line("! notify on"),
        vec![Ok(Record::Set(Setting::Notify(true)))]
    );
    assert_eq!(
        parse_line("$+ \"later\""),
        vec![Ok(Record::Speech(SpeechRecord {
            text: "later".into(),
            queue: true
        }))]
    );
}

fn error(line: &str) -> RecordError {
    match parse_line(line).into_iter().find(|r| r.is_err()) {
        Some(Err(e)) => e,
        other => panic!("{line:?} gave {other:?}"),
    }
}

#[test]
fn errors_name_the_problem_and_the_column() {
    let cases = [
        ("# 23 1 100 500", 3, "unknown control point 23"),
        ("# 11 1 100 500", 3, "does not move"),
        (
            "# 3 0 100 500",
            5,
            "has no horizontal motor; its direction is 1 (Brl)",
        ),
        ("# 3 2 100 500", 5, "unknown direction 2; directions are 0"),
        ("# 3 1 high 500", 7, "ABS-POS \"high\" is not a number"),
        ("# 3 1 100", 1, "missing EXEC-TIME"),
        ("# 3", 1, "missing DIRECTION"),
        ("#", 1, "empty motor record"),
        ("# 3 1 100 500 9", 15, "unexpected \"9\""),
        ("# 3 1 100 500 bounce", 15, "unknown easing \"bounce\""),
        (
            "# 3 1 100 500 ease x",
            20,
            "unexpected \"x\" after the easing",
        ),
        (
            "@ happy 80",
            1,
            "missing EXEC-TIME; an expression record is @ EXPRESSION INTENSITY EXEC-TIME",
        ),
        ("@ happy 180 400", 9, "INTENSITY is a percentage"),
        ("@ 1+x 100 300", 3, "not an action unit"),
        ("@ 12F 100 300", 3, "one of A B C D E"),
        ("! idle 150", 8, "liveliness from 0 to 100"),
        ("! viewer 100 0", 10, "-90 to 90"),
        ("# 3 1 100 -5", 11, "EXEC-TIME -5 is negative"),
        ("# Xyz 1 500", 3, "unknown motor \"Xyz\""),
        ("# 3 1 nan 500", 7, "finite"),
        ("$ \"unterminated", 3, "no closing"),
        ("$", 1, "empty speech"),
        (
            "hello",
            1,
            "\"hello\" is not a record; a record starts with # (motor), $ (speech), & (audio), @ (expression), ? (query) or ! (setting)",
        ),
        ("# Brl 50 100 extra junk", 14, "unknown easing \"extra\""),
        (
            "# Brl 50 100 in junk",
            17,
            "unexpected \"junk\" after the easing",
        ),
        (
            "! ack maybe",
            7,
            "! ack \"maybe\" is not a value; ! ack takes on or off",
        ),
        (
            "! watch",
            3,
            "! watch needs a value; ! watch takes on, off or all",
        ),
        (
            "! volume 3",
            3,
            "unknown setting \"volume\"; the settings are",
        ),
        (
            "! viewer 10",
            10,
            "! viewer has 1 value; ! viewer takes X Y (degrees, -90 to 90), X Y Z (metres from the screen's centre) or off",
        ),
        ("? foo", 3, "unknown query \"foo\"; the queries are"),
        (
            "? stat",
            3,
            "unknown query \"stat\"; did you mean ? state or ? stats; the queries are ? state, ? motors, ? stats, ? expressions, ? faces,",
        ),
        ("? face", 3, "unknown query \"face\"; did you mean ? faces;"),
        ("? faces now", 9, "unexpected \"now\" after ? faces;"),
        ("? state now", 9, "unexpected \"now\" after ? state"),
        ("? frame 0x10", 9, "frame size \"0x10\" is not one"),
    ];
    for (line, col, wanted) in cases {
        let e = error(line);
        assert!(e.message.contains(wanted), "{line:?}: {e}");
        assert_eq!(e.col, col, "{line:?}: {e}");
    }
}

#[test]
fn expressions_easing_idle_and_the_viewer() {
    let p = |l: &str| parse_line(l).remove(0).expect(l);
    assert_eq!(
        p("# 3 1 100 500 spring"),
        Record::Motor(MotorRecord {
            motor: Motor::Brl,
            position: 100.0,
            duration_ms: 500.0,
            ease: Ease::Spring
        })
    );
    assert_eq!(
        p("@ Happy 80 400"),
        Record::Expression(ExpressionRecord {
            what: ExpressionRef::Named("happy".into()),
            intensity: 80.0,
            duration_ms: 400.0,
            ease: Ease::Linear
        })
    );
    let Record::Expression(ExpressionRecord { what, ease, .. }) = p("@ 1+2+R5C 100 300 in-out")
    else {
        panic!("an expression");
    };
    assert_eq!(
        what,
        ExpressionRef::Units(Combination::parse("1+2+R5C").unwrap())
    );
    assert_eq!(ease, Ease::InOut);
    assert_eq!(parse_line("@ happy 50 0 # 3 1 0 0 @ sad 10 10").len(), 3);
    assert_eq!(p("? expressions"), Record::Query(Query::Expressions));
    assert_eq!(p("? frame"), Record::Query(Query::Frame { size: None }));
    assert_eq!(
        p("? frame 640x480"),
        Record::Query(Query::Frame {
            size: Some((640, 480))
        })
    );
    for bad in [
        "? frame 0x10",
        "? frame 5000x10",
        "? frame 64",
        "? frame axb",
        "? frame 1x1 2",
    ] {
        assert!(parse_line(bad)[0].is_err(), "{bad}");
    }
    assert_eq!(p("! idle off"), Record::Set(Setting::Idle(false)));
    assert_eq!(p("! idle 75"), Record::Set(Setting::Liveliness(75.0)));
    assert_eq!(
        p("! viewer -10 5.5"),
        Record::Set(Setting::Viewer(Some((-10.0, 5.5))))
    );
    assert_eq!(p("! viewer off"), Record::Set(Setting::Viewer(None)));
    // A place in the room, in metres: the directions to it.
    assert_eq!(
        p("! viewer 1 0 1"),
        Record::Set(Setting::Viewer(Some((45.0, 0.0))))
    );
    assert_eq!(
        p("! viewer -0.5 0.3 2"),
        Record::Set(Setting::Viewer(Some((-14.04, 8.28))))
    );
    assert_eq!(
        p("! target ann 0 -1 1"),
        Record::Set(Setting::Target("ann".into(), Some((0.0, -45.0))))
    );
    for (bad, col, wanted) in [
        (
            "! viewer 1 0 0",
            14,
            "viewer Z 0 is not in front of the screen",
        ),
        (
            "! viewer 1 0 -2",
            14,
            "viewer Z -2 is not in front of the screen",
        ),
        (
            "! target ann 200 0 1",
            14,
            "target X 200 is more than 100 m away",
        ),
        ("! viewer 1 up 2", 12, "viewer Y \"up\" is not a number"),
    ] {
        let e = error(bad);
        assert!(e.message.contains(wanted), "{bad}: {e}");
        assert_eq!(e.col, col, "{bad}: {e}");
    }
}

#[test]
fn valid_records_on_a_line_with_a_bad_one_still_count() {
    let out = parse_line("# 3 1 100 500 # 99 1 0 0 # 8 1 0 500");
    assert_eq!(out.len(), 3);
    assert_eq!(out[0], motor(Motor::Brl, 100.0, 500.0));
    assert!(out[1].is_err());
    assert_eq!(out[2], motor(Motor::Elu, 0.0, 500.0));
}

#[test]
fn odd_input_gets_an_error_for_each_record_and_never_panics() {
    // Each line, the number of records found and how many are errors.
    let cases: [(&str, usize, usize); 10] = [
        ("#####", 5, 5),
        ("$$$$", 1, 0),
        ("# \"", 1, 1),
        ("$ \"\"", 1, 1),
        ("? ", 1, 1),
        ("!", 1, 1),
        ("# 3 1 1e400 5", 1, 1),
        ("# 1.5 1 0 0", 1, 1),
        ("#\u{1F600} 1", 1, 1),
        ("# -3 1 0 0", 1, 1),
    ];
    for (line, records, errors) in cases {
        let out = parse_line(line);
        let bad = out.iter().filter(|r| r.is_err()).count();
        assert_eq!((out.len(), bad), (records, errors), "{line:?}: {out:?}");
    }
}

fn speech(text: &str) -> Result<Record, RecordError> {
    Ok(Record::Speech(SpeechRecord {
        text: text.into(),
        queue: false,
    }))
}

#[test]
fn speech_text_escapes_and_record_codes_that_stand_alone() {
    assert_eq!(
        parse_line(r#"$ "say \"hi\" and \\ back""#),
        vec![speech(r#"say "hi" and \ back"#)]
    );
    assert_eq!(parse_line("$ I owe you $5"), vec![speech("I owe you $5")]);
    assert_eq!(parse_line("$ room #5"), vec![speech("room #5")]);
    let two = parse_line("$ hello # 3 1 100 500");
    assert_eq!(two[0], speech("hello"));
    assert!(
        matches!(two[1], Ok(Record::Motor(MotorRecord { .. }))),
        "{two:?}"
    );
    assert_eq!(parse_line("$ one $ two").len(), 2);
    // The paper's generic form: the text stands as ABS-POS.
    assert_eq!(parse_line(r#"$ 0 0 "Hello" 0"#), vec![speech("Hello")]);
    assert_eq!(parse_line(r#"$ 0 0 "Hello" 0 # 3 1 0 0"#).len(), 2);
}

#[test]
fn an_exec_time_over_an_hour_is_refused() {
    let e = parse_line("# 3 1 50 99999999999999999999")
        .remove(0)
        .expect_err("too long");
    assert!(e.message.contains("more than an hour"), "{e}");
    assert!(parse_line("# 3 1 50 3600000")[0].is_ok());
}

/// Each family prints its records so that the parser reads them back as
/// the same records.
#[test]
fn every_kind_of_record_prints_as_it_parses() {
    let lines = [
        "# Brl 48.67 500",
        "# Elu 0 500 in-out",
        "# Hh -12.5 0 spring",
        "@ happy 80 400",
        "@ 1+2+R5C 100 300 in",
        "$ \"Hello, \\\"you\\\" \\\\ there\"",
        "$+ \"and then\"",
        "? state",
        "? motors",
        "? stats",
        "? expressions",
        "? frame",
        "? frame 640x480",
        "! ack on",
        "! watch off",
        "! notify on",
        "! idle off",
        "! idle 35.5",
        "! viewer 10 -5",
        "! viewer off",
        "! console",
    ];
    for line in lines {
        let parsed = parse_line(line);
        let [Ok(record)] = parsed.as_slice() else {
            panic!("{line}: {parsed:?}");
        };
        let printed = record.to_string();
        assert_eq!(parse_line(&printed), parsed, "{line} printed as {printed}");
    }
    // The paper's numeric form prints by motor code.
    let printed: Vec<String> = parse_line("# 3 1 100 500")
        .iter()
        .flatten()
        .map(Record::to_string)
        .collect();
    assert_eq!(printed, ["# Brl 100 500"]);
}

/// The rule every refusal follows (the README's protocol section says
/// it): `ERR col N:`, what is wrong, then after `; ` what is allowed. Every
/// error the parser can give, from bad input of every record kind.
#[test]
fn every_error_says_what_is_wrong_and_what_is_allowed() {
    let bad = [
        "# 23 1 100 500",
        "# 11 1 100 500",
        "# 3 0 100 500",
        "# 3 2 100 500",
        "# 3 x 100 500",
        "# 3.5 1 100 500",
        "# 3 1 high 500",
        "# 3 1 inf 500",
        "# 3 1 100",
        "# 3",
        "#",
        "# Brl",
        "# Brl 50",
        "# 3 1 100 500 9",
        "# 3 1 100 500 bounce",
        "# 3 1 100 500 in x",
        "# 3 1 100 -5",
        "# 3 1 100 9999999",
        "# 3 1 100 soon",
        "# Xyz 1 500",
        "@ happy 80",
        "@",
        "@ happy",
        "@ happy 180 400",
        "@ happy x 400",
        "@ 1+x 100 300",
        "@ 12F 100 300",
        "@ happy 80 400 in x",
        "@ happy 80 400 bounce",
        "@ happy 80 -1",
        "$",
        "$ \"\"",
        "$ \"unterminated",
        "$+",
        "? foo",
        "?",
        "? state now",
        "? frame 0x10",
        "? frame big",
        "! ack maybe",
        "! ack",
        "! watch on off",
        "! notify 1",
        "! idle 150",
        "! idle x",
        "! viewer 100 0",
        "! viewer x 0",
        "! viewer 10",
        "! console now",
        "! volume 3",
        "!",
        "hello",
        "3 1 100 500",
        "# 3 1 100 500 junk # 3 1 0 0",
    ];
    for line in bad {
        let errors: Vec<RecordError> = parse_line(line)
            .into_iter()
            .filter_map(Result::err)
            .collect();
        assert!(!errors.is_empty(), "{line:?} is refused");
        for e in errors {
            let len = line.chars().count();
            assert!(
                e.col >= 1 && e.col <= len + 1,
                "{line:?}: col {} of {len}",
                e.col
            );
            let (wrong, allowed) = e.message.split_once("; ").unwrap_or_else(|| {
                panic!(
                    "{line:?}: {:?} has no \"; \" before what is allowed",
                    e.message
                )
            });
            assert!(wrong.len() > 5 && allowed.len() > 10, "{line:?}: {e}");
            let reply = Reply::refused(&e).to_string();
            assert!(
                reply.starts_with(&format!("ERR col {}: ", e.col)),
                "{reply}"
            );
        }
    }
}

/// CSS's easing names are read as ours (and printed as ours).
#[test]
fn css_easing_names_are_aliases() {
    for (css, ours) in [
        ("ease-in", "in"),
        ("ease-out", "out"),
        ("ease-in-out", "in-out"),
    ] {
        let printed: Vec<String> = parse_line(&format!("# Brl 50 100 {css}"))
            .into_iter()
            .map(|r| r.map(|r| r.to_string()).unwrap_or_else(|e| e.to_string()))
            .collect();
        assert_eq!(printed, [format!("# Brl 50 100 {ours}")]);
    }
}

#[test]
fn the_nose_and_ears_are_addressed_by_number_and_code() {
    for (line, motor) in [
        ("# 18 1 100 500", Motor::Nt),
        ("# 19 0 10 0", Motor::Nrh),
        ("# 22 1 0 0", Motor::Ealv),
        ("# Earh 40 200", Motor::Earh),
    ] {
        match parse_line(line).as_slice() {
            [Ok(Record::Motor(m))] => assert_eq!(m.motor, motor, "{line}"),
            other => panic!("{line}: {other:?}"),
        }
    }
    // 18 has no horizontal motor: the tip only moves up and down.
    assert!(parse_line("# 18 0 10 0")[0].is_err());
}
