//! The one seam between Rapier's glam math types and the workspace's nalgebra types.

use rapier3d_f64::math::{Matrix, Pose, Rotation, Vector};
use robot::math::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};

/// nalgebra vector -> glam vector.
#[inline]
pub fn to_glam(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

/// glam vector -> nalgebra vector.
#[inline]
pub fn from_glam(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// nalgebra unit quaternion -> glam quaternion.
#[inline]
pub fn rot_to_glam(r: &UnitQuaternion<f64>) -> Rotation {
    let q = r.quaternion();
    Rotation::from_xyzw(q.i, q.j, q.k, q.w)
}

/// glam quaternion -> nalgebra unit quaternion (renormalised).
#[inline]
pub fn rot_from_glam(r: Rotation) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(robot::na::Quaternion::new(r.w, r.x, r.y, r.z))
}

/// nalgebra isometry -> Rapier pose.
#[inline]
pub fn pose_to_glam(iso: &Isometry3<f64>) -> Pose {
    Pose::from_parts(to_glam(&iso.translation.vector), rot_to_glam(&iso.rotation))
}

/// Rapier pose -> nalgebra isometry.
#[inline]
pub fn pose_from_glam(p: &Pose) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(from_glam(p.translation)),
        rot_from_glam(p.rotation),
    )
}

/// nalgebra 3x3 matrix -> glam 3x3 matrix.
#[inline]
pub fn mat3_to_glam(m: &Matrix3<f64>) -> Matrix {
    // Both are column-major.
    Matrix::from_cols_slice(m.as_slice())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pose_round_trip_is_exact_up_to_rounding() {
        let iso = Isometry3::from_parts(
            Translation3::new(0.1, -0.2, 0.78),
            UnitQuaternion::from_euler_angles(0.1, -0.3, 1.2),
        );
        let back = pose_from_glam(&pose_to_glam(&iso));
        assert!((back.translation.vector - iso.translation.vector).norm() < 1e-15);
        assert!(back.rotation.angle_to(&iso.rotation) < 1e-12);
        let p = Vector3::new(0.3, 0.4, -0.5);
        let a = iso * robot::math::Point3::from(p);
        let b = pose_to_glam(&iso).transform_point(to_glam(&p));
        assert!((a.coords - from_glam(b)).norm() < 1e-15);
    }

    #[test]
    fn matrix_layout_matches() {
        let m = Matrix3::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0);
        let g = mat3_to_glam(&m);
        let v = Vector3::new(0.5, -1.0, 2.0);
        assert_eq!(from_glam(g * to_glam(&v)), m * v);
    }
}
