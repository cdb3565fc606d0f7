//! IK on the Kuavo right arm: random reachable poses sampled by FK from joint values within limits.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use robot::{IkChain, IkSettings, IkTarget, OrientationTarget, kuavo_4pro};

#[test]
fn right_hand_ik_reaches_99_percent_of_random_reachable_poses() {
    let m = kuavo_4pro().unwrap();
    let chain = IkChain::new(&m, "base_link", "zarm_r7_end_effector").unwrap();
    assert_eq!(chain.len(), 7);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let settings = IkSettings::default();
    let n = 1000;
    let mut ok = 0;
    let mut worst_pos: f64 = 0.0;
    let mut worst_ori: f64 = 0.0;
    for _ in 0..n {
        let q_goal: Vec<f64> = (0..7)
            .map(|k| rng.gen_range(chain.lower_rad[k]..=chain.upper_rad[k]))
            .collect();
        let target = IkTarget::pose(&chain.forward(&q_goal));
        // Start from the arm hanging down, as a planner would.
        let q0 = vec![0.0; 7];
        let r = chain
            .solve(&target, &q0, None, &settings, &mut rng)
            .unwrap();
        let (pe, oe) = IkChain::pose_error(&chain.forward(&r.q), &target);
        assert!(
            (pe - r.position_error_m).abs() < 1e-12 && (oe - r.orientation_error_rad).abs() < 1e-12
        );
        for k in 0..7 {
            assert!(
                r.q[k] >= chain.lower_rad[k] - 1e-12 && r.q[k] <= chain.upper_rad[k] + 1e-12,
                "limits"
            );
        }
        if r.success {
            ok += 1;
            worst_pos = worst_pos.max(pe);
            worst_ori = worst_ori.max(oe);
        }
    }
    eprintln!("IK success {ok}/{n}, worst {worst_pos:.2e} m, {worst_ori:.2e} rad");
    assert!(ok as f64 >= 0.99 * n as f64, "success {ok}/{n}");
    assert!(
        worst_pos <= 1e-4 && worst_ori <= 1e-3,
        "worst {worst_pos} m, {worst_ori} rad"
    );
}

#[test]
fn locked_joints_keep_their_value_and_axis_targets_leave_roll_free() {
    let m = kuavo_4pro().unwrap();
    let chain = IkChain::new(&m, "base_link", "zarm_r7_end_effector").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let q_goal = [-0.6, -0.4, 0.2, -1.0, 0.3, 0.1, 0.2];
    let pose = chain.forward(&q_goal);
    let axis = robot::na::Vector3::z_axis();
    let target = IkTarget {
        position_in_root: pose.translation.vector,
        orientation: OrientationTarget::Axis {
            axis_in_tip: axis,
            direction_in_root: robot::na::Unit::new_normalize(pose.rotation * axis.into_inner()),
        },
    };
    let mut q0 = vec![0.0; 7];
    q0[2] = 0.2;
    let locked = [false, false, true, false, false, false, false];
    let r = chain
        .solve(
            &target,
            &q0,
            Some(&locked),
            &IkSettings::default(),
            &mut rng,
        )
        .unwrap();
    assert!(r.success, "{r:?}");
    assert_eq!(r.q[2], 0.2);
}

#[test]
fn chain_from_foot_to_hand_goes_up_and_down_the_tree() {
    let m = kuavo_4pro().unwrap();
    let chain = IkChain::new(&m, "l_sole", "zarm_r7_end_effector").unwrap();
    assert_eq!(chain.len(), 13);
    let mut d = robot::Data::new(&m);
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let q = robot::random_configuration(&m, &mut rng);
    robot::forward_kinematics(&m, &mut d, q.as_slice()).unwrap();
    let qc: Vec<f64> = chain.joints.iter().map(|&j| q[m.joints[j].idx_q]).collect();
    let expect = d.world_from_frame[m.frame_id("l_sole").unwrap()].inverse()
        * d.world_from_frame[m.frame_id("zarm_r7_end_effector").unwrap()];
    let got = chain.forward(&qc);
    assert!((got.translation.vector - expect.translation.vector).norm() < 1e-12);
    assert!(got.rotation.angle_to(&expect.rotation) < 1e-12);
}

#[test]
fn same_seed_same_solution() {
    let m = kuavo_4pro().unwrap();
    let chain = IkChain::new(&m, "base_link", "zarm_r7_end_effector").unwrap();
    let target = IkTarget::pose(&chain.forward(&[-1.0, -0.5, 0.4, -1.2, 0.5, 0.3, -0.2]));
    let solve = |seed| {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        chain
            .solve(&target, &[0.0; 7], None, &IkSettings::default(), &mut rng)
            .unwrap()
    };
    assert_eq!(solve(3), solve(3));
}
