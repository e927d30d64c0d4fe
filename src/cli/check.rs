//! `toonface check`: validate face files.

use std::process::ExitCode;

use anyhow::{Result, anyhow};
use clap::Args;

use super::args::load_face;
use crate::face::{Face, PupilShape, Unit};

/// Validate face files and print a one-line summary of each.
#[derive(Debug, Args)]
pub struct Check {
    /// Face files (.tfo); `default` names the embedded default face.
    #[arg(required = true, value_name = "FACE")]
    faces: Vec<String>,
}

impl Check {
    pub fn run(self) -> Result<ExitCode> {
        check(&self.faces)
    }
}

fn check(faces: &[String]) -> Result<ExitCode> {
    let mut failed = 0;
    for name in faces {
        match load_face(Some(name)) {
            Ok(face) => super::print_line(format_args!("{name}: {}", summary(&face))),
            Err(e) => {
                eprintln!("{e:#}");
                failed += 1;
            }
        }
    }
    if failed > 0 {
        return Err(anyhow!(
            "{failed} of {} face file(s) failed the check",
            faces.len()
        ));
    }
    Ok(ExitCode::SUCCESS)
}

/// One line: the name, polygons by kind, and every motor's range in the
/// units records use (percent or degrees).
pub fn summary(face: &Face) -> String {
    let d = face.design();
    let kinds: Vec<String> = d
        .counts()
        .iter()
        .map(|(k, n)| format!("{n} {}", k.name()))
        .collect();
    let pupils = match (&d.pupils[0].shape, &d.pupils[1].shape) {
        (PupilShape::Circle { .. }, PupilShape::Circle { .. }) => "circles",
        (PupilShape::Polygon(_), PupilShape::Polygon(_)) => "polygons",
        _ => "mixed",
    };
    let motors: Vec<String> = d
        .motor_list()
        .map(|m| {
            // In the motor's own units, as records give them; a percent
            // motor's range in face units too, for the designer.
            let (lo, hi) = d.command_range(m);
            let l = d.limits(m);
            match m.unit() {
                Unit::Percent => format!("{m} {lo}..{hi} % (face {}..{})", l.min, l.max),
                Unit::Degrees => format!("{m} {lo}..{hi}°",),
            }
        })
        .collect();
    format!(
        "ok {:?}: {} (pupils: {pupils}); motors {}",
        face.name(),
        kinds.join(", "),
        motors.join(", ")
    )
}
