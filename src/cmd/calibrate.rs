//! `inspect calibrate SCENARIO... [--plans mip,naive] [--seed S] [--max-time S] --out FILE.toml
//! [--trials DIR]`: runs the inspection trial of every scenario with every plan (in parallel, two
//! at a time), fits the route's time model to the measured leg and stance times by least squares
//! ([`testbed::calibration`]), and writes it as a `[planner.time_model]` table that a scenario
//! file can carry. Prints, per trial, the task time the plan predicted, the one the fitted model
//! predicts for the same route, and the measured one. Exit code 0 on success, 1 when a trial did
//! not complete (its usable legs and stances still count), 2 on an error.

use super::run::{
    check_max_time, load_scenario, prepare_out_dir, write_files_atomically, write_report,
};
use anyhow::Context;
use planner::Method;
use rayon::prelude::*;
use std::path::PathBuf;
use std::process::ExitCode;
use testbed::calibration::{TimeSamples, fit, predicted_task_time_s, time_model_toml};
use testbed::inspection::{InspectionTrialConfig, run_inspection_trial};

/// Arguments of `inspect calibrate`.
#[derive(clap::Args)]
pub struct Args {
    /// Scenario files (TOML) to run.
    #[arg(required = true)]
    pub scenarios: Vec<PathBuf>,
    /// Plans to run on each scenario.
    #[arg(long, value_parser = super::args::method_parser(), value_delimiter = ',', default_value = "mip,naive")]
    pub plans: Vec<planner::Method>,
    /// Seed of every trial.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Longest simulated time of each trial, s.
    #[arg(long, default_value_t = 900.0)]
    pub max_time: f64,
    /// Where to write the fitted `[planner.time_model]` table.
    #[arg(long)]
    pub out: PathBuf,
    /// Also write each trial's report into DIR/<scenario>-<plan>/.
    #[arg(long)]
    pub trials: Option<PathBuf>,
}

/// A scenario file's name without its extension.
fn stem(path: &std::path::Path) -> String {
    path.file_stem().map_or_else(
        || path.display().to_string(),
        |s| s.to_string_lossy().into_owned(),
    )
}

/// Runs `inspect calibrate`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    check_max_time(args.max_time)?;
    let scenarios = args
        .scenarios
        .iter()
        .map(|p| Ok((p.clone(), load_scenario(p)?)))
        .collect::<anyhow::Result<Vec<_>>>()?;
    if let Some(dir) = &args.trials {
        prepare_out_dir(dir)?;
    }
    let jobs: Vec<(usize, Method)> = (0..scenarios.len())
        .flat_map(|k| args.plans.iter().map(move |&p| (k, p)))
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .context("starting the trial threads")?;
    let reports = pool.install(|| {
        jobs.par_iter()
            .map(|&(k, method)| {
                let mut cfg = InspectionTrialConfig::new(scenarios[k].1.clone(), method);
                cfg.seed = args.seed;
                cfg.max_time_s = args.max_time;
                let name = format!("{}-{}", stem(&scenarios[k].0), method.name());
                eprintln!("[{name}] running");
                run_inspection_trial(&cfg, &|_| {})
                    .with_context(|| format!("trial {name}"))
                    .map(|r| (k, method, r))
            })
            .collect::<anyhow::Result<Vec<_>>>()
    })?;
    let mut samples = TimeSamples::default();
    let mut names = Vec::new();
    for (k, method, r) in &reports {
        samples.add(r);
        names.push(format!(
            "{} ({}, seed {})",
            scenarios[*k].0.display(),
            method.name(),
            args.seed
        ));
        if let Some(dir) = &args.trials {
            let d = dir.join(format!("{}-{}", stem(&scenarios[*k].0), method.name()));
            prepare_out_dir(&d)?;
            write_report(&d, r)?;
        }
    }
    let prior = scenarios
        .first()
        .map(|(_, sc)| sc.planner.time_model.clone())
        .unwrap_or_default();
    let fitted = fit(&samples, &prior).context("fitting the time model")?;
    let toml = time_model_toml(&fitted, &names);
    let (dir, file) = match (args.out.parent(), args.out.file_name()) {
        (Some(d), Some(f)) => (
            if d.as_os_str().is_empty() {
                PathBuf::from(".")
            } else {
                d.to_path_buf()
            },
            f.to_string_lossy().into_owned(),
        ),
        _ => anyhow::bail!("--out must name a file, got {}", args.out.display()),
    };
    prepare_out_dir(&dir)?;
    write_files_atomically(&dir, &[(file.as_str(), toml.clone())])?;
    println!(
        "{:<40} {:>10} {:>10} {:>10} {:>8}",
        "trial", "plan (s)", "fitted (s)", "meas. (s)", "error"
    );
    let mut all_completed = true;
    for (k, method, r) in &reports {
        all_completed &= r.completed;
        let refit = predicted_task_time_s(r, &fitted.model);
        println!(
            "{:<40} {:>10.1} {:>10.1} {:>10.1} {:>+7.1}%{}",
            format!("{} {}", stem(&scenarios[*k].0), method.name()),
            r.predicted_task_time_s,
            refit,
            r.task_time_s,
            100.0 * (refit - r.task_time_s) / r.task_time_s.max(1e-9),
            if r.completed {
                ""
            } else {
                "  (did not complete)"
            }
        );
    }
    print!("\n{toml}");
    println!("wrote {}", args.out.display());
    Ok(if all_completed {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
