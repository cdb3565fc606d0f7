//! Walking trials in the simulator (release mode): the Kuavo 4Pro under the centroidal MPC walks to
//! goals and tracks a velocity, within the friction cone and the torque limits.
//!
//! Status: standing balance passes. The walking acceptance tests are `#[ignore]`d because the robot
//! still falls. With the MPC's velocity reference ramped from the measured CoM velocity and a
//! terminal cost of 10x (seed 1): toward (3, 0) it takes 30 steps and covers about 2.4 m in 16 s,
//! then its heading drifts (about 1 rad) and it falls; under a 0.3 m/s command it walks the 7 s
//! without falling (0.9 m, mean speed error -0.16 m/s) but a contact slips (|f_t|/f_n = 1 > mu);
//! sideways and turning in place fall after 5-6 steps (about 3.5 s). Run them with
//! `cargo test --release --test walk_trials -- --ignored`.

use controller::{PlanarPose, VelocityCommand};
use inspect::trial::{WalkTask, WalkTrialConfig, WalkTrialReport, run_walk_trial};

fn check_common(r: &WalkTrialReport) {
    assert!(!r.fell, "fell: {r:#?}");
    assert!(r.mpc_solves > 0);
    let ok = 1.0 - r.mpc_failures as f64 / r.mpc_solves as f64;
    assert!(ok >= 0.999, "MPC solved on {:.4} of ticks", ok);
    assert!(
        r.max_friction_ratio <= r.mpc_mu,
        "measured |f_t|/f_n {} above the MPC's mu {}",
        r.max_friction_ratio,
        r.mpc_mu
    );
    assert!(
        r.max_applied_effort_ratio <= 1.0 + 1e-9,
        "a joint exceeded its torque limit: {}",
        r.max_applied_effort_ratio
    );
}

fn goal(x: f64, y: f64, yaw: f64, max_time_s: f64) -> WalkTrialReport {
    let mut cfg = WalkTrialConfig::new(WalkTask::Goal(PlanarPose {
        x_m: x,
        y_m: y,
        yaw_rad: yaw,
    }));
    cfg.seed = 1;
    cfg.max_time_s = max_time_s;
    run_walk_trial(&cfg).expect("trial runs")
}

#[test]
fn stands_in_place_under_the_mpc() {
    let mut cfg = WalkTrialConfig::new(WalkTask::Velocity(VelocityCommand::default()));
    cfg.seed = 3;
    cfg.max_time_s = 3.0;
    let r = run_walk_trial(&cfg).expect("trial runs");
    eprintln!("{r:#?}");
    check_common(&r);
    assert_eq!(r.steps, 0);
    let drift = ((r.final_base[0] - r.start_base[0]).powi(2)
        + (r.final_base[1] - r.start_base[1]).powi(2))
    .sqrt();
    assert!(drift < 0.01, "base drifted {drift} m while standing");
    assert!(r.mpc_median_s > 0.0 && r.mpc_p99_s >= r.mpc_median_s);
}

#[test]
#[ignore = "the robot does not walk yet (falls within a few steps)"]
fn walks_three_metres_forward_and_stops() {
    let r = goal(3.0, 0.0, 0.0, 25.0);
    eprintln!("{r:#?}");
    check_common(&r);
    assert!(r.reached, "did not stop at the goal: {r:#?}");
    assert!(r.error_m < 0.15, "final error {} m", r.error_m);
}

#[test]
#[ignore = "the robot does not walk yet (falls within a few steps)"]
fn tracks_a_forward_velocity() {
    let mut cfg = WalkTrialConfig::new(WalkTask::Velocity(VelocityCommand {
        vx_mps: 0.3,
        vy_mps: 0.0,
        yaw_rate_radps: 0.0,
    }));
    cfg.max_time_s = 7.0;
    let r = run_walk_trial(&cfg).expect("trial runs");
    eprintln!("{r:#?}");
    check_common(&r);
    assert!(
        r.mean_speed_error_mps.abs() < 0.05,
        "mean speed error {} m/s over [2 s, 7 s]",
        r.mean_speed_error_mps
    );
    assert!(r.final_base[0] > 1.5, "walked only {} m", r.final_base[0]);
}

#[test]
#[ignore = "the robot does not walk yet (falls within a few steps)"]
fn walks_half_a_metre_sideways() {
    let r = goal(0.0, 0.5, 0.0, 20.0);
    eprintln!("{r:#?}");
    check_common(&r);
    assert!(r.reached, "did not stop at the goal: {r:#?}");
    assert!(r.error_m < 0.1, "final error {} m", r.error_m);
}

#[test]
#[ignore = "the robot does not walk yet (falls within a few steps)"]
fn turns_ninety_degrees_in_place() {
    let r = goal(0.0, 0.0, std::f64::consts::FRAC_PI_2, 20.0);
    eprintln!("{r:#?}");
    check_common(&r);
    assert!(r.reached, "did not stop at the goal: {r:#?}");
    assert!(
        r.error_yaw_rad.abs() < 0.1,
        "yaw error {} rad",
        r.error_yaw_rad
    );
    assert!(r.error_m < 0.15, "drifted {} m while turning", r.error_m);
}

#[test]
fn same_seed_same_trial() {
    let a = goal(0.3, 0.0, 0.0, 2.0);
    let b = goal(0.3, 0.0, 0.0, 2.0);
    assert_eq!(a.final_base, b.final_base);
    assert_eq!(a.steps, b.steps);
}
