//! Stands the Kuavo 4Pro and prints the stand report's figures.
//! Usage: `stand [seconds] [dt_s] [substeps]`.
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let seconds: f64 = args.get(1).map_or(Ok(2.0), |s| s.parse())?;
    let dt: f64 = args.get(2).map_or(Ok(0.001), |s| s.parse())?;
    let substeps: usize = args.get(3).map_or(Ok(1), |s| s.parse())?;
    let model = robot::kuavo_4pro()?;
    let settings = sim::SimSettings {
        dt_s: dt,
        substeps,
        ..Default::default()
    };
    let mut world = sim::SimWorld::new(&model, &settings)?;
    let q = sim::standing_configuration(&model, sim::NOMINAL_BASE_HEIGHT_M)?;
    world.set_configuration(q.as_slice(), &vec![0.0; model.nv])?;
    let mut d = robot::Data::new(&model);
    let com = robot::center_of_mass(&model, &mut d, q.as_slice())?;
    println!(
        "mass rapier {:.6} model {:.6} kg; com rapier {:.6?} model {:.6?}",
        world.robot_mass_kg(),
        model.total_mass_kg(),
        world.robot_center_of_mass().as_slice(),
        com.as_slice()
    );
    let st = sim::static_standing_torques(&model, q.as_slice())?;
    println!("ff {:.3?}", st.tau_nm.as_slice());
    let r = sim::stand::run_stand(&mut world, &q, &Default::default(), seconds, None)?;
    let s = &r.final_state;
    println!(
        "drift {:.3} mm (change {:.3}), slip {:.4} mm, sole tilt {:.3} deg, base tilt {:.3} deg, fz/mg {:.5}, pd/ff {:.4}, fell {}, max tau frac {:.3}, rtf {:.2}",
        r.base_height_drift_m * 1e3,
        r.base_height_change_m * 1e3,
        r.foot_slip_m * 1e3,
        r.sole_tilt_deg,
        r.base_tilt_deg,
        r.vertical_force_ratio,
        r.pd_to_ff_ratio,
        r.fell,
        r.max_torque_fraction,
        r.real_time_factor
    );
    for f in &s.feet {
        println!(
            "  wrench {:.3?} n {} cop {:.4?} sole {:.4?}",
            f.wrench_in_world.as_slice(),
            f.n_points,
            f.cop_in_world.map(|c| [c.x, c.y, c.z]),
            f.world_from_sole.translation.vector.as_slice()
        );
    }
    println!("  tau_pd {:.3?}", s.tau_pd_nm.as_slice());
    println!("  com end {:.5?}", world.robot_center_of_mass().as_slice());
    Ok(())
}
