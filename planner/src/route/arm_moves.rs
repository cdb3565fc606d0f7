//! The arm's moves at a stance as the controller's scan motions will make them
//! (`controller::arm_motion`), for the stance's predicted time: for each target the direct
//! minimum-jerk move from the carry pose when its joint-space line keeps clear of the car, else
//! through the first via pose ([`robot::arm_poses::VIA_POSES_RAD`]) whose two moves keep clear,
//! else a planned path (counted, and timed by the time model's `planned_path_s`). A stance's
//! targets are chained: from one scan pose straight to the next when that keeps clear, else back
//! to carry and out again. The clearance is the planner's collision model, checked at the
//! stance's centre with the arm angles the planner verified there.

use super::time_model::StanceWork;
use crate::collision::ParryVehicle;
use crate::ik_sampling::ArmModel;
use robot::math::Isometry3;
use robot::timing::{MoveLimits, min_jerk_duration_s};

/// Configurations checked along a move (both ends included).
const MOVE_CHECK_SAMPLES: usize = 12;

/// How one target is reached from the carry pose.
enum Reach {
    /// The direct move.
    Direct,
    /// Through this via pose.
    Via(Vec<f64>),
    /// Along a planned path.
    Planned,
}

/// What predicting a stance's arm moves needs.
pub(crate) struct ArmMoves<'a> {
    pub arm: &'a ArmModel,
    pub env: &'a ParryVehicle,
    pub limits: &'a MoveLimits,
    /// The carry pose, chain order, rad.
    pub carry_rad: &'a [f64],
    /// The via poses for this arm (mirrored for the left arm, within the joint limits).
    pub via_poses_rad: Vec<Vec<f64>>,
}

impl ArmMoves<'_> {
    /// Whether the straight joint-space move from `a` to `b` keeps clear at `base`.
    fn clear(&self, base: &Isometry3<f64>, a: &[f64], b: &[f64]) -> bool {
        (0..MOVE_CHECK_SAMPLES).all(|i| {
            let s = i as f64 / (MOVE_CHECK_SAMPLES - 1) as f64;
            let q: Vec<f64> = a.iter().zip(b).map(|(x, y)| x + s * (y - x)).collect();
            self.arm.is_clear(self.env, base, &q)
        })
    }

    fn move_s(&self, a: &[f64], b: &[f64]) -> f64 {
        min_jerk_duration_s(a, b, self.limits)
    }

    fn reach(&self, base: &Isometry3<f64>, q: &[f64]) -> Reach {
        if self.clear(base, self.carry_rad, q) {
            return Reach::Direct;
        }
        self.via_poses_rad
            .iter()
            .find(|v| self.clear(base, self.carry_rad, v) && self.clear(base, v, q))
            .map_or(Reach::Planned, |v| Reach::Via(v.clone()))
    }

    /// The time of the reach from carry to `q` (or back: the same moves), s; 0 for a planned
    /// path, which the time model times on its own.
    fn reach_s(&self, reach: &Reach, q: &[f64]) -> f64 {
        match reach {
            Reach::Direct => self.move_s(self.carry_rad, q),
            Reach::Via(v) => self.move_s(self.carry_rad, v) + self.move_s(v, q),
            Reach::Planned => 0.0,
        }
    }

    /// The work of a stance at `base` scanning targets with arm angles `scan_q_rad` (scan order;
    /// empty angles are left out of the moves) and dwell times `dwell_s` (one per target).
    pub fn stance_work(
        &self,
        base: &Isometry3<f64>,
        scan_q_rad: &[Vec<f64>],
        dwell_s: &[f64],
    ) -> StanceWork {
        let mut arm_moves_s = 0.0;
        let mut planned_paths = 0;
        // The scan pose the arm is at and how it gets back to carry from there.
        let mut at: Option<(&[f64], Reach)> = None;
        for q in scan_q_rad.iter().filter(|q| !q.is_empty()) {
            if let Some((p, _)) = &at
                && self.clear(base, p, q)
                && self.clear(base, q, self.carry_rad)
            {
                // Chained straight on, and back to carry directly from there.
                arm_moves_s += self.move_s(p, q);
                at = Some((q, Reach::Direct));
                continue;
            }
            if let Some((p, r)) = &at {
                arm_moves_s += self.reach_s(r, p);
            }
            let r = self.reach(base, q);
            planned_paths += usize::from(matches!(r, Reach::Planned));
            arm_moves_s += self.reach_s(&r, q);
            at = Some((q, r));
        }
        if let Some((p, r)) = &at {
            arm_moves_s += self.reach_s(r, p);
        }
        StanceWork {
            targets: dwell_s.len(),
            dwell_s: dwell_s.iter().sum(),
            arm_moves_s,
            planned_paths,
        }
    }
}
