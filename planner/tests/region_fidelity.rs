//! Region fidelity: the working region's area IoU against a reference sampled on a lattice five
//! times finer with a much more thorough search, for a few targets of the box car.

use planner::synthetic::box_car_problem;
use planner::{PlannerSettings, region_iou};

#[test]
fn working_regions_match_a_dense_reference() {
    let m = robot::kuavo_4pro().unwrap();
    let problem = box_car_problem(10, 7, PlannerSettings::default());
    let mut ious = Vec::new();
    for t in [0, 3, 6] {
        let t0 = std::time::Instant::now();
        let (iou, coarse, fine) = region_iou(&problem, &m, t, 5).unwrap();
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
    assert!(ious.iter().all(|&i| i >= 0.85), "{ious:?}");
}
