//! The integration tests, one binary: real sockets on 127.0.0.1, a real pty
//! for the serial port, lavapipe for pixels (Khronos validation on), tmux for
//! the console, Xvfb and xdotool for windows, espeak-ng and ffmpeg where
//! installed. One module per area; [`common`] is the shared harness (its
//! `harness` module is shared with the benchmarks too). Each data case (a
//! recorded session, a bad `.tfo` file) is a test of its own, named after
//! it: `cargo test session_bad_records` runs one.

mod common;

mod alive;
mod animator;
mod bml;
mod bml_asap;
mod cli;
mod console;
mod creatures;
mod damage;
mod editor;
mod editor_gui;
mod editor_walkthrough;
mod espeak;
mod head;
mod import;
mod listen;
mod pose;
mod render;
mod render_cli;
mod service;
mod sessions;
mod speech;
mod stage;
mod syllables;
mod tfo_files;
mod video;
mod voices;
mod web;
mod window;
