//! `inspect robot`: not built yet.

use std::process::ExitCode;

/// Arguments of `inspect robot`.
#[derive(clap::Args)]
pub struct Args {}

/// Runs `inspect robot`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`inspect robot` is not built yet")
}
