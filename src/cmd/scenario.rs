//! `inspect scenario check|preview|random`: validate a scenario file, draw it, or generate random
//! target sets around a vehicle.

use anyhow::Context as _;
use scenario::{self, Scenario, TargetKind, random};
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `inspect scenario`.
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    command: ScenarioCommand,
}

#[derive(clap::Subcommand)]
enum ScenarioCommand {
    /// Check a scenario file: exit 0 with a one-line summary, or 1 with every problem as
    /// FILE:LINE:COL: message.
    Check {
        /// The scenario file.
        file: PathBuf,
        /// Also run the planner's reachability test (its IK sampling, stage 1) on every target
        /// and diagnose those no base position reaches (exit 1 when there is one).
        #[arg(long)]
        reach: bool,
    },
    /// Draw a scenario (top and side views) as SVG; nothing is written unless the file is valid.
    Preview {
        /// The scenario file.
        file: PathBuf,
        /// Output SVG file.
        #[arg(long)]
        out: PathBuf,
    },
    /// Print a scenario with N random targets (paper section V.C.1) to stdout.
    Random {
        /// Number of targets.
        #[arg(long)]
        targets: usize,
        /// Seed of the generator.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Vehicle scenario whose body, robot and settings are kept (default: the shipped sedan).
        #[arg(long)]
        vehicle: Option<PathBuf>,
    },
}

/// Runs `inspect scenario`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    match args.command {
        ScenarioCommand::Check { file, reach } => check(&file, reach),
        ScenarioCommand::Preview { file, out } => preview(&file, &out),
        ScenarioCommand::Random {
            targets,
            seed,
            vehicle,
        } => random_targets(targets, seed, vehicle),
    }
}

/// Loads `file`, printing every problem to stderr on failure.
fn load_or_report(file: &Path) -> Option<Scenario> {
    match Scenario::load(file) {
        Ok(s) => Some(s),
        Err(errors) => {
            // One write: stderr is unbuffered.
            let text = errors.to_string();
            eprintln!("{text}");
            eprintln!(
                "{}: {} problem{}",
                file.display(),
                errors.diagnostics.len(),
                if errors.diagnostics.len() == 1 {
                    ""
                } else {
                    "s"
                }
            );
            None
        }
    }
}

/// One-line summary of a valid scenario.
pub fn summary(file: &Path, s: &Scenario) -> String {
    let gaps = s
        .targets
        .iter()
        .filter(|t| t.kind == TargetKind::Gap)
        .count();
    let (lo, hi) = s.body_bounds();
    let ext = hi - lo;
    let zs = s.targets.iter().map(|t| t.position.z);
    let zmin = zs.clone().fold(f64::INFINITY, f64::min);
    let zmax = zs.fold(f64::NEG_INFINITY, f64::max);
    format!(
        "{}: ok: vehicle `{}`, {} targets ({} gap, {} flush) at heights {:.2}-{:.2} m, body {:.2} x {:.2} x {:.2} m (x {:.2}..{:.2}, y {:.2}..{:.2}, z {:.2}..{:.2}) from {} primitives{}",
        file.display(),
        s.vehicle.name,
        s.targets.len(),
        gaps,
        s.targets.len() - gaps,
        zmin,
        zmax,
        ext.x,
        ext.y,
        ext.z,
        lo.x,
        hi.x,
        lo.y,
        hi.y,
        lo.z,
        hi.z,
        s.vehicle.primitives.len(),
        match &s.vehicle.mesh {
            Some(m) => format!(" and a {}-triangle mesh", m.triangles.len()),
            None => String::new(),
        }
    )
}

fn check(file: &Path, reach: bool) -> anyhow::Result<ExitCode> {
    let Some(s) = load_or_report(file) else {
        return Ok(ExitCode::from(1));
    };
    println!("{}", summary(file, &s));
    if !reach {
        return Ok(ExitCode::SUCCESS);
    }
    let problem = scenario::planning::planning_problem(&s);
    let model = robot::Model::from_urdf_file(&s.robot.urdf_path)
        .with_context(|| format!("loading {}", s.robot.urdf_path.display()))?;
    let t0 = std::time::Instant::now();
    let progress = move |stage: &str| eprintln!("[{:>7.3} s] {stage}", t0.elapsed().as_secs_f64());
    let verdicts = planner::reachability::check_reach(&problem, &model, &progress)
        .context("reachability test")?;
    let unreachable: Vec<_> = verdicts
        .iter()
        .filter_map(|v| v.unreachable.clone())
        .collect();
    for v in verdicts.iter().filter(|v| v.unreachable.is_none()) {
        println!(
            "reach: target `{}`: {} feasible base cells ({:.3} m^2) at heading {:.0} deg",
            v.id,
            v.cells,
            v.area_m2,
            v.yaw_rad.to_degrees()
        );
    }
    if unreachable.is_empty() {
        println!("reach: every target is reachable");
        return Ok(ExitCode::SUCCESS);
    }
    for line in super::plan::unreachable_lines(file, &unreachable) {
        eprintln!("{line}");
    }
    eprintln!(
        "{}: {} of {} targets unreachable",
        file.display(),
        unreachable.len(),
        verdicts.len()
    );
    Ok(ExitCode::from(1))
}

fn preview(file: &Path, out: &Path) -> anyhow::Result<ExitCode> {
    let Some(s) = load_or_report(file) else {
        return Ok(ExitCode::from(1));
    };
    let svg = scenario::preview::render_svg(&s);
    let tmp = out.with_extension("svg.tmp");
    std::fs::write(&tmp, svg).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, out)
        .with_context(|| format!("renaming {} to {}", tmp.display(), out.display()))?;
    println!("{}", summary(file, &s));
    println!("wrote {}", out.display());
    Ok(ExitCode::SUCCESS)
}

fn random_targets(n: usize, seed: u64, vehicle: Option<PathBuf>) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(n > 0, "--targets must be at least 1");
    anyhow::ensure!(
        n <= planner::budget::MAX_TARGETS,
        "--targets {n} is more than a scenario may have: use at most {}",
        planner::budget::MAX_TARGETS
    );
    let vehicle = vehicle.unwrap_or_else(scenario::sedan_dts14_path);
    let Some(mut template) = load_or_report(&vehicle) else {
        return Ok(ExitCode::from(1));
    };
    let started = std::time::Instant::now();
    let out = random::generate(&template, n, seed)
        .with_context(|| format!("random targets around {}", vehicle.display()))?;
    let elapsed_s = started.elapsed().as_secs_f64();
    // The output goes to stdout, wherever the user puts it: write absolute paths so it loads.
    template = out;
    template.robot.urdf = absolute(&template.robot.urdf_path);
    if let Some(m) = template.vehicle.mesh.as_mut() {
        m.file = absolute(&m.path);
    }
    let mut stdout = std::io::stdout().lock();
    writeln!(
        stdout,
        "# {n} random targets (seed {seed}) around `{}` from {}; generated in {elapsed_s:.3} s by `inspect scenario random`.",
        template.vehicle.name,
        vehicle.display()
    )?;
    stdout.write_all(template.to_toml_string().as_bytes())?;
    Ok(ExitCode::SUCCESS)
}

fn absolute(p: &Path) -> String {
    std::fs::canonicalize(p)
        .unwrap_or_else(|_| p.to_path_buf())
        .display()
        .to_string()
}
