//! The filters against synthetic sensors with known noise: the estimate's errors stay inside what
//! the noise model allows.

use super::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use robot::math::{Translation3, UnitQuaternion};
use robot::number::standard_normal;

fn noise3(rng: &mut ChaCha8Rng, sigma: f64) -> Vector3<f64> {
    Vector3::new(
        standard_normal(rng),
        standard_normal(rng),
        standard_normal(rng),
    ) * sigma
}

struct Run {
    position_rms_m: f64,
    velocity_rms_mps: f64,
    angle_rms_rad: f64,
    bias_error_radps: f64,
}

/// The base moves along x at `speed_mps` while turning at `yaw_rate_radps`, 20 s at 1 kHz, with
/// the sensor noise (tracker 1 mm / 0.1 deg at 100 Hz, gyro 0.003 rad/s white plus a
/// 0.01 rad/s bias, accelerometer 0.05 m/s^2 plus a 0.05 m/s^2 bias); errors over the last 10 s.
fn run(speed_mps: f64, yaw_rate_radps: f64, seed: u64) -> Run {
    let dt = 0.001;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let gyro_bias = Vector3::new(0.01, -0.008, 0.006);
    let accel_bias = Vector3::new(0.05, -0.03, 0.04);
    let pose_at = |t: f64| {
        Isometry3::from_parts(
            Translation3::new(speed_mps * t, 0.0, 0.78),
            UnitQuaternion::from_euler_angles(0.0, 0.0, yaw_rate_radps * t),
        )
    };
    let mut q0 = DVector::zeros(7 + 2);
    robot::configuration::set_base_pose(q0.as_mut_slice(), &pose_at(0.0));
    let initial = StateEstimate {
        t_s: 0.0,
        q: q0,
        v: DVector::zeros(8),
    };
    let mut est = StateEstimator::new(&EstimatorSettings::default(), &initial, dt).unwrap();
    let (mut pos2, mut vel2, mut ang2, mut n) = (0.0, 0.0, 0.0, 0usize);
    for k in 1..=20_000usize {
        let t = k as f64 * dt;
        let pose = pose_at(t);
        let tracker = k.is_multiple_of(10).then(|| {
            let dp = noise3(&mut rng, 0.001);
            let dr = UnitQuaternion::from_scaled_axis(noise3(&mut rng, 0.1f64.to_radians()));
            Isometry3::from_parts(
                Translation3::from(pose.translation.vector + dp),
                pose.rotation * dr,
            )
        });
        // Constant velocity: the specific force is gravity's reaction, in the base frame.
        let specific_world = Vector3::new(0.0, 0.0, robot::math::GRAVITY_MPS2);
        let m = Measurements {
            t_s: t,
            joint_q_rad: vec![0.1, -0.2],
            gyro_radps: Vector3::new(0.0, 0.0, yaw_rate_radps)
                + gyro_bias
                + noise3(&mut rng, 0.003),
            accel_mps2: pose.rotation.inverse() * specific_world
                + accel_bias
                + noise3(&mut rng, 0.05),
            tracker,
        };
        let e = est.update(&m).unwrap().clone();
        if t >= 10.0 {
            let p = robot::kinematics::base_pose(e.q.as_slice());
            pos2 += (p.translation.vector - pose.translation.vector).norm_squared();
            let v_world = p.rotation * Vector3::new(e.v[0], e.v[1], e.v[2]);
            vel2 += (v_world - Vector3::new(speed_mps, 0.0, 0.0)).norm_squared();
            ang2 += (p.rotation.inverse() * pose.rotation).angle().powi(2);
            n += 1;
        }
    }
    let nf = n as f64;
    Run {
        position_rms_m: (pos2 / nf).sqrt(),
        velocity_rms_mps: (vel2 / nf).sqrt(),
        angle_rms_rad: (ang2 / nf).sqrt(),
        bias_error_radps: (est.gyro_bias_radps() - gyro_bias).norm(),
    }
}

#[test]
fn errors_stay_inside_the_noise_model_standing_walking_and_turning() {
    for (speed, yaw_rate, seed) in [(0.0, 0.0, 1), (0.4, 0.0, 2), (0.2, 0.4, 3)] {
        let r = run(speed, yaw_rate, seed);
        let what = format!(
            "speed {speed} yaw rate {yaw_rate}: position {:.2} mm, velocity {:.4} m/s, angle {:.4} deg, gyro bias off by {:.4} rad/s",
            r.position_rms_m * 1e3,
            r.velocity_rms_mps,
            r.angle_rms_rad.to_degrees(),
            r.bias_error_radps
        );
        eprintln!("{what}");
        // The tracker's own noise is 1 mm per axis (1.7 mm in 3D) and 0.1 deg per axis: the
        // filter averages it (0.5-0.6 mm and 0.02-0.03 deg on these runs) and finds the gyro's
        // bias to within a fifth of its size.
        assert!(r.position_rms_m < 1.0e-3, "{what}");
        assert!(r.velocity_rms_mps < 0.01, "{what}");
        assert!(r.angle_rms_rad < 0.1f64.to_radians(), "{what}");
        assert!(r.bias_error_radps < 0.002, "{what}");
    }
}

#[test]
fn joint_rates_follow_a_ramp_and_bad_sizes_are_refused() {
    let dt = 0.001;
    let initial = StateEstimate {
        t_s: 0.0,
        q: {
            let mut q = DVector::zeros(9);
            q[6] = 1.0;
            q
        },
        v: DVector::zeros(8),
    };
    let mut est = StateEstimator::new(&EstimatorSettings::default(), &initial, dt).unwrap();
    let mut last = None;
    for k in 1..=200 {
        let t = k as f64 * dt;
        let m = Measurements {
            t_s: t,
            joint_q_rad: vec![2.0 * t, -t],
            gyro_radps: Vector3::zeros(),
            accel_mps2: Vector3::new(0.0, 0.0, robot::math::GRAVITY_MPS2),
            tracker: None,
        };
        last = Some(est.update(&m).unwrap().clone());
    }
    let e = last.unwrap();
    assert!((e.v[6] - 2.0).abs() < 1e-6 && (e.v[7] + 1.0).abs() < 1e-6);
    assert!((e.q[7] - 0.4).abs() < 1e-12);
    let bad = Measurements {
        t_s: 1.0,
        joint_q_rad: vec![0.0],
        gyro_radps: Vector3::zeros(),
        accel_mps2: Vector3::zeros(),
        tracker: None,
    };
    assert!(est.update(&bad).is_err());
    let bad_settings = EstimatorSettings {
        joint_rate_cutoff_hz: 0.0,
        ..Default::default()
    };
    assert!(StateEstimator::new(&bad_settings, &initial, dt).is_err());
}
