//! Navigation: the route follower that walks the robot along a planned leg with omnidirectional
//! walking (it walks, turns and steps sideways at once), and its settings.
//!
//! A leg arrives as a timed path ([`TimedPose`] samples from the start of the leg to its goal, the
//! planner's time-optimal trajectory under the same walking limits). [`RouteFollower`] tracks it
//! at the MPC rate: the command is the trajectory's velocity at the follower's reference clock
//! plus a proportional correction of the pose error, in the robot's heading frame, clipped to
//! the command limits. The reference clock runs at real time while the robot keeps up and slows
//! down, to a stop, as the robot falls behind, so the reference never runs away from a robot that
//! was held back. Near the goal the walking controller hands over to single steps (the paper's
//! hybrid switch), which put the base on the stance exactly.

mod follower;

pub(crate) use follower::CommandLimits;
pub use follower::RouteFollower;

use serde::{Deserialize, Serialize};

pub use robot::planar::TimedPose;

/// Settings of the route follower and the walking limits the planner's trajectories keep
/// (`[controller.navigation]`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NavigationSettings {
    /// Largest backward speed, m/s. Default 0.2.
    pub max_backward_mps: f64,
    /// Largest linear acceleration of the planned trajectories, m/s^2. Default 0.35 (the gait
    /// follows it on the sedan's legs; the velocity planner's slew limit is 0.25).
    pub max_accel_mps2: f64,
    /// Largest yaw acceleration of the planned trajectories, rad/s^2. Default 0.8.
    pub max_yaw_accel_radps2: f64,
    /// At a corner of a planned path the command may jump by what the accelerations give in
    /// this time, s. Default 0.3 (the MPC's reference ramp).
    pub corner_time_s: f64,
    /// The feed-forward velocity is the trajectory's this far ahead of the reference clock, s:
    /// the gait follows a change of the command with a lag, so without the lead the robot starts
    /// late and overshoots the end of a leg. Default 0.5.
    pub feedforward_lead_s: f64,
    /// Gain on the position error, 1/s. Default 1.5 (with 1.0 the gait's forward drift while
    /// walking sideways left the base 4 cm off the path, 3 cm with 1.5; 2.0 overshot the end).
    pub position_gain_per_s: f64,
    /// Gain on the heading error, 1/s. Default 1.0.
    pub heading_gain_per_s: f64,
    /// The reference clock runs at real time while the position error is below this, m ...
    /// Default 0.15.
    pub clock_slow_m: f64,
    /// ... slows down linearly above it, and stands still from this error on, m. Default 0.35.
    pub clock_stop_m: f64,
}

impl Default for NavigationSettings {
    fn default() -> Self {
        Self {
            max_backward_mps: 0.2,
            max_accel_mps2: 0.35,
            max_yaw_accel_radps2: 0.8,
            corner_time_s: 0.3,
            feedforward_lead_s: 0.5,
            position_gain_per_s: 1.5,
            heading_gain_per_s: 1.0,
            clock_slow_m: 0.15,
            clock_stop_m: 0.35,
        }
    }
}

impl NavigationSettings {
    /// Checks every value's range; `(field, problem)` for each one out of range.
    pub fn validate(&self) -> Vec<(&'static str, String)> {
        let mut out = Vec::new();
        for (name, v, lo, hi) in [
            (
                "navigation.max_backward_mps",
                self.max_backward_mps,
                0.01,
                0.4,
            ),
            ("navigation.max_accel_mps2", self.max_accel_mps2, 0.01, 2.0),
            (
                "navigation.max_yaw_accel_radps2",
                self.max_yaw_accel_radps2,
                0.01,
                5.0,
            ),
            ("navigation.corner_time_s", self.corner_time_s, 0.01, 2.0),
            (
                "navigation.feedforward_lead_s",
                self.feedforward_lead_s,
                0.0,
                3.0,
            ),
            (
                "navigation.position_gain_per_s",
                self.position_gain_per_s,
                0.0,
                10.0,
            ),
            (
                "navigation.heading_gain_per_s",
                self.heading_gain_per_s,
                0.0,
                10.0,
            ),
            ("navigation.clock_slow_m", self.clock_slow_m, 0.0, 2.0),
            ("navigation.clock_stop_m", self.clock_stop_m, 0.0, 5.0),
        ] {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                out.push((name, format!("must be in [{lo}, {hi}], got {v:e}")));
            }
        }
        if self.clock_stop_m <= self.clock_slow_m {
            out.push((
                "navigation.clock_stop_m",
                "must be larger than navigation.clock_slow_m".to_string(),
            ));
        }
        out
    }
}
