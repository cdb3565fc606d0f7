//! The time model: what a leg and a stance take when the trial executes them, from the route's
//! geometry and the robot's limits, with a few parameters that `inspect calibrate` fits to
//! measured trials by least squares.
//!
//! - A leg takes `leg_overhead_s + leg_motion_scale * T_traj`, where `T_traj` is the duration of
//!   its time-optimal trajectory under the walking limits ([`super::trajectory`]). The overhead
//!   is the gait's start, the walk's lag behind the trajectory, stopping, and the single steps
//!   that put the base on the stance.
//! - A stance takes `stance_overhead_s + sum over its targets of (target_overhead_s + dwell_s) +
//!   arm_motion_scale * T_arm + planned_path_s * n_planned`, where `T_arm` sums the arm's
//!   minimum-jerk moves at the joint limits ([`robot::timing::min_jerk_duration_s`]), direct or
//!   through a via pose as the scan motions will make them ([`super::arm_moves`]), and `n_planned`
//!   counts the scans that need a planned path. The target overhead is the settle before each
//!   scan and the wait for the scanner to hold steady.

use serde::{Deserialize, Serialize};

/// The time model's parameters (`[planner.time_model]`). The defaults were fitted by
/// `inspect calibrate` (seed 0, the MIP and the naive plan each) on scenarios that no acceptance
/// check uses: two random 14-target sets around the sedan (`inspect scenario random --targets 14
/// --seed 11` and `--seed 12`), the van (`scenarios/vehicles/van_12.toml`) and a random
/// 12-target set around it (`--targets 12 --seed 21 --vehicle scenarios/vehicles/van_12.toml`):
/// 110 legs (RMS residual 0.63 s) and 102 stances (0.33 s). The target overhead came out at its
/// lower bound, 0. No scan of those trials needed a planned path, so `planned_path_s` is not
/// fitted: it stays at its prior, 10 s.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TimeModel {
    /// Time of every leg beyond its trajectory, s.
    pub leg_overhead_s: f64,
    /// Walking time per second of a leg's trajectory.
    pub leg_motion_scale: f64,
    /// Time of every stance beyond its scans, s.
    pub stance_overhead_s: f64,
    /// Time of every scan beyond its dwell and its arm moves, s.
    pub target_overhead_s: f64,
    /// Arm time per second of the arm's minimum-jerk moves.
    pub arm_motion_scale: f64,
    /// Time of a scan whose reach needs a planned joint-space path (no direct or via move keeps
    /// clear), beyond the rest of the stance, s.
    pub planned_path_s: f64,
}

impl Default for TimeModel {
    fn default() -> Self {
        Self {
            leg_overhead_s: 1.748,
            leg_motion_scale: 1.017,
            stance_overhead_s: 1.573,
            target_overhead_s: 0.0,
            arm_motion_scale: 0.841,
            planned_path_s: 10.0,
        }
    }
}

impl TimeModel {
    /// Checks every value's range: overheads in `[0, 60]` s, scales in `[0.2, 5]`.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        for (name, v) in [
            ("time_model.leg_overhead_s", self.leg_overhead_s),
            ("time_model.stance_overhead_s", self.stance_overhead_s),
            ("time_model.target_overhead_s", self.target_overhead_s),
            ("time_model.planned_path_s", self.planned_path_s),
        ] {
            if !(v.is_finite() && (0.0..=60.0).contains(&v)) {
                return Err((name, format!("must be in [0, 60] s, got {v:e}")));
            }
        }
        for (name, v) in [
            ("time_model.leg_motion_scale", self.leg_motion_scale),
            ("time_model.arm_motion_scale", self.arm_motion_scale),
        ] {
            if !(v.is_finite() && (0.2..=5.0).contains(&v)) {
                return Err((name, format!("must be in [0.2, 5], got {v:e}")));
            }
        }
        Ok(())
    }

    /// Predicted time of a leg whose trajectory lasts `motion_s`, s.
    pub fn leg_s(&self, motion_s: f64) -> f64 {
        self.leg_overhead_s + self.leg_motion_scale * motion_s
    }

    /// Predicted time of a stance doing `work`, s.
    pub fn stance_s(&self, work: &StanceWork) -> f64 {
        self.stance_overhead_s
            + work.targets as f64 * self.target_overhead_s
            + work.dwell_s
            + self.arm_motion_scale * work.arm_moves_s
            + work.planned_paths as f64 * self.planned_path_s
    }
}

/// What a stance does, in the time model's terms.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StanceWork {
    /// Targets scanned.
    pub targets: usize,
    /// Their dwell times, summed, s.
    pub dwell_s: f64,
    /// The arm's minimum-jerk moves (carry, each scan pose in order, carry), summed, s.
    pub arm_moves_s: f64,
    /// Scans whose reach needs a planned path.
    pub planned_paths: usize,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stance_takes_its_overheads_dwell_arm_moves_and_planned_paths() {
        let work = StanceWork {
            targets: 2,
            dwell_s: 5.0,
            arm_moves_s: 3.0,
            planned_paths: 1,
        };
        let model = TimeModel::default();
        let expected = model.stance_overhead_s
            + 2.0 * model.target_overhead_s
            + 5.0
            + model.arm_motion_scale * 3.0
            + model.planned_path_s;
        assert!((model.stance_s(&work) - expected).abs() < 1e-12);
        assert!(
            (model.leg_s(2.0) - model.leg_overhead_s - 2.0 * model.leg_motion_scale).abs() < 1e-12
        );
    }

    #[test]
    fn out_of_range_parameters_are_refused_with_their_range() {
        let mut m = TimeModel::default();
        assert!(m.validate().is_ok());
        m.leg_motion_scale = 0.0;
        let (field, msg) = m.validate().unwrap_err();
        assert_eq!(field, "time_model.leg_motion_scale");
        assert!(msg.contains("[0.2, 5]"), "{msg}");
        m = TimeModel {
            leg_overhead_s: f64::NAN,
            ..TimeModel::default()
        };
        assert!(m.validate().is_err());
    }
}
