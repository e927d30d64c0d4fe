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
    /// The file with the animator's secret (its `--token FILE`).
    #[arg(long, value_name = "FILE")]
    token: Option<std::path::PathBuf>,
}

impl Console {
    pub fn run(self) -> Result<ExitCode> {
        let secret = match &self.token {
            Some(path) => Some(
                crate::app::server::Token::read(path)
                    .map_err(|e| anyhow::anyhow!("--token: {e}"))?
                    .secret()
                    .to_string(),
            ),
            None => None,
        };
        crate::console::run(
            &self.addr,
            secret.as_deref(),
            Arc::new(AtomicBool::new(false)),
        )
        .context("the terminal")?;
        Ok(ExitCode::SUCCESS)
    }
}
