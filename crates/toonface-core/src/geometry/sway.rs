//! Secondary motion: the parts of a face that sway ([`Sway`]).
//!
//! Each swaying polygon has a point of its own that a damped spring ties
//! to where the rig puts the polygon (its *driver*): the head's turn and
//! nod, and for an attached polygon its feature's or control point's
//! movement, pull the driver along; the point lags, overshoots and settles.
//! The polygon is drawn displaced by the point's lag, none at its anchor
//! and all of it at its far end, so an ear bends from its base.
//!
//! The spring is integrated on a fixed grid of [`STEP_US`] of the engine's
//! own clock, whatever the loop's time, so a pose depends only on the
//! motor values at each loop's time and on the times themselves: the same
//! in `record` and live, at any `--loop-ms`. Between two loops the driver
//! moves in a straight line, and a loop's motors are taken as where its
//! slices end (one loop on), so a commanded motion drives the same sway at
//! any loop time. A spring that has settled on a driver that
//! does not move sleeps: no steps, and the drawn polygon is exactly the
//! rig's. Pure.

use std::collections::VecDeque;

use glam::Vec2;

use crate::face::{ControlPoint, Face, Motor, MotorState, PolygonKind, Sway};

/// The integration step, in microseconds of the engine's clock.
pub const STEP_US: u64 = 1000;

/// A gap between two loops longer than this is not integrated: the parts
/// start again at rest where the face now is (a loop that stalled must
/// not make them fly).
const MAX_GAP_US: u64 = 2_000_000;

/// Below this lag and relative speed (per second), as a share of the
/// canvas height, a spring whose driver stands still is settled: a
/// quarter of a pixel on a face 1000 pixels tall.
const SETTLED: f32 = 1.0 / 4000.0;

/// What drives a swaying polygon besides the head.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Follows {
    Nothing,
    /// The mean of these control points (a feature's).
    Points(&'static [&'static [ControlPoint]]),
    /// One control point (a point-attached polygon's motor's).
    Point(ControlPoint),
}

/// One swaying polygon.
#[derive(Debug, Clone, PartialEq)]
struct Part {
    kind: PolygonKind,
    index: usize,
    sway: Sway,
    follows: Follows,
    /// Each vertex's share of the lag: 0 at the anchor, 1 at the farthest.
    weights: Vec<f32>,
    /// The spring's point, absolute, and its velocity (per second).
    at: Vec2,
    speed: Vec2,
    /// The lag drawn at the last loop's time.
    lag: Vec2,
}

/// The swaying parts of one face and their springs.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Swaying {
    parts: Vec<Part>,
    /// The last loops' drivers, each part's, with the time they are of.
    samples: VecDeque<(u64, Vec<Vec2>)>,
    /// The grid time the springs have reached.
    grid_us: u64,
    /// Whether every spring is settled.
    asleep: bool,
    /// How far a head turn or nod moves a driver: half the canvas height
    /// per unit of the angle's sine.
    lever: f32,
    /// [`SETTLED`] in face units.
    settled: f32,
}

impl Swaying {
    /// The face's swaying polygons, at rest.
    pub fn new(face: &Face) -> Swaying {
        let d = face.design();
        let h = d.point(ControlPoint::H);
        let mut parts = Vec::new();
        let mut add = |kind, index, sway: Option<Sway>, follows, rest: &[Vec2]| {
            let Some(sway) = sway else { return };
            parts.push(Part {
                kind,
                index,
                sway,
                follows,
                weights: weights(rest, sway.anchor, h),
                at: Vec2::ZERO,
                speed: Vec2::ZERO,
                lag: Vec2::ZERO,
            });
        };
        for (i, p) in d.free.iter().enumerate() {
            add(PolygonKind::Free, i, p.sway, Follows::Nothing, &p.vertices);
        }
        for (i, p) in d.point_attached.iter().enumerate() {
            let follows = Follows::Point(p.motor.point());
            add(PolygonKind::PointAttached, i, p.sway, follows, &p.min);
        }
        for (i, p) in d.feature_attached.iter().enumerate() {
            let follows = Follows::Points(p.feature.chains());
            let rest = &p.polygon.vertices;
            add(
                PolygonKind::FeatureAttached,
                i,
                p.polygon.sway,
                follows,
                rest,
            );
        }
        Swaying {
            parts,
            samples: VecDeque::new(),
            grid_us: 0,
            asleep: true,
            lever: d.canvas.y.abs() / 2.0,
            settled: SETTLED * d.canvas.y.abs(),
        }
    }

    /// Whether the face has any swaying polygon.
    pub fn any(&self) -> bool {
        !self.parts.is_empty()
    }

    /// Whether every spring has settled (nothing sways now).
    pub fn settled(&self) -> bool {
        self.asleep
    }

    /// Whether the springs have not started: [`Swaying::start`] then gives
    /// them where the face is before its first loop.
    pub fn unstarted(&self) -> bool {
        !self.parts.is_empty() && self.samples.is_empty()
    }

    /// The face is at `motors` at `t_us`, before the loop that begins
    /// then: the springs start at rest there.
    pub fn start(&mut self, face: &Face, motors: &MotorState, t_us: u64) {
        if self.parts.is_empty() {
            return;
        }
        let drivers = self.drivers(face, motors);
        for (p, x) in self.parts.iter_mut().zip(&drivers) {
            p.at = *x;
            p.speed = Vec2::ZERO;
            p.lag = Vec2::ZERO;
        }
        self.samples.clear();
        self.samples.push_back((t_us, drivers));
        self.grid_us = t_us - t_us % STEP_US;
        self.asleep = true;
    }

    /// Moves the springs on to `t_us` on the engine's clock, the face's
    /// motors being `motors` then. `lead_us` is the loop's time: a loop
    /// shows each motor where its slice ends, one loop on along the
    /// motion it was commanded, so the drivers are taken as of
    /// `t_us + lead_us`. Then a command's motion is the same straight line
    /// at any loop time, and so is the sway it sets off.
    pub fn advance(&mut self, face: &Face, motors: &MotorState, t_us: u64, lead_us: u64) {
        if self.parts.is_empty() {
            return;
        }
        let drivers = self.drivers(face, motors);
        let sample_us = t_us + lead_us;
        if self.samples.back().is_some_and(|(s, _)| *s == sample_us) {
            // The same instant again (a window drawn twice): as it was.
            return;
        }
        let fresh = self
            .samples
            .back()
            .is_none_or(|(s, _)| sample_us <= *s || sample_us - *s > MAX_GAP_US);
        if fresh {
            // No start, a clock that went back or a stall: at rest here.
            self.start(face, motors, sample_us);
            self.grid_us = t_us - t_us % STEP_US;
            return;
        }
        let still = self.samples.iter().all(|(_, d)| *d == drivers);
        self.samples.push_back((sample_us, drivers));
        while self.samples.len() > 3 {
            self.samples.pop_front();
        }
        if self.asleep && still {
            self.grid_us = t_us - t_us % STEP_US;
            return;
        }
        let samples = &self.samples;
        let settled = self.settled;
        let mut asleep = still;
        for (i, p) in self.parts.iter_mut().enumerate() {
            let mut g = self.grid_us;
            while g + STEP_US <= t_us {
                g += STEP_US;
                let (x, v) = driver_at(samples, i, g);
                p.step(x, v, STEP_US as f32 / 1e6);
            }
            // The lag at t itself: a part step from the grid, not kept.
            let (x, v) = driver_at(samples, i, t_us);
            let mut now = p.clone();
            now.step(x, v, (t_us - g) as f32 / 1e6);
            p.lag = now.at - x;
            let quiet = p.lag.length() < settled && (p.speed - v).length() < settled;
            if quiet && still {
                p.at = x;
                p.speed = Vec2::ZERO;
                p.lag = Vec2::ZERO;
            } else {
                asleep = false;
            }
        }
        self.grid_us = t_us - t_us % STEP_US;
        self.asleep = asleep;
    }

    /// Each part's driver: the head's turn and nod, plus its feature's or
    /// point's movement from rest.
    fn drivers(&self, face: &Face, motors: &MotorState) -> Vec<Vec2> {
        let d = face.design();
        let sin = |m: Motor| face.value(m, motors).to_radians().sin();
        // A head turned toward the viewer's left (positive) carries the
        // face toward −x; a nod up carries it up.
        let head = self.lever * Vec2::new(-sin(Motor::Hh), sin(Motor::Hv));
        let needs_points = self.parts.iter().any(|p| p.follows != Follows::Nothing);
        let points = needs_points.then(|| face.control_points(motors));
        self.parts
            .iter()
            .map(|p| {
                let moved =
                    |c: ControlPoint| points.map_or(Vec2::ZERO, |pts| pts[c.index()] - d.point(c));
                head + match p.follows {
                    Follows::Nothing => Vec2::ZERO,
                    Follows::Point(c) => moved(c),
                    Follows::Points(chains) => {
                        let all = chains.iter().flat_map(|c| c.iter());
                        let n = all.clone().count().max(1) as f32;
                        all.map(|c| moved(*c)).sum::<Vec2>() / n
                    }
                }
            })
            .collect()
    }

    /// The lag of polygon `index` of `kind`, and each vertex's share of it,
    /// if it sways and is not at rest.
    pub fn lag(&self, kind: PolygonKind, index: usize) -> Option<(Vec2, &[f32])> {
        if self.asleep {
            return None;
        }
        self.parts
            .iter()
            .find(|p| p.kind == kind && p.index == index)
            .filter(|p| p.lag != Vec2::ZERO)
            .map(|p| (p.lag, p.weights.as_slice()))
    }

    /// The lag of every swaying polygon now: kind, index and lag.
    pub fn lags(&self) -> impl Iterator<Item = (PolygonKind, usize, Vec2)> + '_ {
        self.parts.iter().map(|p| (p.kind, p.index, p.lag))
    }
}

/// Part `i`'s driver at `us` and its velocity (per second): on the
/// straight line between the two samples around `us`, held at the first
/// before it and at the last after it.
fn driver_at(samples: &VecDeque<(u64, Vec<Vec2>)>, i: usize, us: u64) -> (Vec2, Vec2) {
    let at = |k: usize| (samples[k].0, samples[k].1[i]);
    let n = samples.len();
    if n == 0 {
        return (Vec2::ZERO, Vec2::ZERO);
    }
    let (t0, x0) = at(0);
    if n == 1 || us <= t0 {
        return (x0, Vec2::ZERO);
    }
    for k in 1..n {
        let ((a, xa), (b, xb)) = (at(k - 1), at(k));
        if us <= b || k == n - 1 {
            let span = (b - a) as f32 / 1e6;
            let v = (xb - xa) / span;
            let f = ((us.min(b) - a) as f32 / 1e6) / span;
            return (xa + (xb - xa) * f, if us <= b { v } else { Vec2::ZERO });
        }
    }
    (at(n - 1).1, Vec2::ZERO)
}

impl Part {
    /// One semi-implicit Euler step of `dt` seconds toward a driver at `x`
    /// moving at `v`, the lag held within the limit.
    fn step(&mut self, x: Vec2, v: Vec2, dt: f32) {
        if dt <= 0.0 {
            return;
        }
        let k = self.sway.stiffness;
        let c = 2.0 * self.sway.damping * k.sqrt();
        let accel = -k * (self.at - x) - c * (self.speed - v);
        self.speed += accel * dt;
        self.at += self.speed * dt;
        let lag = self.at - x;
        let limit = self.sway.limit;
        if lag.length() > limit {
            let dir = lag.normalize_or_zero();
            self.at = x + dir * limit;
            // What carried it past the limit is lost against it.
            let out = (self.speed - v).dot(dir);
            if out > 0.0 {
                self.speed -= dir * out;
            }
        }
    }
}

/// Each vertex's share of the lag: its distance from the anchor over the
/// farthest vertex's. The anchor is the given point, or the vertex nearest
/// the head's centre `h`.
fn weights(rest: &[Vec2], anchor: Option<Vec2>, h: Vec2) -> Vec<f32> {
    let anchor = anchor.unwrap_or_else(|| {
        rest.iter()
            .copied()
            .min_by(|a, b| a.distance_squared(h).total_cmp(&b.distance_squared(h)))
            .unwrap_or(h)
    });
    let far = rest
        .iter()
        .map(|v| v.distance(anchor))
        .fold(0.0f32, f32::max);
    rest.iter()
        .map(|v| {
            if far > 0.0 {
                v.distance(anchor) / far
            } else {
                0.0
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spring(stiffness: f32, damping: f32) -> Part {
        Part {
            kind: PolygonKind::Free,
            index: 0,
            sway: Sway {
                stiffness,
                damping,
                limit: 1e6,
                anchor: None,
            },
            follows: Follows::Nothing,
            weights: Vec::new(),
            at: Vec2::ZERO,
            speed: Vec2::ZERO,
            lag: Vec2::ZERO,
        }
    }

    /// A step of the driver: the lag rings at the spring's damped
    /// frequency and decays at its damping, as the closed form says.
    #[test]
    fn a_spring_rings_and_settles_as_its_formula_says() {
        let (k, zeta) = (150.0f32, 0.2f32);
        let mut p = spring(k, zeta);
        let x = Vec2::new(10.0, 0.0);
        let w = k.sqrt();
        let wd = w * (1.0 - zeta * zeta).sqrt();
        let mut worst = 0.0f32;
        for i in 1..=4000 {
            p.step(x, Vec2::ZERO, 1e-3);
            let t = i as f32 * 1e-3;
            // Lag from a step of 10: −10·e^(−ζωt)(cos ωd t + ζω/ωd sin ωd t).
            let exact =
                -10.0 * (-zeta * w * t).exp() * ((wd * t).cos() + zeta * w / wd * (wd * t).sin());
            worst = worst.max(((p.at.x - x.x) - exact).abs());
        }
        assert!(worst < 0.15, "within 1.5 % of the step: {worst}");
        assert!(
            (p.at - x).length() < 0.01,
            "settled after 4 s (e^(−ζω·4) = 0.06 % of the step)"
        );
    }

    #[test]
    fn the_limit_holds() {
        let mut p = spring(50.0, 0.1);
        p.sway.limit = 3.0;
        for _ in 0..500 {
            p.step(Vec2::new(100.0, 0.0), Vec2::ZERO, 1e-3);
            assert!((p.at - Vec2::new(100.0, 0.0)).length() <= 3.0 + 1e-3);
        }
    }

    #[test]
    fn weights_grow_from_the_anchor() {
        let vs = [
            Vec2::new(0.0, 10.0),
            Vec2::new(0.0, 20.0),
            Vec2::new(0.0, 30.0),
        ];
        assert_eq!(weights(&vs, None, Vec2::ZERO), vec![0.0, 0.5, 1.0]);
        let w = weights(&vs, Some(Vec2::new(0.0, 30.0)), Vec2::ZERO);
        assert_eq!(w, vec![1.0, 0.5, 0.0]);
    }
}
