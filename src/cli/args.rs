//! Argument groups shared by several commands, and their value parsers.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::Args;

use crate::face::{Color, Face, Motor, MotorState, tfo};
use crate::geometry::View;
use crate::render::{Antialias, GpuChoice, RenderOptions, Validation};
use crate::speech::viseme::Viseme;
use crate::stage::Member;
use crate::window::{PresentPath, WindowOptions};

/// Loads a face file, or the embedded default face for `None`/`default`.
pub fn load_face(name: Option<&str>) -> Result<Face> {
    match name {
        None | Some("default") => Ok(Face::default_face()),
        Some(path) => Ok(tfo::load(&PathBuf::from(path))?),
    }
}

/// Fails when the validation layer reported anything: with
/// `TOONFACE_VALIDATION` set, a clean run is part of the contract.
pub fn check_validation(messages: &[String]) -> Result<()> {
    if messages.is_empty() {
        return Ok(());
    }
    bail!(
        "the Vulkan validation layer reported {} message(s):\n{}",
        messages.len(),
        messages.join("\n")
    )
}

/// A face file argument.
#[derive(Debug, Args)]
pub struct FaceArg {
    /// A face file; the embedded default face when left out.
    #[arg(value_name = "FACE")]
    pub face: Option<String>,
}

impl FaceArg {
    pub fn load(&self) -> Result<Face> {
        load_face(self.face.as_deref())
    }
}

/// The faces of a stage (`run`, `record`): the positional face first,
/// then each `--face`.
#[derive(Debug, Args)]
pub struct CastArgs {
    /// Another face on the stage, side by side with the first: `FILE` or
    /// `NAME=FILE` (`default` is the embedded face). Repeat for more. A
    /// face's name is its file's unless given (made unique: kit, kit-2);
    /// `! face NAME` addresses it.
    #[arg(long = "face", value_name = "[NAME=]FILE")]
    pub faces: Vec<String>,
    /// A scene file placing each face (name, file, place, voice, attend;
    /// see the README), instead of FACE and --face.
    #[arg(long, value_name = "SCENE.toml", conflicts_with = "faces")]
    pub stage: Option<PathBuf>,
}

impl CastArgs {
    /// The stage's faces: the scene file's, or `first` (the positional
    /// face, if one was given or no --face was) and each --face side by
    /// side.
    pub fn members(&self, first: &FaceArg) -> Result<Vec<Member>> {
        let Some(path) = &self.stage else {
            return Ok(Member::side_by_side(self.load(first)?));
        };
        if first.face.is_some() {
            bail!("--stage names the faces; leave FACE out");
        }
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).with_context(|| format!("reading {name}"))?;
        let entries = crate::stage::file::parse(&text, &name)
            .map_err(|problems| anyhow::anyhow!("{}", problems.join("\n")))?;
        let dir = path.parent().unwrap_or(std::path::Path::new("."));
        let mut out: Vec<Member> = Vec::new();
        for e in entries {
            let file = match e.file.as_str() {
                "default" => "default".to_string(),
                f => dir.join(f).display().to_string(),
            };
            // The face file's own error names it: the scene's place of it
            // goes before.
            let face = load_face(Some(&file)).with_context(|| e.file_at.clone())?;
            let taken: Vec<&str> = out.iter().map(|m| m.name.as_str()).collect();
            let member_name = e
                .name
                .clone()
                .unwrap_or_else(|| unique(&taken, &stage_name(face.name())));
            out.push(Member {
                name: member_name,
                face,
                place: e.place,
                voice: e.voice,
                attend: e.attend,
            });
        }
        Ok(out)
    }

    /// The faces with their names, `first` (the positional face, if one
    /// was given or no --face was) first.
    pub fn load(&self, first: &FaceArg) -> Result<Vec<(String, Face)>> {
        let mut cast: Vec<(Option<String>, Face)> = Vec::new();
        if first.face.is_some() || self.faces.is_empty() {
            cast.push((None, first.load()?));
        }
        for spec in &self.faces {
            let (name, file) = match spec.split_once('=') {
                Some((n, f)) if !n.is_empty() && !n.contains('/') => (Some(n.to_string()), f),
                _ => (None, spec.as_str()),
            };
            let face = load_face(Some(file)).with_context(|| format!("--face {spec}"))?;
            cast.push((name, face));
        }
        let mut out: Vec<(String, Face)> = Vec::new();
        for (name, face) in cast {
            let name = match name {
                Some(n) if out.iter().any(|(m, _)| *m == n) => {
                    bail!(
                        "two faces are named {n:?}; every face on a stage needs a name of its own"
                    )
                }
                Some(n) => n,
                None => {
                    let taken: Vec<&str> = out.iter().map(|(m, _)| m.as_str()).collect();
                    unique(&taken, &stage_name(face.name()))
                }
            };
            out.push((name, face));
        }
        Ok(out)
    }
}

/// A face's name as `! face NAME` takes it: a word.
fn stage_name(name: &str) -> String {
    let word: String = name
        .chars()
        .map(|c| {
            if c.is_alphanumeric() || c == '-' || c == '_' {
                c.to_ascii_lowercase()
            } else {
                '-'
            }
        })
        .collect();
    let word = word.trim_matches('-').to_string();
    if word.is_empty() { "face".into() } else { word }
}

/// `name`, or `name-2`, `name-3`… when the stage has it already.
fn unique(names: &[&str], name: &str) -> String {
    let taken = |n: &str| names.contains(&n);
    if !taken(name) {
        return name.to_string();
    }
    (2..)
        .map(|k| format!("{name}-{k}"))
        .find(|n| !taken(n))
        .unwrap_or_default()
}

/// Idle behaviour: blinks, breathing and gaze (`run` and `record`).
#[derive(Debug, Args)]
pub struct IdleArgs {
    /// Blinks, breathing and gaze when no client moves a motor.
    #[arg(long, value_name = "on|off", default_value = "on", value_parser = parse_on_off, action = clap::ArgAction::Set)]
    pub idle: bool,
    /// How long a client's command keeps idle gaze and breathing off its
    /// motor, in milliseconds.
    #[arg(long, value_name = "MS", default_value_t = 5000.0)]
    pub idle_yield: f64,
    /// How lively idle behaviour is, 0 to 100 (50: the published rates).
    #[arg(long, value_name = "0..100", default_value_t = 50.0, value_parser = parse_liveliness)]
    pub liveliness: f32,
    /// Seed for idle behaviour, so a run repeats exactly.
    #[arg(long, value_name = "N", default_value_t = 1996)]
    pub seed: u64,
}

impl IdleArgs {
    pub fn options(&self) -> crate::engine::idle::IdleOptions {
        crate::engine::idle::IdleOptions {
            on: self.idle,
            seed: self.seed,
            yield_ms: self.idle_yield.max(0.0),
            liveliness: self.liveliness,
        }
    }
}

fn parse_liveliness(s: &str) -> Result<f32, String> {
    match s.trim().parse::<f32>() {
        Ok(v) if (0.0..=100.0).contains(&v) => Ok(v),
        _ => Err(format!("{s:?}: liveliness is 0 to 100")),
    }
}

/// Arguments shared by everything that poses a face.
#[derive(Debug, Args)]
pub struct PoseArgs {
    /// Set a motor in its own units (percent or degrees), e.g. `Brl=100`
    /// or `Hh=-30`. Repeatable.
    #[arg(long = "set", value_name = "CODE=VALUE", value_parser = parse_set)]
    pub set: Vec<(Motor, f32)>,
    /// Shape the mouth as a viseme of speech (A-H, X), before any --set:
    /// A closed, B "ee", C open, D wide open, E rounded, F "oo", G "f",
    /// H "l", X rest.
    #[arg(long, value_name = "V", value_parser = parse_viseme)]
    pub viseme: Option<Viseme>,
    /// Image size in pixels.
    #[arg(long, value_name = "WxH", default_value = "1920x1080", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Face size: 1 fits the face's canvas into the image.
    #[arg(long, value_name = "S", default_value_t = 1.0, value_parser = parse_scale)]
    pub scale: f32,
}

impl PoseArgs {
    pub fn view(&self) -> View {
        View {
            width: self.size.0,
            height: self.size.1,
            scale: self.scale,
        }
    }

    /// The face's rest state with the `--set` values applied; a value
    /// outside its motor's range is clamped with a warning, as the
    /// protocol does.
    pub fn motors(&self, face: &Face) -> Result<MotorState> {
        let mut m = self.viseme.map_or_else(|| face.rest(), |v| v.pose(face));
        for (motor, value) in &self.set {
            let (lo, hi) = face.design().command_range(*motor);
            let v = value.clamp(lo, hi);
            if v != *value {
                log::warn!("{motor}: {value} is outside its range {lo} to {hi}; moving to {v}");
            }
            m.set(*motor, v);
        }
        Ok(m)
    }
}

/// Arguments shared by everything that renders.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// Background color, RRGGBB (or #RRGGBB).
    #[arg(long, value_name = "RRGGBB", default_value = "2d3b4f", value_parser = parse_color)]
    pub background: Color,
    /// Edge smoothing: `fringe` (a one-pixel alpha fringe, cheap on CPU
    /// drivers), `msaa2`/`msaa4`/`msaa8` (multisampling, for real GPUs), or `none`.
    #[arg(long, value_name = "MODE", default_value = "fringe", value_parser = parse_antialias)]
    pub antialias: Antialias,
    /// Render on the first Vulkan device whose name contains NAME (e.g.
    /// `llvmpipe`); by default a real GPU when there is one.
    #[arg(long, value_name = "NAME")]
    pub gpu: Option<String>,
}

impl RenderArgs {
    pub fn options(&self) -> RenderOptions {
        RenderOptions {
            background: self.background,
            antialias: self.antialias,
            gpu: match &self.gpu {
                Some(name) => GpuChoice::Named(name.clone()),
                None => GpuChoice::Auto,
            },
            validation: Validation::from_env(),
        }
    }
}

/// How a window is shown (`show` and `run`).
#[derive(Debug, Args)]
pub struct WindowArgs {
    /// Borderless fullscreen on the primary monitor, cursor hidden, for
    /// kiosks; Escape does not quit (Ctrl+Shift+Q or a signal does).
    #[arg(long)]
    pub fullscreen: bool,
    /// `on`: wait for the display (FIFO); `off`: the fastest present mode.
    #[arg(long, value_name = "on|off", default_value = "on", value_parser = parse_on_off, action = clap::ArgAction::Set)]
    pub vsync: bool,
    /// `changes`: draw and present only what changed (an unchanged face
    /// costs nothing); `always`: a whole frame every loop (to measure).
    #[arg(long, value_name = "changes|always", default_value = "changes", value_parser = parse_redraw, action = clap::ArgAction::Set)]
    pub redraw: bool,
    /// `software`: draw offscreen and present through the window system's
    /// shared memory (MIT-SHM; only what changed is copied), `swapchain`:
    /// the Vulkan driver's own present, `auto`: software on a CPU device
    /// (lavapipe), else the swapchain.
    #[arg(long, value_name = "auto|swapchain|software", default_value = "auto", value_parser = PresentPath::parse)]
    pub present: PresentPath,
}

/// `always` is true.
pub(crate) fn parse_redraw(s: &str) -> Result<bool, String> {
    match s {
        "changes" => Ok(false),
        "always" => Ok(true),
        _ => Err(format!("`{s}`: use changes or always")),
    }
}

impl WindowArgs {
    pub fn options(&self, title: &str, size: (u32, u32), frames: Option<u64>) -> WindowOptions {
        WindowOptions {
            title: title.to_string(),
            size,
            fullscreen: self.fullscreen,
            vsync: self.vsync,
            frames,
            redraw_always: self.redraw,
            present: self.present,
        }
    }
}

pub fn parse_loop_ms(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("{s:?} is not a number of milliseconds"))?;
    if !(v.is_finite() && (1.0..=10_000.0).contains(&v)) {
        return Err(format!("{s:?}: the loop time must be 1 to 10000 ms"));
    }
    Ok(v)
}

fn parse_on_off(s: &str) -> Result<bool, String> {
    match s.trim().to_ascii_lowercase().as_str() {
        "on" | "yes" | "true" | "1" => Ok(true),
        "off" | "no" | "false" | "0" => Ok(false),
        _ => Err(format!("{s:?}: expected on or off")),
    }
}

fn parse_color(s: &str) -> Result<Color, String> {
    let hex = s.trim().trim_start_matches('#');
    if hex.len() != 6 {
        return Err(format!("{s:?}: expected a color as RRGGBB, e.g. 2d3b4f"));
    }
    Color::parse(hex).ok_or_else(|| format!("{s:?}: expected a color as RRGGBB, e.g. 2d3b4f"))
}

fn parse_antialias(s: &str) -> Result<Antialias, String> {
    match s.trim().to_ascii_lowercase().as_str() {
        "fringe" => Ok(Antialias::Fringe),
        "none" | "off" => Ok(Antialias::None),
        m => match m.strip_prefix("msaa").and_then(|n| n.parse::<u32>().ok()) {
            Some(n @ (2 | 4 | 8 | 16)) => Ok(Antialias::Msaa(n)),
            _ => Err(format!(
                "{s:?}: expected fringe, msaa2, msaa4, msaa8 or none"
            )),
        },
    }
}

fn parse_viseme(s: &str) -> Result<Viseme, String> {
    let mut chars = s.trim().chars();
    match (chars.next(), chars.next()) {
        (Some(c), None) => Viseme::from_letter(c),
        _ => None,
    }
    .ok_or_else(|| format!("{s:?}: a viseme is one of the letters A to H, or X (rest)"))
}

fn parse_set(s: &str) -> Result<(Motor, f32), String> {
    let (code, value) = s
        .split_once('=')
        .ok_or_else(|| format!("{s:?}: expected CODE=VALUE, e.g. Brl=100"))?;
    let motor = Motor::parse(code.trim()).map_err(|e| e.to_string())?;
    let value: f32 = value
        .trim()
        .parse()
        .map_err(|_| format!("{code}={value}: {value:?} is not a number"))?;
    if !value.is_finite() {
        return Err(format!("{code}={value}: the value must be finite"));
    }
    Ok((motor, value))
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("{s:?}: expected WIDTHxHEIGHT, e.g. 1920x1080");
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let w: u32 = w.trim().parse().map_err(|_| bad())?;
    let h: u32 = h.trim().parse().map_err(|_| bad())?;
    if !(1..=16384).contains(&w) || !(1..=16384).contains(&h) {
        return Err(format!("{s:?}: width and height must be 1 to 16384 pixels"));
    }
    Ok((w, h))
}

fn parse_scale(s: &str) -> Result<f32, String> {
    let v: f32 = s
        .trim()
        .parse()
        .map_err(|_| format!("{s:?} is not a number"))?;
    if !(v.is_finite() && v > 0.0 && v <= 100.0) {
        return Err(format!("{s:?}: the scale must be above 0 and at most 100"));
    }
    Ok(v)
}
