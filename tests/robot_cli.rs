//! `inspect robot check|eval` against the library.

use std::process::Command;

fn inspect() -> Command {
    Command::new(env!("CARGO_BIN_EXE_inspect"))
}

#[test]
fn check_json_lists_26_joints_and_50_kg() {
    let out = inspect()
        .args(["robot", "check", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["actuated_dofs"], 26);
    assert!((v["total_mass_kg"].as_f64().unwrap() - 50.0).abs() < 1e-9);
    let joints = v["joints"].as_array().unwrap();
    assert_eq!(joints.len(), 26);
    assert_eq!(joints[3]["name"], "leg_l4_joint");
    assert_eq!(joints[3]["effort"], 130.0);
}

#[test]
fn eval_matches_the_library_and_rejects_unknown_joints() {
    let dir = std::env::temp_dir().join(format!("inspect-robot-eval-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let input = dir.join("q.json");
    std::fs::write(
        &input,
        r#"[{"base_xyz":[0.1,0.2,0.78],"base_quat_xyzw":[0,0,0.3826834323650898,0.9238795325112867],
            "q":{"leg_l3_joint":-0.4,"leg_l4_joint":0.8,"zarm_r1_joint":-0.5},
            "qd":{"leg_l4_joint":0.3},"qdd":{"zarm_r4_joint":1.0}}]"#,
    )
    .unwrap();
    let out = inspect()
        .args(["robot", "eval", "--input"])
        .arg(&input)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let r = &v[0];
    let m = robot::kuavo_4pro().unwrap();
    let mut d = robot::Data::new(&m);
    let mut q = robot::neutral(&m);
    q.as_mut_slice()[0..7].copy_from_slice(&[
        0.1,
        0.2,
        0.78,
        0.0,
        0.0,
        0.3826834323650898,
        0.9238795325112867,
    ]);
    q[m.joints[m.joint_id("leg_l3_joint").unwrap()].idx_q] = -0.4;
    q[m.joints[m.joint_id("leg_l4_joint").unwrap()].idx_q] = 0.8;
    q[m.joints[m.joint_id("zarm_r1_joint").unwrap()].idx_q] = -0.5;
    let mut qd = robot::math::DVector::zeros(m.nv);
    qd[m.joints[m.joint_id("leg_l4_joint").unwrap()].idx_v] = 0.3;
    let mut qdd = robot::math::DVector::zeros(m.nv);
    qdd[m.joints[m.joint_id("zarm_r4_joint").unwrap()].idx_v] = 1.0;
    let tau = robot::rnea(&m, &mut d, q.as_slice(), qd.as_slice(), qdd.as_slice())
        .unwrap()
        .clone();
    let tau_cli = r["tau"].as_array().unwrap();
    assert_eq!(tau_cli.len(), 26);
    for (k, j) in m.joints.iter().enumerate() {
        assert!((tau_cli[k].as_f64().unwrap() - tau[j.idx_v]).abs() < 1e-9);
    }
    let hand = &r["frames"]["zarm_r7_end_effector"]["xyz"];
    let f = m.frame_id("zarm_r7_end_effector").unwrap();
    for k in 0..3 {
        assert!(
            (hand[k].as_f64().unwrap() - d.world_from_frame[f].translation.vector[k]).abs() < 1e-12
        );
    }
    let mm = &r["mass_matrix"];
    assert_eq!(mm.as_array().unwrap().len(), 26);
    assert_eq!(mm[3][2], mm[2][3]);
    assert!((r["total_mass_kg"].as_f64().unwrap() - 50.0).abs() < 1e-9);

    std::fs::write(&input, r#"[{"q":{"not_a_joint":1.0}}]"#).unwrap();
    let out = inspect()
        .args(["robot", "eval", "--input"])
        .arg(&input)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not_a_joint"));
    assert!(out.stdout.is_empty(), "nothing is printed on failure");
    std::fs::remove_dir_all(&dir).ok();
}
