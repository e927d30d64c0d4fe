//! What the viewport draws to grab: handles that fan out where they would
//! sit on each other, labels outlined so they read on any colour, and the
//! move, scale and turn handles of a selected polygon.

use egui::{Align2, Color32, FontId, Painter, Pos2, Rect, Stroke, Vec2};

/// Handles closer than this (screen points) are fanned out.
pub const CROWDED: f32 = 12.0;
/// How far from their cluster's middle fanned handles are drawn.
const FAN: f32 = 16.0;

/// Where to draw (and grab) handles whose true places are `at`: each
/// where it is, unless others are within [`CROWDED`] of it; a cluster of
/// them is fanned out on a circle around its middle, in a fixed order.
pub fn fan_out(at: &[Pos2]) -> Vec<Pos2> {
    let n = at.len();
    let mut cluster: Vec<usize> = (0..n).collect();
    // Union of handles within CROWDED of each other (n is at most ~40).
    fn root(c: &mut [usize], mut i: usize) -> usize {
        while c[i] != i {
            c[i] = c[c[i]];
            i = c[i];
        }
        i
    }
    for i in 0..n {
        for j in i + 1..n {
            if at[i].distance(at[j]) < CROWDED {
                let (a, b) = (root(&mut cluster, i), root(&mut cluster, j));
                cluster[a.max(b)] = a.min(b);
            }
        }
    }
    let roots: Vec<usize> = (0..n).map(|i| root(&mut cluster, i)).collect();
    (0..n)
        .map(|i| {
            let members: Vec<usize> = (0..n).filter(|&j| roots[j] == roots[i]).collect();
            if members.len() == 1 {
                return at[i];
            }
            let middle = members
                .iter()
                .fold(Vec2::ZERO, |sum, &j| sum + at[j].to_vec2())
                / members.len() as f32;
            let k = members.iter().position(|&j| j == i).unwrap_or(0);
            let a = std::f32::consts::TAU * k as f32 / members.len() as f32
                - std::f32::consts::FRAC_PI_2;
            Pos2::new(middle.x + FAN * a.cos(), middle.y + FAN * a.sin())
        })
        .collect()
}

/// Text with a dark outline, legible on white eyes and dark hair alike.
pub fn outlined_text(painter: &Painter, at: Pos2, align: Align2, text: &str, size: f32) {
    let font = FontId::proportional(size);
    for (dx, dy) in [
        (-1.0, -1.0),
        (0.0, -1.0),
        (1.0, -1.0),
        (-1.0, 0.0),
        (1.0, 0.0),
        (-1.0, 1.0),
        (0.0, 1.0),
        (1.0, 1.0),
    ] {
        painter.text(
            at + Vec2::new(dx, dy),
            align,
            text,
            font.clone(),
            Color32::BLACK,
        );
    }
    painter.text(at, align, text, font, Color32::WHITE);
}

/// A handle of a selected polygon's frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Handle {
    /// A corner: scales evenly.
    Corner,
    /// The middle of a left or right side: scales across.
    SideX,
    /// The middle of the top or bottom: scales up and down.
    SideY,
    /// Above the top: turns.
    Turn,
}

/// The smallest frame drawn around a polygon (screen points).
const MIN_FRAME: f32 = 44.0;

/// The names scripts know the frame's handles by, in [`frame_handles`]'s
/// order.
pub const HANDLE_NAMES: [&str; 9] = [
    "frame top left",
    "frame top right",
    "frame bottom left",
    "frame bottom right",
    "frame left",
    "frame right",
    "frame top",
    "frame bottom",
    "frame turn",
];

/// How far above the frame the turn handle is.
const TURN_ABOVE: f32 = 22.0;

/// The frame around a polygon's outline (screen points) and its handles.
pub fn frame_handles(outline: &[Pos2]) -> Option<(Rect, Vec<(Handle, Pos2)>)> {
    let first = *outline.first()?;
    let r = outline
        .iter()
        .fold(Rect::from_min_max(first, first), |r, p| {
            r.union(Rect::from_min_max(*p, *p))
        })
        .expand(6.0);
    // A small polygon (a pupil) gets a frame large enough that its
    // handles do not sit on each other.
    let r = Rect::from_center_size(r.center(), r.size().max(Vec2::splat(MIN_FRAME)));
    let c = r.center();
    let handles = vec![
        (Handle::Corner, r.left_top()),
        (Handle::Corner, r.right_top()),
        (Handle::Corner, r.left_bottom()),
        (Handle::Corner, r.right_bottom()),
        (Handle::SideX, Pos2::new(r.left(), c.y)),
        (Handle::SideX, Pos2::new(r.right(), c.y)),
        (Handle::SideY, Pos2::new(c.x, r.top())),
        (Handle::SideY, Pos2::new(c.x, r.bottom())),
        (Handle::Turn, Pos2::new(c.x, r.top() - TURN_ABOVE)),
    ];
    Some((r, handles))
}

/// Draws a frame and its handles.
pub fn paint_frame(painter: &Painter, rect: Rect, handles: &[(Handle, Pos2)], accent: Color32) {
    painter.rect_stroke(
        rect,
        0.0,
        Stroke::new(1.0, accent.gamma_multiply(0.7)),
        egui::StrokeKind::Middle,
    );
    for (h, at) in handles {
        match h {
            Handle::Turn => {
                painter.line_segment([*at, Pos2::new(at.x, rect.top())], Stroke::new(1.0, accent));
                painter.circle(*at, 5.0, accent, Stroke::new(1.0, Color32::BLACK));
            }
            _ => {
                let r = Rect::from_center_size(*at, Vec2::splat(8.0));
                painter.rect_filled(r, 1.0, Color32::WHITE);
                painter.rect_stroke(
                    r,
                    1.0,
                    Stroke::new(1.0, Color32::BLACK),
                    egui::StrokeKind::Middle,
                );
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn handles_on_each_other_fan_out_and_lone_ones_stay() {
        let at = [
            Pos2::new(100.0, 100.0),
            Pos2::new(101.0, 100.0),
            Pos2::new(100.0, 103.0),
            Pos2::new(300.0, 300.0),
        ];
        let shown = fan_out(&at);
        assert_eq!(shown[3], at[3], "a lone handle stays");
        for i in 0..3 {
            for j in i + 1..3 {
                assert!(
                    shown[i].distance(shown[j]) >= CROWDED,
                    "{i} and {j} apart: {:?}",
                    shown
                );
            }
            assert!(shown[i].distance(at[i]) < 2.0 * FAN, "near its point");
        }
    }
}
