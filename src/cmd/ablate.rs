//! `inspect ablate [--trials N] [--seed S] [--target X,Y[,YAW]] [--max-time S] --out DIR`: the
//! paper's single-step ablation (section V.C.2). Walks `N` random starts to the target with and
//! without the single-step planner, in parallel, and writes `DIR/ablation.json` and
//! `DIR/ablation.svg` (scatter of final positions with the minimum tolerance circle, box plots of
//! the final error). The summary table goes to stdout; progress, wall time and trial rate to stderr.

use super::args::{MAX_ABLATION_TRIALS, check_simulated_time, parse_pose};
use anyhow::{Context, bail};
use inspect::ablation::{AblationConfig, AblationReport, Condition, run_ablation, svg};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Mutex;
use std::time::Instant;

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
    /// Output directory (created if missing).
    #[arg(long)]
    pub out: PathBuf,
}

/// A progress bar on stderr: redrawn in place on a terminal, a line every 10 % otherwise.
struct Progress {
    start: Instant,
    tty: bool,
    /// Highest `done` shown, and the last decile printed (non-terminal mode).
    state: Mutex<(usize, usize)>,
}

impl Progress {
    fn new() -> Self {
        Self {
            start: Instant::now(),
            tty: std::io::stderr().is_terminal(),
            state: Mutex::new((0, 0)),
        }
    }

    fn update(&self, done: usize, total: usize) {
        let Ok(mut st) = self.state.lock() else {
            return;
        };
        // Workers finish out of order: never step back.
        if done <= st.0 {
            return;
        }
        st.0 = done;
        let decile = done * 10 / total.max(1);
        if !self.tty && decile == st.1 && done != total {
            return;
        }
        st.1 = decile;
        let elapsed_s = self.start.elapsed().as_secs_f64();
        let eta_s = elapsed_s / done as f64 * (total - done) as f64;
        let width = 30;
        let filled = done * width / total.max(1);
        let bar = format!("{}{}", "#".repeat(filled), ".".repeat(width - filled));
        let line = format!(
            "[{bar}] {done}/{total} trials  elapsed {}  ETA {}",
            clock(elapsed_s),
            clock(eta_s)
        );
        let mut err = std::io::stderr().lock();
        if self.tty {
            let _ = write!(err, "\r{line}");
            if done == total {
                let _ = writeln!(err);
            }
        } else {
            let _ = writeln!(err, "{line}");
        }
        let _ = err.flush();
    }
}

fn clock(s: f64) -> String {
    let s = s.max(0.0).round() as u64;
    format!("{}:{:02}", s / 60, s % 60)
}

/// Writes `bytes` to `path` through a temporary file in the same directory and a rename.
fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let name = path
        .file_name()
        .context("output path has no file name")?
        .to_string_lossy();
    let tmp = path.with_file_name(format!(".{name}.tmp"));
    std::fs::write(&tmp, bytes).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("renaming to {}", path.display()))?;
    Ok(())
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

/// Runs `inspect ablate`. Exit code 0 when no trial fell, 1 when any did (the files are written
/// either way).
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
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
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let total = 2 * cfg.trials;
    eprintln!(
        "ablation: {} starts x 2 conditions = {total} trials, {} threads, up to {} s simulated each",
        cfg.trials,
        rayon::current_num_threads(),
        cfg.max_time_s
    );
    let progress = Progress::new();
    let report = run_ablation(&cfg, &|done, total| progress.update(done, total))?;
    let wall_s = progress.start.elapsed().as_secs_f64();
    let tol_m = planner::PlannerSettings::default().min_tolerance_radius_m;
    let mut json = serde_json::to_string_pretty(&report)?;
    json.push('\n');
    let json_path = args.out.join("ablation.json");
    let svg_path = args.out.join("ablation.svg");
    write_atomic(&json_path, json.as_bytes())?;
    write_atomic(&svg_path, svg::render(&report, tol_m).as_bytes())?;
    print_table(&report);
    eprintln!(
        "wall {wall_s:.1} s, {:.3} trials/s; wrote {} and {}",
        total as f64 / wall_s.max(1e-9),
        json_path.display(),
        svg_path.display()
    );
    let falls: usize = report.conditions.iter().map(|c| c.summary.falls).sum();
    Ok(if falls == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
