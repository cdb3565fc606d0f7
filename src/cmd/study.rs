//! `inspect study --targets 10,20,30,40,50 --seeds N [--vehicle FILE] [--plans mip,naive]
//! [--max-time S] [--shard I/N] --out DIR`: the paper's time-versus-targets experiment (section
//! V.C.1), see [`testbed::study`]. Runs the trials in parallel and appends each finished one to
//! `DIR/results.jsonl`; a rerun with the same arguments runs only the trials not there yet. An
//! unsharded run then writes `DIR/summary.json` and `DIR/study.svg` (deterministic: the same
//! arguments give the same bytes), `DIR/timing.json` and `DIR/timing.svg` (the planner's
//! wall-clock stage times), and prints Table I beside the paper's and the execution-time table.
//! A shard (`--shard I/N`) writes only its results; `inspect merge` summarises the shards.
//!
//! Exit code 0 once every trial of the run has its result (a trial that fell or failed is a
//! result, counted in the summary), 2 on an error.

use super::args::check_simulated_time;
use super::progress::{RunTrials, run_batch};
use super::run::{load_scenario, write_files_atomically};
use anyhow::Context;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use testbed::results_log::{Keyed, Manifest};
use testbed::shard::Shard;
use testbed::study::summary::{execution_table, summarise, table_i, timing};
use testbed::study::{StudyConfig, TrialKey, TrialRecord, fnv1a_hex, run_trials, svg};

/// The batch kind recorded in the manifest.
pub const KIND: &str = "study";

/// Arguments of `inspect study`.
#[derive(clap::Args)]
pub struct Args {
    /// Numbers of targets, comma-separated (each a random target set per seed).
    #[arg(long, value_delimiter = ',', required = true)]
    pub targets: Vec<usize>,
    /// Seeds per number of targets (0..N).
    #[arg(long, default_value_t = 3)]
    pub seeds: u64,
    /// Vehicle scenario whose body, robot and settings the target sets keep (default: the
    /// shipped sedan).
    #[arg(long)]
    pub vehicle: Option<PathBuf>,
    /// Plans to walk, comma-separated.
    #[arg(long, value_parser = super::args::method_parser(), value_delimiter = ',', default_value = "mip,naive")]
    pub plans: Vec<planner::Method>,
    /// Simulated time limit of each trial, s (the naive plan of 50 targets takes about 10 min).
    #[arg(long, default_value_t = 1800.0)]
    pub max_time: f64,
    /// Run only shard I of N (0 <= I < N): every N-th trial, starting at the I-th.
    #[arg(long, value_name = "I/N", default_value = "0/1")]
    pub shard: Shard,
    /// Results directory (created if missing; a rerun resumes it).
    #[arg(long)]
    pub out: PathBuf,
}

/// One line about a finished trial.
fn describe(r: &TrialRecord) -> String {
    let what = match (&r.error, &r.outcome) {
        (Some(e), _) => format!("error: {e}"),
        (None, Some(o)) => format!(
            "{} stances, task time {:.1} s, {}/{} scanned{}{}",
            r.planner.as_ref().map_or(0, |p| p.stances),
            o.task_time_s,
            o.targets_scanned,
            r.targets,
            if o.fell { ", fell" } else { "" },
            if o.timed_out { ", time limit" } else { "" }
        ),
        (None, None) => "no outcome".to_string(),
    };
    format!("{}: {what}", r.key())
}

/// Writes `summary.json`, `study.svg`, `timing.json` and `timing.svg` of `records` into `dir`
/// and prints Table I and the execution-time table.
pub fn write_outputs(
    dir: &Path,
    args: &serde_json::Value,
    records: &[TrialRecord],
) -> anyhow::Result<()> {
    let sum = summarise(args, records);
    let tim = timing(args, records);
    write_files_atomically(
        dir,
        &[
            ("summary.json", pretty(&sum)?),
            ("study.svg", svg::render(&sum)),
            ("timing.json", pretty(&tim)?),
            ("timing.svg", svg::render_timing(&tim)),
        ],
    )?;
    print!("{}\n{}", table_i(&tim), execution_table(&sum));
    println!(
        "{} trials, {} failed ({} could not run); wrote summary.json, study.svg, timing.json and timing.svg in {}",
        sum.trials,
        sum.failed,
        sum.errors,
        dir.display()
    );
    Ok(())
}

/// Pretty JSON with a final newline.
pub fn pretty<T: serde::Serialize>(v: &T) -> anyhow::Result<String> {
    Ok(serde_json::to_string_pretty(v).context("serialising a summary")? + "\n")
}

fn config(args: &Args) -> anyhow::Result<StudyConfig> {
    check_simulated_time("max-time", args.max_time)?;
    let vehicle = args
        .vehicle
        .clone()
        .unwrap_or_else(scenario::sedan_dts14_path);
    let bytes =
        std::fs::read(&vehicle).with_context(|| format!("reading {}", vehicle.display()))?;
    let cfg = StudyConfig {
        template: load_scenario(&vehicle)?,
        vehicle_fnv1a: fnv1a_hex(&bytes),
        sizes: args.targets.clone(),
        seeds: args.seeds,
        plans: args.plans.clone(),
        max_time_s: args.max_time,
    };
    cfg.validate()?;
    Ok(cfg)
}

/// Runs `inspect study`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let cfg = config(&args)?;
    let batch = args.shard.select(&cfg.trials());
    let manifest = Manifest::new(KIND, cfg.args(), args.shard);
    let label = format!(
        "study: {} sizes x {} seeds x {} plans = {} trials, up to {} s simulated each",
        cfg.sizes.len(),
        cfg.seeds,
        cfg.plans.len(),
        cfg.total_trials(),
        cfg.max_time_s
    );
    let run: RunTrials<'_, TrialRecord, TrialKey> = &|todo, keep_going, on_done| {
        run_trials(&cfg, todo, keep_going, on_done);
        Ok(())
    };
    let failed = |r: &TrialRecord| !r.completed();
    let records = run_batch(
        &args.out, &manifest, &batch, &label, run, &failed, &describe,
    )?;
    if args.shard.is_all() {
        write_outputs(&args.out, &manifest.args, &records)?;
    }
    Ok(ExitCode::SUCCESS)
}
