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
}

impl Render {
    pub fn run(self) -> Result<ExitCode> {
        let face = self.face.load()?;
        let motors = self.pose.motors(&face)?;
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
}
