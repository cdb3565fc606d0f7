//! Operations on configurations: `q` lives on SE(3) x R^n, so velocities are never added to it by hand.

use crate::kinematics::base_pose;
use crate::math::{
    DVector, Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3, Vector6, skew,
};
use crate::model::Model;
use rand::Rng;

/// The neutral configuration: base at the world origin, identity orientation, all joints at 0.
pub fn neutral(model: &Model) -> DVector<f64> {
    let mut q = DVector::zeros(model.nq);
    q[6] = 1.0;
    q
}

/// Writes a base pose into `q[0..7]`.
pub fn set_base_pose(q: &mut [f64], pose: &Isometry3<f64>) {
    let t = pose.translation.vector;
    let r = pose.rotation.quaternion();
    q[0..7].copy_from_slice(&[t.x, t.y, t.z, r.i, r.j, r.k, r.w]);
}

/// SE(3) exponential of a local twist `[v; omega]` (linear first).
pub fn exp_se3(xi: &Vector6<f64>) -> Isometry3<f64> {
    let v = Vector3::new(xi[0], xi[1], xi[2]);
    let w = Vector3::new(xi[3], xi[4], xi[5]);
    let theta = w.norm();
    let wx = skew(&w);
    let (a, b) = if theta < 1e-6 {
        (
            0.5 - theta * theta / 24.0,
            1.0 / 6.0 - theta * theta / 120.0,
        )
    } else {
        (
            (1.0 - theta.cos()) / (theta * theta),
            (theta - theta.sin()) / (theta * theta * theta),
        )
    };
    let vm = Matrix3::identity() + wx * a + wx * wx * b;
    Isometry3::from_parts(
        Translation3::from(vm * v),
        UnitQuaternion::from_scaled_axis(w),
    )
}

/// SE(3) logarithm: the local twist `xi` with `exp_se3(xi) = pose`.
pub fn log_se3(pose: &Isometry3<f64>) -> Vector6<f64> {
    let w = pose.rotation.scaled_axis();
    let theta = w.norm();
    let wx = skew(&w);
    let vinv = if theta < 1e-6 {
        Matrix3::identity() - wx * 0.5 + wx * wx / 12.0
    } else {
        let half = theta / 2.0;
        Matrix3::identity() - wx * 0.5
            + wx * wx * ((1.0 - half * half.cos() / half.sin()) / (theta * theta))
    };
    let v = vinv * pose.translation.vector;
    Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z)
}

/// `q (+) v`: integrates velocity `v` over unit time from `q` (base by the SE(3) exponential of the
/// local twist, joints by addition).
pub fn integrate(model: &Model, q: &[f64], v: &[f64]) -> DVector<f64> {
    let mut out = DVector::from_column_slice(q);
    let pose = base_pose(q) * exp_se3(&Vector6::from_column_slice(&v[0..6]));
    set_base_pose(out.as_mut_slice(), &pose);
    for j in &model.joints {
        out[j.idx_q] += v[j.idx_v];
    }
    out
}

/// `q1 (-) q0`: the velocity that takes `q0` to `q1` in unit time (inverse of [`integrate`]).
pub fn difference(model: &Model, q0: &[f64], q1: &[f64]) -> DVector<f64> {
    let mut v = DVector::zeros(model.nv);
    let rel = base_pose(q0).inverse() * base_pose(q1);
    v.rows_mut(0, 6).copy_from(&log_se3(&rel));
    for j in &model.joints {
        v[j.idx_v] = q1[j.idx_q] - q0[j.idx_q];
    }
    v
}

/// A random configuration: joints uniform within their limits (+-pi for unbounded ones), base
/// position uniform in the unit cube around the origin and a uniformly random orientation.
pub fn random_configuration(model: &Model, rng: &mut impl Rng) -> DVector<f64> {
    let mut q = neutral(model);
    for k in 0..3 {
        q[k] = rng.gen_range(-1.0..1.0);
    }
    // Uniform unit quaternion (Shoemake).
    let (u1, u2, u3): (f64, f64, f64) = (rng.r#gen(), rng.r#gen(), rng.r#gen());
    let tau = std::f64::consts::TAU;
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    q[3] = a * (tau * u2).sin();
    q[4] = a * (tau * u2).cos();
    q[5] = b * (tau * u3).sin();
    q[6] = b * (tau * u3).cos();
    for j in &model.joints {
        let (lo, hi) = finite_limits(j.lower_rad, j.upper_rad);
        q[j.idx_q] = if hi > lo { rng.gen_range(lo..hi) } else { lo };
    }
    q
}

pub(crate) fn finite_limits(lo: f64, hi: f64) -> (f64, f64) {
    (
        if lo.is_finite() {
            lo
        } else {
            -std::f64::consts::PI
        },
        if hi.is_finite() {
            hi
        } else {
            std::f64::consts::PI
        },
    )
}
