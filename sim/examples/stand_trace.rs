//! Prints a time trace of a stand (CoM, sole, base pitch, ankle PD torque), for tuning the gains.
//! Usage: `stand_trace [seconds] [dt_s] [leg_kp] [mode] [leg_kd] [ankle_kp] [ankle_kd]`, where
//! `mode` is `explicit` (PD computed from the measured state and sent as feed-forward torque) or
//! anything else (Rapier's implicit motor). Defaults: 2 s, 1 ms, the `HoldGains` defaults.
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let seconds: f64 = args.get(1).map_or(Ok(2.0), |s| s.parse())?;
    let dt: f64 = args.get(2).map_or(Ok(0.001), |s| s.parse())?;
    let d = sim::stand::HoldGains::default();
    let kp: f64 = args.get(3).map_or(Ok(d.leg_kp_nm_per_rad), |s| s.parse())?;
    let model = robot::kuavo_4pro()?;
    let settings = sim::SimSettings {
        dt_s: dt,
        ..Default::default()
    };
    let mut world = sim::SimWorld::new(&model, &settings)?;
    let q = sim::standing_configuration(&model, sim::NOMINAL_BASE_HEIGHT_M)?;
    let st = sim::static_standing_torques(&model, q.as_slice())?;
    println!(
        "static wrenches {:.3?} {:.3?}",
        st.foot_wrenches_in_world[0].as_slice(),
        st.foot_wrenches_in_world[1].as_slice()
    );
    let num = |i: usize, d: f64| args.get(i).and_then(|a| a.parse().ok()).unwrap_or(d);
    let gains = sim::stand::HoldGains {
        leg_kp_nm_per_rad: kp,
        leg_kd_nm_s_per_rad: num(5, d.leg_kd_nm_s_per_rad),
        ankle_kp_nm_per_rad: num(6, d.ankle_kp_nm_per_rad),
        ankle_kd_nm_s_per_rad: num(7, d.ankle_kd_nm_s_per_rad),
        ..Default::default()
    };
    let cmds = sim::stand::hold_commands(&model, q.as_slice(), &st, &gains);
    world.set_configuration(q.as_slice(), &vec![0.0; model.nv])?;
    let explicit = args.get(4).is_some_and(|a| a == "explicit");
    let n = (seconds / dt).round() as usize;
    let every = ((0.1 / dt).round() as usize).max(1);
    for i in 0..n {
        let s = if explicit {
            let st = world.state().clone();
            let c: Vec<robot::JointCommand> = cmds
                .iter()
                .enumerate()
                .map(|(k, c)| robot::JointCommand {
                    tau_ff_nm: c.torque_nm(st.q[7 + k], st.v[6 + k]),
                    ..Default::default()
                })
                .collect();
            world.step(&c)?.clone()
        } else {
            world.step(&cmds)?.clone()
        };
        if i % every == 0 || i < 5 {
            let b = s.world_from_base();
            let (_, pitch, _) = b.rotation.euler_angles();
            println!(
                "t {:.3} com_x {:.5} sole_x {:.5} z {:.5} pitch {:.4} deg fz {:.1} {:.1} pd_ankle {:.3} pd_knee {:.3} vx {:.5}",
                s.t_s,
                world.robot_center_of_mass().x,
                s.feet[0].world_from_sole.translation.x,
                s.q[2],
                pitch.to_degrees(),
                s.feet[0].wrench_in_world[2],
                s.feet[1].wrench_in_world[2],
                s.tau_pd_nm[4],
                s.tau_pd_nm[3],
                s.v[0]
            );
        }
    }
    Ok(())
}
