//! The time model: what a leg and a stance take when the trial executes them, from the route's
//! geometry and the robot's limits, with a few parameters that `inspect calibrate` fits to
//! measured trials by least squares.
//!
//! - A leg takes `leg_overhead_s + leg_motion_scale * T_traj`, where `T_traj` is the duration of
//!   its time-optimal trajectory under the walking limits ([`super::trajectory`]). The overhead
//!   is the gait's start, the walk's lag behind the trajectory, stopping, and the single steps
//!   that put the base on the stance.
//! - A stance takes `stance_overhead_s + sum over its targets of (target_overhead_s + dwell_s) +
//!   arm_motion_scale * T_arm`, where `T_arm` sums the arm's minimum-jerk moves at the joint
//!   limits ([`robot::timing::min_jerk_duration_s`]): from the carry pose to the first scan pose,
//!   from each scan pose to the next (the scans are chained), and back to carry. The target
//!   overhead is the settle before each scan and the wait for the scanner to hold steady.

use robot::timing::{MoveLimits, min_jerk_duration_s};
use serde::{Deserialize, Serialize};

/// The time model's parameters (`[planner.time_model]`). The defaults were fitted by
/// `inspect calibrate` (seed 0, the MIP and the naive plan each) on scenarios that no acceptance
/// check uses: two random 14-target sets around the sedan (`inspect scenario random --targets 14
/// --seed 11` and `--seed 12`), the van (`scenarios/vehicles/van_12.toml`) and a random
/// 12-target set around it (`--targets 12 --seed 21 --vehicle scenarios/vehicles/van_12.toml`):
/// 109 legs (RMS residual 0.62 s) and 101 stances (0.55 s). The stance overhead came out at its
/// lower bound, 0.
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
}

impl Default for TimeModel {
    fn default() -> Self {
        Self {
            leg_overhead_s: 1.425,
            leg_motion_scale: 1.059,
            stance_overhead_s: 0.0,
            target_overhead_s: 0.458,
            arm_motion_scale: 1.613,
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
}

/// The work of a stance that scans targets with dwell times `dwell_s` (one per target) and arm
/// angles `scan_q_rad` (in scan order; a target without known angles is left out of the moves),
/// the arm starting and ending at `carry_rad` and moving within `limits`.
pub fn stance_work(
    scan_q_rad: &[Vec<f64>],
    dwell_s: &[f64],
    carry_rad: &[f64],
    limits: &MoveLimits,
) -> StanceWork {
    let mut arm_moves_s = 0.0;
    let mut prev = carry_rad;
    for q in scan_q_rad {
        arm_moves_s += min_jerk_duration_s(prev, q, limits);
        prev = q;
    }
    if !scan_q_rad.is_empty() {
        arm_moves_s += min_jerk_duration_s(prev, carry_rad, limits);
    }
    StanceWork {
        targets: dwell_s.len(),
        dwell_s: dwell_s.iter().sum(),
        arm_moves_s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stance_chains_its_scans_from_carry_and_back() {
        let limits = MoveLimits {
            velocity_radps: vec![1.0; 2],
            accel_radps2: vec![100.0; 2],
            min_duration_s: 0.0,
        };
        let carry = [0.0, 0.0];
        let scans = vec![vec![1.0, 0.0], vec![1.0, 2.0]];
        let w = stance_work(&scans, &[2.0, 3.0], &carry, &limits);
        // 1 rad, then 2 rad, then 2 rad back on the binding joint, at 1.875 s per rad.
        assert!((w.arm_moves_s - 1.875 * 5.0).abs() < 1e-12);
        assert_eq!(w.targets, 2);
        assert_eq!(w.dwell_s, 5.0);
        let model = TimeModel::default();
        let t = model.stance_s(&w);
        let expected = model.stance_overhead_s
            + 2.0 * model.target_overhead_s
            + 5.0
            + model.arm_motion_scale * w.arm_moves_s;
        assert!((t - expected).abs() < 1e-12);
        assert_eq!(stance_work(&[], &[], &carry, &limits).arm_moves_s, 0.0);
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
