//! Damage: which pixels differ between two posed scenes, so a renderer can
//! redraw only those (an idle face costs nothing, a blink costs a small
//! share of a frame).
//!
//! A polygon has changed when its colour changed or any of its vertices
//! moved by more than a tolerance (in pixels) in the image; the damage is
//! the union of every changed polygon's old and new bounds, widened by the
//! edge fringe. Everything inside it is redrawn in the usual order, so holes,
//! pupils and overlapping polygons come out as in a full frame.

use glam::Vec2;

use super::Scene;

/// How far outside its outline a polygon can colour pixels: the fringe
/// straddles the edge by half a pixel, and a pixel touched by it is whole.
pub const EDGE_PAD_PX: f32 = 2.0;

/// Moves smaller than this (pixels) are not drawn. An edge that moves by a
/// sixty-fourth of a pixel changes its fringe by about 4 levels in 255;
/// only a fringe along a nearly collapsed edge (a shut lid) can turn
/// further, on a few pixels (`tests/it/damage.rs` bounds it by the
/// golden images' tolerance).
pub const DEFAULT_TOLERANCE_PX: f32 = 1.0 / 64.0;

/// A rectangle of pixels: `x..x + width`, `y..y + height`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rect {
    pub x: u32,
    pub y: u32,
    pub width: u32,
    pub height: u32,
}

impl Rect {
    pub fn area(&self) -> u64 {
        self.width as u64 * self.height as u64
    }

    /// The smallest rectangle holding both.
    pub fn union(self, other: Rect) -> Rect {
        let x = self.x.min(other.x);
        let y = self.y.min(other.y);
        let x1 = (self.x + self.width).max(other.x + other.width);
        let y1 = (self.y + self.height).max(other.y + other.height);
        Rect {
            x,
            y,
            width: x1 - x,
            height: y1 - y,
        }
    }

    /// The part of both, if they overlap.
    pub fn intersect(self, other: Rect) -> Option<Rect> {
        let x = self.x.max(other.x);
        let y = self.y.max(other.y);
        let x1 = (self.x + self.width).min(other.x + other.width);
        let y1 = (self.y + self.height).min(other.y + other.height);
        (x1 > x && y1 > y).then_some(Rect {
            x,
            y,
            width: x1 - x,
            height: y1 - y,
        })
    }
}

/// What must be redrawn to turn one scene's picture into another's.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Damage {
    /// Nothing visible changed.
    None,
    /// Only this rectangle.
    Area(Rect),
    /// The whole image (its size or the set of polygons changed, or there
    /// is no previous picture).
    Full,
}

impl Damage {
    /// The rectangle to redraw in a `width × height` image, if any.
    pub fn rect(self, width: u32, height: u32) -> Option<Rect> {
        match self {
            Damage::None => None,
            Damage::Area(r) => Some(r),
            Damage::Full => Some(Rect {
                x: 0,
                y: 0,
                width,
                height,
            }),
        }
    }

    /// Both damages: what must be redrawn to cover either.
    pub fn union(self, other: Damage) -> Damage {
        match (self, other) {
            (Damage::Full, _) | (_, Damage::Full) => Damage::Full,
            (Damage::None, d) | (d, Damage::None) => d,
            (Damage::Area(a), Damage::Area(b)) => Damage::Area(a.union(b)),
        }
    }
}

/// What changed from `old` (the picture already drawn) to `new`; see the
/// module docs. `tolerance_px` is the largest move that is not drawn (0:
/// every change is).
pub fn damage(old: &Scene, new: &Scene, tolerance_px: f32) -> Damage {
    let (w, h) = (new.projection.width, new.projection.height);
    if (old.projection.width, old.projection.height) != (w, h)
        || old.polygons.len() != new.polygons.len()
    {
        return Damage::Full;
    }
    let mut bounds: Option<(Vec2, Vec2)> = None;
    // A vertex that is not a number has no place to bound.
    let mut unbounded = false;
    let mut grow = |points: &[Vec2]| {
        for p in points {
            if !p.is_finite() {
                unbounded = true;
                continue;
            }
            let (lo, hi) = bounds.get_or_insert((*p, *p));
            *lo = lo.min(*p);
            *hi = hi.max(*p);
        }
    };
    for (a, b) in old.polygons.iter().zip(&new.polygons) {
        if (a.kind, a.index, a.len) != (b.kind, b.index, b.len) {
            return Damage::Full;
        }
        let (va, vb) = (old.image(a), new.image(b));
        let moved = va.iter().zip(vb).any(|(p, q)| {
            p.distance_squared(*q) > tolerance_px * tolerance_px || p.is_finite() != q.is_finite()
        });
        if a.color != b.color || moved {
            grow(va);
            grow(vb);
        }
    }
    if unbounded {
        return Damage::Full;
    }
    let Some((lo, hi)) = bounds else {
        return Damage::None;
    };
    let lo = (lo - Vec2::splat(EDGE_PAD_PX)).floor().max(Vec2::ZERO);
    let hi = (hi + Vec2::splat(EDGE_PAD_PX))
        .ceil()
        .min(Vec2::new(w as f32, h as f32));
    if hi.x <= lo.x || hi.y <= lo.y {
        // Every change lies off the image.
        return Damage::None;
    }
    let rect = Rect {
        x: lo.x as u32,
        y: lo.y as u32,
        width: (hi.x - lo.x) as u32,
        height: (hi.y - lo.y) as u32,
    };
    if rect.area() == w as u64 * h as u64 {
        Damage::Full
    } else {
        Damage::Area(rect)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::face::{Face, Motor};
    use crate::geometry::View;

    fn view() -> View {
        View {
            width: 640,
            height: 480,
            scale: 1.0,
        }
    }

    #[test]
    fn an_unchanged_pose_damages_nothing() {
        let face = Face::default_face();
        let a = face.pose(&face.rest(), view());
        assert_eq!(damage(&a, &a.clone(), 0.0), Damage::None);
    }

    #[test]
    fn a_mouth_that_shuts_damages_the_mouth_only() {
        // Its closed line appears without changing the scene's polygons.
        let face = Face::default_face();
        let rest = face.pose(&face.rest(), view());
        let mut m = face.rest();
        m.set(Motor::Mb, 100.0);
        let shut = face.pose(&m, view());
        let Damage::Area(r) = damage(&rest, &shut, 0.0) else {
            panic!("shutting the mouth should damage an area");
        };
        assert!(r.area() * 10 < 640 * 480, "{r:?}");
    }

    #[test]
    fn a_blink_damages_the_eye_only() {
        let face = Face::default_face();
        let rest = face.pose(&face.rest(), view());
        let mut m = face.rest();
        m.set(Motor::Eru, face.design().command_range(Motor::Eru).1);
        let shut = face.pose(&m, view());
        let Damage::Area(r) = damage(&rest, &shut, 0.0) else {
            panic!("a blink should damage an area");
        };
        // The eye is a small share of the picture, and on one side of it.
        assert!(r.area() * 10 < 640 * 480, "{r:?}");
        // Both scenes' changed polygons lie inside the rectangle.
        for (p, q) in rest.polygons.iter().zip(&shut.polygons) {
            if rest.image(p) != shut.image(q) {
                for v in rest.image(p).iter().chain(shut.image(q)) {
                    assert!(v.x >= r.x as f32 && v.x <= (r.x + r.width) as f32, "{v}");
                    assert!(v.y >= r.y as f32 && v.y <= (r.y + r.height) as f32, "{v}");
                }
            }
        }
    }

    #[test]
    fn a_head_turn_or_a_new_size_damages_everything_it_moves() {
        let face = Face::default_face();
        let rest = face.pose(&face.rest(), view());
        let mut m = face.rest();
        m.set(Motor::Hh, 20.0);
        let turned = face.pose(&m, view());
        let d = damage(&rest, &turned, 0.0);
        assert!(
            matches!(d, Damage::Area(r) if r.area() > 640 * 480 / 3),
            "{d:?}"
        );
        let bigger = face.pose(
            &face.rest(),
            View {
                width: 800,
                ..view()
            },
        );
        assert_eq!(damage(&rest, &bigger, 0.0), Damage::Full);
        assert_eq!(damage(&Scene::default(), &rest, 0.0), Damage::Full);
    }

    #[test]
    fn moves_within_the_tolerance_are_not_drawn() {
        let face = Face::default_face();
        let a = face.pose(&face.rest(), view());
        let mut b = a.clone();
        for v in &mut b.image_vertices {
            v.x += 0.01;
        }
        assert_eq!(damage(&a, &b, DEFAULT_TOLERANCE_PX), Damage::None);
        assert_ne!(damage(&a, &b, 0.0), Damage::None);
        // A colour change is always drawn.
        let mut c = a.clone();
        c.polygons[0].color.r ^= 1;
        assert_ne!(damage(&a, &c, DEFAULT_TOLERANCE_PX), Damage::None);
        // NaN is never "within tolerance".
        let mut n = a.clone();
        n.image_vertices[0].x = f32::NAN;
        assert_eq!(damage(&a, &n, DEFAULT_TOLERANCE_PX), Damage::Full);
    }

    #[test]
    fn unions() {
        let r = |x, y, width, height| Rect {
            x,
            y,
            width,
            height,
        };
        assert_eq!(r(0, 0, 2, 2).union(r(5, 5, 1, 1)), r(0, 0, 6, 6));
        assert_eq!(r(0, 0, 4, 4).intersect(r(2, 1, 5, 5)), Some(r(2, 1, 2, 3)));
        assert_eq!(r(0, 0, 2, 2).intersect(r(2, 0, 2, 2)), None);
        assert_eq!(Damage::None.union(Damage::None), Damage::None);
        assert_eq!(
            Damage::None.union(Damage::Area(r(1, 1, 1, 1))),
            Damage::Area(r(1, 1, 1, 1))
        );
        assert_eq!(
            Damage::Area(r(1, 1, 1, 1)).union(Damage::Full),
            Damage::Full
        );
    }
}
