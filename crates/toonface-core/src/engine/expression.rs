//! The expression layer: the expressions (and ad-hoc action-unit
//! combinations) that clients set with `@`, each blending to its intensity
//! in slices as motor commands do; their offsets add up.

use crate::face::Motor;
use crate::scheduler::{Ease, Ramp, slices};

/// One expression on the face.
#[derive(Debug, Clone)]
struct Active {
    name: String,
    /// Offsets at full intensity.
    offsets: Vec<(Motor, f32)>,
    /// Its intensity, 0..=1.
    intensity: Ramp,
}

/// What `? state` shows of one.
#[derive(Debug, Clone, PartialEq)]
pub struct Shown {
    pub name: String,
    /// Percent, now and where it is going.
    pub intensity: f32,
    pub target: f32,
}

#[derive(Debug, Clone)]
pub struct Expressions {
    loop_us: u64,
    active: Vec<Active>,
}

impl Expressions {
    pub fn new(loop_us: u64) -> Expressions {
        Expressions {
            loop_us,
            active: Vec::new(),
        }
    }

    /// Blends `name` (with these full-intensity offsets) to `target`
    /// (0..=1) over `duration_ms`; returns the slices. A name already on
    /// the face blends from where it is.
    pub fn set(
        &mut self,
        name: &str,
        offsets: Vec<(Motor, f32)>,
        target: f32,
        duration_ms: f64,
        ease: Ease,
    ) -> u32 {
        let n = slices(self.loop_us, duration_ms);
        let target = target.clamp(0.0, 1.0);
        match self.active.iter_mut().find(|a| a.name == name) {
            Some(a) => {
                a.offsets = offsets;
                a.intensity.to(target, n, ease);
            }
            None => {
                let mut intensity = Ramp::at(0.0);
                intensity.to(target, n, ease);
                self.active.push(Active {
                    name: name.to_string(),
                    offsets,
                    intensity,
                });
            }
        }
        n
    }

    /// Puts `name` at `value` (0..=1) at once, from where a blend may
    /// start.
    pub fn jump(&mut self, name: &str, offsets: Vec<(Motor, f32)>, value: f32) {
        let intensity = Ramp::at(value.clamp(0.0, 1.0));
        match self.active.iter_mut().find(|a| a.name == name) {
            Some(a) => {
                a.offsets = offsets;
                a.intensity = intensity;
            }
            None => self.active.push(Active {
                name: name.to_string(),
                offsets,
                intensity,
            }),
        }
    }

    /// One slice of every blend; an expression that has blended out is
    /// gone.
    pub fn step(&mut self) {
        for a in &mut self.active {
            a.intensity.step();
        }
        self.active
            .retain(|a| a.intensity.pending() > 0 || a.intensity.value() != 0.0);
    }

    /// The layer's offset for every motor.
    pub fn offsets(&self) -> [f32; Motor::COUNT] {
        let mut out = [0.0; Motor::COUNT];
        for a in &self.active {
            for &(m, v) in &a.offsets {
                out[m.index()] += v * a.intensity.value();
            }
        }
        out
    }

    pub fn shown(&self) -> Vec<Shown> {
        self.active
            .iter()
            .map(|a| Shown {
                name: a.name.clone(),
                intensity: (a.intensity.value() * 1000.0).round() / 10.0,
                target: (a.intensity.target() * 1000.0).round() / 10.0,
            })
            .collect()
    }

    pub fn busy(&self) -> bool {
        self.active.iter().any(|a| a.intensity.pending() > 0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expressions_blend_add_and_leave() {
        let mut e = Expressions::new(10_000);
        let smile = vec![(Motor::Mrv, 40.0), (Motor::Mlv, 40.0)];
        assert_eq!(e.set("happy", smile, 0.5, 100.0, Ease::Linear), 10);
        let brows = vec![(Motor::Brm, 20.0), (Motor::Mrv, -10.0)];
        e.set("1", brows, 1.0, 0.0, Ease::Linear);
        e.step();
        let o = e.offsets();
        assert!((o[Motor::Mrv.index()] - (40.0 * 0.05 - 10.0)).abs() < 1e-4);
        assert_eq!(o[Motor::Brm.index()], 20.0);
        for _ in 0..9 {
            e.step();
        }
        assert_eq!(e.offsets()[Motor::Mlv.index()], 20.0);
        // 0 removes it, once blended out.
        e.set("happy", vec![(Motor::Mlv, 40.0)], 0.0, 20.0, Ease::Linear);
        e.step();
        assert_eq!(e.shown().len(), 2);
        e.step();
        assert_eq!(e.shown().len(), 1);
        assert_eq!(e.offsets()[Motor::Mlv.index()], 0.0);
    }
}
