//! Scenario -> planner input: builds a [`planner::PlanningProblem`] from a loaded scenario.

use crate::scenario::Scenario;
use planner::{PlanTarget, PlanningProblem, Pose2};

/// The planning problem of a scenario: its targets (scanner poses), vehicle body, start and end
/// poses, `[planner]` settings and scanner tool offset (optical axis = tool +z).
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
        Pose2::new(s.robot.start.x_m, s.robot.start.y_m, s.robot.start.yaw_rad),
        Pose2::new(s.robot.end.x_m, s.robot.end.y_m, s.robot.end.yaw_rad),
        s.planner.clone(),
    );
    p.hand_frame = s.robot.hand_frame().to_string();
    p.flange_from_scanner = s.robot.hand_from_tool();
    p
}
