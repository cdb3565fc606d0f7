//! The shipped Kuavo 4Pro model against the numbers of Leju's URDF.

use robot::{Data, forward_kinematics, kuavo_4pro, neutral};

#[test]
fn total_mass_is_exactly_50_kg_and_26_joints_are_actuated() {
    let m = kuavo_4pro().unwrap();
    assert!(
        (m.total_mass_kg() - 50.0).abs() < 1e-9,
        "mass {}",
        m.total_mass_kg()
    );
    assert_eq!(m.n_joints(), 26);
    assert_eq!(m.nq, 33);
    assert_eq!(m.nv, 32);
    let names: Vec<&str> = m.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(
        &names[..6],
        [
            "leg_l1_joint",
            "leg_l2_joint",
            "leg_l3_joint",
            "leg_l4_joint",
            "leg_l5_joint",
            "leg_l6_joint"
        ]
    );
    assert_eq!(names[25], "zarm_r7_joint");
    assert!(
        names.iter().all(|n| !n.starts_with("zhead")),
        "head joints must be fixed"
    );
}

#[test]
fn effort_limits_are_leju_wbc_limits() {
    let m = kuavo_4pro().unwrap();
    let legs = [120.0, 20.0, 75.0, 130.0, 60.0, 60.0];
    for (k, e) in legs.iter().enumerate() {
        assert_eq!(m.joints[k].effort_nm, *e);
        assert_eq!(m.joints[6 + k].effort_nm, *e);
    }
    for j in &m.joints[12..] {
        assert_eq!(j.effort_nm, 60.0);
    }
}

#[test]
fn every_frame_at_zero_matches_the_original_urdf() {
    let m = kuavo_4pro().unwrap();
    let mut d = Data::new(&m);
    forward_kinematics(&m, &mut d, neutral(&m).as_slice()).unwrap();
    let text = include_str!("data/frames_at_zero.txt");
    let mut checked = 0;
    for line in text.lines().skip(1) {
        let parts: Vec<&str> = line.split_whitespace().collect();
        if parts.len() != 4 || parts[0] == "dummy_link" {
            continue;
        }
        let Ok(vals) = parts[1..]
            .iter()
            .map(|s| s.parse::<f64>())
            .collect::<Result<Vec<_>, _>>()
        else {
            continue;
        };
        let f = m
            .frame_id(parts[0])
            .unwrap_or_else(|_| panic!("frame {} missing", parts[0]));
        let p = d.world_from_frame[f].translation.vector;
        for k in 0..3 {
            assert!(
                (p[k] - vals[k]).abs() < 1e-5,
                "{}: {:?} vs {:?}",
                parts[0],
                p,
                vals
            );
        }
        checked += 1;
    }
    assert_eq!(
        checked, 46,
        "every link of the original URDF but its dummy root is a frame"
    );
}

#[test]
fn soles_are_0_0595_m_below_the_ankles_and_feet_are_boxes() {
    let m = kuavo_4pro().unwrap();
    for (sole, ankle) in [("l_sole", "leg_l6_link"), ("r_sole", "leg_r6_link")] {
        let f = &m.frames[m.frame_id(sole).unwrap()];
        let b = &m.bodies[f.body];
        assert_eq!(b.name, ankle);
        assert!((f.body_from_frame.translation.vector.z + 0.0595).abs() < 1e-12);
        let c = &b.collisions[0];
        match c.geometry {
            robot::Geometry::Box { half_extents } => {
                let bottom = c.body_from_shape.translation.vector.z - half_extents.z;
                assert!((bottom + 0.0595).abs() < 1e-9, "sole at {bottom}");
                let x0 = c.body_from_shape.translation.vector.x - half_extents.x;
                let x1 = c.body_from_shape.translation.vector.x + half_extents.x;
                assert!(
                    (x0 + 0.0732).abs() < 1e-9 && (x1 - 0.1708).abs() < 1e-9,
                    "{x0}..{x1}"
                );
                assert!((2.0 * half_extents.y - 0.100).abs() < 1e-12);
            }
            ref g => panic!("foot is {g:?}"),
        }
    }
}
