//! Velocity planner, paper eq. (vel-planner): a PID on the limited direction error toward the goal,
//! clipped per axis to the command limits (Kuavo: vx 0.4 m/s, vy 0.2 m/s, yaw rate 0.4 rad/s).
//!
//! `d = s_goal - r`, `e = d / |d| min(|d|, v_max dt_e)`, `v_pid = Kp e + Ki sum(e dt) + Kd de/dt`,
//! `v_des = clip(v_pid, -v_max, v_max)`. The clip is applied in the heading frame, since the limits
//! are the robot's. The yaw rate follows the same law on the wrapped yaw error. A slew limit keeps
//! the command's rate of change within what the gait can follow.

use crate::types::{VelocityCommand, wrap_angle_rad};
use robot::math::Vector3;
use robot::planar::Pose2;

/// The largest change of a velocity command per second, `[m/s^2, m/s^2, rad/s^2]`: what the gait
/// follows (the goal mode's slew and a held command's).
pub(crate) const MAX_COMMAND_ACCEL: [f64; 3] = [0.25, 0.25, 0.8];

/// Velocity planner settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct VelocityPlannerSettings {
    /// Proportional gain, 1/s.
    pub kp: f64,
    /// Integral gain, 1/s^2.
    pub ki: f64,
    /// Derivative gain (dimensionless).
    pub kd: f64,
    /// Limits `[vx (m/s), vy (m/s), yaw rate (rad/s)]`, heading frame.
    pub v_max: [f64; 3],
    /// The `dt` of the limited error `min(|d|, v_max dt)`, s: beyond `v_max dt` the error saturates.
    pub error_horizon_s: f64,
    /// Largest change of the command per second: `[m/s^2, m/s^2, rad/s^2]`.
    pub max_accel: [f64; 3],
    /// The goal counts as reached inside this distance, m.
    pub goal_tolerance_m: f64,
    /// ... and this yaw error, rad.
    pub goal_tolerance_rad: f64,
    /// Commands below this magnitude (m/s, rad/s) are zeroed once the goal is near.
    pub deadband: f64,
    /// Velocity mode stops commanding inside this distance of the goal, m (with
    /// [`Self::stop_angle_rad`]): the gait then finishes its steps and stands wherever that
    /// leaves it. Default 0.05.
    pub stop_radius_m: f64,
    /// ... and this yaw error, rad. Default 0.05.
    pub stop_angle_rad: f64,
    /// Once stopped at the goal, the command stays zero until the base is this far away, m
    /// (hysteresis: stepping in place to chase centimetres is what velocity mode cannot do).
    /// Default 0.2.
    pub restart_radius_m: f64,
    /// ... or its yaw error exceeds this, rad. Default 0.3.
    pub restart_angle_rad: f64,
}

impl Default for VelocityPlannerSettings {
    fn default() -> Self {
        Self {
            kp: 1.0,
            ki: 0.0,
            kd: 0.0,
            v_max: [0.4, 0.2, 0.4],
            error_horizon_s: 1.0,
            max_accel: MAX_COMMAND_ACCEL,
            goal_tolerance_m: 0.03,
            goal_tolerance_rad: 0.03,
            deadband: 0.02,
            stop_radius_m: 0.05,
            stop_angle_rad: 0.05,
            restart_radius_m: 0.2,
            restart_angle_rad: 0.3,
        }
    }
}

/// The planner's state.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct VelocityPlanner {
    /// Settings.
    pub settings: VelocityPlannerSettings,
    integral: Vector3<f64>,
    prev_error: Option<Vector3<f64>>,
    last: VelocityCommand,
    holding: bool,
}

impl VelocityPlanner {
    /// A planner at rest.
    pub fn new(settings: VelocityPlannerSettings) -> Self {
        Self {
            settings,
            integral: Vector3::zeros(),
            prev_error: None,
            last: VelocityCommand::default(),
            holding: false,
        }
    }

    /// Whether the planner has stopped at the goal (and holds until the base is pushed away).
    #[cfg(test)]
    fn is_holding(&self) -> bool {
        self.holding
    }

    /// The last command returned.
    #[cfg(test)]
    fn last_command(&self) -> VelocityCommand {
        self.last
    }

    /// Whether `base` is at `goal` within the tolerances.
    pub(crate) fn at_goal(&self, base: &Pose2, goal: &Pose2) -> bool {
        let d = ((goal.x_m - base.x_m).powi(2) + (goal.y_m - base.y_m).powi(2)).sqrt();
        d < self.settings.goal_tolerance_m
            && wrap_angle_rad(goal.yaw_rad - base.yaw_rad).abs() < self.settings.goal_tolerance_rad
    }

    /// One update `dt_s` after the previous: the command toward `goal` from `base`.
    pub fn update(&mut self, base: &Pose2, goal: &Pose2, dt_s: f64) -> VelocityCommand {
        let s = self.settings;
        let d = Vector3::new(goal.x_m - base.x_m, goal.y_m - base.y_m, 0.0);
        let dist = d.norm();
        let lin_max = s.v_max[0].max(s.v_max[1]);
        let e_xy = if dist > 1e-12 {
            d * (dist.min(lin_max * s.error_horizon_s) / dist)
        } else {
            Vector3::zeros()
        };
        let dyaw = wrap_angle_rad(goal.yaw_rad - base.yaw_rad);
        let e_yaw = dyaw.clamp(
            -s.v_max[2] * s.error_horizon_s,
            s.v_max[2] * s.error_horizon_s,
        );
        // Error vector [ex, ey, eyaw] (world x, y and yaw).
        let e = Vector3::new(e_xy.x, e_xy.y, e_yaw);
        self.integral += e * dt_s;
        let de = match self.prev_error {
            Some(p) if dt_s > 0.0 => (e - p) / dt_s,
            _ => Vector3::zeros(),
        };
        self.prev_error = Some(e);
        let pid = e * s.kp + self.integral * s.ki + de * s.kd; // eq. (vel-planner)
        // Into the heading frame, then clip per axis.
        let (sn, cs) = base.yaw_rad.sin_cos();
        let mut cmd = [
            (cs * pid.x + sn * pid.y).clamp(-s.v_max[0], s.v_max[0]),
            (-sn * pid.x + cs * pid.y).clamp(-s.v_max[1], s.v_max[1]),
            pid.z.clamp(-s.v_max[2], s.v_max[2]),
        ];
        let yaw_err = dyaw.abs();
        if self.holding && (dist > s.restart_radius_m || yaw_err > s.restart_angle_rad) {
            self.holding = false;
        }
        if !self.holding && dist < s.stop_radius_m && yaw_err < s.stop_angle_rad {
            self.holding = true;
        }
        let near = self.at_goal(base, goal);
        if near
            || self.holding
            || (dist < 4.0 * s.goal_tolerance_m.max(0.05)
                && cmd.iter().all(|c| c.abs() < s.deadband))
        {
            cmd = [0.0; 3];
            self.integral = Vector3::zeros();
        }
        // Slew limit.
        let prev = [self.last.vx_mps, self.last.vy_mps, self.last.yaw_rate_radps];
        for k in 0..3 {
            let step = s.max_accel[k] * dt_s;
            cmd[k] = cmd[k].clamp(prev[k] - step, prev[k] + step);
        }
        self.last = VelocityCommand {
            vx_mps: cmd[0],
            vy_mps: cmd[1],
            yaw_rate_radps: cmd[2],
        };
        self.last
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pose(x: f64, y: f64, yaw: f64) -> Pose2 {
        Pose2 {
            x_m: x,
            y_m: y,
            yaw_rad: yaw,
        }
    }

    #[test]
    fn far_goal_saturates_at_the_forward_limit() {
        let mut p = VelocityPlanner::new(VelocityPlannerSettings::default());
        let mut c = VelocityCommand::default();
        for _ in 0..100 {
            c = p.update(&pose(0.0, 0.0, 0.0), &pose(3.0, 0.0, 0.0), 0.02);
        }
        assert!((c.vx_mps - 0.4).abs() < 1e-12 && c.vy_mps.abs() < 1e-12);
    }

    #[test]
    fn lateral_is_clipped_in_the_heading_frame() {
        let mut p = VelocityPlanner::new(VelocityPlannerSettings::default());
        let mut c = VelocityCommand::default();
        // Heading +90 deg, goal along world +x = robot's right.
        for _ in 0..100 {
            c = p.update(
                &pose(0.0, 0.0, std::f64::consts::FRAC_PI_2),
                &pose(2.0, 0.0, std::f64::consts::FRAC_PI_2),
                0.02,
            );
        }
        assert!(c.vx_mps.abs() < 1e-9);
        assert!((c.vy_mps + 0.2).abs() < 1e-12);
    }

    #[test]
    fn slew_limit_bounds_the_change() {
        let mut p = VelocityPlanner::new(VelocityPlannerSettings::default());
        let c = p.update(&pose(0.0, 0.0, 0.0), &pose(3.0, 0.0, 0.0), 0.02);
        assert!((c.vx_mps - 0.25 * 0.02).abs() < 1e-12);
    }

    #[test]
    fn at_goal_the_command_is_zero() {
        let mut p = VelocityPlanner::new(VelocityPlannerSettings::default());
        let c = p.update(&pose(1.0, 0.0, 0.0), &pose(1.01, 0.0, 0.01), 0.02);
        assert!(c.is_zero());
        assert!(p.at_goal(&pose(1.0, 0.0, 0.0), &pose(1.01, 0.0, 0.01)));
    }

    #[test]
    fn stops_inside_the_stop_radius_and_holds_until_pushed_away() {
        let mut p = VelocityPlanner::new(VelocityPlannerSettings::default());
        let goal = pose(1.0, 0.0, 0.0);
        // Far: it commands; 4 cm away: it stops and holds.
        assert!(!p.update(&pose(0.5, 0.0, 0.0), &goal, 0.02).is_zero());
        for _ in 0..200 {
            p.update(&pose(0.96, 0.0, 0.0), &goal, 0.02);
        }
        assert!(p.is_holding());
        assert!(p.last_command().is_zero());
        // 12 cm away (inside the restart radius): still holding.
        for _ in 0..10 {
            assert!(p.update(&pose(0.88, 0.0, 0.0), &goal, 0.02).is_zero());
        }
        // 25 cm away: walks again.
        assert!(!p.update(&pose(0.75, 0.0, 0.0), &goal, 0.02).is_zero());
        assert!(!p.is_holding());
    }

    #[test]
    fn yaw_command_turns_toward_the_goal_heading() {
        let mut p = VelocityPlanner::new(VelocityPlannerSettings::default());
        let mut c = VelocityCommand::default();
        for _ in 0..100 {
            c = p.update(&pose(0.0, 0.0, 0.0), &pose(0.0, 0.0, 3.0), 0.02);
        }
        assert!((c.yaw_rate_radps - 0.4).abs() < 1e-12);
        // Wrap: a goal at -3 rad from +3 rad is 0.28 rad away the positive way.
        let mut p = VelocityPlanner::new(VelocityPlannerSettings::default());
        for _ in 0..100 {
            c = p.update(&pose(0.0, 0.0, 3.0), &pose(0.0, 0.0, -3.0), 0.02);
        }
        assert!(c.yaw_rate_radps > 0.2);
    }
}
