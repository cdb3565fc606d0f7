//! Frame Jacobians.

use crate::data::Data;
use crate::error::Error;
use crate::kinematics::joint_axis_in_world;
use crate::math::{Matrix6xX, Vector3, skew};
use crate::model::Model;

/// In which coordinates a Jacobian maps `v` to a frame's spatial velocity (Pinocchio's enum).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReferenceFrame {
    /// Velocity of the frame origin and angular velocity, both in world axes (`LOCAL_WORLD_ALIGNED`).
    LocalWorldAligned,
    /// Velocity of the frame origin and angular velocity, both in the frame's own axes (`LOCAL`).
    Local,
}

/// Jacobian `J` (6 x nv, linear rows first) of frame `frame_id`, so that its spatial velocity is
/// `J v`. Requires [`crate::forward_kinematics`] on the current configuration.
pub fn frame_jacobian(
    model: &Model,
    data: &Data,
    frame_id: usize,
    reference: ReferenceFrame,
) -> Result<Matrix6xX<f64>, Error> {
    let frame = model
        .frames
        .get(frame_id)
        .ok_or_else(|| Error::UnknownFrame(format!("#{frame_id}")))?;
    let p = data.world_from_frame[frame_id].translation.vector;
    let mut jac = point_jacobian(model, data, frame.body, &p);
    if reference == ReferenceFrame::Local {
        let rt = data.world_from_frame[frame_id]
            .rotation
            .to_rotation_matrix()
            .into_inner()
            .transpose();
        for mut col in jac.column_iter_mut() {
            let l = rt * Vector3::new(col[0], col[1], col[2]);
            let a = rt * Vector3::new(col[3], col[4], col[5]);
            col.copy_from_slice(&[l.x, l.y, l.z, a.x, a.y, a.z]);
        }
    }
    Ok(jac)
}

/// World-aligned Jacobian of a point `p` (world coordinates) rigidly attached to `body`.
pub(crate) fn point_jacobian(
    model: &Model,
    data: &Data,
    body: usize,
    p: &Vector3<f64>,
) -> Matrix6xX<f64> {
    let mut jac = Matrix6xX::zeros(model.nv);
    let base = &data.world_from_body[0];
    let r0 = base.rotation.to_rotation_matrix().into_inner();
    let lin_ang = -skew(&(p - base.translation.vector)) * r0;
    jac.fixed_view_mut::<3, 3>(0, 0).copy_from(&r0);
    jac.fixed_view_mut::<3, 3>(0, 3).copy_from(&lin_ang);
    jac.fixed_view_mut::<3, 3>(3, 3).copy_from(&r0);
    for &b in &model.support[body][1..] {
        let (z, o) = joint_axis_in_world(model, data, b);
        let l = z.cross(&(p - o));
        let col = model.joints[model.bodies[b].joint.expect("joint")].idx_v;
        jac.column_mut(col)
            .copy_from_slice(&[l.x, l.y, l.z, z.x, z.y, z.z]);
    }
    jac
}
