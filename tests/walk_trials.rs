//! Walking trials in the simulator (release mode): the Kuavo 4Pro under the centroidal MPC walks to
//! goals (velocity mode, then single steps onto the goal) and tracks a velocity, within the
//! friction cone and the torque limits, and the hardware's limits are counted when a walk asks
//! for more.

use controller::{Pose2, VelocityCommand};
use robot::actuators::ActuatorProfile;
use testbed::trial::{Push, PushFrame, WalkTask, WalkTrialConfig, WalkTrialReport, run_walk_trial};

fn check_common(r: &WalkTrialReport) {
    assert!(!r.fell, "fell: {r:#?}");
    assert!(r.mpc_solves > 0);
    let ok = 1.0 - r.mpc_failures as f64 / r.mpc_solves as f64;
    assert!(ok >= 0.999, "MPC solved on {:.4} of ticks", ok);
    // The friction criterion: the contact forces the sim measures (outside the first
    // 10 ms of each touch-down's loading) stay inside the MPC's cone.
    assert!(
        r.max_friction_ratio <= r.mpc_mu,
        "measured |f_t|/f_n {} above the MPC's mu {} (impacts: {})",
        r.max_friction_ratio,
        r.mpc_mu,
        r.max_impact_friction_ratio
    );
    // Under the URDF's (whole-body-controller) limits these walks stay within the drives but for
    // brief touches of the stance ankle (20 ticks at 1.02-1.03x on the 3 m walk): the ratio is
    // taken before the clamp, at the controller's state, so a controller that asked for much
    // more, or for long, fails here. On the hardware the MPC plans the ankle pair up to its
    // whole budget and the joint PD goes a little past it: 55 ticks, at most 23 ms in a row, at
    // 1.01x on the turning goal walk on the estimate.
    let sat = &r.saturation;
    let (total_s, run_s) = match sat.actuators {
        ActuatorProfile::Wbc => (0.05, 0.02),
        ActuatorProfile::Hardware => (0.1, 0.04),
    };
    assert!(
        sat.saturated_s <= total_s && sat.longest_run_s <= run_s && sat.worst_ratio <= 1.1,
        "commands above the drives' limits: {sat:#?}"
    );
    assert!(sat.worst_ratio > 0.0, "{sat:#?}");
}

/// A goal walk on the controller's nominal path: the URDF's limits and the true state, where
/// the friction and saturation criteria of [`check_common`] were set. (On the defaults, the
/// hardware and the estimate, the turn in place loads a foot to 0.55 of the MPC's cone of 0.5,
/// and the walk of `velocity_mode_alone_stops_near_the_goal` to 0.67; the ground's is 1.)
fn nominal(mut cfg: WalkTrialConfig) -> WalkTrialConfig {
    cfg.sim.actuators = ActuatorProfile::Wbc;
    cfg.sensors = None;
    cfg
}

fn goal(x: f64, y: f64, yaw: f64, max_time_s: f64) -> WalkTrialReport {
    let mut cfg = nominal(WalkTrialConfig::new(WalkTask::Goal(Pose2 {
        x_m: x,
        y_m: y,
        yaw_rad: yaw,
    })));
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
fn walks_three_metres_forward_and_stops() {
    let r = goal(3.0, 0.0, 0.0, 25.0);
    eprintln!("{r:#?}");
    check_common(&r);
    assert!(r.reached, "did not stop at the goal: {r:#?}");
    assert!(r.error_m < 0.02, "final error {} m", r.error_m);
    assert!(r.error_yaw_rad.abs() < 2f64.to_radians());
}

#[test]
fn velocity_mode_alone_stops_near_the_goal() {
    let mut cfg = nominal(WalkTrialConfig::new(WalkTask::Goal(Pose2 {
        x_m: 1.0,
        y_m: 0.0,
        yaw_rad: 0.0,
    })));
    cfg.seed = 2;
    cfg.max_time_s = 15.0;
    cfg.controller.single_step_enabled = false;
    let r = run_walk_trial(&cfg).expect("trial runs");
    eprintln!("{r:#?}");
    check_common(&r);
    assert!(r.reached, "did not stop: {r:#?}");
    // The gait stops over its last footholds: centimetres, not millimetres.
    assert!(r.error_m < 0.2, "final error {} m", r.error_m);
}

#[test]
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
fn walks_half_a_metre_sideways() {
    let r = goal(0.0, 0.5, 0.0, 20.0);
    eprintln!("{r:#?}");
    check_common(&r);
    assert!(r.reached, "did not stop at the goal: {r:#?}");
    assert!(r.error_m < 0.02, "final error {} m", r.error_m);
}

#[test]
fn turns_ninety_degrees_in_place() {
    let r = goal(0.0, 0.0, std::f64::consts::FRAC_PI_2, 20.0);
    eprintln!("{r:#?}");
    check_common(&r);
    assert!(r.reached, "did not stop at the goal: {r:#?}");
    assert!(
        r.error_yaw_rad.abs() < 2f64.to_radians(),
        "yaw error {} rad",
        r.error_yaw_rad
    );
    assert!(r.error_m < 0.02, "drifted {} m while turning", r.error_m);
}

#[test]
fn same_seed_same_trial() {
    let a = goal(0.3, 0.0, 0.0, 2.0);
    let b = goal(0.3, 0.0, 0.0, 2.0);
    assert_eq!(a.final_base, b.final_base);
    assert_eq!(a.steps, b.steps);
}

/// A walk that asks for more than the hardware gives, on purpose: a 150 N forward push for
/// 0.1 s while walking at 0.3 m/s (the catch step asks the hip pitch for about three times its
/// motor's peak). Saturation is counted before the clamp, the drives hold the applied torques to
/// the limits, and the robot walks on.
#[test]
fn hardware_limits_saturate_and_are_counted() {
    let mut cfg = WalkTrialConfig::new(WalkTask::Velocity(VelocityCommand {
        vx_mps: 0.3,
        vy_mps: 0.0,
        yaw_rate_radps: 0.0,
    }));
    cfg.seed = 1;
    cfg.max_time_s = 8.0;
    cfg.sensors = None;
    let gait_cycle_s = 2.0 * cfg.controller.step_duration_s;
    cfg.pushes = vec![Push {
        start_s: 2.0 + 0.25 * gait_cycle_s,
        duration_s: 0.1,
        force_n: [150.0, 0.0, 0.0],
        frame: PushFrame::Heading,
    }];
    cfg.sim.actuators = robot::actuators::ActuatorProfile::Hardware;
    let hw = run_walk_trial(&cfg).expect("trial runs");
    cfg.sim.actuators = robot::actuators::ActuatorProfile::Wbc;
    let wbc = run_walk_trial(&cfg).expect("trial runs");
    let (s, w) = (&hw.saturation, &wbc.saturation);
    eprintln!("hardware {s:#?}\nwbc {w:#?}");
    assert!(!hw.fell && !wbc.fell);
    assert!(s.saturated_ticks > 0 && s.worst_ratio > 1.0, "{s:#?}");
    assert!(s.worst_ratio > w.worst_ratio);
    assert!(!s.worst_joint.is_empty());
    assert!(s.longest_run_s > 0.0 && s.longest_run_s <= s.saturated_s + 1e-12);
    let per_joint: usize = s.saturated_joints.iter().map(|(_, n)| n).sum();
    assert!(per_joint >= s.saturated_ticks);
    assert!(s.saturated_joints.iter().any(|(j, _)| *j == s.worst_joint));
}

/// The turning goal walk on the estimate (tracker, IMU, 14-bit encoders, 2 ms latency and the
/// estimator) instead of the true state: it reaches the goal, and the estimate stays within what
/// the sensors and the latency explain (the tracker's 1 mm noise averaged, plus 2 ms of motion).
#[test]
fn walks_to_a_goal_on_the_state_estimate() {
    let mut cfg = WalkTrialConfig::new(WalkTask::Goal(Pose2 {
        x_m: 1.5,
        y_m: 0.8,
        yaw_rad: 1.2,
    }));
    cfg.max_time_s = 20.0;
    cfg.sensors = Some(testbed::sensing::SensorSettings::default());
    let r = run_walk_trial(&cfg).expect("trial runs");
    let e = r
        .estimate_error
        .clone()
        .expect("estimate errors with sensors");
    eprintln!("{e:#?}");
    check_common(&r);
    assert!(r.reached, "did not reach the goal: {r:#?}");
    assert!(r.error_m < 0.02, "final error {} m", r.error_m);
    assert!(
        e.base_position_rms_m < 2e-3 && e.base_position_max_m < 5e-3,
        "{e:#?}"
    );
    assert!(e.base_angle_rms_rad < 0.5f64.to_radians(), "{e:#?}");
    assert!(e.base_velocity_rms_mps < 0.02, "{e:#?}");
    assert!(e.joint_rate_rms_radps < 0.2, "{e:#?}");
    // Without sensors there is nothing to compare.
    cfg.sensors = None;
    cfg.max_time_s = 0.1;
    assert!(
        run_walk_trial(&cfg)
            .expect("trial runs")
            .estimate_error
            .is_none()
    );
}
