//! Renders a face on the CPU (tiny-skia) to a PNG, for designing faces
//! without a GPU: `cargo run --example preview -- FACE OUT.png --set Eru=0`.

#[path = "cpu_render.rs"]
mod cpu_render;

use anyhow::{Context, anyhow, bail};
use clap::Parser;
use toonface::View;
use toonface::face::{Color, Face, Motor, tfo};

#[derive(Parser)]
struct Args {
    /// A face file, or `default`.
    face: String,
    out: std::path::PathBuf,
    /// A motor in its own units, e.g. `Brl=100`. Repeatable.
    #[arg(long = "set", value_name = "CODE=VALUE")]
    set: Vec<String>,
    /// Image size, WxH.
    #[arg(long, default_value = "1920x1080")]
    size: String,
    /// Background, RRGGBB.
    #[arg(long, default_value = "2d3b4f")]
    background: String,
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let face = match args.face.as_str() {
        "default" => Face::default_face(),
        path => tfo::load(std::path::Path::new(path))?,
    };
    let mut motors = face.rest();
    for s in &args.set {
        let (code, value) = s
            .split_once('=')
            .ok_or_else(|| anyhow!("--set {s:?}: expected CODE=VALUE"))?;
        let motor = Motor::parse(code.trim())?;
        let value: f32 = value
            .trim()
            .parse()
            .with_context(|| format!("--set {s:?}"))?;
        let (lo, hi) = face.design().command_range(motor);
        if !(lo..=hi).contains(&value) {
            bail!("--set {s}: outside {motor}'s range {lo} to {hi}");
        }
        motors.set(motor, value);
    }
    let (w, h) = args
        .size
        .split_once('x')
        .ok_or_else(|| anyhow!("--size {:?}: expected WxH", args.size))?;
    let view = View {
        width: w.parse().context("--size width")?,
        height: h.parse().context("--size height")?,
        scale: 1.0,
    };
    let scene = face.pose(&motors, view);
    let bg = Color::parse(&args.background).ok_or_else(|| anyhow!("bad --background"))?;
    cpu_render::render(&scene, bg, true).save_png(&args.out)?;
    Ok(())
}
