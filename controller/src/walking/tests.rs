//! The step logic of [`WalkingController`] on a robot held still in its standing posture: when the
//! MPC runs, which foot the gait lifts and when, how a swing starts, retargets, lands early and
//! ends, and the goal's hybrid switch between velocity mode and single steps.

use super::*;
use robot::math::DVector;
use robot::standing::{NOMINAL_BASE_HEIGHT_M, standing_configuration};

/// The walk's default step and swing, s: each step is 0.16 s of double support, then the swing.
const STEP_S: f64 = 0.51;
const SWING_S: f64 = 0.35;
const DOUBLE_SUPPORT_S: f64 = STEP_S - SWING_S;
/// The controller's extra double support before the first swing of a walk, s.
const START_DELAY_S: f64 = 0.4;
/// Lift-off and touch-down of the first swing of a walk requested at t = 0 (as the schedule
/// computes them, so that the touch-down instant compares equal).
const FIRST_LIFTOFF_S: f64 = START_DELAY_S + DOUBLE_SUPPORT_S;
const FIRST_TOUCHDOWN_S: f64 = START_DELAY_S + STEP_S;

/// A controller with the default settings and the estimate of the robot standing still at t = 0.
fn standing_controller() -> (WalkingController, StateEstimate) {
    let model = robot::kuavo_4pro().expect("shipped model");
    let q = standing_configuration(&model, NOMINAL_BASE_HEIGHT_M).expect("standing posture");
    let est = StateEstimate {
        t_s: 0.0,
        q,
        v: DVector::zeros(model.nv),
    };
    let c = WalkingController::new(&model, ControllerSettings::default()).expect("defaults");
    (c, est)
}

/// Runs one control tick at `t_s` on the still robot.
fn tick(c: &mut WalkingController, est: &mut StateEstimate, t_s: f64) {
    est.t_s = t_s;
    c.step(est).expect("tick");
}

/// The foot the gait lifts first after the first tick with the manual command `cmd`.
fn first_swing_foot(cmd: VelocityCommand) -> Foot {
    let (mut c, mut est) = standing_controller();
    c.set_velocity_command(cmd);
    tick(&mut c, &mut est, 0.0);
    c.gait
        .swing_at(FIRST_LIFTOFF_S + 0.01)
        .expect("the walk's first swing")
        .foot
}

/// A controller whose gait walks (a forward command at t = 0), and the kinematics of the still
/// robot with the left sole raised to `left_sole_z_m`.
fn walking_controller(left_sole_z_m: f64) -> (WalkingController, Kinematics) {
    let (mut c, mut est) = standing_controller();
    c.set_velocity_command(VelocityCommand {
        vx_mps: 0.2,
        ..VelocityCommand::default()
    });
    tick(&mut c, &mut est, 0.0);
    let mut kin = c.kinematics(&est).expect("kinematics");
    kin.soles[0].translation.z = left_sole_z_m;
    (c, kin)
}

fn left_swing(c: &WalkingController) -> &ActiveSwing {
    c.swing[0].as_ref().expect("the left foot swings")
}

#[test]
fn mpc_solves_every_twentieth_tick_on_a_clock_that_runs_early() {
    let (mut c, mut est) = standing_controller();
    let mut solve_ticks = Vec::new();
    for k in 0..101_usize {
        // Up to 20 us early (the tolerance is a quarter tick, 250 us): tick 20 is 0.01998 s after
        // tick 0, still due; tick 19 is not.
        let t_s = k as f64 * 1e-3 - 1e-5 * (k % 3) as f64;
        let before = c.last_solve_t_s();
        tick(&mut c, &mut est, t_s);
        if c.last_solve_t_s() != before {
            assert_eq!(c.last_solve_t_s(), Some(t_s));
            solve_ticks.push(k);
        }
    }
    assert_eq!(solve_ticks, [0, 20, 40, 60, 80, 100]);
    let stats = c.stats();
    assert_eq!(stats.ticks, 101);
    assert_eq!(stats.mpc.solves, 6);
    assert!(c.last_solution().is_some() && c.last_problem().is_some());
}

#[test]
fn a_zero_command_keeps_the_stance_gait() {
    let (mut c, mut est) = standing_controller();
    c.set_velocity_command(VelocityCommand::default());
    for k in 0..50 {
        tick(&mut c, &mut est, k as f64 * 0.02);
        assert!(!c.is_walking(est.t_s));
        assert_eq!(c.gait.contact_at(est.t_s), [true, true]);
    }
    assert!(c.swing.iter().all(Option::is_none));
    assert_eq!(c.stats().steps, 0);
}

#[test]
fn the_first_swing_is_on_the_side_the_command_turns_or_steps_to() {
    let cmd = |vy_mps, yaw_rate_radps| VelocityCommand {
        vx_mps: 0.1,
        vy_mps,
        yaw_rate_radps,
    };
    assert_eq!(first_swing_foot(cmd(0.0, 0.0)), Foot::Left);
    assert_eq!(first_swing_foot(cmd(0.1, -0.2)), Foot::Left);
    assert_eq!(first_swing_foot(cmd(-0.1, 0.2)), Foot::Right);
    assert_eq!(first_swing_foot(cmd(0.0, -0.2)), Foot::Right);
    assert_eq!(first_swing_foot(cmd(0.0, 0.2)), Foot::Left);
    // A sideways command below the dead band leaves the choice to the yaw rate.
    assert_eq!(first_swing_foot(cmd(-5e-4, 0.2)), Foot::Left);
}

#[test]
fn a_walk_lifts_after_the_start_delay_and_stops_one_step_after_the_command_ends() {
    let (mut c, mut est) = standing_controller();
    c.set_velocity_command(VelocityCommand {
        vx_mps: 0.2,
        ..VelocityCommand::default()
    });
    tick(&mut c, &mut est, 0.0);
    assert_eq!(c.gait.contact_at(FIRST_LIFTOFF_S - 0.01), [true, true]);
    assert_eq!(c.gait.contact_at(FIRST_LIFTOFF_S + 0.01), [false, true]);
    // Step 0 is under way at 0.6 s when the command drops to zero: it and one more step run.
    c.set_velocity_command(VelocityCommand::default());
    tick(&mut c, &mut est, 0.6);
    let end_s = START_DELAY_S + 2.0 * STEP_S;
    assert!(c.is_walking(end_s - 0.01));
    assert_eq!(c.gait.contact_at(end_s - 0.05), [true, false]);
    assert!(!c.is_walking(end_s + 0.01));
    assert_eq!(c.gait.contact_at(end_s + 0.3), [true, true]);
}

#[test]
fn a_swing_starts_from_the_sole_toward_its_foothold() {
    let (mut c, kin) = walking_controller(0.05);
    c.track_swings(FIRST_LIFTOFF_S - 0.01, &kin, true);
    assert!(c.swing.iter().all(Option::is_none));
    let t_s = FIRST_LIFTOFF_S + 0.04;
    c.track_swings(t_s, &kin, true);
    assert!(c.swing[1].is_none());
    let a = left_swing(&c);
    assert_eq!(a.phase.foot, Foot::Left);
    assert_eq!(a.phase.step_index, 0);
    assert!(a.landed.is_none());
    assert_eq!(a.traj.start_m, kin.soles[0].translation.vector);
    assert!((a.traj.duration_s - SWING_S).abs() < 1e-12);
    assert_eq!(a.traj.apex_height_m, c.settings.swing_height_m);
    let phase = a.phase;
    let (target, _) = c.foothold_for(&phase, t_s, &kin, true);
    assert_eq!(a.traj.end_m, target);
    // Swinging, so no MPC wrench and no stance Jacobian for the left leg.
    let base_des = kin.world_from_base;
    let (_, vel, _, swinging) = c.sole_target(0, t_s + 0.1, &kin, &base_des);
    assert!(swinging && vel != Vector6::zeros());
    let (stance_sole, vel, acc, swinging) = c.sole_target(1, t_s + 0.1, &kin, &base_des);
    assert!(!swinging && vel == Vector6::zeros() && acc == Vector6::zeros());
    assert!((base_des * stance_sole).translation.z.abs() < 1e-12);
}

#[test]
fn a_swing_retargets_only_on_mpc_ticks_in_its_first_seventy_percent() {
    let (mut c, kin) = walking_controller(0.05);
    c.track_swings(FIRST_LIFTOFF_S + 0.01, &kin, true);
    let first_end = left_swing(&c).traj.end_m;
    let phase = left_swing(&c).phase;
    // The body moving forward puts the foothold further ahead.
    let mut moving = kin.clone();
    moving.com_vel.x = 0.3;
    let t_s = FIRST_LIFTOFF_S + 0.05;
    c.track_swings(t_s, &moving, false);
    assert_eq!(left_swing(&c).traj.end_m, first_end, "no MPC tick");
    c.track_swings(t_s, &moving, true);
    let (moved, _) = c.foothold_for(&phase, t_s, &moving, true);
    assert_ne!(moved, first_end);
    assert_eq!(left_swing(&c).traj.end_m, moved);
    // 72 % through the swing the target stays.
    let late_s = FIRST_LIFTOFF_S + 0.72 * SWING_S;
    moving.com_vel.x = 0.0;
    c.track_swings(late_s, &moving, true);
    assert_eq!(left_swing(&c).traj.end_m, moved);
    assert!(left_swing(&c).landed.is_none());
}

#[test]
fn a_sole_on_the_ground_late_in_its_swing_is_held_where_it_landed() {
    let (mut c, mut kin) = walking_controller(0.001);
    c.track_swings(FIRST_LIFTOFF_S + 0.01, &kin, true);
    // Half way through: on the ground is not a touch-down yet.
    c.track_swings(FIRST_LIFTOFF_S + 0.5 * SWING_S, &kin, false);
    assert!(left_swing(&c).landed.is_none());
    // Raised late in the swing: still swinging.
    let late_s = FIRST_LIFTOFF_S + 0.8 * SWING_S;
    kin.soles[0].translation.z = 0.01;
    c.track_swings(late_s, &kin, false);
    assert!(left_swing(&c).landed.is_none());
    // Down late in the swing: landed, flat at the sole's place and heading.
    kin.soles[0].translation.z = 0.002;
    c.track_swings(late_s, &kin, false);
    let sole = kin.soles[0];
    let landed = left_swing(&c).landed.expect("landed");
    assert_eq!(landed.translation.x, sole.translation.x);
    assert_eq!(landed.translation.y, sole.translation.y);
    assert_eq!(landed.translation.z, 0.0);
    assert!((yaw_of(&landed.rotation) - yaw_of(&sole.rotation)).abs() < 1e-12);
    // The foot stays there, still, whatever the sole does until the touch-down.
    kin.soles[0].translation.x += 0.02;
    c.track_swings(late_s + 0.02, &kin, true);
    assert_eq!(left_swing(&c).landed, Some(landed));
    let (base_from_sole, vel, acc, swinging) =
        c.sole_target(0, late_s + 0.02, &kin, &kin.world_from_base);
    assert!(swinging && vel == Vector6::zeros() && acc == Vector6::zeros());
    assert_eq!(base_from_sole, kin.world_from_base.inverse() * landed);
}

#[test]
fn a_touch_down_ends_the_swing_and_counts_the_step() {
    let (mut c, kin) = walking_controller(0.05);
    c.track_swings(FIRST_LIFTOFF_S + 0.01, &kin, true);
    c.track_swings(FIRST_TOUCHDOWN_S - 1e-6, &kin, false);
    assert!(c.swing[0].is_some());
    assert_eq!(c.stats.steps, 0);
    c.track_swings(FIRST_TOUCHDOWN_S, &kin, false);
    assert!(c.swing.iter().all(Option::is_none));
    assert_eq!(c.stats.steps, 1);
    // Double support, then the right foot's swing of step 1.
    c.track_swings(FIRST_TOUCHDOWN_S + DOUBLE_SUPPORT_S - 0.01, &kin, false);
    assert!(c.swing.iter().all(Option::is_none));
    c.track_swings(FIRST_TOUCHDOWN_S + DOUBLE_SUPPORT_S + 0.01, &kin, false);
    let right = c.swing[1].as_ref().expect("the right foot swings");
    assert_eq!((right.phase.foot, right.phase.step_index), (Foot::Right, 1));
    assert_eq!(right.traj.start_m, kin.soles[1].translation.vector);
    assert!(c.swing[0].is_none());
    assert_eq!(c.stats.steps, 1);
}

/// A controller that has run its first tick standing still, with `goal` set, the base's pose and
/// the kinematics.
fn goal_controller(goal: Pose2) -> (WalkingController, Pose2, Kinematics) {
    let (mut c, mut est) = standing_controller();
    tick(&mut c, &mut est, 0.0);
    c.set_goal(goal);
    let kin = c.kinematics(&est).expect("kinematics");
    let base = Pose2 {
        x_m: kin.world_from_base.translation.x,
        y_m: kin.world_from_base.translation.y,
        yaw_rad: kin.yaw,
    };
    (c, base, kin)
}

fn ahead(base: &Pose2, dx_m: f64) -> Pose2 {
    Pose2 {
        x_m: base.x_m + dx_m,
        ..*base
    }
}

const DT_MPC_S: f64 = 0.02;

#[test]
fn far_goals_walk_in_velocity_mode_near_ones_settle() {
    let (mut c, base, kin) = goal_controller(Pose2::default());
    let far = ahead(&base, 1.0);
    let cmd = c.goal_command(0.1, &base, &far, &kin, DT_MPC_S);
    assert_eq!(c.mode, GoalMode::Velocity);
    assert!(cmd.vx_mps > 0.0);
    // Inside the switch distance (0.15 m): stop and settle.
    let near = ahead(&base, 0.1);
    let cmd = c.goal_command(0.12, &base, &near, &kin, DT_MPC_S);
    assert!(cmd.is_zero());
    assert_eq!(
        c.mode,
        GoalMode::Settling {
            since_s: 0.12,
            rounds: 0
        }
    );
}

#[test]
fn settling_waits_for_rest_then_plans_single_steps() {
    let (mut c, base, kin) = goal_controller(Pose2::default());
    let near = ahead(&base, 0.1);
    c.goal_command(0.1, &base, &near, &kin, DT_MPC_S);
    // 0.3 s of rest first.
    c.goal_command(0.35, &base, &near, &kin, DT_MPC_S);
    assert!(matches!(c.mode, GoalMode::Settling { .. }));
    assert!(!c.is_walking(0.35));
    let cmd = c.goal_command(0.45, &base, &near, &kin, DT_MPC_S);
    assert!(cmd.is_zero());
    let GoalMode::Stepping { plan, rounds } = c.mode.clone() else {
        panic!("expected single steps, got {:?}", c.mode);
    };
    assert_eq!(rounds, 1);
    assert!(!plan.is_empty());
    assert_eq!(c.gait.timing, c.single_step_timing());
    assert!((c.gait.timing.swing_s - 0.3).abs() < 1e-12, "capped swing");
    let swings = c.gait.swings_between(0.0, 100.0);
    assert_eq!(swings.len(), plan.len());
    assert_eq!(swings[0].foot, plan[0].foot);
    // The steps' footholds are the plan's.
    let (p, yaw) = c.foothold_for(&swings[0], 0.45, &kin, true);
    assert_eq!(p.xy(), plan[0].position_m);
    assert_eq!(yaw, plan[0].yaw_rad);
    // The feet did not move (the robot is held still): another round from where they stand,
    // in the walk's timing again.
    let end_s = swings.last().expect("a step").touchdown_s;
    c.goal_command(end_s - 0.01, &base, &near, &kin, DT_MPC_S);
    assert!(matches!(c.mode, GoalMode::Stepping { .. }));
    c.goal_command(end_s + 0.01, &base, &near, &kin, DT_MPC_S);
    assert_eq!(
        c.mode,
        GoalMode::Settling {
            since_s: end_s + 0.01,
            rounds: 1
        }
    );
    assert_eq!(c.gait.timing, c.walk_timing());
    assert!(!c.is_walking(end_s + 0.01));
}

#[test]
fn single_steps_end_after_three_rounds() {
    let (mut c, base, kin) = goal_controller(Pose2::default());
    let near = ahead(&base, 0.1);
    c.mode = GoalMode::Stepping {
        plan: Vec::new(),
        rounds: 3,
    };
    c.goal_command(1.0, &base, &near, &kin, DT_MPC_S);
    assert_eq!(c.mode, GoalMode::Done);
    c.mode = GoalMode::Stepping {
        plan: Vec::new(),
        rounds: 2,
    };
    c.goal_command(1.0, &base, &near, &kin, DT_MPC_S);
    assert!(matches!(c.mode, GoalMode::Settling { rounds: 2, .. }));
}

#[test]
fn a_stop_within_the_acceptance_needs_no_steps() {
    let (mut c, base, kin) = goal_controller(Pose2::default());
    c.accept = [0.12, 0.1];
    let near = ahead(&base, 0.1);
    c.goal_command(0.1, &base, &near, &kin, DT_MPC_S);
    assert!(matches!(c.mode, GoalMode::Settling { rounds: 0, .. }));
    // Standing and within 0.12 m: done at once, without the rest period.
    c.goal_command(0.12, &base, &near, &kin, DT_MPC_S);
    assert_eq!(c.mode, GoalMode::Done);
    assert!(c.goal_reached(0.12));
    // Just outside the acceptance the robot would have stepped.
    let (mut c, base, kin) = goal_controller(Pose2::default());
    c.accept = [0.09, 0.1];
    c.goal_command(0.1, &base, &near, &kin, DT_MPC_S);
    c.goal_command(0.12, &base, &near, &kin, DT_MPC_S);
    assert!(matches!(c.mode, GoalMode::Settling { rounds: 0, .. }));
}

#[test]
fn done_walks_again_only_beyond_twice_the_switch_distance() {
    let (mut c, base, kin) = goal_controller(Pose2::default());
    c.mode = GoalMode::Done;
    let cmd = c.goal_command(1.0, &base, &ahead(&base, 0.29), &kin, DT_MPC_S);
    assert!(cmd.is_zero());
    assert_eq!(c.mode, GoalMode::Done);
    let cmd = c.goal_command(1.0, &base, &ahead(&base, 0.31), &kin, DT_MPC_S);
    assert_eq!(c.mode, GoalMode::Velocity);
    assert!(cmd.vx_mps > 0.0);
}

#[test]
fn a_new_goal_restarts_velocity_mode_and_single_steps_skip_it() {
    let (mut c, base, _) = goal_controller(Pose2::default());
    c.mode = GoalMode::Done;
    c.set_goal(Pose2::default());
    assert_eq!(c.mode, GoalMode::Done, "the same goal again");
    c.set_goal(ahead(&base, 0.5));
    assert_eq!(c.mode, GoalMode::Velocity);
    c.set_goal_by_single_steps(ahead(&base, 0.6), 2.0);
    assert_eq!(
        c.mode,
        GoalMode::Settling {
            since_s: 2.0,
            rounds: 0
        }
    );
    assert_eq!(
        c.accept,
        [
            c.settings.single_step_accept_m,
            c.settings.single_step_accept_rad
        ]
    );
}
