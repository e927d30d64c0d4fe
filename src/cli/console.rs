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

/// `addr` as the console needs it, `HOST:PORT` that names an address; the
/// error says the form, so a typo is told at once rather than retried.
pub fn check_address(addr: &str) -> Result<(), String> {
    use std::net::ToSocketAddrs as _;
    let form = "give HOST:PORT, such as 127.0.0.1:4050 or kiosk.local:4050";
    let Some((host, port)) = addr.rsplit_once(':') else {
        return Err(format!("{addr:?} has no port: {form}"));
    };
    if host.is_empty() {
        return Err(format!("{addr:?} has no host: {form}"));
    }
    if port.parse::<u16>().is_err() {
        return Err(format!(
            "{port:?} in {addr:?} is not a port (0 to 65535): {form}"
        ));
    }
    match addr.to_socket_addrs().map(|mut a| a.next()) {
        Ok(Some(_)) => Ok(()),
        Ok(None) => Err(format!("{host:?} names no address: {form}")),
        Err(e) => Err(format!(
            "{host:?} is not a host this machine can find ({e}): {form}"
        )),
    }
}

impl Console {
    pub fn run(self) -> Result<ExitCode> {
        check_address(&self.addr).map_err(|e| anyhow::anyhow!("console: {e}"))?;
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
