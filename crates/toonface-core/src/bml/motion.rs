//! The motion of gaze and head behaviours as functions of time: the BML
//! layer's offsets, added over the base and expression layers (as the
//! speech layer's are). Face behaviours go on the expression layer and
//! speech to the synthesizer; only these need a curve of their own.

use crate::face::Motor;
use crate::protocol::bml::HeadLexeme;

/// The share of a gaze's turn that the head takes when the gaze's
/// influence is NECK or more (the eyes do the rest).
pub const HEAD_SHARE: f32 = 0.6;
/// A `head` behaviour's swing at `amount` 1, in degrees.
pub const HEAD_SWING_DEG: f32 = 20.0;

/// A direction to look or turn, in degrees (the motors' sense: positive
/// toward the viewer's left, and up).
pub type Direction = (f32, f32);

/// What a motion does between its times.
#[derive(Debug, Clone, PartialEq)]
pub enum Kind {
    /// `gaze`: to `to` by ready, held, back by end.
    Gaze { to: Direction, with_head: bool },
    /// `gazeShift`: from `from` (None: no shift) to `to` by end, then held.
    GazeShift {
        from: Option<(Direction, bool)>,
        to: Direction,
        with_head: bool,
    },
    /// `head`: a nod, shake or tilt.
    Head {
        lexeme: HeadLexeme,
        repetition: u32,
        amount: f32,
    },
    /// `headDirectionShift`: from `from` to `to` by end, then held.
    HeadShift {
        from: Option<Direction>,
        to: Direction,
    },
}

/// One motion: its kind and its sync points' times (seconds, the
/// realizer's clock), in the behaviour's order.
#[derive(Debug, Clone, PartialEq)]
pub struct Motion {
    /// The block it belongs to (its serial number) and the behaviour's
    /// index in it.
    pub block: u64,
    pub behaviour: usize,
    pub kind: Kind,
    pub times: Vec<f64>,
    /// A `parametervaluechange` under way.
    pub retune: Option<Retune>,
}

/// A parameter of a running motion going linearly from one value to
/// another between two times (seconds, the realizer's clock).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Retune {
    pub from_t: f64,
    pub to_t: f64,
    pub to: Retuned,
}

/// What a [`Retune`] moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Retuned {
    /// A head motion's amount.
    Amount(f32, f32),
    /// Where a gaze or head turn goes.
    Target(Direction, Direction),
}

/// `x` from 0 at `a` to 1 at `b`, linearly (0 before, 1 after).
fn linear(t: f64, a: f64, b: f64) -> f32 {
    if t >= b || b - a < 1e-9 {
        return if t >= a { 1.0 } else { 0.0 };
    }
    ((t - a) / (b - a)).clamp(0.0, 1.0) as f32
}

/// `x` from 0 at `a` to 1 at `b`, smoothly (0 before, 1 after).
fn ramp(t: f64, a: f64, b: f64) -> f32 {
    if t <= a {
        return 0.0;
    }
    if t >= b || b - a < 1e-9 {
        return 1.0;
    }
    let u = (t - a) / (b - a);
    (u * u * (3.0 - 2.0 * u)) as f32
}

impl Motion {
    /// A head motion's amount at `t`, as a change retunes it.
    pub fn amount(&self, t: f64) -> f32 {
        match (self.retune, &self.kind) {
            (
                Some(Retune {
                    from_t,
                    to_t,
                    to: Retuned::Amount(a, b),
                }),
                _,
            ) => a + (b - a) * linear(t, from_t, to_t),
            (_, Kind::Head { amount, .. }) => *amount,
            _ => 1.0,
        }
    }

    /// Where a gaze or head turn goes at `t`: its target, or between two
    /// as a change retunes it.
    pub fn target(&self, t: f64, to: Direction) -> Direction {
        match self.retune {
            Some(Retune {
                from_t,
                to_t,
                to: Retuned::Target(a, b),
            }) => {
                let w = linear(t, from_t, to_t);
                (a.0 + (b.0 - a.0) * w, a.1 + (b.1 - a.1) * w)
            }
            _ => to,
        }
    }

    /// Whether it is over at `t` (a lasting one never is; a newer one
    /// replaces it).
    pub fn over(&self, t: f64) -> bool {
        let lasting = matches!(self.kind, Kind::GazeShift { .. } | Kind::HeadShift { .. });
        !lasting && self.times.last().is_some_and(|&end| t > end)
    }

    /// How far a gaze is toward its target at `t`, 0..=1.
    pub fn weight(&self, t: f64) -> f32 {
        let k = &self.times;
        match self.kind {
            Kind::Gaze { .. } => ramp(t, k[0], k[1]) * (1.0 - ramp(t, k[2], k[3])),
            _ => ramp(t, k[0], k[k.len() - 1]),
        }
    }

    /// A `head` behaviour's swing at `t`: (turn, nod) degrees.
    pub fn swing(&self, t: f64) -> Direction {
        let Kind::Head {
            lexeme, repetition, ..
        } = self.kind
        else {
            return (0.0, 0.0);
        };
        let k = &self.times;
        let a = HEAD_SWING_DEG * self.amount(t);
        let r = repetition as f64;
        match lexeme {
            HeadLexeme::Tilt => {
                // No roll motor: the head leans by turning and lowering
                // a little, held from ready to relax.
                let w = ramp(t, k[0], k[1]) * (1.0 - ramp(t, k[5], k[6]));
                (-0.5 * a * w, -0.5 * a * w)
            }
            HeadLexeme::Nod => (0.0, -a * strokes(t, k, r, true)),
            HeadLexeme::Shake => (a * strokes(t, k, r, false), 0.0),
        }
    }
}

/// The stroke phase shared by nods and shakes: 0 until strokeStart, out
/// to 1 at stroke, then back to 0 at strokeEnd through `r - 1` more
/// swings: a nod goes down and up each time (0..=1), a shake to one side,
/// the other and back (-1..=1).
fn strokes(t: f64, k: &[f64], r: f64, nod: bool) -> f32 {
    let (s0, s, s1) = (k[2], k[3], k[4]);
    if t <= s0 || t >= s1 {
        return 0.0;
    }
    if t < s {
        return ramp(t, s0, s);
    }
    let v = (t - s) / (s1 - s).max(1e-9);
    let pi = std::f64::consts::PI;
    if nod {
        ((pi * (2.0 * r - 1.0) * v).cos() as f32 + 1.0) / 2.0
    } else {
        (pi * (2.0 * r - 0.5) * v).cos() as f32
    }
}

/// The BML layer's offsets at `t`: `below` is every motor as the layers
/// beneath draw it (base, expression, speech), for turning toward a
/// direction from where the head and eyes are.
pub fn offsets(motions: &[Motion], t: f64, below: &[f32; Motor::COUNT]) -> [f32; Motor::COUNT] {
    let mut out = [0.0; Motor::COUNT];
    let head0 = (below[Motor::Hh.index()], below[Motor::Hv.index()]);
    let eyes0 = (below[Motor::Prh.index()], below[Motor::Prv.index()]);
    // A lasting head direction first, then gaze from the head it leaves.
    let mut head = (0.0, 0.0);
    for m in motions {
        if let Kind::HeadShift { from, to } = m.kind {
            let to = m.target(t, to);
            let w = m.weight(t);
            let f = from.map_or((0.0, 0.0), |f| (f.0 - head0.0, f.1 - head0.1));
            let g = (to.0 - head0.0, to.1 - head0.1);
            head = (f.0 + (g.0 - f.0) * w, f.1 + (g.1 - f.1) * w);
        }
    }
    let base = (head0.0 + head.0, head0.1 + head.1);
    let look = |d: Direction, with_head: bool| -> (Direction, Direction) {
        let turn = (d.0 - base.0, d.1 - base.1);
        let share = if with_head { HEAD_SHARE } else { 0.0 };
        let h = (turn.0 * share, turn.1 * share);
        let e = (turn.0 - h.0 - eyes0.0, turn.1 - h.1 - eyes0.1);
        (h, e)
    };
    let mix = |a: (Direction, Direction), b: (Direction, Direction), w: f32| {
        let l = |x: f32, y: f32| x + (y - x) * w;
        (
            (l(a.0.0, b.0.0), l(a.0.1, b.0.1)),
            (l(a.1.0, b.1.0), l(a.1.1, b.1.1)),
        )
    };
    let zero = ((0.0, 0.0), (0.0, 0.0));
    let mut gaze = zero;
    for m in motions {
        if let Kind::GazeShift {
            from,
            to,
            with_head,
        } = m.kind
        {
            let f = from.map_or(zero, |(d, h)| look(d, h));
            gaze = mix(f, look(m.target(t, to), with_head), m.weight(t));
        }
    }
    for m in motions {
        if let Kind::Gaze { to, with_head } = m.kind {
            gaze = mix(gaze, look(m.target(t, to), with_head), m.weight(t));
        }
    }
    let mut swing = (0.0, 0.0);
    for m in motions {
        let s = m.swing(t);
        swing = (swing.0 + s.0, swing.1 + s.1);
    }
    out[Motor::Hh.index()] = head.0 + gaze.0.0 + swing.0;
    out[Motor::Hv.index()] = head.1 + gaze.0.1 + swing.1;
    for m in [Motor::Prh, Motor::Plh] {
        out[m.index()] = gaze.1.0;
    }
    for m in [Motor::Prv, Motor::Plv] {
        out[m.index()] = gaze.1.1;
    }
    out
}

/// The motors a motion moves (idle lets go of them while it runs).
pub fn motors(kind: &Kind) -> &'static [Motor] {
    const HEAD: &[Motor] = &[Motor::Hh, Motor::Hv];
    const EYES: &[Motor] = &[Motor::Prh, Motor::Plh, Motor::Prv, Motor::Plv];
    const ALL: &[Motor] = &[
        Motor::Hh,
        Motor::Hv,
        Motor::Prh,
        Motor::Plh,
        Motor::Prv,
        Motor::Plv,
    ];
    match kind {
        Kind::Gaze { with_head, .. } | Kind::GazeShift { with_head, .. } => {
            if *with_head {
                ALL
            } else {
                EYES
            }
        }
        Kind::Head { .. } | Kind::HeadShift { .. } => HEAD,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nod(times: Vec<f64>, repetition: u32) -> Motion {
        Motion {
            block: 1,
            behaviour: 0,
            retune: None,
            kind: Kind::Head {
                lexeme: HeadLexeme::Nod,
                repetition,
                amount: 1.0,
            },
            times,
        }
    }

    #[test]
    fn a_nod_is_down_at_its_stroke_and_back_by_its_stroke_end() {
        let m = nod(vec![0.0, 0.1, 0.2, 0.35, 0.5, 0.55, 0.7], 1);
        assert_eq!(m.swing(0.2), (0.0, 0.0));
        assert!((m.swing(0.35).1 + HEAD_SWING_DEG).abs() < 1e-3);
        assert!(m.swing(0.5).1.abs() < 1e-3);
        let mid = m.swing(0.275).1;
        assert!(mid < -1.0 && mid > -HEAD_SWING_DEG, "{mid}");
        // Twice: down, up, down, up.
        let m = nod(vec![0.0, 0.1, 0.2, 0.35, 0.95, 1.0, 1.2], 2);
        assert!(m.swing(0.55).1.abs() < 1e-3);
        assert!((m.swing(0.75).1 + HEAD_SWING_DEG).abs() < 1e-3);
        assert!(m.over(1.3) && !m.over(1.1));
    }

    #[test]
    fn a_gaze_with_the_neck_splits_the_turn_and_comes_back() {
        let g = Motion {
            block: 1,
            behaviour: 0,
            retune: None,
            kind: Kind::Gaze {
                to: (20.0, 10.0),
                with_head: true,
            },
            times: vec![0.0, 0.2, 1.2, 1.4],
        };
        let below = [0.0; Motor::COUNT];
        let at = |t| offsets(std::slice::from_ref(&g), t, &below);
        let o = at(0.5);
        assert!((o[Motor::Hh.index()] - 12.0).abs() < 1e-4);
        assert!((o[Motor::Prh.index()] - 8.0).abs() < 1e-4);
        assert!((o[Motor::Plv.index()] - 4.0).abs() < 1e-4);
        assert_eq!(at(1.5), [0.0; Motor::COUNT]);
        // Eyes only: the pupils take it all, against the head where it is.
        let mut below = below;
        below[Motor::Hh.index()] = 5.0;
        let eyes = Motion {
            kind: Kind::Gaze {
                to: (20.0, 0.0),
                with_head: false,
            },
            ..g
        };
        let o = offsets(&[eyes], 0.5, &below);
        assert_eq!(o[Motor::Hh.index()], 0.0);
        assert!((o[Motor::Prh.index()] - 15.0).abs() < 1e-4);
    }

    #[test]
    fn a_gaze_shift_lasts_and_a_gaze_returns_to_it() {
        let shift = Motion {
            block: 1,
            behaviour: 0,
            retune: None,
            kind: Kind::GazeShift {
                from: None,
                to: (-10.0, 0.0),
                with_head: false,
            },
            times: vec![0.0, 0.4],
        };
        let glance = Motion {
            block: 2,
            behaviour: 0,
            retune: None,
            kind: Kind::Gaze {
                to: (10.0, 0.0),
                with_head: false,
            },
            times: vec![1.0, 1.2, 2.0, 2.2],
        };
        let below = [0.0; Motor::COUNT];
        let both = [shift.clone(), glance];
        let p = |t| offsets(&both, t, &below)[Motor::Prh.index()];
        assert!(!shift.over(100.0));
        assert!((p(0.8) + 10.0).abs() < 1e-4);
        assert!((p(1.5) - 10.0).abs() < 1e-4);
        assert!((p(2.5) + 10.0).abs() < 1e-4);
    }
}
