//! The walking controller's route follower on planned legs, in the simulator (release mode): the
//! planner builds a leg round the sedan's body with its time-optimal trajectory, the controller
//! tracks it and finishes on the goal, and the base stays near the path.

use controller::navigation::RouteFollower;
use controller::{ControllerSettings, StateEstimate, WalkingController};
use planner::route::RoutePlanner;
use planner::travel::TravelMap;
use planner::{Pose2, RouteLeg};
use robot::math::{DVector, Isometry3, Translation3, UnitQuaternion, Vector3};
use scenario::planning::planning_problem;
use scenario::{Scenario, sedan_dts14_path};
use sim::{SimSettings, SimWorld};

/// Distance from `p` to the polyline `path`, m.
fn path_distance_m(path: &[[f64; 2]], p: [f64; 2]) -> f64 {
    path.windows(2)
        .map(|w| planner::region::segment_distance(p, &[w[0], w[1]]))
        .fold(f64::INFINITY, f64::min)
}

struct Walked {
    /// Time to stand at the goal, s.
    time_s: f64,
    /// Largest distance of the base from the leg's path, m.
    deviation_m: f64,
    /// Final distance from the goal, m.
    error_m: f64,
}

/// Walks `leg` from its start in the simulator, accepting a rest within `accept_m` of the goal.
fn walk(leg: &RouteLeg, accept_m: f64) -> Walked {
    let model = robot::kuavo_4pro().unwrap();
    let settings = ControllerSettings::default();
    let mut world = SimWorld::new(&model, &SimSettings::default()).unwrap();
    let mut q = sim::standing_configuration(&model, settings.base_height_m).unwrap();
    let base = Isometry3::from_parts(
        Translation3::new(leg.from.x_m, leg.from.y_m, q[2]),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), leg.from.yaw_rad),
    );
    robot::configuration::set_base_pose(q.as_mut_slice(), &base);
    let v = DVector::zeros(model.nv);
    world.set_configuration(q.as_slice(), v.as_slice()).unwrap();
    let mut ctl = WalkingController::new(&model, settings.clone()).unwrap();
    let path = leg.trajectory.clone();
    let xy: Vec<[f64; 2]> = leg.trajectory.iter().map(|s| [s.x_m, s.y_m]).collect();
    ctl.follow_route(
        RouteFollower::new(path, settings.navigation.clone()).unwrap(),
        accept_m,
        0.035,
    );
    let mut est = StateEstimate { t_s: 0.0, q, v };
    let mut deviation_m: f64 = 0.0;
    let limit_s = 2.0 * leg.motion_s + 10.0;
    while est.t_s < limit_s && !ctl.goal_reached(est.t_s) {
        let cmds = ctl.step(&est).unwrap();
        let st = world.step(&cmds).unwrap();
        est.t_s = st.t_s;
        est.q.copy_from(&st.q);
        est.v.copy_from(&st.v);
        let p = st.world_from_base();
        assert!(p.translation.z > 0.55, "fell at {:.2} s", est.t_s);
        deviation_m = deviation_m.max(path_distance_m(&xy, [p.translation.x, p.translation.y]));
    }
    assert!(
        ctl.goal_reached(est.t_s),
        "not at the goal after {limit_s:.1} s"
    );
    let p = robot::kinematics::base_pose(est.q.as_slice());
    Walked {
        time_s: est.t_s,
        deviation_m,
        error_m: (p.translation.x - leg.to.x_m).hypot(p.translation.y - leg.to.y_m),
    }
}

fn route_planner_legs() -> Vec<RouteLeg> {
    let sc = Scenario::load(sedan_dts14_path()).unwrap();
    let problem = planning_problem(&sc);
    let s = &problem.settings;
    let travel = TravelMap::new(
        &problem.vehicle,
        s.robot_half_width_m + s.footprint_margin_m,
        s.travel_distance,
    );
    let rp = RoutePlanner {
        travel: &travel,
        settings: &s.route,
        limits: &problem.walking,
        time_model: &s.time_model,
    };
    let half_pi = std::f64::consts::FRAC_PI_2;
    // Beside the left front door facing the car, to the front, facing it: round the corner.
    let door = Pose2::new(0.9, 1.4, -half_pi);
    let front = Pose2::new(2.85, 0.3, std::f64::consts::PI);
    // One metre along the side, same heading: the direct sideways shift.
    let along = Pose2::new(-0.1, 1.4, -half_pi);
    vec![rp.leg(&door, &front), rp.leg(&door, &along)]
}

#[test]
fn planned_legs_are_followed_near_their_path_and_end_on_the_goal() {
    for leg in route_planner_legs() {
        let w = walk(&leg, 0.0);
        eprintln!(
            "{:?}: trajectory {:.2} s, walked {:.2} s, deviation {:.3} m, error {:.4} m",
            leg.kind, leg.motion_s, w.time_s, w.deviation_m, w.error_m
        );
        // The route's clearance margin covers the tracking error.
        assert!(
            w.deviation_m <= 0.15,
            "{:?}: {} m off the path",
            leg.kind,
            w.deviation_m
        );
        // Single steps put the feet on the goal's footholds; the base stands within 2 cm of it.
        assert!(
            w.error_m <= 0.02,
            "{:?}: {} m from the goal",
            leg.kind,
            w.error_m
        );
        // The walk keeps up with the trajectory: the overhead is the stop and the steps.
        assert!(
            w.time_s <= leg.motion_s + 5.0,
            "{:?}: {} s",
            leg.kind,
            w.time_s
        );
        assert!(
            w.time_s >= leg.motion_s - 1.0,
            "{:?}: {} s",
            leg.kind,
            w.time_s
        );
    }
}

#[test]
fn a_walk_that_rests_inside_the_accepted_circle_takes_no_single_steps() {
    let legs = route_planner_legs();
    let leg = &legs[0];
    let stepped = walk(leg, 0.0);
    let accepted = walk(leg, 0.1);
    eprintln!(
        "stepped {:.2} s ({:.4} m), accepted {:.2} s ({:.4} m)",
        stepped.time_s, stepped.error_m, accepted.time_s, accepted.error_m
    );
    assert!(accepted.error_m <= 0.1);
    assert!(accepted.time_s <= stepped.time_s);
}
