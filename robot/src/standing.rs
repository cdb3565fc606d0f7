//! The nominal standing posture: base upright at a height, both soles flat on the ground under the
//! hips, the centre of mass over the middle of the feet. The simulator starts from it, the planner
//! poses the legs in it for its body collision check, and the controller stands in it.

use crate::math::{DVector, Isometry3, UnitQuaternion, Vector3};
use crate::{Data, Error, IkChain, IkSettings, IkTarget, Model};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Leju's nominal base height when standing, m: the default `base_height_m` of the controller's
/// and the planner's settings and of random scenarios.
pub const NOMINAL_BASE_HEIGHT_M: f64 = 0.78;
/// The sole frames, left then right.
pub const SOLE_FRAMES: [&str; 2] = ["l_sole", "r_sole"];

/// The standing configuration: base upright at `base_height_m` above the ground, both soles flat on
/// the plane z = 0 (lowest foot-box corner exactly at 0, so nothing overlaps the ground), feet under
/// the hips laterally and shifted fore-aft so that the whole-body centre of mass is above the
/// midpoint of the sole centres; arms at zero. Legs by damped-least-squares IK from `base_link` to
/// `l_sole` / `r_sole` (seeded, deterministic).
pub fn standing_configuration(model: &Model, base_height_m: f64) -> Result<DVector<f64>, Error> {
    if !(base_height_m.is_finite() && base_height_m > 0.0) {
        return Err(Error::Standing(format!(
            "base height must be finite and > 0, got {base_height_m}"
        )));
    }
    let mut q = crate::neutral(model);
    q[2] = base_height_m;
    let mut data = Data::new(model);
    crate::forward_kinematics(model, &mut data, q.as_slice())?;
    let chains = [
        IkChain::new(model, "base_link", SOLE_FRAMES[0])?,
        IkChain::new(model, "base_link", SOLE_FRAMES[1])?,
    ];
    let base_id = model.frame_id("base_link")?;
    let world_from_base_link = data.world_from_frame[base_id];
    // Sole positions at q = 0 in base_link: lateral offsets of the hips.
    let mut targets: Vec<Vector3<f64>> = SOLE_FRAMES
        .iter()
        .map(|s| {
            let id = model.frame_id(s)?;
            let p = world_from_base_link.inverse() * data.world_from_frame[id];
            Ok(Vector3::new(
                p.translation.x,
                p.translation.y,
                -base_height_m,
            ))
        })
        .collect::<Result<_, Error>>()?;
    let settings = IkSettings {
        max_iterations: 200,
        position_tolerance_m: 1e-9,
        orientation_tolerance_rad: 1e-8,
        ..IkSettings::default()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(0x0051_5741_4e44);
    for _ in 0..6 {
        for (side, chain) in chains.iter().enumerate() {
            // Slightly bent knee as the initial guess: hip pitch, knee, ankle pitch.
            let mut init = vec![0.0; chain.len()];
            for (v, &j) in chain.joints.iter().enumerate() {
                init[v] = q[model.joints[j].idx_q];
                if init[v] == 0.0 {
                    let name = &model.joints[j].name;
                    if name.ends_with("3_joint") {
                        init[v] = -0.4;
                    } else if name.ends_with("4_joint") {
                        init[v] = 0.8;
                    } else if name.ends_with("5_joint") {
                        init[v] = -0.4;
                    }
                }
            }
            // The root frame of the chain is base_link, whose rotation the base pose sets.
            let target = IkTarget::pose(&Isometry3::from_parts(
                targets[side].into(),
                UnitQuaternion::identity(),
            ));
            let r = chain.solve(&target, &init, None, &settings, &mut rng)?;
            if r.position_error_m > 1e-6 || r.orientation_error_rad > 1e-5 {
                return Err(Error::Standing(format!(
                    "leg IK for `{}` failed ({} m, {} rad)",
                    SOLE_FRAMES[side], r.position_error_m, r.orientation_error_rad
                )));
            }
            for (v, &j) in chain.joints.iter().enumerate() {
                q[model.joints[j].idx_q] = r.q[v];
            }
        }
        // Put the CoM over the midpoint of the soles (fore-aft).
        let com = crate::center_of_mass(model, &mut data, q.as_slice())?;
        let mid_x: f64 = SOLE_FRAMES
            .iter()
            .map(|s| Ok(data.world_from_frame[model.frame_id(s)?].translation.x))
            .sum::<Result<f64, Error>>()?
            / 2.0;
        let shift = com.x - mid_x;
        for t in &mut targets {
            t.x += shift;
        }
        if shift.abs() < 1e-9 {
            break;
        }
    }
    // Lowest point of both foot boxes exactly on the ground.
    crate::forward_kinematics(model, &mut data, q.as_slice())?;
    let lowest = lowest_foot_point_z(model, &data)?;
    q[2] -= lowest;
    Ok(q)
}

/// Lowest z of any corner of the two foot boxes, m (after forward kinematics).
pub fn lowest_foot_point_z(model: &Model, data: &Data) -> Result<f64, Error> {
    let mut lowest = f64::INFINITY;
    for s in SOLE_FRAMES {
        let body = model.frames[model.frame_id(s)?].body;
        for c in &model.bodies[body].collisions {
            if let crate::Geometry::Box { half_extents: h } = &c.geometry {
                let pose = data.world_from_body[body] * c.body_from_shape;
                for sx in [-1.0, 1.0] {
                    for sy in [-1.0, 1.0] {
                        for sz in [-1.0, 1.0] {
                            let p = pose * crate::math::Point3::new(sx * h.x, sy * h.y, sz * h.z);
                            lowest = lowest.min(p.z);
                        }
                    }
                }
            }
        }
    }
    if lowest.is_finite() {
        Ok(lowest)
    } else {
        Err(Error::Standing("the sole bodies have no foot boxes".into()))
    }
}
