//! Centre of mass and its Jacobian.

use crate::data::Data;
use crate::error::Error;
use crate::kinematics::{forward_kinematics_unchecked, joint_axis_in_world};
use crate::math::{Matrix3xX, Vector3, skew};
use crate::model::Model;

/// Centre of mass of the whole robot in the world: `r = sum_i m_i c_i / M`. Runs forward
/// kinematics and fills `data.com`.
pub fn center_of_mass(model: &Model, data: &mut Data, q: &[f64]) -> Result<Vector3<f64>, Error> {
    model.check_sizes(q, None, None)?;
    forward_kinematics_unchecked(model, data, q);
    data.com = com_after_fk(model, data);
    Ok(data.com)
}

pub(crate) fn com_after_fk(model: &Model, data: &Data) -> Vector3<f64> {
    let mut sum = Vector3::zeros();
    let mut m = 0.0;
    for (i, b) in model.bodies.iter().enumerate() {
        let c = data.world_from_body[i].transform_point(&b.inertia.com_in_body.into());
        sum += c.coords * b.inertia.mass_kg;
        m += b.inertia.mass_kg;
    }
    sum / m
}

/// CoM Jacobian `J_com` (3 x nv), `rdot = J_com v`: the mass-weighted mean of the bodies' CoM point
/// Jacobians. Runs forward kinematics; fills `data.com` and `data.jcom`.
pub fn com_jacobian<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
) -> Result<&'d Matrix3xX<f64>, Error> {
    model.check_sizes(q, None, None)?;
    forward_kinematics_unchecked(model, data, q);
    let nb = model.bodies.len();
    // Backward pass: subtree mass and mass-weighted CoM sum.
    let mut sub_m = vec![0.0; nb];
    let mut sub_mc = vec![Vector3::zeros(); nb];
    for i in (0..nb).rev() {
        let b = &model.bodies[i];
        let c = data.world_from_body[i].transform_point(&b.inertia.com_in_body.into());
        sub_m[i] += b.inertia.mass_kg;
        sub_mc[i] += c.coords * b.inertia.mass_kg;
        if let Some(p) = b.parent {
            sub_m[p] += sub_m[i];
            let s = sub_mc[i];
            sub_mc[p] += s;
        }
    }
    let total = sub_m[0];
    let com = sub_mc[0] / total;
    data.com = com;
    let mut jc = std::mem::take(&mut data.jcom);
    jc.fill(0.0);
    let base = &data.world_from_body[0];
    let r0 = base.rotation.to_rotation_matrix().into_inner();
    jc.fixed_view_mut::<3, 3>(0, 0).copy_from(&r0);
    jc.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(-skew(&(com - base.translation.vector)) * r0));
    for i in 1..nb {
        let (z, o) = joint_axis_in_world(model, data, i);
        let col = z.cross(&(sub_mc[i] - o * sub_m[i])) / total;
        let v = model.joints[model.bodies[i].joint.expect("joint")].idx_v;
        jc.column_mut(v).copy_from(&col);
    }
    data.jcom = jc;
    Ok(&data.jcom)
}
