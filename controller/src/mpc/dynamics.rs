//! The discrete centroidal model of one node, eq. (momentrate) linearised about the reference and
//! integrated by explicit Euler over `dt`:
//!
//! ```text
//! theta+ = theta + dt R_z(yaw_ref)^T I_w^-1 h          (small roll and pitch)
//! r+     = r + dt rdot
//! h+     = h + dt sum_i ((c_i - r_ref) x f_i + tau_i)  eq. (planning_con8)
//! rdot+  = rdot + dt (sum_i f_i / M + g)               eq. (planning_con9)
//! ```
//!
//! with `I_w = R_z(yaw_ref) I_heading R_z(yaw_ref)^T`. So `x+ = A x + B u + d`.

use super::problem::{NU, NX, layout};
use crate::foothold::rot_z;
use robot::math::{Matrix3, Vector3, skew};
use robot::{Data, Model};

/// `x+ = A x + B u + d` for one node.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct NodeDynamics {
    /// State matrix, `NX x NX`, row-major.
    pub a: [[f64; NX]; NX],
    /// Input matrix, `NX x NU`, row-major.
    pub b: [[f64; NU]; NX],
    /// Affine term (gravity), `NX`.
    pub d: [f64; NX],
}

/// The node's dynamics about reference yaw `yaw_ref_rad` and CoM `r_ref_m`, with feet at
/// `feet_m` (the wrench's application points).
pub(crate) fn node_dynamics(
    mass_kg: f64,
    inertia_in_heading: &Matrix3<f64>,
    yaw_ref_rad: f64,
    r_ref_m: &Vector3<f64>,
    feet_m: &[Vector3<f64>; 2],
    gravity_mps2: &Vector3<f64>,
    dt_s: f64,
) -> NodeDynamics {
    let mut a = [[0.0; NX]; NX];
    let mut b = [[0.0; NU]; NX];
    let mut d = [0.0; NX];
    for (i, row) in a.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    let rz = rot_z(yaw_ref_rad);
    let iw = rz * inertia_in_heading * rz.transpose();
    let iw_inv = iw.try_inverse().unwrap_or_else(Matrix3::identity);
    let th = rz.transpose() * iw_inv * dt_s;
    for r in 0..3 {
        for c in 0..3 {
            a[layout::THETA + r][layout::H + c] = th[(r, c)];
        }
        a[layout::POS + r][layout::VEL + r] = dt_s;
        d[layout::VEL + r] = gravity_mps2[r] * dt_s;
    }
    for (foot, c) in feet_m.iter().enumerate() {
        let arm = skew(&(c - r_ref_m)) * dt_s;
        for r in 0..3 {
            for k in 0..3 {
                b[layout::H + r][layout::force(foot) + k] = arm[(r, k)];
            }
            b[layout::H + r][layout::torque(foot) + r] = dt_s;
            b[layout::VEL + r][layout::force(foot) + r] = dt_s / mass_kg;
        }
    }
    NodeDynamics { a, b, d }
}

/// Locked (composite rigid-body) inertia of the whole robot about point `com_m`, world axes:
/// `sum_i R_i I_i R_i^T + m_i (|d_i|^2 1 - d_i d_i^T)`, `d_i = c_i - com`. Requires forward
/// kinematics on `data`.
pub(crate) fn locked_inertia_about(
    model: &Model,
    data: &Data,
    com_m: &Vector3<f64>,
) -> Matrix3<f64> {
    let mut out = Matrix3::zeros();
    for (i, body) in model.bodies.iter().enumerate() {
        let pose = &data.world_from_body[i];
        let r = pose.rotation.to_rotation_matrix().into_inner();
        let c = pose
            .transform_point(&body.inertia.com_in_body.into())
            .coords;
        let dv = c - com_m;
        out += r * body.inertia.inertia_about_com * r.transpose()
            + (Matrix3::identity() * dv.norm_squared() - dv * dv.transpose())
                * body.inertia.mass_kg;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn standing_wrench_balances_gravity() {
        let m = 50.0;
        let feet = [Vector3::new(0.0, 0.1, 0.0), Vector3::new(0.0, -0.1, 0.0)];
        let r = Vector3::new(0.0, 0.0, 0.8);
        let g = Vector3::new(0.0, 0.0, -9.81);
        let dynm = node_dynamics(m, &Matrix3::identity(), 0.0, &r, &feet, &g, 0.05);
        let mut u = [0.0; NU];
        u[layout::force(0) + 2] = m * 9.81 / 2.0;
        u[layout::force(1) + 2] = m * 9.81 / 2.0;
        let mut x = [0.0; NX];
        x[layout::POS + 2] = 0.8;
        for i in 0..NX {
            let xn = dynm.d[i]
                + (0..NX).map(|j| dynm.a[i][j] * x[j]).sum::<f64>()
                + (0..NU).map(|j| dynm.b[i][j] * u[j]).sum::<f64>();
            assert!((xn - x[i]).abs() < 1e-12, "{i}: {xn}");
        }
    }

    #[test]
    fn locked_inertia_of_the_robot_is_plausible() {
        let model = robot::kuavo_4pro().unwrap();
        let mut data = Data::new(&model);
        let mut q = robot::neutral(&model);
        q[2] = 0.88;
        let com = robot::center_of_mass(&model, &mut data, q.as_slice()).unwrap();
        let i = locked_inertia_about(&model, &data, &com);
        assert!((i - i.transpose()).norm() < 1e-9);
        // A 50 kg, 1.5 m tall body: roll/pitch inertia a few kg m^2, yaw well below.
        assert!(i[(0, 0)] > 2.0 && i[(0, 0)] < 12.0, "{i}");
        assert!(i[(2, 2)] < i[(0, 0)]);
        assert!(i.symmetric_eigen().eigenvalues.min() > 0.0);
    }
}
