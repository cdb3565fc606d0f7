//! The ground: a fixed box whose top face is the plane z = 0.

use crate::robot_builder::{GROUND_GROUP, GROUND_TAG};
use rapier3d_f64::prelude::*;

/// Half extent of the ground box in x and y, m.
pub const GROUND_HALF_SIZE_M: f64 = 50.0;
/// Half thickness of the ground box, m.
const GROUND_HALF_THICKNESS_M: f64 = 0.5;

/// Inserts the ground collider (no body: fixed) with Coulomb friction `friction`.
pub(crate) fn insert_ground(colliders: &mut ColliderSet, friction: f64) -> ColliderHandle {
    let col = ColliderBuilder::cuboid(
        GROUND_HALF_SIZE_M,
        GROUND_HALF_SIZE_M,
        GROUND_HALF_THICKNESS_M,
    )
    .translation(Vector::new(0.0, 0.0, -GROUND_HALF_THICKNESS_M))
    .friction(friction)
    .friction_combine_rule(CoefficientCombineRule::Min)
    .restitution(0.0)
    .user_data(GROUND_TAG)
    .collision_groups(InteractionGroups::new(
        GROUND_GROUP,
        Group::ALL,
        InteractionTestMode::And,
    ))
    .build();
    colliders.insert(col)
}
