//! The planner on scenario files: the random target sets of the scenario generator (the bench's
//! instances) and the shipped sedan. Each plan covers every target with stances whose centres
//! pass exact IK + collision, starts and ends at the scenario's poses, beats the naive plan, and
//! walks around the inflated footprint.

use planner::collision::ParryVehicle;
use planner::ik_sampling::ArmModel;
use planner::travel::TravelMap;
use planner::{Method, Plan, PlanningProblem, plan_with_model};
use scenario::planning::planning_problem;
use scenario::{Scenario, random, sedan_dts14_path};

fn check(problem: &PlanningProblem, model: &robot::Model, plan: &Plan) {
    let arm = ArmModel::new(model, problem).unwrap();
    let env = ParryVehicle::new(&problem.vehicle).unwrap();
    let mut served = vec![false; problem.targets.len()];
    for st in &plan.stances.stances {
        let base = arm.world_from_base(st.centre_m, st.yaw_rad);
        for (k, &t) in st.targets.iter().enumerate() {
            let ik = arm.ik_target(&problem.targets[t], &base);
            let (pe, oe) = robot::IkChain::pose_error(&arm.chain().forward(&st.arm_q_rad[k]), &ik);
            assert!(
                pe < 1e-3 && oe < 1e-2,
                "{}: {pe} m, {oe} rad",
                problem.targets[t].id
            );
            assert!(arm.is_clear(&env, &base, &st.arm_q_rad[k]));
            served[t] = true;
        }
    }
    assert!(served.iter().all(|&s| s), "unserved targets: {served:?}");
    assert_eq!(plan.path_m[0], problem.start.xy());
    assert_eq!(*plan.path_m.last().unwrap(), problem.end.xy());
    assert!(plan.objective <= plan.naive.objective + 1e-9);
    let s = &problem.settings;
    let band_m = s.robot_half_width_m + s.footprint_margin_m;
    let raw = TravelMap::new(&problem.vehicle, 0.0, s.travel_distance);
    let tolerance_m = s.route.clearance_tolerance_m;
    // The walk never comes closer to the car than the nearer of its leg's two ends or the band's
    // edge: it leaves a stance outwards, goes round outside the band and comes back in, or
    // shifts between neighbours no closer than either.
    for leg in &plan.route.legs {
        let floor_m = raw
            .footprint_distance_m(leg.from.xy())
            .min(raw.footprint_distance_m(leg.to.xy()))
            .min(band_m)
            - tolerance_m;
        for w in leg.trajectory.windows(2) {
            let (a, b) = ([w[0].x_m, w[0].y_m], [w[1].x_m, w[1].y_m]);
            assert!(!raw.segment_blocked(a, b), "{a:?}-{b:?} crosses the car");
            let mid = [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0];
            for p in [a, mid] {
                let d = raw.footprint_distance_m(p);
                assert!(
                    d >= floor_m,
                    "{:?} leg at {p:?}: {d:.3} m from the car, floor {floor_m:.3} m",
                    leg.kind
                );
            }
        }
    }
}

#[test]
fn random_target_sets_are_planned_exactly() {
    let template = Scenario::load(sedan_dts14_path()).unwrap();
    let model = robot::Model::from_urdf_file(&template.robot.urdf_path).unwrap();
    for (n, seed) in [(10, 1010), (20, 1020)] {
        let scenario = random::generate(&template, n, seed).unwrap();
        let problem = planning_problem(&scenario);
        let plan = plan_with_model(&problem, &model, Method::Mip, &|_| {}).unwrap();
        eprintln!(
            "{n} targets: {} candidates, {} stances, objective {:.2} s (naive {:.2}), gap {:.1e}\n{}",
            plan.stats.candidates,
            plan.stances.stances.len(),
            plan.objective,
            plan.naive.objective,
            plan.gap,
            plan.stats.table()
        );
        assert!(plan.proven_optimal && plan.gap <= 1e-3);
        check(&problem, &model, &plan);
        let mtz = plan_with_model(&problem, &model, Method::MipMtz, &|_| {}).unwrap();
        assert!((mtz.objective - plan.objective).abs() <= 1e-3 * plan.objective.abs());
    }
}

/// The shipped sedan leaves the scanner's roll free (a 3D area scanner), and every target is
/// planned and checked. Fixing the roll of its gap targets (laser line across the seam) makes the
/// low door seams unreachable for the Kuavo arm from any heading (measured: 0 of ~2000 cells at
/// 12 headings, 20 restarts each), which the planner reports with each such target's diagnosis:
/// the wrist's joint limits.
#[test]
fn sedan_is_planned_with_free_roll_and_reports_unreachable_fixed_roll_targets() {
    let scenario = Scenario::load(sedan_dts14_path()).unwrap();
    let model = robot::Model::from_urdf_file(&scenario.robot.urdf_path).unwrap();
    let problem = planning_problem(&scenario);
    assert!(
        problem.targets.iter().all(|t| t.roll_free),
        "the sedan's scanner roll is free"
    );
    let mut fixed_roll = problem.clone();
    for (t, st) in fixed_roll.targets.iter_mut().zip(&scenario.targets) {
        t.roll_free = !st.id.ends_with("_gap");
    }
    let fixed = plan_with_model(&fixed_roll, &model, Method::Mip, &|_| {});
    match &fixed {
        Err(planner::Error::Unreachable(targets)) => {
            assert!(!targets.is_empty());
            for u in targets {
                assert!(u.id.ends_with("_gap"), "{u}");
                assert_eq!(
                    u.diagnosis.blocking,
                    planner::reachability::Blocking::JointLimit,
                    "{u}"
                );
                assert!(u.diagnosis.detail.contains("zarm_r"), "{u}");
            }
        }
        Err(e) => panic!("expected unreachable targets, got {e}"),
        Ok(_) => panic!("fixed-roll door seams were expected to be unreachable"),
    }
    let plan = plan_with_model(&problem, &model, Method::Mip, &|_| {}).unwrap();
    assert!(plan.proven_optimal && plan.gap <= 1e-3);
    check(&problem, &model, &plan);
    let naive = plan_with_model(&problem, &model, Method::Naive, &|_| {}).unwrap();
    assert_eq!(naive.stances.stances.len(), problem.targets.len());
    assert!(plan.objective <= naive.objective + 1e-9);
    let straight = {
        let mut p = problem.clone();
        p.settings.travel_distance = planner::TravelDistance::StraightLine;
        plan_with_model(&p, &model, Method::Mip, &|_| {}).unwrap()
    };
    // Around the car is never shorter than through it.
    assert!(straight.objective <= plan.objective + 1e-9);
}
