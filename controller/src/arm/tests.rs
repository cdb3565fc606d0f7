use super::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use robot::math::UnitQuaternion;

fn model() -> Model {
    robot::kuavo_4pro().unwrap()
}

/// The right arm with the scanner tool and default settings.
fn right_arm(m: &Model) -> ArmReach {
    ArmReach::new(
        m,
        "zarm_r7_end_effector",
        tool(),
        ArmReachSettings::default(),
    )
    .unwrap()
}

fn tool() -> Isometry3<f64> {
    Isometry3::from_parts(
        robot::math::Translation3::new(0.0, 0.0, -0.05),
        UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0),
    )
}

#[test]
fn min_jerk_hits_its_ends_at_rest() {
    assert_eq!(min_jerk(0.0), (0.0, 0.0, 0.0));
    assert_eq!(min_jerk(1.0), (1.0, 0.0, 0.0));
    let (s, ds, _) = min_jerk(0.5);
    assert!((s - 0.5).abs() < 1e-12);
    assert!((ds - MIN_JERK_PEAK_RATE).abs() < 1e-12);
    // Derivatives match finite differences.
    for i in 1..20 {
        let t = i as f64 / 20.0;
        let h = 1e-6;
        let (a, da, dda) = min_jerk(t);
        let (b, db, _) = min_jerk(t + h);
        assert!(((b - a) / h - da).abs() < 1e-4, "ds at {t}");
        assert!(((db - da) / h - dda).abs() < 1e-3, "dds at {t}");
    }
}

#[test]
fn trajectory_ends_and_hold_are_at_rest() {
    let tr = ArmTrajectory {
        target: "t".into(),
        q_carry_rad: vec![0.0, 0.1, -0.2],
        q_scan_rad: vec![1.0, -0.5, 0.3],
        move_s: 1.5,
        dwell_s: 2.0,
    };
    let s0 = tr.sample(0.0);
    assert_eq!(s0.phase, ArmPhase::Reach);
    assert_eq!(s0.q_rad, tr.q_carry_rad);
    assert!(s0.qd_radps.iter().all(|&v| v == 0.0));
    let h = tr.sample(2.5);
    assert_eq!(h.phase, ArmPhase::Hold);
    assert_eq!(h.q_rad, tr.q_scan_rad);
    assert!(h.qd_radps.iter().chain(&h.qdd_radps2).all(|&v| v == 0.0));
    let mid = tr.sample(0.75);
    assert!(mid.qd_radps[0] > 0.0 && mid.qd_radps[1] < 0.0);
    assert!((mid.qd_radps[0] - MIN_JERK_PEAK_RATE / 1.5).abs() < 1e-12);
    let r = tr.sample(tr.duration_s() - 1e-9);
    assert_eq!(r.phase, ArmPhase::Return);
    for (a, b) in r.q_rad.iter().zip(&tr.q_carry_rad) {
        assert!((a - b).abs() < 1e-9);
    }
    assert!(r.qd_radps.iter().all(|v| v.abs() < 1e-6));
    let d = tr.sample(tr.duration_s() + 1.0);
    assert_eq!(d.phase, ArmPhase::Done);
    assert_eq!(d.q_rad, tr.q_carry_rad);
    // The rate integrates to the position (trapezoid over the reach).
    let n = 2000;
    let dt = tr.move_s / n as f64;
    let mut q = tr.q_carry_rad[2];
    for i in 0..n {
        let a = tr.sample(i as f64 * dt).qd_radps[2];
        let b = tr.sample((i + 1) as f64 * dt).qd_radps[2];
        q += 0.5 * (a + b) * dt;
    }
    assert!((q - tr.q_scan_rad[2]).abs() < 1e-6);
}

/// A target the arm reaches: the tool pose of a known configuration, seen from a base pose.
fn reachable_target(arm: &ArmReach, base: &Isometry3<f64>, roll_free: bool) -> ScanTarget {
    let q = [-0.6, -0.2, 0.1, -1.2, 0.2, 0.1, 0.0];
    ScanTarget {
        id: "probe".into(),
        world_from_tool: arm.world_from_tool(base, &q),
        roll_free,
        dwell_s: 1.0,
    }
}

fn base() -> Isometry3<f64> {
    Isometry3::from_parts(
        robot::math::Translation3::new(1.0, 2.0, 0.78),
        UnitQuaternion::from_euler_angles(0.02, -0.01, 0.7),
    )
}

#[test]
fn ik_solution_reaches_the_scanner_pose_from_the_base_pose() {
    let m = model();
    let arm = right_arm(&m);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for roll_free in [false, true] {
        let t = reachable_target(&arm, &base(), roll_free);
        let sol = arm.solve(&base(), &t, &[0.0; 7], None, &mut rng).unwrap();
        // Check with the full model's forward kinematics, not the chain.
        let mut q = robot::neutral(&m);
        robot::configuration::set_base_pose(q.as_mut_slice(), &base());
        for (k, &j) in arm.joints().iter().enumerate() {
            q[m.joints[j].idx_q] = sol.q_rad[k];
        }
        let mut d = Data::new(&m);
        robot::forward_kinematics(&m, &mut d, q.as_slice()).unwrap();
        let hand = d.world_from_frame[m.frame_id("zarm_r7_end_effector").unwrap()];
        let (pe, oe) = arm.scanner_error(&hand, &t);
        assert!(pe < 5e-5, "roll_free {roll_free}: {pe} m");
        assert!(oe < 5e-4, "roll_free {roll_free}: {oe} rad");
        for (k, qk) in sol.q_rad.iter().enumerate() {
            assert!(*qk >= arm.chain().lower_rad[k] && *qk <= arm.chain().upper_rad[k]);
        }
        // A base that swayed by 3 mm: the warm re-solve puts the scanner back on target.
        let swayed = Isometry3::translation(0.003, -0.002, 0.001) * base();
        let q2 = arm
            .retarget(&swayed, &t, &sol.q_rad, &mut rng)
            .unwrap()
            .expect("warm re-solve converges");
        let (pe, oe) = arm.scanner_error(
            &(arm.world_from_root(&swayed) * arm.chain().forward(&q2)),
            &t,
        );
        assert!(pe < 5e-5 && oe < 5e-4, "after sway: {pe} m, {oe} rad");
    }
}

#[test]
fn scan_poses_on_the_edge_of_reach_do_not_hold_under_sway_and_retarget_does_its_best() {
    let m = model();
    let arm = right_arm(&m);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    // Interior: a bent arm keeps the target under 1.5 cm / 0.02 rad of sway.
    let inner = reachable_target(&arm, &base(), true);
    let (sol, holds) = arm
        .solve_holding(&base(), &inner, &[0.0; 7], None, 0.015, 0.02, &mut rng)
        .unwrap();
    assert!(holds);
    assert!(
        arm.holds_under_sway(&base(), &inner, &sol.q_rad, 0.015, 0.02, &mut rng)
            .unwrap()
    );
    // Edge: the elbow straight on its limit (0 rad), the hand as far out as it goes.
    let q_edge = [-0.6, -0.2, 0.1, 0.0, 0.2, 0.1, 0.0];
    let edge = ScanTarget {
        id: "edge".into(),
        world_from_tool: arm.world_from_tool(&base(), &q_edge),
        roll_free: true,
        dwell_s: 1.0,
    };
    assert!(
        !arm.holds_under_sway(&base(), &edge, &q_edge, 0.015, 0.0, &mut rng)
            .unwrap()
    );
    let (sol, holds) = arm
        .solve_holding(&base(), &edge, &q_edge, None, 0.015, 0.0, &mut rng)
        .unwrap();
    assert!(!holds, "the fallback is still returned");
    assert!(sol.position_error_m < 1e-4);
    // Three joints on their limits (shoulder roll, wrist pitch and yaw; a planned-path goal
    // beside the sedan's trunk): the base moves 1 cm forward, no solve converges any more,
    // and the best-effort re-solve still brings the scanner back within a millimetre with a
    // small change of the angles.
    let q_lim = [
        0.0,
        arm.chain().lower_rad[1],
        0.19,
        -1.6,
        0.19,
        arm.chain().upper_rad[5],
        arm.chain().lower_rad[6],
    ];
    let lim = ScanTarget {
        world_from_tool: arm.world_from_tool(&base(), &q_lim),
        ..edge.clone()
    };
    assert!(
        !arm.holds_under_sway(&base(), &lim, &q_lim, 0.01, 0.0, &mut rng)
            .unwrap()
    );
    let moved = base() * Isometry3::translation(0.01, 0.0, 0.0);
    let error_with = |q: &[f64]| {
        arm.scanner_error(
            &(arm.world_from_root(&moved) * arm.chain().forward(q)),
            &lim,
        )
    };
    let q = arm
        .retarget(&moved, &lim, &q_lim, &mut rng)
        .unwrap()
        .expect("a best-effort correction");
    let (before, after) = (error_with(&q_lim), error_with(&q));
    assert!(before.0 > 9e-3, "{before:?}");
    assert!(after.0 < 1e-3, "{after:?}");
    assert!(
        q.iter()
            .zip(&q_lim)
            .all(|(a, b)| (a - b).abs() <= RETARGET_MAX_CHANGE_RAD)
    );
    // A correction that would not help is not applied: the base lower by 1 cm.
    let lower = base() * Isometry3::translation(0.0, 0.0, -0.01);
    assert_eq!(arm.retarget(&lower, &lim, &q_lim, &mut rng).unwrap(), None);
    assert!(matches!(
        arm.holds_under_sway(&base(), &edge, &q_edge, -1.0, 0.0, &mut rng),
        Err(Error::Settings { .. })
    ));
}

#[test]
fn same_seed_same_solution_and_unreachable_names_the_target() {
    let m = model();
    let arm = right_arm(&m);
    let t = reachable_target(&arm, &base(), false);
    let plan = |seed| {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        arm.plan(&base(), &t, &[0.3; 7], None, &mut rng).unwrap()
    };
    assert_eq!(plan(3), plan(3));
    let far = ScanTarget {
        id: "far_away".into(),
        world_from_tool: Isometry3::translation(5.0, 2.0, 0.8),
        ..t.clone()
    };
    let e = arm
        .solve(
            &base(),
            &far,
            &[0.0; 7],
            None,
            &mut ChaCha8Rng::seed_from_u64(3),
        )
        .unwrap_err();
    assert!(
        matches!(&e, Error::Unreachable(u) if u.target == "far_away"),
        "{e}"
    );
    // A clearance that rejects everything turns a reachable target into a blocked one.
    struct Never;
    impl ArmClearance for Never {
        fn is_clear(&self, _: &Isometry3<f64>, _: &[f64]) -> bool {
            false
        }
    }
    let e = arm
        .plan(
            &base(),
            &t,
            &[0.0; 7],
            Some(&Never),
            &mut ChaCha8Rng::seed_from_u64(3),
        )
        .unwrap_err();
    assert!(matches!(e, Error::Unreachable(u) if u.blocked > 0));
}

#[test]
fn an_out_of_reach_target_has_no_motion_and_says_why_way_by_way() {
    use crate::arm_motion::{ScanMotionSettings, plan_scan_motion};
    use crate::error::PathAttemptFailure;
    struct Always;
    impl ArmClearance for Always {
        fn is_clear(&self, _: &Isometry3<f64>, _: &[f64]) -> bool {
            true
        }
    }
    let m = model();
    let arm = right_arm(&m);
    let far = ScanTarget {
        id: "far_away".into(),
        world_from_tool: Isometry3::translation(5.0, 2.0, 0.8),
        ..reachable_target(&arm, &base(), false)
    };
    let settings = ScanMotionSettings::default();
    let e = plan_scan_motion(
        &arm,
        &base(),
        &far,
        &[0.0; 7],
        &Always,
        None,
        &settings,
        &mut ChaCha8Rng::seed_from_u64(3),
    )
    .unwrap_err();
    let Error::NoMotion { target, reason } = &e else {
        panic!("{e}");
    };
    assert_eq!(target, "far_away");
    assert_eq!(reason.direct.target, "far_away");
    assert_eq!(
        reason.path_attempts,
        vec![PathAttemptFailure::NoClearGoal; settings.path_goal_attempts]
    );
    assert!(
        e.to_string().ends_with(
            "; no via pose gives a clear path either; path planner: no clear IK solution; no \
             clear IK solution; no clear IK solution"
        ),
        "{e}"
    );
}

#[test]
fn moves_keep_the_hardware_velocity_and_the_acceleration_limits() {
    let m = model();
    let settings = ArmReachSettings {
        min_move_s: 0.1,
        ..Default::default()
    };
    let arm = ArmReach::new(&m, "zarm_r7_end_effector", tool(), settings.clone()).unwrap();
    let a = [0.0; 7];
    let b = [1.5, -1.0, 0.5, -1.5, 0.0, 0.3, 0.2];
    let t = arm.move_duration_s(&a, &b);
    assert!(t > 0.1);
    let mut binding = false;
    for (k, &j) in arm.joints().iter().enumerate() {
        let hw = robot::actuators::hardware_limits(&m.joints[j].name).expect("an arm joint");
        let d = (b[k] - a[k]).abs();
        let rate = MIN_JERK_PEAK_RATE * d / t;
        let accel = robot::timing::MIN_JERK_PEAK_ACCEL * d / (t * t);
        let v_max = settings.velocity_fraction * hw.velocity_radps;
        assert!(rate <= v_max + 1e-9, "joint {k}: {rate} rad/s");
        assert!(
            accel <= settings.accel_radps2 + 1e-9,
            "joint {k}: {accel} rad/s^2"
        );
        binding |= (rate - v_max).abs() < 1e-9 || (accel - settings.accel_radps2).abs() < 1e-9;
    }
    assert!(binding, "the move is as fast as the limits allow");
    assert_eq!(arm.move_duration_s(&a, &a), 0.1);
}

#[test]
fn payload_feed_forward_matches_the_gravity_of_the_point_mass() {
    let m = model();
    let offset = Vector3::new(0.0, 0.0, -0.05);
    let heavy = with_payload(&m, "zarm_r7_end_effector", 1.0, offset).unwrap();
    assert!((heavy.total_mass_kg() - m.total_mass_kg() - 1.0).abs() < 1e-12);
    let arm = right_arm(&m);
    let mut q = robot::neutral(&m);
    q[2] = 0.78;
    let qa = [-0.6, -0.2, 0.1, -1.2, 0.2, 0.1, 0.0];
    for (k, &j) in arm.joints().iter().enumerate() {
        q[m.joints[j].idx_q] = qa[k];
    }
    let v = vec![0.0; m.nv];
    let sample = ArmSample {
        phase: ArmPhase::Hold,
        q_rad: qa.to_vec(),
        qd_radps: vec![0.0; 7],
        qdd_radps2: vec![0.0; 7],
    };
    let run = |model: Model| {
        let mut c = ArmCommander::new(model, arm.joints(), &ArmReachSettings::default()).unwrap();
        let mut cmds = vec![JointCommand::default(); m.n_joints()];
        c.write_commands(q.as_slice(), &v, &sample, &mut cmds)
            .unwrap();
        cmds
    };
    let (light, loaded) = (run(m.clone()), run(heavy));
    // Expected difference: J_p^T (m g) for the payload point, world-aligned.
    let mut d = Data::new(&m);
    robot::forward_kinematics(&m, &mut d, q.as_slice()).unwrap();
    let fid = m.frame_id("zarm_r7_end_effector").unwrap();
    let jac = robot::frame_jacobian(&m, &d, fid, robot::ReferenceFrame::LocalWorldAligned).unwrap();
    let r = d.world_from_frame[fid].rotation * offset;
    for &j in arm.joints() {
        let col = jac.column(m.joints[j].idx_v);
        let lin = Vector3::new(col[0], col[1], col[2]);
        let ang = Vector3::new(col[3], col[4], col[5]);
        let vp = lin + ang.cross(&r);
        let expect = vp.dot(&-m.gravity);
        let got = loaded[j].tau_ff_nm - light[j].tau_ff_nm;
        assert!((got - expect).abs() < 1e-6, "joint {j}: {got} vs {expect}");
        assert_eq!(
            loaded[j].q_ref_rad,
            sample.q_rad[arm.joints().iter().position(|&x| x == j).unwrap()]
        );
    }
    // Legs untouched.
    assert_eq!(loaded[0], JointCommand::default());
}
