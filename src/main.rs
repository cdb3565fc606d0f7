//! `inspect`: the command-line front end of the inspection testbed.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod cmd;

/// Humanoid multi-location inspection testbed (Kuavo 4Pro): plan, simulate, report.
#[derive(Parser)]
#[command(name = "inspect", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Inspect and evaluate the robot model.
    Robot(cmd::robot::Args),
    /// Check, preview and generate scenario files.
    Scenario(cmd::scenario::Args),
    /// Plan standing positions and their order for a scenario.
    Plan(cmd::plan::Args),
    /// Run the physics simulation on its own.
    Sim(cmd::sim::Args),
    /// Walk to a goal in velocity mode in the simulator (headless trial).
    Walk(cmd::walk::Args),
    /// Run the full inspection trial (plan, walk, scan every target) in the simulator.
    Run(cmd::run::Args),
    /// Run the inspection trial with the MIP and the naive plan side by side.
    Compare(cmd::compare::Args),
    /// Single-step ablation: random starts walked with and without single-step control.
    Ablate(cmd::ablate::Args),
    /// The paper's time-versus-targets study: random target sets of each size, planned and walked
    /// with each plan; resumable and shardable (`--shard I/N`).
    Study(cmd::study::Args),
    /// Robustness sweeps of walking trials: pushes, friction, mass errors, payloads and the
    /// command grid; per-cell survival rates; resumable and shardable (`--shard I/N`).
    Sweep(cmd::sweep::Args),
    /// Merge the results directories of a sharded study or ablation into one.
    Merge(cmd::merge::Args),
    /// Fit the route's time model to measured trials and write it as `[planner.time_model]`.
    Calibrate(cmd::calibrate::Args),
}

fn main() -> ExitCode {
    // Like other Unix tools, end quietly when the reader of our output goes away (`| head`).
    #[cfg(unix)]
    // SAFETY: restoring the default SIGPIPE disposition before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Robot(a) => cmd::robot::run(a),
        Command::Scenario(a) => cmd::scenario::run(a),
        Command::Plan(a) => cmd::plan::run(a),
        Command::Sim(a) => cmd::sim::run(a),
        Command::Walk(a) => cmd::walk::run(a),
        Command::Run(a) => cmd::run::run(a),
        Command::Compare(a) => cmd::compare::run(a),
        Command::Ablate(a) => cmd::ablate::run(a),
        Command::Study(a) => cmd::study::run(a),
        Command::Sweep(a) => cmd::sweep::run(a),
        Command::Merge(a) => cmd::merge::run(a),
        Command::Calibrate(a) => cmd::calibrate::run(a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {}", cmd::error_text(&e));
            ExitCode::from(2)
        }
    }
}
