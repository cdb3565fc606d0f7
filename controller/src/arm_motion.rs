//! Scan motions: how the scanner arm gets from the carry pose to a scan pose without touching the
//! vehicle, eqs. (cons6) and (cons7), and back the same way.
//!
//! [`plan_scan_motion`] tries, in order:
//! 1. the direct min-jerk move from the carry pose ([`ArmReach::plan`]);
//! 2. a move through the first via pose (of [`ScanMotionSettings::via_poses_rad`]) whose two moves
//!    keep clear: lift, then reach (from the hanging arm the direct path to a low target sweeps the
//!    hand through the bumper);
//! 3. a path of the joint-space path planner ([`arm_path::plan_path`]) to a clear IK solution, the
//!    first seeded with the caller's arm angles (the stance planner's, for example), preferring
//!    solutions that stay re-solvable when the base sways ([`ArmReach::solve_holding`]): a planned
//!    reach is long, the base settles a centimetre or so meanwhile, and a scan pose on the edge of
//!    the arm's reach then leaves the scanner off target for the whole hold.
//!
//! The result is a [`ScanMotion`]: min-jerk segments through the poses, so the arm starts and stops
//! at rest at every pose, eq. (cons5), a hold at the scan pose and the return along the same
//! poses in reverse. Every random choice comes from the caller's generator.

use crate::arm::min_jerk_sample;
use crate::arm::{ArmClearance, ArmPhase, ArmReach, ArmSample, ScanTarget};
use crate::arm_path::{self, PathPlannerSettings};
use crate::error::{NoMotionReason, PathAttemptFailure};
use crate::{Error, Result};
use rand::Rng;
use robot::arm_poses::ArmSide;
use robot::math::Isometry3;

pub use robot::arm_poses::VIA_POSES_RAD;

/// Settings of [`plan_scan_motion`]. Public fields with units and defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct ScanMotionSettings {
    /// Via poses, chain order of the right arm, rad, tried in order. Default [`VIA_POSES_RAD`].
    pub via_poses_rad: Vec<Vec<f64>>,
    /// The arm that moves: the via poses are mirrored for the left arm (the second and third
    /// joint, roll and yaw, negated). Default the right arm.
    pub arm_side: ArmSide,
    /// Moves through a via pose or along a planned path take this many times the duration of the
    /// same move done directly. Default 1.5.
    pub via_move_scale: f64,
    /// IK goals tried for a planned path (the first seeded with the caller's arm angles or the
    /// carry pose, the others from random angles). Default 3.
    pub path_goal_attempts: usize,
    /// Shortest min-jerk segment of a planned path, s (the segments are short, so the arm's
    /// floor for a whole reach would make a path of ten waypoints slow). Default 0.3.
    pub planned_segment_min_s: f64,
    /// A planned path's goal should stay re-solvable when the base moves this far along any of its
    /// axes ([`ArmReach::holds_under_sway`]), m. Default 0.015 (the base settled 1.0-1.7 cm from
    /// where the reach was planned during the sedan's planned reaches).
    pub goal_sway_m: f64,
    /// ... and when it turns this far about its vertical axis, rad. Default 0.02.
    pub goal_sway_rad: f64,
    /// The joint-space path planner's settings.
    pub path: PathPlannerSettings,
}

impl Default for ScanMotionSettings {
    fn default() -> Self {
        Self {
            via_poses_rad: VIA_POSES_RAD.iter().map(|v| v.to_vec()).collect(),
            arm_side: ArmSide::Right,
            via_move_scale: 1.5,
            path_goal_attempts: 3,
            planned_segment_min_s: 0.3,
            goal_sway_m: 0.015,
            goal_sway_rad: 0.02,
            path: PathPlannerSettings::default(),
        }
    }
}

impl ScanMotionSettings {
    /// Checks the ranges: scale >= 1, a positive segment floor, sways >= 0, at least one goal
    /// attempt, and the path planner's settings.
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &'static str, problem: String| Err(Error::Settings { field, problem });
        if !(self.via_move_scale.is_finite() && self.via_move_scale >= 1.0) {
            return bad(
                "via_move_scale",
                format!("must be >= 1, got {}", self.via_move_scale),
            );
        }
        if !(self.planned_segment_min_s.is_finite() && self.planned_segment_min_s > 0.0) {
            return bad(
                "planned_segment_min_s",
                format!("must be > 0, got {}", self.planned_segment_min_s),
            );
        }
        for (field, v) in [
            ("goal_sway_m", self.goal_sway_m),
            ("goal_sway_rad", self.goal_sway_rad),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(field, format!("must be >= 0, got {v}"));
            }
        }
        if self.path_goal_attempts == 0 {
            return bad("path_goal_attempts", "must be >= 1".into());
        }
        self.path.validate()?;
        Ok(())
    }
}

/// How a scan motion reaches its scan pose.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MotionKind {
    /// The direct move from the carry pose.
    Direct,
    /// Through a via pose.
    Via,
    /// Along a path of the joint-space path planner.
    Planned,
}

/// How a scan motion leaves its scan pose after the hold.
#[derive(Clone, Debug, PartialEq)]
pub enum ReturnMove {
    /// Back through the reach's poses to its first one, the segments in reverse order.
    Reverse,
    /// Min-jerk moves through `poses_rad` in turn, the last where the arm rests (a chained scan's
    /// way back to carry: straight there, or back through its via pose).
    Through {
        /// The poses, chain order, rad (at least one).
        poses_rad: Vec<Vec<f64>>,
        /// Duration of the move to each pose, s.
        move_s: Vec<f64>,
    },
}

/// A scan: carry -> intermediate poses (none, a via pose, or planned waypoints) -> scan pose,
/// hold, and back through the same poses to carry; each segment min-jerk, so the arm starts and
/// stops at rest at every pose, eq. (cons5). A chained scan starts from the previous target's
/// scan pose instead and returns as its [`ReturnMove`] says.
#[derive(Clone, Debug, PartialEq)]
pub struct ScanMotion {
    /// The carry pose, then the intermediate poses, chain order, rad.
    pub path_rad: Vec<Vec<f64>>,
    /// The scan pose, chain order, rad (the hold's re-solve updates it).
    pub q_scan_rad: Vec<f64>,
    /// Duration of segment `k` (`path_rad[k]` to `path_rad[k + 1]`, the last one to
    /// `q_scan_rad`), s.
    pub move_s: Vec<f64>,
    /// Hold duration, s.
    pub dwell_s: f64,
    /// How the scan pose is reached.
    pub kind: MotionKind,
    /// How the arm leaves the scan pose.
    pub return_move: ReturnMove,
}

impl ScanMotion {
    fn node(&self, k: usize) -> &[f64] {
        self.path_rad.get(k).unwrap_or(&self.q_scan_rad)
    }

    /// Duration of the reach (all segments), s.
    pub fn reach_s(&self) -> f64 {
        self.move_s.iter().sum()
    }

    /// Duration of the return, s.
    pub(crate) fn return_s(&self) -> f64 {
        match &self.return_move {
            ReturnMove::Reverse => self.reach_s(),
            // Only pose-and-duration pairs count (the fields are public).
            ReturnMove::Through { poses_rad, move_s } => move_s.iter().take(poses_rad.len()).sum(),
        }
    }

    /// Total duration (reach, hold, return), s.
    pub fn duration_s(&self) -> f64 {
        self.reach_s() + self.dwell_s + self.return_s()
    }

    /// The pose the arm rests on after the motion, chain order, rad.
    pub(crate) fn end_pose_rad(&self) -> &[f64] {
        match &self.return_move {
            ReturnMove::Reverse => &self.path_rad[0],
            ReturnMove::Through { poses_rad, .. } => poses_rad.last().unwrap_or(&self.q_scan_rad),
        }
    }

    /// The hold interval `[start, end)` in motion time, s.
    pub fn hold_interval_s(&self) -> (f64, f64) {
        let a = self.reach_s();
        (a, a + self.dwell_s)
    }

    /// Intermediate poses between the carry pose and the scan pose.
    pub fn intermediate_poses(&self) -> usize {
        self.path_rad.len().saturating_sub(1)
    }

    /// Segment `k` containing time `t_s` from the start of the reach (or, `backwards`, of the
    /// return, which runs the segments in reverse order), and the time into it.
    fn segment_at(&self, mut t_s: f64, backwards: bool) -> (usize, f64) {
        let n = self.move_s.len();
        for i in 0..n {
            let k = if backwards { n - 1 - i } else { i };
            let d = self.move_s[k];
            if t_s < d || i == n - 1 {
                return (k, t_s.min(d));
            }
            t_s -= d;
        }
        (0, 0.0)
    }

    /// References at motion time `t_s` (0 = start of the reach); after the end the carry pose with
    /// phase [`ArmPhase::Done`].
    pub fn sample(&self, t_s: f64) -> ArmSample {
        let reach = self.reach_s();
        let t_hold = reach + self.dwell_s;
        let (phase, from, to, tau, dur) = if t_s < reach {
            let (k, tk) = self.segment_at(t_s, false);
            let d = self.move_s[k];
            (ArmPhase::Reach, self.node(k), self.node(k + 1), tk / d, d)
        } else if t_s < t_hold {
            (
                ArmPhase::Hold,
                &self.q_scan_rad[..],
                &self.q_scan_rad[..],
                1.0,
                1.0,
            )
        } else if t_s < t_hold + self.return_s() {
            match &self.return_move {
                ReturnMove::Through { poses_rad, move_s } => {
                    // Non-empty here: the return takes time only with a pose and a duration.
                    let n = poses_rad.len().min(move_s.len());
                    let mut tk = t_s - t_hold;
                    let mut k = 0;
                    while k + 1 < n && tk >= move_s[k] {
                        tk -= move_s[k];
                        k += 1;
                    }
                    let from = if k == 0 {
                        &self.q_scan_rad[..]
                    } else {
                        &poses_rad[k - 1][..]
                    };
                    let d = move_s[k];
                    (ArmPhase::Return, from, &poses_rad[k][..], tk.min(d) / d, d)
                }
                // The return runs the reach's segments backwards.
                ReturnMove::Reverse => {
                    let (k, tk) = self.segment_at(t_s - t_hold, true);
                    let d = self.move_s[k];
                    (ArmPhase::Return, self.node(k + 1), self.node(k), tk / d, d)
                }
            }
        } else {
            let end = self.end_pose_rad();
            (ArmPhase::Done, end, end, 1.0, 1.0)
        };
        min_jerk_sample(phase, from, to, tau, dur)
    }
}

/// Duration of the min-jerk move `a -> b` set by the arm's joint rate and acceleration limits
/// alone, without the shortest-move floor, eq. (cons3).
pub(crate) fn rate_limited_move_s(arm: &ArmReach, a: &[f64], b: &[f64]) -> f64 {
    let limits = robot::timing::MoveLimits {
        min_duration_s: 0.0,
        ..arm.move_limits().clone()
    };
    robot::timing::min_jerk_duration_s(a, b, &limits)
}

/// Plans the arm motion for `target` from the measured base pose `world_from_base`, starting and
/// ending at `q_carry`: the direct move when it keeps clear, otherwise the first via pose whose two
/// moves keep clear, otherwise a planned joint-space path to a clear IK solution (see the module
/// documentation). `seed_rad` seeds the first IK goal of a planned path (ignored when its length
/// is not the arm's). The motion's dwell is the target's. Errors with [`Error::NoMotion`] when
/// all three fail, naming why each did.
#[allow(clippy::too_many_arguments)]
pub fn plan_scan_motion(
    arm: &ArmReach,
    world_from_base: &Isometry3<f64>,
    target: &ScanTarget,
    q_carry: &[f64],
    clearance: &dyn ArmClearance,
    seed_rad: Option<&[f64]>,
    settings: &ScanMotionSettings,
    rng: &mut impl Rng,
) -> Result<ScanMotion> {
    settings.validate()?;
    let direct = match arm.plan(world_from_base, target, q_carry, Some(clearance), rng) {
        Ok(t) => {
            return Ok(ScanMotion {
                path_rad: vec![q_carry.to_vec()],
                q_scan_rad: t.q_scan_rad,
                move_s: vec![t.move_s],
                dwell_s: t.dwell_s,
                kind: MotionKind::Direct,
                return_move: ReturnMove::Reverse,
            });
        }
        Err(Error::Unreachable(u)) => u,
        Err(e) => return Err(e),
    };
    let planning = Planning {
        arm,
        clearance,
        settings,
    };
    if let Some(m) = via_motion(&planning, world_from_base, target, q_carry, rng)? {
        return Ok(m);
    }
    let chain = arm.chain();
    let n = chain.len();
    let world_from_root = arm.world_from_root(world_from_base);
    let scale = settings.via_move_scale;
    // eqs. (cons6), (cons7): a planned joint-space path around the car to a clear scan pose.
    let (lower, upper) = (chain.lower_rad.clone(), chain.upper_rad.clone());
    let mut why = Vec::new();
    for attempt in 0..settings.path_goal_attempts {
        let init: Vec<f64> = match seed_rad {
            Some(q) if attempt == 0 && q.len() == n => q.to_vec(),
            _ if attempt == 0 => q_carry.to_vec(),
            _ => (0..n).map(|k| rng.gen_range(lower[k]..=upper[k])).collect(),
        };
        let sol = match arm.solve_holding(
            world_from_base,
            target,
            &init,
            Some(clearance),
            settings.goal_sway_m,
            settings.goal_sway_rad,
            rng,
        ) {
            Ok((sol, _)) => sol,
            Err(Error::Unreachable(_)) => {
                why.push(PathAttemptFailure::NoClearGoal);
                continue;
            }
            Err(e) => return Err(e),
        };
        match arm_path::plan_path(
            clearance,
            &world_from_root,
            &lower,
            &upper,
            q_carry,
            &sol.q_rad,
            &settings.path,
            rng,
        ) {
            Ok(p) => {
                let mut path = p.waypoints_rad;
                let q_scan = path.pop().expect("a path has start and goal");
                let move_s = (0..path.len())
                    .map(|k| {
                        let to = path.get(k + 1).unwrap_or(&q_scan);
                        (scale * rate_limited_move_s(arm, &path[k], to))
                            .max(settings.planned_segment_min_s)
                    })
                    .collect();
                return Ok(ScanMotion {
                    path_rad: path,
                    q_scan_rad: q_scan,
                    move_s,
                    dwell_s: target.dwell_s,
                    kind: MotionKind::Planned,
                    return_move: ReturnMove::Reverse,
                });
            }
            Err(e) => why.push(PathAttemptFailure::of_path_error(e)?),
        }
    }
    Err(Error::NoMotion {
        target: target.id.clone(),
        reason: NoMotionReason {
            direct,
            path_attempts: why,
        },
    })
}

/// What the stages of a scan motion plan with whatever the target: the arm, the vehicle's
/// clearance and the settings.
#[derive(Clone, Copy)]
struct Planning<'a> {
    arm: &'a ArmReach,
    clearance: &'a dyn ArmClearance,
    settings: &'a ScanMotionSettings,
}

/// The via stage of [`plan_scan_motion`]: carry -> the first via pose (mirrored for the left arm,
/// clamped to the joint limits) whose move from `q_carry` keeps clear and from which `target` has
/// a clear reach -> scan pose, returning the same way. `None` when no via pose does.
fn via_motion(
    planning: &Planning,
    world_from_base: &Isometry3<f64>,
    target: &ScanTarget,
    q_carry: &[f64],
    rng: &mut impl Rng,
) -> Result<Option<ScanMotion>> {
    let Planning {
        arm,
        clearance,
        settings,
    } = *planning;
    let chain = arm.chain();
    let n = chain.len();
    let world_from_root = arm.world_from_root(world_from_base);
    let scale = settings.via_move_scale;
    for via in &settings.via_poses_rad {
        if via.len() != n {
            return Err(Error::DimensionMismatch {
                what: "via pose",
                expected: n,
                got: via.len(),
            });
        }
        let q_via =
            robot::arm_poses::arm_pose(via, settings.arm_side, &chain.lower_rad, &chain.upper_rad);
        if !arm.move_is_clear(&world_from_root, q_carry, &q_via, clearance) {
            continue;
        }
        match arm.plan(world_from_base, target, &q_via, Some(clearance), rng) {
            Ok(t) => {
                return Ok(Some(ScanMotion {
                    move_s: vec![
                        scale * arm.move_duration_s(q_carry, &q_via),
                        scale * t.move_s,
                    ],
                    path_rad: vec![q_carry.to_vec(), q_via],
                    q_scan_rad: t.q_scan_rad,
                    dwell_s: t.dwell_s,
                    kind: MotionKind::Via,
                    return_move: ReturnMove::Reverse,
                }));
            }
            Err(Error::Unreachable(_)) => continue,
            Err(e) => return Err(e),
        }
    }
    Ok(None)
}

/// Calls of [`ArmReach::plan`] (each with its IK attempts) for a chained scan's direct move before
/// the via pose is tried: from a scan pose beside the car few IK branches give a clear straight
/// move, and on the sedan 40 random restarts were not always enough to find one.
pub const CHAINED_DIRECT_TRIES: usize = 4;

/// The next scan at the same stance, from the previous scan pose `q_from_rad` (the measured base
/// pose `world_from_base`), without the return to carry and the reach out again that a stance
/// serving several targets would otherwise pay for each of them. Tried in order:
/// 1. the direct min-jerk move to a clear IK solution for `target`, the hold, then the direct
///    move to `q_carry` (which a further chained scan may replace), when both moves keep clear
///    ([`CHAINED_DIRECT_TRIES`] plans);
/// 2. the target's via motion from carry ([`plan_scan_motion`]'s second stage) entered at its via
///    pose: straight from `q_from_rad` to it, or back through `q_from_via_rad` (the previous
///    scan's via pose, when it had one) and on to it, whichever first keeps clear; the return
///    runs back through the via pose to carry.
///
/// `None` when neither keeps clear or the target is out of reach: the caller then returns to
/// carry and plans the target from there.
#[allow(clippy::too_many_arguments)]
pub fn plan_chained_motion(
    arm: &ArmReach,
    world_from_base: &Isometry3<f64>,
    target: &ScanTarget,
    q_from_rad: &[f64],
    q_from_via_rad: Option<&[f64]>,
    q_carry: &[f64],
    clearance: &dyn ArmClearance,
    settings: &ScanMotionSettings,
    rng: &mut impl Rng,
) -> Result<Option<ScanMotion>> {
    settings.validate()?;
    let world_from_root = arm.world_from_root(world_from_base);
    for _ in 0..CHAINED_DIRECT_TRIES {
        let t = match arm.plan(world_from_base, target, q_from_rad, Some(clearance), rng) {
            Ok(t) => t,
            Err(Error::Unreachable(_)) => continue,
            Err(e) => return Err(e),
        };
        if arm.move_is_clear(&world_from_root, &t.q_scan_rad, q_carry, clearance) {
            let return_move = ReturnMove::Through {
                poses_rad: vec![q_carry.to_vec()],
                move_s: vec![arm.move_duration_s(&t.q_scan_rad, q_carry)],
            };
            return Ok(Some(ScanMotion {
                path_rad: vec![q_from_rad.to_vec()],
                q_scan_rad: t.q_scan_rad,
                move_s: vec![t.move_s],
                dwell_s: t.dwell_s,
                kind: MotionKind::Direct,
                return_move,
            }));
        }
    }
    let planning = Planning {
        arm,
        clearance,
        settings,
    };
    let Some(via) = via_motion(&planning, world_from_base, target, q_carry, rng)? else {
        return Ok(None);
    };
    let q_via = via.path_rad[1].clone();
    let scale = settings.via_move_scale;
    let leg = |a: &[f64], b: &[f64]| scale * arm.move_duration_s(a, b);
    // The way in: straight to the via pose, or back through the previous scan's via pose first.
    let path_rad = if arm.move_is_clear(&world_from_root, q_from_rad, &q_via, clearance) {
        vec![q_from_rad.to_vec(), q_via.clone()]
    } else if let Some(prev) =
        q_from_via_rad.filter(|p| p.len() == q_via.len() && *p != q_via.as_slice())
        && arm.move_is_clear(&world_from_root, q_from_rad, prev, clearance)
        && arm.move_is_clear(&world_from_root, prev, &q_via, clearance)
    {
        vec![q_from_rad.to_vec(), prev.to_vec(), q_via.clone()]
    } else {
        return Ok(None);
    };
    let mut move_s: Vec<f64> = path_rad.windows(2).map(|w| leg(&w[0], &w[1])).collect();
    move_s.push(via.move_s[1]);
    Ok(Some(ScanMotion {
        path_rad,
        q_scan_rad: via.q_scan_rad,
        move_s,
        dwell_s: via.dwell_s,
        kind: MotionKind::Via,
        return_move: ReturnMove::Through {
            poses_rad: vec![q_via.clone(), q_carry.to_vec()],
            move_s: vec![via.move_s[1], via.move_s[0]],
        },
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chained_motion_returns_directly_to_carry() {
        let m = ScanMotion {
            path_rad: vec![vec![0.2, 0.1]],
            q_scan_rad: vec![-0.3, 0.7],
            move_s: vec![1.0],
            dwell_s: 2.0,
            kind: MotionKind::Direct,
            return_move: ReturnMove::Through {
                poses_rad: vec![vec![0.0, 0.0]],
                move_s: vec![1.5],
            },
        };
        assert!((m.duration_s() - 4.5).abs() < 1e-12);
        let mid = m.sample(3.0 + 0.75);
        assert_eq!(mid.phase, ArmPhase::Return);
        // Half way through the min-jerk move from the scan pose to carry.
        assert!((mid.q_rad[0] + 0.15).abs() < 1e-9 && (mid.q_rad[1] - 0.35).abs() < 1e-9);
        let end = m.sample(4.5 + 1e-9);
        assert_eq!(end.phase, ArmPhase::Done);
        assert_eq!(end.q_rad, vec![0.0, 0.0]);
        assert_eq!(m.end_pose_rad(), &[0.0, 0.0][..]);
    }

    #[test]
    fn return_through_a_via_pose_rests_there_then_ends_at_carry() {
        let m = ScanMotion {
            path_rad: vec![vec![0.2, 0.1], vec![1.0, 1.0]],
            q_scan_rad: vec![-0.3, 0.7],
            move_s: vec![1.0, 1.0],
            dwell_s: 2.0,
            kind: MotionKind::Via,
            return_move: ReturnMove::Through {
                poses_rad: vec![vec![1.0, 1.0], vec![0.0, 0.0]],
                move_s: vec![1.0, 2.0],
            },
        };
        assert!((m.return_s() - 3.0).abs() < 1e-12);
        assert!((m.duration_s() - 7.0).abs() < 1e-12);
        // At the via pose, at rest, at the end of the first return move.
        let at_via = m.sample(4.0 + 1.0 - 1e-9);
        assert_eq!(at_via.phase, ArmPhase::Return);
        assert!((at_via.q_rad[0] - 1.0).abs() < 1e-6 && (at_via.q_rad[1] - 1.0).abs() < 1e-6);
        assert!(at_via.qd_radps.iter().all(|v| v.abs() < 1e-5));
        // Half way from the via pose to carry.
        let mid = m.sample(5.0 + 1.0);
        assert!((mid.q_rad[0] - 0.5).abs() < 1e-9 && (mid.q_rad[1] - 0.5).abs() < 1e-9);
        let end = m.sample(7.0 + 1e-9);
        assert_eq!(end.phase, ArmPhase::Done);
        assert_eq!(m.end_pose_rad(), &[0.0, 0.0][..]);
        // Public fields can disagree: only pose-and-duration pairs count.
        let mut odd = m.clone();
        odd.return_move = ReturnMove::Through {
            poses_rad: vec![vec![0.0, 0.0]],
            move_s: vec![1.0, 5.0],
        };
        assert!((odd.return_s() - 1.0).abs() < 1e-12);
        assert_eq!(odd.sample(4.5).phase, ArmPhase::Return);
    }

    #[test]
    fn waypoint_motion_is_continuous_rests_at_waypoints_and_returns_the_same_way() {
        let m = ScanMotion {
            path_rad: vec![vec![0.0, 0.0], vec![1.0, -0.5], vec![0.5, 1.0]],
            q_scan_rad: vec![-0.3, 0.7],
            move_s: vec![1.0, 0.8, 1.5],
            dwell_s: 2.0,
            kind: MotionKind::Planned,
            return_move: ReturnMove::Reverse,
        };
        assert_eq!(m.intermediate_poses(), 2);
        assert!((m.duration_s() - (2.0 * 3.3 + 2.0)).abs() < 1e-12);
        let (h0, h1) = m.hold_interval_s();
        assert!((h0 - 3.3).abs() < 1e-12 && (h1 - 5.3).abs() < 1e-12);
        // At rest on every pose of the path.
        for (t, q) in [
            (1.0, &m.path_rad[1]),
            (1.8, &m.path_rad[2]),
            (3.3, &m.q_scan_rad),
        ] {
            for dt in [-1e-9, 1e-9] {
                let s = m.sample(t + dt);
                for ((qs, qw), qd) in s.q_rad.iter().zip(q.iter()).zip(&s.qd_radps) {
                    assert!((qs - qw).abs() < 1e-6, "t={t}");
                    assert!(qd.abs() < 1e-6, "t={t}");
                }
            }
        }
        assert_eq!(m.sample(0.5).phase, ArmPhase::Reach);
        assert_eq!(m.sample(4.0).phase, ArmPhase::Hold);
        assert_eq!(m.sample(4.0).q_rad, m.q_scan_rad);
        // The return retraces the reach backwards in time.
        for i in 0..66 {
            let t = i as f64 * 0.05;
            let a = m.sample(t);
            let b = m.sample(m.duration_s() - t);
            assert_eq!(
                b.phase,
                if t == 0.0 {
                    ArmPhase::Done
                } else {
                    ArmPhase::Return
                }
            );
            for k in 0..2 {
                assert!((a.q_rad[k] - b.q_rad[k]).abs() < 1e-9, "t={t}");
                assert!((a.qd_radps[k] + b.qd_radps[k]).abs() < 1e-9, "t={t}");
            }
        }
        let done = m.sample(m.duration_s() + 1.0);
        assert_eq!(done.phase, ArmPhase::Done);
        assert_eq!(done.q_rad, m.path_rad[0]);
    }

    #[test]
    fn settings_out_of_range_are_rejected() {
        assert!(ScanMotionSettings::default().validate().is_ok());
        for bad in [
            ScanMotionSettings {
                via_move_scale: 0.5,
                ..Default::default()
            },
            ScanMotionSettings {
                path_goal_attempts: 0,
                ..Default::default()
            },
            ScanMotionSettings {
                goal_sway_m: f64::NAN,
                ..Default::default()
            },
            ScanMotionSettings {
                planned_segment_min_s: 0.0,
                ..Default::default()
            },
        ] {
            assert!(matches!(bad.validate(), Err(Error::Settings { .. })));
        }
    }
}
