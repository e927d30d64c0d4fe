//! The main loop (section 3.4): a constant loop time with absolute
//! deadlines. Each loop takes the records received, makes slices, executes
//! one slice per motor, draws, and waits for the next deadline; a loop that
//! ends after its next deadline is counted late, and one that falls a whole
//! loop behind starts a fresh schedule rather than racing to catch up.
//!
//! It runs in a window (windowed or fullscreen) or headless (still
//! animating, rendering offscreen and answering queries).

use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Receiver;
use std::time::{Duration, Instant};

use super::engine::Animator;
use super::server::{Event, Server, events};
use crate::face::Face;
use crate::geometry::{Scene, View};
use crate::render::{RenderOptions, Renderer};
use crate::window::{self, FrameSource, WindowError, WindowOptions};

/// Where the face is shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// A window when a display is present, headless otherwise.
    Auto,
    Window,
    Fullscreen,
    Headless,
}

#[derive(Debug, Clone)]
pub struct RunOptions {
    pub loop_us: u64,
    pub bind: String,
    pub port: u16,
    pub max_clients: usize,
    pub mode: Mode,
    /// Window size (or headless render size) and face scale.
    pub view: View,
    pub render: RenderOptions,
    pub vsync: bool,
    /// Stop after this many loops (for tests and benchmarks).
    pub loops: Option<u64>,
    /// Headless: render each frame offscreen (on by default).
    pub headless_render: bool,
    /// Motor values to start from instead of rest (own units).
    pub initial: Vec<(crate::face::Motor, f32)>,
    pub speech: crate::speech::SpeechOptions,
}

/// What a run did.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    pub frames: u64,
    pub late: u64,
    pub mode: Mode,
}

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("cannot listen on {addr}: {error}")]
    Listen { addr: String, error: std::io::Error },
    #[error(transparent)]
    Window(#[from] WindowError),
    #[error("signal handling: {0}")]
    Signal(std::io::Error),
}

/// Absolute deadlines, one loop time apart.
#[derive(Debug)]
struct Clock {
    period: Duration,
    deadline: Instant,
}

impl Clock {
    fn new(period: Duration) -> Clock {
        Clock {
            period,
            deadline: Instant::now(),
        }
    }

    /// Sleeps until the deadline; returns how late the wake-up was (ms).
    fn wait(&self) -> f64 {
        let now = Instant::now();
        if now < self.deadline {
            std::thread::sleep(self.deadline - now);
        }
        Instant::now()
            .saturating_duration_since(self.deadline)
            .as_secs_f64()
            * 1000.0
    }

    /// Ends a loop: the next deadline is one period on. Returns whether this
    /// loop overran it.
    fn end_loop(&mut self) -> bool {
        self.deadline += self.period;
        let now = Instant::now();
        if now <= self.deadline {
            return false;
        }
        if now > self.deadline + self.period {
            // A whole loop behind (a stall): start afresh from now.
            self.deadline = now;
        }
        true
    }
}

/// Whether a display is there to open a window on.
pub fn display_present() -> bool {
    ["DISPLAY", "WAYLAND_DISPLAY"]
        .iter()
        .any(|v| std::env::var_os(v).is_some_and(|s| !s.is_empty()))
}

/// Runs the Animator until SIGINT/SIGTERM (or the window closes, or
/// `loops` pass). `on_listen` is told the address once it listens.
pub fn run(
    face: &Face,
    options: &RunOptions,
    on_listen: impl FnOnce(SocketAddr),
) -> Result<Summary, RunError> {
    let quit = Arc::new(AtomicBool::new(false));
    for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(signal, Arc::clone(&quit)).map_err(RunError::Signal)?;
    }
    let (tx, rx) = events();
    let mut server =
        Server::start(&options.bind, options.port, options.max_clients, tx).map_err(|error| {
            RunError::Listen {
                addr: format!("{}:{}", options.bind, options.port),
                error,
            }
        })?;
    on_listen(server.addr);
    let mut animator = Animator::new(face, options.loop_us, options.speech.clone());
    for (motor, value) in &options.initial {
        animator.scheduler.command(*motor, *value, 0.0);
    }
    let mode = match options.mode {
        Mode::Auto if display_present() => Mode::Window,
        Mode::Auto => Mode::Headless,
        m => m,
    };
    let result = match mode {
        Mode::Window | Mode::Fullscreen => {
            let shown = windowed(&mut animator, &rx, options, mode == Mode::Fullscreen, &quit);
            match shown {
                // In auto mode any failure to show a window (no display, no
                // Vulkan for it) falls back to headless rather than quitting.
                Err(e) if options.mode == Mode::Auto && animator.frame == 0 => {
                    log::warn!("no window ({e}); running headless");
                    headless(&mut animator, &rx, options, &quit);
                    Ok(Mode::Headless)
                }
                other => other.map(|_| mode),
            }
        }
        _ => {
            headless(&mut animator, &rx, options, &quit);
            Ok(Mode::Headless)
        }
    };
    // Close every client before returning (and before the terminal, if
    // any, is restored by the caller).
    server.shutdown();
    let mode = result?;
    log::info!(
        "stopped after {} frames ({} late)",
        animator.frame,
        animator.late
    );
    Ok(Summary {
        frames: animator.frame,
        late: animator.late,
        mode,
    })
}

fn drain(animator: &mut Animator, rx: &Receiver<Event>) {
    while let Ok(event) = rx.try_recv() {
        animator.handle(event);
    }
}

fn headless(
    animator: &mut Animator,
    rx: &Receiver<Event>,
    options: &RunOptions,
    quit: &AtomicBool,
) {
    let mut renderer = if options.headless_render {
        match Renderer::new(&options.render) {
            Ok(r) => Some(r),
            Err(e) => {
                log::warn!("headless without rendering: {e}");
                None
            }
        }
    } else {
        None
    };
    log::info!(
        "running headless, loop {} ms{}",
        options.loop_us as f64 / 1000.0,
        if renderer.is_some() {
            ", rendering offscreen"
        } else {
            ""
        }
    );
    let mut clock = Clock::new(Duration::from_micros(options.loop_us));
    let mut scene = Scene::default();
    while !quit.load(Ordering::Relaxed) && options.loops.is_none_or(|n| animator.frame < n) {
        let jitter = clock.wait();
        animator.jitter_ms.push(jitter);
        drain(animator, rx);
        animator.step(Instant::now());
        let render_ms = renderer.as_mut().map(|r| {
            let t = Instant::now();
            animator
                .face()
                .pose_into(&animator.motors(), options.view, &mut scene);
            r.tessellate(&scene);
            if let Err(e) = r.draw(options.view.width, options.view.height, false) {
                log::warn!("render failed: {e}");
            }
            t.elapsed().as_secs_f64() * 1000.0
        });
        animator.frame_done(Instant::now(), render_ms);
        if clock.end_loop() {
            animator.late += 1;
        }
    }
    if let Some(r) = &renderer {
        for m in r.validation_messages() {
            log::error!("validation: {m}");
        }
    }
}

struct Windowed<'a, 'f> {
    animator: &'a mut Animator<'f>,
    rx: &'a Receiver<Event>,
    clock: Clock,
    quit: &'a AtomicBool,
    loops: Option<u64>,
    scale: f32,
    drawn_from: Instant,
}

impl FrameSource for Windowed<'_, '_> {
    fn tick(&mut self) -> bool {
        if self.quit.load(Ordering::Relaxed) || self.loops.is_some_and(|n| self.animator.frame >= n)
        {
            return false;
        }
        let jitter = self.clock.wait();
        self.animator.jitter_ms.push(jitter);
        drain(self.animator, self.rx);
        self.animator.step(Instant::now());
        self.drawn_from = Instant::now();
        true
    }

    fn pose(&mut self, width: u32, height: u32, scene: &mut Scene) {
        let view = View {
            width,
            height,
            scale: self.scale,
        };
        self.animator
            .face()
            .pose_into(&self.animator.motors(), view, scene);
    }

    fn presented(&mut self) {
        let now = Instant::now();
        let ms = now.saturating_duration_since(self.drawn_from).as_secs_f64() * 1000.0;
        self.animator.frame_done(now, Some(ms));
        if self.clock.end_loop() {
            self.animator.late += 1;
        }
    }
}

fn windowed(
    animator: &mut Animator,
    rx: &Receiver<Event>,
    options: &RunOptions,
    fullscreen: bool,
    quit: &AtomicBool,
) -> Result<(), WindowError> {
    let title = format!("toonface: {}", animator.face().name());
    let mut source = Windowed {
        animator,
        rx,
        clock: Clock::new(Duration::from_micros(options.loop_us)),
        quit,
        loops: options.loops,
        scale: options.view.scale,
        drawn_from: Instant::now(),
    };
    let window_options = WindowOptions {
        title,
        size: (options.view.width, options.view.height),
        fullscreen,
        vsync: options.vsync,
        frames: None,
    };
    window::run(&window_options, &options.render, &mut source).map(|_| ())
}
