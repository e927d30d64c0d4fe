//! `toonface show`: a still face in a window.

use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::Result;
use clap::Args;

use super::args::{FaceArg, PoseArgs, RenderArgs, WindowArgs};
use crate::face::{Face, MotorState};
use crate::geometry::{Scene, View};
use crate::window::FrameSource;

/// Show a face in a window (or fullscreen), posed by --set. Quit with
/// Ctrl+Shift+Q (Escape too when not fullscreen), SIGINT or SIGTERM.
#[derive(Debug, Args)]
pub struct Show {
    #[command(flatten)]
    face: FaceArg,
    #[command(flatten)]
    pose: PoseArgs,
    #[command(flatten)]
    render: RenderArgs,
    #[command(flatten)]
    window: WindowArgs,
    /// Close after this many loops, each presenting a frame or finding
    /// nothing changed (for tests and benchmarks).
    #[arg(long, value_name = "N")]
    frames: Option<u64>,
}

/// A face held in one pose, for `show`.
struct Still<'a> {
    face: &'a Face,
    motors: MotorState,
    scale: f32,
    /// When the next frame is due, when the window draws only changes:
    /// a still face then costs nothing between the window system's
    /// requests. None: frames as fast as the window presents them.
    next: Option<Instant>,
}

/// How often a still face looks for a change (a resize).
const STILL_LOOP: Duration = Duration::from_micros(16_667);

impl FrameSource for Still<'_> {
    fn due(&mut self) -> Option<Instant> {
        self.next
    }

    fn wait(&mut self) -> bool {
        if let Some(next) = &mut self.next {
            *next = (*next + STILL_LOOP).max(Instant::now());
        }
        true
    }

    fn frame(&mut self, width: u32, height: u32, scene: &mut Scene) {
        let view = View {
            width,
            height,
            scale: self.scale,
        };
        self.face.pose_into(&self.motors, view, scene);
    }
}

impl Show {
    pub fn run(self) -> Result<ExitCode> {
        let face = self.face.load()?;
        let motors = self.pose.motors(&face)?;
        let mut still = Still {
            face: &face,
            motors,
            scale: self.pose.scale,
            next: (!self.window.redraw).then(Instant::now),
        };
        let title = format!("toonface: {}", face.name());
        let window = self.window.options(&title, self.pose.size, self.frames);
        let stats = crate::window::run(&window, &self.render.options(), &mut still)?;
        super::print_line(format_args!(
            "presented {} frames in {:.2} s ({:.1} fps)",
            stats.frames,
            stats.seconds,
            stats.fps()
        ));
        Ok(ExitCode::SUCCESS)
    }
}
