//! Files. A `.face` file is the design in the `.tfo` schema followed by an
//! `[editor]` table with what only the Editor keeps (documented in
//! `faces/README.md`); a `.tfo` opens too. Writes are atomic: a temporary
//! file beside the target, then a rename, so a crash never leaves half a
//! face.

use std::path::Path;

use glam::Vec2;
use serde::{Deserialize, Serialize};

use super::doc::{Doc, Sketch};
use crate::face::curve::{Curve, Knot};
use crate::face::{Color, tfo};

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEditor {
    #[serde(skip_serializing_if = "Option::is_none")]
    last_color: Option<String>,
    #[serde(default = "yes")]
    mirror_pupils: bool,
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    symmetric: bool,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    mirrors: Vec<[String; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    sketch: Option<RawSketch>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    curves: Vec<RawCurve>,
}

/// A curved polygon: which one (`free:2`, by kind and index), its points
/// with their handles (`[x, y, before_x, before_y, after_x, after_y]`,
/// handles relative to the point) and which points are smooth.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCurve {
    polygon: String,
    knots: Vec<[f32; 6]>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    smooth: Vec<usize>,
}

fn yes() -> bool {
    true
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSketch {
    path: String,
    x: f32,
    y: f32,
    scale: f32,
    opacity: f32,
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    under: bool,
}

#[derive(Serialize)]
struct Wrapper<'a> {
    editor: &'a RawEditor,
}

/// Why a file could not be opened or written.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    #[error(transparent)]
    Face(#[from] tfo::TfoError),
    #[error("{file}:{line}:1: [editor]: {message}")]
    Editor {
        file: String,
        line: usize,
        message: String,
    },
    #[error("{file}: the face is not valid: {message}")]
    Invalid { file: String, message: String },
    #[error(transparent)]
    Write(#[from] crate::files::WriteError),
}

/// Reads a `.face` or `.tfo` file's text; `file` names it in errors.
pub fn parse(text: &str, file: &str) -> Result<Doc, FileError> {
    let (design, editor) = tfo::parse_face_file(text, file)?;
    let mut doc = Doc::new(design);
    if let Some(table) = editor {
        let line = text[..text.find("[editor").unwrap_or(0)]
            .matches('\n')
            .count()
            + 1;
        let bad = |message: String| FileError::Editor {
            file: file.into(),
            line,
            message,
        };
        let raw: RawEditor = toml::Value::Table(table)
            .try_into()
            .map_err(|e| bad(e.to_string()))?;
        doc.last_color = match raw.last_color {
            Some(c) => Some(
                Color::parse(&c).ok_or_else(|| bad(format!("last_color {c:?} is not a colour")))?,
            ),
            None => None,
        };
        doc.mirror_pupils = raw.mirror_pupils;
        doc.symmetric = raw.symmetric;
        doc.mirrors = raw.mirrors.into_iter().map(|[a, b]| (a, b)).collect();
        doc.sketch = raw.sketch.map(|s| Sketch {
            path: s.path,
            offset: Vec2::new(s.x, s.y),
            scale: s.scale,
            opacity: s.opacity,
            under: s.under,
        });
        for c in raw.curves {
            let knots = c.knots.iter().enumerate().map(|(i, k)| Knot {
                at: Vec2::new(k[0], k[1]),
                before: Vec2::new(k[2], k[3]),
                after: Vec2::new(k[4], k[5]),
                smooth: c.smooth.contains(&i),
            });
            let curve = Curve {
                knots: knots.collect(),
            };
            if curve.knots.len() < 3 || curve.knots.iter().any(|k| !k.at.is_finite()) {
                return Err(bad(format!(
                    "the curve of {:?} needs at least 3 points of finite numbers",
                    c.polygon
                )));
            }
            let t = super::target::find(&doc, &c.polygon)
                .map_err(|e| bad(format!("a curve's polygon: {e}")))?;
            let p = super::target::polygon_mut(&mut doc, t).ok_or_else(|| {
                bad(format!(
                    "{:?} cannot be curved (a pupil or a point-attached polygon)",
                    c.polygon
                ))
            })?;
            p.curve = Some(curve);
        }
        doc.design.flatten_curves();
    }
    doc.validate().map_err(|message| FileError::Invalid {
        file: file.into(),
        message,
    })?;
    Ok(doc)
}

/// Opens a `.face` or `.tfo` file.
pub fn load(path: &Path) -> Result<Doc, FileError> {
    parse(&tfo::read_text(path)?, &path.display().to_string())
}

/// The `.face` text: everything needed to go on editing.
pub fn save_face(doc: &Doc) -> String {
    let raw = RawEditor {
        last_color: doc
            .last_color
            .map(|c| c.to_hex().trim_start_matches('#').to_string()),
        mirror_pupils: doc.mirror_pupils,
        symmetric: doc.symmetric,
        mirrors: doc
            .mirrors
            .iter()
            .map(|(a, b)| [a.clone(), b.clone()])
            .collect(),
        sketch: doc.sketch.as_ref().map(|s| RawSketch {
            path: s.path.clone(),
            x: s.offset.x,
            y: s.offset.y,
            scale: s.scale,
            opacity: s.opacity,
            under: s.under,
        }),
        curves: curves(doc),
    };
    // Plain strings, numbers and arrays always serialize.
    let editor = toml::to_string(&Wrapper { editor: &raw }).unwrap_or_default();
    format!(
        "{}\n# The Editor's own settings (toonface edit); not part of a .tfo.\n{editor}",
        tfo::save(&doc.design)
    )
}

/// Every curved polygon, by kind and index.
fn curves(doc: &Doc) -> Vec<RawCurve> {
    super::target::drawing_order(doc)
        .into_iter()
        .filter_map(|(t, _)| {
            let knots = super::apply::knots(doc, t)?;
            Some(RawCurve {
                polygon: t.reference(),
                knots: knots
                    .iter()
                    .map(|k| [k.at.x, k.at.y, k.before.x, k.before.y, k.after.x, k.after.y])
                    .collect(),
                smooth: (0..knots.len()).filter(|i| knots[*i].smooth).collect(),
            })
        })
        .collect()
}

/// The `.tfo` text the Animator reads.
pub fn export_tfo(doc: &Doc) -> String {
    tfo::save(&doc.design)
}

pub use crate::files::write_atomic;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::editor::action::Action;
    use crate::editor::apply::apply;

    #[test]
    fn a_face_file_round_trips_with_the_editor_settings() {
        let mut doc = Doc::default_face();
        for line in [
            "sketch \"ref drawing.png\"",
            "move-sketch 10,-5",
            "set-color face ffeedd",
            "mirror-pupils off",
            "symmetry on",
            "set-knot cheek all smooth",
            "set-knot face all smooth",
        ] {
            apply(&mut doc, &Action::parse(line).expect("parses")).expect(line);
        }
        let text = save_face(&doc);
        assert!(
            text.contains("[editor]") && text.contains("[editor.sketch]"),
            "{text}"
        );
        assert!(
            text.contains("[[editor.curves]]") && text.contains("polygon = \"face\""),
            "{text}"
        );
        assert_eq!(parse(&text, "a.face").expect("reads back"), doc);
        // The export is a plain .tfo that the Animator reads as the design.
        let tfo_text = export_tfo(&doc);
        assert!(!tfo_text.contains("[editor"));
        // It has the curves flattened: the same polygons, no curves.
        let mut flat = doc.design.clone();
        flat.face.curve = None;
        flat.free.iter_mut().for_each(|p| p.curve = None);
        assert_eq!(tfo::parse_design(&tfo_text, "a.tfo").expect("valid"), flat);
        // ... and a .tfo with an [editor] table is refused, with its place.
        let e = tfo::parse_design(&text, "a.tfo")
            .expect_err("not a .tfo")
            .to_string();
        assert!(
            e.contains("a.tfo:") && e.contains("belongs in the Editor's .face files"),
            "{e}"
        );
    }

    #[test]
    fn a_bad_editor_table_names_its_line() {
        let text = format!(
            "{}\n[editor]\nfavourite = 3\n",
            tfo::save(&Doc::default_face().design)
        );
        let e = parse(&text, "b.face")
            .expect_err("unknown field")
            .to_string();
        assert!(
            e.starts_with("b.face:") && e.contains("[editor]") && e.contains("favourite"),
            "{e}"
        );
    }
}
