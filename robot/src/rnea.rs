//! Recursive Newton-Euler Algorithm: inverse dynamics of the floating-base tree.

use crate::data::Data;
use crate::error::Error;
use crate::kinematics::forward_kinematics_unchecked;
use crate::math::{DVector, Vector6};
use crate::model::Model;
use crate::spatial::{
    force_to_parent, inertia_times_motion, motion_cross_force, motion_cross_motion, motion_to_child,
};

/// Inverse dynamics by the Recursive Newton-Euler Algorithm (Featherstone, *Rigid Body Dynamics
/// Algorithms*, sec. 5.3): `tau = M(q) a + h(q, v)`, with no external forces.
///
/// `tau[0..6]` is the wrench the floating base would need (base coordinates, linear first) and
/// `tau[6..]` the joint torques. Holding the base fixed at its pose means `v[0..6] = a[0..6] = 0`.
/// Fills `data.tau`, `data.v`, `data.a`, `data.f` and the kinematics.
pub fn rnea<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    v: &[f64],
    a: &[f64],
) -> Result<&'d DVector<f64>, Error> {
    model.check_sizes(q, Some(v), Some(a))?;
    forward_kinematics_unchecked(model, data, q);
    // Gravity enters as an upward acceleration of the base (Featherstone's trick).
    let g_in_base = data.world_from_body[0]
        .rotation
        .inverse_transform_vector(&model.gravity);
    data.v[0] = Vector6::from_column_slice(&v[0..6]);
    let mut a0 = Vector6::from_column_slice(&a[0..6]);
    for k in 0..3 {
        a0[k] -= g_in_base[k];
    }
    data.a[0] = a0;
    data.f[0] = inertia_times_motion(&model.bodies[0].inertia, &data.a[0])
        + motion_cross_force(
            &data.v[0],
            &inertia_times_motion(&model.bodies[0].inertia, &data.v[0]),
        );
    for i in 1..model.bodies.len() {
        let b = &model.bodies[i];
        let j = &model.joints[b.joint.expect("joint")];
        let p = b.parent.expect("parent");
        let s = Vector6::new(0.0, 0.0, 0.0, j.axis.x, j.axis.y, j.axis.z);
        let x = &data.parent_from_body[i];
        let vj = s * v[j.idx_v];
        let vi = motion_to_child(x, &data.v[p]) + vj;
        let ai = motion_to_child(x, &data.a[p]) + s * a[j.idx_v] + motion_cross_motion(&vi, &vj);
        let h = inertia_times_motion(&b.inertia, &vi);
        data.f[i] = inertia_times_motion(&b.inertia, &ai) + motion_cross_force(&vi, &h);
        data.v[i] = vi;
        data.a[i] = ai;
    }
    for i in (1..model.bodies.len()).rev() {
        let b = &model.bodies[i];
        let j = &model.joints[b.joint.expect("joint")];
        let p = b.parent.expect("parent");
        data.tau[j.idx_v] =
            j.axis.x * data.f[i][3] + j.axis.y * data.f[i][4] + j.axis.z * data.f[i][5];
        let fp = force_to_parent(&data.parent_from_body[i], &data.f[i]);
        data.f[p] += fp;
    }
    for k in 0..6 {
        data.tau[k] = data.f[0][k];
    }
    Ok(&data.tau)
}

/// Nonlinear effects `h(q, v) = C(q, v) v + g(q)`: RNEA with zero acceleration.
pub fn nonlinear_effects<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    v: &[f64],
) -> Result<&'d DVector<f64>, Error> {
    let zeros = vec![0.0; model.nv];
    rnea(model, data, q, v, &zeros)
}

/// Generalized gravity `g(q)`: RNEA with zero velocity and acceleration.
pub fn generalized_gravity<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
) -> Result<&'d DVector<f64>, Error> {
    let zeros = vec![0.0; model.nv];
    rnea(model, data, q, &zeros, &zeros)
}
