//! Curved outlines: a closed chain of knots joined by cubic Bézier
//! segments, flattened into the polygon everything else draws. A knot
//! without handles is a corner and the segments beside it are straight
//! where the other end has none either, so a curve of corners is exactly
//! the polygon of its knots.

use glam::Vec2;

/// A knot of a curve: where it is and its two handles (relative to it,
/// toward the previous knot and toward the next). A smooth knot keeps its
/// handles on one line, so the outline has no corner there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Knot {
    pub at: Vec2,
    pub before: Vec2,
    pub after: Vec2,
    pub smooth: bool,
}

impl Knot {
    /// A corner: no handles.
    pub fn corner(at: Vec2) -> Knot {
        Knot {
            at,
            before: Vec2::ZERO,
            after: Vec2::ZERO,
            smooth: false,
        }
    }
}

/// A closed curved outline, as the designer drew it.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    pub knots: Vec<Knot>,
}

/// The most pieces one segment is cut into.
const MAX_PIECES: usize = 64;

impl Curve {
    /// The curve of a polygon: a corner at each vertex.
    pub fn of_polygon(vertices: &[Vec2]) -> Curve {
        Curve {
            knots: vertices.iter().map(|v| Knot::corner(*v)).collect(),
        }
    }

    /// Whether any segment bends (else it is its knots' polygon).
    pub fn bends(&self) -> bool {
        self.knots
            .iter()
            .any(|k| k.before != Vec2::ZERO || k.after != Vec2::ZERO)
    }

    /// Segment `i`'s four Bézier points: from knot `i` to the next.
    pub fn segment(&self, i: usize) -> [Vec2; 4] {
        let n = self.knots.len();
        let (a, b) = (self.knots[i % n], self.knots[(i + 1) % n]);
        [a.at, a.at + a.after, b.at + b.before, b.at]
    }

    /// The point of segment `i` at `t` (0 at knot `i`, 1 at the next).
    pub fn point(&self, i: usize, t: f32) -> Vec2 {
        let [p0, p1, p2, p3] = self.segment(i);
        let u = 1.0 - t;
        p0 * (u * u * u) + p1 * (3.0 * u * u * t) + p2 * (3.0 * u * t * t) + p3 * (t * t * t)
    }

    /// The outline as a polygon no farther than `tolerance` from the curve:
    /// each segment is cut into equal pieces, as many as its bend needs
    /// (a straight one stays one edge). Knot `i` is at the index
    /// [`Curve::flatten_with_knots`] gives.
    pub fn flatten(&self, tolerance: f32) -> Vec<Vec2> {
        self.flatten_with_knots(tolerance).0
    }

    /// [`Curve::flatten`], and where each knot is in it.
    pub fn flatten_with_knots(&self, tolerance: f32) -> (Vec<Vec2>, Vec<usize>) {
        let n = self.knots.len();
        let mut out = Vec::new();
        let mut at = Vec::with_capacity(n);
        for i in 0..n {
            at.push(out.len());
            let pieces = pieces(self.segment(i), tolerance);
            out.extend((0..pieces).map(|k| self.point(i, k as f32 / pieces as f32)));
        }
        (out, at)
    }

    /// Makes knot `i` smooth, with handles along the line between its
    /// neighbours, as long as a circle through the three needs (four knots
    /// on a circle make that circle), or a corner without handles.
    pub fn set_smooth(&mut self, i: usize, smooth: bool) {
        let n = self.knots.len();
        if n < 2 || i >= n {
            return;
        }
        let (prev, next) = (self.knots[(i + n - 1) % n].at, self.knots[(i + 1) % n].at);
        let k = &mut self.knots[i];
        k.smooth = smooth;
        if smooth {
            let dir = (next - prev).normalize_or_zero();
            // The outline turns by `turn` here; an arc of that angle over a
            // chord c has the radius c / (2 sin(turn/2)), and a Bézier
            // follows it with handles 4/3 tan(turn/4) of the radius (a
            // third of the chord as the turn goes to nothing).
            let turn = (k.at - prev).angle_to(next - k.at).abs();
            let handle = |c: f32| {
                if turn < 1e-3 {
                    c / 3.0
                } else {
                    (c / (2.0 * (turn / 2.0).sin()) * 4.0 / 3.0 * (turn / 4.0).tan()).min(0.6 * c)
                }
            };
            k.before = -dir * handle(k.at.distance(prev));
            k.after = dir * handle(k.at.distance(next));
        } else {
            k.before = Vec2::ZERO;
            k.after = Vec2::ZERO;
        }
    }

    /// Sets one handle of knot `i` (relative to it); a smooth knot turns
    /// its other handle to stay on the same line, keeping its length.
    pub fn set_handle(&mut self, i: usize, after: bool, to: Vec2) {
        let Some(k) = self.knots.get_mut(i) else {
            return;
        };
        let (this, other) = if after {
            (&mut k.after, &mut k.before)
        } else {
            (&mut k.before, &mut k.after)
        };
        *this = to;
        if k.smooth {
            let len = other.length();
            *other = -to.normalize_or_zero() * len;
        }
    }

    /// Bends segment `i` so that its middle passes through `through`: both
    /// of its handles move by the same amount, smooth knots' other handles
    /// turn with them.
    pub fn bend(&mut self, i: usize, through: Vec2) {
        let n = self.knots.len();
        if n < 2 || i >= n {
            return;
        }
        let mid = self.point(i, 0.5);
        // The middle moves by 3/4 of what both handles move.
        let by = (through - mid) * 4.0 / 3.0;
        let j = (i + 1) % n;
        let (a, b) = (self.knots[i], self.knots[j]);
        let (a_after, b_before) = if a.after == Vec2::ZERO && b.before == Vec2::ZERO {
            // A straight segment gets handles along it first.
            ((b.at - a.at) / 3.0, (a.at - b.at) / 3.0)
        } else {
            (a.after, b.before)
        };
        self.set_handle(i, true, a_after + by);
        self.set_handle(j, false, b_before + by);
    }

    /// Every knot and handle through an affine map (`point` for places,
    /// `linear` for the handles' directions).
    pub fn map(&mut self, point: impl Fn(Vec2) -> Vec2, linear: impl Fn(Vec2) -> Vec2) {
        for k in &mut self.knots {
            k.at = point(k.at);
            k.before = linear(k.before);
            k.after = linear(k.after);
        }
    }
}

/// How many equal pieces keep segment `s` within `tolerance` of its
/// chords: the distance is at most an eighth of the bound on its second
/// derivative over the square of the count.
fn pieces(s: [Vec2; 4], tolerance: f32) -> usize {
    let [p0, p1, p2, p3] = s;
    // Handles on the chord (none at all, for a corner's edge): straight.
    let chord = (p3 - p0).normalize_or_zero();
    let off = |p: Vec2| (p - p0).perp_dot(chord).abs();
    let on_chord = |p: Vec2| {
        let (along, len) = ((p - p0).dot(chord), p3.distance(p0));
        let eps = 1e-5 * (1.0 + len);
        off(p) <= eps && along >= -eps && along <= len + eps
    };
    if chord != Vec2::ZERO && on_chord(p1) && on_chord(p2) {
        return 1;
    }
    let bend = 6.0
        * (p0 - 2.0 * p1 + p2)
            .length()
            .max((p1 - 2.0 * p2 + p3).length());
    if bend <= 1e-6 || !bend.is_finite() {
        return 1;
    }
    let tol = tolerance.max(1e-6);
    ((bend / (8.0 * tol)).sqrt().ceil() as usize).clamp(1, MAX_PIECES)
}

/// The flattening tolerance for a face: a quarter of a pixel when the
/// canvas's larger side fills a 1080-pixel-tall image.
pub fn tolerance(canvas: Vec2) -> f32 {
    canvas.abs().max_element() / 4320.0
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A circle of radius `r` from four smooth knots.
    fn round(r: f32) -> Curve {
        let mut c = Curve::of_polygon(&[
            Vec2::new(r, 0.0),
            Vec2::new(0.0, r),
            Vec2::new(-r, 0.0),
            Vec2::new(0.0, -r),
        ]);
        for i in 0..4 {
            c.set_smooth(i, true);
        }
        c
    }

    #[test]
    fn corners_are_the_polygon_and_stay_one_edge_each() {
        let vs = [Vec2::ZERO, Vec2::new(10.0, 0.0), Vec2::new(0.0, 10.0)];
        let c = Curve::of_polygon(&vs);
        assert!(!c.bends());
        assert_eq!(c.flatten(0.01), vs);
    }

    #[test]
    fn four_smooth_knots_make_a_round_shape_within_the_tolerance() {
        let c = round(100.0);
        let tol = tolerance(Vec2::new(400.0, 400.0));
        let (vs, at) = c.flatten_with_knots(tol);
        assert_eq!(at.len(), 4);
        assert_eq!(vs[at[1]], Vec2::new(0.0, 100.0), "the knots are on it");
        // Round: every vertex within 0.05 % of the radius (a Bézier
        // quarter circle is that close), and no edge turns more than a few
        // degrees, so at 1080p no corner shows.
        for v in &vs {
            assert!((v.length() - 100.0).abs() < 0.05, "{v}");
        }
        let n = vs.len();
        let turn = (0..n)
            .map(|i| {
                let (a, b, c) = (vs[i], vs[(i + 1) % n], vs[(i + 2) % n]);
                (b - a).angle_to(c - b).abs().to_degrees()
            })
            .fold(0.0, f32::max);
        assert!(
            turn < 8.0,
            "the sharpest turn is {turn} degrees over {n} vertices"
        );
        // And the chords stay within the tolerance of the curve.
        for i in 0..4 {
            for k in 0..64 {
                let p = c.point(i, k as f32 / 64.0);
                let d = (0..n)
                    .map(|j| distance_to_segment(p, vs[j], vs[(j + 1) % n]))
                    .fold(f32::MAX, f32::min);
                assert!(d <= tol * 1.01, "{p}: {d} > {tol}");
            }
        }
    }

    fn distance_to_segment(p: Vec2, a: Vec2, b: Vec2) -> f32 {
        let ab = b - a;
        let t = ((p - a).dot(ab) / ab.length_squared().max(1e-12)).clamp(0.0, 1.0);
        p.distance(a + ab * t)
    }

    #[test]
    fn bending_a_straight_edge_puts_its_middle_where_it_was_dragged() {
        let mut c = Curve::of_polygon(&[Vec2::ZERO, Vec2::new(30.0, 0.0), Vec2::new(0.0, 30.0)]);
        c.bend(0, Vec2::new(15.0, -10.0));
        assert!(c.point(0, 0.5).distance(Vec2::new(15.0, -10.0)) < 1e-4);
        assert_eq!(c.knots[2].at, Vec2::new(0.0, 30.0), "the knots stay");
    }

    #[test]
    fn a_smooth_knot_keeps_its_handles_in_line() {
        let mut c = round(10.0);
        c.set_handle(0, true, Vec2::new(2.0, 5.0));
        let k = c.knots[0];
        assert!(k.before.perp_dot(k.after).abs() < 1e-4 && k.before.dot(k.after) < 0.0);
        c.set_smooth(0, false);
        assert_eq!(
            (c.knots[0].before, c.knots[0].after),
            (Vec2::ZERO, Vec2::ZERO)
        );
    }
}
