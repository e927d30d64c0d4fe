//! `toonface pose`: the motors and polygons of a pose, as JSON.

use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::Args;
use serde::Serialize;

use super::args::{FaceArg, PoseArgs};
use crate::face::{Clip, Face, MotorState, PolygonKind};
use crate::geometry::{Scene, View};

/// Print, as JSON, the motors and every polygon in drawing order, in
/// face units and projected into the image.
#[derive(Debug, Args)]
pub struct Pose {
    #[command(flatten)]
    face: FaceArg,
    #[command(flatten)]
    pose: PoseArgs,
}

impl Pose {
    pub fn run(self) -> Result<ExitCode> {
        let face = self.face.load()?;
        let motors = self.pose.motors(&face)?;
        let view = self.pose.view();
        let scene = face.pose(&motors, view);
        let json = serde_json::to_string_pretty(&pose_json(&face, &motors, &scene, view))
            .context("writing JSON")?;
        super::print_line(format_args!("{json}"));
        Ok(ExitCode::SUCCESS)
    }
}

#[derive(Serialize)]
struct PoseJson<'a> {
    face: &'a str,
    size: [u32; 2],
    scale: f32,
    pixels_per_unit: f32,
    motors: Vec<MotorJson>,
    polygons: Vec<PolygonJson<'a>>,
}

#[derive(Serialize)]
struct MotorJson {
    code: &'static str,
    cp: u8,
    dir: u8,
    unit: &'static str,
    value: f32,
    #[serde(rename = "P")]
    p: f32,
}

#[derive(Serialize)]
struct PolygonJson<'a> {
    kind: &'static str,
    index: usize,
    name: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    feature: Option<&'static str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    motor: Option<&'static str>,
    /// `behind` for a free polygon drawn before the face polygon.
    #[serde(skip_serializing_if = "Option::is_none")]
    layer: Option<&'static str>,
    /// `hole` or `face` for a polygon clipped to the holes or the face.
    #[serde(skip_serializing_if = "Option::is_none")]
    clip: Option<&'static str>,
    color: String,
    face: Vec<[f32; 2]>,
    image: Vec<[f32; 2]>,
}

fn pose_json<'a>(face: &'a Face, motors: &MotorState, scene: &Scene, view: View) -> PoseJson<'a> {
    let d = face.design();
    let motors = d
        .motor_list()
        .map(|m| MotorJson {
            code: m.code(),
            cp: m.point_number(),
            dir: m.direction().number(),
            unit: m.unit().name(),
            value: motors.get(m),
            p: face.p(m, motors.get(m)),
        })
        .collect();
    let polygons = scene
        .polygons
        .iter()
        .map(|p| {
            let (name, feature, motor) = match p.kind {
                PolygonKind::Hole | PolygonKind::ClosedLine => {
                    let h = &d.holes[p.index];
                    (h.polygon.name.as_str(), h.feature.map(|f| f.name()), None)
                }
                PolygonKind::Pupil => {
                    let f = if p.index == 0 {
                        "pupil_right"
                    } else {
                        "pupil_left"
                    };
                    (d.pupils[p.index].name.as_str(), Some(f), None)
                }
                PolygonKind::Face => (d.face.name.as_str(), None, None),
                PolygonKind::Free => (d.free[p.index].name.as_str(), None, None),
                PolygonKind::PointAttached => {
                    let q = &d.point_attached[p.index];
                    (q.name.as_str(), None, Some(q.motor.code()))
                }
                PolygonKind::FeatureAttached => {
                    let q = &d.feature_attached[p.index];
                    (q.polygon.name.as_str(), Some(q.feature.name()), None)
                }
            };
            PolygonJson {
                kind: p.kind.name(),
                index: p.index,
                name,
                feature,
                motor,
                layer: (p.kind == PolygonKind::Free && p.index < d.behind).then_some("behind"),
                clip: (p.clip != Clip::None).then_some(p.clip.name()),
                color: p.color.to_hex(),
                face: scene.face(p).iter().map(|v| v.to_array()).collect(),
                image: scene.image(p).iter().map(|v| v.to_array()).collect(),
            }
        })
        .collect();
    PoseJson {
        face: face.name(),
        size: [view.width, view.height],
        scale: view.scale,
        pixels_per_unit: scene.projection.pixels_per_unit,
        motors,
        polygons,
    }
}
