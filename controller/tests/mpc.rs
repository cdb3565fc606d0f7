//! MPC solves on fixture problems: standing balance, walking contact plans, constraint residuals,
//! in-place updates against rebuilding.

use controller::mpc::constraints::{cop, friction_cone, zero_wrench};
use controller::mpc::problem::{fixture, layout};
use controller::mpc::{MpcSettings, MpcSolver, MpcStatus};

#[test]
fn standing_solve_balances_the_weight() {
    let settings = MpcSettings::default();
    let mut solver = MpcSolver::new(settings.clone()).unwrap();
    let p = fixture(&settings, false, 0.0, 0.0);
    let sol = solver.solve(&p).unwrap();
    assert_eq!(sol.status, MpcStatus::Solved);
    let mg = 50.0 * 9.81;
    for k in 0..settings.horizon_nodes {
        let fz = sol.wrench(k, 0)[2] + sol.wrench(k, 1)[2];
        assert!((fz - mg).abs() < 1e-3 * mg, "node {k}: {fz}");
        // Symmetric stance: equal shares.
        assert!((sol.wrench(k, 0)[2] - sol.wrench(k, 1)[2]).abs() < 1.0);
    }
    // The predicted state stays at the reference.
    for x in &sol.states {
        assert!((x[layout::POS + 2] - 0.8).abs() < 1e-4);
        assert!(x[layout::VEL].abs() < 1e-4);
    }
}

#[test]
fn walking_solve_obeys_cone_swing_and_cop() {
    let settings = MpcSettings::default();
    let mut solver = MpcSolver::new(settings.clone()).unwrap();
    let mut swing_nodes = 0;
    for tick in 0..60 {
        let t = tick as f64 * 0.02;
        let p = fixture(&settings, true, 0.3, t);
        let sol = solver.solve(&p).unwrap();
        assert!(sol.status.is_solved(), "tick {tick}: {:?}", sol.status);
        for (k, node) in p.nodes.iter().enumerate() {
            for foot in 0..2 {
                let w = sol.wrench(k, foot);
                let f = w.fixed_rows::<3>(0).into_owned();
                if node.contact[foot] {
                    assert!(
                        friction_cone::residual(&f, settings.mu) <= 1e-6 * (1.0 + f.z),
                        "cone {k} {foot}"
                    );
                    if f.z > 1.0 {
                        let (cx, cy) = cop::centre_of_pressure_m(&w, 0.0).unwrap();
                        assert!(
                            cx.abs() <= settings.sole_half_length_m * settings.cop_margin + 1e-4
                        );
                        assert!(
                            cy.abs() <= settings.sole_half_width_m * settings.cop_margin + 1e-4
                        );
                    }
                } else {
                    swing_nodes += 1;
                    assert!(zero_wrench::magnitude(&w) < 1e-4, "swing wrench {w}");
                }
            }
        }
    }
    assert!(swing_nodes > 100);
}

#[test]
fn in_place_updates_match_rebuilding() {
    let settings = MpcSettings::default();
    let mut persistent = MpcSolver::new(settings.clone()).unwrap();
    let mut rebuild = MpcSolver::new(MpcSettings {
        rebuild_each_solve: true,
        ..settings.clone()
    })
    .unwrap();
    for tick in 0..30 {
        let p = fixture(&settings, true, 0.2, tick as f64 * 0.02);
        let a = persistent.solve(&p).unwrap();
        let b = rebuild.solve(&p).unwrap();
        assert!(a.status.is_solved() && b.status.is_solved());
        let fa = a.wrench(0, 0)[2] + a.wrench(0, 1)[2];
        let fb = b.wrench(0, 0)[2] + b.wrench(0, 1)[2];
        assert!(
            (fa - fb).abs() < 1e-2 * (1.0 + fb.abs()),
            "tick {tick}: {fa} vs {fb}"
        );
    }
}

#[test]
fn wrong_node_count_is_an_error() {
    let settings = MpcSettings::default();
    let mut solver = MpcSolver::new(settings.clone()).unwrap();
    let mut p = fixture(&settings, false, 0.0, 0.0);
    p.nodes.pop();
    assert!(solver.solve(&p).is_err());
    assert!(
        MpcSolver::new(MpcSettings {
            horizon_nodes: 1,
            ..settings
        })
        .is_err()
    );
}

#[test]
fn forward_command_from_rest_pushes_forward() {
    let settings = MpcSettings::default();
    let mut solver = MpcSolver::new(settings.clone()).unwrap();
    let mut p = fixture(&settings, false, 0.3, 0.0);
    p.x0[layout::VEL] = 0.0;
    let sol = solver.solve(&p).unwrap();
    let fx: Vec<f64> = (0..settings.horizon_nodes)
        .map(|k| sol.wrench(k, 0)[0] + sol.wrench(k, 1)[0])
        .collect();
    eprintln!("fx {fx:?}");
    // The plan accelerates forward over the horizon (the force ramps up; it does not push back).
    assert!(
        fx.iter().all(|f| *f > -5.0),
        "backward push in the plan: {fx:?}"
    );
    assert!(fx[fx.len() / 2] > 10.0);
    let vx_end = sol.states.last().unwrap()[layout::VEL];
    eprintln!("vx_end {vx_end}");
    assert!(vx_end > 0.1, "predicted final velocity {vx_end}");
}

#[test]
fn an_ankle_budget_bounds_the_planned_ankle_torques() {
    use controller::mpc::constraints::ankle_torque::{AnkleTorqueLimits, ankle_torques_nm};
    // Kuavo's sole centre from the ankle: 0.0488 m ahead and 0.0595 m below. Carrying the weight
    // at the sole centre alone takes about 24 N m of ankle pitch; a 20 N m budget must move the
    // centre of pressure back.
    let lim = AnkleTorqueLimits {
        budget_nm: 25.0,
        margin: 0.8,
        sole_from_ankle_m: [[0.0488, 0.0, -0.0595]; 2],
    };
    let worst = |settings: &MpcSettings| {
        let mut solver = MpcSolver::new(settings.clone()).unwrap();
        let mut worst: f64 = 0.0;
        for tick in 0..50 {
            let p = fixture(settings, true, 0.3, tick as f64 * 0.02);
            let sol = solver.solve(&p).unwrap();
            assert!(sol.status.is_solved(), "tick {tick}: {:?}", sol.status);
            for k in 0..p.nodes.len() {
                for foot in 0..2 {
                    let w = sol.wrench(k, foot);
                    let (roll, pitch) =
                        ankle_torques_nm(&w, p.nodes[k].foot_yaw_rad[foot], foot, &lim);
                    worst = worst.max(roll.abs() + pitch.abs());
                }
            }
        }
        worst
    };
    let free = worst(&MpcSettings::default());
    let bounded = worst(&MpcSettings {
        ankle_torque: Some(lim),
        ..MpcSettings::default()
    });
    assert!(free > 22.0, "without the budget: {free}");
    assert!(bounded <= 20.0 + 1e-3, "with a 20 N m budget: {bounded}");
}
