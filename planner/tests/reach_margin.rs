//! The reach margin on the sedan's trunk-to-quarter seam seen from above: at the heading the
//! target is first reachable from, its region is a sliver on the edge of the arm's reach, and a
//! stance there loses the target when the base moves by a centimetre. With the margin the
//! planner takes a heading whose stance keeps the target in reach under the base's sway.

use planner::ik_sampling::ArmModel;
use planner::{Method, PlanTarget, PlannerSettings, PlanningProblem, Pose2, plan_with_model};
use rand::SeedableRng;
use robot::math::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use robot::{Geometry, IkSettings, PlacedShape};

/// The mid-size sedan's body (4.80 x 1.85 x 1.45 m, centred on the origin, x forward).
fn sedan() -> Vec<PlacedShape> {
    let boxed = |size: [f64; 3], at: [f64; 3]| PlacedShape {
        pose: Isometry3::translation(at[0], at[1], at[2]),
        geometry: Geometry::Box {
            half_extents: Vector3::new(size[0], size[1], size[2]) / 2.0,
        },
    };
    let mut body = vec![
        boxed([4.60, 1.85, 0.55], [0.0, 0.0, 0.575]),
        boxed([0.10, 1.75, 0.35], [2.35, 0.0, 0.50]),
        boxed([0.10, 1.75, 0.35], [-2.35, 0.0, 0.50]),
        boxed([1.25, 1.70, 0.08], [1.625, 0.0, 0.89]),
        boxed([0.95, 1.70, 0.10], [-1.775, 0.0, 0.90]),
        boxed([2.30, 1.55, 0.60], [-0.15, 0.0, 1.15]),
    ];
    for (x, y) in [(1.45, 0.80), (1.45, -0.80), (-1.45, 0.80), (-1.45, -0.80)] {
        body.push(PlacedShape {
            pose: Isometry3::from_parts(
                Translation3::new(x, y, 0.33),
                UnitQuaternion::from_euler_angles(std::f64::consts::FRAC_PI_2, 0.0, 0.0),
            ),
            geometry: Geometry::Cylinder {
                radius: 0.33,
                half_length: 0.11,
            },
        });
    }
    body
}

/// The trunk lid to left quarter panel gap, seen from 0.12 m above (tool z down, tool x across
/// the seam), roll free.
fn trunk_quarter_left() -> PlanTarget {
    let (n, seam) = (Vector3::z(), Vector3::x());
    let x = n.cross(&seam).normalize();
    let z = -n;
    let y = z.cross(&x);
    let rot = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    PlanTarget {
        id: "trunk_quarter_left_gap".into(),
        scanner_pose_in_world: Isometry3::from_parts(
            Translation3::new(-1.80, 0.84, 0.95 + 0.12),
            UnitQuaternion::from_rotation_matrix(&rot),
        ),
        roll_free: true,
        dwell_s: 2.0,
    }
}

fn problem(settings: PlannerSettings) -> PlanningProblem {
    let mut p = PlanningProblem::new(
        vec![trunk_quarter_left()],
        sedan(),
        Pose2::new(-3.8, 2.2, 0.0),
        Pose2::new(-3.8, -2.2, 0.0),
        settings,
    );
    p.flange_from_scanner = planner::synthetic::flange_from_scanner();
    p
}

/// Whether the stance's arm angles re-solve, warm-started, at the trial's hold tolerance
/// (0.02 mm, 0.2 mrad) after the base moves by `sway_m` along each of its axes or turns by
/// `sway_rad`, either way: what the robot's arm does while its base sways during the hold.
fn holds_under_sway(
    arm: &ArmModel,
    target: &PlanTarget,
    centre: [f64; 2],
    yaw_rad: f64,
    q: &[f64],
    sway_m: f64,
    sway_rad: f64,
) -> bool {
    let base = arm.world_from_base(centre, yaw_rad);
    let settings = IkSettings {
        max_iterations: 150,
        max_restarts: 0,
        position_tolerance_m: 2e-5,
        orientation_tolerance_rad: 2e-4,
        ..IkSettings::default()
    };
    let mut moves = Vec::new();
    for d in [Vector3::<f64>::x(), Vector3::y(), Vector3::z()] {
        for s in [sway_m, -sway_m] {
            moves.push(base * Isometry3::translation(s * d.x, s * d.y, s * d.z));
        }
    }
    for s in [sway_rad, -sway_rad] {
        moves.push(base * Isometry3::rotation(Vector3::z() * s));
    }
    // A failed re-solve is retried with the joints on a limit held there, as the arm's hold does.
    let chain = arm.chain();
    let on_limit: Vec<bool> = (0..q.len())
        .map(|k| q[k] <= chain.lower_rad[k] + 1e-9 || q[k] >= chain.upper_rad[k] - 1e-9)
        .collect();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    moves.iter().all(|b| {
        let ik = arm.ik_target(target, b);
        let mut solve = |locked: Option<&[bool]>| {
            chain
                .solve(&ik, q, locked, &settings, &mut rng)
                .is_ok_and(|r| r.success)
        };
        solve(None) || (on_limit.contains(&true) && solve(Some(&on_limit)))
    })
}

#[test]
fn trunk_seam_stance_keeps_the_target_in_reach_under_sway() {
    let model = robot::kuavo_4pro().unwrap();
    let target = trunk_quarter_left();
    let stance_of = |settings: PlannerSettings| {
        let p = problem(settings);
        let plan = plan_with_model(&p, &model, Method::Naive, &|_| {}).unwrap();
        let arm = ArmModel::new(&model, &p).unwrap();
        let st = plan.stances.stances[0].clone();
        let holds = holds_under_sway(
            &arm,
            &target,
            st.centre_m,
            st.yaw_rad,
            &st.arm_q_rad[0],
            0.015,
            0.02,
        );
        eprintln!(
            "margin {} m: stance ({:.3}, {:.3}) yaw {:.3} radius {:.3} holds {holds}, \
             targets without margin {}",
            p.settings.reach_margin_m,
            st.centre_m[0],
            st.centre_m[1],
            st.yaw_rad,
            st.tolerance_radius_m,
            plan.stats.targets_without_margin
        );
        (holds, plan.stats.targets_without_margin)
    };
    // Without the margin: the first heading that reaches the seam at all, a sliver of cells on
    // the edge of reach whose stance loses the target under 1.5 cm of sway.
    let off = PlannerSettings {
        reach_margin_m: 0.0,
        reach_margin_rad: 0.0,
        ..PlannerSettings::default()
    };
    assert_eq!(stance_of(off), (false, 0));
    // With the default margin the stance holds it.
    assert_eq!(stance_of(PlannerSettings::default()), (true, 0));
}

#[test]
fn reach_margin_is_validated() {
    for (m, a) in [(-0.01, 0.02), (0.015, f64::NAN), (0.5, 0.02), (0.015, 1.0)] {
        let s = PlannerSettings {
            reach_margin_m: m,
            reach_margin_rad: a,
            ..PlannerSettings::default()
        };
        let bad: Vec<&str> = s.validate().into_iter().map(|(f, _)| f).collect();
        assert!(
            bad.iter().any(|f| f.starts_with("reach_margin")),
            "{m} m, {a} rad: {bad:?}"
        );
    }
    assert!(PlannerSettings::default().validate().is_empty());
}
