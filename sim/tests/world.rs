//! Integration tests of the simulator against the issue's acceptance figures.

use robot::JointCommand;
use robot::math::{Isometry3, Translation3, UnitQuaternion, Vector3};
use sim::stand::{HoldGains, Push, run_stand};
use sim::{NOMINAL_BASE_HEIGHT_M, SimSettings, SimWorld, standing_configuration};

/// Settings without gravity, their world for `m`, and the neutral configuration 3 m up, where
/// nothing touches the ground.
fn weightless(m: &robot::Model) -> (SimSettings, SimWorld, robot::math::DVector<f64>) {
    let settings = SimSettings {
        gravity_mps2: Vector3::zeros(),
        ..Default::default()
    };
    let w = SimWorld::new(m, &settings).unwrap();
    let mut q = robot::neutral(m);
    q[2] = 3.0;
    (settings, w, q)
}

fn kuavo() -> robot::Model {
    robot::kuavo_4pro().expect("shipped model loads")
}

#[test]
fn rapier_mass_equals_model_mass_and_payload_adds_its_own() {
    let m = kuavo();
    let mut w = SimWorld::new(&m, &SimSettings::default()).unwrap();
    assert!((m.total_mass_kg() - 50.0).abs() < 1e-9);
    assert!(
        (w.robot_mass_kg() - m.total_mass_kg()).abs() < 1e-9,
        "rapier {} model {}",
        w.robot_mass_kg(),
        m.total_mass_kg()
    );
    w.attach_payload("zarm_r7_end_effector", 1.0, Vector3::new(0.0, 0.0, -0.05))
        .unwrap();
    assert!(
        (w.robot_mass_kg() - 51.0).abs() < 1e-9,
        "{}",
        w.robot_mass_kg()
    );
    assert!(
        w.attach_payload("no_such_frame", 1.0, Vector3::zeros())
            .is_err()
    );
    assert!(
        w.attach_payload("zarm_r7_end_effector", -1.0, Vector3::zeros())
            .is_err()
    );
}

#[test]
fn configuration_and_velocity_round_trip_through_rapier() {
    let m = kuavo();
    let mut w = SimWorld::new(&m, &SimSettings::default()).unwrap();
    let mut q = standing_configuration(&m, NOMINAL_BASE_HEIGHT_M).unwrap();
    q[0] = 0.3;
    q[1] = -0.2;
    q[2] = 1.5;
    let rot = UnitQuaternion::from_euler_angles(0.1, -0.2, 0.7);
    robot::configuration::set_base_pose(
        q.as_mut_slice(),
        &Isometry3::from_parts(Translation3::new(0.3, -0.2, 1.5), rot),
    );
    let v: Vec<f64> = (0..m.nv).map(|i| 0.01 * (i as f64 - 10.0)).collect();
    w.set_configuration(q.as_slice(), &v).unwrap();
    let s = w.state();
    for i in 0..m.nq {
        assert!(
            (s.q[i] - q[i]).abs() < 1e-12,
            "q[{i}] {} vs {}",
            s.q[i],
            q[i]
        );
    }
    for (i, vi) in v.iter().enumerate() {
        assert!((s.v[i] - vi).abs() < 1e-12, "v[{i}] {} vs {vi}", s.v[i]);
    }
    // End effector matches the model's forward kinematics.
    let mut d = robot::Data::new(&m);
    robot::forward_kinematics(&m, &mut d, q.as_slice()).unwrap();
    let ee = d.world_from_frame[m.frame_id("zarm_r7_end_effector").unwrap()];
    let err = (ee.translation.vector - s.world_from_end_effector.translation.vector).norm();
    assert!(err < 1e-12, "ee error {err}");
    assert!(w.set_configuration(&q.as_slice()[1..], &v).is_err());
}

/// Regression: Rapier integrates the free root joint's translation with its centre-of-mass
/// velocity; with the root frame away from the base's CoM a spinning robot in zero gravity drifted
/// sideways (the CoM velocity turned with the body). The root rigid body now sits at the CoM.
#[test]
fn issue_root_frame_spinning_robot_in_zero_gravity_keeps_its_momentum() {
    let m = kuavo();
    let (settings, mut w, q) = weightless(&m);
    let mut v = vec![0.0; m.nv];
    v[3] = 0.5;
    v[4] = 1.0;
    w.set_configuration(q.as_slice(), &v).unwrap();
    let cmds = vec![JointCommand::default(); m.n_joints()];
    let c0 = w.robot_center_of_mass();
    w.step(&cmds).unwrap();
    let vel0 = (w.robot_center_of_mass() - c0) / settings.dt_s;
    let mut prev = w.robot_center_of_mass();
    let mut vel = vel0;
    for _ in 0..999 {
        w.step(&cmds).unwrap();
        let c = w.robot_center_of_mass();
        vel = (c - prev) / settings.dt_s;
        prev = c;
    }
    // Free joints swing (no motors): the residual is integration error, ~3e-5 m/s; the old root
    // frame gave ~0.1 m/s.
    assert!(
        (vel - vel0).norm() < 1e-3,
        "CoM velocity changed from {vel0} to {vel}"
    );
}

#[test]
fn feed_forward_torque_turns_the_joint_and_is_clamped_to_the_limit() {
    let m = kuavo();
    let (_, mut w, q) = weightless(&m);
    w.set_configuration(q.as_slice(), &vec![0.0; m.nv]).unwrap();
    let elbow = m.joint_id("zarm_r4_joint").unwrap();
    let mut cmds = vec![JointCommand::default(); m.n_joints()];
    cmds[elbow].tau_ff_nm = -1e6;
    let s = w.step(&cmds).unwrap().clone();
    assert_eq!(s.tau_applied_nm[elbow], -m.joints[elbow].effort_nm);
    assert!(s.v[m.joints[elbow].idx_v] < 0.0);
    // A PD command alone: the reported torque is the PD law at the end-of-step state.
    let mut cmds = vec![JointCommand::default(); m.n_joints()];
    cmds[elbow] = JointCommand {
        q_ref_rad: -0.5,
        kp_nm_per_rad: 20.0,
        kd_nm_s_per_rad: 1.0,
        ..Default::default()
    };
    let s = w.step(&cmds).unwrap().clone();
    let (qe, ve) = (s.q[m.joints[elbow].idx_q], s.v[m.joints[elbow].idx_v]);
    let expect = 20.0 * (-0.5 - qe) + 1.0 * (0.0 - ve);
    assert!((s.tau_applied_nm[elbow] - expect).abs() < 1e-9);
    // NaN commands and wrong sizes are errors, not panics.
    cmds[0].tau_ff_nm = f64::NAN;
    assert!(w.step(&cmds).is_err());
    assert!(w.step(&cmds[1..]).is_err());
}

#[test]
fn standing_10_s_meets_the_issue_thresholds() {
    let m = kuavo();
    let mut w = SimWorld::new(&m, &SimSettings::default()).unwrap();
    let q = standing_configuration(&m, NOMINAL_BASE_HEIGHT_M).unwrap();
    let r = run_stand(&mut w, &q, &HoldGains::default(), 10.0, None).unwrap();
    eprintln!(
        "stand 10 s: drift {:.3} mm, slip {:.3} mm, sole tilt {:.3} deg, fz/mg {:.5}, pd/ff {:.4} (final {:.4}), rtf {:.2}",
        r.base_height_drift_m * 1e3,
        r.foot_slip_m * 1e3,
        r.sole_tilt_deg,
        r.vertical_force_ratio,
        r.pd_to_ff_ratio,
        r.pd_to_ff_ratio_final,
        r.real_time_factor
    );
    assert!(!r.fell);
    assert!(
        r.base_height_drift_m < 0.005,
        "drift {}",
        r.base_height_drift_m
    );
    assert!(r.foot_slip_m < 0.001, "slip {}", r.foot_slip_m);
    assert!(r.sole_tilt_deg < 0.5, "tilt {}", r.sole_tilt_deg);
    assert!(
        (r.vertical_force_ratio - 1.0).abs() < 0.005,
        "fz/mg {}",
        r.vertical_force_ratio
    );
    // Static feed-forward from RNEA + the stance split: the PD terms stay small.
    assert!(r.pd_to_ff_ratio < 0.05, "pd/ff {}", r.pd_to_ff_ratio);
    // Sensors: both feet loaded, CoP inside each sole rectangle (0.244 x 0.100 m).
    for f in &r.final_state.feet {
        assert!(f.in_contact);
        let cop = f.cop_in_world.expect("cop");
        let local = f.world_from_sole.inverse() * robot::math::Point3::from(cop);
        assert!(local.x.abs() < 0.122 && local.y.abs() < 0.05, "cop {local}");
        assert!(local.z.abs() < 0.002, "cop off the sole plane: {local}");
    }
}

#[test]
fn two_runs_with_the_same_inputs_are_bit_identical() {
    let m = kuavo();
    let run = || {
        let mut w = SimWorld::new(&m, &SimSettings::default()).unwrap();
        let q = standing_configuration(&m, NOMINAL_BASE_HEIGHT_M).unwrap();
        let push = Push {
            start_s: 0.1,
            duration_s: 0.05,
            force_in_world_n: Vector3::new(10.0, 20.0, 0.0),
        };
        run_stand(&mut w, &q, &HoldGains::default(), 0.4, Some(push))
            .unwrap()
            .final_state
    };
    let (a, b) = (run(), run());
    let bits = |s: &sim::SimState| {
        let mut v: Vec<u64> = s.q.iter().chain(s.v.iter()).map(|x| x.to_bits()).collect();
        for f in &s.feet {
            v.extend(f.wrench_in_world.iter().map(|x| x.to_bits()));
        }
        v.extend(s.tau_applied_nm.iter().map(|x| x.to_bits()));
        v
    };
    assert_eq!(bits(&a), bits(&b));
    assert!(a.v.iter().any(|&x| x != 0.0), "the robot did move");
}

#[test]
fn a_50_n_lateral_push_for_0_1_s_does_not_make_it_fall() {
    let m = kuavo();
    let mut w = SimWorld::new(&m, &SimSettings::default()).unwrap();
    let q = standing_configuration(&m, NOMINAL_BASE_HEIGHT_M).unwrap();
    let push = Push {
        start_s: 0.5,
        duration_s: 0.1,
        force_in_world_n: Vector3::new(0.0, 50.0, 0.0),
    };
    let r = run_stand(&mut w, &q, &HoldGains::default(), 3.0, Some(push)).unwrap();
    eprintln!(
        "push: base tilt {:.3} deg, slip {:.3} mm, drift {:.3} mm",
        r.base_tilt_deg,
        r.foot_slip_m * 1e3,
        r.base_height_drift_m * 1e3
    );
    assert!(!r.fell);
    // It reacted to the push, and both feet are down again at the end.
    assert!(r.base_tilt_deg > 0.05, "tilt {}", r.base_tilt_deg);
    assert!(r.final_state.feet.iter().all(|f| f.in_contact));
}

#[test]
fn robot_vehicle_contact_is_reported_and_a_far_vehicle_is_not() {
    let m = kuavo();
    let q = standing_configuration(&m, NOMINAL_BASE_HEIGHT_M).unwrap();
    let mut d = robot::Data::new(&m);
    robot::forward_kinematics(&m, &mut d, q.as_slice()).unwrap();
    let hand = d.world_from_frame[m.frame_id("zarm_r7_end_effector").unwrap()];
    let boxed = |at: Vector3<f64>| robot::PlacedShape {
        pose: Isometry3::translation(at.x, at.y, at.z),
        geometry: robot::Geometry::Box {
            half_extents: Vector3::new(0.05, 0.05, 0.05),
        },
    };
    let stand = sim::static_standing_torques(&m, q.as_slice()).unwrap();
    let cmds = sim::stand::hold_commands(&m, q.as_slice(), &stand, &HoldGains::default());
    for (at, expect) in [
        (hand.translation.vector, true),
        (Vector3::new(3.0, 0.0, 0.5), false),
    ] {
        let mut w = SimWorld::new(&m, &SimSettings::default()).unwrap();
        w.attach_payload("zarm_r7_end_effector", 1.0, Vector3::zeros())
            .unwrap();
        w.add_vehicle(&[boxed(at)]).unwrap();
        w.set_configuration(q.as_slice(), &vec![0.0; m.nv]).unwrap();
        let s = w.step(&cmds).unwrap();
        assert_eq!(
            !s.vehicle_contacts.is_empty(),
            expect,
            "{:?}",
            s.vehicle_contacts
        );
        if expect {
            let c = &s.vehicle_contacts[0];
            assert_eq!(c.vehicle_shape, 0);
            assert!(c.body_name.starts_with("zarm_r"), "{}", c.body_name);
        }
    }
}

#[test]
fn friction_forces_balance_a_steady_push() {
    let m = kuavo();
    let mut w = SimWorld::new(&m, &SimSettings::default()).unwrap();
    let q = standing_configuration(&m, NOMINAL_BASE_HEIGHT_M).unwrap();
    let force = Vector3::new(15.0, -10.0, 0.0);
    let push = Push {
        start_s: 0.0,
        duration_s: 10.0,
        force_in_world_n: force,
    };
    let r = run_stand(&mut w, &q, &HoldGains::default(), 3.0, Some(push)).unwrap();
    assert!(!r.fell);
    let total: Vector3<f64> = r.final_state.feet.iter().map(|f| f.force_in_world()).sum();
    let mg = m.total_mass_kg() * robot::math::GRAVITY_MPS2;
    eprintln!("steady push: ground force {total}");
    assert!((total.x + force.x).abs() < 1.0, "fx {}", total.x);
    assert!((total.y + force.y).abs() < 1.0, "fy {}", total.y);
    assert!((total.z - mg).abs() < 0.01 * mg, "fz {}", total.z);
}

#[test]
fn crossed_lower_legs_touch_and_standing_legs_do_not() {
    let m = kuavo();
    let settings = SimSettings {
        gravity_mps2: Vector3::zeros(),
        ..Default::default()
    };
    let mut w = SimWorld::new(&m, &settings).unwrap();
    let mut q = standing_configuration(&m, NOMINAL_BASE_HEIGHT_M).unwrap();
    w.set_configuration(q.as_slice(), &vec![0.0; m.nv]).unwrap();
    let cmds = vec![JointCommand::default(); m.n_joints()];
    w.step(&cmds).unwrap();
    assert!(!w.shanks_in_contact());
    q[2] = 2.0;
    q[m.joints[m.joint_id("leg_l1_joint").unwrap()].idx_q] = -0.3;
    q[m.joints[m.joint_id("leg_r1_joint").unwrap()].idx_q] = 0.3;
    w.set_configuration(q.as_slice(), &vec![0.0; m.nv]).unwrap();
    // The broad phase picks up a pair created by a teleport one step late.
    w.step(&cmds).unwrap();
    let s = w.step(&cmds).unwrap();
    assert!(s.shanks_in_contact);
    assert!(w.shanks_in_contact());
}

/// The hardware profile's drives: an ankle's pitch and roll share two motors (|pitch| + |roll| <=
/// 54 N m), a wrist has its 14.1 N m peak, and a joint past its velocity limit gets no torque that
/// would speed it further, while a braking torque still acts.
#[test]
fn hardware_drives_couple_the_ankle_and_cut_torque_past_the_velocity_limit() {
    let m = kuavo();
    let settings = SimSettings {
        gravity_mps2: Vector3::zeros(),
        actuators: robot::actuators::ActuatorProfile::Hardware,
        ..Default::default()
    };
    let mut w = SimWorld::new(&m, &settings).unwrap();
    let mut q = robot::neutral(&m);
    q[2] = 3.0;
    w.set_configuration(q.as_slice(), &vec![0.0; m.nv]).unwrap();
    let pitch = m.joint_id("leg_l5_joint").unwrap();
    let roll = m.joint_id("leg_l6_joint").unwrap();
    let wrist = m.joint_id("zarm_r5_joint").unwrap();
    let mut cmds = vec![JointCommand::default(); m.n_joints()];
    cmds[pitch].tau_ff_nm = 40.0;
    cmds[roll].tau_ff_nm = -40.0;
    cmds[wrist].tau_ff_nm = 100.0;
    let s = w.step(&cmds).unwrap().clone();
    assert!((s.tau_applied_nm[pitch] - 27.0).abs() < 1e-12);
    assert!((s.tau_applied_nm[roll] + 27.0).abs() < 1e-12);
    assert_eq!(s.tau_applied_nm[wrist], 14.1);
    // The same wrist moving at 11 rad/s, past its 10 rad/s limit.
    let mut v = vec![0.0; m.nv];
    v[m.joints[wrist].idx_v] = 11.0;
    w.set_configuration(q.as_slice(), &v).unwrap();
    let mut cmds = vec![JointCommand::default(); m.n_joints()];
    cmds[wrist].tau_ff_nm = 5.0;
    let s = w.step(&cmds).unwrap().clone();
    assert_eq!(s.tau_applied_nm[wrist], 0.0, "no torque with the motion");
    w.set_configuration(q.as_slice(), &v).unwrap();
    cmds[wrist].tau_ff_nm = -5.0;
    let s = w.step(&cmds).unwrap().clone();
    assert_eq!(s.tau_applied_nm[wrist], -5.0, "braking torque acts");
    // The URDF profile lets the same joint be driven at 11 rad/s (its limit is 21.7 rad/s).
    let mut w = SimWorld::new(
        &m,
        &SimSettings {
            gravity_mps2: Vector3::zeros(),
            ..Default::default()
        },
    )
    .unwrap();
    w.set_configuration(q.as_slice(), &v).unwrap();
    cmds[wrist].tau_ff_nm = 5.0;
    let s = w.step(&cmds).unwrap().clone();
    assert_eq!(s.tau_applied_nm[wrist], 5.0);
}
