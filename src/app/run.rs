//! The live loop (section 3.4) on the wall clock: each loop waits for the
//! engine's next deadline, runs one [`Stage::tick`] with what arrived from
//! the network and the synthesizer, draws, and tells the engine when the
//! frame is done (which is where late loops and stalls are counted).
//!
//! It runs in a window (windowed or fullscreen) or headless (still
//! animating, rendering offscreen and answering queries).

use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use super::server::{Inbox, Server, ServerError, ServerOptions};
use super::service::Notifier;
use super::snapshot::Snapshots;
use super::synth::Voices;
use super::synth::dectalk::{self, SerialConfig};
use super::synth::espeak::EspeakConfig;
use super::synth::sound::SoundConfig;
use super::web::Web;
use crate::engine::idle::IdleOptions;
use crate::face::Motor;
use crate::geometry::{Scene, View};
use crate::render::{Presented, RenderOptions, Renderer};
use crate::speech::SpeechOptions;
use crate::stage::Input;
use crate::stage::Stage;
use crate::stage::{Member, StageError};
use crate::window::{self, FrameSource, WindowError, WindowOptions};

/// The longest the loop sleeps before it looks for a signal again.
const SIGNAL_SLICE: std::time::Duration = std::time::Duration::from_millis(50);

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
    /// The viewer page and WebSocket (`--web`), if asked for.
    pub web: Option<crate::app::web::WebOptions>,
    /// Where clients connect, and who may.
    pub server: ServerOptions,
    pub mode: Mode,
    /// Window size (or headless render size) and face scale.
    pub view: View,
    pub render: RenderOptions,
    pub vsync: bool,
    /// A window redraws whole frames every loop, changed or not.
    pub redraw_always: bool,
    /// How a window's frames reach the screen.
    pub present: window::PresentPath,
    /// Stop after this many loops (for tests and benchmarks).
    pub loops: Option<u64>,
    /// Headless: render each frame offscreen (on by default).
    pub headless_render: bool,
    /// Motor values to start from instead of rest (own units).
    pub initial: Vec<(Motor, f32)>,
    pub speech: SpeechOptions,
    /// The synthesizer.
    pub voice: Synthesizer,
    /// The audio voice (clips and streams).
    pub sound: SoundConfig,
    /// Blinks, breathing and gaze.
    pub idle: IdleOptions,
}

/// Where `$` records are spoken.
#[derive(Debug, Clone, PartialEq)]
pub enum Synthesizer {
    None,
    Dectalk(SerialConfig),
    Espeak(EspeakConfig),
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
    #[error(transparent)]
    Server(#[from] ServerError),
    #[error(transparent)]
    Window(#[from] WindowError),
    #[error("signal handling: {0}")]
    Signal(std::io::Error),
    #[error(transparent)]
    Stage(#[from] StageError),
    #[error("{0}")]
    Voice(String),
    #[error(transparent)]
    Web(#[from] crate::app::web::WebError),
}

/// Whether a display is there to open a window on.
pub fn display_present() -> bool {
    ["DISPLAY", "WAYLAND_DISPLAY"]
        .iter()
        .any(|v| std::env::var_os(v).is_some_and(|s| !s.is_empty()))
}

/// The engine on the wall clock, fed from the network and the synthesizer:
/// what the headless loop and the window both drive.
struct Live<'a, 'f> {
    engine: Stage<'f>,
    network: Inbox,
    /// This loop's inputs (kept to reuse their memory).
    inputs: Vec<Input>,
    /// Each face's voices.
    voices: Vec<Voices>,
    quit: &'a AtomicBool,
    loops: Option<u64>,
    /// The viewer page and its WebSockets.
    web: Option<Web>,
    /// The service manager, when there is one.
    service: Notifier,
    /// What `STATUS=` says once the loop runs.
    status: String,
}

impl Live<'_, '_> {
    /// Waits for the next loop's deadline; false when it is time to stop.
    fn wait(&mut self) -> bool {
        if self.quit.load(Ordering::Relaxed) || self.loops.is_some_and(|n| self.engine.frame() >= n)
        {
            return false;
        }
        if self.engine.frame() == 0 {
            // The first loop starts now, not when the engine was made: the
            // renderer or the window took their time since.
            self.engine.start_loops(Instant::now());
        }
        // READY and the watchdog's pings come from the loop itself: a loop
        // that stops here stops them.
        let status = &self.status;
        self.service.loop_runs(Instant::now(), || status.clone());
        // Sleep to the deadline a slice at a time, so a signal is acted on
        // within a slice even at a loop time of seconds.
        let deadline = self.engine.deadline();
        loop {
            let now = Instant::now();
            if now >= deadline {
                return true;
            }
            if self.quit.load(Ordering::Relaxed) {
                return false;
            }
            std::thread::sleep((deadline - now).min(SIGNAL_SLICE));
        }
    }

    /// One engine step now, with whatever arrived since the last one.
    fn tick(&mut self, view: View, scene: &mut Scene) {
        // What the synthesizers said back comes first, then the clients.
        for (face, v) in self.voices.iter().enumerate() {
            let heard = v.heard().map(|message| Input::Port { face, message });
            self.inputs.extend(heard);
        }
        self.network.take(&mut self.inputs);
        let inputs = self.inputs.drain(..);
        let said = self.engine.tick(Instant::now(), inputs, view, scene);
        if let Some(w) = self.web.as_mut() {
            w.publish(scene);
        }
        for (v, said) in self.voices.iter().zip(said) {
            for m in said {
                v.send(m);
            }
        }
    }
}

/// Each face's voices and speech options: a face with a DECtalk of its
/// own (a scene file's `dectalk`) speaks on it; with espeak-ng every face
/// has its own thread, in its own voice (the sound server mixes faces that
/// speak at once); the run's DECtalk speaks for the first face, and the
/// others' mouths follow the estimate. Every face has an audio voice of
/// its own for clips and streams.
fn voices(
    cast: &[Member],
    options: &RunOptions,
) -> Result<(Vec<SpeechOptions>, Vec<Voices>), RunError> {
    let mut speech = Vec::new();
    let mut ports = Vec::new();
    // `--audio-out`: one count of utterances per face, its voices sharing
    // it; on a stage each face's files have its name.
    let audio_out: Vec<Option<super::synth::AudioOut>> = cast
        .iter()
        .map(|m| {
            let out = options.sound.audio_out.as_ref()?;
            Some(if cast.len() > 1 {
                out.for_face(&m.name)
            } else {
                out.clone()
            })
        })
        .collect();
    for (k, m) in cast.iter().enumerate() {
        let rate = m.voice.rate_or(options.speech.rate_wpm);
        let base = SpeechOptions {
            rate_wpm: rate,
            ..options.speech.clone()
        };
        let dectalk = |c: SerialConfig| {
            let init = crate::speech::dectalk::init(base.voice, rate);
            let o = SpeechOptions {
                synthesizer: Some(format!("dectalk {}", c.path)),
                phonemes: false,
                ..base.clone()
            };
            (o, Some(dectalk::link(c, init)))
        };
        let (o, port) =
            match (&m.voice.dectalk, &options.voice) {
                (Some(spec), _) => dectalk(SerialConfig::parse(spec).map_err(|e| {
                    RunError::Voice(format!("face {}: dectalk {spec:?}: {e}", m.name))
                })?),
                (None, Synthesizer::Espeak(c)) => {
                    let mut c = c.clone();
                    c.voice = c.voice.for_face(&m.voice);
                    c.audio_out = audio_out.get(k).cloned().flatten();
                    let o = SpeechOptions {
                        synthesizer: Some(format!("espeak-ng {}", c.voice.name)),
                        ..base.clone()
                    };
                    (o, Some(super::synth::espeak::link(c)))
                }
                (None, Synthesizer::Dectalk(c)) if k == 0 => dectalk(c.clone()),
                _ => (Stage::lead_speaks(&base)[1].clone(), None),
            };
        speech.push(o);
        let mut sound = options.sound.clone();
        sound.audio_out = audio_out.get(k).cloned().flatten();
        ports.push(Voices {
            synth: port,
            sound: Some(super::synth::sound::link(sound)),
        });
    }
    Ok((speech, ports))
}

/// Runs the Animator on a stage of `cast` (names and faces; the first is
/// the one clients address at first and the one the synthesizer speaks
/// for) until SIGINT/SIGTERM (or the window closes, or `loops` pass).
/// `on_listen` is told the address once it listens.
pub fn run(
    cast: &[Member],
    options: &RunOptions,
    on_listen: impl FnOnce(SocketAddr, Option<SocketAddr>),
) -> Result<Summary, RunError> {
    let quit = Arc::new(AtomicBool::new(false));
    for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        // The first signal asks the loop to stop (within a loop); a second
        // one, while it is stopping, exits at once (status 1).
        signal_hook::flag::register_conditional_shutdown(signal, 1, Arc::clone(&quit))
            .map_err(RunError::Signal)?;
        signal_hook::flag::register(signal, Arc::clone(&quit)).map_err(RunError::Signal)?;
    }
    let (speech, voices) = voices(cast, options)?;
    let mut engine = Stage::cast(
        cast,
        options.loop_us,
        &speech,
        &options.idle,
        Instant::now(),
    )?;
    let (mut server, inbox) = Server::start(&options.server)?;
    let web = match &options.web {
        Some(w) => Some(Web::start(w, server.addr, options.render.background)?),
        None => None,
    };
    let status = format!(
        "animating {} on {}{}",
        engine.names(),
        server.addr,
        web.as_ref()
            .map(|w| format!(", viewer on http://{}/", w.addr))
            .unwrap_or_default()
    );
    on_listen(server.addr, web.as_ref().map(|w| w.addr));
    for a in engine.actors_mut() {
        for (motor, value) in &options.initial {
            a.engine.preset(*motor, *value);
        }
    }
    let mut live = Live {
        engine,
        network: inbox,
        inputs: Vec::new(),
        voices,
        quit: &quit,
        loops: options.loops,
        web,
        service: Notifier::from_env(),
        status,
    };
    let result = show(&mut live, options);
    live.service.stopping();
    // Close every client before returning (and before the terminal, if
    // any, is restored by the caller).
    server.shutdown();
    if let Some(w) = live.web.as_mut() {
        w.shutdown();
    }
    let mode = result?;
    let (frames, late) = (live.engine.frame(), live.engine.late());
    log::info!("stopped after {frames} frames ({late} late)");
    Ok(Summary { frames, late, mode })
}

/// Runs the loop in the mode asked for; returns the mode it ran in.
fn show(live: &mut Live, options: &RunOptions) -> Result<Mode, WindowError> {
    let mode = match options.mode {
        Mode::Auto if display_present() => Mode::Window,
        Mode::Auto => Mode::Headless,
        m => m,
    };
    if mode == Mode::Headless {
        headless(live, options);
        return Ok(Mode::Headless);
    }
    match windowed(live, options, mode == Mode::Fullscreen) {
        // In auto mode any failure to show a window (no display, no Vulkan
        // for it) falls back to headless rather than quitting.
        Err(e) if options.mode == Mode::Auto && live.engine.frame() == 0 => {
            log::warn!("no window ({e}); running headless");
            headless(live, options);
            Ok(Mode::Headless)
        }
        other => other.map(|_| mode),
    }
}

/// Headless, nothing is drawn but what a client asks for with `? frame`;
/// the loop itself only runs the engine.
fn headless(live: &mut Live, options: &RunOptions) {
    let mut renderer = None;
    if options.headless_render {
        // Made now, so the first `? frame` is answered at once.
        match Renderer::new(&options.render) {
            Ok(r) => renderer = Some(r),
            Err(e) => log::warn!("headless without rendering: {e}"),
        }
    }
    let offscreen = if renderer.is_some() {
        ", rendering offscreen on request"
    } else {
        ""
    };
    log::info!(
        "running headless, loop {} ms{offscreen}",
        options.loop_us as f64 / 1000.0
    );
    let mut snapshots = Snapshots::new(&options.render, renderer);
    let view = options.view;
    let mut scene = Scene::default();
    while live.wait() {
        live.tick(view, &mut scene);
        let render_ms = snapshots.serve(&mut live.engine, view);
        live.engine.frame_done(Instant::now(), render_ms);
    }
    if let Some(r) = snapshots.renderer() {
        for m in r.validation_messages() {
            log::error!("validation: {m}");
        }
    }
}

/// The window's source of frames: the live engine.
struct Windowed<'l, 'a, 'f> {
    live: &'l mut Live<'a, 'f>,
    scale: f32,
    drawn_from: Instant,
    /// The window's size at the last frame.
    view: View,
    snapshots: Snapshots,
}

impl FrameSource for Windowed<'_, '_, '_> {
    fn wait(&mut self) -> bool {
        self.live.wait()
    }

    fn due(&mut self) -> Option<Instant> {
        Some(self.live.engine.deadline())
    }

    fn frame(&mut self, width: u32, height: u32, scene: &mut Scene) {
        self.drawn_from = Instant::now();
        let view = View {
            width,
            height,
            scale: self.scale,
        };
        self.view = view;
        self.live.tick(view, scene);
    }

    fn presented(&mut self, what: Presented) {
        let now = Instant::now();
        // The time to draw and present a frame that reached the screen
        // (`? stats` render_ms; its samples count the frames presented).
        let ms = (what == Presented::Frame)
            .then(|| now.saturating_duration_since(self.drawn_from).as_secs_f64() * 1000.0);
        // `? frame` is drawn offscreen, after the window's frame.
        self.snapshots.serve(&mut self.live.engine, self.view);
        self.live.engine.frame_done(now, ms);
    }
}

fn windowed(live: &mut Live, options: &RunOptions, fullscreen: bool) -> Result<(), WindowError> {
    let window_options = WindowOptions {
        title: format!("toonface: {}", live.engine.names()),
        size: (options.view.width, options.view.height),
        fullscreen,
        vsync: options.vsync,
        frames: None,
        redraw_always: options.redraw_always,
        present: options.present,
    };
    let mut source = Windowed {
        live,
        scale: options.view.scale,
        drawn_from: Instant::now(),
        view: options.view,
        snapshots: Snapshots::new(&options.render, None),
    };
    window::run(&window_options, &options.render, &mut source).map(|_| ())
}
