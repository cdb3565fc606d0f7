//! A scenario that scans with the left arm (release mode): the plan mirrors the right arm's
//! samples, the trial puts the left hand's scanner on each target, and the error is measured on
//! that hand, not on the right one.

use robot::arm_poses::ArmSide;
use scenario::Scenario;
use testbed::inspection::{InspectionTrialConfig, run_inspection_trial};

#[test]
fn a_left_arm_scenario_scans_with_the_left_hand_within_two_mm() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios/vehicles/sedan_dts14.toml");
    let mut scenario = Scenario::load(&path).expect("sedan loads");
    scenario.robot.scanner_arm = ArmSide::Left;
    assert_eq!(scenario.robot.hand_frame(), "zarm_l7_end_effector");
    // Three targets keep the trial short.
    scenario.targets.truncate(3);
    let mut cfg = InspectionTrialConfig::new(scenario, planner::Method::Mip);
    cfg.max_time_s = 240.0;
    let r = run_inspection_trial(&cfg, &|_| {}).expect("runs");
    assert!(
        r.completed && !r.fell,
        "completed {} fell {}",
        r.completed,
        r.fell
    );
    assert_eq!(r.targets_scanned, 3);
    for t in &r.targets {
        assert!(
            t.position_error_max_m < 0.002,
            "left hand's scanner {:.4} m off target {}",
            t.position_error_max_m,
            t.id
        );
    }
}
