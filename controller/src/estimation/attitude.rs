//! The base orientation: the gyro integrated, corrected toward the tracker.
//!
//! A complementary filter with integral action on the gyro's bias (Mahony, Hamel and Pflimlin,
//! "Nonlinear complementary filters on the special orthogonal group", 2008). With `R` the
//! estimate, `R_t` a tracker sample and `e` the rotation vector of `R^T R_t` (the error in the base
//! frame):
//!
//! ```text
//! b     <- b - k_i e dt                    (on a tracker sample)
//! omega  = gyro - b + k_p e                (k_p e only on a tracker sample, scaled by its period)
//! R     <- R exp(omega dt)
//! ```
//!
//! The reported angular velocity is `gyro - b` (without the correction term, which is not motion).

use robot::math::{UnitQuaternion, Vector3};

/// The attitude filter.
#[derive(Clone, Debug)]
pub(crate) struct AttitudeFilter {
    rotation: UnitQuaternion<f64>,
    bias_radps: Vector3<f64>,
    angular_velocity_radps: Vector3<f64>,
    kp_per_s: f64,
    ki_per_s2: f64,
    since_tracker_s: f64,
}

impl AttitudeFilter {
    /// Starts at `rotation` with no bias.
    pub fn new(rotation: UnitQuaternion<f64>, kp_per_s: f64, ki_per_s2: f64) -> Self {
        Self {
            rotation,
            bias_radps: Vector3::zeros(),
            angular_velocity_radps: Vector3::zeros(),
            kp_per_s,
            ki_per_s2,
            since_tracker_s: 0.0,
        }
    }

    /// One tick: the gyro reading (base frame), the tracker's orientation if a sample came, and
    /// the tick's length. Returns the new orientation.
    pub fn update(
        &mut self,
        gyro_radps: &Vector3<f64>,
        tracker: Option<&UnitQuaternion<f64>>,
        dt_s: f64,
    ) -> UnitQuaternion<f64> {
        self.since_tracker_s += dt_s;
        let mut correction = Vector3::zeros();
        if let Some(r_t) = tracker {
            let e = (self.rotation.inverse() * r_t).scaled_axis();
            // The correction is spread over the tracker's period: the same gain at any rate.
            let period = self.since_tracker_s.max(dt_s);
            self.bias_radps -= self.ki_per_s2 * e * period;
            correction = self.kp_per_s * e * period / dt_s.max(f64::MIN_POSITIVE);
            self.since_tracker_s = 0.0;
        }
        self.angular_velocity_radps = gyro_radps - self.bias_radps;
        let omega = self.angular_velocity_radps + correction;
        self.rotation *= UnitQuaternion::from_scaled_axis(omega * dt_s);
        self.rotation
    }

    /// The angular velocity the gyro measures less the estimated bias, base frame, rad/s.
    pub(crate) fn angular_velocity_radps(&self) -> Vector3<f64> {
        self.angular_velocity_radps
    }

    /// The estimated gyro bias, base frame, rad/s.
    pub fn gyro_bias_radps(&self) -> Vector3<f64> {
        self.bias_radps
    }
}
