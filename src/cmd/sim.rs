//! `inspect sim`: not built yet.

use std::process::ExitCode;

/// Arguments of `inspect sim`.
#[derive(clap::Args)]
pub struct Args {}

/// Runs `inspect sim`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`inspect sim` is not built yet")
}
