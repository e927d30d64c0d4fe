//! The interpolation of section 3.3, split into what can be computed once
//! per face (the rig: how each animated vertex is bound to its feature's
//! lines) and what must be computed per pose ([`Rig::apply`]).
//!
//! A feature's control points are joined left to right by lines. A vertex of
//! a feature-attached polygon is bound at rest to the line whose two end
//! points bracket it horizontally (the end lines serve vertices beyond the
//! ends): its relative position `vrl` along the line and its vertical
//! distance `d` from it. When the points move, the paper recomputes
//! `x = h0 + vrl·(h1 − h0)` and `y = x·S + I + d`.
//!
//! Eyes and the mouth have two chains of lines, upper and lower, sharing
//! their corners. A vertex lying between the two keeps its relative height
//! `t` between them instead of a fixed distance to one, so when the lids (or
//! lips) meet, everything between them collapses onto one line: a closed eye
//! has a hole of zero area. Vertices outside both keep their distance to the
//! nearer line, exactly as the paper says. The two rules agree where they
//! meet (`t = 0` or `t = 1`), so shapes never tear.
//!
//! Every formula is arranged as "rest value plus a change", with the change
//! computed the same way from the same numbers at rest, so a face at rest is
//! exactly, bit for bit, the designed polygon.

use glam::Vec2;

use super::{Clip, ControlPoint, Design, Feature, Follow, Lines};

/// Gaps between an upper and a lower line smaller than this (face units) are
/// treated as closed when binding, to keep `t` well conditioned.
const MIN_GAP: f32 = 1e-3;

/// A line between two neighbouring control points of a chain, in the
/// paper's terms: starts at `h0` with height `v0`, spans `w = h1 − h0`,
/// slope `s`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Line {
    pub h0: f32,
    pub v0: f32,
    pub w: f32,
    pub s: f32,
}

impl Line {
    /// The line through `a` and `b` (`a` to the left).
    pub fn through(a: Vec2, b: Vec2) -> Line {
        let w = b.x - a.x;
        // Validation keeps chain points apart horizontally; this guard only
        // keeps an unvalidated face from producing NaN.
        let s = if w.abs() > f32::EPSILON {
            (b.y - a.y) / w
        } else {
            0.0
        };
        Line {
            h0: a.x,
            v0: a.y,
            w,
            s,
        }
    }

    /// Height of the line at `x`: the paper's `x·S + I` with `I = v0 − S·h0`.
    pub fn at(&self, x: f32) -> f32 {
        self.v0 + self.s * (x - self.h0)
    }

    /// Relative horizontal position of `x` along the line (the paper's `vrl`).
    pub fn vrl(&self, x: f32) -> f32 {
        if self.w.abs() > f32::EPSILON {
            (x - self.h0) / self.w
        } else {
            0.0
        }
    }
}

/// Chains have at most 3 points, so at most 2 lines; features at most 2 chains.
pub const MAX_LINES: usize = 2;
pub const MAX_CHAINS: usize = 2;

/// The lines of every feature, for one set of control point positions.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FeatureLines {
    pub lines: [[[Line; MAX_LINES]; MAX_CHAINS]; Feature::COUNT],
}

/// A vertex's place on one line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OnLine {
    chain: u8,
    line: u8,
    vrl: f32,
    /// The line's height at the vertex's rest x.
    base: f32,
}

/// How one vertex follows its feature.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Binding {
    /// Keeps its vertical distance to one line (the paper's rule).
    Line(OnLine),
    /// Keeps its relative height `t` between a lower and an upper line.
    Between { low: OnLine, up: OnLine, t: f32 },
    /// Moves rigidly with the feature's single control point (pupils).
    Rigid(ControlPoint),
    /// Turns with an ear about its base as its tip moves: keeps its place
    /// along the base-to-tip axis (a fraction of it) and its distance
    /// across it, so the ear swings and stretches but never shears.
    Pivot {
        base: ControlPoint,
        tip: ControlPoint,
        along: f32,
        across: f32,
    },
}

/// One feature's chains, sorted left to right by rest position.
#[derive(Debug, Clone, PartialEq)]
struct Chains {
    chains: Vec<Vec<ControlPoint>>,
}

/// The per-face part of the interpolation.
#[derive(Debug, Clone, PartialEq)]
pub struct Rig {
    chains: Vec<Chains>,
    /// Per feature: its chains of three points follow a smooth curve
    /// through them rather than two straight lines ([`Lines::Curve`]).
    curved: [bool; Feature::COUNT],
    rest_lines: FeatureLines,
    rest_points: [Vec2; ControlPoint::COUNT],
    /// One binding list per hole; empty for free holes.
    pub(crate) holes: Vec<Vec<Binding>>,
    pub(crate) feature_attached: Vec<Vec<Binding>>,
    /// Where each feature-attached and point-attached polygon may show
    /// ([`Design::clip`], [`Design::point_clip`]), worked out once.
    pub(crate) feature_clips: Vec<Clip>,
    pub(crate) point_clips: Vec<Clip>,
}

impl Rig {
    pub fn new(design: &Design) -> Rig {
        let chains: Vec<Chains> = Feature::ALL
            .into_iter()
            .map(|f| {
                let chains = f
                    .chains()
                    .iter()
                    .map(|chain| {
                        let mut c = chain.to_vec();
                        c.sort_by(|a, b| design.point(*a).x.total_cmp(&design.point(*b).x));
                        c
                    })
                    .collect();
                Chains { chains }
            })
            .collect();
        let mut rig = Rig {
            chains,
            curved: Feature::ALL.map(|f| design.style(f).lines == Lines::Curve),
            rest_lines: FeatureLines::default(),
            rest_points: design.points,
            holes: Vec::new(),
            feature_attached: Vec::new(),
            feature_clips: (0..design.feature_attached.len())
                .map(|i| design.clip(i))
                .collect(),
            point_clips: (0..design.point_attached.len())
                .map(|i| design.point_clip(i))
                .collect(),
        };
        rig.rest_lines = rig.lines(&design.points);
        rig.holes = design
            .holes
            .iter()
            .map(|h| match h.feature {
                Some(f) => rig.bind_all(f, h.follow, &h.polygon.vertices),
                None => Vec::new(),
            })
            .collect();
        rig.feature_attached = design
            .feature_attached
            .iter()
            .map(|p| rig.bind_all(p.feature, p.follow, &p.polygon.vertices))
            .collect();
        rig
    }

    /// The lines of every feature for the given control point positions.
    pub fn lines(&self, points: &[Vec2; ControlPoint::COUNT]) -> FeatureLines {
        let mut out = FeatureLines::default();
        for (f, chains) in self.chains.iter().enumerate() {
            for (c, chain) in chains.chains.iter().enumerate().take(MAX_CHAINS) {
                for (l, pair) in chain.windows(2).enumerate().take(MAX_LINES) {
                    out.lines[f][c][l] =
                        Line::through(points[pair[0].index()], points[pair[1].index()]);
                }
            }
        }
        out
    }

    /// The rest lines of a feature's chain.
    fn chain_lines(&self, f: Feature, chain: usize) -> &[Line] {
        let n = self.chains[f.index()].chains[chain].len().saturating_sub(1);
        &self.rest_lines.lines[f.index()][chain][..n.min(MAX_LINES)]
    }

    /// Where `v` sits on chain `chain` of `f` at rest.
    fn on_line(&self, f: Feature, chain: usize, v: Vec2) -> OnLine {
        let lines = self.chain_lines(f, chain);
        // The line that brackets v horizontally; the end lines serve beyond.
        let line = lines
            .iter()
            .position(|l| v.x <= l.h0 + l.w)
            .unwrap_or(lines.len().saturating_sub(1));
        let l = lines.get(line).copied().unwrap_or_default();
        let base = self
            .curve_at(&self.rest_lines, f.index(), chain, v.x)
            .unwrap_or_else(|| l.at(v.x));
        OnLine {
            chain: chain as u8,
            line: line as u8,
            vrl: l.vrl(v.x),
            base,
        }
    }

    fn bind(&self, f: Feature, follow: Follow, v: Vec2) -> Binding {
        if let (true, &[&[base, tip]]) = (f.is_ear(), f.chains()) {
            let (b, t) = (
                self.rest_points[base.index()],
                self.rest_points[tip.index()],
            );
            let axis = t - b;
            if axis.length_squared() > MIN_GAP * MIN_GAP {
                let d = v - b;
                return Binding::Pivot {
                    base,
                    tip,
                    along: d.dot(axis) / axis.length_squared(),
                    across: axis.perp_dot(d) / axis.length(),
                };
            }
            return Binding::Rigid(tip);
        }
        let chains = &self.chains[f.index()].chains;
        if chains.len() == 1 && chains[0].len() == 1 {
            return Binding::Rigid(chains[0][0]);
        }
        if chains.len() == 1 {
            return Binding::Line(self.on_line(f, 0, v));
        }
        // Chain 0 is the upper lid (lip), chain 1 the lower one.
        let (up, low) = (self.on_line(f, 0, v), self.on_line(f, 1, v));
        if up.base < low.base {
            // Past a corner the extended lines have crossed: a vertex above
            // where they cross belongs to the upper line, below to the lower.
            let cross = (up.base + low.base) / 2.0;
            return Binding::Line(if v.y >= cross { up } else { low });
        }
        let gap = up.base - low.base;
        let between = v.y >= low.base && v.y <= up.base;
        if gap > MIN_GAP && (between || follow == Follow::Opening) {
            Binding::Between {
                low,
                up,
                t: (v.y - low.base) / gap,
            }
        } else if (v.y - up.base).abs() <= (v.y - low.base).abs() {
            Binding::Line(up)
        } else {
            Binding::Line(low)
        }
    }

    fn bind_all(&self, f: Feature, follow: Follow, vertices: &[Vec2]) -> Vec<Binding> {
        if follow == Follow::Span && self.chains[f.index()].chains.len() == 2 {
            return vertices
                .iter()
                .map(|v| {
                    // The polygon's extent on the vertical through v.
                    let (lo, hi) = vertical_span(vertices, v.x)
                        .map_or((v.y, v.y), |(lo, hi)| (lo.min(v.y), hi.max(v.y)));
                    let t = if hi - lo > MIN_GAP {
                        ((v.y - lo) / (hi - lo)).clamp(0.0, 1.0)
                    } else {
                        0.5
                    };
                    Binding::Between {
                        low: self.on_line(f, 1, *v),
                        up: self.on_line(f, 0, *v),
                        t,
                    }
                })
                .collect();
        }
        let mut binds: Vec<Binding> = vertices.iter().map(|v| self.bind(f, follow, *v)).collect();
        self.split_closed(f, vertices, &mut binds);
        binds
    }

    /// A feature drawn closed at rest (its two lines coincide where the
    /// polygon is) could never open if every vertex bound to one line. The
    /// outline runs from one corner to the other and back: the vertices on
    /// the way there follow the upper line, those on the way back the lower
    /// one (both ways lie on the same line at rest, so which is which does
    /// not change the shape), and the feature opens when its lines part.
    fn split_closed(&self, f: Feature, vertices: &[Vec2], binds: &mut [Binding]) {
        if self.chains[f.index()].chains.len() != 2 || vertices.len() < 4 {
            return;
        }
        let closed = |v: &Vec2| {
            let (up, low) = (self.on_line(f, 0, *v), self.on_line(f, 1, *v));
            (up.base - low.base).abs() <= MIN_GAP
        };
        if !vertices.iter().all(closed) {
            return;
        }
        let by_x = |a: &&Vec2, b: &&Vec2| a.x.total_cmp(&b.x);
        let left = vertices
            .iter()
            .enumerate()
            .min_by(|a, b| by_x(&a.1, &b.1))
            .map(|(i, _)| i);
        let right = vertices
            .iter()
            .enumerate()
            .max_by(|a, b| by_x(&a.1, &b.1))
            .map(|(i, _)| i);
        let (Some(left), Some(right)) = (left, right) else {
            return;
        };
        let n = vertices.len();
        for (i, (b, v)) in binds.iter_mut().zip(vertices).enumerate() {
            // Steps from the left corner, going forward round the outline.
            let along = (i + n - left) % n;
            let there = (right + n - left) % n;
            let chain = if along <= there { 0 } else { 1 };
            *b = Binding::Line(self.on_line(f, chain, *v));
        }
    }

    /// Moves a vertex `v` (its rest position) bound by `b`, given the
    /// current lines and control points.
    pub fn apply(
        &self,
        b: &Binding,
        v: Vec2,
        now: &FeatureLines,
        f: Feature,
        points: &[Vec2; ControlPoint::COUNT],
        rest_points: &[Vec2; ControlPoint::COUNT],
    ) -> Vec2 {
        let fi = f.index();
        // Horizontal change of a vertex on `o`: x' − x = Δh0 + vrl·Δw.
        let dx = |o: &OnLine| {
            let (r, c) = self.line_pair(now, fi, o);
            (c.h0 - r.h0) + o.vrl * (c.w - r.w)
        };
        // Vertical change at the new x: the paper's y' = x'·S' + I' + d with
        // d = y − base, written as y + (line'(x') − base).
        let dy = |o: &OnLine, x: f32| self.height(now, f, o, x, points) - o.base;
        match b {
            Binding::Line(o) => {
                let x = v.x + dx(o);
                Vec2::new(x, v.y + dy(o, x))
            }
            Binding::Between { low, up, t } => {
                let x = v.x + (1.0 - t) * dx(low) + t * dx(up);
                Vec2::new(x, v.y + (1.0 - t) * dy(low, x) + t * dy(up, x))
            }
            Binding::Rigid(p) => v + (points[p.index()] - rest_points[p.index()]),
            Binding::Pivot {
                base,
                tip,
                along,
                across,
            } => {
                let (b0, b1) = (rest_points[base.index()], points[base.index()]);
                let a0 = rest_points[tip.index()] - b0;
                let a1 = points[tip.index()] - b1;
                // The change from rest, so that rest is exactly the drawing.
                let turn =
                    a1.normalize_or(a0.normalize_or_zero()).perp() - a0.normalize_or_zero().perp();
                v + (b1 - b0) + *along * (a1 - a0) + *across * turn
            }
        }
    }

    /// The current height at `x` of the line `o` is on. Between a feature's
    /// corners its upper line never passes below its lower one: where they
    /// cross, an eye's upper lid stops at the lower lid (so either lid
    /// closing closes the eye), and the mouth's lower lip stops at the upper
    /// one. Where they do not cross the height is the line's own, exactly.
    fn height(
        &self,
        now: &FeatureLines,
        f: Feature,
        o: &OnLine,
        x: f32,
        points: &[Vec2; ControlPoint::COUNT],
    ) -> f32 {
        let fi = f.index();
        let h = self
            .curve_at(now, fi, o.chain as usize, x)
            .unwrap_or_else(|| self.line_pair(now, fi, o).1.at(x));
        let chains = &self.chains[fi].chains;
        if chains.len() != 2 || chains[0].len() < 2 {
            return h;
        }
        // The corners are the chains' shared end points.
        let (a, b) = (
            points[chains[0][0].index()].x,
            points[chains[0][chains[0].len() - 1].index()].x,
        );
        if x < a.min(b) || x > a.max(b) {
            return h;
        }
        let other = self.chain_height(now, fi, 1 - o.chain as usize, x);
        let (up, low) = if o.chain == 0 { (h, other) } else { (other, h) };
        if up >= low {
            return h;
        }
        match f {
            Feature::EyeRight | Feature::EyeLeft => low,
            _ => up,
        }
    }

    /// The current height of chain `c` of feature `fi` at `x`: on its
    /// curve when the feature is curved, else on the line over `x`.
    pub fn chain_height(&self, now: &FeatureLines, fi: usize, c: usize, x: f32) -> f32 {
        if let Some(y) = self.curve_at(now, fi, c, x) {
            return y;
        }
        let n = self.chains[fi].chains[c]
            .len()
            .saturating_sub(1)
            .min(MAX_LINES);
        let lines = &now.lines[fi][c][..n];
        let line = lines.iter().find(|l| x <= l.h0 + l.w).or(lines.last());
        line.map(|l| l.at(x)).unwrap_or(0.0)
    }

    /// The height at `x` of chain `c` of feature `fi` on its curve, when
    /// the feature is curved and the chain has three points (two lines).
    fn curve_at(&self, now: &FeatureLines, fi: usize, c: usize, x: f32) -> Option<f32> {
        if !self.curved.get(fi).copied().unwrap_or(false)
            || self.chains[fi].chains.get(c).map_or(0, |c| c.len()) != 3
        {
            return None;
        }
        let [l0, l1] = now.lines[fi][c % MAX_CHAINS];
        let a = Vec2::new(l0.h0, l0.v0);
        let m = Vec2::new(l1.h0, l1.v0);
        let b = Vec2::new(l1.h0 + l1.w, l1.at(l1.h0 + l1.w));
        Some(curve(a, m, b, x))
    }

    /// The number of chains of feature `f` and of points in each.
    pub fn chain_len(&self, f: Feature, c: usize) -> usize {
        self.chains[f.index()].chains.get(c).map_or(0, |c| c.len())
    }

    /// Points along chain `c` of `f` for these lines, `n` of them from its
    /// first point to its last: what the feature's line looks like (the
    /// Editor draws it).
    pub fn chain_outline(&self, now: &FeatureLines, f: Feature, c: usize, n: usize) -> Vec<Vec2> {
        let len = self.chain_len(f, c);
        if len < 2 || n < 2 {
            return Vec::new();
        }
        let lines = &now.lines[f.index()][c % MAX_CHAINS][..(len - 1).min(MAX_LINES)];
        let (x0, last) = (lines[0].h0, lines[lines.len() - 1]);
        let x1 = last.h0 + last.w;
        (0..n)
            .map(|k| {
                let x = x0 + (x1 - x0) * k as f32 / (n - 1) as f32;
                Vec2::new(x, self.chain_height(now, f.index(), c, x))
            })
            .collect()
    }

    fn line_pair(&self, now: &FeatureLines, fi: usize, o: &OnLine) -> (Line, Line) {
        let (c, l) = (o.chain as usize % MAX_CHAINS, o.line as usize % MAX_LINES);
        (self.rest_lines.lines[fi][c][l], now.lines[fi][c][l])
    }
}

/// How sharply a curve bends near its ends: `1 − |u|^CURVE_POWER` is its
/// sag at relative distance `u` from its middle point. 2 is a parabola;
/// a little more keeps an open mouth round at the bottom and turns it
/// faster at the corners, as drawn mouths do. (2.5: `u²·√u`, cheap.)
const CURVE_POWER: f32 = 2.5;

/// The smooth curve through `a`, `m` and `b` (left to right) as a height
/// at `x`: the chord from `a` to `b` plus the middle point's sag, shaped
/// `1 − |u|^p` on each side (so the curve is level with the chord at `m`,
/// with no kink, and passes exactly through all three points). Beyond the
/// ends it goes on straight along its end slope.
pub fn curve(a: Vec2, m: Vec2, b: Vec2, x: f32) -> f32 {
    let chord = Line::through(a, b);
    let sag = m.y - chord.at(m.x);
    let half = if x < m.x { m.x - a.x } else { b.x - m.x };
    if half.abs() <= f32::EPSILON {
        return chord.at(x) + if x == m.x { sag } else { 0.0 };
    }
    let u = ((x - m.x) / half).abs();
    let g = if u <= 1.0 {
        1.0 - u * u * u.sqrt()
    } else {
        -CURVE_POWER * (u - 1.0)
    };
    chord.at(x) + sag * g
}

/// The lowest and highest crossings of `outline` with the vertical line
/// at `x`; `None` where it does not reach `x`.
pub fn vertical_span(outline: &[Vec2], x: f32) -> Option<(f32, f32)> {
    let n = outline.len();
    let mut out: Option<(f32, f32)> = None;
    for i in 0..n {
        let (a, b) = (outline[i], outline[(i + 1) % n]);
        if (a.x > x) != (b.x > x) {
            let y = a.y + (x - a.x) * (b.y - a.y) / (b.x - a.x);
            out = Some(out.map_or((y, y), |(lo, hi)| (lo.min(y), hi.max(y))));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_matches_the_papers_slope_and_intercept() {
        // S = (v1 − v0)/(h1 − h0), I = v0 − S·h0.
        let l = Line::through(Vec2::new(10.0, 20.0), Vec2::new(30.0, 60.0));
        assert_eq!(l.s, 2.0);
        let intercept = 20.0 - 2.0 * 10.0;
        for x in [0.0f32, 10.0, 17.5, 30.0, 41.0] {
            assert_eq!(l.at(x), x * l.s + intercept);
        }
        assert_eq!(l.vrl(20.0), 0.5);
        assert_eq!(l.vrl(40.0), 1.5);
    }

    #[test]
    fn a_curve_passes_through_its_points_level_at_the_middle() {
        let (a, m, b) = (
            Vec2::new(-80.0, -118.0),
            Vec2::new(10.0, -200.0),
            Vec2::new(82.0, -110.0),
        );
        for p in [a, m, b] {
            assert!((curve(a, m, b, p.x) - p.y).abs() < 1e-4, "{p}");
        }
        // No kink at the middle: the slopes either side agree with the
        // chord's (the curve is level with it there).
        let h = 1e-2;
        let left = (curve(a, m, b, m.x) - curve(a, m, b, m.x - h)) / h;
        let right = (curve(a, m, b, m.x + h) - curve(a, m, b, m.x)) / h;
        let chord = Line::through(a, b).s;
        assert!((left - chord).abs() < 0.05 && (right - chord).abs() < 0.05);
        // Round at the bottom: a tenth of the width from the middle it has
        // risen less than a fifth of what a straight line would.
        let x = m.x + 0.1 * (b.x - a.x);
        let straight = Line::through(m, b).at(x);
        assert!(curve(a, m, b, x) - m.y < 0.2 * (straight - m.y));
        // Beyond the ends it goes on straight, finite.
        assert!(curve(a, m, b, 500.0).is_finite());
    }

    #[test]
    fn vertical_line_does_not_make_nan() {
        let l = Line::through(Vec2::new(5.0, 0.0), Vec2::new(5.0, 10.0));
        assert!(l.at(7.0).is_finite());
        assert!(l.vrl(7.0).is_finite());
    }
}
