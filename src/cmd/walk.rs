//! `inspect walk --to X,Y[,YAW] [--seed S] [--json] [--single-step | --no-single-step]
//! [--actuators hardware|wbc] [--state estimate|perfect | --perfect-state] [--record FILE.rrd]`: a headless walking trial from the standing
//! start to a goal, in velocity mode with (by default) the single-step planner near the goal.

use super::args::{ActuatorArg, StateArg, check_simulated_time, parse_pose};
use std::process::ExitCode;
use testbed::trial::{WalkTask, WalkTrialConfig, run_observed_walk_trial};

/// Arguments of `inspect walk`.
#[derive(clap::Args)]
pub struct Args {
    /// Goal `X,Y[,YAW]` in the world: metres, metres, radians (negative numbers allowed:
    /// `--to -1,0`).
    #[arg(long, value_name = "X,Y[,YAW]", allow_hyphen_values = true)]
    pub to: String,
    /// Seed of the start-pose jitter.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Longest simulated time, s.
    #[arg(long, default_value_t = 60.0)]
    pub max_time: f64,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
    /// With --json, include a trace sample every N control ticks (0 = none).
    #[arg(long, default_value_t = 0)]
    pub trace_every: usize,
    /// Hand over to the single-step planner near the goal (the default).
    #[arg(long, overrides_with = "no_single_step")]
    pub single_step: bool,
    /// Velocity mode only: stop wherever the gait comes to rest (the ablation's baseline).
    #[arg(long, overrides_with = "single_step")]
    pub no_single_step: bool,
    /// Actuator limits the drives enforce: the URDF's whole-body-controller limits, or the
    /// hardware's peak torques, velocity limits and ankle linkages.
    #[arg(long, value_enum, default_value = "hardware")]
    pub actuators: ActuatorArg,
    /// What the controller reads: the simulator's true state, or the estimate from sensor models
    /// (tracker, IMU, encoders, latency) and the estimator.
    #[arg(long, value_enum, default_value = "estimate")]
    pub state: StateArg,
    /// The simulator's true state for the controller (the same as `--state perfect`).
    #[arg(long, conflicts_with = "state")]
    pub perfect_state: bool,
    /// Write a 3D recording of the trial for the Rerun viewer to this file (`rerun FILE.rrd`);
    /// needs a build with `--features rerun`.
    #[arg(long, value_name = "FILE.rrd")]
    pub record: Option<std::path::PathBuf>,
}

/// Runs `inspect walk`. Exit code 0 when the goal was reached without a fall, 1 otherwise.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let goal = parse_pose("to", &args.to)?;
    check_simulated_time("max-time", args.max_time)?;
    let mut cfg = WalkTrialConfig::new(WalkTask::Goal(goal));
    cfg.seed = args.seed;
    cfg.max_time_s = args.max_time;
    cfg.trace_every = args.trace_every;
    cfg.controller.single_step_enabled = !args.no_single_step;
    cfg.sim.actuators = args.actuators.into();
    // A walking trial has no scenario: the estimate comes from the default sensors.
    cfg.sensors = args
        .state
        .or_perfect(args.perfect_state)
        .sensors(&testbed::sensing::SensorSettings::default());
    let mut recorder = super::record::open(args.record.as_deref(), "walk")?;
    let r = run_observed_walk_trial(&cfg, super::record::observer(&mut recorder))?;
    let recorded = super::record::finish(recorder, args.record.as_deref())?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&r)?);
    } else {
        println!(
            "final base      x {:.3} m  y {:.3} m  yaw {:.3} rad",
            r.final_base[0], r.final_base[1], r.final_base[2]
        );
        println!(
            "error           {:.3} m  {:.2} deg",
            r.error_m,
            r.error_yaw_rad.to_degrees()
        );
        println!("time taken      {:.2} s (reached: {})", r.time_s, r.reached);
        println!("fell            {}", r.fell);
        println!("steps           {}", r.steps);
        println!(
            "MPC             {} solves, {} failed, median {:.2} ms, p99 {:.2} ms",
            r.mpc_solves,
            r.mpc_failures,
            r.mpc_median_s * 1e3,
            r.mpc_p99_s * 1e3
        );
        println!(
            "contact         max |f_t|/f_n {:.3} sustained, {:.3} in touch-down impacts (MPC mu {})",
            r.max_friction_ratio, r.max_impact_friction_ratio, r.mpc_mu
        );
        let sat = &r.saturation;
        println!(
            "torque          {} limits: {} saturated ticks ({:.3} s, longest {:.3} s); worst {:.2}x on {} at {:.2} s",
            sat.actuators,
            sat.saturated_ticks,
            sat.saturated_s,
            sat.longest_run_s,
            sat.worst_ratio,
            sat.worst_joint,
            sat.worst_t_s
        );
        if let Some(e) = &r.estimate_error {
            println!(
                "estimate        base {:.2} mm rms ({:.2} max), {:.3} deg rms, velocity {:.3} m/s rms, joint rates {:.3} rad/s rms",
                e.base_position_rms_m * 1e3,
                e.base_position_max_m * 1e3,
                e.base_angle_rms_rad.to_degrees(),
                e.base_velocity_rms_mps,
                e.joint_rate_rms_radps
            );
        }
        println!(
            "real-time       {:.2}x ({:.1} s wall)",
            r.real_time_factor, r.wall_s
        );
    }
    // The JSON report alone on stdout.
    match (recorded, args.json) {
        (Some(line), true) => eprintln!("{line}"),
        (Some(line), false) => println!("{line}"),
        (None, _) => {}
    }
    Ok(if r.reached && !r.fell {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
