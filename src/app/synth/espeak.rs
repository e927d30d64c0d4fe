//! espeak-ng, loaded at run time with libloading, so the binary builds and
//! runs where the library is missing (and says which package to install
//! when asked to use it). Text becomes 16-bit mono samples and the
//! phonemes espeak says, each with its position in the audio, from the
//! synth callback's phoneme events (`espeakINITIALIZE_PHONEME_EVENTS`;
//! checked against Debian 12's 1.51).
//!
//! espeak-ng keeps global state and is not thread-safe: one process-wide
//! instance behind a mutex, used in synchronous mode (the callback runs on
//! the calling thread, during `espeak_Synth`).
//!
//! One of the two places outside `toonface-render` with `unsafe` code (the
//! other is `app::audio`): every call into the C
//! library, each block with its SAFETY argument.

#![allow(unsafe_code)]

use std::cell::RefCell;
use std::ffi::{CString, c_char, c_int, c_short, c_uint, c_void};
use std::sync::{Mutex, OnceLock};

use crate::speech::Voice;
use crate::speech::viseme::Phoneme;

/// The library's names, newest first.
const LIBRARIES: [&str; 2] = ["libespeak-ng.so.1", "libespeak-ng.so"];

/// What to install when the library is missing.
pub const INSTALL: &str =
    "install espeak-ng (Debian: apt-get install libespeak-ng1 espeak-ng-data)";

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EspeakError {
    #[error("espeak-ng is not installed ({0}); {INSTALL}")]
    Missing(String),
    #[error("espeak-ng: {0}")]
    Failed(String),
}

/// What one text became.
#[derive(Debug, Clone, PartialEq)]
pub struct Synthesis {
    pub sample_rate: u32,
    pub samples: Vec<i16>,
    /// Each phoneme espeak said and where it starts in the audio.
    pub phonemes: Vec<Phoneme>,
    /// Each word's start (ms) and its character offset in the text.
    pub words: Vec<(f64, usize)>,
}

impl Synthesis {
    pub fn duration_ms(&self) -> f64 {
        self.samples.len() as f64 * 1000.0 / self.sample_rate.max(1) as f64
    }
}

/// `espeak_EVENT` (speak_lib.h): the union `id` is 8 bytes, pointer-aligned.
#[repr(C)]
struct Event {
    kind: c_int,
    unique_identifier: c_uint,
    text_position: c_int,
    length: c_int,
    audio_position: c_int,
    sample: c_int,
    user_data: *mut c_void,
    id: EventId,
}

#[repr(C)]
union EventId {
    number: c_int,
    name: *const c_char,
    string: [u8; 8],
}

const EVENT_LIST_TERMINATED: c_int = 0;
const EVENT_WORD: c_int = 1;
const EVENT_PHONEME: c_int = 7;
const AUDIO_OUTPUT_SYNCHRONOUS: c_int = 2;
const INITIALIZE_PHONEME_EVENTS: c_int = 0x0001;
const POS_CHARACTER: c_int = 1;
const CHARS_UTF8: c_uint = 1;
const PARAMETER_RATE: c_int = 1;
const PARAMETER_PITCH: c_int = 3;

type Callback = unsafe extern "C" fn(*mut c_short, c_int, *mut Event) -> c_int;
type Initialize = unsafe extern "C" fn(c_int, c_int, *const c_char, c_int) -> c_int;
type SetSynthCallback = unsafe extern "C" fn(Callback);
type SetParameter = unsafe extern "C" fn(c_int, c_int, c_int) -> c_int;
type SetVoiceByName = unsafe extern "C" fn(*const c_char) -> c_int;
type Synth = unsafe extern "C" fn(
    *const c_void,
    usize,
    c_uint,
    c_int,
    c_uint,
    c_uint,
    *mut c_uint,
    *mut c_void,
) -> c_int;

/// The loaded library and its entry points.
struct Library {
    sample_rate: u32,
    set_parameter: SetParameter,
    set_voice: SetVoiceByName,
    synth: Synth,
    /// Kept loaded for as long as the function pointers are used.
    _lib: libloading::Library,
}

impl std::fmt::Debug for Library {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "espeak-ng at {} Hz", self.sample_rate)
    }
}

/// What the callback collects, on the synthesizing thread.
#[derive(Default)]
struct Collected {
    samples: Vec<i16>,
    phonemes: Vec<Phoneme>,
    words: Vec<(f64, usize)>,
}

thread_local! {
    static COLLECTED: RefCell<Option<Collected>> = const { RefCell::new(None) };
}

/// The synth callback: appends the samples and reads the event list.
unsafe extern "C" fn callback(wav: *mut c_short, n: c_int, events: *mut Event) -> c_int {
    COLLECTED.with(|c| {
        let mut c = c.borrow_mut();
        let Some(c) = c.as_mut() else { return };
        if !wav.is_null() && n > 0 {
            // SAFETY: espeak passes `n` samples at `wav`, valid for the
            // duration of the call.
            let chunk = unsafe { std::slice::from_raw_parts(wav, n as usize) };
            c.samples.extend_from_slice(chunk);
        }
        let mut e = events;
        // SAFETY: the event list is an array ended by an event of type
        // LIST_TERMINATED, valid for the duration of the call.
        while !e.is_null() && unsafe { (*e).kind } != EVENT_LIST_TERMINATED {
            // SAFETY: `e` points into that array, before its end.
            let ev = unsafe { &*e };
            let at = ev.audio_position as f64;
            match ev.kind {
                EVENT_PHONEME => {
                    // SAFETY: phoneme events carry the name in `string`
                    // (8 bytes, zero-terminated unless all 8 are used).
                    let bytes = unsafe { ev.id.string };
                    let end = bytes.iter().position(|b| *b == 0).unwrap_or(8);
                    let name = String::from_utf8_lossy(&bytes[..end]).into_owned();
                    c.phonemes.push(Phoneme { at_ms: at, name });
                }
                EVENT_WORD => c.words.push((at, ev.text_position.max(1) as usize - 1)),
                _ => {}
            }
            // SAFETY: not the terminator yet, so the next element exists.
            e = unsafe { e.add(1) };
        }
    });
    0
}

static ESPEAK: OnceLock<Result<Mutex<Library>, EspeakError>> = OnceLock::new();

fn load() -> Result<Library, EspeakError> {
    let mut last = String::new();
    for name in LIBRARIES {
        // SAFETY: loading espeak-ng runs its initialisers, which have no
        // preconditions.
        match unsafe { libloading::Library::new(name) } {
            Ok(lib) => return open(lib),
            Err(e) => last = e.to_string(),
        }
    }
    Err(EspeakError::Missing(last))
}

/// Looks up the entry points and initialises the library.
fn open(lib: libloading::Library) -> Result<Library, EspeakError> {
    let missing = |e: libloading::Error| EspeakError::Failed(format!("a function is missing: {e}"));
    // SAFETY: each symbol is looked up with the signature speak_lib.h
    // gives it; the pointers are used only while `lib` is loaded (it moves
    // into the returned Library).
    let (initialize, set_callback, set_parameter, set_voice, synth) = unsafe {
        (
            *lib.get::<Initialize>(b"espeak_Initialize\0")
                .map_err(missing)?,
            *lib.get::<SetSynthCallback>(b"espeak_SetSynthCallback\0")
                .map_err(missing)?,
            *lib.get::<SetParameter>(b"espeak_SetParameter\0")
                .map_err(missing)?,
            *lib.get::<SetVoiceByName>(b"espeak_SetVoiceByName\0")
                .map_err(missing)?,
            *lib.get::<Synth>(b"espeak_Synth\0").map_err(missing)?,
        )
    };
    // SAFETY: synchronous output, the default buffer, the default data
    // path (a null pointer is allowed), phoneme events on.
    let rate = unsafe {
        initialize(
            AUDIO_OUTPUT_SYNCHRONOUS,
            0,
            std::ptr::null(),
            INITIALIZE_PHONEME_EVENTS,
        )
    };
    if rate <= 0 {
        return Err(EspeakError::Failed(
            "espeak_Initialize failed (is espeak-ng-data installed?)".into(),
        ));
    }
    // SAFETY: `callback` has the t_espeak_callback signature and lives for
    // the whole program.
    unsafe { set_callback(callback) };
    Ok(Library {
        sample_rate: rate as u32,
        set_parameter,
        set_voice,
        synth,
        _lib: lib,
    })
}

/// espeak-ng's sample rate (loading it once, for good).
pub fn sample_rate() -> Result<u32, EspeakError> {
    match ESPEAK.get_or_init(|| load().map(Mutex::new)) {
        Ok(l) => Ok(l.lock().map(|l| l.sample_rate).unwrap_or(22_050)),
        Err(e) => Err(e.clone()),
    }
}

/// Whether espeak-ng can be loaded here (loading it once, for good).
pub fn available() -> Result<(), EspeakError> {
    match ESPEAK.get_or_init(|| load().map(Mutex::new)) {
        Ok(_) => Ok(()),
        Err(e) => Err(e.clone()),
    }
}

/// Whether espeak-ng has a voice called `name`: the error says what to run
/// to list them, so a run with a voice that does not exist stops at start.
pub fn check_voice(name: &str) -> Result<(), EspeakError> {
    let lib = match ESPEAK.get_or_init(|| load().map(Mutex::new)) {
        Ok(l) => l,
        Err(e) => return Err(e.clone()),
    };
    let lib = lib
        .lock()
        .map_err(|_| EspeakError::Failed("an earlier synthesis panicked".into()))?;
    let voice = CString::new(name)
        .map_err(|_| EspeakError::Failed(format!("voice {name:?} holds a zero byte")))?;
    // SAFETY: a zero-terminated name; the library is initialised, and the
    // mutex keeps any other thread out of it meanwhile.
    if unsafe { (lib.set_voice)(voice.as_ptr()) } != 0 {
        return Err(EspeakError::Failed(format!(
            "espeak-ng has no voice {name:?}: `espeak-ng --voices` lists them (en, en-us, de, fr, ...)"
        )));
    }
    Ok(())
}

/// An espeak-ng voice as it speaks.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EspeakVoice {
    /// espeak's voice name: `en`, `en-us`, `en+f3`...
    pub name: String,
    /// Words a minute, 80 to 450.
    pub rate_wpm: u32,
    /// 0 to 100, 50 the voice's own.
    pub pitch: u32,
}

impl EspeakVoice {
    /// `name` at `rate_wpm`, at the voice's own pitch.
    pub fn new(name: &str, rate_wpm: u32) -> EspeakVoice {
        EspeakVoice {
            name: name.to_string(),
            rate_wpm,
            pitch: crate::speech::voice::PITCH,
        }
    }

    /// This voice (the run's) as a face's own `voice` changes it.
    pub fn for_face(&self, voice: &Voice) -> EspeakVoice {
        EspeakVoice {
            name: voice.name_or(&self.name).to_string(),
            rate_wpm: voice.rate_or(self.rate_wpm),
            pitch: voice.pitch.unwrap_or(self.pitch),
        }
    }
}

/// Speaks `text` with `voice`, into samples and phonemes.
pub fn synthesize(text: &str, voice: &EspeakVoice) -> Result<Synthesis, EspeakError> {
    let EspeakVoice {
        name: voice,
        rate_wpm,
        pitch,
    } = voice;
    let (rate_wpm, pitch) = (*rate_wpm, *pitch);
    let lib = match ESPEAK.get_or_init(|| load().map(Mutex::new)) {
        Ok(l) => l,
        Err(e) => return Err(e.clone()),
    };
    let lib = lib
        .lock()
        .map_err(|_| EspeakError::Failed("an earlier synthesis panicked".into()))?;
    let voice_c = CString::new(voice.as_str())
        .map_err(|_| EspeakError::Failed(format!("voice {voice:?} holds a zero byte")))?;
    // SAFETY: a zero-terminated name; the library is initialised.
    if unsafe { (lib.set_voice)(voice_c.as_ptr()) } != 0 {
        return Err(EspeakError::Failed(format!(
            "no voice {voice:?} (espeak-ng --voices lists them)"
        )));
    }
    // SAFETY: a plain integer parameter.
    unsafe { (lib.set_parameter)(PARAMETER_RATE, rate_wpm.clamp(80, 450) as c_int, 0) };
    // SAFETY: a plain integer parameter (0 to 100, 50 the voice's own).
    unsafe { (lib.set_parameter)(PARAMETER_PITCH, pitch.min(100) as c_int, 0) };
    let text_c = CString::new(text.replace('\0', " ")).unwrap_or_default();
    let bytes = text_c.as_bytes_with_nul();
    COLLECTED.with(|c| *c.borrow_mut() = Some(Collected::default()));
    // SAFETY: `bytes` is zero-terminated UTF-8 of the given size and
    // outlives the call; in synchronous mode the callback runs on this
    // thread before espeak_Synth returns, and the mutex keeps any other
    // thread out of the library meanwhile.
    let status = unsafe {
        (lib.synth)(
            bytes.as_ptr().cast(),
            bytes.len(),
            0,
            POS_CHARACTER,
            0,
            CHARS_UTF8,
            std::ptr::null_mut(),
            std::ptr::null_mut(),
        )
    };
    let collected = COLLECTED
        .with(|c| c.borrow_mut().take())
        .unwrap_or_default();
    if status != 0 {
        return Err(EspeakError::Failed(format!(
            "espeak_Synth returned {status}"
        )));
    }
    Ok(Synthesis {
        sample_rate: lib.sample_rate,
        samples: collected.samples,
        phonemes: collected.phonemes,
        words: collected.words,
    })
}

/// Writes 16-bit mono samples as a WAV file (atomically).
pub fn write_wav(path: &std::path::Path, sample_rate: u32, samples: &[i16]) -> std::io::Result<()> {
    let spec = hound::WavSpec {
        channels: 1,
        sample_rate,
        bits_per_sample: 16,
        sample_format: hound::SampleFormat::Int,
    };
    let mut bytes = std::io::Cursor::new(Vec::new());
    {
        let mut w = hound::WavWriter::new(&mut bytes, spec).map_err(std::io::Error::other)?;
        for s in samples {
            w.write_sample(*s).map_err(std::io::Error::other)?;
        }
        w.finalize().map_err(std::io::Error::other)?;
    }
    crate::files::write_atomic(path, bytes.get_ref()).map_err(std::io::Error::other)
}

/// How `run` speaks with espeak-ng.
#[derive(Debug, Clone, PartialEq)]
pub struct EspeakConfig {
    pub voice: EspeakVoice,
    /// Where each utterance's voice is written, a numbered file each,
    /// instead of the sound device.
    pub audio_out: Option<super::AudioOut>,
    /// The ALSA device to play on (`default`).
    pub device: String,
    /// The device did not open at start (said then): play to no device.
    pub no_device: bool,
}

/// espeak-ng's thread: it takes `ToPort::Say` (the newest that interrupts
/// wins, as with a DECtalk), synthesizes, plays the voice (or writes it to
/// `audio_out`), and answers with the voice's timeline and the audio clock.
pub fn link(config: EspeakConfig) -> super::SynthLink {
    super::SynthLink::spawn("toonface-espeak", move |rx, tx| {
        espeak_worker(config, rx, tx)
    })
}

/// The utterance being played: its samples and how many were written.
struct Playing {
    samples: Vec<i16>,
    written: usize,
}

fn espeak_worker(
    config: EspeakConfig,
    rx: std::sync::mpsc::Receiver<crate::speech::ToPort>,
    tx: std::sync::mpsc::Sender<crate::speech::FromPort>,
) {
    use crate::speech::FromPort;
    let rate = match sample_rate() {
        Ok(rate) => {
            let _ = tx.send(FromPort::Connected);
            rate
        }
        Err(e) => {
            log::warn!("speech: {e}; the mouth still moves");
            let _ = tx.send(FromPort::Lost(e.to_string()));
            return;
        }
    };
    let mut pcm = open_device(&config, rate);
    let mut playing: Option<Playing> = None;
    loop {
        let Some(cmds) = commands(&rx, playing.is_none()) else {
            return;
        };
        for text in cmds {
            if let Some(p) = pcm.as_mut() {
                // A stop or a new utterance: the voice is cut.
                p.cut();
            }
            playing = text.and_then(|t| say(&config, &t, &tx));
            if pcm.is_none() {
                playing = None;
            }
        }
        if let (Some(p), Some(play)) = (pcm.as_mut(), playing.as_mut()) {
            match play_chunk(p, play, &tx) {
                Ok(true) => {}
                Ok(false) => playing = None,
                Err(e) => {
                    log::warn!("speech: {e}; no more sound");
                    pcm = None;
                    playing = None;
                }
            }
        }
    }
}

/// The sound device, unless the voice goes to a file; None (said once)
/// when there is none.
fn open_device(config: &EspeakConfig, rate: u32) -> Option<crate::app::audio::Pcm> {
    if config.audio_out.is_some() || config.no_device {
        return None;
    }
    match crate::app::audio::Pcm::open(&config.device, rate) {
        Ok(p) => {
            log::info!("speech: espeak-ng plays on {:?}", config.device);
            Some(p)
        }
        Err(e) => {
            log::warn!(
                "speech: {e}; the mouth follows the voice's timeline without sound (--audio-out FILE.wav writes it)"
            );
            None
        }
    }
}

/// Synthesizes `text`, writes it to the file when asked, and tells the
/// engine its timeline; returns it to play.
fn say(
    config: &EspeakConfig,
    text: &str,
    tx: &std::sync::mpsc::Sender<crate::speech::FromPort>,
) -> Option<Playing> {
    let s = match synthesize(text, &config.voice) {
        Ok(s) => s,
        Err(e) => {
            log::warn!("speech: {e}");
            return None;
        }
    };
    if let Some(out) = &config.audio_out {
        let path = out.next_file();
        match write_wav(&path, s.sample_rate, &s.samples) {
            Ok(()) => log::info!("speech: wrote {}", path.display()),
            Err(e) => log::warn!("speech: cannot write {}: {e}", path.display()),
        }
    }
    let _ = tx.send(crate::speech::FromPort::Timeline {
        duration_ms: s.duration_ms(),
        words: s.words.iter().map(|w| w.0).collect(),
        phonemes: s.phonemes,
        at: std::time::Instant::now(),
    });
    Some(Playing {
        samples: s.samples,
        written: 0,
    })
}

/// Writes the next 20 ms (so the audio clock is reported as often) and
/// reports what the device has played; false once all of it has.
fn play_chunk(
    p: &mut crate::app::audio::Pcm,
    play: &mut Playing,
    tx: &std::sync::mpsc::Sender<crate::speech::FromPort>,
) -> Result<bool, crate::app::audio::AudioError> {
    let rate = p.rate();
    let chunk = (rate / 50).max(1) as usize;
    let end = (play.written + chunk).min(play.samples.len());
    play.written += p.write(&play.samples[play.written..end])?;
    let queued = p.queued();
    let played = play.written.saturating_sub(queued);
    let _ = tx.send(crate::speech::FromPort::Played {
        ms: played as f64 * 1000.0 / rate as f64,
        at: std::time::Instant::now(),
    });
    if play.written < play.samples.len() {
        return Ok(true);
    }
    if queued == 0 {
        return Ok(false);
    }
    // Draining: look again in a chunk's time.
    std::thread::sleep(std::time::Duration::from_millis(20));
    Ok(true)
}

/// The texts to say (None: a stop) from the newest interruption on, waiting
/// for one when `wait`; None when the engine has gone.
fn commands(
    rx: &std::sync::mpsc::Receiver<crate::speech::ToPort>,
    wait: bool,
) -> Option<Vec<Option<String>>> {
    use crate::speech::ToPort;
    let cmds = super::waiting(rx, wait)?;
    Some(
        cmds.into_iter()
            .filter_map(|c| match c {
                ToPort::Say { text, .. } => Some(Some(text)),
                ToPort::Stop => Some(None),
                ToPort::Speak { .. }
                | ToPort::Play { .. }
                | ToPort::Chunk(_)
                | ToPort::Mark(_)
                | ToPort::StreamEnd => None,
            })
            .collect(),
    )
}
