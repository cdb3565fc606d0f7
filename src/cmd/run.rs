//! `inspect run SCENARIO [--plan mip|naive] [--seed S] [--max-time S] --out DIR [--record
//! FILE.rrd]`: the full inspection trial (plan, walk to every stance, scan every target, walk to
//! the end) in the simulator. Writes `DIR/trial.json` (the report), `DIR/trial.svg` (plan view with
//! the walked path) and `DIR/trace.csv`, each through a temporary file renamed into place, and
//! prints a summary; `--record` also writes a 3D recording (feature `rerun`, [`super::record`]).
//! Exit code 0 when the trial completed (every target scanned, end reached, no fall), 1 when it ran
//! but did not, 2 on an error.

use anyhow::Context;
use planner::Method;
use scenario::Scenario;
use std::cell::Cell;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use testbed::inspection::{
    InspectionError, InspectionReport, TrialPhase, TrialProgress, run_observed_inspection_trial,
};

/// Arguments of `inspect run`.
#[derive(clap::Args)]
pub struct Args {
    /// Scenario file (TOML).
    pub scenario: PathBuf,
    /// Which plan the robot executes: `mip` (the paper's method, exact), `mip-mtz` (the paper's
    /// MTZ formulation), `heuristic` (greedy cover and local search) or `naive` (one stance per
    /// target in target order, the paper's baseline).
    #[arg(long, value_parser = super::args::method_parser(), default_value = "mip")]
    pub plan: Method,
    /// Seed, time limit and state source.
    #[command(flatten)]
    pub trial: super::args::TrialOptions,
    /// Output directory for trial.json, trial.svg and trace.csv.
    #[arg(long)]
    pub out: PathBuf,
    /// Write a 3D recording of the trial for the Rerun viewer to this file (`rerun FILE.rrd`);
    /// needs a build with `--features rerun`.
    #[arg(long, value_name = "FILE.rrd")]
    pub record: Option<PathBuf>,
}

/// Loads a scenario with a readable error.
pub fn load_scenario(path: &Path) -> anyhow::Result<Scenario> {
    Scenario::load(path)
        .map_err(|e| anyhow::anyhow!("{e}"))
        .with_context(|| format!("loading scenario {}", path.display()))
}

/// Checks `--max-time`.
pub fn check_max_time(max_time_s: f64) -> anyhow::Result<()> {
    super::args::check_simulated_time("max-time", max_time_s)
}

/// Creates `dir` and checks that files can be written there, before any long computation.
pub fn prepare_out_dir(dir: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("creating output directory {}", dir.display()))?;
    let probe = dir.join(format!(".inspect-write-test-{}", std::process::id()));
    std::fs::write(&probe, b"")
        .with_context(|| format!("output directory {} is not writable", dir.display()))?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// Writes `files` (name, contents) into `dir`: all to temporary files first, then each renamed
/// into place, so that a failure leaves no half-written output.
pub fn write_files_atomically(dir: &Path, files: &[(&str, String)]) -> anyhow::Result<()> {
    let pid = std::process::id();
    let tmp: Vec<PathBuf> = files
        .iter()
        .map(|(name, _)| dir.join(format!(".{name}.tmp-{pid}")))
        .collect();
    let cleanup = |tmp: &[PathBuf]| {
        for t in tmp {
            let _ = std::fs::remove_file(t);
        }
    };
    for ((_, contents), t) in files.iter().zip(&tmp) {
        if let Err(e) = std::fs::write(t, contents) {
            cleanup(&tmp);
            return Err(e).with_context(|| format!("writing {}", t.display()));
        }
    }
    for ((name, _), t) in files.iter().zip(&tmp) {
        let dst = dir.join(name);
        if let Err(e) = std::fs::rename(t, &dst) {
            cleanup(&tmp);
            return Err(e).with_context(|| format!("renaming into {}", dst.display()));
        }
    }
    Ok(())
}

/// Writes `trial.json`, `trial.svg` and `trace.csv` of a report into `dir`.
pub fn write_report(dir: &Path, r: &InspectionReport) -> anyhow::Result<()> {
    let json = serde_json::to_string_pretty(r).context("serialising the report")?;
    write_files_atomically(
        dir,
        &[
            ("trial.json", json + "\n"),
            ("trial.svg", r.svg()),
            ("trace.csv", r.trace_csv()),
        ],
    )
}

/// One progress line: `stance 3/14  walking  t=41.2 s`.
pub fn progress_line(p: &TrialProgress) -> String {
    let where_ = if p.phase == TrialPhase::Planning {
        "planning".to_string()
    } else if p.stance > p.n_stances {
        "to end".to_string()
    } else {
        format!("stance {}/{}", p.stance, p.n_stances)
    };
    format!("{where_}  {}  t={:.1} s", p.phase.name(), p.t_s)
}

/// A progress printer for stderr: refreshed in place with `\r` on a terminal, else one line per
/// stance (and at the end). `label` prefixes each line (e.g. `[mip]`).
pub fn stderr_progress(label: Option<String>, tty: bool) -> impl Fn(TrialProgress) {
    let last_stance = Cell::new(usize::MAX);
    move |p: TrialProgress| {
        let line = match &label {
            Some(l) => format!("{l} {}", progress_line(&p)),
            None => progress_line(&p),
        };
        let mut err = std::io::stderr().lock();
        if tty {
            let _ = write!(err, "\r{line}\x1b[K");
            if p.phase == TrialPhase::Done {
                let _ = writeln!(err);
            }
        } else if p.stance != last_stance.get() || p.phase == TrialPhase::Done {
            last_stance.set(p.stance);
            let _ = writeln!(err, "{line}");
        }
        let _ = err.flush();
    }
}

fn mm(x: f64) -> String {
    format!("{:.2}", x * 1e3)
}

/// The summary printed after a trial.
pub fn summary(r: &InspectionReport) -> String {
    let mut s = String::new();
    let p = &r.plan;
    s += &format!(
        "plan            {}: {} stances, planned walk {:.2} m, objective {:.1} s (planned in {:.2} s)\n",
        p.method.name(),
        p.stances.len(),
        p.path_length_m,
        p.objective_s,
        p.planning_s
    );
    s += &format!(
        "task time       {:.1} s simulated (completed: {})\n",
        r.task_time_s,
        if r.completed { "yes" } else { "no" }
    );
    s += &match &r.fall {
        Some(f) => format!(
            "fall            at t={:.1} s, stance {}, while {}, base ({:.2}, {:.2})\n",
            f.t_s,
            f.stance,
            f.phase.name(),
            f.base[0],
            f.base[1]
        ),
        None => "fall            none\n".to_string(),
    };
    if r.timed_out {
        s += "time limit      reached before the end\n";
    }
    s += &format!(
        "body contacts   {} ticks{}\n",
        r.body_contacts.ticks,
        match (&r.body_contacts.first_t_s, &r.body_contacts.first_body) {
            (Some(t), Some(b)) => format!(" (first at t={t:.2} s, {b})"),
            _ => String::new(),
        }
    );
    s += &format!(
        "targets         {}/{} scanned; scanner error mean {} mm, max {} mm\n",
        r.targets_scanned,
        r.targets.len(),
        mm(r.mean_position_error_m()),
        mm(r.max_position_error_m())
    );
    s += &format!(
        "MPC             {} solves, {} failed, median {:.2} ms, p99 {:.2} ms\n",
        r.mpc.solves,
        r.mpc.failures,
        r.mpc.median_s * 1e3,
        r.mpc.p99_s * 1e3
    );
    s += &format!(
        "real time       {:.2}x ({:.1} s simulated, {:.1} s wall)\n\n",
        r.real_time_factor, r.sim_time_s, r.wall_s
    );
    s +=
        " #  reached  err (m)  err (deg)  in circle  walk (s)  stand (s)  contact ticks  targets\n";
    for st in &r.stances {
        let ids = p.stances[st.index].target_ids.join(", ");
        s += &format!(
            "{:>2}  {:<7}  {:>7.3}  {:>9.2}  {:<9}  {:>8.1}  {:>9.1}  {:>13}  {ids}\n",
            st.index + 1,
            if st.reached { "yes" } else { "timeout" },
            st.base_error_m,
            st.base_error_rad.to_degrees(),
            if st.inside_tolerance { "yes" } else { "no" },
            st.walking_s,
            st.standing_s,
            st.contact_ticks
        );
    }
    if let Some(e) = &r.end {
        s += &format!(
            "end {:<7}  {:>7.3}  {:>9.2}             {:>8.1}\n",
            if e.reached { "yes" } else { "timeout" },
            e.base_error_m,
            e.base_error_rad.to_degrees(),
            e.walking_s
        );
    }
    s += "\ntarget                      stance  scanned  mean (mm)  max (mm)  orient (deg)\n";
    for t in &r.targets {
        s += &format!(
            "{:<26}  {:>6}  {:<7}  {:>9}  {:>8}  {:>12.2}{}{}\n",
            t.id,
            t.stance + 1,
            if t.scanned { "yes" } else { "no" },
            mm(t.position_error_mean_m),
            mm(t.position_error_max_m),
            t.orientation_error_max_rad.to_degrees(),
            if t.planned_path {
                format!("  (planned arm path, {} waypoints)", t.path_waypoints)
            } else {
                String::new()
            },
            t.reason
                .as_ref()
                .map(|x| format!("  ({x})"))
                .unwrap_or_default()
        );
    }
    s
}

/// The exit of a trial that failed with `e`: unreachable targets are printed at their lines in
/// `scenario` with their diagnosis and fix (exit 2); any other error is returned with `what`.
pub fn unreachable_exit(
    scenario: &Path,
    e: InspectionError,
    what: &'static str,
) -> anyhow::Result<ExitCode> {
    let InspectionError::Planner(planner::Error::Unreachable(targets)) = e else {
        return Err(e).context(what);
    };
    eprintln!();
    for line in super::plan::unreachable_lines(scenario, &targets) {
        eprintln!("{line}");
    }
    eprintln!(
        "error: {what}: no stance reaches {} target{}; plan the others with `inspect plan --skip-unreachable`",
        targets.len(),
        if targets.len() == 1 { "" } else { "s" }
    );
    Ok(ExitCode::from(2))
}

/// Runs `inspect run`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let scenario = load_scenario(&args.scenario)?;
    let cfg = args.trial.trial(scenario, args.plan)?;
    prepare_out_dir(&args.out)?;
    let mut recorder = super::record::open(args.record.as_deref(), args.plan.name())?;
    let progress = stderr_progress(None, std::io::stderr().is_terminal());
    let observer = super::record::observer(&mut recorder);
    let report = match run_observed_inspection_trial(&cfg, &progress, observer) {
        Ok(r) => r,
        Err(e) => return unreachable_exit(&args.scenario, e, "inspection trial"),
    };
    write_report(&args.out, &report)?;
    let recorded = super::record::finish(recorder, args.record.as_deref())?;
    print!("{}", summary(&report));
    println!(
        "wrote {}, {} and {}",
        args.out.join("trial.json").display(),
        args.out.join("trial.svg").display(),
        args.out.join("trace.csv").display()
    );
    if let Some(line) = recorded {
        println!("{line}");
    }
    Ok(if report.completed {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
