//! `toonface render`: one frame, headless, to a PNG.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::Args;

use super::args::{FaceArg, PoseArgs, RenderArgs, check_validation};
use crate::render::Renderer;

/// Render one frame headless and write it as a PNG. The same arguments
/// always give the same bytes.
#[derive(Debug, Args)]
pub struct Render {
    #[command(flatten)]
    face: FaceArg,
    /// The PNG to write.
    #[arg(long, value_name = "FILE.png")]
    out: PathBuf,
    #[command(flatten)]
    pose: PoseArgs,
    #[command(flatten)]
    render: RenderArgs,
    /// Draw the face on a 3D head instead of the plane: `ellipsoid`,
    /// `cylinder` or a Wavefront OBJ mesh (FILE.obj, metres, facing +Z,
    /// +Y up); the head motors Hh and Hv turn the head.
    #[arg(long, value_name = "SHAPE")]
    head: Option<String>,
    /// With --head: light the head with a key and a fill light (on), or
    /// show the face's colours as they are (off: an emissive kiosk).
    #[arg(long, value_name = "on|off", default_value = "on", value_parser = parse_on_off, action = clap::ArgAction::Set, requires = "head")]
    shading: bool,
}

fn parse_on_off(s: &str) -> Result<bool, String> {
    match s {
        "on" => Ok(true),
        "off" => Ok(false),
        _ => Err(format!("{s:?}: on or off")),
    }
}

impl Render {
    pub fn run(self) -> Result<ExitCode> {
        let face = self.face.load()?;
        let motors = self.pose.motors(&face)?;
        if let Some(spec) = &self.head {
            return self.head(spec, &face, &motors);
        }
        let scene = face.pose(&motors, self.pose.view());
        let mut renderer = Renderer::new(&self.render.options())?;
        let image = renderer.render(&scene)?;
        let png = image.to_png().context("encoding the PNG")?;
        let out = &self.out;
        crate::files::write_atomic(out, &png)?;
        log::info!(
            "wrote {} ({}x{}, {} triangles, on {})",
            out.display(),
            image.width,
            image.height,
            renderer.mesh().triangles(),
            renderer.device_name()
        );
        check_validation(&renderer.validation_messages())?;
        Ok(ExitCode::SUCCESS)
    }

    /// `--head`: the face's image on the head, turned by Hh and Hv.
    fn head(&self, spec: &str, face: &crate::Face, motors: &crate::MotorState) -> Result<ExitCode> {
        use crate::app::head;
        let mesh = head::mesh(spec).map_err(anyhow::Error::msg)?;
        let options = self.render.options();
        let mut faces = head::texture_renderer(face, &options)?;
        let texture = head::face_image(&mut faces, face, motors)?;
        let mut messages = faces.validation_messages();
        let turn = (motors.get(crate::Motor::Hh), motors.get(crate::Motor::Hv));
        let view = head::view(&mesh, self.pose.size, turn, &options, self.shading);
        let mut renderer = crate::render::HeadRenderer::new(&options)?;
        renderer.set_mesh(&mesh)?;
        let image = renderer.render(&texture, &view)?;
        let png = image.to_png().context("encoding the PNG")?;
        crate::files::write_atomic(&self.out, &png)?;
        log::info!(
            "wrote {} ({}x{}, the face on a head of {} triangles, on {})",
            self.out.display(),
            image.width,
            image.height,
            mesh.indices.len() / 3,
            renderer.device_name()
        );
        messages.extend(renderer.validation_messages());
        check_validation(&messages)?;
        Ok(ExitCode::SUCCESS)
    }
}
