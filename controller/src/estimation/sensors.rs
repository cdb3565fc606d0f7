//! The sensors' settings: what the simulated tracker, IMU and encoders deliver and how late.
//! Pure data (a scenario's `[sensors]` table deserialises into it); the sensor models that use it
//! live with the simulator.

use super::EstimatorSettings;
use robot::number::{Bounds, compact};
use serde::{Deserialize, Serialize};

/// The sensors' noise, rates, resolution and latency.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorSettings {
    /// Tracker sample rate, Hz. Default 100.
    pub tracker_rate_hz: f64,
    /// Tracker position noise per axis, m. Default 0.001.
    pub tracker_position_sigma_m: f64,
    /// Tracker orientation noise per axis, rad. Default 0.1 deg.
    pub tracker_angle_sigma_rad: f64,
    /// Gyro white noise per sample, rad/s. Default 0.003.
    pub gyro_noise_radps: f64,
    /// Sigma of the gyro's constant bias per axis, rad/s. Default 0.01.
    pub gyro_bias_sigma_radps: f64,
    /// Accelerometer white noise per sample, m/s^2. Default 0.05.
    pub accel_noise_mps2: f64,
    /// Sigma of the accelerometer's constant bias per axis, m/s^2. Default 0.05.
    pub accel_bias_sigma_mps2: f64,
    /// Encoder counts per joint turn. Default 16384 (14 bits).
    pub encoder_counts_per_turn: f64,
    /// Latency on measurements and on commands, s. Default 0.002.
    pub latency_s: f64,
    /// Factor on every noise and bias sigma. Default 1.
    pub noise_scale: f64,
    /// The estimator's tuning.
    pub estimator: EstimatorSettings,
}

impl Default for SensorSettings {
    fn default() -> Self {
        Self {
            tracker_rate_hz: 100.0,
            tracker_position_sigma_m: 0.001,
            tracker_angle_sigma_rad: 0.1f64.to_radians(),
            gyro_noise_radps: 0.003,
            gyro_bias_sigma_radps: 0.01,
            accel_noise_mps2: 0.05,
            accel_bias_sigma_mps2: 0.05,
            encoder_counts_per_turn: 16384.0,
            latency_s: 0.002,
            noise_scale: 1.0,
            estimator: EstimatorSettings::default(),
        }
    }
}

/// Fewest encoder counts per turn: one bit, the coarsest quantiser that still tells two angles
/// apart.
pub const MIN_ENCODER_COUNTS_PER_TURN: f64 = 2.0;

impl SensorSettings {
    /// Checks every value: all finite; the tracker rate positive; the encoder counts at least
    /// [`MIN_ENCODER_COUNTS_PER_TURN`]; each sigma and the noise scale non-negative (and at most
    /// a bound far beyond any real sensor, so that a typo in the exponent is caught); the latency
    /// in [0, 0.1] s; the estimator's gains positive. Returns `(key, problem)` for each value out
    /// of range, the key as the `[sensors]` table names it (`estimator.KEY` for the estimator's)
    /// and the problem naming the range; empty when all are fine.
    pub fn validate(&self) -> Vec<(&'static str, String)> {
        let mut out = Vec::new();
        if !(self.tracker_rate_hz.is_finite() && self.tracker_rate_hz > 0.0) {
            out.push((
                "tracker_rate_hz",
                format!(
                    "must be a positive, finite number of Hz, got {}",
                    compact(self.tracker_rate_hz)
                ),
            ));
        }
        let counts = self.encoder_counts_per_turn;
        if !(counts.is_finite() && counts >= MIN_ENCODER_COUNTS_PER_TURN) {
            out.push((
                "encoder_counts_per_turn",
                format!(
                    "must be a finite number of at least {} (one bit), got {}",
                    compact(MIN_ENCODER_COUNTS_PER_TURN),
                    compact(counts)
                ),
            ));
        }
        let ranges = [
            (
                "tracker_position_sigma_m",
                self.tracker_position_sigma_m,
                Bounds::closed(0.0, 1.0),
                "m",
            ),
            (
                "tracker_angle_sigma_rad",
                self.tracker_angle_sigma_rad,
                Bounds::closed(0.0, 1.0),
                "rad",
            ),
            (
                "gyro_noise_radps",
                self.gyro_noise_radps,
                Bounds::closed(0.0, 10.0),
                "rad/s",
            ),
            (
                "gyro_bias_sigma_radps",
                self.gyro_bias_sigma_radps,
                Bounds::closed(0.0, 10.0),
                "rad/s",
            ),
            (
                "accel_noise_mps2",
                self.accel_noise_mps2,
                Bounds::closed(0.0, 100.0),
                "m/s^2",
            ),
            (
                "accel_bias_sigma_mps2",
                self.accel_bias_sigma_mps2,
                Bounds::closed(0.0, 100.0),
                "m/s^2",
            ),
            ("latency_s", self.latency_s, Bounds::closed(0.0, 0.1), "s"),
            (
                "noise_scale",
                self.noise_scale,
                Bounds::closed(0.0, 100.0),
                "",
            ),
        ];
        out.extend(
            ranges
                .into_iter()
                .filter_map(|(key, v, range, unit)| range.check(v, unit).map(|m| (key, m))),
        );
        out.extend(estimator_problems!(self.estimator, "estimator."));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_pass_and_each_bad_value_is_named_with_its_range() {
        assert!(SensorSettings::default().validate().is_empty());
        let bad = SensorSettings {
            tracker_rate_hz: 0.0,
            gyro_noise_radps: -0.1,
            encoder_counts_per_turn: 1.0,
            latency_s: 0.2,
            noise_scale: f64::NAN,
            estimator: EstimatorSettings {
                attitude_kp_per_s: -1.0,
                ..EstimatorSettings::default()
            },
            ..SensorSettings::default()
        };
        let problems = bad.validate();
        let keys: Vec<&str> = problems.iter().map(|(k, _)| *k).collect();
        assert_eq!(
            keys,
            [
                "tracker_rate_hz",
                "encoder_counts_per_turn",
                "gyro_noise_radps",
                "latency_s",
                "noise_scale",
                "estimator.attitude_kp_per_s",
            ]
        );
        let message = |key: &str| &problems.iter().find(|(k, _)| *k == key).unwrap().1;
        assert_eq!(
            message("gyro_noise_radps"),
            "must be in [0, 10] rad/s, got -0.1"
        );
        assert_eq!(message("latency_s"), "must be in [0, 0.1] s, got 0.2");
        assert!(message("encoder_counts_per_turn").contains("at least 2"));
        // Zero noise and zero latency are exact, undelayed readings: allowed.
        let exact = SensorSettings {
            noise_scale: 0.0,
            latency_s: 0.0,
            encoder_counts_per_turn: 2.0,
            ..SensorSettings::default()
        };
        assert!(exact.validate().is_empty());
    }
}
