use super::*;
use crate::protocol::bml::{Change, Sequencing};

fn doc(body: &str) -> Document {
    parse(&format!("<bml xmlns=\"{NS}\" id=\"b1\">{body}</bml>"))
}

fn kinds(d: &Document) -> Vec<(String, W)> {
    d.warnings.iter().map(|w| (w.id.clone(), w.kind)).collect()
}

#[test]
fn every_core_behaviour_reads_with_its_syncs() {
    let d = doc(r#"
      <faceLexeme id="f" lexeme="RAISE_BROWS" start="0.5" end="2" amount="1"/>
      <face id="f2" lexeme="OPEN_MOUTH"/>
      <faceFacs xmlns="http://www.bml-initiative.org/bml/coreextensions-1.0" id="f3" au="12" side="LEFT"/>
      <faceShift id="fs" lexeme="RAISE_MOUTH_CORNERS" amount="0.3"/>
      <gaze id="g" target="viewer" influence="NECK" offsetAngle="10" offsetDirection="UP" relax="s:end"/>
      <gazeShift id="gs" target="camera"/>
      <head id="h" lexeme="SHAKE" repetition="3" stroke="s:w2+0.1"/>
      <headDirectionShift id="hd" target="viewer"/>
      <speech id="s"><text>one two <sync id="w2"/>three</text></speech>
      <wait id="w" start="1" end="b0:x:end-0.5"/>"#);
    assert_eq!(d.warnings, vec![]);
    let b = d.block.expect("a block");
    assert_eq!(b.behaviours.len(), 10);
    let f = &b.behaviours[0];
    assert_eq!(
        f.what,
        What::Face {
            parts: vec![FacePart::Lexeme(Lexeme::RaiseBrows)],
            amount: 1.0
        }
    );
    assert_eq!(f.syncs[0], ("start".into(), TimeRef::At(0.5)));
    assert_eq!(
        b.behaviours[2].what,
        What::Face {
            parts: vec![FacePart::Facs {
                unit: 12,
                side: Side::Left
            }],
            amount: 0.5
        }
    );
    let What::Gaze(g) = &b.behaviours[4].what else {
        panic!("a gaze")
    };
    assert!(g.with_head);
    assert_eq!(g.offset, (0.0, 10.0));
    let What::Speech { text, marks, clip } = &b.behaviours[8].what else {
        panic!("a speech")
    };
    assert_eq!(clip, &None);
    assert_eq!(text, "one two three");
    assert_eq!(marks, &vec![("w2".to_string(), "one two".to_string())]);
    assert_eq!(
        b.behaviours[6].syncs[0].1,
        TimeRef::Sync {
            block: None,
            behaviour: "s".into(),
            sync: "w2".into(),
            offset: 0.1
        }
    );
    assert_eq!(
        b.behaviours[9].syncs[1].1.to_string(),
        "b0:x:end-0.5",
        "a reference across blocks"
    );
}

#[test]
fn what_a_face_cannot_do_is_a_warning_and_the_rest_stays() {
    let d = doc(
        r#"<gesture id="g1" lexeme="BEAT"/><pointing id="p" target="x"/>
        <x:dance xmlns:x="urn:x" id="d"/><wave id="w"/>
        <head id="h" lexeme="NOD" x:speed="2" xmlns:x="urn:x" style="big"/>"#,
    );
    assert_eq!(
        kinds(&d),
        vec![
            ("b1:g1".into(), W::BehaviorTypeNotSupported),
            ("b1:p".into(), W::BehaviorTypeNotSupported),
            ("b1:d".into(), W::CustomBehaviourNotSupported),
            ("b1:w".into(), W::BehaviorTypeNotSupported),
            ("b1:h".into(), W::CustomAttributeNotSupported),
            ("b1:h".into(), W::CustomAttributeNotSupported),
        ]
    );
    assert!(d.warnings[0].text.contains("gesture"));
    assert_eq!(d.block.expect("runs").behaviours.len(), 1);
}

#[test]
fn bad_documents_say_what_is_wrong() {
    let d = parse("<bml id=\"b\"><wait id=\"w\"></bml>");
    assert_eq!(kinds(&d), vec![("".into(), W::ParsingFailure)]);
    assert!(
        d.warnings[0].text.contains("not well-formed"),
        "{:?}",
        d.warnings
    );
    assert!(d.block.is_none());
    let d = parse(&format!("<bml xmlns=\"{NS}\"><wait id=\"w\"/></bml>"));
    assert!(d.block.is_none() && d.warnings[0].text.contains("needs an id"));
    let d = parse("<speech id=\"s\"/>");
    assert!(d.block.is_none() && d.warnings[0].text.contains("root"));
    let d = doc(
        r#"<wait id="w"/><wait id="w"/><wait/><head id="h" lexeme="BOW"/>
        <faceLexeme id="f" lexeme="SMIRK"/><wait id="t" start="soon"/><wait id="u" start="1e9"/>
        <gaze id="g"/><faceLexeme id="a" lexeme="RAISE_BROWS" amount="7"/>"#,
    );
    let got = kinds(&d);
    assert_eq!(got[0], ("b1:w".into(), W::ParsingFailure));
    assert_eq!(got[1], ("b1:".into(), W::ParsingFailure));
    for (id, kind) in [
        ("b1:h", W::CannotCreateBehavior),
        ("b1:f", W::CannotCreateBehavior),
    ] {
        assert!(got.contains(&(id.into(), kind)), "{id}: {got:?}");
    }
    for id in ["b1:t", "b1:u"] {
        assert!(
            got.contains(&(id.into(), W::ParsingFailure)),
            "{id}: {got:?}"
        );
    }
    assert!(got.contains(&("b1:g".into(), W::CannotCreateBehavior)));
    assert!(got.contains(&("b1:a".into(), W::CannotCreateBehavior)));
    assert_eq!(d.block.expect("the good part runs").behaviours.len(), 1);
}

#[test]
fn a_required_behaviour_that_cannot_be_takes_its_block() {
    let d = doc(r#"<required><gesture id="g" lexeme="BEAT"/></required><wait id="w"/>"#);
    assert!(d.block.is_none());
    assert_eq!(
        kinds(&d),
        vec![
            ("b1:g".into(), W::BehaviorTypeNotSupported),
            ("b1".into(), W::ImpossibleToSchedule)
        ]
    );
    let d = doc(r#"<required><wait id="w"/></required>"#);
    assert!(d.block.expect("runs").behaviours[0].required);
}

#[test]
fn constraints_and_compositions_read() {
    let d = parse(&format!(
        r#"<bml xmlns="{NS}" id="b2" composition="APPEND" characterId="kit">
        <wait id="a"/><wait id="b"/>
        <constraint id="c1">
          <synchronize><sync ref="a:end"/><sync ref="b:start+0.2"/></synchronize>
          <before ref="a:end"><sync ref="b:end"/></before>
          <after ref="b1:x:end"><sync ref="a:start"/></after>
          <around ref="a:end"/>
        </constraint></bml>"#
    ));
    let b = d.block.clone().expect("a block");
    assert_eq!(b.composition, Composition::Append);
    assert_eq!(b.character.as_deref(), Some("kit"));
    assert_eq!(b.constraints.len(), 3);
    assert!(
        matches!(&b.constraints[0], Constraint::Synchronize { points, .. } if points.len() == 2)
    );
    assert!(
        matches!(&b.constraints[2], Constraint::After { reference: TimeRef::Sync { block: Some(o), .. }, .. } if o == "b1")
    );
    assert_eq!(kinds(&d), vec![("b2:c1".into(), W::ParsingFailure)]);
    let d = parse(&format!(
        "<bml xmlns=\"{NS}\" id=\"b\" composition=\"MIX\"/>"
    ));
    assert_eq!(
        d.block.clone().expect("merges").composition,
        Composition::Merge
    );
    assert_eq!(kinds(&d), vec![("b".into(), W::ParsingFailure)]);
}

#[test]
fn time_references_read_and_refuse() {
    assert_eq!(time_ref(" 1.5 "), Ok(TimeRef::At(1.5)));
    let t = time_ref("s1:w2-0.25").expect("a reference");
    assert_eq!(t.to_string(), "s1:w2-0.25");
    assert!(time_ref("-1").is_err());
    assert!(time_ref("NaN").is_err());
    assert!(time_ref("s1").is_err());
    assert!(time_ref("a:b:c:d").is_err());
    assert!(time_ref("s1:w2+abc").is_err());
}

#[test]
fn asap_sequencing_attributes_and_behaviours_read() {
    let d = parse(&format!(
        r#"<bml xmlns="{NS}" xmlns:bmla="{BMLA}" xmlns:bmlt="{BMLT}" id="b2" composition="APPEND-AFTER( b0, b1 )"
             bmla:chunkAfter="c" bmla:prependBefore="p1,p2" bmla:chunkBefore="q" bmla:onStart="o"
             bmla:interrupt="i1, i2" bmla:preplan="true">
             <bmla:interrupt id="i" target="b0" include="s,g"/>
             <bmla:activate id="a" target="o" start="1"/>
             <bmla:parametervaluechange id="p" target="b0:h" paramId="amount" start="0.5" end="1">
               <bmla:trajectory type="linear" initialValue="1" targetValue="0.25"/>
             </bmla:parametervaluechange>
             <bmla:parametervaluechange id="t" target="b0:g" paramId="target">
               <bmla:trajectory type="linear" targetValue="door"/>
             </bmla:parametervaluechange>
             <speech id="s" bmlt:audiofile="hello"><text>hello</text></speech>
           </bml>"#
    ));
    assert_eq!(d.warnings, vec![], "every attribute is taken");
    let b = d.block.expect("a block");
    assert_eq!(b.composition, Composition::Merge);
    let ids = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    assert_eq!(
        b.sequencing,
        Sequencing {
            append_after: ids(&["b0", "b1"]),
            chunk_after: ids(&["c"]),
            prepend_before: ids(&["p1", "p2"]),
            chunk_before: ids(&["q"]),
            on_start: ids(&["o"]),
            interrupt: ids(&["i1", "i2"]),
            preplan: true,
        }
    );
    assert_eq!(
        b.behaviours[0].what,
        What::Interrupt {
            target: "b0".into(),
            include: ids(&["s", "g"]),
            exclude: vec![]
        }
    );
    assert_eq!(b.behaviours[1].what, What::Activate { target: "o".into() });
    assert_eq!(
        b.behaviours[1].syncs,
        vec![("start".into(), TimeRef::At(1.0))]
    );
    assert_eq!(
        b.behaviours[2].what,
        What::Change {
            block: "b0".into(),
            behaviour: "h".into(),
            to: Change::Amount {
                initial: Some(1.0),
                value: 0.25
            }
        }
    );
    assert_eq!(
        b.behaviours[3].what,
        What::Change {
            block: "b0".into(),
            behaviour: "g".into(),
            to: Change::Target("door".into())
        }
    );
}

#[test]
fn asap_extensions_written_wrong_say_what_is_allowed() {
    let d = parse(&format!(
        r#"<bml xmlns="{NS}" xmlns:bmla="{BMLA}" id="b3" composition="APPEND-AFTER()">
             <bmla:parametervaluechange id="p" target="b0:s" paramId="volume">
               <bmla:trajectory type="linear" targetValue="0.5"/></bmla:parametervaluechange>
             <bmla:parametervaluechange id="q" target="nocolon" paramId="amount">
               <bmla:trajectory targetValue="0.5"/></bmla:parametervaluechange>
             <bmla:interrupt id="i"/>
           </bml>"#
    ));
    let texts: Vec<String> = d
        .warnings
        .iter()
        .map(|w| format!("{}: {}", w.id, w.text))
        .collect();
    assert_eq!(texts.len(), 4, "{texts:#?}");
    assert!(
        texts[0].starts_with("b3: composition") && texts[0].contains("APPEND-AFTER(bml1,bml2)")
    );
    assert!(texts[1].starts_with("b3:p:") && texts[1].contains("amount (face, head)"));
    assert!(texts[2].starts_with("b3:q:") && texts[2].contains("block:behaviour"));
    assert!(texts[3].starts_with("b3:i:") && texts[3].contains("needs a target"));
    assert_eq!(d.block.expect("the rest runs").behaviours.len(), 0);
}
