//! `inspect scenario`: not built yet.

use std::process::ExitCode;

/// Arguments of `inspect scenario`.
#[derive(clap::Args)]
pub struct Args {}

/// Runs `inspect scenario`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`inspect scenario` is not built yet")
}
