//! `inspect plan`: not built yet.

use std::process::ExitCode;

/// Arguments of `inspect plan`.
#[derive(clap::Args)]
pub struct Args {}

/// Runs `inspect plan`.
pub fn run(_args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`inspect plan` is not built yet")
}
