//! Handles tying the model's bodies, joints and feet to their Rapier objects.

use rapier3d_f64::prelude::*;

/// One foot: the sole frame, and the box collider of its body.
#[derive(Clone, Copy, Debug)]
pub(crate) struct FootHandles {
    /// Model frame at the sole centre.
    pub sole_frame: usize,
    /// The foot box collider.
    pub collider: ColliderHandle,
}

/// Rapier handles of the robot, indexed like the model.
#[derive(Clone, Debug)]
pub(crate) struct RobotHandles {
    /// Pose of the root rigid body's frame in the model's base frame (a pure translation to the
    /// base's centre of mass); every other rigid body's frame is its model body frame.
    pub base_from_root_rb: robot::math::Isometry3<f64>,
    /// The multibody holding the whole robot.
    pub multibody: MultibodyIndex,
    /// Rigid body of each model body.
    pub bodies: Vec<RigidBodyHandle>,
    /// Colliders of each model body (its collision primitives, then payloads).
    pub colliders: Vec<Vec<ColliderHandle>>,
    /// Multibody joint of each model joint.
    pub joints: Vec<MultibodyJointHandle>,
    /// Multibody link id of each model joint's child body.
    pub link_ids: Vec<usize>,
    /// Index of each model joint in the multibody's generalized vectors.
    pub dofs: Vec<usize>,
    /// Left and right foot.
    pub feet: [FootHandles; 2],
    /// Colliders of the left lower leg (knee, ankle, foot bodies).
    pub left_shank_colliders: Vec<ColliderHandle>,
}
