//! `SingleStepPlanner`: the paper's single-step mode (section IV) — the footholds that put the
//! body exactly on a stance pose.
//!
//! Velocity mode can only stop over its last pair of footholds, so its final position is quantised
//! by the step length. Near the goal the controller stops, and this planner splits the remaining
//! offset (expressed in the current stance frame) into intermediate body poses, each within
//! Kuavo's per-pose limits (0.15 m in x, 0.10 m in y, 60 deg of yaw, as Leju's single-step
//! routine), and emits two steps per pose: the foot on the side of the motion first (the
//! turning-side foot for a turn), then the other. Every foothold is the pose composed with that
//! foot's nominal standing offset from the base, so the last pair leaves the feet exactly where
//! standing at the goal puts them. A pose whose intermediate stance would overlap the soles is
//! split further.
//!
//! The footholds go to the MPC as its contact plan and each swing follows a cubic between its start
//! and target foothold (`swing`), the soft swing-tracking terms of eqs. (planning_ee1) and
//! (planning_ee3) realised at the joint level.

use crate::types::{Foot, wrap_angle_rad};
use robot::na::Vector2;
use robot::planar::Pose2;

/// Single-step planner settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SingleStepSettings {
    /// Largest body displacement per pose along its x axis, m. Default 0.15.
    pub max_dx_m: f64,
    /// Largest body displacement per pose along its y axis, m. Default 0.10.
    pub max_dy_m: f64,
    /// Largest yaw change per pose, rad. Default 60 deg.
    pub max_dyaw_rad: f64,
    /// Sole length (x, foot frame), m. Default 0.244.
    pub sole_length_m: f64,
    /// Sole width (y, foot frame), m. Default 0.10.
    pub sole_width_m: f64,
    /// Clearance kept between the two soles at every intermediate stance, m. Default 0.02.
    pub sole_clearance_m: f64,
    /// Most poses a plan may use before it reports the goal unreachable in one plan. Default 16.
    pub max_poses: usize,
}

impl Default for SingleStepSettings {
    fn default() -> Self {
        Self {
            max_dx_m: 0.15,
            max_dy_m: 0.10,
            max_dyaw_rad: 60f64.to_radians(),
            sole_length_m: 0.244,
            sole_width_m: 0.10,
            sole_clearance_m: 0.02,
            max_poses: 16,
        }
    }
}

/// One planned step: which foot, where its sole centre lands (world, ground plane) and its yaw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Footstep {
    /// The swinging foot.
    pub foot: Foot,
    /// Sole centre at touch-down, world x and y, m.
    pub position_m: Vector2<f64>,
    /// Sole yaw at touch-down, rad.
    pub yaw_rad: f64,
}

/// Sole centres (x, y) of both feet relative to the base, in the base's heading frame, when the
/// robot stands: the offset the planner composes every body pose with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct StandingFeet {
    /// `[left, right]` sole centre in the base heading frame, m.
    pub sole_in_base_m: [Vector2<f64>; 2],
}

impl StandingFeet {
    /// Where foot `foot` stands when the base is at `pose`.
    pub(crate) fn sole_at(&self, pose: &Pose2, foot: Foot) -> Vector2<f64> {
        let (s, c) = pose.yaw_rad.sin_cos();
        let o = self.sole_in_base_m[foot.index()];
        Vector2::new(pose.x_m + c * o.x - s * o.y, pose.y_m + s * o.x + c * o.y)
    }

    /// The base pose that standing on soles `left`, `right` (centres, yaws) implies: the inverse
    /// of [`Self::sole_at`] for the mean sole yaw.
    pub(crate) fn base_from_soles(&self, soles: [(Vector2<f64>, f64); 2]) -> Pose2 {
        let yaw = soles[1].1 + 0.5 * wrap_angle_rad(soles[0].1 - soles[1].1);
        let (s, c) = yaw.sin_cos();
        let mid_world = (soles[0].0 + soles[1].0) * 0.5;
        let mid_off = (self.sole_in_base_m[0] + self.sole_in_base_m[1]) * 0.5;
        Pose2 {
            x_m: mid_world.x - (c * mid_off.x - s * mid_off.y),
            y_m: mid_world.y - (s * mid_off.x + c * mid_off.y),
            yaw_rad: yaw,
        }
    }
}

/// The single-step planner.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct SingleStepPlanner {
    /// Settings.
    pub settings: SingleStepSettings,
    /// The standing foot offsets.
    pub feet: StandingFeet,
}

impl SingleStepPlanner {
    /// A planner for a robot whose standing feet sit at `feet`.
    pub fn new(settings: SingleStepSettings, feet: StandingFeet) -> Self {
        Self { settings, feet }
    }

    /// The steps from standing on `soles` (`[left, right]` centre and yaw) to standing with the
    /// base at `goal`. Empty if the feet are already there within 1 mm and 1 mrad.
    pub fn plan(&self, soles: [(Vector2<f64>, f64); 2], goal: &Pose2) -> Vec<Footstep> {
        let s = &self.settings;
        let start = self.feet.base_from_soles(soles);
        let target = [Foot::Left, Foot::Right].map(|f| self.feet.sole_at(goal, f));
        let done = (0..2).all(|i| {
            (soles[i].0 - target[i]).norm() < 1e-3
                && wrap_angle_rad(soles[i].1 - goal.yaw_rad).abs() < 1e-3
        });
        if done {
            return Vec::new();
        }
        // The offset in the start pose's frame.
        let (sn, cs) = start.yaw_rad.sin_cos();
        let dxw = goal.x_m - start.x_m;
        let dyw = goal.y_m - start.y_m;
        let dx = cs * dxw + sn * dyw;
        let dy = -sn * dxw + cs * dyw;
        let dyaw = wrap_angle_rad(goal.yaw_rad - start.yaw_rad);
        // The foot on the side of the motion leads: the turning side for a turn, else the side
        // of the lateral offset, else the left.
        let lead = if dyaw.abs() > 1e-3 {
            if dyaw > 0.0 { Foot::Left } else { Foot::Right }
        } else if dy < -1e-3 {
            Foot::Right
        } else {
            Foot::Left
        };
        let mut n = [
            (dx.abs() / s.max_dx_m).ceil(),
            (dy.abs() / s.max_dy_m).ceil(),
            (dyaw.abs() / s.max_dyaw_rad).ceil(),
            1.0,
        ]
        .into_iter()
        .fold(1.0, f64::max) as usize;
        loop {
            let poses: Vec<Pose2> = (1..=n)
                .map(|k| {
                    let a = k as f64 / n as f64;
                    Pose2 {
                        x_m: start.x_m + a * dxw,
                        y_m: start.y_m + a * dyw,
                        yaw_rad: start.yaw_rad + a * dyaw,
                    }
                })
                .collect();
            let steps = self.steps_for(&poses, lead);
            if n >= s.max_poses || self.clear_of_overlap(soles, &steps) {
                return steps;
            }
            n += 1;
        }
    }

    fn steps_for(&self, poses: &[Pose2], lead: Foot) -> Vec<Footstep> {
        let mut out = Vec::with_capacity(2 * poses.len());
        for p in poses {
            for foot in [lead, lead.other()] {
                out.push(Footstep {
                    foot,
                    position_m: self.feet.sole_at(p, foot),
                    yaw_rad: p.yaw_rad,
                });
            }
        }
        out
    }

    /// Whether the two soles stay apart by the clearance at every stance of the plan.
    fn clear_of_overlap(&self, soles: [(Vector2<f64>, f64); 2], steps: &[Footstep]) -> bool {
        let mut at = soles;
        for st in steps {
            at[st.foot.index()] = (st.position_m, st.yaw_rad);
            if !self.soles_clear(at[0], at[1]) {
                return false;
            }
        }
        true
    }

    /// Separating-axis test of the two sole rectangles, each grown by half the clearance.
    fn soles_clear(&self, a: (Vector2<f64>, f64), b: (Vector2<f64>, f64)) -> bool {
        let s = &self.settings;
        let half = Vector2::new(
            0.5 * (s.sole_length_m + s.sole_clearance_m),
            0.5 * (s.sole_width_m + s.sole_clearance_m),
        );
        let axes = |yaw: f64| {
            let (sn, cs) = yaw.sin_cos();
            [Vector2::new(cs, sn), Vector2::new(-sn, cs)]
        };
        let (aa, ab) = (axes(a.1), axes(b.1));
        let d = b.0 - a.0;
        for axis in aa.iter().chain(ab.iter()) {
            let ra = half.x * aa[0].dot(axis).abs() + half.y * aa[1].dot(axis).abs();
            let rb = half.x * ab[0].dot(axis).abs() + half.y * ab[1].dot(axis).abs();
            if d.dot(axis).abs() > ra + rb {
                return true;
            }
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn feet() -> StandingFeet {
        StandingFeet {
            sole_in_base_m: [Vector2::new(0.046, 0.087), Vector2::new(0.046, -0.087)],
        }
    }

    fn standing_at(p: &Pose2) -> [(Vector2<f64>, f64); 2] {
        let f = feet();
        [Foot::Left, Foot::Right].map(|ft| (f.sole_at(p, ft), p.yaw_rad))
    }

    fn pose(x: f64, y: f64, yaw: f64) -> Pose2 {
        Pose2 {
            x_m: x,
            y_m: y,
            yaw_rad: yaw,
        }
    }

    fn within_limits(plan: &[Footstep], start: &Pose2, s: &SingleStepSettings) {
        // Every pair is one pose; consecutive poses differ by at most the limits.
        let f = feet();
        let mut prev = *start;
        for pair in plan.chunks(2) {
            assert_eq!(pair.len(), 2);
            assert_ne!(pair[0].foot, pair[1].foot);
            let p = f.base_from_soles(if pair[0].foot == Foot::Left {
                [
                    (pair[0].position_m, pair[0].yaw_rad),
                    (pair[1].position_m, pair[1].yaw_rad),
                ]
            } else {
                [
                    (pair[1].position_m, pair[1].yaw_rad),
                    (pair[0].position_m, pair[0].yaw_rad),
                ]
            });
            let (sn, cs) = prev.yaw_rad.sin_cos();
            let dx = cs * (p.x_m - prev.x_m) + sn * (p.y_m - prev.y_m);
            let dy = -sn * (p.x_m - prev.x_m) + cs * (p.y_m - prev.y_m);
            assert!(dx.abs() <= s.max_dx_m + 1e-9, "dx {dx}");
            assert!(dy.abs() <= s.max_dy_m + 1e-9, "dy {dy}");
            assert!(wrap_angle_rad(p.yaw_rad - prev.yaw_rad).abs() <= s.max_dyaw_rad + 1e-9);
            prev = p;
        }
    }

    #[test]
    fn last_pair_puts_the_feet_on_the_goal() {
        let planner = SingleStepPlanner::new(SingleStepSettings::default(), feet());
        let start = pose(0.93, -0.04, 0.05);
        let goal = pose(1.0, 0.0, 0.0);
        let plan = planner.plan(standing_at(&start), &goal);
        assert_eq!(plan.len(), 2);
        let target = standing_at(&goal);
        for st in &plan[plan.len() - 2..] {
            assert!((st.position_m - target[st.foot.index()].0).norm() < 1e-12);
            assert!(st.yaw_rad.abs() < 1e-12);
        }
        // Lateral offset to the left and a clockwise turn: the turn decides, right foot first.
        assert_eq!(plan[0].foot, Foot::Right);
    }

    #[test]
    fn large_offsets_are_split_within_kuavo_limits() {
        let s = SingleStepSettings::default();
        let planner = SingleStepPlanner::new(s, feet());
        let start = pose(0.0, 0.0, 0.3);
        for goal in [
            pose(0.5, 0.0, 0.3),
            pose(0.0, -0.35, 0.3),
            pose(0.2, 0.1, 0.3 + 2.5),
            pose(-0.3, 0.2, -1.0),
        ] {
            let plan = planner.plan(standing_at(&start), &goal);
            within_limits(&plan, &start, &s);
            let target = standing_at(&goal);
            let last = &plan[plan.len() - 2..];
            for st in last {
                assert!((st.position_m - target[st.foot.index()].0).norm() < 1e-9);
            }
        }
        let plan = planner.plan(standing_at(&start), &pose(0.5, 0.0, 0.3));
        assert_eq!(plan.len(), 8); // 0.5 m / 0.15 m -> 4 poses
        let plan = planner.plan(standing_at(&start), &pose(0.0, -0.35, 0.3));
        assert_eq!(plan[0].foot, Foot::Right);
        assert_eq!(plan.len(), 8);
    }

    #[test]
    fn soles_never_overlap() {
        let planner = SingleStepPlanner::new(SingleStepSettings::default(), feet());
        let start = pose(0.0, 0.0, 0.0);
        for goal in [
            pose(0.0, 0.0, 1.0),
            pose(0.0, 0.0, -2.0),
            pose(0.1, -0.1, 0.9),
        ] {
            let soles = standing_at(&start);
            let plan = planner.plan(soles, &goal);
            assert!(planner.clear_of_overlap(soles, &plan), "{goal:?}");
        }
        // Two soles on top of each other overlap; side by side they do not.
        let a = (Vector2::new(0.0, 0.0), 0.0);
        assert!(!planner.soles_clear(a, (Vector2::new(0.05, 0.05), 0.3)));
        assert!(planner.soles_clear(a, (Vector2::new(0.0, 0.174), 0.0)));
    }

    #[test]
    fn already_there_needs_no_step() {
        let planner = SingleStepPlanner::new(SingleStepSettings::default(), feet());
        let p = pose(2.0, 1.0, -0.4);
        assert!(planner.plan(standing_at(&p), &p).is_empty());
        let back = feet().base_from_soles(standing_at(&p));
        assert!((back.x_m - 2.0).abs() < 1e-12 && (back.y_m - 1.0).abs() < 1e-12);
        assert!((back.yaw_rad + 0.4).abs() < 1e-12);
    }
}
