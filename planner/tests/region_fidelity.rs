//! Region fidelity: the working region's area IoU against a reference sampled on a lattice five
//! times finer with a much more thorough search, for a few targets of the box car; with their
//! roll free (numeric sampler) and with the whole scanner pose given (closed-form sampler, which
//! is also checked against the numeric one); and the flood fill's region against every cell of
//! its own lattice decided by the same per-cell test.

use planner::collision::ParryVehicle;
use planner::fidelity::region_iou_exhaustive;
use planner::ik_sampling::{ArmModel, SamplingEffort};
use planner::region::Lattice;
use planner::synthetic::box_car_problem;
use planner::{PlannerSettings, PlanningProblem, region_iou};

fn ious(problem: &PlanningProblem, m: &robot::Model) -> Vec<f64> {
    let mut ious = Vec::new();
    for t in [0, 3, 6] {
        let t0 = std::time::Instant::now();
        let (iou, coarse, fine) = region_iou(problem, m, t, 5).unwrap();
        eprintln!(
            "target {t}: IoU {iou:.4}, working {:.4} m^2 ({} cells), reference {:.4} m^2 ({} cells), {:.2} s",
            coarse.area_m2(),
            coarse.len(),
            fine.area_m2(),
            fine.len(),
            t0.elapsed().as_secs_f64()
        );
        assert!(!fine.is_empty());
        ious.push(iou);
    }
    let mean = ious.iter().sum::<f64>() / ious.len() as f64;
    eprintln!("mean IoU {mean:.4}");
    ious
}

#[test]
fn working_regions_match_a_dense_reference() {
    let m = robot::kuavo_4pro().unwrap();
    let problem = box_car_problem(10, 7, PlannerSettings::default());
    let ious = ious(&problem, &m);
    assert!(ious.iter().all(|&i| i >= 0.85), "{ious:?}");
}

fn full_pose_problem() -> PlanningProblem {
    let mut problem = box_car_problem(10, 7, PlannerSettings::default());
    for t in &mut problem.targets {
        t.roll_free = false;
    }
    problem
}

#[test]
fn closed_form_regions_match_a_dense_reference() {
    let m = robot::kuavo_4pro().unwrap();
    let ious = ious(&full_pose_problem(), &m);
    assert!(ious.iter().all(|&i| i >= 0.85), "{ious:?}");
}

#[test]
fn closed_form_and_numeric_samplers_find_the_same_regions() {
    let m = robot::kuavo_4pro().unwrap();
    let problem = full_pose_problem();
    let arm = ArmModel::new(&m, &problem)
        .unwrap()
        .with_tolerances(1e-3, 1e-2);
    assert!(arm.has_analytic());
    let numeric = arm.numeric_only();
    assert!(!numeric.has_analytic());
    let env = ParryVehicle::new(&problem.vehicle).unwrap();
    let cell = problem.settings.grid_cell_m;
    let lattice = Lattice::new(cell);
    let effort = SamplingEffort::working(cell);
    for (t, target) in problem.targets.iter().enumerate() {
        let yaw = problem.facing_yaw_rad(target);
        let a = arm.sample_region(&env, target, yaw, &lattice, &effort, t as u64);
        let n = numeric.sample_region(&env, target, yaw, &lattice, &effort, t as u64);
        let iou = a.mask.iou_against(&n.mask);
        eprintln!(
            "target {t}: closed form {} cells ({} IK evaluations), numeric {} cells ({} iterations), IoU {iou:.3}",
            a.mask.len(),
            a.counts.ik_attempts,
            n.mask.len(),
            n.counts.ik_iterations
        );
        assert_eq!(a.mask.is_empty(), n.mask.is_empty(), "target {t}");
        if !n.mask.is_empty() {
            assert!(iou >= 0.85, "target {t}: IoU {iou}");
        }
        // Every closed-form cell's angles reach the target and keep clear.
        for (&(i, j), q) in &a.solutions {
            let base = arm.world_from_base(lattice.centre(i, j), yaw);
            let ik = arm.ik_target(target, &base);
            let (pe, oe) = robot::IkChain::pose_error(&arm.chain().forward(q), &ik);
            assert!(pe < 1e-9 && oe < 1e-9, "cell {i},{j}: {pe} m, {oe} rad");
            assert!(arm.is_clear(&env, &base, q));
        }
    }
}

#[test]
fn the_flood_fill_finds_the_cells_an_exhaustive_search_of_its_lattice_finds() {
    let m = robot::kuavo_4pro().unwrap();
    // The closed-form test decides a cell the same way from any start; the numeric one by its
    // random restarts, which the exhaustive search gets at every cell.
    for (problem, floor) in [
        (full_pose_problem(), 0.99),
        (box_car_problem(10, 7, PlannerSettings::default()), 0.9),
    ] {
        for t in [0, 3, 6] {
            let (iou, working, all) = region_iou_exhaustive(&problem, &m, t).unwrap();
            eprintln!(
                "target {t}: IoU {iou:.4}, working {} cells, exhaustive {} cells",
                working.len(),
                all.len()
            );
            assert!(!all.is_empty() && iou >= floor, "target {t}: IoU {iou}");
        }
    }
}
