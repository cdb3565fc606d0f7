//! `inspect plan SCENARIO [--method mip|mip-mtz|heuristic|naive] [--straight-line]
//! [--skip-unreachable] --out DIR`: runs the standing-position planner on a scenario and writes
//! `DIR/plan.json` and `DIR/plan.svg`, printing the stage timings in the paper's Table I layout.
//! A target no base position reaches is reported with its diagnosis at its line in the scenario
//! (exit 2); with `--skip-unreachable` the others are planned, the skipped ones listed on stdout
//! and in `plan.json` (`skipped`), and the exit code is 1.

use anyhow::Context;
use planner::{PlanOptions, TravelDistance};
use scenario::Scenario;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `inspect plan`.
#[derive(clap::Args)]
pub struct Args {
    /// Scenario file (TOML).
    pub scenario: PathBuf,
    /// Stance selection method.
    #[arg(long, value_parser = super::args::method_parser(), default_value = "mip")]
    pub method: planner::Method,
    /// Measure travel as the straight line (the paper's d_ij) instead of around the car.
    #[arg(long)]
    pub straight_line: bool,
    /// Plan the reachable targets when some are not; the skipped ones are listed with their
    /// diagnosis (exit code 1).
    #[arg(long)]
    pub skip_unreachable: bool,
    /// Output directory for plan.json and plan.svg.
    #[arg(long)]
    pub out: PathBuf,
}

/// One line per unreachable target, at its `id` key in the scenario file, with the fix.
pub fn unreachable_lines(
    scenario: &Path,
    targets: &[planner::reachability::Unreachable],
) -> Vec<String> {
    let at = Scenario::target_locations(scenario);
    targets
        .iter()
        .map(|u| {
            let (line, column) = at.get(&u.id).copied().unwrap_or((1, 1));
            format!(
                "{}:{line}:{column}: {u}; {}",
                scenario.display(),
                u.diagnosis.blocking.fix()
            )
        })
        .collect()
}

/// Runs `inspect plan`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let scenario = Scenario::load(&args.scenario)
        .map_err(|e| anyhow::anyhow!("{e}"))
        .with_context(|| format!("loading {}", args.scenario.display()))?;
    let mut problem = scenario::planning::planning_problem(&scenario);
    if args.straight_line {
        problem.settings.travel_distance = TravelDistance::StraightLine;
    }
    let method = args.method;
    let model = robot::Model::from_urdf_file(&scenario.robot.urdf_path)
        .with_context(|| format!("loading {}", scenario.robot.urdf_path.display()))?;
    let t0 = std::time::Instant::now();
    let progress = move |stage: &str| eprintln!("[{:>7.3} s] {stage}", t0.elapsed().as_secs_f64());
    let options = PlanOptions {
        skip_unreachable: args.skip_unreachable,
    };
    let plan = match planner::plan_with_options(&problem, &model, method, &options, &progress) {
        Ok(plan) => plan,
        Err(planner::Error::Unreachable(targets)) => {
            for line in unreachable_lines(&args.scenario, &targets) {
                eprintln!("{line}");
            }
            eprintln!(
                "error: no stance reaches {} target{}; plan the others with --skip-unreachable",
                targets.len(),
                if targets.len() == 1 { "" } else { "s" }
            );
            return Ok(ExitCode::from(2));
        }
        Err(e) => return Err(e).context("planning failed"),
    };
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let json_path = args.out.join("plan.json");
    let svg_path = args.out.join("plan.svg");
    std::fs::write(&json_path, serde_json::to_string_pretty(&plan)?)
        .with_context(|| format!("writing {}", json_path.display()))?;
    std::fs::write(&svg_path, planner::svg::plan_svg(&plan))
        .with_context(|| format!("writing {}", svg_path.display()))?;
    println!("{}", plan.stats.table());
    println!(
        "{} targets, {} candidates, {} stances; objective {:.3} s, bound {:.3} s, gap {:.4} %{}",
        plan.targets.len(),
        plan.stats.candidates,
        plan.stances.stances.len(),
        plan.objective,
        plan.bound,
        100.0 * plan.gap,
        if plan.proven_optimal {
            " (proven optimal)"
        } else {
            ""
        }
    );
    println!(
        "naive baseline: {} stances, {:.2} m, objective {:.3} s; walk {:.2} m",
        plan.naive.stops, plan.naive.distance_m, plan.naive.objective, plan.path_length_m
    );
    println!("wrote {} and {}", json_path.display(), svg_path.display());
    if plan.skipped.is_empty() {
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "skipped {} unreachable target{} (listed in plan.json):",
        plan.skipped.len(),
        if plan.skipped.len() == 1 { "" } else { "s" }
    );
    for line in unreachable_lines(&args.scenario, &plan.skipped) {
        println!("  {line}");
    }
    Ok(ExitCode::from(1))
}
