//! `inspect compare SCENARIO [--seed S] [--max-time S] --out DIR [--record FILE.rrd]`: the paper's
//! car-inspection experiment (section V.C.3): the same trial with the MIP plan and with the naive
//! plan, run in parallel (one thread each). Writes `DIR/mip/`, `DIR/naive/` (as `inspect run`) and
//! `DIR/compare.json` (and, with `--record`, one recording per plan), and prints the side-by-side
//! table. Exit code 0 when both trials completed, 1 otherwise.

use super::record;
use super::run::{
    load_scenario, prepare_out_dir, stderr_progress, unreachable_exit, write_files_atomically,
    write_report,
};
use anyhow::Context;
use planner::Method;
use serde::Serialize;
use std::path::PathBuf;
use std::process::ExitCode;
use testbed::inspection::{InspectionReport, run_observed_inspection_trial};

/// Arguments of `inspect compare`.
#[derive(clap::Args)]
pub struct Args {
    /// Scenario file (TOML).
    pub scenario: PathBuf,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
    /// Seed, time limit and state source of both trials.
    #[command(flatten)]
    pub trial: super::args::TrialOptions,
    /// Write a 3D recording of each trial for the Rerun viewer, one file per plan: `FILE.rrd`
    /// gives `FILE-mip.rrd` and `FILE-naive.rrd`; needs a build with `--features rerun`.
    #[arg(long, value_name = "FILE.rrd")]
    pub record: Option<PathBuf>,
}

/// One column of the comparison.
#[derive(Clone, Debug, Serialize)]
pub struct Column {
    /// Stances of the plan.
    pub stances: usize,
    /// Planned walking distance, m.
    pub planned_walk_m: f64,
    /// The planner's objective, s.
    pub planned_objective_s: f64,
    /// The route's predicted task time, s.
    pub predicted_task_time_s: f64,
    /// Measured task time, s.
    pub task_time_s: f64,
    /// Predicted time walking: every leg of the route, s.
    pub predicted_walking_s: f64,
    /// Measured time walking: to every stance and to the end pose, s.
    pub walking_s: f64,
    /// Predicted time at the stances, s.
    pub predicted_at_stances_s: f64,
    /// Measured time at the stances (settling and scanning), s.
    pub at_stances_s: f64,
    /// Largest distance of the base from the route while walking, m.
    pub route_deviation_max_m: f64,
    /// Whether the trial completed.
    pub completed: bool,
    /// Falls (0 or 1: a fall ends the trial).
    pub falls: usize,
    /// Simulated time of the fall, s.
    pub fall_t_s: Option<f64>,
    /// Stance of the fall (1-based, n + 1 = the walk to the end).
    pub fall_stance: Option<usize>,
    /// Targets scanned.
    pub targets_scanned: usize,
    /// Targets.
    pub targets: usize,
    /// Mean scanner position error over scanned targets, m.
    pub mean_scanner_error_m: f64,
    /// Largest scanner position error, m.
    pub max_scanner_error_m: f64,
    /// Ticks with a body contact.
    pub body_contact_ticks: usize,
    /// Real-time factor of the loop.
    pub real_time_factor: f64,
    /// Wall time, s.
    pub wall_s: f64,
}

impl Column {
    fn of(r: &InspectionReport) -> Self {
        Self {
            stances: r.plan.stances.len(),
            planned_walk_m: r.plan.path_length_m,
            planned_objective_s: r.plan.objective_s,
            predicted_task_time_s: r.predicted_task_time_s,
            task_time_s: r.task_time_s,
            predicted_walking_s: r.predicted_walking_s(),
            walking_s: r.walking_s(),
            predicted_at_stances_s: r.predicted_at_stances_s(),
            at_stances_s: r.at_stances_s(),
            route_deviation_max_m: r.route_deviation_max_m,
            completed: r.completed,
            falls: usize::from(r.fell),
            fall_t_s: r.fall.as_ref().map(|f| f.t_s),
            fall_stance: r.fall.as_ref().map(|f| f.stance),
            targets_scanned: r.targets_scanned,
            targets: r.targets.len(),
            mean_scanner_error_m: r.mean_position_error_m(),
            max_scanner_error_m: r.max_position_error_m(),
            body_contact_ticks: r.body_contacts.ticks,
            real_time_factor: r.real_time_factor,
            wall_s: r.wall_s,
        }
    }
}

/// `compare.json`.
#[derive(Clone, Debug, Serialize)]
pub struct Comparison {
    /// Vehicle.
    pub vehicle: String,
    /// Seed.
    pub seed: u64,
    /// MIP plan.
    pub mip: Column,
    /// Naive plan.
    pub naive: Column,
    /// Reduction of the measured task time by the MIP plan, percent of the naive time (`null`
    /// unless both trials completed).
    pub task_time_reduction_percent: Option<f64>,
    /// Reduction of the planned walking distance, percent.
    pub planned_walk_reduction_percent: f64,
    /// The paper's figures (185 s vs 265 s, -30 %), for reference.
    pub paper_task_time_s: [f64; 2],
}

fn reduction(a: f64, b: f64) -> f64 {
    if b > 0.0 { 100.0 * (b - a) / b } else { 0.0 }
}

/// The side-by-side table.
pub fn table(c: &Comparison) -> String {
    let (m, n) = (&c.mip, &c.naive);
    let row = |name: &str, a: String, b: String| format!("{name:<28} {a:>14} {b:>14}\n");
    let fall = |x: &Column| match (x.fall_t_s, x.fall_stance) {
        (Some(t), Some(s)) => format!("1 (t={t:.0}s,#{s})"),
        _ => "0".to_string(),
    };
    let mut s = row("", "MIP".into(), "naive".into());
    s += &row("stances", m.stances.to_string(), n.stances.to_string());
    s += &row(
        "walking distance, planned (m)",
        format!("{:.2}", m.planned_walk_m),
        format!("{:.2}", n.planned_walk_m),
    );
    s += &row(
        "objective, planned (s)",
        format!("{:.1}", m.planned_objective_s),
        format!("{:.1}", n.planned_objective_s),
    );
    let pm = |p: f64, x: f64| format!("{p:.1} / {x:.1}");
    s += &row(
        "task time, pred./meas. (s)",
        pm(m.predicted_task_time_s, m.task_time_s),
        pm(n.predicted_task_time_s, n.task_time_s),
    );
    s += &row(
        "  walking (s)",
        pm(m.predicted_walking_s, m.walking_s),
        pm(n.predicted_walking_s, n.walking_s),
    );
    s += &row(
        "  at stances (s)",
        pm(m.predicted_at_stances_s, m.at_stances_s),
        pm(n.predicted_at_stances_s, n.at_stances_s),
    );
    let err = |x: &Column| {
        format!(
            "{:+.1} %",
            100.0 * (x.predicted_task_time_s - x.task_time_s) / x.task_time_s.max(1e-9)
        )
    };
    s += &row("prediction error", err(m), err(n));
    s += &row(
        "route deviation max (m)",
        format!("{:.3}", m.route_deviation_max_m),
        format!("{:.3}", n.route_deviation_max_m),
    );
    s += &row(
        "completed",
        if m.completed { "yes" } else { "no" }.into(),
        if n.completed { "yes" } else { "no" }.into(),
    );
    s += &row("falls", fall(m), fall(n));
    s += &row(
        "targets scanned",
        format!("{}/{}", m.targets_scanned, m.targets),
        format!("{}/{}", n.targets_scanned, n.targets),
    );
    s += &row(
        "scanner error mean (mm)",
        format!("{:.2}", m.mean_scanner_error_m * 1e3),
        format!("{:.2}", n.mean_scanner_error_m * 1e3),
    );
    s += &row(
        "scanner error max (mm)",
        format!("{:.2}", m.max_scanner_error_m * 1e3),
        format!("{:.2}", n.max_scanner_error_m * 1e3),
    );
    s += &row(
        "body contact ticks",
        m.body_contact_ticks.to_string(),
        n.body_contact_ticks.to_string(),
    );
    s += &row(
        "real-time factor",
        format!("{:.2}x", m.real_time_factor),
        format!("{:.2}x", n.real_time_factor),
    );
    s += &match c.task_time_reduction_percent {
        Some(r) => format!("task time reduction: {r:.1} % measured"),
        None => {
            "task time reduction: n/a (a trial did not complete; its task time is when it stopped)"
                .to_string()
        }
    };
    s += &format!(
        "\npaper: 185 s vs 265 s (30.2 %); planned walk {:.1} % shorter, planned objective {:.1} % lower\n",
        c.planned_walk_reduction_percent,
        reduction(m.planned_objective_s, n.planned_objective_s)
    );
    s
}

/// Runs `inspect compare`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let scenario = load_scenario(&args.scenario)?;
    let (cfg_mip, cfg_naive) = (
        args.trial.trial(scenario.clone(), Method::Mip)?,
        args.trial.trial(scenario, Method::Naive)?,
    );
    let (dir_mip, dir_naive) = (args.out.join("mip"), args.out.join("naive"));
    prepare_out_dir(&args.out)?;
    prepare_out_dir(&dir_mip)?;
    prepare_out_dir(&dir_naive)?;
    let rec_path = |plan| args.record.as_ref().map(|p| record::per_plan_path(p, plan));
    let (path_mip, path_naive) = (rec_path("mip"), rec_path("naive"));
    let mut rec_mip = record::open(path_mip.as_deref(), "mip")?;
    let mut rec_naive = record::open(path_naive.as_deref(), "naive")?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .context("starting the trial threads")?;
    let (mip, naive) = pool.join(
        || {
            let progress = stderr_progress(Some("[mip]".into()), false);
            run_observed_inspection_trial(&cfg_mip, &progress, record::observer(&mut rec_mip))
        },
        || {
            let progress = stderr_progress(Some("[naive]".into()), false);
            let observer = record::observer(&mut rec_naive);
            run_observed_inspection_trial(&cfg_naive, &progress, observer)
        },
    );
    let mip = match mip {
        Ok(r) => r,
        Err(e) => return unreachable_exit(&args.scenario, e, "MIP trial"),
    };
    let naive = match naive {
        Ok(r) => r,
        Err(e) => return unreachable_exit(&args.scenario, e, "naive trial"),
    };
    let c = Comparison {
        vehicle: mip.vehicle.clone(),
        seed: args.trial.seed,
        mip: Column::of(&mip),
        naive: Column::of(&naive),
        task_time_reduction_percent: (mip.completed && naive.completed)
            .then(|| reduction(mip.task_time_s, naive.task_time_s)),
        planned_walk_reduction_percent: reduction(mip.plan.path_length_m, naive.plan.path_length_m),
        paper_task_time_s: [185.0, 265.0],
    };
    write_report(&dir_mip, &mip)?;
    write_report(&dir_naive, &naive)?;
    let recorded = [
        record::finish(rec_mip, path_mip.as_deref())?,
        record::finish(rec_naive, path_naive.as_deref())?,
    ];
    write_files_atomically(
        &args.out,
        &[(
            "compare.json",
            serde_json::to_string_pretty(&c).context("serialising the comparison")? + "\n",
        )],
    )?;
    print!("{}", table(&c));
    println!("wrote {}", args.out.display());
    for line in recorded.iter().flatten() {
        println!("{line}");
    }
    Ok(if mip.completed && naive.completed {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
