//! Arm reaching at a stance, in the simulator while the robot stands (issue 8, item 1).
//!
//! The robot stands in Rapier beside the sedan (legs and left arm on the sim's hold pose with
//! static feed-forward recomputed for the moving arm and the scanner payload; right arm on the
//! controller's [`controller::ArmCommander`]) at a base pose found by searching positions in front
//! of a target with the arm IK and the planner's collision model. From the *measured* base pose it
//! plans the reach (IK, min-jerk move, dwell, return), executes it, and measures the scanner's
//! position and orientation error during the hold, falls and vehicle contacts. Where no base
//! pose allows the direct move, the scan motion goes through a via pose or along a planned arm
//! path ([`controller::arm_motion::plan_scan_motion`]).

use controller::arm::{ArmClearance, ArmReach, ArmReachSettings, ScanTarget, with_payload};
use controller::arm_motion::{MotionKind, ScanMotionSettings, plan_scan_motion};
use controller::{ArmCommander, ArmPhase};
use planner::collision::ParryVehicle;
use planner::ik_sampling::ArmModel;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use robot::JointCommand;
use robot::arm_poses::ArmSide;
use robot::math::{Isometry3, Translation3, UnitQuaternion, Vector3};
use scenario::planning::planning_problem;
use scenario::{Scenario, sedan_seams14_path};
use sim::stand::{HoldGains, hold_commands};
use sim::{
    NOMINAL_BASE_HEIGHT_M, SimSettings, SimWorld, standing_configuration, static_standing_torques,
};

/// The planner's collision model of robot and vehicle, as the arm's clearance check.
struct PlannerClearance {
    arm: ArmModel,
    env: ParryVehicle,
}

impl ArmClearance for PlannerClearance {
    fn is_clear(&self, world_from_root: &Isometry3<f64>, q_arm_rad: &[f64]) -> bool {
        self.arm.is_clear(&self.env, world_from_root, q_arm_rad)
    }
}

/// What one scan measured.
#[derive(Debug)]
#[allow(dead_code)] // fields are read through Debug
struct ScanReport {
    /// Stance found (x, y, yaw).
    base: [f64; 3],
    /// How the scan pose was reached.
    kind: MotionKind,
    hold_samples: usize,
    mean_position_error_m: f64,
    max_position_error_m: f64,
    max_orientation_error_rad: f64,
    max_base_drift_m: f64,
    fell: bool,
    vehicle_contact_steps: usize,
    return_error_rad: f64,
    sim_s: f64,
    wall_s: f64,
}

fn yaw_pose(x: f64, y: f64, z: f64, yaw: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
    )
}

/// Stands beside the sedan, facing target `target_id` from its outward normal, and scans it: at
/// the first base pose searched that allows the direct move, else at the first that allows any
/// scan motion.
fn scan(target_id: &str, seed: u64) -> ScanReport {
    let scenario = Scenario::load(sedan_seams14_path()).unwrap();
    let model = robot::Model::from_urdf_file(&scenario.robot.urdf_path).unwrap();
    let hand = scenario.robot.hand_frame();
    let hand_from_tool = scenario.robot.hand_from_tool();
    let payload_offset = hand_from_tool.translation.vector;
    let mass = scenario.robot.scanner_mass_kg;
    let loaded = with_payload(&model, hand, mass, payload_offset).unwrap();
    let t = scenario.targets.iter().find(|t| t.id == target_id).unwrap();
    let target = ScanTarget {
        id: t.id.clone(),
        world_from_tool: t.scanner_pose(),
        roll_free: t.roll_free,
        dwell_s: t.dwell_s,
    };
    let problem = planning_problem(&scenario);
    let clearance = PlannerClearance {
        arm: ArmModel::new(&model, &problem).unwrap(),
        env: ParryVehicle::new(&problem.vehicle).unwrap(),
    };
    let settings = ArmReachSettings::from_controller(&scenario.controller);
    let arm = ArmReach::new(&model, hand, hand_from_tool, settings.clone()).unwrap();
    // Carry pose: the standing pose's hanging arm.
    let q_stand = standing_configuration(&model, NOMINAL_BASE_HEIGHT_M).unwrap();
    let q_carry = arm.arm_angles(q_stand.as_slice()).unwrap();

    // Base search: facing the surface (heading = -normal), `d` m out along the normal, shifted
    // `s` m along the heading's right-hand side... towards the scanner arm.
    let n = t.normal;
    let yaw = (-n.y).atan2(-n.x);
    let left = Vector3::new(-yaw.sin(), yaw.cos(), 0.0);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let motion_settings = ScanMotionSettings {
        arm_side: ArmSide::of_hand_frame(hand),
        ..ScanMotionSettings::default()
    };
    let scan_motion = |base: &Isometry3<f64>, rng: &mut ChaCha8Rng| {
        plan_scan_motion(
            &arm,
            base,
            &target,
            &q_carry,
            &clearance,
            None,
            &motion_settings,
            rng,
        )
    };
    let mut found = None;
    let mut last_error = String::from("no base pose keeps the body clear");
    'search: for direct_only in [true, false] {
        for d in [0.55, 0.5, 0.6, 0.45, 0.4, 0.35] {
            for s in [0.2, 0.15, 0.25, 0.1, 0.3, 0.05, 0.35, 0.0, 0.4] {
                // The scanner arm is the right one: stand with the target on the right.
                let p = t.position + n * d + left * s;
                let base = yaw_pose(p.x, p.y, q_stand[2], yaw);
                if !clearance
                    .arm
                    .body_is_clear(&clearance.env, &arm.world_from_root(&base))
                {
                    continue;
                }
                let planned = if direct_only {
                    arm.plan(&base, &target, &q_carry, Some(&clearance), &mut rng)
                        .map(|_| ())
                } else {
                    scan_motion(&base, &mut rng).map(|_| ())
                };
                match planned {
                    Ok(()) => {
                        found = Some((p.x, p.y));
                        break 'search;
                    }
                    Err(e) => last_error = e.to_string(),
                }
            }
        }
    }
    let Some((bx, by)) = found else {
        panic!("no base pose in front of {target_id} reaches it: {last_error}")
    };

    // The standing robot at that pose, with the car and the scanner.
    let mut world = SimWorld::new(&model, &SimSettings::default()).unwrap();
    world.add_vehicle(&scenario.vehicle_body()).unwrap();
    world.attach_payload(hand, mass, payload_offset).unwrap();
    let mut q_ref = q_stand.clone();
    robot::configuration::set_base_pose(q_ref.as_mut_slice(), &yaw_pose(bx, by, q_stand[2], yaw));
    world
        .set_configuration(q_ref.as_slice(), &vec![0.0; model.nv])
        .unwrap();
    let gains = HoldGains::default();
    let mut commander = ArmCommander::new(loaded.clone(), arm.joints(), &settings).unwrap();
    let dt = world.settings().dt_s;
    let start = std::time::Instant::now();

    let legs = |q_ref: &robot::math::DVector<f64>| {
        let stance = static_standing_torques(&loaded, q_ref.as_slice()).unwrap();
        hold_commands(&loaded, q_ref.as_slice(), &stance, &gains)
    };
    // Settle on the feet for 0.5 s.
    let mut cmds = legs(&q_ref);
    for _ in 0..500 {
        world.step(&cmds).unwrap();
    }
    // Plan from the measured base pose.
    let s0 = world.state().clone();
    let base0 = s0.world_from_base();
    let mut traj = scan_motion(&base0, &mut rng).unwrap();
    let (hold_from, hold_to) = traj.hold_interval_s();
    let steps = ((traj.duration_s() + 0.5) / dt).round() as usize;
    let (mut sum_p, mut max_p, mut max_o, mut n_hold) = (0.0, 0.0f64, 0.0f64, 0usize);
    let (mut fell, mut contacts, mut drift) = (false, 0usize, 0.0f64);
    for i in 0..steps {
        let tt = i as f64 * dt;
        // During the hold, re-solve the scan pose from the measured base every 10 ms.
        if i % 10 == 0 && traj.sample(tt).phase == ArmPhase::Hold {
            let base = world.state().world_from_base();
            if let Some(q) = arm
                .retarget(&base, &target, &traj.q_scan_rad, &mut rng)
                .unwrap()
            {
                traj.q_scan_rad = q;
            }
        }
        let sample = traj.sample(tt);
        for (k, &j) in arm.joints().iter().enumerate() {
            q_ref[model.joints[j].idx_q] = sample.q_rad[k];
        }
        if i % 5 == 0 {
            cmds = legs(&q_ref);
        }
        let s = world.state();
        let mut c: Vec<JointCommand> = cmds.clone();
        commander
            .write_commands(s.q.as_slice(), s.v.as_slice(), &sample, &mut c)
            .unwrap();
        let s = world.step(&c).unwrap();
        let base = s.world_from_base();
        drift = drift.max((base.translation.vector - base0.translation.vector).norm());
        let tilt = (base.rotation * Vector3::z()).angle(&Vector3::z());
        fell |= s.q[2] < 0.5 || tilt > 30f64.to_radians();
        if !s.vehicle_contacts.is_empty() {
            contacts += 1;
        }
        // The scan runs during the hold, after the arm has settled for 0.1 s.
        let t_after = tt + dt;
        if t_after >= hold_from + 0.1 && t_after < hold_to && sample.phase == ArmPhase::Hold {
            let (pe, oe) = arm.scanner_error(&s.world_from_end_effector, &target);
            sum_p += pe;
            max_p = max_p.max(pe);
            max_o = max_o.max(oe);
            n_hold += 1;
        }
    }
    let wall_s = start.elapsed().as_secs_f64();
    let s = world.state();
    let return_error_rad = arm
        .arm_angles(s.q.as_slice())
        .unwrap()
        .iter()
        .zip(&q_carry)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    ScanReport {
        base: [bx, by, yaw],
        kind: traj.kind,
        hold_samples: n_hold,
        mean_position_error_m: sum_p / n_hold.max(1) as f64,
        max_position_error_m: max_p,
        max_orientation_error_rad: max_o,
        max_base_drift_m: drift,
        fell,
        vehicle_contact_steps: contacts,
        return_error_rad,
        sim_s: steps as f64 * dt + 0.5,
        wall_s,
    }
}

fn check(r: &ScanReport) {
    println!("{r:#?}");
    assert!(!r.fell, "the robot fell");
    assert_eq!(r.vehicle_contact_steps, 0, "the robot touched the car");
    assert!(r.hold_samples > 1000, "hold too short: {}", r.hold_samples);
    // The floor on the worst sample; the aim (2 mm) on the mean.
    assert!(
        r.mean_position_error_m <= 2e-3,
        "mean scanner position error {} m",
        r.mean_position_error_m
    );
    assert!(
        r.max_position_error_m <= 5e-3,
        "scanner position error {} m",
        r.max_position_error_m
    );
    assert!(
        r.max_orientation_error_rad <= 1f64.to_radians(),
        "scanner orientation error {} rad",
        r.max_orientation_error_rad
    );
    assert!(
        r.return_error_rad < 0.05,
        "arm did not return: {}",
        r.return_error_rad
    );
}

#[test]
fn standing_robot_scans_a_door_gap_within_5_mm() {
    check(&scan("fender_door_fl_gap", 11));
}

#[test]
fn standing_robot_scans_a_rear_door_gap_within_5_mm() {
    check(&scan("door_rl_quarter_gap", 12));
}

/// From the hanging carry pose the straight (joint-space) min-jerk path to a tail lamp sweeps the
/// hand through the rear bumper at every base pose searched: the scan goes through a via pose
/// (lift, then reach) or along a planned arm path.
#[test]
fn standing_robot_scans_a_roll_free_tail_lamp_within_5_mm() {
    let r = scan("tail_lamp_left_flush", 13);
    assert_ne!(r.kind, MotionKind::Direct, "{r:#?}");
    check(&r);
}
