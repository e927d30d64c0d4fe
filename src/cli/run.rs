//! `toonface run`: the Animator.

use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Result, anyhow, bail};
use clap::Args;

use super::args::{CastArgs, FaceArg, IdleArgs, PoseArgs, RenderArgs, WindowArgs, parse_loop_ms};
use crate::app::run::{Mode, RunOptions};
use crate::app::server::{Auth, ServerOptions, Token};
use crate::app::synth::dectalk::SerialConfig;
use crate::app::synth::espeak::EspeakVoice;
use crate::app::web::WebOptions;
use crate::speech::SpeechOptions;

/// The Animator: load a face, take motor and speech commands over TCP in
/// the paper's protocol, and animate it in a window, fullscreen, or
/// headless. Stop with SIGINT/SIGTERM (or Ctrl+Shift+Q in the window).
#[derive(Debug, Args)]
pub struct Run {
    #[command(flatten)]
    face: FaceArg,
    #[command(flatten)]
    cast: CastArgs,
    #[command(flatten)]
    run: RunArgs,
    #[command(flatten)]
    pose: PoseArgs,
    #[command(flatten)]
    render: RenderArgs,
}

impl Run {
    /// Loads the faces (or the scene's) as `run` would, to tell a mistake
    /// before the Animator is installed as a service.
    pub fn check_faces(&self) -> Result<()> {
        self.cast.members(&self.face).map(|_| ())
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
    /// Most clients connected at once; the next is told why it is refused
    /// (one more from this machine may still come in as the operator's
    /// console: see the README).
    #[arg(long, value_name = "N", default_value_t = 64)]
    pub max_clients: usize,
    /// A file holding a secret: every client's first line must then be
    /// `! auth SECRET`. Needed (or --no-auth) to bind a non-loopback
    /// address.
    #[arg(long, value_name = "FILE", conflicts_with = "no_auth")]
    pub token: Option<std::path::PathBuf>,
    /// Let anyone who can reach the port drive the face, on any address.
    #[arg(long)]
    pub no_auth: bool,
    /// Serve the viewer page at http://ADDR:PORT/ and the protocol over
    /// WebSocket there (a loopback address unless --token or --no-auth,
    /// as for --bind).
    #[arg(long, value_name = "ADDR:PORT")]
    pub web: Option<String>,
    /// An origin (http://host:port) besides the viewer's own whose pages
    /// may open a WebSocket; may be given more than once.
    #[arg(long, value_name = "ORIGIN", requires = "web")]
    pub web_origin: Vec<String>,
    /// Force a window (the default when a display is present).
    #[arg(long, conflicts_with_all = ["fullscreen", "headless"])]
    pub window: bool,
    /// No window: animate, render offscreen and answer queries.
    #[arg(long, conflicts_with = "fullscreen")]
    pub headless: bool,
    /// With --headless: make no renderer at start (no Vulkan at all while
    /// no client asks for a frame); the first `? frame` makes one then, or
    /// is answered with why it cannot.
    #[arg(long, requires = "headless")]
    pub no_render: bool,
    /// Stop after this many loops (for tests and benchmarks).
    #[arg(long, value_name = "N")]
    pub loops: Option<u64>,
    /// Show the terminal console in this terminal, beside the window or
    /// headless animator (logs go to its log pane). Quitting it stops the
    /// animator.
    #[arg(long)]
    pub console: bool,
    #[command(flatten)]
    pub display: WindowArgs,
    #[command(flatten)]
    pub speech: SpeechArgs,
    #[command(flatten)]
    pub idle: IdleArgs,
}

fn parse_lead(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if (0.0..=200.0).contains(&v) => Ok(v),
        _ => Err(format!("`{s}`: a lead is 0 to 200 ms")),
    }
}

/// How `$` records are spoken.
#[derive(Debug, Args)]
pub struct SpeechArgs {
    /// `none` (the mouth still moves), `dectalk:/dev/ttyUSB0[@BAUD]`
    /// (9600 baud by default), or `espeak[:VOICE]` (espeak-ng, loaded at
    /// run time; voices as `espeak-ng --voices` lists them).
    #[arg(long, value_name = "SPEC", default_value = "none")]
    pub speech: String,
    /// With espeak, clips and streams: write each utterance's voice to a
    /// file of its own instead of playing it, numbered in the order spoken
    /// (FILE-1.wav, FILE-2.wav...; on a stage FILE-NAME-1.wav).
    #[arg(long, value_name = "FILE.wav")]
    pub audio_out: Option<std::path::PathBuf>,
    /// The folder clients' `& NAME` records play clips from (WAV files;
    /// `NAME.marks` beside one holds its speech marks). Nothing outside
    /// it can be named.
    #[arg(long, value_name = "DIR")]
    pub clips: Option<std::path::PathBuf>,
    /// With espeak, clips and streams: the ALSA device to play on.
    #[arg(long, value_name = "NAME", default_value = "default")]
    pub audio_device: String,
    /// Whether the device opened when tried at start (tried once for the
    /// whole stage).
    #[arg(skip)]
    device_opens: std::cell::OnceCell<bool>,
    /// The voice: for a DECtalk paul (its default), harry, frank, dennis,
    /// betty, ursula, rita, wendy, kit or val; for espeak-ng any of its
    /// voices (`en`, its default, `en-us`, `en+f3`...).
    #[arg(long, value_name = "VOICE")]
    pub voice: Option<String>,
    /// With a DECtalk: how long before the voice is predicted to reach a
    /// word the mouth starts shaping it (ms, 0 to 200).
    #[arg(long, value_name = "MS", default_value_t = 40.0, value_parser = parse_lead)]
    pub speech_lead: f64,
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

use crate::app::run::Synthesizer as Voice;
use crate::app::synth::AudioOut;
use crate::app::synth::sound::SoundConfig;

impl SpeechArgs {
    /// The speech options and the synthesizer.
    pub fn options(&self) -> Result<(SpeechOptions, Voice)> {
        let out = match self.speech.split_once(':') {
            _ if self.speech == "none" => Voice::None,
            // --voice names an espeak voice too; en when it is not given.
            None if self.speech == "espeak" => {
                self.espeak(self.voice.as_deref().unwrap_or("en"))?
            }
            Some(("espeak", v)) if !v.is_empty() => self.espeak(v)?,
            Some(("dectalk", path)) => {
                let spec = &self.speech;
                let mut c =
                    SerialConfig::parse(path).map_err(|e| anyhow!("--speech {spec:?}: {e}"))?;
                c.set_flow(&self.serial_flow)
                    .map_err(|e| anyhow!("--serial-flow {e}"))?;
                c.set_format(&self.serial_format)
                    .map_err(|e| anyhow!("--serial-format {e}"))?;
                Voice::Dectalk(c)
            }
            _ => anyhow::bail!(
                "--speech {:?}: expected none, dectalk:/dev/DEVICE[@BAUD] or espeak[:VOICE]",
                self.speech
            ),
        };
        let dectalk_voice = match out {
            Voice::Espeak(_) => "paul",
            _ => self.voice.as_deref().unwrap_or("paul"),
        };
        let voice = crate::speech::dectalk::voice_code(dectalk_voice).ok_or_else(|| {
            let names: Vec<&str> = crate::speech::dectalk::VOICES.iter().map(|v| v.0).collect();
            anyhow!(
                "--voice {:?}: the DECtalk's voices are {}",
                dectalk_voice,
                names.join(", ")
            )
        })?;
        let synthesizer = match &out {
            Voice::None => None,
            Voice::Dectalk(c) => Some(format!("dectalk {}", c.path)),
            Voice::Espeak(e) => Some(format!("espeak-ng {}", e.voice.name)),
        };
        let options = SpeechOptions {
            synthesizer,
            voice,
            rate_wpm: self.rate,
            allow_inline: self.allow_inline_commands,
            phonemes: matches!(out, Voice::Espeak(_)),
            lead_ms: self.speech_lead,
            clips: self.clips.is_some(),
            ..SpeechOptions::default()
        };
        Ok((options, out))
    }

    /// The audio voice: clips from `--clips`, streams, played as espeak-ng
    /// is.
    pub fn sound(&self, frame_ms: f64) -> Result<SoundConfig> {
        if let Some(dir) = &self.clips
            && !dir.is_dir()
        {
            anyhow::bail!("--clips {}: not a folder", dir.display());
        }
        // Clips, or a device named: the device is tried now. A stream
        // alone tries it when the first one plays.
        let tried = self.clips.is_some() || self.audio_device != "default";
        Ok(SoundConfig {
            clips: self.clips.clone(),
            device: self.audio_device.clone(),
            audio_out: self.audio_out.as_deref().map(AudioOut::new),
            frame_ms,
            no_device: tried && !self.device_opens(),
        })
    }

    /// espeak-ng with `voice`: it must load and have the voice, or the run
    /// stops at start with what to install or which voices there are.
    fn espeak(&self, voice: &str) -> Result<Voice> {
        crate::app::synth::espeak::available()?;
        crate::app::synth::espeak::check_voice(voice)
            .map_err(|e| anyhow::anyhow!("--speech espeak:{voice}: {e}"))?;
        Ok(Voice::Espeak(crate::app::synth::espeak::EspeakConfig {
            voice: EspeakVoice::new(voice, self.rate.clamp(80, 450)),
            audio_out: self.audio_out.as_deref().map(AudioOut::new),
            device: self.audio_device.clone(),
            no_device: !self.device_opens(),
        }))
    }

    /// Whether the sound device opens (always, when the voice goes to
    /// `--audio-out`): tried once at start for every face of the stage, and
    /// said once, with what to do, when it does not.
    fn device_opens(&self) -> bool {
        *self.device_opens.get_or_init(|| {
            if self.audio_out.is_some() {
                return true;
            }
            match crate::app::audio::Pcm::open(&self.audio_device, 22050) {
                Ok(_) => true,
                Err(e) => {
                    log::warn!(
                        "speech: {e}: no sound (`aplay -L` lists ALSA's devices for --audio-device NAME; --audio-out FILE.wav writes the voice); the mouth follows the voice's timeline"
                    );
                    false
                }
            }
        })
    }
}

impl Run {
    /// Whether the console takes over this terminal (then logs go to its
    /// pane).
    pub fn console(&self) -> bool {
        self.run.console
    }

    fn options(&self) -> Result<RunOptions> {
        let run = &self.run;
        let mode = if run.headless {
            Mode::Headless
        } else if run.display.fullscreen {
            Mode::Fullscreen
        } else if run.window {
            Mode::Window
        } else {
            Mode::Auto
        };
        // Checks the --set values against every face's limits.
        for m in self.cast.members(&self.face)? {
            self.pose.motors(&m.face)?;
        }
        let (speech, voice) = run.speech.options()?;
        let auth = match (&run.token, run.no_auth) {
            (Some(path), _) => Auth::Token(Token::read(path).map_err(|e| anyhow!("--token: {e}"))?),
            (None, true) => Auth::Off,
            (None, false) => Auth::LoopbackOnly,
        };
        let web = match &run.web {
            None => None,
            Some(a) => {
                let addr: std::net::SocketAddr = a
                    .parse()
                    .map_err(|_| anyhow!("--web {a:?}: give an ADDR:PORT, as 127.0.0.1:8080"))?;
                if matches!(auth, Auth::LoopbackOnly) && !addr.ip().is_loopback() {
                    bail!(
                        "--web {addr}: another machine could drive the face; give --token FILE (or --no-auth), as for --bind"
                    );
                }
                Some(WebOptions {
                    bind: addr.ip().to_string(),
                    port: addr.port(),
                    origins: run.web_origin.clone(),
                })
            }
        };
        Ok(RunOptions {
            web,
            loop_us: (run.loop_ms * 1000.0).round() as u64,
            server: ServerOptions {
                bind: run.bind.clone(),
                port: run.port,
                max_clients: run.max_clients.max(1),
                auth,
            },
            mode,
            view: self.pose.view(),
            render: self.render.options(),
            vsync: run.display.vsync,
            redraw_always: run.display.redraw,
            present: run.display.present,
            loops: run.loops,
            headless_render: !run.no_render,
            initial: self.pose.set.clone(),
            sound: run.speech.sound(run.loop_ms)?,
            speech,
            voice,
            idle: run.idle.options(),
        })
    }

    pub fn run(self) -> Result<ExitCode> {
        let cast = self.cast.members(&self.face)?;
        let options = self.options()?;
        let console_stop = Arc::new(AtomicBool::new(false));
        let mut console = None;
        let secret = match &options.server.auth {
            Auth::Token(t) => Some(t.secret().to_string()),
            _ => None,
        };
        let summary = crate::app::run::run(&cast, &options, |addr, web| {
            super::print_line(format_args!("listening on {addr}"));
            if let Some(w) = web {
                super::print_line(format_args!("web viewer on http://{w}/"));
            }
            if self.run.console {
                let stop = console_stop.clone();
                let target = dial(addr).to_string();
                console = Some(std::thread::spawn(move || {
                    let result = crate::console::run(&target, secret.as_deref(), stop.clone());
                    // The operator quit the console: stop the animator. (Not
                    // when the animator is stopping already: a second signal
                    // would make it exit at once.)
                    if !stop.load(Ordering::Relaxed) {
                        let _ = signal_hook::low_level::raise(signal_hook::consts::SIGTERM);
                    }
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
        super::print_line(format_args!(
            "stopped after {} frames ({} late)",
            summary.frames, summary.late
        ));
        Ok(ExitCode::SUCCESS)
    }
}

/// The address to reach a server listening on `addr` from this machine:
/// itself, or loopback (of the same family) for an unspecified address.
fn dial(addr: std::net::SocketAddr) -> std::net::SocketAddr {
    use std::net::{IpAddr, Ipv4Addr, Ipv6Addr};
    let ip = match addr.ip() {
        IpAddr::V4(a) if a.is_unspecified() => IpAddr::V4(Ipv4Addr::LOCALHOST),
        IpAddr::V6(a) if a.is_unspecified() => IpAddr::V6(Ipv6Addr::LOCALHOST),
        ip => ip,
    };
    std::net::SocketAddr::new(ip, addr.port())
}

#[cfg(test)]
mod tests {
    use super::dial;

    #[test]
    fn the_console_dials_what_was_bound() {
        let d = |a: &str| dial(a.parse().unwrap()).to_string();
        assert_eq!(d("0.0.0.0:4050"), "127.0.0.1:4050");
        assert_eq!(d("[::]:4050"), "[::1]:4050");
        assert_eq!(d("[::1]:7"), "[::1]:7");
        assert_eq!(d("192.168.1.5:4050"), "192.168.1.5:4050");
    }
}
