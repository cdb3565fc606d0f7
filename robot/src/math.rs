//! The math types of the workspace (nalgebra, `f64`), re-exported under short names.

pub use nalgebra::{
    DMatrix, DVector, Isometry3, Matrix3, Matrix3xX, Matrix6, Matrix6xX, Point3, Rotation3,
    Translation3, Unit, UnitQuaternion, Vector3, Vector6,
};

/// Standard gravity, m/s^2, acting along -z of the world frame.
pub const GRAVITY_MPS2: f64 = 9.81;

/// Gravity vector in the world frame, m/s^2.
pub fn gravity_in_world() -> Vector3<f64> {
    Vector3::new(0.0, 0.0, -GRAVITY_MPS2)
}

/// Skew-symmetric matrix `[v]x` with `[v]x w = v x w`.
#[inline]
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Rotation from URDF roll-pitch-yaw (fixed axes x, then y, then z).
pub fn rotation_from_rpy(rpy: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(rpy.x, rpy.y, rpy.z)
}
