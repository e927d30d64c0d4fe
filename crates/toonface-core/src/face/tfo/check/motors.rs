//! Checking the motors: control points, ranges and rests (percent or
//! degrees), the chain order of a feature's points, FACS and visemes.

use glam::Vec2;
use std::collections::BTreeMap;

use super::{
    ActionUnit, Check, Combination, ControlPoint, Direction, Facs, Feature, MAX_DEGREES, Motor,
    MotorLimits, Part, Parts, RawFile, RawMotor, RawXy, S, Unit, span,
};

impl Check {
    /// The scheme's FACS table with the file's `[facs]` and
    /// `[expressions]` applied.
    pub(super) fn facs(&mut self, raw: &RawFile, parts: Parts) -> Facs {
        let mut facs = Facs::scheme_for(parts);
        for (key, offsets) in raw.facs.iter().flat_map(|t| t.get_ref()) {
            let number = match key.get_ref().parse::<u8>() {
                Ok(n) if (1..=199).contains(&n) => n,
                _ => {
                    self.problem(
                        span(key),
                        format!(
                            "[facs] keys are action unit numbers, 1 to 199 (101 and up: ear action descriptors), not {:?}",
                            key.get_ref()
                        ),
                    );
                    continue;
                }
            };
            let mut list = Vec::new();
            for (code, v) in offsets.get_ref() {
                let Ok(motor) = Motor::parse(code.get_ref()) else {
                    self.problem(
                        span(code),
                        format!("AU {number}: {:?} is not a motor code", code.get_ref()),
                    );
                    continue;
                };
                let x = *v.get_ref();
                if !x.is_finite() || x.abs() > 360.0 {
                    self.problem(
                        span(v),
                        format!("AU {number}: the offset of {motor} must be within ±360, not {x}"),
                    );
                    continue;
                }
                list.push((motor, x as f32));
            }
            list.sort_by_key(|(m, _)| m.index());
            let name = facs
                .units
                .get(&number)
                .map_or_else(|| format!("action unit {number}"), |u| u.name.clone());
            let unit = ActionUnit {
                number,
                name,
                offsets: list,
            };
            facs.units.insert(number, unit);
        }
        for (name, units) in raw.expressions.iter().flat_map(|t| t.get_ref()) {
            let n = name.get_ref();
            let plain = n
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_' || c == '-');
            if n.is_empty() || !plain || n.starts_with(|c: char| c.is_ascii_digit()) {
                self.problem(
                    span(name),
                    format!(
                        "expression names are lower case letters, digits, _ and -, starting with a letter, not {n:?}"
                    ),
                );
                continue;
            }
            match Combination::parse(units.get_ref()) {
                Ok(c) => match facs.offsets(&c) {
                    Ok(_) => {
                        facs.expressions.insert(n.clone(), c);
                    }
                    Err(au) => self.problem(
                        span(units),
                        format!("expression {n}: AU {au} is not in the face's [facs] table"),
                    ),
                },
                Err(e) => self.problem(span(units), format!("expression {n}: {e}")),
            }
        }
        facs
    }

    /// The `[visemes]` table: letters to mouth motor offsets.
    pub(super) fn visemes(&mut self, raw: &RawFile) -> BTreeMap<char, Vec<(Motor, f32)>> {
        let mut out = BTreeMap::new();
        let mouth = [Motor::Mb, Motor::Mrh, Motor::Mrv, Motor::Mlh, Motor::Mlv];
        for (key, offsets) in raw.visemes.iter().flat_map(|t| t.get_ref()) {
            let letter = match key.get_ref().as_str() {
                k @ ("A" | "B" | "C" | "D" | "E" | "F" | "G" | "H" | "X") => {
                    k.chars().next().unwrap_or('X')
                }
                k => {
                    self.problem(
                        span(key),
                        format!("[visemes] keys are the visemes A to H and X, not {k:?}"),
                    );
                    continue;
                }
            };
            let mut list = Vec::new();
            for (code, v) in offsets.get_ref() {
                let motor = Motor::parse(code.get_ref())
                    .ok()
                    .filter(|m| mouth.contains(m));
                let Some(motor) = motor else {
                    self.problem(
                        span(code),
                        format!(
                            "viseme {letter}: {:?} is not a mouth motor (Mb, Mrh, Mrv, Mlh, Mlv)",
                            code.get_ref()
                        ),
                    );
                    continue;
                };
                let x = *v.get_ref();
                if !x.is_finite() || x.abs() > 100.0 {
                    self.problem(
                        span(v),
                        format!(
                            "viseme {letter}: the offset of {motor} must be within ±100, not {x}"
                        ),
                    );
                    continue;
                }
                list.push((motor, x as f32));
            }
            list.sort_by_key(|(m, _)| m.index());
            out.insert(letter, list);
        }
        out
    }

    /// The `[points]` table: every point of the paper's features, and all
    /// or none of each further part's ([`Part`]). Returns the points and
    /// the parts the file gives.
    pub(super) fn points(
        &mut self,
        raw: &S<BTreeMap<S<String>, S<RawXy>>>,
    ) -> Option<([Vec2; ControlPoint::COUNT], Parts)> {
        let mut points = [None; ControlPoint::COUNT];
        for (key, value) in raw.get_ref() {
            match ControlPoint::from_code(key.get_ref()) {
                Some(p) => points[p.index()] = Some(self.xy(value, &format!("control point {p}"))),
                None => {
                    let known: Vec<&str> = ControlPoint::ALL.iter().map(|p| p.code()).collect();
                    self.problem(
                        span(key),
                        format!(
                            "unknown control point {:?}; the control points are {}",
                            key.get_ref(),
                            known.join(", ")
                        ),
                    );
                }
            }
        }
        let mut parts = Parts::default();
        for part in Part::OPTIONAL {
            parts.set(part, part.points().any(|p| points[p.index()].is_some()));
        }
        let missing: Vec<&str> = ControlPoint::ALL
            .iter()
            .filter(|p| parts.has(p.part()) && points[p.index()].is_none())
            .map(|p| p.code())
            .collect();
        if !missing.is_empty() {
            let partial = Part::OPTIONAL
                .into_iter()
                .filter(|part| {
                    parts.has(*part) && part.points().any(|p| points[p.index()].is_none())
                })
                .map(|part| {
                    let all: Vec<&str> = part.points().map(ControlPoint::code).collect();
                    format!(
                        " (a face with {} gives all of {})",
                        part.noun(),
                        all.join(", ")
                    )
                })
                .collect::<String>();
            self.problem(
                span(raw),
                format!(
                    "[points] is missing control point(s) {}{partial}",
                    missing.join(", ")
                ),
            );
            return None;
        }
        Some((points.map(|p| p.unwrap_or_default()), parts))
    }

    pub(super) fn motors(
        &mut self,
        raw: &S<BTreeMap<S<String>, S<RawMotor>>>,
        raw_points: &S<BTreeMap<S<String>, S<RawXy>>>,
        points: &Option<([Vec2; ControlPoint::COUNT], Parts)>,
    ) -> Option<[MotorLimits; Motor::COUNT]> {
        // A part the file does not give (or whose points are wrong) has no
        // motors to check; its limits stay unused.
        let parts = points.as_ref().map(|p| p.1);
        let points = points.as_ref().map(|p| p.0);
        let mut motors = [None; Motor::COUNT];
        for (key, value) in raw.get_ref() {
            // Exact codes only in files, so a file reads the same everywhere.
            let m = match Motor::parse_exact(key.get_ref()) {
                Ok(m) => m,
                Err(e) => {
                    self.problem(span(key), e.to_string());
                    continue;
                }
            };
            if parts.is_some_and(|parts| !parts.has(m.part())) {
                let needed: Vec<&str> = m.part().points().map(ControlPoint::code).collect();
                self.problem(
                    span(key),
                    format!(
                        "motor {m} moves the {}, but [points] does not give its points: \
                         add {} there, or leave the {} out",
                        m.part().name(),
                        needed.join(", "),
                        m.part().name()
                    ),
                );
                continue;
            }
            let v = value.get_ref();
            let min = self.number(&v.min, &format!("{m} min"));
            let max = self.number(&v.max, &format!("{m} max"));
            if min >= max {
                self.problem(
                    span(&v.min),
                    format!("motor {m}: min ({min}) must be less than max ({max})"),
                );
                continue;
            }
            let rest = match m.unit() {
                Unit::Percent => self.percent_rest(m, v, value, (min, max), raw_points, &points),
                Unit::Degrees => self.degrees_rest(m, v, value, (min, max)),
            };
            let Some(rest) = rest else { continue };
            motors[m.index()] = Some(MotorLimits { min, max, rest });
        }
        let parts = parts?;
        let wanted = |m: &Motor| parts.has(m.part());
        let missing: Vec<&str> = Motor::ALL
            .iter()
            .filter(|m| {
                wanted(m) && motors[m.index()].is_none() && !raw.get_ref().contains_key(m.code())
            })
            .map(|m| m.code())
            .collect();
        if !missing.is_empty() {
            self.problem(
                span(raw),
                format!("[motors] is missing motor(s) {}", missing.join(", ")),
            );
        }
        if Motor::ALL
            .iter()
            .any(|m| wanted(m) && motors[m.index()].is_none())
        {
            return None;
        }
        Some(motors.map(|m| {
            m.unwrap_or(MotorLimits {
                min: 0.0,
                max: 1.0,
                rest: 0.0,
            })
        }))
    }

    /// A percent motor rests where its control point is drawn, which must
    /// be inside its range; the rest is then in percent.
    pub(super) fn percent_rest(
        &mut self,
        m: Motor,
        v: &RawMotor,
        value: &S<RawMotor>,
        (min, max): (f32, f32),
        raw_points: &S<BTreeMap<S<String>, S<RawXy>>>,
        points: &Option<[Vec2; ControlPoint::COUNT]>,
    ) -> Option<f32> {
        if let Some(r) = &v.rest {
            self.problem(
                span(r),
                format!(
                    "motor {m} rests where control point {} is drawn; \
                     give no rest here, move the point instead",
                    m.point()
                ),
            );
        }
        let p = points.as_ref()?[m.point().index()];
        let (at, axis) = match m.direction() {
            Direction::Horizontal => (p.x, "x"),
            Direction::Vertical => (p.y, "y"),
        };
        if at < min || at > max {
            let point_span = raw_points
                .get_ref()
                .get(m.point().code())
                .map(span)
                .unwrap_or_else(|| span(value));
            self.problem(
                point_span,
                format!(
                    "control point {} rests at {axis} = {at}, outside motor {m}'s range \
                     {min} to {max}; move the point or widen the range",
                    m.point()
                ),
            );
            return None;
        }
        Some((at - min) / (max - min) * 100.0)
    }

    /// A degree motor turns at most [`MAX_DEGREES`] either way and rests
    /// where the file says (0 by default).
    pub(super) fn degrees_rest(
        &mut self,
        m: Motor,
        v: &RawMotor,
        value: &S<RawMotor>,
        (min, max): (f32, f32),
    ) -> Option<f32> {
        if min < -MAX_DEGREES || max > MAX_DEGREES {
            self.problem(
                span(value),
                format!(
                    "motor {m} may turn at most {MAX_DEGREES} degrees either way, \
                     not {min} to {max}"
                ),
            );
            return None;
        }
        let rest = match &v.rest {
            Some(r) => self.number(r, &format!("{m} rest")),
            None => 0.0,
        };
        if rest < min || rest > max {
            let at = v.rest.as_ref().map(span).unwrap_or_else(|| span(value));
            self.problem(
                at,
                format!("motor {m}: rest ({rest}) is outside its range {min} to {max}"),
            );
            return None;
        }
        Some(rest)
    }

    /// A feature's lines are drawn between its points left to right; a
    /// point that could pass its neighbour would fold them.
    pub(super) fn chain_order(
        &mut self,
        points: &Option<([Vec2; ControlPoint::COUNT], Parts)>,
        motors: &[MotorLimits; Motor::COUNT],
        raw_points: &S<BTreeMap<S<String>, S<RawXy>>>,
        raw_motors: &S<BTreeMap<S<String>, S<RawMotor>>>,
    ) {
        let Some((points, parts)) = points else {
            return;
        };
        let reach = |p: ControlPoint| match p.motor(Direction::Horizontal) {
            Some(m) if m.unit() == Unit::Percent => (motors[m.index()].min, motors[m.index()].max),
            _ => (points[p.index()].x, points[p.index()].x),
        };
        // An ear turns about its base rather than following lines, so its
        // points may lie in any order.
        let lined = Feature::ALL
            .into_iter()
            .filter(|f| parts.has(f.part()) && !f.is_ear());
        for f in lined {
            for chain in f.chains() {
                let mut sorted = chain.to_vec();
                sorted.sort_by(|a, b| points[a.index()].x.total_cmp(&points[b.index()].x));
                for pair in sorted.windows(2) {
                    let (a, b) = (pair[0], pair[1]);
                    let (_, a_right) = reach(a);
                    let (b_left, _) = reach(b);
                    if a_right < b_left {
                        continue;
                    }
                    // Point at whichever of the two moves sideways, else at b.
                    let moving = [a, b]
                        .into_iter()
                        .find_map(|p| p.motor(Direction::Horizontal));
                    let at = match moving {
                        Some(m) => raw_motors.get_ref().get(m.code()).map(span),
                        None => raw_points.get_ref().get(b.code()).map(span),
                    }
                    .unwrap_or_else(|| span(raw_points));
                    self.problem(
                        at,
                        format!(
                            "{f}: control points {a} and {b} must stay apart left to right \
                             (the lines between them would fold), but {a} can reach x = {a_right} \
                             and {b} x = {b_left}"
                        ),
                    );
                }
            }
        }
    }
}
