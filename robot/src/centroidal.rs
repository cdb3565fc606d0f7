//! Centroidal momentum matrix and centroidal momentum (Orin, Goswami and Lee, 2013).

use crate::com::com_after_fk;
use crate::crba::composite_inertias;
use crate::data::Data;
use crate::error::Error;
use crate::kinematics::forward_kinematics_unchecked;
use crate::math::{Isometry3, Matrix6xX, Vector6};
use crate::model::Model;
use crate::spatial::force_to_parent;

/// Centroidal momentum matrix `A_q(q)` (6 x nv) of paper eq. (cmcal): `H = [M rdot; h] = A_q(q) v`,
/// with `h` the angular momentum about the CoM, both in world axes. Column block of each joint is
/// the momentum of its subtree for a unit joint rate, `X*_{G<-i} I^c_i S_i`.
/// Fills `data.ag`, `data.com` and `data.composite_inertia`.
pub fn centroidal_momentum_matrix<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
) -> Result<&'d Matrix6xX<f64>, Error> {
    model.check_sizes(q, None, None)?;
    forward_kinematics_unchecked(model, data, q);
    composite_inertias(model, data);
    let com = com_after_fk(model, data);
    data.com = com;
    let g_from = |pose: &Isometry3<f64>| {
        let mut x = *pose;
        x.translation.vector -= com;
        x
    };
    let x0 = g_from(&data.world_from_body[0]);
    for c in 0..6 {
        let col = data.composite_inertia[0].column(c).into_owned();
        data.ag.column_mut(c).copy_from(&force_to_parent(&x0, &col));
    }
    for i in 1..model.bodies.len() {
        let j = &model.joints[model.bodies[i].joint.expect("joint")];
        let s = Vector6::new(0.0, 0.0, 0.0, j.axis.x, j.axis.y, j.axis.z);
        let h = data.composite_inertia[i] * s;
        let xi = g_from(&data.world_from_body[i]);
        data.ag
            .column_mut(j.idx_v)
            .copy_from(&force_to_parent(&xi, &h));
    }
    Ok(&data.ag)
}

/// Centroidal momentum `H = A_q(q) v` (linear first, about the CoM, world axes). Fills `data.hg`.
pub fn centroidal_momentum(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
) -> Result<Vector6<f64>, Error> {
    model.check_sizes(q, Some(v), None)?;
    centroidal_momentum_matrix(model, data, q)?;
    data.hg = &data.ag * nalgebra::DVector::from_column_slice(v);
    Ok(data.hg)
}
