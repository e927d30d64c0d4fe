//! Reading an action line: splitting it into words (with quotes), each
//! kind of argument (numbers, points, colours, features, ...) with an error
//! that says what was expected.

use glam::Vec2;

use super::action::Side;
use crate::face::{Color, ControlPoint, Feature, Motor};
use crate::import::Rigging;

/// Splits a line into words; `"..."` quotes a word with spaces (`\"` and
/// `\\` inside).
pub(super) fn words(line: &str) -> Result<Vec<String>, String> {
    let mut out = Vec::new();
    let mut chars = line.chars().peekable();
    while let Some(&c) = chars.peek() {
        if c.is_whitespace() {
            chars.next();
            continue;
        }
        let mut w = String::new();
        if c == '"' {
            chars.next();
            loop {
                match chars.next() {
                    None => return Err("a quote is not closed".into()),
                    Some('"') => break,
                    Some('\\') => w.push(chars.next().ok_or("a quote is not closed")?),
                    Some(c) => w.push(c),
                }
            }
        } else {
            while let Some(&c) = chars.peek() {
                if c.is_whitespace() {
                    break;
                }
                w.push(c);
                chars.next();
            }
        }
        out.push(w);
    }
    Ok(out)
}

pub(super) fn number(w: &str, what: &str) -> Result<f32, String> {
    let v: f32 = w
        .parse()
        .map_err(|_| format!("{what} {w:?} is not a number"))?;
    if v.is_finite() && v.abs() <= 1.0e6 {
        Ok(v)
    } else {
        Err(format!(
            "{what} {w:?} must be a finite number of sensible size"
        ))
    }
}

pub(super) fn xy(w: &str) -> Result<Vec2, String> {
    let (x, y) = w
        .split_once(',')
        .ok_or_else(|| format!("expected X,Y, found {w:?}"))?;
    Ok(Vec2::new(number(x, "x")?, number(y, "y")?))
}

pub(super) fn color(w: &str) -> Result<Color, String> {
    Color::parse(w).ok_or_else(|| format!("expected a colour as RRGGBB or RRGGBBAA, found {w:?}"))
}

pub(super) fn feature(w: &str) -> Result<Feature, String> {
    Feature::from_name(w).ok_or_else(|| {
        let names: Vec<&str> = Feature::ALL.iter().map(|f| f.name()).collect();
        format!(
            "unknown feature {w:?}; the features are {}",
            names.join(", ")
        )
    })
}

pub(super) fn index(w: &str) -> Result<usize, String> {
    w.parse()
        .map_err(|_| format!("expected a vertex index (0, 1, ...), found {w:?}"))
}

pub(super) fn on_off(w: &str) -> Result<bool, String> {
    match w {
        "on" => Ok(true),
        "off" => Ok(false),
        _ => Err(format!("expected on or off, found {w:?}")),
    }
}

pub(super) fn rigging(w: &str) -> Result<Rigging, String> {
    [Rigging::Auto, Rigging::None]
        .into_iter()
        .find(|r| r.name() == w)
        .ok_or_else(|| format!("expected auto or none, found {w:?}"))
}

pub(super) fn side(w: &str) -> Result<Side, String> {
    match w {
        "right" => Ok(Side::Right),
        "left" => Ok(Side::Left),
        _ => Err(format!("expected right or left, found {w:?}")),
    }
}

/// A motor or a control point's code, as the control point.
pub(super) fn control_point(w: &str) -> Result<ControlPoint, String> {
    if let Some(m) = Motor::from_code(w) {
        return Ok(m.point());
    }
    ControlPoint::from_code(w).ok_or_else(|| {
        let points: Vec<&str> = ControlPoint::ALL.iter().map(|p| p.code()).collect();
        format!(
            "{w:?} is neither a motor nor a control point; the control points are {}",
            points.join(", ")
        )
    })
}

/// A scale factor: one number, or two as X,Y; each above 0.
pub(super) fn factor(w: &str) -> Result<Vec2, String> {
    let f = match w.split_once(',') {
        Some(_) => xy(w)?,
        None => Vec2::splat(number(w, "FACTOR")?),
    };
    if f.min_element() <= 0.0 {
        return Err(format!("a factor must be above 0, not {w}"));
    }
    Ok(f)
}
