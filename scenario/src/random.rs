//! Random target sets as the paper generates them (section V.C.1): sample the robot's base in a
//! feasible ring around the vehicle, draw a random arm configuration within the joint limits, and
//! take the scanner pose at the hand as a target. The same seed gives the same targets, bit for
//! bit, so benchmarks at 10..50 targets always see the same instances.
//!
//! Each candidate:
//! 1. base `(x, y)` uniform in the ring whose distance from the body's axis-aligned footprint is in
//!    `[inner_clearance_m, inner_clearance_m + ring_width_m]`; yaw facing the nearest footprint
//!    point plus a uniform offset in `[-yaw_spread_rad, yaw_spread_rad]`; base height
//!    `base_height_m`;
//! 2. the scanner arm's 7 joints uniform within their limits; the scanner pose is
//!    `world_from_base * base_from_hand(q) * hand_from_tool`;
//! 3. rejected when the hand or the scanner is lower than `min_height_m`, closer than
//!    `body_clearance_m` to the vehicle body (or inside it), within `min_reach_m` of the base's
//!    vertical axis (inside the torso), when a collision primitive of the scanner arm (its
//!    corners and centre) comes closer than `arm_clearance_m` to the body, or when the target
//!    fails the scenario checker.

use super::checks::target_problems;
use super::file::DEFAULT_STANDOFF_M;
use super::geometry::{body_bounds, body_signed_distance};
use super::types::{Pose3, Scenario, Target, TargetKind};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use robot::na::Point3;
use robot::na::{Isometry3, Translation3, UnitQuaternion, Vector3};
use robot::standing::NOMINAL_BASE_HEIGHT_M;
use robot::{Data, Geometry, IkChain, Model, PlacedShape, forward_kinematics};

/// Why a random target set could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RandomError {
    /// The robot model or its arm chain could not be built.
    #[error("robot model: {0}")]
    Robot(#[from] robot::Error),
    /// The vehicle has no body to sample around.
    #[error("the vehicle body is empty")]
    EmptyBody,
    /// Too many candidates were rejected.
    #[error("only {produced} of {wanted} targets after {attempts} candidates; loosen the settings")]
    TooManyRejections {
        /// Targets accepted.
        produced: usize,
        /// Targets asked for.
        wanted: usize,
        /// Candidates drawn.
        attempts: usize,
    },
}

/// Settings of the random target generator. Field docs give unit and default.
#[derive(Clone, Debug, PartialEq)]
pub struct RandomSettings {
    /// Number of targets. Default 10.
    pub n_targets: usize,
    /// Seed of every random choice. Default 0.
    pub seed: u64,
    /// Base (pelvis) height, m. Default 0.78 ([`NOMINAL_BASE_HEIGHT_M`]).
    pub base_height_m: f64,
    /// Smallest distance of a base from the body footprint, m. Default 0.4
    /// (the planner's robot half width 0.3 plus its footprint margin 0.1).
    pub inner_clearance_m: f64,
    /// Width of the sampling ring beyond `inner_clearance_m`, m. Default 0.5.
    pub ring_width_m: f64,
    /// Largest yaw offset from facing the car, rad. Default pi/4.
    pub yaw_spread_rad: f64,
    /// Lowest accepted hand and scanner height, m. Default 0.3.
    pub min_height_m: f64,
    /// Smallest clearance of hand and scanner from the body, m. Default 0.05.
    pub body_clearance_m: f64,
    /// Smallest horizontal distance of the hand from the base's vertical axis, m. Default 0.2.
    pub min_reach_m: f64,
    /// Smallest clearance of the arm's collision primitives (sampled at their corners and
    /// centres) from the body, m; negative turns the test off. Default 0.02.
    pub arm_clearance_m: f64,
    /// Standoff written into each target, m. Default 0.12.
    pub standoff_m: f64,
    /// Dwell time written into each target, s. Default 2.0.
    pub dwell_s: f64,
    /// Candidates drawn per requested target before giving up. Default 5000.
    pub max_attempts_per_target: usize,
}

impl Default for RandomSettings {
    fn default() -> Self {
        Self {
            n_targets: 10,
            seed: 0,
            base_height_m: NOMINAL_BASE_HEIGHT_M,
            inner_clearance_m: 0.4,
            ring_width_m: 0.5,
            yaw_spread_rad: std::f64::consts::FRAC_PI_4,
            min_height_m: 0.3,
            body_clearance_m: 0.05,
            min_reach_m: 0.2,
            arm_clearance_m: 0.02,
            standoff_m: DEFAULT_STANDOFF_M,
            dwell_s: 2.0,
            max_attempts_per_target: 5000,
        }
    }
}

impl RandomSettings {
    /// Defaults with `n_targets` and `seed` set.
    pub fn new(n_targets: usize, seed: u64) -> Self {
        Self {
            n_targets,
            seed,
            ..Self::default()
        }
    }
}

/// `n_targets` random targets around `template`'s vehicle (seed `seed`, default settings,
/// the robot model read from the template's URDF): the template with its targets replaced.
pub fn generate(template: &Scenario, n_targets: usize, seed: u64) -> Result<Scenario, RandomError> {
    let model = Model::from_urdf_file(&template.robot.urdf_path)?;
    generate_with(template, &model, &RandomSettings::new(n_targets, seed))
}

/// Distance from `(x, y)` to the rectangle `[lo, hi]` (0 inside) and the nearest point on it.
fn rect_distance(x: f64, y: f64, lo: &Vector3<f64>, hi: &Vector3<f64>) -> (f64, f64, f64) {
    let nx = x.clamp(lo.x, hi.x);
    let ny = y.clamp(lo.y, hi.y);
    (((x - nx).powi(2) + (y - ny).powi(2)).sqrt(), nx, ny)
}

/// Random targets around `template`'s vehicle with explicit `settings` and robot `model`.
pub fn generate_with(
    template: &Scenario,
    model: &Model,
    settings: &RandomSettings,
) -> Result<Scenario, RandomError> {
    let body = template.vehicle_body();
    let (lo, hi) = body_bounds(&body).ok_or(RandomError::EmptyBody)?;
    let chain = IkChain::new(model, "base_link", template.robot.hand_frame())?;
    let hand_from_tool = template.robot.hand_from_tool();
    let mut rng = ChaCha8Rng::seed_from_u64(settings.seed);
    let outer = settings.inner_clearance_m + settings.ring_width_m;
    let mut targets: Vec<Target> = Vec::with_capacity(settings.n_targets);
    let max_attempts = settings
        .max_attempts_per_target
        .saturating_mul(settings.n_targets.max(1));
    let mut attempts = 0usize;
    let mut q = vec![0.0; chain.len()];
    let mut data = Data::new(model);
    while targets.len() < settings.n_targets {
        if attempts >= max_attempts {
            return Err(RandomError::TooManyRejections {
                produced: targets.len(),
                wanted: settings.n_targets,
                attempts,
            });
        }
        attempts += 1;
        // 1. Base pose in the ring.
        let x = rng.gen_range(lo.x - outer..hi.x + outer);
        let y = rng.gen_range(lo.y - outer..hi.y + outer);
        let (d, nx, ny) = rect_distance(x, y, &lo, &hi);
        if !(settings.inner_clearance_m..=outer).contains(&d) {
            continue;
        }
        let facing = (ny - y).atan2(nx - x);
        let yaw = facing + rng.gen_range(-settings.yaw_spread_rad..=settings.yaw_spread_rad);
        let world_from_base = Isometry3::from_parts(
            Translation3::new(x, y, settings.base_height_m),
            UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
        );
        // 2. Random arm configuration within limits.
        for (k, qk) in q.iter_mut().enumerate() {
            *qk = rng.gen_range(chain.lower_rad[k]..=chain.upper_rad[k]);
        }
        let base_from_hand = chain.forward(&q);
        let world_from_hand = world_from_base * base_from_hand;
        let world_from_tool = world_from_hand * hand_from_tool;
        // 3. Rejections.
        let hand = world_from_hand.translation.vector;
        let tool = world_from_tool.translation.vector;
        let reach = (hand.xy() - Vector3::new(x, y, 0.0).xy()).norm();
        if hand.z < settings.min_height_m
            || tool.z < settings.min_height_m
            || reach < settings.min_reach_m
            || body_signed_distance(&body, &hand) < settings.body_clearance_m
            || body_signed_distance(&body, &tool) < settings.body_clearance_m
        {
            continue;
        }
        let normal = -(world_from_tool.rotation * Vector3::z());
        let target = Target {
            id: format!("random_{:02}", targets.len() + 1),
            kind: TargetKind::Flush,
            position: tool - settings.standoff_m * normal,
            normal,
            gap_direction: None,
            standoff_m: settings.standoff_m,
            roll_free: false,
            dwell_s: settings.dwell_s,
            pose: Some(Pose3::from_isometry(&world_from_tool)),
        };
        if !target_problems(&target, Some(&body)).is_empty() {
            continue;
        }
        if settings.arm_clearance_m >= 0.0
            && !arm_clear(
                model,
                &mut data,
                &chain,
                &world_from_base,
                &q,
                &body,
                settings.arm_clearance_m,
            )?
        {
            continue;
        }
        targets.push(target);
    }
    Ok(Scenario {
        targets,
        ..template.clone()
    })
}

/// Corners and centre of a collision primitive's local bounding box, in its own frame.
fn sample_points(geometry: &Geometry) -> Vec<Vector3<f64>> {
    let Some(half) = super::geometry::primitive_half_extents(geometry) else {
        let Geometry::TriMesh { vertices, .. } = geometry else {
            unreachable!("only meshes have no primitive half extents")
        };
        return vertices
            .iter()
            .map(|v| Vector3::new(v[0], v[1], v[2]))
            .collect();
    };
    let mut out = vec![Vector3::zeros()];
    for i in 0..8 {
        out.push(Vector3::new(
            if i & 1 == 0 { -half.x } else { half.x },
            if i & 2 == 0 { -half.y } else { half.y },
            if i & 4 == 0 { -half.z } else { half.z },
        ));
    }
    out
}

/// Whether every collision primitive of the chain's bodies keeps `clearance_m` from `body` with
/// the base at `world_from_base` and the chain at `q_chain`.
fn arm_clear(
    model: &Model,
    data: &mut Data,
    chain: &IkChain,
    world_from_base: &Isometry3<f64>,
    q_chain: &[f64],
    body: &[PlacedShape],
    clearance_m: f64,
) -> Result<bool, RandomError> {
    let mut q = robot::configuration::neutral(model);
    robot::configuration::set_base_pose(q.as_mut_slice(), world_from_base);
    for (k, &j) in chain.joints.iter().enumerate() {
        q[model.joints[j].idx_q] = q_chain[k];
    }
    forward_kinematics(model, data, q.as_slice())?;
    for &j in &chain.joints {
        let b = model.joints[j].body;
        for c in &model.bodies[b].collisions {
            let world_from_shape = data.world_from_body[b] * c.body_from_shape;
            for p in sample_points(&c.geometry) {
                let w = (world_from_shape * Point3::from(p)).coords;
                if body_signed_distance(body, &w) < clearance_m {
                    return Ok(false);
                }
            }
        }
    }
    Ok(true)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arm_clearance_sees_a_box_at_the_hanging_hand() {
        let model = robot::kuavo_4pro().unwrap();
        let chain = IkChain::new(&model, "base_link", "zarm_r7_end_effector").unwrap();
        let mut data = Data::new(&model);
        let base = Isometry3::translation(1.0, 2.0, 0.78);
        let q = vec![0.0; chain.len()];
        let hand = (base * chain.forward(&q)).translation.vector;
        let block = |at: Vector3<f64>| PlacedShape {
            pose: Isometry3::translation(at.x, at.y, at.z),
            geometry: Geometry::Box {
                half_extents: Vector3::repeat(0.1),
            },
        };
        let hit = [block(hand)];
        let far = [block(hand + Vector3::new(0.0, -1.0, 0.0))];
        assert!(!arm_clear(&model, &mut data, &chain, &base, &q, &hit, 0.02).unwrap());
        assert!(arm_clear(&model, &mut data, &chain, &base, &q, &far, 0.02).unwrap());
    }

    #[test]
    fn rect_distance_is_zero_inside_and_euclidean_outside() {
        let lo = Vector3::new(-1.0, -1.0, 0.0);
        let hi = Vector3::new(1.0, 1.0, 0.0);
        assert_eq!(rect_distance(0.5, 0.0, &lo, &hi).0, 0.0);
        assert!((rect_distance(4.0, 5.0, &lo, &hi).0 - 5.0).abs() < 1e-12);
        assert_eq!(rect_distance(0.0, 3.0, &lo, &hi), (2.0, 0.0, 1.0));
    }
}
