//! The controller's inputs and small shared types. The output is `robot::JointCommand`, one per
//! actuated joint in model order.

use robot::math::{DVector, Vector3};

/// What the controller knows of the robot at one control tick. In simulation the trial loop fills
/// it from the simulator's true state (no estimator).
#[derive(Clone, Debug, PartialEq)]
pub struct StateEstimate {
    /// Time, s.
    pub t_s: f64,
    /// Configuration, `nq` entries (robot crate convention: base xyz, quaternion xyzw, joints).
    pub q: DVector<f64>,
    /// Velocity, `nv` entries (base linear and angular velocity in the base frame, joint rates).
    pub v: DVector<f64>,
}

impl StateEstimate {
    /// Checks sizes against the model and that every entry is finite.
    pub fn check(&self, nq: usize, nv: usize) -> crate::Result<()> {
        if self.q.len() != nq {
            return Err(crate::Error::DimensionMismatch {
                what: "state estimate q",
                expected: nq,
                got: self.q.len(),
            });
        }
        if self.v.len() != nv {
            return Err(crate::Error::DimensionMismatch {
                what: "state estimate v",
                expected: nv,
                got: self.v.len(),
            });
        }
        if !self.q.iter().all(|x| x.is_finite()) {
            return Err(crate::Error::NonFiniteState("q"));
        }
        if !self.v.iter().all(|x| x.is_finite()) {
            return Err(crate::Error::NonFiniteState("v"));
        }
        if !self.t_s.is_finite() {
            return Err(crate::Error::NonFiniteState("t_s"));
        }
        Ok(())
    }
}

/// One of the two feet.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Foot {
    /// Left foot (joints leg_l1..6).
    Left,
    /// Right foot (joints leg_r1..6).
    Right,
}

impl Foot {
    /// Both feet, left first (the order of every per-foot array).
    pub const BOTH: [Foot; 2] = [Foot::Left, Foot::Right];

    /// Index into per-foot arrays: left 0, right 1.
    pub fn index(self) -> usize {
        match self {
            Foot::Left => 0,
            Foot::Right => 1,
        }
    }

    /// The other foot.
    pub fn other(self) -> Foot {
        match self {
            Foot::Left => Foot::Right,
            Foot::Right => Foot::Left,
        }
    }

    /// +1 for the left foot, -1 for the right (the sign of its lateral offset).
    pub(crate) fn side_sign(self) -> f64 {
        match self {
            Foot::Left => 1.0,
            Foot::Right => -1.0,
        }
    }
}

/// A planar base velocity command in the base (heading) frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VelocityCommand {
    /// Forward velocity, m/s.
    pub vx_mps: f64,
    /// Lateral velocity (left positive), m/s.
    pub vy_mps: f64,
    /// Yaw rate, rad/s.
    pub yaw_rate_radps: f64,
}

impl VelocityCommand {
    /// Whether every component is zero (the stance gait).
    pub fn is_zero(&self) -> bool {
        self.vx_mps == 0.0 && self.vy_mps == 0.0 && self.yaw_rate_radps == 0.0
    }

    /// Linear part rotated into the world by heading `yaw_rad`, z = 0.
    pub(crate) fn linear_in_world(&self, yaw_rad: f64) -> Vector3<f64> {
        let (s, c) = yaw_rad.sin_cos();
        Vector3::new(
            c * self.vx_mps - s * self.vy_mps,
            s * self.vx_mps + c * self.vy_mps,
            0.0,
        )
    }
}

/// Wraps an angle to (-pi, pi].
pub fn wrap_angle_rad(a: f64) -> f64 {
    let mut x = a % std::f64::consts::TAU;
    if x > std::f64::consts::PI {
        x -= std::f64::consts::TAU;
    } else if x <= -std::f64::consts::PI {
        x += std::f64::consts::TAU;
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_angle_stays_in_range() {
        for k in -20..20 {
            let a = k as f64 * 0.7;
            let w = wrap_angle_rad(a);
            assert!(w > -std::f64::consts::PI - 1e-12 && w <= std::f64::consts::PI + 1e-12);
            assert!(
                ((a - w) / std::f64::consts::TAU).fract().abs() < 1e-9
                    || (1.0 - ((a - w) / std::f64::consts::TAU).fract().abs()) < 1e-9
            );
        }
    }

    #[test]
    fn command_rotates_into_world() {
        let c = VelocityCommand {
            vx_mps: 1.0,
            vy_mps: 0.0,
            yaw_rate_radps: 0.0,
        };
        let w = c.linear_in_world(std::f64::consts::FRAC_PI_2);
        assert!((w.x).abs() < 1e-12 && (w.y - 1.0).abs() < 1e-12);
    }
}
