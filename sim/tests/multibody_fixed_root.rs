//! The vendored Rapier's multibody dynamics (`vendor/rapier3d-f64/PATCHED.md`) on multibodies with
//! a fixed root. The robot's root is free, but a fixed-base arm is a multibody like this: the
//! mass matrix skips links with no degree of freedom on their path, and the tree factorization
//! starts below a root without any. (The earlier sparse-product patch panicked here.)

use sim::rapier::prelude::*;

const DT_S: f64 = 0.001;
const G_MPS2: f64 = 9.81;
const BALL_RADIUS_M: f64 = 0.05;

/// A world with gravity along -y, 1 ms steps, and a fixed root body at the origin.
fn world_with_fixed_root() -> (PhysicsWorld, RigidBodyHandle) {
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(0.0, -G_MPS2, 0.0);
    world.integration_parameters.dt = DT_S;
    let root = world.insert_body(RigidBodyBuilder::fixed());
    (world, root)
}

/// A link: a ball of `BALL_RADIUS_M` (density 1000) at `at`, hinged to `parent` about z at
/// `pivot` (both world, the parent's frame is the world's at the start).
fn add_link(
    world: &mut PhysicsWorld,
    parent: RigidBodyHandle,
    parent_at: Vector,
    pivot: Vector,
    at: Vector,
) -> RigidBodyHandle {
    let (link, _) = world.insert(
        RigidBodyBuilder::dynamic().translation(at).can_sleep(false),
        ColliderBuilder::ball(BALL_RADIUS_M).density(1000.0),
    );
    world.insert_multibody_joint(
        parent,
        link,
        RevoluteJointBuilder::new(Vector::new(0.0, 0.0, 1.0))
            .local_anchor1(pivot - parent_at)
            .local_anchor2(pivot - at),
    );
    link
}

#[test]
fn fixed_root_pendulum_swings_with_its_small_angle_period() {
    let (mut world, root) = world_with_fixed_root();
    let length_m = 1.0;
    let theta0 = 5f64.to_radians();
    let at = Vector::new(length_m * theta0.sin(), -length_m * theta0.cos(), 0.0);
    let bob = add_link(&mut world, root, Vector::ZERO, Vector::ZERO, at);
    // Ball about the pivot: I = m L^2 + 2/5 m r^2, so T = 2 pi sqrt((L^2 + 0.4 r^2) / (g L)).
    let expected_s = std::f64::consts::TAU
        * ((length_m * length_m + 0.4 * BALL_RADIUS_M * BALL_RADIUS_M) / (G_MPS2 * length_m))
            .sqrt();
    // Times the bob crosses x = 0 from + to -: one per period.
    let mut crossings = Vec::new();
    let mut x_prev = world.bodies[bob].translation().x;
    for k in 1..=8000 {
        world.step();
        let x = world.bodies[bob].translation().x;
        assert!(x.is_finite(), "state not finite at step {k}");
        if x_prev > 0.0 && x <= 0.0 {
            // Linear interpolation inside the step.
            crossings.push((k as f64 - 1.0 + x_prev / (x_prev - x)) * DT_S);
        }
        x_prev = x;
    }
    assert!(crossings.len() >= 3, "only {} crossings", crossings.len());
    let periods: Vec<f64> = crossings.windows(2).map(|w| w[1] - w[0]).collect();
    for p in &periods {
        // 5 deg amplitude lengthens the period by about 0.05 %; allow 1 %.
        assert!(
            (p / expected_s - 1.0).abs() < 0.01,
            "period {p:.4} s, expected {expected_s:.4} s"
        );
    }
}

#[test]
fn fixed_root_double_pendulum_does_not_gain_energy() {
    let (mut world, root) = world_with_fixed_root();
    // Both links start horizontal: the most violent swing from rest.
    let a = Vector::new(0.5, 0.0, 0.0);
    let b = Vector::new(1.0, 0.0, 0.0);
    let l1 = add_link(&mut world, root, Vector::ZERO, Vector::ZERO, a);
    let l2 = add_link(&mut world, l1, a, a, b);
    let mass = |h: RigidBodyHandle, w: &PhysicsWorld| w.bodies[h].mass();
    let energy = |w: &PhysicsWorld| -> f64 {
        [l1, l2]
            .iter()
            .map(|&h| {
                let rb = &w.bodies[h];
                let v = rb.linvel().length_squared();
                mass(h, w) * (0.5 * v + G_MPS2 * rb.translation().y)
            })
            .sum()
    };
    let e0 = energy(&world);
    let drop_scale_j = (mass(l1, &world) + mass(l2, &world)) * G_MPS2 * 1.0;
    let mut lowest_tip_y = 0.0f64;
    for k in 1..=3000 {
        world.step();
        let e = energy(&world);
        assert!(e.is_finite(), "energy not finite at step {k}");
        // The ball's spin energy is left out (it only lowers `e`): the check is that the
        // solver does not inject energy.
        assert!(
            e <= e0 + 0.01 * drop_scale_j,
            "energy grew by {:.4} J at step {k}",
            e - e0
        );
        lowest_tip_y = lowest_tip_y.min(world.bodies[l2].translation().y);
    }
    // It did swing: the tip fell most of the way down.
    assert!(
        lowest_tip_y < -0.8,
        "the tip only reached y = {lowest_tip_y:.3} m"
    );
}
