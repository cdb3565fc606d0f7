//! Spatial algebra (Featherstone, *Rigid Body Dynamics Algorithms*, ch. 2), linear-first.
//!
//! A motion vector is `[v; omega]` (velocity of the frame origin, angular velocity), a force vector
//! `[f; n]` (force, moment about the frame origin). `a_from_b` maps coordinates in `b` to `a`.

use crate::math::{Isometry3, Matrix3, Matrix6, Vector3, Vector6, skew};
use crate::model::Inertia;

#[inline]
fn lin(x: &Vector6<f64>) -> Vector3<f64> {
    Vector3::new(x[0], x[1], x[2])
}
#[inline]
fn ang(x: &Vector6<f64>) -> Vector3<f64> {
    Vector3::new(x[3], x[4], x[5])
}
#[inline]
fn join(a: Vector3<f64>, b: Vector3<f64>) -> Vector6<f64> {
    Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
}

/// Motion vector given in `b`, expressed in `a`.
#[inline]
pub fn motion_to_parent(a_from_b: &Isometry3<f64>, m: &Vector6<f64>) -> Vector6<f64> {
    let w = a_from_b.rotation * ang(m);
    let v = a_from_b.rotation * lin(m) + a_from_b.translation.vector.cross(&w);
    join(v, w)
}

/// Motion vector given in `a`, expressed in `b`.
#[inline]
pub fn motion_to_child(a_from_b: &Isometry3<f64>, m: &Vector6<f64>) -> Vector6<f64> {
    let wa = ang(m);
    let va = lin(m) + wa.cross(&a_from_b.translation.vector);
    join(
        a_from_b.rotation.inverse_transform_vector(&va),
        a_from_b.rotation.inverse_transform_vector(&wa),
    )
}

/// Force vector given in `b`, expressed in `a`.
#[inline]
pub fn force_to_parent(a_from_b: &Isometry3<f64>, f: &Vector6<f64>) -> Vector6<f64> {
    let fa = a_from_b.rotation * lin(f);
    let na = a_from_b.rotation * ang(f) + a_from_b.translation.vector.cross(&fa);
    join(fa, na)
}

/// Spatial cross product for motions, `m1 x m2`.
#[inline]
pub fn motion_cross_motion(m1: &Vector6<f64>, m2: &Vector6<f64>) -> Vector6<f64> {
    let (v1, w1, v2, w2) = (lin(m1), ang(m1), lin(m2), ang(m2));
    join(w1.cross(&v2) + v1.cross(&w2), w1.cross(&w2))
}

/// Spatial cross product of a motion with a force, `m x* f`.
#[inline]
pub fn motion_cross_force(m: &Vector6<f64>, f: &Vector6<f64>) -> Vector6<f64> {
    let (v, w, fl, fa) = (lin(m), ang(m), lin(f), ang(f));
    join(w.cross(&fl), w.cross(&fa) + v.cross(&fl))
}

/// Momentum `I m` of a body with inertia `inertia` moving with spatial velocity `m` (same frame).
#[inline]
pub fn inertia_times_motion(inertia: &Inertia, m: &Vector6<f64>) -> Vector6<f64> {
    let (v, w) = (lin(m), ang(m));
    let c = inertia.com_in_body;
    let p = inertia.mass_kg * (v + w.cross(&c));
    let h = inertia.inertia_about_com * w + c.cross(&p);
    join(p, h)
}

/// The 6x6 spatial inertia matrix, `[[m 1, -m [c]x], [m [c]x, I_c - m [c]x [c]x]]`.
pub fn inertia_matrix(inertia: &Inertia) -> Matrix6<f64> {
    let m = inertia.mass_kg;
    let cx = skew(&inertia.com_in_body);
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * m));
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-m * cx));
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(m * cx));
    out.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(inertia.inertia_about_com - m * cx * cx));
    out
}

/// The 6x6 matrix that maps force vectors given in `b` to `a` (`X*`, the inverse transpose of the
/// motion transform `b <- a`).
pub fn force_transform_matrix(a_from_b: &Isometry3<f64>) -> Matrix6<f64> {
    let r = a_from_b.rotation.to_rotation_matrix().into_inner();
    let px = skew(&a_from_b.translation.vector);
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(px * r));
    out.fixed_view_mut::<3, 3>(3, 3).copy_from(&r);
    out
}
