//! The nominal standing pose and the static torques that hold it.
//!
//! Static equilibrium of the floating base, `g(q) = S^T tau + J_L^T f_L + J_R^T f_R` (the
//! equation of motion with `v = a = 0`, paper eq. (momentrate) at rest): the six base rows fix the
//! foot wrenches up to the internal forces between the feet; we take the weighted minimum-norm
//! split, then the joint rows give the torques.

use crate::error::Error;
use robot::math::{DMatrix, DVector, Vector6};
use robot::{Data, Model, ReferenceFrame};

pub use robot::standing::{NOMINAL_BASE_HEIGHT_M, SOLE_FRAMES};

/// The standing configuration: base upright at `base_height_m` above the ground, both soles flat on
/// the plane z = 0 (lowest foot-box corner exactly at 0, so nothing overlaps the ground), feet under
/// the hips laterally and shifted fore-aft so that the whole-body centre of mass is above the
/// midpoint of the sole centres; arms at zero ([`robot::standing::standing_configuration`]).
pub fn standing_configuration(model: &Model, base_height_m: f64) -> Result<DVector<f64>, Error> {
    if !(base_height_m.is_finite() && base_height_m > 0.0) {
        return Err(Error::InvalidSetting {
            name: "base_height_m",
            value: base_height_m,
            reason: "must be finite and > 0",
        });
    }
    Ok(robot::standing::standing_configuration(
        model,
        base_height_m,
    )?)
}

/// Lowest z of any corner of the two foot boxes, m (after forward kinematics).
pub fn lowest_foot_point_z(model: &Model, data: &Data) -> Result<f64, Error> {
    Ok(robot::standing::lowest_foot_point_z(model, data)?)
}

/// Static torques and foot wrenches that hold configuration `q` at rest on both feet.
#[derive(Clone, Debug, PartialEq)]
pub struct StaticStance {
    /// Joint torques, model joint order, N m.
    pub tau_nm: DVector<f64>,
    /// Ground wrench on each foot, world axes, moment about the sole centre, `[left, right]`.
    pub foot_wrenches_in_world: [Vector6<f64>; 2],
}

/// Solves static equilibrium on both feet at configuration `q` (size `nq`): the foot wrenches that
/// carry the base's share of gravity with the least weighted norm (moments weighted by
/// `1 / (0.1 m)^2` against forces), then `tau = g_j(q) - J_L,j^T f_L - J_R,j^T f_R`, with
/// `g(q)` from RNEA (`robot::generalized_gravity`) and the sole Jacobians in world-aligned axes.
pub fn static_standing_torques(model: &Model, q: &[f64]) -> Result<StaticStance, Error> {
    let mut data = Data::new(model);
    let g = robot::generalized_gravity(model, &mut data, q)?.clone();
    let jl = robot::frame_jacobian(
        model,
        &data,
        model.frame_id(SOLE_FRAMES[0])?,
        ReferenceFrame::LocalWorldAligned,
    )?;
    let jr = robot::frame_jacobian(
        model,
        &data,
        model.frame_id(SOLE_FRAMES[1])?,
        ReferenceFrame::LocalWorldAligned,
    )?;
    // A f = g_base with A = [J_L,b^T  J_R,b^T] (6 x 12).
    let mut a = DMatrix::zeros(6, 12);
    a.view_mut((0, 0), (6, 6))
        .copy_from(&jl.columns(0, 6).transpose());
    a.view_mut((0, 6), (6, 6))
        .copy_from(&jr.columns(0, 6).transpose());
    let moment_weight = 1.0 / (0.1 * 0.1);
    let w_inv = DVector::from_fn(12, |i, _| if i % 6 < 3 { 1.0 } else { 1.0 / moment_weight });
    let a_winv = DMatrix::from_fn(6, 12, |r, c| a[(r, c)] * w_inv[c]);
    let gram = &a_winv * a.transpose();
    let gb = g.rows(0, 6).into_owned();
    let y = gram
        .lu()
        .solve(&gb)
        .ok_or_else(|| Error::Model("singular stance: the feet cannot carry the base".into()))?;
    let f = a_winv.transpose() * y;
    let fl = Vector6::from_iterator(f.rows(0, 6).iter().copied());
    let fr = Vector6::from_iterator(f.rows(6, 6).iter().copied());
    let tau_full = &g - jl.transpose() * fl - jr.transpose() * fr;
    let mut tau = DVector::zeros(model.n_joints());
    for (k, j) in model.joints.iter().enumerate() {
        tau[k] = tau_full[j.idx_v];
    }
    Ok(StaticStance {
        tau_nm: tau,
        foot_wrenches_in_world: [fl, fr],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn standing_pose_has_flat_soles_at_ground_and_nominal_height() {
        let m = robot::kuavo_4pro().unwrap();
        let q = standing_configuration(&m, NOMINAL_BASE_HEIGHT_M).unwrap();
        assert!(
            (q[2] - NOMINAL_BASE_HEIGHT_M).abs() < 1e-5,
            "base z {}",
            q[2]
        );
        let mut d = Data::new(&m);
        robot::forward_kinematics(&m, &mut d, q.as_slice()).unwrap();
        assert!(lowest_foot_point_z(&m, &d).unwrap().abs() < 1e-12);
        for s in SOLE_FRAMES {
            let p = d.world_from_frame[m.frame_id(s).unwrap()];
            assert!(p.translation.z.abs() < 1e-5);
            assert!(
                p.rotation.angle() < 1e-5,
                "{s} tilted by {}",
                p.rotation.angle()
            );
        }
        // Knees bent forward (Kuavo's knee angle is positive).
        assert!(q[m.joints[m.joint_id("leg_l4_joint").unwrap()].idx_q] > 0.1);
        let com = robot::center_of_mass(&m, &mut d, q.as_slice()).unwrap();
        let mid = (d.world_from_frame[m.frame_id("l_sole").unwrap()]
            .translation
            .vector
            + d.world_from_frame[m.frame_id("r_sole").unwrap()]
                .translation
                .vector)
            / 2.0;
        assert!(
            (com.x - mid.x).abs() < 1e-6,
            "com x {} mid {}",
            com.x,
            mid.x
        );
    }

    #[test]
    fn static_torques_balance_gravity() {
        let m = robot::kuavo_4pro().unwrap();
        let q = standing_configuration(&m, NOMINAL_BASE_HEIGHT_M).unwrap();
        let s = static_standing_torques(&m, q.as_slice()).unwrap();
        let fz = s.foot_wrenches_in_world[0][2] + s.foot_wrenches_in_world[1][2];
        let mg = m.total_mass_kg() * robot::math::GRAVITY_MPS2;
        assert!((fz - mg).abs() < 1e-6 * mg, "fz {fz} mg {mg}");
        // Horizontal forces vanish (no internal squeeze in the minimum-norm split).
        for f in &s.foot_wrenches_in_world {
            assert!(f[0].abs() < 1e-6 && f[1].abs() < 1e-6, "{f}");
        }
        // The knees carry real load.
        let knee = s.tau_nm[m.joint_id("leg_l4_joint").unwrap()];
        assert!(knee.abs() > 5.0, "knee {knee}");
    }
}
