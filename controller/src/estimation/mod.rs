//! State estimation: the robot's state from its sensors, as the controller would get it on the
//! hardware. [`StateEstimator::update`] takes one tick's [`Measurements`] and returns the
//! [`StateEstimate`] the controller reads.
//!
//! Three filters, one file each:
//! - [`joints`]: encoder angles as they come, joint rates as the low-passed difference of
//!   successive angles;
//! - `attitude`: the base orientation from the gyro, integrated, and corrected toward the
//!   tracker's orientation (a complementary filter with integral action on the gyro bias, Mahony
//!   et al. 2008);
//! - [`position`]: per world axis, a Kalman filter on position, velocity and accelerometer bias,
//!   driven by the accelerometer (rotated into the world, gravity removed) and corrected by the
//!   tracker's position.
//!
//! The tracker arrives at its own rate (100 Hz by default): a tick without a tracker sample only
//! predicts. [`SensorSettings`] says what the sensors deliver (noise, rates, resolution, latency)
//! and carries the estimator's tuning.

/// `(KEY, problem)` for each of an [`EstimatorSettings`]' values that is not a positive, finite
/// number, KEY being `$prefix` and the field's name: the one list of the estimator's checks, for
/// [`EstimatorSettings::validate`] and for the `[sensors]` table's ([`SensorSettings::validate`]).
macro_rules! estimator_problems {
    ($settings:expr, $prefix:literal) => {{
        let s: &$crate::estimation::EstimatorSettings = &$settings;
        [
            (
                concat!($prefix, "joint_rate_cutoff_hz"),
                s.joint_rate_cutoff_hz,
            ),
            (concat!($prefix, "attitude_kp_per_s"), s.attitude_kp_per_s),
            (concat!($prefix, "attitude_ki_per_s2"), s.attitude_ki_per_s2),
            (concat!($prefix, "accel_noise_mps2"), s.accel_noise_mps2),
            (
                concat!($prefix, "accel_bias_walk_mps2"),
                s.accel_bias_walk_mps2,
            ),
            (
                concat!($prefix, "tracker_position_noise_m"),
                s.tracker_position_noise_m,
            ),
        ]
        .into_iter()
        .filter(|(_, v)| !(v.is_finite() && *v > 0.0))
        .map(|(field, v): (&'static str, f64)| {
            let got = ::robot::number::compact(v);
            (field, format!("must be a positive number, got {got}"))
        })
    }};
}

pub(crate) mod attitude;
pub mod joints;
pub mod position;
mod sensors;

pub use sensors::{MIN_ENCODER_COUNTS_PER_TURN, SensorSettings};

use crate::types::StateEstimate;
use robot::math::{DVector, Isometry3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// One tick's sensor readings (what the robot's drivers deliver, in the sensors' own frames).
#[derive(Clone, Debug, PartialEq)]
pub struct Measurements {
    /// Time the readings were taken, s.
    pub t_s: f64,
    /// Encoder angle of every joint, model joint order, rad.
    pub joint_q_rad: Vec<f64>,
    /// Gyro: the base's angular velocity in the base frame, rad/s.
    pub gyro_radps: Vector3<f64>,
    /// Accelerometer: the base's specific force (acceleration minus gravity) in the base frame,
    /// m/s^2.
    pub accel_mps2: Vector3<f64>,
    /// Tracker: the base's pose in the world, when a sample arrived this tick.
    pub tracker: Option<Isometry3<f64>>,
}

/// Tuning of the filters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EstimatorSettings {
    /// Cut-off of the joint-rate low-pass, Hz. Default 80.
    pub joint_rate_cutoff_hz: f64,
    /// Proportional gain of the attitude correction toward the tracker, 1/s. Default 2.
    pub attitude_kp_per_s: f64,
    /// Integral gain of the gyro-bias estimate, 1/s^2. Default 1.
    pub attitude_ki_per_s2: f64,
    /// Accelerometer noise the position filter assumes (white, per sample), m/s^2. Default 0.05.
    pub accel_noise_mps2: f64,
    /// Random walk of the accelerometer bias the filter assumes, m/s^2 per sqrt(s). Default 0.01.
    pub accel_bias_walk_mps2: f64,
    /// Tracker position noise the filter assumes, m. Default 0.001.
    pub tracker_position_noise_m: f64,
}

impl Default for EstimatorSettings {
    fn default() -> Self {
        Self {
            joint_rate_cutoff_hz: 80.0,
            attitude_kp_per_s: 2.0,
            attitude_ki_per_s2: 1.0,
            accel_noise_mps2: 0.05,
            accel_bias_walk_mps2: 0.01,
            tracker_position_noise_m: 0.001,
        }
    }
}

impl EstimatorSettings {
    /// Checks that every value is a positive, finite number.
    ///
    /// Errors: [`crate::Error::Settings`] naming the first value that is not.
    pub fn validate(&self) -> crate::Result<()> {
        match estimator_problems!(self, "estimation.").next() {
            Some((field, problem)) => Err(crate::Error::Settings { field, problem }),
            None => Ok(()),
        }
    }
}

/// The estimator: the three filters and the estimate they make.
#[derive(Clone, Debug)]
pub struct StateEstimator {
    joints: joints::JointFilter,
    attitude: attitude::AttitudeFilter,
    position: position::PositionFilter,
    estimate: StateEstimate,
    last_t_s: f64,
}

impl StateEstimator {
    /// An estimator that starts from `initial` (the robot's known start: standing still where it
    /// was placed), ticking every `dt_s`.
    pub fn new(
        settings: &EstimatorSettings,
        initial: &StateEstimate,
        dt_s: f64,
    ) -> crate::Result<Self> {
        settings.validate()?;
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return Err(crate::Error::Settings {
                field: "estimation dt_s",
                problem: format!("must be a positive number, got {dt_s}"),
            });
        }
        let base = robot::kinematics::base_pose(initial.q.as_slice());
        let n_joints = initial.q.len().saturating_sub(7);
        let q_joints: Vec<f64> = initial.q.iter().skip(7).copied().collect();
        Ok(Self {
            joints: joints::JointFilter::new(&q_joints, settings.joint_rate_cutoff_hz, dt_s),
            attitude: attitude::AttitudeFilter::new(
                base.rotation,
                settings.attitude_kp_per_s,
                settings.attitude_ki_per_s2,
            ),
            position: position::PositionFilter::new(base.translation.vector, settings, dt_s),
            estimate: StateEstimate {
                t_s: initial.t_s,
                q: initial.q.clone(),
                v: DVector::zeros(6 + n_joints),
            },
            last_t_s: initial.t_s,
        })
    }

    /// The estimate after the last update.
    pub fn estimate(&self) -> &StateEstimate {
        &self.estimate
    }

    /// The gyro bias the attitude filter has estimated, rad/s (base frame).
    pub fn gyro_bias_radps(&self) -> Vector3<f64> {
        self.attitude.gyro_bias_radps()
    }

    /// Fuses one tick's readings and returns the new estimate.
    pub fn update(&mut self, m: &Measurements) -> crate::Result<&StateEstimate> {
        let n = self.joints.len();
        if m.joint_q_rad.len() != n {
            return Err(crate::Error::DimensionMismatch {
                what: "encoder readings",
                expected: n,
                got: m.joint_q_rad.len(),
            });
        }
        let dt = (m.t_s - self.last_t_s).max(0.0);
        self.last_t_s = m.t_s;
        self.joints.update(&m.joint_q_rad);
        let tracker_rotation = m.tracker.map(|p| p.rotation);
        let rotation = self
            .attitude
            .update(&m.gyro_radps, tracker_rotation.as_ref(), dt);
        let accel_world =
            rotation * m.accel_mps2 + Vector3::new(0.0, 0.0, -robot::math::GRAVITY_MPS2);
        let tracker_position = m.tracker.map(|p| p.translation.vector);
        self.position
            .update(&accel_world, tracker_position.as_ref(), dt);
        self.write_estimate(m.t_s, &rotation);
        Ok(&self.estimate)
    }

    fn write_estimate(&mut self, t_s: f64, rotation: &UnitQuaternion<f64>) {
        let est = &mut self.estimate;
        est.t_s = t_s;
        let pose = Isometry3::from_parts(self.position.position_m().into(), *rotation);
        robot::configuration::set_base_pose(est.q.as_mut_slice(), &pose);
        let v_base = rotation.inverse() * self.position.velocity_mps();
        let w_base = self.attitude.angular_velocity_radps();
        for i in 0..3 {
            est.v[i] = v_base[i];
            est.v[3 + i] = w_base[i];
        }
        for (k, (q, qd)) in self
            .joints
            .angles_rad()
            .iter()
            .zip(self.joints.rates_radps())
            .enumerate()
        {
            est.q[7 + k] = *q;
            est.v[6 + k] = *qd;
        }
    }
}

#[cfg(test)]
mod tests;
