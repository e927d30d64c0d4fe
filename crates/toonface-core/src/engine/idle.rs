//! The idle layer: what a face does when no one tells it anything. Blinks
//! (log-normal intervals, 17 a minute at rest and 26 while speaking,
//! Bentivoglio 1997; close 100 ms, hold 50 ms, open 150 ms as Live2D's
//! CubismEyeBlink; about 15 % double), breathing (a small head nod and
//! brow lift on two periods that never line up) and gaze (saccades of both
//! pupils, back to the viewer most of the time). A face with ears twitches
//! one now and then (every 7 s or so at liveliness 50: a flick out and
//! down in 70 ms, back in 180 ms), on a random stream of its own so a face
//! without ears idles exactly as it always has.
//!
//! It never fights a client: a motor a client commanded within the yield
//! time is left alone by breathing and gaze (its idle share fades out and,
//! after the yield time, back in). Blinks close the lids from wherever
//! they are and give them back. Seeded, so `record` and tests repeat
//! exactly. Pure: time comes in as milliseconds since the engine started.

use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, LogNormal};

use crate::face::{Design, Motor};

/// How idle behaviour is set up.
#[derive(Debug, Clone, PartialEq)]
pub struct IdleOptions {
    pub on: bool,
    pub seed: u64,
    /// How long a client's command keeps idle motion off its motor.
    pub yield_ms: f64,
    /// 0..=100; 50 is the rates and amplitudes above, 100 twice them.
    pub liveliness: f32,
}

impl Default for IdleOptions {
    fn default() -> IdleOptions {
        IdleOptions {
            on: false,
            seed: 1996,
            yield_ms: 5000.0,
            liveliness: 50.0,
        }
    }
}

/// Mean time between blinks at rest (17 a minute) and while speaking (26).
pub const BLINK_MEAN_MS: f64 = 60_000.0 / 17.0;
pub const BLINK_SPEAKING_MEAN_MS: f64 = 60_000.0 / 26.0;
/// The blink's phases.
pub const CLOSE_MS: f64 = 100.0;
pub const HOLD_MS: f64 = 50.0;
pub const OPEN_MS: f64 = 150.0;
/// The share of blinks followed at once by a second.
pub const DOUBLE: f64 = 0.15;
/// Log-normal shape of the intervals (σ of the log).
const BLINK_SIGMA: f64 = 0.5;
/// Breathing: head nod (degrees) and brow lift (percent), and their
/// periods, whose ratio is not a simple fraction.
const BREATH_NOD_DEG: f32 = 0.5;
const BREATH_BROW_PCT: f32 = 2.0;
const BREATH_NOD_MS: f64 = 3400.0;
const BREATH_BROW_MS: f64 = 3900.0 * 1.0137;
/// Breathing moves in steps this far apart (10 a second): its motion is a
/// fraction of a pixel a loop, too slow to see stepping, and a still face
/// then redraws 10 times a second instead of every loop.
const BREATH_STEP_MS: f64 = 100.0;
/// Share of saccades that return to the viewer.
const TO_VIEWER: f64 = 0.7;
/// An ear twitch: the mean time between them, its flick out and back, and
/// how far (percent) its tip goes out and down; one in four twitches both.
pub const TWITCH_MEAN_MS: f64 = 7000.0;
pub const TWITCH_OUT_MS: f64 = 70.0;
pub const TWITCH_BACK_MS: f64 = 180.0;
const TWITCH_OUT_PCT: f32 = 22.0;
const TWITCH_DOWN_PCT: f32 = 12.0;
const TWITCH_BOTH: f64 = 0.25;

/// An interval to the next blink, in ms, at liveliness factor `k` (1: the
/// means above).
pub fn blink_interval(rng: &mut SmallRng, speaking: bool, k: f64) -> f64 {
    let mean = if speaking {
        BLINK_SPEAKING_MEAN_MS
    } else {
        BLINK_MEAN_MS
    };
    let mu = mean.ln() - BLINK_SIGMA * BLINK_SIGMA / 2.0;
    let d = LogNormal::new(mu, BLINK_SIGMA).expect("a valid log-normal");
    (d.sample(rng) / k.max(0.05)).max(CLOSE_MS + HOLD_MS + OPEN_MS + 100.0)
}

#[derive(Debug, Clone)]
struct Blink {
    next_at: f64,
    started: Option<f64>,
    /// This blink is the second of a double.
    second: bool,
}

#[derive(Debug, Clone)]
struct Gaze {
    from: (f32, f32),
    to: (f32, f32),
    start: f64,
    duration: f64,
    next_at: f64,
}

impl Gaze {
    fn at(&self, t: f64) -> (f32, f32) {
        let f = ((t - self.start) / self.duration).clamp(0.0, 1.0) as f32;
        (
            self.from.0 + (self.to.0 - self.from.0) * f,
            self.from.1 + (self.to.1 - self.from.1) * f,
        )
    }
}

/// The eyes' lids: (upper, lower), right then left.
const LIDS: [(Motor, Motor); 2] = [(Motor::Eru, Motor::Erl), (Motor::Elu, Motor::Ell)];

#[derive(Debug, Clone)]
pub struct Idle {
    options: IdleOptions,
    rng: SmallRng,
    blink: Blink,
    gaze: Gaze,
    phases: (f64, f64),
    /// When a client last commanded each motor.
    commanded: [Option<f64>; Motor::COUNT],
    /// Each motor's share of breathing and gaze, 0..=1.
    weights: [f32; Motor::COUNT],
    offsets: [f32; Motor::COUNT],
    /// Breathing's and ear twitches' share of `offsets` (swaying parts do
    /// not follow them).
    breath: [f32; Motor::COUNT],
    /// How closed the lids are, 0..=1.
    closure: f32,
    viewer: Option<(f32, f32)>,
    /// Where to look instead of the viewer (a stage's face that speaks).
    attention: Option<(f32, f32)>,
    /// The head's share of that look, as it follows the eyes.
    attend_head: (f32, f32),
    last_ms: f64,
    blinks: u64,
    /// Ear twitches, for a face with ears.
    twitch: Option<Twitch>,
}

/// Ear twitches: their own random stream, the next one's time, and the
/// current one's start and ears (right, left).
#[derive(Debug, Clone)]
struct Twitch {
    rng: SmallRng,
    next_at: f64,
    now: Option<(f64, bool, bool)>,
    count: u64,
}

/// The share of an attended direction the head takes (the eyes the rest).
pub const ATTEND_HEAD_SHARE: f32 = 0.5;
/// How quickly the head follows the eyes to an attended face (ms, the time
/// constant of its approach).
pub const ATTEND_HEAD_MS: f64 = 200.0;

impl Idle {
    pub fn new(options: IdleOptions) -> Idle {
        let mut rng = SmallRng::seed_from_u64(options.seed);
        let k = (options.liveliness / 50.0) as f64;
        let next = blink_interval(&mut rng, false, k);
        let tau = std::f64::consts::TAU;
        let phases = (rng.random::<f64>() * tau, rng.random::<f64>() * tau);
        Idle {
            rng,
            blink: Blink {
                next_at: next,
                started: None,
                second: false,
            },
            gaze: Gaze {
                from: (0.0, 0.0),
                to: (0.0, 0.0),
                start: 0.0,
                duration: 1.0,
                next_at: 800.0,
            },
            phases,
            commanded: [None; Motor::COUNT],
            weights: [1.0; Motor::COUNT],
            offsets: [0.0; Motor::COUNT],
            breath: [0.0; Motor::COUNT],
            closure: 0.0,
            viewer: None,
            attention: None,
            attend_head: (0.0, 0.0),
            last_ms: 0.0,
            blinks: 0,
            twitch: None,
            options,
        }
    }

    /// The face has ears: they twitch now and then while idle life is on.
    pub fn with_ears(mut self) -> Idle {
        let mut rng = SmallRng::seed_from_u64(self.options.seed ^ 0xea25);
        let next_at = rng.random_range(0.3..1.0) * TWITCH_MEAN_MS;
        self.twitch = Some(Twitch {
            rng,
            next_at,
            now: None,
            count: 0,
        });
        self
    }

    /// Ear twitches started so far.
    pub fn twitches(&self) -> u64 {
        self.twitch.as_ref().map_or(0, |t| t.count)
    }

    pub fn on(&self) -> bool {
        self.options.on
    }

    pub fn set_on(&mut self, on: bool) {
        if on && !self.options.on {
            self.blink.next_at = self.last_ms + 1000.0;
            self.gaze.next_at = self.last_ms + 500.0;
        }
        self.options.on = on;
    }

    pub fn liveliness(&self) -> f32 {
        self.options.liveliness
    }

    pub fn set_liveliness(&mut self, l: f32) {
        self.options.liveliness = l.clamp(0.0, 100.0);
    }

    pub fn viewer(&self) -> Option<(f32, f32)> {
        self.viewer
    }

    pub fn set_viewer(&mut self, v: Option<(f32, f32)>) {
        self.viewer = v;
    }

    /// Looks at `at` (degrees, as the viewer) while idle life is on: the
    /// eyes at once, the head following; None: back to the viewer.
    pub fn set_attention(&mut self, at: Option<(f32, f32)>) {
        self.attention = at;
    }

    pub fn attention(&self) -> Option<(f32, f32)> {
        self.attention
    }

    /// Blinks started so far.
    pub fn blinks(&self) -> u64 {
        self.blinks
    }

    /// A client commanded `m` at `now_ms`: idle lets go of it at once.
    pub fn commanded(&mut self, m: Motor, now_ms: f64) {
        self.commanded[m.index()] = Some(now_ms);
        self.weights[m.index()] = 0.0;
        self.offsets[m.index()] = 0.0;
    }

    fn k(&self) -> f64 {
        (self.options.liveliness / 50.0) as f64
    }

    /// Advances to `now_ms`. `head` is the head's (turn, nod) as drawn
    /// below this layer, for keeping eye contact with the viewer.
    pub fn tick(&mut self, now_ms: f64, speaking: bool, head: (f32, f32)) {
        let dt = (now_ms - self.last_ms).max(0.0);
        self.last_ms = now_ms;
        self.weigh(now_ms, dt);
        self.offsets = [0.0; Motor::COUNT];
        self.breath = [0.0; Motor::COUNT];
        let lively = self.options.on && self.k() > 0.0;
        self.closure = if lively {
            self.blink(now_ms, speaking)
        } else {
            self.blink.started = None;
            0.0
        };
        // Eye contact holds with idle behaviour off too: the viewer was
        // asked for.
        let attending = self.attention.filter(|_| lively);
        let goal = attending.map_or((0.0, 0.0), |(x, y)| {
            (x * ATTEND_HEAD_SHARE, y * ATTEND_HEAD_SHARE)
        });
        let follow = 1.0 - (-dt / ATTEND_HEAD_MS).exp() as f32;
        let h = &mut self.attend_head;
        *h = (h.0 + (goal.0 - h.0) * follow, h.1 + (goal.1 - h.1) * follow);
        let turned = (head.0 + h.0, head.1 + h.1);
        let (cx, cy) = match attending.or(self.viewer) {
            // The eyes turn toward the viewer (or the face attended) and
            // against the head (both in the motors' sense: positive toward
            // the viewer's left, and up).
            Some((vx, vy)) => (vx - turned.0, vy - turned.1),
            None => (0.0, 0.0),
        };
        let (hx, hy) = self.attend_head;
        self.add(Motor::Hh, hx);
        self.add(Motor::Hv, hy);
        let (mut x, mut y) = (0.0, 0.0);
        if lively {
            let k = self.k() as f32;
            let tau = std::f64::consts::TAU;
            let breath_ms = (now_ms / BREATH_STEP_MS).floor() * BREATH_STEP_MS;
            let nod = (tau * breath_ms / BREATH_NOD_MS + self.phases.0).sin() as f32;
            let lift = (tau * breath_ms / BREATH_BROW_MS + self.phases.1).sin() as f32;
            self.breathe(Motor::Hv, BREATH_NOD_DEG * k * nod);
            // The six brow motors come first in the scheme.
            for &m in &Motor::ALL[..6] {
                self.breathe(m, BREATH_BROW_PCT * k * lift);
            }
            (x, y) = self.saccades(now_ms);
            self.twitch(now_ms);
        }
        for m in [Motor::Prh, Motor::Plh] {
            self.add(m, cx + x);
        }
        for m in [Motor::Prv, Motor::Plv] {
            self.add(m, cy + y);
        }
    }

    /// Starts, shapes and ends ear twitches.
    fn twitch(&mut self, now_ms: f64) {
        let k = self.k();
        let Some((f, right, left)) = self.twitch.as_mut().and_then(|t| t.at(now_ms, k)) else {
            return;
        };
        // Out is toward −x for the right ear, +x for the left.
        if right {
            self.breathe(Motor::Earh, -TWITCH_OUT_PCT * f);
            self.breathe(Motor::Earv, -TWITCH_DOWN_PCT * f);
        }
        if left {
            self.breathe(Motor::Ealh, TWITCH_OUT_PCT * f);
            self.breathe(Motor::Ealv, -TWITCH_DOWN_PCT * f);
        }
    }

    /// Breathing's (or a twitch's) part: an offset like the others, and
    /// kept apart.
    fn breathe(&mut self, m: Motor, v: f32) {
        let i = m.index();
        let before = self.offsets[i];
        self.add(m, v);
        self.breath[i] += self.offsets[i] - before;
    }

    fn add(&mut self, m: Motor, v: f32) {
        self.offsets[m.index()] += v * self.weights[m.index()];
    }

    /// Keeps each motor a client commanded out of breathing and gaze for
    /// the yield time, then fades it back in over a second.
    fn weigh(&mut self, now_ms: f64, dt: f64) {
        for m in Motor::ALL {
            let i = m.index();
            let yielding = self.commanded[i].is_some_and(|t| now_ms - t < self.options.yield_ms);
            let w = &mut self.weights[i];
            *w = if yielding {
                0.0
            } else {
                (*w + (dt / 1000.0) as f32).min(1.0)
            };
        }
    }

    /// The lids' closure now, starting and ending blinks.
    fn blink(&mut self, now_ms: f64, speaking: bool) -> f32 {
        let b = &mut self.blink;
        if b.started.is_none() && now_ms >= b.next_at {
            b.started = Some(now_ms);
            self.blinks += 1;
        }
        let Some(start) = b.started else { return 0.0 };
        let t = now_ms - start;
        if t < CLOSE_MS {
            return (t / CLOSE_MS) as f32;
        }
        if t < CLOSE_MS + HOLD_MS {
            return 1.0;
        }
        if t < CLOSE_MS + HOLD_MS + OPEN_MS {
            return 1.0 - ((t - CLOSE_MS - HOLD_MS) / OPEN_MS) as f32;
        }
        b.started = None;
        if !b.second && self.rng.random::<f64>() < DOUBLE {
            b.second = true;
            b.next_at = now_ms + self.rng.random_range(60.0..140.0);
        } else {
            b.second = false;
            let k = (self.options.liveliness / 50.0) as f64;
            // Intervals run from one blink's start to the next's.
            b.next_at = start + blink_interval(&mut self.rng, speaking, k);
        }
        0.0
    }

    /// Where the saccades have the eyes now (degrees from straight ahead).
    fn saccades(&mut self, now_ms: f64) -> (f32, f32) {
        if now_ms >= self.gaze.next_at {
            let k = self.k();
            let from = self.gaze.at(now_ms);
            let to = if self.rng.random::<f64>() < TO_VIEWER {
                (0.0, 0.0)
            } else {
                let a = self.rng.random_range(0.0..std::f32::consts::TAU);
                let r = self.rng.random_range(1.0..5.0) * k as f32;
                (r * a.cos(), r * a.sin() * 0.6)
            };
            self.gaze = Gaze {
                from,
                to,
                start: now_ms,
                duration: self.rng.random_range(20.0..50.0),
                next_at: now_ms + self.rng.random_range(500.0..4000.0) / k.max(0.05),
            };
        }
        self.gaze.at(now_ms)
    }

    /// Idle's offset for every motor (breathing and gaze).
    pub fn offsets(&self) -> &[f32; Motor::COUNT] {
        &self.offsets
    }

    /// Breathing's and ear twitches' share of [`Idle::offsets`], which
    /// swaying parts leave alone: breathing is a slow nod in steps a tenth
    /// of a second apart (they would tremble at its steps, and a still
    /// face would never be still), and a lightly damped ear would ring for
    /// seconds after every twitch, so an idle face would redraw as if it
    /// were always moving.
    pub fn breathing(&self) -> &[f32; Motor::COUNT] {
        &self.breath
    }

    /// `drawn`'s lids with the blink applied: each upper lid moves toward
    /// its lower lid by the closure, from wherever the layers below put it.
    pub fn blink_lids(&self, design: &Design, drawn: &mut [f32; Motor::COUNT]) {
        if self.closure <= 0.0 {
            return;
        }
        for (upper, lower) in LIDS {
            let closed = closed_upper(design, upper, lower, drawn[lower.index()]);
            let v = &mut drawn[upper.index()];
            if closed < *v {
                *v += (closed - *v) * self.closure;
            }
        }
    }
}

impl Twitch {
    /// How far out the twitch is at `now_ms` (0..=1) and which ears, or
    /// None between twitches; starts and ends them.
    fn at(&mut self, now_ms: f64, k: f64) -> Option<(f32, bool, bool)> {
        let t = self;
        if t.now.is_none() && now_ms >= t.next_at {
            let both = t.rng.random::<f64>() < TWITCH_BOTH;
            let right = both || t.rng.random::<bool>();
            t.now = Some((now_ms, right, both || !right));
            t.count += 1;
        }
        let (start, right, left) = t.now?;
        let e = now_ms - start;
        let f = if e < TWITCH_OUT_MS {
            e / TWITCH_OUT_MS
        } else if e < TWITCH_OUT_MS + TWITCH_BACK_MS {
            1.0 - (e - TWITCH_OUT_MS) / TWITCH_BACK_MS
        } else {
            t.now = None;
            let mean = TWITCH_MEAN_MS / k.max(0.05);
            t.next_at = now_ms + mean * t.rng.random_range(0.4..1.6);
            return None;
        };
        Some((f as f32, right, left))
    }
}

/// The upper lid's value (percent) that puts it on the lower lid at
/// `lower_pct`, within the upper lid's range.
pub fn closed_upper(design: &Design, upper: Motor, lower: Motor, lower_pct: f32) -> f32 {
    let (u, l) = (design.limits(upper), design.limits(lower));
    let lower_y = l.min + (l.max - l.min) * lower_pct / 100.0;
    let span = u.max - u.min;
    if span.abs() < f32::EPSILON {
        return 0.0;
    }
    ((lower_y - u.min) / span * 100.0).clamp(0.0, 100.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blink_intervals_have_the_published_means() {
        let mut rng = SmallRng::seed_from_u64(7);
        for (speaking, mean) in [(false, BLINK_MEAN_MS), (true, BLINK_SPEAKING_MEAN_MS)] {
            let n = 10_000;
            let sum: f64 = (0..n)
                .map(|_| blink_interval(&mut rng, speaking, 1.0))
                .sum();
            let got = sum / n as f64;
            eprintln!(
                "blink intervals, speaking {speaking}: mean {got:.0} ms over {n} (target {mean:.0})"
            );
            assert!(
                (got - mean).abs() < mean * 0.1,
                "speaking {speaking}: mean {got:.0} ms, target {mean:.0}"
            );
        }
    }

    fn on(seed: u64) -> Idle {
        Idle::new(IdleOptions {
            on: true,
            seed,
            ..IdleOptions::default()
        })
    }

    #[test]
    fn blinks_close_for_300_ms_and_some_are_double() {
        let mut idle = on(3);
        let (mut closed_ms, mut doubles, mut last_end) = (0.0, 0, f64::MIN);
        let mut was = 0.0f32;
        let mut t = 0.0;
        let mut shapes = Vec::new();
        while t < 3_600_000.0 {
            idle.tick(t, false, (0.0, 0.0));
            let c = idle.closure;
            if c > 0.0 {
                closed_ms += 10.0;
            }
            if was == 0.0 && c > 0.0 && t - last_end < 200.0 {
                doubles += 1;
            }
            if was > 0.0 && c == 0.0 {
                last_end = t;
            }
            if idle.blinks() == 1 {
                shapes.push(c);
            }
            was = c;
            t += 10.0;
        }
        let blinks = idle.blinks();
        let per_minute = blinks as f64 / 60.0;
        // About 17 a minute, plus the doubles.
        assert!((16.0..23.0).contains(&per_minute), "{per_minute} a minute");
        let share = doubles as f64 / (blinks - doubles) as f64;
        eprintln!(
            "an hour of idle: {blinks} blinks ({per_minute:.1} a minute), double share {share:.3}, closed {:.0} ms a blink",
            closed_ms / blinks as f64
        );
        assert!((0.10..0.20).contains(&share), "double share {share}");
        // Each blink: 10 ms steps of closing 100, holding 50, opening 150.
        assert!(
            (closed_ms / blinks as f64 - 300.0).abs() < 15.0,
            "{closed_ms}"
        );
        let peak = shapes.iter().cloned().fold(0.0, f32::max);
        assert_eq!(peak, 1.0, "the lids close fully");
    }

    #[test]
    fn breathing_moves_ten_times_a_second() {
        let mut idle = on(7);
        let mut changes = 0;
        let mut last = f32::NAN;
        // Ten seconds of 10 ms loops.
        for k in 0..1000 {
            idle.tick(k as f64 * 10.0, false, (0.0, 0.0));
            let hv = idle.offsets()[Motor::Hv.index()];
            changes += (hv != last) as usize;
            last = hv;
        }
        assert!((95..=101).contains(&changes), "{changes} changes in 10 s");
    }

    #[test]
    fn a_commanded_motor_is_left_alone_for_the_yield_time() {
        let mut idle = on(5);
        idle.commanded(Motor::Prh, 0.0);
        let mut moved_after = false;
        for k in 0..1000 {
            let t = k as f64 * 10.0;
            idle.tick(t, false, (0.0, 0.0));
            let prh = idle.offsets()[Motor::Prh.index()];
            if t < 5000.0 {
                assert_eq!(prh, 0.0, "at {t} ms");
                assert_ne!(idle.offsets()[Motor::Hv.index()], 0.0, "others breathe");
            }
            moved_after |= t > 6500.0 && prh != 0.0;
        }
        assert!(moved_after, "gaze comes back after the yield time");
    }

    #[test]
    fn the_same_seed_repeats_and_off_is_still() {
        let run = |seed| {
            let mut idle = on(seed);
            (0..500)
                .map(|k| {
                    idle.tick(k as f64 * 16.0, false, (0.0, 0.0));
                    (idle.offsets()[Motor::Plh.index()], idle.closure)
                })
                .collect::<Vec<_>>()
        };
        assert_eq!(run(11), run(11));
        assert_ne!(run(11), run(12));
        let mut off = Idle::new(IdleOptions::default());
        for k in 0..500 {
            off.tick(k as f64 * 16.0, false, (0.0, 0.0));
            assert!(off.offsets().iter().all(|v| *v == 0.0) && off.closure == 0.0);
        }
        // Off, the eyes still find a viewer who was pointed out.
        off.set_viewer(Some((8.0, 0.0)));
        off.tick(9000.0, false, (0.0, 0.0));
        assert_eq!(off.offsets()[Motor::Plh.index()], 8.0);
    }

    #[test]
    fn the_eyes_keep_contact_with_the_viewer_while_the_head_turns() {
        let mut idle = Idle::new(IdleOptions {
            on: true,
            liveliness: 0.001,
            ..IdleOptions::default()
        });
        idle.set_viewer(Some((10.0, -5.0)));
        idle.tick(16.0, false, (20.0, 4.0));
        let o = idle.offsets();
        assert!(
            (o[Motor::Prh.index()] + 10.0).abs() < 0.1,
            "{}",
            o[Motor::Prh.index()]
        );
        assert!((o[Motor::Plv.index()] + 9.0).abs() < 0.1);
    }
}
