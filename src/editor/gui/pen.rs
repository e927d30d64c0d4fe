//! The pen: click points on the canvas to draw a new polygon of the kind
//! picked before drawing (free over the face or behind it, a hole, a
//! feature-attached polygon with its feature, a point-attached one with its
//! motor). Closing it makes the polygon as action lines, in a colour that
//! stands out from what is under it.

use glam::Vec2;

use crate::editor::action::Action;
use crate::face::{Color, Feature, Motor};

/// What the pen draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PenKind {
    Free,
    Behind,
    Hole,
    Feature,
    Point,
}

impl PenKind {
    pub const ALL: [PenKind; 5] = [
        PenKind::Free,
        PenKind::Behind,
        PenKind::Hole,
        PenKind::Feature,
        PenKind::Point,
    ];

    pub fn name(self) -> &'static str {
        match self {
            PenKind::Free => "free, over the face",
            PenKind::Behind => "free, behind the face",
            PenKind::Hole => "hole (cut out of the face)",
            PenKind::Feature => "attached to a feature",
            PenKind::Point => "attached to a motor",
        }
    }

    /// The name a new polygon of this kind starts from.
    pub fn base_name(self) -> &'static str {
        match self {
            PenKind::Free => "shape",
            PenKind::Behind => "shape behind",
            PenKind::Hole => "hole",
            PenKind::Feature => "feature shape",
            PenKind::Point => "motor shape",
        }
    }
}

/// The pen's settings and the points placed so far (face units).
#[derive(Debug, Clone, PartialEq)]
pub struct Pen {
    pub kind: PenKind,
    /// For holes and feature-attached polygons.
    pub feature: Feature,
    /// For point-attached polygons.
    pub motor: Motor,
    /// Its points smooth: the outline a curve through them (four make a
    /// round shape); not for point-attached polygons.
    pub smooth: bool,
    /// A drag draws a stroke of this width (face units) instead of points
    /// being clicked: a whisker, a brow, a strand of hair in one gesture.
    pub stroke: Option<f32>,
    pub points: Vec<Vec2>,
}

impl Default for Pen {
    fn default() -> Pen {
        Pen {
            kind: PenKind::Free,
            feature: Feature::Mouth,
            motor: Motor::Mb,
            smooth: false,
            stroke: None,
            points: Vec::new(),
        }
    }
}

impl Pen {
    pub fn cancel(&mut self) {
        self.points.clear();
    }

    /// The features a polygon of this kind may follow.
    pub fn features(&self) -> &'static [Feature] {
        match self.kind {
            PenKind::Hole => &[Feature::EyeRight, Feature::EyeLeft, Feature::Mouth],
            _ => &Feature::ALL,
        }
    }

    /// Keeps the feature one the kind allows (a hole follows an eye or
    /// the mouth).
    pub fn settle(&mut self) {
        if !self.features().contains(&self.feature) {
            self.feature = Feature::Mouth;
        }
    }

    /// The actions that make the polygon drawn, called `name` in `color`:
    /// one, or two for a polygon behind the face (made, then put behind),
    /// and one more that makes its points smooth.
    pub fn actions(&self, name: String, color: Color) -> Vec<Action> {
        let mut actions = self.made(name.clone(), color);
        if self.smooth && self.kind != PenKind::Point {
            actions.push(Action::SetKnot {
                polygon: name,
                index: None,
                smooth: true,
            });
        }
        actions
    }

    fn made(&self, name: String, color: Color) -> Vec<Action> {
        let vertices = self.points.clone();
        match self.kind {
            PenKind::Free => vec![Action::NewFreePolygon {
                name,
                color,
                vertices,
            }],
            PenKind::Behind => vec![
                Action::NewFreePolygon {
                    name: name.clone(),
                    color,
                    vertices,
                },
                Action::SetLayer {
                    polygon: name,
                    behind: true,
                },
            ],
            PenKind::Hole => vec![Action::NewHole {
                name,
                feature: Some(self.feature),
                color,
                vertices,
            }],
            PenKind::Feature => vec![Action::NewFeaturePolygon {
                name,
                feature: self.feature,
                color,
                vertices,
            }],
            PenKind::Point => vec![Action::NewPointPolygon {
                name,
                motor: self.motor,
                color,
                vertices,
            }],
        }
    }
}

/// The outline of a stroke along `path` (face units), `width` wide in its
/// middle and tapering to a fifth of that at its ends, as a brush drawn
/// across would: the path thinned to points at least a width apart, each
/// offset to either side along its normal. None for a path too short to
/// see.
pub fn stroke_outline(path: &[Vec2], width: f32) -> Option<Vec<Vec2>> {
    let step = (width * 0.75).max(1e-3);
    let mut pts: Vec<Vec2> = Vec::new();
    for p in path {
        if pts.last().is_none_or(|q| q.distance(*p) >= step) {
            pts.push(*p);
        }
    }
    if let (Some(end), Some(last)) = (path.last(), pts.last().copied())
        && last != *end
    {
        if pts.len() > 1 && last.distance(*end) < step / 2.0 {
            pts.pop();
        }
        pts.push(*end);
    }
    let n = pts.len();
    if n < 2 || pts[0].distance(pts[n - 1]) < width {
        return None;
    }
    let mut left = Vec::with_capacity(n);
    let mut right = Vec::with_capacity(n);
    for i in 0..n {
        let (a, b) = (pts[i.saturating_sub(1)], pts[(i + 1).min(n - 1)]);
        let normal = (b - a).perp().normalize_or_zero();
        let t = i as f32 / (n - 1) as f32;
        // Full width in the middle, a fifth at the ends.
        let half = width / 2.0 * (0.2 + 0.8 * (std::f32::consts::PI * t).sin());
        left.push(pts[i] + normal * half);
        right.push(pts[i] - normal * half);
    }
    right.reverse();
    left.extend(right);
    Some(left)
}

/// The CIE76 colour difference ΔE of two sRGB colours: about 2 is the
/// least a person notices side by side, 10 is plain to see.
pub fn difference(a: Color, b: Color) -> f32 {
    fn lab(c: Color) -> [f32; 3] {
        let lin = |v: u8| {
            let v = v as f32 / 255.0;
            if v <= 0.04045 {
                v / 12.92
            } else {
                ((v + 0.055) / 1.055).powf(2.4)
            }
        };
        let (r, g, b) = (lin(c.r), lin(c.g), lin(c.b));
        let x = (0.4124 * r + 0.3576 * g + 0.1805 * b) / 0.9505;
        let y = 0.2126 * r + 0.7152 * g + 0.0722 * b;
        let z = (0.0193 * r + 0.1192 * g + 0.9505 * b) / 1.089;
        let f = |t: f32| {
            if t > 0.008856 {
                t.cbrt()
            } else {
                7.787 * t + 16.0 / 116.0
            }
        };
        let (fx, fy, fz) = (f(x), f(y), f(z));
        [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)]
    }
    let (p, q) = (lab(a), lab(b));
    ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
}

/// Below this difference a new shape could not be told from what is under
/// it.
pub const UNSEEN: f32 = 8.0;

/// `paint` unless it cannot be seen on `under` (their difference below
/// [`UNSEEN`]: a new polygon in the face's own colour would be invisible),
/// then the colour of a small palette that stands out most.
pub fn stand_out(paint: Color, under: Color) -> Color {
    if difference(paint, under) >= UNSEEN {
        return paint;
    }
    let distance = |a: Color, b: Color| difference(a, b) as i32;
    [
        Color::rgb(0xd6, 0x3f, 0x6e),
        Color::rgb(0x2f, 0x6f, 0xd6),
        Color::rgb(0x26, 0x26, 0x2e),
        Color::rgb(0xf2, 0xc1, 0x4e),
        Color::rgb(0xf4, 0xf4, 0xf4),
    ]
    .into_iter()
    .max_by_key(|c| distance(*c, under))
    .unwrap_or(paint)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_colour_like_what_is_under_it_is_replaced_by_one_that_stands_out() {
        let skin = Color::rgb(0xf0, 0xc8, 0xa0);
        let near = Color::rgb(0xe8, 0xc0, 0x98);
        let picked = stand_out(near, skin);
        assert_ne!(picked, near);
        assert!(difference(picked, skin) >= 40.0, "{picked:?}");
        // A pink nose on an orange head is plain to see: it stays pink.
        let (pink, orange) = (Color::rgb(0xf4, 0x9a, 0xb0), Color::rgb(0xf0, 0xa0, 0x40));
        assert_eq!(stand_out(pink, orange), pink);
        let dark = Color::rgb(0x20, 0x20, 0x20);
        assert_eq!(
            stand_out(dark, skin),
            dark,
            "a colour that stands out stays"
        );
    }

    #[test]
    fn a_stroke_is_its_width_in_the_middle_and_tapers_to_its_ends() {
        let path: Vec<Vec2> = (0..=100).map(|k| Vec2::new(k as f32, 0.0)).collect();
        let o = stroke_outline(&path, 4.0).expect("a stroke");
        let (lo, hi) = o
            .iter()
            .fold((f32::MAX, f32::MIN), |(a, b), v| (a.min(v.y), b.max(v.y)));
        assert!((hi - lo - 4.0).abs() < 0.1, "{lo}..{hi}");
        assert_eq!(o.len() % 2, 0);
        let first = o.len() / 2 - 1;
        assert!((o[0].y - o[o.len() - 1].y).abs() < 1.0, "thin at the start");
        assert!(
            (o[first].x - 100.0).abs() < 1e-3,
            "it ends where the drag did"
        );
        assert!(
            stroke_outline(&path[..2], 4.0).is_none(),
            "a click is no stroke"
        );
    }

    #[test]
    fn behind_is_two_lines_and_a_hole_only_follows_an_eye_or_the_mouth() {
        let mut pen = Pen {
            kind: PenKind::Behind,
            points: vec![Vec2::ZERO, Vec2::X, Vec2::Y],
            ..Pen::default()
        };
        let lines: Vec<String> = pen
            .actions("ear".into(), Color::rgb(1, 2, 3))
            .iter()
            .map(|a| a.to_string())
            .collect();
        assert_eq!(
            lines,
            [
                "new-free-polygon ear 010203 0,0 1,0 0,1",
                "set-layer ear behind"
            ]
        );
        pen.kind = PenKind::Hole;
        pen.feature = Feature::BrowLeft;
        pen.settle();
        assert_eq!(pen.feature, Feature::Mouth);
    }
}
