//! `inspect sim`: run the physics simulation on its own.
//!
//! `inspect sim stand --seconds S [--json] [--dt S] [--substeps N]`: the Kuavo 4Pro holds the
//! nominal standing pose (base 0.78 m) under static gravity-compensating feed-forward (RNEA plus
//! the stance split of the base wrench) and joint PD; prints drift, foot slip, sole tilt, force
//! balance, PD share and the real-time factor.

use anyhow::Context;
use std::process::ExitCode;

/// Arguments of `inspect sim`.
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    command: SimCommand,
}

#[derive(clap::Subcommand)]
enum SimCommand {
    /// Hold the nominal standing pose and report drift, slip, tilt and the real-time factor.
    Stand(StandArgs),
}

/// Arguments of `inspect sim stand`.
#[derive(clap::Args)]
struct StandArgs {
    /// Simulated time, s.
    #[arg(long, default_value_t = 10.0)]
    seconds: f64,
    /// Physics time step, s.
    #[arg(long, default_value_t = 0.001)]
    dt: f64,
    /// Solver substeps per step.
    #[arg(long, default_value_t = 1)]
    substeps: usize,
    /// Base height of the standing pose, m.
    #[arg(long, default_value_t = sim::NOMINAL_BASE_HEIGHT_M)]
    base_height: f64,
    /// Lateral (+y) push on the base, N (0 = none; negative pushes towards -y).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    push_n: f64,
    /// Start of the push, s.
    #[arg(long, default_value_t = 1.0)]
    push_at: f64,
    /// Duration of the push, s.
    #[arg(long, default_value_t = 0.1)]
    push_for: f64,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

/// Runs `inspect sim`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    match args.command {
        SimCommand::Stand(a) => stand(a),
    }
}

fn stand(a: StandArgs) -> anyhow::Result<ExitCode> {
    super::args::check_simulated_time("seconds", a.seconds)?;
    for (flag, v) in [
        ("push-n", a.push_n),
        ("push-at", a.push_at),
        ("push-for", a.push_for),
    ] {
        if !v.is_finite() {
            anyhow::bail!("--{flag} must be a finite number");
        }
    }
    let model = robot::kuavo_4pro().context("loading the Kuavo 4Pro model")?;
    let settings = sim::SimSettings {
        dt_s: a.dt,
        substeps: a.substeps,
        ..Default::default()
    };
    let mut world = sim::SimWorld::new(&model, &settings).context("building the Rapier world")?;
    let q = sim::standing_configuration(&model, a.base_height).context("standing pose")?;
    let push = (a.push_n != 0.0).then(|| sim::stand::Push {
        start_s: a.push_at,
        duration_s: a.push_for,
        force_in_world_n: robot::math::Vector3::new(0.0, a.push_n, 0.0),
    });
    let r = sim::stand::run_stand(
        &mut world,
        &q,
        &sim::stand::HoldGains::default(),
        a.seconds,
        push,
    )
    .context("standing")?;
    let per_step_us = r.wall_time_s / r.steps.max(1) as f64 * 1e6;
    if a.json {
        let v = serde_json::json!({
            "seconds": r.seconds,
            "dt_s": a.dt,
            "substeps": a.substeps,
            "steps": r.steps,
            "robot_mass_kg": world.robot_mass_kg(),
            "base_height_m": q[2],
            "base_height_drift_m": r.base_height_drift_m,
            "base_height_change_m": r.base_height_change_m,
            "foot_slip_m": r.foot_slip_m,
            "sole_tilt_deg": r.sole_tilt_deg,
            "base_tilt_deg": r.base_tilt_deg,
            "vertical_force_ratio": r.vertical_force_ratio,
            "pd_to_ff_ratio": r.pd_to_ff_ratio,
            "pd_to_ff_ratio_final": r.pd_to_ff_ratio_final,
            "max_torque_fraction": r.max_torque_fraction,
            "push_n": a.push_n,
            "fell": r.fell,
            "wall_time_s": r.wall_time_s,
            "step_us": per_step_us,
            "real_time_factor": r.real_time_factor,
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!(
            "stand {:.2} s at dt {} s x {} substeps (robot {:.3} kg, base {:.4} m)",
            r.seconds,
            a.dt,
            a.substeps,
            world.robot_mass_kg(),
            q[2]
        );
        println!(
            "  base height drift {:.3} mm (end {:+.3} mm), foot slip {:.3} mm",
            r.base_height_drift_m * 1e3,
            r.base_height_change_m * 1e3,
            r.foot_slip_m * 1e3
        );
        println!(
            "  sole tilt {:.3} deg, base tilt {:.3} deg",
            r.sole_tilt_deg, r.base_tilt_deg
        );
        println!(
            "  vertical contact force / m g {:.5} (last second)",
            r.vertical_force_ratio
        );
        println!(
            "  PD / feed-forward on loaded leg joints {:.2} % (mean over the last second), {:.2} % (final step)",
            r.pd_to_ff_ratio * 100.0,
            r.pd_to_ff_ratio_final * 100.0
        );
        println!(
            "  peak torque {:.1} % of a joint's limit{}",
            r.max_torque_fraction * 100.0,
            if r.fell { "; FELL" } else { "" }
        );
        println!(
            "  wall {:.3} s, {:.1} us/step, real-time factor {:.2}",
            r.wall_time_s, per_step_us, r.real_time_factor
        );
    }
    Ok(if r.fell {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}
