//! `inspect ablate [--trials N] [--seed S] [--target X,Y[,YAW]] [--max-time S] [--shard I/N]
//! --out DIR`: the paper's single-step ablation (section V.C.2). Walks `N` random starts to the
//! target with and without the single-step planner, in parallel, appending each finished trial
//! to `DIR/results.jsonl` (a rerun with the same arguments resumes), and writes
//! `DIR/ablation.json` and `DIR/ablation.svg` (scatter of final positions with the minimum
//! tolerance circle, box plots of the final error). The summary table goes to stdout; progress,
//! wall time and trial rate to stderr. A shard (`--shard I/N`) writes only its results;
//! `inspect merge` builds the report from the shards.

use super::args::{MAX_ABLATION_TRIALS, check_simulated_time, parse_pose};
use super::progress::{RunTrials, run_batch};
use super::run::write_files_atomically;
use super::study::pretty;
use anyhow::{Context, bail};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use testbed::ablation::{
    AblationConfig, AblationKey, AblationRecord, AblationReport, Condition, report_from_records,
    run_ablation_trials, svg,
};
use testbed::results_log::{Keyed, Manifest};
use testbed::shard::Shard;

/// The batch kind recorded in the manifest.
pub const KIND: &str = "ablate";

/// Arguments of `inspect ablate`.
#[derive(clap::Args)]
pub struct Args {
    /// Number of random start poses (each walked with and without single-step control).
    #[arg(long, default_value_t = 30)]
    pub trials: usize,
    /// Seed of the start poses.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Target `X,Y[,YAW]` in the world: metres, metres, radians (negative numbers allowed:
    /// `--target -1,0`).
    #[arg(
        long,
        value_name = "X,Y[,YAW]",
        default_value = "1,0",
        allow_hyphen_values = true
    )]
    pub target: String,
    /// Radius of the start disc around the origin, m.
    #[arg(long, default_value_t = 0.3)]
    pub start_radius: f64,
    /// Half width of the start heading interval, rad.
    #[arg(long, default_value_t = 0.3)]
    pub start_yaw: f64,
    /// Simulated time limit of one trial, s.
    #[arg(long, default_value_t = 20.0)]
    pub max_time: f64,
    /// Run only shard I of N (0 <= I < N): every N-th trial, starting at the I-th.
    #[arg(long, value_name = "I/N", default_value = "0/1")]
    pub shard: Shard,
    /// Output directory (created if missing).
    #[arg(long)]
    pub out: PathBuf,
}

fn print_table(report: &AblationReport) {
    println!(
        "{:<14} {:>6} {:>5} {:>7} | {:>8} {:>8} {:>8} {:>8} | {:>8} {:>8} | {:>9}",
        "condition",
        "trials",
        "falls",
        "reached",
        "mean cm",
        "med cm",
        "p95 cm",
        "max cm",
        "|yaw| md",
        "|yaw| mx",
        "reach md"
    );
    for c in &report.conditions {
        let s = &c.summary;
        let (e, y) = match (&s.error_m, &s.abs_yaw_error_rad) {
            (Some(e), Some(y)) => (
                format!(
                    "{:>8.2} {:>8.2} {:>8.2} {:>8.2}",
                    e.mean * 100.0,
                    e.median * 100.0,
                    e.p95 * 100.0,
                    e.max * 100.0
                ),
                format!(
                    "{:>7.2}d {:>7.2}d",
                    y.median.to_degrees(),
                    y.max.to_degrees()
                ),
            ),
            _ => (
                format!("{:>35}", "every trial fell"),
                format!("{:>17}", "-"),
            ),
        };
        let t = s
            .time_to_goal_s
            .map(|t| format!("{:>8.2}s", t.median))
            .unwrap_or_else(|| format!("{:>9}", "-"));
        println!(
            "{:<14} {:>6} {:>5} {:>7} | {e} | {y} | {t}",
            c.condition.label(),
            s.trials,
            s.falls,
            s.reached
        );
    }
    let median = |c: Condition| {
        report
            .condition(c)
            .and_then(|r| r.summary.error_m)
            .map(|e| e.median)
    };
    if let (Some(with), Some(without)) = (
        median(Condition::SingleStep),
        median(Condition::VelocityOnly),
    ) && with > 0.0
    {
        println!(
            "median error velocity-only / single-step: {:.2}",
            without / with
        );
    }
}

/// Writes `ablation.json` and `ablation.svg` of `report` into `dir` and prints the table.
pub fn write_outputs(dir: &Path, report: &AblationReport) -> anyhow::Result<()> {
    let tol_m = planner::PlannerSettings::default().min_tolerance_radius_m;
    write_files_atomically(
        dir,
        &[
            ("ablation.json", pretty(report)?),
            ("ablation.svg", svg::render(report, tol_m)),
        ],
    )?;
    print_table(report);
    Ok(())
}

fn config(args: &Args) -> anyhow::Result<AblationConfig> {
    if args.trials > MAX_ABLATION_TRIALS {
        bail!(
            "--trials {} is more than the limit of {MAX_ABLATION_TRIALS} starts (each walked twice): use fewer",
            args.trials
        );
    }
    check_simulated_time("max-time", args.max_time)?;
    let cfg = AblationConfig {
        trials: args.trials,
        seed: args.seed,
        target: parse_pose("target", &args.target)?,
        start_radius_m: args.start_radius,
        start_yaw_max_rad: args.start_yaw,
        max_time_s: args.max_time,
        ..AblationConfig::default()
    };
    cfg.validate()?;
    Ok(cfg)
}

/// Runs `inspect ablate`. Exit code 0 when no trial fell, 1 when any did (the files are written
/// either way).
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let cfg = config(&args)?;
    let batch: Vec<AblationKey> = args.shard.select(&cfg.trial_keys());
    let manifest = Manifest::new(KIND, cfg.args(), args.shard);
    let label = format!(
        "ablation: {} starts x 2 conditions = {} trials, up to {} s simulated each",
        cfg.trials,
        2 * cfg.trials,
        cfg.max_time_s
    );
    let run: RunTrials<'_, AblationRecord, AblationKey> =
        &|todo, keep_going, on_done| Ok(run_ablation_trials(&cfg, todo, keep_going, on_done)?);
    let describe = |r: &AblationRecord| {
        format!(
            "{}: error {:.1} mm{}",
            r.key(),
            r.trial.error_m * 1e3,
            if r.trial.fell { ", fell" } else { "" }
        )
    };
    let failed = |r: &AblationRecord| r.trial.fell;
    let records = run_batch(
        &args.out, &manifest, &batch, &label, run, &failed, &describe,
    )?;
    if !args.shard.is_all() {
        return Ok(ExitCode::SUCCESS);
    }
    let report =
        report_from_records(&cfg, &records).context("a trial is missing from results.jsonl")?;
    write_outputs(&args.out, &report)?;
    eprintln!(
        "wrote {} and {}",
        args.out.join("ablation.json").display(),
        args.out.join("ablation.svg").display()
    );
    let falls: usize = report.conditions.iter().map(|c| c.summary.falls).sum();
    Ok(if falls == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
