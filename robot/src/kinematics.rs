//! Forward kinematics of every body and frame.

use crate::data::Data;
use crate::error::Error;
use crate::math::{Isometry3, Translation3, UnitQuaternion, Vector3};
use crate::model::Model;

/// World pose of the floating base encoded in `q[0..7]` (position, quaternion `x y z w`).
pub fn base_pose(q: &[f64]) -> Isometry3<f64> {
    let quat = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[6], q[3], q[4], q[5]));
    Isometry3::from_parts(Translation3::new(q[0], q[1], q[2]), quat)
}

/// Pose of body `i` in its parent for joint angle `qi`.
#[inline]
pub(crate) fn parent_from_body(model: &Model, i: usize, qi: f64) -> Isometry3<f64> {
    let j = &model.joints[model.bodies[i].joint.expect("non-root body has a joint")];
    model.bodies[i].parent_from_joint * UnitQuaternion::from_axis_angle(&j.axis, qi)
}

/// Forward kinematics: fills `data.parent_from_body`, `data.world_from_body` and
/// `data.world_from_frame` for configuration `q` (size `nq`).
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &[f64]) -> Result<(), Error> {
    model.check_sizes(q, None, None)?;
    forward_kinematics_unchecked(model, data, q);
    Ok(())
}

pub(crate) fn forward_kinematics_unchecked(model: &Model, data: &mut Data, q: &[f64]) {
    let base = base_pose(q);
    data.parent_from_body[0] = base;
    data.world_from_body[0] = base;
    for i in 1..model.bodies.len() {
        let j = model.bodies[i].joint.expect("non-root body has a joint");
        let x = parent_from_body(model, i, q[model.joints[j].idx_q]);
        let p = model.bodies[i].parent.expect("non-root body has a parent");
        data.parent_from_body[i] = x;
        data.world_from_body[i] = data.world_from_body[p] * x;
    }
    for (k, f) in model.frames.iter().enumerate() {
        data.world_from_frame[k] = data.world_from_body[f.body] * f.body_from_frame;
    }
}

/// World-frame rotation axis and origin of the joint moving body `i` (after forward kinematics).
#[inline]
pub(crate) fn joint_axis_in_world(
    model: &Model,
    data: &Data,
    i: usize,
) -> (Vector3<f64>, Vector3<f64>) {
    let j = &model.joints[model.bodies[i].joint.expect("non-root body has a joint")];
    let pose = &data.world_from_body[i];
    (pose.rotation * j.axis.into_inner(), pose.translation.vector)
}
