//! Round trip and sedan checks: a parsed scenario serialises back to an equivalent file, and the
//! shipped sedan is what the issue asks for.

use robot::na::{Point3, Vector3};
use scenario::{Scenario, TargetKind, random, sedan_dts14_path};

#[test]
fn sedan_round_trips_through_toml() {
    let path = sedan_dts14_path();
    let a = Scenario::load(&path).expect("sedan is valid");
    let text = a.to_toml_string();
    let b = Scenario::parse_str(&text, "roundtrip.toml", path.parent().unwrap())
        .unwrap_or_else(|e| panic!("{e}\n{text}"));
    assert_eq!(a, b);
    // Serialising again is a fixpoint.
    assert_eq!(text, b.to_toml_string());
}

/// A written scenario holds only the settings that differ from the defaults: a file made from a
/// template keeps following the defaults (the route's time model among them) where the template
/// did, and still reads back equal.
#[test]
fn written_settings_are_the_overrides_only() {
    let path = sedan_dts14_path();
    let mut a = Scenario::load(&path).unwrap();
    // The sedan leaves the sensors at their defaults: no `[sensors]` written.
    assert!(
        !a.to_toml_string().contains("[sensors"),
        "{}",
        a.to_toml_string()
    );
    a.controller.max_vx_mps = 0.3;
    a.planner.time_model.leg_overhead_s = 1.25;
    a.sensors.noise_scale = 2.0;
    a.sensors.latency_s = 0.005;
    a.sensors.estimator.attitude_kp_per_s = 3.0;
    let text = a.to_toml_string();
    assert!(
        text.contains("[sensors]\nlatency_s = 0.005\nnoise_scale = 2.0\n"),
        "{text}"
    );
    assert!(
        text.contains("[sensors.estimator]\nattitude_kp_per_s = 3.0\n"),
        "{text}"
    );
    assert!(text.contains("[controller]\nmax_vx_mps = 0.3\n"), "{text}");
    assert!(
        text.contains("[planner.time_model]\nleg_overhead_s = 1.25\n"),
        "{text}"
    );
    for default_key in [
        "stop_cost_s",
        "grid_cell_m",
        "leg_motion_scale",
        "mpc_rate_hz",
        "tracker_rate_hz",
        "attitude_ki_per_s2",
    ] {
        assert!(
            !text.contains(default_key),
            "{default_key} written:\n{text}"
        );
    }
    let b = Scenario::parse_str(&text, "overrides.toml", path.parent().unwrap())
        .unwrap_or_else(|e| panic!("{e}\n{text}"));
    assert_eq!(a, b);
}

#[test]
fn random_scenario_round_trips_through_toml() {
    let path = sedan_dts14_path();
    let sedan = Scenario::load(&path).unwrap();
    let a = random::generate(&sedan, 12, 7).unwrap();
    let text = a.to_toml_string();
    let b = Scenario::parse_str(&text, "random.toml", path.parent().unwrap())
        .unwrap_or_else(|e| panic!("{e}\n{text}"));
    assert_eq!(a, b);
    for (t, u) in a.targets.iter().zip(&b.targets) {
        assert!(
            (t.scanner_pose().to_homogeneous() - u.scanner_pose().to_homogeneous()).norm() < 1e-12
        );
    }
}

#[test]
fn sedan_has_14_targets_of_realistic_size_and_placement() {
    let s = Scenario::load(sedan_dts14_path()).unwrap();
    assert_eq!(s.targets.len(), 14);
    let (lo, hi) = s.body_bounds();
    let ext = hi - lo;
    assert!(
        (ext.x - 4.8).abs() < 0.1 && (ext.y - 1.85).abs() < 0.05 && (ext.z - 1.45).abs() < 0.05,
        "{ext}"
    );
    assert!(lo.z.abs() < 1e-9, "on the ground");
    let count =
        |f: &dyn Fn(&Vector3<f64>) -> bool| s.targets.iter().filter(|t| f(&t.normal)).count();
    assert!(
        count(&|n| n.y > 0.5) >= 3 && count(&|n| n.y < -0.5) >= 3,
        "both sides"
    );
    assert!(
        count(&|n| n.x > 0.5) >= 2 && count(&|n| n.x < -0.5) >= 2,
        "front and rear"
    );
    assert!(s.targets.iter().any(|t| t.kind == TargetKind::Flush));
    for t in &s.targets {
        assert!(
            (0.6..=1.3).contains(&t.position.z),
            "{} at z {}",
            t.id,
            t.position.z
        );
        assert!((0.10..=0.15).contains(&t.standoff_m));
    }
}

/// A proxy for reachability: from some base pose 0.4-0.9 m out from the panel along the normal
/// (outside the inflated footprint), the right shoulder is within 0.65 m of the hand position
/// the scanner pose requires (the Kuavo arm reaches ~0.7 m).
#[test]
fn sedan_targets_are_within_arm_reach_of_a_standing_robot() {
    let s = Scenario::load(sedan_dts14_path()).unwrap();
    let (lo, hi) = s.body_bounds();
    let tool_inv = s.robot.hand_from_tool().inverse();
    // Right shoulder (zarm_r1_link) in base_link, from kuavo/frames_at_zero.txt; base at 0.78 m.
    let shoulder_in_base = Vector3::new(-0.0175, -0.2927, 0.4245);
    for t in &s.targets {
        let hand = (t.scanner_pose() * tool_inv).translation.vector;
        let mut best = f64::INFINITY;
        let n2 = Vector3::new(t.normal.x, t.normal.y, 0.0);
        // Top-surface targets: stand beside the car, outward from the nearest side.
        let out = if n2.norm() > 0.5 {
            n2.normalize()
        } else {
            Vector3::new(0.0, t.position.y.signum(), 0.0)
        };
        for k in 0..=10 {
            let d = 0.4 + 0.05 * k as f64;
            let base_xy = t.position + d * out;
            let (dx, dy) = (
                (base_xy.x - base_xy.x.clamp(lo.x, hi.x)).abs(),
                (base_xy.y - base_xy.y.clamp(lo.y, hi.y)).abs(),
            );
            if dx.hypot(dy) < 0.4 {
                continue;
            }
            for j in 0..72 {
                let yaw = j as f64 * std::f64::consts::TAU / 72.0;
                let iso = robot::na::Isometry3::new(
                    Vector3::new(base_xy.x, base_xy.y, 0.78),
                    Vector3::new(0.0, 0.0, yaw),
                );
                let shoulder = iso * Point3::from(shoulder_in_base);
                best = best.min((shoulder.coords - hand).norm());
            }
        }
        assert!(
            best < 0.65,
            "{}: nearest shoulder {best:.3} m from the hand",
            t.id
        );
    }
}

#[test]
fn random_targets_are_deterministic_and_valid() {
    let sedan = Scenario::load(sedan_dts14_path()).unwrap();
    let a = random::generate(&sedan, 30, 11).unwrap();
    let b = random::generate(&sedan, 30, 11).unwrap();
    assert_eq!(a, b);
    let c = random::generate(&sedan, 30, 12).unwrap();
    assert_ne!(a.targets, c.targets);
    let body = a.vehicle_body();
    for t in &a.targets {
        let p = t.scanner_pose().translation.vector;
        assert!(p.z >= 0.3);
        assert!(scenario::geometry::body_signed_distance(&body, &p) >= 0.05);
    }
}
