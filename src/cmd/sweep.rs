//! `inspect sweep [--suite walking|all|scan] [--seed S] [--actuators hardware|wbc]
//! [--state estimate|perfect | --perfect-state] [--only CELL]... [--require CELL=RATE]... [--max-time S]
//! [--shard I/N] --out DIR`: robustness sweeps of walking trials and scan holds, see
//! [`testbed::sweep`]. Runs the cells' trials in parallel and appends each finished one to
//! `DIR/results.jsonl` (a rerun with the same arguments resumes), then writes
//! `DIR/sweep.json` (every trial, per-cell survival rates and error statistics; deterministic
//! but for its `timing` object) and `DIR/sweep.svg`, and prints the summary table. A shard
//! (`--shard I/N`) writes only its results; `inspect merge` summarises the shards.
//!
//! Exit code 0 when every cell named by `--require` reaches its rate, 1 when one does not, 2 on
//! bad input or an error.

use super::args::{ActuatorArg, StateArg};
use super::progress::{RunTrials, run_batch};
use super::run::write_files_atomically;
use super::study::pretty;
use anyhow::Context;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use testbed::results_log::{Keyed, Manifest};
use testbed::shard::Shard;
use testbed::sweep::summary::{
    Requirement, SweepReport, parse_requirement, report_from_records, shortfalls, table,
};
use testbed::sweep::{
    Cell, Suite, SweepConfig, SweepKey, SweepRecord, run_sweep_trials, svg, trial_keys,
};

/// The batch kind recorded in the manifest.
pub const KIND: &str = "sweep";

/// `--suite`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SuiteArg {
    /// Pushes, friction, mass errors, payloads and the command grid.
    Walking,
    /// `walking`, the stress cells beyond its envelope, and `scan`.
    All,
    /// Scan holds at a stance over the sensors' noise scale (x0-5) and latency (0-10 ms), on
    /// the estimate whatever `--state` says.
    Scan,
}

/// Arguments of `inspect sweep`.
#[derive(clap::Args)]
pub struct Args {
    /// Which cells the sweep holds.
    #[arg(long, value_enum, default_value = "walking")]
    pub suite: SuiteArg,
    /// Seed of every trial's seed (start jitter).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Actuator limits the drives enforce.
    #[arg(long, value_enum, default_value = "hardware")]
    pub actuators: ActuatorArg,
    /// What the controller reads: the true state, or the estimate of the default sensors.
    #[arg(long, value_enum, default_value = "estimate")]
    pub state: StateArg,
    /// The simulator's true state for the controller (the same as `--state perfect`).
    #[arg(long, conflicts_with = "state")]
    pub perfect_state: bool,
    /// Run only this cell (repeatable; a trailing `*` matches a prefix: `--only 'friction=*'`).
    #[arg(long, value_name = "CELL")]
    pub only: Vec<String>,
    /// Exit with code 1 when cell CELL (or each cell a `*` pattern matches) passes fewer than
    /// RATE (in [0, 1]) of its trials (repeatable): `--require push_lateral=100N=0.9`.
    #[arg(long, value_name = "CELL=RATE")]
    pub require: Vec<String>,
    /// Cap every trial's simulated time, s (a capped command trial holds its command this long
    /// and measures over the last three quarters); default: each task's own length.
    #[arg(long, value_name = "S")]
    pub max_time: Option<f64>,
    /// Run only shard I of N (0 <= I < N): every N-th trial, starting at the I-th.
    #[arg(long, value_name = "I/N", default_value = "0/1")]
    pub shard: Shard,
    /// Results directory (created if missing; a rerun resumes it).
    #[arg(long)]
    pub out: PathBuf,
}

fn describe(r: &SweepRecord) -> String {
    let t = &r.trial;
    let what = match (&t.error, &t.outcome) {
        (Some(e), _) => format!("error: {e}"),
        (None, Some(o)) => format!(
            "{}{}{}{}",
            if o.passed { "passed" } else { "not passed" },
            if o.fell { ", fell" } else { "" },
            o.goal_error_m
                .map_or_else(String::new, |e| format!(", goal error {:.1} cm", e * 100.0)),
            o.scanner_error_max_m.map_or_else(String::new, |e| format!(
                ", scanner error max {:.2} mm",
                e * 1e3
            ))
        ),
        (None, None) => "no outcome".to_string(),
    };
    format!("{} ({}): {what}", r.key(), t.label)
}

/// Writes `sweep.json` and `sweep.svg` of the sweep `cfg` of `cells` (recorded arguments
/// `args`) from its `records` into `dir`, prints the summary table and returns the report.
pub(crate) fn write_outputs(
    dir: &Path,
    args: &serde_json::Value,
    cfg: &SweepConfig,
    cells: &[Cell],
    records: &[SweepRecord],
) -> anyhow::Result<SweepReport> {
    let gait_period_s = 2.0 * cfg.controller.step_duration_s;
    let report = report_from_records(args, gait_period_s, cells, records)
        .context("a trial is missing from results.jsonl")?;
    write_files_atomically(
        dir,
        &[
            ("sweep.json", pretty(&report)?),
            ("sweep.svg", svg::render(&report)),
        ],
    )?;
    print!("{}", table(&report));
    eprintln!(
        "wrote {} and {}",
        dir.join("sweep.json").display(),
        dir.join("sweep.svg").display()
    );
    Ok(report)
}

/// Runs `inspect sweep`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let cfg = SweepConfig {
        suite: match args.suite {
            SuiteArg::Walking => Suite::Walking,
            SuiteArg::All => Suite::All,
            SuiteArg::Scan => Suite::Scan,
        },
        seed: args.seed,
        actuators: args.actuators.into(),
        estimate: args.state.or_perfect(args.perfect_state) == StateArg::Estimate,
        max_time_s: args.max_time,
        only: args.only.clone(),
        ..SweepConfig::new(Suite::Walking)
    };
    let cells = cfg.cells()?;
    let requirements: Vec<Requirement> = args
        .require
        .iter()
        .map(|r| parse_requirement(r, &cells))
        .collect::<Result<_, _>>()?;
    let all_keys = trial_keys(&cells);
    let batch: Vec<SweepKey> = args.shard.select(&all_keys);
    let manifest = Manifest::new(KIND, cfg.args(), args.shard);
    let label = format!(
        "sweep ({} suite): {} cells, {} trials",
        cfg.suite.name(),
        cells.len(),
        all_keys.len()
    );
    let run: RunTrials<'_, SweepRecord, SweepKey> = &|todo, keep_going, on_done| {
        run_sweep_trials(&cfg, &cells, todo, keep_going, on_done);
        Ok(())
    };
    let failed = |r: &SweepRecord| !r.trial.passed();
    let records = run_batch(
        &args.out, &manifest, &batch, &label, run, &failed, &describe,
    )?;
    if !args.shard.is_all() {
        return Ok(ExitCode::SUCCESS);
    }
    let report = write_outputs(&args.out, &manifest.args, &cfg, &cells, &records)?;
    let short = shortfalls(&report, &requirements);
    for s in &short {
        println!(
            "required: {} survival {:.2} is below {:.2}",
            s.cell, s.rate, s.required
        );
    }
    Ok(if short.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
