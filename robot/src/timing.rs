//! Durations of point-to-point joint moves along a minimum-jerk profile under joint velocity and
//! acceleration limits. The controller times its arm moves with [`min_jerk_duration_s`] and the
//! planner predicts a stance's time with the same function, so plan and execution agree.
//!
//! A minimum-jerk move of `delta` in `T` seconds, `q(t) = q0 + delta s(t / T)` with
//! `s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5`, peaks in rate at `tau = 1/2` with
//! [`MIN_JERK_PEAK_RATE`]` |delta| / T` and in acceleration at `tau = 1/2 -+ sqrt(3)/6` with
//! [`MIN_JERK_PEAK_ACCEL`]` |delta| / T^2`.

/// Peak of `ds/dtau` of the minimum-jerk profile (at `tau = 1/2`).
pub const MIN_JERK_PEAK_RATE: f64 = 1.875;
/// Peak of `|d^2 s / dtau^2|` of the minimum-jerk profile, `10 / sqrt(3)`.
pub const MIN_JERK_PEAK_ACCEL: f64 = 5.773_502_691_896_258;

/// Share of each joint's hardware velocity limit an arm move uses by default.
pub const DEFAULT_VELOCITY_FRACTION: f64 = 0.8;
/// Default joint acceleration limit of an arm move, rad/s^2.
pub const DEFAULT_ACCEL_RADPS2: f64 = 16.0;
/// Default shortest arm move, s.
pub const DEFAULT_MIN_MOVE_S: f64 = 0.5;

/// How fast arm moves are, relative to the hardware: what the controller's moves keep and the
/// planner's stance times assume.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmMoveSettings {
    /// Share of each joint's hardware velocity limit a move uses.
    pub velocity_fraction: f64,
    /// Largest joint acceleration of a move, rad/s^2.
    pub accel_radps2: f64,
    /// Shortest move, s.
    pub min_move_s: f64,
}

impl Default for ArmMoveSettings {
    fn default() -> Self {
        Self {
            velocity_fraction: DEFAULT_VELOCITY_FRACTION,
            accel_radps2: DEFAULT_ACCEL_RADPS2,
            min_move_s: DEFAULT_MIN_MOVE_S,
        }
    }
}

/// Per-joint limits of a time-scaled move.
#[derive(Clone, Debug, PartialEq)]
pub struct MoveLimits {
    /// Largest joint rate of a move, one per joint, rad/s.
    pub velocity_radps: Vec<f64>,
    /// Largest joint acceleration of a move, one per joint, rad/s^2.
    pub accel_radps2: Vec<f64>,
    /// Shortest move, s (a move of nothing still takes this long).
    pub min_duration_s: f64,
}

impl MoveLimits {
    /// Limits of a move of the model joints `joints`: `velocity_fraction` of each joint's
    /// hardware velocity limit ([`crate::actuators`]; the URDF's limit for a joint the table does
    /// not have), `accel_radps2` on every joint, and `min_duration_s`.
    pub fn hardware(
        model: &crate::Model,
        joints: &[usize],
        velocity_fraction: f64,
        accel_radps2: f64,
        min_duration_s: f64,
    ) -> Self {
        let velocity_radps = joints
            .iter()
            .map(|&j| {
                let joint = &model.joints[j];
                let v = crate::actuators::hardware_limits(&joint.name)
                    .map_or(joint.velocity_radps, |a| a.velocity_radps);
                velocity_fraction * v
            })
            .collect();
        Self {
            velocity_radps,
            accel_radps2: vec![accel_radps2; joints.len()],
            min_duration_s,
        }
    }
}

/// The shortest duration of a minimum-jerk move from `from_rad` to `to_rad` that keeps every
/// joint within its rate and acceleration limits, and at least `limits.min_duration_s`:
/// `T = max_j max(1.875 |delta_j| / v_j, sqrt(5.7735 |delta_j| / a_j))`. Joints past the end of
/// either limit list are not limited; non-positive limits are ignored.
pub fn min_jerk_duration_s(from_rad: &[f64], to_rad: &[f64], limits: &MoveLimits) -> f64 {
    let mut t = limits.min_duration_s.max(0.0);
    for (k, (a, b)) in from_rad.iter().zip(to_rad).enumerate() {
        let delta = (b - a).abs();
        if let Some(&v) = limits.velocity_radps.get(k)
            && v > 0.0
        {
            t = t.max(MIN_JERK_PEAK_RATE * delta / v);
        }
        if let Some(&acc) = limits.accel_radps2.get(k)
            && acc > 0.0
        {
            t = t.max((MIN_JERK_PEAK_ACCEL * delta / acc).sqrt());
        }
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `s(tau)` and its first two derivatives.
    fn min_jerk(tau: f64) -> (f64, f64, f64) {
        let t2 = tau * tau;
        (
            t2 * tau * (10.0 - 15.0 * tau + 6.0 * t2),
            30.0 * t2 * (1.0 - 2.0 * tau + t2),
            60.0 * tau * (1.0 - 3.0 * tau + 2.0 * t2),
        )
    }

    #[test]
    fn the_peak_constants_are_the_profiles_maxima() {
        let n = 200_000;
        let (mut rate, mut accel) = (0.0f64, 0.0f64);
        for k in 0..=n {
            let (_, d, dd) = min_jerk(k as f64 / n as f64);
            rate = rate.max(d);
            accel = accel.max(dd.abs());
        }
        assert!((rate - MIN_JERK_PEAK_RATE).abs() < 1e-9);
        assert!((accel - MIN_JERK_PEAK_ACCEL).abs() < 1e-6);
    }

    #[test]
    fn the_duration_puts_the_binding_joint_on_its_limit_and_no_joint_past_it() {
        let limits = MoveLimits {
            velocity_radps: vec![2.0, 1.0, 4.0],
            accel_radps2: vec![10.0, 10.0, 1.0],
            min_duration_s: 0.2,
        };
        let from = [0.0, 0.5, -1.0];
        let to = [1.0, -0.5, -0.9];
        let t = min_jerk_duration_s(&from, &to, &limits);
        let mut binding = false;
        for k in 0..3 {
            let d = (to[k] - from[k]).abs();
            let peak_rate = MIN_JERK_PEAK_RATE * d / t;
            let peak_accel = MIN_JERK_PEAK_ACCEL * d / (t * t);
            assert!(peak_rate <= limits.velocity_radps[k] + 1e-12);
            assert!(peak_accel <= limits.accel_radps2[k] + 1e-12);
            binding |= (peak_rate - limits.velocity_radps[k]).abs() < 1e-9
                || (peak_accel - limits.accel_radps2[k]).abs() < 1e-9;
        }
        assert!(binding, "one joint must be on a limit at T = {t}");
        // No motion: the shortest move.
        assert_eq!(min_jerk_duration_s(&from, &from, &limits), 0.2);
    }
}
