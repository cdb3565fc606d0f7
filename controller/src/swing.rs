//! Swing-foot trajectories: a cubic Hermite in the horizontal plane (zero velocity at lift-off and
//! at its end) that arrives over the foothold at [`HORIZONTAL_END`] of the swing, and a vertical
//! profile of two cubics through the apex, so the foot comes straight down over its foothold and
//! touches down with zero velocity. The foot yaw is interpolated with the horizontal cubic.
//!
//! Why the horizontal motion ends early: a foot that meets the ground a few milliseconds before its
//! planned touch-down (the stance leg sags, the ground is a little high) would otherwise still be
//! moving at ~0.4 m/s along the ground, and the impact saturated the friction cone.

use robot::math::Vector3;

/// One swing from `start` to `end`, parametrised by time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SwingTrajectory {
    /// Sole position at lift-off, world, m.
    pub start_m: Vector3<f64>,
    /// Sole position at touch-down, world, m.
    pub end_m: Vector3<f64>,
    /// Foot yaw at lift-off, rad.
    pub start_yaw_rad: f64,
    /// Foot yaw at touch-down, rad (unwrapped relative to the start).
    pub end_yaw_rad: f64,
    /// Apex height above the higher of the two ends, m.
    pub apex_height_m: f64,
    /// Swing duration, s.
    pub duration_s: f64,
}

/// Desired sole state on a swing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SwingSample {
    /// Position, world, m.
    pub position_m: Vector3<f64>,
    /// Velocity, world, m/s.
    pub velocity_mps: Vector3<f64>,
    /// Yaw, rad.
    pub yaw_rad: f64,
    /// Yaw rate, rad/s.
    pub yaw_rate_radps: f64,
    /// Acceleration, world, m/s^2 (the low level's inertial feed-forward).
    pub acceleration_mps2: Vector3<f64>,
    /// Yaw acceleration, rad/s^2.
    pub yaw_accel_radps2: f64,
}

/// Fraction of the swing by which the horizontal motion (and the yaw) is complete.
pub(crate) const HORIZONTAL_END: f64 = 0.8;

/// Cubic `h(s) = 3 s^2 - 2 s^3` from 0 to 1 with zero end slopes, and its derivative in `s`.
fn smoothstep(s: f64) -> (f64, f64) {
    let s = s.clamp(0.0, 1.0);
    (s * s * (3.0 - 2.0 * s), 6.0 * s * (1.0 - s))
}

/// Second derivative of [`smoothstep`] in `s` (zero outside [0, 1]).
fn smoothstep_dd(s: f64) -> f64 {
    if (0.0..=1.0).contains(&s) {
        6.0 - 12.0 * s
    } else {
        0.0
    }
}

impl SwingTrajectory {
    /// The sample at time `tau_s` since lift-off (clamped to the swing).
    pub fn sample(&self, tau_s: f64) -> SwingSample {
        let t = self.duration_s.max(1e-9);
        let s = (tau_s / t).clamp(0.0, 1.0);
        let (h, dh) = smoothstep(s / HORIZONTAL_END);
        let dh = if s < HORIZONTAL_END {
            dh / HORIZONTAL_END
        } else {
            0.0
        };
        let ddh = if s < HORIZONTAL_END {
            smoothstep_dd(s / HORIZONTAL_END) / (HORIZONTAL_END * HORIZONTAL_END)
        } else {
            0.0
        };
        let d = self.end_m - self.start_m;
        let mut p = self.start_m + d * h;
        let mut v = d * (dh / t);
        let mut a = d * (ddh / (t * t));
        // Vertical: start -> apex on the first half, apex -> end on the second, each a cubic with
        // zero end velocities.
        let apex = self.start_m.z.max(self.end_m.z) + self.apex_height_m;
        if s < 0.5 {
            let (g, dg) = smoothstep(2.0 * s);
            p.z = self.start_m.z + (apex - self.start_m.z) * g;
            v.z = (apex - self.start_m.z) * dg * 2.0 / t;
            a.z = (apex - self.start_m.z) * smoothstep_dd(2.0 * s) * 4.0 / (t * t);
        } else {
            let (g, dg) = smoothstep(2.0 * s - 1.0);
            p.z = apex + (self.end_m.z - apex) * g;
            v.z = (self.end_m.z - apex) * dg * 2.0 / t;
            a.z = (self.end_m.z - apex) * smoothstep_dd(2.0 * s - 1.0) * 4.0 / (t * t);
        }
        let dyaw = self.end_yaw_rad - self.start_yaw_rad;
        SwingSample {
            position_m: p,
            velocity_mps: v,
            yaw_rad: self.start_yaw_rad + dyaw * h,
            yaw_rate_radps: dyaw * dh / t,
            acceleration_mps2: a,
            yaw_accel_radps2: dyaw * ddh / (t * t),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn traj() -> SwingTrajectory {
        SwingTrajectory {
            start_m: Vector3::new(0.0, 0.1, 0.0),
            end_m: Vector3::new(0.2, 0.12, 0.0),
            start_yaw_rad: 0.0,
            end_yaw_rad: 0.3,
            apex_height_m: 0.06,
            duration_s: 0.35,
        }
    }

    #[test]
    fn endpoints_and_zero_end_velocities() {
        let tr = traj();
        let a = tr.sample(0.0);
        let b = tr.sample(0.35);
        assert!((a.position_m - tr.start_m).norm() < 1e-12);
        assert!((b.position_m - tr.end_m).norm() < 1e-12);
        assert!(a.velocity_mps.norm() < 1e-12 && b.velocity_mps.norm() < 1e-12);
        assert!((b.yaw_rad - 0.3).abs() < 1e-12 && b.yaw_rate_radps.abs() < 1e-12);
        let mid = tr.sample(0.175);
        assert!((mid.position_m.z - 0.06).abs() < 1e-12);
        assert!(mid.velocity_mps.z.abs() < 1e-9);
    }

    #[test]
    fn velocity_is_the_derivative_of_position() {
        let tr = traj();
        let h = 1e-6;
        for k in 1..34 {
            let t = k as f64 * 0.01;
            let fd = (tr.sample(t + h).position_m - tr.sample(t - h).position_m) / (2.0 * h);
            assert!((fd - tr.sample(t).velocity_mps).norm() < 1e-5, "t={t}");
            let fy = (tr.sample(t + h).yaw_rad - tr.sample(t - h).yaw_rad) / (2.0 * h);
            assert!((fy - tr.sample(t).yaw_rate_radps).abs() < 1e-5);
        }
    }

    #[test]
    fn acceleration_is_the_derivative_of_velocity() {
        let tr = traj();
        let h = 1e-6;
        for k in 1..34 {
            let t = k as f64 * 0.01 + 0.003;
            let fd = (tr.sample(t + h).velocity_mps - tr.sample(t - h).velocity_mps) / (2.0 * h);
            assert!(
                (fd - tr.sample(t).acceleration_mps2).norm() < 1e-4,
                "t={t}: {fd:?} vs {:?}",
                tr.sample(t).acceleration_mps2
            );
            let fy =
                (tr.sample(t + h).yaw_rate_radps - tr.sample(t - h).yaw_rate_radps) / (2.0 * h);
            assert!((fy - tr.sample(t).yaw_accel_radps2).abs() < 1e-4);
        }
    }

    #[test]
    fn never_below_the_ends() {
        let tr = traj();
        for k in 0..=100 {
            let z = tr.sample(k as f64 * 0.0035).position_m.z;
            assert!((-1e-12..=0.06 + 1e-12).contains(&z));
        }
    }
}
