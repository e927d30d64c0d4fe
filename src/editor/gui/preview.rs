//! Preview motion (the paper's wish for "animation libraries in the
//! Editor"): a slider per motor and built-in test motions, so the designer
//! sees the face move while editing. Nothing here changes the face.

use egui::Ui;

use super::{Motion, Shared};
use crate::face::facs::{Combination, Side, Term};
use crate::face::{Design, Face, Motor, MotorState, Part};
use crate::geometry::sway::Swaying;
use crate::speech::viseme::Viseme;

/// An expression or an action unit the preview shows over its motion.
#[derive(Debug, Clone, PartialEq)]
pub enum Shown {
    Expression(String),
    Unit(u8),
}

/// What the preview shows: the motors as its sliders set them, a test
/// motion and when it started, or a viseme; an expression or action unit
/// at an intensity over them; the swaying parts swinging.
#[derive(Debug, Clone)]
pub struct Preview {
    /// Motor values (own units).
    pub motors: MotorState,
    pub motion: Option<(Motion, f64)>,
    /// The viseme shown and edited.
    pub viseme: Option<Viseme>,
    /// An expression or unit shown over the rest, at 0..=100 %.
    pub facs: Option<Shown>,
    pub intensity: f32,
    /// The springs of the swaying parts, and the design they were made
    /// for (made again when it changes).
    sway: Option<(Design, Swaying)>,
    /// The design the sliders were set from: when the face changes (New,
    /// Open, Import, an edit) or Preview is entered again, they read its
    /// rest again.
    read: Option<Design>,
}

impl Preview {
    /// At `face`'s rest.
    pub fn new(face: &Face) -> Preview {
        Preview {
            motors: face.rest(),
            motion: None,
            viseme: None,
            facs: None,
            intensity: 100.0,
            sway: None,
            read: None,
        }
    }

    /// Preview was left: on entering it again the sliders read the face.
    pub fn left(&mut self) {
        self.read = None;
    }

    /// The motors shown at `clock` seconds.
    pub fn motors(&self, face: &Face, clock: f64) -> MotorState {
        let mut m = match self.motion {
            Some((m, since)) => motion_at(face, m, clock - since, face.rest()),
            None => self.motors,
        };
        if let Some(shown) = &self.facs {
            add_facs(face, shown, self.intensity / 100.0, &mut m);
        }
        m
    }

    /// The swaying parts' springs moved on to `clock` with the face at
    /// `motors`, when the face has any.
    pub fn sway(&mut self, face: &Face, motors: &MotorState, clock: f64) -> Option<&Swaying> {
        if self.sway.as_ref().is_none_or(|(d, _)| d != face.design()) {
            self.sway = Some((face.design().clone(), Swaying::new(face)));
        }
        let (_, s) = self.sway.as_mut()?;
        if !s.any() {
            return None;
        }
        // The window's frames come at the display's rate; a sixtieth of a
        // second is the slice the motion was made with.
        s.advance(face, motors, (clock * 1e6) as u64, 16_667);
        Some(s)
    }

    /// Whether the next frame differs from this one by itself: a test
    /// motion is playing or a swaying part has not settled.
    pub fn animating(&self) -> bool {
        self.motion.is_some()
            || self
                .sway
                .as_ref()
                .is_some_and(|(_, s)| s.any() && !s.settled())
    }

    /// Stops a test motion.
    pub fn stop(&mut self) {
        self.motion = None;
    }

    /// The preview's panel: test motions and a slider per motor.
    pub fn panel(&mut self, ed: &mut Shared, ui: &mut Ui) {
        let pv = self;
        let design = ed.current_face().design();
        if pv.read.as_ref() != Some(design) {
            // A face that changed, or Preview entered again: from its rest.
            pv.read = Some(design.clone());
            pv.motors = ed.current_face().rest();
        }
        ui.label("Test motions");
        let d = ed.current_face().design().clone();
        ui.horizontal_wrapped(|ui| {
            let mut motions = vec![
                (Motion::Blink, "Blink"),
                (Motion::LookAround, "Look around"),
                (Motion::Smile, "Smile"),
                (Motion::TurnAndNod, "Turn and nod"),
                (Motion::Say, "Say a sentence"),
            ];
            if d.has(Part::Nose) {
                motions.push((Motion::WrinkleNose, "Wrinkle nose"));
            }
            if d.has(Part::Ears) {
                motions.push((Motion::EarsBack, "Ears back"));
            }
            if d.sways() {
                motions.push((Motion::TurnAndSway, "Turn and sway"));
            }
            for (m, label) in motions {
                let r = ui.button(label);
                ed.widget(label, &r);
                if r.clicked() {
                    pv.motion = Some((m, ed.clock));
                }
            }
            let r = ui.button("Rest");
            ed.widget("Rest", &r);
            if r.clicked() {
                pv.motion = None;
                pv.facs = None;
                pv.motors = ed.current_face().rest();
            }
        });
        expressions(pv, ed, ui);
        visemes(pv, ed, ui);
        ui.label("Motors");
        let face = ed.current_face().clone();
        for m in face.design().motor_list() {
            let (lo, hi) = face.design().command_range(m);
            let mut v = pv.motors.get(m);
            // The code by the slider, the whole name on hover: the panel is
            // too narrow for both in a row.
            let changed = ui
                .horizontal(|ui| {
                    ui.add_sized([36.0, 18.0], egui::Label::new(m.code()))
                        .on_hover_text(m.description());
                    ui.spacing_mut().slider_width = 170.0;
                    ui.add(
                        egui::Slider::new(&mut v, lo..=hi)
                            .suffix(m.unit().suffix())
                            .max_decimals(1),
                    )
                    .on_hover_text(m.description())
                    .changed()
                })
                .inner;
            // The slider shows a tenth and writes its rounding back; only
            // a move of more than that is the designer's.
            if changed && (v - pv.motors.get(m)).abs() > 0.05 {
                pv.motors.set(m, v);
                pv.motion = None;
            }
        }
    }
}

/// The face's expressions and action units: one shown over the motion, at
/// an intensity.
fn expressions(pv: &mut Preview, ed: &mut Shared, ui: &mut Ui) {
    let facs = ed.current_face().design().facs.clone();
    let label = |s: &Option<Shown>| match s {
        None => "none".to_string(),
        Some(Shown::Expression(n)) => n.clone(),
        Some(Shown::Unit(u)) => facs
            .units
            .get(u)
            .map_or(format!("AU {u}"), |a| format!("AU {u} {}", a.name)),
    };
    ui.horizontal(|ui| {
        ui.label("Expression");
        let r = egui::ComboBox::from_id_salt("preview expression")
            .width(150.0)
            .selected_text(label(&pv.facs))
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut pv.facs, None, "none");
                for name in facs.expressions.keys() {
                    let v = Some(Shown::Expression(name.clone()));
                    let text = label(&v);
                    ui.selectable_value(&mut pv.facs, v, text);
                }
                for u in facs.units.keys() {
                    let v = Some(Shown::Unit(*u));
                    let text = label(&v);
                    ui.selectable_value(&mut pv.facs, v, text);
                }
            });
        ed.widget("preview expression", &r.response);
    });
    let r = ui.add_enabled(
        pv.facs.is_some(),
        egui::Slider::new(&mut pv.intensity, 0.0..=100.0)
            .suffix(" %")
            .text("intensity"),
    );
    ed.widget("preview intensity", &r);
}

/// `shown`'s offsets at `intensity` (0..=1) added to `m`.
fn add_facs(face: &Face, shown: &Shown, intensity: f32, m: &mut MotorState) {
    let facs = &face.design().facs;
    let c = match shown {
        Shown::Expression(name) => match facs.expression(name) {
            Some((_, c)) => c.clone(),
            None => return,
        },
        Shown::Unit(u) => Combination(vec![Term {
            unit: *u,
            side: Side::Both,
            intensity: 1.0,
        }]),
    };
    if let Ok(offsets) = facs.offsets(&c) {
        for (motor, v) in offsets {
            m.set(motor, m.get(motor) + v * intensity);
        }
    }
}

/// The mouth shapes of speech: a button per viseme shows it on the preview,
/// and sliders edit the face's own shape for the one shown (as
/// `set-viseme` actions, so undo and scripts know them).
fn visemes(pv: &mut Preview, ed: &mut Shared, ui: &mut Ui) {
    ui.label("Visemes (speech mouth shapes)");
    ui.horizontal_wrapped(|ui| {
        for v in Viseme::ALL {
            let on = pv.viseme == Some(v);
            if ui.selectable_label(on, v.letter().to_string()).clicked() {
                pv.viseme = if on { None } else { Some(v) };
                pv.motion = None;
            }
        }
    });
    let Some(v) = pv.viseme else { return };
    let face = ed.current_face().clone();
    let mouth = crate::speech::plan::Mouth::of(&face);
    let targets = v.targets(&mouth);
    pv.motors = v.pose(&face);
    let own = face.design().visemes.get(&v.letter()).cloned();
    ui.label(match own {
        Some(_) => format!("{}: the face's own shape", v.letter()),
        None => format!("{}: the default shape", v.letter()),
    });
    let mut offsets: Vec<(Motor, f32)> =
        [Motor::Mb, Motor::Mrh, Motor::Mrv, Motor::Mlh, Motor::Mlv]
            .into_iter()
            .map(|m| {
                let shown = targets
                    .iter()
                    .find(|t| t.0 == m)
                    .map_or(mouth.rest_of(m), |t| t.1);
                (m, shown - mouth.rest_of(m))
            })
            .collect();
    let mut changed = false;
    for (m, o) in &mut offsets {
        changed |= ui
            .add(egui::Slider::new(o, -100.0..=100.0).text(format!("{m} from rest")))
            .changed();
    }
    ui.horizontal(|ui| {
        if changed {
            let offsets = offsets
                .iter()
                .filter(|o| o.1.abs() > 1e-3)
                .copied()
                .collect();
            let a = crate::editor::action::Action::SetViseme {
                viseme: v.letter(),
                offsets,
            };
            // A drag of the sliders of one viseme is one undo step.
            let key = format!("viseme {}", v.letter());
            let _ = ed.session.run_keyed(&a, Some(&key));
        }
        if own.is_some() && ui.button("Default shape").clicked() {
            ed.act(crate::editor::action::Action::SetViseme {
                viseme: v.letter(),
                offsets: vec![],
            });
        }
    });
}

/// The motors at `t` seconds into a test motion, from `rest`.
pub fn motion_at(face: &Face, motion: Motion, t: f64, rest: MotorState) -> MotorState {
    let d = face.design();
    let mut m = rest;
    let wave = |period: f64| (t * std::f64::consts::TAU / period).sin() as f32;
    let range = |motor: Motor| d.limits(motor);
    match motion {
        Motion::Blink => {
            // Closed for a tenth of a second every second.
            let closed = (t % 1.2) < 0.15;
            for lid in [Motor::Eru, Motor::Elu] {
                m.set(lid, if closed { 0.0 } else { rest.get(lid) });
            }
        }
        Motion::LookAround => {
            for (h, v) in [(Motor::Prh, Motor::Prv), (Motor::Plh, Motor::Plv)] {
                m.set(h, range(h).max * 0.8 * wave(3.0));
                m.set(v, range(v).max * 0.6 * wave(1.5));
            }
        }
        Motion::Smile => {
            let k = 0.5 - 0.5 * wave(2.0);
            for (motor, to) in [
                (Motor::Mrv, 100.0),
                (Motor::Mlv, 100.0),
                (Motor::Mrh, 0.0),
                (Motor::Mlh, 100.0),
                (Motor::Mb, 20.0),
            ] {
                let r = rest.get(motor);
                m.set(motor, r + (to - r) * k);
            }
        }
        Motion::Say => say(face, t, &mut m),
        Motion::WrinkleNose | Motion::EarsBack => {
            let unit = if motion == Motion::WrinkleNose {
                9
            } else {
                103
            };
            let k = 0.5 - 0.5 * (t * std::f64::consts::TAU / 2.4).cos() as f32;
            add_facs(face, &Shown::Unit(unit), k, &mut m);
        }
        Motion::TurnAndSway => {
            // 0.15 s to one side, 1.2 s held, 0.15 s to the other, held.
            let turn = range(Motor::Hh).max * 0.7;
            let phase = t % 2.7;
            let s = |u: f64| (u / 0.15).clamp(0.0, 1.0) as f32;
            let at = if phase < 1.35 {
                -turn + 2.0 * turn * s(phase)
            } else {
                turn - 2.0 * turn * s(phase - 1.35)
            };
            m.set(Motor::Hh, at);
        }
        Motion::TurnAndNod => {
            m.set(Motor::Hh, range(Motor::Hh).max * 0.8 * wave(4.0));
            m.set(Motor::Hv, range(Motor::Hv).max * 0.6 * wave(2.0));
        }
    }
    m
}

/// The mouth `t` seconds into saying a sentence, from the speech plan's
/// visemes:
/// each move runs linearly from where the motor was to its target.
fn say(face: &Face, t: f64, m: &mut MotorState) {
    const SENTENCE: &str = "Hello, I am a face. How do I look?";
    let mouth = crate::speech::plan::Mouth::of(face);
    let plan = crate::speech::plan::plan(SENTENCE, 180, &mouth);
    // The visemes the animator would show, at 60 frames a second.
    let moves = crate::speech::plan::visemes(&plan, &mouth, 1000.0 / 60.0).moves;
    let t_ms = (t * 1000.0) % (plan.total_ms + 600.0);
    for mv in &moves {
        if mv.at_ms > t_ms {
            continue;
        }
        let from = m.get(mv.motor);
        let k = if mv.duration_ms <= 0.0 {
            1.0
        } else {
            ((t_ms - mv.at_ms) / mv.duration_ms).min(1.0)
        };
        m.set(mv.motor, from + (mv.target - from) * k as f32);
    }
}
