//! End to end on the synthetic box car: coverage by verified stances, terminal poses, the MIP
//! against the naive baseline, the walk around the inflated footprint, determinism.

use planner::collision::ParryVehicle;
use planner::ik_sampling::{ArmModel, IkAttempts, SamplingCounts};
use planner::synthetic::box_car_problem;
use planner::travel::TravelMap;
use planner::{Method, PlannerSettings, plan_with_model};
use rand::SeedableRng;

fn model() -> robot::Model {
    robot::kuavo_4pro().unwrap()
}

#[test]
fn box_car_plan_is_covered_verified_and_beats_naive() {
    let m = model();
    let problem = box_car_problem(10, 7, PlannerSettings::default());
    let plan = plan_with_model(&problem, &m, Method::Mip, &|s| eprintln!("{s}")).unwrap();
    eprintln!("{}", plan.stats.table());
    eprintln!(
        "stances {} candidates {} objective {} bound {} gap {} naive {} stats {:?}",
        plan.stances.stances.len(),
        plan.candidates.len(),
        plan.objective,
        plan.bound,
        plan.gap,
        plan.naive.objective,
        plan.stats
    );
    // Every target is served by a stance whose centre passes exact IK + collision.
    let arm = ArmModel::new(&m, &problem).unwrap();
    let env = ParryVehicle::new(&problem.vehicle).unwrap();
    let mut served = vec![false; problem.targets.len()];
    for st in &plan.stances.stances {
        let base = arm.world_from_base(st.centre_m, st.yaw_rad);
        for (k, &t) in st.targets.iter().enumerate() {
            served[t] = true;
            let q = &st.arm_q_rad[k];
            let ik = arm.ik_target(&problem.targets[t], &base);
            let (pe, oe) = robot::IkChain::pose_error(&arm.chain().forward(q), &ik);
            assert!(pe < 1e-3 && oe < 1e-2, "target {t}: {pe} m {oe} rad");
            assert!(arm.is_clear(&env, &base, q), "target {t} collides");
            // And an independent solve from scratch finds a clear solution too.
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(99);
            let mut c = SamplingCounts::default();
            assert!(
                arm.solve_at(
                    &env,
                    &problem.targets[t],
                    &base,
                    &IkAttempts {
                        warm: None,
                        random: 60,
                        iterations: 100,
                        margin: false
                    },
                    &mut rng,
                    &mut c
                )
                .is_some()
            );
        }
    }
    assert!(served.iter().all(|&s| s), "{served:?}");
    // Starts at the start pose, ends at the end pose.
    assert_eq!(plan.path_m[0], problem.start.xy());
    assert_eq!(*plan.path_m.last().unwrap(), problem.end.xy());
    // The MIP is proven optimal and no worse than the naive plan.
    assert!(plan.proven_optimal);
    assert!(plan.gap <= 1e-3);
    assert!(plan.objective <= plan.naive.objective + 1e-9);
    // The walk never enters the raw footprint, and inside the inflated band it does not turn:
    // it leaves and approaches each stance at the stance's heading (a direct shift between
    // neighbours turns by at most `direct_max_turn_rad`).
    let travel = TravelMap::new(
        &problem.vehicle,
        problem.settings.robot_half_width_m + problem.settings.footprint_margin_m,
        problem.settings.travel_distance,
    );
    let raw = TravelMap::new(&problem.vehicle, 0.0, problem.settings.travel_distance);
    for w in plan.path_m.windows(2) {
        assert!(
            !raw.segment_blocked(w[0], w[1]),
            "segment {w:?} crosses the car"
        );
    }
    assert_eq!(plan.route.legs.len(), plan.stances.stances.len() + 1);
    let wrap = |a: f64| {
        (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
    };
    for leg in &plan.route.legs {
        let max_turn = problem.settings.route.direct_max_turn_rad;
        for smp in &leg.trajectory {
            if !travel.inside_obstacle([smp.x_m, smp.y_m]) {
                continue;
            }
            let off = wrap(smp.yaw_rad - leg.from.yaw_rad)
                .abs()
                .min(wrap(smp.yaw_rad - leg.to.yaw_rad).abs());
            let allowed = if leg.kind == planner::route::geometry::LegKind::Direct {
                max_turn
            } else {
                1e-9
            };
            assert!(
                off <= allowed + 1e-9,
                "{:?} turns {off} rad in the band",
                leg.kind
            );
        }
    }
    // The plan's forecast is the route's.
    let sum: f64 = plan.route.legs.iter().map(|l| l.predicted_s).sum::<f64>()
        + plan
            .route
            .stances
            .iter()
            .map(|s| s.predicted_s)
            .sum::<f64>();
    assert!((plan.route.predicted_task_time_s - sum).abs() < 1e-9);
}

/// The legs keep `leg_clearance_m` from the car, the rest of the body the collision margin: in
/// front of a knee-high bumper the closest clear base position moves back by the difference.
#[test]
fn legs_keep_their_own_clearance_from_a_low_bumper() {
    use robot::math::{Isometry3, Vector3};
    use robot::{Geometry, PlacedShape};
    let m = model();
    // A bumper 0.2-0.6 m above the ground (the knees, not the torso or the arms), its face at
    // x = 0 and the robot behind it facing +x.
    let bumper = vec![PlacedShape {
        pose: Isometry3::translation(0.5, 0.0, 0.4),
        geometry: Geometry::Box {
            half_extents: Vector3::new(0.5, 1.0, 0.2),
        },
    }];
    let env = ParryVehicle::new(&bumper).unwrap();
    let closest_clear_m = |leg_clearance_m: f64| {
        let mut problem = box_car_problem(1, 1, PlannerSettings::default());
        problem.settings.leg_clearance_m = leg_clearance_m;
        let arm = ArmModel::new(&m, &problem).unwrap();
        (0..1000)
            .map(|i| i as f64 * 1e-3)
            .find(|d| arm.body_is_clear(&env, &arm.world_from_base([-d, 0.0], 0.0)))
            .expect("clear within 1 m")
    };
    let margin = PlannerSettings::default().collision_margin_m;
    let at_margin = closest_clear_m(margin);
    let at_leg_clearance = closest_clear_m(0.08);
    assert!(
        (at_leg_clearance - at_margin - (0.08 - margin)).abs() < 3e-3,
        "closest clear base {at_margin} m with the legs at the margin, {at_leg_clearance} m \
         with 8 cm leg clearance"
    );
}
