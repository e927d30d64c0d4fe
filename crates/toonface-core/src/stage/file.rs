//! Scene files (`run --stage SCENE.toml`): the faces of a stage, each with
//! its file, its place and its voice. Errors are `FILE:LINE:COL: message`.
//!
//! ```toml
//! [[face]]
//! name = "kit"                    # optional: the face file's own name
//! file = "../faces/kit.tfo"       # relative to the scene file; "default" is the embedded face
//! place = [0.0, 0.0, 0.5, 1.0]    # optional: x, y, width, height as fractions of the frame
//! voice = "en-us"                 # optional: its espeak-ng voice
//! rate = 200                      # optional: words a minute
//! pitch = 70                      # optional: espeak-ng's pitch, 0 to 100 (50: the voice's own)
//! dectalk = "/dev/ttyUSB1"        # optional: its own DECtalk (PATH[@BAUD])
//! attend = "auto"                 # optional: auto, off or another face's name
//! ```
//!
//! Faces are drawn in the order listed; they may not overlap.

use serde::Deserialize;
use toml::Spanned;

use super::layout::{Place, side_by_side};
use crate::face::tfo::diagnostic;
use crate::protocol::setting::Attend;
use crate::speech::Voice;

/// One face of a scene file, as read.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    pub name: Option<String>,
    /// As written (the caller resolves it against the scene's folder).
    pub file: String,
    /// Where the file is named: `FILE:LINE:COL` of its value, for the
    /// errors of loading it.
    pub file_at: String,
    pub place: Place,
    pub voice: Voice,
    pub attend: Attend,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScene {
    face: Vec<Spanned<RawFace>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFace {
    name: Option<Spanned<String>>,
    file: Spanned<String>,
    place: Option<Spanned<[f32; 4]>>,
    voice: Option<String>,
    rate: Option<Spanned<u32>>,
    pitch: Option<Spanned<u32>>,
    dectalk: Option<String>,
    attend: Option<Spanned<String>>,
}

/// A problem at a byte offset, as `FILE:LINE:COL: message`.
type At<'a> = &'a dyn Fn(usize, String) -> String;

/// Reads a scene file's text (`file` names it in errors): its faces, or
/// every problem found, each `FILE:LINE:COL: message`.
pub fn parse(text: &str, file: &str) -> Result<Vec<Entry>, Vec<String>> {
    let at = |offset: usize, message: String| {
        let d = diagnostic(text, offset, message);
        format!("{file}:{}:{}: {}", d.line, d.col, d.message)
    };
    let place_of = |offset: usize| {
        let d = diagnostic(text, offset, String::new());
        format!("{file}:{}:{}", d.line, d.col)
    };
    let raw: RawScene = toml::from_str(text).map_err(|e| {
        let offset = e.span().map_or(0, |s| s.start);
        vec![at(offset, e.message().trim().to_string())]
    })?;
    if raw.face.is_empty() {
        return Err(vec![at(0, "a scene needs at least one [[face]]".into())]);
    }
    let auto = side_by_side(raw.face.len());
    let mut problems = Vec::new();
    let mut out: Vec<Entry> = Vec::new();
    for (k, f) in raw.face.iter().enumerate() {
        let start = f.span().start;
        let f = f.get_ref();
        let place = place(f, auto[k], &at, &mut problems);
        let attend = match f.attend.as_ref().map(|a| a.get_ref().as_str()) {
            None | Some("auto") => Attend::Auto,
            Some("off") => Attend::Off,
            Some(name) => Attend::Face(name.to_string()),
        };
        if let Some(prev) = out.iter().position(|e| e.place.overlaps(place)) {
            let span = f.place.as_ref().map_or(start, |p| p.span().start);
            let why = format!(
                "this face's place overlaps face {}'s; faces may not overlap",
                prev + 1
            );
            problems.push(at(span, why));
        }
        let voice = Voice {
            name: f.voice.clone(),
            rate_wpm: f.rate.as_ref().map(|r| *r.get_ref()),
            pitch: f.pitch.as_ref().map(|p| *p.get_ref()),
            dectalk: f.dectalk.clone(),
        };
        for (setting, why) in voice.problems() {
            let span = match setting {
                "rate" => f.rate.as_ref().map(|r| r.span().start),
                _ => f.pitch.as_ref().map(|p| p.span().start),
            };
            problems.push(at(span.unwrap_or(start), why));
        }
        out.push(Entry {
            name: f.name.as_ref().map(|n| n.get_ref().clone()),
            file: f.file.get_ref().clone(),
            file_at: place_of(f.file.span().start),
            place,
            voice,
            attend,
        });
    }
    check_names(&raw, &out, &at, &mut problems);
    if problems.is_empty() {
        Ok(out)
    } else {
        Err(problems)
    }
}

/// A face's place: as given (within the frame), or its cell of the row.
fn place(f: &RawFace, auto: Place, at: At, problems: &mut Vec<String>) -> Place {
    let Some(p) = &f.place else { return auto };
    let [x, y, width, height] = *p.get_ref();
    let inside = |a: f32, len: f32| (0.0..1.0).contains(&a) && len > 0.0 && a + len <= 1.0 + 1e-6;
    if !(inside(x, width) && inside(y, height)) {
        let why = "place is x, y, width, height as fractions of the frame: each from 0 to 1, with x + width and y + height at most 1";
        problems.push(at(p.span().start, why.into()));
    }
    Place {
        x,
        y,
        width,
        height,
    }
}

/// Names once each, and `attend` naming a face of the scene.
fn check_names(raw: &RawScene, out: &[Entry], at: At, problems: &mut Vec<String>) {
    for (k, f) in raw.face.iter().enumerate() {
        let f = f.get_ref();
        if let Some(n) = &f.name
            && out[..k]
                .iter()
                .any(|e| e.name.as_deref() == Some(n.get_ref()))
        {
            let why = format!(
                "two faces are named {:?}; every face on a stage needs a name of its own",
                n.get_ref()
            );
            problems.push(at(n.span().start, why));
        }
        if let Some(a) = &f.attend {
            let name = a.get_ref();
            let known = ["auto", "off"].contains(&name.as_str())
                || out.iter().any(|e| e.name.as_deref() == Some(name));
            if !known {
                let why = format!(
                    "attend {name:?}: expected auto, off or the name of another face of the scene"
                );
                problems.push(at(a.span().start, why));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scene_reads_and_its_errors_name_the_place() {
        let ok = "[[face]]\nname = \"a\"\nfile = \"kit.tfo\"\nvoice = \"en-us\"\nrate = 200\ndectalk = \"/dev/ttyS1\"\n\n[[face]]\nfile = \"default\"\nattend = \"a\"\n";
        let e = parse(ok, "s.toml").expect("reads");
        assert_eq!(e.len(), 2);
        assert_eq!(e[1].place, side_by_side(2)[1]);
        assert_eq!(e[1].attend, Attend::Face("a".into()));
        assert_eq!(e[1].file_at, "s.toml:9:8");
        assert_eq!(
            (e[0].voice.rate_wpm, e[0].voice.dectalk.as_deref()),
            (Some(200), Some("/dev/ttyS1"))
        );
        let p = parse("[[face]]\nfile = \"k\"\nrate = 9\n", "s.toml").expect_err("slow");
        assert!(p[0].starts_with("s.toml:3:8: rate 9"), "{p:?}");
        let bad = "[[face]]\nname = \"a\"\nfile = \"x\"\nplace = [0.0, 0.0, 1.5, 1.0]\n\n[[face]]\nname = \"a\"\nfile = \"y\"\nplace = [0.5, 0.0, 0.5, 1.0]\nattend = \"zed\"\n";
        let p = parse(bad, "s.toml").expect_err("bad");
        assert!(p[0].starts_with("s.toml:4:9: place is"), "{p:?}");
        assert!(
            p.iter()
                .any(|m| m.starts_with("s.toml:9:9:") && m.contains("overlaps face 1's")),
            "{p:?}"
        );
        assert!(
            p.iter()
                .any(|m| m.starts_with("s.toml:7:8: two faces are named")),
            "{p:?}"
        );
        assert!(
            p.iter()
                .any(|m| m.starts_with("s.toml:10:10: attend \"zed\"")),
            "{p:?}"
        );
        let p = parse("[[face]]\nfile = 3\n", "s.toml").expect_err("bad");
        assert!(p[0].starts_with("s.toml:2:8:"), "{p:?}");
        let p = parse("[[face]]\nfile = \"k\"\ncolour = 1\n", "s.toml").expect_err("bad");
        assert!(
            p[0].starts_with("s.toml:3:1:") && p[0].contains("colour"),
            "{p:?}"
        );
    }
}
