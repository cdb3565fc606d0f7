use robot::*;
#[test]
fn smoke() {
    let m = kuavo_4pro().unwrap();
    println!(
        "mass {} nj {} bodies {} frames {}",
        m.total_mass_kg(),
        m.n_joints(),
        m.bodies.len(),
        m.frames.len()
    );
    for j in &m.joints {
        print!("{} ", j.name);
    }
    println!();
    let mut d = Data::new(&m);
    let q = neutral(&m);
    forward_kinematics(&m, &mut d, q.as_slice()).unwrap();
    for name in [
        "zarm_r7_end_effector",
        "ll_foot_toe",
        "camera",
        "r_foot_heel",
    ] {
        let f = m.frame_id(name).unwrap();
        println!(
            "{name} {:?}",
            d.world_from_frame[f].translation.vector.as_slice()
        );
    }
    let c = center_of_mass(&m, &mut d, q.as_slice()).unwrap();
    println!("com {:?}", c.as_slice());
}
