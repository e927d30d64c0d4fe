//! Saving: the design as `.tfo` text, in the schema [`super::parse`] reads.

use std::fmt::Write as _;

use glam::Vec2;

use super::FORMAT;
use crate::face::facs::Facs;
use crate::face::{
    Color, ControlPoint, Design, FeatureStyle, Follow, Lines, PupilShape, Sway, Unit,
};

/// The design as `.tfo` text.
pub fn save(d: &Design) -> String {
    let mut out = String::new();
    let o = &mut out;
    let _ = writeln!(
        o,
        "# ToonFace Object (.tfo), format {FORMAT}; see faces/README.md."
    );
    let _ = writeln!(o, "format = {FORMAT}");
    let _ = writeln!(o, "name = {}", quote(&d.name));
    let _ = writeln!(o, "canvas = {}", xy(d.canvas));
    let _ = writeln!(o, "camera = {}", num(d.camera));
    points(o, d);
    motors(o, d);
    styles(o, d);
    let _ = writeln!(o, "\n[face]");
    polygon_fields(o, &d.face.name, d.face.color);
    vertices(o, "vertices", &d.face.vertices);
    holes_and_pupils(o, d);
    polygons(o, d);
    facs(o, d);
    if !d.visemes.is_empty() {
        let _ = writeln!(o, "\n# Mouth shapes of speech: offsets from rest, percent.");
        let _ = writeln!(o, "[visemes]");
        for (letter, offsets) in &d.visemes {
            let offsets: Vec<String> = offsets
                .iter()
                .map(|(m, v)| format!("{m} = {}", num(*v)))
                .collect();
            let _ = writeln!(o, "{letter} = {{ {} }}", offsets.join(", "));
        }
    }
    out
}

/// The `[mouth]`, `[eye_right]`... tables of the features that set any.
fn styles(o: &mut String, d: &Design) {
    for f in d.feature_list() {
        let style = d.style(f);
        if style == FeatureStyle::default() {
            continue;
        }
        let _ = writeln!(o, "\n[{}]", f.name());
        if style.lines != Lines::Straight {
            let _ = writeln!(o, "lines = {}", quote(style.lines.name()));
        }
        if let Some(c) = style.line_color {
            let _ = writeln!(o, "line_color = {}", quote(&c.to_hex()));
        }
        if let Some(w) = style.line_width {
            let _ = writeln!(o, "line_width = {}", num(w));
        }
    }
}

/// The action units and expressions that differ from the scheme's.
fn facs(o: &mut String, d: &Design) {
    let scheme = Facs::scheme_for(d.parts);
    let units: Vec<_> = d
        .facs
        .units
        .values()
        .filter(|u| scheme.units.get(&u.number) != Some(*u))
        .collect();
    if !units.is_empty() {
        let _ = writeln!(
            o,
            "\n# Action units that replace the scheme's: offsets at full intensity."
        );
        let _ = writeln!(o, "[facs]");
        for u in units {
            let offsets: Vec<String> = u
                .offsets
                .iter()
                .map(|(m, v)| format!("{m} = {}", num(*v)))
                .collect();
            let _ = writeln!(o, "{} = {{ {} }}", u.number, offsets.join(", "));
        }
    }
    let expressions: Vec<_> = d
        .facs
        .expressions
        .iter()
        .filter(|(name, c)| scheme.expressions.get(*name) != Some(*c))
        .collect();
    if !expressions.is_empty() {
        let _ = writeln!(o, "\n[expressions]");
        for (name, c) in expressions {
            let _ = writeln!(o, "{name} = {}", quote(&c.to_string()));
        }
    }
}

fn points(o: &mut String, d: &Design) {
    let _ = writeln!(
        o,
        "\n# Rest positions, face units: origin at the canvas centre, x right, y up."
    );
    let _ = writeln!(o, "[points]");
    for p in ControlPoint::ALL.into_iter().filter(|p| d.has_point(*p)) {
        let _ = writeln!(o, "{} = {}", p.code(), xy(d.point(p)));
    }
}

fn motors(o: &mut String, d: &Design) {
    let _ = writeln!(
        o,
        "\n# Percent motors: min and max are positions on the motor's axis."
    );
    let _ = writeln!(
        o,
        "# Degree motors (pupils, head): min, max and rest in degrees."
    );
    let _ = writeln!(o, "[motors]");
    for m in d.motor_list() {
        let l = d.limits(m);
        let (code, min, max) = (m.code(), num(l.min), num(l.max));
        let _ = match m.unit() {
            Unit::Percent => writeln!(o, "{code} = {{ min = {min}, max = {max} }}"),
            Unit::Degrees => {
                let rest = num(l.rest);
                writeln!(o, "{code} = {{ min = {min}, max = {max}, rest = {rest} }}")
            }
        };
    }
}

fn holes_and_pupils(o: &mut String, d: &Design) {
    for h in &d.holes {
        let _ = writeln!(o, "\n[[hole]]");
        polygon_fields(o, &h.polygon.name, h.polygon.color);
        if let Some(f) = h.feature {
            let _ = writeln!(o, "feature = {}", quote(f.name()));
        }
        if h.follow != Follow::Opening {
            let _ = writeln!(o, "follow = {}", quote(h.follow.name()));
        }
        vertices(o, "vertices", &h.polygon.vertices);
    }
    for (side, p) in ["right", "left"].into_iter().zip(&d.pupils) {
        let _ = writeln!(o, "\n[pupils.{side}]");
        polygon_fields(o, &p.name, p.color);
        let _ = writeln!(o, "eyeball = {}", num(p.eyeball));
        match &p.shape {
            PupilShape::Circle { radius } => {
                let _ = writeln!(o, "radius = {}", num(*radius));
            }
            PupilShape::Polygon(vs) => vertices(o, "vertices", vs),
        }
    }
}

/// Free, point-attached and feature-attached polygons, in that order.
fn polygons(o: &mut String, d: &Design) {
    for (i, p) in d.free.iter().enumerate() {
        let _ = writeln!(o, "\n[[free]]");
        polygon_fields(o, &p.name, p.color);
        if i < d.behind {
            let _ = writeln!(o, "layer = \"behind\"");
        }
        sway(o, p.sway);
        vertices(o, "vertices", &p.vertices);
    }
    for p in &d.point_attached {
        let _ = writeln!(o, "\n[[point_attached]]");
        polygon_fields(o, &p.name, p.color);
        let _ = writeln!(o, "motor = {}", quote(p.motor.code()));
        if let Some(c) = p.clip {
            let _ = writeln!(o, "clip = {}", quote(c.name()));
        }
        sway(o, p.sway);
        vertices(o, "min", &p.min);
        vertices(o, "max", &p.max);
    }
    for p in &d.feature_attached {
        let _ = writeln!(o, "\n[[feature_attached]]");
        polygon_fields(o, &p.polygon.name, p.polygon.color);
        let _ = writeln!(o, "feature = {}", quote(p.feature.name()));
        if let Some(c) = p.clip {
            let _ = writeln!(o, "clip = {}", quote(c.name()));
        }
        if p.follow != Follow::Lines {
            let _ = writeln!(o, "follow = {}", quote(p.follow.name()));
        }
        if p.behind {
            let _ = writeln!(o, "layer = \"behind\"");
        }
        sway(o, p.polygon.sway);
        vertices(o, "vertices", &p.polygon.vertices);
    }
}

fn sway(o: &mut String, s: Option<Sway>) {
    let Some(s) = s else { return };
    let anchor = s
        .anchor
        .map_or(String::new(), |a| format!(", anchor = {}", xy(a)));
    let _ = writeln!(
        o,
        "sway = {{ stiffness = {}, damping = {}, limit = {}{anchor} }}",
        num(s.stiffness),
        num(s.damping),
        num(s.limit)
    );
}

fn polygon_fields(o: &mut String, name: &str, color: Color) {
    if !name.is_empty() {
        let _ = writeln!(o, "name = {}", quote(name));
    }
    let _ = writeln!(o, "color = {}", quote(&color.to_hex()));
}

fn vertices(o: &mut String, key: &str, vs: &[Vec2]) {
    let _ = writeln!(o, "{key} = [");
    for row in vs.chunks(4) {
        let cells: Vec<String> = row.iter().map(|v| xy(*v)).collect();
        let _ = writeln!(o, "  {},", cells.join(", "));
    }
    let _ = writeln!(o, "]");
}

/// Rust's shortest round-trip form; integers print without a point, which
/// TOML reads back as the same number.
fn num(v: f32) -> String {
    // TOML reads "-0" as the integer 0: write zero one way, so a saved file
    // reads back to the same text.
    if v == 0.0 {
        return "0".into();
    }
    format!("{v}")
}

fn xy(v: Vec2) -> String {
    format!("[{}, {}]", num(v.x), num(v.y))
}

/// A TOML basic string.
fn quote(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            c if c.is_control() => {
                let _ = write!(out, "\\u{:04X}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoting_round_trips_through_toml() {
        for s in [
            "plain",
            "with \"quotes\"",
            "back\\slash",
            "tab\tnew\nline",
            "bell\u{7}",
            "é",
        ] {
            let doc = format!("v = {}", quote(s));
            let t: toml::Table = toml::from_str(&doc).expect("valid toml");
            assert_eq!(t["v"].as_str(), Some(s));
        }
    }

    #[test]
    fn numbers_round_trip_exactly() {
        // Shortest f32 text read back through f64 gives the same f32.
        let mut x: u32 = 0x1234_5678;
        for _ in 0..20_000 {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            let v = f32::from_bits(x);
            if !v.is_finite() {
                continue;
            }
            let back: f64 = num(v).parse().expect("number");
            assert_eq!((back as f32).to_bits(), v.to_bits(), "{v}");
        }
    }
}
