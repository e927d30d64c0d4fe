//! The command line. The only layer that prints, reads arguments or exits;
//! errors become `anyhow` here and nowhere below.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, Result, anyhow, bail};
use clap::{Args, Parser, Subcommand};
use serde::Serialize;

use crate::app::run::{Mode, RunOptions};
use crate::app::serial::SerialConfig;
use crate::face::{Color, Face, Motor, PupilShape, Unit, tfo};
use crate::face::{MotorState, PolygonKind};
use crate::geometry::{Scene, View};
use crate::render::{Antialias, GpuChoice, RenderOptions, Renderer, Validation};
use crate::speech::SpeechOptions;
use crate::window::{FrameSource, WindowOptions};

#[derive(Debug, Parser)]
#[command(
    name = "toonface",
    version,
    about = "Interactive cartoon faces, after ToonFace (Thórisson, 1996)",
    long_about = "Interactive cartoon faces, after ToonFace (Thórisson, 1996).\n\n\
                  Logs go to stderr; set RUST_LOG=debug for more."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// The Animator: load a face, take motor and speech commands over TCP in
    /// the paper's protocol, and animate it in a window, fullscreen, or
    /// headless. Stop with SIGINT/SIGTERM (or Ctrl+Shift+Q in the window).
    Run {
        /// A face file; the embedded default face when left out.
        #[arg(value_name = "FACE")]
        face: Option<String>,
        #[command(flatten)]
        run: RunArgs,
        #[command(flatten)]
        pose: PoseArgs,
        #[command(flatten)]
        render: RenderArgs,
    },
    /// A terminal console for an Animator: watch every motor and its slice
    /// queue, nudge motors, and type protocol records.
    Console {
        /// The Animator's address.
        #[arg(value_name = "HOST:PORT", default_value = "127.0.0.1:4050")]
        addr: String,
    },
    /// Play a script of timed records through the scheduler on a virtual
    /// clock, headless, and write an animated PNG (deterministic).
    Record {
        /// A face file; the embedded default face when left out.
        #[arg(value_name = "FACE")]
        face: Option<String>,
        /// The script: lines like `at 0.5s # 3 1 100 500` (see the README).
        #[arg(long, value_name = "FILE")]
        script: PathBuf,
        /// The APNG to write.
        #[arg(long, value_name = "FILE.png")]
        out: PathBuf,
        /// Loop time (frame length) in milliseconds.
        #[arg(long, value_name = "MS", default_value_t = 50.0, value_parser = parse_loop_ms)]
        loop_ms: f64,
        #[command(flatten)]
        pose: PoseArgs,
        #[command(flatten)]
        render: RenderArgs,
    },
    /// Validate face files and print a one-line summary of each.
    Check {
        /// Face files (.tfo); `default` names the embedded default face.
        #[arg(required = true, value_name = "FACE")]
        faces: Vec<String>,
    },
    /// Render one frame headless and write it as a PNG. The same
    /// arguments always give the same bytes.
    Render {
        /// A face file; the embedded default face when left out.
        #[arg(value_name = "FACE")]
        face: Option<String>,
        /// The PNG to write.
        #[arg(long, value_name = "FILE.png")]
        out: PathBuf,
        #[command(flatten)]
        pose: PoseArgs,
        #[command(flatten)]
        render: RenderArgs,
    },
    /// Print, as JSON, how a text will be spoken: each word with its
    /// syllables and where they came from, and the planned mouth motion with
    /// timings.
    SpeechPlan {
        /// Speaking rate in words per minute (75 to 650).
        #[arg(long, value_name = "WPM", default_value_t = 180, value_parser = clap::value_parser!(u32).range(75..=650))]
        rate: u32,
        /// The face whose mouth moves (the embedded default when left out).
        #[arg(long, value_name = "FACE")]
        face: Option<String>,
        /// The text.
        #[arg(required = true, value_name = "TEXT")]
        text: Vec<String>,
    },
    /// Show a face in a window (or fullscreen), posed by --set. Quit with
    /// Ctrl+Shift+Q (Escape too when not fullscreen), SIGINT or SIGTERM.
    Show {
        /// A face file; the embedded default face when left out.
        #[arg(value_name = "FACE")]
        face: Option<String>,
        #[command(flatten)]
        pose: PoseArgs,
        #[command(flatten)]
        render: RenderArgs,
        #[command(flatten)]
        window: WindowArgs,
    },
    /// Print, as JSON, the motors and every polygon in drawing order, in
    /// face units and projected into the image.
    Pose {
        /// A face file; the embedded default face when left out.
        #[arg(value_name = "FACE")]
        face: Option<String>,
        #[command(flatten)]
        pose: PoseArgs,
    },
}

/// Arguments shared by everything that poses a face.
#[derive(Debug, Args)]
pub struct PoseArgs {
    /// Set a motor in its own units (percent or degrees), e.g. `Brl=100`
    /// or `Hh=-30`. Repeatable.
    #[arg(long = "set", value_name = "CODE=VALUE", value_parser = parse_set)]
    pub set: Vec<(Motor, f32)>,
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

    /// The face's rest state with the `--set` values applied, each checked
    /// against the face's limits.
    pub fn motors(&self, face: &Face) -> Result<MotorState> {
        let mut m = face.rest();
        for (motor, value) in &self.set {
            let (lo, hi) = face.design().command_range(*motor);
            if !(lo..=hi).contains(value) {
                bail!(
                    "--set {motor}={value}: outside {motor}'s range {lo} to {hi} ({}) in face {:?}",
                    motor.unit().name(),
                    face.name()
                );
            }
            m.set(*motor, *value);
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

/// Arguments of the Animator's main loop.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Loop time in milliseconds (the paper's was 100, 10 frames a second).
    #[arg(long, value_name = "MS", default_value_t = 1000.0 / 60.0, value_parser = parse_loop_ms)]
    pub loop_ms: f64,
    /// TCP port for the protocol (0 picks a free one).
    #[arg(long, default_value_t = 4050)]
    pub port: u16,
    /// Address to listen on; 0.0.0.0 accepts other machines (see the README).
    #[arg(long, default_value = "127.0.0.1")]
    pub bind: String,
    /// Most clients connected at once; the next is told why it is refused.
    #[arg(long, value_name = "N", default_value_t = 64)]
    pub max_clients: usize,
    /// Force a window (the default when a display is present).
    #[arg(long, conflicts_with_all = ["fullscreen", "headless"])]
    pub window: bool,
    /// Borderless fullscreen on the primary monitor, for kiosks.
    #[arg(long, conflicts_with = "headless")]
    pub fullscreen: bool,
    /// No window: animate, render offscreen and answer queries.
    #[arg(long)]
    pub headless: bool,
    /// With --headless: skip rendering frames.
    #[arg(long, requires = "headless")]
    pub no_render: bool,
    /// `on`: wait for the display (FIFO); `off`: the fastest present mode.
    #[arg(long, value_name = "on|off", default_value = "on", value_parser = parse_on_off, action = clap::ArgAction::Set)]
    pub vsync: bool,
    /// Stop after this many loops (for tests and benchmarks).
    #[arg(long, value_name = "N")]
    pub loops: Option<u64>,
    /// Show the terminal console in this terminal, beside the window or
    /// headless animator (logs go to its log pane). Quitting it stops the
    /// animator.
    #[arg(long)]
    pub console: bool,
    #[command(flatten)]
    pub speech: SpeechArgs,
}

/// How `$` records are spoken.
#[derive(Debug, Args)]
pub struct SpeechArgs {
    /// `none` (the mouth still moves), or `dectalk:/dev/ttyUSB0[@BAUD]`
    /// (9600 baud by default).
    #[arg(long, value_name = "SPEC", default_value = "none")]
    pub speech: String,
    /// DECtalk voice: paul harry frank dennis betty ursula rita wendy kit val.
    #[arg(long, default_value = "paul")]
    pub voice: String,
    /// Speaking rate in words per minute (75 to 650).
    #[arg(long, value_name = "WPM", default_value_t = 180, value_parser = clap::value_parser!(u32).range(75..=650))]
    pub rate: u32,
    /// Serial flow control: xonxoff, rtscts or none.
    #[arg(long, value_name = "FLOW", default_value = "xonxoff")]
    pub serial_flow: String,
    /// Serial data bits, parity and stop bits.
    #[arg(long, value_name = "FORMAT", default_value = "8N1")]
    pub serial_format: String,
    /// Let client text carry DECtalk `[:` in-line commands (off: they are
    /// neutralised, as are control bytes).
    #[arg(long)]
    pub allow_inline_commands: bool,
}

impl SpeechArgs {
    /// The speech options and the synthesizer's port.
    pub fn options(&self) -> Result<(SpeechOptions, Option<SerialConfig>)> {
        let serial = match self.speech.as_str() {
            "none" => None,
            spec => {
                let path = spec.strip_prefix("dectalk:").ok_or_else(|| {
                    anyhow!("--speech {spec:?}: expected none or dectalk:/dev/DEVICE[@BAUD]")
                })?;
                let mut c =
                    SerialConfig::parse(path).map_err(|e| anyhow!("--speech {spec:?}: {e}"))?;
                c.set_flow(&self.serial_flow)
                    .map_err(|e| anyhow!("--serial-flow {e}"))?;
                c.set_format(&self.serial_format)
                    .map_err(|e| anyhow!("--serial-format {e}"))?;
                Some(c)
            }
        };
        let voice = crate::speech::dectalk::voice_code(&self.voice).ok_or_else(|| {
            let names: Vec<&str> = crate::speech::dectalk::VOICES.iter().map(|v| v.0).collect();
            anyhow!(
                "--voice {:?}: the voices are {}",
                self.voice,
                names.join(", ")
            )
        })?;
        let options = SpeechOptions {
            synthesizer: serial.as_ref().map(|c| format!("dectalk {}", c.path)),
            voice,
            rate_wpm: self.rate,
            allow_inline: self.allow_inline_commands,
        };
        Ok((options, serial))
    }
}

fn parse_loop_ms(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("{s:?} is not a number of milliseconds"))?;
    if !(v.is_finite() && (1.0..=10_000.0).contains(&v)) {
        return Err(format!("{s:?}: the loop time must be 1 to 10000 ms"));
    }
    Ok(v)
}

/// Arguments for the animator's window.
#[derive(Debug, Args)]
pub struct WindowArgs {
    /// Borderless fullscreen on the primary monitor, cursor hidden; Escape
    /// does not quit (Ctrl+Shift+Q or a signal does).
    #[arg(long)]
    pub fullscreen: bool,
    /// `on`: wait for the display (FIFO); `off`: the fastest present mode.
    #[arg(long, value_name = "on|off", default_value = "on", value_parser = parse_on_off, action = clap::ArgAction::Set)]
    pub vsync: bool,
    /// Close after this many frames (for tests and benchmarks).
    #[arg(long, value_name = "N")]
    pub frames: Option<u64>,
}

impl WindowArgs {
    pub fn options(&self, title: &str, size: (u32, u32)) -> WindowOptions {
        WindowOptions {
            title: title.to_string(),
            size,
            fullscreen: self.fullscreen,
            vsync: self.vsync,
            frames: self.frames,
        }
    }
}

fn parse_on_off(s: &str) -> Result<bool, String> {
    match s.trim().to_ascii_lowercase().as_str() {
        "on" | "yes" | "true" | "1" => Ok(true),
        "off" | "no" | "false" | "0" => Ok(false),
        _ => Err(format!("{s:?}: expected on or off")),
    }
}

/// A face held in one pose, for `show`.
struct Still<'a> {
    face: &'a Face,
    motors: MotorState,
    scale: f32,
}

impl FrameSource for Still<'_> {
    fn frame(&mut self, width: u32, height: u32, scene: &mut Scene) {
        let view = View {
            width,
            height,
            scale: self.scale,
        };
        self.face.pose_into(&self.motors, view, scene);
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

fn parse_set(s: &str) -> Result<(Motor, f32), String> {
    let (code, value) = s
        .split_once('=')
        .ok_or_else(|| format!("{s:?}: expected CODE=VALUE, e.g. Brl=100"))?;
    let motor = Motor::from_code(code.trim()).ok_or_else(|| {
        let known: Vec<&str> = Motor::ALL.iter().map(|m| m.code()).collect();
        format!(
            "unknown motor {:?}; the motors are {}",
            code.trim(),
            known.join(", ")
        )
    })?;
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

/// Loads a face file, or the embedded default face for `None`/`default`.
pub fn load_face(name: Option<&str>) -> Result<Face> {
    match name {
        None | Some("default") => Ok(Face::default_face()),
        Some(path) => Ok(tfo::load(&PathBuf::from(path))?),
    }
}

/// Runs the command line; the exit code is 0 on success, 1 on an error.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let mut logger =
        env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("info"));
    logger.format_timestamp_millis();
    // An in-process console covers the terminal: logs go to its pane.
    if matches!(&cli.command, Command::Run { run, .. } if run.console) {
        logger.target(env_logger::Target::Pipe(Box::new(crate::console::LogPane)));
    }
    logger.init();
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        Command::Check { faces } => check(&faces),
        Command::Render {
            face,
            out,
            pose,
            render,
        } => {
            let face = load_face(face.as_deref())?;
            let motors = pose.motors(&face)?;
            let scene = face.pose(&motors, pose.view());
            let mut renderer = Renderer::new(&render.options())?;
            let image = renderer.render(&scene)?;
            let png = image.to_png().context("encoding the PNG")?;
            std::fs::write(&out, png).with_context(|| format!("writing {}", out.display()))?;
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
        Command::Run {
            face,
            run,
            pose,
            render,
        } => {
            let face = load_face(face.as_deref())?;
            let mode = if run.headless {
                Mode::Headless
            } else if run.fullscreen {
                Mode::Fullscreen
            } else if run.window {
                Mode::Window
            } else {
                Mode::Auto
            };
            let (speech, serial) = run.speech.options()?;
            let options = RunOptions {
                loop_us: (run.loop_ms * 1000.0).round() as u64,
                bind: run.bind.clone(),
                port: run.port,
                max_clients: run.max_clients.max(1),
                mode,
                view: pose.view(),
                render: render.options(),
                vsync: run.vsync,
                loops: run.loops,
                headless_render: !run.no_render,
                initial: pose.motors(&face).map(|_| pose.set.clone())?,
                speech,
                serial,
            };
            let console_stop = Arc::new(AtomicBool::new(false));
            let mut console = None;
            let summary = crate::app::run::run(&face, &options, |addr| {
                println!("listening on {addr}");
                use std::io::Write as _;
                let _ = std::io::stdout().flush();
                if run.console {
                    let stop = console_stop.clone();
                    let target = format!("127.0.0.1:{}", addr.port());
                    console = Some(std::thread::spawn(move || {
                        let result = crate::console::run(&target, stop);
                        // The operator quit the console: stop the animator.
                        let _ = signal_hook::low_level::raise(signal_hook::consts::SIGTERM);
                        result
                    }));
                }
            });
            // Restore the terminal before anything else is printed.
            console_stop.store(true, Ordering::Relaxed);
            if let Some(c) = console {
                match c.join() {
                    Ok(Err(e)) => log::warn!("console: {e}"),
                    Err(_) => log::warn!("console: it panicked"),
                    Ok(Ok(())) => {}
                }
            }
            let summary = summary?;
            println!(
                "stopped after {} frames ({} late)",
                summary.frames, summary.late
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Console { addr } => {
            crate::console::run(&addr, Arc::new(AtomicBool::new(false))).context("the terminal")?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Record {
            face,
            script,
            out,
            loop_ms,
            pose,
            render,
        } => {
            let face = load_face(face.as_deref())?;
            let name = script.display().to_string();
            let text =
                std::fs::read_to_string(&script).with_context(|| format!("reading {name}"))?;
            let script = crate::app::record::parse_script(&text, &name)?;
            let loop_us = (loop_ms * 1000.0).round() as u64;
            let bytes = crate::app::record::record(
                &face,
                &script,
                loop_us,
                pose.view(),
                &render.options(),
            )?;
            std::fs::write(&out, bytes).with_context(|| format!("writing {}", out.display()))?;
            log::info!("wrote {}", out.display());
            Ok(ExitCode::SUCCESS)
        }
        Command::SpeechPlan { rate, face, text } => {
            let face = load_face(face.as_deref())?;
            let mouth = crate::speech::plan::Mouth::of(&face);
            let plan = crate::speech::plan::plan(&text.join(" "), rate, &mouth);
            println!(
                "{}",
                serde_json::to_string_pretty(&plan).context("writing JSON")?
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Show {
            face,
            pose,
            render,
            window,
        } => {
            let face = load_face(face.as_deref())?;
            let motors = pose.motors(&face)?;
            let mut still = Still {
                face: &face,
                motors,
                scale: pose.scale,
            };
            let title = format!("toonface: {}", face.name());
            let stats = crate::window::run(
                &window.options(&title, pose.size),
                &render.options(),
                &mut still,
            )?;
            println!(
                "presented {} frames in {:.2} s ({:.1} fps)",
                stats.frames,
                stats.seconds,
                stats.fps()
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Pose { face, pose } => {
            let face = load_face(face.as_deref())?;
            let motors = pose.motors(&face)?;
            let scene = face.pose(&motors, pose.view());
            let json =
                serde_json::to_string_pretty(&pose_json(&face, &motors, &scene, pose.view()))
                    .context("writing JSON")?;
            println!("{json}");
            Ok(ExitCode::SUCCESS)
        }
    }
}

fn check(faces: &[String]) -> Result<ExitCode> {
    let mut failed = 0;
    for name in faces {
        match load_face(Some(name)) {
            Ok(face) => println!("{name}: {}", summary(&face)),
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

/// One line: the name, polygons by kind, and every motor's range.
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
    let motors: Vec<String> = Motor::ALL
        .iter()
        .map(|m| {
            let l = d.limits(*m);
            match m.unit() {
                Unit::Percent => format!("{m} {}..{}", l.min, l.max),
                Unit::Degrees => format!("{m} {}..{}°", l.min, l.max),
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
    color: String,
    face: Vec<[f32; 2]>,
    image: Vec<[f32; 2]>,
}

fn pose_json<'a>(face: &'a Face, motors: &MotorState, scene: &Scene, view: View) -> PoseJson<'a> {
    let d = face.design();
    let motors = Motor::ALL
        .iter()
        .map(|m| MotorJson {
            code: m.code(),
            cp: m.point_number(),
            dir: m.direction().number(),
            unit: m.unit().name(),
            value: motors.get(*m),
            p: face.p(*m, motors.get(*m)),
        })
        .collect();
    let polygons = scene
        .polygons
        .iter()
        .map(|p| {
            let (name, feature, motor) = match p.kind {
                PolygonKind::Hole => {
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
