//! Renders a face on the CPU (tiny-skia) to a PNG, for designing faces
//! without a GPU: `cargo run --example preview -- FACE OUT.png --set Eru=0`.

#[path = "cpu_render.rs"]
mod cpu_render;

use clap::Parser;
use toonface::cli::{PoseArgs, load_face};
use toonface::face::Color;

#[derive(Parser)]
struct Args {
    face: String,
    out: std::path::PathBuf,
    #[command(flatten)]
    pose: PoseArgs,
    /// Background, RRGGBB.
    #[arg(long, default_value = "2d3b4f")]
    background: String,
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let face = load_face(Some(&args.face))?;
    let motors = args.pose.motors(&face)?;
    let scene = face.pose(&motors, args.pose.view());
    let bg = Color::parse(&args.background).ok_or_else(|| anyhow::anyhow!("bad --background"))?;
    cpu_render::render(&scene, bg, true).save_png(&args.out)?;
    Ok(())
}
