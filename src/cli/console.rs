//! `toonface console`: the terminal console for a running Animator.

use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use anyhow::{Context, Result};
use clap::Args;

/// A terminal console for an Animator: watch every motor and its slice
/// queue, nudge motors, and type protocol records.
#[derive(Debug, Args)]
pub struct Console {
    /// The Animator's address.
    #[arg(value_name = "HOST:PORT", default_value = "127.0.0.1:4050")]
    addr: String,
}

impl Console {
    pub fn run(self) -> Result<ExitCode> {
        crate::console::run(&self.addr, Arc::new(AtomicBool::new(false)))
            .context("the terminal")?;
        Ok(ExitCode::SUCCESS)
    }
}
