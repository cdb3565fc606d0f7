//! Property: any configuration and velocity set in Rapier reads back unchanged (robot convention:
//! base quaternion x y z w, base velocities in the base frame), and the end effector matches the
//! model's forward kinematics.

use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sim::{SimSettings, SimWorld};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn state_round_trips_for_random_configurations(seed in any::<u64>()) {
        let m = robot::kuavo_4pro().unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut q = robot::random_configuration(&m, &mut rng);
        q[2] += 3.0;
        let v: Vec<f64> = (0..m.nv).map(|_| rng.gen_range(-2.0..2.0)).collect();
        let mut w = SimWorld::new(&m, &SimSettings::default()).unwrap();
        w.set_configuration(q.as_slice(), &v).unwrap();
        let s = w.state();
        // The quaternion may come back negated: compare rotations.
        let r0 = robot::kinematics::base_pose(q.as_slice());
        let r1 = s.world_from_base();
        prop_assert!(r0.rotation.angle_to(&r1.rotation) < 1e-9);
        prop_assert!((r0.translation.vector - r1.translation.vector).norm() < 1e-9);
        for i in 7..m.nq {
            prop_assert!((s.q[i] - q[i]).abs() < 1e-9, "q[{}]", i);
        }
        for (i, vi) in v.iter().enumerate() {
            prop_assert!((s.v[i] - vi).abs() < 1e-9, "v[{}] {} vs {}", i, s.v[i], vi);
        }
        let mut d = robot::Data::new(&m);
        robot::forward_kinematics(&m, &mut d, q.as_slice()).unwrap();
        let ee = d.world_from_frame[m.frame_id("zarm_r7_end_effector").unwrap()];
        prop_assert!((ee.translation.vector - s.world_from_end_effector.translation.vector).norm() < 1e-9);
    }
}
