//! What the engine answers to `? state`, `? motors` and `? stats`, as the
//! JSON answers of [`crate::protocol::json`].

use super::Engine;
use crate::protocol::json::{
    ExpressionInfo, ExpressionNow, Expressions, IdleStatus, MotorInfo, MotorNow, Motors, State,
    Stats, UnitInfo, short,
};

impl Engine<'_> {
    /// `? state`, but for its `clients`, which the stage fills in.
    pub fn state(&self) -> State {
        let drawn = self.motors();
        let motors = self
            .face
            .design()
            .motor_list()
            .map(|m| {
                let r = self.scheduler.report(m);
                let layers = self
                    .layers(m)
                    .into_iter()
                    .map(|(name, v)| (name.to_string(), short(v)));
                MotorNow {
                    code: m,
                    cp: m.point_number(),
                    dir: m.direction().number(),
                    layers: layers.collect(),
                    pending: r.pending.into(),
                    target: short(r.target),
                    value: short(drawn.get(m)),
                }
            })
            .collect();
        let expressions = self.expressions.shown().into_iter().map(|e| ExpressionNow {
            intensity: short(e.intensity),
            name: e.name,
            target: short(e.target),
        });
        State {
            clients: 0,
            expressions: expressions.collect(),
            face: self.name.clone(),
            frame: self.frame,
            idle: IdleStatus {
                blinks: self.idle.blinks(),
                liveliness: short(self.idle.liveliness()),
                on: self.idle.on(),
                viewer: self.idle.viewer().map(|(x, y)| [short(x), short(y)]),
            },
            late: self.clock.late(),
            loop_ms: self.loop_ms(),
            motors,
            speech: self.speaker.status(),
        }
    }

    pub(super) fn loop_ms(&self) -> f64 {
        self.scheduler.loop_us() as f64 / 1000.0
    }

    /// `? motors`.
    pub fn motors_reply(&self) -> Motors {
        let d = self.face.design();
        let motors = d
            .motor_list()
            .map(|m| {
                let (lo, hi) = d.command_range(m);
                MotorInfo {
                    code: m,
                    cp: m.point_number(),
                    dir: m.direction().number(),
                    max: short(hi),
                    min: short(lo),
                    name: m.description().to_string(),
                    rest: short(d.limits(m).rest),
                    unit: m.unit().name().to_string(),
                }
            })
            .collect();
        Motors {
            face: self.name.clone(),
            motors,
            title: self.face.name().to_string(),
        }
    }

    /// `? expressions`.
    pub fn expressions_reply(&self) -> Expressions {
        let facs = &self.face.design().facs;
        let units = facs.units.values().map(|u| UnitInfo {
            au: u.number,
            name: u.name.clone(),
            offsets: u
                .offsets
                .iter()
                .map(|(m, v)| (m.code().to_string(), short(*v)))
                .collect(),
        });
        // The basic ones first, in the order of the EMFACS list, then the
        // face's own.
        let mut named: Vec<_> = facs.expressions.iter().collect();
        let rank = |name: &str| {
            crate::face::facs::EXPRESSIONS
                .iter()
                .position(|e| e.0 == name)
                .unwrap_or(usize::MAX)
        };
        named.sort_by_key(|(name, _)| rank(name));
        let expressions = named.into_iter().map(|(name, c)| ExpressionInfo {
            name: name.clone(),
            units: c.to_string(),
        });
        Expressions {
            expressions: expressions.collect(),
            face: self.name.clone(),
            title: self.face.name().to_string(),
            units: units.collect(),
        }
    }

    /// `? stats`, but for its `clients`, `peers` and `dropped_replies`,
    /// which the stage fills in.
    pub fn stats(&self) -> Stats {
        let uptime = self.now.saturating_duration_since(self.started);
        Stats {
            clients: 0,
            peers: Vec::new(),
            dropped_replies: 0,
            errors: self.errors,
            frame: self.frame,
            jitter_ms: self.clock.jitter_ms().percentiles(),
            late: self.clock.late(),
            latency_ms: self.latency_ms.percentiles(),
            loop_ms: self.loop_ms(),
            records: self.records,
            render_ms: self.render_ms.percentiles(),
            uptime_s: (uptime.as_secs_f64() * 10.0).round() / 10.0,
        }
    }
}
