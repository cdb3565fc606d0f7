//! Scenario -> planner input: builds a [`planner::PlanningProblem`] from a loaded scenario.

use crate::Scenario;
use planner::{PlanTarget, PlanningProblem, WalkingLimits};
use robot::timing::ArmMoveSettings;

/// The planning problem of a scenario: its targets (scanner poses), vehicle body, start and end
/// poses, `[planner]` settings and scanner tool offset (optical axis = tool +z), and the
/// `[controller]`'s walking and arm move limits.
pub fn planning_problem(s: &Scenario) -> PlanningProblem {
    let targets = s
        .targets
        .iter()
        .map(|t| PlanTarget {
            id: t.id.clone(),
            scanner_pose_in_world: t.scanner_pose(),
            roll_free: t.roll_free,
            dwell_s: t.dwell_s,
        })
        .collect();
    let mut p = PlanningProblem::new(
        targets,
        s.vehicle_body(),
        s.robot.start,
        s.robot.end,
        s.planner.clone(),
    );
    p.hand_frame = s.robot.hand_frame().to_string();
    p.flange_from_scanner = s.robot.hand_from_tool();
    // The route keeps the walking controller's limits and the stance times its arm's.
    let c = &s.controller;
    let nav = &c.navigation;
    p.walking = WalkingLimits {
        forward_mps: c.max_vx_mps,
        backward_mps: nav.max_backward_mps.min(c.max_vx_mps),
        sideways_mps: c.max_vy_mps,
        yaw_rate_radps: c.max_yaw_rate_radps,
        accel_mps2: nav.max_accel_mps2,
        yaw_accel_radps2: nav.max_yaw_accel_radps2,
        corner_time_s: nav.corner_time_s,
    };
    p.arm_moves = ArmMoveSettings {
        velocity_fraction: c.arm_velocity_fraction,
        accel_radps2: c.arm_accel_radps2,
        min_move_s: c.arm_min_move_s,
    };
    p
}
