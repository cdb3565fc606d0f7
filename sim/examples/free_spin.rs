//! Zero gravity, no contacts: a spinning robot's centre of mass must move at constant velocity.
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let model = robot::kuavo_4pro()?;
    let settings = sim::SimSettings {
        gravity_mps2: robot::math::Vector3::zeros(),
        ..Default::default()
    };
    let mut world = sim::SimWorld::new(&model, &settings)?;
    let mut q = robot::neutral(&model);
    q[2] = 3.0;
    let mut v = vec![0.0; model.nv];
    v[4] = 1.0;
    world.set_configuration(q.as_slice(), &v)?;
    let cmds = vec![robot::JointCommand::default(); model.n_joints()];
    let mut prev = world.robot_center_of_mass();
    for i in 0..1000 {
        world.step(&cmds)?;
        let c = world.robot_center_of_mass();
        if i % 100 == 0 {
            println!(
                "t {:.3} com {:.6?} vel {:.6?}",
                world.time_s(),
                c.as_slice(),
                ((c - prev) / settings.dt_s).as_slice()
            );
        }
        prev = c;
    }
    Ok(())
}
