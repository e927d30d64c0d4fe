//! The Animator as a program: everything that touches the outside world
//! around the pure [`crate::engine`].
//!
//! | module | owns |
//! | --- | --- |
//! | [`server`] | TCP: a thread per client, bounded reply queues |
//! | [`synth`] | the face's voices (a DECtalk on a serial port, espeak-ng), each on its own thread |
//! | [`audio`] | the ALSA sound device |
//! | [`head`] | a face on a 3D head: the mesh `--head` names, its camera, the face's texture |
//! | [`run`] | the live loop on the wall clock: window, fullscreen or headless |
//! | [`record`] | scripts played on a virtual clock into an APNG |
//! | [`service`] | telling systemd it is ready and alive (`Type=notify`, the watchdog) |
//! | [`snapshot`] | `? frame`: the face rendered on demand into a PNG line |
//!
//! Every loop here drives the same [`crate::engine::Engine::tick`].

pub mod audio;
pub mod head;
pub mod record;
pub mod run;
pub mod server;
pub mod service;
pub mod snapshot;
pub mod synth;
pub mod web;
